// The "now" readout: bar and count large enough to read across the studio, the time and the
// frame. Its cells have fixed widths (style.css): nothing around them moves while it changes.
import { formatTime, locate, sayCount } from '../timeline.js';
import { $ } from './dom.js';

export function mountReadout(room) {
  let said = null;
  room.signals.time.add((t) => {
    if (!room.hello) return;
    const here = locate(room.hello.timeline.bars, t);
    const text = `${here.bar}|${sayCount(here.count)}`;
    if (text !== said) {
      said = text;
      $('now-bar').textContent = String(here.bar);
      // "3 and": the count large, the "and" small beside it (the cell's width is fixed)
      const [n, and] = sayCount(here.count).split(' ');
      const num = document.createElement('span');
      num.textContent = n;
      const parts = [num];
      if (and) {
        const a = document.createElement('span');
        a.className = 'and';
        a.textContent = ` ${and}`;
        parts.push(a);
      }
      $('now-count').replaceChildren(...parts);
    }
    const nt = $('now-time');
    const txt = formatTime(t);
    if (nt.textContent !== txt) nt.textContent = txt;
    nt.dataset.time = t.toFixed(3);
  });
  room.signals.sample.add((s) => {
    $('now-frame').textContent = String(s.frameIndex);
  });
}
