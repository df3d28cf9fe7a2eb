// The notation beside the dancer: each key pose's extremity signs (height 1-6, width, front /
// level / behind) for the stave, and the score lines that notate it.
//
// Sources, as the service offers them today:
//  - GET /api/scores/{id}?revision=N (the BMN text): parsed here for the frames (dancer, bar,
//    count, line, comment, statements) and for the explicit extremity and bend signs, carried
//    forward frame by frame as the format's persistence rule says (bmn-text.md §9);
//  - GET /api/scores/{id}/poses?revision=N (pose JSON): where a limb is placed by a named
//    position (`arms fifth-en-avant`, `feet fifth`) the text has no stave point, so it is read
//    back from the solved pose: the wrist's or ankle's height against the dancer's landmarks,
//    its width as a fraction of the limb's lateral reach, its depth against the body's plane.
//    Those values are marked `derived` (drawn hollow-free but labelled ≈ in the detail list).

export const EXTREMITIES = ['right-hand', 'left-hand', 'right-foot', 'left-foot'];
const BENDS = ['right-elbow', 'left-elbow', 'right-knee', 'left-knee'];
const BEND_OF = { 'right-hand': 'right-elbow', 'left-hand': 'left-elbow', 'right-foot': 'right-knee', 'left-foot': 'left-knee' };
const JOINT_OF = { 'right-hand': 'rightHand', 'left-hand': 'leftHand', 'right-foot': 'rightFoot', 'left-foot': 'leftFoot' };

function stripComment(line) {
  let inStr = false;
  for (let i = 0; i < line.length; i++) {
    const c = line[i];
    if (c === '"' && line[i - 1] !== '\\') inStr = !inStr;
    else if (c === '#' && !inStr) return [line.slice(0, i), line.slice(i + 1).trim()];
  }
  return [line, ''];
}

/**
 * Parses the frames of a (valid) BMN text. Returns {dancers: [id], frames: [{dancer, bar,
 * count, line, comment, lines: [{line, text}], signs: {extremity: sign}, bends: {...}}]} where a
 * sign is {h, w, depth, line, notated: true} or {named: 'arms fifth-en-bas', line} after
 * persistence.
 */
export function parseFrames(text) {
  const lines = text.replace(/^\uFEFF/, '').split(/\r?\n/);
  const declared = [];
  const frames = [];
  const stateOf = new Map();
  let bar = 0;
  let current = null;
  const initial = () => ({
    signs: {
      'right-hand': { named: 'arms fifth-en-bas', line: 0 },
      'left-hand': { named: 'arms fifth-en-bas', line: 0 },
      'right-foot': { named: 'feet first', line: 0 },
      'left-foot': { named: 'feet first', line: 0 },
    },
    bends: {},
  });
  const finish = () => {
    if (!current) return;
    const st = stateOf.get(current.dancer) || initial();
    const signs = { ...st.signs };
    const bends = { ...st.bends };
    for (const s of current.placed) {
      signs[s.which] = s.sign;
      // a limb placed again without a bend in the same frame loses its bend
      const bendName = BEND_OF[s.which];
      if (s.which in BEND_OF && !current.bent.has(bendName)) delete bends[bendName];
      if (s.both) for (const b of s.both) if (!current.bent.has(b)) delete bends[b];
    }
    for (const [k, v] of current.bendSigns) bends[k] = v;
    stateOf.set(current.dancer, { signs, bends });
    frames.push({
      dancer: current.dancer, bar: current.bar, count: current.count, line: current.line,
      comment: current.comment, lines: current.lines, signs, bends,
    });
    current = null;
  };
  lines.forEach((raw, i) => {
    const lineNo = i + 1;
    const [code, comment] = stripComment(raw);
    if (!code.trim()) return;
    const indented = /^[ \t]/.test(code);
    const tok = code.trim().split(/[\s,]+/).filter(Boolean);
    const kw = tok[0].toLowerCase();
    if (!indented) {
      finish();
      if (kw === 'dancer' && tok[1]) declared.push(tok[1]);
      else if (kw === 'bar') bar = Number(tok[1]);
      else if (kw === 'frame') {
        let dancer = declared[0] || 'A';
        let at = 1;
        if (tok[1] && tok[1].toLowerCase() === 'at' && tok.length === 3) at = 2;
        else if (tok[1]) {
          dancer = tok[1];
          at = 3;
        }
        current = {
          dancer, bar, count: Number(tok[at]), line: lineNo, comment, lines: [],
          placed: [], bent: new Set(), bendSigns: new Map(),
        };
      }
      return;
    }
    if (!current) return;
    current.lines.push({ line: lineNo, text: code.trim(), comment });
    if (EXTREMITIES.includes(kw) && tok.length >= 4) {
      current.placed.push({
        which: kw,
        sign: { h: Number(tok[1]), w: Number(tok[2]), depth: tok[3].toLowerCase(), line: lineNo, notated: true,
          support: tok.slice(4).some((t) => t.toLowerCase() === 'support') },
      });
    } else if (BENDS.includes(kw) && tok.length >= 4) {
      current.bent.add(kw);
      current.bendSigns.set(kw, { h: Number(tok[1]), w: Number(tok[2]), depth: tok[3].toLowerCase(), line: lineNo });
    } else if (kw === 'arms' && tok[1]) {
      const named = { named: `arms ${tok.slice(1).join(' ').toLowerCase()}`, line: lineNo };
      current.placed.push({ which: 'right-hand', sign: named }, { which: 'left-hand', sign: named });
    } else if (kw === 'feet' && tok[1]) {
      const named = { named: `feet ${tok.slice(1).join(' ').toLowerCase()}`, line: lineNo };
      current.placed.push({ which: 'right-foot', sign: named }, { which: 'left-foot', sign: named });
    }
  });
  finish();
  return { dancers: declared.length ? declared : ['A'], frames };
}

/** Rest-pose world positions of every joint from the hello's skeleton (offsets are world-aligned). */
export function restPositions(joints) {
  const out = [];
  joints.forEach((j, i) => {
    const p = j.parent === null ? [0, 0, 0] : out[j.parent];
    out[i] = [p[0] + j.offset[0], p[1] + j.offset[1], p[2] + j.offset[2]];
  });
  const byName = {};
  joints.forEach((j, i) => (byName[j.name] = out[i]));
  return byName;
}

/** The dancer's stave landmarks (heights of lines 1..6 for the wrist and for the ankle). */
export function landmarks(rest) {
  const y = (n, d = 0) => (rest[n] ? rest[n][1] : d);
  const shoulder = y('leftUpperArm', 1.4);
  const armLen = rest.leftUpperArm && rest.leftHand ? Math.abs(rest.leftHand[0] - rest.leftUpperArm[0]) : 0.55;
  const legLen = rest.leftUpperLeg && rest.leftFoot ? Math.abs(rest.leftUpperLeg[1] - rest.leftFoot[1]) : 0.85;
  const common = [y('leftLowerLeg', 0.5), y('spine', 1.0), shoulder, y('head', 1.55) + 0.18, shoulder + armLen];
  return {
    hand: [0, ...common],
    foot: [y('leftFoot', 0.08), ...common],
    armReach: rest.leftHand && rest.chest ? Math.abs(rest.leftHand[0] - rest.chest[0]) : 0.7,
    legReach: legLen + (rest.leftUpperLeg ? Math.abs(rest.leftUpperLeg[0]) : 0.09),
    chestY: y('chest', 1.2),
  };
}

function toStaveHeight(yv, marks) {
  // piecewise linear through the six lines' heights
  if (yv <= marks[0]) return 1;
  for (let i = 0; i < marks.length - 1; i++) {
    if (yv <= marks[i + 1]) return 1 + i + (yv - marks[i]) / (marks[i + 1] - marks[i]);
  }
  return Math.min(6.5, 6 + (yv - marks[5]) / (marks[5] - marks[4]));
}

function qrot(q, v) {
  const [x, y, z, w] = q;
  const ix = w * v[0] + y * v[2] - z * v[1];
  const iy = w * v[1] + z * v[0] - x * v[2];
  const iz = w * v[2] + x * v[1] - y * v[0];
  const iw = -x * v[0] - y * v[1] - z * v[2];
  return [ix * w + iw * -x + iy * -z - iz * -y, iy * w + iw * -y + iz * -x - ix * -z, iz * w + iw * -z + ix * -y - iy * -x];
}

/** The four extremities of one solved pose (pose JSON joints) as stave points. */
export function deriveSigns(joints, marks, rest) {
  const P = (n) => joints[n] && joints[n].p;
  const hips = joints.hips;
  if (!hips) return null;
  const f = qrot(hips.q || [0, 0, 0, 1], [0, 0, 1]);
  const n = Math.hypot(f[0], f[2]) || 1;
  const fwd = [f[0] / n, 0, f[2] / n];
  const left = [fwd[2], 0, -fwd[0]]; // up × forward
  const chest = P('chest') || hips.p;
  const dy = chest[1] - marks.chestY; // arms travel with the body
  const out = {};
  for (const e of EXTREMITIES) {
    const p = P(JOINT_OF[e]);
    if (!p) continue;
    const arm = e.endsWith('hand');
    const side = e.startsWith('right') ? -1 : 1;
    const c = arm ? chest : hips.p;
    const d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
    const lateral = side * (d[0] * left[0] + d[2] * left[2]);
    const forward = d[0] * fwd[0] + d[2] * fwd[2];
    const h = toStaveHeight(arm ? p[1] - dy : p[1], arm ? marks.hand : marks.foot);
    const w = Math.max(-1, Math.min(1, lateral / (arm ? marks.armReach : marks.legReach)));
    const thr = arm ? 0.15 : 0.07;
    const depth = forward > thr ? 'front' : forward < -thr ? 'behind' : 'level';
    out[e] = { h: Math.round(h * 10) / 10, w: Math.round(w * 100) / 100, depth };
  }
  return out;
}

/**
 * Joins the text's frames with the pose JSON's key poses: for every dancer, its key poses in
 * time order, each {time, bar, count, frame (the text's), signs (stave points; notated where
 * the text places the limb, derived from the pose otherwise)}.
 */
export function buildKeys(parsed, poses, hello) {
  const rest = restPositions(hello.skeleton.joints);
  const marks = landmarks(rest);
  const out = {};
  for (const d of hello.dancers) out[d.id] = [];
  const textFrames = {};
  for (const fr of parsed ? parsed.frames : []) (textFrames[fr.dancer] ||= []).push(fr);
  for (const d of hello.dancers) {
    const times = (hello.timeline.key_times && hello.timeline.key_times[d.id]) || [];
    const poseFrames = (poses && poses.frames ? poses.frames : []).filter((f) => f.key && f.dancers && f.dancers[d.id]);
    const tf = textFrames[d.id] || [];
    times.forEach((time, i) => {
      const pf = poseFrames.find((f) => Math.abs(f.time - time) < 1e-3) || poseFrames[i];
      const frame = tf.find((x) => pf && x.bar === pf.bar && Math.abs(x.count - pf.count) < 1e-6) || tf[i] || null;
      const derived = pf ? deriveSigns(pf.dancers[d.id].joints, marks, rest) : null;
      const signs = {};
      for (const e of EXTREMITIES) {
        const t = frame && frame.signs[e];
        if (t && t.notated) signs[e] = { ...t };
        else if (derived && derived[e]) signs[e] = { ...derived[e], derived: true, named: t ? t.named : null, line: t ? t.line : 0 };
      }
      out[d.id].push({
        time, index: i, bar: pf ? pf.bar : frame ? frame.bar : 0, count: pf ? pf.count : frame ? frame.count : 1,
        frame, signs, bends: frame ? frame.bends : {},
        warnings: pf ? pf.dancers[d.id].warnings || [] : [],
      });
    });
  }
  return out;
}

/** Index of the key pose in force at score time t (the last one reached), or -1 before any. */
export function keyAt(keys, t) {
  let k = -1;
  for (let i = 0; i < keys.length; i++) if (keys[i].time <= t + 1e-4) k = i;
  return k;
}
