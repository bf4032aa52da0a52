//! A test ready to fit: x, ẋ, ẍ by a swappable [`Differentiator`] (the campaign's
//! [`crate::identify::DerivativeMethod`], `auto` by default), noise measured, a thinned copy
//! for the fit, and the run-in for models with a link.
use super::{FIT_MAX_SAMPLES, FIT_MIN_PER_PERIOD};
use crate::effects::{Model, Motion, TangentRole, TestInfo};
use crate::identify::derivatives::{self, Differentiator};
use crate::identify::measurement::Measurement;
use crate::identify::period::{self, Periodicity};
use crate::identify::Campaign;
use nalgebra::{DMatrix, DVector};
use std::sync::Arc;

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
    /// Main frequency of the displacement, Hz (the best sine's: derivative windows, thinning,
    /// the laws' `f`).
    pub freq: f64,
    /// The test's kind and the period it repeats at, from the displacement's autocorrelation
    /// ([`period::periodicity`]): the period of the cycle differences and the run-in.
    pub periodicity: Periodicity,
    pub half_width: usize,
    /// How ẋ, ẍ were read ([`derivatives::SAVITZKY_GOLAY`] or [`derivatives::BUTTERWORTH`]) and
    /// why, in a sentence.
    pub derivative_method: String,
    pub derivative_note: String,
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
    /// The motion (fit grid) of every test of the campaign in the order loaded, shared by its
    /// tests, and this test's place in it: the tests before it are [`TestInfo::before`].
    pub campaign: Arc<[Motion]>,
    pub index: usize,
}

/// Least duration of the run-in before a record for models with a link ([`crate::effects::link::RUN_IN`]).
pub use crate::effects::link::RUN_IN;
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
            let k = c.div_ceil(2) as f64;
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
        s.f.push(f64::NAN);
        s.w.push(0.0);
    }
    s
}

/// The record itself continued backwards by whole periods of 1/`freq` (the record's own period,
/// [`Prepared::cycle_frequency`]; cubic interpolation between its samples), on `times` before
/// its start; None when it holds no whole period.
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
        let w = crate::identify::noise::lagrange4(u);
        let at = |v: &Vec<f64>| (0..4).map(|q| w[q] * v[j - 1 + q]).sum::<f64>();
        s.t.push(tt);
        s.x.push(at(&g.x));
        s.v.push(at(&g.v));
        s.a.push(at(&g.a));
        s.f.push(at(&g.f));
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
pub(super) fn simulate(model: &Model, p: &[f64], s: &Prepared, full: bool, out: &mut Vec<f64>) {
    let (g, pre) = if full { (&s.whole, &s.pre_whole) } else { (&s.fit, &s.pre_fit) };
    if model.connection().is_some() && !pre.is_empty() {
        let ext = concat(pre, g);
        let mut f = vec![0.0; ext.len()];
        model.force_series(p, &TestInfo { measured: &ext.f, ..s.info() }, &ext.t, &ext.x, &ext.v, &ext.a, &mut f);
        out.clear();
        out.extend_from_slice(&f[pre.len()..]);
    } else {
        out.resize(g.len(), 0.0);
        model.force_series(p, &TestInfo { measured: &g.f, ..s.info() }, &g.t, &g.x, &g.v, &g.a, out);
    }
}

/// [`simulate`] on the fit grid of a model with a link, with the force's derivative with
/// respect to each parameter of `roles` ([`Model::force_series_tangents`]) in `sens`.
pub(super) fn simulate_tangents(
    model: &Model,
    p: &[f64],
    s: &Prepared,
    roles: &[(TangentRole, f64)],
    out: &mut Vec<f64>,
    sens: &mut Vec<Vec<f64>>,
) {
    let ext = concat(&s.pre_fit, &s.fit);
    let (n, skip) = (ext.len(), s.pre_fit.len());
    let mut f = vec![0.0; n];
    let mut d = vec![vec![0.0; n]; roles.len()];
    model.force_series_tangents(p, roles, &TestInfo { measured: &ext.f, ..s.info() }, [&ext.t, &ext.x, &ext.v, &ext.a], &mut f, &mut d);
    out.clear();
    out.extend_from_slice(&f[skip..]);
    sens.clear();
    sens.extend(d.into_iter().map(|c| c[skip..].to_vec()));
}

impl Prepared {
    /// Repeats per second of the record's period: exactly [`Prepared::freq`] for a record
    /// repeating at its main sine's period, None for a non-periodic one.
    pub fn cycle_frequency(&self) -> Option<f64> {
        self.periodicity.frequency(self.freq)
    }
    /// What the force laws see of this test.
    pub fn info(&self) -> TestInfo<'_> {
        TestInfo { freq: self.freq, before: &self.campaign[..self.index.min(self.campaign.len())], measured: &[] }
    }
}

/// Every test of the campaign, derivatives by the campaign's method (`auto` by default).
pub fn prepare(c: &Campaign) -> Vec<Prepared> {
    prepare_with(c, &c.derivatives)
}

/// Every test of the campaign, derivatives by `diff`; each knows the tests before it.
pub fn prepare_with(c: &Campaign, diff: &dyn Differentiator) -> Vec<Prepared> {
    let mut tests: Vec<Prepared> = c.tests.iter().map(|m| prepare_one_with(m, diff)).collect();
    let campaign: Arc<[Motion]> = tests.iter().map(|s| Motion::new(s.fit.t.clone(), s.fit.v.clone())).collect();
    for (k, s) in tests.iter_mut().enumerate() {
        s.campaign = campaign.clone();
        s.index = k;
    }
    tests
}

pub fn prepare_one(m: &Measurement) -> Prepared {
    prepare_one_with(m, &crate::identify::DerivativeMethod::Auto)
}

pub fn prepare_one_with(m: &Measurement, diff: &dyn Differentiator) -> Prepared {
    let n = m.t.len();
    let h = 1.0 / m.rate;
    let freq = derivatives::main_frequency(&m.t, &m.x).max(1e-6);
    let mut d = diff.derivatives(&m.x, m.rate, freq);
    let hw = d.half_width;
    let (derivative_method, derivative_note) = (std::mem::take(&mut d.method), std::mem::take(&mut d.note));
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
    let periodicity = period::periodicity(&m.t, &m.x, freq);
    let cycles = periodicity.frequency(freq);
    // Whole periods of the record's own period (of the main sine's for a non-periodic record).
    let per_second = cycles.unwrap_or(freq);
    let periods = (RUN_IN * per_second).ceil().max(1.0);
    let lead = periods / per_second;
    let t0 = m.t[0];
    let times = |step: f64| -> Vec<f64> {
        let k = (lead / step).round().max(1.0) as usize;
        (0..k).map(|i| t0 - k as f64 * step + i as f64 * step).collect()
    };
    // The record's own periods where it has one whole period (exact for any periodic motion),
    // else (a non-periodic record) the harmonic series of x.
    let pre = |step: f64| {
        let ts = times(step);
        cycles
            .and_then(|c| periodic_continuation(&whole, c, &ts))
            .unwrap_or_else(|| harmonic_continuation(&whole.t, &whole.x, freq, m.rate, &ts))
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
        periodicity,
        half_width: hw,
        derivative_method,
        derivative_note,
        noise_force: derivatives::noise_sd(&m.force),
        noise_x,
        gain_a: d.gain_a,
        gain_v: d.gain_v,
        pre_whole,
        pre_fit,
        campaign: Arc::from([]),
        index: 0,
    }
}

/// Model force on each test's grid (`full` or the thinned fit grid).
pub fn model_force(model: &Model, p: &[f64], tests: &[Prepared], full: bool) -> Vec<Vec<f64>> {
    let one = |s: &Prepared| {
        let mut out = Vec::new();
        simulate(model, p, s, full, &mut out);
        if full {
            out.drain(..s.lo);
            out.truncate(s.full.len());
        }
        out
    };
    // Natively the tests run in parallel (each depends on itself alone).
    #[cfg(not(target_arch = "wasm32"))]
    {
        use rayon::prelude::*;
        tests.par_iter().map(one).collect()
    }
    #[cfg(target_arch = "wasm32")]
    {
        tests.iter().map(one).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_test_sees_the_motion_of_the_tests_loaded_before_it() {
        let sine = |f: f64, file: &str| {
            let t: Vec<f64> = (0..1500).map(|i| i as f64 / 1000.0).collect();
            let x: Vec<f64> = t.iter().map(|t| 0.01 * (2.0 * std::f64::consts::PI * f * t).sin()).collect();
            Measurement::from_arrays(file, t, x.clone(), x.iter().map(|x| 1e5 * x).collect()).unwrap()
        };
        let c = Campaign::new(vec![sine(2.0, "a.csv"), sine(5.0, "b.csv"), sine(3.0, "c.csv")]);
        let tests = prepare(&c);
        for (k, s) in tests.iter().enumerate() {
            let before = s.info().before;
            assert_eq!(before.len(), k);
            for (m, earlier) in before.iter().zip(&tests) {
                assert_eq!((&m.t, &m.v), (&earlier.fit.t, &earlier.fit.v));
            }
        }
        // A test prepared on its own has no tests before it.
        assert!(prepare_one(&c.tests[2]).info().before.is_empty());
    }
}
