// End-to-end tests of the built page (dist/) in Debian's Chromium, driven by playwright-core.
// Usage: node tests/e2e/run.mjs DIST_DIR [filter]. Prints one line per test and a closing
// "N passed, N failed" line; exit status 1 if any failed.
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { serve } from './serve.mjs';
import { tests } from './tests.mjs';
import { offlineTests } from './offline.mjs';
import { layoutTests, launch } from './layout.mjs';
import { contractTests } from './contract.mjs';
import { a11yWalk } from './a11y.mjs';
import { runSuite } from './harness.mjs';

const dist = process.argv[2] || 'dist';
const filter = process.argv[3] || '';
const server = await serve(dist, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const args = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

async function freshContext() {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'inerter-e2e-'));
  const ctx = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium', headless: true, args,
    viewport: { width: 1280, height: 900 }, deviceScaleFactor: 2, acceptDownloads: true,
  });
  return { ctx, dir };
}

const failed = await runSuite({ tests: [...tests, ...contractTests, ...layoutTests, a11yWalk(launch), ...offlineTests].filter((t) => t.name.includes(filter)), freshContext, base, dist });
server.close();
process.exit(failed ? 1 : 0);
