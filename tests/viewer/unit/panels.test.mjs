// The page's small pure parts: the signals, the throttle of dragged controls, the loop range's
// steppers and the name labels' placement.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Signal, createSignals, SIGNALS } from '../../../web-viewer/js/bus.js';
import { throttled } from '../../../web-viewer/js/throttle.js';
import { placeLabels } from '../../../web-viewer/js/labels.js';

test('a signal calls its listeners in order; remove and the returned function unsubscribe', () => {
  const s = new Signal();
  const got = [];
  const off = s.add((v) => got.push(`a${v}`));
  s.add((v) => got.push(`b${v}`));
  s.dispatch(1);
  off();
  s.dispatch(2);
  assert.deepEqual(got, ['a1', 'b1', 'b2']);
  assert.equal(s.size, 1);
  assert.deepEqual(Object.keys(createSignals()), SIGNALS);
});

test('throttled: one send per period while dragging, the latest value last, at once on release', () => {
  const sent = [];
  const timers = [];
  const t = throttled((v) => sent.push(v), 150, {
    setTimer: (fn) => timers.push(fn) && timers.length,
    clearTimer: (id) => id && (timers[id - 1] = null),
  });
  t.input(1);
  t.input(2);
  t.input(3);
  assert.deepEqual(sent, []);
  assert.equal(timers.length, 1, 'one timer for the burst');
  timers[0]();
  assert.deepEqual(sent, [3], 'the latest value');
  t.input(4);
  t.commit(5);
  assert.deepEqual(sent, [3, 5], 'release sends now; the pending send is dropped');
  assert.equal(timers[1], null);
  assert.equal(t.pending, false);
});

const overlap = (a, b, sa, sb) => a.x < b.x + sb.w && b.x < a.x + sa.w && a.y < b.y + sb.h && b.y < a.y + sa.h;

test('name labels never overlap, even for dancers on one spot', () => {
  const sizes = [{ w: 80, h: 24 }, { w: 60, h: 24 }, { w: 90, h: 24 }];
  for (const anchors of [
    [{ x: 300, y: 200 }, { x: 310, y: 205 }, { x: 305, y: 190 }], // one behind the other
    [{ x: 100, y: 200 }, { x: 400, y: 200 }, { x: 700, y: 200 }], // apart: unchanged
    [{ x: 10, y: 5 }, { x: 20, y: 5 }, { x: 30, y: 5 }], // at the top corner
  ]) {
    const at = placeLabels(anchors, sizes, { width: 800, height: 600 });
    for (let i = 0; i < at.length; i++) {
      assert.ok(at[i].x >= 0 && at[i].y >= 0 && at[i].x + sizes[i].w <= 800 && at[i].y + sizes[i].h <= 600, 'inside the stage');
      for (let j = 0; j < i; j++) assert.ok(!overlap(at[i], at[j], sizes[i], sizes[j]), `labels ${i} and ${j} overlap: ${JSON.stringify(at)}`);
    }
  }
  const apart = placeLabels([{ x: 100, y: 200 }, { x: 400, y: 200 }], sizes, { width: 800, height: 600 });
  assert.deepEqual(apart, [{ x: 60, y: 176 }, { x: 370, y: 176 }], 'centred above the head when there is room');
  assert.deepEqual(placeLabels([null, { x: 100, y: 100 }], sizes, { width: 800, height: 600 })[0], null, 'a hidden dancer has none');
});

test('loop range steppers keep from <= to within the score', async () => {
  // loop.js imports the page's connection (browser only); its stepRange is pure
  const { stepRange } = await import('../../../web-viewer/js/loop-range.js');
  assert.deepEqual(stepRange({ from: 1, to: 1 }, 'to', 1, 1, 4), { from: 1, to: 2 });
  assert.deepEqual(stepRange({ from: 2, to: 2 }, 'from', 1, 1, 4), { from: 3, to: 3 }, 'from pushes to');
  assert.deepEqual(stepRange({ from: 3, to: 3 }, 'to', -1, 1, 4), { from: 2, to: 2 }, 'to pulls from');
  assert.deepEqual(stepRange({ from: 1, to: 4 }, 'from', -1, 1, 4), { from: 1, to: 4 }, 'clamped');
});

test('name labels keep clear of the stage\'s toolbars', () => {
  const sizes = [{ w: 80, h: 24 }, { w: 80, h: 24 }];
  const bar = { x: 0, y: 0, w: 300, h: 60 };
  const at = placeLabels([{ x: 100, y: 70 }, { x: 500, y: 70 }], sizes, { width: 800, height: 600 }, [bar]);
  const box = (p, s) => ({ x: p.x, y: p.y, w: s.w, h: s.h });
  assert.ok(!overlap(at[0], bar, sizes[0], bar), `a label under the toolbar: ${JSON.stringify(at[0])}`);
  assert.deepEqual(at[1], { x: 460, y: 46 }, 'one away from it stays above its head');
  assert.ok(box(at[0], sizes[0]).y >= 60, 'moved below the toolbar');
});
