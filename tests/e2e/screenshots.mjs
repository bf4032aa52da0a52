// `./lab screenshots`: a PNG of every section at a phone's, a tablet's and a desktop's width
// (DPR 1, whole page) in target/screenshots/<section>-<width>.png, each section opened by its
// tab as a user would, with the sample campaign loaded for Measurements; then the effect
// cards' plots (measure-card-model-*, measure-card-suggestion-*), after a diagnosis.
import fs from 'node:fs';
import path from 'node:path';
import { serve } from './serve.mjs';
import { WIDTHS, SECTIONS, launch, openPage, openSection } from './layout.mjs';

const dist = process.argv[2] || 'dist';
const out = process.argv[3] || 'target/screenshots';
fs.mkdirSync(out, { recursive: true });
const server = await serve(dist, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
let n = 0;
for (const width of WIDTHS) {
  const { ctx, close } = await launch(width, 1);
  try {
    const { page, errors } = await openPage(ctx, base);
    for (const name of SECTIONS) {
      await openSection(page, name);
      const file = path.join(out, `${name}-${width}.png`);
      await page.screenshot({ path: file, fullPage: true });
      n++;
    }
    // The explanation cards with their plots: a model effect's card opened, a diagnosis run.
    await openSection(page, 'measure');
    await page.click('#card-inertance summary');
    await page.click('#diagnose-run');
    await page.waitForSelector('#diagnose-suggestions canvas[data-drawn="1"]', { timeout: 120000 });
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    for (const [sel, what] of [['#card-inertance', 'card-model'], ['#diagnose-suggestions > li', 'card-suggestion']]) {
      await page.locator(sel).first().screenshot({ path: path.join(out, `measure-${what}-${width}.png`) });
      n++;
    }
    if (errors.length) console.log(`page errors at ${width} px: ${errors.join(' | ')}`);
  } finally {
    await close();
  }
}
server.close();
console.log(`${n} screenshots in ${out}/`);
