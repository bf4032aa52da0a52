//! Joint fit of one model to all tests of a campaign (shared parameters).
//!
//! Parameters the force is linear in (b, C2, C1, f0, offset, …) are solved by bounded linear
//! least squares (nalgebra, normal equations with an active set for the bounds) inside a
//! Levenberg–Marquardt loop over the others (variable projection; LM with Marquardt's diagonal
//! scaling, forward-difference Jacobian, bounds by projection, log scale for parameters whose
//! bounds span decades). With a connection effect every device parameter is fitted by LM on the
//! simulated force. Fits run on an evenly thinned copy of each test (≤ [`FIT_MAX_SAMPLES`],
//! ≥ [`FIT_MIN_PER_PERIOD`] per period); reported errors are over all samples.
use super::derivatives::{self, solve_spd};
use super::measurement::Measurement;
use super::{Campaign, Correlation, FitReport, ParamFit, TestFit};
use crate::effects::{Kinematics, Law, Model, TestInfo};
use nalgebra::{DMatrix, DVector};

pub const FIT_MAX_SAMPLES: usize = 4000;
pub const FIT_MIN_PER_PERIOD: f64 = 400.0;
/// |correlation| above which two fitted parameters are reported as not separately identifiable.
pub const CORRELATION_WARNING: f64 = 0.95;

/// A record's kinematics and force on a uniform grid.
#[derive(Clone, Debug, Default)]
pub struct Series {
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub f: Vec<f64>,
    /// sqrt of the number of full-rate samples each sample stands for (1 on the full grid).
    pub w: Vec<f64>,
}

/// Samples near a velocity reversal (|ẋ| below this fraction of the peak) are all kept when
/// thinning: friction switches there within a few samples.
pub const REVERSAL_BAND: f64 = 0.05;

impl Series {
    /// Every `stride`-th sample plus every sample near a velocity reversal, weighted so that
    /// the weighted sum of squares estimates the full-rate one.
    fn thin(&self, stride: usize) -> Series {
        let vmax = self.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let dense: Vec<bool> = self.v.iter().map(|v| v.abs() < REVERSAL_BAND * vmax).collect();
        let mut keep = Vec::new();
        let mut weight = Vec::new();
        let n = self.len();
        let mut i = 0;
        while i < n {
            if dense[i] {
                keep.push(i);
                weight.push(self.w[i]);
                i += 1;
            } else {
                // A sparse sample stands for the following run of sparse samples (≤ stride).
                let mut j = i + 1;
                while j < n && j < i + stride && !dense[j] {
                    j += 1;
                }
                keep.push(i);
                weight.push(self.w[i..j].iter().map(|w| w * w).sum::<f64>().sqrt());
                i = j;
            }
        }
        let pick = |v: &Vec<f64>| keep.iter().map(|&i| v[i]).collect();
        Series { t: pick(&self.t), x: pick(&self.x), v: pick(&self.v), a: pick(&self.a), f: pick(&self.f), w: weight }
    }
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// A test ready to fit: derivatives taken, noise measured, thinned copy made.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub file: String,
    /// The interior samples (one-sided SG windows at the ends left out), for errors and plots.
    pub full: Series,
    /// The whole record (simulations start at its first sample); weight 0 at the ends.
    pub whole: Series,
    /// `full` = `whole[lo..lo + full.len()]`.
    pub lo: usize,
    pub fit: Series,
    pub rate: f64,
    /// Main frequency of the displacement, Hz.
    pub freq: f64,
    pub half_width: usize,
    /// Force-sensor noise sd, N (from the record).
    pub noise_force: f64,
    /// Displacement-sensor noise sd, m.
    pub noise_x: f64,
    pub gain_a: f64,
    pub gain_v: f64,
    /// Run-in before the record for models with a link (`whole`'s and `fit`'s rates): the
    /// record's motion continued backwards by whole periods over at least [`RUN_IN`] s, so
    /// the link starts in its periodic state, as on a rig already running when recording.
    pub pre_whole: Series,
    pub pre_fit: Series,
}

/// Least duration of the run-in before a record for models with a link, s.
pub const RUN_IN: f64 = 0.3;
/// Harmonics of the displacement's series used for the run-in.
pub const RUN_IN_HARMONICS: usize = 15;

/// x, ẋ, ẍ of the least-squares harmonic series of `x(t)` (period 1/freq), evaluated on `times`.
fn harmonic_continuation(t: &[f64], x: &[f64], freq: f64, rate: f64, times: &[f64]) -> Series {
    let w = 2.0 * std::f64::consts::PI * freq;
    // A record shorter than two periods pins down only the fundamental: more harmonics would
    // be extrapolated wildly backwards.
    let periods = (t[t.len() - 1] - t[0]) * freq;
    let h = if periods < 2.0 { 1 } else { RUN_IN_HARMONICS.min(((rate / freq) / 4.0).floor().max(1.0) as usize) };
    let stride = (t.len() / 20_000).max(1);
    let rows: Vec<usize> = (0..t.len()).step_by(stride).collect();
    let a = DMatrix::from_fn(rows.len(), 2 * h + 1, |r, c| {
        let tt = t[rows[r]];
        if c == 0 {
            1.0
        } else {
            let k = ((c + 1) / 2) as f64;
            if c % 2 == 1 {
                (k * w * tt).cos()
            } else {
                (k * w * tt).sin()
            }
        }
    });
    let b = DVector::from_iterator(rows.len(), rows.iter().map(|&i| x[i]));
    let coef = a.svd(true, true).solve(&b, 1e-12).unwrap_or_else(|_| DVector::zeros(2 * h + 1));
    let mut s = Series::default();
    for &tt in times {
        let (mut xx, mut vv, mut aa) = (coef[0], 0.0, 0.0);
        for k in 1..=h {
            let (c, sn) = (coef[2 * k - 1], coef[2 * k]);
            let kw = k as f64 * w;
            let (co, si) = ((kw * tt).cos(), (kw * tt).sin());
            xx += c * co + sn * si;
            vv += kw * (-c * si + sn * co);
            aa += -kw * kw * (c * co + sn * si);
        }
        s.t.push(tt);
        s.x.push(xx);
        s.v.push(vv);
        s.a.push(aa);
        s.f.push(0.0);
        s.w.push(0.0);
    }
    s
}

/// The record itself continued backwards by whole periods (cubic interpolation between its
/// samples), on `times` before its start; None when it holds no whole period.
fn periodic_continuation(g: &Series, freq: f64, times: &[f64]) -> Option<Series> {
    let n = g.len();
    if n < 8 {
        return None;
    }
    let (t0, h) = (g.t[0], (g.t[n - 1] - g.t[0]) / (n - 1) as f64);
    let period = 1.0 / freq;
    let whole = ((g.t[n - 1] - t0) / period + 1e-6).floor();
    if whole < 1.0 {
        return None;
    }
    let span = whole * period;
    let mut s = Series::default();
    for &tt in times {
        let src = (tt - t0).rem_euclid(span);
        let pos = src / h;
        let j = (pos.floor() as usize).clamp(1, n - 3);
        let u = pos - j as f64;
        let w = super::verdict::lagrange4(u);
        let at = |v: &Vec<f64>| (0..4).map(|q| w[q] * v[j - 1 + q]).sum::<f64>();
        s.t.push(tt);
        s.x.push(at(&g.x));
        s.v.push(at(&g.v));
        s.a.push(at(&g.a));
        s.f.push(0.0);
        s.w.push(0.0);
    }
    Some(s)
}

fn concat(a: &Series, b: &Series) -> Series {
    let j = |p: &Vec<f64>, q: &Vec<f64>| p.iter().chain(q).copied().collect();
    Series { t: j(&a.t, &b.t), x: j(&a.x, &b.x), v: j(&a.v, &b.v), a: j(&a.a, &b.a), f: j(&a.f, &b.f), w: j(&a.w, &b.w) }
}

/// The model's force on a test's `whole` (full = true) or `fit` grid, the link models run in
/// over the pre-roll first.
fn simulate(model: &Model, p: &[f64], s: &Prepared, full: bool, out: &mut Vec<f64>) {
    let (g, pre) = if full { (&s.whole, &s.pre_whole) } else { (&s.fit, &s.pre_fit) };
    if model.connection().is_some() && !pre.is_empty() {
        let ext = concat(pre, g);
        let mut f = vec![0.0; ext.len()];
        model.force_series(p, &s.info(), &ext.t, &ext.x, &ext.v, &ext.a, &mut f);
        out.clear();
        out.extend_from_slice(&f[pre.len()..]);
    } else {
        out.resize(g.len(), 0.0);
        model.force_series(p, &s.info(), &g.t, &g.x, &g.v, &g.a, out);
    }
}

impl Prepared {
    /// What the force laws see of this test.
    pub fn info(&self) -> TestInfo {
        TestInfo { freq: self.freq }
    }
}

pub fn prepare(c: &Campaign) -> Vec<Prepared> {
    c.tests.iter().map(prepare_one).collect()
}

pub fn prepare_one(m: &Measurement) -> Prepared {
    let n = m.t.len();
    let h = 1.0 / m.rate;
    let freq = derivatives::main_frequency(&m.t, &m.x).max(1e-6);
    let d = derivatives::derivatives(&m.x, m.rate, freq);
    let hw = d.half_width;
    // The first and last m samples have one-sided windows: left out of fit and errors.
    let (lo, hi) = if n > 4 * hw + 8 { (hw, n - hw) } else { (0, n) };
    // At a velocity reversal the sign of the friction cannot be read from noisy displacement
    // (|ẋ| within 3 sd of its noise or of the friction smoothing speed): such samples are left
    // out of fits and errors too (a few per reversal).
    let noise_x = derivatives::noise_sd(&m.x);
    let band = 3.0 * (d.gain_v * noise_x).hypot(crate::effects::FRICTION_SMOOTHING_SPEED);
    let w: Vec<f64> = (0..n).map(|i| if i >= lo && i < hi && d.v[i].abs() >= band { 1.0 } else { 0.0 }).collect();
    let whole = Series { t: m.t.clone(), x: d.x, v: d.v, a: d.a, f: m.force.clone(), w };
    let slice = |v: &Vec<f64>| v[lo..hi].to_vec();
    let full =
        Series { t: slice(&whole.t), x: slice(&whole.x), v: slice(&whole.v), a: slice(&whole.a), f: slice(&whole.f), w: slice(&whole.w) };
    let per_period = m.rate / freq;
    let stride = ((n as f64 / FIT_MAX_SAMPLES as f64).ceil() as usize).min((per_period / FIT_MIN_PER_PERIOD).floor() as usize).max(1);
    let fit = whole.thin(stride);
    let periods = (RUN_IN * freq).ceil().max(1.0);
    let lead = periods / freq;
    let t0 = m.t[0];
    let times = |step: f64| -> Vec<f64> {
        let k = (lead / step).round().max(1.0) as usize;
        (0..k).map(|i| t0 - k as f64 * step + i as f64 * step).collect()
    };
    // The record's own periods where it has one whole period (exact for any periodic motion),
    // else the harmonic series of x.
    let pre = |step: f64| {
        let ts = times(step);
        periodic_continuation(&whole, freq, &ts).unwrap_or_else(|| harmonic_continuation(&whole.t, &whole.x, freq, m.rate, &ts))
    };
    // The fit grid's run-in is thinned like the fit grid (dense through reversals), so the link
    // reaches the record's start in the same state on both grids.
    let pre_whole = pre(h);
    let pre_fit = pre_whole.thin(stride);
    Prepared {
        file: m.file.clone(),
        full,
        whole,
        lo,
        fit,
        rate: m.rate,
        freq,
        half_width: hw,
        noise_force: derivatives::noise_sd(&m.force),
        noise_x,
        gain_a: d.gain_a,
        gain_v: d.gain_v,
        pre_whole,
        pre_fit,
    }
}

/// Model force on each test's grid (`full` or the thinned fit grid).
pub fn model_force(model: &Model, p: &[f64], tests: &[Prepared], full: bool) -> Vec<Vec<f64>> {
    tests
        .iter()
        .map(|s| {
            let mut out = Vec::new();
            simulate(model, p, s, full, &mut out);
            if full {
                out.drain(..s.lo);
                out.truncate(s.full.len());
            }
            out
        })
        .collect()
}

/// Which parameters are solved linearly (see module doc).
pub fn linear_mask(model: &Model) -> Vec<bool> {
    let conn = model.connection().is_some();
    let read: Vec<&str> = model.effects().iter().flat_map(|e| e.reads().iter().copied()).collect();
    let mut mask = Vec::new();
    for e in model.effects() {
        let lin = e.linear();
        for (k, spec) in e.info().params.iter().enumerate() {
            let l = lin.get(k).copied().unwrap_or(false)
                && !read.contains(&spec.name)
                && match e.law() {
                    Law::Additive => true,
                    Law::Device => !conn,
                    Law::Link | Law::Lag => false,
                };
            mask.push(l);
        }
    }
    mask
}

/// Basis columns (one per linear parameter) and the rest, on the fit grid of every test,
/// concatenated.
fn parts(model: &Model, p: &[f64], lin: &[bool], tests: &[Prepared]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let lin_idx: Vec<usize> = (0..p.len()).filter(|&j| lin[j]).collect();
    let total: usize = tests.iter().map(|s| s.fit.len()).sum();
    let mut cols = vec![Vec::with_capacity(total); lin_idx.len()];
    let mut rest = Vec::with_capacity(total);
    let mut q = p.to_vec();
    for &j in &lin_idx {
        q[j] = 0.0;
    }
    let offs = model.offsets().to_vec();
    let conn = model.connection().is_some();
    for s in tests {
        let g = &s.fit;
        let n = g.len();
        let mut r = vec![0.0; n];
        let mut c = vec![vec![0.0; n]; lin_idx.len()];
        if conn {
            simulate(model, &q, s, false, &mut r);
            for (ci, &j) in lin_idx.iter().enumerate() {
                // Only additive measurement parameters are linear here.
                let mut e = q.clone();
                e[j] = 1.0;
                let k = Kinematics::default();
                let (ei, _) = offs.iter().enumerate().rev().find(|(_, &o)| o <= j).unwrap();
                let val = model.effect_force(ei, &e, &k, &vec![None; model.effects().len()], 0);
                c[ci].iter_mut().for_each(|v| *v = val);
            }
        } else {
            let states = model.states(&q, &g.t, &g.v);
            let mut dr = vec![0.0; n]; // device part without linear parameters (delayed)
            let mut delayed_col = vec![false; lin_idx.len()];
            for (ei, e) in model.effects().iter().enumerate() {
                let np = e.info().params.len();
                let mine: Vec<(usize, usize)> =
                    lin_idx.iter().enumerate().filter(|(_, &j)| j >= offs[ei] && j < offs[ei] + np).map(|(ci, &j)| (ci, j)).collect();
                let device = e.law() == Law::Device;
                for &(ci, _) in &mine {
                    delayed_col[ci] = device;
                }
                for i in 0..n {
                    let k = Kinematics { t: g.t[i] - g.t[0], x: g.x[i], v: g.v[i], a: g.a[i], f: s.freq };
                    if mine.is_empty() {
                        let f = model.effect_force(ei, &q, &k, &states, i);
                        if device {
                            dr[i] += f;
                        } else {
                            r[i] += f;
                        }
                    } else {
                        for &(ci, j) in &mine {
                            q[j] = 1.0;
                            c[ci][i] = model.effect_force(ei, &q, &k, &states, i);
                            q[j] = 0.0;
                        }
                    }
                }
            }
            if model.delay(&q) != 0.0 || model.lowpass(&q) > 0.0 {
                // Between samples where ẋ reverses, each column's own law (as force_series does).
                let v = &g.v[..];
                let kin = |i: usize, u: f64| crate::effects::kinematics_between(&g.t, &g.x, &g.v, &g.a, i, u, g.t[0], s.freq);
                model.apply_lag_resolved(&q, &g.t, v, &mut dr, &mut |i, u| {
                    let k = kin(i, u);
                    (0..model.effects().len())
                        .filter(|&ei| model.effects()[ei].law() == Law::Device && !lin_idx.iter().any(|&j| j >= offs[ei] && j < offs[ei] + model.effects()[ei].info().params.len()))
                        .map(|ei| model.effect_force(ei, &q, &k, &states, i))
                        .sum()
                });
                for (ci, col) in c.iter_mut().enumerate() {
                    if delayed_col[ci] {
                        let j = lin_idx[ci];
                        let (ei, _) = offs.iter().enumerate().rev().find(|(_, &o)| o <= j).unwrap();
                        let mut qj = q.clone();
                        qj[j] = 1.0;
                        model.apply_lag_resolved(&q, &g.t, v, col, &mut |i, u| model.effect_force(ei, &qj, &kin(i, u), &states, i));
                    }
                }
            }
            r.iter_mut().zip(&dr).for_each(|(a, b)| *a += b);
        }
        rest.extend(r.iter().zip(&g.w).map(|(a, w)| a * w));
        for (ci, col) in c.into_iter().enumerate() {
            cols[ci].extend(col.iter().zip(&g.w).map(|(a, w)| a * w));
        }
    }
    (cols, rest)
}

/// Bounded linear least squares min |y − Φθ|², lower ≤ θ ≤ upper (active set on the bounds).
fn bounded_lls(cols: &[Vec<f64>], y: &[f64], lower: &[f64], upper: &[f64]) -> Vec<f64> {
    let k = cols.len();
    if k == 0 {
        return Vec::new();
    }
    // Gram matrix with column scaling.
    let scale: Vec<f64> = cols.iter().map(|c| c.iter().map(|v| v * v).sum::<f64>().sqrt()).collect();
    // A column without influence (all zero) is held at 0: it would make the system singular.
    let dead: Vec<bool> = scale.iter().map(|s| !(*s > 1e-300)).collect();
    let scale: Vec<f64> = scale.iter().map(|s| s.max(1e-300)).collect();
    let mut g = DMatrix::zeros(k, k);
    let mut b = DVector::zeros(k);
    for i in 0..k {
        for j in i..k {
            let s: f64 = cols[i].iter().zip(&cols[j]).map(|(a, c)| a * c).sum::<f64>() / (scale[i] * scale[j]);
            g[(i, j)] = s;
            g[(j, i)] = s;
        }
        b[i] = cols[i].iter().zip(y).map(|(a, c)| a * c).sum::<f64>() / scale[i];
    }
    let mut fixed: Vec<Option<f64>> = dead.iter().map(|d| d.then_some(0.0)).collect();
    for _ in 0..=k {
        let free: Vec<usize> = (0..k).filter(|&i| fixed[i].is_none()).collect();
        let mut theta = vec![0.0; k];
        for i in 0..k {
            if let Some(v) = fixed[i] {
                theta[i] = v * scale[i];
            }
        }
        if !free.is_empty() {
            let nf = free.len();
            let mut a = DMatrix::zeros(nf, nf);
            let mut r = DVector::zeros(nf);
            for (ii, &i) in free.iter().enumerate() {
                r[ii] = b[i] - (0..k).filter(|&j| fixed[j].is_some()).map(|j| g[(i, j)] * theta[j]).sum::<f64>();
                for (jj, &j) in free.iter().enumerate() {
                    a[(ii, jj)] = g[(i, j)];
                }
                a[(ii, ii)] += 1e-13;
            }
            let sol = solve_spd(&a, &r).unwrap_or_else(|| DVector::zeros(nf));
            for (ii, &i) in free.iter().enumerate() {
                theta[i] = sol[ii];
            }
        }
        // Convert to parameter values and fix the worst violation.
        let vals: Vec<f64> = (0..k).map(|i| theta[i] / scale[i]).collect();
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

fn targets(tests: &[Prepared]) -> Vec<f64> {
    tests.iter().flat_map(|s| s.fit.f.iter().zip(&s.fit.w).map(|(f, w)| f * w)).collect()
}

/// Projected residual at θ (linear entries replaced by their optimum): returns (θ, residual).
fn project(model: &Model, theta: &[f64], lin: &[bool], tests: &[Prepared], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (cols, rest) = parts(model, theta, lin, tests);
    let specs = model.param_specs();
    let lin_idx: Vec<usize> = (0..theta.len()).filter(|&j| lin[j]).collect();
    let target: Vec<f64> = y.iter().zip(&rest).map(|(a, b)| a - b).collect();
    let lo: Vec<f64> = lin_idx.iter().map(|&j| specs[j].1.lower).collect();
    let hi: Vec<f64> = lin_idx.iter().map(|&j| specs[j].1.upper).collect();
    let sol = bounded_lls(&cols, &target, &lo, &hi);
    let mut th = theta.to_vec();
    for (ci, &j) in lin_idx.iter().enumerate() {
        th[j] = sol[ci];
    }
    let mut r = target;
    for (ci, col) in cols.iter().enumerate() {
        let s = sol[ci];
        if s != 0.0 {
            r.iter_mut().zip(col).for_each(|(ri, c)| *ri -= s * c);
        }
    }
    (th, r)
}

fn sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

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
    fn to_z(&self, v: f64) -> f64 {
        if self.log {
            v.max(self.lo.exp()).ln()
        } else {
            v / self.scale
        }
    }
    fn from_z(&self, z: f64) -> f64 {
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
    let lin = linear_mask(model);
    let specs = model.param_specs();
    let y = targets(tests);
    let nl: Vec<usize> = (0..start.len()).filter(|&j| !lin[j]).collect();
    let mut theta: Vec<f64> = start.iter().enumerate().map(|(j, v)| v.clamp(specs[j].1.lower, specs[j].1.upper)).collect();
    let (mut th, mut r) = project(model, &theta, &lin, tests, &y);
    let mut cost = sq(&r);
    // Multi-start scan.
    for &j in search {
        if lin[j] {
            continue;
        }
        let prior = theta[j];
        for v in trial_values(specs[j].1.lower, specs[j].1.upper, prior) {
            let mut trial = th.clone();
            trial[j] = v;
            let (t2, r2) = project(model, &trial, &lin, tests, &y);
            let c2 = sq(&r2);
            if c2 < cost {
                cost = c2;
                th = t2;
                r = r2;
            }
        }
    }
    // Joint starts along valleys the scan above cannot cross (each effect names its own).
    if !search.is_empty() {
        for (e, &o) in model.effects().iter().zip(model.offsets()) {
            let np = e.info().params.len();
            for q in e.joint_trials(&th[o..o + np]) {
                let mut trial = th.clone();
                for (k, v) in q.into_iter().enumerate() {
                    trial[o + k] = v.clamp(specs[o + k].1.lower, specs[o + k].1.upper);
                }
                let (t2, r2) = project(model, &trial, &lin, tests, &y);
                let c2 = sq(&r2);
                if c2 < cost {
                    cost = c2;
                    th = t2;
                    r = r2;
                }
            }
        }
    }
    theta = th;
    if nl.is_empty() {
        return Solution { params: theta, rss: cost, iterations: 1, converged: true };
    }
    let coords: Vec<Coord> = nl.iter().map(|&j| Coord::new(specs[j].1.lower, specs[j].1.upper)).collect();
    let mut z: Vec<f64> = nl.iter().zip(&coords).map(|(&j, c)| c.to_z(theta[j])).collect();
    let set = |theta: &mut Vec<f64>, z: &[f64]| {
        for (k, &j) in nl.iter().enumerate() {
            theta[j] = coords[k].from_z(z[k]);
        }
    };
    let mut lambda = 1e-2;
    let mut converged = false;
    let mut iterations = 0;
    let m = nl.len();
    while iterations < max_iter {
        iterations += 1;
        // Forward-difference Jacobian of the projected residual.
        let mut jac: Vec<Vec<f64>> = Vec::with_capacity(m);
        for k in 0..m {
            let c = &coords[k];
            let mut step = 1e-5 * z[k].abs().max(if c.log { 1.0 } else { 1e-3 });
            if z[k] + step > c.hi {
                step = -step;
            }
            let mut zt = z.clone();
            zt[k] += step;
            let mut t2 = theta.clone();
            set(&mut t2, &zt);
            let (_, r2) = project(model, &t2, &lin, tests, &y);
            jac.push(r2.iter().zip(&r).map(|(a, b)| (a - b) / step).collect());
        }
        let mut a = DMatrix::<f64>::zeros(m, m);
        let mut g = DVector::<f64>::zeros(m);
        for i in 0..m {
            for j in i..m {
                let s: f64 = jac[i].iter().zip(&jac[j]).map(|(p, q)| p * q).sum();
                a[(i, j)] = s;
                a[(j, i)] = s;
            }
            g[i] = jac[i].iter().zip(&r).map(|(p, q)| p * q).sum::<f64>();
        }
        let mut improved = false;
        for _ in 0..12 {
            let mut aa = a.clone();
            let mut frozen = vec![false; m];
            for i in 0..m {
                aa[(i, i)] += lambda * a[(i, i)].max(1e-12 * (1.0 + a.diagonal().max()));
                // A parameter at a bound whose descent points outward stays there this step.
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
            let Some(dz) = solve_spd(&aa, &rhs) else {
                lambda *= 10.0;
                continue;
            };
            let zn: Vec<f64> = (0..m).map(|k| (z[k] + dz[k]).clamp(coords[k].lo, coords[k].hi)).collect();
            let mut t2 = theta.clone();
            set(&mut t2, &zn);
            let (t3, r3) = project(model, &t2, &lin, tests, &y);
            let c3 = sq(&r3);
            if c3.is_finite() && c3 < cost {
                let rel = (cost - c3) / cost.max(1e-300);
                let small_step = (0..m).all(|k| (zn[k] - z[k]).abs() <= 1e-8 * (1.0 + z[k].abs()));
                z = zn;
                theta = t3;
                r = r3;
                cost = c3;
                lambda = (lambda / 3.0).max(1e-9);
                improved = true;
                if rel < 1e-7 || small_step {
                    converged = true;
                }
                break;
            }
            lambda *= 4.0;
            if lambda > 1e12 {
                break;
            }
        }
        if !improved || converged {
            converged = true;
            break;
        }
    }
    Solution { params: theta, rss: cost, iterations, converged }
}

/// Effective number of independent residuals: Σ n·(1 − ρ1)/(1 + ρ1) per test (AR(1)).
pub fn effective_samples(res: &[Vec<f64>]) -> f64 {
    res.iter()
        .map(|r| {
            let n = r.len() as f64;
            let m = r.iter().sum::<f64>() / n;
            let c0: f64 = r.iter().map(|v| (v - m).powi(2)).sum();
            let c1: f64 = r.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
            let rho = if c0 > 0.0 { (c1 / c0).clamp(0.0, 0.999) } else { 0.0 };
            n * (1.0 - rho) / (1.0 + rho)
        })
        .sum::<f64>()
        .max(1.0)
}

/// Force amplitude (paper, Fig. 5): half the spread between the 0.5 % and 99.5 % points of the
/// force over whole cycles (robust to sensor noise and single spikes; the same reading is
/// applied to measured and model force).
pub fn force_amplitude(f: &[f64], rate: f64, freq: f64) -> f64 {
    let per = (rate / freq).round().max(2.0) as usize;
    let n = if f.len() >= per { (f.len() / per) * per } else { f.len() };
    let mut s: Vec<f64> = f[..n].to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| s[((n - 1) as f64 * p).round() as usize];
    0.5 * (q(0.995) - q(0.005))
}

/// LM iterations of each leave-one-test-out refit (started from the full fit; parameters the
/// force is linear in are re-solved exactly at every step).
pub const HELDOUT_ITERATIONS: usize = 6;

/// Leave one test out: each test predicted by the model refitted to the others, started from
/// `sol` (no multi-start). Fills `heldout_nrmse` of the report and of each test; NaN with one
/// test. (A one-step linearisation was tried and rejected: for links and transitions it was
/// off by 10–600×.)
pub fn add_heldout(model: &Model, tests: &[Prepared], sol: &Solution, rep: &mut FitReport) {
    if tests.len() < 2 {
        return;
    }
    let fold = |k: usize| -> (f64, f64) {
        let others: Vec<Prepared> = tests.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, s)| s.clone()).collect();
        let s = solve(model, &others, &sol.params, &[], HELDOUT_ITERATIONS);
        let t = &tests[k];
        let f = &model_force(model, &s.params, std::slice::from_ref(t), true)[0];
        let g = &t.full;
        let r: f64 = (0..g.len()).map(|i| (g.w[i] * (g.f[i] - f[i])).powi(2)).sum();
        let ff: f64 = (0..g.len()).map(|i| (g.w[i] * g.f[i]).powi(2)).sum();
        (if r.is_finite() { r } else { f64::INFINITY }, ff)
    };
    #[cfg(not(target_arch = "wasm32"))]
    let held: Vec<(f64, f64)> = {
        use rayon::prelude::*;
        (0..tests.len()).into_par_iter().map(fold).collect()
    };
    #[cfg(target_arch = "wasm32")]
    let held: Vec<(f64, f64)> = (0..tests.len()).map(fold).collect();
    for (t, (r, ff)) in rep.tests.iter_mut().zip(&held) {
        t.heldout_nrmse = (r / ff.max(1e-300)).sqrt();
    }
    rep.heldout_nrmse = (held.iter().map(|h| h.0).sum::<f64>() / held.iter().map(|h| h.1).sum::<f64>().max(1e-300)).sqrt();
}

/// Full report of a solved model: all-sample errors, per test, standard errors, warnings,
/// the noise floor by cycles and by high-pass (held-out errors: [`add_heldout`]).
pub fn report(model: &Model, tests: &[Prepared], sol: &Solution) -> FitReport {
    let p = &sol.params;
    let specs = model.param_specs();
    let full = model_force(model, p, tests, true);
    let (mut ss_res, mut ss_f) = (0.0, 0.0);
    let mut test_fits = Vec::new();
    let b_eff = model.param_names().iter().position(|n| *n == "b").map(|i| p[i]).unwrap_or(0.0);
    let c_eff = model.param_names().iter().position(|n| *n == "c2").map(|i| p[i]).unwrap_or(0.0);
    for (s, fm) in tests.iter().zip(&full) {
        let g = &s.full;
        let r: f64 = (0..g.len()).map(|i| (g.w[i] * (g.f[i] - fm[i])).powi(2)).sum();
        let ff: f64 = (0..g.len()).map(|i| (g.w[i] * g.f[i]).powi(2)).sum();
        ss_res += r;
        ss_f += ff;
        let n = g.w.iter().map(|w| w * w).sum::<f64>().max(1.0);
        let floor_var = s.noise_force.powi(2) + (b_eff * s.gain_a * s.noise_x).powi(2) + (c_eff * s.gain_v * s.noise_x).powi(2);
        let a_meas = force_amplitude(&s.full.f, s.rate, s.freq);
        let a_model = force_amplitude(fm, s.rate, s.freq);
        test_fits.push(TestFit {
            file: s.file.clone(),
            nrmse: (r / ff.max(1e-300)).sqrt(),
            amplitude_error: (a_model - a_meas).abs() / a_meas.max(1e-300),
            rms_residual: (r / n).sqrt(),
            noise_floor: floor_var.sqrt(),
            amplitude_measured: a_meas,
            amplitude_model: a_model,
            heldout_nrmse: f64::NAN,
            freq: s.freq,
            samples: n as usize,
            window: 2 * s.half_width + 1,
        });
    }
    // Jacobian of the full model on the (weighted) fit grid, all parameters, for standard errors.
    let full_res: Vec<Vec<f64>> =
        full.iter().zip(tests).map(|(fm, s)| (0..fm.len()).map(|i| s.full.w[i] * (s.full.f[i] - fm[i])).collect()).collect();
    let n_all: usize = test_fits.iter().map(|t| t.samples).sum();
    let n_fit: usize = tests.iter().map(|s| s.fit.len()).sum();
    let n_eff = effective_samples(&full_res);
    let np = p.len();
    let weighted = |fm: &[Vec<f64>]| -> Vec<f64> {
        fm.iter()
            .zip(tests)
            .flat_map(|(fm, s)| s.fit.f.iter().zip(fm).zip(&s.fit.w).map(|((a, b), w)| (a - b) * w).collect::<Vec<_>>())
            .collect()
    };
    let base = weighted(&model_force(model, p, tests, false));
    let mut jac = Vec::with_capacity(np);
    for j in 0..np {
        let (lo, hi) = (specs[j].1.lower, specs[j].1.upper);
        let mut h = 1e-6 * p[j].abs().max(1e-6 * (hi - lo).abs()).max(1e-12);
        if p[j] + h > hi {
            h = -h;
        }
        let mut q = p.clone();
        q[j] += h;
        let col = weighted(&model_force(model, &q, tests, false));
        jac.push(col.iter().zip(&base).map(|(a, b)| -(a - b) / h).collect::<Vec<f64>>());
    }
    let mut jtj = DMatrix::<f64>::zeros(np, np);
    for i in 0..np {
        for k in i..np {
            let s: f64 = jac[i].iter().zip(&jac[k]).map(|(a, b)| a * b).sum();
            jtj[(i, k)] = s;
            jtj[(k, i)] = s;
        }
    }
    let rss_fit = sq(&base);
    // Residual variance per sample; correlated residuals inflate the variance by n/n_eff.
    let s2_per_sample = ss_res / (n_all as f64 - np as f64).max(1.0) * (n_all as f64 / n_eff);
    // Scale to unit diagonal before inverting (parameters differ by 10 decades).
    let d: Vec<f64> = (0..np).map(|i| jtj[(i, i)].sqrt().max(1e-300)).collect();
    let mut scaled = jtj.clone();
    for i in 0..np {
        for k in 0..np {
            scaled[(i, k)] /= d[i] * d[k];
        }
        scaled[(i, i)] += 1e-12;
    }
    let inv = scaled.clone().try_inverse();
    let mut warnings = Vec::new();
    let mut correlations = Vec::new();
    let mut se = vec![f64::NAN; np];
    let names = model.param_names();
    if let Some(inv) = &inv {
        for i in 0..np {
            let v = inv[(i, i)] / (d[i] * d[i]) * s2_per_sample;
            se[i] = v.max(0.0).sqrt();
        }
        for i in 0..np {
            for k in i + 1..np {
                let r = inv[(i, k)] / (inv[(i, i)] * inv[(k, k)]).sqrt();
                if r.abs() > CORRELATION_WARNING && jtj[(i, i)] > 0.0 && jtj[(k, k)] > 0.0 {
                    correlations.push(Correlation { a: names[i].to_string(), b: names[k].to_string(), r });
                    warnings.push(format!(
                        "{} and {} are correlated at {:+.3}: these data cannot tell them apart well (one can trade for the other)",
                        names[i], names[k], r
                    ));
                }
            }
        }
    }
    let prior = model.prior(&model.channel().derived);
    let mut params = Vec::new();
    for j in 0..np {
        let (eff, spec) = specs[j];
        let at_bound =
            (p[j] - spec.lower).abs() <= 1e-9 * (spec.upper - spec.lower) || (p[j] - spec.upper).abs() <= 1e-9 * (spec.upper - spec.lower);
        if jtj[(j, j)] <= 1e-300 * (1.0 + rss_fit) {
            warnings.push(format!("{} ({eff}) has no influence on these data and is not identified", spec.name));
        } else if at_bound && spec.lower != 0.0 {
            warnings.push(format!("{} ({eff}) sits at its bound {}", spec.name, p[j]));
        }
        params.push(ParamFit {
            name: spec.name.to_string(),
            effect: eff.to_string(),
            unit: spec.unit.to_string(),
            value: p[j],
            std_error: se[j],
            prior: prior[j],
            lower: spec.lower,
            upper: spec.upper,
            at_bound,
        });
    }
    if model.contains("inertance") {
        warnings.push(
            "b includes any moving mass of the fixture and rod end: on force–displacement data it cannot be told apart from inertance"
                .into(),
        );
    }
    let samples = n_all;
    // Noise floor: cycle-to-cycle variation of this fit's residual, high-pass as cross-check.
    let highpass: Vec<f64> = test_fits.iter().map(|t| t.noise_floor).collect();
    let res = super::verdict::residuals(tests, &full);
    let (noise, _) = super::verdict::noise_floor(tests, &res, &highpass);
    for (t, tn) in test_fits.iter_mut().zip(&noise.tests) {
        t.noise_floor = tn.sigma();
    }
    let heldout_nrmse = f64::NAN; // filled by `add_heldout` where it is wanted
    FitReport {
        effects: model.ids().iter().map(|s| s.to_string()).collect(),
        params,
        nrmse: (ss_res / ss_f.max(1e-300)).sqrt(),
        noise_floor: noise.nrmse,
        heldout_nrmse,
        noise,
        rss: ss_res,
        samples,
        fit_samples: n_fit,
        effective_samples: n_eff,
        fit_rss: rss_fit,
        iterations: sol.iterations,
        converged: sol.converged,
        tests: test_fits,
        correlations,
        warnings,
    }
}
