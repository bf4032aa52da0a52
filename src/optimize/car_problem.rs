//! The paper's optimisation problem (Section 4): k1, k2, c of the full car (eqs. 15–20) with
//! the nonlinear fluid inerter, on one random road (eq. 25).
//!
//! - Variables and bounds, eq. 23: k1, k2 ∈ [10, 30] kN/m, c ∈ [100, 3000] N·s/m.
//! - Objective, eq. 24: J = (A/A0 + B/B0 + C/C0)/3, A, B, C the RMS body heave, pitch and roll
//!   accelerations; A0, B0, C0 those of the `nonlinear` initial design (k1 = 23.8 kN/m,
//!   k2 = 8.9 kN/m, c = 887 N·s/m) on the same road (common random numbers), so J = 1 is "no
//!   better than the initial design". The paper's weights are 0.33 each; 1/3 makes J(initial) = 1.
//! - Constraints, the two 3σ limits of Section 4, as g ≤ 0 scaled by the limit:
//!   g1 = 3σ_deflection / 0.08 m − 1, g2 = 3σ_tire load / 2500 N − 1 (worst corner each),
//!   enforced by Deb's feasibility rules (see [`super`]) — no penalty weight.
//! - A design whose simulation fails counts as a failed evaluation (loses to every other).
//!
//! A design tuned to one road can exploit that road: [`recheck`] re-evaluates it against the
//! initial design on fresh road seeds.
use super::{Bound, Evaluation, OptResult, Problem};
use crate::car::{self, CarError, CarMetrics, CarScenario, Limits, Road, SuspensionDesign};
use serde::{Deserialize, Serialize};

/// Eq. 23, in the order of the design vector (k1, k2, c).
pub fn bounds() -> Vec<Bound> {
    vec![Bound::new("k1", 10_000.0, 30_000.0), Bound::new("k2", 10_000.0, 30_000.0), Bound::new("c", 100.0, 3_000.0)]
}

pub fn design(x: &[f64]) -> SuspensionDesign {
    SuspensionDesign { k1: x[0], k2: x[1], c: x[2] }
}

pub fn vector(d: &SuspensionDesign) -> Vec<f64> {
    vec![d.k1, d.k2, d.c]
}

/// Eq. 24 against a baseline's RMS values.
pub fn objective(m: &CarMetrics, base: &CarMetrics) -> f64 {
    (m.rms.heave / base.rms.heave + m.rms.pitch / base.rms.pitch + m.rms.roll / base.rms.roll) / 3.0
}

/// g1, g2 ≤ 0 when the 3σ limits hold (the scenario's [`Limits`]: 0.08 m and 2500 N by default).
pub fn constraints(m: &CarMetrics, limits: &Limits) -> Vec<f64> {
    vec![m.deflection_3sigma / limits.deflection - 1.0, m.tire_load_3sigma / limits.tire_load - 1.0]
}

/// The optimisation problem on one road.
pub struct CarProblem {
    pub scenario: CarScenario,
    pub road: Road,
    /// The initial design on this road: A0, B0, C0.
    pub baseline: CarMetrics,
}

impl CarProblem {
    /// Generates the scenario's road once and evaluates the initial design on it.
    pub fn new(scenario: &CarScenario) -> Result<Self, CarError> {
        scenario.validate()?;
        let road = Road::generate(scenario);
        let baseline = car::evaluate(scenario, &road, &SuspensionDesign::INITIAL)?;
        Ok(Self { scenario: scenario.clone(), road, baseline })
    }

    pub fn metrics(&self, d: &SuspensionDesign) -> Result<CarMetrics, CarError> {
        car::evaluate(&self.scenario, &self.road, d)
    }

    fn to_evaluation(&self, m: Result<CarMetrics, CarError>) -> Evaluation {
        match m {
            Ok(m) => Evaluation::new(objective(&m, &self.baseline), constraints(&m, &self.scenario.limits)),
            Err(_) => Evaluation::failed(),
        }
    }
}

impl Problem for CarProblem {
    fn bounds(&self) -> Vec<Bound> {
        bounds()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation {
        self.to_evaluation(self.metrics(&design(x)))
    }
}

/// One fresh road of a [`recheck`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RecheckRoad {
    pub seed: u64,
    /// J of the design against the initial design on this road.
    pub objective: f64,
    /// A/A0, B/B0, C/C0.
    pub heave_ratio: f64,
    pub pitch_ratio: f64,
    pub roll_ratio: f64,
    pub constraints_ok: bool,
}

/// A design re-evaluated on fresh roads: does the improvement hold?
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Recheck {
    pub roads: Vec<RecheckRoad>,
    pub mean_objective: f64,
    /// Sample standard deviation over the roads (0 for one road).
    pub sd_objective: f64,
    pub worst_objective: f64,
    /// Roads on which J < 1 (better than the initial design).
    pub improved_on: usize,
    pub all_feasible: bool,
}

/// Fresh road seeds for a scenario seed: `seed + 1000 + i`, never the optimisation road.
pub fn fresh_seeds(seed: u64, n: usize) -> Vec<u64> {
    (0..n as u64).map(|i| seed.wrapping_add(1000 + i)).collect()
}

/// Re-evaluates `d` against the initial design on the scenario with each seed in `seeds`.
pub fn recheck(scenario: &CarScenario, d: &SuspensionDesign, seeds: &[u64]) -> Result<Recheck, CarError> {
    let one = |seed: u64| -> Result<RecheckRoad, CarError> {
        let mut sc = scenario.clone();
        sc.road.seed = seed;
        let p = CarProblem::new(&sc)?;
        let m = p.metrics(d)?;
        Ok(RecheckRoad {
            seed,
            objective: objective(&m, &p.baseline),
            heave_ratio: m.rms.heave / p.baseline.rms.heave,
            pitch_ratio: m.rms.pitch / p.baseline.rms.pitch,
            roll_ratio: m.rms.roll / p.baseline.rms.roll,
            constraints_ok: constraints(&m, &sc.limits).iter().all(|g| *g <= 0.0),
        })
    };
    #[cfg(not(target_arch = "wasm32"))]
    let roads: Vec<RecheckRoad> = {
        use rayon::prelude::*;
        seeds.par_iter().map(|&s| one(s)).collect::<Result<_, _>>()?
    };
    #[cfg(target_arch = "wasm32")]
    let roads: Vec<RecheckRoad> = seeds.iter().map(|&s| one(s)).collect::<Result<_, _>>()?;
    let j: Vec<f64> = roads.iter().map(|r| r.objective).collect();
    let (mean, sd) = mean_sd(&j);
    Ok(Recheck {
        mean_objective: mean,
        sd_objective: sd,
        worst_objective: j.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        improved_on: j.iter().filter(|v| **v < 1.0).count(),
        all_feasible: roads.iter().all(|r| r.constraints_ok),
        roads,
    })
}

/// Mean and sample standard deviation.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n;
    let sd = if v.len() > 1 { (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt() } else { 0.0 };
    (m, sd)
}

/// A finished car optimisation, as the CLI prints it and the page shows it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CarOptimization {
    pub best: SuspensionDesign,
    pub objective: f64,
    pub metrics: CarMetrics,
    /// The initial design on the optimisation road (A0, B0, C0).
    pub initial: CarMetrics,
    /// The paper's Table 3 design on the same road, for comparison.
    pub table3: CarMetrics,
    pub table3_objective: f64,
    pub table3_feasible: bool,
    pub recheck: Option<Recheck>,
    pub run: OptResult,
}

/// Builds the summary of a run; `recheck_roads` fresh roads (0: none).
pub fn summarize(problem: &CarProblem, run: OptResult, recheck_roads: usize) -> Result<CarOptimization, CarError> {
    let best = design(&run.best_design);
    let metrics = problem.metrics(&best)?;
    let table3 = problem.metrics(&SuspensionDesign::TABLE3)?;
    let recheck = if recheck_roads > 0 {
        Some(recheck(&problem.scenario, &best, &fresh_seeds(problem.scenario.road.seed, recheck_roads))?)
    } else {
        None
    };
    Ok(CarOptimization {
        objective: objective(&metrics, &problem.baseline),
        table3_objective: objective(&table3, &problem.baseline),
        table3_feasible: constraints(&table3, &problem.scenario.limits).iter().all(|g| *g <= 0.0),
        best,
        metrics,
        initial: problem.baseline.clone(),
        table3,
        recheck,
        run,
    })
}
