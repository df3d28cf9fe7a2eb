// The top bar: back to the scores, the score's title, the room, who drives it (the conductor's
// tablet; a viewer is told plainly), the connection, and sharing the room.
import { $, on } from './dom.js';

const CONN = { connecting: 'Connecting…', connected: 'Connected', reconnecting: 'Reconnecting…', closed: 'Disconnected' };

export function mountHeader(room) {
  $('room-id').textContent = `Room ${room.id}`;
  on(room, 'back', 'click', () => room.env.onBack());
  room.signals.connection.add(({ status, detail = '' }) => {
    const b = $('conn-badge');
    b.dataset.status = status;
    b.textContent = CONN[status] || status;
    b.title = detail || '';
    const msg = $('stage-msg');
    if (status === 'closed' && detail) {
      msg.textContent = detail;
      msg.hidden = false;
    } else if (status === 'reconnecting') {
      msg.textContent = 'Connection lost — reconnecting…';
      msg.hidden = false;
    } else {
      msg.hidden = true;
    }
    document.body.dataset.conn = status;
  });
  room.signals.hello.add((h) => {
    document.title = `${h.score.title} — Arabesque`;
    $('score-title').textContent = h.score.title;
    $('score-title').title = h.score.title;
    const conductor = h.role === 'conductor';
    const badge = $('role-badge');
    badge.dataset.role = h.role;
    badge.textContent = conductor ? 'You lead' : 'Following';
    badge.title = conductor ? 'Your controls drive every tablet in this room' : 'The conductor’s tablet drives this room';
    document.body.dataset.role = h.role;
    $('viewer-note').hidden = conductor;
  });
  on(room, 'share', 'click', () => {
    const u = new URL(location.href);
    u.search = '';
    u.searchParams.set('room', room.id);
    u.searchParams.set('role', 'viewer');
    $('share-link').value = u.toString();
    $('share-dialog').showModal();
  });
  on(room, 'share-copy', 'click', async () => {
    try {
      await navigator.clipboard.writeText($('share-link').value);
      room.toast('Link copied');
    } catch {
      $('share-link').select();
    }
  });
}
