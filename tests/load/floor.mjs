// The floor run (part of `make load`): server CPU per delivered frame of the service against
// the floor of this machine, in one run, with the same receivers (arabesque-load) for every
// variant: arabesque-floor with one send() per socket, arabesque-floor with one io_uring
// submission per tick (when built with liburing), `arabesque serve --threads 1`, and the Node
// peer, all playing rooms of 64 viewers of one dancer at 60 Hz.
//
//   node tests/load/floor.mjs [--build DIR] [--seconds S] [--rounds N] [--viewers 512,1024,2048]
//                             [--out FILE]
//
// Per variant and level: the server's CPU time over the window (utime + stime from /proc, the
// generator's own CPU is not in it) over the frames its receivers decoded in the window.
// Variants run interleaved (round 1 of every variant, then round 2, …) so a noisy moment of this
// shared machine hits all of them; the table gives the median of the rounds and the ratios
// service/floor and Node/service. Prints the Markdown table (the README's) with the load average
// before and after, and writes every report to --out (tests/artifacts/load/floor.json).
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import { dirname, join, resolve } from 'node:path';

import { SOURCE_DIR, runLoad, startFloor, startPeer, startService, tempDir } from './harness.mjs';

const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const build = resolve(opt('--build', join(SOURCE_DIR, 'build')));
const seconds = opt('--seconds', '8');
const rounds = Number(opt('--rounds', '3'));
const levels = opt('--viewers', '512,1024,2048').split(',').map(Number);
const out = resolve(opt('--out', join(SOURCE_DIR, 'tests', 'artifacts', 'load', 'floor.json')));
const bin = join(build, 'server', 'arabesque');
const loadBin = join(build, 'tests', 'load', 'arabesque-load');
const floorBin = join(build, 'tests', 'load', 'arabesque-floor');
const kPerRoom = 64;

const log = (...a) => console.error('[floor]', ...a);
const loadavg = () => readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

for (const f of [bin, loadBin, floorBin])
  if (!existsSync(f)) throw new Error(`${f} is missing: build first (make build)`);

const results = { machine: `${cpus()[0]?.model ?? 'unknown CPU'}, ${cpus().length} cores`,
  load_before: loadavg(), started: new Date().toISOString(), seconds: Number(seconds), rounds,
  runs: [] };

// the frames every variant but the service plays: one viewer's, recorded from the service
const tmp = tempDir('arabesque-floor-');
const frames = join(tmp.dir, 'one.frames');
{
  const s = await startService(bin);
  const r = await runLoad(loadBin, ['--url', s.url, '--seconds', '10', '--warmup', '0.5',
    '--record', frames]);
  await s.stop();
  if (r.code !== 0) throw new Error(`recording failed: ${r.stderr}`);
}

// io_uring: only when the floor was built with liburing and the kernel allows it
let uring = true;
try {
  const f = await startFloor(floorBin, frames, { uring: true });
  await f.stop();
} catch (e) {
  uring = false;
  log(`no io_uring variant: ${e.message.split('\n').slice(0, 2).join(' ')}`);
}
results.uring = uring;

const variants = [
  { name: 'floor, one send() per socket', start: () => startFloor(floorBin, frames), peer: true },
  ...(uring ? [{ name: 'floor, one io_uring submission per tick',
    start: () => startFloor(floorBin, frames, { uring: true }), peer: true }] : []),
  { name: 'arabesque serve --threads 1', start: () => startService(bin, ['--threads', '1']), peer: false },
  { name: 'Node ws peer', start: () => startPeer(frames), peer: true },
];

async function measure(variant, viewers) {
  const target = await variant.start();
  const rooms = Math.ceil(viewers / kPerRoom);
  const r = await runLoad(loadBin, ['--url', target.url, '--rooms', String(rooms),
    '--viewers-per-room', String(kPerRoom), '--seconds', seconds, '--warmup', '2',
    '--server-pid', String(target.pid), '--threads', '2', ...(variant.peer ? ['--peer'] : [])]);
  await target.stop();
  if (!r.report) throw new Error(`${variant.name} at ${viewers}: ${r.stderr}`);
  const rep = r.report;
  const frames = rep.fps_per_socket.mean * viewers;  // frames decoded per second
  return { variant: variant.name, viewers, load: loadavg(),
    cpu_us_per_frame: rep.server.cpu_cores * 1e6 / frames,
    server_cores: rep.server.cpu_cores, generator_cores: rep.load_generator.cpu_cores,
    fps: rep.fps_per_socket.mean, held: rep.verdict.held,
    lost: (rep.sockets - rep.connected) + rep.failed + rep.closed_early,
    rss_kib_per_socket: rep.server.rss_kib_per_socket, report: rep };
}

for (const viewers of levels)
  for (let round = 0; round < rounds; ++round)
    for (const v of variants) {
      log(`${viewers} viewers, round ${round + 1}: ${v.name}`);
      results.runs.push(await measure(v, viewers));
    }
results.load_after = loadavg();
tmp.remove();

mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, JSON.stringify(results, null, 2));

const us = (v, n) => median(results.runs.filter((r) => r.variant === v && r.viewers === n)
  .map((r) => r.cpu_us_per_frame));
const fps = (v, n) => median(results.runs.filter((r) => r.variant === v && r.viewers === n)
  .map((r) => r.fps));
const fmt = (x) => x.toFixed(2);
const lines = [];
lines.push(`Machine: ${results.machine}; load average ${results.load_before} before, ` +
  `${results.load_after} after; ${rounds} interleaved rounds of ${seconds} s, medians.`);
lines.push('');
lines.push(`| variant | ${levels.map((n) => `${n} viewers`).join(' | ')} |`);
lines.push(`|---|${levels.map(() => '---').join('|')}|`);
for (const v of variants)
  lines.push(`| ${v.name}: server CPU-µs per frame (fps per socket) | ${levels.map((n) =>
    `${fmt(us(v.name, n))} (${fps(v.name, n).toFixed(1)})`).join(' | ')} |`);
const svc = 'arabesque serve --threads 1';
const ratio = (a, b) => levels.map((n) => `${fmt(us(a, n) / us(b, n))}×`).join(' | ');
lines.push(`| service / one-send() floor | ${ratio(svc, variants[0].name)} |`);
if (uring) lines.push(`| service / io_uring floor | ${ratio(svc, variants[1].name)} |`);
lines.push(`| Node peer / service | ${ratio('Node ws peer', svc)} |`);
lines.push(`| service: resident memory per socket | ${levels.map((n) => `${median(results.runs
  .filter((r) => r.variant === svc && r.viewers === n).map((r) => r.rss_kib_per_socket)).toFixed(1)} KiB`)
  .join(' | ')} |`);
lines.push('');
const lost = results.runs.filter((r) => r.lost > 0);
lines.push(lost.length === 0 ? 'Connections lost (not connected, failed or closed early): none.'
  : `Connections lost: ${lost.map((r) => `${r.variant} at ${r.viewers}: ${r.lost}`).join('; ')}.`);
console.log(lines.join('\n'));
