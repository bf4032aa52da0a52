//! Levenberg–Marquardt over the nonlinear parameters (Marquardt's diagonal scaling,
//! forward-difference Jacobian, bounds by projection, log scale for bounds spanning decades),
//! the linear ones re-solved at every step ([`super::linear`]).
use super::linear::{sq, Projector, Seeds};
use super::prepare::Prepared;
use crate::effects::{Law, Model};
use crate::identify::derivatives::solve_spd;
use nalgebra::{DMatrix, DVector};

/// Internal coordinate of a nonlinear parameter: log for positive bounds spanning ≥ 10×.
#[derive(Clone, Copy)]
struct Coord {
    log: bool,
    scale: f64,
    lo: f64,
    hi: f64,
}

impl Coord {
    fn new(lower: f64, upper: f64) -> Coord {
        let log = lower > 0.0 && upper / lower >= 10.0;
        if log {
            Coord { log, scale: 1.0, lo: lower.ln(), hi: upper.ln() }
        } else {
            let scale = (upper - lower).abs().max(1e-300);
            Coord { log, scale, lo: lower / scale, hi: upper / scale }
        }
    }
    fn to_z(self, v: f64) -> f64 {
        if self.log {
            v.max(self.lo.exp()).ln()
        } else {
            v / self.scale
        }
    }
    fn value(self, z: f64) -> f64 {
        let z = z.clamp(self.lo, self.hi);
        if self.log {
            z.exp()
        } else {
            z * self.scale
        }
    }
}

/// Outcome of one solve.
#[derive(Clone, Debug)]
pub struct Solution {
    pub params: Vec<f64>,
    pub rss: f64,
    pub iterations: usize,
    pub converged: bool,
}

/// Grid of trial values for a nonlinear parameter (multi-start).
pub fn trial_values(lower: f64, upper: f64, prior: f64) -> Vec<f64> {
    let mut v = vec![prior.clamp(lower, upper)];
    if lower > 0.0 && upper / lower >= 10.0 {
        let (a, b) = (lower.ln(), upper.ln());
        v.extend((1..8).map(|k| (a + (b - a) * k as f64 / 8.0).exp()));
    } else if lower < 0.0 && upper > 0.0 {
        for f in [0.02, 0.05, 0.1, 0.2, 0.4] {
            v.push(f * upper);
            v.push(f * lower);
        }
    } else {
        v.extend([1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 0.6].iter().map(|f| lower + f * (upper - lower)));
    }
    v
}

/// Fits `model` starting from `start`; `search` lists nonlinear parameters to scan over their
/// trial values first (one at a time, others held), to avoid local minima.
pub fn solve(model: &Model, tests: &[Prepared], start: &[f64], search: &[usize], max_iter: usize) -> Solution {
    let refs: Vec<&Prepared> = tests.iter().collect();
    solve_on(model, &refs, start, search, max_iter)
}

/// [`solve`] on a selection of tests (the held-out folds use it without copying the tests).
pub fn solve_on(model: &Model, tests: &[&Prepared], start: &[f64], search: &[usize], max_iter: usize) -> Solution {
    solve_with(model, tests, start, search, max_iter, Jacobian::Differences)
}

/// How the LM gets its Jacobian at each iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Jacobian {
    /// Forward differences at every iteration (one model evaluation per nonlinear parameter).
    Differences,
    /// Forward differences at the first iteration, then Broyden's rank-one secant update from
    /// each accepted step's residual change (one evaluation per step); differences again when
    /// no step along the updated Jacobian lowers the cost. For refits started next to their
    /// optimum (the held-out folds).
    Secant,
}

/// [`solve_on`] with the Jacobian obtained as `jacobian` says.
pub fn solve_with(model: &Model, tests: &[&Prepared], start: &[f64], search: &[usize], max_iter: usize, jacobian: Jacobian) -> Solution {
    solve_seeded(model, tests, start, search, max_iter, jacobian, None)
}

/// The points a solve from `start` without multi-start evaluates first: the start, then the
/// first Jacobian's difference points (as [`solve_seeded`] computes them; linear entries as
/// in `start`, they are re-solved).
pub(super) fn first_points(model: &Model, start: &[f64]) -> Vec<Vec<f64>> {
    let lin = super::linear::linear_mask(model);
    let specs = model.param_specs();
    let theta: Vec<f64> = start.iter().enumerate().map(|(j, v)| v.clamp(specs[j].1.lower, specs[j].1.upper)).collect();
    let nl: Vec<usize> = (0..start.len()).filter(|&j| !lin[j]).collect();
    let coords: Vec<Coord> = nl.iter().map(|&j| Coord::new(specs[j].1.lower, specs[j].1.upper)).collect();
    let z: Vec<f64> = nl.iter().zip(&coords).map(|(&j, c)| c.to_z(theta[j])).collect();
    let mut points = vec![theta.clone()];
    let roles = model.tangent_roles();
    for k in (0..nl.len()).filter(|&k| roles[nl[k]].is_none()) {
        let mut zt = z.clone();
        zt[k] += difference_step(coords[k], z[k]);
        let mut t2 = theta.clone();
        for (i, &j) in nl.iter().enumerate() {
            t2[j] = coords[i].value(zt[i]);
        }
        points.push(t2);
    }
    points
}

/// Forward-difference step in internal coordinate `z` (backwards at the upper bound).
fn difference_step(c: Coord, z: f64) -> f64 {
    let step = 1e-5 * z.abs().max(if c.log { 1.0 } else { 1e-3 });
    if z + step > c.hi {
        -step
    } else {
        step
    }
}

/// [`solve_with`] reading model parts from `seeds` where they are ([`Seeds`]; no result changes).
pub(super) fn solve_seeded(
    model: &Model,
    tests: &[&Prepared],
    start: &[f64],
    search: &[usize],
    max_iter: usize,
    jacobian: Jacobian,
    seeds: Option<&Seeds>,
) -> Solution {
    let proj = Projector::seeded(model, tests, seeds);
    let specs = model.param_specs();
    let nl: Vec<usize> = (0..start.len()).filter(|&j| !proj.lin[j]).collect();
    let theta: Vec<f64> = start.iter().enumerate().map(|(j, v)| v.clamp(specs[j].1.lower, specs[j].1.upper)).collect();
    let (theta, r, cost) = multi_start(model, &proj, &theta, search);
    if nl.is_empty() {
        return Solution { params: theta, rss: cost, iterations: 1, converged: true };
    }
    let coords: Vec<Coord> = nl.iter().map(|&j| Coord::new(specs[j].1.lower, specs[j].1.upper)).collect();
    let z: Vec<f64> = nl.iter().zip(&coords).map(|(&j, c)| c.to_z(theta[j])).collect();
    levenberg_marquardt(&proj, &Nonlinear { nl, coords }, Point { z, theta, r, cost }, max_iter, jacobian)
}

/// The best start: `theta` projected, or a trial that projects to a lower cost. Returns θ,
/// the projected residual and its cost.
fn multi_start(model: &Model, proj: &Projector, theta: &[f64], search: &[usize]) -> (Vec<f64>, Vec<f64>, f64) {
    let lin = &proj.lin;
    let specs = model.param_specs();
    let (th, r) = proj.project(theta);
    let cost = sq(&r);
    // Multi-start: a start is kept when its projected cost is lower.
    let mut best = (th, r, cost);
    let try_start = |trial: &[f64], best: &mut (Vec<f64>, Vec<f64>, f64)| {
        let (t2, r2) = proj.project(trial);
        let c2 = sq(&r2);
        if c2 < best.2 {
            *best = (t2, r2, c2);
        }
    };
    // Scan each nonlinear parameter over its trial values, the others held. The trials of one
    // parameter differ only in it (the linear entries are re-solved), so they are projected
    // together (in parallel natively) and kept in order: the same start as one at a time.
    for &j in search {
        if lin[j] {
            continue;
        }
        let trials: Vec<Vec<f64>> = trial_values(specs[j].1.lower, specs[j].1.upper, theta[j])
            .into_iter()
            .map(|v| {
                let mut trial = best.0.clone();
                trial[j] = v;
                trial
            })
            .collect();
        for (t2, r2) in project_all(proj, &trials) {
            let c2 = sq(&r2);
            if c2 < best.2 {
                best = (t2, r2, c2);
            }
        }
    }
    // Joint starts along valleys the scan above cannot cross (each effect names its own).
    if !search.is_empty() {
        for (j, (e, &o)) in model.effects().iter().zip(model.offsets()).enumerate() {
            let np = model.param_count(j);
            let trials = match e.law() {
                Law::Lag(l) => l.joint_trials(&best.0[o..o + np]),
                Law::Device(_) | Law::Link(_) | Law::Additive(_) => Vec::new(),
            };
            for q in trials {
                let mut trial = best.0.clone();
                for (k, v) in q.into_iter().enumerate() {
                    trial[o + k] = v.clamp(specs[o + k].1.lower, specs[o + k].1.upper);
                }
                try_start(&trial, &mut best);
            }
        }
    }
    best
}

/// [`Projector::project`] of each point (in parallel natively), in order.
fn project_all(proj: &Projector, points: &[Vec<f64>]) -> Vec<(Vec<f64>, Vec<f64>)> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        points.par_iter().map(|p| proj.project(p)).collect()
    }
    #[cfg(target_arch = "wasm32")]
    {
        points.iter().map(|p| proj.project(p)).collect()
    }
}

/// The nonlinear parameters (indexes into θ) and their internal coordinates.
struct Nonlinear {
    nl: Vec<usize>,
    coords: Vec<Coord>,
}

impl Nonlinear {
    /// `theta` with the nonlinear parameters at internal coordinates `z`.
    fn at(&self, theta: &[f64], z: &[f64]) -> Vec<f64> {
        let mut t2 = theta.to_vec();
        for (k, &j) in self.nl.iter().enumerate() {
            t2[j] = self.coords[k].value(z[k]);
        }
        t2
    }
}

/// Where the LM stands: internal coordinates, parameters, projected residual and its cost.
struct Point {
    z: Vec<f64>,
    theta: Vec<f64>,
    r: Vec<f64>,
    cost: f64,
}

/// A step the LM accepted: the new point, whether it has converged, and the secant-updated
/// Jacobian for the next iteration ([`Jacobian::Secant`]).
struct Step {
    point: Point,
    converged: bool,
    held: Option<DMatrix<f64>>,
}

/// The LM iterations from `p`.
fn levenberg_marquardt(proj: &Projector, nlc: &Nonlinear, mut p: Point, max_iter: usize, jacobian: Jacobian) -> Solution {
    let mut lambda = 1e-2;
    let mut converged = false;
    let mut iterations = 0;
    // The secant-updated Jacobian for the next iteration ([`Jacobian::Secant`]).
    let mut held: Option<DMatrix<f64>> = None;
    while iterations < max_iter {
        iterations += 1;
        let (jac, secant) = match held.take() {
            Some(j) => (j, true),
            None => (differences(proj, nlc, &p), false),
        };
        let step = damped_step(proj, nlc, &jac, &p, &mut lambda, jacobian);
        let improved = step.is_some();
        if let Some(s) = step {
            p = s.point;
            held = s.held;
            converged = s.converged;
        }
        if !improved && secant {
            // The updated Jacobian found no descent: differences at the next iteration.
            held = None;
            continue;
        }
        if !improved || converged {
            converged = true;
            break;
        }
    }
    Solution { params: p.theta, rss: p.cost, iterations, converged }
}

/// Jacobian of the projected residual at `p` in the internal coordinates: the columns the
/// link integrator's sensitivities cover from one simulation ([`Projector::tangent_columns`],
/// times dθ/dz), the others by forward differences.
fn differences(proj: &Projector, nlc: &Nonlinear, p: &Point) -> DMatrix<f64> {
    let m = nlc.nl.len();
    let tangents = proj.tangent_columns(&p.theta, &nlc.nl);
    let column = |k: usize| -> Vec<f64> {
        if let Some(Some(col)) = tangents.as_ref().map(|t| &t[k]) {
            let c = nlc.coords[k];
            let dtheta_dz = if c.log { c.value(p.z[k]) } else { c.scale };
            return col.iter().map(|v| v * dtheta_dz).collect();
        }
        let step = difference_step(nlc.coords[k], p.z[k]);
        let mut zt = p.z.clone();
        zt[k] += step;
        let (_, r2) = proj.project(&nlc.at(&p.theta, &zt));
        r2.iter().zip(&p.r).map(|(a, b)| (a - b) / step).collect()
    };
    // Natively the columns are computed in parallel (each a full evaluation of the model).
    #[cfg(not(target_arch = "wasm32"))]
    let cols: Vec<Vec<f64>> = {
        use rayon::prelude::*;
        (0..m).into_par_iter().map(column).collect()
    };
    #[cfg(target_arch = "wasm32")]
    let cols: Vec<Vec<f64>> = (0..m).map(column).collect();
    DMatrix::from_fn(p.r.len(), m, |i, k| cols[k][i])
}

/// Up to 12 damped steps from `p` on the normal equations JᵀJ, Jᵀr of `jac`, λ raised after
/// each rejected one: the first that lowers the cost, None when none does.
fn damped_step(proj: &Projector, nlc: &Nonlinear, jac: &DMatrix<f64>, p: &Point, lambda: &mut f64, jacobian: Jacobian) -> Option<Step> {
    let m = nlc.nl.len();
    let rv = DVector::from_column_slice(&p.r);
    let a = jac.tr_mul(jac);
    let g = jac.tr_mul(&rv);
    for _ in 0..12 {
        let (aa, rhs) = damped_system(&a, &g, *lambda, &p.z, &nlc.coords);
        let Some(dz) = solve_spd(&aa, &rhs) else {
            *lambda *= 10.0;
            continue;
        };
        let zn: Vec<f64> = (0..m).map(|k| (p.z[k] + dz[k]).clamp(nlc.coords[k].lo, nlc.coords[k].hi)).collect();
        let (t3, r3) = proj.project(&nlc.at(&p.theta, &zn));
        let c3 = sq(&r3);
        if c3.is_finite() && c3 < p.cost {
            let rel = (p.cost - c3) / p.cost.max(1e-300);
            let small_step = (0..m).all(|k| (zn[k] - p.z[k]).abs() <= 1e-8 * (1.0 + p.z[k].abs()));
            let held = if jacobian == Jacobian::Secant { broyden(jac, &p.z, &zn, &p.r, &r3) } else { None };
            *lambda = (*lambda / 3.0).max(1e-9);
            return Some(Step { point: Point { z: zn, theta: t3, r: r3, cost: c3 }, converged: rel < 1e-7 || small_step, held });
        }
        *lambda *= 4.0;
        if *lambda > 1e12 {
            break;
        }
    }
    None
}

/// The damped normal equations (Marquardt: λ times the diagonal added) and their right-hand
/// side; a parameter at a bound whose descent points outward stays there this step.
fn damped_system(a: &DMatrix<f64>, g: &DVector<f64>, lambda: f64, z: &[f64], coords: &[Coord]) -> (DMatrix<f64>, DVector<f64>) {
    let m = z.len();
    let mut aa = a.clone();
    let mut frozen = vec![false; m];
    for i in 0..m {
        aa[(i, i)] += lambda * a[(i, i)].max(1e-12 * (1.0 + a.diagonal().max()));
        let c = &coords[i];
        let desc = -g[i];
        if (z[i] <= c.lo + 1e-12 && desc < 0.0) || (z[i] >= c.hi - 1e-12 && desc > 0.0) {
            frozen[i] = true;
        }
    }
    for i in 0..m {
        if frozen[i] {
            for j in 0..m {
                aa[(i, j)] = 0.0;
                aa[(j, i)] = 0.0;
            }
            aa[(i, i)] = 1.0;
        }
    }
    let rhs = DVector::from_iterator(m, (0..m).map(|i| if frozen[i] { 0.0 } else { -g[i] }));
    (aa, rhs)
}

/// Broyden's update of the Jacobian from an accepted step z → zn, r → rn:
/// J += (Δr − J Δz) Δzᵀ / |Δz|² (None for a zero step).
fn broyden(jac: &DMatrix<f64>, z: &[f64], zn: &[f64], r: &[f64], rn: &[f64]) -> Option<DMatrix<f64>> {
    let m = z.len();
    let dz = DVector::from_iterator(m, (0..m).map(|k| zn[k] - z[k]));
    let nz = dz.norm_squared();
    (nz > 0.0).then(|| {
        let dr = DVector::from_iterator(r.len(), rn.iter().zip(r).map(|(a, b)| a - b));
        let u = (dr - jac * &dz) / nz;
        let mut j2 = jac.clone();
        j2.ger(1.0, &u, &dz, 1.0);
        j2
    })
}
