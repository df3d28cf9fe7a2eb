// Looping bars: the toggle and the range's two steppers ("Loop bars 2 to 4"); the range shows
// on the scrubber. Changing the range of a running loop sends the new one.
import { control } from '../connection.js';
import { stepRange } from '../loop-range.js';
import { $, on } from './dom.js';

export function mountLoop(room) {
  const show = () => {
    const r = room.state.loopRange;
    $('loop-from').textContent = r.from;
    $('loop-to').textContent = r.to;
    const loop = room.state.room && room.state.room.loop;
    $('loop-toggle').setAttribute('aria-pressed', String(!!loop));
  };
  on(room, 'loop-toggle', 'click', () => {
    const s = room.state.room;
    const r = room.state.loopRange;
    if (s && s.loop) room.send(control.loopOff());
    else room.send(control.loop(r.from, Math.max(r.from, r.to)));
  });
  for (const b of document.querySelectorAll('[data-step]')) {
    b.addEventListener('click', () => {
      if (!room.hello) return;
      const bars = room.hello.timeline.bars;
      room.state.loopRange = stepRange(room.state.loopRange, b.dataset.step, Number(b.dataset.dir), bars[0].bar, bars[bars.length - 1].bar);
      show();
      const s = room.state.room;
      if (s && s.loop) room.send(control.loop(room.state.loopRange.from, room.state.loopRange.to));
    }, room.listen);
  }
  room.signals.roomState.add((s) => {
    const bars = room.hello ? room.hello.timeline.bars : [];
    const r = room.state.loopRange;
    if (!s.loop && bars.length && r.to < r.from) r.to = r.from;
    show();
  });
}
