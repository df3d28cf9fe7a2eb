// What the viewer's tests share: the real `arabesque serve` ($ARABESQUE_BIN) with the bundled
// scores, serving a temporary copy of web-viewer/ (with vendor/, which `npm ci` in web-viewer/
// fills) plus avatars/default.glb written by `arabesque avatar`, and Debian's Chromium
// ($CHROMIUM, default /usr/bin/chromium) with software WebGL.
import { execFileSync } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

import { startServer } from '../server/js/server.mjs';

export const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--no-first-run',
  // software WebGL (SwiftShader through ANGLE): --disable-gpu alone leaves no WebGL
  '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
];

/** Resolves to {server, browser, web, stop()}; stop() closes the browser and the server.
 * `args`: more Chromium flags (the music test allows autoplay this way); `serve`: more
 * `arabesque serve` flags (the avatar test gives --avatar). */
export async function startStudio({ bundled = join(repo, 'scores'), args = [], serve = [] } = {}) {
  const vendor = join(repo, 'web-viewer', 'vendor', 'three', 'three.module.js');
  if (!existsSync(vendor)) throw new Error('web-viewer/vendor is missing: run `npm ci` in web-viewer/ (scripts/setup.sh does)');
  const web = mkdtempSync(join(tmpdir(), 'arabesque-viewer-web-'));
  const studio = { web, server: null, browser: null };
  studio.stop = async () => {
    if (studio.browser) await studio.browser.close();
    if (studio.server) await studio.server.stop();
    rmSync(web, { recursive: true, force: true });
  };
  try {
    cpSync(join(repo, 'web-viewer'), web, {
      recursive: true,
      filter: (src) => !src.includes(`${'/'}node_modules`) && !src.endsWith('/avatars'),
    });
    mkdirSync(join(web, 'avatars'), { recursive: true });
    execFileSync(process.env.ARABESQUE_BIN, ['avatar', '-o', join(web, 'avatars', 'default.glb')]);
    studio.server = await startServer(serve, { bundled, web });
    studio.browser = await chromium.launch({ executablePath: CHROMIUM, headless: true, args: [...ARGS, ...args] });
  } catch (e) {
    await studio.stop();
    throw e;
  }
  return studio;
}

/** A room on the score `scoreId` of the service at `base`; its id. */
/** A room on `scoreId`; `settings`: more fields of POST /api/rooms (music_aloud, tick_rate). */
export async function createRoom(base, scoreId, settings = {}) {
  const r = await fetch(`${base}/api/rooms`, {
    method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify({ ...settings, score_id: scoreId }),
  });
  if (r.status !== 201) throw new Error(`room on ${scoreId}: ${r.status} ${await r.text()}`);
  return (await r.json()).id;
}
