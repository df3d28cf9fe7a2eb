// Keys: space play/pause · ←/→ a count · shift+←/→ a bar · [ ] key poses · Home · 1-5 cameras ·
// M mirror · L loop.
import { $ } from './dom.js';

const PRESET_KEYS = ['audience', 'behind', 'side', 'top', 'free'];

export function mountKeyboard(room) {
  document.addEventListener('keydown', (e) => {
    if (e.target.closest('input[type=text], textarea, input:not([type]), dialog')) return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const k = e.key;
    let handled = true;
    if (k === ' ' || k === 'k') room.togglePlay();
    else if (k === 'ArrowLeft') room.step(e.shiftKey ? 'bar' : 'count', -1);
    else if (k === 'ArrowRight') room.step(e.shiftKey ? 'bar' : 'count', 1);
    else if (k === '[') room.step('key', -1);
    else if (k === ']') room.step('key', 1);
    else if (k === 'Home') room.conductor && room.seekTime(0);
    else if (k === 'm' || k === 'M') room.setView({ mirror: !room.state.mirror });
    else if (k === 'l' || k === 'L') $('loop-toggle').click();
    else if (k >= '1' && k <= '5') room.setView({ preset: PRESET_KEYS[Number(k) - 1] });
    else handled = false;
    if (handled) e.preventDefault();
  }, room.listen);
}
