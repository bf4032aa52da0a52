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
    // Suspension with Table 3's design: "your car" then lies on the Table 3 line in Figs. 9-11
    // and is drawn dashed over it (car-table3-*).
    await openSection(page, 'car');
    await page.click('#car-design-table3');
    await page.click('#car-run');
    await page.waitForFunction(() => {
      const t = (id) => document.getElementById(id)?.textContent.trim();
      return t('car-rms-heave') && t('car-rms-heave') === t('car-rms-heave-2');
    }, null, { timeout: 120000 });
    await page.evaluate(() => new Promise((r) => setTimeout(() => requestAnimationFrame(r), 500)));
    await page.screenshot({ path: path.join(out, `car-table3-${width}.png`), fullPage: true });
    n++;
    // The measured sample (real data, with its attribution), fitted (measure-measured-*).
    await openSection(page, 'measure');
    await page.selectOption('#measure-sample', 'measured:brfd-ds3');
    await page.click('#measure-sample-load');
    await page.waitForFunction(() => {
      const f = document.querySelector('[data-testid="fit-nrmse"]')?.textContent.trim();
      return !document.getElementById('measure-source').hidden && document.querySelectorAll('#measure-tests tr').length === 10 && Number(f) > 0.5;
    }, null, { timeout: 180000 });
    await page.evaluate(() => new Promise((r) => setTimeout(() => requestAnimationFrame(r), 500)));
    await page.screenshot({ path: path.join(out, `measure-measured-${width}.png`), fullPage: true });
    n++;
    if (errors.length) console.log(`page errors at ${width} px: ${errors.join(' | ')}`);
  } finally {
    await close();
  }
}
server.close();
console.log(`${n} screenshots in ${out}/`);
