// Runs the library's benchmark workloads in wasm under Node (same workloads as
// `inerter-lab bench-suite`, see src/benchmarks.rs), loading the very module the page ships
// (DIST/inerter-lab_bg.wasm through its web glue), and writes one JSON object on stdout:
// { target: "node", results: [{ name, unit, count, seconds, per_second, checksum }] }.
// Usage: node tests/bench/node-bench.mjs DIST [SCALE] [NAME-REGEX]  (the last: only those workloads)
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const dist = path.resolve(process.argv[2] || 'dist');
const scale = Number(process.argv[3] || 1);
const only = process.argv[4] || '';
// BENCH_COLD=1: no warm-up (to measure what the baseline compilers cost).
const noWarm = process.env.BENCH_COLD === '1';
const lab = await import(pathToFileURL(path.join(dist, 'inerter-lab.js')).href);
await lab.default({ module_or_path: readFileSync(path.join(dist, 'inerter-lab_bg.wasm')) });
const results = lab.benchmark_names().map((entry, i) => [entry, i]).filter(([e]) => new RegExp(only).test(e)).map(([entry, i]) => {
  const [name, unit, warm] = entry.split('|');
  if (Number(warm) > 0 && !noWarm) lab.benchmark_run(i, Number(warm) * scale); // untimed warm-up (src/benchmarks.rs)
  // The fastest timed run, runs counted as natively (benchmarks::timed_enough).
  let seconds = Infinity, count = 0, checksum = 0;
  for (let runs = 0, total = 0; !lab.benchmark_timed_enough(runs, total); runs++) {
    const t0 = performance.now();
    [count, checksum] = lab.benchmark_run(i, scale);
    const dt = (performance.now() - t0) / 1000;
    seconds = Math.min(seconds, dt);
    total += dt;
  }
  process.stderr.write(`node: ${name.padEnd(54)} ${(count / seconds).toExponential(3)} ${unit}/s (${seconds.toFixed(3)} s)\n`);
  return { name, unit, count, seconds, per_second: count / seconds, checksum };
});
process.stdout.write(JSON.stringify({ target: 'node', results }) + '\n');
