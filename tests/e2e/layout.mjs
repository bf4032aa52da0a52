// The page as people see it: every section opened by clicking its tab, at a phone's, a
// tablet's and a desktop's width and at device pixel ratios 1–3. Checked on each: every shown
// canvas has a backing store of its box × DPR (plots drawn while hidden are redrawn when
// shown), nothing scrolls sideways, no control or plot overlaps another, no page errors, and
// what a user sees is whole: no element (table, cell, input, text) whose content is wider than
// its box unless that box scrolls it (scrollWidth > clientWidth without overflow-x: auto), no
// select that cuts its chosen option, no "±" apart from its number, no short file name split,
// the tabs in one row, no table without rows, no heading with nothing under it.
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
  // The designer's readouts come from the worker: wait for b, as a user would see it.
  if (name === 'designer') {
    await page.waitForFunction(() => Number.isFinite(Number(document.querySelector('[data-testid="geometry-b"]').textContent)), null, { timeout: 60000 });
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
    // What is seen of an element: its box cut by every ancestor that clips (a table scrolling
    // in its own box shows only its box's part).
    const seen = (e) => {
      const b = e.getBoundingClientRect();
      let r = { left: b.left, top: b.top, right: b.right, bottom: b.bottom };
      for (let p = e.parentElement; p && p !== document.body; p = p.parentElement) {
        const s = getComputedStyle(p);
        if (s.overflowX === 'visible' && s.overflowY === 'visible') continue;
        const c = p.getBoundingClientRect();
        if (s.overflowX !== 'visible') r = { ...r, left: Math.max(r.left, c.left), right: Math.min(r.right, c.right) };
        if (s.overflowY !== 'visible') r = { ...r, top: Math.max(r.top, c.top), bottom: Math.min(r.bottom, c.bottom) };
      }
      return r;
    };
    const boxes = [...sec.querySelectorAll('input, select, button, table, fieldset, canvas[role="img"], .empty, progress')]
      .filter(shown).map((e) => ({ e, r: seen(e) })).filter((b) => b.r.right > b.r.left && b.r.bottom > b.r.top);
    for (let i = 0; i < boxes.length; i++) {
      for (let j = i + 1; j < boxes.length; j++) {
        const a = boxes[i], b = boxes[j];
        if (a.e.contains(b.e) || b.e.contains(a.e)) continue;
        const ix = Math.min(a.r.right, b.r.right) - Math.max(a.r.left, b.r.left);
        const iy = Math.min(a.r.bottom, b.r.bottom) - Math.max(a.r.top, b.r.top);
        if (ix > 1 && iy > 1) out.push(`${a.e.tagName}#${a.e.id || a.e.className} overlaps ${b.e.tagName}#${b.e.id || b.e.className} by ${ix.toFixed(0)}×${iy.toFixed(0)} px`);
      }
    }
    // What a user sees, in the section and in the page's frame (header, tabs, presets, footer):
    const desc = (e) => `${e.tagName}#${e.id || (typeof e.className === 'string' ? e.className.split(' ')[0] : '') || ''}`
      + (e.id ? '' : ` "${(e.textContent || '').trim().slice(0, 30)}"`);
    const scope = [sec, ...document.querySelectorAll('header, #presets, footer')];
    const all = scope.flatMap((r) => [r, ...r.querySelectorAll('*')]).filter((e) => shown(e) && !e.closest('.sr-only'));
    // 1. Clipped or spilling: content wider than the box of an element that does not scroll it
    //    itself (a wide table must sit in a box with overflow-x: auto).
    for (const e of all) {
      if (e.tagName === 'CANVAS' || e.matches('input[readonly], .sr-only')) continue;
      const st = getComputedStyle(e);
      if (st.display === 'inline' || st.display === 'contents') continue;
      if (st.overflowX === 'auto' || st.overflowX === 'scroll') continue;
      if (e.scrollWidth > e.clientWidth + 1) out.push(`${desc(e)} clipped: content ${e.scrollWidth} px wide in a ${e.clientWidth} px box`);
    }
    // 2. A select whose chosen option's text does not fit its box ("…C2 4((" cut off).
    const ctx2d = document.createElement('canvas').getContext('2d');
    for (const e of all.filter((e) => e.tagName === 'SELECT' && e.selectedIndex >= 0)) {
      const st = getComputedStyle(e);
      ctx2d.font = `${st.fontStyle} ${st.fontWeight} ${st.fontSize} ${st.fontFamily}`;
      const text = ctx2d.measureText(e.options[e.selectedIndex].text).width;
      const room = e.clientWidth - parseFloat(st.paddingLeft) - parseFloat(st.paddingRight) - 18; // the arrow
      if (text > room + 1) out.push(`${desc(e)} cuts its option "${e.options[e.selectedIndex].text}": ${text.toFixed(0)} px of text in ${room.toFixed(0)} px`);
    }
    // 3. Broken where it must not break: a number and its "±" on two lines, a short file name
    //    split, the section tabs in more than one row.
    const lines = (e) => {
      const r = document.createRange();
      r.selectNodeContents(e);
      return new Set([...r.getClientRects()].filter((q) => q.width > 0).map((q) => Math.round(q.top))).size;
    };
    for (const td of all.filter((e) => (e.tagName === 'TD' || e.tagName === 'TH') && (e.textContent.includes('±') || e.matches('.file:not(.long)')))) {
      if (lines(td) > 1) out.push(`${desc(td)} breaks over ${lines(td)} lines: "${td.textContent.trim()}"`);
    }
    const tabTops = new Set([...document.querySelectorAll('[role="tab"]')].filter(shown).map((t) => Math.round(t.offsetTop)));
    if (tabTops.size > 1) out.push(`the section tabs stand in ${tabTops.size} rows`);
    // 4. Empty scaffolding: a table without rows, a heading with nothing shown under it.
    for (const t of all.filter((e) => e.tagName === 'TABLE')) {
      const rows = t.tBodies.length ? [...t.tBodies].reduce((n, b) => n + b.rows.length, 0) : t.rows.length;
      if (rows === 0) {
        let h = (t.parentElement.classList.contains('scroll') ? t.parentElement : t).previousElementSibling;
        out.push(`${desc(t)} has no rows${h && /^H[1-6]$/.test(h.tagName) ? ` under the heading "${h.textContent.trim()}"` : ''}`);
      }
    }
    for (const h of all.filter((e) => /^H[34]$/.test(e.tagName))) {
      let any = false;
      for (let n = h.nextElementSibling; n && !/^H[1-4]$/.test(n.tagName); n = n.nextElementSibling) {
        if (shown(n) && ((n.innerText || '').trim() || n.querySelector('canvas[data-drawn], input, select, button') || n.matches('canvas[data-drawn]'))) { any = true; break; }
      }
      if (!any) out.push(`heading "${h.textContent.trim()}" has nothing shown under it`);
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

/// The walk, in any engine: `launch(width, dpr)` gives a fresh Playwright-like context at that
/// viewport (Chromium: launch above; Firefox: firefox.mjs through pw-compat.mjs).
export function layoutWalk(launch, label = '') {
  return {
    name: `layout${label}: every section by its tab at 390/820/1400 px, DPR 1–3: canvases box × DPR, no sideways scroll, no overlap, nothing clipped, no empty table or heading`,
    async run({ base }) {
      const found = [];
      for (const dpr of [1, 2, 3]) {
        for (const width of WIDTHS) {
          const { ctx, close } = await launch(width, dpr);
          try {
            const { page, errors } = await openPage(ctx, base);
            // The engine did emulate the ratio (else box × DPR would be checked at 1 only).
            const seenDpr = await page.evaluate(() => window.devicePixelRatio);
            if (seenDpr !== dpr) found.push(`@ ${width} px: devicePixelRatio ${seenDpr}, asked for ${dpr}`);
            for (const name of SECTIONS) {
              try {
                await openSection(page, name);
              } catch (e) {
                const status = await page.evaluate(() => [...document.querySelectorAll('[role="status"], .status, #notice')].map((n) => n.textContent.trim()).filter(Boolean).join(' | ')).catch(() => '?');
                throw new Error(`${name} @ ${width} px, DPR ${dpr}: ${e.message}; page errors: [${errors.join(' ; ')}]; status: ${status}`);
              }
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
  };
}

export const layoutTests = [
  layoutWalk(launch),
  {
    name: 'plots: hover and arrow keys read values off a plot, drag zooms, double-click resets',
    async run({ base }) {
      const { ctx, close } = await launch(1000, 2);
      try {
        const { page, errors } = await openPage(ctx, base);
        await openSection(page, 'bench');
        const c = page.locator('#bench-plot-time');
        const box = await c.boundingBox();
        await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.6);
        const text = await page.textContent('#bench-plot-time-readout');
        if (!/time t = .*nonlinear model: /.test(text)) throw new Error('hover readout: ' + JSON.stringify(text));
        // The crosshair is on the overlay; the plot itself is not redrawn.
        const ink = await page.evaluate(() => {
          const h = document.getElementById('bench-plot-time-hover');
          const d = h.getContext('2d').getImageData(0, 0, h.width, h.height).data;
          let n = 0; for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
          return { n, w: h.width, cw: document.getElementById('bench-plot-time').width };
        });
        if (ink.n < 100 || ink.w !== ink.cw) throw new Error('overlay: ' + JSON.stringify(ink));
        // Keyboard: focus the plot, step with the arrow keys.
        await page.mouse.move(0, 0);
        await c.focus();
        await page.keyboard.press('ArrowRight');
        await page.keyboard.press('ArrowRight');
        const keyText = await page.textContent('#bench-plot-time-readout');
        if (!/time t = 0\.0/.test(keyText)) throw new Error('keyboard readout: ' + JSON.stringify(keyText));
        // Drag over the middle fifth: the time axis zooms in, double-click resets it.
        const firstTick = async () => page.evaluate(() => document.getElementById('bench-plot-time').getAttribute('data-size'));
        const pixels = () => page.evaluate(() => document.getElementById('bench-plot-time').toDataURL());
        const before = await pixels();
        await page.mouse.move(box.x + box.width * 0.4, box.y + box.height * 0.5);
        await page.mouse.down();
        await page.mouse.move(box.x + box.width * 0.6, box.y + box.height * 0.5, { steps: 4 });
        await page.mouse.up();
        await page.mouse.move(0, 0);
        if (before === await pixels()) throw new Error('drag did not zoom');
        await page.mouse.dblclick(box.x + box.width * 0.5, box.y + box.height * 0.5);
        await page.mouse.move(0, 0);
        if (before !== await pixels()) throw new Error('double-click did not reset the zoom');
        if ((await firstTick()) !== `${Math.round(box.width - 2) * 2}x${Math.round(box.height - 2) * 2}`) {
          // box includes the 1 px border on each side
          throw new Error('backing store after zoom: ' + (await firstTick()));
        }
        if (errors.length) throw new Error('page errors: ' + errors.join(' | '));
      } finally {
        await close();
      }
    },
  },
];
