// Registers the service worker (sw.js: the shell and modules kept for when the service cannot
// be reached) and tells it what this page loaded, so every module the page imports is kept.
// Browsers run service workers only in a secure context: the page served over HTTPS, or from
// localhost; elsewhere the page works as before, online only.
export function registerOffline(window) {
  const nav = window.navigator;
  if (!('serviceWorker' in nav) || !window.isSecureContext) return null;
  const loaded = () => window.performance.getEntriesByType('resource').map((e) => e.name)
    .filter((u) => u.startsWith(window.location.origin));
  const tell = async () => {
    const reg = await nav.serviceWorker.ready;
    if (reg.active) reg.active.postMessage({ type: 'cache', urls: [window.location.origin + '/', ...loaded()] });
  };
  const registered = nav.serviceWorker.register(new URL('sw.js', window.location.href), { scope: './' })
    .catch((e) => console.warn('offline worker not registered:', e.message));
  // once at load, once more after the room's avatar and notation came in
  window.addEventListener('load', () => {
    tell();
    window.setTimeout(tell, 8000);
  }, { once: true });
  return registered;
}
