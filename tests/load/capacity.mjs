// The capacity run (`make load`): every figure of the README's service table from one run on
// this machine, the service and the Node peer side by side under the same load generator.
//
//   node tests/load/capacity.mjs [--build DIR] [--seconds S] [--load-threads N] [--out FILE]
//
// --load-threads: the generator's threads (default 2, the machine's cores: with one thread the
// generator itself tops out near one core, which caps every target below what the server could
// do; with two it takes what the server leaves).
//
// 1. engine and wire: bench_stream (sample + encode per dancer-frame) and bench_proto (bytes
//    per dancer-frame against JSON);
// 2. memory: a fresh service holding 1000 idle connections, then streaming 1024 viewers, and a
//    fresh peer streaming 1024 viewers: resident memory per socket;
// 3. capacity: the most viewers held at 60 Hz (p99 latency <= 20 ms, dropped < 0.1 %, every
//    socket connected and decoded) for six targets — the service with one and with two I/O
//    threads, and the peer, with rooms of one dancer and of eight — found by a ladder then a
//    bisection in steps of one room of 64 viewers. Ladder steps interleave the targets so that
//    a noisy moment hits all of them; a failed level is run once more (see probe()).
// Prints a Markdown table and writes every report to --out (tests/artifacts/load/capacity.json).
import { execFileSync } from 'node:child_process';
import { cpus } from 'node:os';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';

import { ENSEMBLE_SCORE, SOURCE_DIR, runLoad, startPeer, startService, tempDir, uploadScore } from './harness.mjs';

const args = process.argv.slice(2);
const opt = (name, fallback) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : fallback;
};
const build = resolve(opt('--build', join(SOURCE_DIR, 'build')));
const seconds = opt('--seconds', '10');
const loadThreads = opt('--load-threads', '2');
const out = resolve(opt('--out', join(SOURCE_DIR, 'tests', 'artifacts', 'load', 'capacity.json')));
const bin = join(build, 'server', 'arabesque');
const loadBin = join(build, 'tests', 'load', 'arabesque-load');
const kPerRoom = 64;
const kMaxViewers = 64 * kPerRoom; // the service's room cap times its per-room cap

const log = (...a) => console.error('[capacity]', ...a);
const results = { machine: machine(), started: new Date().toISOString(), seconds: Number(seconds),
  load_threads: Number(loadThreads),
  event_loop: null };

function machine() {
  const model = cpus()[0]?.model ?? 'unknown CPU';
  const load = readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
  return `${model}, ${cpus().length} cores, load ${load}`;
}

function bench(name, filter) {
  const text = execFileSync(join(build, 'tests', 'bench', name), [
    `--benchmark_filter=${filter}`, '--benchmark_format=json', '--benchmark_repetitions=3',
    '--benchmark_report_aggregates_only=true'], { encoding: 'utf8' });
  return JSON.parse(text).benchmarks.filter((b) => b.aggregate_name === 'median');
}

// --- 1. engine and wire
log('benchmarks');
const stream = bench('bench_stream', 'BM_SampleEncode');
const wire = bench('bench_proto', 'BM_EncodeDecode');
results.engine = Object.fromEntries(stream.map((b) => [b.run_name, {
  ns_per_dancer_frame: b.ns_per_dancer_frame, frame_bytes: b.frame_bytes }]));
results.wire = Object.fromEntries(wire.map((b) => [b.run_name, {
  bytes_per_dancer: b.bytes_per_dancer, json_bytes: b.json_bytes, json_ratio: b.json_ratio }]));

const tmp = tempDir('arabesque-capacity-');
const loadArgs = (target, viewers, extra = []) => {
  const rooms = Math.ceil(viewers / kPerRoom);
  return ['--url', target.url, '--rooms', String(rooms), '--viewers-per-room', String(kPerRoom),
    '--seconds', seconds, '--warmup', '2', '--server-pid', String(target.pid),
    '--threads', loadThreads, ...extra];
};

// --- recordings for the peer (from the real service, one viewer, while playing)
let service = await startService(bin);
const ensembleId = await uploadScore(service.url, ENSEMBLE_SCORE);
const one = join(tmp.dir, 'one.frames');
const eight = join(tmp.dir, 'eight.frames');
for (const [file, score] of [[one, 'ex-01-port-de-bras'], [eight, ensembleId]]) {
  const r = await runLoad(loadBin, ['--url', service.url, '--seconds', '10', '--warmup', '0.5',
    '--score', score, '--record', file]);
  if (r.code !== 0) throw new Error(`recording failed: ${r.stderr}`);
}
await service.stop();

// --- 2. memory, on fresh processes
log('memory');
service = await startService(bin);
const idle = await runLoad(loadBin, ['--url', service.url, '--idle', '1000', '--seconds', '3',
  '--server-pid', String(service.pid)]);
const streaming = await runLoad(loadBin, loadArgs(service, 1024, ['--seconds', '5']));
await service.stop();
const peer = await startPeer(one);
const peerStreaming = await runLoad(loadBin, loadArgs(peer, 1024, ['--peer', '--seconds', '5']));
await peer.stop();
results.memory = {
  service_idle_kib_per_connection: idle.report?.server?.rss_kib_per_connection,
  service_streaming_kib_per_socket: streaming.report?.server?.rss_kib_per_socket,
  peer_streaming_kib_per_socket: peerStreaming.report?.server?.rss_kib_per_socket,
  reports: { idle: idle.report, streaming: streaming.report, peer: peerStreaming.report },
};

// --- 3. capacity: the service with one I/O thread and with two (the machine's two cores,
// shared with the load generator), and the peer (one thread: Node's event loop)
const service1 = await startService(bin, ['--threads', '1']);
const service2 = await startService(bin, ['--threads', '2']);
const ensemble1 = await uploadScore(service1.url, ENSEMBLE_SCORE);
const ensemble2 = await uploadScore(service2.url, ENSEMBLE_SCORE);
const eventLoop = (svc) => /threads? on (\w+)\)/.exec(svc.log())?.[1] ?? 'unknown';
results.event_loop = eventLoop(service1);
const peerOne = await startPeer(one);
const peerEight = await startPeer(eight);
const targets = [
  { name: 'service --threads 1, 1 dancer/room', proc: service1, extra: ['--score', 'ex-01-port-de-bras'] },
  { name: 'service --threads 2, 1 dancer/room', proc: service2, extra: ['--score', 'ex-01-port-de-bras'] },
  { name: 'Node peer, 1 dancer/room', proc: peerOne, extra: ['--peer'] },
  { name: 'service --threads 1, 8 dancers/room', proc: service1, extra: ['--score', ensemble1] },
  { name: 'service --threads 2, 8 dancers/room', proc: service2, extra: ['--score', ensemble2] },
  { name: 'Node peer, 8 dancers/room', proc: peerEight, extra: ['--peer'] },
];
for (const t of targets) Object.assign(t, { held: 0, failed: null, runs: [] });

// One level: a run that does not hold is repeated once (this machine is shared: a single stall
// of 20 ms anywhere in a 10 s window already costs 0.1 % of the frames); the level is held when
// either run holds, and both runs are kept in the report.
async function probe(t, viewers, second = false) {
  const r = await runLoad(loadBin, loadArgs(t.proc, viewers, t.extra));
  const rep = r.report;
  const held = Boolean(rep?.verdict?.held);
  t.runs.push({ viewers, held, code: r.code, report: rep, stderr: rep ? undefined : r.stderr });
  if (!held && !second) {
    log(`${t.name}: ${viewers} viewers -> not held once, repeating`);
    return probe(t, viewers, true);
  }
  log(`${t.name}: ${viewers} viewers -> ${held ? 'held' : 'not held'}` + (rep
    ? ` (fps ${rep.fps_per_socket.mean.toFixed(2)}, p99 ${rep.latency_ms.p99} ms, dropped ${(100 * rep.frames.dropped_fraction).toFixed(3)} %, server ${rep.server?.cpu_cores?.toFixed(2)} cores, load ${rep.load_generator?.cpu_cores?.toFixed(2)})`
    : ` (${r.stderr.trim()})`));
  if (held) t.held = Math.max(t.held, viewers);
  else t.failed = t.failed === null ? viewers : Math.min(t.failed, viewers);
  return held;
}

const ladder = [128, 256, 512, 1024, 1536, 2048, 2560, 3072, 3584, kMaxViewers];
for (const step of ladder) {
  const live = targets.filter((t) => t.failed === null);
  if (live.length === 0) break;
  for (const t of live) await probe(t, step);
}
for (const t of targets) {
  while (t.failed !== null && t.failed - t.held > kPerRoom) {
    const mid = Math.round((t.held + t.failed) / 2 / kPerRoom) * kPerRoom;
    if (mid <= t.held || mid >= t.failed) break;
    await probe(t, mid);
  }
}
await peerOne.stop();
await peerEight.stop();
await service1.stop();
await service2.stop();
tmp.remove();

const byName = (n) => targets.find((t) => t.name === n);
const best = (...names) => names.map(byName).sort((a, b) => b.held - a.held)[0];
const ratio = (a, b) => (b.held > 0 ? a.held / b.held : null);
results.capacity = targets.map((t) => ({ name: t.name, held: t.held, first_not_held: t.failed,
  capped: t.failed === null, runs: t.runs }));
results.ratios = {
  one_dancer: ratio(best('service --threads 1, 1 dancer/room', 'service --threads 2, 1 dancer/room'),
    byName('Node peer, 1 dancer/room')),
  eight_dancers: ratio(best('service --threads 1, 8 dancers/room', 'service --threads 2, 8 dancers/room'),
    byName('Node peer, 8 dancers/room')),
};
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, JSON.stringify(results, null, 2));

// --- the table
const heldRun = (t) => t.runs.filter((r) => r.held).sort((a, b) => b.viewers - a.viewers)[0]?.report;
const f = (x, d = 2) => (typeof x === 'number' ? x.toFixed(d) : '—');
const lines = [];
lines.push(`machine: ${results.machine}; one run of tests/load/capacity.mjs, ${seconds} s windows, generator threads ${loadThreads}, ${results.started}; the service's event loop: ${results.event_loop}`);
lines.push('');
lines.push('| figure | value |');
lines.push('|---|---|');
for (const [k, v] of Object.entries(results.engine))
  lines.push(`| engine: sample + encode, ${k.split('/')[1]} dancer(s) per frame | ${f(v.ns_per_dancer_frame, 0)} ns per dancer-frame |`);
for (const [k, v] of Object.entries(results.wire))
  lines.push(`| wire: bytes per dancer-frame, ${k.split('/')[1]} dancer(s) per frame | ${f(v.bytes_per_dancer, 1)} B vs ${f(v.json_bytes / Number(k.split('/')[1]), 0)} B as JSON (${f(v.json_ratio, 1)}×) |`);
for (const t of targets) {
  const rep = heldRun(t);
  const tail = t.failed === null ? ' (the service\'s cap: 64 rooms × 64)' : ` (not held at ${t.failed})`;
  const lost = t.runs.filter((r) => (r.report?.failed ?? 0) > 0 || (r.report?.closed_early ?? 0) > 0);
  const lostText = lost.length ? `; **${lost.length} run(s) lost connections** (at ${lost.map((r) => r.viewers).join(', ')})` : '';
  lines.push(`| ${t.name}: viewers held at 60 Hz | **${t.held}**${tail}; at that load p99 ${f(rep?.latency_ms?.p99)} ms, dropped ${f(100 * (rep?.frames?.dropped_fraction ?? NaN), 3)} %, server ${f(rep?.server?.cpu_cores)} cores, generator ${f(rep?.load_generator?.cpu_cores)} cores${lostText} |`);
}
lines.push(`| service (better thread count) / Node peer | ${f(results.ratios.one_dancer)}× (1 dancer/room), ${f(results.ratios.eight_dancers)}× (8 dancers/room) |`);
const perCore = (t) => {
  const rep = heldRun(t);
  return rep?.server?.cpu_cores ? (rep.sockets * rep.tick_rate) / rep.server.cpu_cores : null;
};
lines.push(`| frames sent per server CPU-second, at the most viewers held | ${targets.map((t) => `${t.name}: ${f(perCore(t), 0)}`).join('; ')} |`);
lines.push(`| memory per idle connection (service) | ${f(results.memory.service_idle_kib_per_connection, 1)} KiB |`);
lines.push(`| memory per streaming socket, 1024 viewers | service ${f(results.memory.service_streaming_kib_per_socket, 1)} KiB, Node peer ${f(results.memory.peer_streaming_kib_per_socket, 1)} KiB |`);
console.log(lines.join('\n'));
