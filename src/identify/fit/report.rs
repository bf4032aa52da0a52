//! What a solved model is worth: all-sample errors per test, standard errors, warnings, the
//! noise floor, effective sample count and the leave-one-test-out (held-out) errors.
use super::linear::sq;
use super::linear::Seeds;
use super::lm::{first_points, solve_seeded, Jacobian, Solution};
use super::prepare::{model_force, simulate_tangents, Prepared};
use super::CORRELATION_WARNING;
use crate::effects::{parameter_step, Kinematics, LawKind, Model, TangentRole};
use crate::identify::period::TestKind;
use crate::identify::{noise, Correlation, FitReport, ParamFit, TestFit};
use nalgebra::{DMatrix, DVector};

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
    crate::sorting::sort_floats(&mut s);
    let q = |p: f64| s[((n - 1) as f64 * p).round() as usize];
    0.5 * (q(0.995) - q(0.005))
}

/// LM iterations of each leave-one-test-out refit with a Jacobian by differences at every
/// iteration ([`Folds::Differences`]; started from the full fit; parameters the force is linear
/// in are re-solved exactly at every step).
pub const HELDOUT_ITERATIONS: usize = 6;
/// LM iterations of each refit with secant updates ([`Folds::Secant`], the default): one
/// Jacobian by differences, then one model evaluation per iteration.
pub const HELDOUT_SECANT_ITERATIONS: usize = 12;

/// How each leave-one-test-out refit is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Folds {
    /// [`HELDOUT_ITERATIONS`] LM iterations, each with a Jacobian by differences.
    Differences,
    /// [`HELDOUT_SECANT_ITERATIONS`] LM iterations, Broyden updates of the first Jacobian
    /// ([`Jacobian::Secant`]): the refit starts next to its optimum, so the Jacobian barely
    /// changes. Within [`HELDOUT_SECANT_TOLERANCE`] of [`Folds::Differences`] (tests/identify_diagnosis.rs).
    Secant,
}

/// Largest relative difference of a held-out NRMSE by [`Folds::Secant`] from [`Folds::Differences`]
/// the tests accept.
pub const HELDOUT_SECANT_TOLERANCE: f64 = 0.02;

/// Leave one test out: each test predicted by the model refitted to the others, started from
/// `sol` (no multi-start). Fills `heldout_nrmse` of the report and of each test; with one
/// test, contiguous blocks of it are held out instead ([`add_heldout_blocks`]). (A one-step linearisation was tried and rejected: for links and transitions it was
/// off by 10–600×; the secant refits simulate every step.)
pub fn add_heldout(model: &Model, tests: &[Prepared], sol: &Solution, rep: &mut FitReport) {
    add_heldout_with(model, tests, sol, rep, Folds::Secant)
}

/// [`add_heldout`] with the refits solved as `folds` says.
pub fn add_heldout_with(model: &Model, tests: &[Prepared], sol: &Solution, rep: &mut FitReport, folds: Folds) {
    if tests.len() == 1 {
        return add_heldout_blocks(model, &tests[0], sol, rep, folds);
    }
    if tests.len() < 2 {
        return;
    }
    // Every fold starts at the full fit: each test's part of the model at the start and at the
    // first Jacobian's points is computed once for all folds.
    let all: Vec<&Prepared> = tests.iter().collect();
    let seeds = Seeds::new(model, &all, &first_points(model, &sol.params));
    let fold = |k: usize| -> (f64, f64) {
        let others: Vec<&Prepared> = tests.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, s)| s).collect();
        let s = match folds {
            Folds::Differences => solve_seeded(model, &others, &sol.params, &[], HELDOUT_ITERATIONS, Jacobian::Differences, Some(&seeds)),
            Folds::Secant => solve_seeded(model, &others, &sol.params, &[], HELDOUT_SECANT_ITERATIONS, Jacobian::Secant, Some(&seeds)),
        };
        let t = &tests[k];
        let f = &held_out_force(model, s.params, t);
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

/// Test `t`'s own values (`own`, flat indexes) set to 0 in `params`; the force there (all samples
/// with `full`, else the fit grid), and each own value's column: the force at 1 minus the force
/// at 0 (the force is linear in them: a per-test zero, a per-test gain).
fn own_columns(model: &Model, params: &mut [f64], t: &Prepared, own: &[usize], full: bool) -> (Vec<f64>, Vec<Vec<f64>>) {
    let force = |p: &[f64]| model_force(model, p, std::slice::from_ref(t), full).swap_remove(0);
    for &j in own {
        params[j] = 0.0;
    }
    let f0 = force(params);
    let cols = own
        .iter()
        .map(|&j| {
            let mut q = params.to_vec();
            q[j] = 1.0;
            force(&q).iter().zip(&f0).map(|(a, b)| a - b).collect()
        })
        .collect();
    (f0, cols)
}

/// Weighted least squares of `f − f0` on `cols` over the samples of `g`.
fn solve_columns(g: &super::prepare::Series, f0: &[f64], cols: &[Vec<f64>]) -> Option<DVector<f64>> {
    let n = g.len().min(f0.len());
    let a = DMatrix::from_fn(n, cols.len(), |i, c| g.w[i] * cols[c][i]);
    let y = DVector::from_iterator(n, (0..n).map(|i| g.w[i] * (g.f[i] - f0[i])));
    a.svd(true, true).solve(&y, 1e-12).ok()
}

/// The model force over all samples of held-out test `t` at `params` fitted without it: the
/// parameters that are the test's own (a per-test load-cell zero or gain,
/// [`Model::per_test_params`]) are fitted on it alone, the rest held, as a tare before the test
/// would give them.
fn held_out_force(model: &Model, mut params: Vec<f64>, t: &Prepared) -> Vec<f64> {
    let own = model.per_test_params(t.index);
    if own.is_empty() {
        return model_force(model, &params, std::slice::from_ref(t), true).swap_remove(0);
    }
    let (f0, mut cols) = own_columns(model, &mut params, t, &own, true);
    // The first test's gain is the one the others' are read against: with per-test gains, a
    // scale of its force is its own too (its zero is 0 in f0).
    if t.index == 0 && model.effects().iter().any(|e| e.per_test() && e.law().kind() == crate::effects::LawKind::Lag) {
        cols.push(f0.clone());
    }
    let Some(c) = solve_columns(&t.full, &f0, &cols) else { return f0 };
    (0..f0.len()).map(|i| f0[i] + (0..cols.len()).map(|q| c[q] * cols[q][i]).sum::<f64>()).collect()
}

/// `params` with each test's own values of the per-test effects ([`Model::per_test_params`],
/// those of tests 2…n) solved on that test alone on the fit grid, everything else held, within
/// their bounds. The screen of a per-test candidate: the device as the current model fitted
/// it, only the nuisance per test fitted.
pub fn per_test_values(model: &Model, mut params: Vec<f64>, tests: &[Prepared]) -> Vec<f64> {
    let specs = model.param_specs();
    for t in tests.iter().filter(|t| t.index > 0) {
        let own = model.per_test_params(t.index);
        if own.is_empty() {
            continue;
        }
        let (f0, cols) = own_columns(model, &mut params, t, &own, false);
        if let Some(c) = solve_columns(&t.fit, &f0, &cols) {
            for (q, &j) in own.iter().enumerate() {
                params[j] = c[q].clamp(specs[j].1.lower, specs[j].1.upper);
            }
        }
    }
    params
}

/// Contiguous blocks of a single record held out in turn ([`add_heldout_blocks`]).
pub const HELDOUT_BLOCKS: usize = 4;
/// Samples either side of a held-out block left out of its refit too, as a share of the
/// record (at least one period): neighbouring samples share noise colour and a link's state.
pub const HELDOUT_GAP: f64 = 0.02;

/// One record: each of [`HELDOUT_BLOCKS`] contiguous time blocks predicted by the model
/// refitted to the rest, a gap either side left out (Bergmeir & Benítez, "On the use of
/// cross-validation for time series predictor evaluation", 2012). The whole record is still
/// simulated (a link keeps its state); only the weights change.
fn add_heldout_blocks(model: &Model, t: &Prepared, sol: &Solution, rep: &mut FitReport, folds: Folds) {
    let (Some(&t0), Some(&t1)) = (t.full.t.first(), t.full.t.last()) else { return };
    let span = t1 - t0;
    if span <= 0.0 {
        return;
    }
    let gap = (HELDOUT_GAP * span).max(1.0 / t.freq.max(1e-6)).min(0.1 * span);
    let block = |k: usize| (t0 + k as f64 * span / HELDOUT_BLOCKS as f64, t0 + (k + 1) as f64 * span / HELDOUT_BLOCKS as f64);
    let fold = |k: usize| -> (f64, f64) {
        let (a, b) = block(k);
        let mut train = t.clone();
        for (w, &ti) in train.fit.w.iter_mut().zip(&t.fit.t) {
            if ti >= a - gap && ti <= b + gap {
                *w = 0.0;
            }
        }
        let s = match folds {
            Folds::Differences => solve_seeded(model, &[&train], &sol.params, &[], HELDOUT_ITERATIONS, Jacobian::Differences, None),
            Folds::Secant => solve_seeded(model, &[&train], &sol.params, &[], HELDOUT_SECANT_ITERATIONS, Jacobian::Secant, None),
        };
        let f = &model_force(model, &s.params, std::slice::from_ref(t), true)[0];
        let g = &t.full;
        let inside = |i: usize| g.t[i] >= a && (g.t[i] < b || k + 1 == HELDOUT_BLOCKS);
        let r: f64 = (0..g.len()).filter(|&i| inside(i)).map(|i| (g.w[i] * (g.f[i] - f[i])).powi(2)).sum();
        let ff: f64 = (0..g.len()).filter(|&i| inside(i)).map(|i| (g.w[i] * g.f[i]).powi(2)).sum();
        (if r.is_finite() { r } else { f64::INFINITY }, ff)
    };
    #[cfg(not(target_arch = "wasm32"))]
    let held: Vec<(f64, f64)> = {
        use rayon::prelude::*;
        (0..HELDOUT_BLOCKS).into_par_iter().map(fold).collect()
    };
    #[cfg(target_arch = "wasm32")]
    let held: Vec<(f64, f64)> = (0..HELDOUT_BLOCKS).map(fold).collect();
    let (r, ff) = held.iter().fold((0.0, 0.0), |acc, h| (acc.0 + h.0, acc.1 + h.1));
    rep.heldout_nrmse = (r / ff.max(1e-300)).sqrt();
    if let Some(test) = rep.tests.first_mut() {
        test.heldout_nrmse = rep.heldout_nrmse;
    }
}

/// Full report of a solved model: all-sample errors, per test, standard errors, warnings,
/// the noise floor by cycles and by high-pass (held-out errors: [`add_heldout`]).
pub fn report(model: &Model, tests: &[Prepared], sol: &Solution) -> FitReport {
    report_forces(model, tests, sol).0
}

/// [`report`] and the model force over all samples of each test it was computed from.
pub fn report_forces(model: &Model, tests: &[Prepared], sol: &Solution) -> (FitReport, Vec<Vec<f64>>) {
    report_forces_laps(model, tests, sol, &mut |_| {})
}

/// [`report_forces`], calling `lap(stage)` as each stage ends (`forces`, `standard errors`,
/// `noise floor`): the profile's stopwatch.
pub fn report_forces_laps(
    model: &Model,
    tests: &[Prepared],
    sol: &Solution,
    lap: &mut dyn FnMut(&'static str),
) -> (FitReport, Vec<Vec<f64>>) {
    let p = &sol.params;
    let full = model_force(model, p, tests, true);
    let (mut test_fits, ss_res, ss_f) = test_fits(model, tests, p, &full);
    lap("forces");
    let full_res: Vec<Vec<f64>> =
        full.iter().zip(tests).map(|(fm, s)| (0..fm.len()).map(|i| s.full.w[i] * (s.full.f[i] - fm[i])).collect()).collect();
    let n_all: usize = test_fits.iter().map(|t| t.samples).sum();
    let n_fit: usize = tests.iter().map(|s| s.fit.len()).sum();
    let n_eff = effective_samples(&full_res);
    let np = p.len();
    let (jtj, rss_fit) = normal_matrix(model, tests, p);
    // Residual variance per sample; correlated residuals inflate the variance by n/n_eff.
    let s2_per_sample = ss_res / (n_all as f64 - np as f64).max(1.0) * (n_all as f64 / n_eff);
    let (se, correlations, mut warnings) = standard_errors(model, &jtj, s2_per_sample);
    let params = param_fits(model, p, &jtj, rss_fit, &se, &mut warnings);
    for e in model.effects() {
        if let Some((other, why)) = e.confounded_with() {
            warnings.push(format!("{} cannot be told apart from a {other} on force–displacement data: {why}", e.info().id));
        }
    }
    let samples = n_all;
    lap("standard errors");
    // Noise floor: cycle-to-cycle variation of this fit's residual, high-pass as cross-check.
    let highpass: Vec<f64> = test_fits.iter().map(|t| t.noise_floor).collect();
    let res = noise::residuals(tests, &full);
    let (noise, _) = noise::noise_floor(tests, &res, &highpass);
    for (t, tn) in test_fits.iter_mut().zip(&noise.tests) {
        t.noise_floor = tn.sigma();
    }
    lap("noise floor");
    let heldout_nrmse = f64::NAN; // filled by `add_heldout` where it is wanted
    let rep = FitReport {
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
    };
    (rep, full)
}

/// Errors of each test over all samples (`full`: the model force there), the high-pass noise
/// floor as `noise_floor`; with the residual and force sums of squares over all tests.
fn test_fits(model: &Model, tests: &[Prepared], p: &[f64], full: &[Vec<f64>]) -> (Vec<TestFit>, f64, f64) {
    let (mut ss_res, mut ss_f) = (0.0, 0.0);
    let mut test_fits = Vec::new();
    let b_eff = model.param_names().iter().position(|n| *n == "b").map(|i| p[i]).unwrap_or(0.0);
    let c_eff = model.param_names().iter().position(|n| *n == "c2").map(|i| p[i]).unwrap_or(0.0);
    for (s, fm) in tests.iter().zip(full) {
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
            derivatives: s.derivative_method.clone(),
            derivatives_note: s.derivative_note.clone(),
            repeats: (s.periodicity.kind != TestKind::Sine || !s.periodicity.acf_peak.is_finite()).then(|| s.periodicity.clone()),
        });
    }
    (test_fits, ss_res, ss_f)
}

/// JᵀJ of the full model's weighted residual on the fit grid, all parameters (forward
/// differences), for standard errors; with that residual's sum of squares.
fn normal_matrix(model: &Model, tests: &[Prepared], p: &[f64]) -> (DMatrix<f64>, f64) {
    let specs = model.param_specs();
    let np = p.len();
    let weighted = |fm: &[Vec<f64>]| -> Vec<f64> {
        fm.iter()
            .zip(tests)
            .flat_map(|(fm, s)| s.fit.f.iter().zip(fm).zip(&s.fit.w).map(|((a, b), w)| (a - b) * w).collect::<Vec<_>>())
            .collect()
    };
    let base = weighted(&model_force(model, p, tests, false));
    let tangents = tangent_columns(model, tests, p);
    let column = |j: usize| -> Vec<f64> {
        if let Some(col) = tangents.as_ref().and_then(|t| t[j].clone()) {
            return col;
        }
        let (lo, hi) = (specs[j].1.lower, specs[j].1.upper);
        let mut h = 1e-6 * p[j].abs().max(1e-6 * (hi - lo).abs()).max(1e-12);
        if p[j] + h > hi {
            h = -h;
        }
        let mut q = p.to_vec();
        q[j] += h;
        let col = weighted(&model_force(model, &q, tests, false));
        col.iter().zip(&base).map(|(a, b)| -(a - b) / h).collect()
    };
    #[cfg(not(target_arch = "wasm32"))]
    let cols: Vec<Vec<f64>> = {
        use rayon::prelude::*;
        (0..np).into_par_iter().map(column).collect()
    };
    #[cfg(target_arch = "wasm32")]
    let cols: Vec<Vec<f64>> = (0..np).map(column).collect();
    let jac = DMatrix::from_fn(base.len(), np, |i, j| cols[j][i]);
    (jac.tr_mul(&jac), sq(&base))
}

/// Per parameter, the weighted force's derivative w·∂F/∂θ on the fit grid of every test
/// (concatenated) where the link integrator's sensitivities cover it (None for the others;
/// None altogether without a link).
fn tangent_columns(model: &Model, tests: &[Prepared], p: &[f64]) -> Option<Vec<Option<Vec<f64>>>> {
    let specs = model.param_specs();
    let (at, roles): (Vec<usize>, Vec<(TangentRole, f64)>) = model
        .tangent_roles()
        .iter()
        .enumerate()
        .filter_map(|(j, r)| r.map(|r| (j, (r, parameter_step(p[j], specs[j].1.upper - specs[j].1.lower)))))
        .unzip();
    if roles.is_empty() {
        return None;
    }
    let one = |s: &Prepared| {
        let (mut f, mut d) = (Vec::new(), Vec::new());
        simulate_tangents(model, p, s, &roles, &mut f, &mut d);
        d
    };
    #[cfg(not(target_arch = "wasm32"))]
    let blocks: Vec<Vec<Vec<f64>>> = {
        use rayon::prelude::*;
        tests.par_iter().map(one).collect()
    };
    #[cfg(target_arch = "wasm32")]
    let blocks: Vec<Vec<Vec<f64>>> = tests.iter().map(one).collect();
    let mut out = vec![None; p.len()];
    for (k, &j) in at.iter().enumerate() {
        out[j] = Some(blocks.iter().zip(tests).flat_map(|(d, s)| d[k].iter().zip(&s.fit.w).map(|(a, w)| a * w)).collect());
    }
    // The additive terms' linear parameters (load-cell zeros): their law at a unit value, the
    // effect's other linear parameters at 0.
    let lin = super::linear::linear_mask(model);
    let offs = model.offsets();
    let none = vec![None; model.effects().len()];
    for (ei, e) in model.effects().iter().enumerate() {
        if e.law().kind() != LawKind::Additive {
            continue;
        }
        for j in offs[ei]..offs[ei] + model.param_count(ei) {
            if !lin[j] {
                continue;
            }
            let mut q = p.to_vec();
            (offs[ei]..offs[ei] + model.param_count(ei)).filter(|&i| lin[i]).for_each(|i| q[i] = 0.0);
            q[j] = 1.0;
            let col = tests.iter().flat_map(|s| {
                let g = &s.fit;
                let q = &q;
                let none = &none;
                (0..g.len()).map(move |i| {
                    let k = Kinematics { t: g.t[i] - g.t[0], x: g.x[i], v: g.v[i], a: g.a[i], f: s.freq };
                    g.w[i] * model.effect_force(ei, q, &k, none, i, s.index)
                })
            });
            out[j] = Some(col.collect());
        }
    }
    Some(out)
}

/// Standard errors from JᵀJ (residual variance `s2_per_sample`), and the parameter pairs
/// correlated beyond [`CORRELATION_WARNING`] with their warnings.
fn standard_errors(model: &Model, jtj: &DMatrix<f64>, s2_per_sample: f64) -> (Vec<f64>, Vec<Correlation>, Vec<String>) {
    let np = jtj.nrows();
    // Scale to unit diagonal before inverting (parameters differ by 10 decades).
    let d = DVector::from_iterator(np, (0..np).map(|i| jtj[(i, i)].sqrt().max(1e-300)));
    let dinv = DMatrix::from_diagonal(&d.map(|v| 1.0 / v));
    let scaled = &dinv * jtj * &dinv + DMatrix::<f64>::identity(np, np) * 1e-12;
    let inv = scaled.clone().cholesky().map(|c| c.inverse()).or_else(|| scaled.try_inverse());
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
    (se, correlations, warnings)
}

/// Each parameter's fit (value, standard error `se`, prior, bounds), warning of those with no
/// influence on these data or at a bound.
fn param_fits(model: &Model, p: &[f64], jtj: &DMatrix<f64>, rss_fit: f64, se: &[f64], warnings: &mut Vec<String>) -> Vec<ParamFit> {
    let specs = model.param_specs();
    let prior = model.prior(&model.channel().derived);
    let mut params = Vec::new();
    for j in 0..p.len() {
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
    params
}
