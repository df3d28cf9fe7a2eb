// One room's WebSocket (proto/README.md): the hello, states, errors and binary frames, control
// messages with ids, and reconnection with exponential backoff (each new socket starts from its
// own hello: the client resynchronises from scratch).
import {
  PROTOCOL_VERSION,
  ERROR_CODES,
  decodeFrame,
  parseServerMessage,
  control,
} from '../proto/arabesque-proto.mjs'; // served by arabesque serve, built in

export { control };

/** Close codes after which reconnecting is pointless. */
const FINAL_CLOSES = new Map([
  [ERROR_CODES.room_closed, 'The room has ended.'],
  [ERROR_CODES.room_full, 'The room is full.'],
  [ERROR_CODES.unsupported_version, 'This page is out of date: reload it.'],
]);

export class RoomConnection extends EventTarget {
  /**
   * @param {string} roomId
   * @param {{role?: 'conductor'|'viewer', token?: string, base?: string}} options
   */
  constructor(roomId, { role = 'viewer', token = '', base = location.href } = {}) {
    super();
    this.roomId = roomId;
    this.role = role;
    this.token = token;
    this.base = base;
    this.ws = null;
    this.hello = null;
    this.state = null;
    this.status = 'connecting'; // connecting | connected | reconnecting | closed
    this.attempt = 0;
    this.nextId = 1;
    this.pending = new Map(); // id -> {resolve, reject, timer}
    this.stopped = false;
    this.retryTimer = 0;
    this.framesReceived = 0;
    this.framesDropped = 0; // frames the decoder refused
  }

  url() {
    const u = new URL(`/ws/rooms/${encodeURIComponent(this.roomId)}`, this.base);
    u.protocol = u.protocol === 'https:' ? 'wss:' : 'ws:';
    u.searchParams.set('role', this.role);
    if (this.token) u.searchParams.set('token', this.token);
    return u.toString();
  }

  open() {
    this.stopped = false;
    this.#connect();
  }

  close() {
    this.stopped = true;
    clearTimeout(this.retryTimer);
    if (this.ws) this.ws.close(1000, 'bye');
    this.#setStatus('closed');
  }

  #setStatus(status, detail = '') {
    this.status = status;
    this.dispatchEvent(new CustomEvent('status', { detail: { status, detail, attempt: this.attempt } }));
  }

  #connect() {
    let ws;
    try {
      ws = new WebSocket(this.url());
    } catch (e) {
      this.#retry(String(e));
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    let gotHello = false;
    ws.onmessage = (ev) => {
      if (typeof ev.data !== 'string') {
        if (!this.hello || !gotHello) return;
        let frame;
        try {
          frame = decodeFrame(ev.data, { jointCount: this.hello.skeleton.joints.length });
        } catch {
          this.framesDropped++;
          return; // lenient: a bad frame is dropped, not an error of the connection
        }
        this.framesReceived++;
        this.dispatchEvent(new CustomEvent('frame', { detail: frame }));
        return;
      }
      const m = parseServerMessage(ev.data);
      if (!m) return;
      if (m.type === 'hello') {
        if (m.protocol !== PROTOCOL_VERSION) {
          ws.close(ERROR_CODES.unsupported_version, 'unsupported protocol version');
          this.stopped = true;
          this.#setStatus('closed', FINAL_CLOSES.get(ERROR_CODES.unsupported_version));
          return;
        }
        gotHello = true;
        this.attempt = 0;
        this.hello = m;
        this.state = m.state;
        this.role = m.role;
        this.#setStatus('connected');
        this.dispatchEvent(new CustomEvent('hello', { detail: m }));
      } else if (m.type === 'state') {
        if (!m.state || (this.state && m.state.seq < this.state.seq)) return;
        this.state = m.state;
        this.#settle(m.id, m);
        this.dispatchEvent(new CustomEvent('state', { detail: m.state }));
      } else if (m.type === 'music') {
        if (this.hello) this.hello = { ...this.hello, music: m.music };
        this.dispatchEvent(new CustomEvent('music', { detail: m.music }));
      } else if (m.type === 'error') {
        this.#settle(m.id, m, true);
        this.dispatchEvent(new CustomEvent('servererror', { detail: m }));
      }
    };
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      for (const [, p] of this.pending) {
        clearTimeout(p.timer);
        p.reject(new Error('disconnected'));
      }
      this.pending.clear();
      if (this.stopped) return;
      const final = FINAL_CLOSES.get(ev.code);
      if (final) {
        this.stopped = true;
        this.#setStatus('closed', final);
        return;
      }
      this.#retry(ev.reason || `closed (${ev.code})`);
    };
    ws.onerror = () => {}; // onclose follows
  }

  #retry(why) {
    if (this.stopped) return;
    this.attempt++;
    // 0.5 s, 1 s, 2 s ... 10 s, with jitter so a studio full of tablets does not reconnect at once
    const delay = Math.min(10000, 500 * 2 ** (this.attempt - 1)) * (0.75 + Math.random() * 0.5);
    this.#setStatus('reconnecting', why);
    clearTimeout(this.retryTimer);
    this.retryTimer = setTimeout(() => this.#connect(), delay);
  }

  #settle(id, message, failed = false) {
    if (id === undefined || !this.pending.has(id)) return;
    const p = this.pending.get(id);
    this.pending.delete(id);
    clearTimeout(p.timer);
    if (failed) p.reject(Object.assign(new Error(message.message || message.error), { reply: message }));
    else p.resolve(message.state);
  }

  /**
   * Sends a control message built by `control.*` (without id); resolves with the new state or
   * rejects with the server's error.
   */
  send(message) {
    if (!this.ws || this.ws.readyState !== WebSocket.OPEN) return Promise.reject(new Error('not connected'));
    const id = this.nextId++;
    const m = { ...message, id };
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error('no reply'));
      }, 5000);
      this.pending.set(id, { resolve, reject, timer });
      this.ws.send(JSON.stringify(m));
    });
  }
}
