// How the stage is seen: the camera views (front, behind, side, top, orbit), the close-ups
// (whole body, arms, feet), mirror mode, and the dancers' name labels (never overlapping).
import { placeLabels } from '../labels.js';
import { $, on } from './dom.js';

// A name label's height and the gap under it (style.css .name-label).
const LABEL_ROW_PX = 30;

export function mountView(room) {
  const menu = (open) => {
    $('camera-presets').hidden = !open;
    $('view-menu').setAttribute('aria-expanded', String(open));
  };
  on(room, 'view-menu', 'click', () => menu($('camera-presets').hidden));
  document.addEventListener('pointerdown', (e) => {
    if (!e.target.closest('.stage-tools.left')) menu(false);
  }, room.listen);
  for (const b of document.querySelectorAll('#camera-presets [data-preset]')) {
    b.addEventListener('click', () => {
      room.setView({ preset: b.dataset.preset });
      menu(false);
    }, room.listen);
  }
  for (const b of document.querySelectorAll('#closeups [data-focus]')) {
    b.addEventListener('click', () => {
      room.studio.setFocus(b.dataset.focus);
      for (const x of document.querySelectorAll('#closeups [data-focus]')) x.setAttribute('aria-checked', String(x === b));
    }, room.listen);
  }
  on(room, 'mirror', 'click', () => room.setView({ mirror: !room.state.mirror }));
  // the view's controls (a row above the picture, style.css), in the picture's px: the camera
  // frames the dancers clear of any over it, and in a duet with room for the name labels above
  // the highest head
  const corners = () => {
    const host = $('canvas-host').getBoundingClientRect();
    return [...document.querySelectorAll('.stage-tools')].map((t) => {
      const r = t.getBoundingClientRect();
      return { x: r.left - host.left, y: r.top - host.top, w: r.width, h: r.height };
    }).filter((t) => t.y + t.h > 0 && t.w > 0);
  };
  const inset = () => {
    const duet = room.hello && room.hello.dancers.length > 1;
    room.studio.setOverlays({ tools: corners(), labelPx: duet ? LABEL_ROW_PX : 0 });
  };
  room.signals.hello.add(inset);
  const watch = new ResizeObserver(inset);
  watch.observe($('stage'));
  room.aborted.signal.addEventListener('abort', () => watch.disconnect());
  room.signals.view.add(({ preset, mirror }) => {
    for (const b of document.querySelectorAll('#camera-presets [data-preset]')) {
      b.setAttribute('aria-checked', String(b.dataset.preset === preset));
      if (b.dataset.preset === preset) $('view-name').textContent = b.textContent;
    }
    $('mirror').setAttribute('aria-pressed', String(mirror));
    document.body.dataset.mirror = String(mirror);
  });

  let labels = [];
  let sizes = [];
  room.signals.hello.add((h) => {
    labels = h.dancers.map((d, i) => {
      const s = document.createElement('span');
      s.className = `name-label c${i % 8}`;
      s.textContent = d.name;
      s.hidden = true;
      return s;
    });
    sizes = [];
    $('name-labels').replaceChildren(...(h.dancers.length > 1 ? labels : []));
  });
  room.signals.drawn.add(() => {
    if (labels.length < 2) return;
    if (sizes.length !== labels.length || sizes.some((s) => !s.w)) {
      for (const l of labels) l.hidden = false;
      sizes = labels.map((l) => ({ w: l.offsetWidth, h: l.offsetHeight }));
    }
    const host = $('canvas-host');
    const at = placeLabels(room.studio.labelPositions(), sizes, { width: host.clientWidth, height: host.clientHeight }, corners());
    at.forEach((p, i) => {
      const l = labels[i];
      l.hidden = !p;
      if (p) l.style.transform = `translate(${p.x.toFixed(1)}px, ${p.y.toFixed(1)}px)`;
    });
  });
}
