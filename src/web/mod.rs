//! Browser layer (wasm32 only). One wasm module serves both the page and the Web Worker:
//! `start` branches on the global object (Window → page, DedicatedWorkerGlobalScope →
//! worker, anything else — Node tests — does nothing). The worker protocol is one serde
//! enum pair ([`protocol::Request`], [`protocol::Response`]); the page only draws.
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

pub mod page;
pub mod plot;
pub mod protocol;
pub mod worker;

#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
    let global = js_sys::global();
    if global.is_instance_of::<web_sys::DedicatedWorkerGlobalScope>() {
        worker::start();
    } else if global.is_instance_of::<web_sys::Window>() {
        page::start();
    }
}

/// The worker protocol's request handler, exported for tests and tools: takes a
/// [`protocol::Request`] as a JS value, returns the [`protocol::Response`] as a JS value.
#[wasm_bindgen]
pub fn handle_request(request: JsValue) -> Result<JsValue, JsValue> {
    let req: protocol::Request = serde_wasm_bindgen::from_value(request).map_err(|e| JsValue::from_str(&e.to_string()))?;
    let resp = protocol::handle(&mut protocol::WorkerState::default(), req, &mut |_, _| {});
    protocol::to_js(&resp)
}

/// Benchmark workloads of [`crate::benchmarks`] for `./lab bench` in Node: returns the count;
/// the caller times the call.
#[wasm_bindgen]
pub fn benchmark_workload(index: usize, scale: f64) -> f64 {
    benchmark_run(index, scale)[0]
}

/// As [`benchmark_workload`], returning `[count, checksum]` (the checksum is compared with the
/// native run's, see [`crate::benchmarks::CHECKSUM_TOLERANCE`]).
#[wasm_bindgen]
pub fn benchmark_run(index: usize, scale: f64) -> Vec<f64> {
    match crate::benchmarks::workloads().get(index) {
        Some(w) => {
            let o = (w.3)(scale);
            vec![o.count, o.checksum]
        }
        None => vec![f64::NAN, f64::NAN],
    }
}

#[wasm_bindgen]
pub fn benchmark_names() -> Vec<String> {
    crate::benchmarks::workloads().iter().map(|w| format!("{}|{}|{}", w.0, w.1, w.2)).collect()
}

/// Whether a workload has been timed enough after `runs` runs taking `total` seconds: the
/// wasm hosts' bench loops stop by the native rule ([`crate::benchmarks::timed_enough`]).
#[wasm_bindgen]
pub fn benchmark_timed_enough(runs: usize, total: f64) -> bool {
    crate::benchmarks::timed_enough(runs, total)
}

/// `performance.now()` of the global scope (page, worker or Node), in seconds.
struct PerformanceClock(js_sys::Function, JsValue);

impl PerformanceClock {
    fn new() -> Option<Self> {
        let perf = js_sys::Reflect::get(&js_sys::global(), &"performance".into()).ok()?;
        let now = js_sys::Reflect::get(&perf, &"now".into()).ok()?.dyn_into::<js_sys::Function>().ok()?;
        Some(PerformanceClock(now, perf))
    }
}

impl crate::benchmarks::Clock for PerformanceClock {
    fn now(&self) -> f64 {
        self.0.call0(&self.1).ok().and_then(|v| v.as_f64()).unwrap_or(f64::NAN) / 1000.0
    }
}

/// The paper model's diagnosis of sample campaign `sample`, stage by stage on this thread
/// ([`crate::benchmarks::profile`]), as JSON: `./lab bench` compares it with
/// `inerter-lab bench-suite --profile` on the same campaign.
#[wasm_bindgen]
pub fn benchmark_profile(sample: &str) -> Result<String, JsValue> {
    let c = crate::identify::samples::campaign(sample).ok_or_else(|| JsValue::from_str(&format!("no sample campaign '{sample}'")))?;
    let model = crate::effects::Model::parse("paper").map_err(|e| JsValue::from_str(&e.to_string()))?;
    let clock = PerformanceClock::new().ok_or_else(|| JsValue::from_str("no performance.now() here"))?;
    let p = crate::benchmarks::profile::profile_diagnosis(sample, &c, &model, &clock);
    serde_json::to_string(&p).map_err(|e| JsValue::from_str(&e.to_string()))
}
