//! Optimisation of the suspension parameters k1, k2, c (Section 4, eqs. 21–24), argmin-style:
//! a [`Problem`] says what to evaluate, a [`Solver`] does one generation per
//! [`ask`](Solver::ask)/[`tell`](Solver::tell), and the [`Runner`] owns the loop, termination,
//! the cache of repeated designs, cancel and the [`Observer`]s.
//!
//! Ask/tell keeps the solvers free of threads and blocking: natively the runner spreads one
//! generation over rayon threads ([`Parallel`]); in the page a coordinating worker calls
//! [`Runner::ask`], hands the designs to a pool of Web Workers (each holding its own copy of the
//! problem), and [`Runner::tell`]s the evaluations back in order. Evaluations are pure functions
//! of the design, so serial, threaded and pooled runs give the same result for a seed.
//!
//! Algorithms: [`qga::Qga`] (the paper's quantum genetic algorithm, Han & Kim 2002 style),
//! and two baselines with the same budget (pop × gens candidates): a real-coded GA
//! ([`ga::RealGa`], SBX + polynomial mutation) and differential evolution ([`de::De`],
//! DE/rand/1/bin).
//!
//! Constraint handling, the same for all three: Deb's feasibility rules ([`deb_cmp`]) on the
//! constraint values g_i(x) ≤ 0 of an [`Evaluation`] — a feasible design beats an infeasible
//! one, two feasible designs compare by objective, two infeasible ones by total violation
//! Σ max(0, g_i). No penalty weight to tune.
use serde::{Deserialize, Serialize};
use std::cmp::Ordering;

pub mod car_problem;
pub mod de;
pub mod functions;
pub mod ga;
pub mod qga;
mod runner;

#[cfg(not(target_arch = "wasm32"))]
pub use runner::{run_native, Parallel};
pub use runner::{Control, Executor, Observer, OptResult, Progress, Runner, Serial};

/// One design variable's range (eq. 23 for the car).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

impl Bound {
    pub fn new(name: impl Into<String>, lo: f64, hi: f64) -> Self {
        Self { name: name.into(), lo, hi }
    }
    pub fn clamp(&self, x: f64) -> f64 {
        x.clamp(self.lo, self.hi)
    }
}

/// What a solver learns about one design: the objective (minimised) and constraint values
/// g_i ≤ 0 (feasible), scaled so that 1 means "100 % over the limit".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub objective: f64,
    pub constraints: Vec<f64>,
    /// Σ max(0, g_i); 0 for a feasible design, +∞ for a failed evaluation.
    pub violation: f64,
}

impl Evaluation {
    /// A NaN objective or constraint counts as a failed evaluation.
    pub fn new(objective: f64, constraints: Vec<f64>) -> Self {
        if !objective.is_finite() || constraints.iter().any(|g| g.is_nan()) {
            return Self::failed();
        }
        let violation = constraints.iter().map(|g| g.max(0.0)).sum();
        Self { objective, constraints, violation }
    }
    pub fn unconstrained(objective: f64) -> Self {
        Self::new(objective, Vec::new())
    }
    /// A design that could not be evaluated (e.g. the car simulation blew up): loses to all.
    pub fn failed() -> Self {
        Self { objective: f64::INFINITY, constraints: Vec::new(), violation: f64::INFINITY }
    }
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// Deb's feasibility rules (Deb 2000): `Less` means `a` is better than `b`.
pub fn deb_cmp(a: &Evaluation, b: &Evaluation) -> Ordering {
    match (a.feasible(), b.feasible()) {
        (true, false) => Ordering::Less,
        (false, true) => Ordering::Greater,
        (true, true) => a.objective.total_cmp(&b.objective),
        (false, false) => a.violation.total_cmp(&b.violation).then(a.objective.total_cmp(&b.objective)),
    }
}

/// `a` strictly better than `b` under [`deb_cmp`].
pub fn better(a: &Evaluation, b: &Evaluation) -> bool {
    deb_cmp(a, b) == Ordering::Less
}

/// What to evaluate. `Send + Sync` so one instance can serve several threads.
pub trait Problem: Send + Sync {
    /// One range per design variable; the dimension is its length.
    fn bounds(&self) -> Vec<Bound>;
    fn dim(&self) -> usize {
        self.bounds().len()
    }
    fn evaluate(&self, x: &[f64]) -> Evaluation;
    /// Several designs at once (a problem may share work between them); same order as `xs`.
    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        xs.iter().map(|x| self.evaluate(x)).collect()
    }
}

/// The solvers' random numbers: Xoshiro256++ (the same stream on every platform, seeded by
/// `seed_from_u64`). Was ChaCha12 (`StdRng`) until 2026-12-19: in wasm32, which has no SIMD
/// backend for it, ChaCha took 45 % of the QGA's ask/tell time against 9 % natively (profiles
/// in Node and perf); an optimiser needs no cryptographic stream.
pub type SolverRng = rand::rngs::Xoshiro256PlusPlus;

/// One generation per `ask`/`tell`: `ask` proposes designs (inside the bounds), `tell` gets
/// their evaluations in the same order. Never blocks, never spawns threads; all randomness
/// comes from the solver's own seeded [`SolverRng`], so a seed fixes the whole run.
pub trait Solver {
    fn name(&self) -> &'static str;
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// `evals.len()` equals the length of the last `ask`.
    fn tell(&mut self, evals: &[Evaluation]);
    /// Best design seen so far (elitist), if any was told.
    fn best(&self) -> Option<(&[f64], &Evaluation)>;
}

/// Which algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    Qga,
    Ga,
    De,
}

impl Algo {
    pub const ALL: [Algo; 3] = [Algo::Qga, Algo::Ga, Algo::De];
    pub fn id(self) -> &'static str {
        match self {
            Algo::Qga => "qga",
            Algo::Ga => "ga",
            Algo::De => "de",
        }
    }
}

impl std::str::FromStr for Algo {
    type Err = crate::InputError;
    fn from_str(s: &str) -> Result<Self, crate::InputError> {
        match s.to_ascii_lowercase().as_str() {
            "qga" => Ok(Algo::Qga),
            "ga" => Ok(Algo::Ga),
            "de" => Ok(Algo::De),
            _ => Err(crate::InputError::new("algo", format!("'{s}' is not an algorithm (qga, ga or de)"))),
        }
    }
}

/// Optimiser settings (the page keeps them in the scenario URL). Every algorithm asks for
/// `pop` designs per generation, so `pop × gens` is the same budget for all three.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct OptimizeSettings {
    pub algo: Algo,
    /// Paper: 100.
    pub pop: usize,
    /// Paper: 200.
    pub gens: usize,
    pub seed: u64,
    /// Cache evaluations by decoded design (the QGA repeats many as it converges).
    pub cache: bool,
    pub qga: qga::QgaSettings,
    pub ga: ga::GaSettings,
    pub de: de::DeSettings,
}

impl Default for OptimizeSettings {
    fn default() -> Self {
        Self {
            algo: Algo::Qga,
            pop: 100,
            gens: 200,
            seed: 1,
            cache: true,
            qga: Default::default(),
            ga: Default::default(),
            de: Default::default(),
        }
    }
}

impl OptimizeSettings {
    pub fn validate(&self) -> Result<(), crate::InputError> {
        use crate::InputError;
        let min_pop = if self.algo == Algo::De { 4 } else { 2 };
        if self.pop < min_pop || self.pop > 100_000 {
            return Err(InputError::new("pop", format!("{} is out of range ({min_pop}..=100000 for {})", self.pop, self.algo.id())));
        }
        if self.gens < 1 || self.gens > 1_000_000 {
            return Err(InputError::new("gens", format!("{} is out of range (1..=1000000)", self.gens)));
        }
        self.qga.validate()?;
        self.ga.validate()?;
        self.de.validate()
    }

    /// The solver these settings name, for a problem with these bounds.
    pub fn solver(&self, bounds: &[Bound]) -> Result<Box<dyn Solver>, crate::InputError> {
        self.validate()?;
        if bounds.is_empty() || bounds.iter().any(|b| !(b.lo.is_finite() && b.hi.is_finite() && b.lo < b.hi)) {
            return Err(crate::InputError::new("bounds", "every variable needs finite bounds lo < hi"));
        }
        Ok(match self.algo {
            Algo::Qga => Box::new(qga::Qga::new(bounds.to_vec(), self.pop, self.seed, self.qga.clone())),
            Algo::Ga => Box::new(ga::RealGa::new(bounds.to_vec(), self.pop, self.seed, self.ga.clone())),
            Algo::De => Box::new(de::De::new(bounds.to_vec(), self.pop, self.seed, self.de.clone())),
        })
    }

    /// A runner for these settings (solver + loop state), ready to ask.
    pub fn runner(&self, bounds: &[Bound]) -> Result<Runner, crate::InputError> {
        Ok(Runner::new(self.solver(bounds)?, self.gens, self.cache))
    }
}

/// Uniform random design inside the bounds.
pub(crate) fn random_design(rng: &mut SolverRng, bounds: &[Bound]) -> Vec<f64> {
    use rand::RngExt;
    bounds.iter().map(|b| b.lo + (b.hi - b.lo) * rng.random::<f64>()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deb_rules() {
        let f1 = Evaluation::new(1.0, vec![-0.1]);
        let f2 = Evaluation::new(2.0, vec![-0.5]);
        let i1 = Evaluation::new(0.1, vec![0.2]);
        let i2 = Evaluation::new(0.0, vec![0.5, 0.1]);
        assert!(better(&f1, &f2));
        assert!(better(&f2, &i1), "feasible beats infeasible whatever the objective");
        assert!(better(&i1, &i2), "infeasible: smaller violation wins");
        assert!(better(&i2, &Evaluation::failed()));
        assert!(!Evaluation::new(f64::NAN, vec![]).feasible());
    }
}
