// Your own avatar (issue 16, item 4) read by three.js's GLTFLoader, as a page or a tool would:
// test rigs made from the project's avatar with other bone names, large rest rotations, a
// rotated centimetre armature and a body facing -Z (tests/engine/avatar/odd_rig.hpp, written
// by write_odd_rig) are exported with `arabesque export --avatar`, played with an
// AnimationMixer, and their hands and feet compared with `arabesque pose --avatar --fps`; the
// viewer's retargeting (web-viewer/js/retarget.js) drives the same rigs with the poses' local
// rotations, as it does with the room's frames, and is held to the same 3 cm.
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

let THREE, GLTFLoader, findBones, Retarget, VRMLoaderPlugin, validator;
try {
  THREE = await import('three');
  ({ GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js'));
  ({ VRMLoaderPlugin } = await import('@pixiv/three-vrm'));
  validator = (await import('gltf-validator')).default;
  // the page's module, with web-viewer's own three (npm ci in web-viewer)
  ({ findBones, Retarget } = await import('../../web-viewer/js/retarget.js'));
} catch (e) {
  console.error(`avatar.test: ${e.message}; run npm ci in tests/node and web-viewer`);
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

// A rig, its export and the engine's poses on it.
const made = new Map();
function make(kind) {
  if (made.has(kind)) return made.get(kind);
  const rig = path.join(work, `${kind}.gltf`);
  execFileSync(oddRig, [kind, rig, '1.1']);
  const out = path.join(work, `${kind}.glb`);
  execFileSync(bin, ['export', score, '--avatar', rig, '--dancer', 'A', '--fps', String(FPS),
                     '-o', out], { stdio: ['ignore', 'ignore', 'pipe'] });
  const poses = JSON.parse(execFileSync(bin, ['pose', score, '--avatar', rig, '--fps',
                                              String(FPS)], { maxBuffer: 1 << 28 }));
  made.set(kind, { glb: readFileSync(out), poses });
  return made.get(kind);
}

for (const kind of Object.keys(NAMES)) {
  test(`a ${kind} rig with its own rest rotations: hands and feet within 3 cm`, async () => {
    const { glb, poses } = make(kind);
    const gltf = await parseGlb(glb);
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

const SOURCES = { mixamo: 'Mixamo names', unreal: 'Unreal names' };
for (const kind of Object.keys(NAMES)) {
  test(`the viewer drives a ${kind} rig by its rest rotations: hands and feet within 3 cm`, async () => {
    const { glb, poses } = make(kind);
    const gltf = await parseGlb(glb); // its rest pose; its own animation is not played
    const names = poses.skeleton.map((j) => j.name);
    const joints = poses.skeleton.map((j) => ({ name: j.name,
      parent: j.parent === null ? null : names.indexOf(j.parent) }));
    const found = findBones(gltf, names);
    assert.equal(found.error, undefined);
    assert.equal(found.source, SOURCES[kind]);
    assert.equal(found.bones.size, 51, 'every joint found');
    const retarget = new Retarget(gltf.scene, found.bones, joints);
    const rot = new Float32Array(4 * names.length);
    let worst = 0, checked = 0;
    for (const frame of poses.frames) {
      const d = frame.dancers.A.joints;
      names.forEach((n, j) => rot.set(d[n].q, 4 * j));
      retarget.apply(rot, ...d.hips.p);
      gltf.scene.updateMatrixWorld(true);
      for (const joint of Object.keys(NAMES[kind])) {
        const p = found.bones.get(joint).getWorldPosition(new THREE.Vector3());
        worst = Math.max(worst, p.distanceTo(new THREE.Vector3(...d[joint].p)));
        ++checked;
      }
    }
    console.log(`viewer ${kind}: ${checked} positions, worst ${(worst * 1000).toFixed(2)} mm`);
    assert.ok(checked > 100);
    assert.ok(worst < 0.03, `worst ${(worst * 1000).toFixed(1)} mm`);
  });
}

test('the viewer names the missing bones of a rig that is not a humanoid', async () => {
  const json = JSON.stringify({ asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [0] }],
    nodes: [{ name: 'tentacle_0', children: [1] }, { name: 'tentacle_1', translation: [0, 0.2, 0] }] });
  const gltf = await new Promise((resolve, reject) =>
    new GLTFLoader().parse(json, '', resolve, reject));
  const found = findBones(gltf, ['hips', 'spine', 'head', 'leftHand']);
  assert.match(found.error, /^not a humanoid: no bone for hips, spine, head, leftUpperArm/);
});

// A VRM 1.0 avatar (the project's own one-dancer export is one) brought back with --avatar: the
// file stays a VRM that @pixiv/three-vrm loads, animated (its own animation and the data only
// that used are gone), and the Khronos validator reports nothing but that it does not know VRMC_vrm.
test('a VRM avatar stays a VRM: three-vrm loads the export, the validator reports nothing', async () => {
  const vrmFile = path.join(work, 'own.vrm');
  execFileSync(bin, ['export', path.join(root, 'tests/engine/exports/data/solo.bmn'), '--format', 'glb',
                     '-o', vrmFile], { stdio: ['ignore', 'ignore', 'pipe'] });
  const out = path.join(work, 'own-duet.glb');
  execFileSync(bin, ['export', score, '--avatar', vrmFile, '--dancer', 'D', '-o', out],
    { stdio: ['ignore', 'ignore', 'pipe'] });
  const bytes = readFileSync(out);
  const report = await validator.validateBytes(new Uint8Array(bytes), { maxIssues: 0 });
  // the one info the validator gives any VRM: it does not know the VRMC_vrm extension
  const issues = report.issues.messages.filter((m) => !(m.code === 'UNSUPPORTED_EXTENSION' &&
    /VRMC_vrm/.test(m.message)));
  assert.deepEqual(issues.map((m) => `${m.code} ${m.pointer}`), []);
  const buf = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const loader = new GLTFLoader().register(nodeTextures(THREE));
  loader.register((parser) => new VRMLoaderPlugin(parser));
  const gltf = await new Promise((resolve, reject) => loader.parse(buf, '', resolve, reject));
  const vrm = gltf.userData.vrm;
  assert.ok(vrm, 'three-vrm recognises the file');
  assert.ok(vrm.humanoid.getRawBoneNode('leftHand'));
  assert.equal(gltf.animations.length, 1);
  assert.equal(gltf.animations[0].name, 'D');
});
