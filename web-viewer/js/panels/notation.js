// The notation beside the dancers: the shown dancer's key poses on the Benesh stave (the whole
// score in one strip, the current frame highlighted and kept in view as the room plays; tapping
// a frame seeks there), the current pose in plain ballet words, and its score lines.
import { keyAt, keysOf, scoreLines } from '../notation.js';
import { STAVE, drawStave, highlightFrame, layoutStave } from '../stave.js';
import { $ } from './dom.js';

export function mountNotation(room) {
  let keys = [];
  let shown = null; // index of the key pose shown

  const showKey = (k) => {
    shown = k;
    const key = keys[k] || null;
    const g = highlightFrame($('stave'), k);
    if (g) {
      // keep the current frame in view, a frame's width from the left
      const scroller = $('stave-scroll');
      const box = g.getBBox();
      const want = Math.max(0, box.x - box.width * 0.6);
      if (Math.abs(scroller.scrollLeft - want) > 1) scroller.scrollTo({ left: want, behavior: 'auto' });
    }
    $('pose-words').textContent = key ? key.words : 'Before the first key pose';
    const items = scoreLines(key).map((l) => {
      const li = document.createElement('li');
      li.className = l.kind;
      const n = document.createElement('span');
      n.className = 'ln';
      n.textContent = l.line ? String(l.line) : '';
      const t = document.createElement('span');
      t.className = 'tx';
      t.textContent = l.text;
      li.append(n, t);
      return li;
    });
    $('notated').replaceChildren(...items);
    $('notated').dataset.key = key ? String(k) : '';
  };

  // the stave's size follows its box's height (taller on a large landscape tablet)
  const scale = () => {
    const h = $('stave-scroll').clientHeight;
    const space = h ? Math.max(STAVE.space * 0.8, Math.min(STAVE.space * 1.6, Math.floor((h - 12) / STAVE.rows))) : STAVE.space;
    const k = space / STAVE.space;
    return { space, frameWidth: Math.round(STAVE.frameWidth * k), margin: Math.round(STAVE.margin * k) };
  };
  let drawnSpace = 0;
  const rebuild = () => {
    keys = keysOf(room.state.notation, room.state.dancer);
    const size = scale();
    drawnSpace = size.space;
    drawStave($('stave'), layoutStave(keys, size));
    showKey(keyAt(keys, room.state.shownTime));
  };
  const resized = new ResizeObserver(() => {
    if (room.state.notation && scale().space !== drawnSpace) rebuild();
  });
  resized.observe($('stave-scroll'));
  room.aborted.signal.addEventListener('abort', () => resized.disconnect());

  const buildTabs = (h) => {
    const tabs = $('dancer-tabs');
    tabs.hidden = h.dancers.length < 2;
    tabs.replaceChildren(...h.dancers.map((d, i) => {
      const b = document.createElement('button');
      b.className = `tab c${i % 8}`;
      b.role = 'tab';
      b.textContent = d.name;
      b.dataset.dancer = d.id;
      b.setAttribute('aria-selected', String(d.id === room.state.dancer));
      b.addEventListener('click', () => room.showDancer(d.id), room.listen);
      return b;
    }));
  };

  room.signals.hello.add(buildTabs);
  room.signals.notation.add(rebuild);
  room.signals.dancer.add((id) => {
    for (const b of $('dancer-tabs').children) b.setAttribute('aria-selected', String(b.dataset.dancer === id));
    rebuild();
  });
  room.signals.time.add((t) => {
    const k = keyAt(keys, t);
    if (k !== shown) showKey(k);
  });
  $('stave').addEventListener('click', (e) => {
    const g = e.target.closest('.frame');
    if (!g || !room.conductor) return;
    const key = keys[Number(g.dataset.keyIndex)];
    if (key) room.seekTime(key.time);
  }, room.listen);
}
