//! The page: reads the scenario from the URL fragment, binds the controls, sends work to the
//! Web Worker and draws what comes back. No physics here: only the library's public types.
use crate::scenario::{Scenario, Section};
use crate::web::protocol::{Request, Response};
use std::cell::RefCell;
use std::collections::HashMap;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

mod bench;
mod car;
mod designer;
pub mod dom;
pub mod export;
mod measure;
mod optimize;
pub mod workers;

pub struct App {
    pub scenario: Scenario,
    worker: Option<workers::WorkerHandle>,
    next_id: u32,
    /// Latest request id per kind of job: older answers are dropped.
    latest: HashMap<Job, u32>,
    pub bench: Option<crate::web::protocol::BenchResult>,
    pub measure: measure::MeasureUi,
    pub car: Option<crate::web::protocol::CarResult>,
    pub optimize_best: Option<crate::car::SuspensionDesign>,
    /// Best and mean objective per generation of the last finished run.
    pub optimize_history: Option<(Vec<f64>, Vec<f64>)>,
    /// The fragment this page last wrote, to tell our own `hashchange` from the user's.
    written_fragment: String,
}

thread_local! {
    static APP: RefCell<Option<App>> = const { RefCell::new(None) };
}

pub fn with_app<R>(f: impl FnOnce(&mut App) -> R) -> R {
    APP.with(|a| f(a.borrow_mut().as_mut().expect("app started")))
}

const SECTIONS: [(Section, &str); 5] = [
    (Section::Designer, "designer"),
    (Section::Bench, "bench"),
    (Section::Measure, "measure"),
    (Section::Car, "car"),
    (Section::Optimize, "optimize"),
];

pub fn start() {
    let hash = web_sys::window().and_then(|w| w.location().hash().ok()).unwrap_or_default();
    let (scenario, notices) = Scenario::from_fragment(&hash);
    APP.with(|a| {
        *a.borrow_mut() = Some(App {
            scenario,
            worker: None,
            next_id: 1,
            latest: HashMap::new(),
            bench: None,
            measure: Default::default(),
            car: None,
            optimize_best: None,
            optimize_history: None,
            written_fragment: String::new(),
        })
    });
    show_notices(&notices.iter().map(|n| n.message.clone()).collect::<Vec<_>>());
    spawn_worker();
    for (section, name) in SECTIONS {
        dom::on(&format!("tab-{name}"), "click", move |_| {
            with_app(|app| app.scenario.section = section);
            show_section();
            scenario_changed();
        });
    }
    if let Some(list) = dom::by_id("presets") {
        for p in crate::scenario::presets() {
            let a = dom::element("a", p.name);
            let _ = a.set_attribute("href", &format!("#{}", p.scenario.to_fragment()));
            let _ = a.set_attribute("title", p.what);
            let _ = list.append_child(&a);
        }
    }
    bind_tab_keys();
    designer::bind();
    bench::bind();
    measure::bind();
    car::bind();
    optimize::bind();
    bind_share();
    load_scenario_into_page();
    dom::on_element(&web_sys::window().unwrap().unchecked_into(), "hashchange", |_| {
        let hash = web_sys::window().and_then(|w| w.location().hash().ok()).unwrap_or_default();
        let ours = with_app(|app| app.written_fragment == hash.trim_start_matches('#'));
        if !ours {
            let (s, notices) = Scenario::from_fragment(&hash);
            show_notices(&notices.iter().map(|n| n.message.clone()).collect::<Vec<_>>());
            with_app(|app| {
                app.scenario = s;
                app.car = None;
            });
            load_scenario_into_page();
        }
    });
    dom::set_attr("app", "data-ready", "1");
}

/// Puts the scenario into every control and recomputes.
fn load_scenario_into_page() {
    designer::load();
    bench::load();
    measure::load();
    car::load();
    optimize::load();
    // After the controls hold the scenario: opening the Suspension section runs the car from
    // its inputs (before, a link to it read empty fields: "k1: '' is not a number").
    show_section();
    designer::recompute();
    bench::run();
    scenario_changed();
}

fn show_section() {
    let current = with_app(|app| app.scenario.section);
    for (section, name) in SECTIONS {
        let on = section == current;
        dom::set_hidden(&format!("section-{name}"), !on);
        dom::set_attr(&format!("tab-{name}"), "aria-selected", if on { "true" } else { "false" });
        dom::set_attr(&format!("tab-{name}"), "tabindex", if on { "0" } else { "-1" });
        if on {
            tab_into_view(&format!("tab-{name}"));
        }
    }
    // The car takes well under a second: show its numbers as soon as the section opens.
    if current == Section::Car && with_app(|app| app.car.is_none()) {
        car::run();
    }
}

/// On a narrow screen the tabs are one row that scrolls sideways: keep the open tab in view
/// (the row only, never the page).
fn tab_into_view(id: &str) {
    let (Some(nav), Some(tab)) = (dom::by_id("tabs"), dom::by_id(id).and_then(|t| t.dyn_into::<web_sys::HtmlElement>().ok())) else {
        return;
    };
    // The row is `position: relative`, so a tab's offsetLeft is measured from the row.
    let (left, right) = (tab.offset_left(), tab.offset_left() + tab.offset_width());
    let (shown, width) = (nav.scroll_left(), nav.client_width());
    if left < shown {
        nav.set_scroll_left(left);
    } else if right > shown + width {
        nav.set_scroll_left(right - width);
    }
}

/// Arrow keys, Home and End move between the section tabs (WAI-ARIA tabs pattern).
fn bind_tab_keys() {
    for (i, (_, name)) in SECTIONS.iter().enumerate() {
        dom::on(&format!("tab-{name}"), "keydown", move |e| {
            let Some(k) = e.dyn_ref::<web_sys::KeyboardEvent>() else { return };
            let n = SECTIONS.len();
            let j = match k.key().as_str() {
                "ArrowRight" => (i + 1) % n,
                "ArrowLeft" => (i + n - 1) % n,
                "Home" => 0,
                "End" => n - 1,
                _ => return,
            };
            e.prevent_default();
            with_app(|app| app.scenario.section = SECTIONS[j].0);
            show_section();
            scenario_changed();
            if let Some(t) = dom::by_id(&format!("tab-{}", SECTIONS[j].1)).and_then(|t| t.dyn_into::<web_sys::HtmlElement>().ok()) {
                let _ = t.focus();
            }
        });
    }
}

pub fn show_notices(messages: &[String]) {
    dom::clear("notice");
    dom::set_hidden("notice", messages.is_empty());
    if let Some(box_) = dom::by_id("notice") {
        for m in messages {
            let _ = box_.append_child(&dom::element("p", m));
        }
    }
}

/// The geometry or the bench test changed: b, C1, C2 and Re follow both (the Reynolds number
/// follows the test), and the bench forces follow the geometry.
pub fn device_changed() {
    designer::recompute();
    bench::run();
}

/// What the URL carries: every setting the user changed (the fragment lists only values off
/// their defaults), but the loaded measurements (a sample campaign's name, the names of the
/// user's files) only where they are used: while Measurements is open, or when the car runs
/// the inerter identified there. A link copied on the Designer does not load a campaign.
fn for_url(s: &Scenario) -> Scenario {
    let identified = s.car.inerter == crate::scenario::InerterChoice::Identified;
    let uses_measurements = match s.section {
        Section::Measure => true,
        Section::Car | Section::Optimize => identified,
        Section::Designer | Section::Bench => false,
    };
    let mut out = s.clone();
    if !uses_measurements {
        out.measure.sample.clear();
        out.measure.files.clear();
    }
    out
}

/// Writes the scenario to the URL fragment and the share link.
pub fn scenario_changed() {
    let frag = with_app(|app| {
        let f = for_url(&app.scenario).to_fragment();
        app.written_fragment = f.clone();
        f
    });
    if let Some(w) = web_sys::window() {
        if let Ok(h) = w.history() {
            let _ = h.replace_state_with_url(&JsValue::NULL, "", Some(&format!("#{frag}")));
        }
        let href = w.location().href().unwrap_or_default();
        dom::set_value("share-url", &href);
    }
}

fn bind_share() {
    // The whole scenario with the current fit; `inerter-lab scenario FILE.json` reads it.
    dom::on("export-scenario", "click", |_| {
        let doc = with_app(|app| serde_json::json!({ "scenario": app.scenario, "fit": app.measure.report }));
        export::text_file(&serde_json::to_string_pretty(&doc).unwrap_or_default(), "application/json", "inerter-scenario.json");
    });
    dom::on("share-link", "click", |_| {
        let href = web_sys::window().and_then(|w| w.location().href().ok()).unwrap_or_default();
        dom::set_value("share-url", &href);
        if let Some(i) = dom::input("share-url") {
            i.select();
        }
        let copied = web_sys::window().map(|w| w.navigator().clipboard()).map(|c| c.write_text(&href)).is_some();
        dom::set_text("share-status", if copied { "Link copied to the clipboard." } else { "Select the link above and copy it." });
    });
}

thread_local! {
    static DIAGNOSIS_POOL: RefCell<workers::DiagnosisPool> = RefCell::new(workers::DiagnosisPool::default());
}

/// Relay messages of the main worker's diagnosis pool (see [`workers::DiagnosisPool`]).
fn relay(v: &JsValue) -> bool {
    use workers::{field, relay};
    let to_main = |m: JsValue| with_app(|app| app.worker.as_ref().map(|w| w.post_raw(m)));
    if let Some(n) = field(v, relay::START).and_then(|n| n.as_f64()) {
        DIAGNOSIS_POOL.with(|p| {
            p.borrow_mut().start(n as usize, move |m: JsValue| {
                // A pool worker died: stop them all, tell the main worker.
                if field(&m, relay::ERROR).is_some() {
                    DIAGNOSIS_POOL.with(|p| p.borrow_mut().stop());
                }
                to_main(m);
            })
        });
        return true;
    }
    if let Some(i) = field(v, relay::TO).and_then(|i| i.as_f64()) {
        let data = field(v, relay::DATA).unwrap_or(JsValue::NULL);
        DIAGNOSIS_POOL.with(|p| p.borrow().post(i as usize, &data));
        return true;
    }
    false
}

fn spawn_worker() {
    let on_error = || {
        show_notices(&[
            "The computation worker stopped unexpectedly; it was restarted with your loaded tests. Run the last job again.".into()
        ]);
        restart_worker();
    };
    match workers::WorkerHandle::spawn_with_relay(on_response, on_error, relay) {
        Ok(w) => with_app(|app| app.worker = Some(w)),
        Err(e) => show_notices(&[format!("The computation worker could not start: {e}")]),
    }
}

/// Stops the worker (whatever it is computing) and starts a fresh one with the loaded tests:
/// how long jobs are cancelled, and how a crashed worker comes back.
pub fn restart_worker() {
    DIAGNOSIS_POOL.with(|p| p.borrow_mut().stop());
    with_app(|app| {
        if let Some(w) = app.worker.take() {
            w.terminate();
        }
        app.latest.clear();
    });
    spawn_worker();
    measure::restore_after_restart();
}

/// The kinds of work the page gives the main worker: a newer request of a kind supersedes an
/// older one still running (its answer is dropped).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Job {
    Geometry,
    Bench,
    /// Loading, removing or clearing measurement files.
    Measure,
    /// Fit and diagnosis of the loaded tests.
    Fit,
    Car,
    /// The optimisation's closing summary (its evaluations go to the pool).
    Optimize,
}

/// Sends a request of `kind`; an older request of the same kind still running is superseded.
pub fn send(kind: Job, make: impl FnOnce(u32) -> Request) {
    with_app(|app| {
        let id = app.next_id;
        app.next_id += 1;
        app.latest.insert(kind, id);
        if let Some(w) = &app.worker {
            w.post(&make(id));
        }
    });
}

fn is_latest(kind: Job, id: u32) -> bool {
    with_app(|app| app.latest.get(&kind) == Some(&id))
}

fn on_response(resp: Response) {
    match resp {
        // The worker handle consumes it.
        Response::Ready => {}
        Response::Progress { id, fraction, message } => {
            if is_latest(Job::Bench, id) {
                bench::progress(fraction, &message);
            } else if is_latest(Job::Fit, id) {
                measure::progress(fraction, &message);
            } else if is_latest(Job::Car, id) {
                car::progress(fraction, &message);
            } else if is_latest(Job::Optimize, id) {
                optimize::progress(fraction, &message);
            }
        }
        Response::Error { id, error } => {
            if is_latest(Job::Geometry, id) {
                designer::show_error(&error);
            } else if is_latest(Job::Bench, id) {
                bench::show_error(&error);
            } else if is_latest(Job::Fit, id) || is_latest(Job::Measure, id) {
                measure::show_error(&error);
            } else if is_latest(Job::Car, id) {
                car::show_error(&error);
            } else if is_latest(Job::Optimize, id) {
                optimize::show_error(&error);
            }
        }
        Response::Geometry { id, derived, flow } => {
            if is_latest(Job::Geometry, id) {
                designer::show(&derived, &flow);
            }
        }
        Response::Bench { id, result } => {
            if is_latest(Job::Bench, id) {
                bench::show(result);
            }
        }
        // Every measurement answer is the worker's true state: always show it.
        Response::Campaign { tests, errors, sample, .. } => measure::show_campaign(tests, errors, sample),
        Response::Fit { id, report, plots } => {
            if is_latest(Job::Fit, id) {
                measure::show_fit(report, plots);
            }
        }
        Response::Car { id, result } => {
            if is_latest(Job::Car, id) {
                car::show(result);
            }
        }
        Response::CarAudit { id, audit } => {
            if is_latest(Job::Car, id) {
                car::show_audit(audit);
            }
        }
        Response::Optimization { id, summary } => {
            if is_latest(Job::Optimize, id) {
                optimize::show(summary);
            }
        }
        // Evaluations go to the optimiser's own pool workers, never to this one.
        Response::Evaluations { .. } => {}
        Response::Diagnosis { id, diagnosis, plots } => {
            if is_latest(Job::Fit, id) {
                measure::show_diagnosis(diagnosis, plots);
            }
        }
    }
}
