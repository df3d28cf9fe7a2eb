// The transport's buttons: previous/next key pose, back/forward a count, play/pause, count-in.
// Only the conductor's are enabled; a viewer sees the room's state on the same controls.
import { $, on } from './dom.js';

export function mountTransport(room) {
  on(room, 'play', 'click', () => room.togglePlay());
  on(room, 'step-back', 'click', () => room.step('count', -1));
  on(room, 'step-fwd', 'click', () => room.step('count', 1));
  on(room, 'prev-key', 'click', () => room.step('key', -1));
  on(room, 'next-key', 'click', () => room.step('key', 1));
  on(room, 'countin-toggle', 'click', () => {
    room.state.countIn = !room.state.countIn;
    $('countin-toggle').setAttribute('aria-pressed', String(room.state.countIn));
  });
  room.signals.hello.add(() => {
    for (const el of document.querySelectorAll('.transport button, .transport input, .effort input, .effort button, #scrubber')) {
      // this tablet's own switches (js/panels/music.js), a viewer's too
      if (['countin-toggle', 'effort-open', 'sound-toggle', 'subdivide-toggle'].includes(el.id)) continue;
      if ('disabled' in el) el.disabled = !room.conductor;
    }
  });
  const showPlaying = () => {
    const s = room.state.room;
    if (!s) return;
    const counting = room.countIn.active;
    const play = $('play');
    const playing = s.playing || counting;
    play.setAttribute('aria-label', playing ? 'Pause' : 'Play');
    play.classList.toggle('is-playing', playing);
    $('play-word').textContent = counting ? 'Stop' : s.playing ? 'Pause' : 'Play';
    document.body.dataset.playing = String(s.playing);
  };
  room.signals.roomState.add(showPlaying);
  room.signals.countIn.add(showPlaying);
}
