// Diagnosis speed, native and in the page, in one run (issue 9 item 8): the sample mystery-a
// campaign (10 tests, SYNTHETIC), the paper's model, every library candidate plus one custom
// effect. Native: the release CLI (`inerter-lab diagnose`), wall time of the process. Page: the
// built dist/ in Chromium, from the click on Diagnose to the verdict.
// Usage: node tests/bench/diagnose-speed.mjs DIST CLI [REPEATS]
import { chromium } from '../e2e/node_modules/playwright-core/index.mjs';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serve } from '../e2e/serve.mjs';

const dist = process.argv[2] || 'dist';
const cli = process.argv[3] || 'target/release/inerter-lab';
const repeats = Number(process.argv[4] || 3);
const custom = 'gas=k*x+k3*x^3, k3~1e7';
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'diagnose-speed-'));
execFileSync(cli, ['campaign', 'mystery-a', '--out', dir], { stdio: 'ignore' });
const files = fs.readdirSync(dir).filter((f) => f.endsWith('.csv')).map((f) => path.join(dir, f));
const native = [];
let nativeStatus = '';
for (let i = 0; i < repeats; i++) {
  const t0 = process.hrtime.bigint();
  const out = execFileSync(cli, ['--json', 'diagnose', ...files, '--custom', custom], { maxBuffer: 1 << 28 });
  native.push(Number(process.hrtime.bigint() - t0) / 1e9);
  nativeStatus = JSON.parse(out).status;
}

const server = await serve(dist, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const page = await browser.newPage();
const fragment = `v=1&section=measure&measure.sample=mystery-a&measure.customs=${encodeURIComponent(custom.replaceAll('%', '%25').replaceAll(',', '%2C'))}`;
await page.goto(base + '#' + fragment);
await page.waitForSelector('#app[data-ready="1"]');
await page.waitForFunction(() => document.getElementById('fit-nrmse').textContent !== '—', null, { timeout: 120000 });
const inPage = [];
let pageStatus = '';
for (let i = 0; i < repeats; i++) {
  await page.evaluate(() => { document.getElementById('diagnose-verdict').textContent = ''; });
  const t0 = Date.now();
  await page.click('[data-testid="diagnose-run"]');
  await page.waitForFunction(() => document.getElementById('diagnose-verdict').textContent.length > 0 && !document.getElementById('diagnose-run').disabled, null, { timeout: 300000 });
  inPage.push((Date.now() - t0) / 1000);
  pageStatus = await page.getAttribute('#diagnose-status', 'data-status');
}
const candidates = await page.evaluate(() => document.querySelectorAll('#diagnose-candidates tr').length);
await browser.close();
server.close();
fs.rmSync(dir, { recursive: true, force: true });

const n = median(native), p = median(inPage);
console.log(`diagnosis of mystery-a (10 tests, SYNTHETIC) + custom '${custom}', median of ${repeats}:`);
console.log(`  native ${n.toFixed(3)} s (${native.map((x) => x.toFixed(2)).join(' ')}), status ${nativeStatus}`);
console.log(`  page   ${p.toFixed(3)} s (${inPage.map((x) => x.toFixed(2)).join(' ')}), status ${pageStatus}, ${candidates} candidate rows`);
console.log(`  page / native ${(p / n).toFixed(2)}×`);
