// The sound switches: Sound (this tablet plays the room's music aloud, or a metronome when the
// score has no recording), ½ (the metronome's half counts, shown while it plays) and, in the
// Share dialog, which tablets play aloud by default (the room's `music_aloud`: the conductor's
// only, every tablet, none; proto/README.md; only the conductor changes it). Every tablet has
// Sound, viewers too.
//
// Who plays: a tablet follows the room's setting until its Sound switch is pressed in this
// room; from then its own choice wins in this room (kept in sessionStorage, so a reload keeps
// it; a new room starts from the room's setting again). A change of the room's setting applies
// to the tablets that have not chosen. The half counts are this tablet's, remembered in
// localStorage. The recording is loaded when the hello (or a `music` message) names one
// (js/music.js).
import { $, on } from './dom.js';

const KEY = 'arabesque.sound';

/** Whether a tablet of `role` plays aloud under the room's setting `aloud`. */
export function aloudByDefault(aloud, role) {
  if (aloud === 'all') return true;
  if (aloud === 'none') return false;
  return role === 'conductor'; // 'conductor', and a server that does not send the setting
}

export function mountMusic(room) {
  const sound = room.sound;
  const ownKey = `${KEY}.${room.id}`;
  const saved = (() => {
    try {
      return JSON.parse(localStorage.getItem(KEY) || '{}');
    } catch {
      return {};
    }
  })();
  const own = () => {
    const v = sessionStorage.getItem(ownKey);
    return v === 'true' ? true : v === 'false' ? false : null;
  };
  const setting = () => (room.state.room && room.state.room.music_aloud) || 'conductor';
  const follow = () => {
    if (!room.hello) return;
    const mine = own();
    const want = mine ?? aloudByDefault(setting(), room.hello.role);
    if (want !== sound.aloud) sound.setAloud(want);
    room.debug.aloud = { on: want, own: mine, room: setting() };
  };
  const show = () => {
    const toggle = $('sound-toggle');
    toggle.setAttribute('aria-pressed', String(sound.aloud));
    toggle.classList.toggle('is-blocked', sound.aloud && sound.blocked);
    $('subdivide-toggle').setAttribute('aria-pressed', String(sound.subdivide));
    const hasMusic = !!sound.music;
    $('subdivide-toggle').hidden = hasMusic || !sound.aloud;
    const what = hasMusic ? 'the room\'s music' : 'a metronome (the score has no music)';
    const why = own() === null ? 'the room\'s setting' : 'this tablet\'s choice';
    toggle.title = sound.aloud && sound.blocked
      ? 'Tap anywhere to let this tablet play sound (the browser waits for a touch)'
      : `${sound.aloud ? 'Plays' : 'Does not play'} ${what} (${why}); press to change on this tablet`;
    const select = $('aloud-select');
    select.value = setting();
    select.disabled = !room.conductor;
  };
  sound.metronome = true;
  sound.subdivide = !!saved.subdivide;
  on(room, 'sound-toggle', 'click', () => {
    sessionStorage.setItem(ownKey, String(!sound.aloud));
    follow();
    show();
  });
  on(room, 'subdivide-toggle', 'click', () => {
    sound.setMetronome(sound.metronome, !sound.subdivide);
    localStorage.setItem(KEY, JSON.stringify({ subdivide: sound.subdivide }));
    show();
  });
  on(room, 'aloud-select', 'change', (e) => {
    room.send({ type: 'music_aloud', tablets: e.target.value });
  });
  // a browser lets a page start sound only after a touch: the first one anywhere starts it
  for (const type of ['pointerdown', 'keydown']) {
    document.addEventListener(type, () => {
      if (sound.blocked) sound.unblock();
      show();
    }, { ...room.listen, capture: true });
  }
  room.signals.hello.add(() => {
    follow();
    show();
  });
  room.signals.roomState.add(() => {
    follow();
    show();
  });
  room.signals.music.add(() => {
    show();
    sound.load().then(show, (e) => room.toast(`music: ${e.message}`));
  });
  sound.onBlocked = show;
  show();
}
