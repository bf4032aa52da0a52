// The page as people see it: every section opened by clicking its tab, at a phone's, a
// tablet's and a desktop's width and at device pixel ratios 1–3. Checked on each: every shown
// canvas has a backing store of its box × DPR (plots drawn while hidden are redrawn when
// shown), nothing scrolls sideways, no control or plot overlaps another, no page errors.
// The Measurements sample is loaded by the URL while the Designer is shown, so its plots are
// computed while their section is hidden — the case that used to come out stretched.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const WIDTHS = [390, 820, 1400];
export const SECTIONS = ['designer', 'bench', 'measure', 'car', 'optimize'];
// Plots each section must show once opened (the others appear only after a user action).
const MUST_DRAW = {
  designer: [],
  bench: ['bench-plot-time', 'bench-plot-fx', 'bench-plot-fv'],
  measure: ['measure-plot-overlay', 'measure-plot-residual', 'measure-plot-waterfall'],
  car: ['car-plot-heave', 'car-plot-psd'],
  optimize: [],
};

export async function launch(width, dpr) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-layout-'));
  const ctx = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width, height: 900 }, deviceScaleFactor: dpr,
  });
  return { ctx, close: async () => { await ctx.close(); fs.rmSync(dir, { recursive: true, force: true }); } };
}

/// Opens the page with the sample campaign loading in the background, returns it and its errors.
export async function openPage(ctx, base) {
  const page = ctx.pages()[0] || await ctx.newPage();
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(base + '#v=1&section=designer&measure.sample=mystery-a');
  await page.waitForSelector('#app[data-ready="1"]', { timeout: 30000 });
  return { page, errors };
}

/// Clicks the section's tab and waits until its plots are drawn and settled.
export async function openSection(page, name) {
  await page.click(`#tab-${name}`);
  await page.waitForSelector(`#section-${name}:not([hidden])`);
  for (const id of MUST_DRAW[name]) {
    await page.waitForSelector(`#${id}[data-drawn="1"]`, { state: 'visible', timeout: 120000 });
  }
  // Two animation frames: ResizeObserver callbacks run before the next paint.
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

/// Problems of the shown section: canvas sizes, sideways scroll, overlaps.
async function problems(page, name) {
  return page.evaluate((name) => {
    const out = [];
    const dpr = window.devicePixelRatio;
    const sec = document.getElementById(`section-${name}`);
    // Laid out and painted (not inside a closed <details>, whose content keeps its boxes).
    const shown = (e) => e.getClientRects().length > 0 && e.getBoundingClientRect().width > 0
      && (e.checkVisibility ? e.checkVisibility({ visibilityProperty: true }) : !e.closest('details:not([open]) > :not(summary)'));
    for (const c of sec.querySelectorAll('canvas')) {
      if (!shown(c)) continue;
      const w = Math.round(c.clientWidth * dpr), h = Math.round(c.clientHeight * dpr);
      if (c.width !== w || c.height !== h) out.push(`${c.id}: backing ${c.width}×${c.height}, box×DPR ${w}×${h}`);
    }
    const sw = document.scrollingElement.scrollWidth;
    if (sw > window.innerWidth) out.push(`page scrolls sideways: ${sw} > ${window.innerWidth}`);
    const boxes = [...sec.querySelectorAll('input, select, button, table, fieldset, canvas[role="img"], .empty, progress')]
      .filter(shown).map((e) => ({ e, r: e.getBoundingClientRect() }));
    for (let i = 0; i < boxes.length; i++) {
      for (let j = i + 1; j < boxes.length; j++) {
        const a = boxes[i], b = boxes[j];
        if (a.e.contains(b.e) || b.e.contains(a.e)) continue;
        const ix = Math.min(a.r.right, b.r.right) - Math.max(a.r.left, b.r.left);
        const iy = Math.min(a.r.bottom, b.r.bottom) - Math.max(a.r.top, b.r.top);
        if (ix > 1 && iy > 1) out.push(`${a.e.tagName}#${a.e.id || a.e.className} overlaps ${b.e.tagName}#${b.e.id || b.e.className} by ${ix.toFixed(0)}×${iy.toFixed(0)} px`);
      }
    }
    // Anything wider than the viewport inside the section (a table must scroll in its box).
    for (const e of sec.querySelectorAll('*')) {
      if (!shown(e)) continue;
      const r = e.getBoundingClientRect();
      if (r.right > window.innerWidth + 1 && getComputedStyle(e).position !== 'fixed') {
        let p = e.parentElement, scrolled = false;
        while (p && p !== sec) { if (p.scrollWidth > p.clientWidth && getComputedStyle(p).overflowX !== 'visible') { scrolled = true; break; } p = p.parentElement; }
        if (!scrolled) { out.push(`${e.tagName}#${e.id || e.className} reaches ${r.right.toFixed(0)} px > ${window.innerWidth}`); break; }
      }
    }
    return out;
  }, name);
}

export const layoutTests = [
  {
    name: 'layout: every section by its tab at 390/820/1400 px, DPR 1–3: canvases box × DPR, no sideways scroll, no overlap',
    async run({ base }) {
      const found = [];
      for (const dpr of [1, 2, 3]) {
        for (const width of WIDTHS) {
          const { ctx, close } = await launch(width, dpr);
          try {
            const { page, errors } = await openPage(ctx, base);
            for (const name of SECTIONS) {
              await openSection(page, name);
              for (const p of await problems(page, name)) found.push(`${name} @ ${width} px, DPR ${dpr}: ${p}`);
            }
            // A resize after drawing: the plots follow the new box.
            await openSection(page, 'car');
            await page.setViewportSize({ width: Math.round(width * 0.8), height: 900 });
            await page.waitForTimeout(200);
            for (const p of await problems(page, 'car')) found.push(`car after resize to ${Math.round(width * 0.8)} px, DPR ${dpr}: ${p}`);
            for (const e of errors) found.push(`page error @ ${width} px, DPR ${dpr}: ${e}`);
          } finally {
            await close();
          }
        }
      }
      if (found.length) throw new Error(found.length + ' layout problems:\n  ' + found.slice(0, 40).join('\n  '));
    },
  },
];
