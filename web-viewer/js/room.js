// One room on the page: the connection, the jitter buffer, the studio and the panels, around
// the room's state and signals (bus.js). The room owns what several panels act through (send,
// seek, step, play with a count-in); each panel owns its part of the page.
import { RoomConnection, control } from './connection.js';
import { FrameBuffer } from './playback.js';
import { allKeyTimes, stepBar, stepCount, stepKey, timeOf } from './timeline.js';
import { createSignals, createState } from './bus.js';
import { createCountIn } from './panels/countin.js';
import { mountHeader } from './panels/header.js';
import { mountTransport } from './panels/transport.js';
import { mountThrottles } from './panels/throttles.js';
import { mountLoop } from './panels/loop.js';
import { mountScrubber } from './panels/scrubber.js';
import { mountKeyboard } from './panels/keyboard.js';
import { mountReadout } from './panels/readout.js';
import { mountNotation } from './panels/notation.js';
import { mountView } from './panels/view.js';
import { mountMusic } from './panels/music.js';
import { RoomSound } from './music.js';

export class Room {
  /**
   * @param {string} id the room id
   * @param {'conductor'|'viewer'} role what the page asks for (the hello's role is what it gets)
   * @param {{token, studio, avatar, toast, onBack, debug}} env
   */
  constructor(id, role, env) {
    this.id = id;
    this.env = env;
    this.debug = env.debug;
    this.toast = env.toast;
    this.studio = env.studio;
    this.state = createState();
    this.signals = createSignals();
    this.aborted = new AbortController();
    this.listen = { signal: this.aborted.signal }; // DOM listeners end with the room
    this.conn = new RoomConnection(id, { role, token: env.token });
    this.buffer = new FrameBuffer();
    this.studio.setPreset('audience', false);
    this.countIn = createCountIn(this);
    this.sound = new RoomSound(this);
    for (const mount of [mountHeader, mountTransport, mountThrottles, mountLoop, mountScrubber, mountKeyboard,
      mountReadout, mountNotation, mountView, mountMusic]) mount(this);
    this.conn.addEventListener('status', (e) => this.signals.connection.dispatch(e.detail));
    this.conn.addEventListener('hello', (e) => this.#onHello(e.detail));
    this.conn.addEventListener('state', (e) => this.#onState(e.detail));
    this.conn.addEventListener('music', (e) => {
      if (!this.state.hello) return;
      this.state.hello = { ...this.state.hello, music: e.detail };
      this.signals.music.dispatch(e.detail);
    });
    this.conn.addEventListener('frame', (e) => {
      this.debug.frames++;
      this.buffer.push(e.detail, performance.now());
    });
    this.conn.addEventListener('servererror', (e) => {
      const m = e.detail;
      if (m.error === 'rate_limited') return; // the next change carries the latest value
      this.toast(m.message || m.error);
    });
    this.signals.connection.dispatch({ status: 'connecting', detail: '' });
    this.conn.open();
    this.running = true;
    const frame = (now) => {
      if (!this.running) return;
      this.#render(now);
      requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
  }

  close() {
    this.running = false;
    this.countIn.cancel();
    this.sound.close();
    this.aborted.abort();
    this.conn.close();
  }

  get hello() {
    return this.state.hello;
  }

  get conductor() {
    return !!this.state.hello && this.state.hello.role === 'conductor';
  }

  // ---- what the panels act through -----------------------------------------------------

  /** Sends a control message as the conductor; a viewer sends nothing. */
  send(message) {
    if (!this.conductor) return Promise.resolve(null);
    return this.conn.send(message).catch((e) => {
      if (e.reply && e.reply.error === 'rate_limited') return null;
      if (e.message !== 'disconnected' && e.message !== 'not connected') this.toast(e.message);
      return null;
    });
  }

  seekTime(t) {
    const d = this.hello.timeline.duration;
    return this.send(control.seek({ time: Math.min(Math.max(0, t), d) }));
  }

  togglePlay() {
    const s = this.state.room;
    if (!this.conductor || !s) return null;
    if (this.countIn.active) return this.countIn.cancel();
    if (s.playing) return this.send(control.pause());
    if (this.state.countIn) return this.countIn.start();
    return this.send(control.play());
  }

  /** Steps by 'count', 'bar' or 'key' (dir ±1), pausing first. */
  async step(kind, dir) {
    if (!this.conductor || !this.hello) return;
    const bars = this.hello.timeline.bars;
    const wasPlaying = this.state.room.playing;
    if (wasPlaying) await this.send(control.pause());
    // paused, the room's state is the truth (frames showing a seek may still be on their way)
    const t = wasPlaying ? this.state.scoreTime : this.state.room.time;
    if (kind === 'key') {
      const k = stepKey(this.state.keyTimes, t, dir);
      if (k !== null) this.seekTime(k);
      else if (dir < 0) this.seekTime(0);
      return;
    }
    const to = kind === 'bar' ? stepBar(bars, t, dir) : stepCount(bars, t, dir);
    if (to) {
      const time = timeOf(bars, to.bar, to.count);
      if (time <= this.hello.timeline.duration + 1e-9) this.send(control.seek(to));
      else this.seekTime(this.hello.timeline.duration);
    }
  }

  /** The scrubber's drag (null when it ends): the readouts show it instead of the pose's time. */
  setDragging(time) {
    this.state.dragging = time === null ? null : { time };
    this.#showTime();
  }

  showDancer(id) {
    this.state.dancer = id;
    this.signals.dancer.dispatch(id);
  }

  setView({ preset = this.state.preset, mirror = this.state.mirror }) {
    if (preset !== this.state.preset) this.studio.setPreset(preset);
    if (mirror !== this.state.mirror) this.studio.setMirror(mirror);
    this.state.preset = preset;
    this.state.mirror = mirror;
    this.signals.view.dispatch({ preset, mirror });
  }

  // ---- from the connection ----------------------------------------------------------------

  async #onHello(h) {
    const prev = this.state.hello;
    const first = !prev || prev.score.id !== h.score.id || prev.score.revision !== h.score.revision;
    this.state.hello = h;
    this.buffer.reset();
    this.buffer.setTickRate(h.tick_rate || 60);
    this.state.keyTimes = allKeyTimes(h.timeline.key_times);
    if (first) this.state.dancer = h.dancers[0] ? h.dancers[0].id : null;
    this.signals.hello.dispatch(h);
    this.signals.music.dispatch(h.music || null);
    this.#onState(h.state);
    if (first) {
      const avatar = this.env.avatar || h.avatar_url || null;
      try {
        await this.studio.setDancers(h, avatar);
      } catch (e) {
        console.warn('avatar failed to load, drawing the mannequin:', e);
        await this.studio.setDancers(h, null);
      }
      this.#loadNotation(h).catch((e) => console.warn('notation:', e));
    }
    this.debug.ready = true;
    this.debug.role = h.role;
  }

  async #loadNotation(h) {
    const url = `/api/scores/${encodeURIComponent(h.score.id)}/notation?revision=${h.score.revision}`;
    const r = await fetch(url, this.listen);
    if (!r.ok) throw new Error(`${url}: ${r.status}`);
    this.state.notation = await r.json();
    this.studio.setPieceVolume(this.state.notation.dancers.map((d) => d.volume));
    this.signals.notation.dispatch(this.state.notation);
    this.debug.notation = true;
  }

  #onState(s) {
    if (!s) return;
    this.state.room = s;
    if (s.loop) this.state.loopRange = { from: s.loop.from_bar, to: s.loop.to_bar };
    this.signals.roomState.dispatch(s);
  }

  // ---- the frame loop ---------------------------------------------------------------------

  #showTime() {
    const t = this.state.dragging ? this.state.dragging.time : this.state.scoreTime;
    if (t === this.state.shownTime && this.shownOnce) return;
    this.shownOnce = true;
    this.state.shownTime = t;
    this.signals.time.dispatch(t);
  }

  #render(now) {
    const s = this.buffer.sample(now);
    if (s) {
      const changed = this.studio.applySample(s);
      this.state.scoreTime = s.scoreTime;
      this.state.sampledAt = now;
      this.state.samplePlaying = s.playing;
      this.state.sampleStarvedMs = s.starvedMs;
      this.debug.sample = { frameIndex: s.frameIndex, scoreTime: s.scoreTime, playing: s.playing };
      if (changed) this.signals.sample.dispatch(s);
      this.#showTime();
    }
    if (s) this.sound.update();
    const drew = this.studio.render(now);
    if (drew) {
      this.debug.draws = (this.debug.draws || 0) + 1;
      this.signals.drawn.dispatch();
    }
    this.debug.renders++;
  }
}
