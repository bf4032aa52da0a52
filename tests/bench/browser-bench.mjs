// Benchmarks in headless browsers (the page as users run it): first b (navigation to the
// first computed inertance) in Chromium and Firefox; then, in Chromium, the library's
// workloads in wasm on the page thread, the full diagnosis of a 10-test campaign in the
// worker, and a paper-size optimisation on the worker pool.
// Usage: node tests/bench/browser-bench.mjs DIST [--quick] [--first-b-only] [--workloads-only [--only NAME-REGEX]] [--page-only] [--profile] [--firefox-page] [--out FILE]
// --page-only: only the page's diagnosis and optimisation; --skip-first-b: all but first b (./lab bench's later rounds).
// --out FILE: also writes the figures as one JSON object (first_b, chromium workloads with
// their checksums, page diagnosis and optimisation wall times).
import { writeFileSync } from 'node:fs';
import { chromium } from '../e2e/node_modules/playwright-core/index.mjs';
import puppeteer from '../e2e/node_modules/puppeteer-core/lib/puppeteer/puppeteer-core.js';
import { serve } from '../e2e/serve.mjs';

const dist = process.argv[2] || 'dist';
const quick = process.argv.includes('--quick');
const outAt = process.argv.indexOf('--out');
const outFile = outAt > 0 ? process.argv[outAt + 1] : null;
const out = { first_b: {}, chromium: { results: [] }, page: {} };
const save = () => { if (outFile) writeFileSync(outFile, JSON.stringify(out, null, 1) + '\n'); };
const server = await serve(dist, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const chromiumArgs = ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update', '--disable-sync'];

// First b: time from navigation start (performance.now() = 0) to the moment the designer's b
// first shows a number, seen by a MutationObserver installed before any page script runs.
// Cold = a fresh profile (network, no service worker); warm = a reload of it (service worker cache).
function watchFirstB() {
  new MutationObserver((_, obs) => {
    const t = document.querySelector('[data-testid="geometry-b"]')?.textContent.trim();
    if (t && Number.isFinite(Number(t))) { window.__firstB = performance.now(); obs.disconnect(); }
  }).observe(document, { subtree: true, childList: true, characterData: true });
}
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
async function firstB(engine, newProfile, loads = 5) {
  const cold = [], warm = [];
  for (let i = 0; i < loads; i++) {
    const { page, close } = await newProfile();
    const read = () => page.waitForFunction(() => window.__firstB, { polling: 20, timeout: 20000 }).then(() => page.evaluate(() => window.__firstB));
    await page.goto(base);
    cold.push(await read());
    await page.waitForFunction(async () => !!(await navigator.serviceWorker.ready).active, { polling: 50, timeout: 20000 });
    await page.reload();
    warm.push(await read());
    await close();
  }
  const f = (xs) => (median(xs) / 1000).toFixed(3);
  const over = median(cold) > 1000 ? '  OVER THE 1 s BUDGET' : '';
  out.first_b[engine.toLowerCase()] = { cold_s: median(cold) / 1000, warm_s: median(warm) / 1000, loads };
  console.log(`first b in ${engine.padEnd(8)}: ${f(cold)} s cold, ${f(warm)} s warm (median of ${loads}; cold ${cold.map((x) => (x / 1000).toFixed(2)).join(' ')})${over}`);
  return median(cold);
}
const workloadsOnly = process.argv.includes('--workloads-only');
const onlyAt = process.argv.indexOf('--only');
const only = onlyAt > 0 ? process.argv[onlyAt + 1] : '';
const pageOnly = process.argv.includes('--page-only');
if (!workloadsOnly && !pageOnly && !process.argv.includes('--skip-first-b')) {
  console.log('== first b: navigation to the first computed b (budget 1 s) ==');
  const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: chromiumArgs });
  await firstB('Chromium', async () => {
    const ctx = await browser.newContext();
    await ctx.addInitScript(watchFirstB);
    const page = await ctx.newPage();
    return { page: { goto: (u) => page.goto(u), reload: () => page.reload(), evaluate: (f) => page.evaluate(f), waitForFunction: (f, o) => page.waitForFunction(f, null, o) }, close: () => ctx.close() };
  });
  await browser.close();
  await firstB('Firefox', async () => {
    const ff = await puppeteer.launch({ browser: 'firefox', executablePath: '/usr/bin/firefox-esr', headless: true });
    const page = await ff.newPage();
    await page.evaluateOnNewDocument(watchFirstB);
    return { page: { goto: (u) => page.goto(u), reload: () => page.reload(), evaluate: (f) => page.evaluate(f), waitForFunction: (f, o) => page.waitForFunction(f, o) }, close: () => ff.close() };
  });
}
if (process.argv.includes('--first-b-only')) { save(); server.close(); process.exit(0); }

const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: chromiumArgs });
const page = await browser.newPage();
const open = async (hash) => { await page.goto(base + '#' + hash); await page.waitForSelector('#app[data-ready="1"]'); };

await open('v=1');
const rows = pageOnly ? [] : await page.evaluate(async ([only, noWarm]) => {
  const lab = await import('./inerter-lab.js');
  return lab.benchmark_names().map((entry, i) => [entry, i]).filter(([e]) => new RegExp(only).test(e)).map(([entry, i]) => {
    const [name, unit, warm] = entry.split('|');
    if (Number(warm) > 0 && !noWarm) lab.benchmark_run(i, Number(warm)); // untimed warm-up (src/benchmarks.rs)
    // The fastest timed run, runs counted as natively (benchmarks::timed_enough).
    let s = Infinity, count = 0, checksum = 0;
    for (let runs = 0, total = 0; !lab.benchmark_timed_enough(runs, total); runs++) {
      const t0 = performance.now();
      [count, checksum] = lab.benchmark_run(i, 1);
      const dt = (performance.now() - t0) / 1000;
      s = Math.min(s, dt);
      total += dt;
    }
    return { name, unit, count, s, checksum };
  });
}, [only, process.env.BENCH_COLD === '1']);
out.chromium.results = rows.map((r) => ({ name: r.name, unit: r.unit, count: r.count, seconds: r.s, per_second: r.count / r.s, checksum: r.checksum }));
if (!pageOnly) console.log('== wasm in Chromium (page thread), same workloads as bench-suite ==');
for (const r of rows) console.log(`${r.name.padEnd(48)} ${(r.count / r.s).toExponential(3).padStart(10)}  ${r.unit}/s  (${r.count} in ${r.s.toFixed(3)} s)`);
// --profile: the paper model's diagnosis of mystery-a stage by stage on the page thread
// (benchmarks::profile, as `inerter-lab bench-suite --profile` natively).
if (process.argv.includes('--profile')) {
  out.chromium.profile = JSON.parse(await page.evaluate(async () => (await import('./inerter-lab.js')).benchmark_profile('mystery-a')));
  const p = out.chromium.profile;
  console.log(`profile of mystery-a's diagnosis on the page thread: ${p.total_s.toFixed(2)} s; ${p.by_kind.slice(0, 3).map((k) => `${k.stage} ${k.seconds.toFixed(2)} s`).join(', ')}`);
}
if (workloadsOnly) { await browser.close(); save(); server.close(); process.exit(0); }

await open('v=1&section=measure&measure.sample=mystery-a');
await page.waitForFunction(() => document.getElementById('fit-nrmse').textContent !== '—', null, { timeout: 120000 });
let t0 = Date.now();
await page.click('[data-testid="diagnose-run"]');
await page.waitForFunction(() => document.getElementById('diagnose-verdict').textContent.length > 0 && !document.getElementById('diagnose-run').disabled, null, { timeout: 300000 });
const diagSeconds = (Date.now() - t0) / 1000;
out.page.diagnosis = { sample: 'mystery-a', seconds: diagSeconds, verdict: await page.textContent('#diagnose-verdict') };
console.log(`diagnosis of mystery-a (${await page.locator('#measure-tests tr').count()} tests) in the worker: ${out.page.diagnosis.seconds.toFixed(2)} s`);

// A paper-size run (or 20 x 10 with --quick), then a short 60 x 60 one (issue 24: short runs
// pay the worker and pool start whole, if the page paid it per run).
const optimise = async (key, pop, gens) => {
  await open(`v=1&section=optimize&optimize.pop=${pop}&optimize.gens=${gens}&optimize.recheck=0`);
  const t0 = Date.now();
  await page.click('[data-testid="optimize-run"]');
  await page.waitForSelector('#optimize-result:not([hidden])', { timeout: 900000 });
  const seconds = (Date.now() - t0) / 1000;
  const status = await page.textContent('#optimize-status');
  out.page[key] = { pop, gens, seconds, workers: Number(await page.textContent('#optimize-workers')), j: await page.textContent('#optimize-j') };
  console.log(`optimisation ${pop}x${gens} (25-s road, ${await page.textContent('#optimize-workers')} pool workers): ${seconds.toFixed(1)} s wall; ${status}`);
  console.log(`  best k1 ${await page.textContent('#optimize-k1')}, k2 ${await page.textContent('#optimize-k2')}, c ${await page.textContent('#optimize-c')}, J ${await page.textContent('#optimize-j')}`);
};
const [pop, gens] = quick ? [20, 10] : [100, 200];
await optimise('optimisation', pop, gens);
await optimise('optimisation_short', 60, 60);
await browser.close();

// --firefox-page: the same diagnosis and 60 x 60 run in Firefox ESR's page (puppeteer-core).
if (process.argv.includes('--firefox-page')) {
  const ff = await puppeteer.launch({ browser: 'firefox', executablePath: '/usr/bin/firefox-esr', headless: true });
  const fp = await ff.newPage();
  const fopen = async (hash) => { await fp.goto(base + '#' + hash); await fp.waitForSelector('#app[data-ready="1"]', { timeout: 60000 }); };
  const text = (sel) => fp.$eval(sel, (e) => e.textContent);
  out.firefox_page = {};
  await fopen('v=1&section=measure&measure.sample=mystery-a');
  await fp.waitForFunction(() => document.getElementById('fit-nrmse').textContent !== '—', { timeout: 120000 });
  let t = Date.now();
  await fp.click('[data-testid="diagnose-run"]');
  await fp.waitForFunction(() => document.getElementById('diagnose-verdict').textContent.length > 0 && !document.getElementById('diagnose-run').disabled, { timeout: 300000 });
  out.firefox_page.diagnosis = { sample: 'mystery-a', seconds: (Date.now() - t) / 1000, verdict: await text('#diagnose-verdict') };
  console.log(`Firefox: diagnosis of mystery-a in the worker: ${out.firefox_page.diagnosis.seconds.toFixed(2)} s`);
  await fopen('v=1&section=optimize&optimize.pop=60&optimize.gens=60&optimize.recheck=0');
  t = Date.now();
  await fp.click('[data-testid="optimize-run"]');
  await fp.waitForSelector('#optimize-result:not([hidden])', { timeout: 900000 });
  out.firefox_page.optimisation_short = { pop: 60, gens: 60, seconds: (Date.now() - t) / 1000, workers: Number(await text('#optimize-workers')), j: await text('#optimize-j') };
  console.log(`Firefox: optimisation 60x60: ${out.firefox_page.optimisation_short.seconds.toFixed(1)} s wall`);
  await ff.close();
}
server.close();
save();
