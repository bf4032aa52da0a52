//! Baseline: differential evolution, DE/rand/1/bin (Storn & Price 1997). Mutant
//! v = x_r1 + F·(x_r2 − x_r3), binomial crossover with rate CR (one variable always from v),
//! one-to-one survival of the trial against its target under Deb's rules (ties go to the
//! trial). A mutant variable outside its bounds is put at a random point between x_r1 and
//! the violated bound.
use super::SolverRng;
use super::{better, deb_cmp, random_design, Bound, Evaluation, Solver};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DeSettings {
    /// Differential weight F.
    pub f: f64,
    /// Crossover rate CR.
    pub cr: f64,
}

impl Default for DeSettings {
    fn default() -> Self {
        Self { f: 0.5, cr: 0.9 }
    }
}

impl DeSettings {
    pub fn validate(&self) -> Result<(), crate::InputError> {
        if self.f > 0.0 && self.f <= 2.0 && (0.0..=1.0).contains(&self.cr) {
            Ok(())
        } else {
            Err(crate::InputError::new("de", "F in (0, 2], CR in [0, 1]"))
        }
    }
}

pub struct De {
    bounds: Vec<Bound>,
    pop: usize,
    s: DeSettings,
    rng: SolverRng,
    population: Vec<(Vec<f64>, Evaluation)>,
    trials: Vec<Vec<f64>>,
    best: usize,
}

impl De {
    pub fn new(bounds: Vec<Bound>, pop: usize, seed: u64, s: DeSettings) -> Self {
        Self { bounds, pop, s, rng: SolverRng::seed_from_u64(seed), population: Vec::new(), trials: Vec::new(), best: 0 }
    }

    /// An index in 0..n other than those in `not`.
    fn pick(&mut self, n: usize, not: &[usize]) -> usize {
        loop {
            let r = self.rng.random_range(0..n);
            if !not.contains(&r) {
                return r;
            }
        }
    }
}

impl Solver for De {
    fn name(&self) -> &'static str {
        "de"
    }

    fn ask(&mut self) -> Vec<Vec<f64>> {
        let bounds = self.bounds.clone();
        self.trials = if self.population.is_empty() {
            (0..self.pop).map(|_| random_design(&mut self.rng, &bounds)).collect()
        } else {
            let n = self.population.len();
            let dim = bounds.len();
            (0..n)
                .map(|i| {
                    let r1 = self.pick(n, &[i]);
                    let r2 = self.pick(n, &[i, r1]);
                    let r3 = self.pick(n, &[i, r1, r2]);
                    let jrand = self.rng.random_range(0..dim);
                    (0..dim)
                        .map(|j| {
                            if j == jrand || self.rng.random::<f64>() < self.s.cr {
                                let (a, b, c) = (self.population[r1].0[j], self.population[r2].0[j], self.population[r3].0[j]);
                                let v = a + self.s.f * (b - c);
                                let bd = &bounds[j];
                                if v < bd.lo {
                                    bd.lo + self.rng.random::<f64>() * (a - bd.lo)
                                } else if v > bd.hi {
                                    bd.hi - self.rng.random::<f64>() * (bd.hi - a)
                                } else {
                                    v
                                }
                            } else {
                                self.population[i].0[j]
                            }
                        })
                        .collect()
                })
                .collect()
        };
        self.trials.clone()
    }

    fn tell(&mut self, evals: &[Evaluation]) {
        let trials = std::mem::take(&mut self.trials);
        if self.population.is_empty() {
            self.population = trials.into_iter().zip(evals.iter().cloned()).collect();
        } else {
            for (i, (u, e)) in trials.into_iter().zip(evals).enumerate() {
                if !better(&self.population[i].1, e) {
                    self.population[i] = (u, e.clone());
                }
            }
        }
        self.best = (0..self.population.len()).min_by(|&a, &b| deb_cmp(&self.population[a].1, &self.population[b].1)).unwrap_or(0);
    }

    fn best(&self) -> Option<(&[f64], &Evaluation)> {
        self.population.get(self.best).map(|(x, e)| (x.as_slice(), e))
    }
}
