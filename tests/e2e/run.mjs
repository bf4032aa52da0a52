// End-to-end tests of the built page (dist/) in Debian's Chromium, driven by playwright-core.
// Usage: node tests/e2e/run.mjs DIST_DIR [filter]. Prints one line per test and a closing
// "N passed, N failed" line; exit status 1 if any failed.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serve } from './serve.mjs';
import { tests } from './tests.mjs';
import { layoutTests } from './layout.mjs';

const dist = process.argv[2] || 'dist';
const filter = process.argv[3] || '';
const server = await serve(dist, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const args = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

async function freshContext() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-e2e-'));
  const ctx = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true, args,
    viewport: { width: 1280, height: 900 }, deviceScaleFactor: 2, acceptDownloads: true,
  });
  return { ctx, dir };
}

let passed = 0, failed = 0;
for (const t of [...tests, ...layoutTests].filter((t) => t.name.includes(filter))) {
  const { ctx, dir } = await freshContext();
  const errors = [];
  const open = async (hash = '') => {
    const page = ctx.pages()[0] || await ctx.newPage();
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(base + (hash ? '#' + hash.replace(/^#/, '') : ''));
    await page.waitForSelector('#app[data-ready="1"]', { timeout: 20000 });
    return page;
  };
  const started = Date.now();
  try {
    await t.run({ open, ctx, base, errors, freshContext });
    if (errors.length && !t.allowConsoleErrors) throw new Error('console errors: ' + errors.join(' | '));
    passed++;
    console.log(`ok   ${t.name} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${t.name}: ${e.stack || e}`);
    try {
      const p = ctx.pages()[0];
      if (p) {
        const out = path.join(path.dirname(new URL(import.meta.url).pathname), 'artifacts');
        fs.mkdirSync(out, { recursive: true });
        await p.screenshot({ path: path.join(out, `${t.name.replace(/\W+/g, '_')}.png`), fullPage: true });
      }
    } catch {}
  } finally {
    await ctx.close();
    fs.rmSync(dir, { recursive: true, force: true });
  }
}
server.close();
console.log(`e2e: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
