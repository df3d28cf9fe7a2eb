// One player of the room's recording (js/music.js has two: the one heard and a spare rolled
// ahead of a loop's wrap-around): an <audio> element with preservesPitch (the browser's own
// time-stretching keeps the pitch at any playback rate), routed through a GainNode of the
// page's AudioContext once there is one, so that two players cross-fade at an exact time of the
// audio clock (GainNode automation is sample-accurate; the element's own volume changes when
// the media thread gets to it). Without Web Audio the element's `muted` stands in for the gain,
// switched at once. It also holds the following rule's state for its element (js/music.js).
export class Voice {
  /** @param url the recording's blob: URL */
  constructor(url) {
    const el = new Audio();
    el.preload = 'auto';
    el.preservesPitch = true;
    el.src = url;
    this.el = el;
    this.ctx = null;
    this.gain = null; // its GainNode once routed
    this.heard = true; // the level asked for (1 or 0)
    // the following rule's state (js/music.js, #follow)
    this.smoothed = null;
    this.lastFollow = 0;
    this.afterSeek = false;
    this.seekedTo = 0;
    this.seekAt = 0; // performance.now() of its last seek
    this.rateAt = 0;
  }

  /** Resolves when the element can play through; rejects with `what` when it cannot play it. */
  loaded(what) {
    return new Promise((resolve, reject) => {
      this.el.addEventListener('canplaythrough', resolve, { once: true });
      this.el.addEventListener('error', () => reject(new Error(`cannot play ${what}`)), { once: true });
    });
  }

  /** Routes the element through a gain of `ctx` (once; before its first play, since routing a
   * playing element restarts its output). A null ctx leaves it playing directly. */
  route(ctx) {
    if (this.gain || !ctx) return;
    const source = ctx.createMediaElementSource(this.el);
    this.gain = ctx.createGain();
    this.gain.gain.value = this.heard ? 1 : 0;
    source.connect(this.gain).connect(ctx.destination);
    this.ctx = ctx;
    this.el.muted = false;
  }

  /** Heard (true) or silent from now on, cancelling a fade not yet done. */
  set(heard) {
    this.heard = heard;
    if (this.gain) {
      const g = this.gain.gain;
      g.cancelScheduledValues(0);
      g.setValueAtTime(heard ? 1 : 0, this.ctx.currentTime);
    } else {
      this.el.muted = !heard;
    }
  }

  /** Fades in (heard) or out linearly over [when, when + length] of the audio clock; without
   * Web Audio, switches at once. */
  fade(heard, when, length) {
    this.heard = heard;
    if (!this.gain) {
      this.el.muted = !heard;
      return;
    }
    const g = this.gain.gain;
    const at = Math.max(when, this.ctx.currentTime);
    g.cancelScheduledValues(0);
    g.setValueAtTime(heard ? 0 : 1, at);
    g.linearRampToValueAtTime(heard ? 1 : 0, at + length);
  }

  close() {
    this.el.pause();
    if (this.gain) this.gain.disconnect();
    this.el.removeAttribute('src');
    this.el.load();
  }
}
