// The room page's state and its signals (as the three.js editor keeps its `signals`): panels
// read `room.state`, change it only through the room's methods, and learn of changes by
// subscribing to a signal. No panel calls another panel.
//
// Signals and what they carry:
//   hello(hello)            a (re)connection's hello: score, timeline, dancers, role
//   roomState(state)        the room's state message (playing, time, tempo, loop, effort)
//   sample(sample)          the pose drawn now changed (FrameBuffer sample)
//   time(t)                 the score time shown changed (the sample's, or the scrubber's drag)
//   notation(doc)           the key poses' notation arrived (GET /api/scores/{id}/notation)
//   dancer(id)              the dancer whose notation is shown
//   countIn(beat)           a count-in beat (1..counts), 0 when it ends or is cancelled
//   view({preset, mirror})  the camera preset or mirror mode changed
//   drawn()                 the stage was drawn (labels follow the dancers)
//   connection({status, detail})
//   music(music)            the room's recording changed (hello.music, or a music message)

export class Signal {
  #listeners = [];

  /** Subscribes; returns the function that unsubscribes. */
  add(fn) {
    this.#listeners.push(fn);
    return () => this.remove(fn);
  }

  remove(fn) {
    const i = this.#listeners.indexOf(fn);
    if (i >= 0) this.#listeners.splice(i, 1);
  }

  dispatch(...args) {
    for (const fn of [...this.#listeners]) fn(...args);
  }

  get size() {
    return this.#listeners.length;
  }
}

export const SIGNALS = ['hello', 'roomState', 'sample', 'drawn', 'time', 'notation', 'dancer', 'countIn', 'view', 'connection', 'music'];

export function createSignals() {
  return Object.fromEntries(SIGNALS.map((n) => [n, new Signal()]));
}

/** The page's state of one room (what the signals announce). */
export function createState() {
  return {
    hello: null,
    room: null, // the room's last state message
    scoreTime: 0, // the score time of the pose drawn
    sampledAt: 0, // performance.now() when it was sampled
    samplePlaying: false, // the drawn frame's playing flag
    sampleStarvedMs: 0, // how long past the newest frame it was sampled (0: on time)
    shownTime: 0, // what the readouts show: scoreTime, or the scrubber's drag
    dragging: null, // {time} while the scrubber is dragged
    keyTimes: [], // every dancer's key times, merged
    notation: null, // arabesque.notation/1
    dancer: null, // the dancer id whose notation is shown
    countIn: true, // count a bar in before playing
    countingIn: false,
    loopRange: { from: 1, to: 1 },
    effort: { weight: null, time: null, space: null },
    preset: 'audience',
    mirror: false,
  };
}
