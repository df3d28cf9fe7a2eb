// web-viewer/js/playback.js: the jitter buffer on the server's clock, and the slerp.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { FrameBuffer, samePose, slerpInto } from '../../../web-viewer/js/playback.js';

const origin = performance.timeOrigin;
// A frame sent at server time `ms` (milliseconds since this process's time origin).
function frame(ms, { scoreTime = ms / 1000, discontinuity = false, index = 0 } = {}) {
  return { sendTimeUs: (origin + ms) * 1000, scoreTime, frameIndex: index, playing: true, discontinuity, dancers: [] };
}

test('nothing to draw before the first frame', () => {
  assert.equal(new FrameBuffer().sample(100), null);
});

test('frames are drawn 2.5 ticks behind the fastest path, interpolated', () => {
  const b = new FrameBuffer({ tickRate: 60 });
  const period = 1000 / 60;
  // frames every tick, each arriving 5 ms after it was sent (the offset is then 5 ms)
  for (let i = 0; i < 10; i++) b.push(frame(i * period, { index: i }), i * period + 5);
  const now = 9 * period + 5; // the last frame just arrived
  const s = b.sample(now);
  // drawn at 9 - 2.5 = 6.5 ticks: half way between frames 6 and 7
  assert.equal(s.a.frameIndex, 6);
  assert.equal(s.b.frameIndex, 7);
  assert.ok(Math.abs(s.alpha - 0.5) < 1e-4, `alpha ${s.alpha}`); // microsecond clocks
  assert.ok(Math.abs(s.scoreTime - 6.5 * period / 1000) < 1e-5);
});

test('the clock offset is the smallest delay: one late frame does not move it', () => {
  const b = new FrameBuffer({ tickRate: 60 });
  b.push(frame(0), 5);
  b.push(frame(16), 16 + 200); // 200 ms late
  // the first frame's delay is the offset; the late one relaxes it by 0.1 % of the difference
  assert.ok(b.offset > 5 && b.offset < 5.3, `offset ${b.offset} ms`);
});

test('starved: the newest frame is held', () => {
  const b = new FrameBuffer({ tickRate: 60 });
  b.push(frame(0, { index: 0 }), 0);
  b.push(frame(16, { index: 1 }), 16);
  const s = b.sample(2000);
  assert.equal(s.a, s.b);
  assert.equal(s.frameIndex, 1);
  assert.ok(s.starvedMs > 1900);
});

test('never interpolates across a discontinuity: the old pose holds until the new one is due', () => {
  const b = new FrameBuffer({ tickRate: 60, delayFrames: 0 });
  b.push(frame(0, { scoreTime: 1, index: 0 }), 0);
  b.push(frame(100, { scoreTime: 50, index: 1, discontinuity: true }), 100);
  const s = b.sample(60); // between the two
  assert.equal(s.alpha, 0);
  assert.equal(s.scoreTime, 1);
  assert.equal(s.frameIndex, 0);
});

test('the buffer keeps at most its capacity, and frames stay sorted', () => {
  const b = new FrameBuffer({ capacity: 8 });
  for (let i = 20; i >= 0; i--) b.push(frame(i * 10), 1000);
  assert.equal(b.frames.length, 8);
  for (let i = 1; i < b.frames.length; i++) assert.ok(b.frames[i].sendMs >= b.frames[i - 1].sendMs);
});

test('slerp: the ends, the middle, and the shorter way round', () => {
  const id = new Float32Array([0, 0, 0, 1]);
  const s = Math.SQRT1_2;
  const z90 = new Float32Array([0, 0, s, s]);
  const out = new Float32Array(4);
  assert.deepEqual([...slerpInto(id, z90, 0, 0, out)].map((v) => +v.toFixed(6)), [0, 0, 0, 1]);
  assert.deepEqual([...slerpInto(id, z90, 0, 1, out)].map((v) => +v.toFixed(6)), [0, 0, +s.toFixed(6), +s.toFixed(6)]);
  slerpInto(id, z90, 0, 0.5, out); // 45 degrees about z
  assert.ok(Math.abs(out[2] - Math.sin(Math.PI / 8)) < 1e-6 && Math.abs(out[3] - Math.cos(Math.PI / 8)) < 1e-6);
  const neg = new Float32Array([0, 0, -s, -s]); // the same rotation as z90
  slerpInto(id, neg, 0, 0.5, out);
  assert.ok(Math.abs(out[2] - Math.sin(Math.PI / 8)) < 1e-6, 'takes the short way');
});

test('samePose: a paused room (the same pose, a moving alpha) draws nothing new', () => {
  const rec = (q, root = [0, 0.9, 0]) => ({ dancers: [{ index: 0, root, rotations: new Float32Array(q) }] });
  const still = rec([0, 0, 0, 1]);
  const again = rec([0, 0, 0, 1]); // another frame, the same content
  const moved = rec([0, 0, 0.1, 0.995]);
  assert.ok(samePose({ a: still, b: again, alpha: 0.2 }, { a: again, b: rec([0, 0, 0, 1]), alpha: 0.7 }), 'paused: alpha does not matter');
  assert.ok(samePose({ a: still, b: still, alpha: 0 }, { a: again, b: moved, alpha: 0 }), 'alpha 0 shows a');
  assert.ok(!samePose({ a: still, b: moved, alpha: 0.2 }, { a: still, b: moved, alpha: 0.3 }), 'moving: alpha matters');
  assert.ok(samePose({ a: still, b: moved, alpha: 0.3 }, { a: still, b: moved, alpha: 0.3 }));
  assert.ok(!samePose({ a: still, b: still, alpha: 0 }, { a: moved, b: moved, alpha: 0 }), 'another pose');
  assert.ok(!samePose({ a: still, b: still, alpha: 0 }, { a: rec([0, 0, 0, 1], [0.5, 0.9, 0]), b: still, alpha: 0 }), 'another place');
});
