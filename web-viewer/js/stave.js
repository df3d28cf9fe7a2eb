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
//
// layoutStave() is pure (tested in node); drawStave() renders a layout into an <svg>.
import { BENDS, EXTREMITIES, countLabel } from './notation.js';

export const STAVE = { space: 20, frameWidth: 92, margin: 18 };

/**
 * Geometry of `keys` on the stave: {width, height, lines: [y], barLines: [{x, bar}], frames:
 * [{index, x0, cx, width, label, signs: [{name, limb, depth, x, y, support}], bends: [{name, x, y}]}]}.
 */
export function layoutStave(keys, { space = STAVE.space, frameWidth = STAVE.frameWidth, margin = STAVE.margin } = {}) {
  const top = space * 2.9; // above: the bar numbers, the counts, and height 6
  const bottom = top + space * 4;
  const yOf = (h) => bottom - (h - 1) * space;
  const half = frameWidth * 0.36;
  const frames = [];
  const barLines = [];
  let x = margin;
  let lastBar = null;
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
    frames.push({ index: i, x0: x, cx, width: frameWidth, label: countLabel(k.count), bar: k.bar, signs, bends });
    x += frameWidth;
  });
  barLines.push({ x, bar: null }); // the closing double bar
  const lines = [0, 1, 2, 3, 4].map((l) => bottom - l * space);
  return { width: x + margin, height: bottom + space * 1.1, top, bottom, space, lines, barLines, frames };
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
    g.append(el('rect', { x: f.x0 + 2, y: top - space * 2.1, width: f.width - 4, height: bottom - top + space * 3.05, rx: 10, class: 'frame-hit' }));
    g.append(el('text', { x: f.cx, y: top - space * 1.35, 'text-anchor': 'middle', class: 'frame-label', 'font-size': (space * 0.8).toFixed(1) }, f.label));
    g.append(el('line', { x1: f.cx, x2: f.cx, y1: top, y2: bottom, class: 'frame-centre' }));
    for (const s of f.signs) drawSign(g, s, space);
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
    if (b.bar !== null) parts.push(el('text', { x: b.x + 3, y: top - space * 2.25, class: 'bar-label', 'font-size': (space * 0.65).toFixed(1) }, `bar ${b.bar}`));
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
