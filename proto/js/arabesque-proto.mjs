// Arabesque room protocol, JavaScript side (proto/README.md is the specification).
// An ES module with no dependencies, for the browser viewer and Node 20:
//   decodeFrame(bytes)  -> the binary room frame (throws ProtoError with a .code on bad bytes)
//   unpackQuat(...)     -> one 6-byte smallest-three rotation
//   control.*           -> control messages to JSON.stringify and send
//   validateControl(m)  -> the server's checks, client-side (same codes as the server)
// Quaternions are [x, y, z, w]; times in seconds; roots in metres; send times in microseconds
// of CLOCK_REALTIME.

export const PROTOCOL_VERSION = 1;
export const FRAME_TYPE = 0xa5;
export const FRAME_HEADER_SIZE = 28;
export const DANCER_HEADER_SIZE = 13;
export const PACKED_QUAT_SIZE = 6;
export const FLAG_PLAYING = 1;
export const FLAG_DISCONTINUITY = 2;
/** Worst-case rotation error of the quantization, degrees (README, "Rotations"). */
export const MAX_QUAT_ERROR_DEG = 0.00858;

const CODE_ZERO = 16383;
const SCALE = CODE_ZERO * Math.SQRT2; // code = round(v * SCALE) + CODE_ZERO

/** A frame the decoder refuses; `code` is the README's error name ("truncated", ...). */
export class ProtoError extends Error {
  constructor(code, message) {
    super(`${code}: ${message}`);
    this.name = 'ProtoError';
    this.code = code;
  }
}

/** Exact byte size of a frame of `dancers` dancers with `joints` joints. */
export function frameSize(dancers, joints) {
  return FRAME_HEADER_SIZE + dancers * (DANCER_HEADER_SIZE + joints * PACKED_QUAT_SIZE);
}

function asBytes(data) {
  if (data instanceof Uint8Array) return data;
  if (data instanceof ArrayBuffer) return new Uint8Array(data);
  if (ArrayBuffer.isView(data)) return new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  throw new TypeError('decodeFrame takes an ArrayBuffer, a typed array or a DataView');
}

/**
 * Unpacks the 6-byte rotation at bytes[offset] into out[outOffset .. outOffset + 3] as
 * [x, y, z, w], a unit quaternion whose largest component is positive. Returns false (out
 * unchanged) when the reserved bit 47 is set.
 */
export function unpackQuat(bytes, offset = 0, out = new Float64Array(4), outOffset = 0) {
  const b5 = bytes[offset + 5];
  if (b5 & 0x80) return false;
  // 48-bit little-endian integer as lo (bits 0..31) and hi (bits 32..47).
  const lo =
    (bytes[offset] | (bytes[offset + 1] << 8) | (bytes[offset + 2] << 16) | (bytes[offset + 3] << 24)) >>> 0;
  const hi = bytes[offset + 4] | (b5 << 8);
  const largest = lo & 3;
  const a = (lo >>> 2) & 0x7fff;
  const b = (lo >>> 17) & 0x7fff;
  const c = hi & 0x7fff;
  const va = (a - CODE_ZERO) / SCALE;
  const vb = (b - CODE_ZERO) / SCALE;
  const vc = (c - CODE_ZERO) / SCALE;
  const sum = va * va + vb * vb + vc * vc;
  const vl = Math.sqrt(Math.max(0, 1 - sum));
  const inv = 1 / Math.sqrt(sum + vl * vl);
  let k = 0;
  const small = [va, vb, vc];
  for (let i = 0; i < 4; i++) {
    out[outOffset + i] = (i === largest ? vl : small[k++]) * inv;
  }
  return true;
}

/**
 * Decodes and validates one binary room frame.
 * @param data ArrayBuffer | Uint8Array | DataView (e.g. a WebSocket message with
 *   binaryType = 'arraybuffer').
 * @param options.jointCount the hello's joint count (skeleton.joints.length); omit to accept any.
 * @returns {{version, flags, playing, discontinuity, frameIndex, scoreTime, sendTimeUs,
 *   jointCount, dancers: Array<{index, root: number[3], rotations: Float32Array}>}}
 *   rotations holds 4 * jointCount numbers, joint j at [4j .. 4j + 3] = [x, y, z, w].
 *   sendTimeUs is a Number (exact up to 2^53 us, the year 2255).
 * @throws ProtoError with code truncated | trailing_bytes | bad_magic | bad_version |
 *   bad_joint_count | joint_count_mismatch | non_finite | dancer_order | reserved_bit.
 */
export function decodeFrame(data, options = {}) {
  const bytes = asBytes(data);
  const n = bytes.length;
  // Checks in the README's order.
  if (n < 1) throw new ProtoError('truncated', 'empty message');
  if (bytes[0] !== FRAME_TYPE) throw new ProtoError('bad_magic', `type byte 0x${bytes[0].toString(16)}`);
  if (n < 2) throw new ProtoError('truncated', 'no version byte');
  if (bytes[1] !== PROTOCOL_VERSION) throw new ProtoError('bad_version', `version ${bytes[1]}`);
  if (n < FRAME_HEADER_SIZE) throw new ProtoError('truncated', `${n} bytes, the header is 28`);
  const view = new DataView(bytes.buffer, bytes.byteOffset, n);
  const jointCount = view.getUint16(24, true);
  const dancerCount = bytes[26];
  if (jointCount === 0) throw new ProtoError('bad_joint_count', 'joint count 0');
  const expected = options.jointCount;
  if (expected !== undefined && expected !== 0 && jointCount !== expected) {
    throw new ProtoError('joint_count_mismatch', `frame has ${jointCount} joints, hello ${expected}`);
  }
  const size = frameSize(dancerCount, jointCount);
  if (n < size) throw new ProtoError('truncated', `${n} bytes, counts need ${size}`);
  if (n > size) throw new ProtoError('trailing_bytes', `${n} bytes, counts need ${size}`);
  const flags = view.getUint16(2, true);
  const scoreTime = view.getFloat64(8, true);
  if (!Number.isFinite(scoreTime)) throw new ProtoError('non_finite', 'score time');
  const frame = {
    version: bytes[1],
    flags,
    playing: (flags & FLAG_PLAYING) !== 0,
    discontinuity: (flags & FLAG_DISCONTINUITY) !== 0,
    frameIndex: view.getUint32(4, true),
    scoreTime,
    sendTimeUs: Number(view.getBigUint64(16, true)),
    jointCount,
    dancers: [],
  };
  const record = DANCER_HEADER_SIZE + jointCount * PACKED_QUAT_SIZE;
  let previous = -1;
  for (let d = 0; d < dancerCount; d++) {
    const at = FRAME_HEADER_SIZE + d * record;
    const index = bytes[at];
    if (index <= previous) throw new ProtoError('dancer_order', `dancer ${d} has index ${index}`);
    previous = index;
    const root = [view.getFloat32(at + 1, true), view.getFloat32(at + 5, true), view.getFloat32(at + 9, true)];
    if (!root.every(Number.isFinite)) throw new ProtoError('non_finite', `root of dancer ${d}`);
    const rotations = new Float32Array(4 * jointCount);
    const tmp = new Float64Array(4);
    for (let j = 0; j < jointCount; j++) {
      if (!unpackQuat(bytes, at + DANCER_HEADER_SIZE + j * PACKED_QUAT_SIZE, tmp, 0)) {
        throw new ProtoError('reserved_bit', `dancer ${d} joint ${j}`);
      }
      rotations.set(tmp, 4 * j);
    }
    frame.dancers.push({ index, root, rotations });
  }
  return frame;
}

/** CLOCK_REALTIME now, in microseconds (sub-millisecond where the platform allows). */
export function nowRealtimeUs() {
  const perf = globalThis.performance;
  if (perf && typeof perf.timeOrigin === 'number') return Math.round((perf.timeOrigin + perf.now()) * 1000);
  return Date.now() * 1000;
}

/** End-to-end latency of a frame in milliseconds (meaningful on the server's machine). */
export function frameLatencyMs(frame, nowUs = nowRealtimeUs()) {
  return (nowUs - frame.sendTimeUs) / 1000;
}

/** Angle in degrees between two rotations given as [x, y, z, w] (q and -q: 0). */
export function rotationAngleDeg(a, b) {
  const rw = a[3] * b[3] + a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const rx = a[3] * b[0] - a[0] * b[3] - a[1] * b[2] + a[2] * b[1];
  const ry = a[3] * b[1] + a[0] * b[2] - a[1] * b[3] - a[2] * b[0];
  const rz = a[3] * b[2] - a[0] * b[1] + a[1] * b[0] - a[2] * b[3];
  return (2 * Math.atan2(Math.hypot(rx, ry, rz), Math.abs(rw)) * 180) / Math.PI;
}

// ---- control messages (client -> server) ----

/** The README's error codes. */
export const ERROR_CODES = Object.freeze({
  bad_message: 4000,
  unknown_type: 4001,
  unknown_field: 4002,
  wrong_type: 4003,
  out_of_range: 4004,
  not_conductor: 4005,
  rate_limited: 4006,
  unknown_dancer: 4007,
  internal: 4008,
  room_closed: 4100,
  room_full: 4101,
  unsupported_version: 4102,
  too_slow: 4103,
});

const MAX_INT = Number.MAX_SAFE_INTEGER; // 2^53 - 1
const FIELDS = {
  play: [],
  pause: [],
  seek: ['time', 'bar', 'count'],
  tempo: ['factor'],
  loop: ['from_bar', 'to_bar', 'off'],
  effort: ['weight', 'time', 'space'],
  choose: ['ids'],
  music_aloud: ['tablets'],
};
const ALOUD = ['conductor', 'all', 'none'];

class ControlError extends Error {
  constructor(error, message) {
    super(message);
    this.error = error;
    this.code = ERROR_CODES[error];
  }
}
const fail = (error, message) => {
  throw new ControlError(error, message);
};
const isNum = (v) => typeof v === 'number';
function num(v, name, lo, hi) {
  if (!isNum(v)) fail('wrong_type', `"${name}" must be a number`);
  if (!Number.isFinite(v)) fail('out_of_range', `"${name}" must be finite`);
  if (!(v >= lo && v <= hi)) fail('out_of_range', `"${name}" must be in [${lo}, ${hi}]`);
  return v;
}
function int(v, name, lo, hi) {
  if (!Number.isInteger(v)) fail('wrong_type', `"${name}" must be an integer`);
  if (v < lo || v > hi) fail('out_of_range', `"${name}" must be an integer in [${lo}, ${hi}]`);
  return v;
}
const utf8Length = (s) => new TextEncoder().encode(s).length;
function shortString(v, name) {
  if (typeof v !== 'string') fail('wrong_type', `"${name}" must be a string`);
  const len = utf8Length(v);
  if (len < 1 || len > 64) fail('out_of_range', `"${name}" must be 1 to 64 bytes long`);
  return v;
}

/**
 * Checks a control message object (already parsed from JSON) as the server does, in the same
 * order, without the room-dependent checks. Returns {ok: true} or {ok: false, code, error,
 * message}. Note: JSON.parse cannot report duplicate keys or distinguish 2 from 2.0, so those two
 * server checks (bad_message, wrong_type for integers written as 2.0) are not mirrored here.
 */
export function validateControl(m) {
  try {
    if (m === null || typeof m !== 'object' || Array.isArray(m)) fail('bad_message', 'a control message is a JSON object');
    if ('id' in m) {
      const id = m.id;
      if (typeof id === 'string') shortString(id, 'id');
      else if (!Number.isInteger(id)) fail('wrong_type', '"id" must be a string or an integer');
      else if (id < 0 || id > MAX_INT) fail('out_of_range', '"id" must be an integer in [0, 2^53 - 1]');
    }
    if (!('type' in m)) fail('bad_message', 'missing "type"');
    if (typeof m.type !== 'string') fail('wrong_type', '"type" must be a string');
    const allowed = Object.hasOwn(FIELDS, m.type) ? FIELDS[m.type] : null;
    if (!allowed) fail('unknown_type', `unknown message type "${m.type}"`);
    for (const k of Object.keys(m)) {
      if (k !== 'type' && k !== 'id' && !allowed.includes(k)) fail('unknown_field', `${m.type} has no field "${k}"`);
    }
    const has = (k) => k in m;
    switch (m.type) {
      case 'seek':
        if (has('time')) {
          if (has('bar') || has('count')) fail('bad_message', 'seek takes either "time" or "bar" (and "count")');
          num(m.time, 'time', 0, Number.MAX_VALUE);
        } else {
          if (!has('bar')) fail('bad_message', 'seek needs "time" or "bar"');
          int(m.bar, 'bar', 1, 2147483647);
          if (has('count')) num(m.count, 'count', 1, Number.MAX_VALUE);
        }
        break;
      case 'tempo':
        if (!has('factor')) fail('bad_message', 'tempo needs "factor"');
        num(m.factor, 'factor', 0.25, 1.5);
        break;
      case 'loop':
        if (has('off')) {
          if (has('from_bar') || has('to_bar')) fail('bad_message', 'loop takes either "off" or "from_bar" and "to_bar"');
          if (typeof m.off !== 'boolean') fail('wrong_type', '"off" must be true');
          if (!m.off) fail('out_of_range', '"off" must be true');
        } else {
          if (!has('from_bar')) fail('bad_message', 'loop needs "from_bar"');
          int(m.from_bar, 'from_bar', 1, 2147483647);
          if (!has('to_bar')) fail('bad_message', 'loop needs "to_bar"');
          int(m.to_bar, 'to_bar', 1, 2147483647);
          if (m.to_bar < m.from_bar) fail('out_of_range', '"to_bar" must not be before "from_bar"');
        }
        break;
      case 'effort':
        for (const k of ['weight', 'time', 'space']) if (has(k) && m[k] !== null) num(m[k], k, -1, 1);
        break;
      case 'choose': {
        if (!has('ids')) fail('bad_message', 'choose needs "ids"');
        if (!Array.isArray(m.ids)) fail('wrong_type', '"ids" must be an array of strings');
        if (m.ids.length > 255) fail('out_of_range', '"ids" holds at most 255 dancers');
        const seen = new Set();
        for (const v of m.ids) {
          if (typeof v !== 'string') fail('wrong_type', '"ids" must be an array of strings');
          shortString(v, 'ids');
          if (seen.has(v)) fail('bad_message', `"ids" repeats "${v}"`);
          seen.add(v);
        }
        break;
      }
      case 'music_aloud':
        if (!has('tablets')) fail('bad_message', 'music_aloud needs "tablets"');
        if (typeof m.tablets !== 'string') fail('wrong_type', '"tablets" must be a string');
        if (!ALOUD.includes(m.tablets)) fail('out_of_range', '"tablets" must be "conductor", "all" or "none"');
        break;
      default:
        break;
    }
    return { ok: true };
  } catch (e) {
    if (e instanceof ControlError) return { ok: false, code: e.code, error: e.error, message: e.message };
    throw e;
  }
}

function depth(v) {
  if (v === null || typeof v !== 'object') return 0;
  let d = 0;
  for (const x of Object.values(v)) d = Math.max(d, depth(x));
  return d + 1;
}

/**
 * validateControl for a message's text: also the server's size limit (8192 bytes of UTF-8),
 * JSON syntax and nesting depth (8) checks.
 */
export function validateControlText(text) {
  const bad = (message) => ({ ok: false, code: ERROR_CODES.bad_message, error: 'bad_message', message });
  if (utf8Length(text) > 8192) return bad('message longer than 8192 bytes');
  let m;
  try {
    m = JSON.parse(text);
  } catch {
    return bad('not valid JSON');
  }
  if (depth(m) > 8) return bad('nested too deeply');
  return validateControl(m);
}

function build(msg, id) {
  if (id !== undefined) msg.id = id;
  const v = validateControl(msg);
  if (!v.ok) throw new RangeError(`${v.error}: ${v.message}`);
  return msg;
}

/**
 * Builders of control messages in the canonical form (README, "Control messages"). Each returns
 * a plain object for JSON.stringify, and throws RangeError on arguments the server would refuse.
 * `id` (optional): a string of 1..64 bytes or an integer in [0, 2^53 - 1], echoed in the reply.
 */
export const control = Object.freeze({
  play: (id) => build({ type: 'play' }, id),
  pause: (id) => build({ type: 'pause' }, id),
  /** seek({time}) in seconds, or seek({bar, count = 1}). */
  seek: (to, id) =>
    'time' in to
      ? build({ type: 'seek', ...(id !== undefined ? { id } : {}), time: to.time })
      : build({ type: 'seek', ...(id !== undefined ? { id } : {}), bar: to.bar, count: to.count ?? 1 }),
  tempo: (factor, id) => build({ type: 'tempo', ...(id !== undefined ? { id } : {}), factor }),
  loop: (fromBar, toBar, id) =>
    build({ type: 'loop', ...(id !== undefined ? { id } : {}), from_bar: fromBar, to_bar: toBar }),
  loopOff: (id) => build({ type: 'loop', ...(id !== undefined ? { id } : {}), off: true }),
  /** effort({weight, time, space}); a missing or null factor: no override. */
  effort: ({ weight = null, time = null, space = null } = {}, id) =>
    build({ type: 'effort', ...(id !== undefined ? { id } : {}), weight, time, space }),
  choose: (ids, id) => build({ type: 'choose', ...(id !== undefined ? { id } : {}), ids: [...ids] }),
  /** Which tablets play the music aloud by default: 'conductor' | 'all' | 'none'. */
  musicAloud: (tablets, id) => build({ type: 'music_aloud', ...(id !== undefined ? { id } : {}), tablets }),
});

/**
 * Parses a server text message leniently, as the README asks of clients: returns the object, or
 * null for something that is not a JSON object with a string `type`. Unknown types and fields
 * are the caller's to ignore.
 */
export function parseServerMessage(text) {
  let m;
  try {
    m = JSON.parse(text);
  } catch {
    return null;
  }
  if (m === null || typeof m !== 'object' || Array.isArray(m) || typeof m.type !== 'string') return null;
  return m;
}
