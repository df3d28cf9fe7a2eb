// The loop's bar range as its steppers change it.

/** The range after one stepper press: `which` 'from'|'to', dir ±1, within [first, last]. */
export function stepRange(range, which, dir, first, last) {
  const r = { ...range };
  if (which === 'from') {
    r.from = Math.min(last, Math.max(first, r.from + dir));
    if (r.to < r.from) r.to = r.from;
  } else {
    r.to = Math.min(last, Math.max(first, r.to + dir));
    if (r.from > r.to) r.from = r.to;
  }
  return r;
}
