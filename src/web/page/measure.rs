//! Measurements section: load bench data, see where the model fails, find the missing effect,
//! add it, refit, watch the error fall. The data stay in the worker; the page lists, asks and
//! draws.
use super::{dom, export, scenario_changed, send, with_app, Job};
use crate::effects::{Model, REGISTRY};
use crate::identify::samples::SampleInfo;
use crate::identify::{Diagnosis, DiagnosticPlots, FitReport, MAX_FILE_BYTES};
use crate::plot::Chart;
use crate::web::plot::{self, Series};
use crate::web::protocol::{Request, TestSummary};
use crate::InputError;
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{File, FileList, FileReader, HtmlElement};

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

/// Effects a user may add (the printed-eq.-14 variant is only for the bench's demonstration).
fn addable() -> Vec<&'static str> {
    REGISTRY.iter().map(|e| e.info().id).filter(|id| *id != "quadratic_as_printed").collect()
}

fn current_effects() -> String {
    with_app(|app| if app.scenario.measure.effects.is_empty() { "paper".to_string() } else { app.scenario.measure.effects.clone() })
}

fn model_ids(effects: &str) -> Vec<&'static str> {
    Model::parse(effects).map(|m| m.ids()).unwrap_or_default()
}

pub fn bind() {
    // Effect checkboxes, one per effect of the library, with its explanation as a tooltip.
    if let Some(list) = dom::by_id("measure-effects") {
        for id in addable() {
            let info = crate::effects::lookup(id).unwrap().info();
            let label = dom::element("label", "");
            let cb = dom::element("input", "");
            let _ = cb.set_attribute("type", "checkbox");
            let _ = cb.set_attribute("id", &format!("measure-eff-{id}"));
            let _ = cb.set_attribute("data-effect", id);
            if id == "offset" {
                let _ = cb.set_attribute("disabled", "");
            }
            let _ = label.append_child(&cb);
            let _ = label.append_child(&dom::element("span", &format!(" {} ({id})", info.title)));
            let _ = list.append_child(&label);
            let _ = list.append_child(&effect_card(&info, false));
            dom::on_element(&cb, "change", |_| on_effects_changed());
        }
    }
    if let Some(sel) = dom::select("measure-sample") {
        for s in crate::identify::samples::list() {
            let o = dom::element("option", &s.title);
            let _ = o.set_attribute("value", &s.name);
            let _ = sel.append_child(&o);
        }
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

pub fn load() {
    let effects = current_effects();
    let (sample, files) = with_app(|app| (app.scenario.measure.sample.clone(), app.scenario.measure.files.clone()));
    let ids = model_ids(&effects);
    for id in addable() {
        dom::set_checked(&format!("measure-eff-{id}"), ids.contains(&id));
    }
    if !sample.is_empty() {
        dom::set_value("measure-sample", &sample);
        let loaded = with_app(|app| app.measure.sample.as_ref().map(|s| s.name == sample).unwrap_or(false));
        if !loaded {
            load_sample(&sample);
        }
    }
    if !files.is_empty() && with_app(|app| app.measure.tests.is_empty()) {
        dom::set_text(
            "measure-files-note",
            &format!("This link was made with your own files, which links do not carry. Load them again: {}.", files.join(", ")),
        );
    }
}

fn load_sample(name: &str) {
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

fn bind_drop_zone() {
    let Some(zone) = dom::by_id("measure-drop") else { return };
    for ev in ["dragenter", "dragover"] {
        dom::on_element(&zone, ev, |e| {
            e.prevent_default();
            dom::set_class("measure-drop", "over", true);
        });
    }
    dom::on_element(&zone, "dragleave", |_| dom::set_class("measure-drop", "over", false));
    dom::on_element(&zone, "drop", |e| {
        e.prevent_default();
        dom::set_class("measure-drop", "over", false);
        if let Some(files) = e.dyn_ref::<web_sys::DragEvent>().and_then(|d| d.data_transfer()).and_then(|dt| dt.files()) {
            read_files(&files);
        }
    });
    // Keyboard users open the file picker from the drop zone.
    dom::on_element(&zone, "keydown", |e| {
        if let Some(k) = e.dyn_ref::<web_sys::KeyboardEvent>() {
            if k.key() == "Enter" || k.key() == " " {
                e.prevent_default();
                if let Some(i) = dom::by_id("measurements-input").and_then(|i| i.dyn_into::<HtmlElement>().ok()) {
                    i.click();
                }
            }
        }
    });
}

/// Reads the chosen files as text (refusing oversized ones before reading) and sends them.
fn read_files(list: &FileList) {
    let files: Vec<File> = (0..list.length()).filter_map(|i| list.get(i)).collect();
    if files.is_empty() {
        return;
    }
    let total = files.len();
    let collected: Rc<RefCell<(Vec<(String, String)>, Vec<InputError>, usize)>> = Rc::new(RefCell::new((Vec::new(), Vec::new(), 0)));
    dom::set_text("measure-status", &format!("Reading {total} file(s)…"));
    for f in files {
        let name = f.name();
        if f.size() > MAX_FILE_BYTES as f64 {
            let mut c = collected.borrow_mut();
            c.1.push(InputError::new(
                name.clone(),
                format!("file is {:.1} MB; the limit is {:.0} MB (one bench test per file)", f.size() / 1e6, MAX_FILE_BYTES as f64 / 1e6),
            ));
            c.2 += 1;
            drop(c);
            finish_reading(&collected, total);
            continue;
        }
        let Ok(reader) = FileReader::new() else { continue };
        let r2 = reader.clone();
        let coll = collected.clone();
        let onload = Closure::once(move |_e: web_sys::Event| {
            let text = r2.result().ok().and_then(|v| v.as_string()).unwrap_or_default();
            {
                let mut c = coll.borrow_mut();
                c.0.push((name, text));
                c.2 += 1;
            }
            finish_reading(&coll, total);
        });
        let coll_err = collected.clone();
        let fname = f.name();
        let onerror = Closure::once(move |_e: web_sys::Event| {
            {
                let mut c = coll_err.borrow_mut();
                c.1.push(InputError::new(fname, "the browser could not read the file"));
                c.2 += 1;
            }
            finish_reading(&coll_err, total);
        });
        reader.set_onload(Some(onload.as_ref().unchecked_ref()));
        reader.set_onerror(Some(onerror.as_ref().unchecked_ref()));
        onload.forget();
        onerror.forget();
        let _ = reader.read_as_text(&f);
    }
}

thread_local! {
    static READ_ERRORS: RefCell<Vec<InputError>> = const { RefCell::new(Vec::new()) };
}

fn finish_reading(c: &Rc<RefCell<(Vec<(String, String)>, Vec<InputError>, usize)>>, total: usize) {
    if c.borrow().2 < total {
        return;
    }
    let (files, errors, _) = std::mem::take(&mut *c.borrow_mut());
    READ_ERRORS.with(|r| *r.borrow_mut() = errors);
    with_app(|app| {
        app.scenario.measure.sample.clear();
        for (n, text) in &files {
            if !app.scenario.measure.files.contains(n) {
                app.scenario.measure.files.push(n.clone());
            }
            app.measure.files.retain(|(m, _)| m != n);
            app.measure.files.push((n.clone(), text.clone()));
        }
    });
    dom::set_text("measure-files-note", "");
    send(Job::Measure, |id| Request::MeasureFiles { id, files });
}

/// After the worker was restarted (cancel or crash): load the same tests into the new one.
pub fn restore_after_restart() {
    let (sample, files) = with_app(|app| (app.scenario.measure.sample.clone(), app.measure.files.clone()));
    if sample.is_empty() && files.is_empty() {
        return;
    }
    with_app(|app| app.measure.restoring = true);
    if sample.is_empty() {
        send(Job::Measure, |id| Request::MeasureFiles { id, files });
    } else {
        send(Job::Measure, |id| Request::MeasureSample { id, name: sample });
    }
}

/// The worker's list of loaded tests (after any measurement request).
pub fn show_campaign(tests: Vec<TestSummary>, mut errors: Vec<InputError>, sample: Option<SampleInfo>) {
    let mut read_errors = READ_ERRORS.with(|r| std::mem::take(&mut *r.borrow_mut()));
    read_errors.append(&mut errors);
    let errors = read_errors;
    // Files the worker refused are not part of the scenario.
    with_app(|app| {
        app.scenario.measure.files.retain(|f| tests.iter().any(|t| &t.file == f));
        app.measure.files.retain(|(f, _)| tests.iter().any(|t| &t.file == f));
    });
    if with_app(|app| std::mem::take(&mut app.measure.restoring)) {
        return; // the same tests as before the restart: the fit shown still holds
    }
    clear_plots();
    dom::clear("measure-errors");
    if let Some(ul) = dom::by_id("measure-errors") {
        for e in &errors {
            let _ = ul.append_child(&dom::element("li", &e.to_string()));
        }
    }
    dom::set_hidden("measure-errors", errors.is_empty());
    dom::clear("measure-tests");
    if let Some(tb) = dom::by_id("measure-tests") {
        for t in &tests {
            let tr = dom::element("tr", "");
            for cell in [t.file.clone(), t.samples.to_string(), format!("{:.0}", t.rate), format!("{:.2}", t.duration)] {
                let _ = tr.append_child(&dom::element("td", &cell));
            }
            let td = dom::element("td", "");
            let b = dom::element("button", "remove");
            let _ = b.set_attribute("type", "button");
            let _ = b.set_attribute("aria-label", &format!("remove {}", t.file));
            let file = t.file.clone();
            dom::on_element(&b, "click", move |_| {
                let file = file.clone();
                with_app(|app| {
                    app.scenario.measure.files.retain(|f| f != &file);
                    app.measure.files.retain(|(f, _)| f != &file);
                });
                send(Job::Measure, |id| Request::MeasureRemove { id, file });
                scenario_changed();
            });
            let _ = td.append_child(&b);
            let _ = tr.append_child(&td);
            let _ = tb.append_child(&tr);
        }
    }
    let samples: usize = tests.iter().map(|t| t.samples).sum();
    dom::set_text("measure-status", &format!("{} test(s), {samples} samples loaded.", tests.len()));
    dom::set_text("measure-sample-how", sample.as_ref().map(|s| s.how_made.as_str()).unwrap_or(""));
    dom::set_hidden("measure-reveal", sample.as_ref().map(|s| s.hidden_effect.is_some() || s.answer.contains("no hidden")).unwrap_or(true));
    if let Some(sel) = dom::select("measure-test") {
        sel.set_text_content(None);
        for t in &tests {
            let o = dom::element("option", &t.file);
            let _ = o.set_attribute("value", &t.file);
            let _ = sel.append_child(&o);
        }
    }
    let has = !tests.is_empty();
    with_app(|app| {
        app.measure.tests = tests;
        app.measure.sample = sample;
        app.measure.report = None;
        app.measure.plots = None;
    });
    scenario_changed();
    if has {
        // A fresh campaign: fit the current model straight away (the first waterfall step).
        with_app(|app| app.measure.waterfall.clear());
        fit();
    } else {
        dom::set_text("fit-nrmse", "—");
    }
}

fn on_effects_changed() {
    let mut ids: Vec<&str> = addable().into_iter().filter(|id| dom::checked(&format!("measure-eff-{id}"))).collect();
    if !ids.contains(&"offset") {
        ids.push("offset");
    }
    let effects = normalise(&ids);
    set_model(effects, None);
}

/// `paper,...` when the model contains the paper's four effects, else the plain list.
fn normalise(ids: &[&str]) -> String {
    let paper: Vec<&str> = crate::effects::PAPER.into_iter().filter(|e| *e != "offset").collect();
    if paper.iter().all(|p| ids.contains(p)) {
        let extra: Vec<&str> = ids.iter().copied().filter(|i| !paper.contains(i) && *i != "offset").collect();
        if extra.is_empty() {
            "paper".into()
        } else {
            format!("paper,{}", extra.join(","))
        }
    } else {
        ids.iter().copied().filter(|i| *i != "offset").collect::<Vec<_>>().join(",")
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
    dom::set_text("diagnose-verdict", "The model changed: run the diagnosis again to see what is still missing.");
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

/// The current model and geometry for a fit, or `None` (with a message) when nothing is loaded.
fn fit_inputs() -> Option<(String, crate::inerter::Geometry)> {
    if with_app(|app| app.measure.tests.is_empty()) {
        dom::set_text("measure-status", "Load bench tests first (your CSV files or a sample campaign).");
        return None;
    }
    Some((current_effects(), with_app(|app| app.scenario.geometry)))
}

fn fit() {
    let Some((effects, geometry)) = fit_inputs() else { return };
    busy(true, "Fitting…");
    send(Job::Fit, |id| Request::Fit { id, effects, geometry });
}

fn diagnose() {
    let Some((effects, geometry)) = fit_inputs() else { return };
    busy(true, "Diagnosing: fitting the model plus each missing effect…");
    dom::clear("diagnose-suggestions");
    dom::set_text("diagnose-verdict", "");
    send(Job::Fit, |id| Request::Diagnose { id, effects, geometry });
}

fn busy(on: bool, message: &str) {
    dom::set_hidden("measure-progress", !on);
    dom::set_hidden("measure-cancel", !on);
    if on {
        dom::set_attr("measure-progress", "value", "0");
    }
    for id in ["fit-run", "diagnose-run"] {
        if let Some(b) = dom::by_id(id) {
            if on {
                let _ = b.set_attribute("disabled", "");
            } else {
                let _ = b.remove_attribute("disabled");
            }
        }
    }
    dom::set_text("measure-status", message);
}

pub fn progress(fraction: f64, message: &str) {
    dom::set_attr("measure-progress", "value", &format!("{fraction}"));
    dom::set_text("measure-status", &format!("{:.0} % — {message}", 100.0 * fraction));
}

pub fn show_error(e: &InputError) {
    busy(false, &format!("Not run: {e}"));
}

pub fn show_fit(report: FitReport, plots: DiagnosticPlots) {
    busy(false, "");
    let effects = current_effects();
    with_app(|app| {
        let delta_bic = app.measure.pending_delta_bic.take();
        app.measure.waterfall.push(Step {
            effects: effects.clone(),
            nrmse: report.nrmse,
            params: report.params.len(),
            delta_bic,
            held_out: None,
        });
    });
    show_report(&report);
    with_app(|app| {
        app.measure.report = Some(report);
        app.measure.plots = Some(plots);
    });
    draw_waterfall();
    draw_plots();
}

pub fn show_diagnosis(diagnosis: Diagnosis, plots: DiagnosticPlots) {
    busy(false, "");
    show_report(&diagnosis.fit);
    dom::set_text("diagnose-verdict", &diagnosis.verdict);
    dom::set_text("diagnose-criterion", &format!("Criterion: {}", diagnosis.criterion));
    dom::clear("diagnose-suggestions");
    if let Some(ol) = dom::by_id("diagnose-suggestions") {
        for s in &diagnosis.suggestions {
            let li = dom::element("li", "");
            let _ = li.set_attribute("data-testid", "diagnose-suggestion");
            let _ = li.set_attribute("data-effect", &s.effect);
            let title = crate::effects::lookup(&s.effect).map(|e| e.info().title).unwrap_or("");
            let _ = li.append_child(&dom::element("strong", &format!("{title} ({})", s.effect)));
            let _ = li.append_child(&dom::element("span", &format!("  NRMSE {:.4}, ΔBIC {:.0}", s.nrmse, s.delta_bic)));
            if !s.equally_good_with.is_empty() {
                let _ = li.append_child(&dom::element(
                    "em",
                    &format!("  — fits as well as: {} (not separable on these data)", s.equally_good_with.join(", ")),
                ));
            }
            let _ = li.append_child(&dom::element("p", &s.evidence));
            if let Some(info) = crate::effects::lookup(&s.effect).map(|e| e.info()) {
                let _ = li.append_child(&effect_card(&info, true));
            }
            let b = dom::element("button", &format!("Add {} and refit", s.effect));
            let _ = b.set_attribute("type", "button");
            let _ = b.set_attribute("data-testid", "diagnose-add");
            let (effect, dbic) = (s.effect.clone(), s.delta_bic);
            dom::on_element(&b, "click", move |_| add_effect(&effect, Some(dbic)));
            let _ = li.append_child(&b);
            let _ = ol.append_child(&li);
        }
    }
    dom::clear("diagnose-indistinguishable");
    if let Some(ul) = dom::by_id("diagnose-indistinguishable") {
        for i in &diagnosis.indistinguishable {
            let _ = ul.append_child(&dom::element("li", &format!("{} ≈ {}: {}", i.a, i.b, i.why)));
        }
    }
    // Every candidate tried, for the curious.
    dom::clear("diagnose-candidates");
    if let Some(tb) = dom::by_id("diagnose-candidates") {
        for c in &diagnosis.candidates {
            let tr = dom::element("tr", "");
            for cell in [
                c.effect.clone(),
                format!("{:.4}", c.nrmse),
                format!("{:.1}", c.delta_bic),
                if c.earns { "yes".into() } else { "no".into() },
            ] {
                let _ = tr.append_child(&dom::element("td", &cell));
            }
            let _ = tb.append_child(&tr);
        }
    }
    with_app(|app| {
        app.measure.diagnosis = Some(diagnosis);
        app.measure.plots = Some(plots);
    });
    draw_plots();
}

/// An effect explained without hover (touch screens): the physics, its fingerprint in the
/// loops, the reference; a tap opens it.
fn effect_card(info: &crate::effects::EffectInfo, open: bool) -> web_sys::Element {
    let d = dom::element("details", "");
    d.set_class_name("card");
    let _ = d.set_attribute("data-testid", "effect-card");
    if open {
        let _ = d.set_attribute("open", "");
    }
    let _ = d.append_child(&dom::element("summary", &format!("What is {}?", info.title.to_lowercase())));
    for (what, text) in [("Physics", info.explanation), ("Fingerprint in the loops", info.fingerprint), ("Reference", info.reference)] {
        if text.is_empty() {
            continue;
        }
        let p = dom::element("p", "");
        let _ = p.append_child(&dom::element("b", &format!("{what}: ")));
        let _ = p.append_child(&dom::element("span", text));
        let _ = d.append_child(&p);
    }
    d
}

fn add_effect(effect: &str, delta_bic: Option<f64>) {
    let effects = current_effects();
    let mut ids = model_ids(&effects);
    let Some(e) = crate::effects::lookup(effect) else { return };
    ids.push(e.info().id);
    let ids = Model::from_ids(&ids).ids();
    set_model(normalise(&ids), delta_bic);
}

fn show_report(r: &FitReport) {
    dom::set_text("fit-nrmse", &format!("{:.5}", r.nrmse));
    dom::set_text("fit-nrmse-pct", &format!("{:.2} %", 100.0 * r.nrmse));
    dom::set_text("fit-noise", &format!("{:.5}", r.noise_floor));
    dom::set_text("fit-model", &r.effects.join(" + "));
    dom::clear("fit-params");
    if let Some(tb) = dom::by_id("fit-params") {
        for p in &r.params {
            let tr = dom::element("tr", "");
            let ratio = if p.prior.abs() > 0.0 { format!("{:.2}×", p.value / p.prior) } else { String::new() };
            let se = if p.std_error.is_finite() { format!("± {}", sig(p.std_error)) } else { "—".into() };
            let flag = if p.at_bound { "at bound" } else { "" };
            for cell in [p.name.clone(), sig(p.value), se, sig(p.prior), ratio, p.unit.clone(), p.effect.clone(), flag.to_string()] {
                let _ = tr.append_child(&dom::element("td", &cell));
            }
            let _ = tb.append_child(&tr);
        }
    }
    dom::clear("fit-tests");
    if let Some(tb) = dom::by_id("fit-tests") {
        for t in &r.tests {
            let tr = dom::element("tr", "");
            for cell in [
                t.file.clone(),
                format!("{:.2}", t.freq),
                format!("{:.4}", t.nrmse),
                format!("{:.2} %", 100.0 * t.amplitude_error),
                format!("{:.1}", t.rms_residual),
                format!("{:.1}", t.noise_floor),
            ] {
                let _ = tr.append_child(&dom::element("td", &cell));
            }
            let _ = tb.append_child(&tr);
        }
    }
    dom::clear("fit-warnings");
    if let Some(ul) = dom::by_id("fit-warnings") {
        for w in &r.warnings {
            let _ = ul.append_child(&dom::element("li", w));
        }
    }
}

fn sig(v: f64) -> String {
    super::designer::sig(v, 4)
}

fn draw_waterfall() {
    let steps = with_app(|app| app.measure.waterfall.clone());
    dom::clear("measure-waterfall");
    if let Some(ol) = dom::by_id("measure-waterfall") {
        for s in &steps {
            let crit = s.delta_bic.map(|d| format!(", ΔBIC {d:.0}")).unwrap_or_default();
            let _ = ol.append_child(&dom::element("li", &format!("{}: NRMSE {:.4} ({} parameters{crit})", s.effects, s.nrmse, s.params)));
        }
    }
    let floor = with_app(|app| app.measure.report.as_ref().map(|r| r.noise_floor)).unwrap_or(f64::NAN);
    let bars: Vec<(String, f64, Option<f64>)> =
        steps.iter().enumerate().map(|(i, st)| (step_label(&steps, i), st.nrmse, st.held_out)).collect();
    plot::show("measure-plot-waterfall", Chart::waterfall(&bars, floor), false);
}

/// What a waterfall step changed: "paper model" first, then "+ effect" / "− effect".
fn step_label(steps: &[Step], i: usize) -> String {
    let now = model_ids(&steps[i].effects);
    if i == 0 {
        return if steps[i].effects == "paper" { "paper model".into() } else { steps[i].effects.replace(',', " + ") };
    }
    let before = model_ids(&steps[i - 1].effects);
    let added: Vec<&str> = now.iter().copied().filter(|e| !before.contains(e)).collect();
    let removed: Vec<&str> = before.iter().copied().filter(|e| !now.contains(e)).collect();
    let mut parts: Vec<String> = added.iter().map(|e| format!("+ {e}")).collect();
    parts.extend(removed.iter().map(|e| format!("− {e}")));
    if parts.is_empty() {
        "refit".into()
    } else {
        parts.join(" ")
    }
}

/// Every plot of the section, for export and for clearing when the data go.
const PLOT_IDS: [&str; 12] = [
    "measure-plot-waterfall",
    "measure-plot-drift",
    "measure-plot-overlay",
    "measure-plot-residual",
    "measure-plot-fx",
    "measure-plot-fv",
    "measure-plot-rv",
    "measure-plot-ra",
    "measure-plot-beq",
    "measure-plot-ceq",
    "measure-plot-harmonics",
    "measure-plot-acf",
];

fn draw_plots() {
    let Some(plots) = with_app(|app| app.measure.plots.clone()) else { return };
    let chosen = dom::input_value("measure-test");
    let Some(tp) = plots.tests.iter().find(|t| t.file == chosen).or(plots.tests.first()) else { return };
    let xmm: Vec<f64> = tp.x.iter().map(|x| x * 1000.0).collect();
    let title = format!("{} ({:.2} Hz)", tp.file, tp.freq);
    // Measured data in ink, the model in blue, residuals in vermillion.
    let measured_model = |title: &str, x_label: &str, x: &[f64], dots: bool| {
        let m =
            if dots { Series::dots("measured", x, &tp.measured, plot::INK) } else { Series::line("measured", x, &tp.measured, plot::INK) };
        Chart::new(title, x_label, "force F / N").with(m).with(Series::line("model", x, &tp.model, plot::BLUE))
    };
    plot::show("measure-plot-overlay", measured_model(&format!("Measured vs model — {title}"), "time t / s", &tp.t, false), true);
    plot::show(
        "measure-plot-residual",
        Chart::new("Residual in time", "time t / s", "measured − model / N").with(Series::line("", &tp.t, &tp.residual, plot::VERMILLION)),
        true,
    );
    plot::show("measure-plot-fx", measured_model("Force–displacement loop", "displacement x / mm", &xmm, true), false);
    plot::show("measure-plot-fv", measured_model("Force–velocity loop", "velocity ẋ / (m/s)", &tp.v, true), false);
    plot::show(
        "measure-plot-rv",
        Chart::new("Residual against velocity", "velocity ẋ / (m/s)", "residual / N").with(Series::dots(
            "",
            &tp.v,
            &tp.residual,
            plot::VERMILLION,
        )),
        false,
    );
    plot::show(
        "measure-plot-ra",
        Chart::new("Residual against acceleration", "acceleration ẍ / (m/s²)", "residual / N").with(Series::dots(
            "",
            &tp.a,
            &tp.residual,
            plot::VERMILLION,
        )),
        false,
    );
    let f: Vec<f64> = plots.equivalent.iter().map(|e| e.freq).collect();
    let col = |g: fn(&crate::identify::plots::Equivalent) -> f64| plots.equivalent.iter().map(g).collect::<Vec<f64>>();
    let equivalent = |title: &str, y_label: &str, m: Vec<f64>, model: Vec<f64>| {
        Chart::new(title, "test frequency / Hz", y_label).with(Series::dots("measured", &f, &m, plot::INK)).with(Series::dots(
            "model",
            &f,
            &model,
            plot::BLUE,
        ))
    };
    plot::show(
        "measure-plot-beq",
        equivalent("Equivalent inertance b_eq(ω) (harmonic balance)", "b_eq / kg", col(|e| e.b_measured), col(|e| e.b_model)),
        false,
    );
    plot::show(
        "measure-plot-ceq",
        equivalent("Equivalent damping c_eq(ω) (harmonic balance)", "c_eq / (N·s/m)", col(|e| e.c_measured), col(|e| e.c_model)),
        false,
    );
    let k: Vec<f64> = (1..=tp.residual_harmonics.len()).map(|k| k as f64).collect();
    let mut harmonics = Chart::new("Residual harmonics of the test frequency", "harmonic k", "amplitude / N").with(Series::line(
        "",
        &k,
        &tp.residual_harmonics,
        plot::PURPLE,
    ));
    harmonics.series.push(Series::dots("", &k, &tp.residual_harmonics, plot::PURPLE));
    plot::show("measure-plot-harmonics", harmonics, false);
    let lag: Vec<f64> = (0..tp.whiteness.acf.len()).map(|k| k as f64).collect();
    plot::show(
        "measure-plot-acf",
        Chart::new(
            &format!("Residual autocorrelation ({})", if tp.whiteness.white { "white" } else { "not white: structure left" }),
            "lag / samples",
            "ACF",
        )
        .with(Series::line("", &lag, &tp.whiteness.acf, plot::GREEN))
        .rule("95 % band", tp.whiteness.band, plot::GREY)
        .rule("", -tp.whiteness.band, plot::GREY),
        false,
    );
    let tc: Vec<f64> = tp.cycles.iter().map(|c| c.t_mid).collect();
    let rc: Vec<f64> = tp.cycles.iter().map(|c| c.rms_residual).collect();
    if tc.is_empty() {
        plot::clear("measure-plot-drift"); // too short a test for whole cycles
    } else {
        plot::show(
            "measure-plot-drift",
            Chart::new("Drift over the cycles", "time of cycle / s", "RMS residual per cycle / N").with(Series::dots(
                "",
                &tc,
                &rc,
                plot::ORANGE,
            )),
            false,
        );
    }
    dom::set_hidden("measure-empty", true);
}

/// No data loaded: no plot frames, the empty state says what to do.
fn clear_plots() {
    for id in PLOT_IDS {
        plot::clear(id);
    }
    dom::set_hidden("measure-empty", false);
}

fn export_csv() {
    let Some(plots) = with_app(|app| app.measure.plots.clone()) else { return };
    let chosen = dom::input_value("measure-test");
    let Some(tp) = plots.tests.iter().find(|t| t.file == chosen).or(plots.tests.first()) else { return };
    let csv = export::columns_csv(
        &["time_s", "displacement_m", "velocity_m_per_s", "acceleration_m_per_s2", "force_measured_N", "force_model_N", "residual_N"],
        &[&tp.t, &tp.x, &tp.v, &tp.a, &tp.measured, &tp.model, &tp.residual],
    );
    export::text_file(
        &format!("# inerter-lab fit of {} with {} (decimated for plotting)\n{csv}", tp.file, plots.effects.join(",")),
        "text/csv",
        "inerter-fit.csv",
    );
}

fn export_json() {
    let doc = with_app(|app| {
        serde_json::json!({
            "scenario": app.scenario,
            "fit": app.measure.report,
            "diagnosis": app.measure.diagnosis.as_ref().map(|d| serde_json::json!({
                "adequate": d.adequate, "verdict": d.verdict, "suggestions": d.suggestions, "criterion": d.criterion,
                "noise_floor": d.noise_floor, "indistinguishable": d.indistinguishable,
            })),
        })
    });
    export::text_file(&serde_json::to_string_pretty(&doc).unwrap_or_default(), "application/json", "inerter-fit.json");
}
