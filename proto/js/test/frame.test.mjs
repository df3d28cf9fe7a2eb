// The JavaScript decoder against proto/vectors/ (the same vectors the C++ codec passes).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import {
  decodeFrame, unpackQuat, frameSize, rotationAngleDeg, ProtoError, MAX_QUAT_ERROR_DEG,
  FRAME_TYPE, PROTOCOL_VERSION, frameLatencyMs,
} from '../arabesque-proto.mjs';

const dir = new URL('../../vectors/', import.meta.url);
const readJson = (name) => JSON.parse(readFileSync(new URL(name, dir), 'utf8'));
const readBin = (name) => new Uint8Array(readFileSync(new URL(name, dir)));
const index = readJson('index.json');
const vectors = index.frames.map((name) => ({ name, spec: readJson(`${name}.json`), bin: readBin(`${name}.bin`) }));

test('the index lists every .bin and both kinds of vector', () => {
  const listed = new Set(index.frames);
  for (const f of readdirSync(dir)) if (f.endsWith('.bin')) assert.ok(listed.has(f.slice(0, -4)), f);
  assert.ok(vectors.filter((v) => v.spec.valid).length >= 10);
  assert.ok(vectors.filter((v) => !v.spec.valid).length >= 10);
});

test('sizes', () => {
  assert.equal(frameSize(1, 51), 347);
  assert.equal(frameSize(8, 51), 2580);
  assert.equal(FRAME_TYPE, 0xa5);
  assert.equal(PROTOCOL_VERSION, 1);
});

for (const { name, spec, bin } of vectors.filter((v) => v.spec.valid)) {
  test(`valid vector ${name} decodes to its JSON`, () => {
    assert.equal(bin.length, spec.size);
    assert.ok(spec.max_error_deg <= 0.01);
    const f = decodeFrame(bin, { jointCount: spec.joint_count });
    const e = spec.frame;
    assert.equal(f.version, 1);
    assert.equal(f.flags, e.flags);
    assert.equal(f.playing, (e.flags & 1) !== 0);
    assert.equal(f.discontinuity, (e.flags & 2) !== 0);
    assert.equal(f.frameIndex, e.frame_index);
    assert.equal(f.scoreTime, e.score_time);
    assert.equal(f.sendTimeUs, e.send_time_us);
    assert.equal(f.jointCount, spec.joint_count);
    assert.equal(f.dancers.length, e.dancers.length);
    f.dancers.forEach((d, i) => {
      const ed = e.dancers[i];
      assert.equal(d.index, ed.index);
      // Roots are f32 on the wire: exact (Object.is also tells -0 from 0).
      d.root.forEach((c, k) => assert.ok(Object.is(c, Math.fround(ed.root[k])), `root ${k}: ${c} vs ${ed.root[k]}`));
      assert.equal(d.rotations.length, 4 * spec.joint_count);
      for (let j = 0; j < spec.joint_count; j++) {
        const q = Array.from(d.rotations.subarray(4 * j, 4 * j + 4));
        const err = rotationAngleDeg(q, ed.rotations[j]);
        assert.ok(err <= spec.max_error_deg, `dancer ${i} joint ${j}: ${err} deg`);
        assert.ok(Math.abs(Math.hypot(...q) - 1) < 1e-6, 'unit quaternion');
      }
    });
    // The same bytes also decode with no expected joint count, and inside a larger buffer.
    decodeFrame(bin.buffer.slice(bin.byteOffset, bin.byteOffset + bin.length));
    const padded = new Uint8Array(bin.length + 16);
    padded.set(bin, 8);
    assert.equal(decodeFrame(padded.subarray(8, 8 + bin.length)).frameIndex, e.frame_index);
  });
}

for (const { name, spec, bin } of vectors.filter((v) => !v.spec.valid)) {
  test(`invalid vector ${name} is rejected with ${spec.error}`, () => {
    assert.throws(() => decodeFrame(bin, { jointCount: spec.joint_count }), (err) => {
      assert.ok(err instanceof ProtoError);
      assert.equal(err.code, spec.error);
      return true;
    });
  });
}

test('q and -q have the same bytes', () => {
  const bin = readBin('q_vs_neg_q.bin');
  const rec = 13 + 51 * 6;
  assert.deepEqual(bin.subarray(28 + 13, 28 + rec), bin.subarray(28 + rec + 13, 28 + 2 * rec));
});

test('every truncation of a valid frame is rejected', () => {
  const bin = readBin('eight_dancers_51.bin');
  for (let n = 0; n < bin.length; n++) {
    assert.throws(() => decodeFrame(bin.subarray(0, n)), (e) => e.code === 'truncated', `length ${n}`);
  }
});

test('random bytes give a frame or a ProtoError, nothing else', () => {
  let seed = 12345;
  const rand = () => ((seed = (seed * 1103515245 + 12345) >>> 0) / 2 ** 32);
  let ok = 0;
  for (let i = 0; i < 20000; i++) {
    const joints = 1 + Math.floor(rand() * 4);
    const dancers = Math.floor(rand() * 3);
    const n = rand() < 0.5 ? frameSize(dancers, joints) : Math.floor(rand() * 200);
    const b = new Uint8Array(n);
    for (let k = 0; k < n; k++) b[k] = Math.floor(rand() * 256);
    if (n >= 28 && rand() < 0.9) {
      b[0] = 0xa5; b[1] = 1; b[24] = joints; b[25] = 0; b[26] = dancers;
    }
    try {
      const f = decodeFrame(b);
      ok++;
      for (const d of f.dancers) for (const c of d.rotations) assert.ok(Number.isFinite(c));
    } catch (e) {
      assert.ok(e instanceof ProtoError, String(e));
    }
  }
  assert.ok(ok > 100);
});

test('unpackQuat: identity bytes, reserved bit, boundary codes', () => {
  const out = new Float64Array(4);
  assert.equal(unpackQuat(Uint8Array.of(0xff, 0xff, 0xfe, 0x7f, 0xff, 0x3f), 0, out), true);
  assert.deepEqual(Array.from(out), [0, 0, 0, 1]);
  out.fill(7);
  assert.equal(unpackQuat(Uint8Array.of(0xff, 0xff, 0xfe, 0x7f, 0xff, 0xbf), 0, out), false);
  assert.deepEqual(Array.from(out), [7, 7, 7, 7]);
  // All codes 0 (each small component -1/sqrt(2)): still a unit quaternion.
  for (let l = 0; l < 4; l++) {
    assert.ok(unpackQuat(Uint8Array.of(l, 0, 0, 0, 0, 0), 0, out));
    assert.ok(Math.abs(Math.hypot(...out) - 1) < 1e-12);
  }
});

test('the JS decoder agrees with the documented bound', () => {
  assert.ok(MAX_QUAT_ERROR_DEG < 0.01);
});

test('latency helper', () => {
  assert.equal(frameLatencyMs({ sendTimeUs: 1_000_000 }, 1_002_500), 2.5);
});
