// The short bounded load run inside `make test` (ctest load_smoke): the real service and the
// Node peer under arabesque-load, a few sockets for a few seconds. It checks that the figures
// are measured (every socket connected, every frame decoded, frames at the room's rate, the
// recorded frames replayed by the peer byte for byte apart from index and send time), not how
// fast this machine is: capacity is `make load`.
//   ARABESQUE_BIN=... ARABESQUE_LOAD_BIN=... node --test tests/load/load.test.mjs
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, test } from 'node:test';

import { ENSEMBLE_SCORE, runLoad, startPeer, startService, tempDir, uploadScore } from './harness.mjs';

const bin = process.env.ARABESQUE_BIN;
const loadBin = process.env.ARABESQUE_LOAD_BIN;
let service;
let tmp;

before(async () => {
  assert.ok(bin && loadBin, 'set ARABESQUE_BIN and ARABESQUE_LOAD_BIN');
  service = await startService(bin);
  tmp = tempDir('arabesque-load-smoke-');
});
after(async () => {
  if (service) assert.equal(await service.stop(), 0);
  tmp?.remove();
});

function checkStreamed(report, sockets, dancers) {
  assert.equal(report.sockets, sockets);
  assert.equal(report.connected, sockets, JSON.stringify(report.errors));
  assert.equal(report.failed, 0);
  assert.equal(report.closed_early, 0);
  assert.equal(report.frames.decode_errors, 0);
  assert.equal(report.dancers_per_frame, dancers);
  assert.equal(report.tick_rate, 60);
  // every socket got frames at about the room's rate (loose: a loaded CI machine)
  assert.ok(report.fps_per_socket.min > 20, `min fps ${report.fps_per_socket.min}`);
  assert.ok(report.room_tick_rate_hz > 40 && report.room_tick_rate_hz < 70, `${report.room_tick_rate_hz} Hz`);
  assert.ok(report.frames.received >= report.seconds * 20 * sockets);
  assert.ok(report.frames.produced >= report.frames.received);
  assert.equal(report.frames.produced - report.frames.received, report.frames.gaps);
  // latency is measured on one clock: positive and finite
  assert.ok(report.latency_ms.samples === report.frames.received);
  assert.ok(report.latency_ms.p50 >= 0 && report.latency_ms.p50 <= report.latency_ms.p99);
  assert.ok(report.latency_ms.p99 <= report.latency_ms.max);
  const frameBytes = 28 + dancers * (13 + 51 * 6);
  assert.equal(report.frame_bytes, frameBytes);
  assert.ok(Math.abs(report.bytes_per_second - report.frames.received * frameBytes / report.seconds) < 1);
}

test('the service: one dancer per room, 3 rooms x 4 viewers, recorded for the peer', async () => {
  const rec = join(tmp.dir, 'one.frames');
  const r = await runLoad(loadBin, ['--url', service.url, '--rooms', '3', '--viewers-per-room', '4',
    '--seconds', '2', '--warmup', '0.5', '--server-pid', String(service.pid), '--record', rec]);
  assert.equal(r.code, 0, r.stderr);
  checkStreamed(r.report, 12, 1);
  assert.equal(r.report.mode, 'arabesque');
  assert.ok(r.report.server.cpu_cores >= 0 && r.report.server.rss_kib > 0);
  assert.ok(r.report.load_generator.rss_kib > 0);
  // the recording: magic, a hello, frames of the same size the report counted
  const b = readFileSync(rec);
  assert.equal(b.subarray(0, 10).toString('latin1'), 'ARBFRAMES1');
  const helloLen = b.readUInt32LE(10);
  const hello = JSON.parse(b.subarray(14, 14 + helloLen).toString('utf8'));
  assert.equal(hello.type, 'hello');
  assert.equal(hello.skeleton.joints.length, 51);
  const count = b.readUInt32LE(14 + helloLen);
  assert.ok(count >= 40, `${count} frames recorded`);
  assert.equal(b.length, 14 + helloLen + 4 + count * (4 + r.report.frame_bytes));

  // the peer replays them under the same generator
  const peer = await startPeer(rec);
  try {
    const p = await runLoad(loadBin, ['--url', peer.url, '--peer', '--rooms', '2',
      '--viewers-per-room', '3', '--seconds', '2', '--warmup', '0.5', '--server-pid', String(peer.pid)]);
    assert.equal(p.code, 0, p.stderr);
    checkStreamed(p.report, 6, 1);
    assert.equal(p.report.mode, 'peer');
  } finally {
    assert.equal(await peer.stop(), 0);
  }
});

test('the service: rooms of eight dancers (the ensemble score, uploaded)', async () => {
  const r = await runLoad(loadBin, ['--url', service.url, '--rooms', '2', '--viewers-per-room', '3',
    '--seconds', '2', '--warmup', '0.5', '--score-file', ENSEMBLE_SCORE]);
  assert.equal(r.code, 0, r.stderr);
  checkStreamed(r.report, 6, 8);
  // the generator deleted its rooms
  const rooms = await (await fetch(`${service.url}/api/rooms`)).json();
  assert.deepEqual(rooms.rooms, []);
});

test('idle connections: the server memory per connection is reported', async () => {
  const r = await runLoad(loadBin, ['--url', service.url, '--idle', '50', '--seconds', '1',
    '--server-pid', String(service.pid)]);
  assert.equal(r.code, 0, r.stderr);
  assert.equal(r.report.connections, 50);
  assert.equal(typeof r.report.server.rss_kib_per_connection, 'number');
});

test('bad use: not loopback, bad counts, unknown score', async () => {
  let r = await runLoad(loadBin, ['--url', 'http://192.0.2.1:8080']);
  assert.equal(r.code, 2);
  assert.match(r.stderr, /loopback only/);
  r = await runLoad(loadBin, ['--url', service.url, '--rooms', '65']);
  assert.equal(r.code, 2);
  assert.match(r.stderr, /--rooms must be 1\.\.64/);
  r = await runLoad(loadBin, ['--url', service.url, '--seconds', '0']);
  assert.equal(r.code, 2);
  r = await runLoad(loadBin, ['--url', service.url, '--score', 'no-such-score', '--seconds', '1']);
  assert.equal(r.code, 1);
  assert.match(r.stderr, /POST \/api\/rooms: 422/);
});

test('the ensemble score is valid, without warnings, with eight dancers', async () => {
  const id = await uploadScore(service.url, ENSEMBLE_SCORE);
  const s = await (await fetch(`${service.url}/api/scores/${id}`)).json();
  assert.equal(s.dancers.length, 8);
  assert.equal(s.warnings, 0);
});
