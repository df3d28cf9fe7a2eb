// The dragged controls that change the room: the tempo and the three Effort factors, each sent
// through a throttle while dragging and exactly on release; while one is dragged the room's
// state does not move it back.
import { control } from '../connection.js';
import { throttled } from '../throttle.js';
import { $, on } from './dom.js';

export function mountThrottles(room) {
  // tempo
  let tempoDragging = false;
  const tempo = throttled((v) => room.send(control.tempo(v / 100)));
  on(room, 'tempo', 'input', () => {
    tempoDragging = true;
    const v = Number($('tempo').value);
    $('tempo-out').textContent = `${v}%`;
    tempo.input(v);
  });
  on(room, 'tempo', 'change', () => {
    tempoDragging = false;
    tempo.commit(Number($('tempo').value));
  });

  // effort
  let effortDragging = false;
  const effort = throttled((e) => room.send(control.effort(e)));
  for (const input of document.querySelectorAll('[data-effort]')) {
    input.addEventListener('input', () => {
      effortDragging = true;
      const k = input.dataset.effort;
      room.state.effort = { ...room.state.effort, [k]: Number(input.value) };
      input.classList.remove('is-score');
      document.querySelector(`output[data-for="${k}"]`).textContent = Number(input.value).toFixed(2);
      effort.input(room.state.effort);
    }, room.listen);
    input.addEventListener('change', () => {
      effortDragging = false;
      effort.commit(room.state.effort);
    }, room.listen);
  }
  on(room, 'effort-reset', 'click', () => room.send(control.effort({})));
  on(room, 'effort-open', 'click', () => {
    const e = $('effort');
    const open = e.dataset.open !== 'true';
    e.dataset.open = String(open);
    $('effort-open').setAttribute('aria-expanded', String(open));
  });

  room.signals.roomState.add((s) => {
    if (!tempoDragging) {
      $('tempo').value = String(Math.round(s.tempo * 100));
      $('tempo-out').textContent = `${Math.round(s.tempo * 100)}%`;
    }
    if (!effortDragging) {
      room.state.effort = { ...s.effort };
      for (const input of document.querySelectorAll('[data-effort]')) {
        const k = input.dataset.effort;
        const v = s.effort[k];
        input.value = String(v ?? 0);
        input.classList.toggle('is-score', v === null);
        document.querySelector(`output[data-for="${k}"]`).textContent = v === null ? 'score' : v.toFixed(2);
      }
      const set = ['weight', 'time', 'space'].filter((k) => s.effort[k] !== null);
      $('effort-summary').textContent = set.length
        ? set.map((k) => `${k} ${s.effort[k] > 0 ? '+' : ''}${s.effort[k].toFixed(2)}`).join(' · ')
        : "score's own";
    }
  });
}
