// Control-message helpers and client-side validation against proto/vectors/control.json (the
// verdicts the C++ server parser gives), and the hello/state/error examples.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import {
  control, validateControl, validateControlText, parseServerMessage, ERROR_CODES, decodeFrame,
} from '../arabesque-proto.mjs';

const dir = new URL('../../vectors/', import.meta.url);
const readJson = (name) => JSON.parse(readFileSync(new URL(name, dir), 'utf8'));
const cases = readJson('control.json');

// What JSON.parse cannot see: duplicate keys (last wins), 2.0 vs 2, numbers beyond double range
// (parsed as Infinity). The server is the authority there; these are the client's verdicts.
const JS_DIFFERS = { duplicate_key: 0, seek_bar_float: 0, number_overflow: 4004 };

function textOf(c) {
  if ('text' in c) return c.text;
  const bytes = Uint8Array.from(c.text_hex.match(/../g).map((h) => parseInt(h, 16)));
  return new TextDecoder('utf-8', { fatal: true }).decode(bytes); // throws on invalid UTF-8
}

for (const c of cases) {
  test(`control vector ${c.name}`, () => {
    let v;
    try {
      v = validateControlText(textOf(c));
    } catch (e) {
      assert.ok(e instanceof TypeError, String(e)); // invalid UTF-8 never reaches a string
      assert.equal(c.code, ERROR_CODES.bad_message);
      return;
    }
    const expected = c.name in JS_DIFFERS ? JS_DIFFERS[c.name] : c.valid ? 0 : c.code;
    assert.equal(v.ok ? 0 : v.code, expected, v.message);
    if (!v.ok) assert.equal(ERROR_CODES[v.error], v.code);
    if (c.valid) assert.ok(validateControl(c.canonical).ok);
  });
}

test('the builders produce the canonical messages of the vectors', () => {
  const canon = Object.fromEntries(cases.filter((c) => c.valid).map((c) => [c.name, c.canonical]));
  assert.deepEqual(control.play(), canon.play);
  assert.deepEqual(control.pause('c-1'), canon.pause_with_string_id);
  assert.deepEqual(control.seek({ time: 12.5 }, 7), canon.seek_time);
  assert.deepEqual(control.seek({ bar: 3 }), canon.seek_bar);
  assert.deepEqual(control.seek({ bar: 3, count: 2.5 }, 9007199254740991), canon.seek_bar_count);
  assert.deepEqual(control.tempo(0.25), canon.tempo_min);
  assert.deepEqual(control.loop(2, 4), canon.loop);
  assert.deepEqual(control.loopOff(), canon.loop_off);
  assert.deepEqual(control.effort({ weight: -1, time: 0.25, space: 1 }), canon.effort_all);
  assert.deepEqual(control.effort({ weight: 0.5 }), canon.effort_partial);
  assert.deepEqual(control.effort(), canon.effort_clear);
  assert.deepEqual(control.choose(['A', 'B']), canon.choose);
  assert.deepEqual(control.choose([]), canon.choose_none);
});

test('the builders refuse what the server would refuse', () => {
  assert.throws(() => control.tempo(2), RangeError);
  assert.throws(() => control.tempo(Number.NaN), RangeError);
  assert.throws(() => control.seek({ time: -1 }), RangeError);
  assert.throws(() => control.seek({ bar: 0 }), RangeError);
  assert.throws(() => control.loop(4, 2), RangeError);
  assert.throws(() => control.effort({ space: 1.5 }), RangeError);
  assert.throws(() => control.choose(['A', 'A']), RangeError);
  assert.throws(() => control.play(-1), RangeError);
  assert.throws(() => control.play(''), RangeError);
});

test('hello, state and error examples are well formed', () => {
  const hello = parseServerMessage(readFileSync(new URL('hello.json', dir), 'utf8'));
  assert.equal(hello.type, 'hello');
  assert.equal(hello.protocol, 1);
  const joints = hello.skeleton.joints;
  assert.equal(joints.length, 51);
  joints.forEach((j, i) => {
    assert.equal(typeof j.name, 'string');
    assert.ok(i === 0 ? j.parent === null : j.parent >= 0 && j.parent < i);
    assert.equal(j.offset.length, 3);
  });
  assert.ok(['conductor', 'viewer'].includes(hello.role));
  for (const d of hello.dancers) assert.ok(Array.isArray(hello.timeline.key_times[d.id]));
  // The frame vectors use the hello's skeleton.
  const f = decodeFrame(new Uint8Array(readFileSync(new URL('identity_1x51.bin', dir))), { jointCount: joints.length });
  assert.equal(f.jointCount, joints.length);
  const state = readJson('state.json');
  assert.equal(state.type, 'state');
  assert.deepEqual(Object.keys(state.state).sort(), ['at_us', 'dancers', 'effort', 'loop', 'music_aloud', 'playing', 'seq', 'tempo', 'time']);
  const error = readJson('error.json');
  assert.equal(error.code, ERROR_CODES[error.error]);
  assert.equal(parseServerMessage('[1]'), null);
  assert.equal(parseServerMessage('nope'), null);
});
