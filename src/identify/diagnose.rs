//! Is the model adequate, and if not, which effect is missing? Three outcomes ([`Status`]):
//!
//! - `adequate`: every check of [`checks::checks`] passes — the error is at the noise floor
//!   (cycle-to-cycle estimate), the residual is white against the noise's own colour and
//!   independent of x, ẋ, ẍ. Never said of an error well above the floor.
//! - `missing_effect`: a candidate (library effect or the user's custom one) earns: BIC =
//!   N_eff·ln(RSS/N) + k·ln(N_eff) falls by more than [`BIC_STRONG`] (N_eff the effective
//!   number of independent residuals, AR(1); strong evidence, Kass & Raftery 1995), it removes
//!   at least [`MATERIAL_FRACTION`] of the residual variance and at least [`EXPLAINED_EXCESS`]
//!   of the error above the noise floor, and it lowers the held-out (leave one test out) error
//!   of most tests.
//! - `unexplained`: structure is left that no candidate explains; the [`Signature`] says what
//!   the residual follows and proposes a custom effect from a sparse regression on probe terms.
//!
//! Candidates whose NRMSE is within [`EQUAL_NRMSE`] of the best are presented as equally good,
//! and pairs the data cannot separate are listed.
use super::checks::{self, Check, LEVEL_FACTOR};
use super::evidence::evidence;
use super::fit::{self, model_force, Prepared};
use super::noise::{noise_floor, residuals};
use super::plots::{equivalent, Equivalent};
use super::ranking::{indistinguishable, rank, same_laws, suggestions};
use super::screen::{judge, screen_per_test};
use super::signature::{self, Signature};
use super::sparse::{self, Proposal};
use super::{check_prepared, merge_start, solve_from_prior, Campaign, FitReport};
use crate::effects::Model;
use crate::inerter::Geometry;
use crate::InputError;
use serde::{Deserialize, Serialize};

pub const BIC_STRONG: f64 = 10.0;
pub const MATERIAL_FRACTION: f64 = 0.02;
pub const EQUAL_NRMSE: f64 = 0.01;
/// Share of the error above the noise floor (in variance) a candidate must remove to be the
/// missing effect rather than a partial stand-in for something else.
pub const EXPLAINED_EXCESS: f64 = 2.0 / 3.0;

/// SPEC `status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Adequate,
    MissingEffect,
    Unexplained,
}

impl Status {
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Adequate => "adequate",
            Status::MissingEffect => "missing_effect",
            Status::Unexplained => "unexplained",
        }
    }
}

/// One suggestion (SPEC `diagnose` JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Suggestion {
    pub effect: String,
    pub nrmse: f64,
    pub heldout_nrmse: f64,
    /// Whether the model with it passes every check (reaches the floor, no structure left).
    pub adequate_after: bool,
    pub evidence: String,
    pub delta_bic: f64,
    /// Other candidates that fit as well (not separable on these data).
    pub equally_good_with: Vec<String>,
    /// The custom effect's definition, for a template the diagnosis tried on its own
    /// ([`DiagnosisBase::memory_candidates`]): add it with `--custom` to use it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub definition: Option<String>,
}

/// Every effect tried.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub effect: String,
    pub title: String,
    pub nrmse: f64,
    pub heldout_nrmse: f64,
    pub delta_bic: f64,
    /// Fraction of the residual variance it removes.
    pub variance_reduction: f64,
    /// Fraction of the error above the noise floor (variance) it removes.
    pub explained_excess: f64,
    pub adequate_after: bool,
    pub earns: bool,
    pub equally_good_with: Vec<String>,
    pub evidence: String,
    /// Per test b_eq, c_eq the model with this effect predicts (same order as the tests).
    pub equivalent: Vec<Equivalent>,
    pub fit: FitReport,
    /// As [`Suggestion::definition`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub definition: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Indistinguishable {
    pub a: String,
    pub b: String,
    pub why: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnosis {
    pub fit: FitReport,
    pub noise_floor: f64,
    pub status: Status,
    /// `status == Adequate`.
    pub adequate: bool,
    /// The stated checks of the current model's residual.
    pub checks: Vec<Check>,
    /// What the residual follows (None when adequate).
    pub signature: Option<Signature>,
    /// Earning candidates, best first (empty when adequate or unexplained).
    pub suggestions: Vec<Suggestion>,
    /// All candidates, best first.
    pub candidates: Vec<Candidate>,
    pub indistinguishable: Vec<Indistinguishable>,
    pub criterion: String,
    pub verdict: String,
    /// Measured and current-model b_eq, c_eq per test.
    pub equivalent: Vec<Equivalent>,
}

/// Effects the diagnosis tries on top of `model`.
pub fn candidates_for(model: &Model) -> Vec<&'static str> {
    model.candidates()
}

/// Stage 1 of a diagnosis: the campaign prepared and the current model fitted (its checks,
/// forces and b_eq, c_eq per test). Stage 2 is [`DiagnosisBase::evaluate`], one candidate at
/// a time, pure: it can run anywhere that holds the campaign and this fit (the page spreads the
/// candidates over its workers, rebuilding the base there with [`DiagnosisBase::from_fit`]).
/// Stage 3 is [`assemble`]. [`super::diagnose`] runs the three in one place.
pub struct DiagnosisBase {
    /// The model with the geometry applied.
    pub model: Model,
    pub tests: Vec<Prepared>,
    /// The current model's fit (held-out errors included); serialisable.
    pub fit: FitReport,
    forces: Vec<Vec<f64>>,
    checks: Vec<Check>,
    equivalent: Vec<Equivalent>,
}

impl DiagnosisBase {
    /// Prepares the campaign and fits the current model.
    pub fn new(campaign: &Campaign, model: &Model, geometry: Option<&Geometry>, progress: &mut dyn FnMut(f64, &str)) -> DiagnosisBase {
        progress(0.0, "deriving velocity and acceleration");
        DiagnosisBase::from_prepared(fit::prepare(campaign), model, geometry, progress)
    }

    /// [`DiagnosisBase::new`] after [`check_prepared`] on the same prepared tests (the campaign
    /// is prepared once).
    pub fn checked(
        campaign: &Campaign,
        model: &Model,
        geometry: Option<&Geometry>,
        progress: &mut dyn FnMut(f64, &str),
    ) -> Result<DiagnosisBase, InputError> {
        progress(0.0, "deriving velocity and acceleration");
        let tests = fit::prepare(campaign);
        check_prepared(&tests, &with_geometry(model, geometry))?;
        Ok(DiagnosisBase::from_prepared(tests, model, geometry, progress))
    }

    /// [`DiagnosisBase::new`] on tests already prepared ([`fit::prepare`] of the campaign).
    pub fn from_prepared(
        tests: Vec<Prepared>,
        model: &Model,
        geometry: Option<&Geometry>,
        progress: &mut dyn FnMut(f64, &str),
    ) -> DiagnosisBase {
        progress(0.05, "fitting the current model");
        DiagnosisBase::from_prepared_laps(tests, model, geometry, &mut |_| {})
    }

    /// [`DiagnosisBase::from_prepared`], calling `lap(stage)` as each stage ends (`fit`, then
    /// [`fit::report_forces_laps`]'s, `held-out`, `checks`): the profile's stopwatch
    /// ([`crate::benchmarks::profile`]).
    pub fn from_prepared_laps(
        tests: Vec<Prepared>,
        model: &Model,
        geometry: Option<&Geometry>,
        lap: &mut dyn FnMut(&'static str),
    ) -> DiagnosisBase {
        let model = with_geometry(model, geometry).for_tests(tests.len());
        let sol = solve_from_prior(&model, &tests);
        lap("fit");
        let mut base = fit::report_forces_laps(&model, &tests, &sol, lap).0;
        fit::add_heldout(&model, &tests, &sol, &mut base);
        lap("held-out");
        let b = DiagnosisBase::with_tests(model, tests, base);
        lap("checks");
        b
    }

    /// The base of a fit made elsewhere (`fit` from [`DiagnosisBase::new`] on the same campaign
    /// and model): the same tests, forces and checks, without fitting again.
    pub fn from_fit(campaign: &Campaign, model: &Model, geometry: Option<&Geometry>, fit: FitReport) -> DiagnosisBase {
        DiagnosisBase::from_fit_prepared(fit::prepare(campaign), model, geometry, fit)
    }

    /// [`DiagnosisBase::from_fit`] on tests already prepared.
    pub fn from_fit_prepared(tests: Vec<Prepared>, model: &Model, geometry: Option<&Geometry>, fit: FitReport) -> DiagnosisBase {
        DiagnosisBase::with_tests(with_geometry(model, geometry).for_tests(tests.len()), tests, fit)
    }

    fn with_tests(model: Model, tests: Vec<Prepared>, fit: FitReport) -> DiagnosisBase {
        let forces = model_force(&model, &fit.values(), &tests, true);
        let checks = checks_of(&tests, &fit, &forces);
        let equivalent = tests.iter().zip(&forces).map(|(s, f)| equivalent(s, f)).collect();
        DiagnosisBase { model, tests, fit, forces, checks, equivalent }
    }

    /// What the current model's residual follows (stage 2, like a candidate): None when the
    /// model passes every check (then the diagnosis is `adequate` and reads no signature).
    pub fn signature(&self) -> Option<Signature> {
        if !self.needs_signature() {
            return None;
        }
        let res = residuals(&self.tests, &self.forces);
        Some(signature::signature(&self.tests, &res, &self.fit.noise, &self.forces, self.fit.effective_samples))
    }

    /// Whether the model fails a check (then the residual's signature is read).
    pub fn needs_signature(&self) -> bool {
        !self.checks.iter().all(|c| c.pass)
    }

    /// Effects tried on top of the model (library and custom), in the order [`assemble`] expects.
    pub fn candidates(&self) -> Vec<&'static str> {
        candidates_for(&self.model)
    }

    /// Stage 2's tasks in the order a pool should hand them out, one at a time, the slowest
    /// first (so its workers stay busy to the end): Some(i), candidate i of
    /// [`DiagnosisBase::candidates`]; None, the residual's signature (only when
    /// [`DiagnosisBase::needs_signature`]). Links first, whose fits integrate the link at every
    /// evaluation (5–30× a device law's on mystery-a), then the signature, then the others, each
    /// group in library order.
    pub fn stage2_order(&self) -> Vec<Option<usize>> {
        let ids = self.candidates();
        let is_link =
            |id: &str| self.model.with(id).effects().iter().any(|e| e.info().id == id && e.law().kind() == crate::effects::LawKind::Link);
        let (links, rest): (Vec<usize>, Vec<usize>) = (0..ids.len()).partition(|&i| is_link(ids[i]));
        let signature = self.needs_signature().then_some(None);
        links.into_iter().map(Some).chain(signature).chain(rest.into_iter().map(Some)).collect()
    }

    /// Stage 2: the model plus candidate `id` fitted and judged against the base.
    pub fn evaluate(&self, id: &str) -> Candidate {
        self.evaluate_laps(id, &mut |_| {})
    }

    /// [`DiagnosisBase::evaluate`], calling `lap(stage)` as each stage ends (`fit`, then
    /// [`fit::report_forces_laps`]'s, `loops`, `held-out`, `checks`, `evidence`).
    pub fn evaluate_laps(&self, id: &str, lap: &mut dyn FnMut(&'static str)) -> Candidate {
        self.evaluate_in(&self.model, id, &[], lap)
    }

    /// `model` (this base's, or one that knows more custom effects, or holds one more effect)
    /// plus `id`, fitted and judged against the base; the parameters in `warm` (not the base's)
    /// start at their values there instead of a multi-start.
    pub(super) fn evaluate_in(&self, model: &Model, id: &str, warm: &[(String, f64)], lap: &mut dyn FnMut(&'static str)) -> Candidate {
        let (tests, base) = (&self.tests[..], &self.fit);
        let named: Vec<(String, f64)> = base.named().into_iter().chain(warm.iter().cloned()).collect();
        let k0 = base.params.len() as f64;
        let cm = model.with(id);
        let start = merge_start(&cm, &named);
        let lin = fit::linear_mask(&cm);
        let names = cm.param_names();
        let search: Vec<usize> = (0..names.len()).filter(|&j| !lin[j] && !named.iter().any(|(n, _)| n == names[j])).collect();
        // A per-test nuisance is screened before any joint refit ([`screen_per_test`]).
        let per_test = cm.effects().iter().any(|e| e.info().id == id && e.per_test());
        let sol =
            if per_test { screen_per_test(&cm, tests, base, start, &search, k0) } else { fit::solve(&cm, tests, &start, &search, 30) };
        lap("fit");
        let (mut rep, forces) = fit::report_forces_laps(&cm, tests, &sol, lap);
        let eq: Vec<Equivalent> = tests.iter().zip(&forces).map(|(s, f)| equivalent(s, f)).collect();
        lap("loops");
        // On all samples: BIC with the candidate's effective sample count.
        let dk = rep.params.len() as f64 - k0;
        let (delta_bic, reduction, explained_excess, in_sample) = judge(base, rep.rss, rep.nrmse, dk, rep.effective_samples);
        // Held-out (refits per test, so only for candidates the in-sample criteria pass): with
        // one test there is none (NaN), and the in-sample criteria decide alone.
        if in_sample {
            fit::add_heldout(&cm, tests, &sol, &mut rep);
        }
        lap("held-out");
        // Lower held out in most tests: one test that alone carries an effect's evidence (the
        // fastest, for a link) can make its own fold explode without the effect being wrong.
        let better = rep.tests.iter().zip(&base.tests).filter(|(c, b)| c.heldout_nrmse < b.heldout_nrmse).count();
        let heldout_better = base.heldout_nrmse.is_nan() || 2 * better > rep.tests.len();
        let earns = in_sample && heldout_better;
        let adequate_after = checks_of(tests, &rep, &forces).iter().all(|c| c.pass);
        lap("checks");
        let evidence = evidence(id, tests, base, &rep, &self.forces, &forces, &self.equivalent, &cm, &sol.params);
        lap("evidence");
        Candidate {
            effect: id.to_string(),
            title: cm.effects().iter().find(|e| e.info().id == id).map(|e| e.info().title.to_string()).unwrap_or_default(),
            nrmse: rep.nrmse,
            heldout_nrmse: rep.heldout_nrmse,
            delta_bic,
            variance_reduction: reduction,
            explained_excess,
            adequate_after,
            earns,
            equally_good_with: Vec::new(),
            evidence,
            equivalent: eq,
            fit: rep,
            definition: None,
        }
    }
}

fn with_geometry(model: &Model, geometry: Option<&Geometry>) -> Model {
    match geometry {
        Some(g) => model.with_geometry(g),
        None => model.clone(),
    }
}

/// Stage 3: ranks the evaluated candidates (in [`DiagnosisBase::candidates`] order), finds the
/// pairs the data cannot separate, reads the residual's signature and states the verdict.
/// `signature`: [`DiagnosisBase::signature`] (computed anywhere, as the candidates are).
pub fn assemble(
    base: DiagnosisBase,
    mut cands: Vec<Candidate>,
    signature: Option<Signature>,
    progress: &mut dyn FnMut(f64, &str),
) -> Diagnosis {
    // Stage 3's forward steps ([`super::forward`]): templates with state on a residual with
    // memory, then pairs when no single candidate earns.
    if !base.checks.iter().all(|c| c.pass) {
        if let Some(sig) = &signature {
            cands.extend(base.memory_candidates(sig, progress));
        }
        if !cands.iter().any(|c| c.earns) {
            let pairs = base.pair_candidates(&cands, progress);
            cands.extend(pairs);
        }
    }
    let DiagnosisBase { model, tests, fit: base, forces: base_f, checks: base_checks, equivalent: base_eq } = base;
    let base_adequate = base_checks.iter().all(|c| c.pass);
    let same_law = same_laws(&model, &cands);
    rank(&mut cands, &same_law);
    let indist = indistinguishable(&model, &cands, &same_law);
    let status = if base_adequate {
        Status::Adequate
    } else if cands.iter().any(|c| c.earns) {
        Status::MissingEffect
    } else {
        Status::Unexplained
    };
    let suggestions = suggestions(&cands, status);
    let adequate = status == Status::Adequate;
    let signature = signature.filter(|_| !adequate).map(|mut sig| {
        if status == Status::Unexplained {
            progress(0.97, "proposing a term for what the residual follows");
            sig.proposal = proposal(&model, &tests, &base, &base_f, sig.fixed_frequency);
        }
        sig
    });
    let verdict = verdict_text(status, &base, &base_checks, &suggestions, signature.as_ref());
    progress(1.0, "done");
    Diagnosis {
        noise_floor: base.noise_floor,
        fit: base,
        status,
        adequate,
        checks: base_checks,
        signature,
        suggestions,
        candidates: cands,
        indistinguishable: indist,
        criterion: criterion(),
        verdict,
        equivalent: base_eq,
    }
}

/// The probe regression's custom effect for the current model's residual, with the NRMSE of
/// the model refitted with it; None unless that refit lowers the held-out error.
fn proposal(model: &Model, tests: &[Prepared], base: &FitReport, base_f: &[Vec<f64>], line: Option<f64>) -> Option<Proposal> {
    let res = residuals(tests, base_f);
    let taken: Vec<&str> = model.ids().into_iter().chain(model.customs().iter().map(|e| e.info().id)).collect();
    let mut p = sparse::propose(tests, &res, line, &taken)?;
    let pm = model.with_custom(&p.definition).ok()?;
    // From the current fit with the proposal's own start values (a link model refitted from
    // its prior took most of a diagnosis that ends here). Shown only when the error on the
    // held-out cycles falls (in-sample where nothing is held out).
    let sol = fit::solve(&pm, tests, &merge_start(&pm, &base.named()), &[], 30);
    let with = fit::report(&pm, tests, &sol);
    let falls = if with.heldout_nrmse.is_finite() && base.heldout_nrmse.is_finite() {
        with.heldout_nrmse < base.heldout_nrmse
    } else {
        with.nrmse < base.nrmse
    };
    p.nrmse = Some(with.nrmse);
    falls.then_some(p)
}

/// The verdict in words.
fn verdict_text(status: Status, base: &FitReport, checks: &[Check], suggestions: &[Suggestion], signature: Option<&Signature>) -> String {
    let ratio = base.nrmse / base.noise_floor.max(1e-300);
    let failed: Vec<&str> = checks.iter().filter(|c| !c.pass).map(|c| c.name.as_str()).collect();
    match status {
        Status::Adequate => format!(
            "The model is adequate: NRMSE {:.4} is at the noise floor {:.4} ({ratio:.2}×, cycle-to-cycle), the residual is white against the noise's own colour and independent of x, ẋ, ẍ.",
            base.nrmse, base.noise_floor
        ),
        Status::MissingEffect => {
            let s = &suggestions[0];
            let eq = if s.equally_good_with.is_empty() {
                String::new()
            } else {
                format!(" ({} fits equally well: these data cannot tell them apart)", s.equally_good_with.join(", "))
            };
            let after = if s.adequate_after {
                "with it the model reaches the noise floor".to_string()
            } else {
                "structure is still left with it: diagnose again after adding it".to_string()
            };
            format!(
                "Something is missing: NRMSE {:.4} against a noise floor of {:.4} ({ratio:.1}×; failed: {}). Best candidate: {}{eq}, NRMSE {:.4}, held out {:.4}; {after}.",
                base.nrmse,
                base.noise_floor,
                failed.join(", "),
                s.effect,
                s.nrmse,
                s.heldout_nrmse
            )
        }
        Status::Unexplained => {
            let sig = signature.expect("signature when not adequate");
            let prop = match &sig.proposal {
                Some(p) => format!(
                    " A sparse regression on probe terms proposes `{}`{}.",
                    p.definition,
                    p.nrmse
                        .map(|n| {
                            // What share of the error above the floor the proposal takes away.
                            let excess = base.nrmse.powi(2) - base.noise_floor.powi(2);
                            let share = (base.nrmse.powi(2) - n * n) / excess.max(1e-300);
                            if share < EXPLAINED_EXCESS {
                                format!(
                                    " (NRMSE {n:.4} with it: only {:.0} % of the error above the floor; the rest is left unnamed)",
                                    100.0 * share.max(0.0)
                                )
                            } else {
                                format!(" (NRMSE {n:.4} with it)")
                            }
                        })
                        .unwrap_or_default()
                ),
                None => " No probe term explains it stably across the tests.".to_string(),
            };
            format!(
                "Something is left that no effect in the library explains: NRMSE {:.4} against a noise floor of {:.4} ({ratio:.1}×; failed: {}). {}; {}.{prop}",
                base.nrmse,
                base.noise_floor,
                failed.join(", "),
                capitalise(&sig.words),
                sig.term_kind
            )
        }
    }
}

/// What `adequate` and earning mean, in words.
fn criterion() -> String {
    format!(
        "adequate: every check passes (level ≤ {}× the floor, whiteness, independence of x, ẋ, ẍ). A candidate earns when BIC with the effective number of independent residuals falls by more than {BIC_STRONG}, it removes at least {:.0} % of the residual variance and {:.0} % of the error above the floor, and it lowers the held-out (leave one test out) error of most tests",
        LEVEL_FACTOR,
        MATERIAL_FRACTION * 100.0,
        EXPLAINED_EXCESS * 100.0
    )
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next().map(|f| f.to_uppercase().collect::<String>() + c.as_str()).unwrap_or_default()
}

/// The stated checks of a fit whose full-grid forces are `forces`.
fn checks_of(tests: &[Prepared], rep: &FitReport, forces: &[Vec<f64>]) -> Vec<Check> {
    let res = residuals(tests, forces);
    let highpass: Vec<f64> = rep.noise.tests.iter().map(|t| t.sigma_highpass).collect();
    let (floor, diffs) = noise_floor(tests, &res, &highpass);
    checks::checks(tests, &res, &floor, &diffs, rep.nrmse, rep.effective_samples)
}
