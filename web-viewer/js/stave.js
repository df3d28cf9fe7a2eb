// A five-line Benesh stave in SVG: a few key-pose frames, the current one highlighted.
// Lines, from the bottom: 1 floor, 2 knee, 3 waist, 4 shoulder, 5 top of the head; 6 (full
// reach above the head) is one space above the top line. The stave is read from behind the
// dancer, so the dancer's right is on the right of each frame. Signs: level — a short
// horizontal stroke; in front — a dot; behind — a short vertical stroke. Hands are drawn in the
// hand colour, feet in the foot colour; bends (elbow, knee) as small crosses.

const NS = 'http://www.w3.org/2000/svg';
const el = (name, attrs = {}, text) => {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
};

function drawSign(g, x, y, depth, cls, size) {
  if (depth === 'front') {
    g.append(el('circle', { cx: x, cy: y, r: size * 0.34, class: `sign ${cls} dot` }));
  } else if (depth === 'behind') {
    g.append(el('line', { x1: x, y1: y - size * 0.55, x2: x, y2: y + size * 0.55, class: `sign ${cls} stroke` }));
  } else {
    g.append(el('line', { x1: x - size * 0.55, y1: y, x2: x + size * 0.55, y2: y, class: `sign ${cls} stroke` }));
  }
}

function drawBend(g, x, y, size) {
  const s = size * 0.32;
  g.append(el('path', { d: `M${x - s},${y - s}L${x + s},${y + s}M${x - s},${y + s}L${x + s},${y - s}`, class: 'sign bend stroke' }));
}

/**
 * Draws `keys[from..to]` of one dancer into `svg`, highlighting index `current`.
 * @param svg an <svg> element; its viewBox is set here
 */
export function drawStave(svg, keys, current, { space = 16, frameWidth = 92 } = {}) {
  while (svg.firstChild) svg.firstChild.remove();
  const n = keys.length;
  if (!n) {
    svg.setAttribute('viewBox', '0 0 300 140');
    svg.append(el('text', { x: 150, y: 70, class: 'stave-empty', 'text-anchor': 'middle' }, 'no key poses'));
    return;
  }
  // a window of frames around the current one
  const show = 3;
  let from = Math.max(0, (current < 0 ? 0 : current) - 1);
  if (from + show > n) from = Math.max(0, n - show);
  const to = Math.min(n, from + show);
  const top = space * 2.6; // room for the bar/count labels and height 6
  const bottom = top + space * 4;
  const width = (to - from) * frameWidth + space;
  const height = bottom + space * 1.4;
  svg.setAttribute('viewBox', `0 0 ${width} ${height}`);
  const yOf = (h) => bottom - (h - 1) * space;
  // highlight
  for (let i = from; i < to; i++) {
    const x0 = space / 2 + (i - from) * frameWidth;
    if (i === current) svg.append(el('rect', { x: x0 + 2, y: top - space * 2.4, width: frameWidth - 4, height: bottom - top + space * 3.6, rx: 8, class: 'frame-current' }));
  }
  // stave lines
  for (let l = 0; l < 5; l++) {
    svg.append(el('line', { x1: space / 2, x2: width - space / 2, y1: bottom - l * space, y2: bottom - l * space, class: 'stave-line' }));
  }
  let lastBar = from > 0 ? keys[from - 1].bar : null;
  for (let i = from; i < to; i++) {
    const k = keys[i];
    const x0 = space / 2 + (i - from) * frameWidth;
    const cx = x0 + frameWidth / 2;
    const half = frameWidth * 0.36;
    const g = el('g', { class: i === current ? 'frame is-current' : 'frame', 'data-key-index': i });
    if (k.bar !== lastBar && i > from) {
      svg.append(el('line', { x1: x0, x2: x0, y1: top, y2: bottom, class: 'bar-line' }));
    }
    lastBar = k.bar;
    g.append(el('text', { x: cx, y: top - space * 1.3, 'text-anchor': 'middle', class: 'frame-label' }, `${k.bar}·${fmtCount(k.count)}`));
    // the body's centre line, faint
    g.append(el('line', { x1: cx, x2: cx, y1: top, y2: bottom, class: 'frame-centre' }));
    for (const [name, s] of Object.entries(k.signs)) {
      if (!s) continue;
      const side = name.startsWith('right') ? 1 : -1;
      const cls = name.endsWith('hand') ? 'hand' : 'foot';
      drawSign(g, cx + side * s.w * half, yOf(s.h), s.depth, cls, space);
    }
    for (const [name, b] of Object.entries(k.bends || {})) {
      const side = name.startsWith('right') ? 1 : -1;
      drawBend(g, cx + side * b.w * half, yOf(b.h), space);
    }
    svg.append(g);
  }
  // the L/R reminder under the stave
  svg.append(el('text', { x: space, y: height - 4, class: 'stave-side' }, 'L'));
  svg.append(el('text', { x: width - space, y: height - 4, 'text-anchor': 'end', class: 'stave-side' }, 'R'));
}

function fmtCount(c) {
  const n = Math.floor(c + 1e-6);
  const f = c - n;
  if (f < 1e-6) return `${n}`;
  if (Math.abs(f - 0.5) < 1e-6) return `${n}&`;
  return c.toFixed(2).replace(/0+$/, '');
}
