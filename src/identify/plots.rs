//! Where the model fails: the curves a person reads to find the missing physics, as plain
//! arrays for the page (each curve decimated to ≤ [`PLOT_MAX_POINTS`] points).
use super::derivatives::solve_spd;
use super::fit::{self, Prepared};
use super::{Campaign, FitReport};
use crate::effects::Model;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

pub const PLOT_MAX_POINTS: usize = 2000;
/// Lags of the residual autocorrelation shown (whiteness test).
pub const WHITENESS_LAGS: usize = 30;
/// Harmonics of the test frequency in the residual spectrum.
pub const HARMONICS: usize = 7;

/// Equivalent linear device of one test by harmonic balance: F ≈ b_eq·ẍ + c_eq·ẋ + F0 over
/// whole cycles (least squares on the record).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Equivalent {
    pub file: String,
    pub freq: f64,
    /// Peak piston speed of the test, m/s.
    pub peak_speed: f64,
    pub b_measured: f64,
    pub c_measured: f64,
    pub b_model: f64,
    pub c_model: f64,
}

/// Residual autocorrelation and a portmanteau test (Ljung–Box, lags 1..WHITENESS_LAGS).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Whiteness {
    pub acf: Vec<f64>,
    /// ±1.96/sqrt(n): white noise stays inside 95 % of the time.
    pub band: f64,
    pub fraction_outside: f64,
    pub ljung_box_q: f64,
    /// 1 % critical value of χ² with WHITENESS_LAGS degrees of freedom.
    pub critical_q: f64,
    pub white: bool,
}

/// One cycle of a test (drift over a long test).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    pub index: usize,
    pub t_mid: f64,
    pub rms_residual: f64,
    pub c_eq_measured: f64,
    pub c_eq_model: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestPlots {
    pub file: String,
    pub freq: f64,
    /// Decimated samples (same indexes for every array).
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    pub measured: Vec<f64>,
    pub model: Vec<f64>,
    pub residual: Vec<f64>,
    pub equivalent: Equivalent,
    /// Residual amplitude at k·f, k = 1..HARMONICS, N.
    pub residual_harmonics: Vec<f64>,
    pub whiteness: Whiteness,
    pub cycles: Vec<Cycle>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticPlots {
    pub effects: Vec<String>,
    pub tests: Vec<TestPlots>,
    /// b_eq(ω), c_eq(ω) of every test, sorted by frequency.
    pub equivalent: Vec<Equivalent>,
}

/// Least-squares F ≈ b·a + c·v + F0 on samples [from, to).
pub fn harmonic_balance(a: &[f64], v: &[f64], f: &[f64]) -> (f64, f64) {
    let n = f.len();
    let mut g = DMatrix::<f64>::zeros(3, 3);
    let mut r = DVector::<f64>::zeros(3);
    for i in 0..n {
        let z = [a[i], v[i], 1.0];
        for p in 0..3 {
            r[p] += z[p] * f[i];
            for q in 0..3 {
                g[(p, q)] += z[p] * z[q];
            }
        }
    }
    let s: Vec<f64> = (0..3).map(|i| g[(i, i)].sqrt().max(1e-300)).collect();
    for p in 0..3 {
        r[p] /= s[p];
        for q in 0..3 {
            g[(p, q)] /= s[p] * s[q];
        }
        g[(p, p)] += 1e-12;
    }
    match solve_spd(&g, &r) {
        Some(x) => (x[0] / s[0], x[1] / s[1]),
        None => (f64::NAN, f64::NAN),
    }
}

/// Whole-cycle span of a test (to keep harmonic balance unbiased).
fn cycle_span(s: &Prepared) -> usize {
    let per = (s.rate / s.freq).round() as usize;
    if per == 0 || per > s.full.len() {
        return s.full.len();
    }
    (s.full.len() / per) * per
}

pub fn equivalent(s: &Prepared, model_f: &[f64]) -> Equivalent {
    let n = cycle_span(s);
    let g = &s.full;
    let (bm, cm) = harmonic_balance(&g.a[..n], &g.v[..n], &g.f[..n]);
    let (bo, co) = harmonic_balance(&g.a[..n], &g.v[..n], &model_f[..n]);
    let peak = g.v.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Equivalent { file: s.file.clone(), freq: s.freq, peak_speed: peak, b_measured: bm, c_measured: cm, b_model: bo, c_model: co }
}

fn decimate<T: Copy>(v: &[T], stride: usize) -> Vec<T> {
    v.iter().step_by(stride).copied().collect()
}

pub fn whiteness(r: &[f64]) -> Whiteness {
    let n = r.len() as f64;
    let m = r.iter().sum::<f64>() / n;
    let c0: f64 = r.iter().map(|v| (v - m).powi(2)).sum::<f64>().max(1e-300);
    let lags = WHITENESS_LAGS.min(r.len().saturating_sub(2));
    let acf: Vec<f64> = (1..=lags).map(|k| r.windows(k + 1).map(|w| (w[0] - m) * (w[k] - m)).sum::<f64>() / c0).collect();
    let band = 1.96 / n.sqrt();
    let outside = acf.iter().filter(|a| a.abs() > band).count() as f64 / acf.len().max(1) as f64;
    let q: f64 = n * (n + 2.0) * acf.iter().enumerate().map(|(k, a)| a * a / (n - (k + 1) as f64)).sum::<f64>();
    // χ²(30) 1 % point.
    let critical = 50.89;
    Whiteness { acf, band, fraction_outside: outside, ljung_box_q: q, critical_q: critical, white: q < critical }
}

fn harmonics(t: &[f64], r: &[f64], freq: f64, n: usize) -> Vec<f64> {
    (1..=HARMONICS)
        .map(|k| {
            let w = 2.0 * PI * freq * k as f64;
            let (mut s, mut c) = (0.0, 0.0);
            for i in 0..n {
                s += r[i] * (w * t[i]).sin();
                c += r[i] * (w * t[i]).cos();
            }
            2.0 * (s * s + c * c).sqrt() / n.max(1) as f64
        })
        .collect()
}

pub fn diagnostics_cycles(s: &Prepared, model_f: &[f64]) -> Vec<Cycle> {
    let per = (s.rate / s.freq).round() as usize;
    let g = &s.full;
    if per < 8 || g.len() / per < 2 {
        return Vec::new();
    }
    let count = g.len() / per;
    let step = (count / 200).max(1);
    (0..count)
        .step_by(step)
        .map(|c| {
            let (a, b) = (c * per, (c + 1) * per);
            let rms = (g.f[a..b].iter().zip(&model_f[a..b]).map(|(p, q)| (p - q).powi(2)).sum::<f64>() / per as f64).sqrt();
            let (_, cm) = harmonic_balance(&g.a[a..b], &g.v[a..b], &g.f[a..b]);
            let (_, co) = harmonic_balance(&g.a[a..b], &g.v[a..b], &model_f[a..b]);
            Cycle { index: c, t_mid: 0.5 * (g.t[a] + g.t[b - 1]), rms_residual: rms, c_eq_measured: cm, c_eq_model: co }
        })
        .collect()
}

/// The plots for `model` with the fitted parameters of `report`.
pub fn diagnostics(campaign: &Campaign, model: &Model, report: &FitReport) -> DiagnosticPlots {
    let tests = fit::prepare(campaign);
    let model = &model.for_tests(tests.len());
    let p = super::merge_start(model, &report.named());
    let forces = fit::model_force(model, &p, &tests, true);
    plots_for(model, &tests, &forces)
}

pub(crate) fn plots_for(model: &Model, tests: &[Prepared], forces: &[Vec<f64>]) -> DiagnosticPlots {
    let mut out = Vec::new();
    let mut eqs = Vec::new();
    for (s, fm) in tests.iter().zip(forces) {
        let g = &s.full;
        let res: Vec<f64> = g.f.iter().zip(fm).map(|(a, b)| a - b).collect();
        let stride = g.len().div_ceil(PLOT_MAX_POINTS).max(1);
        let eq = equivalent(s, fm);
        eqs.push(eq.clone());
        let span = cycle_span(s);
        out.push(TestPlots {
            file: s.file.clone(),
            freq: s.freq,
            t: decimate(&g.t, stride),
            x: decimate(&g.x, stride),
            v: decimate(&g.v, stride),
            a: decimate(&g.a, stride),
            measured: decimate(&g.f, stride),
            model: decimate(fm, stride),
            residual: decimate(&res, stride),
            equivalent: eq,
            residual_harmonics: harmonics(&g.t, &res, s.freq, span),
            whiteness: whiteness(&res),
            cycles: diagnostics_cycles(s, fm),
        });
    }
    crate::sorting::sort_by_f64(&mut eqs, |e| e.freq);
    DiagnosticPlots { effects: model.ids().iter().map(|s| s.to_string()).collect(), tests: out, equivalent: eqs }
}
