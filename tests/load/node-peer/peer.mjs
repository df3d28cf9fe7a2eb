// The Node.js peer: what a team would otherwise write to fan frames out to tablets. A minimal
// `ws` server that plays frames recorded from the real service (arabesque-load --record) to
// every socket of a room at the recording's tick rate, with the same wire format, so the same
// load generator measures both in one run.
//
//   node peer.mjs --frames FILE [--host 127.0.0.1] [--port 0]
//
// Rooms are made on first use: any /ws/rooms/<id> path. Each room keeps its own frame index
// and loops over the recorded frames; per tick it copies one recorded frame, writes the room's
// frame_index (offset 4) and the send time (offset 16, CLOCK_REALTIME µs), and sends that one
// buffer to every member. A member with more than 64 KiB unsent is skipped for that tick (the
// service's latest-wins queue does the same job). Prints "listening on port N" on stderr.
import { readFileSync } from 'node:fs';
import { performance } from 'node:perf_hooks';
import { WebSocketServer } from 'ws';

const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const file = opt('--frames');
if (!file) {
  console.error('usage: node peer.mjs --frames FILE [--host H] [--port P]');
  process.exit(2);
}

// ARBFRAMES1 file: magic, u32 hello length, hello JSON, u32 count, count × (u32 length, frame)
function readFrames(path) {
  const b = readFileSync(path);
  if (b.subarray(0, 10).toString('latin1') !== 'ARBFRAMES1') throw new Error(`${path}: not a frames file`);
  let at = 10;
  const helloLen = b.readUInt32LE(at); at += 4;
  const hello = b.subarray(at, at + helloLen).toString('utf8'); at += helloLen;
  const count = b.readUInt32LE(at); at += 4;
  const frames = [];
  for (let i = 0; i < count; ++i) {
    const n = b.readUInt32LE(at); at += 4;
    frames.push(b.subarray(at, at + n)); at += n;
  }
  if (frames.length === 0) throw new Error(`${path}: no frames`);
  return { hello, frames };
}

const { hello, frames } = readFrames(file);
const tickRate = JSON.parse(hello).tick_rate || 60;
const periodMs = 1000 / tickRate;
const kMaxBuffered = 64 * 1024;

const rooms = new Map(); // id -> { members: Set<WebSocket>, index, position }
const wss = new WebSocketServer({
  host: opt('--host', '127.0.0.1'),
  port: Number(opt('--port', '0')),
  perMessageDeflate: false,
  maxPayload: 64 * 1024,
});

wss.on('connection', (ws, req) => {
  const m = /^\/ws\/rooms\/([A-Za-z0-9_-]{1,64})(\?|$)/.exec(req.url || '');
  if (!m) {
    ws.close(1008, 'no such room');
    return;
  }
  let room = rooms.get(m[1]);
  if (!room) {
    room = { members: new Set(), index: 0, position: 0 };
    rooms.set(m[1], room);
  }
  ws.send(hello);
  room.members.add(ws);
  ws.on('close', () => room.members.delete(ws));
  ws.on('error', () => room.members.delete(ws));
  ws.on('message', () => {}); // control messages are not part of this comparison
});

const nowUs = () => BigInt(Math.round((performance.timeOrigin + performance.now()) * 1000));

function tick() {
  for (const room of rooms.values()) {
    if (room.members.size === 0) continue;
    const frame = Buffer.from(frames[room.position]);
    room.position = (room.position + 1) % frames.length;
    frame.writeUInt32LE(room.index >>> 0, 4);
    room.index = (room.index + 1) >>> 0;
    frame.writeBigUInt64LE(nowUs(), 16);
    for (const ws of room.members)
      if (ws.readyState === 1 && ws.bufferedAmount <= kMaxBuffered) ws.send(frame);
  }
}

// drift-free: tick n is due at start + n × period; ticks whose time has passed are skipped,
// not sent in a burst
const start = performance.now();
let n = 1;
function loop() {
  tick();
  const now = performance.now();
  n = Math.max(n + 1, Math.floor((now - start) / periodMs) + 1);
  setTimeout(loop, Math.max(0, start + n * periodMs - now));
}

wss.on('listening', () => {
  console.error(`listening on port ${wss.address().port}`);
  setTimeout(loop, periodMs);
});
for (const sig of ['SIGINT', 'SIGTERM'])
  process.on(sig, () => {
    for (const ws of wss.clients) ws.close(1001, 'going away');
    wss.close(() => process.exit(0));
    setTimeout(() => process.exit(0), 2000).unref();
  });
