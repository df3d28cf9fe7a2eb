// Arabesque rehearsal viewer: the start screen (scores, rooms, submitting a score) and the room
// (the dancers, the notation, the transport). Plain ES modules, no build step.
//
// URL: /?room=ID&role=conductor|viewer[&token=T][&avatar=URL]
//   role   what the page asks the server for (the hello's role is what it gets)
//   token  the service's access token, when it runs with one (also kept for this tab)
//   avatar an avatar GLB to use instead of the hello's avatar_url (for trying avatars out)
import { RoomConnection, control } from './js/connection.js';
import { FrameBuffer } from './js/playback.js';
import { Studio } from './js/scene.js';
import { locate, timeOf, sayCount, stepCount, stepBar, allKeyTimes, stepKey, formatTime } from './js/timeline.js';
import { parseFrames, buildKeys, keyAt } from './js/notation.js';
import { drawStave } from './js/stave.js';
import { initStart } from './js/start.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const token = params.get('token') || sessionStorage.getItem('arabesque.token') || '';
if (params.get('token')) sessionStorage.setItem('arabesque.token', params.get('token'));

// Exposed for the end-to-end tests and for curious people at the console.
const debug = (window.__arabesque = { frames: 0, renders: 0, ready: false, sample: null, errors: [] });

let room = null; // the current room view

function toast(text, ms = 3500) {
  const t = $('toast');
  t.textContent = text;
  t.hidden = false;
  clearTimeout(toast.timer);
  toast.timer = setTimeout(() => (t.hidden = true), ms);
}

export function authHeaders() {
  return token ? { authorization: `Bearer ${token}` } : {};
}

function showStart() {
  if (room) room.close();
  room = null;
  $('room').hidden = true;
  $('start').hidden = false;
  document.title = 'Arabesque — rehearsal';
  initStart({ openRoom, authHeaders, toast });
}

function openRoom(id, role) {
  const u = new URL(location.href);
  u.search = '';
  u.searchParams.set('room', id);
  u.searchParams.set('role', role);
  if (params.get('avatar')) u.searchParams.set('avatar', params.get('avatar'));
  history.pushState({}, '', u);
  showRoom(id, role);
}

function showRoom(id, role) {
  $('start').hidden = true;
  $('room').hidden = false;
  if (room) room.close();
  room = new RoomView(id, role);
}

window.addEventListener('popstate', () => route());

function route() {
  const p = new URLSearchParams(location.search);
  const id = p.get('room');
  if (id) showRoom(id, p.get('role') === 'conductor' ? 'conductor' : 'viewer');
  else showStart();
}

class RoomView {
  constructor(id, role) {
    this.id = id;
    this.conn = new RoomConnection(id, { role, token });
    this.buffer = new FrameBuffer();
    this.hello = null;
    this.state = null;
    this.keys = {}; // dancer id -> key poses (notation)
    this.keyTimes = [];
    this.notationDancer = null;
    this.lastKeyShown = null;
    this.scoreTime = 0;
    this.dragging = null;
    this.countIn = true;
    this.countInTimer = 0;
    this.effort = { weight: null, time: null, space: null };
    this.loopRange = { from: 1, to: 1 };
    this.aborted = new AbortController();
    debug.room = this;
    if (!RoomView.studio) RoomView.studio = new Studio($('canvas-host'));
    this.studio = RoomView.studio;
    this.studio.setPreset('audience', false);
    this.#wire();
    this.#setConn('connecting');
    $('room-id').textContent = `Room ${id}`;
    this.conn.addEventListener('status', (e) => this.#setConn(e.detail.status, e.detail.detail));
    this.conn.addEventListener('hello', (e) => this.#onHello(e.detail));
    this.conn.addEventListener('state', (e) => this.#onState(e.detail));
    this.conn.addEventListener('frame', (e) => {
      debug.frames++;
      this.buffer.push(e.detail, performance.now());
    });
    this.conn.addEventListener('servererror', (e) => {
      const m = e.detail;
      if (m.error === 'rate_limited') return; // the next change carries the latest value
      toast(m.message || m.error);
    });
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
    clearTimeout(this.countInTimer);
    $('count-in').hidden = true;
    this.aborted.abort();
    this.conn.close();
  }

  get conductor() {
    return this.hello && this.hello.role === 'conductor';
  }

  // ---- connection ------------------------------------------------------------------------

  #setConn(status, detail = '') {
    const b = $('conn-badge');
    b.dataset.status = status;
    b.textContent = { connecting: 'Connecting…', connected: 'Connected', reconnecting: 'Reconnecting…', closed: 'Disconnected' }[status] || status;
    b.title = detail || '';
    const msg = $('stage-msg');
    if (status === 'closed' && detail) {
      msg.textContent = detail;
      msg.hidden = false;
    } else if (status === 'reconnecting') {
      msg.textContent = 'Connection lost — reconnecting…';
      msg.hidden = false;
    } else {
      msg.hidden = true;
    }
    document.body.dataset.conn = status;
  }

  async #onHello(h) {
    const first = !this.hello || this.hello.score.id !== h.score.id || this.hello.score.revision !== h.score.revision;
    this.hello = h;
    this.buffer.reset();
    this.buffer.setTickRate(h.tick_rate || 60);
    document.title = `${h.score.title} — Arabesque`;
    $('score-title').textContent = h.score.title;
    const badge = $('role-badge');
    badge.dataset.role = h.role;
    badge.textContent = h.role === 'conductor' ? 'Conductor' : 'Viewer';
    badge.title = h.role === 'conductor' ? 'Your controls drive every tablet in this room' : 'Following the conductor; the controls show the room’s state';
    document.body.dataset.role = h.role;
    for (const el of document.querySelectorAll('.transport button, .transport input, .effort input, .effort button, #scrubber')) {
      if (el.id === 'countin-toggle' || el.id === 'effort-open') continue;
      if ('disabled' in el) el.disabled = !this.conductor;
    }
    $('scrubber').setAttribute('aria-disabled', String(!this.conductor));
    $('scrubber').setAttribute('aria-valuemax', String(h.timeline.duration));
    this.keyTimes = allKeyTimes(h.timeline.key_times);
    this.#drawScrubber();
    this.#onState(h.state);
    if (first) {
      const avatar = params.get('avatar') || h.avatar_url || null;
      try {
        await this.studio.setDancers(h, avatar);
      } catch (e) {
        console.warn('avatar failed to load, drawing the mannequin:', e);
        await this.studio.setDancers(h, null);
      }
      this.labels = h.dancers.map((d, i) => {
        const s = document.createElement('span');
        s.className = `name-label c${i % 8}`;
        s.textContent = d.name;
        s.hidden = true;
        return s;
      });
      $('name-labels').replaceChildren(...(h.dancers.length > 1 ? this.labels : []));
      this.#buildDancerTabs();
      this.#loadNotation(h).catch((e) => console.warn('notation:', e));
    }
    debug.ready = true;
    debug.role = h.role;
  }

  async #loadNotation(h) {
    const q = `?revision=${h.score.revision}`;
    const base = `/api/scores/${encodeURIComponent(h.score.id)}`;
    const [score, poses] = await Promise.all([
      fetch(base + q, { signal: this.aborted.signal }).then((r) => (r.ok ? r.json() : null)),
      fetch(`${base}/poses${q}`, { signal: this.aborted.signal }).then((r) => (r.ok ? r.json() : null)),
    ]);
    const parsed = score && typeof score.text === 'string' ? parseFrames(score.text) : null;
    this.keys = buildKeys(parsed, poses, h);
    this.lastKeyShown = null;
    debug.notation = true;
  }

  #buildDancerTabs() {
    const tabs = $('dancer-tabs');
    const ds = this.hello.dancers;
    this.notationDancer = ds[0] ? ds[0].id : null;
    tabs.hidden = ds.length < 2;
    tabs.replaceChildren(...ds.map((d, i) => {
      const b = document.createElement('button');
      b.className = `tab c${i % 8}`;
      b.role = 'tab';
      b.textContent = d.name;
      b.setAttribute('aria-selected', String(i === 0));
      b.addEventListener('click', () => {
        this.notationDancer = d.id;
        for (const x of tabs.children) x.setAttribute('aria-selected', String(x === b));
        this.lastKeyShown = null;
      });
      return b;
    }));
  }

  #onState(s) {
    if (!s) return;
    this.state = s;
    const play = $('play');
    play.setAttribute('aria-label', s.playing ? 'Pause' : 'Play');
    play.classList.toggle('is-playing', s.playing);
    if (!this.tempoDragging) {
      $('tempo').value = String(Math.round(s.tempo * 100));
      $('tempo-out').textContent = `${Math.round(s.tempo * 100)}%`;
    }
    const bars = this.hello ? this.hello.timeline.bars : [];
    const lt = $('loop-toggle');
    lt.setAttribute('aria-pressed', String(!!s.loop));
    if (s.loop) this.loopRange = { from: s.loop.from_bar, to: s.loop.to_bar };
    else if (bars.length && this.loopRange.to < this.loopRange.from) this.loopRange.to = this.loopRange.from;
    $('loop-from').textContent = this.loopRange.from;
    $('loop-to').textContent = this.loopRange.to;
    this.#drawLoop();
    if (!this.effortDragging) {
      this.effort = { ...s.effort };
      for (const input of document.querySelectorAll('[data-effort]')) {
        const k = input.dataset.effort;
        const v = s.effort[k];
        input.value = String(v ?? 0);
        input.classList.toggle('is-score', v === null);
        document.querySelector(`output[data-for="${k}"]`).textContent = v === null ? 'score' : v.toFixed(2);
      }
      const set = ['weight', 'time', 'space'].filter((k) => s.effort[k] !== null);
      $('effort-summary').textContent = set.length
        ? set.map((k) => `${k} ${s.effort[k] > 0 ? '+' : ''}${s.effort[k].toFixed(2)}`).join(' · ')
        : "score's own";
    }
    document.body.dataset.playing = String(s.playing);
  }

  // ---- controls --------------------------------------------------------------------------

  send(message) {
    if (!this.conductor) return Promise.resolve(null);
    return this.conn.send(message).catch((e) => {
      if (e.reply && e.reply.error === 'rate_limited') return null;
      if (e.message !== 'disconnected' && e.message !== 'not connected') toast(e.message);
      return null;
    });
  }

  togglePlay() {
    if (!this.conductor || !this.state) return;
    if (this.countInTimer) return this.#cancelCountIn();
    if (this.state.playing) return this.send(control.pause());
    if (this.countIn) return this.#startCountIn();
    return this.send(control.play());
  }

  #startCountIn() {
    const bars = this.hello.timeline.bars;
    const here = locate(bars, this.scoreTime);
    const b = here.barInfo || { duration: 1, counts: 4 };
    const beatMs = ((b.duration / b.counts) * 1000) / (this.state.tempo || 1);
    const el = $('count-in');
    let n = 0;
    const audio = this.#audio();
    const tick = () => {
      n++;
      if (n > b.counts) {
        el.hidden = true;
        this.countInTimer = 0;
        this.send(control.play());
        return;
      }
      el.textContent = String(n);
      el.hidden = false;
      el.classList.remove('pulse');
      void el.offsetWidth;
      el.classList.add('pulse');
      if (audio) click(audio, n === 1);
      this.countInTimer = setTimeout(tick, beatMs);
    };
    tick();
  }

  #cancelCountIn() {
    clearTimeout(this.countInTimer);
    this.countInTimer = 0;
    $('count-in').hidden = true;
  }

  #audio() {
    try {
      RoomView.audio ||= new AudioContext();
      if (RoomView.audio.state === 'suspended') RoomView.audio.resume();
      return RoomView.audio;
    } catch {
      return null;
    }
  }

  seekTime(t) {
    const d = this.hello.timeline.duration;
    return this.send(control.seek({ time: Math.min(Math.max(0, t), d) }));
  }

  async step(kind, dir) {
    if (!this.conductor || !this.hello) return;
    const bars = this.hello.timeline.bars;
    if (this.state.playing) await this.send(control.pause());
    // paused, the room's state is the truth (frames showing a seek may still be on their way)
    const t = this.state.playing ? this.scoreTime : this.state.time;
    if (kind === 'key') {
      const k = stepKey(this.keyTimes, t, dir);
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

  #wire() {
    const sig = { signal: this.aborted.signal };
    const on = (id, ev, fn) => $(id).addEventListener(ev, fn, sig);
    on('back', 'click', () => {
      history.pushState({}, '', location.pathname);
      showStart();
    });
    on('play', 'click', () => this.togglePlay());
    on('step-back', 'click', () => this.step('count', -1));
    on('step-fwd', 'click', () => this.step('count', 1));
    on('prev-key', 'click', () => this.step('key', -1));
    on('next-key', 'click', () => this.step('key', 1));
    on('countin-toggle', 'click', () => {
      this.countIn = !this.countIn;
      $('countin-toggle').setAttribute('aria-pressed', String(this.countIn));
    });
    // tempo: throttled while dragging (the server rate-limits), exact on release
    let tempoTimer = 0;
    on('tempo', 'input', () => {
      this.tempoDragging = true;
      const v = Number($('tempo').value);
      $('tempo-out').textContent = `${v}%`;
      if (!tempoTimer) {
        tempoTimer = setTimeout(() => {
          tempoTimer = 0;
          this.send(control.tempo(Number($('tempo').value) / 100));
        }, 150);
      }
    });
    on('tempo', 'change', () => {
      this.tempoDragging = false;
      clearTimeout(tempoTimer);
      tempoTimer = 0;
      this.send(control.tempo(Number($('tempo').value) / 100));
    });
    // loop
    on('loop-toggle', 'click', () => {
      if (this.state && this.state.loop) this.send(control.loopOff());
      else this.send(control.loop(this.loopRange.from, Math.max(this.loopRange.from, this.loopRange.to)));
    });
    for (const b of document.querySelectorAll('[data-step]')) {
      b.addEventListener('click', () => {
        if (!this.hello) return;
        const bars = this.hello.timeline.bars;
        const first = bars[0].bar;
        const last = bars[bars.length - 1].bar;
        const r = { ...this.loopRange };
        const dir = Number(b.dataset.dir);
        if (b.dataset.step === 'from') {
          r.from = Math.min(last, Math.max(first, r.from + dir));
          if (r.to < r.from) r.to = r.from;
        } else {
          r.to = Math.min(last, Math.max(first, r.to + dir));
          if (r.from > r.to) r.from = r.to;
        }
        this.loopRange = r;
        $('loop-from').textContent = r.from;
        $('loop-to').textContent = r.to;
        this.#drawLoop();
        if (this.state && this.state.loop) this.send(control.loop(r.from, r.to));
      }, sig);
    }
    // effort
    let effortTimer = 0;
    for (const input of document.querySelectorAll('[data-effort]')) {
      input.addEventListener('input', () => {
        this.effortDragging = true;
        const k = input.dataset.effort;
        this.effort[k] = Number(input.value);
        input.classList.remove('is-score');
        document.querySelector(`output[data-for="${k}"]`).textContent = Number(input.value).toFixed(2);
        if (!effortTimer) effortTimer = setTimeout(() => {
          effortTimer = 0;
          this.send(control.effort(this.effort));
        }, 150);
      }, sig);
      input.addEventListener('change', () => {
        this.effortDragging = false;
        clearTimeout(effortTimer);
        effortTimer = 0;
        this.send(control.effort(this.effort));
      }, sig);
    }
    on('effort-reset', 'click', () => this.send(control.effort({})));
    on('effort-open', 'click', () => {
      const e = $('effort');
      const open = e.dataset.open !== 'true';
      e.dataset.open = String(open);
      $('effort-open').setAttribute('aria-expanded', String(open));
    });
    // camera & mirror
    for (const b of document.querySelectorAll('#camera-presets [data-preset]')) {
      b.addEventListener('click', () => this.setPreset(b.dataset.preset), sig);
    }
    on('mirror', 'click', () => this.toggleMirror());
    // scrubber
    this.#wireScrubber(sig);
    // share
    on('share', 'click', () => {
      const u = new URL(location.href);
      u.search = '';
      u.searchParams.set('room', this.id);
      u.searchParams.set('role', 'viewer');
      $('share-link').value = u.toString();
      $('share-dialog').showModal();
    });
    on('share-copy', 'click', async () => {
      try {
        await navigator.clipboard.writeText($('share-link').value);
        toast('Link copied');
      } catch {
        $('share-link').select();
      }
    });
    // keyboard
    document.addEventListener('keydown', (e) => this.#key(e), sig);
    window.addEventListener('resize', () => this.#drawScrubber(), sig);
  }

  setPreset(name) {
    this.studio.setPreset(name);
    for (const b of document.querySelectorAll('#camera-presets [data-preset]')) {
      b.setAttribute('aria-checked', String(b.dataset.preset === name));
    }
  }

  toggleMirror() {
    const on = !this.studio.mirror;
    this.studio.setMirror(on);
    $('mirror').setAttribute('aria-pressed', String(on));
    document.body.dataset.mirror = String(on);
  }

  #key(e) {
    if (e.target.closest('input[type=text], textarea, input:not([type]), dialog')) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const k = e.key;
    let handled = true;
    if (k === ' ' || k === 'k') this.togglePlay();
    else if (k === 'ArrowLeft') this.step(e.shiftKey ? 'bar' : 'count', -1);
    else if (k === 'ArrowRight') this.step(e.shiftKey ? 'bar' : 'count', 1);
    else if (k === '[') this.step('key', -1);
    else if (k === ']') this.step('key', 1);
    else if (k === 'Home') this.conductor && this.seekTime(0);
    else if (k === 'm' || k === 'M') this.toggleMirror();
    else if (k === 'l' || k === 'L') $('loop-toggle').click();
    else if (k >= '1' && k <= '5') this.setPreset(['audience', 'behind', 'side', 'top', 'free'][Number(k) - 1]);
    else handled = false;
    if (handled) e.preventDefault();
  }

  // ---- scrubber --------------------------------------------------------------------------

  #wireScrubber(sig) {
    const el = $('scrubber');
    const timeAt = (x) => {
      const r = el.getBoundingClientRect();
      const f = Math.min(1, Math.max(0, (x - r.left - 12) / (r.width - 24)));
      return f * this.hello.timeline.duration;
    };
    let last = 0;
    let timer = 0;
    const seekThrottled = (t, final) => {
      this.dragging = { time: t };
      const now = performance.now();
      clearTimeout(timer);
      if (final || now - last > 120) {
        last = now;
        this.seekTime(t);
      } else {
        timer = setTimeout(() => seekThrottled(this.dragging ? this.dragging.time : t, true), 120);
      }
    };
    el.addEventListener('pointerdown', (e) => {
      if (!this.conductor || !this.hello) return;
      el.setPointerCapture(e.pointerId);
      if (this.state && this.state.playing) this.send(control.pause());
      seekThrottled(timeAt(e.clientX), true);
    }, sig);
    el.addEventListener('pointermove', (e) => {
      if (!this.dragging || !el.hasPointerCapture(e.pointerId)) return;
      seekThrottled(timeAt(e.clientX), false);
    }, sig);
    const end = (e) => {
      if (!this.dragging) return;
      seekThrottled(timeAt(e.clientX), true);
      setTimeout(() => (this.dragging = null), 250);
    };
    el.addEventListener('pointerup', end, sig);
    el.addEventListener('pointercancel', end, sig);
    el.addEventListener('keydown', (e) => {
      if (e.key === 'PageUp' || e.key === 'PageDown') {
        this.step('bar', e.key === 'PageDown' ? 1 : -1);
        e.preventDefault();
      }
    }, sig);
  }

  #drawScrubber() {
    if (!this.hello) return;
    const svg = $('scrub-marks');
    const el = $('scrubber');
    const w = el.clientWidth;
    const h = el.clientHeight;
    if (!w || !h) return;
    svg.setAttribute('viewBox', `0 0 ${w} ${h}`);
    const d = this.hello.timeline.duration || 1;
    const x = (t) => 12 + (t / d) * (w - 24);
    const ns = 'http://www.w3.org/2000/svg';
    const parts = [];
    const mk = (name, attrs, text) => {
      const e = document.createElementNS(ns, name);
      for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
      if (text !== undefined) e.textContent = text;
      parts.push(e);
    };
    mk('rect', { x: 12, y: h * 0.42, width: w - 24, height: h * 0.16, rx: 3, class: 'scrub-track' });
    const bars = this.hello.timeline.bars;
    const labelEvery = Math.max(1, Math.ceil(bars.length / ((w - 24) / 34)));
    bars.forEach((b, i) => {
      const bx = x(b.start);
      mk('line', { x1: bx, x2: bx, y1: h * 0.18, y2: h * 0.82, class: 'scrub-bar' });
      for (let c = 2; c <= b.counts; c++) {
        const cx = x(b.start + ((c - 1) * b.duration) / b.counts);
        if (cx < w - 12) mk('line', { x1: cx, x2: cx, y1: h * 0.36, y2: h * 0.64, class: 'scrub-count' });
      }
      if (i % labelEvery === 0 && bx < w - 20) mk('text', { x: bx + 4, y: h * 0.3, class: 'scrub-label' }, String(b.bar));
    });
    for (const k of this.keyTimes) {
      const kx = x(k);
      const s = 5;
      mk('path', { d: `M${kx},${h * 0.72 - s}L${kx + s},${h * 0.72}L${kx},${h * 0.72 + s}L${kx - s},${h * 0.72}Z`, class: 'scrub-key' });
    }
    svg.replaceChildren(...parts);
    this.#drawLoop();
  }

  #drawLoop() {
    const el = $('scrub-loop');
    if (!this.hello || !this.state) return;
    const bars = this.hello.timeline.bars;
    const loop = this.state.loop;
    const pending = !loop && $('loop-toggle').matches(':hover');
    if (!loop && !pending) {
      el.hidden = true;
      return;
    }
    const r = loop ? { from: loop.from_bar, to: loop.to_bar } : this.loopRange;
    const a = bars.find((b) => b.bar === r.from);
    const z = bars.find((b) => b.bar === r.to);
    if (!a || !z) return;
    const d = this.hello.timeline.duration || 1;
    const w = $('scrubber').clientWidth - 24;
    el.style.left = `${12 + (a.start / d) * w}px`;
    el.style.width = `${(Math.min(d, z.start + z.duration - a.start) / d) * w}px`;
    el.hidden = false;
  }

  // ---- the frame loop --------------------------------------------------------------------

  #render(now) {
    const s = this.buffer.sample(now);
    if (s) {
      this.studio.applySample(s);
      this.scoreTime = s.scoreTime;
      debug.sample = { frameIndex: s.frameIndex, scoreTime: s.scoreTime, playing: s.playing };
      this.#updateReadout(s);
    }
    const drew = this.studio.render(now);
    if (drew) debug.draws = (debug.draws || 0) + 1;
    if (drew && this.labels && this.labels.length > 1) {
      this.studio.labelPositions().forEach((p, i) => {
        const l = this.labels[i];
        if (!l) return;
        l.hidden = !p;
        if (p) l.style.transform = `translate(${p.x.toFixed(1)}px, ${p.y.toFixed(1)}px) translate(-50%, -100%)`;
      });
    }
    debug.renders++;
  }

  #updateReadout(s) {
    if (!this.hello) return;
    const bars = this.hello.timeline.bars;
    const t = this.dragging ? this.dragging.time : s.scoreTime;
    const here = locate(bars, t);
    const said = sayCount(here.count);
    if (said !== this.saidCount || here.bar !== this.saidBar) {
      this.saidCount = said;
      this.saidBar = here.bar;
      $('now-bar').textContent = String(here.bar);
      $('now-count').textContent = said;
    }
    const nt = $('now-time');
    const txt = formatTime(s.scoreTime);
    if (nt.textContent !== txt) nt.textContent = txt;
    nt.dataset.time = s.scoreTime.toFixed(3);
    $('now-frame').textContent = String(s.frameIndex);
    const d = this.hello.timeline.duration || 1;
    const w = $('scrubber').clientWidth - 24;
    $('scrub-head').style.transform = `translateX(${12 + (Math.min(t, d) / d) * w}px)`;
    $('scrubber').setAttribute('aria-valuenow', t.toFixed(2));
    $('scrubber').setAttribute('aria-valuetext', `bar ${here.bar}, count ${said}`);
    // the notation: the key pose in force for the shown dancer
    const keys = this.keys[this.notationDancer] || [];
    const k = keyAt(keys, s.scoreTime);
    if (k !== this.lastKeyShown) {
      this.lastKeyShown = k;
      drawStave($('stave'), keys, k);
      this.#showNotated(keys[k] || null);
    }
  }

  #showNotated(key) {
    const list = $('notated');
    const items = [];
    const li = (cls, line, text) => {
      const e = document.createElement('li');
      e.className = cls;
      if (line) {
        const n = document.createElement('span');
        n.className = 'ln';
        n.textContent = String(line);
        e.append(n);
      }
      const t = document.createElement('span');
      t.className = 'tx';
      t.textContent = text;
      e.append(t);
      items.push(e);
    };
    if (!key) {
      li('muted', 0, 'Before the first key pose');
    } else if (key.frame) {
      const f = key.frame;
      const who = this.hello.dancers.length > 1 ? ` ${f.dancer}` : '';
      li('frame-line', f.line, `frame${who} at ${fmtNum(f.count)}`);
      if (f.comment) li('comment', 0, f.comment);
      for (const l of f.lines) li('stmt', l.line, l.text);
      if (!f.lines.length) li('muted', 0, 'holds the previous pose');
      const derived = Object.entries(key.signs).filter(([, s]) => s.derived);
      if (derived.length) li('derived muted small', 0, `on the stave, as solved: ${derived.map(([n, s]) => `${n} ≈ ${s.h} ${s.w} ${s.depth}`).join(' · ')}`);
    } else {
      li('muted', 0, `key pose at bar ${key.bar}, count ${fmtNum(key.count)}`);
    }
    list.replaceChildren(...items);
    list.dataset.key = key ? String(key.index) : '';
  }
}

function fmtNum(n) {
  return Number.isInteger(n) ? String(n) : String(Number(n.toFixed(3)));
}

function click(ctx, accent) {
  const o = ctx.createOscillator();
  const g = ctx.createGain();
  o.frequency.value = accent ? 1320 : 880;
  g.gain.setValueAtTime(0.0001, ctx.currentTime);
  g.gain.exponentialRampToValueAtTime(0.3, ctx.currentTime + 0.005);
  g.gain.exponentialRampToValueAtTime(0.0001, ctx.currentTime + 0.09);
  o.connect(g).connect(ctx.destination);
  o.start();
  o.stop(ctx.currentTime + 0.1);
}

window.addEventListener('error', (e) => debug.errors.push(String(e.message)));
route();
