//! Measurements section: load bench data, see where the model fails, find the missing effect,
//! add it, refit, watch the error fall. The data stay in the worker; the page lists, asks and
//! draws.
use super::{dom, export, scenario_changed, send, with_app, Job};
use crate::effects::{Effect, Model, REGISTRY};
use crate::identify::samples::SampleInfo;
use crate::identify::{DerivativeMethod, Diagnosis, DiagnosticPlots, FitReport, MAX_FILE_BYTES};
use crate::plot::Chart;
use crate::web::plot::{self, Series};
use crate::web::protocol::{Request, TestSummary};
use crate::InputError;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{File, FileList, FileReader, HtmlElement};

mod cards;
mod files;
mod fit;
mod measured;
mod plots;
pub use files::*;
pub use fit::*;
use measured::*;
use plots::*;

/// One step of the error waterfall.
#[derive(Clone, Debug)]
pub struct Step {
    pub effects: String,
    pub nrmse: f64,
    pub params: usize,
    /// ΔBIC the diagnosis gave for the effect added at this step (negative is better).
    pub delta_bic: Option<f64>,
    /// NRMSE on data the fit did not see, when the fit reports one (drawn beside the bar).
    pub held_out: Option<f64>,
}

#[derive(Default)]
pub struct MeasureUi {
    pub tests: Vec<TestSummary>,
    pub sample: Option<SampleInfo>,
    pub report: Option<FitReport>,
    pub plots: Option<DiagnosticPlots>,
    pub diagnosis: Option<Diagnosis>,
    pub waterfall: Vec<Step>,
    /// Model changes, for undo and redo.
    pub history: crate::history::History<String>,
    /// ΔBIC of the suggestion being added (kept until its fit arrives).
    pub pending_delta_bic: Option<f64>,
    /// The user's files as read, so a restarted worker (cancel, crash) gets them back.
    pub files: Vec<(String, String)>,
    /// The next campaign answer only restores a restarted worker: keep the fit and waterfall.
    pub restoring: bool,
}

/// Effects a user may add ([`crate::effects::Effect::listed`]).
fn addable() -> Vec<&'static str> {
    REGISTRY.iter().filter(|e| e.listed()).map(|e| e.info().id).collect()
}

/// Whether every model carries the effect, so its box stays ticked and out of the model text.
fn always(id: &str) -> bool {
    crate::effects::lookup(id).is_some_and(|e| e.always_fitted())
}

fn current_effects() -> String {
    with_app(|app| if app.scenario.measure.effects.is_empty() { "paper".to_string() } else { app.scenario.measure.effects.clone() })
}

fn current_customs() -> Vec<String> {
    with_app(|app| app.scenario.measure.customs.clone())
}

fn model_ids(effects: &str) -> Vec<&'static str> {
    Model::parse_with(effects, &current_customs()).map(|m| m.ids()).unwrap_or_default()
}

/// What the diagnosis box says before the first diagnosis of the loaded tests.
pub(super) const DIAGNOSE_EMPTY: &str = "The diagnosis appears here: press “Diagnose: what is missing?” to test what the residual still holds and try every missing effect; the verdict and the suggestions, best first, come with one-click “add and refit”.";

/// Shows only what has content: the loaded tests' table once there are tests, the fit's results
/// once there is a fit (else the empty state's one line), the diagnosis and its table of
/// candidates once there is a diagnosis (else one line saying what to press).
pub(super) fn refresh_boxes() {
    let (tests, fit, diagnosis) = with_app(|app| {
        let m = &app.measure;
        (!m.tests.is_empty(), m.report.is_some() || !m.waterfall.is_empty(), m.diagnosis.is_some())
    });
    dom::set_hidden("measure-tests-box", !tests);
    dom::set_hidden("measure-empty", fit || diagnosis);
    dom::set_hidden("measure-fit-box", !(fit || diagnosis));
    dom::set_hidden("diagnose-box", !diagnosis);
    dom::set_hidden("diagnose-candidates-box", !diagnosis);
    dom::set_hidden("diagnose-empty", diagnosis);
}

pub fn bind() {
    // The file size limit as the library enforces it (the message of `files.rs` gives the same).
    dom::set_text("measure-limit", &format!("{:.0} MB", MAX_FILE_BYTES as f64 / 1e6));
    // Effect checkboxes, one per effect of the library, with its explanation as a tooltip.
    if let Some(list) = dom::by_id("measure-effects") {
        for id in addable() {
            let info = crate::effects::lookup(id).unwrap().info();
            let label = dom::element("label", "");
            let cb = dom::element("input", "");
            let _ = cb.set_attribute("type", "checkbox");
            let _ = cb.set_attribute("id", &format!("measure-eff-{id}"));
            let _ = cb.set_attribute("data-effect", id);
            if always(id) {
                let _ = cb.set_attribute("disabled", "");
            }
            let _ = label.append_child(&cb);
            let _ = label.append_child(&dom::element("span", &format!(" {} ({id})", info.title)));
            let _ = list.append_child(&label);
            let card = effect_card(info, false);
            card.set_id(&format!("card-{id}"));
            let _ = list.append_child(&card);
            dom::on_element(&cb, "change", |_| on_effects_changed());
        }
    }
    if let Some(sel) = dom::select("measure-sample") {
        for s in crate::identify::samples::list() {
            let o = dom::element("option", &s.title);
            let _ = o.set_attribute("value", &s.name);
            let _ = sel.append_child(&o);
        }
        // Real measurements, after the synthetic campaigns (loaded as a user's files are).
        let o = dom::element("option", MEASURED_TITLE);
        let _ = o.set_attribute("value", MEASURED);
        let _ = sel.append_child(&o);
    }
    dom::on("measure-sample-load", "click", |_| {
        let name = dom::input_value("measure-sample");
        load_sample(&name);
    });
    // The empty state's one click: the campaign chosen in the list (the first by default).
    dom::on("measure-empty-sample", "click", |_| {
        let name = dom::input_value("measure-sample");
        load_sample(&name);
    });
    dom::on("measurements-input", "change", |_| {
        if let Some(files) = dom::input("measurements-input").and_then(|i| i.files()) {
            read_files(&files);
        }
    });
    bind_drop_zone();
    dom::on("measure-clear", "click", |_| {
        with_app(|app| {
            app.measure = MeasureUi::default();
            app.scenario.measure.sample.clear();
            app.scenario.measure.files.clear();
        });
        send(Job::Measure, |id| Request::MeasureClear { id });
        scenario_changed();
    });
    dom::on("fit-run", "click", |_| fit());
    dom::on("measure-derivatives", "change", |_| on_derivatives_changed());
    dom::on("measure-cutoff", "change", |_| on_derivatives_changed());
    let add = || {
        let text = dom::input_value("custom-effect-input");
        match add_custom(&text) {
            Ok(()) => dom::set_value("custom-effect-input", ""),
            Err(e) => dom::set_text("custom-effect-error", &format!("Not added: {e}")),
        }
    };
    // Stateful templates (effects::custom::TEMPLATES): choosing one fills the field to edit.
    if let Some(sel) = dom::select("custom-effect-template") {
        for (name, _) in crate::effects::custom::TEMPLATES {
            let o = dom::element("option", name);
            let _ = o.set_attribute("value", name);
            let _ = sel.append_child(&o);
        }
    }
    dom::on("custom-effect-template", "change", |_| {
        let name = dom::input_value("custom-effect-template");
        if let Some((_, text)) = crate::effects::custom::TEMPLATES.iter().find(|(n, _)| *n == name) {
            dom::set_value("custom-effect-input", text);
            if let Some(i) = dom::input("custom-effect-input") {
                let _ = i.focus();
            }
        }
        dom::set_value("custom-effect-template", "");
    });
    dom::on("custom-effect-add", "click", move |_| add());
    dom::on("custom-effect-input", "keydown", move |ev| {
        if ev.dyn_ref::<web_sys::KeyboardEvent>().is_some_and(|k| k.key() == "Enter") {
            add();
        }
    });
    dom::on("diagnose-run", "click", |_| diagnose());
    dom::on("measure-undo", "click", |_| undo());
    dom::on("measure-redo", "click", |_| redo());
    dom::on("measure-cancel", "click", |_| {
        super::restart_worker();
        busy(false, "Cancelled. The loaded tests are kept.");
    });
    dom::on("measure-test", "change", |_| draw_plots());
    dom::on("measure-reveal", "click", |_| {
        let answer = with_app(|app| app.measure.sample.as_ref().map(|s| s.answer.clone()));
        if let Some(a) = answer {
            dom::set_text("measure-answer", &a);
        }
    });
    dom::on("measure-export-csv", "click", |_| export_csv());
    dom::on("measure-export-png", "click", |_| {
        for id in PLOT_IDS {
            export::canvas_png(id, &format!("inerter-{id}.png"));
        }
    });
    dom::on("measure-export-json", "click", |_| export_json());
}

/// The method the two controls name; Err with the reason for a cutoff that is not a number > 0.
fn chosen_derivatives() -> Result<DerivativeMethod, String> {
    let method = dom::input_value("measure-derivatives");
    let text = if method == crate::identify::derivatives::BUTTERWORTH {
        format!("{method}:{}", dom::input_value("measure-cutoff").trim())
    } else {
        method
    };
    text.parse()
}

fn on_derivatives_changed() {
    let butterworth = dom::input_value("measure-derivatives") == crate::identify::derivatives::BUTTERWORTH;
    dom::set_hidden("measure-cutoff-box", !butterworth);
    match chosen_derivatives() {
        Ok(m) => {
            dom::set_text("measure-derivatives-error", "");
            with_app(|app| app.scenario.measure.derivatives = m);
            scenario_changed();
            if !with_app(|app| app.measure.tests.is_empty()) {
                fit();
            }
        }
        Err(e) => dom::set_text("measure-derivatives-error", &format!("Not changed: {e}.")),
    }
}

/// The controls showing `m`.
fn show_derivatives(m: DerivativeMethod) {
    let (method, cutoff) = match m {
        DerivativeMethod::Auto => (crate::identify::derivatives::AUTO, None),
        DerivativeMethod::SavitzkyGolay(_) => (crate::identify::derivatives::SAVITZKY_GOLAY, None),
        DerivativeMethod::Butterworth(hz) => (crate::identify::derivatives::BUTTERWORTH, Some(hz)),
    };
    dom::set_value("measure-derivatives", method);
    if let Some(hz) = cutoff {
        dom::set_value("measure-cutoff", &hz.to_string());
    }
    dom::set_hidden("measure-cutoff-box", cutoff.is_none());
}

pub fn load() {
    show_derivatives(with_app(|app| app.scenario.measure.derivatives));
    let effects = current_effects();
    let (sample, files) = with_app(|app| (app.scenario.measure.sample.clone(), app.scenario.measure.files.clone()));
    let ids = model_ids(&effects);
    for id in addable() {
        dom::set_checked(&format!("measure-eff-{id}"), ids.contains(&id));
    }
    show_customs();
    if !sample.is_empty() {
        dom::set_value("measure-sample", &sample);
        let loaded = with_app(|app| app.measure.sample.as_ref().map(|s| s.name == sample).unwrap_or(false));
        if !loaded {
            load_sample(&sample);
        }
    }
    if !files.is_empty() && with_app(|app| app.measure.tests.is_empty()) && is_measured(&files) {
        // A link to the measured sample (its file names): fetch them again.
        dom::set_value("measure-sample", MEASURED);
        load_measured(&files);
    } else if !files.is_empty() && with_app(|app| app.measure.tests.is_empty()) {
        dom::set_text(
            "measure-files-note",
            &format!("This link was made with your own files, which links do not carry. Load them again: {}.", files.join(", ")),
        );
    }
}

fn load_sample(name: &str) {
    if name == MEASURED {
        load_measured(&[]);
        return;
    }
    let name = name.to_string();
    with_app(|app| {
        app.scenario.measure.sample = name.clone();
        app.scenario.measure.files.clear();
        app.measure.waterfall.clear();
        app.measure.history.clear();
        app.measure.files.clear();
        app.measure.diagnosis = None;
    });
    dom::set_text("measure-answer", "");
    dom::set_text("measure-status", "Generating the synthetic campaign…");
    send(Job::Measure, |id| Request::MeasureSample { id, name });
    scenario_changed();
}

fn on_effects_changed() {
    let customs: Vec<&'static str> =
        current_customs().iter().filter_map(|c| crate::effects::custom::define(c).ok()).map(|e| e.info().id).collect();
    let ids: Vec<&str> = addable().into_iter().chain(customs).filter(|id| dom::checked(&format!("measure-eff-{id}"))).collect();
    let effects = normalise(&ids);
    set_model(effects, None);
}

/// `paper,...` when the model contains the paper's four effects, else the plain list.
fn normalise(ids: &[&str]) -> String {
    let paper: Vec<&str> = crate::effects::PAPER.into_iter().filter(|e| !always(e)).collect();
    if paper.iter().all(|p| ids.contains(p)) {
        let extra: Vec<&str> = ids.iter().copied().filter(|i| !paper.contains(i) && !always(i)).collect();
        if extra.is_empty() {
            "paper".into()
        } else {
            format!("paper,{}", extra.join(","))
        }
    } else {
        ids.iter().copied().filter(|i| !always(i)).collect::<Vec<_>>().join(",")
    }
}

/// Changes the model (remembering the old one for undo) and refits.
fn set_model(effects: String, delta_bic: Option<f64>) {
    let old = current_effects();
    if old == effects {
        return;
    }
    with_app(|app| {
        app.measure.history.changed(old);
        app.scenario.measure.effects = effects;
        app.measure.pending_delta_bic = delta_bic;
        app.measure.diagnosis = None;
    });
    dom::clear("diagnose-suggestions");
    dom::clear("diagnose-indistinguishable");
    dom::set_text("diagnose-verdict", "");
    dom::set_text("diagnose-empty", "The model changed: press “Diagnose: what is missing?” again to see what is still missing.");
    refresh_boxes();
    load();
    scenario_changed();
    fit();
}

fn undo() {
    let current = current_effects();
    let Some(prev) = with_app(|app| app.measure.history.undo(current)) else { return };
    with_app(|app| {
        app.scenario.measure.effects = prev;
        app.measure.waterfall.pop();
        app.measure.waterfall.pop(); // the refit below adds the step back
        app.measure.pending_delta_bic = None;
    });
    load();
    scenario_changed();
    fit();
}

fn redo() {
    let current = current_effects();
    let Some(next) = with_app(|app| app.measure.history.redo(current)) else { return };
    with_app(|app| {
        app.scenario.measure.effects = next;
        app.measure.pending_delta_bic = None;
    });
    load();
    scenario_changed();
    fit();
}
