// The exports read by the loaders people use: three.js GLTFLoader and BVHLoader (the same code a
// page runs), and Blender's BVH rule for the root written out below. Run with
//   ARABESQUE_BIN=build/server/arabesque node --test tests/node/exports.test.mjs
// Checks: a multi-dancer GLB gives one skeleton per dancer under its own root, each animated by
// the first clip; the GLB's keys and the BVH's frames are the same frame grid; the BVH and the
// GLB put every joint at the same world position at the same time; three.js and Blender read the
// BVH root at the same place.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { nodeTextures } from './node-textures.mjs';

let THREE, GLTFLoader, BVHLoader, VRMLoaderPlugin;
try {
  THREE = await import('three');
  ({ GLTFLoader } = await import('three/examples/jsm/loaders/GLTFLoader.js'));
  ({ BVHLoader } = await import('three/examples/jsm/loaders/BVHLoader.js'));
  ({ VRMLoaderPlugin } = await import('@pixiv/three-vrm'));
} catch {
  console.error('exports.test: three or @pixiv/three-vrm is missing; run npm ci in tests/node');
  process.exit(process.env.CI ? 1 : 77);
}

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../..');
const bin = process.env.ARABESQUE_BIN;
if (!bin) {
  console.error('exports.test: set ARABESQUE_BIN to the arabesque program');
  process.exit(2);
}
const score = path.join(root, 'tests/engine/exports/data/duet.bmn');
const FPS = 24;
const work = mkdtempSync(path.join(tmpdir(), 'arabesque-exports-'));
process.on('exit', () => rmSync(work, { recursive: true, force: true }));

function exportFile(name, ...args) {
  return exportScore(score, name, ...args);
}

function exportScore(file, name, ...args) {
  const out = path.join(work, name);
  execFileSync(bin, ['export', file, '-o', out, '--fps', String(FPS), ...args], {
    stdio: ['ignore', 'ignore', 'pipe'],
  });
  return readFileSync(out);
}

function parseGlb(bytes, vrm = false) {
  const buf = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const loader = new GLTFLoader().register(nodeTextures(THREE));
  if (vrm) loader.register((parser) => new VRMLoaderPlugin(parser));
  return new Promise((resolve, reject) => loader.parse(buf, '', resolve, reject));
}

const glb = await parseGlb(exportFile('duet.glb'));
const dancerIds = glb.parser.json.scenes[0].extras.dancers.map((d) => d.id);
const bvhText = Object.fromEntries(
  dancerIds.map((id) => [id, exportFile(`${id}.bvh`, '--dancer', id).toString('utf8')]),
);

// The joint name of a GLB bone: "<dancer>_<VRM name>" in a multi-dancer file.
const jointName = (name) => name.slice(name.lastIndexOf('_') + 1);

// One skeleton per skin: GLTFLoader makes a SkinnedMesh per primitive (material), each with its
// own Skeleton object over the skin's bones; they are told apart by their bones.
function skeletons(scene) {
  const byRoot = new Map();
  scene.traverse((o) => {
    if (!o.isSkinnedMesh) return;
    const s = byRoot.get(o.skeleton.bones[0]);
    if (s) assert.deepEqual(s.bones, o.skeleton.bones, 'the primitives of a skin share its bones');
    else byRoot.set(o.skeleton.bones[0], o.skeleton);
  });
  return [...byRoot.values()];
}

function worldPositions(bones) {
  const out = new Map();
  for (const b of bones) {
    if (b.name === 'ENDSITE' || b.name === '') continue;
    out.set(jointName(b.name), new THREE.Vector3().setFromMatrixPosition(b.matrixWorld));
  }
  return out;
}

test('a duet gives one skeleton per dancer, each under its own root node', () => {
  assert.equal(dancerIds.length, 2);
  const skins = skeletons(glb.scene);
  assert.equal(skins.length, 2);
  const seen = new Set();
  for (const [k, skeleton] of skins.entries()) {
    const bones = skeleton.bones;
    assert.equal(bones.length, 51);
    for (const b of bones) {
      assert.ok(!seen.has(b), `bone ${b.name} in two skeletons`);
      seen.add(b);
    }
    // names as written: unique in the file, no "_1" suffixes from the loader
    const hips = bones[0];
    assert.equal(hips.name, `${dancerIds[k]}_hips`);
    assert.equal(hips.parent.name, THREE.PropertyBinding.sanitizeNodeName(`dancer ${dancerIds[k]}`));
    assert.ok(!hips.parent.isBone);
    assert.equal(hips.parent.parent, glb.scene);
  }
  const names = [];
  glb.scene.traverse((o) => names.push(o.name));
  assert.equal(new Set(names).size, names.length, 'node names are unique');
});

test('the first clip animates every dancer; each dancer also has its own clip', () => {
  assert.equal(glb.animations.length, 1 + dancerIds.length);
  assert.equal(glb.animations[0].name, 'all dancers');
  dancerIds.forEach((id, k) => assert.equal(glb.animations[1 + k].name, id));
  const mixer = new THREE.AnimationMixer(glb.scene);
  const action = mixer.clipAction(glb.animations[0]);
  action.play();
  // every track binds to a node of the scene
  for (const t of glb.animations[0].tracks) {
    const node = THREE.PropertyBinding.findNode(glb.scene, t.name.slice(0, t.name.lastIndexOf('.')));
    assert.ok(node, `track ${t.name} binds to nothing`);
  }
  const skins = skeletons(glb.scene);
  mixer.setTime(0);
  glb.scene.updateMatrixWorld(true);
  const start = skins.map((s) => worldPositions(s.bones));
  const moved = skins.map(() => 0);
  for (let t = 0.5; t < glb.animations[0].duration; t += 0.5) {
    mixer.setTime(t);
    glb.scene.updateMatrixWorld(true);
    skins.forEach((s, k) => {
      const now = worldPositions(s.bones);
      for (const [name, p] of now) moved[k] = Math.max(moved[k], p.distanceTo(start[k].get(name)));
    });
  }
  skins.forEach((s, k) => assert.ok(moved[k] > 0.1, `dancer ${dancerIds[k]} does not move`));
});

// A clip played once, holding its last pose (a looping clip wraps its last frame to time 0);
// seek(t) poses the mixer's root at time t, in any order.
function play(mixer, clip) {
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);
  action.clampWhenFinished = true;
  action.play();
  return (t) => {
    action.paused = false;  // a finished LoopOnce action pauses itself
    action.enabled = true;
    mixer.setTime(t);
  };
}

// BVH text: the ROOT's OFFSET, the frame count, the frame time and each frame's values.
function bvhNumbers(text) {
  const offset = text.match(/ROOT hips\s*\{\s*OFFSET\s+(\S+)\s+(\S+)\s+(\S+)/).slice(1).map(Number);
  const frames = Number(text.match(/Frames:\s*(\d+)/)[1]);
  const frameTime = Number(text.match(/Frame Time:\s*(\S+)/)[1]);
  const rows = text.split('Frame Time:')[1].split('\n').slice(1).filter((l) => l.trim() !== '');
  return { offset, frames, frameTime, rows: rows.map((r) => r.trim().split(/\s+/).map(Number)) };
}

test('GLB keys and BVH frames are the same frame grid, frame 0 at time 0', () => {
  const times = glb.animations[0].tracks[0].times;
  for (const id of dancerIds) {
    const b = bvhNumbers(bvhText[id]);
    assert.equal(b.frames, times.length, 'one BVH frame per GLB key');
    assert.equal(b.rows.length, b.frames);
    assert.ok(Math.abs(b.frameTime - 1 / FPS) < 1e-9, `Frame Time ${b.frameTime}`);
  }
  for (const t of glb.animations[0].tracks) {
    assert.equal(t.times.length, times.length);
    t.times.forEach((v, i) => assert.equal(v, Math.fround(i / FPS), `${t.name} key ${i}`));
  }
  const ex = glb.parser.json.scenes[0].extras;
  assert.equal(ex.fps, FPS);
  assert.equal(ex.frame_start, 0);
  assert.equal(ex.frame_end, times.length - 1);
  assert.ok(ex.markers.length > 0);
});

// Blender's importer (io_anim_bvh): a rest bone at the OFFSET, pose location = channels - OFFSET,
// so the root's world position is OFFSET + (channels - OFFSET). three.js adds the channels to
// the OFFSET. Both must land where the GLB puts the hips.
test('three.js and Blender read the BVH root at the same world position', () => {
  for (const id of dancerIds) {
    const b = bvhNumbers(bvhText[id]);
    const bvh = new BVHLoader().parse(bvhText[id]);
    const group = new THREE.Group();
    group.add(bvh.skeleton.bones[0]);
    const seek = play(new THREE.AnimationMixer(group), bvh.clip);
    for (let f = 0; f < b.frames; f += 5) {
      seek(f * b.frameTime);
      group.updateMatrixWorld(true);
      const three = new THREE.Vector3().setFromMatrixPosition(bvh.skeleton.bones[0].matrixWorld);
      const channels = b.rows[f].slice(0, 3);
      const blender = channels.map((c, k) => b.offset[k] + (c - b.offset[k]));
      for (let k = 0; k < 3; ++k)
        assert.ok(Math.abs(three.getComponent(k) - blender[k]) < 1e-5,
          `dancer ${id} frame ${f}: three.js ${three.toArray()} Blender ${blender}`);
    }
  }
});

test('BVH and GLB put every joint at the same world position at the same time', () => {
  const skins = skeletons(glb.scene);
  const seekGlb = play(new THREE.AnimationMixer(glb.scene), glb.animations[0]);
  let worst = 0;
  dancerIds.forEach((id, k) => {
    const b = bvhNumbers(bvhText[id]);
    const bvh = new BVHLoader().parse(bvhText[id]);
    const group = new THREE.Group();
    group.add(bvh.skeleton.bones[0]);
    const seek = play(new THREE.AnimationMixer(group), bvh.clip);
    for (let f = 0; f < b.frames; f += 3) {
      const t = f * b.frameTime;
      seek(t);
      group.updateMatrixWorld(true);
      seekGlb(t);
      glb.scene.updateMatrixWorld(true);
      const fromBvh = worldPositions(bvh.skeleton.bones);
      const fromGlb = worldPositions(skins[k].bones);
      assert.equal(fromBvh.size, 51);
      for (const [name, p] of fromGlb) {
        const q = fromBvh.get(name);
        assert.ok(q, `BVH has no ${name}`);
        const d = p.distanceTo(q);
        worst = Math.max(worst, d);
        assert.ok(d < 1e-4, `dancer ${id} ${name} frame ${f}: GLB ${p.toArray()} BVH ${q.toArray()}`);
      }
    }
  });
  console.log(`worst joint distance BVH vs GLB: ${(worst * 1000).toFixed(4)} mm`);
});

// @pixiv/three-vrm, the loader VRM tools on the web use: a one-dancer export is a VRM 1.0 model
// with the whole humanoid and a licence; a duet is not (a VRM is one avatar).
test('a one-dancer export loads as a VRM 1.0 with its humanoid and licence', async () => {
  const solo = await parseGlb(exportFile('A.glb', '--dancer', dancerIds[0]), true);
  const vrm = solo.userData.vrm;
  assert.ok(vrm, 'three-vrm did not recognise the file');
  assert.equal(vrm.meta.metaVersion, '1');
  assert.ok(vrm.meta.licenseUrl.startsWith('https://vrm.dev/licenses/1.0'));
  assert.ok(vrm.meta.authors.length > 0);
  const bones = solo.parser.json.extensions.VRMC_vrm.humanoid.humanBones;
  assert.equal(Object.keys(bones).length, 51);
  for (const name of Object.keys(bones)) {
    const node = vrm.humanoid.getRawBoneNode(name);
    assert.ok(node, `three-vrm has no ${name}`);
    assert.equal(node.name, name);
  }
  const hips = vrm.humanoid.getRawBoneNode('hips');
  const seek = play(new THREE.AnimationMixer(solo.scene), solo.animations[0]);
  seek(0);
  solo.scene.updateMatrixWorld(true);
  const y0 = hips.getWorldPosition(new THREE.Vector3()).y;
  assert.ok(y0 > 0.8 && y0 < 1.1, `hips at ${y0} m`);

  const duet = await parseGlb(exportFile('duet-vrm.glb'), true);
  assert.equal(duet.userData.vrm ?? null, null);
});

// Issue 16, item 5: the mesh has texture coordinates, so a costume texture can be applied to the
// exported dancers and to the bare avatar.
test('every skinned mesh carries texture coordinates in [0, 1]', async () => {
  const avatarFile = path.join(work, 'avatar.glb');
  execFileSync(bin, ['avatar', '-o', avatarFile], { stdio: ['ignore', 'ignore', 'pipe'] });
  const avatar = await parseGlb(readFileSync(avatarFile));
  for (const gltf of [glb, avatar]) {
    let meshes = 0;
    gltf.scene.traverse((o) => {
      if (!o.isSkinnedMesh) return;
      ++meshes;
      const uv = o.geometry.getAttribute('uv');
      assert.ok(uv, `${o.name} has no uv attribute`);
      assert.equal(uv.count, o.geometry.getAttribute('position').count);
      assert.equal(uv.itemSize, 2);
      let lo = Infinity, hi = -Infinity;
      for (const x of uv.array) {
        lo = Math.min(lo, x);
        hi = Math.max(hi, x);
      }
      assert.ok(lo >= 0 && hi <= 1, `${o.name}: uv in [${lo}, ${hi}]`);
      assert.ok(hi - lo > 0.5, `${o.name}: the atlas is used (uv span ${hi - lo})`);
      assert.equal(o.material.map?.name, 'costume', `${o.name} reads the costume texture`);
    });
    assert.ok(meshes > 0);
  }
});
