// The rehearsal page's service worker: the installed app opens and runs its shell when the
// service cannot be reached for a moment (a tablet between access points, the service
// restarting), on a studio network without internet (everything comes from the service).
//
// Contract:
//  - Served by `arabesque serve` at /sw.js with `Service-Worker-Allowed: /` and
//    `Cache-Control: no-cache`: it controls the whole site and a new build's worker is fetched
//    on every visit.
//  - The shell and the modules (same-origin GETs of the viewer's files, the room protocol's
//    decoder /proto/arabesque-proto.mjs, the default avatar /api/avatar.glb) are network first:
//    online a tablet always runs what the service serves now (the decoder must be the one this
//    build has); the cache answers only when the network fails. A navigation with a query
//    (/?room=ID&role=...) falls back to the cached page /.
//  - The API's data (scores, rooms, notation, exports, /metrics, /livez, /readyz) and the room's
//    WebSocket are never cached nor answered from a cache: the worker does not touch them, so
//    they fail offline as they would without it. Nothing but a 200 answer to a plain GET
//    without credentials is stored.
//  - The page tells the worker what it loaded (message {type: 'cache', urls}) so the modules it
//    imports are kept even when they are not in SHELL (a module added to the page later).
const CACHE = 'arabesque-shell-1';
const SHELL = [
  './', 'index.html', 'style.css', 'app.js', 'manifest.json', 'icons/icon.svg', 'icons/icon-192.png',
  'icons/icon-512.png', 'vendor/three/three.module.js', 'vendor/three/three.core.js',
  'vendor/three/addons/loaders/GLTFLoader.js', 'vendor/three/addons/controls/OrbitControls.js',
  'vendor/three/addons/utils/SkeletonUtils.js', 'vendor/three/addons/utils/BufferGeometryUtils.js',
  'proto/arabesque-proto.mjs',
];
// API paths that are files, not live data.
const STATIC_API = new Set(['/api/avatar.glb']);

const scope = new URL(self.registration.scope);

/** Whether a request may be answered from, and stored in, the cache. */
function cacheable(request) {
  if (request.method !== 'GET' || request.headers.has('authorization')) return false;
  const url = new URL(request.url);
  if (url.origin !== scope.origin) return false;
  if (STATIC_API.has(url.pathname)) return true;
  return !/^\/(api|ws|metrics|livez|readyz)(\/|$)/.test(url.pathname);
}

async function store(cache, request, response) {
  if (response && response.status === 200 && response.type === 'basic' && !response.headers.has('set-cookie')) {
    await cache.put(request, response.clone());
  }
  return response;
}

self.addEventListener('install', (event) => {
  event.waitUntil((async () => {
    const cache = await caches.open(CACHE);
    // one missing file (vendor/ not installed) must not stop the others being kept
    await Promise.all(SHELL.map(async (path) => {
      const request = new Request(new URL(path, scope), { cache: 'no-cache' });
      try {
        await store(cache, request, await fetch(request));
      } catch {
        // offline at install: kept at the first use instead
      }
    }));
    await self.skipWaiting();
  })());
});

self.addEventListener('activate', (event) => {
  event.waitUntil((async () => {
    for (const name of await caches.keys()) if (name.startsWith('arabesque-') && name !== CACHE) await caches.delete(name);
    await self.clients.claim();
  })());
});

self.addEventListener('message', (event) => {
  const m = event.data;
  if (!m || m.type !== 'cache' || !Array.isArray(m.urls)) return;
  event.waitUntil((async () => {
    const cache = await caches.open(CACHE);
    for (const u of m.urls.slice(0, 200)) {
      let request;
      try {
        request = new Request(new URL(String(u), scope));
      } catch {
        continue;
      }
      if (!cacheable(request) || (await cache.match(request))) continue;
      try {
        await store(cache, request, await fetch(request));
      } catch {
        // offline: the next visit keeps it
      }
    }
  })());
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (!cacheable(request)) return; // the network alone, as without a worker
  event.respondWith((async () => {
    const cache = await caches.open(CACHE);
    // a room's address (/?room=ID&role=...) is the page itself: kept once, as /
    const url = new URL(request.url);
    const key = request.mode === 'navigate' && url.pathname === scope.pathname ? new Request(scope.href) : request;
    try {
      return await store(cache, key, await fetch(request));
    } catch (e) {
      const hit = await cache.match(key, { ignoreVary: true })
        || (request.mode === 'navigate' ? await cache.match(scope.href) : undefined);
      if (hit) return hit;
      throw e;
    }
  })());
});
