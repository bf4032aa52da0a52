//! The wasm API in headless Node (wasm-bindgen-test): the worker protocol's handler, the
//! geometry, the bench simulator and the scenario URL round trip, compiled to wasm32; and
//! `numerics`' fast forms, which give the same bits as std's libm there (Rust's port of musl).
#![cfg(target_arch = "wasm32")]
use inerter_lab::scenario::{Scenario, Section};
use inerter_lab::web::protocol::{Request, Response, WorkerState};

fn handle(req: Request, progress: &mut dyn FnMut(f64, &str)) -> Response {
    inerter_lab::web::protocol::handle(&mut WorkerState::default(), req, progress)
}
use inerter_lab::numerics::{sin_cos_mismatch, tanh, TANH_SATURATION};
use wasm_bindgen_test::*;

#[wasm_bindgen_test]
fn geometry_request_gives_table1_values() {
    let req = Request::Geometry { id: 7, geometry: Default::default(), test: Default::default() };
    match handle(req, &mut |_, _| {}) {
        Response::Geometry { id, derived, flow } => {
            assert_eq!(id, 7);
            assert!((derived.b - 370.4).abs() / 370.4 < 1e-3, "b {}", derived.b);
            assert!((derived.c1 - 790.6).abs() / 790.6 < 1e-3);
            assert!((derived.c2 - 4001.6).abs() / 4001.6 < 1e-3);
            assert!(flow.reynolds > 0.0);
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[wasm_bindgen_test]
fn bad_geometry_is_an_error_naming_the_input() {
    let mut g = inerter_lab::inerter::Geometry::default();
    g.r1 = 0.05;
    match handle(Request::Geometry { id: 1, geometry: g, test: Default::default() }, &mut |_, _| {}) {
        Response::Error { error, .. } => assert_eq!(error.input, "r1"),
        other => panic!("unexpected {other:?}"),
    }
}

#[wasm_bindgen_test]
fn bench_request_simulates_with_progress_and_decimates() {
    let mut s = Scenario::default();
    s.bench.test = "triangle-0.1hz".into();
    let mut calls = 0;
    let resp = handle(Request::Bench { id: 3, scenario: s }, &mut |f, _| {
        assert!((0.0..=1.0).contains(&f));
        calls += 1;
    });
    assert!(calls >= 2);
    match resp {
        Response::Bench { result, .. } => {
            assert!(result.t.len() <= inerter_lab::identify::PLOT_MAX_POINTS + 1);
            // Fig. 4: a square wave of about ±416 N on the plateaux (98 % of the record; the
            // rounded corners add b·ẍ on top, so the median |F| is the plateau level).
            let mut f: Vec<f64> = result.force_model.iter().map(|f| f.abs()).collect();
            f.sort_by(f64::total_cmp);
            let median = f[f.len() / 2];
            assert!((median - 416.3).abs() < 0.5, "median |F| {median}");
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[wasm_bindgen_test]
fn as_printed_quadratic_lifts_the_mean_force() {
    let mut s = Scenario::default();
    s.bench.test = "sine-15hz".into();
    s.bench.as_printed = true;
    let Response::Bench { result, .. } = handle(Request::Bench { id: 1, scenario: s.clone() }, &mut |_, _| {}) else { panic!() };
    // C1·⟨ẋ²⟩ = C1·V²/2 with V = 2π·15·0.005 m/s.
    let v = 2.0 * std::f64::consts::PI * 15.0 * 0.005;
    let expect = 790.6 * v * v / 2.0;
    assert!((result.mean_force_model - expect).abs() < 0.05 * expect, "{} vs {expect}", result.mean_force_model);
    s.bench.as_printed = false;
    let Response::Bench { result, .. } = handle(Request::Bench { id: 2, scenario: s }, &mut |_, _| {}) else { panic!() };
    assert!(result.mean_force_model.abs() < 0.05 * expect);
}

#[wasm_bindgen_test]
fn scenario_round_trips_through_the_url_in_wasm() {
    let mut s = Scenario::default();
    s.section = Section::Bench;
    s.geometry.r4 = 0.12;
    s.bench.test = "custom".into();
    s.bench.freq = 7.5;
    let (back, notices) = Scenario::from_fragment(&format!("#{}", s.to_fragment()));
    assert!(notices.is_empty());
    assert_eq!(back, s);
}

/// The diagnosis spread over pool workers (stage 1 here, each task answered by `handle_pool`
/// in its own worker state, stage 3 here) answers exactly what the single-thread `Diagnose`
/// does, on a short SYNTHETIC campaign with a custom candidate.
#[wasm_bindgen_test]
fn diagnosis_spread_over_the_pool_equals_the_single_thread_one() {
    use inerter_lab::web::protocol::{handle_pool, PoolAnswer, SpreadDiagnosis};
    let campaign = inerter_lab::identify::samples::custom(Some("stribeck"), &[("fs", 650.0), ("vs", 0.004)], 500.0, 0.3, (5.0, 1e-6), 11);
    let req = |id| Request::Diagnose {
        id,
        effects: "paper".into(),
        customs: vec!["gas=k*x+k3*x^3, k3~1e7".into()],
        geometry: inerter_lab::inerter::Geometry::default(),
        derivatives: Default::default(),
    };
    let mut state = WorkerState { campaign: campaign.clone(), ..WorkerState::default() };
    let single = inerter_lab::web::protocol::handle(&mut state, req(1), &mut |_, _| {});
    let mut job = SpreadDiagnosis::start(&mut state, req(1), 7, &mut |_, _| {}).unwrap_or_else(|_| panic!("start"));
    // Two pool workers, tasks handed out in turn; the first gets the campaign with its first task.
    let mut pool = [WorkerState::default(), WorkerState::default()];
    let mut k = 0;
    while let Some(task) = job.next_request(if k < 2 { Some(&campaign) } else { None }, state.campaign_version) {
        match handle_pool(&mut pool[k % 2], task) {
            Some(PoolAnswer::Candidate { index, candidate, .. }) => {
                job.receive(index, *candidate);
            }
            Some(PoolAnswer::Signature { signature, .. }) => job.receive_signature(signature.map(|s| *s)),
            other => panic!("unexpected answer {:?}", other.map(|_| ())),
        }
        k += 1;
    }
    assert!(job.done());
    let spread = job.finish(&campaign, &mut |_, _| {});
    let (Response::Diagnosis { diagnosis: a, .. }, Response::Diagnosis { diagnosis: b, .. }) = (&single, &spread) else { panic!("not diagnoses") };
    assert!(a.candidates.iter().any(|c| c.effect == "gas"));
    assert_eq!(serde_json::to_string(a).unwrap(), serde_json::to_string(b).unwrap());
}

#[wasm_bindgen_test]
fn sin_cos_is_std_sin_and_cos_bit_for_bit_in_wasm() {
    assert_eq!(sin_cos_mismatch(), None);
}

#[wasm_bindgen_test]
fn saturated_tanh_is_std_tanh_bit_for_bit_in_wasm() {
    let mut x = TANH_SATURATION;
    while x < 60.0 {
        assert_eq!(x.tanh().to_bits(), 1.0f64.to_bits(), "tanh({x}) is not 1");
        assert_eq!(tanh(-x).to_bits(), (-x).tanh().to_bits());
        x = f64::from_bits(x.to_bits() + (1 << 40));
    }
    for x in [0.0, 0.3, 1.0, 19.0, 1e300, f64::INFINITY] {
        assert_eq!(tanh(x).to_bits(), x.tanh().to_bits());
    }
}
