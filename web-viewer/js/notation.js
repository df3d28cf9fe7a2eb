// The key poses' notation as the service sends it (GET /api/scores/{id}/notation, format
// arabesque.notation/1, server/http/openapi.json): the signs in force at each key pose, the
// frame's own score lines and the pose in plain words. The page reads; it parses no score.

export const EXTREMITIES = ['right-hand', 'left-hand', 'right-foot', 'left-foot'];
export const BENDS = ['right-elbow', 'left-elbow', 'right-knee', 'left-knee'];

/** The key poses of dancer `id` (time order), [] when the document has none. */
export function keysOf(doc, id) {
  const d = doc && doc.dancers ? doc.dancers.find((x) => x.id === id) : null;
  return d ? d.keys : [];
}

/** Index of the key pose in force at score time t (the last one reached), or -1 before any. */
export function keyAt(keys, t) {
  let lo = 0;
  let hi = keys.length - 1;
  let k = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (keys[mid].time <= t + 1e-4) {
      k = mid;
      lo = mid + 1;
    } else {
      hi = mid - 1;
    }
  }
  return k;
}

/** How a count is written under the stave: 1, 2, "2&" (and), 2.25 otherwise. */
export function countLabel(c) {
  const n = Math.floor(c + 1e-6);
  const f = c - n;
  if (f < 1e-6) return `${n}`;
  if (Math.abs(f - 0.5) < 1e-6) return `${n}&`;
  return String(Number(c.toFixed(2)));
}

/**
 * The score lines of one key pose, for the lines list: [{kind, line, text}] with kind 'frame',
 * 'comment', 'stmt' or 'note'.
 */
export function scoreLines(key) {
  if (!key) return [{ kind: 'note', line: 0, text: 'Before the first key pose' }];
  const out = [{ kind: 'frame', line: key.frame.line, text: key.frame.text }];
  if (key.frame.comment) out.push({ kind: 'comment', line: 0, text: key.frame.comment });
  for (const l of key.lines) out.push({ kind: 'stmt', line: l.line, text: l.text });
  if (!key.lines.length) out.push({ kind: 'note', line: 0, text: 'holds the previous pose' });
  return out;
}
