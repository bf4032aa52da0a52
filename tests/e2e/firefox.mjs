// The end-to-end checks in a second engine: Debian's firefox-esr, driven by puppeteer-core
// over WebDriver BiDi (no browser download). A subset of tests.mjs that touches every section
// (run unchanged through pw-compat.mjs), the hosting checks of offline.mjs, and the layout
// walk of layout.mjs (every section by its tab at 390/820/1400 px, DPR 1–3), the contract's test
// ids (contract.mjs) and axe-core's WCAG 2 A/AA rules on every section (a11y.mjs).
// Usage: node tests/e2e/firefox.mjs DIST_DIR [filter]. Same output as run.mjs: one line per
// test and a closing "e2e: N passed, N failed" line; exit status 1 if any failed.
import puppeteer from 'puppeteer-core';
import { serve } from './serve.mjs';
import { tests } from './tests.mjs';
import { offlineTests } from './offline.mjs';
import { wrapBrowser } from './pw-compat.mjs';
import { runSuite } from './harness.mjs';
import { layoutWalk } from './layout.mjs';
import { contractTests } from './contract.mjs';
import { a11yWalk } from './a11y.mjs';

// By name; a missing one fails (a renamed test must not silently drop out of Firefox).
const WANTED = [
  'designer shows Table 1 b, C1, C2',
  'editing r3 changes b to the CLI value',
  'hostile fragment opens defaults with a notice and runs no script',
  'bench test draws the three plots',
  'measurements: load a campaign file by file, diagnose, add the top suggestion, NRMSE falls',
  'measurements: effect cards plot the effect\'s share on your test, in the model list and on each suggestion',
  'suspension: the car run fills the table with the CLI numbers',
  'suspension: a link to the section (a preset) runs the car at once, with the link\'s design',
  'optimise: progress advances and the optimum equals the native one for the seed',
  'presets and keyboard: a preset link opens its section, arrow keys move between tabs',
  'measurements: a force outside the library is unexplained; a custom effect brings it to the floor, is in the link',
  'the URL says what is open: a sample campaign is in the link only while Measurements (or a car using its fit) is open, changed settings always',
];

const dist = process.argv[2] || 'dist';
const filter = process.argv[3] || '';
const server = await serve(dist, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const viewport = { width: 1280, height: 900, deviceScaleFactor: 2 };

const launchFirefox = () => puppeteer.launch({
  browser: 'firefox', executablePath: process.env.FIREFOX || '/usr/bin/firefox-esr', headless: true,
});

async function freshContext() {
  return { ctx: wrapBrowser(await launchFirefox(), viewport) };
}

// The layout walk's launcher: a fresh profile at `width` px and device pixel ratio `dpr`.
async function launchAt(width, dpr) {
  const ctx = wrapBrowser(await launchFirefox(), { width, height: 900, deviceScaleFactor: dpr });
  return { ctx, close: () => ctx.close() };
}

const chosen = [
  ...WANTED.map((name) => tests.find((t) => t.name === name) || { name, run: () => { throw new Error('not in tests.mjs any more'); } }),
  ...contractTests,
  ...offlineTests,
  layoutWalk(launchAt),
  a11yWalk(launchAt),
].filter((t) => t.name.includes(filter));

const failed = await runSuite({ tests: chosen, freshContext, base, dist, label: 'firefox: ' });
server.close();
process.exit(failed ? 1 : 0);
