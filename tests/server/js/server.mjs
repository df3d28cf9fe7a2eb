import { spawn, execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const SAMPLE_SCORE = `bmn 1
title "Node duet"
tempo 120 bpm
meter 3/4
dancer A "Odette"
dancer B "Siegfried"
bar 1
frame A at 1
  arms fifth-en-bas
frame B at 1
  arms second
frame A at 3
  arms fifth-en-avant
bar 2
frame A at 3
  arms fifth-en-haut
frame B at 2
  arms fifth-en-haut
`;

// Starts the real `arabesque serve` on an ephemeral loopback port with a fresh data folder; the
// one starter of the Node tests (tests/server, tests/viewer, tests/load). `extra` flags follow
// the defaults. Options: `bin` (default $ARABESQUE_BIN), `bundled` and `web` folders (default:
// empty ones). $ARABESQUE_SERVER_BIN, when set, replaces `bin` (the sanitizer builds of make test
// run the tests against their own program). Resolves to {pid, port, base, log(), stop()}; stop() sends SIGTERM and resolves
// to the exit code. A server still running when this process exits is killed.
//
// With ARABESQUE_TEST_STORE=postgresql the server keeps its scores in a fresh database of the
// throwaway cluster ctest's fixture started in $ARABESQUE_TEST_PG (`--store`), created with psql.
const running = new Set();
let databases = 0;
function pgStoreArgs() {
  if (process.env.ARABESQUE_TEST_STORE !== 'postgresql') return [];
  const dir = process.env.ARABESQUE_TEST_PG;
  const psql = '/usr/lib/postgresql/15/bin/psql';
  if (!dir || !existsSync(`${dir}/data/postmaster.pid`) || !existsSync(psql)) {
    throw new Error(`ARABESQUE_TEST_STORE=postgresql needs the test cluster in $ARABESQUE_TEST_PG (${dir}) and ${psql}`);
  }
  const db = `node_${process.pid}_${databases++}`;
  execFileSync(psql, ['-h', dir, '-U', 'postgres', '-d', 'postgres', '-qc', `CREATE DATABASE ${db}`]);
  return ['--store', `postgresql://postgres@/${db}?host=${dir}`];
}
process.on('exit', () => {
  for (const c of running) c.kill('SIGKILL');
});

export async function startServer(extra = [], { bin = process.env.ARABESQUE_BIN, bundled, web } = {}) {
  bin = process.env.ARABESQUE_SERVER_BIN || bin;
  if (!bin) throw new Error('set ARABESQUE_BIN to the arabesque program');
  const dir = mkdtempSync(join(tmpdir(), 'arabesque-node-'));
  const empty = mkdtempSync(join(tmpdir(), 'arabesque-node-empty-'));
  const child = spawn(bin, ['serve', '--host', '127.0.0.1', '--port', '0', '--data', dir,
    '--bundled', bundled ?? empty, '--web', web ?? empty, ...pgStoreArgs(), ...extra],
  { stdio: ['ignore', 'ignore', 'pipe'] });
  running.add(child);
  let log = '';
  const port = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no start-up line:\n${log}`)), 20000);
    child.stderr.on('data', (chunk) => {
      log += chunk;
      const m = /listening on http:\/\/127\.0\.0\.1:(\d+)(.*)\n/.exec(log);
      if (m) {
        clearTimeout(timer);
        resolve(Number(m[1]));
      }
    });
    child.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`exited ${code}:\n${log}`));
    });
  });
  const base = `http://127.0.0.1:${port}`;
  return {
    pid: child.pid,
    port,
    base,
    log: () => log,
    async stop() {
      const exited = child.exitCode !== null ? Promise.resolve(child.exitCode)
        : new Promise((resolve) => child.on('exit', (code) => resolve(code)));
      child.kill('SIGTERM');
      const code = await exited;
      running.delete(child);
      rmSync(dir, { recursive: true, force: true });
      rmSync(empty, { recursive: true, force: true });
      return code;
    },
  };
}

export async function createRoom(base, tickRate = 60) {
  const s = await fetch(`${base}/api/scores`, {
    method: 'POST', headers: { 'content-type': 'text/plain' }, body: SAMPLE_SCORE });
  if (s.status !== 201) throw new Error(`POST /api/scores: ${s.status} ${await s.text()}`);
  const score = await s.json();
  const r = await fetch(`${base}/api/rooms`, {
    method: 'POST', headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ score_id: score.id, tick_rate: tickRate }) });
  if (r.status !== 201) throw new Error(`POST /api/rooms: ${r.status}`);
  return { score, room: await r.json() };
}
