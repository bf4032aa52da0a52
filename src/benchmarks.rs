//! Benchmark workloads shared by the native `bench-suite` and the wasm build (run in Node by
//! `./lab bench`), so the two are measured on identical work in one run.
use crate::bench::{self, protocol, Noise};
use crate::effects::Model;
use crate::inerter::Geometry;
use serde::Serialize;

pub mod profile;

#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub name: String,
    pub unit: String,
    pub count: f64,
    pub seconds: f64,
    pub per_second: f64,
    /// A number the workload computed (sum of forces, RMS, objective, …): native and wasm must
    /// agree on it within [`CHECKSUM_TOLERANCE`] (same work, same result).
    pub checksum: f64,
}

/// What one workload returns: how much work it did and a number summarising its result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub count: f64,
    pub checksum: f64,
}

/// Relative tolerance between the native and the wasm checksum of a workload. Both run the
/// same Rust code; they differ only where a libm differs (glibc natively, Rust's libm port in
/// wasm32: sin, cos, exp, ln within 1 ulp), and those last-bit differences stay far below 1e-9
/// after summation over the workload.
pub const CHECKSUM_TOLERANCE: f64 = 1e-9;

/// Whether two checksums agree within [`CHECKSUM_TOLERANCE`] (relative, floor 1e-300).
pub fn checksums_agree(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= CHECKSUM_TOLERANCE * a.abs().max(b.abs()).max(1e-300)
}

/// Seconds since an arbitrary start: `Instant` natively, `performance.now()`-free fallback on
/// wasm (the caller times the whole call from JS there).
pub trait Clock {
    fn now(&self) -> f64;
}

#[cfg(not(target_arch = "wasm32"))]
pub struct NativeClock(std::time::Instant);

#[cfg(not(target_arch = "wasm32"))]
impl NativeClock {
    /// A clock reading 0 now.
    pub fn start() -> Self {
        NativeClock(std::time::Instant::now())
    }
}

#[cfg(not(target_arch = "wasm32"))]
impl Clock for NativeClock {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// Simulates the whole paper protocol `reps` times; returns samples produced.
pub fn bench_protocol(reps: usize) -> Outcome {
    let model = Model::parse("paper").unwrap();
    let params = model.prior(&Geometry::default().derive().unwrap());
    let mut samples = 0usize;
    let mut sum = 0.0;
    for r in 0..reps {
        for p in protocol::paper_protocol() {
            let rec = bench::simulate(&p.test, &model, &params, &Noise { force: 2.0, displacement: 1e-6, seed: r as u64 }).unwrap();
            samples += rec.t.len();
            sum += rec.force.iter().map(|f| f.abs()).sum::<f64>();
        }
    }
    Outcome { count: samples as f64, checksum: sum }
}

/// Evaluates the paper's force law `n` times along tests, as the bench simulator and the fits
/// do (`Model::force_series`, one dynamic call per effect per test); returns n (the sum is
/// kept alive). Per-sample `Model::force` calls (a dynamic call per effect per sample, used
/// only by tests) measured 2.75× slower in Chromium than natively on 2026-12-18.
pub fn bench_force_model(n: usize) -> Outcome {
    let model = Model::parse("paper").unwrap();
    let params = model.prior(&Geometry::default().derive().unwrap());
    // One period of a 1-Hz motion at 1 kHz, tabulated once: sin/cos per evaluation were 44 %
    // of this workload natively (more in wasm32), so it timed libm rather than eq. 14.
    const PERIOD: usize = 1000;
    let t: Vec<f64> = (0..PERIOD).map(|i| i as f64 * 1e-3).collect();
    let sc: Vec<(f64, f64)> = t.iter().map(|&t| crate::numerics::sin_cos(2.0 * std::f64::consts::PI * t)).collect();
    let x: Vec<f64> = sc.iter().map(|p| 0.01 * p.0).collect();
    let v: Vec<f64> = sc.iter().map(|p| 0.05 * p.1).collect();
    let a: Vec<f64> = sc.iter().map(|p| -0.5 * p.0).collect();
    let info = crate::effects::TestInfo { freq: 1.0, before: &[], measured: &[] };
    let mut f = vec![0.0; PERIOD];
    let (mut acc, mut done) = (0.0, 0);
    while done < n {
        let m = (n - done).min(PERIOD);
        model.force_series(&params, &info, &t[..m], &x[..m], &v[..m], &a[..m], &mut f[..m]);
        acc += f[..m].iter().map(|f| f.abs()).sum::<f64>();
        done += m;
    }
    Outcome { count: n as f64, checksum: std::hint::black_box(acc) }
}

/// One serial optimiser run on a cheap test function (solver + runner + cache cost per
/// design, no physics): pop 100, 1000·scale generations; returns designs asked for. (200 gave
/// runs of 4–13 ms, whose fastest-of-3 moved by 1.7× between runs of the same build natively.)
pub fn bench_optimizer(algo: crate::optimize::Algo, scale: f64) -> Outcome {
    use crate::optimize::{functions::TestFunction, Control, OptimizeSettings, Problem, Progress, Serial};
    let f = TestFunction::rastrigin(3);
    let s = OptimizeSettings { algo, gens: (1000.0 * scale).ceil() as usize, ..Default::default() };
    let mut runner = s.runner(&f.bounds()).unwrap();
    let r = runner.run(&f, &Serial, &mut |_: &Progress| Control::Continue, &|| 0.0);
    Outcome { count: r.requested as f64, checksum: std::hint::black_box(r.objective) }
}

/// A serial QGA run on the car problem (eqs. 23–24; pop 20, 10·scale generations, 5-s
/// record): returns the car evaluations actually run (cache misses).
pub fn bench_car_optimization(scale: f64) -> Outcome {
    use crate::optimize::{car_problem::CarProblem, Control, OptimizeSettings, Problem, Progress, Serial};
    let sc = crate::car::CarScenario { duration: 5.0, ..Default::default() };
    let p = CarProblem::new(&sc).unwrap();
    let s = OptimizeSettings { pop: 20, gens: (10.0 * scale).ceil() as usize, ..Default::default() };
    let mut runner = s.runner(&p.bounds()).unwrap();
    let r = runner.run(&p, &Serial, &mut |_: &Progress| Control::Continue, &|| 0.0);
    Outcome { count: r.evaluations as f64, checksum: std::hint::black_box(r.objective) }
}

/// Full car, nonlinear (paper inerter, stick–slip), initial design, literal road: RK4 steps of
/// 40·scale 25-s evaluations on one road (generated once per call, ≈ 1 % of the time).
pub fn bench_car_steps(scale: f64) -> Outcome {
    let sc = crate::car::CarScenario::default();
    let road = crate::car::Road::generate(&sc);
    let n = (40.0 * scale).ceil() as usize;
    let mut steps = 0u64;
    let mut sum = 0.0;
    for _ in 0..n {
        let m = crate::car::evaluate(&sc, &road, &crate::car::SuspensionDesign::INITIAL).unwrap();
        sum += std::hint::black_box(m.rms.heave);
        steps += m.steps;
    }
    Outcome { count: steps as f64, checksum: sum }
}

/// One 25-s evaluation of the nonlinear car, road generation included; returns evaluations.
pub fn bench_car_evaluation(scale: f64) -> Outcome {
    let n = (20.0 * scale).ceil() as usize;
    let mut sum = 0.0;
    for k in 0..n {
        let mut sc = crate::car::CarScenario::default();
        sc.road.seed = k as u64;
        let road = crate::car::Road::generate(&sc);
        let m = crate::car::evaluate(&sc, &road, &crate::car::SuspensionDesign::INITIAL).unwrap();
        sum += std::hint::black_box(m.rms.heave);
    }
    Outcome { count: n as f64, checksum: sum }
}

/// The diagnosis of a synthetic 10-test campaign (Table 1 device with Stribeck friction, the
/// paper protocol at 1 kHz): returns samples diagnosed; checksum = the base fit's RSS.
pub fn bench_diagnosis(scale: f64) -> Outcome {
    use crate::identify::samples::{custom, DISPLACEMENT_NOISE, FORCE_NOISE};
    let reps = scale.ceil().max(1.0) as usize;
    let c =
        custom(Some(crate::effects::stribeck::ID), &[("fs", 650.0), ("vs", 0.004)], 1000.0, 1.85, (FORCE_NOISE, DISPLACEMENT_NOISE), 21);
    let model = Model::parse("paper").expect("paper model");
    let mut sum = 0.0;
    for _ in 0..reps {
        let d = crate::identify::diagnose(&c, &model, None, &mut |_, _| {});
        sum += std::hint::black_box(d.fit.rss);
    }
    Outcome { count: (c.samples() * reps) as f64, checksum: sum }
}

/// One workload: (name, unit, warm-up scale, function of scale → count and checksum).
///
/// The warm-up is run untimed first on every host. In wasm, V8 and SpiderMonkey start each
/// function in a baseline compiler and swap in optimised code only for later calls, so a
/// short workload timed cold measures the baseline code (bench simulator, Node, one run:
/// 1.4 M samples/s cold against 3.8 M with `--no-liftoff`). 0 = none: the diagnosis runs long
/// and calls its hot functions thousands of times, so it tiers up within the timed run.
pub type Workload = (&'static str, &'static str, f64, fn(f64) -> Outcome);

/// Workload list.
pub fn workloads() -> Vec<Workload> {
    vec![
        ("bench simulator, paper protocol", "samples", 0.2, |s| bench_protocol((5.0 * s).ceil() as usize)),
        ("force model, eq. 14", "evaluations", 0.05, |s| bench_force_model((5.0e6 * s) as usize)),
        ("full car, nonlinear, RK4 steps", "steps", 0.05, bench_car_steps),
        ("full car, one 25-s evaluation (road included)", "evaluations", 0.05, bench_car_evaluation),
        ("QGA ask/tell overhead, Rastrigin 3-D, pop 100", "designs", 0.2, |s| bench_optimizer(crate::optimize::Algo::Qga, s)),
        ("GA ask/tell overhead, Rastrigin 3-D, pop 100", "designs", 0.2, |s| bench_optimizer(crate::optimize::Algo::Ga, s)),
        ("DE ask/tell overhead, Rastrigin 3-D, pop 100", "designs", 0.2, |s| bench_optimizer(crate::optimize::Algo::De, s)),
        ("QGA car optimisation, pop 20, 5-s road, serial", "car evaluations", 0.1, bench_car_optimization),
        ("diagnosis, 10-test campaign at 1 kHz (~120k samples)", "samples", 0.0, bench_diagnosis),
    ]
}

/// Timed runs of each workload after its warm-up; the fastest is reported, by every host alike.
/// V8 runs wasm first in its baseline compiler (Liftoff) and swaps in optimised code only when
/// a function is entered again (no on-stack replacement for wasm): in Chromium the simulator's
/// first three runs after the warm-up went 4.8e6, 7.8e6, 7.1e6, then 1.6e7–1.8e7 samples/s.
pub const TIMED_RUNS: usize = 3;
/// Short workloads run until this much time is timed (at most [`MAX_TIMED_RUNS`] runs): the
/// fastest of 3 runs of 20–120 ms moved by up to 1.7× between two `./lab bench` runs on a
/// noisy 2-core VM (2026-12-20).
pub const MIN_TIMED_SECONDS: f64 = 0.5;
pub const MAX_TIMED_RUNS: usize = 30;

/// Whether a workload has been timed enough after `runs` runs taking `total` seconds.
pub fn timed_enough(runs: usize, total: f64) -> bool {
    runs >= MAX_TIMED_RUNS || (runs >= TIMED_RUNS && total >= MIN_TIMED_SECONDS)
}

/// Runs the workloads whose name contains `only` (all for ""), timed by `clock`: the fastest
/// run after the warm-up, of at least [`TIMED_RUNS`] and until [`timed_enough`].
pub fn run_with(clock: &dyn Clock, scale: f64, only: &str) -> Vec<BenchResult> {
    workloads()
        .into_iter()
        .filter(|w| w.0.contains(only))
        .map(|(name, unit, warm, f)| {
            if warm > 0.0 {
                std::hint::black_box(f(warm * scale));
            }
            let (mut seconds, mut out) = (f64::INFINITY, Outcome { count: 0.0, checksum: 0.0 });
            let (mut runs, mut total) = (0, 0.0);
            while !timed_enough(runs, total) {
                let t0 = clock.now();
                out = f(scale);
                let dt = clock.now() - t0;
                seconds = seconds.min(dt);
                (runs, total) = (runs + 1, total + dt);
            }
            let Outcome { count, checksum } = out;
            BenchResult { name: name.into(), unit: unit.into(), count, seconds, per_second: count / seconds.max(1e-12), checksum }
        })
        .collect()
}

#[cfg(not(target_arch = "wasm32"))]
pub fn run_all(scale: f64, only: &str) -> Vec<BenchResult> {
    run_with(&NativeClock::start(), scale, only)
}

#[cfg(test)]
mod timing_tests {
    use super::*;

    #[test]
    fn a_workload_runs_three_times_and_until_half_a_second_is_timed() {
        assert!(!timed_enough(2, 10.0), "a long workload still runs three times");
        assert!(!timed_enough(3, 0.4) && timed_enough(3, 0.5) && timed_enough(12, 0.51));
        assert!(timed_enough(MAX_TIMED_RUNS, 0.0), "a workload that takes no time stops at the cap");
    }
}
