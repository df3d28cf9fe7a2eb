// Processes of a load run, for the smoke test (load.test.mjs) and the capacity run
// (capacity.mjs): the real `arabesque serve`, the Node peer, and `arabesque-load`, all on
// loopback with ephemeral ports. Every child is killed when the parent exits.
import { spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer } from '../server/js/server.mjs';

export const LOAD_DIR = dirname(fileURLToPath(import.meta.url));
export const SOURCE_DIR = join(LOAD_DIR, '..', '..');
export const ENSEMBLE_SCORE = join(LOAD_DIR, 'scores', 'ensemble-8.bmn');

const children = new Set();
process.on('exit', () => {
  for (const c of children) c.kill('SIGKILL');
});

// Waits for `pattern` (with one capture group: the port) on the child's stderr.
function waitForPort(child, pattern, what) {
  let log = '';
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`${what}: no start-up line:\n${log}`)), 30000);
    child.stderr.on('data', (chunk) => {
      log += chunk;
      if (log.length > 1 << 20) log = log.slice(-(1 << 19));
      const m = pattern.exec(log);
      if (m) {
        clearTimeout(timer);
        resolve(Number(m[1]));
      }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`${what} exited ${code}:\n${log}`));
    });
  });
}

async function stopChild(child) {
  if (child.exitCode !== null || child.signalCode !== null) return child.exitCode;
  const exited = new Promise((resolve) => child.on('exit', (code) => resolve(code)));
  child.kill('SIGTERM');
  const code = await exited;
  children.delete(child);
  return code;
}

// `arabesque serve` (tests/server/js/server.mjs) with the bundled scores (ex-01-port-de-bras
// ...) and the viewer; its `url` is the service's base URL.
export async function startService(bin, extra = []) {
  const s = await startServer(extra, { bin, bundled: join(SOURCE_DIR, 'scores'),
    web: join(SOURCE_DIR, 'web-viewer') });
  return { ...s, url: s.base };
}

// The Node `ws` peer playing a recorded frames file.
export async function startPeer(framesFile) {
  const child = spawn(process.execPath, [join(LOAD_DIR, 'node-peer', 'peer.mjs'), '--frames', framesFile,
    '--port', '0'], { stdio: ['ignore', 'ignore', 'pipe'] });
  children.add(child);
  const port = await waitForPort(child, /listening on port (\d+)/, 'node peer');
  return { pid: child.pid, port, url: `ws://127.0.0.1:${port}`, stop: () => stopChild(child) };
}

// arabesque-floor (tests/load/floor): the minimal fan-out of the same recorded frames; `uring`:
// one io_uring submission per tick. Rejects when it cannot start (built without liburing).
export async function startFloor(floorBin, framesFile, { uring = false } = {}) {
  const child = spawn(floorBin, ['--frames', framesFile, '--port', '0', ...(uring ? ['--uring'] : [])],
    { stdio: ['ignore', 'ignore', 'pipe'] });
  children.add(child);
  const port = await waitForPort(child, /listening on port (\d+)/, 'arabesque-floor');
  return { pid: child.pid, port, url: `ws://127.0.0.1:${port}`, stop: () => stopChild(child) };
}

// Uploads a score file; resolves to its id.
export async function uploadScore(serviceUrl, file) {
  const r = await fetch(`${serviceUrl}/api/scores`, {
    method: 'POST', headers: { 'content-type': 'text/plain; charset=utf-8' },
    body: readFileSync(file, 'utf8') });
  if (r.status !== 201) throw new Error(`POST /api/scores: ${r.status} ${await r.text()}`);
  return (await r.json()).id;
}

// Runs arabesque-load; resolves to {code, report (parsed stdout or null), stderr}.
export function runLoad(loadBin, args) {
  return new Promise((resolve, reject) => {
    const child = spawn(loadBin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    children.add(child);
    let out = '';
    let err = '';
    child.stdout.on('data', (c) => { out += c; });
    child.stderr.on('data', (c) => { err += c; });
    child.on('error', reject);
    child.on('exit', (code) => {
      children.delete(child);
      let report = null;
      try { report = JSON.parse(out); } catch { /* not JSON: the caller reports stderr */ }
      resolve({ code, report, stderr: err });
    });
  });
}

export function tempDir(prefix) {
  const dir = mkdtempSync(join(tmpdir(), prefix));
  return { dir, remove: () => rmSync(dir, { recursive: true, force: true }) };
}
