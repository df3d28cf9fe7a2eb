// The room's sound in Chromium (web-viewer/js/music.js): a conductor and two viewer tablets on
// the bundled score 03 with the music scripts/make-music.py synthesises for it. On every tablet
// the recording's position (the <audio> element's clock, mapped to score time by the hello's
// offset) agrees with the score time of the frames (sampled on time by the jitter buffer) after
// play, a seek, a loop's wrap and a tempo of 0.75: over a second of readings the median within
// 20 ms and the 90th percentile within 40 ms (one reading of the element's clock may be off by
// an output buffer). Without music the metronome's clicks are on the counts and, checked by the
// audio clock later, within 5 ms of the frames' clock. The room's music_aloud picks the
// tablets that play by default, and a tablet's own Sound switch overrides it.
// Autoplay is allowed by a launch flag of this test's browser only.
// ARABESQUE_MUSIC_DRIFT_SECONDS=N also plays N s and checks the drift (make music-drift, 60 s;
// make music-bench, 300 s).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

import { createRoom, repo, startStudio } from './harness.mjs';

const SCORE = 'ex-03-developpes';
const DRIFT_SECONDS = Number(process.env.ARABESQUE_MUSIC_DRIFT_SECONDS || 0);
let studio, base, tmp;

before(async () => {
  studio = await startStudio({ args: ['--autoplay-policy=no-user-gesture-required', '--disable-background-timer-throttling', '--disable-renderer-backgrounding', '--disable-backgrounding-occluded-windows'] });
  base = studio.server.base;
  tmp = mkdtempSync(join(tmpdir(), 'arabesque-music-'));
  const wav = join(tmp, 'music.wav');
  execFileSync('python3', [join(repo, 'scripts', 'make-music.py'), join(repo, 'scores', '03-developpes.bmn'), wav]);
  const r = await fetch(`${base}/api/scores/${SCORE}/music`, {
    method: 'PUT', headers: { 'content-type': 'audio/wav' }, body: readFileSync(wav) });
  assert.ok(r.status === 201 || r.status === 200, `PUT music: ${r.status} ${await r.text()}`);
});

after(async () => {
  await studio.stop();
  rmSync(tmp, { recursive: true, force: true });
});

async function tablet(room, role) {
  // small pages: three software-GL stages share two cores with the service
  const context = await studio.browser.newContext({ viewport: { width: 240, height: 180 } });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${base}/?room=${room}&role=${role}&avatar=avatars/default.glb`);
  await page.waitForFunction(() => {
    const d = window.__arabesque;
    return d && d.ready && d.sample && d.renders > 2;
  }, null, { timeout: 30000 });
  // the frames are still received, buffered and sampled, but not drawn: three software-GL
  // stages would starve the pages' main threads on two shared cores (what is measured here is
  // the sound against the frames' clock, not the picture)
  await page.evaluate(() => {
    window.__arabesque.room.studio.render = () => false;
  });
  return { page, context, errors };
}

/** Readings of (audio position − the frames' score time), seconds, on a page over `ms`. */
async function agreement(page, ms = 1000) {
  return page.evaluate(async (ms) => {
    const room = window.__arabesque.room;
    const out = [];
    const since = [];
    const why = [];
    const end = performance.now() + ms;
    while (performance.now() < end) {
      await new Promise((r) => setTimeout(r, 15));
      const now = performance.now();
      const pos = room.sound.position();
      const el = room.sound.el;
      if (pos === null || el.paused || el.seeking) {
        why.push(pos === null ? 'none' : el.paused ? 'paused' : 'seeking');
        continue;
      }
      // the frames' score time: the last sampled frame's (js/playback.js), advanced at the tempo;
      // not while the jitter buffer is starved (then it holds a late frame: that is the
      // network's error, not the sound's)
      const st = room.state;
      if (!st.samplePlaying || st.sampleStarvedMs > 0) {
        why.push('starved');
        continue;
      }
      // (in a loop, the distance around it: within a few ms of a wrap the frames and the music
      // may be on either side of it, and the last frame sampled before it, advanced, past its end)
      const frames = st.scoreTime + ((now - st.sampledAt) / 1000) * st.room.tempo;
      let e = pos - frames;
      const loop = st.room.loop;
      if (loop) {
        const bars = room.hello.timeline.bars;
        const len = bars[loop.to_bar - 1].start + bars[loop.to_bar - 1].duration - bars[loop.from_bar - 1].start;
        if (len > 0) e -= len * Math.round(e / len);
      }
      out.push(e);
      since.push(now - (room.sound.stats.seekAt || 0)); // ms since the music last jumped
    }
    out.why = why;
    return { d: out, since, why: why.slice(0, 5).join(','), stats: JSON.stringify(room.sound.stats), aloud: room.sound.aloud };
  }, ms);
}

/** Readings of (audio position − the frames' score time), seconds, on a page from the moment the
 * frames wrap around the loop [start, end) (score time) to `ms` after it. A reading while the
 * element is seeking or paused counts as a miss (Infinity: the music is not where the dancer
 * is); the difference is the distance around the loop (just after the wrap the music may not
 * have wrapped yet, or the last frame sampled before it, advanced, be past the loop's end). */
async function acrossWrap(page, start, end, ms = 1000) {
  return page.evaluate(async ({ start, end, ms }) => {
    const room = window.__arabesque.room;
    const len = end - start;
    const around = (e) => e - len * Math.round(e / len);
    const frames = (now) => {
      const st = room.state;
      return st.scoreTime + ((now - st.sampledAt) / 1000) * st.room.tempo;
    };
    // wait for the wrap: the frames drawn jump from the loop's end back to its start (not a
    // seek into the loop)
    let last = room.state.scoreTime;
    const deadline = performance.now() + 15000;
    for (;;) {
      await new Promise((r) => setTimeout(r, 5));
      const st = room.state;
      if (last > end - 0.25 && st.scoreTime < start + 0.25) break;
      last = st.scoreTime;
      if (performance.now() > deadline) return { d: [], why: 'no wrap' };
    }
    const d = [];
    const why = [];
    let starved = 0;
    const stop = performance.now() + ms;
    while (performance.now() < stop) {
      await new Promise((r) => setTimeout(r, 10));
      const now = performance.now();
      const st = room.state;
      if (!st.samplePlaying || st.sampleStarvedMs > 0) { // the network's error, not the sound's
        starved++;
        continue;
      }
      const pos = room.sound.position();
      const el = room.sound.el;
      if (pos === null || el.paused || el.seeking) {
        why.push(pos === null ? 'none' : el.paused ? 'paused' : 'seeking');
        d.push(Infinity);
        continue;
      }
      d.push(around(pos - frames(now)));
    }
    return { d, starved, why: why.slice(0, 5).join(','), stats: JSON.stringify(room.sound.stats) };
  }, { start, end, ms });
}

const quantile = (xs, q) => {
  const a = xs.map(Math.abs).sort((x, y) => x - y);
  return a[Math.min(a.length - 1, Math.floor(a.length * q))];
};
const ms = (x) => `${(x * 1000).toFixed(1)} ms`;
export const report = [];

// The element's clock is read in steps (its currentTime advances with the audio output's
// buffers), so one reading may be off by a buffer: the median of a few hundred milliseconds of
// readings must be within 20 ms, and the 90th percentile within 40 ms.
async function settle(pages, what, wait = 2500) {
  await new Promise((r) => setTimeout(r, wait));
  const readings = await Promise.all(pages.map((p) => agreement(p.page))); // at the same time
  for (const [i, { d, why, stats, aloud }] of readings.entries()) {
    assert.ok(d.length > 3, `${what}: the music plays on tablet ${i} (${d.length} readings; ${why}; ${stats}; aloud ${aloud})`);
    const mean = d.reduce((a, b) => a + b, 0) / d.length;
    const line = `${what}, tablet ${i}: mean ${ms(mean)}, median |e| ${ms(quantile(d, 0.5))}, p90 ${ms(quantile(d, 0.9))}, worst ${ms(quantile(d, 1))} (${d.length} readings)`;
    report.push(line);
    assert.ok(quantile(d, 0.5) < 0.02, `${line}: the median is not within 20 ms`);
    assert.ok(quantile(d, 0.9) < 0.04, `${line}: the 90th percentile is not within 40 ms`);
  }
}

test('the music follows the frames on a conductor and two viewers: play, seek, loop wrap, tempo 0.75', async () => {
  // every tablet plays aloud: the room's setting
  const room = await createRoom(base, SCORE, { music_aloud: 'all' });
  const conductor = await tablet(room, 'conductor');
  const viewers = [await tablet(room, 'viewer'), await tablet(room, 'viewer')];
  const all = [conductor, ...viewers];
  for (const t of all) {
    await t.page.waitForFunction(() => window.__arabesque.music && window.__arabesque.music.loaded, null, { timeout: 20000 });
    const m = await t.page.evaluate(() => window.__arabesque.room.hello.music);
    assert.equal(m.offset, 1.5);
  }
  const send = (m) => conductor.page.evaluate((m) => window.__arabesque.room.conn.send(m), m);
  await send({ type: 'play' });
  await settle(all, 'play');
  await send({ type: 'seek', bar: 5, count: 1 });
  await settle(all, 'seek to bar 5');
  // a loop of bars 2-3 (8 s): play across its wrap-around, 2 s after the seek
  await send({ type: 'loop', from_bar: 2, to_bar: 3 });
  await send({ type: 'seek', bar: 3, count: 3 });
  // the readings from the wrap at the end of bar 3 (2 s after the seek) to a second after it
  const bars = await conductor.page.evaluate(() => window.__arabesque.room.hello.timeline.bars);
  const [start, end] = [bars[1].start, bars[2].start + bars[2].duration];
  const wraps = await Promise.all(all.map((t) => acrossWrap(t.page, start, end)));
  for (const [i, { d, starved, why, stats }] of wraps.entries()) {
    const line = `the second after the loop's wrap, tablet ${i}: median |e| ${ms(quantile(d, 0.5))}, p90 ${ms(quantile(d, 0.9))}, worst ${ms(quantile(d, 1))} (${d.length} readings, ${starved} skipped while the frames were late; ${why}; ${stats})`;
    report.push(line);
    console.log(line);
  }
  for (const [i, { d }] of wraps.entries()) {
    assert.ok(d.length > 3, `tablet ${i}: the music plays after the wrap (${d.length} readings)`);
    assert.ok(quantile(d, 0.5) < 0.02 && quantile(d, 0.9) < 0.02, `tablet ${i}: not within 20 ms from the wrap on (median ${ms(quantile(d, 0.5))}, p90 ${ms(quantile(d, 0.9))})`);
  }
  await settle(all, 'after the loop wrapped', 1200);
  await send({ type: 'loop', off: true });
  await send({ type: 'tempo', factor: 0.75 });
  await settle(all, 'tempo 0.75');
  console.log(report.join('\n'));
  const rate = await viewers[0].page.evaluate(() => window.__arabesque.room.sound.el.playbackRate);
  assert.ok(Math.abs(rate / 0.75 - 1) <= 0.051, `playback rate ${rate} follows the tempo`);
  assert.equal(await viewers[0].page.evaluate(() => window.__arabesque.room.sound.el.preservesPitch), true);
  if (DRIFT_SECONDS > 0) {
    await send({ type: 'seek', bar: 1, count: 1 });
    await send({ type: 'tempo', factor: 1 });
    await send({ type: 'loop', from_bar: 1, to_bar: 8 });
    // every 5 s, 600 ms of readings on each tablet (at the same time); the loop of bars 1-8
    // (32 s) wraps about every 32 s, and the music jumps there
    const drift = [];
    const steady = []; // the readings more than 2 s after the music's last jump
    const jumps = []; // ... and those within 2 s of it
    const minutes = [];
    for (let s = 0; s < DRIFT_SECONDS; s += 5) {
      await new Promise((r) => setTimeout(r, 4400));
      const got = await Promise.all(all.map((t) => agreement(t.page, 600)));
      for (const { d, since } of got) {
        drift.push(...d);
        d.forEach((x, i) => (since[i] > 2000 ? steady : jumps).push(x));
        (minutes[Math.floor(s / 60)] ||= []).push(...d);
      }
    }
    const summary = (xs) => {
      const a = xs.map(Math.abs).sort((x, y) => x - y);
      const q = (p) => `${(a[Math.min(a.length - 1, Math.floor(a.length * p))] * 1000).toFixed(1)} ms`;
      const mean = xs.reduce((u, v) => u + v, 0) / xs.length;
      return `median ${q(0.5)}, p95 ${q(0.95)}, worst ${q(1)}, mean (signed) ${(mean * 1000).toFixed(1)} ms, ${xs.length} readings`;
    };
    console.log(`drift over ${DRIFT_SECONDS} s on 3 tablets: ${summary(drift)}`);
    console.log(`  of which more than 2 s after a jump of the music (loop wrap): ${summary(steady)}`);
    if (jumps.length) console.log(`  of which within 2 s after a jump of the music: ${summary(jumps)}`);
    minutes.forEach((m, i) => console.log(`  minute ${i + 1}: ${summary(m)}`));
    const sorted = drift.map(Math.abs).sort((a, b) => a - b);
    assert.ok(sorted[Math.floor(sorted.length * 0.95)] < 0.01, 'drift under 10 ms (95th percentile)');
  }
  for (const t of all) {
    assert.deepEqual(t.errors, []);
    await t.context.close();
  }
});

// The room's music_aloud (proto/README.md) picks the tablets that play by default; a tablet's
// own Sound switch overrides it there, and keeps doing so when the conductor changes it.
test('the room decides which tablets play aloud, and a tablet\'s own switch overrides it', async () => {
  const room = await createRoom(base, SCORE); // the default: the conductor's tablet only
  const conductor = await tablet(room, 'conductor');
  const viewer = await tablet(room, 'viewer');
  const aloud = (t) => t.page.evaluate(() => ({ ...window.__arabesque.aloud, sound: window.__arabesque.room.sound.aloud }));
  const until = (t, on) => t.page.waitForFunction((on) => window.__arabesque.room.sound.aloud === on, on, { timeout: 5000 });
  assert.deepEqual(await aloud(conductor), { on: true, own: null, room: 'conductor', sound: true });
  assert.deepEqual(await aloud(viewer), { on: false, own: null, room: 'conductor', sound: false });
  assert.equal(await viewer.page.evaluate(() => document.getElementById('aloud-select').disabled), true);
  assert.equal(await viewer.page.evaluate(() => document.getElementById('sound-toggle').disabled), false);
  await conductor.page.evaluate(() => window.__arabesque.room.conn.send({ type: 'play' }));
  await conductor.page.waitForFunction(() => window.__arabesque.room.sound.el && !window.__arabesque.room.sound.el.paused, null, { timeout: 10000 });
  assert.equal(await viewer.page.evaluate(() => !window.__arabesque.room.sound.el || window.__arabesque.room.sound.el.paused), true, 'the viewer is silent');
  // the viewer's own switch: on, whatever the room says
  await viewer.page.evaluate(() => document.getElementById('sound-toggle').click());
  await until(viewer, true);
  await viewer.page.waitForFunction(() => !window.__arabesque.room.sound.el.paused, null, { timeout: 10000 });
  // the conductor silences the room by its setting: the conductor stops, the viewer keeps its choice
  await conductor.page.evaluate(() => {
    const s = document.getElementById('aloud-select');
    s.value = 'none';
    s.dispatchEvent(new Event('change'));
  });
  await until(conductor, false);
  await viewer.page.waitForFunction(() => window.__arabesque.aloud.room === 'none', null, { timeout: 5000 });
  assert.deepEqual(await aloud(viewer), { on: true, own: true, room: 'none', sound: true });
  assert.equal(await viewer.page.evaluate(() => document.getElementById('aloud-select').value), 'none');
  await conductor.page.waitForFunction(() => window.__arabesque.room.sound.el.paused, null, { timeout: 5000 });
  // every tablet: the conductor plays again
  await conductor.page.evaluate(() => window.__arabesque.room.conn.send({ type: 'music_aloud', tablets: 'all' }));
  await until(conductor, true);
  for (const t of [conductor, viewer]) {
    assert.deepEqual(t.errors, []);
    await t.context.close();
  }
});

test('without music the metronome clicks on the counts, scheduled on the audio clock', async () => {
  const room = await createRoom(base, 'ex-01-port-de-bras');
  const t = await tablet(room, 'conductor');
  await t.page.evaluate(() => window.__arabesque.room.conn.send({ type: 'tempo', factor: 0.75 }));
  await t.page.evaluate(() => window.__arabesque.room.conn.send({ type: 'play' }));
  await t.page.waitForFunction(() => {
    const d = window.__arabesque;
    const ctx = d.room.sound.ctx();
    return (d.clicks || []).length >= 4 && d.clicks.some((c) => c.when > ctx.currentTime);
  }, null, { timeout: 20000 });
  const r = await t.page.evaluate(() => {
    const room = window.__arabesque.room;
    const ctx = room.sound.ctx();
    const ts = ctx.getOutputTimestamp();
    const bars = room.hello.timeline.bars;
    const counts = [];
    for (const b of bars) for (let c = 0; c < b.counts; c++) counts.push(b.start + (c * b.duration) / b.counts);
    // the clicks not yet played (scheduled within the last lookahead), each one's audio time as
    // performance time by the audio clock now, and the score time the frames show then (the
    // room's clock at the jitter buffer's render point)
    const clicks = (window.__arabesque.clicks || []).filter((c) => c.when > ctx.currentTime).map((c) => {
      const perf = ts.performanceTime + (c.when - ts.contextTime) * 1000;
      return { s: c.s, when: c.when, framesAt: room.sound.target(perf).t };
    });
    const all = (window.__arabesque.clicks || []).map((c) => c.s);
    return { clicks, all, counts, tempo: room.state.room.tempo };
  });
  assert.equal(r.tempo, 0.75);
  assert.ok(r.all.length >= 4, `clicks were scheduled (${r.all.length})`);
  for (const s of r.all) {
    const nearest = Math.min(...r.counts.map((x) => Math.abs(x - s)));
    assert.ok(nearest < 1e-9, `a click at score time ${s} is on a count`);
  }
  assert.ok(r.clicks.length >= 1, 'a click is scheduled ahead');
  for (const c of r.clicks) {
    const off = (c.framesAt - c.s) / r.tempo; // seconds of room time
    assert.ok(Math.abs(off) < 0.005, `the click for score time ${c.s.toFixed(3)} is ${(off * 1000).toFixed(2)} ms off the frames`);
  }
  assert.deepEqual(t.errors, []);
  await t.context.close();
});

// The players are routed through Web Audio (js/music-voice.js, for the cross-fade at a loop's
// wrap): the element's time-stretching must still keep the pitch at every tempo. A 440 Hz tone,
// played at 0.25, 0.75 and 1.5 through a Voice, analysed after its gain: the spectrum's peak
// stays at 440 Hz (without preservesPitch it would be at 110, 330 and 660 Hz).
test('a player routed through Web Audio keeps the pitch at tempo 0.25-1.5', async () => {
  const context = await studio.browser.newContext();
  const page = await context.newPage();
  await page.goto(`${base}/`);
  const peaks = await page.evaluate(async () => {
    const { Voice } = await import('/js/music-voice.js');
    const { audioContext } = await import('/js/audio.js');
    const rate = 44100, seconds = 20;
    const wav = new DataView(new ArrayBuffer(44 + rate * seconds * 2));
    const text = (o, s) => [...s].forEach((c, i) => wav.setUint8(o + i, c.charCodeAt(0)));
    text(0, 'RIFF'); wav.setUint32(4, 36 + rate * seconds * 2, true); text(8, 'WAVEfmt ');
    wav.setUint32(16, 16, true); wav.setUint16(20, 1, true); wav.setUint16(22, 1, true);
    wav.setUint32(24, rate, true); wav.setUint32(28, rate * 2, true); wav.setUint16(32, 2, true);
    wav.setUint16(34, 16, true); text(36, 'data'); wav.setUint32(40, rate * seconds * 2, true);
    for (let i = 0; i < rate * seconds; i++) wav.setInt16(44 + 2 * i, Math.round(12000 * Math.sin((2 * Math.PI * 440 * i) / rate)), true);
    const v = new Voice(URL.createObjectURL(new Blob([wav.buffer], { type: 'audio/wav' })));
    await v.loaded('audio/wav');
    const ctx = audioContext();
    v.route(ctx);
    const an = ctx.createAnalyser();
    an.fftSize = 8192;
    v.gain.connect(an);
    const out = {};
    for (const r of [0.25, 0.75, 1.5]) {
      v.el.playbackRate = r;
      v.el.currentTime = 1;
      await v.el.play();
      await new Promise((res) => setTimeout(res, 700));
      const bins = new Float32Array(an.frequencyBinCount);
      an.getFloatFrequencyData(bins);
      let best = 0;
      for (let i = 1; i < bins.length; i++) if (bins[i] > bins[best]) best = i;
      out[r] = (best * ctx.sampleRate) / an.fftSize;
      v.el.pause();
    }
    v.close();
    return out;
  });
  for (const [r, hz] of Object.entries(peaks)) {
    assert.ok(Math.abs(hz - 440) < 15, `at tempo ${r} the tone's peak is at ${hz.toFixed(1)} Hz, not 440 Hz`);
  }
  await context.close();
});
