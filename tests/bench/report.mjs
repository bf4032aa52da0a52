// Merges one `./lab bench` run into one table (default) or one JSON object (--json): native,
// Node and Chromium rates per workload side by side with native/wasm ratios and a check that
// each workload's checksum agrees with native's; the page's diagnosis and optimisation wall
// times against the CLI's; .wasm sizes.
// Usage: node tests/bench/report.mjs DIR [--json]   (DIR holds, for each round R written by
// ./lab bench: native-R.json, native-1thread-R.json, node-R.json, native-e2e-R.json,
// browser-R.json (first b in round 1 only); and sizes.json)
// Per workload and host, and for the end-to-end work per side, the fastest round is reported,
// every round's figure beside it.
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';

const dir = process.argv[2];
const read = (f) => (existsSync(path.join(dir, f)) ? JSON.parse(readFileSync(path.join(dir, f), 'utf8')) : null);
const rounds = readdirSync(dir).map((f) => Number(/^native-(\d+)\.json$/.exec(f)?.[1])).filter(Boolean).sort((a, b) => a - b);
const each = (name) => rounds.map((r) => read(`${name}-${r}.json`)).filter(Boolean);
// One result set of the fastest round per workload; `rounds_per_second` lists every round's
// rate and `checksums` every round's checksum.
const merge = (all) => {
  const sets = all.filter(Boolean);
  const byName = new Map();
  for (const set of sets) {
    for (const r of set?.results ?? []) {
      const m = byName.get(r.name);
      const all = { rounds_per_second: [...(m?.rounds_per_second ?? []), r.per_second], checksums: [...(m?.checksums ?? []), r.checksum] };
      byName.set(r.name, { ...(!m || r.per_second > m.per_second ? r : m), ...all });
    }
  }
  return sets.length ? { checksum_tolerance: sets[0].checksum_tolerance, results: [...byName.values()] } : null;
};
const native = merge(each('native'));
// The same workloads natively on one thread (RAYON_NUM_THREADS=1; only those that use threads).
const native1 = merge(each('native-1thread'));
const node = merge(each('node'));
const browsers = each('browser');
const browser = { first_b: browsers[0]?.first_b ?? null, chromium: merge(browsers.map((b) => b.chromium)) };
// The page's end-to-end work and the CLI's, one of each per round.
const e2eRounds = each('native-e2e');
const pageRounds = browsers.map((b) => b.page).filter(Boolean);
const sizes = read('sizes.json');
// Where a diagnosis spends its time (benchmarks::profile, one run): natively on one thread
// (profile-native.json) and on Chromium's page thread (round 1's browser file).
const profileNative = read('profile-native.json');
const profileChromium = browsers.map((b) => b.chromium?.profile).find(Boolean) ?? null;
// Same as benchmarks::CHECKSUM_TOLERANCE (relative).
const TOL = native?.checksum_tolerance ?? 1e-9;
const agree = (a, b) => a === b || Math.abs(a - b) <= TOL * Math.max(Math.abs(a), Math.abs(b), 1e-300);

const find = (set, name) => set?.results?.find((r) => r.name === name) ?? null;
const workloads = (native?.results ?? []).map((n) => {
  const w = find(node, n.name);
  const c = find(browser?.chromium, n.name);
  const agreeAll = (r) => r.checksums.every((x) => n.checksums.every((y) => agree(x, y)));
  const side = (r) => (r ? { per_second: r.per_second, seconds: r.seconds, count: r.count, checksum: r.checksum,
    rounds_per_second: r.rounds_per_second, ratio: n.per_second / r.per_second, checksum_agrees: agreeAll(r) } : null);
  const one = find(native1, n.name);
  return { name: n.name, unit: n.unit, native: { per_second: n.per_second, seconds: n.seconds, count: n.count, checksum: n.checksum,
    rounds_per_second: n.rounds_per_second }, node: side(w), chromium: side(c),
    ...(one ? { native_one_thread: { per_second: one.per_second, seconds: one.seconds, rounds_per_second: one.rounds_per_second, checksum_agrees: agreeAll(one),
      ratio_node: w ? one.per_second / w.per_second : null, ratio_chromium: c ? one.per_second / c.per_second : null } } : {}) };
});
// Each side's fastest round, and every round's time.
const fastest = (rounds, what) => rounds.map((r) => r[what]).filter(Boolean).reduce((b, x) => (!b || x.seconds < b.seconds ? x : b), null);
const firefoxRounds = browsers.map((b) => b.firefox_page).filter(Boolean);
const wall = (what, rounds = pageRounds) => {
  const p = fastest(rounds, what);
  const n = fastest(e2eRounds, what);
  return p || n ? { page_s: p?.seconds ?? null, native_s: n?.seconds ?? null, ratio: p && n ? p.seconds / n.seconds : null,
    page_rounds_s: rounds.map((r) => r[what]?.seconds ?? null), native_rounds_s: e2eRounds.map((r) => r[what]?.seconds ?? null),
    ...(what.startsWith('optimisation') ? { pop: n?.pop ?? p?.pop, gens: n?.gens ?? p?.gens, page_workers: p?.workers ?? null } : { sample: 'mystery-a' }) } : null;
};
const mismatches = workloads.flatMap((w) => ['node', 'chromium'].filter((h) => w[h] && !w[h].checksum_agrees).map((h) => `${w.name} (${h})`));
const out = {
  checksum_tolerance: TOL,
  workloads,
  page: { diagnosis: wall('diagnosis'), optimisation: wall('optimisation'), optimisation_short: wall('optimisation_short') },
  firefox_page: firefoxRounds.length ? { diagnosis: wall('diagnosis', firefoxRounds), optimisation_short: wall('optimisation_short', firefoxRounds) } : null,
  first_b: browser?.first_b ?? null,
  wasm: sizes,
  profile: profileNative || profileChromium ? { native: profileNative?.profiles ?? null, chromium: profileChromium } : null,
  checksum_mismatches: mismatches,
};
if (process.argv.includes('--json')) {
  process.stdout.write(JSON.stringify(out, null, 1) + '\n');
} else {
  const e = (x) => (x == null ? '—' : x.toExponential(2));
  const r = (x) => (x == null ? '—' : `${x.toFixed(2)}x`);
  const ok = (s) => (s == null ? '' : s.checksum_agrees ? '' : ' ≠');
  console.log(`\n== inerter-lab bench: one run of ${rounds.length} round(s), each host's fastest round; rates in units/s; ratio = native rate / wasm rate ==`);
  console.log(`${'workload'.padEnd(54)} ${'native'.padStart(9)} ${'node'.padStart(9)} ${'chromium'.padStart(9)} ${'n/node'.padStart(7)} ${'n/chr'.padStart(7)}`);
  for (const w of workloads) {
    console.log(`${w.name.padEnd(54)} ${e(w.native.per_second).padStart(9)} ${e(w.node?.per_second).padStart(9)} ${e(w.chromium?.per_second).padStart(9)} ${(r(w.node?.ratio) + ok(w.node)).padStart(7)} ${(r(w.chromium?.ratio) + ok(w.chromium)).padStart(7)}`);
    const o = w.native_one_thread;
    if (o) console.log(`${'  the same, native on one thread'.padEnd(54)} ${e(o.per_second).padStart(9)} ${''.padStart(9)} ${''.padStart(9)} ${(r(o.ratio_node) + (o.checksum_agrees ? '' : ' ≠')).padStart(7)} ${r(o.ratio_chromium).padStart(7)}`);
  }
  for (const [k, v] of [...Object.entries(out.page), ...Object.entries(out.firefox_page ?? {}).map(([k, v]) => [`${k} (Firefox)`, v])]) {
    const list = (xs) => xs.map((x) => x?.toFixed(2) ?? '—').join(', ');
    if (v) console.log(`${('page ' + k + (k.startsWith('optimisation') ? ` ${v.pop}x${v.gens}` : ' of mystery-a') + ' (wall, s)').padEnd(54)} ${(v.native_s?.toFixed(2) ?? '—').padStart(9)} ${''.padStart(9)} ${(v.page_s?.toFixed(2) ?? '—').padStart(9)} ${''.padStart(7)} ${r(v.ratio).padStart(7)}  (page/native, fastest of rounds: CLI ${list(v.native_rounds_s)}; page ${list(v.page_rounds_s)})`);
  }
  if (out.profile) {
    console.log('\n== where a diagnosis spends its time (paper model, one thread, one run; s) ==');
    const kinds = (p) => p.by_kind.slice(0, 5).map((k) => `${k.stage} ${k.seconds.toFixed(2)}`).join('; ');
    for (const p of out.profile.native ?? []) console.log(`native   ${p.campaign.slice(-24).padEnd(24)} ${p.total_s.toFixed(2).padStart(7)}  ${kinds(p)}; slowest candidates ${p.candidates.slice(0, 2).map((c) => `${c.stage} ${c.seconds.toFixed(2)}`).join(', ')}`);
    const c = out.profile.chromium;
    if (c) console.log(`chromium ${c.campaign.padEnd(24)} ${c.total_s.toFixed(2).padStart(7)}  ${kinds(c)}`);
  }
  if (sizes) console.log(`dist .wasm: ${sizes.raw_bytes} bytes, ${sizes.gzip_bytes} gzipped (wasm-opt -O${sizes.wasm_opt})`);
  console.log(mismatches.length ? `CHECKSUMS DIFFER from native beyond ${TOL} (relative): ${mismatches.join('; ')}` : `checksums: every wasm result agrees with native within ${TOL} (relative)`);
}
process.exit(mismatches.length ? 1 : 0);
