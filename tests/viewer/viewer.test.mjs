// End-to-end tests of the rehearsal viewer (web-viewer/) in Debian's Chromium against the real
// `arabesque serve` ($ARABESQUE_BIN) on a free loopback port with a temporary data folder.
//
// The viewer is served from a temporary copy of web-viewer/ (with vendor/, which `npm ci` in
// web-viewer/ fills) plus avatars/default.glb written by `arabesque avatar`, so the skinned GLB
// path is exercised (the page is opened with ?avatar=avatars/default.glb while the hello's
// avatar_url is null); one test also draws the mannequin the page falls back to.
// Screenshots go to tests/artifacts/viewer/ (git-ignored).
import { test, before, after, afterEach } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { PNG } from 'pngjs';

import { createRoom, repo, startStudio } from './harness.mjs';

const artifacts = join(repo, 'tests', 'artifacts', 'viewer');

const BAD_SCORE = `bmn 1
title "Broken"
meter 3/4
tempo 72 bmp
bar 1
frame at 1
  arms fifth-en-bas
  right-hand 4 0.5 fornt
frame at 2
  feet fifth right
  left-foot 1 0 level demi-point
`;

const DUET = `bmn 1
title "Viewer duet"
tempo 120 bpm
meter 3/4
dancer A "Odette"
dancer B "Siegfried"
bar 1
frame A at 1
  arms fifth-en-bas
frame B at 1
  location -0.9 0
  arms second
frame A at 3
  arms fifth-en-avant
bar 2
frame A at 1
  right-foot 1 0.64 level touch
  arms second
frame B at 2
  arms fifth-en-haut
frame A at 3
  right-hand 5.5 0.1 front
  left-hand 5.5 0.1 front
bar 3
frame A at 1
  feet fifth right
  arms fifth-en-haut
frame B at 1
  arms fifth-en-bas
`;

let studio;
let server;
let browser;
let duet;

before(async () => {
  studio = await startStudio();
  ({ server, browser } = studio);
  mkdirSync(artifacts, { recursive: true });
  const r = await fetch(`${server.base}/api/scores`, {
    method: 'POST', headers: { 'content-type': 'text/plain' }, body: DUET,
  });
  assert.equal(r.status, 201, await r.clone().text());
  duet = await r.json();
});

afterEach(closeAll);

after(async () => {
  if (studio) await studio.stop();
});

const newRoom = (scoreId) => createRoom(server.base, scoreId);

const open = new Set();
/** Closes every page the test opened (also when it failed half-way). */
async function closeAll() {
  for (const c of open) await c.close().catch(() => {});
  open.clear();
}

/** A page that records console errors and page errors. */
async function openPage(path, { width = 1024, height = 768, touch = false } = {}) {
  const context = await browser.newContext({
    viewport: { width, height }, hasTouch: touch, isMobile: false, deviceScaleFactor: 1,
  });
  open.add(context);
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('requestfailed', (r) => errors.push(`requestfailed: ${r.url()} ${r.failure()?.errorText}`));
  await page.goto(`${server.base}${path}`);
  return { page, context, errors };
}

const roomPath = (id, role, avatar = true) =>
  `/?room=${id}&role=${role}${avatar ? '&avatar=avatars/default.glb' : ''}`;

async function waitReady(page) {
  await page.waitForFunction(() => {
    const d = window.__arabesque;
    return d && d.ready && d.sample && d.renders > 2 && d.notation;
  }, null, { timeout: 30000 });
  await page.waitForFunction(() => document.getElementById('conn-badge').dataset.status === 'connected');
}

/** The conductor's page sends a control message through the page's own connection. */
async function control(page, message) {
  return page.evaluate((m) => window.__arabesque.room.conn.send(m), message);
}

/** Waits until the page draws score time t (to the millisecond). */
async function waitTime(page, t) {
  await page.waitForFunction((want) => {
    const s = window.__arabesque.sample;
    return s && Math.abs(s.scoreTime - want) < 5e-4 && window.__arabesque.renders > 0;
  }, t, { timeout: 15000 });
  // two more rendered frames so the canvas shows it
  const r = await page.evaluate(() => window.__arabesque.renders);
  await page.waitForFunction((n) => window.__arabesque.renders >= n + 2, r);
}

function decode(png) {
  return PNG.sync.read(png);
}

/** Share of pixels differing by more than 24 (sum of RGB) and number of distinct colours. */
function stats(img, other) {
  let diff = 0;
  const colours = new Set();
  for (let i = 0; i < img.data.length; i += 4) {
    colours.add((img.data[i] >> 3) << 10 | (img.data[i + 1] >> 3) << 5 | img.data[i + 2] >> 3);
    if (other) {
      const d = Math.abs(img.data[i] - other.data[i]) + Math.abs(img.data[i + 1] - other.data[i + 1]) + Math.abs(img.data[i + 2] - other.data[i + 2]);
      if (d > 24) diff++;
    }
  }
  return { colours: colours.size, diff: diff / (img.width * img.height) };
}

async function shoot(page, name, options = {}) {
  const buf = await page.screenshot({ path: join(artifacts, `${name}.png`), ...options });
  return buf;
}

test('the start page loads with no console errors and lists the bundled scores', async () => {
  const { page, context, errors } = await openPage('/');
  await page.waitForSelector('.score-item');
  const titles = await page.$$eval('.score-item .score-name', (els) => els.map((e) => e.textContent));
  assert.ok(titles.length >= 8, `scores listed: ${titles}`);
  assert.ok(titles.includes('Viewer duet'));
  await shoot(page, 'start-1024x768');
  // open a room on a bundled score from the list: the room view connects as conductor
  await page.click('.score-item[data-score-id="ex-08-canon-for-two"] button');
  await page.waitForFunction(() => document.getElementById('role-badge').dataset.role === 'conductor');
  assert.match(page.url(), /[?&]room=r-[^&]+&role=conductor/);
  await waitReady(page);
  await shoot(page, 'room-mannequin-1024x768');
  assert.deepEqual(errors, []);
  await context.close();
});

test('the dancer is drawn, and the picture changes between two score times', async () => {
  const id = await newRoom(duet.id);
  const { page, context, errors } = await openPage(roomPath(id, 'conductor'));
  await waitReady(page);
  const stage = await page.$('#stage');
  await control(page, { type: 'seek', time: 0 });
  await waitTime(page, 0);
  const a = decode(await stage.screenshot({ path: join(artifacts, 'dancer-t0.png') }));
  const sa = stats(a);
  assert.ok(sa.colours > 200, `the stage is not blank: ${sa.colours} colours`);
  await control(page, { type: 'seek', bar: 2, count: 3 });
  const t = await page.evaluate(() => {
    const b = window.__arabesque.room.hello.timeline.bars[1];
    return b.start + (2 * b.duration) / b.counts;
  });
  await waitTime(page, t);
  const b = decode(await stage.screenshot({ path: join(artifacts, 'dancer-bar2-count3.png') }));
  const d = stats(b, a);
  assert.ok(d.diff > 0.004, `the two poses differ on screen: ${(d.diff * 100).toFixed(2)} % of pixels`);
  // the readout and the notation follow
  assert.equal(await page.textContent('#now-bar'), '2');
  assert.equal(await page.textContent('#now-count'), '3');
  assert.ok(await page.$('#stave .frame.is-current'), 'a current frame on the stave');
  const notated = await page.textContent('#notated');
  assert.match(notated, /right-hand 5\.5 0\.1 front/);
  await shoot(page, 'room-duet-1024x768');
  assert.deepEqual(errors, []);
  await context.close();
});

test('two pages in one room: the viewer shows the conductor\'s frame after pause and seek', async () => {
  const id = await newRoom('ex-08-canon-for-two');
  const c = await openPage(roomPath(id, 'conductor'));
  const v = await openPage(roomPath(id, 'viewer'));
  await Promise.all([waitReady(c.page), waitReady(v.page)]);
  assert.equal(await v.page.getAttribute('#role-badge', 'data-role'), 'viewer');
  assert.equal(await v.page.isDisabled('#play'), true, 'a viewer cannot play');
  assert.equal(await c.page.isDisabled('#play'), false);
  // play (without the count-in), then pause with the space key, then step with the arrow
  await c.page.click('#countin-toggle');
  await c.page.click('#play');
  await v.page.waitForFunction(() => window.__arabesque.sample.playing && window.__arabesque.sample.scoreTime > 0.3);
  await c.page.keyboard.press('Space');
  await v.page.waitForFunction(() => window.__arabesque.room.state.room.playing === false);
  // seek by tapping the scrubber at 60 % of its width
  const box = await c.page.locator('#scrubber').boundingBox();
  await c.page.mouse.click(box.x + 12 + (box.width - 24) * 0.6, box.y + box.height / 2);
  await c.page.waitForFunction(() => window.__arabesque.room.state.room.time > 1);
  await c.page.keyboard.press('ArrowRight'); // and a count further
  const want = await c.page.evaluate(async () => {
    await new Promise((r) => setTimeout(r, 400));
    return window.__arabesque.room.state.room.time;
  });
  await waitTime(c.page, want);
  await waitTime(v.page, want);
  const read = (p) => p.evaluate(() => ({
    time: document.getElementById('now-time').dataset.time,
    bar: document.getElementById('now-bar').textContent,
    count: document.getElementById('now-count').textContent,
    key: document.getElementById('notated').dataset.key,
  }));
  const [rc, rv] = [await read(c.page), await read(v.page)];
  assert.deepEqual(rv, rc, 'the viewer shows what the conductor shows');
  const duration = await c.page.evaluate(() => window.__arabesque.room.hello.timeline.duration);
  assert.ok(Math.abs(want - duration * 0.6) < 1.0, `seeked near 60 %: ${want} of ${duration}`);
  await shoot(c.page, 'sync-conductor');
  await shoot(v.page, 'sync-viewer');
  // the viewer loses its socket: it reconnects, resynchronises from the new hello, same frame
  await v.page.evaluate(() => window.__arabesque.room.conn.ws.close());
  await v.page.waitForFunction(() => document.getElementById('conn-badge').dataset.status === 'reconnecting');
  await v.page.waitForFunction(() => document.getElementById('conn-badge').dataset.status === 'connected', null, { timeout: 15000 });
  await waitTime(v.page, want);
  assert.deepEqual(await read(v.page), rc);
  assert.deepEqual(c.errors, []);
  assert.deepEqual(v.errors, []);
  await c.context.close();
  await v.context.close();
});

test('a bad score shows its errors at the right lines', async () => {
  const truth = await fetch(`${server.base}/api/scores`, {
    method: 'POST', headers: { 'content-type': 'text/plain' }, body: BAD_SCORE,
  });
  assert.equal(truth.status, 422);
  const { errors: expected } = await truth.json();
  assert.ok(expected.length >= 2);
  const { page, context, errors } = await openPage('/');
  await page.waitForSelector('.score-item');
  await page.fill('#editor-text', BAD_SCORE);
  await page.click('#editor-submit');
  await page.waitForSelector('#editor-errors li');
  const marked = await page.$$eval('#editor-gutter .ln.error', (els) => els.map((e) => Number(e.dataset.line)));
  assert.deepEqual(marked, [...new Set(expected.map((e) => e.line))].sort((x, y) => x - y));
  const listed = await page.$$eval('#editor-errors li', (els) => els.map((e) => ({
    line: Number(e.dataset.line), column: Number(e.dataset.column), text: e.textContent,
  })));
  assert.equal(listed.length, expected.length);
  expected.forEach((e, i) => {
    assert.equal(listed[i].line, e.line);
    assert.equal(listed[i].column, e.column);
    assert.ok(listed[i].text.includes(e.message));
  });
  // the highlighted band sits on the first error's line of the text
  const band = await page.$eval('.mark-line', (e) => Number(e.dataset.line));
  assert.equal(band, expected[0].line);
  // nothing was stored
  const list = await (await fetch(`${server.base}/api/scores`)).json();
  assert.ok(!list.scores.some((s) => s.title === 'Broken'));
  await shoot(page, 'bad-score-errors');
  // Chromium logs every 4xx answer to the console; the 422 is the expected one
  assert.deepEqual(errors.filter((e) => !/status of 422/.test(e)), []);
  await context.close();
});

for (const [width, height] of [[1024, 768], [768, 1024]]) {
  test(`the layout works at ${width}×${height} with touch`, async () => {
    const id = await newRoom(duet.id);
    const { page, context, errors } = await openPage(roomPath(id, 'conductor'), { width, height, touch: true });
    await waitReady(page);
    const controls = ['#back', '.title-block', '#role-badge', '#conn-badge', '#share', '#view-menu', '#closeups', '#mirror',
      '#now', '#dancer-tabs', '#stave-scroll', '#pose-words', '#notated', '#effort', '#scrubber', '#prev-key', '#step-back', '#play', '#step-fwd',
      '#next-key', '#countin-toggle', '.group.tempo', '#loop-toggle', '.loop .stepper >> nth=0', '.loop .stepper >> nth=1'];
    // every box in one round trip (a page drawing with software WebGL answers slowly)
    const measure = (sels) => page.evaluate((list) => list.map((sel) => {
      const [css, nth] = sel.split(' >> nth=');
      const e = document.querySelectorAll(css)[Number(nth || 0)];
      if (!e) return [sel, null, false];
      const r = e.getBoundingClientRect();
      const visible = r.width > 0 && r.height > 0 && getComputedStyle(e).visibility !== 'hidden';
      return [sel, { x: r.x, y: r.y, width: r.width, height: r.height }, visible];
    }), sels);
    const check = async (drawer) => {
      const boxes = [];
      for (const [sel, b, visible] of await measure(controls)) {
        if (['#notated', '#pose-words'].includes(sel) && !visible) continue; // the open drawer's place
        assert.ok(b && b.width > 0 && b.height > 0, `${sel} is shown (${drawer})`);
        assert.ok(b.x >= 0 && b.y >= 0 && b.x + b.width <= width + 0.5 && b.y + b.height <= height + 0.5,
          `${sel} inside the ${width}×${height} viewport (${drawer}): ${JSON.stringify(b)}`);
        boxes.push([sel, b]);
      }
      for (let i = 0; i < boxes.length; i++) {
        for (let j = i + 1; j < boxes.length; j++) {
          const [sa, a] = boxes[i];
          const [sb, b] = boxes[j];
          const overlap = Math.min(a.x + a.width, b.x + b.width) - Math.max(a.x, b.x) > 0.5 &&
            Math.min(a.y + a.height, b.y + b.height) - Math.max(a.y, b.y) > 0.5;
          assert.ok(!overlap, `${sa} and ${sb} overlap (${drawer}): ${JSON.stringify(a)} ${JSON.stringify(b)}`);
        }
      }
      // nothing inside the panels is cut off either: the stave and the effort rows fit their boxes
      for (const sel of ['#stave-scroll', '#effort', '.now']) {
        const over = await page.$eval(sel, (e) => e.scrollHeight - e.clientHeight);
        assert.ok(over <= 1, `${sel} is not cut off (${drawer}): ${over}px hidden`);
      }
    };
    await check('effort closed');
    await page.tap('#effort-open');
    await page.waitForSelector('#effort-rows', { state: 'visible' });
    await check('effort open');
    // touch targets: at least 44 px each way
    const targets = await measure(['#back', '#share', '#mirror', '#play', '#prev-key', '#step-back', '#step-fwd', '#next-key',
      '#countin-toggle', '#loop-toggle', '#view-menu', '#closeups button >> nth=0', '#closeups button >> nth=2',
      '#effort-reset', '#effort-open', '.loop .stepper button >> nth=0', '#dancer-tabs button >> nth=1', '#stage']);
    for (const [sel, b] of targets.slice(0, -1)) {
      assert.ok(b.width >= 44 && b.height >= 44, `${sel} is a touch target: ${b.width}×${b.height}`);
    }
    // the stage keeps a good share of the screen for the dancer
    const stage = targets[targets.length - 1][1];
    assert.ok(stage.width * stage.height > 0.3 * width * height, `the stage is large: ${JSON.stringify(stage)}`);
    // a camera preset by touch
    await page.tap('#view-menu');
    await page.tap('#camera-presets [data-preset="behind"]');
    assert.equal(await page.getAttribute('#camera-presets [data-preset="behind"]', 'aria-checked'), 'true');
    assert.equal(await page.textContent('#view-name'), 'Behind');
    assert.equal(await page.isHidden('#camera-presets'), true, 'the menu closes once a view is chosen');
    await page.waitForTimeout(600);
    await shoot(page, `layout-${width}x${height}`);
    await page.tap('#mirror');
    await page.tap('#view-menu');
    await page.tap('#camera-presets [data-preset="top"]');
    await page.waitForTimeout(600);
    await shoot(page, `layout-${width}x${height}-top-mirror`);
    assert.deepEqual(errors, []);
    await context.close();
  });
}
