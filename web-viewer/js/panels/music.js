// The sound switches: Sound (this tablet plays the room's music aloud, or a metronome when the
// score has no recording) and ½ (the metronome's half counts, shown while it plays). Every
// tablet has them, viewers too; the choice is this tablet's, remembered for the next visit.
// The recording is loaded when the hello (or a `music` message) names one (js/music.js).
import { $, on } from './dom.js';

const KEY = 'arabesque.sound';

export function mountMusic(room) {
  const sound = room.sound;
  const saved = (() => {
    try {
      return JSON.parse(localStorage.getItem(KEY) || '{}');
    } catch {
      return {};
    }
  })();
  const save = () => localStorage.setItem(KEY, JSON.stringify({ aloud: sound.aloud, subdivide: sound.subdivide }));
  const show = () => {
    $('sound-toggle').setAttribute('aria-pressed', String(sound.aloud));
    $('subdivide-toggle').setAttribute('aria-pressed', String(sound.subdivide));
    const hasMusic = !!sound.music;
    $('subdivide-toggle').hidden = hasMusic || !sound.aloud;
    $('sound-toggle').title = hasMusic ? 'Play the room\'s music on this tablet' : 'Play a metronome on this tablet (the score has no music)';
  };
  // without a recording, Sound plays the metronome
  sound.metronome = true;
  sound.subdivide = !!saved.subdivide;
  sound.aloud = !!saved.aloud;
  on(room, 'sound-toggle', 'click', () => {
    sound.setAloud(!sound.aloud);
    save();
    show();
  });
  on(room, 'subdivide-toggle', 'click', () => {
    sound.setMetronome(sound.metronome, !sound.subdivide);
    save();
    show();
  });
  room.signals.music.add(() => {
    show();
    sound.load().then(show, (e) => room.toast(`music: ${e.message}`));
  });
  show();
}
