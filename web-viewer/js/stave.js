// The key poses on a five-line Benesh stave, in SVG, the whole score in one strip.
//
// The stave is read from behind the dancer (the dancer's right on the right of each frame).
// Lines, from the bottom: floor, knee, waist, shoulder, top of the head; height 6 (full reach
// above the head) is a space above the top line. At each extremity's place a sign: level — a
// short horizontal stroke; in front — a dot; behind — a short vertical stroke; hands in the hand
// colour, feet in the foot colour; a supporting foot has a small arc under it (weight on it), a
// hand on the body (hip, shoulder) a ring round its sign;
// bends (elbow, knee) are small crosses at the bend's place. Bar lines cross the stave; each
// frame's count is written above it, each bar's number above its bar line.
// Above the stave, in a band of their own (clear of a hand at height 6), the head and the body
// when they are not square: the head a ring on a short neck, the body a narrow upright block,
// each leaning to the side it is tilted to (read from behind: the dancer's left on the left),
// with a small arrowhead on the side it is turned to, filled when bent forward (in front), a
// vertical stroke through it when arched back (behind). Below the stave, at the first key pose
// and wherever the dancer travels or turns to face another way, a small plan of the stage seen
// from behind (the audience along its top edge, the dancer's left on the left): a dot where the
// dancer stands, a line from the previous place when it travelled, a tick the way it faces.
//
// layoutStave() is pure (tested in node); drawStave() renders a layout into an <svg>.
import { BENDS, EXTREMITIES, countLabel } from './notation.js';

// `rows`: the layout's height in spaces (the panel sizes the space to its box with it).
export const STAVE = { space: 20, frameWidth: 92, margin: 18, rows: 10.25 };

// A head or body amount below this (fraction of the joint's range) draws nothing.
const CENTRE_MIN = 0.02;
// Screen directions (x right, y down) of the stage directions on the plan read from behind.
const R = Math.SQRT1_2;
const FACING = {
  front: [0, -1], 'front-right': [R, -R], right: [1, 0], 'back-right': [R, R],
  back: [0, 1], 'back-left': [-R, R], left: [-1, 0], 'front-left': [-R, -R],
};

/** A head or body sign's look, or null when it is square. */
function centreSign(c, x, y) {
  if (!c) return null;
  const tilt = Math.abs(c.tilt) >= CENTRE_MIN ? c.tilt : 0;
  const turn = Math.abs(c.turn) >= CENTRE_MIN ? c.turn : 0;
  const bend = Math.abs(c.bend) >= CENTRE_MIN ? c.bend : 0;
  if (!tilt && !turn && !bend) return null;
  return {
    x, y,
    lean: -Math.max(-1, Math.min(1, tilt)) * 40, // degrees, + to the right (tilt + is left)
    turn: turn > 0 ? 'left' : turn < 0 ? 'right' : null,
    bend: bend > 0 ? 'front' : bend < 0 ? 'behind' : null,
  };
}

/** The stage's extent (metres, half width across and half depth) the plans are drawn to. */
function planExtent(keys) {
  let hx = 2, hz = 1.5;
  for (const k of keys) {
    if (!k.location) continue;
    hx = Math.max(hx, Math.abs(k.location.x) + 0.5);
    hz = Math.max(hz, Math.abs(k.location.z) + 0.5);
  }
  return { hx, hz };
}

/**
 * Geometry of `keys` on the stave: {width, height, lines: [y], barLines: [{x, bar}], frames:
 * [{index, x0, cx, width, label, signs: [{name, limb, depth, x, y, support}], bends: [{name, x, y}],
 * head, body: {x, y, lean, turn, bend} | null, place: {box, x, y, from, facing} | null}]}.
 */
export function layoutStave(keys, { space = STAVE.space, frameWidth = STAVE.frameWidth, margin = STAVE.margin } = {}) {
  const top = space * 4.1; // above: the bar numbers, the counts, the head and body, height 6
  const bottom = top + space * 4;
  const yOf = (h) => bottom - (h - 1) * space;
  const half = frameWidth * 0.36;
  const centreY = top - space * 1.9;
  const extent = planExtent(keys);
  const planH = space * 1.2;
  const planW = Math.min(frameWidth * 0.8, planH * (extent.hx / extent.hz));
  const planY = bottom + space * 0.8;
  const frames = [];
  const barLines = [];
  let x = margin;
  let lastBar = null;
  let lastPlace = null;
  keys.forEach((k, i) => {
    if (k.bar !== lastBar) {
      barLines.push({ x, bar: k.bar });
      lastBar = k.bar;
      x += space * 0.4;
    }
    const cx = x + frameWidth / 2;
    const signs = [];
    for (const name of EXTREMITIES) {
      const s = k.signs[name];
      if (!s) continue;
      const side = name.startsWith('right') ? 1 : -1;
      signs.push({
        name, limb: name.endsWith('hand') ? 'hand' : 'foot', depth: s.depth,
        x: cx + side * s.width * half, y: yOf(s.height), support: !!s.support,
        touches: s.contact === 'on-hip' || s.contact === 'on-shoulder', // a hand on the body
      });
    }
    const bends = [];
    for (const name of BENDS) {
      const b = k.bends && k.bends[name];
      if (!b) continue;
      const side = name.startsWith('right') ? 1 : -1;
      bends.push({ name, x: cx + side * b.width * half, y: yOf(b.height) });
    }
    const head = centreSign(k.head, cx - frameWidth * 0.17, centreY);
    const body = centreSign(k.body, cx + frameWidth * 0.17, centreY);
    let place = null;
    const loc = k.location;
    if (loc) {
      const moved = !lastPlace || Math.abs(loc.x - lastPlace.x) > 0.01 || Math.abs(loc.z - lastPlace.z) > 0.01;
      if (moved || loc.facing !== lastPlace.facing) {
        const box = { x: cx - planW / 2, y: planY, w: planW, h: planH };
        const px = (m) => cx - (m / extent.hx) * (planW / 2) * 0.9; // +X, the dancer's left: left
        const py = (m) => planY + planH / 2 - (m / extent.hz) * (planH / 2) * 0.9; // audience up
        place = {
          box, x: px(loc.x), y: py(loc.z), facing: FACING[loc.facing] || FACING.front,
          from: lastPlace && moved ? { x: px(lastPlace.x), y: py(lastPlace.z) } : null,
        };
      }
      lastPlace = loc;
    }
    frames.push({ index: i, x0: x, cx, width: frameWidth, label: countLabel(k.count), bar: k.bar, signs, bends, head, body, place });
    x += frameWidth;
  });
  barLines.push({ x, bar: null }); // the closing double bar
  const lines = [0, 1, 2, 3, 4].map((l) => bottom - l * space);
  return { width: x + margin, height: top + space * (STAVE.rows - 4.1), top, bottom, space, lines, barLines, frames };
}

const NS = 'http://www.w3.org/2000/svg';
const el = (name, attrs = {}, text) => {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
};

function drawSign(g, s, size) {
  const cls = `sign ${s.limb}`;
  if (s.depth === 'front') g.append(el('circle', { cx: s.x, cy: s.y, r: size * 0.26, class: `${cls} dot` }));
  else if (s.depth === 'behind') g.append(el('line', { x1: s.x, y1: s.y - size * 0.42, x2: s.x, y2: s.y + size * 0.42, class: `${cls} stroke` }));
  else g.append(el('line', { x1: s.x - size * 0.42, y1: s.y, x2: s.x + size * 0.42, y2: s.y, class: `${cls} stroke` }));
  if (s.touches) g.append(el('circle', { cx: s.x, cy: s.y, r: size * 0.5, class: 'sign contact' }));
  if (s.support) {
    const r = size * 0.34;
    g.append(el('path', { d: `M${s.x - r},${s.y + size * 0.3}Q${s.x},${s.y + size * 0.62} ${s.x + r},${s.y + size * 0.3}`, class: 'sign support' }));
  }
}

// The head (a ring on a neck) or the body (an upright block), leaning about its foot.
function drawCentre(g, c, kind, size) {
  const foot = c.y + size * 0.45;
  const s = el('g', { class: `centre ${kind}`, transform: `rotate(${c.lean.toFixed(1)} ${c.x} ${foot})` });
  const fill = c.bend === 'front' ? 'filled' : 'open';
  let top;
  if (kind === 'head') {
    const r = size * 0.3;
    const cy = c.y - size * 0.08;
    s.append(el('line', { x1: c.x, y1: foot, x2: c.x, y2: cy + r, class: 'centre-neck' }));
    s.append(el('circle', { cx: c.x, cy, r, class: `centre-shape ${fill}` }));
    top = cy - r;
  } else {
    const w = size * 0.4, h = size * 0.9;
    s.append(el('rect', { x: c.x - w / 2, y: foot - h, width: w, height: h, rx: size * 0.08, class: `centre-shape ${fill}` }));
    top = foot - h;
  }
  if (c.bend === 'behind') s.append(el('line', { x1: c.x, y1: top - size * 0.12, x2: c.x, y2: foot - size * 0.05, class: 'centre-back' }));
  if (c.turn) {
    const d = c.turn === 'right' ? 1 : -1;
    const ax = c.x + d * size * 0.4, ay = top + size * 0.25, a = size * 0.2;
    s.append(el('path', { d: `M${ax},${ay - a}L${ax + d * a * 1.2},${ay}L${ax},${ay + a}Z`, class: 'centre-turn' }));
  }
  g.append(s);
}

// The plan of the stage, seen from behind: where the dancer stands, from where, facing where.
function drawPlace(g, p, size) {
  const { box } = p;
  g.append(el('rect', { x: box.x, y: box.y, width: box.w, height: box.h, rx: size * 0.1, class: 'plan' }));
  g.append(el('line', { x1: box.x, y1: box.y, x2: box.x + box.w, y2: box.y, class: 'plan-front' }));
  if (p.from) g.append(el('line', { x1: p.from.x, y1: p.from.y, x2: p.x, y2: p.y, class: 'travel' }));
  if (p.from) g.append(el('circle', { cx: p.from.x, cy: p.from.y, r: size * 0.09, class: 'travel-from' }));
  const t = size * 0.42;
  g.append(el('line', { x1: p.x, y1: p.y, x2: p.x + p.facing[0] * t, y2: p.y + p.facing[1] * t, class: 'facing' }));
  g.append(el('circle', { cx: p.x, cy: p.y, r: size * 0.16, class: 'place' }));
}

/** Renders `layout` into `svg` (replacing its content); frames carry data-key-index. */
export function drawStave(svg, layout) {
  const { width, height, top, bottom, space } = layout;
  svg.setAttribute('viewBox', `0 0 ${width} ${height}`);
  svg.setAttribute('width', String(width));
  svg.setAttribute('height', String(height));
  const parts = [];
  if (!layout.frames.length) {
    parts.push(el('text', { x: width / 2, y: height / 2, class: 'stave-empty', 'text-anchor': 'middle' }, 'no key poses'));
    svg.replaceChildren(...parts);
    return;
  }
  for (const f of layout.frames) {
    const g = el('g', { class: 'frame', 'data-key-index': f.index });
    g.append(el('rect', { x: f.x0 + 2, y: top - space * 3.35, width: f.width - 4, height: height - top + space * 3.3, rx: 10, class: 'frame-hit' }));
    g.append(el('text', { x: f.cx, y: top - space * 2.6, 'text-anchor': 'middle', class: 'frame-label', 'font-size': (space * 0.8).toFixed(1) }, f.label));
    g.append(el('line', { x1: f.cx, x2: f.cx, y1: top, y2: bottom, class: 'frame-centre' }));
    for (const s of f.signs) drawSign(g, s, space);
    if (f.head) drawCentre(g, f.head, 'head', space);
    if (f.body) drawCentre(g, f.body, 'body', space);
    if (f.place) drawPlace(g, f.place, space);
    for (const b of f.bends) {
      const r = space * 0.24;
      g.append(el('path', { d: `M${b.x - r},${b.y - r}L${b.x + r},${b.y + r}M${b.x - r},${b.y + r}L${b.x + r},${b.y - r}`, class: 'sign bend' }));
    }
    parts.push(g);
  }
  for (const y of layout.lines) parts.push(el('line', { x1: layout.frames[0].x0 - space * 0.4, x2: width - STAVE.margin, y1: y, y2: y, class: 'stave-line' }));
  layout.barLines.forEach((b, i) => {
    const last = i === layout.barLines.length - 1;
    parts.push(el('line', { x1: b.x, x2: b.x, y1: top, y2: bottom, class: last ? 'bar-line end' : 'bar-line' }));
    if (b.bar !== null) parts.push(el('text', { x: b.x + 3, y: top - space * 3.45, class: 'bar-label', 'font-size': (space * 0.65).toFixed(1) }, `bar ${b.bar}`));
  });
  svg.replaceChildren(...parts);
}

/** Marks frame `index` current (and no other). */
export function highlightFrame(svg, index) {
  for (const g of svg.querySelectorAll('.frame.is-current')) g.classList.remove('is-current');
  const g = svg.querySelector(`.frame[data-key-index="${index}"]`);
  if (g) g.classList.add('is-current');
  return g;
}
