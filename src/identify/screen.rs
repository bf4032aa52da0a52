//! The in-sample criteria a candidate must pass ([`super::diagnose`]'s module doc), and the
//! cheap first fit of a per-test nuisance (a zero or a gain per test) judged by them.
use super::diagnose::{BIC_STRONG, EXPLAINED_EXCESS, MATERIAL_FRACTION};
use super::fit::{self, model_force, Prepared};
use super::FitReport;
use crate::effects::Model;

/// The in-sample criteria of a candidate against the current fit `base` (module doc): its RSS
/// and NRMSE on all samples, `dk` parameters more, `n_eff` effective samples. Returns
/// (ΔBIC, variance reduction, share of the excess over the floor explained, all three pass).
pub(super) fn judge(base: &FitReport, rss: f64, nrmse: f64, dk: f64, n_eff: f64) -> (f64, f64, f64, bool) {
    let ratio = (rss / base.rss.max(1e-300)).max(1e-300);
    let delta_bic = n_eff * ratio.ln() + dk * n_eff.ln();
    let reduction = 1.0 - ratio;
    let excess = base.nrmse.powi(2) - base.noise_floor.powi(2);
    let explained_excess = if excess > 0.0 { (base.nrmse.powi(2) - nrmse.powi(2)) / excess } else { 0.0 };
    let pass = delta_bic < -BIC_STRONG && reduction >= MATERIAL_FRACTION && explained_excess >= EXPLAINED_EXCESS;
    (delta_bic, reduction, explained_excess, pass)
}

/// A per-test candidate model `cm` fitted as the diagnosis weighs it. First the screen: the
/// device held as the current model fitted it (`start`), each test's own values solved on it
/// alone (linear, one evaluation per value, [`fit::per_test_values`]). Only a screen that passes
/// [`judge`] is refitted jointly from there (LM over `search`); otherwise the screen is the
/// answer. The joint refit of a gain through a link model is an LM over one more nonlinear
/// parameter per test, each step a simulation of every test. `k0`: parameters of the base.
pub(super) fn screen_per_test(
    cm: &Model,
    tests: &[Prepared],
    base: &FitReport,
    start: Vec<f64>,
    search: &[usize],
    k0: f64,
) -> fit::Solution {
    let held = fit::per_test_values(cm, start, tests);
    let forces = model_force(cm, &held, tests, true);
    let (rss, ss_f) = tests.iter().zip(&forces).fold((0.0, 0.0), |(r, f), (t, fm)| {
        let g = &t.full;
        let r2: f64 = (0..g.len()).map(|i| (g.w[i] * (g.f[i] - fm[i])).powi(2)).sum();
        let f2: f64 = (0..g.len()).map(|i| (g.w[i] * g.f[i]).powi(2)).sum();
        (r + r2, f + f2)
    });
    let dk = cm.param_names().len() as f64 - k0;
    let (_, _, _, passes) = judge(base, rss, (rss / ss_f.max(1e-300)).sqrt(), dk, base.effective_samples);
    if passes {
        fit::solve(cm, tests, &held, search, 30)
    } else {
        fit::Solution { params: held, rss, iterations: 0, converged: true }
    }
}
