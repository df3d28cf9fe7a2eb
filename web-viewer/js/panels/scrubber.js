// The scrubber: bars, counts and key poses along the score; the loop range; the play head; the
// conductor drags it to seek (throttled while dragging, exact on release).
import { control } from '../connection.js';
import { locate, sayCount } from '../timeline.js';
import { $ } from './dom.js';

const PAD = 12; // px at each end of the track
const NS = 'http://www.w3.org/2000/svg';

export function mountScrubber(room) {
  const el = $('scrubber');
  const sig = room.listen;
  const duration = () => (room.hello && room.hello.timeline.duration) || 1;
  const xOf = (t, w) => PAD + (Math.min(Math.max(t, 0), duration()) / duration()) * (w - 2 * PAD);
  const timeAt = (x) => {
    const r = el.getBoundingClientRect();
    return Math.min(1, Math.max(0, (x - r.left - PAD) / (r.width - 2 * PAD))) * duration();
  };

  const drawLoop = () => {
    const box = $('scrub-loop');
    const s = room.state.room;
    if (!room.hello || !s) return;
    const bars = room.hello.timeline.bars;
    const r = s.loop ? { from: s.loop.from_bar, to: s.loop.to_bar } : null;
    if (!r) {
      box.hidden = true;
      return;
    }
    const a = bars.find((b) => b.bar === r.from);
    const z = bars.find((b) => b.bar === r.to);
    if (!a || !z) return;
    const w = el.clientWidth;
    box.style.left = `${xOf(a.start, w)}px`;
    box.style.width = `${xOf(z.start + z.duration, w) - xOf(a.start, w)}px`;
    box.hidden = false;
  };

  const draw = () => {
    if (!room.hello) return;
    const svg = $('scrub-marks');
    const w = el.clientWidth;
    const h = el.clientHeight;
    if (!w || !h) return;
    svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
    const parts = [];
    const mk = (name, attrs, text) => {
      const e = document.createElementNS(NS, name);
      for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
      if (text !== undefined) e.textContent = text;
      parts.push(e);
    };
    mk('rect', { x: PAD, y: h * 0.42, width: w - 2 * PAD, height: h * 0.16, rx: 3, class: 'scrub-track' });
    const bars = room.hello.timeline.bars;
    const labelEvery = Math.max(1, Math.ceil(bars.length / ((w - 2 * PAD) / 34)));
    bars.forEach((b, i) => {
      const bx = xOf(b.start, w);
      mk('line', { x1: bx, x2: bx, y1: h * 0.18, y2: h * 0.82, class: 'scrub-bar' });
      for (let c = 2; c <= b.counts; c++) {
        const cx = xOf(b.start + ((c - 1) * b.duration) / b.counts, w);
        if (cx < w - PAD) mk('line', { x1: cx, x2: cx, y1: h * 0.36, y2: h * 0.64, class: 'scrub-count' });
      }
      if (i % labelEvery === 0 && bx < w - 20) mk('text', { x: bx + 4, y: h * 0.3, class: 'scrub-label' }, String(b.bar));
    });
    for (const k of room.state.keyTimes) {
      const kx = xOf(k, w);
      const s = 5;
      const y = h * 0.72;
      mk('path', { d: `M${kx},${y - s}L${kx + s},${y}L${kx},${y + s}L${kx - s},${y}Z`, class: 'scrub-key' });
    }
    svg.replaceChildren(...parts);
    drawLoop();
    head(room.state.shownTime);
  };

  const head = (t) => {
    if (!room.hello) return;
    $('scrub-head').style.transform = `translateX(${xOf(t, el.clientWidth)}px)`;
    const here = locate(room.hello.timeline.bars, t);
    el.setAttribute('aria-valuenow', t.toFixed(2));
    el.setAttribute('aria-valuetext', `bar ${here.bar}, count ${sayCount(here.count)}`);
  };

  room.signals.hello.add((h) => {
    el.setAttribute('aria-disabled', String(!room.conductor));
    el.setAttribute('aria-valuemax', String(h.timeline.duration));
    draw();
  });
  room.signals.roomState.add(drawLoop);
  room.signals.time.add(head);
  new ResizeObserver(draw).observe(el);

  // dragging
  let last = 0;
  let timer = 0;
  let dragTime = null;
  const seek = (t, final) => {
    dragTime = t;
    room.setDragging(t);
    const now = performance.now();
    clearTimeout(timer);
    if (final || now - last > 120) {
      last = now;
      room.seekTime(t);
    } else {
      timer = setTimeout(() => seek(dragTime, true), 120);
    }
  };
  el.addEventListener('pointerdown', (e) => {
    if (!room.conductor || !room.hello) return;
    el.setPointerCapture(e.pointerId);
    if (room.state.room && room.state.room.playing) room.send(control.pause());
    seek(timeAt(e.clientX), true);
  }, sig);
  el.addEventListener('pointermove', (e) => {
    if (dragTime === null || !el.hasPointerCapture(e.pointerId)) return;
    seek(timeAt(e.clientX), false);
  }, sig);
  const end = (e) => {
    if (dragTime === null) return;
    seek(timeAt(e.clientX), true);
    setTimeout(() => {
      dragTime = null;
      room.setDragging(null);
    }, 250);
  };
  el.addEventListener('pointerup', end, sig);
  el.addEventListener('pointercancel', end, sig);
  el.addEventListener('keydown', (e) => {
    if (e.key === 'PageUp' || e.key === 'PageDown') {
      room.step('bar', e.key === 'PageDown' ? 1 : -1);
      e.preventDefault();
    }
  }, sig);
}
