// The browser test contract, tested: every `data-testid` and id that docs/contract.md promises
// is in the page. The list is read from docs/contract.md itself (the repository's copy of the
// contract), so the page and the document cannot drift apart; where SPEC.md sits beside the
// clone (../shared, as on the developers' machines and CI) its list must be inside ours.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { writeOutsideCampaign } from './tests.mjs';

const here = path.dirname(new URL(import.meta.url).pathname);
const repo = path.resolve(here, '../..');

// Backticked names with at least one hyphen, not attribute names (`data-status`) or markup.
const names = (text) => [...text.matchAll(/`([a-z][a-z0-9]*(?:-[a-z0-9]+)+)`/g)].map((m) => m[1]).filter((n) => !n.startsWith('data-'));

/// { testids, ids } of a markdown section: test ids before the "By id:" paragraph, element ids in it.
export function contractNames(markdown, heading) {
  const at = markdown.indexOf(heading);
  if (at < 0) throw new Error(`no section "${heading}"`);
  let section = markdown.slice(at + heading.length);
  const next = section.search(/\n## /);
  if (next >= 0) section = section.slice(0, next);
  const by = section.indexOf('By id:');
  const testidPart = by >= 0 ? section.slice(0, by) : section;
  const idPart = by >= 0 ? section.slice(by).split(/\n\s*\n/)[0] : '';
  return { testids: [...new Set(names(testidPart))], ids: [...new Set(names(idPart))] };
}

export function contractList() {
  const md = fs.readFileSync(path.join(repo, 'docs/contract.md'), 'utf8');
  return contractNames(md, '## The browser test contract');
}

/// SPEC's names that docs/contract.md lacks (null when SPEC.md is not beside the clone).
export function specMissing() {
  const spec = path.resolve(repo, '../shared/SPEC.md');
  if (!fs.existsSync(spec)) return null;
  const s = contractNames(fs.readFileSync(spec, 'utf8'), '## Browser contract for end-to-end checks');
  const ours = contractList();
  const all = new Set([...ours.testids, ...ours.ids]);
  return [...s.testids, ...s.ids].filter((n) => !all.has(n));
}

export const contractTests = [
  {
    name: 'contract: every data-testid and id listed in docs/contract.md is in the page (and SPEC\'s list is inside it)',
    async run({ open }) {
      const { testids, ids } = contractList();
      if (testids.length < 40 || ids.length < 6) throw new Error(`docs/contract.md lists only ${testids.length} test ids and ${ids.length} ids: the reader lost the list`);
      const missingFromContract = specMissing();
      if (missingFromContract && missingFromContract.length) throw new Error('SPEC.md lists what docs/contract.md does not: ' + missingFromContract.join(', '));
      const seen = new Set();
      const look = async (page) => {
        const found = await page.evaluate(({ testids, ids }) => [
          ...testids.filter((t) => document.querySelector(`[data-testid="${t}"]`)).map((t) => 'testid:' + t),
          ...ids.filter((i) => document.getElementById(i)).map((i) => 'id:' + i),
        ], { testids, ids });
        for (const f of found) seen.add(f);
      };
      // The page as it opens, then with a fitted sample, then with its diagnosis (suggestions).
      const page = await open('v=1&section=measure&measure.sample=mystery-a');
      await look(page);
      await page.waitForFunction(() => Number(document.querySelector('[data-testid="fit-nrmse"]').textContent) > 0, null, { timeout: 60000 });
      await look(page);
      await page.getByTestId('diagnose-run').click();
      await page.waitForSelector('[data-testid="diagnose-suggestion"]', { timeout: 120000 });
      await look(page);
      // A force outside the library: unexplained, with a proposed term (diagnose-proposal-add).
      const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-contract-'));
      try {
        const files = writeOutsideCampaign(dir);
        await page.click('#measure-clear');
        await page.waitForFunction(() => document.querySelectorAll('#measure-tests tr').length === 0);
        await page.getByTestId('measurements-input').setInputFiles(files);
        await page.waitForFunction(() => document.querySelectorAll('#measure-tests tr').length === 4, null, { timeout: 60000 });
        await page.waitForFunction(() => Number(document.querySelector('[data-testid="fit-nrmse"]').textContent) > 0, null, { timeout: 60000 });
        await page.getByTestId('diagnose-run').click();
        await page.waitForFunction(() => document.querySelector('[data-testid="diagnose-status"]').dataset.status !== '', null, { timeout: 120000 });
        await look(page);
      } finally {
        fs.rmSync(dir, { recursive: true, force: true });
      }
      const missing = [...testids.map((t) => 'testid:' + t), ...ids.map((i) => 'id:' + i)].filter((n) => !seen.has(n));
      if (missing.length) throw new Error(`docs/contract.md promises what the page lacks: ${missing.join(', ')}`);
    },
  },
];
