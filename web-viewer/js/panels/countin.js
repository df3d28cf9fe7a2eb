// The count-in: a bar of the current meter at the current tempo, shown large with a click, then
// `play`. Local to the conductor's tablet (the protocol has no count-in).
//
// Timing: every beat and the final `play` are placed on one clock from the start
// (performance.now(), and the audio clock for the clicks), never one timer after another, so a
// slow page (a throttled CPU, a software-GL frame that takes 200 ms) delays a beat's number by
// at most that frame and never stretches the bar.
import { control } from '../connection.js';
import { locate } from '../timeline.js';
import { audioContext, click } from '../audio.js';
import { $ } from './dom.js';

export function createCountIn(room) {
  let timer = 0;
  let run = null;
  // the audio clock is made on the page's first touch, so that the first beat is not late
  document.addEventListener('pointerdown', () => audioContext(), { once: true, signal: room.aborted.signal });

  const show = (n) => {
    const el = $('count-in');
    if (!n) {
      el.hidden = true;
      return;
    }
    el.textContent = String(n);
    el.hidden = false;
    el.classList.remove('pulse');
    void el.offsetWidth;
    el.classList.add('pulse');
  };

  const tick = () => {
    timer = 0;
    if (!run) return;
    const elapsed = performance.now() - run.start;
    const beat = Math.floor(elapsed / run.beatMs) + 1;
    if (beat > run.counts) {
      const r = run;
      run = null;
      show(0);
      room.debug.countIn = { start: r.start, end: performance.now(), beats: r.counts, beatMs: r.beatMs, draws: room.debug.draws - r.draws };
      room.send(control.play());
      room.signals.countIn.dispatch(0);
      return;
    }
    if (beat !== run.shown) {
      run.shown = beat;
      show(beat);
      room.signals.countIn.dispatch(beat);
    }
    const next = run.start + Math.min(beat, run.counts) * run.beatMs;
    timer = setTimeout(tick, Math.max(0, next - performance.now()));
  };

  return {
    get active() {
      return !!run;
    },
    start() {
      const bars = room.hello.timeline.bars;
      const b = locate(bars, room.state.scoreTime).barInfo || { duration: 1, counts: 4 };
      const beatMs = ((b.duration / b.counts) * 1000) / (room.state.room.tempo || 1);
      // the audio clock first (making it can take a while): the bar starts when it is ready
      const audio = audioContext();
      run = { start: performance.now(), beatMs, counts: b.counts, shown: 0, clicks: [], draws: room.debug.draws };
      tick(); // beat 1 now; then its click and the others', on the audio clock from the same start
      if (audio) {
        const t0 = audio.currentTime - (performance.now() - run.start) / 1000;
        for (let n = 0; n < b.counts; n++) run.clicks.push(click(audio, n === 0, Math.max(audio.currentTime, t0 + (n * beatMs) / 1000)));
      }
    },
    cancel() {
      clearTimeout(timer);
      timer = 0;
      if (!run) return;
      for (const o of run.clicks) o.stop();
      run = null;
      show(0);
      room.signals.countIn.dispatch(0);
    },
  };
}
