// Your own avatar in the rehearsal page (issue 16): `serve --avatar` with a test rig made from
// the project's avatar (Unreal bone names, large rest rotations, a rotated centimetre armature,
// facing -Z, 10% taller: tests/engine/avatar/odd_rig.hpp). The page loads it from the hello's
// avatar_url and retargets the room's frames (web-viewer/js/retarget.js); at every key pose of
// the first dancer its hands, feet and head are within 3 cm of the engine's solved positions on
// that avatar (GET /api/scores/{id}/poses).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

import { createRoom, startStudio } from './harness.mjs';

const oddRig = process.env.ODD_RIG;
if (!oddRig) {
  console.error('avatar.test: set ODD_RIG to write_odd_rig');
  process.exit(2);
}
const work = mkdtempSync(join(tmpdir(), 'arabesque-viewer-avatar-'));
const rig = join(work, 'unreal.gltf');
execFileSync(oddRig, ['unreal', rig, '1.1']);

const SCORE = `bmn 1
title "Own avatar"
tempo 120 bpm
meter 3/4
bar 1
frame at 1
  arms fifth-en-bas
frame at 3
  arms second
  right-foot 1 0.64 level touch
bar 2
frame at 2
  arms fifth-en-haut
  plie demi
`;
const ENDS = ['leftHand', 'rightHand', 'leftFoot', 'rightFoot', 'head'];

let studio;
before(async () => { studio = await startStudio({ serve: ['--avatar', rig] }); });
after(async () => {
  if (studio) await studio.stop();
  rmSync(work, { recursive: true, force: true });
});

test("the page draws the service's avatar with its hands and feet within 3 cm of the poses", async () => {
  const { server, browser } = studio;
  const r = await fetch(`${server.base}/api/scores`, {
    method: 'POST', headers: { 'content-type': 'text/plain' }, body: SCORE });
  assert.equal(r.status, 201);
  const score = await r.json();
  const poses = await (await fetch(`${server.base}/api/scores/${score.id}/poses`)).json();
  const keys = poses.frames.filter((f) => f.key && f.dancers.A);
  assert.ok(keys.length >= 3);
  const id = await createRoom(server.base, score.id);
  const context = await browser.newContext({ viewport: { width: 800, height: 600 } });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${server.base}/?room=${id}&role=conductor`);
  await page.waitForFunction(() => {
    const d = window.__arabesque;
    return d && d.ready && d.sample && d.renders > 2 && d.room.studio.dancers[0]?.retarget;
  }, null, { timeout: 30000 });
  let worst = 0;
  for (const key of keys) {
    await page.evaluate((t) => window.__arabesque.room.conn.send({ type: 'seek', time: t }), key.time);
    await page.waitForFunction((t) => {
      const s = window.__arabesque.sample;
      return s && Math.abs(s.scoreTime - t) < 5e-4;
    }, key.time, { timeout: 15000 });
    const n = await page.evaluate(() => window.__arabesque.renders);
    await page.waitForFunction((k) => window.__arabesque.renders >= k + 2, n);
    const drawn = await page.evaluate((ends) => {
      const d = window.__arabesque.room.studio.dancers[0];
      d.root.updateMatrixWorld(true);
      return Object.fromEntries(ends.map((j) => {
        const b = d.bones.get(j);
        const v = b.position.clone();
        b.getWorldPosition(v);
        return [j, [v.x, v.y, v.z]];
      }));
    }, ENDS);
    for (const j of ENDS) {
      const want = key.dancers.A.joints[j].p;
      worst = Math.max(worst, Math.hypot(...drawn[j].map((x, i) => x - want[i])));
    }
  }
  console.log(`# ${keys.length} key poses, worst ${(worst * 1000).toFixed(1)} mm`);
  assert.ok(worst < 0.03, `worst ${(worst * 1000).toFixed(1)} mm`);
  assert.deepEqual(errors, []);
  await context.close();
});
