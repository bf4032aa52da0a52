// Runs the library's benchmark workloads in wasm under Node and prints rates, for
// comparison with `inerter-lab bench-suite` (same workloads, see src/benchmarks.rs).
const path = require('node:path');
const lab = require(path.resolve(process.argv[2]));
const scale = Number(process.argv[3] || 1);
const names = lab.benchmark_names();
names.forEach((entry, i) => {
  const [name, unit] = entry.split('|');
  const t0 = performance.now();
  const count = lab.benchmark_workload(i, scale);
  const s = (performance.now() - t0) / 1000;
  console.log(`${name.padEnd(48)} ${(count / s).toExponential(3).padStart(10)}  ${unit}/s  (${count} in ${s.toFixed(3)} s)`);
});
