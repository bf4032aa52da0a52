//! The identification's JSON, one schema for `inerter-lab fit --json`, `diagnose --json`, `campaign --json` and the
//! page's "Export JSON" (the contract's "Command line" table): plain serde structs built from a
//! [`FitReport`] and a [`Diagnosis`]. A number that is not finite is `null`.
use super::checks::Check;
use super::diagnose::{Indistinguishable, Status};
use super::noise::NoiseFloor;
use super::signature::Signature;
use super::{Diagnosis, FitReport};
use serde::Serialize;
use std::collections::BTreeMap;

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// One test of a fit.
#[derive(Clone, Debug, Serialize)]
pub struct TestOutput {
    pub file: String,
    pub nrmse: f64,
    pub heldout_nrmse: Option<f64>,
    pub amplitude_error: f64,
    pub freq: f64,
    pub rms_residual: f64,
    /// The test's noise, N ([`super::TestFit::noise_floor`]).
    pub noise_sd: f64,
    pub samples: usize,
    /// How ẋ, ẍ were read (`savitzky-golay` or `butterworth`), and with what and why.
    pub derivatives: String,
    pub derivatives_note: String,
    /// What the motion is (`sine`, `periodic`, `non_periodic`), the period it repeats at (s;
    /// null when non-periodic) and both in words ([`super::period`]).
    pub kind: super::period::TestKind,
    pub period: Option<f64>,
    pub period_note: String,
}

/// `fit --json`.
#[derive(Clone, Debug, Serialize)]
pub struct FitOutput {
    pub effects: Vec<String>,
    /// Fitted values, standard errors and geometry priors by parameter name.
    pub params: BTreeMap<String, f64>,
    pub std_errors: BTreeMap<String, Option<f64>>,
    pub priors: BTreeMap<String, f64>,
    pub nrmse: f64,
    pub heldout_nrmse: Option<f64>,
    pub noise_floor: f64,
    pub noise: NoiseFloor,
    pub tests: Vec<TestOutput>,
    pub warnings: Vec<String>,
    pub samples: usize,
    /// The methods the tests' derivatives were read by, each once, in test order.
    pub derivatives: Vec<String>,
}

impl From<&FitReport> for FitOutput {
    fn from(r: &FitReport) -> FitOutput {
        let by_name = |f: &dyn Fn(&super::ParamFit) -> f64| r.params.iter().map(|p| (p.name.clone(), f(p))).collect::<BTreeMap<_, _>>();
        FitOutput {
            effects: r.effects.clone(),
            params: by_name(&|p| p.value),
            std_errors: r.params.iter().map(|p| (p.name.clone(), finite(p.std_error))).collect(),
            priors: by_name(&|p| p.prior),
            nrmse: r.nrmse,
            heldout_nrmse: finite(r.heldout_nrmse),
            noise_floor: r.noise_floor,
            noise: r.noise.clone(),
            tests: r
                .tests
                .iter()
                .map(|t| TestOutput {
                    file: t.file.clone(),
                    nrmse: t.nrmse,
                    heldout_nrmse: finite(t.heldout_nrmse),
                    amplitude_error: t.amplitude_error,
                    freq: t.freq,
                    rms_residual: t.rms_residual,
                    noise_sd: t.noise_floor,
                    samples: t.samples,
                    derivatives: t.derivatives.clone(),
                    derivatives_note: t.derivatives_note.clone(),
                    kind: t.kind(),
                    period: t.period(),
                    period_note: t.period_note(),
                })
                .collect(),
            warnings: r.warnings.clone(),
            samples: r.samples,
            derivatives: r.tests.iter().fold(Vec::new(), |mut all, t| {
                if !all.contains(&t.derivatives) {
                    all.push(t.derivatives.clone());
                }
                all
            }),
        }
    }
}

/// One suggestion of `diagnose --json`, best first.
#[derive(Clone, Debug, Serialize)]
pub struct SuggestionOutput {
    pub effect: String,
    pub nrmse: f64,
    pub heldout_nrmse: Option<f64>,
    pub evidence: String,
    pub delta_bic: f64,
    pub adequate_after: bool,
    pub equally_good_with: Vec<String>,
    /// A template's definition (a custom effect to add with `--custom`), for the templates the
    /// diagnosis tries when the residual shows memory; absent for the library's effects.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub definition: Option<String>,
}

/// One candidate tried.
#[derive(Clone, Debug, Serialize)]
pub struct CandidateOutput {
    pub effect: String,
    pub nrmse: f64,
    pub heldout_nrmse: Option<f64>,
    pub delta_bic: f64,
    pub explained_excess: f64,
    pub earns: bool,
}

/// `diagnose --json`: the fit's fields (its noise floor the diagnosis's) and the verdict.
#[derive(Clone, Debug, Serialize)]
pub struct DiagnoseOutput {
    #[serde(flatten)]
    pub fit: FitOutput,
    pub status: Status,
    pub adequate: bool,
    pub checks: Vec<Check>,
    pub signature: Option<Signature>,
    pub suggestions: Vec<SuggestionOutput>,
    pub candidates: Vec<CandidateOutput>,
    pub indistinguishable: Vec<Indistinguishable>,
    pub criterion: String,
    pub verdict: String,
}

impl From<&Diagnosis> for DiagnoseOutput {
    fn from(d: &Diagnosis) -> DiagnoseOutput {
        DiagnoseOutput {
            fit: FitOutput { noise_floor: d.noise_floor, ..FitOutput::from(&d.fit) },
            status: d.status,
            adequate: d.adequate,
            checks: d.checks.clone(),
            signature: d.signature.clone(),
            suggestions: d
                .suggestions
                .iter()
                .map(|s| SuggestionOutput {
                    effect: s.effect.clone(),
                    nrmse: s.nrmse,
                    heldout_nrmse: finite(s.heldout_nrmse),
                    evidence: s.evidence.clone(),
                    delta_bic: s.delta_bic,
                    adequate_after: s.adequate_after,
                    equally_good_with: s.equally_good_with.clone(),
                    definition: s.definition.clone(),
                })
                .collect(),
            candidates: d
                .candidates
                .iter()
                .map(|c| CandidateOutput {
                    effect: c.effect.clone(),
                    nrmse: c.nrmse,
                    heldout_nrmse: finite(c.heldout_nrmse),
                    delta_bic: c.delta_bic,
                    explained_excess: c.explained_excess,
                    earns: c.earns,
                })
                .collect(),
            indistinguishable: d.indistinguishable.clone(),
            criterion: d.criterion.clone(),
            verdict: d.verdict.clone(),
        }
    }
}

/// An output as a JSON value, its keys sorted at every level (as `serde_json::Value` keeps
/// them): what the CLI prints and the page exports, so one diagnosis prints the same bytes.
/// `campaign --json`: the list of sample campaigns, or the one written and its files.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum CampaignOutput {
    List { campaigns: Vec<super::samples::SampleInfo> },
    Written { campaign: Option<super::samples::SampleInfo>, files: Vec<String> },
}

pub fn to_json<T: Serialize>(v: &T) -> serde_json::Value {
    serde_json::to_value(v).expect("outputs are plain data")
}
