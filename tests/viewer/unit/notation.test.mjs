// web-viewer/js/notation.js and stave.js: the service's notation document read for the stave,
// the key pose in force, the score lines, and the stave's geometry (pure layout).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { countLabel, keyAt, keysOf, scoreLines } from '../../../web-viewer/js/notation.js';
import { layoutStave } from '../../../web-viewer/js/stave.js';

const sign = (height, width, depth, extra = {}) => ({ height, width, depth, by: 'sign', line: 9, ...extra });
const key = (index, time, bar, count, signs, more = {}) => ({
  index, time, bar, count, signs, bends: {}, words: `pose ${index}`,
  frame: { line: 10 + index, text: `frame at ${count}` }, lines: [], ...more,
});
const standing = {
  'right-hand': sign(2, 0.1, 'level', { by: 'arms' }),
  'left-hand': sign(2, 0.1, 'level', { by: 'arms' }),
  'right-foot': sign(1, 0.05, 'level', { by: 'feet', support: true }),
  'left-foot': sign(1, 0.05, 'level', { by: 'feet', support: true }),
};
const raised = { ...standing, 'right-hand': sign(6, 0.2, 'front'), 'left-hand': sign(4, 1, 'behind') };
const doc = {
  format: 'arabesque.notation/1',
  dancers: [
    { id: 'A', name: 'Anna', keys: [key(0, 0, 1, 1, standing), key(1, 1.5, 1, 3, raised, { lines: [{ line: 14, text: 'right-hand 6 0.2 front' }] }), key(2, 2.5, 2, 1, raised)] },
    { id: 'B', name: 'Boris', keys: [] },
  ],
};

test('keysOf: a dancer\'s key poses, none for an unknown dancer or no document', () => {
  assert.equal(keysOf(doc, 'A').length, 3);
  assert.deepEqual(keysOf(doc, 'B'), []);
  assert.deepEqual(keysOf(doc, 'Z'), []);
  assert.deepEqual(keysOf(null, 'A'), []);
});

test('keyAt: the key pose in force is the last one reached', () => {
  const keys = keysOf(doc, 'A');
  assert.equal(keyAt(keys, -1), -1);
  assert.equal(keyAt(keys, 0), 0);
  assert.equal(keyAt(keys, 1.4998), 0);
  assert.equal(keyAt(keys, 1.49995), 1, 'within 0.1 ms counts as reached');
  assert.equal(keyAt(keys, 2), 1);
  assert.equal(keyAt(keys, 99), 2);
  assert.equal(keyAt([], 1), -1);
});

test('counts as written above the stave', () => {
  assert.equal(countLabel(1), '1');
  assert.equal(countLabel(2.5), '2&');
  assert.equal(countLabel(2.25), '2.25');
});

test('score lines: the frame, its comment, its statements, or that it holds the pose', () => {
  const keys = keysOf(doc, 'A');
  assert.deepEqual(scoreLines(keys[1]), [
    { kind: 'frame', line: 11, text: 'frame at 3' },
    { kind: 'stmt', line: 14, text: 'right-hand 6 0.2 front' },
  ]);
  const held = scoreLines({ ...keys[2], frame: { line: 20, text: 'frame at 1', comment: 'hold' } });
  assert.deepEqual(held.map((l) => l.kind), ['frame', 'comment', 'note']);
  assert.equal(scoreLines(null)[0].kind, 'note');
});

test('the stave: five lines, one frame per key pose, a bar line where the bar changes', () => {
  const L = layoutStave(keysOf(doc, 'A'), { space: 20, frameWidth: 100, margin: 10 });
  assert.equal(L.lines.length, 5);
  assert.equal(L.lines[0] - L.lines[4], 80, 'four spaces from the floor line to the top of the head');
  assert.equal(L.frames.length, 3);
  assert.deepEqual(L.barLines.map((b) => b.bar), [1, 2, null], 'bar 1, bar 2, the closing bar line');
  assert.ok(L.barLines[1].x >= L.frames[1].x0 + L.frames[1].width - 1e-9 && L.barLines[1].x <= L.frames[2].x0);
  assert.deepEqual(L.frames.map((f) => f.label), ['1', '3', '1']);
  assert.ok(L.width > L.frames[2].x0 + L.frames[2].width);
});

test('the stave is read from behind: the dancer\'s right on the right, heights on the lines', () => {
  const L = layoutStave(keysOf(doc, 'A'), { space: 20, frameWidth: 100, margin: 10 });
  const f = L.frames[1];
  const at = (name) => f.signs.find((s) => s.name === name);
  const floor = L.lines[0];
  const head = L.lines[4];
  assert.ok(at('right-hand').x > f.cx, 'right hand right of the centre');
  assert.ok(at('left-hand').x < f.cx, 'left hand left of it');
  assert.equal(at('left-hand').x, f.cx - 36, 'width 1 is the frame\'s reach (0.36 of its width)');
  assert.equal(at('right-hand').y, head - 20, 'height 6: a space above the top line');
  assert.equal(at('left-hand').y, L.lines[3], 'height 4 on the shoulder line');
  assert.equal(at('right-foot').y, floor);
  assert.equal(at('right-hand').depth, 'front');
  assert.equal(at('left-hand').depth, 'behind');
  assert.equal(at('right-foot').limb, 'foot');
  assert.equal(at('right-foot').support, true);
  assert.equal(at('right-hand').support, false);
  assert.equal(at('right-hand').touches, false);
});

test('a hand on the hip or the shoulder is marked as touching', () => {
  const k = key(0, 0, 1, 1, { ...standing, 'left-hand': sign(3, 0.4, 'level', { contact: 'on-hip' }) });
  const f = layoutStave([k]).frames[0];
  assert.equal(f.signs.find((s) => s.name === 'left-hand').touches, true);
  assert.equal(f.signs.find((s) => s.name === 'right-hand').touches, false);
});

test('bends are placed like signs', () => {
  const k = key(0, 0, 1, 1, standing, { bends: { 'right-knee': { height: 2, width: 0.5, depth: 'front', line: 3 } } });
  const L = layoutStave([k], { space: 20, frameWidth: 100 });
  assert.equal(L.frames[0].bends.length, 1);
  assert.equal(L.frames[0].bends[0].x, L.frames[0].cx + 18);
  assert.equal(L.frames[0].bends[0].y, L.lines[1]);
});

test('an empty score lays out no frames', () => {
  const L = layoutStave([]);
  assert.equal(L.frames.length, 0);
  assert.ok(L.width > 0 && L.height > 0);
});

const centre = (tilt = 0, turn = 0, bend = 0, line = 0) => ({ tilt, turn, bend, line });
const at = (x, z, facing = 'front') => ({ x, z, facing });

test('head and body signs: none when square, above the stave (over height 6), leaning to the side read from behind', () => {
  const keys = [
    key(0, 0, 1, 1, standing, { head: centre(), body: centre(), location: at(0, 0) }),
    key(1, 1, 1, 2, standing, { head: centre(0.4, -0.5, 0.3, 12), body: centre(-0.2, 0, -0.4, 13), location: at(0, 0) }),
  ];
  const L = layoutStave(keys, { space: 20, frameWidth: 100, margin: 10 });
  assert.equal(L.frames[0].head, null, 'a square head has no sign');
  assert.equal(L.frames[0].body, null);
  const { head, body, cx } = L.frames[1];
  const six = L.lines[4] - 20;
  assert.ok(head.y < six - 10 && body.y < six - 10, 'above height 6, clear of a raised hand');
  assert.ok(head.y > 0 && body.y > 0);
  assert.ok(head.x < cx && body.x > cx, 'the head left of the frame\'s centre, the body right of it');
  assert.ok(head.lean < 0, 'a head tilted to the dancer\'s left leans left (the stave is read from behind)');
  assert.ok(body.lean > 0, 'a body tilted right leans right');
  assert.equal(head.turn, 'right', 'turn -0.5 is to the right');
  assert.equal(body.turn, null);
  assert.equal(head.bend, 'front', 'bent forward: the in-front sign');
  assert.equal(body.bend, 'behind', 'arched back: the behind sign');
});

test('the place on the stage: at the first key pose and where the dancer travels or turns, a plan seen from behind', () => {
  const keys = [
    key(0, 0, 1, 1, standing, { location: at(0, 0) }),
    key(1, 1, 1, 2, standing, { location: at(0, 0) }),
    key(2, 2, 1, 3, standing, { location: at(1.5, 1) }),
    key(3, 3, 2, 1, standing, { location: at(1.5, 1, 'right') }),
  ];
  const L = layoutStave(keys, { space: 20, frameWidth: 100, margin: 10 });
  const [p0, p1, p2, p3] = L.frames.map((f) => f.place);
  assert.ok(p0 && !p0.from, 'the first key pose says where the dancer stands');
  assert.equal(p1, null, 'the same place and facing: nothing');
  assert.ok(p2.from, 'a travel: from the previous place');
  assert.ok(p2.x < p2.from.x, '+X (the dancer\'s left facing front) is to the left, read from behind');
  assert.ok(p2.y < p2.from.y, 'towards the audience is up');
  assert.ok(p3 && !p3.from && p3.facing[0] > 0.9, 'turned to face right: drawn facing right, no travel');
  for (const p of [p0, p2, p3]) {
    assert.ok(p.box.y > L.lines[0] + 10, 'below the floor line and its support arcs');
    assert.ok(p.box.y + p.box.h <= L.height, 'inside the stave');
    assert.ok(p.x >= p.box.x && p.x <= p.box.x + p.box.w && p.y >= p.box.y && p.y <= p.box.y + p.box.h);
  }
});

test('keys without head, body or location (an older service) draw the extremities alone', () => {
  const f = layoutStave([key(0, 0, 1, 1, standing)]).frames[0];
  assert.equal(f.head, null);
  assert.equal(f.body, null);
  assert.equal(f.place, null);
  assert.equal(f.signs.length, 4);
});
