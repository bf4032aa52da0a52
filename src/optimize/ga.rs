//! Baseline: a real-coded GA (Deb & Agrawal 1995; Deb 2000). Binary tournament under Deb's
//! feasibility rules, simulated binary crossover (SBX, bounded form) and polynomial mutation,
//! (μ + λ) survival: parents and `pop` offspring compete, the best `pop` survive (elitist).
use super::SolverRng;
use super::{deb_cmp, random_design, Bound, Evaluation, Solver};
use crate::numerics::pow_fast;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GaSettings {
    /// Probability that a pair is crossed (SBX).
    pub crossover_prob: f64,
    /// SBX distribution index η_c.
    pub eta_c: f64,
    /// Per-variable mutation probability; 0 means 1/dimension.
    pub mutation_prob: f64,
    /// Polynomial mutation distribution index η_m.
    pub eta_m: f64,
}

impl Default for GaSettings {
    fn default() -> Self {
        Self { crossover_prob: 0.9, eta_c: 15.0, mutation_prob: 0.0, eta_m: 20.0 }
    }
}

impl GaSettings {
    pub fn validate(&self) -> Result<(), crate::InputError> {
        let ok = (0.0..=1.0).contains(&self.crossover_prob)
            && (0.0..=1.0).contains(&self.mutation_prob)
            && self.eta_c >= 0.0
            && self.eta_m >= 0.0
            && self.eta_c.is_finite()
            && self.eta_m.is_finite();
        if ok {
            Ok(())
        } else {
            Err(crate::InputError::new("ga", "probabilities in [0, 1], distribution indices ≥ 0"))
        }
    }
}

pub struct RealGa {
    bounds: Vec<Bound>,
    pop: usize,
    s: GaSettings,
    rng: SolverRng,
    /// Survivors, best first.
    population: Vec<(Vec<f64>, Evaluation)>,
    offspring: Vec<Vec<f64>>,
}

impl RealGa {
    pub fn new(bounds: Vec<Bound>, pop: usize, seed: u64, s: GaSettings) -> Self {
        Self { bounds, pop, s, rng: SolverRng::seed_from_u64(seed), population: Vec::new(), offspring: Vec::new() }
    }

    fn tournament(&mut self) -> usize {
        let n = self.population.len();
        let a = self.rng.random_range(0..n);
        let b = self.rng.random_range(0..n);
        if deb_cmp(&self.population[a].1, &self.population[b].1).is_le() {
            a
        } else {
            b
        }
    }

    /// Bounded SBX on one variable; returns two children.
    fn sbx(&mut self, x1: f64, x2: f64, lo: f64, hi: f64) -> (f64, f64) {
        if (x1 - x2).abs() < 1e-14 {
            return (x1, x2);
        }
        let (y1, y2) = if x1 < x2 { (x1, x2) } else { (x2, x1) };
        let eta = self.s.eta_c;
        let u: f64 = self.rng.random();
        let betaq = |beta: f64| {
            let alpha = 2.0 - pow_fast(beta, -(eta + 1.0));
            if u <= 1.0 / alpha {
                pow_fast(u * alpha, 1.0 / (eta + 1.0))
            } else {
                pow_fast(1.0 / (2.0 - u * alpha), 1.0 / (eta + 1.0))
            }
        };
        let b1 = betaq(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
        let b2 = betaq(1.0 + 2.0 * (hi - y2) / (y2 - y1));
        let c1 = (0.5 * ((y1 + y2) - b1 * (y2 - y1))).clamp(lo, hi);
        let c2 = (0.5 * ((y1 + y2) + b2 * (y2 - y1))).clamp(lo, hi);
        if self.rng.random::<bool>() {
            (c2, c1)
        } else {
            (c1, c2)
        }
    }

    /// Bounded polynomial mutation of one variable.
    fn mutate(&mut self, y: f64, lo: f64, hi: f64) -> f64 {
        let (d1, d2) = ((y - lo) / (hi - lo), (hi - y) / (hi - lo));
        let u: f64 = self.rng.random();
        let m = self.s.eta_m + 1.0;
        let dq = if u < 0.5 {
            pow_fast(2.0 * u + (1.0 - 2.0 * u) * pow_fast(1.0 - d1, m), 1.0 / m) - 1.0
        } else {
            1.0 - pow_fast(2.0 * (1.0 - u) + 2.0 * (u - 0.5) * pow_fast(1.0 - d2, m), 1.0 / m)
        };
        (y + dq * (hi - lo)).clamp(lo, hi)
    }
}

impl Solver for RealGa {
    fn name(&self) -> &'static str {
        "ga"
    }

    fn ask(&mut self) -> Vec<Vec<f64>> {
        let bounds = self.bounds.clone();
        self.offspring = if self.population.is_empty() {
            (0..self.pop).map(|_| random_design(&mut self.rng, &bounds)).collect()
        } else {
            let pm = if self.s.mutation_prob > 0.0 { self.s.mutation_prob } else { 1.0 / bounds.len() as f64 };
            let mut kids = Vec::with_capacity(self.pop + 1);
            while kids.len() < self.pop {
                let (a, b) = (self.tournament(), self.tournament());
                let mut c1 = self.population[a].0.clone();
                let mut c2 = self.population[b].0.clone();
                if self.rng.random::<f64>() < self.s.crossover_prob {
                    for (d, bd) in bounds.iter().enumerate() {
                        if self.rng.random::<bool>() {
                            let (y1, y2) = self.sbx(c1[d], c2[d], bd.lo, bd.hi);
                            c1[d] = y1;
                            c2[d] = y2;
                        }
                    }
                }
                for c in [&mut c1, &mut c2] {
                    for (d, bd) in bounds.iter().enumerate() {
                        if self.rng.random::<f64>() < pm {
                            c[d] = self.mutate(c[d], bd.lo, bd.hi);
                        }
                    }
                }
                kids.push(c1);
                kids.push(c2);
            }
            kids.truncate(self.pop);
            kids
        };
        self.offspring.clone()
    }

    fn tell(&mut self, evals: &[Evaluation]) {
        let kids = std::mem::take(&mut self.offspring);
        self.population.extend(kids.into_iter().zip(evals.iter().cloned()));
        // Stable sort: ties keep parents first, so the result does not depend on sort internals.
        self.population.sort_by(|a, b| deb_cmp(&a.1, &b.1));
        self.population.truncate(self.pop);
    }

    fn best(&self) -> Option<(&[f64], &Evaluation)> {
        self.population.first().map(|(x, e)| (x.as_slice(), e))
    }
}
