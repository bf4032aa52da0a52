//! The parameters the force is linear in: basis columns on the fit grid and bounded linear
//! least squares for them (variable projection: the LM in [`super::lm`] sees only the rest).
use super::prepare::{simulate, Prepared};
use crate::effects::{Kinematics, Law, LawKind, Model};
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;

mod tangents;

/// Which parameters are solved linearly (see module doc).
pub fn linear_mask(model: &Model) -> Vec<bool> {
    let conn = model.connection().is_some();
    let read: Vec<&str> = model.effects().iter().flat_map(|e| e.law().reads().iter().copied()).collect();
    let mut mask = Vec::new();
    for (j, e) in model.effects().iter().enumerate() {
        let law = e.law();
        let lin = law.linear();
        let params = e.info().params;
        // A per-test effect repeats its specs once per test ([`Model::param_specs`]).
        for k in 0..model.param_count(j) {
            let (k, spec) = (k % params.len(), &params[k % params.len()]);
            let l = lin.get(k).copied().unwrap_or(false)
                && !read.contains(&spec.name)
                && match law {
                    Law::Additive(_) => true,
                    Law::Device(_) => !conn,
                    Law::Link(_) | Law::Lag(_) => false,
                };
            mask.push(l);
        }
    }
    mask
}

/// The fit-grid part of one solve: the model, its tests, the linear parameters and their
/// bounds, the weighted targets, and the basis columns that never change (effects whose every
/// parameter is linear, with no state and reading no other parameter: b·ẍ, C2·ẋ, C1·ẋ|ẋ|, …),
/// computed once instead of at every residual evaluation.
pub(super) struct Projector<'a> {
    model: &'a Model,
    tests: &'a [&'a Prepared],
    pub lin: Vec<bool>,
    lin_idx: Vec<usize>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    pub y: Vec<f64>,
    /// Per test, per linear parameter: its column before the lag (unweighted) if constant.
    fixed_cols: Vec<Vec<Option<Vec<f64>>>>,
    seeds: Option<&'a Seeds>,
}

/// Parts of [`Projector::block`] computed once for several solves on subsets of the same
/// tests at the same points (the held-out folds all start at the full fit): per test (its
/// place in the campaign) and point (the parameters' bits, linear entries zero), and each
/// test's constant columns. A part not found is computed, so seeds change no result.
#[derive(Default)]
pub(super) struct Seeds {
    blocks: HashMap<(usize, Vec<u64>), (Vec<f64>, Vec<Vec<f64>>)>,
    fixed: HashMap<usize, Vec<Option<Vec<f64>>>>,
    /// Per test and point: the simulated force and its sensitivities ([`Projector::tangent_block`]).
    tangents: HashMap<(usize, Vec<u64>), (Vec<f64>, Vec<Vec<f64>>)>,
}

fn key(q: &[f64]) -> Vec<u64> {
    q.iter().map(|v| v.to_bits()).collect()
}

impl Seeds {
    /// The parts of every test of `tests` at each of `points`.
    pub fn new(model: &Model, tests: &[&Prepared], points: &[Vec<f64>]) -> Seeds {
        let proj = Projector::new(model, tests);
        let work: Vec<(usize, Vec<f64>)> = points
            .iter()
            .flat_map(|p| {
                let mut q = p.clone();
                for &j in &proj.lin_idx {
                    q[j] = 0.0;
                }
                (0..tests.len()).map(move |ti| (ti, q.clone()))
            })
            .collect();
        let part = |(ti, q): &(usize, Vec<f64>)| ((tests[*ti].index, key(q)), proj.block(*ti, q));
        #[cfg(not(target_arch = "wasm32"))]
        let blocks = {
            use rayon::prelude::*;
            work.par_iter().map(part).collect()
        };
        #[cfg(target_arch = "wasm32")]
        let blocks = work.iter().map(part).collect();
        let fixed = tests.iter().zip(&proj.fixed_cols).map(|(s, f)| (s.index, f.clone())).collect();
        // The sensitivities at the first point (the start), where the model has them.
        let mut tangents = HashMap::new();
        if let Some(p) = points.first() {
            let nl: Vec<usize> = (0..p.len()).filter(|&j| !proj.lin[j]).collect();
            let (_, roles) = proj.tangent_plan(p, &nl);
            if !roles.is_empty() {
                let q = proj.zero_linear(p);
                let part = |ti: usize| ((tests[ti].index, key(&q)), proj.tangent_block(ti, &q, &roles));
                #[cfg(not(target_arch = "wasm32"))]
                {
                    use rayon::prelude::*;
                    tangents = (0..tests.len()).into_par_iter().map(part).collect();
                }
                #[cfg(target_arch = "wasm32")]
                {
                    tangents = (0..tests.len()).map(part).collect();
                }
            }
        }
        Seeds { blocks, fixed, tangents }
    }
}

impl<'a> Projector<'a> {
    pub fn new(model: &'a Model, tests: &'a [&'a Prepared]) -> Projector<'a> {
        Projector::seeded(model, tests, None)
    }

    /// [`Projector::new`] reading parts from `seeds` where they are.
    pub fn seeded(model: &'a Model, tests: &'a [&'a Prepared], seeds: Option<&'a Seeds>) -> Projector<'a> {
        let lin = linear_mask(model);
        let specs = model.param_specs();
        let lin_idx: Vec<usize> = (0..lin.len()).filter(|&j| lin[j]).collect();
        let lower = lin_idx.iter().map(|&j| specs[j].1.lower).collect();
        let upper = lin_idx.iter().map(|&j| specs[j].1.upper).collect();
        let y = tests.iter().flat_map(|s| s.fit.f.iter().zip(&s.fit.w).map(|(f, w)| f * w)).collect();
        let mut p = Projector { model, tests, lin, lin_idx, lower, upper, y, fixed_cols: Vec::new(), seeds };
        let known: Option<Vec<_>> = seeds.and_then(|sd| tests.iter().map(|s| sd.fixed.get(&s.index).cloned()).collect());
        p.fixed_cols = known.unwrap_or_else(|| p.constant_columns());
        p
    }

    /// Columns of effects whose force, per unit of a linear parameter, depends on the
    /// kinematics alone.
    fn constant_columns(&self) -> Vec<Vec<Option<Vec<f64>>>> {
        let model = self.model;
        let offs = model.offsets();
        let nl = self.lin_idx.len();
        if model.connection().is_some() || nl == 0 {
            return vec![vec![None; nl]; self.tests.len()];
        }
        let constant: Vec<bool> = model
            .effects()
            .iter()
            .enumerate()
            .map(|(ei, e)| {
                let np = model.param_count(ei);
                e.law().force_law().is_some_and(|d| !d.has_state() && d.reads().is_empty())
                    && (offs[ei]..offs[ei] + np).all(|j| self.lin[j])
            })
            .collect();
        let owner = |j: usize| offs.iter().rposition(|&o| o <= j).expect("offset 0 exists");
        let none: Vec<Option<Vec<f64>>> = vec![None; model.effects().len()];
        self.tests
            .iter()
            .map(|s| {
                let g = &s.fit;
                self.lin_idx
                    .iter()
                    .map(|&j| {
                        let ei = owner(j);
                        constant[ei].then(|| {
                            let mut q = vec![0.0; self.lin.len()];
                            q[j] = 1.0;
                            (0..g.len())
                                .map(|i| {
                                    let k = Kinematics { t: g.t[i] - g.t[0], x: g.x[i], v: g.v[i], a: g.a[i], f: s.freq };
                                    model.effect_force(ei, &q, &k, &none, i, s.index)
                                })
                                .collect()
                        })
                    })
                    .collect()
            })
            .collect()
    }

    /// Basis columns (one per linear parameter) and the rest, on the fit grid of every test,
    /// weighted and concatenated, as the columns of a matrix.
    fn parts(&self, p: &[f64]) -> (DMatrix<f64>, Vec<f64>) {
        let lin_idx = &self.lin_idx;
        let total = self.y.len();
        let mut cols = DMatrix::<f64>::zeros(total, lin_idx.len());
        let mut rest = Vec::with_capacity(total);
        let mut q = p.to_vec();
        for &j in lin_idx {
            q[j] = 0.0;
        }
        // Each test's part depends on that test alone: natively the tests run in parallel.
        #[cfg(not(target_arch = "wasm32"))]
        let blocks: Vec<(Vec<f64>, Vec<Vec<f64>>)> = {
            use rayon::prelude::*;
            (0..self.tests.len()).into_par_iter().map(|ti| self.block(ti, &q)).collect()
        };
        #[cfg(target_arch = "wasm32")]
        let blocks: Vec<(Vec<f64>, Vec<Vec<f64>>)> = (0..self.tests.len()).map(|ti| self.block(ti, &q)).collect();
        let mut row0 = 0;
        for (ti, (r, c)) in blocks.iter().enumerate() {
            let g = &self.tests[ti].fit;
            let n = g.len();
            rest.extend(r.iter().zip(&g.w).map(|(a, w)| a * w));
            for (ci, col) in c.iter().enumerate() {
                put_weighted(&mut cols, (row0, ci), col, &g.w);
            }
            row0 += n;
        }
        (cols, rest)
    }

    /// Test `ti`'s part of [`Projector::parts`] at `q` (linear entries zero), unweighted: the
    /// rest of the force and one column per linear parameter.
    fn block(&self, ti: usize, q: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>) {
        if let Some(b) = self.seeds.and_then(|sd| sd.blocks.get(&(self.tests[ti].index, key(q)))) {
            return b.clone();
        }
        if self.model.connection().is_some() {
            self.link_block(ti, q)
        } else {
            self.device_block(ti, q)
        }
    }

    /// [`Projector::block`] of a model with a link: the simulated force, and constant columns
    /// (only additive measurement parameters are linear here).
    fn link_block(&self, ti: usize, q: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let mut r = vec![0.0; self.tests[ti].fit.len()];
        simulate(self.model, q, self.tests[ti], false, &mut r);
        (r, self.link_columns(ti, q))
    }

    /// The constant columns of [`Projector::link_block`].
    fn link_columns(&self, ti: usize, q: &[f64]) -> Vec<Vec<f64>> {
        let (model, lin_idx) = (self.model, &self.lin_idx);
        let offs = model.offsets();
        let s = self.tests[ti];
        let n = s.fit.len();
        let mut c = vec![vec![0.0; n]; lin_idx.len()];
        for (ci, &j) in lin_idx.iter().enumerate() {
            let mut e = q.to_vec();
            e[j] = 1.0;
            let k = Kinematics::default();
            let (ei, _) = offs.iter().enumerate().rev().find(|(_, &o)| o <= j).unwrap();
            let val = model.effect_force(ei, &e, &k, &vec![None; model.effects().len()], 0, s.index);
            c[ci].iter_mut().for_each(|v| *v = val);
        }
        c
    }

    /// `theta` with its linear entries 0 (what [`Projector::block`] is evaluated at).
    fn zero_linear(&self, theta: &[f64]) -> Vec<f64> {
        let mut q = theta.to_vec();
        for &j in &self.lin_idx {
            q[j] = 0.0;
        }
        q
    }

    /// [`Projector::block`] of a model without a link: effect by effect, each linear
    /// parameter's column its effect's law at coefficient 1 (or the column fixed for the test),
    /// the rest summed; the device part lagged with the columns of the device laws.
    fn device_block(&self, ti: usize, q: &[f64]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let (model, lin_idx) = (self.model, &self.lin_idx);
        let mut q = q.to_vec();
        let offs = model.offsets();
        let s = self.tests[ti];
        let g = &s.fit;
        let n = g.len();
        let mut r = vec![0.0; n];
        let mut c = vec![vec![0.0; n]; lin_idx.len()];
        let states = model.states(&q, &s.info(), &g.t, &g.v);
        let mut dr = vec![0.0; n]; // device part without linear parameters (delayed)
        let mut delayed_col = vec![false; lin_idx.len()];
        for (ei, e) in model.effects().iter().enumerate() {
            let np = model.param_count(ei);
            let mine: Vec<(usize, usize)> =
                lin_idx.iter().enumerate().filter(|(_, &j)| j >= offs[ei] && j < offs[ei] + np).map(|(ci, &j)| (ci, j)).collect();
            let device = e.law().kind() == LawKind::Device;
            for &(ci, _) in &mine {
                delayed_col[ci] = device;
            }
            if !mine.is_empty() && mine.iter().all(|&(ci, _)| self.fixed_cols[ti][ci].is_some()) {
                for &(ci, _) in &mine {
                    c[ci].copy_from_slice(self.fixed_cols[ti][ci].as_ref().expect("checked"));
                }
                continue;
            }
            for i in 0..n {
                let k = Kinematics { t: g.t[i] - g.t[0], x: g.x[i], v: g.v[i], a: g.a[i], f: s.freq };
                if mine.is_empty() {
                    let f = model.effect_force(ei, &q, &k, &states, i, s.index);
                    if device {
                        dr[i] += f;
                    } else {
                        r[i] += f;
                    }
                } else {
                    for &(ci, j) in &mine {
                        q[j] = 1.0;
                        c[ci][i] = model.effect_force(ei, &q, &k, &states, i, s.index);
                        q[j] = 0.0;
                    }
                }
            }
        }
        if model.delay(&q) != 0.0 || model.lowpass(&q) > 0.0 {
            self.lag_block(ti, &q, &states, &mut dr, &mut c, &delayed_col);
        }
        let gain = model.gain(&q, s.index);
        if gain != 1.0 {
            dr.iter_mut().for_each(|f| *f *= gain);
            for (col, _) in c.iter_mut().zip(&delayed_col).filter(|(_, d)| **d) {
                col.iter_mut().for_each(|f| *f *= gain);
            }
        }
        r.iter_mut().zip(&dr).for_each(|(a, b)| *a += b);
        (r, c)
    }

    /// The force channel's lag on the device part `dr` and on the device laws' columns (those
    /// `delayed_col` marks), resolved between samples where ẋ reverses, each with its own law
    /// (as `Model::force_series` does).
    fn lag_block(&self, ti: usize, q: &[f64], states: &[Option<Vec<f64>>], dr: &mut [f64], c: &mut [Vec<f64>], delayed_col: &[bool]) {
        let (model, lin_idx) = (self.model, &self.lin_idx);
        let offs = model.offsets();
        let s = self.tests[ti];
        let g = &s.fit;
        let kin = |i: usize, u: f64| crate::effects::kinematics_between(&g.t, &g.x, &g.v, &g.a, i, u, g.t[0], s.freq);
        let own = |ei: usize| lin_idx.iter().any(|&j| j >= offs[ei] && j < offs[ei] + model.param_count(ei));
        model.apply_lag_resolved(q, &g.t, &g.v, dr, &mut |i, u| {
            let k = kin(i, u);
            (0..model.effects().len())
                .filter(|&ei| model.effects()[ei].law().kind() == LawKind::Device && !own(ei))
                .map(|ei| model.effect_force(ei, q, &k, states, i, s.index))
                .sum()
        });
        for (ci, col) in c.iter_mut().enumerate() {
            if delayed_col[ci] {
                let j = lin_idx[ci];
                let (ei, _) = offs.iter().enumerate().rev().find(|(_, &o)| o <= j).unwrap();
                let mut qj = q.to_vec();
                qj[j] = 1.0;
                model.apply_lag_resolved(q, &g.t, &g.v, col, &mut |i, u| model.effect_force(ei, &qj, &kin(i, u), states, i, s.index));
            }
        }
    }

    /// Projected residual at θ (linear entries replaced by their optimum): returns (θ, residual).
    pub fn project(&self, theta: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let (cols, rest) = self.parts(theta);
        let target = DVector::from_iterator(self.y.len(), self.y.iter().zip(&rest).map(|(a, b)| a - b));
        let sol = bounded_lls(&cols, &target, &self.lower, &self.upper);
        let mut th = theta.to_vec();
        for (ci, &j) in self.lin_idx.iter().enumerate() {
            th[j] = sol[ci];
        }
        let r = if sol.is_empty() { target } else { target - &cols * DVector::from_column_slice(&sol) };
        (th, r.data.into())
    }
}

/// Bounded linear least squares min |y − Φθ|², lower ≤ θ ≤ upper: Householder QR of the
/// column-scaled free columns, an active set on the bounds (the worst violation is fixed at its
/// bound, the rest solved again).
fn bounded_lls(cols: &DMatrix<f64>, y: &DVector<f64>, lower: &[f64], upper: &[f64]) -> Vec<f64> {
    let k = cols.ncols();
    if k == 0 {
        return Vec::new();
    }
    let scale: Vec<f64> = cols.column_iter().map(|c| c.norm()).collect();
    // A column without influence (all zero) is held at 0: it would make the system singular.
    let mut fixed: Vec<Option<f64>> = scale.iter().map(|s| (s.is_nan() || *s <= 1e-300).then_some(0.0)).collect();
    for _ in 0..=k {
        let free: Vec<usize> = (0..k).filter(|&i| fixed[i].is_none()).collect();
        let mut vals: Vec<f64> = fixed.iter().map(|f| f.unwrap_or(0.0)).collect();
        if !free.is_empty() {
            let mut rhs = y.clone();
            for (i, f) in fixed.iter().enumerate() {
                if let Some(v) = f {
                    if *v != 0.0 {
                        rhs.axpy(-*v, &cols.column(i), 1.0);
                    }
                }
            }
            let nf = free.len();
            let a = DMatrix::from_fn(cols.nrows(), nf, |r, c| cols[(r, free[c])] / scale[free[c]]);
            let qr = a.qr();
            let mut qty = rhs.clone();
            qr.q_tr_mul(&mut qty);
            let sol = qr.r().solve_upper_triangular(&qty.rows(0, nf).into_owned()).filter(|s| s.iter().all(|v| v.is_finite()));
            match sol {
                Some(sol) => {
                    for (ii, &i) in free.iter().enumerate() {
                        vals[i] = sol[ii] / scale[i];
                    }
                }
                None => {
                    // Rank deficient: the minimum-norm solution.
                    let svd = DMatrix::from_fn(cols.nrows(), free.len(), |r, c| cols[(r, free[c])] / scale[free[c]]).svd(true, true);
                    let sol = svd.solve(&rhs, 1e-13).unwrap_or_else(|_| DVector::zeros(free.len()));
                    for (ii, &i) in free.iter().enumerate() {
                        vals[i] = sol[ii] / scale[i];
                    }
                }
            }
        }
        // Fix the worst violation of a bound (relative to the bounds' span) and solve again.
        let mut worst: Option<(usize, f64, f64)> = None;
        for i in 0..k {
            if fixed[i].is_some() {
                continue;
            }
            let viol = if vals[i] < lower[i] {
                Some((lower[i] - vals[i], lower[i]))
            } else if vals[i] > upper[i] {
                Some((vals[i] - upper[i], upper[i]))
            } else {
                None
            };
            if let Some((d, at)) = viol {
                let d = d / (upper[i] - lower[i]).abs().max(1e-300);
                if worst.is_none_or(|w| d > w.1) {
                    worst = Some((i, d, at));
                }
            }
        }
        match worst {
            None => return vals,
            Some((i, _, at)) => fixed[i] = Some(at),
        }
    }
    (0..k).map(|i| fixed[i].unwrap_or(0.0)).collect()
}

/// Column `col` times the weights `w`, into `m` from (row, column) `at` down.
fn put_weighted(m: &mut DMatrix<f64>, at: (usize, usize), col: &[f64], w: &[f64]) {
    m.view_mut(at, (col.len(), 1)).iter_mut().zip(col.iter().zip(w)).for_each(|(d, (a, w))| *d = a * w);
}

pub(super) fn sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}
