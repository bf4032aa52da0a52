// Accessibility: axe-core's WCAG 2 A and AA rules on every section, opened by its tab as a user
// would, at a phone's and a desktop's width, with a sample campaign loaded, fitted and
// diagnosed, the car run and audited and a short optimisation finished (so the tables,
// suggestions, cards and results are on the page too). Any critical or serious violation fails.
// Engine-neutral: `launch(width, dpr)` gives a Playwright-like context (Chromium: layout.mjs's
// launch; Firefox: firefox.mjs through pw-compat.mjs).
import fs from 'node:fs';
import { createRequire } from 'node:module';
import { SECTIONS, openSection } from './layout.mjs';

const require = createRequire(import.meta.url);
const AXE = fs.readFileSync(require.resolve('axe-core/axe.min.js'), 'utf8');
const WIDTHS = [390, 1400];

/// Serious and critical violations of WCAG 2 A/AA on the page as it is now.
export async function axeViolations(page) {
  // Evaluated by the driver, not as a page <script>, so the page's CSP (script-src 'self') is kept.
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) await page.evaluate(AXE);
  return page.evaluate(async () => {
    const r = await window.axe.run(document, { runOnly: { type: 'tag', values: ['wcag2a', 'wcag2aa'] }, resultTypes: ['violations'] });
    return r.violations.filter((v) => v.impact === 'critical' || v.impact === 'serious')
      .map((v) => `${v.id} (${v.impact}, ${v.nodes.length}×): ${v.help} — ${v.nodes.slice(0, 4).map((n) => n.target.join(' ')).join(', ')}`);
  });
}

/// What each section shows once used: run the work whose results it lists.
async function use(page, name) {
  if (name === 'measure') {
    await page.waitForFunction(() => Number(document.querySelector('[data-testid="fit-nrmse"]').textContent) > 0, null, { timeout: 60000 });
    await page.click('#diagnose-run');
    await page.waitForSelector('[data-testid="diagnose-suggestion"]', { timeout: 120000 });
  } else if (name === 'car') {
    await page.fill('#car-audit-seeds', '2');
    await page.click('#car-audit');
    await page.waitForSelector('#car-audit-rows tr', { timeout: 120000 });
  } else if (name === 'optimize') {
    await page.click('#optimize-run');
    await page.waitForSelector('#optimize-result:not([hidden])', { timeout: 120000 });
  }
}

export function a11yWalk(launch, label = '') {
  return {
    name: `accessibility${label}: axe-core WCAG 2 A/AA on every section at 390 and 1400 px, before and after use: no serious or critical violation`,
    async run({ base }) {
      const found = [];
      for (const width of WIDTHS) {
        const { ctx, close } = await launch(width, 1);
        try {
          const page = ctx.pages()[0] || await ctx.newPage();
          await page.goto(base + '#v=1&section=designer&measure.sample=mystery-a&optimize.pop=6&optimize.gens=2&optimize.recheck=0&car.duration=4');
          await page.waitForSelector('#app[data-ready="1"]', { timeout: 30000 });
          for (const name of SECTIONS) {
            await openSection(page, name);
            for (const v of await axeViolations(page)) found.push(`${name} @ ${width} px: ${v}`);
            await use(page, name);
            await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
            for (const v of await axeViolations(page)) found.push(`${name} @ ${width} px, after use: ${v}`);
          }
        } finally {
          await close();
        }
      }
      if (found.length) throw new Error(found.length + ' accessibility violations:\n  ' + found.join('\n  '));
    },
  };
}
