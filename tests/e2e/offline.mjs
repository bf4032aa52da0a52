// Hosting checks, run in both engines (run.mjs: Chromium, firefox.mjs: Firefox): the page
// served under a sub-path as a project page is (/inerter-lab/), worker included; offline
// after one visit (service worker); and a changed build offered as "reload to update".
// Each test serves its own copy of dist/ so it can stop the server or change the build.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serve } from './serve.mjs';

const SUB = '/inerter-lab/';
const STAMP = path.join(path.dirname(new URL(import.meta.url).pathname), '../../scripts/stamp-sw.mjs');
const SAMPLE = '#v=1&section=measure&measure.sample=mystery-a';

function assert(cond, msg) { if (!cond) throw new Error(msg); }

// Polls fn in the page until it returns a truthy value; survives the page reloading meanwhile.
async function poll(page, fn, what, timeout = 30000, arg = null) {
  const deadline = Date.now() + timeout;
  let last;
  while (Date.now() < deadline) {
    try { last = await page.evaluate(fn, arg); if (last) return last; } catch (e) { last = String(e); }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`timed out waiting for ${what} (last: ${JSON.stringify(last)})`);
}
const ready = (page) => poll(page, () => document.querySelector('#app[data-ready="1"]') !== null, 'the app to start', 20000);
const bIs = (page, want, rel) => poll(page, ([w, r]) => {
  const v = Number(document.querySelector('[data-testid="geometry-b"]').textContent);
  return Number.isFinite(v) && Math.abs(v - w) <= r * Math.abs(w) && v;
}, `b ≈ ${want}`, 20000, [want, rel]);
// A fit of the sample campaign: runs in the Web Worker (worker.js + the .wasm).
const workerFit = (page) => poll(page, () => {
  const v = Number(document.getElementById('fit-nrmse').textContent);
  return Number.isFinite(v) && v > 0 && v;
}, 'a fit of the sample campaign in the worker', 60000);
// The service worker controls the page (its cache is complete once it is active).
const controlled = (page) => poll(page, async () => {
  const reg = await navigator.serviceWorker.ready;
  return !!(reg.active && navigator.serviceWorker.controller) && (await caches.keys()).filter((k) => k.startsWith('inerter-lab-'));
}, 'the service worker to control the page', 30000);

// A copy of dist/ served under SUB; `misses` lists every request that was not a 200.
async function hosted(dist) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-host-'));
  fs.cpSync(dist, dir, { recursive: true });
  const server = await serve(dir, 0, SUB);
  const misses = [];
  server.on('request', (req, res) => res.on('finish', () => { if (res.statusCode !== 200) misses.push(`${res.statusCode} ${req.url}`); }));
  const url = `http://127.0.0.1:${server.address().port}${SUB}`;
  const stop = () => new Promise((r) => { server.close(r); server.closeAllConnections(); });
  return { dir, url, misses, stop, cleanup: async () => { await stop(); fs.rmSync(dir, { recursive: true, force: true }); } };
}
// Serves a copy of dist/ under SUB, opens URL + hash in the test's profile, waits for the app,
// runs body(page, hosted) and takes the server and the copy down again.
async function visit({ ctx, dist, errors }, hash, body) {
  const h = await hosted(dist);
  try {
    const page = ctx.pages()[0] || await ctx.newPage();
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(h.url + hash);
    await ready(page);
    await body(page, h);
  } finally { await h.cleanup(); }
}

export const offlineTests = [
  {
    name: 'hosting: under a sub-path the page, its worker and the manifest load, nothing outside it is asked for',
    run: (t) => visit(t, SAMPLE, async (page, h) => {
      await bIs(page, 370.4, 1e-3);
      await workerFit(page);
      const manifest = await page.evaluate(async () => {
        const href = document.querySelector('link[rel="manifest"]').href;
        const m = await (await fetch(href)).json();
        const icons = await Promise.all(m.icons.map(async (i) => {
          const r = await fetch(new URL(i.src, href));
          const img = await createImageBitmap(await r.blob());
          return { sizes: i.sizes, got: `${img.width}x${img.height}`, type: r.headers.get('content-type') };
        }));
        return { href, start: new URL(m.start_url, href).href, scope: new URL(m.scope, href).href, display: m.display, icons };
      });
      assert(manifest.start === h.url && manifest.scope === h.url, `manifest start_url/scope resolve to the sub-path: ${JSON.stringify(manifest)}`);
      assert(manifest.display === 'standalone', 'installable display mode');
      assert(manifest.icons.some((i) => i.sizes === '192x192') && manifest.icons.some((i) => i.sizes === '512x512'), 'icons 192 and 512');
      for (const i of manifest.icons) assert(i.got === i.sizes && i.type === 'image/png', `icon ${JSON.stringify(i)}`);
      await controlled(page);
      assert(h.misses.length === 0, `requests that were not served: ${h.misses.join(', ')}`);
    }),
  },
  {
    name: 'offline: after one visit the page reloads with the server gone and still computes, worker included',
    run: (t) => visit(t, SAMPLE, async (page, h) => {
      await workerFit(page);
      await controlled(page);
      await h.stop();
      // Nothing answers on that port now: only the service worker can serve the reload.
      const down = await fetch(h.url).then(() => false, () => true);
      assert(down, 'the server is gone');
      await page.reload();
      await ready(page);
      await bIs(page, 370.4, 1e-3);
      await workerFit(page);
      await page.click('#tab-designer');
      await page.getByTestId('geometry-input-r3').fill('0.004');
      const b = await poll(page, () => {
        const v = Number(document.querySelector('[data-testid="geometry-b"]').textContent);
        return Number.isFinite(v) && Math.abs(v - 370.4) > 1 && v;
      }, 'b recomputed for r3 = 0.004', 20000);
      assert(b > 0, `b = ${b}`);
    }),
  },
  {
    name: 'update: a changed build shows "reload to update"; until the click the old build runs whole, after it the new one',
    run: (t) => visit(t, '', async (page, h) => {
      const [before] = await controlled(page);
      assert(await page.evaluate(() => document.getElementById('sw-update').hidden), 'no notice for the build in use');
      // A new build: one file changes (the page title), and sw.js is stamped again by the
      // same script Trunk's post_build hook runs.
      const html = path.join(h.dir, 'index.html');
      fs.writeFileSync(html, fs.readFileSync(html, 'utf8').replace('<title>', '<title>build 2 · '));
      execFileSync(process.execPath, [STAMP, h.dir]);
      await page.reload();
      await ready(page);
      await page.evaluate(async () => (await navigator.serviceWorker.ready).update());
      await page.waitForSelector('#sw-update:not([hidden])', { timeout: 30000 });
      assert(!(await page.evaluate(() => document.title)).startsWith('build 2'), 'the old build is still the one shown');
      await bIs(page, 370.4, 1e-3);
      await page.click('[data-testid="sw-reload"]');
      await poll(page, () => document.title.startsWith('build 2') && document.querySelector('#app[data-ready="1"]') !== null, 'the new build after the click');
      await bIs(page, 370.4, 1e-3);
      const after = await controlled(page);
      assert(after.length === 1 && after[0] !== before, `one cache, the new build's: ${before} -> ${after}`);
      assert(await page.evaluate(() => document.getElementById('sw-update').hidden), 'notice gone after the update');
    }),
  },
];
