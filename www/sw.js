// The lab's service worker: keeps one build of the app shell (every file of dist/: HTML, JS,
// CSS, the wasm-bindgen glue and .wasm, manifest, icons; the sample campaigns are generated
// inside the .wasm) in a cache named after that build, and answers from it, so the page
// works offline after one visit. A new build is a new sw.js (the line below is rewritten at
// build time by scripts/stamp-sw.mjs with a hash of all files); the browser installs it next
// to the running one, where it waits: the page shows "reload to update" and only the user's
// click activates it, so one page never mixes files of two builds.
// Paths are relative to this file, so the lab works under any sub-path (e.g. /inerter-lab/).
const BUILD = {"version":"dev","files":[]};
const PREFIX = 'inerter-lab-';
const CACHE = PREFIX + BUILD.version;
const scoped = (f) => new URL(f, self.registration.scope).href;

self.addEventListener('install', (event) => {
  // Fetch past the HTTP cache so the new cache holds the new build only.
  event.waitUntil(caches.open(CACHE).then((cache) =>
    Promise.all(BUILD.files.map((f) => fetch(new Request(scoped(f), { cache: 'reload' })).then((res) => {
      if (!res.ok) throw new Error(`${f}: HTTP ${res.status}`);
      return cache.put(scoped(f), res);
    })))));
});

self.addEventListener('activate', (event) => {
  event.waitUntil(caches.keys()
    .then((keys) => Promise.all(keys.filter((k) => k.startsWith(PREFIX) && k !== CACHE).map((k) => caches.delete(k))))
    .then(() => self.clients.claim()));
});

// The page's "reload to update" button.
self.addEventListener('message', (event) => {
  if (event.data && event.data.type === 'skip-waiting') self.skipWaiting();
});

self.addEventListener('fetch', (event) => {
  const req = event.request;
  if (req.method !== 'GET' || !req.url.startsWith(self.registration.scope)) return;
  // A navigation (any fragment, any query) is the page itself.
  const key = req.mode === 'navigate' ? scoped('index.html') : req.url.split('#')[0];
  event.respondWith(caches.open(CACHE)
    .then((cache) => cache.match(key, { ignoreSearch: req.mode === 'navigate' }))
    .then((hit) => hit || fetch(req)));
});
