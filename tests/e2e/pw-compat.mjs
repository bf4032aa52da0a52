// A thin adapter: a puppeteer-core Page seen through the part of Playwright's Page and Locator
// API that tests.mjs uses, so the same checks run in Firefox (puppeteer-core over WebDriver
// BiDi) without being rewritten. Only what the tests call is here; anything else throws.
const TIMEOUT = 30000;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const byTestId = (id) => `[data-testid="${id}"]`;

// Playwright's `sel:has-text("x")`: the elements matching sel whose text contains x.
function splitHasText(sel) {
  const m = /^(.*):has-text\("([^"]*)"\)$/.exec(sel);
  return m ? { css: m[1], text: m[2] } : { css: sel, text: null };
}

async function queryAll(roots, sel) {
  const { css, text } = splitHasText(sel);
  const out = [];
  for (const r of roots) {
    for (const h of await r.$$(css)) {
      if (text === null || (await h.evaluate((e) => e.textContent)).includes(text)) out.push(h);
    }
  }
  return out;
}

class Locator {
  constructor(page, steps) { this.page = page; this.steps = steps; }
  locator(sel) { return new Locator(this.page, [...this.steps, sel]); }
  getByTestId(id) { return this.locator(byTestId(id)); }
  first() { return new Locator(this.page, [...this.steps, 0]); }
  async all() {
    let hs = [this.page];
    for (const s of this.steps) hs = typeof s === 'number' ? hs.slice(s, s + 1) : await queryAll(hs, s);
    return hs;
  }
  async count() { return (await this.all()).length; }
  // Actions wait for the element, as Playwright's do.
  async one(timeout = TIMEOUT) {
    const deadline = Date.now() + timeout;
    for (;;) {
      const [h] = await this.all();
      if (h) return h;
      if (Date.now() > deadline) throw new Error(`no element for ${this.steps.join(' >> ')}`);
      await sleep(50);
    }
  }
  async textContent() { return (await this.one()).evaluate((e) => e.textContent); }
  async inputValue() { return (await this.one()).evaluate((e) => e.value); }
  async getAttribute(name) { return (await this.one()).evaluate((e, n) => e.getAttribute(n), name); }
  async isVisible() {
    const [h] = await this.all();
    return !!h && h.evaluate((e) => { const r = e.getBoundingClientRect(); return r.width > 0 && r.height > 0 && getComputedStyle(e).visibility !== 'hidden'; });
  }
  async click() { await (await this.one()).click(); }
  async check() { const h = await this.one(); if (!(await h.evaluate((e) => e.checked))) await h.click(); }
  // Playwright's fill replaces the field's text; in Firefox a triple click does not select,
  // Ctrl+A does (TOOLCHAIN.md).
  async fill(value) {
    const h = await this.one();
    await h.focus();
    await this.page.keyboard.down('Control'); await this.page.keyboard.press('KeyA'); await this.page.keyboard.up('Control');
    if (value === '') await this.page.keyboard.press('Backspace');
    else await h.type(String(value));
  }
  async selectOption(value) { await (await this.one()).select(value); }
  async setInputFiles(files) { await (await this.one()).uploadFile(...[files].flat()); }
}

// The Playwright-like page. `raw` is the puppeteer Page.
export function wrapPage(raw) {
  const L = (sel) => new Locator(raw, [sel]);
  return {
    raw,
    keyboard: raw.keyboard,
    url: () => raw.url(),
    goto: (url) => raw.goto(url),
    reload: () => raw.reload(),
    evaluate: (fn, arg) => raw.evaluate(fn, arg),
    screenshot: (o) => raw.screenshot(o),
    focus: (sel) => raw.focus(sel),
    waitForTimeout: sleep,
    // Keeps the device pixel ratio of the current viewport.
    setViewportSize: (size) => raw.setViewport({ ...raw.viewport(), ...size }),
    locator: L,
    getByTestId: (id) => L(byTestId(id)),
    click: (sel) => L(sel).click(),
    check: (sel) => L(sel).check(),
    fill: (sel, v) => L(sel).fill(v),
    textContent: (sel) => L(sel).textContent(),
    inputValue: (sel) => L(sel).inputValue(),
    getAttribute: (sel, name) => L(sel).getAttribute(name),
    isVisible: (sel) => L(sel).isVisible(),
    selectOption: (sel, v) => L(sel).selectOption(v),
    // Playwright waits for a visible element by default.
    async waitForSelector(sel, opts = {}) {
      const { css, text } = splitHasText(sel);
      if (text !== null) return new Locator(raw, [sel]).one(opts.timeout ?? TIMEOUT);
      return raw.waitForSelector(css, { visible: opts.state !== 'attached', timeout: opts.timeout ?? TIMEOUT });
    },
    waitForFunction: (fn, arg, opts = {}) => raw.waitForFunction(fn, { polling: 50, timeout: opts.timeout ?? TIMEOUT }, arg),
  };
}

// A Playwright-like browser context over one puppeteer Browser (one fresh profile).
export function wrapBrowser(browser, viewport) {
  const pages = [];
  return {
    pages: () => pages,
    async newPage() {
      const raw = await browser.newPage();
      await raw.setViewport(viewport);
      const p = wrapPage(raw);
      p.on = (ev, f) => raw.on(ev, ev === 'console' ? (m) => f({ type: () => m.type(), text: () => m.text() }) : f);
      pages.push(p);
      return p;
    },
    close: () => browser.close(),
  };
}
