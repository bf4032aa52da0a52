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
        let k = Kinematics { t, x: 0.01 * t.sin(), v: 0.05 * t.cos(), a: -0.5 * t.sin(), f: 1.0 };
        acc += model.force(&params, &k);
    }
    std::hint::black_box(acc);
    n as f64
}

/// One serial optimiser run on a cheap test function (solver + runner + cache cost per
/// design, no physics): pop 100, 200·scale generations; returns designs asked for.
pub fn bench_optimizer(algo: crate::optimize::Algo, scale: f64) -> f64 {
    use crate::optimize::{functions::TestFunction, Control, OptimizeSettings, Problem, Progress, Serial};
    let f = TestFunction::rastrigin(3);
    let s = OptimizeSettings { algo, gens: (200.0 * scale).ceil() as usize, ..Default::default() };
    let mut runner = s.runner(&f.bounds()).unwrap();
    let r = runner.run(&f, &Serial, &mut |_: &Progress| Control::Continue, &|| 0.0);
    std::hint::black_box(r.objective);
    r.requested as f64
}

/// A serial QGA run on the car problem (eqs. 23–24; pop 20, 10·scale generations, 5-s
/// record): returns the car evaluations actually run (cache misses).
pub fn bench_car_optimization(scale: f64) -> f64 {
    use crate::optimize::{car_problem::CarProblem, Control, OptimizeSettings, Problem, Progress, Serial};
    let mut sc = crate::car::CarScenario::default();
    sc.duration = 5.0;
    let p = CarProblem::new(&sc).unwrap();
    let s = OptimizeSettings { pop: 20, gens: (10.0 * scale).ceil() as usize, ..Default::default() };
    let mut runner = s.runner(&p.bounds()).unwrap();
    let r = runner.run(&p, &Serial, &mut |_: &Progress| Control::Continue, &|| 0.0);
    std::hint::black_box(r.objective);
    r.evaluations as f64
}

/// Full car, nonlinear (paper inerter, stick–slip), initial design, literal road: RK4 steps of
/// 40·scale 25-s evaluations on one road (generated once per call, ≈ 1 % of the time).
pub fn bench_car_steps(scale: f64) -> f64 {
    let sc = crate::car::CarScenario::default();
    let road = crate::car::Road::generate(&sc);
    let n = (40.0 * scale).ceil() as usize;
    let mut steps = 0u64;
    for _ in 0..n {
        let m = crate::car::evaluate(&sc, &road, &crate::car::SuspensionDesign::INITIAL).unwrap();
        std::hint::black_box(m.rms.heave);
        steps += m.steps;
    }
    steps as f64
}

/// One 25-s evaluation of the nonlinear car, road generation included; returns evaluations.
pub fn bench_car_evaluation(scale: f64) -> f64 {
    let n = (20.0 * scale).ceil() as usize;
    for k in 0..n {
        let mut sc = crate::car::CarScenario::default();
        sc.road.seed = k as u64;
        let road = crate::car::Road::generate(&sc);
        let m = crate::car::evaluate(&sc, &road, &crate::car::SuspensionDesign::INITIAL).unwrap();
        std::hint::black_box(m.rms.heave);
    }
    n as f64
}

/// Workload list: (name, unit, function of scale → count).
pub fn workloads() -> Vec<(&'static str, &'static str, fn(f64) -> f64)> {
    vec![
        ("bench simulator, paper protocol", "samples", |s| bench_protocol((5.0 * s).ceil() as usize)),
        ("force model, eq. 14", "evaluations", |s| bench_force_model((5.0e6 * s) as usize)),
        ("full car, nonlinear, RK4 steps", "steps", bench_car_steps),
        ("full car, one 25-s evaluation (road included)", "evaluations", bench_car_evaluation),
        ("QGA ask/tell overhead, Rastrigin 3-D, pop 100", "designs", |s| bench_optimizer(crate::optimize::Algo::Qga, s)),
        ("GA ask/tell overhead, Rastrigin 3-D, pop 100", "designs", |s| bench_optimizer(crate::optimize::Algo::Ga, s)),
        ("DE ask/tell overhead, Rastrigin 3-D, pop 100", "designs", |s| bench_optimizer(crate::optimize::Algo::De, s)),
        ("QGA car optimisation, pop 20, 5-s road, serial", "car evaluations", bench_car_optimization),
        ("diagnosis, 10-test campaign at 1 kHz (~120k samples)", "samples", crate::identify::samples::bench_diagnosis),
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
