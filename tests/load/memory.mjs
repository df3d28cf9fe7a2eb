// Memory per streaming socket, side by side: `arabesque serve --threads 1` programs given with
// --bin (one or more), each in turn for --rounds rounds, under the same arabesque-load (rooms of
// 64 viewers of one dancer at 60 Hz). Per run: the service's resident memory after the window
// less before the sockets connected, over the sockets (arabesque-load's rss_kib_per_socket),
// its CPU-µs per decoded frame and the frame rate. Prints one line per run and the medians.
//
//   node tests/load/memory.mjs --bin A --bin B [--load BIN] [--viewers 2048] [--seconds 20]
//                              [--rounds 2]
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';

import { SOURCE_DIR, runLoad, startService } from './harness.mjs';

const args = process.argv.slice(2);
const all = (name) => args.flatMap((a, i) => (a === name && i + 1 < args.length ? [args[i + 1]] : []));
const opt = (name, fallback) => all(name).at(-1) ?? fallback;
const bins = all('--bin').map((b) => resolve(b));
if (bins.length === 0) throw new Error('usage: memory.mjs --bin PROGRAM [--bin PROGRAM ...]');
const loadBin = resolve(opt('--load', join(SOURCE_DIR, 'build', 'tests', 'load', 'arabesque-load')));
const viewers = Number(opt('--viewers', '2048'));
const seconds = opt('--seconds', '20');
const rounds = Number(opt('--rounds', '2'));
const kPerRoom = 64;
const loadavg = () => readFileSync('/proc/loadavg', 'utf8').split(' ').slice(0, 3).join(' ');
const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

console.log(`viewers ${viewers}, ${seconds} s, load average ${loadavg()} at ${new Date().toISOString()}`);
const runs = [];
for (let round = 0; round < rounds; ++round) {
  for (const bin of bins) {
    const s = await startService(bin, ['--threads', '1']);
    const r = await runLoad(loadBin, ['--url', s.url, '--rooms', String(Math.ceil(viewers / kPerRoom)),
      '--viewers-per-room', String(kPerRoom), '--seconds', seconds, '--warmup', '2',
      '--server-pid', String(s.pid), '--threads', '2']);
    await s.stop();
    if (!r.report) throw new Error(`${bin}: ${r.stderr}`);
    const rep = r.report;
    const frames = rep.fps_per_socket.mean * viewers;
    const run = { bin, round, kib: rep.server.rss_kib_per_socket,
      cpu_us: rep.server.cpu_cores * 1e6 / frames, fps: rep.fps_per_socket.mean,
      lost: (rep.sockets - rep.connected) + rep.failed + rep.closed_early, load: loadavg() };
    runs.push(run);
    console.log(JSON.stringify(run));
  }
}
for (const bin of bins) {
  const mine = runs.filter((r) => r.bin === bin);
  console.log(`${bin}: ${median(mine.map((r) => r.kib)).toFixed(2)} KiB per socket, ` +
    `${median(mine.map((r) => r.cpu_us)).toFixed(2)} CPU-µs per frame, ` +
    `${median(mine.map((r) => r.fps)).toFixed(1)} fps, lost ${mine.reduce((a, r) => a + r.lost, 0)}`);
}
console.log(`load average ${loadavg()} at ${new Date().toISOString()}`);
