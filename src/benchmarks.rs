//! Benchmark workloads shared by the native `bench-suite` and the wasm build (run in Node by
//! `./lab bench`), so the two are measured on identical work in one run.
use crate::bench::{self, protocol, Noise};
use crate::effects::{Kinematics, Model};
use crate::inerter::Geometry;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub name: String,
    pub unit: String,
    pub count: f64,
    pub seconds: f64,
    pub per_second: f64,
}

/// Seconds since an arbitrary start: `Instant` natively, `performance.now()`-free fallback on
/// wasm (the caller times the whole call from JS there).
pub trait Clock {
    fn now(&self) -> f64;
}

#[cfg(not(target_arch = "wasm32"))]
pub struct NativeClock(std::time::Instant);

#[cfg(not(target_arch = "wasm32"))]
impl Clock for NativeClock {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// Simulates the whole paper protocol `reps` times; returns samples produced.
pub fn bench_protocol(reps: usize) -> f64 {
    let model = Model::parse("paper").unwrap();
    let params = model.prior(&Geometry::default().derive().unwrap());
    let mut samples = 0usize;
    for r in 0..reps {
        for p in protocol::paper_protocol() {
            let rec = bench::simulate(&p.test, &model, &params, &Noise { force: 2.0, displacement: 1e-6, seed: r as u64 }).unwrap();
            samples += rec.t.len();
        }
    }
    samples as f64
}

/// Evaluates the paper's force law `n` times; returns n (the sum is kept alive).
pub fn bench_force_model(n: usize) -> f64 {
    let model = Model::parse("paper").unwrap();
    let params = model.prior(&Geometry::default().derive().unwrap());
    let mut acc = 0.0;
    for i in 0..n {
        let t = i as f64 * 1e-3;
        let k = Kinematics { t, x: 0.01 * t.sin(), v: 0.05 * t.cos(), a: -0.5 * t.sin() };
        acc += model.force(&params, &k);
    }
    std::hint::black_box(acc);
    n as f64
}

/// Workload list: (name, unit, function of scale → count).
pub fn workloads() -> Vec<(&'static str, &'static str, fn(f64) -> f64)> {
    vec![
        ("bench simulator, paper protocol", "samples", |s| bench_protocol((5.0 * s).ceil() as usize)),
        ("force model, eq. 14", "evaluations", |s| bench_force_model((5.0e6 * s) as usize)),
    ]
}

pub fn run_with(clock: &dyn Clock, scale: f64) -> Vec<BenchResult> {
    workloads()
        .into_iter()
        .map(|(name, unit, f)| {
            let t0 = clock.now();
            let count = f(scale);
            let seconds = clock.now() - t0;
            BenchResult { name: name.into(), unit: unit.into(), count, seconds, per_second: count / seconds.max(1e-12) }
        })
        .collect()
}

#[cfg(not(target_arch = "wasm32"))]
pub fn run_all(scale: f64) -> Vec<BenchResult> {
    run_with(&NativeClock(std::time::Instant::now()), scale)
}
