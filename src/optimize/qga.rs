//! The quantum genetic algorithm (Section 4; Han & Kim, "Quantum-inspired evolutionary
//! algorithm for a class of combinatorial optimization", IEEE Trans. Evol. Comput. 6(6), 2002).
//!
//! - Each individual is a string of qubits (α, β), |α|² + |β|² = 1, all initialised to
//!   α = β = 1/√2 (every bit string equally likely).
//! - Observation: bit = 1 with probability |β|².
//! - Encoding: [`QgaSettings::bits`] bits per variable (default 16), plain binary, most
//!   significant bit first, decoded to x = lo + (hi − lo)·v/(2^bits − 1).
//! - Update, eqs. 21–22: (α', β')ᵀ = U(θ)(α, β)ᵀ with U(θ) = [cos θ, −sin θ; sin θ, cos θ],
//!   θ = ±Δθ from the look-up table below (Han & Kim 2002, Table I; "procedure update(q)": if q
//!   lies in the first or third quadrant, αβ ≥ 0, apply U(Δθ), else U(−Δθ)).
//! - Elitism: b is the best design so far (Deb's rules); every individual rotates towards it
//!   and it is what the run reports. (Han & Kim keep one b per individual plus migration; one
//!   shared b is their global migration every generation, as in the usual QGA codes.)
//!
//! Rotation table (x = observed bit, b = best's bit, "x ≥ b" = x at least as good as b, Han &
//! Kim's f(x) ≥ f(b) for maximisation; the values are the ones Han & Kim use, Δθ = 0.01π):
//!
//! | x | b | x ≥ b | Δθ        | effect on P(bit = 1) = β²         |
//! |---|---|-------|-----------|-----------------------------------|
//! | 0 | 0 | false | θ1 = 0    | —                                 |
//! | 0 | 0 | true  | θ2 = 0    | —                                 |
//! | 0 | 1 | false | θ3 = +Δθ  | rises: towards b's 1              |
//! | 0 | 1 | true  | θ4 = 0    | —                                 |
//! | 1 | 0 | false | θ5 = −Δθ  | falls: towards b's 0              |
//! | 1 | 0 | true  | θ6 = 0    | —                                 |
//! | 1 | 1 | false | θ7 = 0    | —                                 |
//! | 1 | 1 | true  | θ8 = 0    | —                                 |
//!
//! The sign of Δθ is for a qubit in the first quadrant (α, β > 0), where U(+Δθ) increases the
//! angle and hence β²; the quadrant rule flips it elsewhere so the direction in probability is
//! the same everywhere (tested in `tests`). The QGA repeats many bit strings as it converges;
//! the [`Runner`](super::Runner)'s cache answers those.
use super::SolverRng;
use super::{better, Bound, Evaluation, Solver};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct QgaSettings {
    /// Bits per design variable (16: k1, k2 to 0.31 N/m, c to 0.044 N·s/m on eq. 23's ranges).
    pub bits: usize,
    /// Rotation angle magnitude Δθ, rad (Han & Kim: 0.01π).
    pub delta_theta: f64,
}

impl Default for QgaSettings {
    fn default() -> Self {
        Self { bits: 16, delta_theta: 0.01 * PI }
    }
}

impl QgaSettings {
    pub fn validate(&self) -> Result<(), crate::InputError> {
        if !(1..=30).contains(&self.bits) {
            return Err(crate::InputError::new("qga.bits", format!("{} is out of range (1..=30)", self.bits)));
        }
        if !(self.delta_theta > 0.0 && self.delta_theta < 0.25 * PI) {
            return Err(crate::InputError::new("qga.delta_theta", "must be in (0, π/4)"));
        }
        Ok(())
    }
}

/// Han & Kim 2002 Table I: the rotation angle for (x_i, b_i, x at least as good as b), as a
/// multiple of Δθ, indexed by 4·x + 2·b + (x ≥ b).
pub const ROTATION_TABLE: [f64; 8] = [0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0];

/// Δθ_i from [`ROTATION_TABLE`] (first-quadrant sign).
pub fn rotation_angle(x: bool, b: bool, x_at_least_as_good: bool, delta_theta: f64) -> f64 {
    ROTATION_TABLE[4 * x as usize + 2 * b as usize + x_at_least_as_good as usize] * delta_theta
}

/// Eqs. 21–22 with Han & Kim's quadrant rule: U(θ) if αβ ≥ 0, else U(−θ). `cs` = (cos θ, sin θ).
#[inline]
pub fn rotate(q: [f64; 2], cs: (f64, f64)) -> [f64; 2] {
    let (c, s) = cs;
    let s = if q[0] * q[1] >= 0.0 { s } else { -s };
    [c * q[0] - s * q[1], s * q[0] + c * q[1]]
}

/// The QGA as an ask/tell [`Solver`].
pub struct Qga {
    bounds: Vec<Bound>,
    pop: usize,
    bits: usize,
    rng: SolverRng,
    /// (cos, sin) of ±Δθ, computed once.
    cs_plus: (f64, f64),
    cs_minus: (f64, f64),
    /// pop × (dim·bits) qubits (α, β).
    q: Vec<[f64; 2]>,
    /// The bit strings observed at the last ask.
    observed: Vec<bool>,
    best: Option<(Vec<bool>, Vec<f64>, Evaluation)>,
}

impl Qga {
    pub fn new(bounds: Vec<Bound>, pop: usize, seed: u64, s: QgaSettings) -> Self {
        let n = pop * bounds.len() * s.bits;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        Self {
            pop,
            bits: s.bits,
            rng: SolverRng::seed_from_u64(seed),
            cs_plus: (s.delta_theta.cos(), s.delta_theta.sin()),
            cs_minus: (s.delta_theta.cos(), -s.delta_theta.sin()),
            q: vec![[h, h]; n],
            observed: vec![false; n],
            best: None,
            bounds,
        }
    }

    fn len(&self) -> usize {
        self.bounds.len() * self.bits
    }

    /// Bit string → design (plain binary, MSB first).
    pub fn decode(&self, bits: &[bool]) -> Vec<f64> {
        let full = ((1u64 << self.bits) - 1) as f64;
        self.bounds
            .iter()
            .enumerate()
            .map(|(d, b)| {
                let v = bits[d * self.bits..(d + 1) * self.bits].iter().fold(0u64, |acc, &bit| (acc << 1) | bit as u64);
                b.lo + (b.hi - b.lo) * (v as f64 / full)
            })
            .collect()
    }

    /// The qubits of individual `j` (for tests and plots).
    pub fn qubits(&self, j: usize) -> &[[f64; 2]] {
        &self.q[j * self.len()..(j + 1) * self.len()]
    }
}

impl Solver for Qga {
    fn name(&self) -> &'static str {
        "qga"
    }

    /// Observes Q(t−1) into P(t): bit = 1 with probability |β|².
    fn ask(&mut self) -> Vec<Vec<f64>> {
        for (o, q) in self.observed.iter_mut().zip(&self.q) {
            *o = self.rng.random::<f64>() < q[1] * q[1];
        }
        let l = self.len();
        (0..self.pop).map(|j| self.decode(&self.observed[j * l..(j + 1) * l])).collect()
    }

    /// Rotates Q towards b (the best of B(t−1)), then B(t) = best of b and P(t).
    fn tell(&mut self, evals: &[Evaluation]) {
        let l = self.len();
        if let Some((bbits, _, beval)) = &self.best {
            for (j, e) in evals.iter().enumerate() {
                let at_least_as_good = !better(beval, e);
                for i in 0..l {
                    let k = j * l + i;
                    let t = ROTATION_TABLE[4 * self.observed[k] as usize + 2 * bbits[i] as usize + at_least_as_good as usize];
                    if t > 0.0 {
                        self.q[k] = rotate(self.q[k], self.cs_plus);
                    } else if t < 0.0 {
                        self.q[k] = rotate(self.q[k], self.cs_minus);
                    }
                }
            }
        }
        if let Some(j) = super::runner::argbest(evals) {
            if self.best.as_ref().is_none_or(|(_, _, b)| better(&evals[j], b)) {
                let bits = self.observed[j * l..(j + 1) * l].to_vec();
                let x = self.decode(&bits);
                self.best = Some((bits, x, evals[j].clone()));
            }
        }
    }

    fn best(&self) -> Option<(&[f64], &Evaluation)> {
        self.best.as_ref().map(|(_, x, e)| (x.as_slice(), e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p1(q: [f64; 2]) -> f64 {
        q[1] * q[1]
    }

    /// Every table row moves P(bit = 1) the stated way, from qubits in all four quadrants.
    #[test]
    fn rotation_table_directions() {
        let d = 0.01 * PI;
        let states: Vec<[f64; 2]> = [0.3f64, 1.2, 2.0, 2.9, 3.5, 4.4, 5.0, 6.0].iter().map(|a| [a.cos(), a.sin()]).collect();
        for x in [false, true] {
            for b in [false, true] {
                for good in [false, true] {
                    let t = rotation_angle(x, b, good, d);
                    // Expected: towards b when x is worse and differs from b, else no rotation.
                    let expect = if !good && x != b {
                        if b {
                            1.0
                        } else {
                            -1.0
                        }
                    } else {
                        0.0
                    };
                    assert_eq!(t.signum() * (t != 0.0) as u8 as f64, expect, "row x={x} b={b} good={good}");
                    for &q in &states {
                        let r = rotate(q, (t.cos(), t.sin()));
                        assert!((r[0] * r[0] + r[1] * r[1] - 1.0).abs() < 1e-12, "U(θ) is a rotation");
                        let dp = p1(r) - p1(q);
                        if expect == 0.0 {
                            assert_eq!(dp, 0.0);
                        } else {
                            assert!(dp * expect > 0.0, "row x={x} b={b} good={good} from {q:?}: ΔP1 = {dp}");
                        }
                    }
                }
            }
        }
        // On the axes (a pole) a rotation away from it works in either sense.
        for q in [[1.0, 0.0], [-1.0, 0.0]] {
            assert!(p1(rotate(q, (d.cos(), d.sin()))) > 0.0);
        }
        for q in [[0.0, 1.0], [0.0, -1.0]] {
            assert!(p1(rotate(q, (d.cos(), -d.sin()))) < 1.0);
        }
    }

    #[test]
    fn init_and_decode() {
        let b = vec![Bound::new("x", -1.0, 3.0), Bound::new("y", 0.0, 1.0)];
        let q = Qga::new(b, 4, 1, QgaSettings { bits: 4, ..Default::default() });
        assert!(q.qubits(3).iter().all(|q| (q[0] - q[1]).abs() < 1e-15 && (p1(*q) - 0.5).abs() < 1e-15));
        let all0 = vec![false; 8];
        let mut mixed = vec![true; 4];
        mixed.extend([true, false, false, false]);
        assert_eq!(q.decode(&all0), vec![-1.0, 0.0]);
        assert_eq!(q.decode(&mixed), vec![3.0, 8.0 / 15.0]);
    }

    /// Qubits converge towards the best's bits: after a run, the best bit string is the likeliest.
    #[test]
    fn converges_towards_best() {
        let b = vec![Bound::new("x", 0.0, 1.0)];
        let mut q = Qga::new(b, 20, 3, QgaSettings { bits: 8, ..Default::default() });
        for _ in 0..150 {
            let xs = q.ask();
            let ev: Vec<_> = xs.iter().map(|x| Evaluation::unconstrained((x[0] - 0.7).powi(2))).collect();
            q.tell(&ev);
        }
        let (bbits, x, _) = q.best.clone().unwrap();
        assert!((x[0] - 0.7).abs() < 0.01, "best {x:?}");
        let (mut towards, mut all) = (0, 0);
        for j in 0..20 {
            for (qq, &bit) in q.qubits(j).iter().zip(&bbits) {
                towards += (if bit { p1(*qq) > 0.5 } else { p1(*qq) < 0.5 }) as usize;
                all += 1;
            }
        }
        assert!(towards as f64 >= 0.9 * all as f64, "{towards} of {all} qubits lean towards b");
    }
}
