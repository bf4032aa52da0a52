//! A small car optimisation (eqs. 23–24) improves on the initial design, deterministically.
use inerter_lab::car::{CarScenario, SuspensionDesign};
use inerter_lab::optimize::car_problem::{self, CarProblem};
use inerter_lab::optimize::{run_native, Algo, Control, OptimizeSettings, Problem, Progress};

/// A 4-s record on the paper-calibrated road (eq. 25 × 0.1), where the initial design meets
/// both 3σ limits (on the literal eq. 25 road no design meets the tire-load limit).
fn short_scenario() -> CarScenario {
    let mut sc = CarScenario::default();
    sc.duration = 4.0;
    sc.road = inerter_lab::car::audit::paper_calibrated(sc.road);
    sc
}

#[test]
fn initial_design_scores_one_and_bounds_are_eq23() {
    let p = CarProblem::new(&short_scenario()).unwrap();
    let e = p.evaluate(&car_problem::vector(&SuspensionDesign::INITIAL));
    assert!((e.objective - 1.0).abs() < 1e-12, "J(initial) = {}", e.objective);
    assert_eq!(e.constraints.len(), 2);
    assert!(e.feasible(), "initial design within the 3σ limits on this road: {e:?}");
    let b = p.bounds();
    assert_eq!((b[0].lo, b[0].hi, b[1].lo, b[1].hi, b[2].lo, b[2].hi), (1e4, 3e4, 1e4, 3e4, 100.0, 3000.0));
}

#[test]
fn small_car_optimisation_improves_and_is_deterministic() {
    let p = CarProblem::new(&short_scenario()).unwrap();
    for algo in Algo::ALL {
        let js: Vec<f64> = (1..=9)
            .map(|seed| {
                let s = OptimizeSettings { algo, pop: 12, gens: 6, seed, ..Default::default() };
                run_native(&s, &p, false, &mut |_: &Progress| Control::Continue).unwrap().objective
            })
            .collect();
        // 72 evaluations of a stochastic search: nearly every seed improves on the initial
        // design, not necessarily every one (QGA seed 3 reached 1.006, measured 2026-12-19).
        let improved = js.iter().filter(|&&j| j < 1.0).count();
        let mut sorted = js.clone();
        sorted.sort_by(f64::total_cmp);
        assert!(improved >= 8 && sorted[4] < 0.95, "{}: J over seeds 1–9 {js:?}", algo.id());
    }
    for algo in Algo::ALL {
        let s = OptimizeSettings { algo, pop: 12, gens: 6, seed: 3, ..Default::default() };
        let par = run_native(&s, &p, true, &mut |_: &Progress| Control::Continue).unwrap();
        let ser = run_native(&s, &p, false, &mut |_: &Progress| Control::Continue).unwrap();
        assert_eq!(par.best_design, ser.best_design, "{}: serial and parallel differ", algo.id());
        assert_eq!(par.history, ser.history);
        assert!(par.feasible, "{}: best infeasible", algo.id());
        let summary = car_problem::summarize(&p, par.clone(), 2).unwrap();
        assert!((summary.objective - par.objective).abs() < 1e-12);
        let rc = summary.recheck.unwrap();
        assert_eq!(rc.roads.len(), 2);
        assert!(rc.roads.iter().all(|r| r.seed != p.scenario.road.seed && r.objective.is_finite()));
    }
}
