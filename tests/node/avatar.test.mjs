// Your own avatar (issue 16, item 4) read by three.js's GLTFLoader, as a page or a tool would:
// test rigs made from the project's avatar with other bone names, large rest rotations, a
// rotated centimetre armature and a body facing -Z (tests/engine/avatar/odd_rig.hpp, written
// by write_odd_rig) are exported with `arabesque export --avatar`, played with an
// AnimationMixer, and their hands and feet compared with `arabesque pose --avatar --fps`.
//   ARABESQUE_BIN=build/server/arabesque ODD_RIG=build/tests/engine/avatar/write_odd_rig \
//     node --test tests/node/avatar.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { nodeTextures } from './node-textures.mjs';

let THREE, GLTFLoader;
try {
  THREE = await import('three');
  ({ GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js'));
} catch {
  console.error('avatar.test: three is missing; run npm ci in tests/node');
  process.exit(process.env.CI ? 1 : 77);
}

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const bin = process.env.ARABESQUE_BIN;
const oddRig = process.env.ODD_RIG;
if (!bin || !oddRig) {
  console.error('avatar.test: set ARABESQUE_BIN and ODD_RIG');
  process.exit(2);
}
const score = path.join(root, 'tests/engine/exports/data/duet.bmn');
const FPS = 10;
const work = mkdtempSync(path.join(tmpdir(), 'arabesque-avatar-'));
process.on('exit', () => rmSync(work, { recursive: true, force: true }));

function parseGlb(bytes) {
  const buf = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const loader = new GLTFLoader().register(nodeTextures(THREE));
  return new Promise((resolve, reject) => loader.parse(buf, '', resolve, reject));
}

// The rig's bone names for the checked joints, as three.js spells them (it drops ':').
const NAMES = {
  mixamo: { leftHand: 'mixamorigLeftHand', rightHand: 'mixamorigRightHand',
            leftFoot: 'mixamorigLeftFoot', rightFoot: 'mixamorigRightFoot', head: 'mixamorigHead' },
  unreal: { leftHand: 'hand_l', rightHand: 'hand_r', leftFoot: 'foot_l', rightFoot: 'foot_r',
            head: 'head' },
};

for (const kind of Object.keys(NAMES)) {
  test(`a ${kind} rig with its own rest rotations: hands and feet within 3 cm`, async () => {
    const rig = path.join(work, `${kind}.gltf`);
    execFileSync(oddRig, [kind, rig, '1.1']);
    const out = path.join(work, `${kind}.glb`);
    execFileSync(bin, ['export', score, '--avatar', rig, '--dancer', 'A', '--fps', String(FPS),
                       '-o', out], { stdio: ['ignore', 'ignore', 'pipe'] });
    const poses = JSON.parse(execFileSync(bin, ['pose', score, '--avatar', rig, '--fps',
                                                String(FPS)], { maxBuffer: 1 << 28 }));
    const gltf = await parseGlb(readFileSync(out));
    assert.equal(gltf.animations.length, 1);
    // The floor the engine stands the avatar on: its lowest bind-pose vertex (the rig faces -Z,
    // so the skeleton's space is the rig's turned by 180 degrees about +Y).
    gltf.scene.updateMatrixWorld(true);
    let floor = Infinity;
    gltf.scene.traverse((o) => {
      if (!o.isSkinnedMesh) return;
      const p = o.geometry.getAttribute('position');
      for (let i = 0; i < p.count; ++i) floor = Math.min(floor, p.getY(i));
    });
    const turn = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), Math.PI);
    const mixer = new THREE.AnimationMixer(gltf.scene);
    mixer.clipAction(gltf.animations[0]).play();
    let worst = 0, checked = 0;
    for (const frame of poses.frames) {
      mixer.setTime(frame.time);
      gltf.scene.updateMatrixWorld(true);
      const joints = frame.dancers.A.joints;
      for (const [joint, name] of Object.entries(NAMES[kind])) {
        const bone = gltf.scene.getObjectByName(name);
        assert.ok(bone, `no ${name}`);
        const p = bone.getWorldPosition(new THREE.Vector3()).applyQuaternion(turn);
        p.y -= floor;
        worst = Math.max(worst, p.distanceTo(new THREE.Vector3(...joints[joint].p)));
        ++checked;
      }
    }
    console.log(`${kind}: ${checked} positions, worst ${(worst * 1000).toFixed(2)} mm`);
    assert.ok(checked > 100, `${checked} positions compared`);
    assert.ok(worst < 0.03, `worst ${(worst * 1000).toFixed(1)} mm`);
  });
}
