// Drives any humanoid avatar (glTF / VRM 0.x / VRM 1.0, Mixamo, Unity or Unreal rig) with the
// room's poses: the same retargeting as the engine's exports (engine/avatar/rig.hpp).
//
// Bones are found as the engine's loader finds them (engine/skeleton/gltf_loader.hpp), first
// source that has every required bone wins: the VRMC_vrm humanoid, the VRM 0.x humanoid, the
// project's scene extras, VRM node names, Unity's names (any case and spacing), Mixamo's
// (three.js drops the ':' of "mixamorig:"), Unreal's. The frame's rotations are relative to the
// bind pose of a skeleton whose bind rotations are all the identity, in the project's space
// (+Y up, facing +Z, the floor at y = 0): skeleton = turn * avatar - (0, floor, 0), `turn` the
// quarter turn about +Y that makes the avatar face +Z (its left hip on +X) and `floor` its
// lowest bind-pose vertex. For a joint's world rotation W (the frame's rotations composed down
// the hello's parents), a mapped node takes the world rotation turn^-1 W turn B, B its bind
// world rotation: its own rest rotation is kept, only the motion is applied. Other nodes keep
// their rest transform; the hips node is moved to turn^-1 (root + (0, floor, 0)). Rotations
// are relative to the avatar's root object (the figure's root), which Retarget turns by `turn`
// and lowers by `floor` (its parent is the studio, at the origin); scales along the chains
// must be uniform.
import * as THREE from 'three';

const REQUIRED = ['hips', 'spine', 'head', 'leftUpperArm', 'leftLowerArm', 'leftHand',
  'rightUpperArm', 'rightLowerArm', 'rightHand', 'leftUpperLeg', 'leftLowerLeg', 'leftFoot',
  'rightUpperLeg', 'rightLowerLeg', 'rightFoot'];

const squeeze = (name) => name.replace(/^.*:/, '').replace(/[ _.\-]/g, '').toLowerCase();

// VRM 0.x (and Unity) thumbs are Proximal/Intermediate/Distal: VRM 1.0's Metacarpal/Proximal/Distal.
function vrm1Name(name) {
  const m = /^(left|right)Thumb(Proximal|Intermediate)$/.exec(name);
  if (!m) return name;
  return `${m[1]}Thumb${m[2] === 'Proximal' ? 'Metacarpal' : 'Proximal'}`;
}

function mixamoJoint(name) {
  const bare = name.replace(/^mixamorig\d*[:_]?/, '').replace(/^.*:/, '');
  const centre = { Hips: 'hips', Spine: 'spine', Spine2: 'chest', Neck: 'neck', Head: 'head' };
  if (centre[bare]) return centre[bare];
  const m = /^(Left|Right)(.*)$/.exec(bare);
  if (!m) return null;
  const side = m[1].toLowerCase();
  const limb = { Shoulder: 'Shoulder', Arm: 'UpperArm', ForeArm: 'LowerArm', Hand: 'Hand',
    UpLeg: 'UpperLeg', Leg: 'LowerLeg', Foot: 'Foot', ToeBase: 'Toes' };
  if (limb[m[2]]) return side + limb[m[2]];
  const f = /^Hand(Thumb|Index|Middle|Ring|Pinky)([123])$/.exec(m[2]);
  if (!f) return null;
  const finger = f[1] === 'Pinky' ? 'Little' : f[1];
  const parts = f[1] === 'Thumb' ? ['Metacarpal', 'Proximal', 'Distal'] : ['Proximal', 'Intermediate', 'Distal'];
  return `${side}${finger}${parts[Number(f[2]) - 1]}`;
}

function unrealJoint(name) {
  const q = squeeze(name);
  const centre = { pelvis: 'hips', neck01: 'neck', head: 'head' };
  if (centre[q]) return centre[q];
  const m = /^([a-z]+)(0[1-3])?(l|r)$/.exec(q);
  if (!m) return null;
  const side = m[3] === 'l' ? 'left' : 'right';
  const limb = { clavicle: 'Shoulder', upperarm: 'UpperArm', lowerarm: 'LowerArm', hand: 'Hand',
    thigh: 'UpperLeg', calf: 'LowerLeg', foot: 'Foot', ball: 'Toes' };
  if (!m[2]) return limb[m[1]] ? side + limb[m[1]] : null;
  const k = Number(m[2]) - 1;
  if (m[1] === 'thumb') return side + 'Thumb' + ['Metacarpal', 'Proximal', 'Distal'][k];
  const finger = { index: 'Index', middle: 'Middle', ring: 'Ring', pinky: 'Little' }[m[1]];
  return finger ? side + finger + ['Proximal', 'Intermediate', 'Distal'][k] : null;
}

/**
 * The avatar's bone for each joint name: {source, bones: Map joint -> Object3D}, or
 * {error} naming the required bones of the closest source that are missing.
 * @param {object} gltf GLTFLoader's result (its parser's JSON and associations are read)
 * @param {string[]} jointNames the hello's joint order
 */
export function findBones(gltf, jointNames) {
  const json = gltf.parser.json;
  const byIndex = new Map();
  gltf.scene.traverse((o) => {
    const a = gltf.parser.associations.get(o);
    if (a && a.nodes !== undefined && !byIndex.has(a.nodes)) byIndex.set(a.nodes, o);
  });
  const objects = [];
  gltf.scene.traverse((o) => objects.push(o));
  const known = new Set(jointNames);
  const fromTable = (pairs) => {
    const m = new Map();
    for (const [joint, node] of pairs)
      if (known.has(joint) && byIndex.has(node) && !m.has(joint)) m.set(joint, byIndex.get(node));
    return m;
  };
  const fromNames = (f) => {
    const m = new Map();
    for (const o of objects) {
      if (!o.isBone && !o.name) continue;
      const j = f(o.name || '');
      if (j && known.has(j) && !m.has(j)) m.set(j, o);
    }
    return m;
  };
  const unityThumbs = objects.some((o) => /^(left|right)thumbintermediate$/.test(squeeze(o.name || '')));
  const lower = new Map(jointNames.map((j) => [squeeze(j), j]));
  if (unityThumbs) {
    for (const side of ['left', 'right']) {
      lower.delete(`${side}thumbmetacarpal`);
      lower.delete(`${side}thumbproximal`);
      lower.set(`${side}thumbproximal`, `${side}ThumbMetacarpal`);
      lower.set(`${side}thumbintermediate`, `${side}ThumbProximal`);
    }
  }
  const vrm1 = json.extensions?.VRMC_vrm?.humanoid?.humanBones ?? {};
  const vrm0 = json.extensions?.VRM?.humanoid?.humanBones ?? [];
  const extras = (json.scenes ?? []).map((s) => s.extras?.humanoid?.humanBones).find(Boolean) ?? {};
  const sources = [
    ['VRMC_vrm', () => fromTable(Object.entries(vrm1).map(([k, v]) => [k, v.node]))],
    ['VRM 0.x', () => fromTable(vrm0.map((b) => [vrm1Name(b.bone), b.node]))],
    ['extras', () => fromTable(Object.entries(extras).map(([k, v]) => [k, v.node]))],
    ['VRM names', () => fromNames((n) => n)],
    ['Unity names', () => fromNames((n) => lower.get(squeeze(n)) ?? null)],
    ['Mixamo names', () => {
      const m = fromNames(mixamoJoint);
      if (!m.has('chest')) {
        const spine1 = objects.find((o) => /^(mixamorig\d*[:_]?)?Spine1$/.test(o.name || ''));
        if (spine1) m.set('chest', spine1);
      }
      return m;
    }],
    ['Unreal names', () => {
      const m = fromNames(unrealJoint);
      const spines = objects.filter((o) => /^spine0\d$/.test(squeeze(o.name || '')))
        .sort((a, b) => squeeze(a.name).localeCompare(squeeze(b.name)));
      if (spines.length) {
        m.set('spine', spines[0]);
        const clav = m.get('leftShoulder');
        const chest = spines.slice(1).find((s) => clav && clav.parent === s) ?? (spines.length > 1 ? spines[spines.length - 1] : null);
        if (chest) m.set('chest', chest);
      }
      return m;
    }],
  ];
  let closest = null;
  for (const [source, make] of sources) {
    const bones = make();
    const missing = REQUIRED.filter((j) => !bones.has(j));
    if (!missing.length) return { source, bones };
    if (!closest || missing.length < closest.missing.length) closest = { source, missing };
  }
  return { error: `not a humanoid: no bone for ${closest.missing.join(', ')}` };
}

export class Retarget {
  /**
   * @param {THREE.Object3D} root the avatar's root (gltf.scene or a clone), in its bind pose
   * @param {Map<string, THREE.Object3D>} bones joint name -> node, under `root`
   * @param {{name: string, parent: number|null}[]} joints the hello's skeleton.joints
   */
  constructor(root, bones, joints) {
    this.root = root;
    this.parents = joints.map((j) => j.parent);
    root.updateMatrixWorld(true);
    const toRoot = new THREE.Matrix4().copy(root.matrixWorld).invert();
    const rel = (o) => new THREE.Matrix4().multiplyMatrices(toRoot, o.matrixWorld);
    const rotOf = (m) => {
      const q = new THREE.Quaternion();
      m.decompose(new THREE.Vector3(), q, new THREE.Vector3());
      return q;
    };
    // bones by joint index, and each mapped node's joint
    this.nodes = joints.map((j) => bones.get(j.name) ?? null);
    this.jointOf = new Map();
    this.nodes.forEach((n, j) => { if (n) this.jointOf.set(n, j); });
    this.bind = this.nodes.map((n) => (n ? rotOf(rel(n)) : null));
    // parents first: the order in which rotations are set
    this.order = this.nodes.map((n, j) => [n, j]).filter(([n]) => n)
      .sort(([a], [b]) => depth(a) - depth(b)).map(([, j]) => j);
    // the quarter turn about +Y that puts the left hip on +X
    const pos = (name) => new THREE.Vector3().setFromMatrixPosition(rel(bones.get(name)));
    const lr = pos('leftUpperLeg').sub(pos('rightUpperLeg'));
    const yaw = Math.round(Math.atan2(-lr.z, lr.x) / (Math.PI / 2)) * (Math.PI / 2);
    this.turn = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), yaw);
    this.back = this.turn.clone().invert();
    // the floor: the lowest vertex of the bind pose (skinned meshes through their bind matrices)
    let floor = Infinity;
    const v = new THREE.Vector3();
    root.traverse((o) => {
      if (!o.isMesh) return;
      const p = o.geometry.getAttribute('position');
      for (let i = 0; i < p.count; i++) {
        v.fromBufferAttribute(p, i);
        if (o.isSkinnedMesh) o.applyBoneTransform(i, v);
        v.applyMatrix4(o.matrixWorld).applyMatrix4(toRoot).applyQuaternion(this.turn);
        floor = Math.min(floor, v.y);
      }
    });
    if (!Number.isFinite(floor)) floor = 0;
    this.floor = floor;
    const hips = this.nodes[0];
    this.hips = hips;
    this.hipsParent = hips.parent === root || !hips.parent
      ? new THREE.Matrix4() : rel(hips.parent).invert();
    this.world = joints.map(() => new THREE.Quaternion());
    this.posed = this.nodes.map(() => new THREE.Quaternion());
    this.tmp = new THREE.Quaternion();
    this.tmp2 = new THREE.Quaternion();
    this.v = new THREE.Vector3();
    // last (the bind transforms above are relative to the root): the root carries the avatar
    // into the project's space, turned and standing on the floor
    root.quaternion.copy(this.turn);
    root.position.set(0, -floor, 0);
    root.scale.set(1, 1, 1);
    root.updateMatrixWorld(true);
  }

  /**
   * Poses the avatar. `rot` holds the joints' local rotations [x, y, z, w] × J (relative to the
   * bind pose, the hello's order), `x, y, z` the root's position.
   */
  apply(rot, x, y, z) {
    const { world, parents } = this;
    for (let j = 0; j < world.length; j++) {
      const q = this.tmp.set(rot[4 * j], rot[4 * j + 1], rot[4 * j + 2], rot[4 * j + 3]);
      if (parents[j] === null || parents[j] === undefined) world[j].copy(q);
      else world[j].multiplyQuaternions(world[parents[j]], q);
    }
    for (const j of this.order) {
      const node = this.nodes[j];
      // the node's world rotation: turn^-1 W turn B
      const target = this.posed[j].copy(this.back).multiply(world[j]).multiply(this.turn).multiply(this.bind[j]);
      const parentWorld = this.#posedWorld(node.parent, this.tmp2);
      node.quaternion.copy(parentWorld.invert().multiply(target));
    }
    this.v.set(x, y + this.floor, z).applyQuaternion(this.back).applyMatrix4(this.hipsParent);
    this.hips.position.copy(this.v);
  }

  // The posed world rotation (relative to the root) of `o`, whose mapped ancestors are posed.
  #posedWorld(o, out) {
    const chain = [];
    let p = o;
    while (p && p !== this.root && !this.jointOf.has(p)) {
      chain.push(p);
      p = p.parent;
    }
    if (p && p !== this.root) out.copy(this.posed[this.jointOf.get(p)]);
    else out.identity();
    for (let i = chain.length - 1; i >= 0; i--) out.multiply(chain[i].quaternion);
    return out;
  }
}

function depth(o) {
  let d = 0;
  for (let p = o.parent; p; p = p.parent) d++;
  return d;
}
