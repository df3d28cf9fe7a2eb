// web-viewer/js/timeline.js: score time <-> bar and count, how counts are said, stepping.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { allKeyTimes, formatTime, locate, sayCount, stepBar, stepCount, stepKey, timeOf } from '../../../web-viewer/js/timeline.js';

// three bars of 3/4 at 72 bpm: a count is 5/6 s, a bar 2.5 s
const bars = [1, 2, 3].map((bar, i) => ({ bar, start: i * 2.5, duration: 2.5, counts: 3 }));

test('locate finds the bar and the fractional count', () => {
  assert.deepEqual({ ...locate(bars, 0), barInfo: null }, { bar: 1, count: 1, barInfo: null, index: 0 });
  const h = locate(bars, 2.5 + 5 / 6 * 1.5); // bar 2, half way through count 2
  assert.equal(h.bar, 2);
  assert.ok(Math.abs(h.count - 2.5) < 1e-9);
  assert.equal(locate(bars, 99).bar, 3, 'clamped into the last bar');
  assert.ok(locate(bars, 99).count < 4, 'never count 4 of a 3/4 bar');
  assert.equal(locate([], 1).index, -1);
});

test('timeOf is locate\'s inverse', () => {
  for (const [bar, count] of [[1, 1], [2, 3], [3, 2.5]]) {
    const h = locate(bars, timeOf(bars, bar, count));
    assert.equal(h.bar, bar);
    assert.ok(Math.abs(h.count - count) < 1e-9);
  }
  assert.equal(timeOf(bars, 7, 1), 0, 'no such bar');
});

test('counts are said as a répétiteur says them', () => {
  assert.equal(sayCount(1), '1');
  assert.equal(sayCount(1.49), '1');
  assert.equal(sayCount(1.5), '1 and');
  assert.equal(sayCount(3.99), '3 and');
});

test('stepping by count crosses bar lines and stops at the ends', () => {
  assert.deepEqual(stepCount(bars, 0, 1), { bar: 1, count: 2 });
  assert.deepEqual(stepCount(bars, timeOf(bars, 1, 3), 1), { bar: 2, count: 1 });
  assert.deepEqual(stepCount(bars, timeOf(bars, 2, 1), -1), { bar: 1, count: 3 });
  assert.deepEqual(stepCount(bars, timeOf(bars, 2, 1.4), -1), { bar: 2, count: 1 }, 'inside a count: back to its start');
  assert.deepEqual(stepCount(bars, 0, -1), { bar: 1, count: 1 });
  assert.equal(stepCount(bars, timeOf(bars, 3, 3), 1), null);
});

test('stepping by bar: previous goes to this bar\'s start first', () => {
  assert.deepEqual(stepBar(bars, timeOf(bars, 2, 2), -1), { bar: 2, count: 1 });
  assert.deepEqual(stepBar(bars, timeOf(bars, 2, 1), -1), { bar: 1, count: 1 });
  assert.deepEqual(stepBar(bars, timeOf(bars, 3, 2), 1), { bar: 3, count: 1 }, 'the last bar stays');
});

test('key times of every dancer merged, and stepping between them', () => {
  const keys = allKeyTimes({ A: [0, 1, 2.5], B: [1.0004, 2, 3] });
  assert.deepEqual(keys, [0, 1, 2, 2.5, 3]);
  assert.equal(stepKey(keys, 1, 1), 2);
  assert.equal(stepKey(keys, 1, -1), 0);
  assert.equal(stepKey(keys, 3, 1), null);
  assert.equal(stepKey(keys, 0, -1), null);
});

test('times are written m:ss.cc', () => {
  assert.equal(formatTime(0), '0:00.00');
  assert.equal(formatTime(75.456), '1:15.46');
  assert.equal(formatTime(-1), '0:00.00');
});
