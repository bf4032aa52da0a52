// The loop both engines' runners share (run.mjs: Chromium, firefox.mjs: Firefox): each test in
// a fresh profile from freshContext(), `open(hash)` loads the page and waits for the app, any
// console error or page error fails the test, a failed test leaves a screenshot in artifacts/.
// Prints one line per test and the closing "e2e: N passed, N failed" line `./lab test` parses.
import fs from 'node:fs';
import path from 'node:path';

export async function runSuite({ tests, freshContext, base, dist, label = '' }) {
  let passed = 0, failed = 0;
  for (const t of tests) {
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
      await t.run({ open, ctx, base, errors, freshContext, dist });
      if (errors.length && !t.allowConsoleErrors) throw new Error('console errors: ' + errors.join(' | '));
      passed++;
      console.log(`ok   ${label}${t.name} (${((Date.now() - started) / 1000).toFixed(1)} s)`);
    } catch (e) {
      failed++;
      console.log(`FAIL ${label}${t.name}: ${e.stack || e}`);
      try {
        const p = ctx.pages()[0];
        if (p) {
          const out = path.join(path.dirname(new URL(import.meta.url).pathname), 'artifacts');
          fs.mkdirSync(out, { recursive: true });
          await p.screenshot({ path: path.join(out, `${label}${t.name}`.replace(/\W+/g, '_') + '.png'), fullPage: true });
        }
      } catch {}
    } finally {
      await ctx.close();
      if (dir) fs.rmSync(dir, { recursive: true, force: true });
    }
  }
  console.log(`e2e: ${passed} passed, ${failed} failed`);
  return failed;
}
