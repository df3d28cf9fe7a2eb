// The jitter buffer: frames are placed on the server's clock (send_time_us) and drawn a little
// behind the newest one, interpolated (slerp for rotations, lerp for roots and score time), so a
// frame that arrives late or not at all does not show as a jerk. Never interpolates across a
// frame flagged `discontinuity` (seek, loop wrap, first frame, new dancer choice).
//
// Clock: the offset between the local clock and the server's is the smallest (arrival − send)
// seen, relaxed slowly upwards so clock drift and route changes are followed. The smallest is
// the least delayed frame, so the render point sits `delayMs` behind the fastest path.

export class FrameBuffer {
  constructor({ tickRate = 60, delayFrames = 2.5, capacity = 48 } = {}) {
    this.frames = []; // ascending by sendMs
    this.capacity = capacity;
    this.setTickRate(tickRate, delayFrames);
    this.offset = null; // local ms - server ms
    this.lastRender = null;
  }

  setTickRate(tickRate, delayFrames = 2.5) {
    this.periodMs = 1000 / tickRate;
    this.delayMs = delayFrames * this.periodMs;
  }

  reset() {
    this.frames = [];
    this.offset = null;
  }

  /** @param frame decodeFrame's result; @param nowMs local performance-clock ms */
  push(frame, nowMs) {
    const sendMs = frame.sendTimeUs / 1000;
    const local = performance.timeOrigin + nowMs;
    const d = local - sendMs;
    if (this.offset === null || d < this.offset) this.offset = d;
    else this.offset += (d - this.offset) * 0.001;
    const f = { ...frame, sendMs };
    const fr = this.frames;
    // frames arrive in order on one socket; keep the array sorted anyway
    let i = fr.length;
    while (i > 0 && fr[i - 1].sendMs > sendMs) i--;
    fr.splice(i, 0, f);
    if (fr.length > this.capacity) fr.splice(0, fr.length - this.capacity);
  }

  /**
   * The pose to draw now: {a, b, alpha, scoreTime, frameIndex, playing, lateMs} or null before
   * the first frame. `a` and `b` are the bracketing frames (b === a when holding).
   */
  sample(nowMs) {
    const fr = this.frames;
    if (!fr.length) return null;
    const serverNow = performance.timeOrigin + nowMs - this.offset;
    const t = serverNow - this.delayMs;
    let a = fr[0];
    let b = fr[0];
    let alpha = 0;
    if (t <= fr[0].sendMs) {
      a = b = fr[0];
    } else if (t >= fr[fr.length - 1].sendMs) {
      a = b = fr[fr.length - 1]; // starved (dropped or late frames): hold the newest
    } else {
      let i = fr.length - 1;
      while (i > 0 && fr[i - 1].sendMs > t) i--;
      a = fr[i - 1];
      b = fr[i];
      if (b.discontinuity) {
        alpha = 0; // hold the old pose until the new one is due, then jump
      } else {
        const span = b.sendMs - a.sendMs;
        alpha = span > 0 ? (t - a.sendMs) / span : 1;
        // a gap of many ticks (lost frames): still interpolate, the motion is smooth
      }
    }
    const scoreTime = a === b || alpha === 0 ? a.scoreTime : a.scoreTime + (b.scoreTime - a.scoreTime) * alpha;
    // frames older than what we draw are no longer needed (keep one before for interpolation)
    let drop = 0;
    while (drop < fr.length - 2 && fr[drop + 1].sendMs < t - 4 * this.periodMs) drop++;
    if (drop) fr.splice(0, drop);
    const shown = alpha < 0.5 ? a : b;
    return {
      a,
      b,
      alpha,
      scoreTime,
      frameIndex: shown.frameIndex,
      playing: shown.playing,
      starvedMs: Math.max(0, t - fr[fr.length - 1].sendMs),
    };
  }
}

/** Slerp of two [x,y,z,w] quaternions stored at offset o of Float32Arrays, into out (length 4). */
export function slerpInto(qa, qb, o, t, out) {
  let ax = qa[o], ay = qa[o + 1], az = qa[o + 2], aw = qa[o + 3];
  let bx = qb[o], by = qb[o + 1], bz = qb[o + 2], bw = qb[o + 3];
  let cos = ax * bx + ay * by + az * bz + aw * bw;
  if (cos < 0) {
    cos = -cos;
    bx = -bx; by = -by; bz = -bz; bw = -bw;
  }
  let k0, k1;
  if (cos > 0.9995) {
    k0 = 1 - t;
    k1 = t;
  } else {
    const th = Math.acos(cos);
    const s = Math.sin(th);
    k0 = Math.sin((1 - t) * th) / s;
    k1 = Math.sin(t * th) / s;
  }
  let x = ax * k0 + bx * k1, y = ay * k0 + by * k1, z = az * k0 + bz * k1, w = aw * k0 + bw * k1;
  const n = Math.hypot(x, y, z, w) || 1;
  out[0] = x / n; out[1] = y / n; out[2] = z / n; out[3] = w / n;
  return out;
}

// Two samples draw the same picture: the same pose at each end and, when the ends differ, the
// same interpolation between them (a paused room streams the same pose with a moving alpha).
export function samePose(p, s) {
  if (p.a.dancers.length !== s.a.dancers.length) return false;
  const pHolds = p.alpha === 0 || samePoseRecords(p.a, p.b);
  const sHolds = s.alpha === 0 || samePoseRecords(s.a, s.b);
  if (pHolds && sHolds) return samePoseRecords(p.a, s.a) || (samePoseRecords(p.b, s.a) && p.alpha === 1);
  if (pHolds !== sHolds) return false;
  return p.alpha === s.alpha && samePoseRecords(p.a, s.a) && samePoseRecords(p.b, s.b);
}

function samePoseRecords(x, y) {
  if (x === y) return true;
  if (x.dancers.length !== y.dancers.length) return false;
  for (let i = 0; i < x.dancers.length; i++) {
    const a = x.dancers[i], b = y.dancers[i];
    if (a.index !== b.index || a.root[0] !== b.root[0] || a.root[1] !== b.root[1] || a.root[2] !== b.root[2]) return false;
    const qa = a.rotations, qb = b.rotations;
    if (qa.length !== qb.length) return false;
    for (let j = 0; j < qa.length; j++) if (qa[j] !== qb[j]) return false;
  }
  return true;
}
