// The rehearsal page as a dancer and a teacher use it on a studio tablet (issue 14's "How to
// know"), in Chromium with touch at the tablet sizes, against the real `arabesque serve`:
//  - every control of the top bar, the stage and the transport inside the viewport and under a
//    tap at its centre (the Sound switch tapped on and off), at every size;
//  - nothing in the layout moves during 10 s of playback (every control's and the stage's box),
//    and the camera stays still (it frames the whole piece);
//  - the default view frames the whole piece: at every key pose of a solo and two duets the camera
//    is where it was, every dancer whole in the picture, the labels apart, and the dancers'
//    silhouette over the piece (the skinned mesh, projected) spans >= 80 % of the stage's height;
//    the close-ups frame the feet and the arms; two fingers zoom;
//  - a duet's name labels never overlap and every view shows both dancers;
//  - a paused room makes no WebGL draw call in 3 s;
//  - the count-in of a 3/4 bar at 72 bpm lasts 2.5 s +- 50 ms with the CPU throttled 4x;
//  - the Benesh stave of every bundled score (a frame per key pose, the current one following
//    playback, a tap on a frame seeks there), screenshots kept in build/artifacts/rehearsal/;
//  - the head, body and place signs drawn wherever the service's notation has them;
//  - offline: the service worker keeps every file the page loaded and no API data; the room page
//    opens without the network and reconnects when it returns;
//  - the controls in words, the loop range labelled, a viewer told who leads;
//  - the web app manifest and icons, every request to the service itself, and the room protocol's
//    decoder served by the service as it was built (proto/js, never a copy).
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';

import { createRoom, repo, startStudio } from './harness.mjs';

const artifacts = process.env.ARABESQUE_REHEARSAL_ARTIFACTS || join(repo, 'build', 'artifacts', 'rehearsal');
// The tablet sizes of the layout and framing checks; $ARABESQUE_REHEARSAL_SIZES (e.g.
// "1024x768,768x1024") picks some of them (ctest: one landscape and one portrait; `make rehearsal`
// all five).
const ALL_SIZES = [[1024, 768], [768, 1024], [810, 1080], [834, 1194], [1366, 1024]];
const SIZES = process.env.ARABESQUE_REHEARSAL_SIZES
  ? process.env.ARABESQUE_REHEARSAL_SIZES.split(',').map((s) => s.split('x').map(Number))
  : ALL_SIZES;

const DUET = `bmn 1
title "Two dancers side by side"
tempo 120 bpm
meter 3/4
dancer A "Odette"
dancer B "Siegfried"
bar 1
frame A at 1
  location 0.5 0
  arms second
frame B at 1
  location -0.5 0
  arms second
bar 2
frame A at 1
  arms fifth-en-haut
`;

const WALTZ = `bmn 1
title "Count-in"
meter 3/4
tempo 72 bpm
bar 1
frame at 1
  arms fifth-en-bas
bar 2
frame at 1
  arms fifth-en-haut
`;

let studio;
let server;
let browser;
const scoreIds = {};

before(async () => {
  studio = await startStudio();
  ({ server, browser } = studio);
  mkdirSync(artifacts, { recursive: true });
  for (const [name, text] of [['duet', DUET], ['waltz', WALTZ]]) {
    const r = await fetch(`${server.base}/api/scores`, { method: 'POST', headers: { 'content-type': 'text/plain' }, body: text });
    assert.equal(r.status, 201, await r.clone().text());
    scoreIds[name] = (await r.json()).id;
  }
});

const contexts = new Set();
afterEach(async () => {
  for (const c of contexts) await c.close().catch(() => {});
  contexts.clear();
});

after(async () => {
  if (studio) await studio.stop();
});

const newRoom = (scoreId) => createRoom(server.base, scoreId);

/** A page (touch, the tablet's size) that records errors, requests and WebGL draw calls. */
async function openPage(path, { width = 1024, height = 768 } = {}) {
  const context = await browser.newContext({ viewport: { width, height }, hasTouch: true, deviceScaleFactor: 1 });
  contexts.add(context);
  const page = await context.newPage();
  await page.addInitScript(() => {
    window.__glDraws = 0;
    for (const C of [WebGLRenderingContext, WebGL2RenderingContext]) {
      for (const name of ['drawElements', 'drawArrays', 'drawElementsInstanced', 'drawArraysInstanced', 'drawRangeElements']) {
        const f = C.prototype[name];
        if (!f) continue;
        C.prototype[name] = function (...args) {
          window.__glDraws++;
          return f.apply(this, args);
        };
      }
    }
  });
  const errors = [];
  const requests = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('request', (r) => requests.push(r.url()));
  await page.goto(`${server.base}${path}`);
  return { page, context, errors, requests };
}

const roomPath = (id, role = 'conductor') => `/?room=${id}&role=${role}&avatar=avatars/default.glb`;

async function waitReady(page) {
  await page.waitForFunction(() => {
    const d = window.__arabesque;
    return d && d.ready && d.sample && d.draws > 2 && d.notation && d.room.studio.dancers.every((x) => x.root.visible);
  }, null, { timeout: 30000 });
  await page.waitForFunction(() => document.getElementById('conn-badge').dataset.status === 'connected');
}

/** Waits until the studio stops drawing (the camera has settled). */
async function waitSettled(page) {
  await page.waitForFunction(async () => {
    const before = window.__arabesque.draws;
    await new Promise((r) => setTimeout(r, 500));
    return window.__arabesque.draws === before;
  }, null, { timeout: 30000, polling: 100 });
}

const send = (page, m) => page.evaluate((msg) => window.__arabesque.room.conn.send(msg), m);

async function waitTime(page, t) {
  await page.waitForFunction((want) => {
    const s = window.__arabesque.sample;
    return s && Math.abs(s.scoreTime - want) < 5e-4;
  }, t, { timeout: 15000 });
}

/** Each shown dancer's silhouette on the stage: the skinned vertices, projected (CSS px). */
function silhouettes(page) {
  return page.evaluate(async () => {
    const THREE = await import('three');
    const st = window.__arabesque.room.studio;
    const w = st.container.clientWidth, h = st.container.clientHeight;
    st.scene.updateMatrixWorld(true);
    const v = new THREE.Vector3();
    const out = [];
    for (const d of st.dancers) {
      if (!d.root.visible) continue;
      const b = { minX: Infinity, maxX: -Infinity, minY: Infinity, maxY: -Infinity };
      d.root.traverse((o) => {
        if (!o.isSkinnedMesh) return;
        const n = o.geometry.attributes.position.count;
        for (let i = 0; i < n; i++) {
          o.getVertexPosition(i, v);
          v.applyMatrix4(o.matrixWorld).project(st.camera);
          const x = (v.x * 0.5 + 0.5) * w, y = (-v.y * 0.5 + 0.5) * h;
          if (x < b.minX) b.minX = x;
          if (x > b.maxX) b.maxX = x;
          if (y < b.minY) b.minY = y;
          if (y > b.maxY) b.maxY = y;
        }
      });
      out.push(b);
    }
    return { w, h, dancers: out };
  });
}

/** Screen positions (CSS px) of some joints of every shown dancer. */
function joints(page, names) {
  return page.evaluate(async (list) => {
    const THREE = await import('three');
    const st = window.__arabesque.room.studio;
    const w = st.container.clientWidth, h = st.container.clientHeight;
    st.scene.updateMatrixWorld(true);
    const v = new THREE.Vector3();
    return st.dancers.filter((d) => d.root.visible).map((d) => Object.fromEntries(list.map((n) => {
      d.bones.get(n).getWorldPosition(v).project(st.camera);
      return [n, { x: (v.x * 0.5 + 0.5) * w, y: (-v.y * 0.5 + 0.5) * h }];
    })));
  }, names);
}

const overlap = (a, b) => Math.min(a.x + a.width, b.x + b.width) - Math.max(a.x, b.x) > 0.5 &&
  Math.min(a.y + a.height, b.y + b.height) - Math.max(a.y, b.y) > 0.5;

// ---- 1. no layout move while playing; every control within reach ------------------------------

/** Every button, slider and menu of the top bar, the stage's tools and the transport that is
 * shown lies inside the viewport and is the element a tap at its centre lands on (not cut off,
 * not covered). */
async function assertReachable(page, what) {
  const bad = await page.evaluate(() => {
    const out = [];
    for (const el of document.querySelectorAll('.topbar button, .stage-tools button, .stage-tools select, .transport button, .transport input')) {
      const r = el.getBoundingClientRect();
      if (!r.width || !r.height || getComputedStyle(el).visibility === 'hidden') continue; // not shown
      const inside = r.left >= 0 && r.top >= 0 && r.right <= innerWidth + 0.5 && r.bottom <= innerHeight + 0.5;
      const hit = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
      if (!inside || !hit || !(hit === el || el.contains(hit))) {
        out.push(`#${el.id || el.className} at [${[r.left, r.top, r.right, r.bottom].map(Math.round)}] in ${innerWidth}×${innerHeight}` +
          `${hit && hit !== el && !el.contains(hit) ? `, under ${hit.id || hit.className}` : ''}`);
      }
    }
    return out;
  });
  assert.deepEqual(bad, [], `${what}: controls cut off or covered`);
}

/** The Sound switch is inside the viewport and a tap on it switches this tablet's sound (and a
 * second one back). */
async function assertSoundSwitch(page, what) {
  const box = await page.locator('#sound-toggle').boundingBox();
  const vp = page.viewportSize();
  assert.ok(box && box.x >= 0 && box.y >= 0 && box.x + box.width <= vp.width && box.y + box.height <= vp.height,
    `${what}: the Sound switch ${JSON.stringify(box)} is inside the ${vp.width}×${vp.height} viewport`);
  const pressed = () => page.getAttribute('#sound-toggle', 'aria-pressed');
  const before = await pressed();
  await page.tap('#sound-toggle', { timeout: 5000 });
  assert.notEqual(await pressed(), before, `${what}: a tap on the Sound switch switches it`);
  await page.tap('#sound-toggle', { timeout: 5000 });
  assert.equal(await pressed(), before, `${what}: a second tap switches it back`);
}

const LAYOUT = ['#back', '.title-block', '#role-badge', '#conn-badge', '#share', '#stage', '#canvas-host canvas',
  '#view-menu', '#closeups', '#mirror', '#now', '#now-bar', '#now-count', '#now-time', '#stave-scroll', '#pose-words',
  '#notated', '#effort', '#scrubber', '#prev-key', '#step-back', '#play', '#step-fwd', '#next-key', '#countin-toggle',
  '.group.tempo', '#tempo-out', '#loop-toggle', '#loop-from', '#loop-to', '.transport'];

for (const [width, height] of SIZES) {
  test(`${width}×${height}: every control within reach (the Sound switch too); no element of the layout moves during 10 s of playback`, async () => {
    const id = await newRoom('ex-01-port-de-bras');
    const { page, errors } = await openPage(roomPath(id), { width, height });
    await waitReady(page);
    await assertReachable(page, `${width}×${height}, conductor`);
    await assertSoundSwitch(page, `${width}×${height}, conductor`);
    await assertReachable(page, `${width}×${height}, conductor, Sound switched twice`);
    const boxes = () => page.evaluate((list) => {
      const c = document.querySelector('#canvas-host canvas');
      return {
        buffer: [c.width, c.height],
        boxes: list.map((sel) => {
          const r = document.querySelector(sel).getBoundingClientRect();
          return [r.x, r.y, r.width, r.height];
        }),
      };
    }, LAYOUT);
    await page.tap('#countin-toggle'); // straight into playing
    await page.tap('#play');
    await page.waitForFunction(() => window.__arabesque.sample.playing);
    await page.waitForTimeout(300); // the buttons' press feedback (a 0.97 scale) is over
    const first = await boxes();
    const camera0 = await cameraAt(page);
    let worst = { d: 0, sel: '' };
    let samples = 0;
    const t0 = await page.evaluate(() => window.__arabesque.sample.scoreTime);
    const end = Date.now() + 10000;
    const counts = new Set();
    while (Date.now() < end) {
      const now = await boxes();
      samples++;
      counts.add(await page.textContent('#now-count'));
      assert.deepEqual(now.buffer, first.buffer, 'the canvas is never resized (a resize clears it)');
      now.boxes.forEach((b, i) => {
        for (let k = 0; k < 4; k++) {
          const d = Math.abs(b[k] - first.boxes[i][k]);
          if (d > worst.d) worst = { d, sel: LAYOUT[i] };
        }
      });
      await page.waitForTimeout(100);
    }
    const t1 = await page.evaluate(() => window.__arabesque.sample.scoreTime);
    const camera1 = await cameraAt(page);
    const cameraMoved = Math.max(...camera1.map((c, i) => Math.abs(c - camera0[i])));
    console.log(`# ${width}×${height}: ${samples} layouts in 10 s of playback (score ${t0.toFixed(2)} → ${t1.toFixed(2)} s, counts shown ${[...counts].join(', ')}); largest move ${worst.d.toFixed(2)} px (${worst.sel || '-'}); camera moved ${(cameraMoved * 1000).toFixed(1)} mm`);
    assert.ok(t1 - t0 > 8, `it played: ${t0} → ${t1}`);
    assert.ok([...counts].some((c) => / and$/.test(c)), 'the "and" counts were shown too');
    assert.ok(worst.d <= 0.5, `${worst.sel} moved ${worst.d} px while playing`);
    assert.ok(cameraMoved < 0.005, `the camera frames the whole piece and stays put while playing (moved ${cameraMoved} m)`);
    await page.screenshot({ path: join(artifacts, `playing-${width}x${height}.png`) });
    assert.deepEqual(errors, []);
  });
}

// ---- 2. the dancer large, close-ups, pinch ----------------------------------------------------

// The default view frames the space the dancers take over the whole piece: the camera stays put
// from one key pose to the next, every dancer is whole in the picture at each of them, and the
// dancers' silhouette over the piece (from the lowest to the highest skinned vertex of any dancer
// at any key pose) spans >= 80 % of the stage's height. Solo and duets, at every size.
const FRAMED = ['ex-01-port-de-bras', 'ex-08-canon-for-two', 'duet'];

/** The camera's position and target (metres). */
const cameraAt = (page) => page.evaluate(() => {
  const st = window.__arabesque.room.studio;
  return [...st.camera.position.toArray(), ...st.controls.target.toArray()];
});

/** The name labels' boxes (page px) and whether they are shown. */
const labelBoxes = (page) => page.$$eval('.name-label', (els) => els.map((e) => {
  const r = e.getBoundingClientRect();
  return { hidden: e.hidden, x: r.x, y: r.y, width: r.width, height: r.height };
}));

/** Seeks the room to score time t and waits until the stage has drawn that pose. */
async function showTime(page, t) {
  const drawn = await page.evaluate(() => window.__arabesque.draws);
  await send(page, { type: 'seek', time: t });
  await waitTime(page, t);
  await page.waitForFunction((n) => window.__arabesque.draws > n, drawn, { timeout: 10000 }).catch(() => {});
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

for (const [width, height] of SIZES) {
  test(`${width}×${height}: the default view frames the whole piece; the silhouette spans at least 80 % of the stage's height`, async () => {
    for (const score of FRAMED) {
      const id = await newRoom(scoreIds[score] || score);
      const { page, errors, context } = await openPage(roomPath(id), { width, height });
      await waitReady(page);
      await send(page, { type: 'seek', time: 0 });
      await waitTime(page, 0);
      await waitSettled(page);
      const keyTimes = await page.evaluate(() => [...new Set(Object.values(window.__arabesque.room.hello.timeline.key_times).flat())].sort((a, b) => a - b));
      const camera0 = await cameraAt(page);
      const stage = await page.locator('#stage').boundingBox();
      let top = Infinity, bottom = -Infinity, least = Infinity, moved = 0, h = 0;
      for (const t of keyTimes) {
        await showTime(page, t);
        const s = await silhouettes(page);
        h = s.h;
        assert.ok(s.dancers.length >= 1);
        const camera = await cameraAt(page);
        moved = Math.max(moved, ...camera.map((c, i) => Math.abs(c - camera0[i])));
        let poseTop = Infinity, poseBottom = -Infinity;
        for (const d of s.dancers) {
          assert.ok(d.minY >= 0 && d.maxY <= s.h && d.minX >= 0 && d.maxX <= s.w, `${score} at ${t.toFixed(2)} s: every dancer whole in view ${JSON.stringify(d)}`);
          poseTop = Math.min(poseTop, d.minY);
          poseBottom = Math.max(poseBottom, d.maxY);
        }
        top = Math.min(top, poseTop);
        bottom = Math.max(bottom, poseBottom);
        least = Math.min(least, (poseBottom - poseTop) / s.h);
        const labels = await labelBoxes(page);
        if (labels.length > 1) {
          for (const l of labels) {
            assert.ok(!l.hidden, `${score} at ${t.toFixed(2)} s: every label shown`);
            assert.ok(l.x >= stage.x - 0.5 && l.y >= stage.y - 0.5 && l.x + l.width <= stage.x + stage.width + 0.5 && l.y + l.height <= stage.y + stage.height + 0.5, `${score}: label inside the stage`);
          }
          for (let i = 0; i < labels.length; i++) {
            for (let j = i + 1; j < labels.length; j++) assert.ok(!overlap(labels[i], labels[j]), `${score} at ${t.toFixed(2)} s: labels overlap ${JSON.stringify(labels)}`);
          }
        }
      }
      const share = (bottom - top) / h;
      console.log(`# ${width}×${height} ${score}: ${keyTimes.length} key poses, the dancers' silhouette over the piece ${(bottom - top).toFixed(0)} of ${h} px = ${(share * 100).toFixed(1)} % (the shortest key pose ${(least * 100).toFixed(1)} %); the camera moved ${(moved * 1000).toFixed(1)} mm between key poses`);
      await showTime(page, keyTimes[Math.floor(keyTimes.length / 2)]);
      await page.screenshot({ path: join(artifacts, `framing-${score}-${width}x${height}.png`) });
      assert.ok(share >= 0.8, `${score}: the silhouette spans ${(share * 100).toFixed(1)} % of the stage's height`);
      assert.ok(moved < 0.005, `${score}: the camera stays put from key pose to key pose (moved ${moved} m)`);
      assert.deepEqual(errors, [], score);
      await context.close();
      contexts.delete(context);
    }
  });
}

test('one tap frames the feet or the arms, another the whole body; two fingers zoom', async () => {
  const id = await newRoom('ex-01-port-de-bras');
  const { page, errors } = await openPage(roomPath(id), { width: 1024, height: 768 });
  await waitReady(page);
  await waitSettled(page);
  const FEET = ['leftFoot', 'rightFoot', 'leftToes', 'rightToes'];
  const span = (js, names) => {
    const ys = js.flatMap((j) => names.map((n) => j[n].y));
    const xs = js.flatMap((j) => names.map((n) => j[n].x));
    return { w: Math.max(...xs) - Math.min(...xs), minY: Math.min(...ys), maxY: Math.max(...ys), minX: Math.min(...xs), maxX: Math.max(...xs) };
  };
  const whole = span(await joints(page, FEET), FEET);
  await page.tap('#closeups [data-focus="feet"]');
  await waitSettled(page);
  const feet = span(await joints(page, FEET), FEET);
  const stage = await page.locator('#stage').boundingBox();
  await page.screenshot({ path: join(artifacts, 'closeup-feet.png') });
  console.log(`# feet: ${whole.w.toFixed(0)} px wide in the whole view, ${feet.w.toFixed(0)} px in the close-up`);
  assert.ok(feet.w > 2.5 * whole.w, `the feet are larger: ${whole.w} → ${feet.w} px`);
  assert.ok(feet.minY > 0 && feet.maxY < stage.height && feet.minX > 0 && feet.maxX < stage.width, 'and in view');
  const HANDS = ['leftHand', 'rightHand', 'head'];
  await page.tap('#closeups [data-focus="arms"]');
  await waitSettled(page);
  const arms = span(await joints(page, HANDS), HANDS);
  const s = await silhouettes(page);
  await page.screenshot({ path: join(artifacts, 'closeup-arms.png') });
  assert.ok(arms.minY > 0 && arms.maxY < stage.height && arms.minX > 0 && arms.maxX < stage.width, 'hands and head in view');
  assert.ok(s.dancers[0].maxY > stage.height, 'the legs are out of the picture: it is a close-up');
  await page.tap('#closeups [data-focus="whole"]');
  await waitSettled(page);
  // a pinch: two fingers moving apart on the stage
  const cdp = await page.context().newCDPSession(page);
  const cx = stage.x + stage.width / 2, cy = stage.y + stage.height / 2;
  const touch = (type, d) => cdp.send('Input.dispatchTouchEvent', {
    type, touchPoints: type === 'touchEnd' ? [] : [{ x: cx - d, y: cy, id: 1 }, { x: cx + d, y: cy, id: 2 }],
  });
  await touch('touchStart', 40);
  for (let d = 50; d <= 120; d += 10) await touch('touchMove', d);
  await touch('touchEnd', 0);
  const zoom = await page.evaluate(() => window.__arabesque.room.studio.zoom);
  console.log(`# pinch 80 → 240 px: zoom ${zoom.toFixed(2)}`);
  assert.ok(zoom > 2.5 && zoom <= 4, `zoomed in by the pinch: ${zoom}`);
  assert.equal(await page.evaluate(() => window.__arabesque.room.studio.preset), 'audience', 'the view stays the preset');
  assert.deepEqual(errors, []);
});

// ---- 4. duets: labels and views -----------------------------------------------------------------

for (const score of ['duet', 'ex-08-canon-for-two']) {
  test(`a duet (${score}): labels never overlap and every view shows both dancers`, async () => {
    const id = await newRoom(scoreIds[score] || score);
    const { page, errors } = await openPage(roomPath(id), { width: 1024, height: 768 });
    await waitReady(page);
    for (const preset of ['audience', 'behind', 'side', 'top']) {
      await page.evaluate((p) => window.__arabesque.room.setView({ preset: p }), preset);
      await waitSettled(page);
      const labels = await page.$$eval('.name-label', (els) => els.map((e) => {
        const r = e.getBoundingClientRect();
        return { hidden: e.hidden, x: r.x, y: r.y, width: r.width, height: r.height };
      }));
      const stage = await page.locator('#stage').boundingBox();
      assert.equal(labels.length, 2);
      for (const l of labels) {
        assert.ok(!l.hidden, `${preset}: both labels shown`);
        assert.ok(l.x >= stage.x - 0.5 && l.y >= stage.y - 0.5 && l.x + l.width <= stage.x + stage.width + 0.5 && l.y + l.height <= stage.y + stage.height + 0.5, `${preset}: label inside the stage`);
      }
      assert.ok(!overlap(labels[0], labels[1]), `${preset}: the labels overlap ${JSON.stringify(labels)}`);
      const s = await silhouettes(page);
      assert.equal(s.dancers.length, 2);
      const [a, b] = s.dancers;
      const shared = Math.max(0, Math.min(a.maxX, b.maxX) - Math.max(a.minX, b.minX));
      const narrower = Math.min(a.maxX - a.minX, b.maxX - b.minX);
      const hidden = preset === 'top' ? 0 : shared / narrower;
      console.log(`# ${score} ${preset}: the dancers share ${(hidden * 100).toFixed(0)} % of the narrower one's width`);
      assert.ok(hidden < 0.5, `${preset}: one dancer hides the other (${(hidden * 100).toFixed(0)} % shared)`);
      for (const d of s.dancers) assert.ok(d.minX >= 0 && d.maxX <= s.w && d.minY >= 0 && d.maxY <= s.h, `${preset}: both dancers in view`);
      await page.screenshot({ path: join(artifacts, `duet-${score}-${preset}.png`) });
    }
    assert.deepEqual(errors, []);
  });
}

// ---- 6. draws only when something changed; the count-in keeps tempo -----------------------------

test('a paused room makes no WebGL draw in 3 s', async () => {
  const id = await newRoom('ex-01-port-de-bras');
  const { page, errors } = await openPage(roomPath(id), { width: 1024, height: 768 });
  await waitReady(page);
  await waitSettled(page);
  const before = await page.evaluate(() => ({ gl: window.__glDraws, frames: window.__arabesque.frames }));
  await page.waitForTimeout(3000);
  const after = await page.evaluate(() => ({ gl: window.__glDraws, frames: window.__arabesque.frames }));
  console.log(`# paused 3 s: ${after.frames - before.frames} frames received, ${after.gl - before.gl} WebGL draw calls`);
  assert.ok(after.frames - before.frames > 100, 'the room kept streaming its (same) pose');
  assert.equal(after.gl - before.gl, 0, 'no draw call');
  // and a change draws again
  await send(page, { type: 'seek', bar: 3, count: 1 });
  await page.waitForFunction((n) => window.__glDraws > n, after.gl);
  assert.deepEqual(errors, []);
});

test('the count-in of a 3/4 bar at 72 bpm lasts 2.5 s ± 50 ms with the CPU throttled 4×', async () => {
  const id = await newRoom(scoreIds.waltz);
  const { page, errors } = await openPage(roomPath(id), { width: 768, height: 1024 });
  await waitReady(page);
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 4 });
  const fps = await page.evaluate(() => new Promise((resolve) => {
    let n = 0;
    const t0 = performance.now();
    const f = () => (++n < 20 ? requestAnimationFrame(f) : resolve((n * 1000) / (performance.now() - t0)));
    requestAnimationFrame(f);
  }));
  assert.equal(await page.getAttribute('#countin-toggle', 'aria-pressed'), 'true', 'count-in is on by default');
  await page.evaluate(() => {
    window.__arabesque.countInBeats = [];
    window.__arabesque.room.signals.countIn.add((n) => window.__arabesque.countInBeats.push([n, performance.now()]));
  });
  await page.tap('#play');
  await page.waitForFunction(() => window.__arabesque.countIn, null, { timeout: 10000 });
  await page.waitForFunction(() => window.__arabesque.room.state.room.playing, null, { timeout: 10000 });
  const r = await page.evaluate(() => ({ ...window.__arabesque.countIn, beats: window.__arabesque.countInBeats }));
  await cdp.send('Emulation.setCPUThrottlingRate', { rate: 1 });
  const beats = r.beats.filter(([n]) => n > 0);
  assert.deepEqual(beats.map(([n]) => n), [1, 2, 3], 'each beat shown once, in order');
  const lasted = r.end - r.start;
  console.log(`# count-in under 4× throttle (${fps.toFixed(1)} fps idle, ${r.draws} stage draws during it): from the bar's start, beats shown at ${beats.map(([n, t]) => `${n}: ${(t - r.start).toFixed(0)}`).join(', ')} ms, play sent at ${lasted.toFixed(0)} ms`);
  assert.ok(Math.abs(lasted - 2500) <= 50, `the count-in lasted ${lasted.toFixed(0)} ms`);
  beats.forEach(([n, t]) => assert.ok(Math.abs(t - r.start - ((n - 1) * 2500) / 3) <= 50, `beat ${n} at ${(t - r.start).toFixed(0)} ms`));
  assert.deepEqual(errors, []);
});

// ---- 3. the Benesh stave of every bundled score --------------------------------------------------

const ALL_BUNDLED = ['01-port-de-bras', '02-battements-tendus', '03-developpes', '04-arabesques',
  '05-pirouette-en-dehors', '06-changements', '07-adagio', '08-canon-for-two'];
// $ARABESQUE_REHEARSAL_SCORES (e.g. "01,04,08") picks the staves drawn by file-name prefix
// (ctest: the arms, the arabesques and the duet; `make rehearsal` every bundled score).
const BUNDLED = process.env.ARABESQUE_REHEARSAL_SCORES
  ? ALL_BUNDLED.filter((n) => process.env.ARABESQUE_REHEARSAL_SCORES.split(',').some((p) => n.startsWith(p)))
  : ALL_BUNDLED;

test('the stave of every bundled score: a frame per key pose, following playback, tap to seek', async () => {
  assert.ok(BUNDLED.length > 0, 'ARABESQUE_REHEARSAL_SCORES names no bundled score');
  for (const name of BUNDLED) {
    const scoreId = `ex-${name}`;
    const id = await newRoom(scoreId);
    const { page, errors, context } = await openPage(roomPath(id), { width: 1024, height: 768 });
    await waitReady(page);
    const notation = await (await fetch(`${server.base}/api/scores/${scoreId}/notation`)).json();
    const info = await page.evaluate(() => {
      const r = window.__arabesque.room;
      const d = r.state.dancer;
      return { dancer: d, keyTimes: r.hello.timeline.key_times[d], frames: document.querySelectorAll('#stave .frame').length,
        lines: document.querySelectorAll('#stave .stave-line').length, bars: document.querySelectorAll('#stave .bar-line').length,
        signs: document.querySelectorAll('#stave .frame .sign').length };
    });
    const keys = notation.dancers.find((d) => d.id === info.dancer).keys;
    assert.equal(info.frames, info.keyTimes.length, `${name}: one frame per key pose`);
    assert.equal(keys.length, info.keyTimes.length);
    assert.equal(info.lines, 5, `${name}: a five-line stave`);
    assert.ok(info.bars >= new Set(keys.map((k) => k.bar)).size, `${name}: a bar line per bar`);
    assert.ok(info.signs >= 4 * info.frames, `${name}: four extremity signs a frame`);
    for (const k of keys) assert.doesNotMatch(k.words, /\d/, `${name}: plain words, no stave numbers: ${k.words}`);
    // the head, the body and the place on the stage, drawn from the service's notation: a head or
    // body sign where it is not square, a plan at the first key pose and where the dancer travels
    const drawn = await page.evaluate(() => ({
      head: document.querySelectorAll('#stave .centre.head').length,
      body: document.querySelectorAll('#stave .centre.body').length,
      plans: document.querySelectorAll('#stave .plan').length,
      travels: document.querySelectorAll('#stave .travel').length,
    }));
    const bent = (c) => ['tilt', 'turn', 'bend'].some((x) => Math.abs(c[x]) >= 0.02);
    const placed = keys.filter((k, i) => i === 0 || k.location.x !== keys[i - 1].location.x || k.location.z !== keys[i - 1].location.z || k.location.facing !== keys[i - 1].location.facing);
    const travelled = keys.filter((k, i) => i > 0 && (k.location.x !== keys[i - 1].location.x || k.location.z !== keys[i - 1].location.z));
    assert.equal(drawn.head, keys.filter((k) => bent(k.head)).length, `${name}: a head sign wherever the head is not square`);
    assert.equal(drawn.body, keys.filter((k) => bent(k.body)).length, `${name}: a body sign wherever the body is not square`);
    assert.equal(drawn.plans, placed.length, `${name}: a plan at the first key pose and at each travel or turn`);
    assert.equal(drawn.travels, travelled.length, `${name}: a travel line for each travel`);
    console.log(`# ${name}: ${keys.length} frames, ${info.signs} extremity signs, ${drawn.head} head and ${drawn.body} body signs, ${drawn.plans} places (${drawn.travels} travels)`);
    // following playback: seek to the middle key pose, it is the current frame
    const mid = Math.floor(keys.length / 2);
    await send(page, { type: 'seek', time: info.keyTimes[mid] + 0.01 });
    await page.waitForFunction((k) => document.querySelector(`#stave .frame.is-current`)?.dataset.keyIndex === String(k), mid);
    assert.equal(await page.textContent('#pose-words'), keys[mid].words);
    // the current frame is scrolled into view
    const inView = await page.evaluate(() => {
      const g = document.querySelector('#stave .frame.is-current').getBoundingClientRect();
      const s = document.getElementById('stave-scroll').getBoundingClientRect();
      return g.left >= s.left - 1 && g.right <= s.right + 1;
    });
    assert.ok(inView, `${name}: the current frame is in view`);
    await page.locator('#stave-scroll').screenshot({ path: join(artifacts, `stave-${name}.png`) });
    await page.locator('.side').screenshot({ path: join(artifacts, `notation-${name}.png`) });
    // a tap on the next frame seeks there
    const next = Math.min(keys.length - 1, mid + 1);
    await page.tap(`#stave .frame[data-key-index="${next}"] .frame-hit`);
    await page.waitForFunction((t) => Math.abs(window.__arabesque.room.state.room.time - t) < 1e-3, info.keyTimes[next]);
    assert.deepEqual(errors, [], name);
    await context.close();
    contexts.delete(context);
  }
});

// ---- 7. offline: the service worker keeps the shell, never the API's data -------------------------------

test('offline: the installed page opens from its service worker without the network, and reconnects when it returns', async () => {
  const id = await newRoom('ex-01-port-de-bras');
  const { page, context, errors, requests } = await openPage(roomPath(id), { width: 1024, height: 768 });
  await waitReady(page);
  const sw = await page.evaluate(async () => {
    const reg = await navigator.serviceWorker.ready;
    return { scope: reg.scope, script: reg.active && reg.active.scriptURL };
  });
  assert.equal(sw.scope, `${server.base.replace(/\/$/, '')}/`, 'the worker controls the whole site');
  assert.ok(sw.script.endsWith('/sw.js'));
  const head = await fetch(`${server.base}/sw.js`);
  assert.equal(head.headers.get('content-type'), 'text/javascript; charset=utf-8');
  assert.equal(head.headers.get('service-worker-allowed'), '/');
  // the page told the worker what it loaded: every file of the page is kept, no API data
  const origin = new URL(server.base).origin;
  const files = [...new Set(requests.filter((u) => u.startsWith(origin)).map((u) => new URL(u).pathname))]
    .filter((p) => !/^\/(api|ws)\//.test(p) || p === '/api/avatar.glb');
  await page.waitForFunction(async (want) => {
    const keys = (await (await caches.open('arabesque-shell-1')).keys()).map((r) => new URL(r.url).pathname);
    return want.every((p) => keys.includes(p));
  }, files, { timeout: 20000, polling: 250 }).catch(() => {});
  const cached = await page.evaluate(async () => (await (await caches.open('arabesque-shell-1')).keys()).map((r) => new URL(r.url).pathname + new URL(r.url).search));
  const missing = files.filter((p) => !cached.includes(p));
  console.log(`# offline: ${cached.length} files kept by the worker; the page loaded ${files.length} files`);
  assert.deepEqual(missing, [], 'every file the page loaded is kept');
  const live = cached.filter((p) => /^\/(api|ws)\//.test(p) && p !== '/api/avatar.glb');
  assert.deepEqual(live, [], 'no API data in the cache');
  // the network gone (the tablet out of the studio's Wi-Fi): the room page still opens, says it
  // is not connected, and the API is not answered from a stale cache
  await context.setOffline(true);
  await page.reload();
  await page.waitForFunction(() => window.__arabesque && document.getElementById('room') && !document.getElementById('room').hidden, null, { timeout: 15000 });
  await page.waitForFunction(() => document.getElementById('conn-badge').dataset.status !== 'connected', null, { timeout: 15000 });
  const apiOffline = await page.evaluate(async () => {
    try {
      const r = await fetch('/api/scores');
      return `answered ${r.status}`;
    } catch {
      return 'failed';
    }
  });
  assert.equal(apiOffline, 'failed', 'the API is never answered from the cache');
  await page.screenshot({ path: join(artifacts, 'offline-1024x768.png') });
  // the network back: the page joins the room by itself and draws the dancer
  await context.setOffline(false);
  await page.waitForFunction(() => document.getElementById('conn-badge').dataset.status === 'connected', null, { timeout: 30000 });
  await waitReady(page);
  const unexpected = errors.filter((e) => !/ERR_INTERNET_DISCONNECTED|Failed to fetch|WebSocket|net::|avatar failed|notation:/.test(e));
  assert.deepEqual(unexpected, []);
});

// ---- 5. controls that explain themselves -----------------------------------------------------------

test('the controls say what they do; a viewer is told plainly that the conductor leads', async () => {
  const id = await newRoom('ex-08-canon-for-two');
  const c = await openPage(roomPath(id, 'conductor'), { width: 768, height: 1024 });
  const v = await openPage(roomPath(id, 'viewer'), { width: 768, height: 1024 });
  await Promise.all([waitReady(c.page), waitReady(v.page)]);
  const words = (p) => p.evaluate(() => Object.fromEntries(['prev-key', 'step-back', 'play', 'step-fwd', 'next-key', 'countin-toggle', 'loop-toggle']
    .map((i) => [i, document.getElementById(i).innerText.replace(/\s+/g, ' ').trim()])));
  assert.deepEqual(await words(c.page), {
    'prev-key': 'Pose', 'step-back': 'Count', play: 'Play', 'step-fwd': 'Count', 'next-key': 'Pose', 'countin-toggle': 'Count-in', 'loop-toggle': 'Loop',
  });
  const loop = await c.page.$eval('.group.loop', (e) => e.innerText.replace(/\s+/g, ' ').trim());
  assert.match(loop, /^Loop bars − 1 \+ to − 1 \+$/);
  // the title is not cut off in portrait: it wraps instead
  const title = await c.page.$eval('#score-title', (e) => ({ sh: e.scrollHeight, ch: e.clientHeight, sw: e.scrollWidth, cw: e.clientWidth }));
  assert.ok(title.sh <= title.ch + 1 && title.sw <= title.cw + 1, `the whole title shows: ${JSON.stringify(title)}`);
  assert.equal(await c.page.isHidden('#viewer-note'), true);
  assert.equal(await c.page.textContent('#role-badge'), 'You lead');
  assert.equal(await v.page.isVisible('#viewer-note'), true);
  assert.match(await v.page.textContent('#viewer-note'), /conductor’s tablet leads this room/);
  assert.equal(await v.page.textContent('#role-badge'), 'Following');
  await assertReachable(v.page, '768×1024, viewer');
  await assertSoundSwitch(v.page, '768×1024, viewer');
  const note = await v.page.locator('#viewer-note').boundingBox();
  assert.ok(note.height >= 44 && note.width >= 0.8 * 768, `the note is plain to see: ${JSON.stringify(note)}`);
  await c.page.screenshot({ path: join(artifacts, 'controls-conductor-768x1024.png') });
  await v.page.screenshot({ path: join(artifacts, 'controls-viewer-768x1024.png') });
  assert.deepEqual(c.errors, []);
  assert.deepEqual(v.errors, []);
});

// ---- 7. install on the tablet; everything from the service --------------------------------------------

test('a web app manifest and icons; every request goes to the service; proto/js as built', async () => {
  const id = await newRoom('ex-01-port-de-bras');
  const { page, errors, requests } = await openPage(roomPath(id), { width: 1024, height: 768 });
  await waitReady(page);
  const href = await page.getAttribute('link[rel="manifest"]', 'href');
  const m = await (await fetch(new URL(href, `${server.base}/`))).json();
  assert.equal(m.name, 'Arabesque rehearsal');
  assert.ok(['fullscreen', 'standalone'].includes(m.display));
  assert.equal(new URL(m.start_url, `${server.base}/`).origin, server.base.replace(/\/$/, ''));
  for (const icon of m.icons) {
    const r = await fetch(new URL(icon.src, `${server.base}/`));
    assert.equal(r.status, 200, icon.src);
    assert.equal(r.headers.get('content-type').split(';')[0], icon.type);
    if (icon.type === 'image/png') {
      const b = Buffer.from(await r.arrayBuffer());
      assert.equal(`${b.readUInt32BE(16)}x${b.readUInt32BE(20)}`, icon.sizes, `${icon.src} is ${icon.sizes}`);
    }
  }
  assert.ok(m.icons.some((i) => i.sizes === '512x512') && m.icons.some((i) => i.sizes === '192x192'));
  const origin = new URL(server.base).origin;
  const foreign = requests.filter((u) => !u.startsWith(origin) && !/^(data|blob):/.test(u));
  assert.deepEqual(foreign, [], 'nothing from another host (it works on a studio network without internet)');
  // the decoder the page runs is proto/js/arabesque-proto.mjs as this build has it
  assert.ok(requests.some((u) => u.endsWith('/proto/arabesque-proto.mjs')));
  const served = await (await fetch(`${server.base}/proto/arabesque-proto.mjs`)).text();
  assert.equal(served, readFileSync(join(repo, 'proto', 'js', 'arabesque-proto.mjs'), 'utf8'));
  assert.deepEqual(errors, []);
});
