// Runs the library's benchmark workloads in wasm under Node and prints rates, for
// comparison with `inerter-lab bench-suite` (same workloads, see src/benchmarks.rs).
const path = require('node:path');
const lab = require(path.resolve(process.argv[2]));
const fs = require('node:fs');
const native = process.argv[3] ? JSON.parse(fs.readFileSync(process.argv[3], 'utf8')).results : [];
const scale = 1;
const names = lab.benchmark_names();
names.forEach((entry, i) => {
  const [name, unit] = entry.split('|');
  const t0 = performance.now();
  const count = lab.benchmark_workload(i, scale);
  const s = (performance.now() - t0) / 1000;
  const n = native.find((r) => r.name === name);
  const ratio = n ? `  native/wasm ${(n.per_second / (count / s)).toFixed(2)}x` : '';
  console.log(`${name.padEnd(48)} ${(count / s).toExponential(3).padStart(10)}  ${unit}/s  (${count} in ${s.toFixed(3)} s)${ratio}`);
});
