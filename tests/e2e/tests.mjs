// The end-to-end checks. Each gets a fresh browser profile; `open(hash)` loads the page and
// waits until the app has started. Numbers are checked against the native CLI's output
// where one exists (passed in by ./lab test through INERTER_CLI_*), else against physics.
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const cli = process.env.INERTER_CLI || 'target/debug/inerter-lab';
// SYNTHETIC campaign with a force no library effect holds: the lab's bench simulator on the
// paper's device plus a seal that binds towards the stroke ends, k·x²·sign(ẋ) (800 N more
// friction at 20 mm), with sensor noise; four CSVs written into `dir`, their paths returned.
// (A gas spring served here until the library gained `spring`.)
export const OUTSIDE_EFFECT = 'seal=k*x^2*sign(v)';
export function writeOutsideCampaign(dir) {
  return [['0.5', '0.02'], ['3', '0.01'], ['5', '0.01'], ['8', '0.01']].map(([f, a]) => {
    const out = path.join(dir, `sine-${f}hz.csv`);
    execFileSync(cli, ['bench', '--freq', f, '--amp', a, '--duration', '2', '--rate', '500', '--effects', 'paper,seal',
      '--custom', OUTSIDE_EFFECT, '--set', 'seal.k=2e6', '--noise', '5', '--x-noise', '1e-6', '--out', out]);
    return out;
  });
}
const cliJson = (...args) => JSON.parse(execFileSync(cli, [...args, '--json'], { encoding: 'utf8' }));

function assert(cond, msg) { if (!cond) throw new Error(msg); }
const num = async (page, testid) => Number((await page.getByTestId(testid).textContent()).trim());
async function waitNum(page, testid, pred, what, timeout = 15000) {
  const deadline = Date.now() + timeout;
  let v;
  while (Date.now() < deadline) {
    v = await num(page, testid);
    if (Number.isFinite(v) && pred(v)) return v;
    await page.waitForTimeout(50);
  }
  throw new Error(`${testid} = ${v}: expected ${what}`);
}
const close = (a, b, rel) => Math.abs(a - b) <= rel * Math.abs(b);
// One bench test per [freq, amp] by the CLI's simulator (SYNTHETIC), with `args` and 5 N noise.
function benchFiles(dir, prefix, tests, args) {
  return tests.map(([f, a], i) => {
    const out = path.join(dir, `${prefix}-${f}hz.csv`);
    execFileSync(cli, ['bench', '--freq', f, '--amp', a, ...args, '--noise', '5', '--seed', String(i + 1), '--out', out]);
    return out;
  });
}
// Loads `files` into the measurements section, diagnoses; the first fit's NRMSE and the first suggestion.
async function diagnoseFiles(page, files) {
  await page.getByTestId('measurements-input').setInputFiles(files);
  const before = await waitNum(page, 'fit-nrmse', (v) => v > 0, 'a first fit', 60000);
  await page.getByTestId('diagnose-run').click();
  await page.waitForSelector('[data-testid="diagnose-suggestion"]', { timeout: 120000 });
  return { before, first: page.locator('[data-testid="diagnose-suggestion"]').first() };
}
// Opens `url` in a fresh profile (a shared link), waits for the app, runs `check(page)`.
async function reopen(freshContext, url, check) {
  const { ctx } = await freshContext();
  try {
    const p2 = await ctx.newPage();
    await p2.goto(url);
    await p2.waitForSelector('#app[data-ready="1"]');
    await check(p2);
  } finally { await ctx.close(); }
}

export const tests = [
  {
    name: 'designer shows Table 1 b, C1, C2',
    async run({ open }) {
      const page = await open();
      await waitNum(page, 'geometry-b', (v) => close(v, 370.4, 1e-3), 'b ≈ 370.4');
      await waitNum(page, 'geometry-c1', (v) => close(v, 790.6, 1e-3), 'C1 ≈ 790.6');
      await waitNum(page, 'geometry-c2', (v) => close(v, 4001.6, 1e-3), 'C2 ≈ 4001.6');
    },
  },
  {
    name: 'editing r3 changes b to the CLI value',
    async run({ open }) {
      const page = await open();
      await waitNum(page, 'geometry-b', (v) => close(v, 370.4, 1e-3), 'b ≈ 370.4');
      const want = cliJson('geometry', '--r3', '0.004');
      await page.getByTestId('geometry-input-r3').fill('0.004');
      await waitNum(page, 'geometry-b', (v) => close(v, want.b, 1e-4), `b ≈ ${want.b}`);
      await waitNum(page, 'geometry-c2', (v) => close(v, want.c2, 1e-4), `C2 ≈ ${want.c2}`);
      assert(page.url().includes('geometry.r3=0.004'), 'URL fragment holds r3: ' + page.url());
    },
  },
  {
    name: 'impossible geometry is refused next to the field, last result kept',
    async run({ open }) {
      const page = await open();
      const b0 = await waitNum(page, 'geometry-b', (v) => close(v, 370.4, 1e-3), 'b ≈ 370.4');
      await page.getByTestId('geometry-input-r1').fill('0.03');
      await page.waitForFunction(() => document.getElementById('g-r1-err').textContent.includes('smaller'));
      assert((await num(page, 'geometry-b')) === b0, 'b kept');
      assert((await page.getAttribute('#g-r1', 'aria-invalid')) === 'true', 'field marked invalid');
    },
  },
  {
    name: 'bench test draws the three plots',
    async run({ open }) {
      const page = await open('v=1&section=bench');
      await page.selectOption('[data-testid="bench-test"]', 'sine-12hz');
      for (const id of ['bench-plot-time', 'bench-plot-fx', 'bench-plot-fv']) {
        await page.waitForSelector(`[data-testid="${id}"][data-drawn="1"]`, { timeout: 15000 });
      }
      // The canvas really has ink: count non-white pixels of the force-time plot.
      const ink = await page.evaluate(() => {
        const c = document.getElementById('bench-plot-time');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 0; i < d.length; i += 4) if (d[i] < 200 || d[i + 1] < 200 || d[i + 2] < 200) n++;
        return { n, w: c.width, cssW: c.clientWidth };
      });
      assert(ink.n > 2000, `canvas has ${ink.n} drawn pixels`);
      assert(ink.w >= 2 * ink.cssW - 2, `canvas backing store scaled for DPR 2: ${ink.w} vs ${ink.cssW}`);
      // Amplitude matches the native simulator.
      const want = cliJson('bench', '--freq', '12', '--amp', '0.005', '--duration', '1');
      const amp = await waitNum(page, 'bench-amp-model', (v) => v > 0, 'amplitude');
      assert(Math.abs(amp - want.force_amplitude) < 0.1 + 1e-3 * want.force_amplitude, `amplitude ${amp} vs CLI ${want.force_amplitude}`);
      assert(page.url().includes('bench.test=sine-12hz'), 'test in URL');
    },
  },
  {
    name: 'reload with the fragment restores the scenario',
    async run({ open, freshContext }) {
      const page = await open();
      await page.getByTestId('geometry-input-r3').fill('0.0045');
      await page.click('#tab-bench');
      await page.selectOption('[data-testid="bench-test"]', 'sine-3hz');
      await page.waitForFunction(() => location.hash.includes('bench.test=sine-3hz'));
      const b = await waitNum(page, 'geometry-b', (v) => !close(v, 370.4, 1e-3), 'b changed');
      await reopen(freshContext, page.url(), async (p2) => {
        assert((await p2.getByTestId('geometry-input-r3').inputValue()) === '0.0045', 'r3 restored');
        assert(await p2.isVisible('#section-bench'), 'bench section open');
        assert((await p2.inputValue('[data-testid="bench-test"]')) === 'sine-3hz', 'test restored');
        await waitNum(p2, 'geometry-b', (v) => v === b, `b = ${b}`);
      });
    },
  },
  {
    name: 'the URL says what is open: a sample campaign is in the link only while Measurements (or a car using its fit) is open, changed settings always',
    async run({ open, freshContext }) {
      const page = await open('v=1&section=designer&measure.sample=mystery-a&car.k1=20000');
      await page.waitForFunction(() => !location.hash.includes('measure.sample'), null, { timeout: 10000 });
      assert(page.url().includes('car.k1=20000'), 'a changed setting stays: ' + page.url());
      await page.click('#tab-measure');
      await page.waitForFunction(() => location.hash.includes('measure.sample=mystery-a'));
      assert(page.url().includes('section=measure'), 'section in the URL: ' + page.url());
      await waitNum(page, 'fit-nrmse', (v) => v > 0, 'the sample fitted', 60000);
      await page.click('#tab-bench');
      await page.waitForFunction(() => !location.hash.includes('measure.sample'));
      await page.click('#tab-measure');
      await reopen(freshContext, page.url(), async (p2) => {
        await waitNum(p2, 'fit-nrmse', (v) => v > 0, 'the link from Measurements loads the sample', 60000);
        assert(p2.url().includes('car.k1=20000'), 'and keeps the changed setting: ' + p2.url());
      });
    },
  },
  {
    name: 'hostile fragment opens defaults with a notice and runs no script',
    async run({ open }) {
      const page = await open('v=1&geometry.r3=%3Cimg%20src%3Dx%20onerror%3Dwindow.__pwned%3D1%3E&section=%3Cscript%3Ewindow.__pwned%3D2%3C%2Fscript%3E');
      await page.waitForSelector('#notice:not([hidden])');
      assert(!(await page.evaluate(() => window.__pwned)), 'no script ran');
      assert((await page.locator('#notice img, #notice script').count()) === 0, 'no markup injected');
      await waitNum(page, 'geometry-b', (v) => close(v, 370.4, 1e-3), 'defaults');
    },
  },

  {
    name: 'measurements: load a campaign file by file, diagnose, add the top suggestion, NRMSE falls',
    async run({ open }) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-campaign-'));
      execFileSync(cli, ['campaign', 'mystery-a', '--out', dir]);
      const files = fs.readdirSync(dir).filter((f) => f.endsWith('.csv')).map((f) => path.join(dir, f));
      assert(files.length >= 5, 'campaign written');
      const page = await open('v=1&section=measure');
      await page.getByTestId('measurements-input').setInputFiles(files);
      const before = await waitNum(page, 'fit-nrmse', (v) => v > 0, 'a first fit', 60000);
      await page.getByTestId('diagnose-run').click();
      await page.waitForSelector('[data-testid="diagnose-suggestion"]', { timeout: 120000 });
      const top = await page.getAttribute('[data-testid="diagnose-suggestion"]', 'data-effect');
      assert(top, 'suggestion has data-effect');
      await page.locator('[data-testid="diagnose-suggestion"]').first().getByTestId('diagnose-add').click();
      const after = await waitNum(page, 'fit-nrmse', (v) => v < before, `NRMSE below ${before}`, 60000);
      assert(after < 0.5 * before, `adding ${top} should at least halve the error: ${before} -> ${after}`);
      assert(page.url().includes('measure.effects='), 'model in URL');
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    // Real measurements shipped beside the page (dist/data/brfd-ds3/), fetched and loaded as a
    // user's files are; the page's verdict must be the CLI's on the same files. A diagnosis of
    // these 10 tests takes ~25 s native debug, longer in the page beside other work: generous
    // timeouts.
    name: 'measurements: the measured friction damper loads with its source and licence, fits and diagnoses as the CLI does',
    async run({ open, freshContext }) {
      const dir = 'tests/data/brfd-ds3/steady';
      const files = fs.readdirSync(dir).filter((f) => f.endsWith('.csv')).sort().map((f) => path.join(dir, f));
      assert(files.length === 10, `10 measured files, found ${files.length}`);
      // A synthetic sample loaded first: the measured tests replace it (not added to it).
      const page = await open('v=1&section=measure&measure.sample=mystery-a');
      const synthetic = await waitNum(page, 'fit-nrmse', (v) => v > 0, 'the synthetic sample fitted', 60000);
      await page.selectOption('#measure-sample', 'measured:brfd-ds3');
      assert((await page.locator('#measure-sample option:checked').textContent()).includes('(measured)'), 'labelled measured');
      await page.click('#measure-sample-load');
      const fitNrmse = await waitNum(page, 'fit-nrmse', (v) => v > 0 && v !== synthetic, 'a first fit of the measured tests', 180000);
      const rows = await page.locator('#measure-tests tr').count();
      assert(rows === 10, `ten tests listed, not ${rows}`);
      const source = page.getByTestId('measure-source');
      assert(await source.isVisible(), 'the measured sample shows its source');
      const text = await source.textContent();
      for (const w of ['Real measurements', 'not synthetic', 'Coble', 'Downey', 'CC BY-SA 4.0', 'Dataset-Friction-Damper-with-Backlash']) {
        assert(text.includes(w), `attribution says "${w}": ${text}`);
      }
      assert(page.url().includes('measure.files='), 'the link carries the measured files');
      const cli = cliJson('diagnose', ...files);
      const cliFit = cliJson('fit', ...files);
      assert(close(fitNrmse, cliFit.nrmse, 2e-3), `page fit NRMSE ${fitNrmse} vs CLI ${cliFit.nrmse}`);
      // How ẋ, ẍ were read: the page names each method the CLI used, with the CLI's reason.
      const how = await page.getByTestId('fit-derivatives').textContent();
      for (const m of cliFit.derivatives) assert(how.includes(m), `the page names ${m}: ${how}`);
      const odd = cliFit.tests.filter((t) => t.derivatives !== cliFit.tests[0].derivatives);
      if (odd.length === 1) assert(how.includes(odd[0].derivatives_note), `the page gives the CLI's reason for ${odd[0].file}: ${how}`);
      const t0 = Date.now();
      await page.getByTestId('diagnose-run').click();
      await page.waitForSelector('[data-testid="diagnose-suggestion"], #diagnose-status[data-status="adequate"], #diagnose-status[data-status="unexplained"]', { timeout: 600000 });
      const seconds = (Date.now() - t0) / 1000;
      const status = await page.getAttribute('#diagnose-status', 'data-status');
      assert(status === cli.status, `page status ${status}, CLI ${cli.status}`);
      if (cli.suggestions.length) {
        const top = await page.getAttribute('[data-testid="diagnose-suggestion"]', 'data-effect');
        assert(top === cli.suggestions[0].effect, `page top ${top}, CLI ${cli.suggestions[0].effect}`);
      }
      console.log(`    measured sample: page ${status}, top ${cli.suggestions[0]?.effect}, fit NRMSE ${fitNrmse} (CLI ${cliFit.nrmse}), diagnosis ${seconds.toFixed(1)} s in the page`);
      // The link, opened in a fresh profile, fetches the same files again, with the attribution.
      await reopen(freshContext, page.url(), async (p2) => {
        await waitNum(p2, 'fit-nrmse', (v) => close(v, fitNrmse, 1e-9), `the link's fit ${fitNrmse}`, 180000);
        assert((await p2.locator('#measure-tests tr').count()) === 10, 'ten tests from the link');
        assert(await p2.getByTestId('measure-source').isVisible(), 'attribution after the link');
      });
    },
  },
  {
    name: 'measurements: effect cards plot the effect\'s share on your test, in the model list and on each suggestion',
    async run({ open }) {
      const page = await open('v=1&section=measure&measure.sample=mystery-a');
      await waitNum(page, 'fit-nrmse', (v) => v > 0, 'a first fit', 60000);
      // Ink of the share's colour (vermillion) on a card's canvas, and its backing store.
      const drawn = (id) => page.evaluate((id) => {
        const c = document.getElementById(id);
        if (!c || c.dataset.drawn !== '1') return null;
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let share = 0;
        for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 213) < 30 && Math.abs(d[i + 1] - 94) < 30 && d[i + 2] < 40) share++;
        const dpr = window.devicePixelRatio;
        return { share, ok: c.width === Math.round(c.clientWidth * dpr) && c.height === Math.round(c.clientHeight * dpr),
          caption: document.getElementById(id + '-caption').textContent };
      }, id);
      // A model effect's card, opened by a tap: drawn once shown, at its box × DPR.
      await page.click('#card-inertance summary');
      await page.waitForSelector('#card-plot-model-inertance[data-drawn="1"]', { timeout: 30000 });
      await page.waitForTimeout(100);
      const inert = await drawn('card-plot-model-inertance');
      assert(inert && inert.ok && inert.share > 200, 'inertance card plot: ' + JSON.stringify(inert));
      assert(/own|alone/.test(inert.caption), 'caption says how: ' + inert.caption);
      // An effect outside the model: no plot, the card says why.
      const thermal = await page.textContent('#card-plot-model-thermal-caption');
      assert(/Not in the fitted model/.test(thermal), 'thermal card: ' + thermal);
      // Each suggestion's card (open) plots the suggested effect's share beside the residual.
      await page.getByTestId('diagnose-run').click();
      await page.waitForSelector('[data-testid="diagnose-suggestion"]', { timeout: 120000 });
      const top = await page.getAttribute('[data-testid="diagnose-suggestion"]', 'data-effect');
      await page.waitForSelector(`#card-plot-suggestion-${top}[data-drawn="1"]`, { timeout: 30000 });
      const sugg = await drawn(`card-plot-suggestion-${top}`);
      assert(sugg && sugg.ok && sugg.share > 200, `${top} suggestion plot: ` + JSON.stringify(sugg));
      assert(sugg.caption.includes(top), 'caption names the effect: ' + sugg.caption);
    },
  },
  {
    name: 'measurements: a bad CSV shows file, line and reason and leaves loaded data alone',
    async run({ open }) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-bad-'));
      const good = path.join(dir, 'good.csv');
      execFileSync(cli, ['bench', '--freq', '3', '--amp', '0.01', '--duration', '2', '--noise', '2', '--out', good]);
      const bad = path.join(dir, 'bad.csv');
      fs.writeFileSync(bad, 'time_s,displacement_m,force_N\n0,0,1\n0.001,0.0001,abc\n');
      const page = await open('v=1&section=measure');
      await page.getByTestId('measurements-input').setInputFiles([good]);
      await waitNum(page, 'fit-nrmse', (v) => v > 0, 'fit of the good file', 60000);
      await page.getByTestId('measurements-input').setInputFiles([bad]);
      await page.waitForSelector('#measure-errors:not([hidden])');
      const err = await page.textContent('#measure-errors');
      // The reader's message for line 3 of bad.csv: "bad.csv:3: force 'abc' is not a number".
      assert(/bad\.csv:3: force 'abc' is not a number/.test(err), 'error names file, line and reason: ' + err);
      assert((await page.locator('#measure-tests tr').count()) === 1, 'the good file is still loaded');
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    name: 'suspension: the car run fills the table with the CLI numbers',
    async run({ open }) {
      const page = await open('v=1&section=car&car.duration=10');
      await page.getByTestId('car-run').click();
      const want = cliJson('car', '--config', 'nonlinear', '--duration', '10');
      for (const q of ['heave', 'pitch', 'roll']) {
        await waitNum(page, `car-rms-${q}`, (v) => close(v, want.rms[q], 2e-3), `${q} ≈ ${want.rms[q]}`, 60000);
      }
      await page.waitForSelector('#car-plot-heave[data-drawn="1"]');
    },
  },
  {
    name: 'suspension: a link to the section (a preset) runs the car at once, with the link\'s design',
    async run({ open }) {
      const page = await open('v=1&section=car&car.duration=10&car.k1=20100&car.k2=10200&car.c=607');
      const want = cliJson('car', '--config', 'optimized', '--duration', '10');
      await waitNum(page, 'car-rms-heave', (v) => close(v, want.rms.heave, 2e-3), `heave ≈ ${want.rms.heave} without a click`, 60000);
      assert((await page.textContent('#car-input-error')) === '', 'no input error: ' + await page.textContent('#car-input-error'));
    },
  },
  {
    name: 'optimise: progress advances and the optimum equals the native one for the seed',
    async run({ open }) {
      const page = await open('v=1&section=optimize&optimize.pop=8&optimize.gens=4&optimize.recheck=1&car.duration=4');
      await page.getByTestId('optimize-run').click();
      await page.waitForFunction(() => Number(document.querySelector('[data-testid="optimize-progress"]').dataset.generation) >= 2, null, { timeout: 60000 });
      await page.waitForSelector('#optimize-result:not([hidden])', { timeout: 120000 });
      const want = cliJson('optimize', '--pop', '8', '--gens', '4', '--duration', '4', '--recheck', '1', '--serial');
      for (const k of ['k1', 'k2', 'c']) {
        await waitNum(page, `optimize-${k}`, (v) => Math.abs(v - want.best[k]) <= 0.51 + 1e-6 * want.best[k], `${k} ≈ ${want.best[k]}`);
      }
      assert(Number(await page.getAttribute('[data-testid="optimize-progress"]', 'value')) === 1, 'progress complete');
    },
  },

  {
    name: 'export gives a non-empty PNG and a CSV that parses',
    async run({ open }) {
      const page = await open('v=1&section=bench&bench.test=sine-3hz');
      await page.waitForSelector('#bench-plot-time[data-drawn="1"]');
      const [png] = await Promise.all([page.waitForEvent('download'), page.click('#bench-export-png')]);
      const bytes = fs.readFileSync(await png.path());
      assert(bytes.length > 5000 && bytes.subarray(1, 4).toString() === 'PNG', `PNG of ${bytes.length} bytes`);
      const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#bench-export-csv')]);
      const lines = fs.readFileSync(await csv.path(), 'utf8').split('\n').filter((l) => l && !l.startsWith('#'));
      const header = lines[0].split(',');
      assert(header.includes('time_s') && header.includes('force_model_N'), 'header: ' + lines[0]);
      const rows = lines.slice(1).map((l) => l.split(',').map(Number));
      assert(rows.length > 100 && rows.every((r) => r.length === header.length && r.every(Number.isFinite)), 'numeric rows');
    },
  },
  {
    name: 'presets and keyboard: a preset link opens its section, arrow keys move between tabs',
    async run({ open }) {
      const page = await open();
      await page.click('#presets a:has-text("Fig. 4")');
      await page.waitForSelector('#section-bench:not([hidden])');
      assert((await page.inputValue('[data-testid="bench-test"]')) === 'triangle-0.1hz', 'Fig. 4 is the triangle test');
      await page.focus('#tab-bench');
      await page.keyboard.press('ArrowRight');
      await page.waitForSelector('#section-measure:not([hidden])');
      assert(await page.evaluate(() => document.activeElement.id) === 'tab-measure', 'focus follows');
    },
  },

  {
    name: 'measurements: a force outside the library is unexplained; a custom effect brings it to the floor, is in the link',
    async run({ open, freshContext }) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-seal-'));
      const files = writeOutsideCampaign(dir);
      const page = await open('v=1&section=measure');
      await page.getByTestId('measurements-input').setInputFiles(files);
      const before = await waitNum(page, 'fit-nrmse', (v) => v > 0, 'a first fit', 60000);
      const status = async () => {
        await page.waitForFunction(() => document.querySelector('[data-testid="diagnose-status"]').dataset.status !== '', null, { timeout: 120000 });
        return page.getAttribute('[data-testid="diagnose-status"]', 'data-status');
      };
      await page.getByTestId('diagnose-run').click();
      const first = await status();
      assert(first === 'unexplained', `status ${first}, expected unexplained (a force the library lacks)`);
      assert((await page.locator('[data-testid="diagnose-suggestion"]').count()) === 0, 'no library suggestion when unexplained');
      // The proposed terms, each with its coefficient, standard error and share: the CLI's.
      const proposal = cliJson('diagnose', ...files).signature?.proposal;
      assert(proposal && proposal.terms.length > 0, 'the CLI proposes a term on these data');
      const rows = await page.evaluate(() => [...document.querySelectorAll('[data-testid="diagnose-proposal-terms"] tbody tr')].map((tr) => [...tr.cells].map((c) => c.textContent)));
      assert(rows.length === proposal.terms.length, `${rows.length} proposed terms shown, the CLI has ${proposal.terms.length}`);
      rows.forEach((r, k) => {
        assert(r[0] === proposal.terms[k], `term ${k}: ${r[0]} against the CLI's ${proposal.terms[k]}`);
        assert(close(Number(r[1]), proposal.coefficients[k], 1e-3), `${r[0]}: coefficient ${r[1]} against ${proposal.coefficients[k]}`);
        assert(r[2].startsWith('±\u00a0') && close(Number(r[2].slice(2)), proposal.std_errors[k], 1e-3), `${r[0]}: std. error ${r[2]} against ${proposal.std_errors[k]}`);
        assert(Math.abs(parseFloat(r[3]) / 100 - proposal.force_shares[k]) <= 6e-4, `${r[0]}: share ${r[3]} (shown to 0.1 %) against ${proposal.force_shares[k]}`);
      });
      // A bad expression is refused with its position; the loaded tests stay.
      await page.getByTestId('custom-effect-input').fill('gas=k*x)');
      await page.getByTestId('custom-effect-add').click();
      const err = await page.textContent('#custom-effect-error');
      assert(/position 8/.test(err) && /without a matching/.test(err), 'error names position and reason: ' + err);
      assert((await page.locator('#measure-tests tr').count()) === 4, 'tests kept');
      // The right term: the error falls to the noise floor and the verdict is adequate.
      await page.getByTestId('custom-effect-input').fill(OUTSIDE_EFFECT);
      await page.getByTestId('custom-effect-add').click();
      const after = await waitNum(page, 'fit-nrmse', (v) => v < 0.1 * before, `NRMSE below a tenth of ${before}`, 60000);
      const floor = Number((await page.textContent('#fit-noise')).trim());
      assert(after <= 1.2 * floor, `with the custom term NRMSE ${after} should be at the floor ${floor}`);
      await page.getByTestId('diagnose-run').click();
      const second = await status();
      assert(second === 'adequate', `status ${second} with the custom term, expected adequate`);
      await page.waitForFunction(() => location.hash.includes('measure.customs='));
      await reopen(freshContext, page.url(), async (p2) => {
        await p2.click('#tab-measure');
        const listed = await p2.textContent('#custom-effects');
        assert(listed.includes(OUTSIDE_EFFECT), 'the custom effect comes back from the link: ' + listed);
        assert(await p2.evaluate(() => document.getElementById('measure-eff-seal')?.checked === true), 'and is in the model');
      });
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    name: 'measurements: a law with state is offered as a template that fills the custom-effect field',
    async run({ open }) {
      const page = await open('v=1&section=measure');
      const options = await page.evaluate(() => [...document.querySelectorAll('[data-testid="custom-effect-template"] option')].map((o) => o.value));
      assert(JSON.stringify(options) === JSON.stringify(['', 'bouc_wen', 'dahl', 'lugre']), 'templates offered: ' + options);
      await page.selectOption('[data-testid="custom-effect-template"]', 'bouc_wen');
      const text = await page.inputValue('[data-testid="custom-effect-input"]');
      assert(/^bw=k\*z; z'=v-beta\*abs\(v\)\*z-gamma\*v\*abs\(z\)/.test(text), 'the Bouc–Wen law fills the field: ' + text);
      assert(await page.evaluate(() => document.activeElement?.id === 'custom-effect-input'), 'the field has the focus, to edit the start values');
      assert((await page.inputValue('[data-testid="custom-effect-template"]')) === '', 'the list goes back to its prompt');
      // The CLI reads the same text: a stateful custom effect it accepts.
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-bw-'));
      execFileSync(cli, ['campaign', 'mystery-b', '--out', dir]);
      const files = fs.readdirSync(dir).filter((f) => f.endsWith('.csv')).map((f) => path.join(dir, f)).slice(0, 2);
      const fit = cliJson('fit', ...files, '--effects', 'paper,bw', '--custom', text);
      assert(Number.isFinite(fit.params['bw.k']) && Number.isFinite(fit.params['bw.beta']), 'the CLI fits it: ' + JSON.stringify(fit.params));
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    // Synthetic (SYNTHETIC): the CLI's bench simulator with the Bouc–Wen template at k = 2e5,
    // β = 600, γ = 200 beside the paper's device, 5 N noise; four tests.
    name: 'measurements: a residual with memory gets the templates tried; adding the one suggested adds its custom effect and refits',
    async run({ open }) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-memory-'));
      const bw = "bw=k*z; z'=v-beta*abs(v)*z-gamma*v*abs(z), k~1e5, beta~500, gamma~100";
      const files = benchFiles(dir, 'bw', [['0.5', '0.02'], ['3', '0.01'], ['8', '0.005'], ['12', '0.005']],
        ['--effects', 'paper,bw', '--custom', bw, '--set', 'bw.k=2e5', '--set', 'bw.beta=600', '--set', 'bw.gamma=200']);
      const cliD = cliJson('diagnose', ...files);
      assert(cliD.status === 'missing_effect' && cliD.suggestions[0].effect === 'bw', 'the CLI suggests the template: ' + JSON.stringify(cliD.suggestions.map((s) => s.effect)));
      const page = await open('v=1&section=measure');
      const { before, first } = await diagnoseFiles(page, files);
      assert((await first.getAttribute('data-effect')) === 'bw', 'the page suggests bw first, as the CLI');
      assert((await first.textContent()).includes('template'), 'said to be a template: ' + (await first.textContent()));
      await first.getByTestId('diagnose-add').click();
      const after = await waitNum(page, 'fit-nrmse', (v) => v < 0.2 * before, `NRMSE below a fifth of ${before}`, 120000);
      // The page shows 5 decimals: within half of the last.
      assert(Math.abs(after - cliD.suggestions[0].nrmse) <= 5e-6, `the page's refit ${after} is the CLI's ${cliD.suggestions[0].nrmse}`);
      assert((await page.textContent('#custom-effects')).includes('bw='), 'the template joined the custom effects');
      assert(await page.evaluate(() => document.getElementById('measure-eff-bw')?.checked === true), 'and is in the model');
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    // Synthetic (SYNTHETIC): the CLI's bench simulator with a gas spring (k_sp = 3e3, k3_sp =
    // 4e6) and valving asymmetry (d_c = 600, d_c1 = 80) beside the paper's device, 5 N noise;
    // each explains about 60 % of the misfit alone, so neither earns and the pair is suggested.
    name: 'measurements: when no single effect earns, the pair that does is suggested, and adding it adds both',
    async run({ open }) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-pair-'));
      const files = benchFiles(dir, 'p', [['0.5', '0.02'], ['1', '0.02'], ['3', '0.01'], ['5', '0.01'], ['8', '0.005'], ['12', '0.005']],
        ['--effects', 'paper,spring,asymmetry', '--set', 'k_sp=3e3', '--set', 'k3_sp=4e6', '--set', 'd_c=600', '--set', 'd_c1=80']);
      const cliD = cliJson('diagnose', ...files);
      assert(cliD.status === 'missing_effect' && cliD.suggestions[0].effect === 'spring,asymmetry', 'the CLI suggests the pair: ' + JSON.stringify(cliD.suggestions.map((s) => s.effect)));
      assert(!cliD.candidates.find((c) => c.effect === 'spring').earns && !cliD.candidates.find((c) => c.effect === 'asymmetry').earns, 'neither earns alone');
      const page = await open('v=1&section=measure');
      const { before, first } = await diagnoseFiles(page, files);
      assert((await first.getAttribute('data-effect')) === 'spring,asymmetry', 'the page suggests the pair first, as the CLI');
      await first.getByTestId('diagnose-add').click();
      const after = await waitNum(page, 'fit-nrmse', (v) => v < 0.2 * before, `NRMSE below a fifth of ${before}`, 120000);
      // The page shows 5 decimals: within half of the last.
      assert(Math.abs(after - cliD.suggestions[0].nrmse) <= 5e-6, `the page's refit ${after} is the CLI's ${cliD.suggestions[0].nrmse}`);
      for (const id of ['spring', 'asymmetry']) {
        assert(await page.evaluate((id) => document.getElementById(`measure-eff-${id}`)?.checked === true, id), `${id} is in the model`);
      }
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    name: 'measurements: the derivative method is chosen in the page, kept in the link and gives the CLI\'s fit',
    async run({ open, freshContext }) {
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-deriv-'));
      execFileSync(cli, ['campaign', 'mystery-a', '--out', dir]);
      const files = fs.readdirSync(dir).filter((f) => f.endsWith('.csv')).map((f) => path.join(dir, f));
      const auto = cliJson('fit', ...files);
      const bw = cliJson('fit', ...files, '--derivatives', 'butterworth:40');
      assert(Math.abs(auto.nrmse - bw.nrmse) > 1e-3 * auto.nrmse, `the two methods give different fits (${auto.nrmse}, ${bw.nrmse})`);
      // From a link: Butterworth at 40 Hz on every test.
      const page = await open('v=1&section=measure&measure.sample=mystery-a&measure.derivatives=butterworth%3A40');
      await waitNum(page, 'fit-nrmse', (v) => close(v, bw.nrmse, 2e-3), `the CLI's Butterworth 40 Hz fit ${bw.nrmse}`, 60000);
      assert((await page.inputValue('[data-testid="measure-derivatives"]')) === 'butterworth', 'the select says butterworth');
      assert(Number(await page.inputValue('[data-testid="measure-cutoff"]')) === 40, 'the cutoff says 40');
      const how = await page.getByTestId('fit-derivatives').textContent();
      assert(how.includes('butterworth at 40.0 Hz') && !how.includes('savitzky-golay'), `every test by the Butterworth: ${how}`);
      // Back to auto with the select: the CLI's default fit, and the link drops the setting.
      await page.selectOption('[data-testid="measure-derivatives"]', 'auto');
      await waitNum(page, 'fit-nrmse', (v) => close(v, auto.nrmse, 2e-3), `the CLI's auto fit ${auto.nrmse}`, 60000);
      await page.waitForFunction(() => !location.hash.includes('measure.derivatives'));
      assert(await page.locator('#measure-cutoff-box').isHidden(), 'no cutoff for auto');
      // A cutoff that is not a number > 0 is refused with the reason; the fit stays.
      await page.selectOption('[data-testid="measure-derivatives"]', 'butterworth');
      await waitNum(page, 'fit-nrmse', (v) => !close(v, auto.nrmse, 1e-6), 'a Butterworth refit', 60000);
      await page.fill('[data-testid="measure-cutoff"]', '-5');
      await page.dispatchEvent('[data-testid="measure-cutoff"]', 'change');
      await page.waitForFunction(() => document.getElementById('measure-derivatives-error').textContent.includes('Not changed'));
      assert(page.url().includes('measure.derivatives=butterworth%3A40') || page.url().includes('measure.derivatives=butterworth:40'), 'the link keeps 40 Hz: ' + page.url());
      await reopen(freshContext, page.url(), async (p2) => {
        await waitNum(p2, 'fit-nrmse', (v) => close(v, bw.nrmse, 2e-3), `the link reopens the 40 Hz fit ${bw.nrmse}`, 60000);
      });
      fs.rmSync(dir, { recursive: true, force: true });
    },
  },
  {
    name: 'measurements: a running diagnosis can be cancelled, the loaded tests stay, undo and redo the model',
    async run({ open }) {
      const page = await open('v=1&section=measure&measure.sample=mystery-a');
      const first = await waitNum(page, 'fit-nrmse', (v) => v > 0, 'first fit', 60000);
      await page.getByTestId('diagnose-run').click();
      await page.click('#measure-cancel');
      await page.waitForFunction(() => document.getElementById('measure-status').textContent.includes('Cancelled'));
      assert((await page.locator('#measure-tests tr').count()) === 10, 'tests kept');
      await page.check('#measure-eff-stribeck');
      const withStribeck = await waitNum(page, 'fit-nrmse', (v) => v < first, 'stribeck lowers the error', 60000);
      await page.click('#measure-undo');
      await waitNum(page, 'fit-nrmse', (v) => close(v, first, 1e-3), `undo back to ${first}`, 60000);
      await page.click('#measure-redo');
      await waitNum(page, 'fit-nrmse', (v) => close(v, withStribeck, 1e-3), `redo back to ${withStribeck}`, 60000);
    },
  },
];
