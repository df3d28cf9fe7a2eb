// Arabesque rehearsal viewer: the start screen (scores, rooms, submitting a score) and the room
// (js/room.js: the dancers, the notation, the transport, in panels around one state and its
// signals). Plain ES modules, no build step.
//
// URL: /?room=ID&role=conductor|viewer[&token=T][&avatar=URL]
//   role   what the page asks the server for (the hello's role is what it gets)
//   token  the service's access token, when it runs with one (also kept for this tab)
//   avatar an avatar GLB to use instead of the hello's avatar_url (for trying avatars out)
import { Room } from './js/room.js';
import { Studio } from './js/scene.js';
import { initStart } from './js/start.js';
import { registerOffline } from './js/offline.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const token = params.get('token') || sessionStorage.getItem('arabesque.token') || '';
if (params.get('token')) sessionStorage.setItem('arabesque.token', params.get('token'));

// Exposed for the end-to-end tests and for curious people at the console.
const debug = (window.__arabesque = { frames: 0, renders: 0, draws: 0, ready: false, sample: null, errors: [] });

let room = null; // the current room
let studio = null; // one WebGL studio for the page's life

function toast(text, ms = 3500) {
  const t = $('toast');
  t.textContent = text;
  t.hidden = false;
  clearTimeout(toast.timer);
  toast.timer = setTimeout(() => (t.hidden = true), ms);
}

const authHeaders = () => (token ? { authorization: `Bearer ${token}` } : {});

function showStart() {
  if (room) room.close();
  room = null;
  $('room').hidden = true;
  $('start').hidden = false;
  document.title = 'Arabesque — rehearsal';
  initStart({ openRoom, authHeaders, toast });
}

function openRoom(id, role) {
  const u = new URL(location.href);
  u.search = '';
  u.searchParams.set('room', id);
  u.searchParams.set('role', role);
  if (params.get('avatar')) u.searchParams.set('avatar', params.get('avatar'));
  history.pushState({}, '', u);
  showRoom(id, role);
}

function showRoom(id, role) {
  $('start').hidden = true;
  $('room').hidden = false;
  if (room) room.close();
  studio ||= new Studio($('canvas-host'));
  room = new Room(id, role, {
    token, studio, toast, debug,
    avatar: params.get('avatar'),
    onBack: () => {
      history.pushState({}, '', location.pathname);
      showStart();
    },
  });
  debug.room = room;
}

function route() {
  const p = new URLSearchParams(location.search);
  const id = p.get('room');
  if (id) showRoom(id, p.get('role') === 'conductor' ? 'conductor' : 'viewer');
  else showStart();
}

window.addEventListener('popstate', () => route());
window.addEventListener('error', (e) => debug.errors.push(String(e.message)));
route();
registerOffline(window);
