// `serve --avatar FILE` (issue 16): the service solves every score on that avatar, tablets get
// it at the hello's avatar_url, and GLB exports are that avatar animated; a rig that is not a
// humanoid stops the start with the bones it lacks. The avatar is a test rig made from the
// project's own (tests/engine/avatar/odd_rig.hpp: Unreal names, rest rotations, 10% taller).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import WebSocket from 'ws';
import { startServer, createRoom } from './server.mjs';

const oddRig = process.env.ODD_RIG;
if (!oddRig) {
  console.error('avatar.test: set ODD_RIG to write_odd_rig');
  process.exit(2);
}
const work = mkdtempSync(join(tmpdir(), 'arabesque-serve-avatar-'));
const rig = join(work, 'unreal.gltf');
execFileSync(oddRig, ['unreal', rig, '1.1']);

let server, plain;
before(async () => {
  server = await startServer(['--avatar', rig]);
  plain = await startServer();
});
after(async () => {
  assert.equal(await server.stop(), 0);
  assert.equal(await plain.stop(), 0);
  rmSync(work, { recursive: true, force: true });
});

// The JSON chunk of a GLB.
function glbJson(bytes) {
  const b = Buffer.from(bytes);
  assert.equal(b.toString('latin1', 0, 4), 'glTF');
  const len = b.readUInt32LE(12);
  return JSON.parse(b.toString('utf8', 20, 20 + len));
}

async function hello(base, port, roomId) {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/ws/rooms/${roomId}?role=viewer`);
  const h = await new Promise((resolve, reject) => {
    ws.on('message', (data, binary) => {
      if (binary) return;
      const m = JSON.parse(data.toString('utf8'));
      if (m.type === 'hello') resolve(m);
    });
    ws.on('error', reject);
    setTimeout(() => reject(new Error('no hello in 5 s')), 5000);
  });
  ws.close();
  return h;
}

test('/api/avatar.glb is the avatar given, as one GLB', async () => {
  const r = await fetch(`${server.base}/api/avatar.glb`);
  assert.equal(r.status, 200);
  assert.equal(r.headers.get('content-type'), 'model/gltf-binary');
  const json = glbJson(await r.arrayBuffer());
  const names = json.nodes.map((n) => n.name);
  for (const n of ['pelvis', 'spine_02', 'lowerarm_l', 'hand_r', 'ball_l']) assert.ok(names.includes(n), n);
  assert.equal(json.buffers.length, 1);
  assert.equal(json.buffers[0].uri, undefined, 'the .bin is embedded');
});

test("the hello points at the avatar and carries the avatar's proportions", async () => {
  const { room } = await createRoom(server.base);
  const h = await hello(server.base, server.port, room.id);
  assert.equal(h.avatar_url, '/api/avatar.glb');
  const { room: room2 } = await createRoom(plain.base);
  const h2 = await hello(plain.base, plain.port, room2.id);
  // the skeleton's rest offsets are the avatar's: 10% taller than the default dancer
  const hips = h.skeleton.joints[0].offset[1], hips2 = h2.skeleton.joints[0].offset[1];
  assert.ok(Math.abs(hips / hips2 - 1.1) < 0.01, `hips ${hips} vs ${hips2}`);
  const arm = (s) => Math.hypot(...s.skeleton.joints.find((j) => j.name === 'leftLowerArm').offset);
  assert.ok(Math.abs(arm(h) / arm(h2) - 1.1) < 0.01);
});

test('a GLB export is the avatar animated, one dancer', async () => {
  const { score } = await createRoom(server.base);
  const r = await fetch(`${server.base}/api/scores/${score.id}/export.glb`);
  assert.equal(r.status, 200);
  const json = glbJson(await r.arrayBuffer());
  assert.ok(json.nodes.some((n) => n.name === 'upperarm_l'));
  assert.equal(json.animations.length, 1);
  assert.equal(json.scenes[0].extras.dancers.length, 1);
  const dancer = json.scenes[0].extras.dancers[0].id;
  const r2 = await fetch(`${server.base}/api/scores/${score.id}/export.glb?dancer=B`);
  assert.equal(r2.status, 200);
  assert.equal(glbJson(await r2.arrayBuffer()).scenes[0].extras.dancers[0].id, 'B');
  assert.equal(dancer, 'A');
});

test('a rig that is not a humanoid stops the start, naming the missing bones', () => {
  const octopus = join(work, 'octopus.gltf');
  execFileSync(oddRig, ['octopus', octopus]);
  const data = mkdtempSync(join(tmpdir(), 'arabesque-serve-octopus-'));
  const r = spawnSync(process.env.ARABESQUE_BIN, ['serve', '--port', '0', '--data', data,
    '--avatar', octopus], { encoding: 'utf8', timeout: 10000 });
  rmSync(data, { recursive: true, force: true });
  assert.equal(r.status, 1);
  assert.match(r.stderr, /octopus\.gltf: not a humanoid: no bone for hips, spine, head, leftUpperArm/);
});
