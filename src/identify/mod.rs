//! Measurement vs model: load bench tests, fit a model of named effects to all of
//! them jointly, see where it fails, find the missing effect.
//!
//! Public API (plain serde structs; no filesystem, no threads, no clock: the web worker calls
//! the same functions as the CLI):
//! - [`parse_measurement`]`(file_name, text) -> Result<`[`Measurement`]`, InputError>` — one CSV
//!   (SPEC format); errors name `file:line` and the reason. [`parse_measurement_bytes`] for raw
//!   bytes. Limits: [`MAX_FILE_BYTES`], [`MIN_SAMPLES`], [`SAMPLING_TOLERANCE`].
//! - [`Campaign`]: the loaded tests; [`Campaign::add`] replaces a test of the same file name,
//!   [`Campaign::remove`] drops one (a bad file never disturbs the others: parse first, add after).
//! - [`fit`]`(&Campaign, &Model, Option<&Geometry>) -> FitReport` — joint fit, per-test and
//!   overall NRMSE (SPEC), paper amplitude error, standard errors, identifiability warnings.
//! - [`diagnose`]`(&Campaign, &Model, Option<&Geometry>, &mut |fraction, message| …) -> Diagnosis`
//!   — fits the model plus each missing effect, ranks by BIC, says "adequate" when none earns
//!   its parameters. The callback gets progress in 0..1 and what is being fitted.
//! - [`diagnostics`]`(&Campaign, &Model, &FitReport) -> DiagnosticPlots` — curves for the page
//!   (measured vs model, residual vs t/x/ẋ/ẍ, b_eq(ω), c_eq(ω), residual harmonics, whiteness,
//!   drift over cycles), each decimated to ≤ [`PLOT_MAX_POINTS`] points.
//! - [`samples`]: built-in SYNTHETIC campaigns ("mystery devices" + a clean one): [`samples::list`],
//!   [`samples::files`] (file name, CSV text) pairs, [`samples::campaign`].
//!
//! Example (what the worker does):
//! ```no_run
//! # use inerter_lab::{identify, effects::Model};
//! let m = identify::parse_measurement("sine-3hz.csv", "time_s,displacement_m,force_N\n…").unwrap();
//! let mut c = identify::Campaign::default();
//! c.add(m);
//! let model = Model::parse("paper").unwrap();
//! let d = identify::diagnose(&c, &model, None, &mut |f, what| println!("{:.0} % {what}", 100.0 * f));
//! if !d.adequate { let next = model.with(&d.suggestions[0].effect); let _ = identify::fit(&c, &next, None); }
//! ```
use crate::effects::Model;
use crate::inerter::Geometry;
pub use derivative_method::DerivativeMethod;
use serde::{Deserialize, Serialize};

pub mod checks;
pub mod contribution;
pub mod butterworth;
pub mod derivative_method;
pub mod derivatives;
pub mod diagnose;
mod evidence;
mod forward;
pub mod fit;
pub mod measurement;
pub mod noise;
pub mod output;
pub mod period;
pub mod plots;
pub mod samples;
mod ranking;
mod screen;
pub mod session;
pub mod signature;
pub mod sparse;
#[cfg(test)]
mod test_support;
pub mod verdict;

pub use diagnose::{assemble, Candidate, Diagnosis, DiagnosisBase, Status, Suggestion};
pub use session::{diagnose, diagnose_checked};
pub use measurement::{parse_measurement, parse_measurement_bytes, Measurement, MAX_FILE_BYTES, MIN_SAMPLES, SAMPLING_TOLERANCE};
pub use plots::{diagnostics, DiagnosticPlots, PLOT_MAX_POINTS};

/// The loaded bench tests (one [`Measurement`] per file).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    pub tests: Vec<Measurement>,
    /// How every test's ẋ, ẍ are read (`--derivatives`; `auto` by default).
    #[serde(default)]
    pub derivatives: DerivativeMethod,
}

impl Campaign {
    pub fn new(tests: Vec<Measurement>) -> Campaign {
        let mut c = Campaign::default();
        for t in tests {
            c.add(t);
        }
        c
    }
    /// Adds a test, replacing one with the same file name.
    pub fn add(&mut self, m: Measurement) {
        match self.tests.iter_mut().find(|t| t.file == m.file) {
            Some(t) => *t = m,
            None => self.tests.push(m),
        }
    }
    pub fn remove(&mut self, file: &str) {
        self.tests.retain(|t| t.file != file);
    }
    pub fn samples(&self) -> usize {
        self.tests.iter().map(|t| t.len()).sum()
    }
}

/// One fitted parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamFit {
    pub name: String,
    pub effect: String,
    pub unit: String,
    pub value: f64,
    /// Standard error (from the Jacobian, residual autocorrelation accounted for); NaN if singular.
    pub std_error: f64,
    /// What the geometry predicts (side by side with the fit: a big ratio is a clue).
    pub prior: f64,
    pub lower: f64,
    pub upper: f64,
    pub at_bound: bool,
}

/// Fit quality of one test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TestFit {
    pub file: String,
    /// RMS(measured − model)/RMS(measured) over the test.
    pub nrmse: f64,
    /// The paper's amplitude error (Fig. 5): |A_model − A_measured|/A_measured, A = mean half
    /// peak-to-peak force per cycle.
    pub amplitude_error: f64,
    pub amplitude_measured: f64,
    pub amplitude_model: f64,
    /// RMS residual, N.
    pub rms_residual: f64,
    /// Noise of this test, N: the residual's cycle-to-cycle σ where there are two cycles, else
    /// the high-pass estimate (force-sensor noise plus displacement noise through b·ẍ, C2·ẋ).
    pub noise_floor: f64,
    /// This test predicted by a fit to the other tests (with one test, its contiguous blocks each
    /// predicted by a fit to the rest: [`fit::report::add_heldout`]).
    pub heldout_nrmse: f64,
    /// Main frequency of the displacement, Hz.
    pub freq: f64,
    pub samples: usize,
    /// Savitzky–Golay window, samples (for a Butterworth: the samples left out at each end,
    /// doubled, plus one).
    pub window: usize,
    /// How ẋ, ẍ were read: `savitzky-golay` or `butterworth` (`--derivatives`).
    #[serde(default)]
    pub derivatives: String,
    /// The method's settings and why it was chosen, in a sentence.
    #[serde(default)]
    pub derivatives_note: String,
    /// The test's kind and period from its autocorrelation ([`period::periodicity`]); absent
    /// for a sine checked to repeat at `freq` (its period 1/freq).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repeats: Option<period::Periodicity>,
}

impl TestFit {
    pub fn kind(&self) -> period::TestKind {
        self.repeats.as_ref().map_or(period::TestKind::Sine, |p| p.kind)
    }
    /// The period the test repeats at, s (None: non-periodic).
    pub fn period(&self) -> Option<f64> {
        self.repeats.as_ref().map_or(Some(1.0 / self.freq), |p| p.period)
    }
    /// Kind and period in words.
    pub fn period_note(&self) -> String {
        self.repeats.as_ref().map_or_else(|| period::sine_note(self.freq), |p| p.note(self.freq))
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Correlation {
    pub a: String,
    pub b: String,
    pub r: f64,
}

/// Result of fitting one model to a campaign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    pub effects: Vec<String>,
    pub params: Vec<ParamFit>,
    /// SPEC: RMS(measured − model)/RMS(measured) over all samples of all tests.
    pub nrmse: f64,
    /// NRMSE the noise alone would give (`noise.nrmse`, see [`noise::NoiseFloor`]).
    pub noise_floor: f64,
    /// SPEC `heldout_nrmse`: each test predicted by a fit to the others (leave one test out).
    pub heldout_nrmse: f64,
    pub noise: noise::NoiseFloor,
    /// Residual sum of squares over all samples, N².
    pub rss: f64,
    pub samples: usize,
    /// Samples the fit used (evenly thinned slow tests) and their effective count.
    pub fit_samples: usize,
    pub effective_samples: f64,
    pub fit_rss: f64,
    pub iterations: usize,
    pub converged: bool,
    pub tests: Vec<TestFit>,
    pub correlations: Vec<Correlation>,
    pub warnings: Vec<String>,
}

impl FitReport {
    pub fn param(&self, name: &str) -> Option<f64> {
        self.params.iter().find(|p| p.name == name).map(|p| p.value)
    }
    /// Parameter values in the model's flat order.
    pub fn values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.value).collect()
    }
    /// (name, value) of every fitted parameter, for [`merge_start`] into another model.
    pub fn named(&self) -> Vec<(String, f64)> {
        self.params.iter().map(|p| (p.name.clone(), p.value)).collect()
    }
}

/// Fits `model` (seeing `geometry`, Table 1 if None) to all tests of `campaign` jointly.
/// An empty campaign gives a report with no tests and NaN errors.
pub fn fit(campaign: &Campaign, model: &Model, geometry: Option<&Geometry>) -> FitReport {
    let model = match geometry {
        Some(g) => model.with_geometry(g),
        None => model.clone(),
    }
    .for_tests(campaign.tests.len());
    let tests = fit::prepare(campaign);
    let sol = solve_from_prior(&model, &tests);
    let mut rep = fit::report(&model, &tests, &sol);
    fit::add_heldout(&model, &tests, &sol, &mut rep);
    rep
}

/// Refuses a model whose force at its start values is not finite somewhere along a test (a
/// custom expression dividing by zero, ln of a negative number, …): the reason names the
/// file, the time and the kinematics there, so no NaN ever reaches the fit.
pub fn check_model(campaign: &Campaign, model: &Model) -> Result<(), crate::InputError> {
    if model.customs().is_empty() {
        return Ok(());
    }
    check_prepared(&fit::prepare(campaign), model)
}

/// [`check_model`] on tests already prepared.
pub fn check_prepared(tests: &[fit::Prepared], model: &Model) -> Result<(), crate::InputError> {
    if model.customs().is_empty() {
        return Ok(());
    }
    let model = &model.for_tests(tests.len());
    let p = model.prior(&model.channel().derived);
    for s in tests {
        let g = &s.whole;
        if let Some((t, x, v, a)) = model.first_non_finite(&p, &s.info(), &g.t, &g.x, &g.v, &g.a) {
            return Err(crate::InputError::new(
                s.file.clone(),
                format!(
                    "the model's force is not finite (or beyond 1e150 N, where its square overflows) at t = {t:.4} s (x = {x:.3e} m, ẋ = {v:.3e} m/s, ẍ = {a:.3e} m/s²) with the start values: check the custom expression there (division by zero, ln or sqrt of a negative number) or give start values with ~"
                ),
            ));
        }
    }
    Ok(())
}

/// Start values by name from `from` (a fitted model), the model's prior for the rest.
pub(crate) fn merge_start(model: &Model, from: &[(String, f64)]) -> Vec<f64> {
    let mut p = model.prior(&model.channel().derived);
    for (j, name) in model.param_names().iter().enumerate() {
        if let Some((_, v)) = from.iter().find(|(n, _)| n == name) {
            p[j] = *v;
        }
    }
    p
}

/// Fit from the geometry prior: effects with memory are added to a fitted memoryless core.
pub(crate) fn solve_from_prior(model: &Model, tests: &[fit::Prepared]) -> fit::Solution {
    let lin = fit::linear_mask(model);
    let mut core = model.clone();
    for e in model.effects() {
        if e.law().has_state() || e.law().kind() == crate::effects::LawKind::Link {
            core = core.without(e.info().id);
        }
    }
    let names = model.param_names();
    if core.ids().len() < model.ids().len() {
        let cs = solve_from_prior(&core, tests);
        let named: Vec<(String, f64)> = core.param_names().iter().map(|n| n.to_string()).zip(cs.params).collect();
        let start = merge_start(model, &named);
        let search: Vec<usize> = (0..names.len()).filter(|&j| !lin[j] && !named.iter().any(|(n, _)| n == names[j])).collect();
        return fit::solve(model, tests, &start, &search, 80);
    }
    let start = model.prior(&model.channel().derived);
    let search: Vec<usize> = (0..names.len()).filter(|&j| !lin[j]).collect();
    fit::solve(model, tests, &start, &search, 40)
}
