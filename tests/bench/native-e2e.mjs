// What a user waits for, natively: the CLI's wall time on the same work the page's benchmark
// clicks through (browser-bench.mjs): the diagnosis of sample campaign mystery-a and a QGA
// optimisation (pop 100 × 200 generations, or 20 × 10 with --quick; 25-s road, no re-check),
// and a short one of 60 × 60 (issue 24: a short run pays the page's fixed costs whole).
// Writes one JSON object on stdout. Usage: node tests/bench/native-e2e.mjs CLI [--quick]
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

const cli = process.argv[2];
const quick = process.argv.includes('--quick');
const dir = mkdtempSync(path.join(tmpdir(), 'inerter-bench-'));
execFileSync(cli, ['campaign', 'mystery-a', '--out', dir], { stdio: ['ignore', 'ignore', 'inherit'] });
const files = readdirSync(dir).filter((f) => f.endsWith('.csv')).sort().map((f) => path.join(dir, f));
const timed = (args) => {
  const t0 = performance.now();
  const json = JSON.parse(execFileSync(cli, ['--json', ...args], { maxBuffer: 1 << 28, stdio: ['ignore', 'pipe', 'inherit'] }).toString());
  return { seconds: (performance.now() - t0) / 1000, json };
};
const d = timed(['diagnose', ...files]);
const [pop, gens] = quick ? [20, 10] : [100, 200];
const o = timed(['optimize', '--pop', String(pop), '--gens', String(gens), '--recheck', '0']);
const short = timed(['optimize', '--pop', '60', '--gens', '60', '--recheck', '0']);
rmSync(dir, { recursive: true, force: true });
process.stderr.write(`native CLI: diagnosis of mystery-a ${d.seconds.toFixed(2)} s; optimisation ${pop}x${gens} ${o.seconds.toFixed(1)} s; 60x60 ${short.seconds.toFixed(2)} s\n`);
process.stdout.write(JSON.stringify({
  diagnosis: { sample: 'mystery-a', tests: files.length, seconds: d.seconds, verdict: d.json.verdict ?? null },
  optimisation: { pop, gens, seconds: o.seconds, objective: o.json.objective ?? o.json.best?.objective ?? null },
  optimisation_short: { pop: 60, gens: 60, seconds: short.seconds, objective: short.json.objective ?? short.json.best?.objective ?? null },
}) + '\n');
