// A second, independent client of the room WebSocket: Node's `ws` package and the project's JS
// decoder (proto/js), against the real server.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import WebSocket from 'ws';
import { decodeFrame, control, MAX_QUAT_ERROR_DEG, rotationAngleDeg } from '../../../proto/js/arabesque-proto.mjs';
import { startServer, createRoom } from './server.mjs';

let server;
before(async () => { server = await startServer(); });
after(async () => { assert.equal(await server.stop(), 0, 'SIGTERM drains and exits 0'); });

// A client that queues every message, for awaiting them in order.
function connect(path) {
  const ws = new WebSocket(`ws://127.0.0.1:${server.port}${path}`);
  const queue = [];
  const waiters = [];
  ws.closeInfo = new Promise((resolve) => ws.on('close', (code) => resolve(code)));
  ws.on('message', (data, isBinary) => {
    const m = isBinary ? { frame: decodeFrame(new Uint8Array(data), { jointCount: 51 }) }
      : { json: JSON.parse(data.toString('utf8')) };
    const w = waiters.shift();
    if (w) w(m); else queue.push(m);
  });
  ws.next = () => new Promise((resolve, reject) => {
    const m = queue.shift();
    if (m) return resolve(m);
    const timer = setTimeout(() => reject(new Error('no message in 5 s')), 5000);
    waiters.push((x) => { clearTimeout(timer); resolve(x); });
  });
  ws.nextJson = async (type) => { for (;;) { const m = await ws.next(); if (m.json && m.json.type === type) return m.json; } };
  ws.nextFrame = async () => { for (;;) { const m = await ws.next(); if (m.frame) return m.frame; } };
  ws.opened = new Promise((resolve, reject) => { ws.on('open', resolve); ws.on('error', reject); });
  return ws;
}

test('hello, then frames that decode with the JS decoder', async () => {
  const { room, score } = await createRoom(server.base, 60);
  const ws = connect(room.ws);
  await ws.opened;
  const hello = await ws.nextJson('hello');
  assert.equal(hello.protocol, 1);
  assert.equal(hello.score.id, score.id);
  assert.equal(hello.skeleton.joints.length, 51);
  assert.deepEqual(hello.dancers.map((d) => d.id), ['A', 'B']);
  let prev;
  for (let i = 0; i < 20; i++) {
    const f = await ws.nextFrame();
    assert.equal(f.dancers.length, 2);
    if (prev !== undefined) assert.equal(f.frameIndex, prev + 1);
    prev = f.frameIndex;
    for (const d of f.dancers) {
      for (let j = 0; j < 51; j++) {
        const q = d.rotations.subarray(4 * j, 4 * j + 4);
        assert.ok(Math.abs(Math.hypot(...q) - 1) < 1e-5, 'unit quaternions');
      }
    }
  }
  ws.close();
});

test('the conductor seeks and plays; every viewer sees it on the next frame', async () => {
  const { room } = await createRoom(server.base, 30);
  const conductor = connect(`${room.ws}?role=conductor`);
  const viewer = connect(room.ws);
  await Promise.all([conductor.opened, viewer.opened]);
  await conductor.nextJson('hello');
  await viewer.nextJson('hello');
  conductor.send(JSON.stringify(control.seek({ time: 0.75 }, 'a')));
  const mine = await conductor.nextJson('state');
  assert.equal(mine.id, 'a');
  const theirs = await viewer.nextJson('state');
  assert.equal(theirs.id, undefined);
  assert.equal(theirs.state.time, 0.75);
  const f = await viewer.nextFrame();
  assert.equal(f.scoreTime, 0.75);
  assert.ok(f.discontinuity);
  conductor.send(JSON.stringify(control.tempo(1.5, 2)));
  conductor.send(JSON.stringify(control.play(3)));
  await viewer.nextJson('state');
  const playing = await viewer.nextJson('state');
  assert.equal(playing.state.playing, true);
  assert.equal(playing.state.tempo, 1.5);
  const g = await viewer.nextFrame();
  assert.ok(g.playing);
  // the frame's time agrees with the state's clock (within two ticks at tempo 1.5)
  const expected = playing.state.time + playing.state.tempo * (g.sendTimeUs - playing.state.at_us) / 1e6;
  assert.ok(Math.abs(g.scoreTime - expected) < 2 * 1.5 / 30, `${g.scoreTime} vs ${expected}`);
  conductor.close();
  viewer.close();
});

test('a viewer cannot control', async () => {
  const { room } = await createRoom(server.base);
  const viewer = connect(room.ws);
  await viewer.opened;
  await viewer.nextJson('hello');
  viewer.send(JSON.stringify(control.play(42)));
  const e = await viewer.nextJson('error');
  assert.equal(e.code, 4005);
  assert.equal(e.error, 'not_conductor');
  assert.equal(e.id, 42);
  viewer.close();
});

test('bad peers get the documented close codes; a malformed message only an error', async () => {
  const { room } = await createRoom(server.base);
  const watcher = connect(room.ws);
  await watcher.opened;
  await watcher.nextJson('hello');
  const cases = [
    [(ws) => ws.send('x'.repeat(8193)), 1009],
    [(ws) => ws.send(Buffer.from([0x7b, 0xff, 0x7d]), { binary: false }), 1007],
    [(ws) => ws.send(Buffer.from([1, 2, 3]), { binary: true }), 1008],
  ];
  for (const [act, code] of cases) {
    const ws = connect(`${room.ws}?role=conductor`);
    await ws.opened;
    await ws.nextJson('hello');
    act(ws);
    assert.equal(await ws.closeInfo, code);
  }
  const ws = connect(`${room.ws}?role=conductor`);
  await ws.opened;
  await ws.nextJson('hello');
  ws.send('{"type":');
  const e = await ws.nextJson('error');
  assert.equal(e.code, 4000);
  assert.equal(ws.readyState, WebSocket.OPEN);
  // the watcher kept streaming all along
  const a = await watcher.nextFrame();
  const b = await watcher.nextFrame();
  assert.ok(b.frameIndex > a.frameIndex);
  ws.close();
  watcher.close();
});

test('rotations agree with the pose JSON at a key pose', async () => {
  const { room, score } = await createRoom(server.base);
  const poses = await (await fetch(`${server.base}/api/scores/${score.id}/poses`)).json();
  const key = poses.frames[1];
  const ws = connect(`${room.ws}?role=conductor`);
  await ws.opened;
  await ws.nextJson('hello');
  ws.send(JSON.stringify(control.seek({ time: key.time })));
  await ws.nextJson('state');
  const f = await ws.nextFrame();
  for (const [id, pose] of Object.entries(key.dancers)) {
    const d = f.dancers.find((x) => x.index === (id === 'A' ? 0 : 1));
    poses.skeleton.forEach((joint, j) => {
      const angle = rotationAngleDeg(d.rotations.subarray(4 * j, 4 * j + 4), pose.joints[joint.name].q);
      assert.ok(angle <= MAX_QUAT_ERROR_DEG + 1e-4, `${id} ${joint.name}: ${angle}`);
    });
  }
  ws.close();
});
