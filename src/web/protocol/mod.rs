//! The whole page ↔ worker protocol: one request enum, one response enum (serde, tagged).
//! `handle` is pure (library calls only), so it is tested in Node by wasm-bindgen-test.
use crate::bench::BenchTest;
use crate::car::{self, audit::Audit, CarMetrics, InerterLaw, Limits, Psd, SuspensionDesign};
use crate::effects::Model;
use crate::identify::{self, diagnose::DiagnosisBase, fit::Prepared, samples::SampleInfo, Campaign, DerivativeMethod, Diagnosis, DiagnosticPlots, FitReport};
use crate::inerter::{ChannelFlow, Derived, Geometry};
use crate::optimize::car_problem::{self, CarOptimization, CarProblem};
use crate::optimize::{Evaluation, OptResult, Problem};
use crate::scenario::{CarSettings, Scenario};
use crate::InputError;
use serde::{Deserialize, Serialize};
use wasm_bindgen::JsValue;

use crate::identify::PLOT_MAX_POINTS;

mod pool;
pub use pool::{handle_pool, PoolAnswer, PoolRequest, SpreadDiagnosis};

#[derive(Clone, Debug, Serialize, Deserialize)]
// Externally tagged (`{"diagnose": {…}}`): an internally tagged enum buffers every message
// in serde's `Content` first, whose deserializers were 0.48 MB of the page's 2.48 MB of code.
#[serde(rename_all = "snake_case")]
pub enum Request {
    /// Designer: b, C1, C2 and the flow numbers at the bench test's peak speed.
    Geometry {
        id: u32,
        geometry: Geometry,
        test: BenchTest,
    },
    /// Bench: simulate one test with the ideal (inertance only) and the chosen model.
    Bench {
        id: u32,
        scenario: Scenario,
    },
    /// Measurements: add CSV files (name, text); each is parsed on its own, a bad one is
    /// reported and the others stay loaded.
    MeasureFiles {
        id: u32,
        files: Vec<(String, String)>,
    },
    /// Measurements: replace the loaded tests by a built-in synthetic sample campaign.
    MeasureSample {
        id: u32,
        name: String,
    },
    MeasureRemove {
        id: u32,
        file: String,
    },
    MeasureClear {
        id: u32,
    },
    /// Fit `effects` to the loaded tests (geometry gives the prior).
    /// `customs`: the user's own effects (`NAME=EXPR`), which `effects` may name.
    Fit {
        id: u32,
        effects: String,
        #[serde(default)]
        customs: Vec<String>,
        geometry: Geometry,
        /// How ẋ, ẍ are read (`--derivatives`); a change re-prepares the campaign.
        #[serde(default)]
        derivatives: DerivativeMethod,
    },
    /// Fit, then try each missing effect (the customs not in the model are candidates too).
    Diagnose {
        id: u32,
        effects: String,
        #[serde(default)]
        customs: Vec<String>,
        geometry: Geometry,
        /// How ẋ, ẍ are read (`--derivatives`); a change re-prepares the campaign.
        #[serde(default)]
        derivatives: DerivativeMethod,
    },
    /// Suspension: the car with the chosen inerter and design, beside the ideal inerter with
    /// the same design and the nonlinear inerter with Table 3's design (Table 4's columns).
    /// `identified` is the measurement section's fitted model (effects, params by name).
    Car {
        id: u32,
        settings: CarSettings,
        identified: Option<IdentifiedInerter>,
    },
    /// Suspension: Table 4 beside the lab over several road seeds, on the settings' road.
    CarAudit {
        id: u32,
        settings: CarSettings,
        seeds: Vec<u64>,
    },
    /// Optimiser (pool worker): evaluate designs x = [k1, k2, c] of eq. 24 on the settings' road
    /// against the initial design. The worker keeps the problem (road, A0, B0, C0) between calls
    /// of the same `run`.
    Evaluate {
        id: u32,
        run: u32,
        settings: CarSettings,
        identified: Option<IdentifiedInerter>,
        xs: Vec<Vec<f64>>,
    },
    /// Optimiser: the finished run's summary (best design's metrics, Table 3 beside it, the
    /// re-check on `recheck` fresh roads).
    OptimizeSummary {
        id: u32,
        settings: CarSettings,
        identified: Option<IdentifiedInerter>,
        result: OptResult,
        recheck: usize,
    },
}

pub use crate::run::IdentifiedInerter;

impl Request {
    pub fn id(&self) -> u32 {
        match self {
            Request::Geometry { id, .. }
            | Request::Bench { id, .. }
            | Request::MeasureFiles { id, .. }
            | Request::MeasureSample { id, .. }
            | Request::MeasureRemove { id, .. }
            | Request::MeasureClear { id }
            | Request::Fit { id, .. }
            | Request::Diagnose { id, .. }
            | Request::Car { id, .. }
            | Request::CarAudit { id, .. }
            | Request::Evaluate { id, .. }
            | Request::OptimizeSummary { id, .. } => *id,
        }
    }
}

/// What the worker keeps between requests: the loaded measurements stay in the worker, so the
/// page never ships 100 000 samples back and forth.
#[derive(Default)]
pub struct WorkerState {
    pub campaign: Campaign,
    /// Changes whenever `campaign` does (a pool worker is sent the campaign once per version).
    pub campaign_version: u32,
    pub sample: Option<SampleInfo>,
    /// The optimisation problem of the current run (road and baseline computed once).
    pub problem: Option<(u32, CarProblem)>,
    /// A pool worker's copy of the diagnosis base of job `.0` (rebuilt once per job).
    pub pool_base: Option<(u32, DiagnosisBase)>,
    /// The campaign prepared for fitting (derivatives, thinning), for `campaign_version`.
    pub prepared: Option<(u32, Vec<Prepared>)>,
}

impl WorkerState {
    /// The campaign's prepared tests, computed once per campaign version.
    pub fn prepared(&mut self) -> Vec<Prepared> {
        if self.prepared.as_ref().map(|(v, _)| *v) != Some(self.campaign_version) {
            self.prepared = Some((self.campaign_version, identify::fit::prepare(&self.campaign)));
        }
        self.prepared.as_ref().expect("set above").1.clone()
    }
}

/// One loaded test, as the page lists it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TestSummary {
    pub file: String,
    pub samples: usize,
    pub rate: f64,
    pub duration: f64,
    pub comments: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
// Externally tagged (`{"diagnose": {…}}`): an internally tagged enum buffers every message
// in serde's `Content` first, whose deserializers were 0.48 MB of the page's 2.48 MB of code.
#[serde(rename_all = "snake_case")]
pub enum Response {
    /// The worker's wasm is initialised; messages sent before this are lost.
    Ready,
    Progress {
        id: u32,
        fraction: f64,
        message: String,
    },
    Error {
        id: u32,
        error: InputError,
    },
    Geometry {
        id: u32,
        derived: Derived,
        flow: ChannelFlow,
    },
    Bench {
        id: u32,
        result: BenchResult,
    },
    /// The loaded tests after a measurement request, and the files refused.
    Campaign {
        id: u32,
        tests: Vec<TestSummary>,
        errors: Vec<InputError>,
        sample: Option<SampleInfo>,
    },
    Fit {
        id: u32,
        report: FitReport,
        plots: DiagnosticPlots,
    },
    Diagnosis {
        id: u32,
        diagnosis: Diagnosis,
        plots: DiagnosticPlots,
    },
    Car {
        id: u32,
        result: CarResult,
    },
    CarAudit {
        id: u32,
        audit: Audit,
    },
    Evaluations {
        id: u32,
        run: u32,
        evals: Vec<Evaluation>,
    },
    Optimization {
        id: u32,
        summary: CarOptimization,
    },
}

/// One configuration of the car run, decimated for plotting.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CarColumn {
    pub label: String,
    pub design: SuspensionDesign,
    pub inerter: InerterLaw,
    pub metrics: CarMetrics,
    pub t: Vec<f64>,
    pub heave: Vec<f64>,
    pub pitch: Vec<f64>,
    pub roll: Vec<f64>,
    pub psd: Psd,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CarResult {
    /// [your car, ideal inerter (same design), nonlinear inerter with Table 3's design]
    pub columns: Vec<CarColumn>,
    pub limits: Limits,
}

/// A simulated bench test, decimated for plotting.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchResult {
    pub label: String,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    /// Ideal inerter (b·ẍ only).
    pub force_ideal: Vec<f64>,
    /// The chosen model.
    pub force_model: Vec<f64>,
    pub effects: Vec<String>,
    pub amplitude_ideal: f64,
    pub amplitude_model: f64,
    /// Mean force over the record, N (non-zero only for C1·ẋ² as printed, or an offset).
    pub mean_force_model: f64,
    pub flow: ChannelFlow,
}

/// Picks every k-th sample of a series of length `n` so that at most [`PLOT_MAX_POINTS`] remain.
fn decimator(n: usize) -> impl Fn(&[f64]) -> Vec<f64> {
    let step = n.div_ceil(PLOT_MAX_POINTS).max(1);
    move |v: &[f64]| v.iter().step_by(step).copied().collect()
}

pub fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(|e| JsValue::from_str(&e.to_string()))
}

/// Answers one request. `progress(fraction, message)` is called during long work.
pub fn handle(state: &mut WorkerState, req: Request, progress: &mut dyn FnMut(f64, &str)) -> Response {
    match req {
        Request::Geometry { id, geometry, test } => match geometry.derive() {
            Ok(derived) => Response::Geometry { id, derived, flow: geometry.flow(&derived, test.peak_speed()) },
            Err(error) => Response::Error { id, error },
        },
        Request::Bench { id, scenario } => match run_bench(&scenario, progress) {
            Ok(result) => Response::Bench { id, result },
            Err(error) => Response::Error { id, error },
        },
        Request::MeasureFiles { id, files } => {
            let mut errors = Vec::new();
            for (name, text) in files {
                match identify::parse_measurement(&name, &text) {
                    Ok(m) => {
                        state.campaign.add(m);
                        state.campaign_version += 1;
                        state.sample = None; // no longer (only) the built-in sample
                    }
                    Err(e) => errors.push(e),
                }
            }
            campaign_response(id, state, errors)
        }
        Request::MeasureSample { id, name } => match identify::samples::campaign(&name) {
            Some(c) => {
                state.campaign = c;
                state.campaign_version += 1;
                state.sample = identify::samples::list().into_iter().find(|s| s.name == name);
                campaign_response(id, state, Vec::new())
            }
            None => Response::Error { id, error: InputError::new("sample", format!("no built-in campaign named '{name}'")) },
        },
        Request::MeasureRemove { id, file } => {
            state.campaign.remove(&file);
            state.campaign_version += 1;
            if state.campaign.tests.is_empty() {
                state.sample = None;
            }
            campaign_response(id, state, Vec::new())
        }
        Request::MeasureClear { id } => {
            let version = state.campaign_version + 1;
            *state = WorkerState { campaign_version: version, ..WorkerState::default() };
            campaign_response(id, state, Vec::new())
        }
        Request::Fit { id, effects, customs, geometry, derivatives } => match fit_inputs(set_derivatives(state, derivatives), &effects, &customs, &geometry) {
            Ok(model) => {
                progress(0.1, "fitting");
                let report = identify::fit(&state.campaign, &model, Some(&geometry));
                progress(0.8, "computing diagnostics");
                let plots = identify::diagnostics(&state.campaign, &model.with_geometry(&geometry), &report);
                Response::Fit { id, report, plots }
            }
            Err(error) => Response::Error { id, error },
        },
        Request::Car { id, settings, identified } => match run_car(&settings, identified.as_ref(), progress) {
            Ok(result) => Response::Car { id, result },
            Err(error) => Response::Error { id, error },
        },
        Request::CarAudit { id, settings, seeds } => {
            let audit = settings.car_scenario(InerterLaw::paper()).map_err(car::CarError::from).and_then(|base| {
                car::audit::paper_audit(&base, &seeds, &mut |f| progress(f, "running Table 4's three configurations over the seeds"))
            });
            match audit {
                Ok(audit) => Response::CarAudit { id, audit },
                Err(e) => Response::Error { id, error: InputError::new("car", e.to_string()) },
            }
        }
        Request::Evaluate { id, run, settings, identified, xs } => {
            if state.problem.as_ref().map(|(r, _)| *r) != Some(run) {
                match optimisation_problem(&settings, identified.as_ref()) {
                    Ok(p) => state.problem = Some((run, p)),
                    Err(error) => return Response::Error { id, error },
                }
            }
            let problem = &state.problem.as_ref().expect("set above").1;
            Response::Evaluations { id, run, evals: problem.evaluate_batch(&xs) }
        }
        Request::OptimizeSummary { id, settings, identified, result, recheck } => {
            let summary = optimisation_problem(&settings, identified.as_ref()).and_then(|p| {
                progress(0.2, "re-checking the best design on fresh roads");
                car_problem::summarize(&p, result, recheck).map_err(|e| InputError::new("optimize", e.to_string()))
            });
            match summary {
                Ok(summary) => Response::Optimization { id, summary },
                Err(error) => Response::Error { id, error },
            }
        }
        Request::Diagnose { id, effects, customs, geometry, derivatives } => {
            set_derivatives(state, derivatives);
            let diagnosis = model_inputs(state, &effects, &customs, &geometry).and_then(|model| {
                identify::diagnose_checked(&state.campaign, &model, Some(&geometry), &mut |f, m| progress(0.95 * f, m)).map(|d| (model, d))
            });
            match diagnosis {
                Ok((model, diagnosis)) => {
                    progress(0.97, "computing diagnostics");
                    let plots = identify::diagnostics(&state.campaign, &model.with_geometry(&geometry), &diagnosis.fit);
                    Response::Diagnosis { id, diagnosis, plots }
                }
                Err(error) => Response::Error { id, error },
            }
        }
    }
}

/// The campaign read with `derivatives` from now on: a new version when that changes (its
/// prepared tests and the pool workers' copies are then made again).
fn set_derivatives(state: &mut WorkerState, derivatives: DerivativeMethod) -> &mut WorkerState {
    if state.campaign.derivatives != derivatives {
        state.campaign.derivatives = derivatives;
        state.campaign_version += 1;
    }
    state
}

fn fit_inputs(state: &WorkerState, effects: &str, customs: &[String], geometry: &Geometry) -> Result<Model, InputError> {
    let model = model_inputs(state, effects, customs, geometry)?;
    identify::check_model(&state.campaign, &model)?;
    Ok(model)
}

/// The model of a request, not yet checked along the tests.
pub(super) fn model_inputs(state: &WorkerState, effects: &str, customs: &[String], geometry: &Geometry) -> Result<Model, InputError> {
    if state.campaign.tests.is_empty() {
        return Err(InputError::new("measurements", "no bench tests are loaded: load CSV files or a sample campaign first"));
    }
    geometry.validate()?;
    Ok(Model::parse_with(effects, customs)?.with_geometry(geometry))
}

fn campaign_response(id: u32, state: &WorkerState, errors: Vec<InputError>) -> Response {
    let tests = state
        .campaign
        .tests
        .iter()
        .map(|m| TestSummary { file: m.file.clone(), samples: m.len(), rate: m.rate, duration: m.duration(), comments: m.comments.clone() })
        .collect();
    Response::Campaign { id, tests, errors, sample: state.sample.clone() }
}

fn run_bench(s: &Scenario, progress: &mut dyn FnMut(f64, &str)) -> Result<BenchResult, InputError> {
    let r = crate::run::bench(s, progress)?;
    let pick = decimator(r.record.t.len());
    Ok(BenchResult {
        label: r.test.label(),
        t: pick(&r.record.t),
        x: pick(&r.record.x),
        v: pick(&r.record.v),
        force_ideal: pick(&r.ideal.force),
        force_model: pick(&r.record.force),
        effects: r.model.ids().iter().map(|s| s.to_string()).collect(),
        amplitude_ideal: r.amplitude_ideal,
        amplitude_model: r.amplitude_model,
        mean_force_model: r.mean_force_model,
        flow: r.flow,
    })
}

fn run_car(
    settings: &CarSettings,
    identified: Option<&IdentifiedInerter>,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<CarResult, InputError> {
    let (runs, limits) = crate::run::car(settings, identified, progress)?;
    let columns = runs
        .into_iter()
        .map(|c| {
            let pick = decimator(c.run.series.t.len());
            CarColumn {
                label: c.label.to_string(),
                design: c.design,
                inerter: c.inerter,
                metrics: c.run.metrics,
                t: pick(&c.run.series.t),
                heave: pick(&c.run.series.heave),
                pitch: pick(&c.run.series.pitch),
                roll: pick(&c.run.series.roll),
                psd: c.run.psd,
            }
        })
        .collect();
    Ok(CarResult { columns, limits })
}

/// The car optimisation problem (eq. 24) of these settings: the CLI's scenario for the same
/// seed, road gain, tracks, duration and speed.
pub fn optimisation_problem(settings: &CarSettings, identified: Option<&IdentifiedInerter>) -> Result<CarProblem, InputError> {
    let sc = settings.car_scenario(crate::run::chosen_inerter(settings, identified)?)?;
    CarProblem::new(&sc).map_err(|e| InputError::new("optimize", e.to_string()))
}
