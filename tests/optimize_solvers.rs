//! The three solvers on standard test functions, the cache, determinism, serial == parallel.
use inerter_lab::optimize::functions::{Counting, TestFunction};
use inerter_lab::optimize::{run_native, Algo, Control, OptResult, OptimizeSettings, Problem, Progress};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

fn settings(algo: Algo, pop: usize, gens: usize, seed: u64) -> OptimizeSettings {
    OptimizeSettings { algo, pop, gens, seed, ..Default::default() }
}

fn run(problem: &dyn Problem, s: &OptimizeSettings, parallel: bool) -> OptResult {
    run_native(s, problem, parallel, &mut |_: &Progress| Control::Continue).unwrap()
}

/// Best feasible objective of `budget` designs drawn uniformly in the bounds: what blind
/// sampling finds with the solvers' budget.
fn random_search(f: &TestFunction, budget: usize, seed: u64) -> f64 {
    let mut rng = StdRng::seed_from_u64(seed);
    let bounds = f.bounds();
    (0..budget)
        .map(|_| bounds.iter().map(|b| rng.random_range(b.lo..b.hi)).collect::<Vec<f64>>())
        .map(|x| f.evaluate(&x))
        .filter(|e| e.feasible())
        .map(|e| e.objective)
        .fold(f64::INFINITY, f64::min)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Value of 2-D Rastrigin's best local minimum that is not the global one, near (1, 0):
/// f = x² + 10(1 − cos 2πx) minimised by golden section on [0.5, 1.5] (≈ 0.995).
fn rastrigin_second_minimum() -> f64 {
    let f = |x: f64| x * x + 10.0 * (1.0 - (2.0 * std::f64::consts::PI * x).cos());
    let (mut a, mut b) = (0.5, 1.5);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..100 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) < f(d) {
            b = d
        } else {
            a = c
        }
    }
    f(0.5 * (a + b))
}

/// At the paper's size (100 × 200 = 20 000 evaluations), for seeds 1–3 (all must pass), the
/// properties that matter, each with where its bound comes from:
/// - every best design is feasible and none is below the known optimum (by more than 1e-9,
///   far above the rounding of f ≈ 1);
/// - DE, continuous and without a bit grid, converges to rounding: gap < 1e-9;
/// - on Rastrigin every solver ends in the global basin: below the best other local minimum;
/// - GA and QGA beat blind sampling with the same budget (median gap over the seeds below
///   uniform random search's). No tighter bound follows from the QGA's settings: its 16-bit
///   grid allows gaps from ~1e-9 (constrained) to 2.4e-6 (Rastrigin, whose optimum lies half a
///   grid step of 1.6e-4 from the nearest point: (1 + 20π²)·2·(7.8e-5)²; the QGA reaches that
///   floor on all three seeds, and may not go below it), but with Δθ = 0.01π a qubit reaches
///   a basis state in 25 rotations, after which the population stops exploring, so where it
///   stalls depends on the search. On the constrained case it stalls at 1e-9…8e-3
///   (seeds 1–3), only about four times better than random search (~1e-2): a finding about
///   the QGA, printed with the table below, not hidden by a tolerance.
#[test]
fn solvers_find_known_optima() {
    let budget = (100, 200);
    let cases = [
        TestFunction::sphere(3),
        TestFunction::rosenbrock(2),
        TestFunction::rastrigin(2),
        TestFunction::branin(),
        TestFunction::constrained(),
    ];
    let second = rastrigin_second_minimum();
    // The QGA's 16-bit grid on Rastrigin's box: the optimum 0 lies half a step from the
    // nearest grid value in each coordinate.
    let half_step = 0.5 * 10.24 / (65535.0);
    let rastrigin_grid_floor = 2.0 * (half_step * half_step + 10.0 * (1.0 - (2.0 * std::f64::consts::PI * half_step).cos()));
    assert!((second - 0.995).abs() < 1e-3, "{second}");
    let mut report = String::new();
    let mut failures = Vec::new();
    for f in &cases {
        let blind = median((1..=3).map(|seed| random_search(f, budget.0 * budget.1, seed) - f.optimum).collect());
        report.push_str(&format!("{:12} random search: median gap {blind:.1e}\n", f.name));
        for algo in Algo::ALL {
            let mut gaps = Vec::new();
            for seed in 1..=3 {
                let r = run(f, &settings(algo, budget.0, budget.1, seed), false);
                let gap = r.objective - f.optimum;
                report.push_str(&format!(
                    "{:12} {:4} seed {seed}: f = {:.3e} (gap {:.1e}, dist {:.1e}), feasible {}, {} evals, {} hits\n",
                    f.name,
                    algo.id(),
                    r.objective,
                    gap,
                    f.distance_to_argmin(&r.best_design),
                    r.feasible,
                    r.evaluations,
                    r.cache_hits
                ));
                let mut fail = |why: String| failures.push(format!("{} {} seed {seed}: {why}", f.name, algo.id()));
                if !r.feasible {
                    fail("infeasible".into());
                }
                if gap < -1e-9 {
                    fail(format!("below the known optimum by {gap:.1e}"));
                }
                if algo == Algo::De && gap >= 1e-9 {
                    fail(format!("DE gap {gap:.1e} not at rounding"));
                }
                if f.name == "rastrigin" && gap >= second {
                    fail(format!("gap {gap:.3} ends in a local minimum"));
                }
                if f.name == "rastrigin" && algo == Algo::Qga && gap < rastrigin_grid_floor * (1.0 - 1e-9) {
                    fail(format!("gap {gap:.4e} below its own grid's floor {rastrigin_grid_floor:.4e}"));
                }
                gaps.push(gap);
            }
            let m = median(gaps);
            if algo != Algo::De && m >= blind {
                failures.push(format!("{} {}: median gap {m:.1e} not below random search's {blind:.1e}", f.name, algo.id()));
            }
        }
    }
    println!("{report}");
    assert!(failures.is_empty(), "{failures:?}\n{report}");
}

fn same(a: &OptResult, b: &OptResult) {
    assert_eq!(a.best_design, b.best_design);
    assert_eq!(a.objective, b.objective);
    assert_eq!(a.history, b.history);
    assert_eq!(a.mean_history, b.mean_history);
}

/// A seed fixes the run; threads, the cache and the step API do not change it.
#[test]
fn deterministic_serial_parallel_cached() {
    let f = TestFunction::rastrigin(3);
    for algo in Algo::ALL {
        let s = settings(algo, 40, 60, 7);
        let a = run(&f, &s, false);
        let b = run(&f, &s, false);
        let c = run(&f, &s, true);
        same(&a, &b);
        same(&a, &c);
        assert_eq!(a.evaluations, c.evaluations);
        let nc = run(&f, &OptimizeSettings { cache: false, ..s.clone() }, true);
        same(&a, &nc);
        assert_eq!(nc.evaluations, 40 * 60);
        assert_eq!(nc.cache_hits, 0);
        assert_eq!(a.evaluations + a.cache_hits, 40 * 60);
        assert_eq!(a.requested, 40 * 60);
        let other = run(&f, &settings(algo, 40, 60, 8), false);
        assert_ne!(a.history, other.history, "{} ignores its seed", algo.id());

        // Step API, as a Web Worker pool drives it: ask, evaluate elsewhere, tell.
        let mut r = s.runner(&f.bounds()).unwrap();
        let mut gens = 0;
        while let Some(xs) = r.ask() {
            assert_eq!(r.ask().unwrap(), xs, "asking twice returns the same designs");
            let evals: Vec<_> = xs.iter().map(|x| f.evaluate(x)).collect();
            let p = r.tell(evals, 0.0).unwrap();
            gens += 1;
            assert_eq!(p.generation, gens);
        }
        same(&a, &r.result());
    }
}

/// The cache answers repeats: the problem sees exactly `evaluations` calls, and the QGA
/// repeats many designs as it converges.
#[test]
fn cache_counts() {
    let f = Counting::new(TestFunction::branin());
    let r = run(&f, &settings(Algo::Qga, 100, 200, 1), true);
    assert_eq!(f.count(), r.evaluations);
    assert_eq!(r.evaluations + r.cache_hits, 100 * 200);
    assert!(r.cache_hits > 2000, "QGA repeats: {} hits", r.cache_hits);
}

#[test]
fn tell_checks_lengths_and_cancel_stops() {
    let f = TestFunction::sphere(2);
    let mut r = settings(Algo::De, 10, 5, 1).runner(&f.bounds()).unwrap();
    let xs = r.ask().unwrap();
    assert!(r.tell(vec![], 0.0).is_err());
    assert!(r.tell(xs.iter().map(|x| f.evaluate(x)).collect(), 0.0).is_ok());
    assert!(r.tell(vec![], 0.0).is_err(), "tell without ask");

    let mut seen = Vec::new();
    let res = run_native(&settings(Algo::Qga, 20, 100, 1), &f, false, &mut |p: &Progress| {
        seen.push(p.clone());
        if p.generation == 7 {
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .unwrap();
    assert!(res.cancelled);
    assert_eq!(res.generations, 7);
    assert_eq!(res.history.len(), 7);
    assert_eq!(seen.len(), 7);
    assert!(seen.windows(2).all(|w| w[1].best_objective <= w[0].best_objective && w[1].evaluations >= w[0].evaluations));
    assert_eq!(seen[6].generations, 100);
}

#[test]
fn bad_settings_are_input_errors() {
    let f = TestFunction::sphere(2);
    assert!(settings(Algo::De, 3, 10, 1).runner(&f.bounds()).is_err());
    assert!(settings(Algo::Qga, 10, 0, 1).runner(&f.bounds()).is_err());
    let mut s = settings(Algo::Qga, 10, 10, 1);
    s.qga.bits = 0;
    assert!(s.runner(&f.bounds()).is_err());
    assert!("pso".parse::<Algo>().is_err());
    assert_eq!("QGA".parse::<Algo>().unwrap(), Algo::Qga);
}

/// Settings, progress and results cross the worker boundary as JSON.
#[test]
fn serde_round_trip() {
    let s = OptimizeSettings::default();
    let back: OptimizeSettings = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
    assert_eq!(s, back);
    let partial: OptimizeSettings = serde_json::from_str(r#"{"algo":"de","pop":30}"#).unwrap();
    assert_eq!((partial.algo, partial.pop, partial.gens), (Algo::De, 30, 200));
    let r = run(&TestFunction::sphere(2), &settings(Algo::Ga, 10, 5, 1), false);
    let back: OptResult = serde_json::from_str(&serde_json::to_string(&r).unwrap()).unwrap();
    assert_eq!(r, back);
}
