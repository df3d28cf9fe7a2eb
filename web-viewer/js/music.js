// The room's sound on this tablet: the score's recording (hello.music) played in step with the
// frames drawn, or, without a recording, a metronome on the counts.
//
// Target: the score time of the pose drawn now, from the room's clock rather than from the
// frames themselves (a frame that comes late would make the music stutter): the last states'
// `time + tempo × (t − at_us)` (modulo the loop, paused at the end) at the server time the
// jitter buffer draws now (js/playback.js: the clock offset and its delay), plus the frames'
// steady offset from it, learnt slowly from the frames drawn on time.
//
// Recording: downloaded once per ETag (fetch with If-None-Match revalidates; the bytes become a
// blob: URL) and played by an <audio> element with preservesPitch, so a tempo of 0.25–1.5 keeps
// the pitch (the browser's own time-stretching; web-viewer/README.md says why). Recording time
// = score time + music.offset (proto/README.md, hello.music). Every animation frame the element's position is compared with
// it: within kHardSeek the playback rate is nudged by at most kMaxNudge (kCatchUp for an error
// past kIntegrateBelow; inaudible as pitch, since it is kept) by a proportional-integral rule on the smoothed error (it decays over about
// kSettle seconds, and the integral takes up a steady rate difference between the audio
// output's clock and the room's); past kHardSeek (a seek, a tempo change) the element
// jumps (once: a seek in progress is not restarted unless the room jumped again), aiming ahead
// by the seek latency it has learnt from the error right after its previous seeks.
//
// Loop wrap-around: an element's seek is a transient (silent while it seeks, then off by tens
// of ms until the rule has caught up), so the wrap does not seek. A second player
// (js/music-voice.js), silent, is rolled kPreroll seconds of room time before the wrap: it seeks
// to where the loop's next pass would be then (before the loop's start, by the time left to the
// wrap) and plays, followed by the same rule against that time, so by the wrap it has settled
// where the loop's start will be. kSwapAhead before the wrap the two are set to cross-fade
// (kFade, on the audio clock) at the audio time the dancer wraps; when the room's time wraps the
// spare becomes the player heard and the other is paused once faded out. Where the recording
// has less than kMinPreroll before the loop's start, or the spare has not landed by the wrap, the
// wrap seeks.
//
// Metronome: every count (accented on 1, halves when `subdivide`) is scheduled on the
// AudioContext clock (click() in audio.js) kLookahead seconds ahead, from the mapping of the
// frames' score time to the audio output clock (getOutputTimestamp); a timer only decides
// when to schedule the next ones. A seek, wrap-around, pause or tempo change cancels the clicks
// not yet played and schedules again.
import { audioContext, click } from './audio.js';
import { Voice } from './music-voice.js';

const kHardSeek = 0.12; // s: a larger error jumps
const kMaxNudge = 0.05; // the playback rate is tempo × (1 ± this) at most
const kCatchUp = 0.1; // ... or this while catching up a larger error
const kSettle = 0.5; // s: a small error decays over about this long
const kIntegral = 2.0; // s: the integral term's time constant
const kSmooth = 0.15; // s: the error's smoothing (the element's clock is read in steps)
const kRateStep = 0.005; // the nudge's step
const kIntegrateBelow = 0.03; // s: larger errors (after a seek) are not integrated
const kRateEvery = 200; // ms between two rate changes
const kLookahead = 0.25; // s of audio clock scheduled ahead
const kJump = 0.03; // s: a change of the frames' time this far from the prediction is a jump
const kPreroll = 2.0; // s (room time) before a loop's wrap: the spare player rolls in
const kMinPreroll = 0.6; // s: a spare not started by then would not settle before the wrap
const kSwapAhead = 0.3; // s before the wrap: the cross-fade is scheduled
const kFade = 0.008; // s: the cross-fade's length (a cut would click)
const kSeekGrace = 500; // ms: a landed seek's clock may take this long to start
// Chromium's media pipeline plays a rate within about 0.1 % of 1 unstretched (its WSOLA
// time-stretcher is bypassed) and any other rate through WSOLA, whose output runs a few ms
// apart from the bypass's: every switch between the two moves the music by that much. So a
// rate is never put within kBypass of 1 (it goes to 1 ± kBypass by the sign of the nudge
// wanted): the element stays on one path at tempo 1 too, as it does at any other tempo.
const kBypass = 0.0025;

/** `rate`, moved out of the bypass band around 1 towards `sign` (>= 0: faster). */
function offBypass(rate, sign) {
  if (Math.abs(rate - 1) >= kBypass) return rate;
  return sign >= 0 ? 1 + kBypass : 1 - kBypass;
}

export class RoomSound {
  /** @param room js/room.js's Room (state, signals, hello) */
  constructor(room) {
    this.room = room;
    this.aloud = false; // the tablet plays sound at all (the room's setting or its own switch)
    this.blocked = false; // the browser refused to start sound before a touch (autoplay policy)
    this.onBlocked = null; // called when `blocked` becomes true
    this.metronome = false; // clicks when the score has no recording
    this.subdivide = false;
    this.voice = null; // the player heard (music-voice.js), of the loaded recording
    this.spare = null; // the player rolled ahead of a loop's wrap
    this.swap = null; // {when, wrapAt}: the cross-fade scheduled for the next wrap (audio time)
    this.retiring = null; // {until}: the spare is the former player, fading out until then
    this.etag = null;
    this.url = null; // its blob: URL
    this.cache = new Map(); // etag -> Blob, for the page's life (one download per recording)
    this.clicks = []; // [{s, when, osc}] scheduled, not yet all played
    this.scheduledUpTo = -Infinity; // score time up to which counts are scheduled
    this.predicted = null; // {at, t, tempo, playing}: the last target, to tell jumps
    // seeks of the player heard, nudges of its rate, wraps by the spare (swaps) and by a seek
    this.stats = { seeks: 0, seekWhy: {}, nudges: 0, swaps: 0, wrapSeeks: 0, lastError: 0 };
    this.states = []; // the room's last two states (the older one until the newer is drawn)
    this.integral = 0; // the heard player's error's integral, s·s (kept across seeks: the clocks' rate difference)
    this.seekLead = 0; // s of recording: a seek's latency, learnt (see #follow)
    this.frameBias = 0; // s: the frames' steady offset from the room clock (late ticks, say)
    room.signals.roomState.add((st) => {
      this.states.push(st);
      if (this.states.length > 2) this.states.shift();
    });
    // the rule runs on its own timer (the page may draw slowly), and after every drawn frame
    this.timer = setInterval(() => {
      if (this.room.hello) this.update();
      this.#scheduleClicks();
    }, 40);
  }

  close() {
    clearInterval(this.timer);
    this.#cancelClicks();
    this.#unload();
  }

  /** The <audio> element heard (of the loaded recording), or null. */
  get el() {
    return this.voice ? this.voice.el : null;
  }

  /** The page's AudioContext (audio.js), or null. */
  ctx() {
    return audioContext();
  }

  get music() {
    return this.room.hello ? this.room.hello.music || null : null;
  }

  setAloud(on) {
    this.aloud = on;
    if (on) audioContext(); // made (and resumed) in the user's gesture
    if (!on) {
      this.#pauseAll();
      this.#cancelClicks();
    }
    this.update();
  }

  /** In a touch's handler: starts the sound the browser refused before one. */
  unblock() {
    this.blocked = false;
    audioContext();
    if (this.aloud && this.el && this.el.paused) this.#play(this.el);
    this.update();
  }

  #play(el) {
    el.play().catch((e) => {
      if (e.name !== 'NotAllowedError' || this.blocked) return;
      this.blocked = true;
      if (this.onBlocked) this.onBlocked();
    });
  }

  setMetronome(on, subdivide = this.subdivide) {
    this.metronome = on;
    this.subdivide = subdivide;
    this.#cancelClicks();
    this.update();
  }

  /** The hello's (or a music message's) recording: load it unless this tablet has it. */
  async load() {
    const m = this.music;
    if (!m) {
      this.#unload();
      return;
    }
    if (m.etag === this.etag && this.el) return;
    let blob = this.cache.get(m.etag);
    if (!blob) {
      const r = await fetch(m.url, { headers: this.etag ? { 'if-none-match': this.etag } : {} });
      if (r.status === 304 && this.el) return;
      if (!r.ok) throw new Error(`${m.url}: ${r.status}`);
      blob = await r.blob();
      const etag = r.headers.get('etag') || m.etag;
      this.cache.set(etag, blob);
    }
    this.#unload();
    this.etag = m.etag;
    this.url = URL.createObjectURL(blob);
    const voice = new Voice(this.url);
    const spare = new Voice(this.url);
    spare.set(false);
    await Promise.all([voice.loaded(m.content_type), spare.loaded(m.content_type)]);
    this.voice = voice;
    this.spare = spare;
    this.room.debug.music = { etag: this.etag, loaded: true };
  }

  #unload() {
    for (const v of [this.voice, this.spare]) if (v) v.close();
    if (this.url) URL.revokeObjectURL(this.url);
    this.voice = this.spare = this.swap = this.retiring = null;
    this.url = null;
    this.etag = null;
  }

  /** Both players paused, the heard one heard again, no cross-fade pending. */
  #pauseAll() {
    if (!this.voice) return;
    this.#cancelSwap();
    this.retiring = null;
    this.spare.set(false);
    for (const v of [this.voice, this.spare]) if (!v.el.paused) v.el.pause();
  }

  #cancelSwap() {
    if (!this.swap) return;
    this.swap = null;
    this.voice.set(true);
    this.spare.set(false);
  }

  /** The score time drawn at performance time `now` (ms): {t, tempo, playing}. */
  target(now) {
    const buf = this.room.buffer;
    const st = this.room.state;
    if (buf.offset === null || !this.states.length || !this.room.hello) {
      return { t: st.scoreTime, tempo: (st.room && st.room.tempo) || 1, playing: !!st.samplePlaying };
    }
    const serverMs = performance.timeOrigin + now - buf.offset - buf.delayMs;
    const g = this.roomTimeAt(serverMs);
    if (g.playing) g.t += this.frameBias;
    return g;
  }

  /** Learns the frames' steady offset from the room clock (frames on time only). */
  #learnFrameBias(now) {
    const st = this.room.state;
    if (!st.samplePlaying || st.sampleStarvedMs > 0 || now - st.sampledAt > 100) return;
    const tempo = (st.room && st.room.tempo) || 1;
    const frames = st.scoreTime + ((now - st.sampledAt) / 1000) * tempo;
    const room = this.roomTimeAt(performance.timeOrigin + now - this.room.buffer.offset - this.room.buffer.delayMs);
    if (!room.playing) return;
    const d = frames - room.t;
    if (Math.abs(d) < kHardSeek) this.frameBias += (d - this.frameBias) * 0.05;
  }

  /** The room clock's score time at server time `ms` (proto/README.md, the state message). */
  roomTimeAt(ms) {
    const [older, newer] = this.states.length > 1 ? this.states : [null, this.states[0]];
    const s = older && ms < newer.at_us / 1000 ? older : newer;
    const tempo = s.tempo || 1;
    if (!s.playing) return { t: s.time, tempo, playing: false };
    let t = s.time + (tempo * (ms - s.at_us / 1000)) / 1000;
    const tl = this.room.hello.timeline;
    let loop = null;
    if (s.loop) {
      const a = tl.bars[s.loop.from_bar - 1], b = tl.bars[s.loop.to_bar - 1];
      const start = a.start, end = b.start + b.duration;
      if (end > start) loop = { start, end };
      if (t >= end && end > start) t = start + ((t - start) % (end - start));
    } else if (t >= tl.duration) {
      return { t: tl.duration, tempo, playing: false };
    }
    return { t, tempo, playing: true, loop };
  }

  /** The recording's position as score time now (for the tests and the readout). */
  position() {
    return this.el && this.music ? this.el.currentTime - this.music.offset : null;
  }

  /** Follows the target now (every 40 ms, and after each drawn frame). */
  update() {
    // the time of this reading of the element's clock, not the animation frame's start (a late
    // frame's timestamp would make the music look ahead by the lateness, and be held back)
    const now = performance.now();
    if (this.room.buffer.offset !== null && this.states.length) this.#learnFrameBias(now);
    const g = this.target(now);
    const p = this.predicted;
    const jumped = !p || p.playing !== g.playing || p.tempo !== g.tempo ||
      Math.abs(p.t + (g.playing ? ((now - p.at) / 1000) * g.tempo : 0) - g.t) > kJump;
    this.predicted = { at: now, ...g };
    if (jumped) this.#cancelClicks();
    if (!this.voice) return;
    if (this.aloud) this.voice.route(audioContext());
    // the loop's wrap the spare was rolled for: it is heard from the wrap on, no seek; another
    // jump (a seek, a tempo change, the room clock's estimate moving) keeps the cross-fade only
    // while the spare is still where the loop's next pass is
    const swapped = jumped && this.swap && this.#takeSwap(g);
    if (jumped && this.swap && !swapped && !this.#spareOnTime(g)) this.#cancelSwap();
    const was = p && g.loop ? p.t + ((now - p.at) / 1000) * g.tempo : NaN; // where the time would be
    const wrap = was >= g.loop?.end - 0.05 && was < g.loop?.end + 0.25 && g.t < g.loop.start + 0.25;
    if (jumped && !swapped && wrap) this.stats.wrapSeeks++; // a wrap the spare missed
    const played = this.#follow(this.voice, g.t + this.music.offset, g, jumped && !swapped, true);
    this.#roll(g, played, now);
  }

  /** The spare within kHardSeek of where the loop's next pass is at the room's `g`. */
  #spareOnTime(g) {
    if (!g.loop || !g.playing) return false;
    const rec = g.t - (g.loop.end - g.loop.start) + this.music.offset;
    return !this.spare.el.paused && Math.abs(this.spare.el.currentTime - rec) <= kHardSeek;
  }

  /** At a wrap with a cross-fade scheduled: the spare, if it is where the loop's start is now,
   * becomes the player heard (the fade is already scheduled on the audio clock). */
  #takeSwap(g) {
    const sp = this.spare;
    const rec = g.t + this.music.offset;
    if (sp.el.paused || sp.el.seeking || Math.abs(sp.el.currentTime - rec) > kHardSeek) return false;
    if (!this.voice.ctx) {
      // no Web Audio: the players switch now
      this.voice.set(false);
      sp.set(true);
    }
    this.retiring = { until: this.swap.when + kFade + 0.1 };
    this.swap = null;
    [this.voice, this.spare] = [this.spare, this.voice];
    this.stats.swaps++;
    this.stats.swapError = sp.el.currentTime - rec; // the spare's error when it is taken
    this.stats.seekAt = performance.now(); // the music jumped (the bench's "after a jump")
    return true;
  }

  /** The spare player before a loop's wrap (see the top of the file). */
  #roll(g, played, now) {
    const sp = this.spare;
    if (this.retiring) {
      // the former player, fading out: paused once the fade has been heard
      const ctx = this.voice.ctx;
      const t = ctx ? ctx.currentTime : Infinity;
      if (t < this.retiring.until) return;
      this.retiring = null;
      if (!sp.el.paused) sp.el.pause();
      sp.set(false);
    }
    const ahead = g.loop ? (g.loop.end - g.t) / g.tempo : Infinity; // s of room time to the wrap
    const len = g.loop ? g.loop.end - g.loop.start : 0;
    const rec = g.t - len + this.music.offset; // the loop's next pass, on the recording
    const roll = played && g.loop && ahead <= kPreroll && rec >= 0 && (!sp.el.paused || ahead >= kMinPreroll);
    if (!roll) {
      if (this.swap) this.#cancelSwap();
      if (!sp.el.paused) sp.el.pause();
      return;
    }
    sp.route(this.voice.ctx);
    if (sp.heard && !this.swap) sp.set(false);
    // by its error only (a jump of the room's time that leaves the spare close is caught up)
    this.#follow(sp, rec, g, false, false);
    if (this.swap || ahead > kSwapAhead || sp.el.paused || sp.el.seeking || sp.afterSeek) return;
    // the cross-fade at the audio time the dancer wraps: room time `ahead` from now, mapped to
    // the audio output's clock as the metronome's clicks are
    const ctx = this.voice.ctx;
    if (!ctx) {
      this.swap = { when: 0 }; // switched when the wrap is seen (#takeSwap)
      return;
    }
    const ts = ctx.getOutputTimestamp();
    const when = ts.contextTime + (now + ahead * 1000 - ts.performanceTime) / 1000 - kFade / 2;
    this.swap = { when };
    this.voice.fade(false, when, kFade);
    sp.fade(true, when, kFade);
  }

  /** The following rule for the player `v` towards recording time `rec` at the room's `g`
   * (tempo, playing); `main`: the player heard (its error is integrated and reported). Returns
   * whether it plays. */
  #follow(v, rec, g, jumped, main) {
    const el = v.el;
    const inside = rec >= 0 && rec < (el.duration || Infinity);
    if (!this.aloud || !g.playing || !inside) {
      if (!el.paused) el.pause();
      if (main && inside && Math.abs(el.currentTime - rec) > 0.005 && !el.seeking) el.currentTime = rec;
      return false;
    }
    const err = el.currentTime - rec; // > 0: the music is ahead of the dancer
    if (main) this.stats.lastError = err;
    if (v.afterSeek && !el.seeking && !el.paused && el.currentTime > v.seekedTo + 0.02) {
      // the first reading once a seek has landed and plays teaches the lead, however far off
      // it is (a lead learnt on a stalled seek would otherwise make every later seek overshoot
      // past kHardSeek and seek again, never reaching a reading to learn from)
      v.afterSeek = false;
      this.seekLead = Math.max(0, Math.min(0.4, this.seekLead - err));
      this.stats.seekLead = this.seekLead;
    }
    if (el.paused || jumped || Math.abs(err) > kHardSeek) {
      // a seek that has landed but whose clock has not started yet (the media pipeline restarts
      // after a seek, slowly on a loaded machine) is given kSeekGrace before seeking again:
      // seeking it at once restarts the pipeline again, and again
      const starting = v.afterSeek && !el.paused && performance.now() - v.seekAt < kSeekGrace;
      if ((!el.seeking && !starting) || jumped) {
        // aim where the target will be when the seek is done: its lead is learnt from the error
        // the element shows just after a seek
        el.currentTime = rec + this.seekLead;
        v.seekedTo = el.currentTime;
        v.seekAt = performance.now();
        v.afterSeek = true;
        if (main) {
          const why = el.paused ? 'paused' : jumped ? 'jumped' : 'error';
          this.stats.seekWhy[why] = (this.stats.seekWhy[why] || 0) + 1;
          this.stats.seeks++;
          this.stats.seekAt = performance.now();
        }
      }
      const start = -Math.max(-kMaxNudge, Math.min(kMaxNudge, this.integral / kIntegral));
      el.playbackRate = offBypass(g.tempo * (1 + start), start);
      v.smoothed = null;
      v.lastFollow = 0;
      if (el.paused && !this.blocked) this.#play(el);
      return true;
    }
    const now = performance.now();
    const dt = v.lastFollow ? Math.min(0.25, (now - v.lastFollow) / 1000) : 0;
    v.lastFollow = now;
    v.smoothed = v.smoothed === null ? err : v.smoothed + (err - v.smoothed) * Math.min(1, dt / kSmooth);
    const want = -(v.smoothed / kSettle + this.integral / kIntegral);
    // catching up after a seek (an error past kIntegrateBelow) may push harder
    const limit = Math.abs(v.smoothed) > kIntegrateBelow ? kCatchUp : kMaxNudge;
    const nudge = Math.max(-limit, Math.min(limit, want));
    // the integral takes up steady small errors only: no wind-up while saturated or catching up
    if (main && nudge === want && Math.abs(v.smoothed) < kIntegrateBelow) this.integral += v.smoothed * dt;
    // a rate change is not free (the time-stretcher restarts): in steps of kRateStep, at most
    // every kRateEvery
    const rate = offBypass(g.tempo * (1 + Math.round(nudge / kRateStep) * kRateStep), want);
    if (Math.abs(rate - el.playbackRate) > 1e-9 && now - v.rateAt >= kRateEvery) {
      el.playbackRate = rate;
      v.rateAt = now;
      if (main) this.stats.nudges++;
    }
    return true;
  }

  #cancelClicks() {
    const ctx = this.clicks.length ? audioContext() : null;
    for (const c of this.clicks) if (!ctx || c.when > ctx.currentTime) c.osc.stop();
    this.clicks = [];
    this.scheduledUpTo = -Infinity;
  }

  /** The counts (and halves) of the timeline in score time [from, to). */
  #counts(from, to) {
    const out = [];
    for (const b of this.room.hello.timeline.bars) {
      if (b.start + b.duration <= from) continue;
      if (b.start >= to) break;
      const step = b.duration / b.counts / (this.subdivide ? 2 : 1);
      const n = b.counts * (this.subdivide ? 2 : 1);
      for (let i = 0; i < n; i++) {
        const s = b.start + i * step;
        if (s >= from && s < to) out.push({ s, accent: i === 0, half: this.subdivide && i % 2 === 1 });
      }
    }
    return out;
  }

  #scheduleClicks() {
    if (!this.aloud || !this.metronome || this.music || !this.room.hello) return;
    const g = this.predicted;
    if (!g || !g.playing) return;
    const ctx = audioContext();
    if (ctx && ctx.state === 'suspended' && !this.blocked) {
      // not started in a touch: the browser holds it until one (unblock)
      this.blocked = true;
      if (this.onBlocked) this.onBlocked();
    }
    if (!ctx || ctx.state !== 'running') return;
    if (this.blocked) this.blocked = false;
    const now = performance.now();
    const ts = ctx.getOutputTimestamp();
    const g2 = this.target(now);
    // score time s is drawn at performance time now + (s - g2.t) / tempo; the audio output
    // clock shows contextTime at performanceTime
    const whenOf = (s) => ts.contextTime + (now + ((s - g2.t) / g2.tempo) * 1000 - ts.performanceTime) / 1000;
    const from = Math.max(g2.t, this.scheduledUpTo);
    const to = g2.t + kLookahead * g2.tempo;
    if (to <= from) return;
    for (const c of this.#counts(from, to)) {
      const when = whenOf(c.s);
      if (when < ctx.currentTime) continue;
      this.clicks.push({ s: c.s, when, osc: click(ctx, c.accent, when, c.half ? 0.12 : 0.3) });
    }
    this.scheduledUpTo = to;
    this.clicks = this.clicks.filter((c) => c.when > ctx.currentTime - 1);
    this.room.debug.clicks ||= [];
    const log = this.room.debug.clicks;
    for (const c of this.clicks) if (!c.logged) {
      c.logged = true;
      log.push({ s: c.s, when: c.when });
    }
    if (log.length > 512) log.splice(0, log.length - 512);
  }
}
