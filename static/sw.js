// The InterDreamer service worker: after the first visit the app, its assets and every
// same-origin GET it has made (objects, world models, contact maps, opened shares) come from
// this cache when the server cannot be reached. `cargo xtask build-web` fills in the two
// placeholders: this build's cache name and the app shell to keep.
//
// Strategy:
// - content-hashed files under /pkg/ never change: cache first;
// - everything else: the network first (so a running server always wins), the cache when the
//   network fails; a page navigation with nothing cached falls back to the cached app shell;
// - LLM planning, the server's config and health, and every non-GET request (sharing) are
//   never cached: offline they fail, and the page says they are unavailable.

const CACHE = '{{CACHE_NAME}}';
const APP_SHELL = {{APP_SHELL}};
const NEVER_CACHED = ['/api/config', '/api/plan', '/api/t2m', '/healthz'];

self.addEventListener('install', (event) => {
  event.waitUntil(
    caches.open(CACHE).then((cache) => cache.addAll(APP_SHELL)).then(() => self.skipWaiting()),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches.keys()
      .then((keys) => Promise.all(
        keys.filter((key) => key.startsWith('interdreamer-') && key !== CACHE)
          .map((key) => caches.delete(key)),
      ))
      .then(() => self.clients.claim()),
  );
});

const keep = async (request, response) => {
  if (response.ok && response.type === 'basic') {
    const cache = await caches.open(CACHE);
    await cache.put(request, response.clone());
  }
  return response;
};

const cacheFirst = async (request) => {
  const cached = await caches.match(request);
  if (cached) return cached;
  return keep(request, await fetch(request));
};

const networkFirst = async (request) => {
  try {
    return await keep(request, await fetch(request));
  } catch (offline) {
    const cached = await caches.match(request);
    if (cached) return cached;
    if (request.mode === 'navigate') {
      const shell = await caches.match('/');
      if (shell) return shell;
    }
    throw offline;
  }
};

// The page asks for this after its first generation: every catalogue object and its contact
// maps, so that any object can be generated with offline, not only those already used.
const warm = async (urls, client) => {
  const cache = await caches.open(CACHE);
  let kept = 0;
  for (const url of urls) {
    if (await cache.match(url)) { kept++; continue; }
    try {
      const response = await fetch(url);
      if (response.ok) { await cache.put(url, response); kept++; }
    } catch (offline) {
      break;
    }
  }
  // Tell the page how many of the URLs are now kept.
  if (client) client.postMessage({ type: 'warmed', kept, of: urls.length });
};

self.addEventListener('message', (event) => {
  const data = event.data;
  if (!data || data.type !== 'warm' || !Array.isArray(data.urls)) return;
  const urls = data.urls.filter((url) => typeof url === 'string' && url.startsWith('/') && !url.startsWith('//'));
  event.waitUntil(warm(urls, event.source));
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET') return;
  const url = new URL(request.url);
  if (url.origin !== self.location.origin) return;
  if (NEVER_CACHED.some((path) => url.pathname === path || url.pathname.startsWith(`${path}/`))) return;
  event.respondWith(url.pathname.startsWith('/pkg/') ? cacheFirst(request) : networkFirst(request));
});
