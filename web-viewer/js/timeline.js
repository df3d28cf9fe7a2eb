// The score's timeline (hello.timeline): score time <-> bar and count, and how counts are said.

/** {bar, count, barInfo, index} at score time t (clamped into the score). */
export function locate(bars, t) {
  if (!bars.length) return { bar: 1, count: 1, barInfo: null, index: -1 };
  let i = 0;
  while (i + 1 < bars.length && bars[i + 1].start <= t + 1e-9) i++;
  const b = bars[i];
  const beat = b.duration / b.counts;
  let count = 1 + (t - b.start) / beat;
  count = Math.min(Math.max(count, 1), b.counts + 0.999999);
  return { bar: b.bar, count, barInfo: b, index: i };
}

/** Score time of count `count` of bar number `bar`. */
export function timeOf(bars, bar, count = 1) {
  const b = bars.find((x) => x.bar === bar);
  if (!b) return 0;
  return b.start + ((count - 1) * b.duration) / b.counts;
}

/** How a répétiteur counts it: "3", "3 and" (the second half of the count). */
export function sayCount(count) {
  const n = Math.floor(count + 1e-6);
  const f = count - n;
  return f >= 0.5 - 1e-6 ? `${n} and` : `${n}`;
}

/** Steps to the previous/next whole count: returns {bar, count} to seek to, or null. */
export function stepCount(bars, t, dir) {
  const here = locate(bars, t);
  if (here.index < 0) return null;
  const eps = 1e-3;
  let i = here.index;
  let c = dir > 0 ? Math.floor(here.count + eps) + 1 : Math.ceil(here.count - eps) - 1;
  if (c >= bars[i].counts + 1) {
    if (i + 1 >= bars.length) return null;
    i++;
    c = 1;
  } else if (c < 1) {
    if (i === 0) return { bar: bars[0].bar, count: 1 };
    i--;
    c = bars[i].counts;
  }
  return { bar: bars[i].bar, count: c };
}

/** Steps a whole bar: the start of the previous/next bar (previous: of this bar when inside it). */
export function stepBar(bars, t, dir) {
  const here = locate(bars, t);
  if (here.index < 0) return null;
  let i = here.index;
  if (dir > 0) i = Math.min(bars.length - 1, i + 1);
  else if (here.count < 1.05) i = Math.max(0, i - 1);
  return { bar: bars[i].bar, count: 1 };
}

/** Every dancer's key times merged, ascending, unique (to 1 ms). */
export function allKeyTimes(keyTimes) {
  const all = Object.values(keyTimes || {}).flat().sort((a, b) => a - b);
  return all.filter((v, i) => i === 0 || v - all[i - 1] > 1e-3);
}

/** The key time before/after t (null at the ends). */
export function stepKey(keys, t, dir) {
  const eps = 1e-3;
  if (dir > 0) return keys.find((k) => k > t + eps) ?? null;
  for (let i = keys.length - 1; i >= 0; i--) if (keys[i] < t - eps) return keys[i];
  return null;
}

export function formatTime(t) {
  const s = Math.max(0, t);
  const m = Math.floor(s / 60);
  return `${m}:${(s - m * 60).toFixed(2).padStart(5, '0')}`;
}
