// The 3D studio: renderer, floor, lights, the dancers (the avatar GLB, one clone per dancer, or
// a mannequin built from the hello's skeleton when the hello has no avatar), camera presets and
// free orbit, and mirror mode.
//
// Poses: each frame gives every joint's rotation relative to its parent, relative to the bind
// pose of a skeleton with identity bind rotations. An avatar is driven through retarget.js (its
// bones found by VRM, Unity, Mixamo or Unreal names, its rest rotations kept, its hips at the
// frame's root); the mannequin's bones are that skeleton, so node.quaternion = q.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { clone as cloneSkinned } from 'three/addons/utils/SkeletonUtils.js';
import { samePose, slerpInto } from './playback.js';
import { findBones, Retarget } from './retarget.js';

// Per dancer: the leotard's colour on the avatar (the page's chips and tabs use a light tint of
// the same hue, style.css .c0-.c7), and the mannequin's body colour. The leotards are dark and
// the stage a mid grey (STAGE): the line of the back reads against it, and so do the pale tights
// (tests/viewer/poses.test.mjs measures both contrasts).
const LEOTARDS = [0x1f2a5c, 0x6e1a2c, 0x14503c, 0x46306e, 0x5e4210, 0x124c5c, 0x5e1842, 0x26262a];
const STAGE = { background: 0x5c5a64, floor: 0x6c6872, grid: [0x54505c, 0x625e6a] };
const MANNEQUIN = [0x9fb6e8, 0xe89fae, 0x9fdcc4, 0xc4ade8, 0xe8d09f, 0x9fd4e0, 0xe0a6cc, 0xcfcfcf];

export const PRESETS = {
  audience: { dir: [0, 0.12, 1], label: 'Audience' },
  behind: { dir: [0, 0.12, -1], label: 'Behind' },
  side: { dir: [-1, 0.1, 0], label: 'Side' },
  top: { dir: [0, 1, 0.0001], label: 'Top' },
};

// What each close-up frames: the joints, the margin above and below (metres).
const ARMS = ['chest', 'neck', 'head', 'leftShoulder', 'rightShoulder', 'leftUpperArm', 'rightUpperArm',
  'leftLowerArm', 'rightLowerArm', 'leftHand', 'rightHand', 'leftMiddleDistal', 'rightMiddleDistal'];
const LEGS = ['leftLowerLeg', 'rightLowerLeg', 'leftFoot', 'rightFoot', 'leftToes', 'rightToes'];
export const FOCUS = {
  whole: { joints: ['hips', 'spine', ...ARMS, 'leftUpperLeg', 'rightUpperLeg', ...LEGS], margin: 0.05 },
  arms: { joints: ARMS, margin: 0.12 },
  feet: { joints: LEGS, margin: 0.06 },
};
// A name label's foot above the head joint (labels.js places them there).
export const LABEL_ABOVE_HEAD_M = 0.24;
// Two dancers this far apart across the view are both seen whole (shoulder to shoulder).
const MIN_APART_M = 0.7;
// How far the body reaches beyond a joint, upwards: the top of the head, the fingertips.
const REACH = { head: 0.2, leftHand: 0.1, rightHand: 0.1 };
// Beyond the outermost joints of the whole piece's volume: the fingertips past the last finger
// joint (up), the skin's half width round the joints (across and along the view).
const PIECE_REACH = { up: 0.03, side: 0.04 };

export class Studio {
  constructor(container) {
    this.container = container;
    // A software rasteriser (SwiftShader, llvmpipe: a tablet without GPU drivers, headless
    // test browsers) cannot afford multisampling at full resolution: draw cheaper there.
    this.software = isSoftwareGL();
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.software, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(this.software ? 1 : Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.append(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(STAGE.background);
    this.scene.fog = new THREE.Fog(STAGE.background, 12, 30);
    this.camera = new THREE.PerspectiveCamera(32, 1, 0.05, 100);
    this.world = new THREE.Group(); // mirrored as a whole in mirror mode
    this.scene.add(this.world);
    this.#lights();
    this.#floor();
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.controls.target.set(0, 0.95, 0);
    this.controls.minDistance = 1.5;
    this.controls.maxDistance = 20;
    this.controls.maxPolarAngle = Math.PI * 0.495;
    this.controls.enabled = false;
    this.controls.addEventListener('start', () => {
      if (this.preset !== 'free') this.setPreset('free');
    });
    this.preset = 'audience';
    this.mirror = false;
    this.dancers = []; // {root, bones: Map(name -> Object3D), hips, shadow}
    this.jointNames = [];
    // what the camera frames (world, mirrored as shown): followed gently towards the goal
    this.box = new THREE.Box3(new THREE.Vector3(-0.5, 0, -0.3), new THREE.Vector3(0.5, 1.9, 0.3));
    this.boxGoal = this.box.clone();
    this.focusPart = 'whole';
    this.piece = null; // every dancer's volume over the whole piece (setPieceVolume)
    this.zoom = 1; // pinch or wheel on the stage, 1 = the volume fills the view
    this.tools = []; // the view's toolbars over the stage (setOverlays)
    this.labelPx = 0; // what a duet's name labels need above the heads
    this.v = new THREE.Vector3();
    this.firstPose = true;
    this.tween = null;
    this.q = new Float32Array(4);
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    this.#pinch();
  }

  // Two fingers (or the wheel) on the stage zoom the framed view, whatever the preset.
  #pinch() {
    const el = this.renderer.domElement;
    const pts = new Map();
    let d0 = 0;
    let z0 = 1;
    const spread = () => {
      const [a, b] = [...pts.values()];
      return Math.hypot(a.x - b.x, a.y - b.y);
    };
    el.addEventListener('pointerdown', (e) => {
      if (this.preset === 'free') return;
      pts.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (pts.size === 2) {
        d0 = spread();
        z0 = this.zoom;
      }
    });
    el.addEventListener('pointermove', (e) => {
      if (!pts.has(e.pointerId)) return;
      pts.set(e.pointerId, { x: e.clientX, y: e.clientY });
      if (pts.size === 2 && d0 > 0) this.setZoom(z0 * (spread() / d0));
    });
    const up = (e) => {
      pts.delete(e.pointerId);
      d0 = 0;
    };
    el.addEventListener('pointerup', up);
    el.addEventListener('pointercancel', up);
    el.addEventListener('wheel', (e) => {
      if (this.preset === 'free') return;
      e.preventDefault();
      this.setZoom(this.zoom * Math.exp(-e.deltaY * 0.0015));
    }, { passive: false });
  }

  /** The camera's volume at its goal at once (no easing). */
  settle() {
    this.box.copy(this.boxGoal);
    this.dirty = true;
  }

  /**
   * What lies over the picture: `tools` the view's toolbars ({x, y, w, h}, stage px), `labelPx`
   * the height a name label needs above a dancer's head (0: no labels). The volume is framed
   * clear of the toolbars (below them, or between them, whichever shows it larger), with room
   * for the labels above the highest head.
   */
  setOverlays({ tools = [], labelPx = 0 } = {}) {
    const same = labelPx === this.labelPx && tools.length === this.tools.length &&
      tools.every((t, i) => ['x', 'y', 'w', 'h'].every((k) => Math.abs(t[k] - this.tools[i][k]) < 1));
    if (same) return;
    this.tools = tools.map((t) => ({ ...t }));
    this.labelPx = labelPx;
    this.dirty = true;
  }

  setZoom(z) {
    this.zoom = Math.min(4, Math.max(0.5, z));
    this.dirty = true;
  }

  /**
   * The space the dancers take over the whole piece (the notation's per-dancer `volume`:
   * {min, max, head_y}, stage metres): the whole-body view frames it, so the camera stays put
   * while they travel, jump and raise their arms. Without volumes it frames the current pose.
   */
  setPieceVolume(volumes) {
    const list = (volumes || []).filter((v) => v && Array.isArray(v.min) && Array.isArray(v.max));
    if (!list.length) {
      this.piece = null;
    } else {
      const b = new THREE.Box3();
      let top = -Infinity;
      for (const v of list) {
        b.expandByPoint(new THREE.Vector3(...v.min)).expandByPoint(new THREE.Vector3(...v.max));
        top = Math.max(top, v.max[1] + PIECE_REACH.up, (v.head_y ?? -Infinity) + REACH.head);
      }
      b.max.y = top;
      b.min.y = Math.min(b.min.y, 0);
      this.pieceHeadY = Math.max(...list.map((v) => v.head_y ?? v.max[1]));
      b.expandByVector(new THREE.Vector3(PIECE_REACH.side, 0, PIECE_REACH.side));
      this.piece = b;
    }
    this.#measure();
    this.box.copy(this.boxGoal);
    this.dirty = true;
  }

  /** Frames 'whole' (the default), 'arms' or 'feet'. */
  setFocus(part) {
    this.focusPart = FOCUS[part] ? part : 'whole';
    this.zoom = 1;
    this.#measure();
    this.box.copy(this.boxGoal);
    this.dirty = true;
    if (this.preset !== 'free') this.#placeCamera(true);
  }

  #lights() {
    this.scene.add(new THREE.HemisphereLight(0xfff4e8, 0x3a3440, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 2.2);
    key.position.set(2.5, 5, 4);
    this.scene.add(key);
    const rim = new THREE.DirectionalLight(0xb8c8ff, 1.2);
    rim.position.set(-3, 3, -4);
    this.scene.add(rim);
    // a fill from the other side, so that the side and behind views are lit too
    const fill = new THREE.DirectionalLight(0xfff0e6, 1.3);
    fill.position.set(-4, 2.5, 1.5);
    this.scene.add(fill);
  }

  #floor() {
    const floor = new THREE.Mesh(
      new THREE.CircleGeometry(9, 64).rotateX(-Math.PI / 2),
      new THREE.MeshStandardMaterial({ color: STAGE.floor, roughness: 0.85 }),
    );
    this.world.add(floor);
    const grid = new THREE.GridHelper(12, 24, STAGE.grid[0], STAGE.grid[1]);
    grid.position.y = 0.002;
    grid.material.transparent = true;
    grid.material.opacity = 0.55;
    this.world.add(grid);
    // the front of the stage (the audience is +Z): a bright edge line
    const edge = new THREE.Mesh(
      new THREE.PlaneGeometry(6, 0.05).rotateX(-Math.PI / 2),
      new THREE.MeshBasicMaterial({ color: 0xd9a441 }),
    );
    edge.position.set(0, 0.004, 3);
    this.world.add(edge);
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.dirty = true;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (this.preset !== 'free') this.#placeCamera(false);
  }

  /** Builds one figure per dancer. avatarUrl null: the mannequin. */
  async setDancers(hello, avatarUrl) {
    for (const d of this.dancers) this.world.remove(d.root, d.shadow);
    this.dancers = [];
    this.jointNames = hello.skeleton.joints.map((j) => j.name);
    this.lastSample = null;
    this.firstPose = true;
    this.dirty = true;
    let template = null;
    let boneNames = null; // joint -> the template's node name (names are unique in a GLTFLoader scene)
    if (avatarUrl) {
      const gltf = await new GLTFLoader().loadAsync(new URL(avatarUrl, location.href).toString());
      const found = findBones(gltf, this.jointNames);
      if (found.error) throw new Error(`${avatarUrl}: ${found.error}`);
      template = gltf.scene;
      boneNames = new Map([...found.bones].map(([j, o]) => [j, o.name]));
    }
    hello.dancers.forEach((d, i) => {
      const root = template
        ? this.#cloneAvatar(template, LEOTARDS[i % LEOTARDS.length])
        : buildMannequin(hello.skeleton.joints, MANNEQUIN[i % MANNEQUIN.length]);
      const bones = new Map();
      if (boneNames) {
        for (const [j, name] of boneNames) bones.set(j, root.getObjectByName(name));
      } else {
        root.traverse((o) => {
          if (o.name && !bones.has(o.name)) bones.set(o.name, o);
        });
      }
      const retarget = boneNames ? new Retarget(root, bones, hello.skeleton.joints) : null;
      root.visible = false; // until its first frame
      const shadow = blobShadow();
      shadow.visible = false;
      this.world.add(root, shadow);
      this.dancers.push({ id: d.id, root, bones, hips: bones.get('hips'), shadow, retarget,
        pose: new Float32Array(4 * this.jointNames.length),
        nodes: this.jointNames.map((n) => bones.get(n) || null) });
    });
    // samples applied while the avatar loaded moved no figure: the next one must
    this.lastSample = null;
    this.dirty = true;
  }

  #cloneAvatar(template, colour) {
    const root = cloneSkinned(template);
    root.traverse((o) => {
      if (o.isMesh) {
        o.frustumCulled = false; // skinned bounds do not follow the pose
        const mats = Array.isArray(o.material) ? o.material : [o.material];
        const tinted = mats.map((m) => {
          if (!/leotard/i.test(m.name) || !m.color) return m;
          const c = m.clone();
          c.color.setHex(colour).convertSRGBToLinear();
          return c;
        });
        o.material = Array.isArray(o.material) ? tinted : tinted[0];
      }
    });
    return root;
  }

  /**
   * Applies an interpolated sample of the FrameBuffer: for each dancer record in the frames,
   * slerps a..b by alpha. Dancers not in the frame are hidden.
   */
  applySample(s) {
    if (!s) return false;
    // nothing moved (paused: the room still streams the same pose every tick): draw nothing
    if (this.lastSample && samePose(this.lastSample, s)) return false;
    this.lastSample = s;
    this.dirty = true;
    const seen = new Set();
    const bRecs = new Map(s.b.dancers.map((r) => [r.index, r]));
    let cx = 0, cz = 0, n = 0, minX = Infinity, maxX = -Infinity, minZ = Infinity, maxZ = -Infinity;
    for (const ra of s.a.dancers) {
      const d = this.dancers[ra.index];
      if (!d) continue;
      const rb = bRecs.get(ra.index) || ra;
      const t = rb === ra ? 0 : s.alpha;
      const qa = ra.rotations, qb = rb.rotations;
      for (let j = 0; j < d.nodes.length; j++) {
        slerpInto(qa, qb, 4 * j, t, this.q);
        d.pose.set(this.q, 4 * j);
        const node = d.nodes[j];
        if (node && !d.retarget) node.quaternion.set(this.q[0], this.q[1], this.q[2], this.q[3]);
      }
      const x = ra.root[0] + (rb.root[0] - ra.root[0]) * t;
      const y = ra.root[1] + (rb.root[1] - ra.root[1]) * t;
      const z = ra.root[2] + (rb.root[2] - ra.root[2]) * t;
      if (d.retarget) d.retarget.apply(d.pose, x, y, z);
      else if (d.hips) d.hips.position.set(x, y, z);
      d.shadow.position.set(x, 0.006, z);
      d.shadow.scale.setScalar(Math.max(0.55, 1.1 - Math.max(0, y - 0.9)));
      d.root.visible = d.shadow.visible = true;
      seen.add(ra.index);
      cx += x; cz += z; n++;
      minX = Math.min(minX, x); maxX = Math.max(maxX, x);
      minZ = Math.min(minZ, z); maxZ = Math.max(maxZ, z);
    }
    this.dancers.forEach((d, i) => {
      if (!seen.has(i)) d.root.visible = d.shadow.visible = false;
    });
    if (n) {
      this.#measure();
      if (this.firstPose) {
        this.firstPose = false;
        this.box.copy(this.boxGoal);
      }
    }
    return true;
  }

  // The volume the camera frames, from the shown dancers' joints as drawn (mirrored too; all
  // dancers, wherever they have travelled): the whole body from the floor to the fingertips or the top of the head,
  // the arms and head, or the feet and shins.
  #measure() {
    const box = this.boxGoal.makeEmpty();
    const v = this.v;
    this.world.updateMatrixWorld(true);
    this.centres = [];
    const whole = this.focusPart === 'whole' && this.piece;
    for (const d of this.dancers) {
      if (!d.root.visible) continue;
      if (d.hips) {
        d.hips.getWorldPosition(v);
        this.centres.push([v.x, v.z]);
      }
      // with the piece's volume: every joint, reaching up as the volume does (setPieceVolume),
      // so that a pose of the piece never leaves it and the camera stays put
      const names = whole ? this.jointNames : FOCUS[this.focusPart].joints;
      for (const name of names) {
        const b = d.bones.get(name);
        if (!b) continue;
        b.getWorldPosition(v);
        box.expandByPoint(v);
        const lift = whole ? (name === 'head' ? REACH.head : PIECE_REACH.up) : REACH[name];
        if (lift) box.expandByPoint(v.set(v.x, v.y + lift, v.z));
      }
    }
    if (box.isEmpty() && !whole) return;
    if (!box.isEmpty()) {
      if (this.focusPart !== 'arms') box.min.y = Math.min(box.min.y, 0); // the feet on the floor
      const side = whole ? PIECE_REACH.side : 0.18;
      box.expandByVector(v.set(side, whole ? 0 : FOCUS[this.focusPart].margin, side));
    }
    if (whole) {
      // the whole piece's volume (mirrored as drawn), and the pose if it goes beyond it (an
      // Effort changed live)
      const p = this.piece;
      const [x0, x1] = this.mirror ? [-p.max.x, -p.min.x] : [p.min.x, p.max.x];
      box.union(new THREE.Box3(new THREE.Vector3(x0, p.min.y, p.min.z), new THREE.Vector3(x1, p.max.y, p.max.z)));
      box.expandByVector(v.set(0, FOCUS.whole.margin, 0));
    }
  }

  /** The shown dancers' head joints' heights now (metres). */
  #headsY() {
    const v = this.v;
    return this.dancers.filter((d) => d.root.visible && d.bones.get('head')).map((d) => d.bones.get('head').getWorldPosition(v).y);
  }

  /** Screen positions (CSS px in the canvas) above each shown dancer's head, or null. */
  labelPositions() {
    const w = this.container.clientWidth, h = this.container.clientHeight;
    const v = new THREE.Vector3();
    return this.dancers.map((d) => {
      const head = d.bones.get('head');
      if (!d.root.visible || !head) return null;
      head.getWorldPosition(v);
      v.y += LABEL_ABOVE_HEAD_M;
      v.project(this.camera);
      if (v.z > 1 || v.z < -1) return null;
      return { x: (v.x * 0.5 + 0.5) * w, y: (-v.y * 0.5 + 0.5) * h };
    });
  }

  setPreset(name, animate = true) {
    this.preset = name;
    this.dirty = true;
    this.controls.enabled = name === 'free';
    if (name !== 'free') this.#placeCamera(animate);
  }

  setMirror(on) {
    this.mirror = on;
    this.dirty = true;
    this.world.scale.x = on ? -1 : 1;
    this.#measure();
    this.box.copy(this.boxGoal);
  }

  #presetPose() {
    const p = PRESETS[this.preset] || PRESETS.audience;
    const dir = this.#unhidden(new THREE.Vector3(...p.dir)).normalize();
    const fovV = THREE.MathUtils.degToRad(this.camera.fov);
    const fovH = 2 * Math.atan(Math.tan(fovV / 2) * this.camera.aspect);
    const size = this.box.getSize(this.v);
    const target = this.box.getCenter(new THREE.Vector3());
    const top = this.preset === 'top';
    let needH, needW, along;
    if (top) {
      needH = size.z + 0.6;
      needW = size.x + 0.6;
      along = 0;
      target.y = 0;
    } else {
      // the volume's height up the view, its extent across it; its depth along the view moves
      // the camera back by half of it, so that the dancer nearest the camera fits too
      const sideways = Math.abs(dir.x) > Math.abs(dir.z);
      needH = size.y;
      needW = sideways ? size.z : size.x;
      along = sideways ? size.x : size.z;
    }
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    // from above, the volume's top (the heads, raised arms) is nearer the camera than the floor
    const lift = top ? Math.max(0, this.box.max.y) : 0;
    // the camera's distance that shows a volume `height` high in heightPx of the stage and needW
    // wide in widthPx; k: the stage's px per metre at the volume's centre
    const fit = (height, heightPx = h, widthPx = w) => {
      const dist = Math.max((height * h) / heightPx / 2 / Math.tan(fovV / 2), (needW * w) / widthPx / 2 / Math.tan(fovH / 2)) / this.zoom + along / 2 + lift;
      return { dist, k: h / (2 * Math.tan(fovV / 2) * (dist - along / 2 - lift)) };
    };
    // a duet's name labels go above the highest head: the volume reaches up to them
    let raise = 0;
    if (!top && this.labelPx > 0 && this.focusPart === 'whole') {
      const headY = this.piece ? this.pieceHeadY : Math.max(...this.#headsY());
      if (Number.isFinite(headY)) raise = Math.max(0, headY + LABEL_ABOVE_HEAD_M + this.labelPx / fit(needH).k - this.box.max.y);
    }
    const height = needH + raise;
    // clear of the toolbars: below them at the full width, or between them at the full height
    const below = Math.max(0, ...this.tools.map((t) => t.y + t.h));
    let left = 0, right = w;
    for (const t of this.tools) {
      if (t.x + t.w / 2 < w / 2) left = Math.max(left, t.x + t.w);
      else right = Math.min(right, t.x);
    }
    const under = fit(height, Math.max(1, h - below), w);
    const between = right - left > 0.3 * w && !top ? fit(height, h, right - left) : null;
    const use = between && between.dist < under.dist ? between : under;
    const metres = 1 / use.k; // per px at the volume's centre
    target.y += raise / 2;
    if (use === under) {
      if (!top) target.y += (below * metres) / 2;
    } else {
      // the volume in the middle of the band between the toolbars: the view looks beside it
      const across = new THREE.Vector3().crossVectors(dir, new THREE.Vector3(0, 1, 0)).normalize(); // the view's left
      target.addScaledVector(across, ((left + right) / 2 - w / 2) * metres);
    }
    const { dist } = use;
    return { position: target.clone().addScaledVector(dir, dist), target };
  }

  // A view along the line between two dancers shows one behind the other: turn it about the
  // vertical, by as little as will do, until every two dancers stand apart across the view.
  #unhidden(dir) {
    const c = this.centres || [];
    if (c.length < 2 || Math.abs(dir.y) > 0.9) return dir;
    const apart = (yaw) => {
      const x = dir.x * Math.cos(yaw) + dir.z * Math.sin(yaw);
      const z = -dir.x * Math.sin(yaw) + dir.z * Math.cos(yaw);
      const n = Math.hypot(x, z) || 1;
      let least = Infinity;
      for (let i = 0; i < c.length; i++) {
        for (let j = i + 1; j < c.length; j++) {
          // the two dancers' distance across the view (perpendicular to it, on the floor)
          least = Math.min(least, Math.abs(((c[i][0] - c[j][0]) * z - (c[i][1] - c[j][1]) * x) / n));
        }
      }
      return least;
    };
    let best = 0;
    for (const deg of [0, 15, -15, 30, -30, 45, -45, 60, -60]) {
      const yaw = THREE.MathUtils.degToRad(deg);
      if (apart(yaw) >= MIN_APART_M) {
        best = yaw;
        break;
      }
      if (apart(yaw) > apart(best) + 0.05) best = yaw;
    }
    if (!best) return dir;
    return new THREE.Vector3(dir.x * Math.cos(best) + dir.z * Math.sin(best), dir.y, -dir.x * Math.sin(best) + dir.z * Math.cos(best));
  }

  #placeCamera(animate) {
    const to = this.#presetPose();
    if (!animate) {
      this.camera.position.copy(to.position);
      this.controls.target.copy(to.target);
      this.camera.lookAt(to.target);
      this.tween = null;
      return;
    }
    this.tween = { from: this.camera.position.clone(), fromT: this.controls.target.clone(), start: performance.now(), ms: 450 };
  }

  /** Draws the scene if anything changed since the last drawing; returns whether it drew. */
  render(now) {
    // the camera follows the volume gently: out quickly (nothing is cut off for long), in
    // slowly (a raised arm does not make the view pump), by time, not by frames drawn
    if (!this.boxGoal.isEmpty()) {
      const dt = Math.min(0.25, Math.max(0, (now - (this.lastNow ?? now)) / 1000));
      const grow = 1 - Math.exp(-dt * 6);
      const shrink = 1 - Math.exp(-dt * 1.2);
      let moved = false;
      for (const k of ['x', 'y', 'z']) {
        const lo = this.boxGoal.min[k] < this.box.min[k] ? grow : shrink;
        const hi = this.boxGoal.max[k] > this.box.max[k] ? grow : shrink;
        const dl = (this.boxGoal.min[k] - this.box.min[k]) * lo;
        const dh = (this.boxGoal.max[k] - this.box.max[k]) * hi;
        if (Math.abs(this.boxGoal.min[k] - this.box.min[k]) > 1e-3 || Math.abs(this.boxGoal.max[k] - this.box.max[k]) > 1e-3) {
          this.box.min[k] += dl;
          this.box.max[k] += dh;
          moved = true;
        }
      }
      if (moved) this.dirty = true;
    }
    this.lastNow = now;
    if (this.preset !== 'free') {
      const to = this.#presetPose();
      const moving = this.tween || to.position.distanceToSquared(this.camera.position) > 1e-8;
      if (!moving && !this.dirty) return false;
      if (this.tween) {
        const k = Math.min(1, (now - this.tween.start) / this.tween.ms);
        const e = k * k * (3 - 2 * k);
        this.camera.position.lerpVectors(this.tween.from, to.position, e);
        this.controls.target.lerpVectors(this.tween.fromT, to.target, e);
        if (k >= 1) this.tween = null;
      } else {
        this.camera.position.copy(to.position);
        this.controls.target.copy(to.target);
      }
      this.camera.lookAt(this.controls.target);
    } else if (!this.controls.update() && !this.dirty) {
      return false;
    }
    this.renderer.render(this.scene, this.camera);
    this.dirty = false;
    return true;
  }
}

function isSoftwareGL() {
  try {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return false;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? String(gl.getParameter(info.UNMASKED_RENDERER_WEBGL)) : '';
    const lose = gl.getExtension('WEBGL_lose_context');
    if (lose) lose.loseContext();
    return /swiftshader|llvmpipe|softpipe|software/i.test(name);
  } catch {
    return false;
  }
}

function blobShadow() {
  const c = document.createElement('canvas');
  c.width = c.height = 128;
  const g = c.getContext('2d');
  const grad = g.createRadialGradient(64, 64, 4, 64, 64, 62);
  grad.addColorStop(0, 'rgba(0,0,0,0.55)');
  grad.addColorStop(1, 'rgba(0,0,0,0)');
  g.fillStyle = grad;
  g.fillRect(0, 0, 128, 128);
  const tex = new THREE.CanvasTexture(c);
  const m = new THREE.Mesh(
    new THREE.PlaneGeometry(0.9, 0.9).rotateX(-Math.PI / 2),
    new THREE.MeshBasicMaterial({ map: tex, transparent: true, depthWrite: false }),
  );
  return m;
}

/**
 * A mannequin for hellos without an avatar: bones from the skeleton's offsets (world-aligned
 * rest translations; the bind rotations are identity), with capsules along every limb.
 */
export function buildMannequin(joints, colour) {
  const root = new THREE.Group();
  const mat = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.55, metalness: 0.05 });
  const jointMat = new THREE.MeshStandardMaterial({ color: new THREE.Color(colour).multiplyScalar(0.7), roughness: 0.6 });
  const nodes = joints.map((j) => {
    const b = new THREE.Bone();
    b.name = j.name;
    b.position.set(...j.offset);
    return b;
  });
  joints.forEach((j, i) => (j.parent === null ? root.add(nodes[i]) : nodes[j.parent].add(nodes[i])));
  const radius = (name) => {
    if (/Thumb|Index|Middle|Ring|Little/.test(name)) return 0;
    if (/UpperLeg/.test(name)) return 0.07;
    if (/LowerLeg/.test(name)) return 0.05;
    if (/Foot|Toes/.test(name)) return 0.035;
    if (/UpperArm/.test(name)) return 0.045;
    if (/LowerArm|Hand/.test(name)) return 0.035;
    if (/Shoulder/.test(name)) return 0.045;
    if (/neck/.test(name)) return 0.04;
    if (/spine|chest|hips/.test(name)) return 0.11;
    return 0.05;
  };
  const up = new THREE.Vector3(0, 1, 0);
  joints.forEach((j, i) => {
    if (j.parent === null) return;
    const parentName = joints[j.parent].name;
    const r = Math.min(radius(parentName), radius(j.name) || radius(parentName));
    const v = new THREE.Vector3(...j.offset);
    const len = v.length();
    if (r <= 0 || len < 1e-3) return;
    if (/Shoulder$/.test(j.name) && /chest/.test(parentName)) return; // the chest covers it
    const limb = new THREE.Mesh(new THREE.CapsuleGeometry(r, Math.max(0.001, len - r), 4, 12), mat);
    limb.position.copy(v).multiplyScalar(0.5);
    limb.quaternion.setFromUnitVectors(up, v.clone().normalize());
    nodes[j.parent].add(limb);
  });
  const byName = Object.fromEntries(joints.map((j, i) => [j.name, nodes[i]]));
  const add = (name, mesh, pos = [0, 0, 0]) => {
    if (!byName[name]) return;
    mesh.position.set(...pos);
    byName[name].add(mesh);
  };
  add('head', new THREE.Mesh(new THREE.SphereGeometry(0.105, 24, 16), mat), [0, 0.1, 0.01]);
  add('chest', new THREE.Mesh(new THREE.SphereGeometry(0.15, 20, 14).scale(1.15, 1, 0.7), mat), [0, 0.08, 0]);
  add('hips', new THREE.Mesh(new THREE.SphereGeometry(0.13, 20, 14).scale(1.15, 0.8, 0.75), mat), [0, 0, 0]);
  for (const side of ['left', 'right']) {
    add(`${side}Hand`, new THREE.Mesh(new THREE.SphereGeometry(0.045, 14, 10).scale(1.4, 0.6, 1), jointMat), [side === 'left' ? 0.05 : -0.05, 0, 0]);
    add(`${side}LowerLeg`, new THREE.Mesh(new THREE.SphereGeometry(0.055, 14, 10), jointMat));
    add(`${side}LowerArm`, new THREE.Mesh(new THREE.SphereGeometry(0.04, 14, 10), jointMat));
  }
  // a nose, so the facing reads from any side
  add('head', new THREE.Mesh(new THREE.ConeGeometry(0.02, 0.05, 10).rotateX(Math.PI / 2), jointMat), [0, 0.09, 0.115]);
  return root;
}
