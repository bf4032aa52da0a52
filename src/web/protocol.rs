//! The whole page ↔ worker protocol: one request enum, one response enum (serde, tagged).
//! `handle` is pure (library calls only), so it is tested in Node by wasm-bindgen-test.
use crate::bench::{self, BenchTest, Noise};
use crate::effects::Model;
use crate::inerter::{ChannelFlow, Derived, Geometry};
use crate::scenario::Scenario;
use crate::InputError;
use serde::{Deserialize, Serialize};
use wasm_bindgen::JsValue;

/// Longest curve sent to the page for plotting (points); longer series are decimated.
pub const MAX_PLOT_POINTS: usize = 2000;

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Request {
    /// Designer: b, C1, C2 and the flow numbers at the bench test's peak speed.
    Geometry { id: u32, geometry: Geometry, test: BenchTest },
    /// Bench: simulate one test with the ideal (inertance only) and the chosen model.
    Bench { id: u32, scenario: Scenario },
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Response {
    /// The worker's wasm is initialised; messages sent before this are lost.
    Ready,
    Progress { id: u32, fraction: f64, message: String },
    Error { id: u32, error: InputError },
    Geometry { id: u32, derived: Derived, flow: ChannelFlow },
    Bench { id: u32, result: BenchResult },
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

pub fn to_js<T: Serialize>(v: &T) -> Result<JsValue, JsValue> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(|e| JsValue::from_str(&e.to_string()))
}

/// Answers one request. `progress(fraction, message)` is called during long work.
pub fn handle(req: Request, progress: &mut dyn FnMut(f64, &str)) -> Response {
    match req {
        Request::Geometry { id, geometry, test } => match geometry.derive() {
            Ok(derived) => Response::Geometry { id, derived, flow: geometry.flow(&derived, test.peak_speed()) },
            Err(error) => Response::Error { id, error },
        },
        Request::Bench { id, scenario } => match run_bench(&scenario, progress) {
            Ok(result) => Response::Bench { id, result },
            Err(error) => Response::Error { id, error },
        },
    }
}

fn run_bench(s: &Scenario, progress: &mut dyn FnMut(f64, &str)) -> Result<BenchResult, InputError> {
    let derived = s.geometry.derive()?;
    let test = s.bench.bench_test();
    let mut model = Model::parse(&s.bench.effects)?;
    if s.bench.as_printed && model.contains("quadratic") {
        model = model.with("quadratic_as_printed");
    }
    let ideal = Model::from_ids(&["inertance"]);
    progress(0.1, "simulating ideal inerter");
    let rec_ideal = bench::simulate(&test, &ideal, &ideal.prior(&derived), &Noise::default())?;
    progress(0.5, "simulating nonlinear inerter");
    let rec = bench::simulate(&test, &model, &model.prior(&derived), &Noise::default())?;
    let step = rec.t.len().div_ceil(MAX_PLOT_POINTS).max(1);
    let pick = |v: &[f64]| v.iter().step_by(step).copied().collect::<Vec<f64>>();
    let mean_force_model = rec.force.iter().sum::<f64>() / rec.force.len() as f64;
    Ok(BenchResult {
        label: test.label(),
        t: pick(&rec.t),
        x: pick(&rec.x),
        v: pick(&rec.v),
        force_ideal: pick(&rec_ideal.force),
        force_model: pick(&rec.force),
        effects: model.ids().iter().map(|s| s.to_string()).collect(),
        amplitude_ideal: bench::force_amplitude(&rec_ideal, &test),
        amplitude_model: bench::force_amplitude(&rec, &test),
        mean_force_model,
        flow: s.geometry.flow(&derived, test.peak_speed()),
    })
}
