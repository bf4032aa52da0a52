// Merges one `./lab bench` run into one table (default) or one JSON object (--json): native,
// Node and Chromium rates per workload side by side with native/wasm ratios and a check that
// each workload's checksum agrees with native's; the page's diagnosis and optimisation wall
// times against the CLI's; .wasm sizes.
// Usage: node tests/bench/report.mjs DIR [--json]   (DIR holds native.json, node.json,
// browser.json, native-e2e-R.json, browser-page-R.json (R ≥ 2), sizes.json written by ./lab bench)
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';

const dir = process.argv[2];
const read = (f) => (existsSync(path.join(dir, f)) ? JSON.parse(readFileSync(path.join(dir, f), 'utf8')) : null);
const native = read('native.json');
// The same workloads natively on one thread (RAYON_NUM_THREADS=1; only those that use threads).
const native1 = read('native-1thread.json');
const node = read('node.json');
const browser = read('browser.json');
// The page's end-to-end work and the CLI's, in alternating rounds (./lab bench, BENCH_ROUNDS):
// native-e2e-R.json; the page's first round in browser.json, the others in browser-page-R.json.
const rounds = readdirSync(dir).map((f) => Number(/^native-e2e-(\d+)\.json$/.exec(f)?.[1])).filter(Boolean).sort((a, b) => a - b);
const e2eRounds = rounds.map((r) => read(`native-e2e-${r}.json`));
const pageRounds = [browser?.page, ...rounds.slice(1).map((r) => read(`browser-page-${r}.json`)?.page)].filter(Boolean);
const sizes = read('sizes.json');
// Same as benchmarks::CHECKSUM_TOLERANCE (relative).
const TOL = native?.checksum_tolerance ?? 1e-9;
const agree = (a, b) => a === b || Math.abs(a - b) <= TOL * Math.max(Math.abs(a), Math.abs(b), 1e-300);

const find = (set, name) => set?.results?.find((r) => r.name === name) ?? null;
const workloads = (native?.results ?? []).map((n) => {
  const w = find(node, n.name);
  const c = find(browser?.chromium, n.name);
  const side = (r) => (r ? { per_second: r.per_second, seconds: r.seconds, count: r.count, checksum: r.checksum,
    ratio: n.per_second / r.per_second, checksum_agrees: agree(n.checksum, r.checksum) } : null);
  const one = find(native1, n.name);
  return { name: n.name, unit: n.unit, native: { per_second: n.per_second, seconds: n.seconds, count: n.count, checksum: n.checksum },
    node: side(w), chromium: side(c),
    ...(one ? { native_one_thread: { per_second: one.per_second, seconds: one.seconds, checksum_agrees: agree(n.checksum, one.checksum),
      ratio_node: w ? one.per_second / w.per_second : null, ratio_chromium: c ? one.per_second / c.per_second : null } } : {}) };
});
// Each side's fastest round, and every round's time.
const fastest = (rounds, what) => rounds.map((r) => r[what]).filter(Boolean).reduce((b, x) => (!b || x.seconds < b.seconds ? x : b), null);
const wall = (what) => {
  const p = fastest(pageRounds, what);
  const n = fastest(e2eRounds, what);
  return p || n ? { page_s: p?.seconds ?? null, native_s: n?.seconds ?? null, ratio: p && n ? p.seconds / n.seconds : null,
    page_rounds_s: pageRounds.map((r) => r[what]?.seconds ?? null), native_rounds_s: e2eRounds.map((r) => r[what]?.seconds ?? null),
    ...(what === 'optimisation' ? { pop: n?.pop ?? p?.pop, gens: n?.gens ?? p?.gens, page_workers: p?.workers ?? null } : { sample: 'mystery-a' }) } : null;
};
const mismatches = workloads.flatMap((w) => ['node', 'chromium'].filter((h) => w[h] && !w[h].checksum_agrees).map((h) => `${w.name} (${h})`));
const out = {
  checksum_tolerance: TOL,
  workloads,
  page: { diagnosis: wall('diagnosis'), optimisation: wall('optimisation') },
  first_b: browser?.first_b ?? null,
  wasm: sizes,
  checksum_mismatches: mismatches,
};
if (process.argv.includes('--json')) {
  process.stdout.write(JSON.stringify(out, null, 1) + '\n');
} else {
  const e = (x) => (x == null ? '—' : x.toExponential(2));
  const r = (x) => (x == null ? '—' : `${x.toFixed(2)}x`);
  const ok = (s) => (s == null ? '' : s.checksum_agrees ? '' : ' ≠');
  console.log('\n== inerter-lab bench: one run, rates in units/s; ratio = native rate / wasm rate ==');
  console.log(`${'workload'.padEnd(54)} ${'native'.padStart(9)} ${'node'.padStart(9)} ${'chromium'.padStart(9)} ${'n/node'.padStart(7)} ${'n/chr'.padStart(7)}`);
  for (const w of workloads) {
    console.log(`${w.name.padEnd(54)} ${e(w.native.per_second).padStart(9)} ${e(w.node?.per_second).padStart(9)} ${e(w.chromium?.per_second).padStart(9)} ${(r(w.node?.ratio) + ok(w.node)).padStart(7)} ${(r(w.chromium?.ratio) + ok(w.chromium)).padStart(7)}`);
    const o = w.native_one_thread;
    if (o) console.log(`${'  the same, native on one thread'.padEnd(54)} ${e(o.per_second).padStart(9)} ${''.padStart(9)} ${''.padStart(9)} ${(r(o.ratio_node) + (o.checksum_agrees ? '' : ' ≠')).padStart(7)} ${r(o.ratio_chromium).padStart(7)}`);
  }
  for (const [k, v] of Object.entries(out.page)) {
    const list = (xs) => xs.map((x) => x?.toFixed(2) ?? '—').join(', ');
    if (v) console.log(`${('page ' + k + (k === 'optimisation' ? ` ${v.pop}x${v.gens}` : ' of mystery-a') + ' (wall, s)').padEnd(54)} ${(v.native_s?.toFixed(2) ?? '—').padStart(9)} ${''.padStart(9)} ${(v.page_s?.toFixed(2) ?? '—').padStart(9)} ${''.padStart(7)} ${r(v.ratio).padStart(7)}  (page/native, fastest of rounds: CLI ${list(v.native_rounds_s)}; page ${list(v.page_rounds_s)})`);
  }
  if (sizes) console.log(`dist .wasm: ${sizes.raw_bytes} bytes, ${sizes.gzip_bytes} gzipped (wasm-opt -O${sizes.wasm_opt})`);
  console.log(mismatches.length ? `CHECKSUMS DIFFER from native beyond ${TOL} (relative): ${mismatches.join('; ')}` : `checksums: every wasm result agrees with native within ${TOL} (relative)`);
}
process.exit(mismatches.length ? 1 : 0);
