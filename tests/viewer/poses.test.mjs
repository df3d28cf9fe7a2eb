// Renders key poses of every bundled score (scores/*.bmn) in Debian's Chromium against the real
// `arabesque serve` ($ARABESQUE_BIN), from the audience and from the side, with the skinned
// default avatar, and checks every picture.
//
// Pictures: $ARABESQUE_POSE_ARTIFACTS (default tests/artifacts/poses/), one PNG per key pose and
// view, named <score>-k<index>-<bar>.<count>-<view>.png. Which key poses: $ARABESQUE_POSES =
// "all" (every key pose of every score: about ten minutes) or a number N (default 3): N key
// poses per score, the middles of N equal parts of its key poses. The page is
// $ARABESQUE_POSE_VIEWPORT (default 1024x768) in size; $ARABESQUE_POSE_SCORES (e.g. "01,04")
// draws only the scores whose file names start so.
//
// Each picture is drawn twice with the same camera: once as the viewer draws it (saved), once
// as an id pass (every avatar material in a flat id colour, nothing else drawn) read back from a
// render target. The checks, per picture:
//   - the dancers are in frame: the silhouette touches no edge of the picture;
//   - the picture is not blank: the silhouette covers a sane share of it and is drawn in many
//     colours that are not the stage's;
//   - the silhouette follows the skeleton: every joint projects inside the silhouette's box,
//     and the box reaches no farther than 25 cm beyond the joints' box (no stretched skin);
//   - the costume reads against the stage: the leotard's mean colour has a luminance contrast
//     ratio (WCAG) of at least 2.5 with the stage around the dancer, the tights' at least 2;
//   - nothing of the legs shows through the leotard: from the audience, with both thighs down, no
//     tights pixel in the trunk above the hip joints.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdirSync, mkdtempSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { PNG } from 'pngjs';

import { repo, startStudio } from './harness.mjs';

const artifacts = process.env.ARABESQUE_POSE_ARTIFACTS || join(repo, 'tests', 'artifacts', 'poses');
const WHICH = process.env.ARABESQUE_POSES || '3';
const VIEWS = ['audience', 'side'];
// The page's size ($ARABESQUE_POSE_VIEWPORT, e.g. 1600x1200, for closer looks).
const [WIDTH, HEIGHT] = (process.env.ARABESQUE_POSE_VIEWPORT || '1024x768').split('x').map(Number);
// Material ids of the id pass, by material name (engine/avatar: skin, leotard, tights, pointe
// shoes, hair, lips); 0 is the stage.
const MATERIALS = { skin: 1, leotard: 2, tights: 3, 'pointe shoes': 4, hair: 5, lips: 6 };

// The bundled scores and the canonical positions (tests/viewer/canonical/: every named arm
// position, the closed feet, demi-pointe, retiré, the arabesques), served together.
const SOURCES = [join(repo, 'scores'), join(repo, 'tests', 'viewer', 'canonical')];
const bundled = mkdtempSync(join(tmpdir(), 'arabesque-poses-scores-'));
for (const dir of SOURCES)
  for (const f of readdirSync(dir).filter((n) => n.endsWith('.bmn'))) copyFileSync(join(dir, f), join(bundled, f));
const scores = readdirSync(bundled).filter((f) => f.endsWith('.bmn')).sort()
  .map((f) => basename(f, '.bmn'))
  .filter((n) => !process.env.ARABESQUE_POSE_SCORES || process.env.ARABESQUE_POSE_SCORES.split(',').some((p) => n.startsWith(p)));

let studio;
let server;
let context;
let page;
const errors = [];

before(async () => {
  studio = await startStudio({ bundled });
  server = studio.server;
  mkdirSync(artifacts, { recursive: true });
  // one page for every score (the page's modules and the avatar come from its cache)
  context = await studio.browser.newContext({ viewport: { width: WIDTH, height: HEIGHT }, deviceScaleFactor: 1 });
  page = await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
});

after(async () => {
  if (context) await context.close();
  if (studio) await studio.stop();
  rmSync(bundled, { recursive: true, force: true });
});

/** Indices of the key poses to draw out of n. */
function pick(n) {
  if (WHICH === 'all') return [...Array(n).keys()];
  const k = Number(WHICH);
  if (!Number.isInteger(k) || k < 1) throw new Error(`ARABESQUE_POSES must be "all" or a positive integer, not "${WHICH}"`);
  if (k >= n) return [...Array(n).keys()];
  // the middles of k equal parts of the score (one: its middle key pose)
  return [...new Set([...Array(k).keys()].map((i) => Math.floor(((i + 0.5) * n) / k)))];
}

// Draws the id pass with the viewer's own renderer and camera; returns the ids (one byte per
// pixel, top row first, base64), the size, each shown dancer's projected joints (pixels) and
// how many pixels one metre spans at the first dancer's hips.
async function idPass(page) {
  return page.evaluate(async (MATERIALS) => {
    const THREE = await import('three');
    const st = window.__arabesque.room.studio;
    const { renderer, scene, camera } = st;
    const size = renderer.getDrawingBufferSize(new THREE.Vector2());
    const w = size.x, h = size.y;
    const rt = new THREE.WebGLRenderTarget(w, h);
    const roots = new Set(st.dancers.map((d) => d.root));
    const hidden = [];
    for (const o of st.world.children) {
      if (!roots.has(o) && o.visible) { o.visible = false; hidden.push(o); }
    }
    const background = scene.background, fog = scene.fog;
    scene.background = new THREE.Color(0, 0, 0);
    scene.fog = null;
    const swapped = [];
    const flat = new Map();
    const idMaterial = (m) => {
      const id = MATERIALS[m.name] || 7;
      if (!flat.has(id)) flat.set(id, new THREE.MeshBasicMaterial({ color: new THREE.Color().setRGB((id * 30) / 255, 0, 0, THREE.LinearSRGBColorSpace) }));
      return flat.get(id);
    };
    for (const d of st.dancers) {
      d.root.traverse((o) => {
        if (!o.isMesh) return;
        swapped.push([o, o.material]);
        o.material = Array.isArray(o.material) ? o.material.map(idMaterial) : idMaterial(o.material);
      });
    }
    const buf = new Uint8Array(w * h * 4);
    try {
      renderer.setRenderTarget(rt);
      renderer.render(scene, camera);
      renderer.readRenderTargetPixels(rt, 0, 0, w, h, buf);
    } finally {
      renderer.setRenderTarget(null);
      for (const [o, m] of swapped) o.material = m;
      for (const o of hidden) o.visible = true;
      scene.background = background;
      scene.fog = fog;
      rt.dispose();
      for (const m of flat.values()) m.dispose();
      st.dirty = true;
    }
    let bin = '';
    for (let y = h - 1; y >= 0; y--) {
      let row = '';
      for (let x = 0; x < w; x++) row += String.fromCharCode(Math.round(buf[(y * w + x) * 4] / 30));
      bin += row;
    }
    const v = new THREE.Vector3();
    const project = (p) => {
      v.copy(p).project(camera);
      return [(v.x * 0.5 + 0.5) * w, (-v.y * 0.5 + 0.5) * h];
    };
    const dancers = st.dancers.filter((d) => d.root.visible).map((d) => {
      const joints = {};
      for (const [name, node] of d.bones) {
        if (node.isBone || st.jointNames.includes(name)) joints[name] = project(node.getWorldPosition(new THREE.Vector3()));
      }
      return joints;
    });
    let metre = 0;
    const first = st.dancers.find((d) => d.root.visible);
    if (first && first.hips) {
      const p = first.hips.getWorldPosition(new THREE.Vector3());
      const a = project(p), b = project(p.clone().add(new THREE.Vector3(0, 1, 0)));
      metre = Math.hypot(a[0] - b[0], a[1] - b[1]);
    }
    return { w, h, ids: btoa(bin), dancers, metre };
  }, MATERIALS);
}

// WCAG relative luminance of an sRGB colour (0..255 each) and the contrast ratio of two.
function luminance([r, g, b]) {
  const c = (x) => {
    const s = x / 255;
    return s <= 0.04045 ? s / 12.92 : ((s + 0.055) / 1.055) ** 2.4;
  };
  return 0.2126 * c(r) + 0.7152 * c(g) + 0.0722 * c(b);
}
const contrast = (a, b) => {
  const [la, lb] = [luminance(a), luminance(b)].sort((x, y) => y - x);
  return (la + 0.05) / (lb + 0.05);
};

/** The checks above, on one picture; returns a summary for the log. */
function check(name, view, png, pass) {
  const failures = [];
  const expect = (ok, message) => {
    if (!ok) failures.push(message);
    return ok;
  };
  const img = PNG.sync.read(png);
  const { w, h } = pass;
  assert.equal(img.width, w, `${name}: the screenshot is the drawing buffer's size`);
  assert.equal(img.height, h, `${name}: the screenshot is the drawing buffer's size`);
  const ids = Buffer.from(pass.ids, 'base64');
  assert.equal(ids.length, w * h);
  let minX = w, minY = h, maxX = -1, maxY = -1, area = 0;
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      if (!ids[y * w + x]) continue;
      area++;
      if (x < minX) minX = x;
      if (x > maxX) maxX = x;
      if (y < minY) minY = y;
      if (y > maxY) maxY = y;
    }
  }
  expect(area > 0.01 * w * h, `${name}: a dancer is drawn (${area} px of ${w * h})`);
  expect(minX > 1 && minY > 1 && maxX < w - 2 && maxY < h - 2,
    `${name}: the dancers are in frame: silhouette x ${minX}..${maxX}, y ${minY}..${maxY} of ${w}×${h}`);
  const tall = (maxY - minY) / h;
  expect(tall > 0.3 && tall < 0.97, `${name}: the silhouette is ${(tall * 100).toFixed(0)} % of the picture's height`);

  // the skeleton and the skin agree
  const margin = 0.25 * pass.metre;
  expect(pass.metre > 50, `${name}: one metre spans ${pass.metre} px`);
  let jx0 = Infinity, jy0 = Infinity, jx1 = -Infinity, jy1 = -Infinity;
  for (const joints of pass.dancers) {
    for (const [joint, [x, y]] of Object.entries(joints)) {
      expect(x >= minX - 4 && x <= maxX + 4 && y >= minY - 4 && y <= maxY + 4,
        `${name}: joint ${joint} (${x.toFixed(0)}, ${y.toFixed(0)}) projects inside the silhouette's box ${minX}..${maxX} × ${minY}..${maxY}`);
      jx0 = Math.min(jx0, x); jy0 = Math.min(jy0, y); jx1 = Math.max(jx1, x); jy1 = Math.max(jy1, y);
    }
  }
  expect(minX > jx0 - margin && maxX < jx1 + margin && minY > jy0 - margin && maxY < jy1 + margin,
    `${name}: the silhouette ${minX}..${maxX} × ${minY}..${maxY} stays within 25 cm of the joints ${jx0.toFixed(0)}..${jx1.toFixed(0)} × ${jy0.toFixed(0)}..${jy1.toFixed(0)}`);

  // not blank, and the costume against the stage: mean colours per material, the stage's mean
  // colour in the silhouette's box (expanded by 10 %)
  const sums = new Map();
  const colours = new Set();
  const ex = Math.round(0.1 * (maxX - minX)), ey = Math.round(0.1 * (maxY - minY));
  for (let y = Math.max(0, minY - ey); y <= Math.min(h - 1, maxY + ey); y++) {
    for (let x = Math.max(0, minX - ex); x <= Math.min(w - 1, maxX + ex); x++) {
      const id = ids[y * w + x];
      // the edge pixels of a region mix colours: use pixels whose neighbours share the id
      if (x === 0 || y === 0 || x === w - 1 || y === h - 1) continue;
      if (ids[y * w + x - 1] !== id || ids[y * w + x + 1] !== id || ids[(y - 1) * w + x] !== id || ids[(y + 1) * w + x] !== id) continue;
      const i = (y * w + x) * 4;
      const px = [img.data[i], img.data[i + 1], img.data[i + 2]];
      if (id) colours.add((px[0] >> 3) << 10 | (px[1] >> 3) << 5 | px[2] >> 3);
      const s = sums.get(id) || [0, 0, 0, 0];
      s[0] += px[0]; s[1] += px[1]; s[2] += px[2]; s[3]++;
      sums.set(id, s);
    }
  }
  const mean = (id) => {
    const s = sums.get(id);
    return s && s[3] > 0 ? [s[0] / s[3], s[1] / s[3], s[2] / s[3]] : null;
  };
  expect(colours.size > 60, `${name}: the dancer is shaded (${colours.size} colours)`);
  const stage = mean(0);
  expect(stage, `${name}: the stage shows around the dancer`);
  const summary = { name, px: area, box: [minX, minY, maxX, maxY], failures };
  for (const [label, id, least] of [['leotard', MATERIALS.leotard, 2.5], ['tights', MATERIALS.tights, 2.0]]) {
    const m = mean(id);
    if (!m || !stage) continue; // hidden in this view (e.g. behind a partner)
    const c = contrast(m, stage);
    summary[label] = Number(c.toFixed(2));
    expect(c >= least, `${name}: the ${label} (${m.map(Math.round)}) against the stage (${stage.map(Math.round)}): contrast ${c.toFixed(2)} < ${least}`);
  }

  // nothing of the legs through the leotard: from the audience, with both thighs down, no
  // tights pixel in the trunk between the pelvis root ("hips", 3 cm above the hip joints) and
  // the waist ("spine"), across the hip joints and 6 cm beyond each
  if (view === 'audience') {
    for (const joints of pass.dancers) {
      const [hp, sp, lh, rh, lk, rk] = ['hips', 'spine', 'leftUpperLeg', 'rightUpperLeg', 'leftLowerLeg', 'rightLowerLeg'].map((j) => joints[j]);
      if (!hp || !sp || !lh || !rh || !lk || !rk) continue;
      const thigh = 0.425 * pass.metre;
      if (lk[1] - lh[1] < 0.6 * thigh || rk[1] - rh[1] < 0.6 * thigh) continue;
      const bx0 = Math.min(lh[0], rh[0]) - 0.06 * pass.metre, bx1 = Math.max(lh[0], rh[0]) + 0.06 * pass.metre;
      const by0 = Math.min(hp[1], sp[1]), by1 = Math.max(hp[1], sp[1]);
      let legs = 0, trunk = 0;
      for (let y = Math.max(0, Math.ceil(by0)); y <= Math.min(h - 1, Math.floor(by1)); y++) {
        for (let x = Math.max(0, Math.ceil(bx0)); x <= Math.min(w - 1, Math.floor(bx1)); x++) {
          const id = ids[y * w + x];
          if (id === MATERIALS.leotard) trunk++;
          if (id === MATERIALS.tights) legs++;
        }
      }
      summary.trunkTights = legs;
      expect(legs <= 4, `${name}: ${legs} tights pixels in the leotard's trunk above the hip joints (${trunk} leotard pixels)`);
    }
  }
  return summary;
}

for (const score of scores) {
  test(`key poses of ${score}, from the audience and the side`, async () => {
    const id = `ex-${score}`;
    const r = await fetch(`${server.base}/api/rooms`, {
      method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify({ score_id: id }),
    });
    assert.equal(r.status, 201, `room on the bundled score ${id}: ${await r.clone().text()}`);
    const room = (await r.json()).id;
    errors.length = 0;
    await page.goto(`${server.base}/?room=${room}&role=conductor&avatar=avatars/default.glb`);
    await page.waitForFunction(() => {
      const d = window.__arabesque;
      return d && d.ready && d.sample && d.renders > 2 && d.room && d.room.studio.dancers.length > 0;
    }, null, { timeout: 30000 });
    // the picture alone: no buttons or name labels over the stage
    // (through the CSSOM: the page's Content-Security-Policy refuses inline style elements)
    await page.evaluate(() => {
      for (const el of document.querySelectorAll('.stage-tools, #name-labels, .stage-msg'))
        el.style.setProperty('display', 'none', 'important');
    });
    const keyTimes = await page.evaluate(() => window.__arabesque.room.state.keyTimes);
    assert.ok(keyTimes.length > 0, `${score} has key poses`);
    const canvas = await page.$('#canvas-host canvas');
    const log = [];
    for (const k of pick(keyTimes.length)) {
      const t = keyTimes[k];
      await page.evaluate((time) => window.__arabesque.room.conn.send({ type: 'seek', time }), t);
      await page.waitForFunction((want) => {
        const s = window.__arabesque.sample;
        return s && Math.abs(s.scoreTime - want) < 5e-4;
      }, t, { timeout: 15000 });
      const where = await page.evaluate(() => `${document.getElementById('now-bar').textContent}.${document.getElementById('now-count').textContent}`);
      for (const view of VIEWS) {
        // the preset camera at once, on the group's centre at once (not eased)
        await page.evaluate((v) => {
          const st = window.__arabesque.room.studio;
          st.settle();
          st.setPreset(v, false);
        }, view);
        const n = await page.evaluate(() => window.__arabesque.renders);
        await page.waitForFunction((m) => window.__arabesque.renders >= m + 2, n);
        const file = join(artifacts, `${score}-k${String(k).padStart(2, '0')}-${where.replace(/\s+/g, '')}-${view}.png`);
        const png = await canvas.screenshot({ path: file });
        const pass = await idPass(page);
        log.push(check(basename(file, '.png'), view, png, pass));
      }
    }
    writeFileSync(join(artifacts, `${score}.json`), JSON.stringify(log, null, 1));
    const failed = log.flatMap((l) => l.failures);
    assert.deepEqual(failed, [], `${failed.length} failed checks in ${log.length} pictures`);
    assert.deepEqual(errors, []);
  });
}
