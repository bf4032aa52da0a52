//! Fit and diagnosis: the requests and what their answers show (report, suggestions, cards).
use super::*;
use crate::effects::Effect;

/// The current model and geometry for a fit, or `None` (with a message) when nothing is loaded.
pub(super) fn fit_inputs() -> Option<(String, Vec<String>, crate::inerter::Geometry)> {
    if with_app(|app| app.measure.tests.is_empty()) {
        dom::set_text("measure-status", "Load bench tests first (your CSV files or a sample campaign).");
        return None;
    }
    Some((current_effects(), current_customs(), with_app(|app| app.scenario.geometry)))
}

pub(super) fn fit() {
    let Some((effects, customs, geometry)) = fit_inputs() else { return };
    busy(true, "Fitting…");
    let derivatives = with_app(|app| app.scenario.measure.derivatives);
    send(Job::Fit, |id| Request::Fit { id, effects, customs, geometry, derivatives });
}

pub(super) fn diagnose() {
    let Some((effects, customs, geometry)) = fit_inputs() else { return };
    busy(true, "Diagnosing: fitting the model plus each missing effect…");
    dom::clear("diagnose-suggestions");
    dom::set_text("diagnose-verdict", "");
    dom::set_attr("diagnose-status", "data-status", "");
    dom::set_text("diagnose-status", "");
    with_app(|app| app.measure.diagnosis = None);
    dom::set_text(
        "diagnose-empty",
        "Diagnosing: the model is fitted again with each missing effect in turn; the verdict and the suggestions appear here.",
    );
    refresh_boxes();
    let derivatives = with_app(|app| app.scenario.measure.derivatives);
    send(Job::Fit, |id| Request::Diagnose { id, effects, customs, geometry, derivatives });
}

pub(super) fn busy(on: bool, message: &str) {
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
            held_out: report.heldout_nrmse.is_finite().then_some(report.heldout_nrmse),
        });
    });
    show_report(&report);
    with_app(|app| {
        app.measure.report = Some(report);
        app.measure.plots = Some(plots);
    });
    refresh_boxes();
    draw_waterfall();
    draw_plots();
}

pub fn show_diagnosis(diagnosis: Diagnosis, plots: DiagnosticPlots) {
    busy(false, "");
    show_report(&diagnosis.fit);
    dom::set_text("diagnose-verdict", &diagnosis.verdict);
    let status = diagnosis.status.as_str();
    dom::set_attr("diagnose-status", "data-status", status);
    dom::set_text(
        "diagnose-status",
        match diagnosis.status {
            crate::identify::Status::Adequate => "adequate: at the noise floor, no structure left",
            crate::identify::Status::MissingEffect => "missing effect: a candidate explains what is left",
            crate::identify::Status::Unexplained => "unexplained: structure is left that no effect explains",
        },
    );
    dom::clear("diagnose-checks");
    if let Some(ul) = dom::by_id("diagnose-checks") {
        for c in &diagnosis.checks {
            let li = dom::element("li", &format!("{} {}: {}", if c.pass { "✓" } else { "✗" }, c.name, c.what));
            li.set_class_name(if c.pass { "pass" } else { "fail" });
            let _ = ul.append_child(&li);
        }
    }
    dom::clear("diagnose-signature");
    if let Some(box_) = dom::by_id("diagnose-signature") {
        if let Some(sig) = &diagnosis.signature {
            let _ = box_.append_child(&dom::element("p", &format!("What the residual follows: {}; {}.", sig.words, sig.term_kind)));
            if let Some(p) = &sig.proposal {
                let line = dom::element("p", "");
                let _ = line.append_child(&dom::element("span", "A sparse regression on probe terms proposes "));
                let _ = line.append_child(&dom::element("code", &p.definition));
                if let Some(n) = p.nrmse {
                    let _ = line.append_child(&dom::element("span", &format!(" (NRMSE {n:.4} with it). ")));
                }
                let b = dom::element("button", "Add this term and refit");
                let _ = b.set_attribute("type", "button");
                let _ = b.set_attribute("data-testid", "diagnose-proposal-add");
                let def = p.definition.clone();
                dom::on_element(&b, "click", move |_| {
                    if let Err(e) = add_custom(&def) {
                        dom::set_text("custom-effect-error", &e.to_string());
                    }
                });
                let _ = line.append_child(&b);
                let _ = box_.append_child(&line);
                let _ = box_.append_child(&proposal_terms(p));
            }
        }
    }
    dom::set_text("diagnose-criterion", &format!("Criterion: {}", diagnosis.criterion));
    dom::clear("diagnose-suggestions");
    if let Some(ol) = dom::by_id("diagnose-suggestions") {
        for s in &diagnosis.suggestions {
            let li = dom::element("li", "");
            let _ = li.set_attribute("data-testid", "diagnose-suggestion");
            let _ = li.set_attribute("data-effect", &s.effect);
            let template = s.definition.as_deref().and_then(|d| crate::effects::custom::define(d).ok()).map(|e| e.info());
            // A pair from the forward step (`A,B`) is named by its two effects' titles.
            let pair: Option<String> = s.effect.contains(',').then(|| {
                s.effect.split(',').map(|id| crate::effects::lookup(id).map_or(id, |e| e.info().title)).collect::<Vec<_>>().join(" and ")
            });
            let title = crate::effects::lookup(&s.effect)
                .map(|e| e.info().title.to_string())
                .or(template.map(|t| t.title.to_string()))
                .or(pair)
                .unwrap_or_else(|| "your own effect".into());
            let _ = li.append_child(&dom::element("strong", &format!("{title} ({})", s.effect)));
            let after = if s.adequate_after { "; reaches the noise floor" } else { "; structure still left with it" };
            let _ = li.append_child(&dom::element(
                "span",
                &format!("  NRMSE {:.4}, held out {:.4}, ΔBIC {:.0}{after}", s.nrmse, s.heldout_nrmse, s.delta_bic),
            ));
            if !s.equally_good_with.is_empty() {
                let _ = li.append_child(&dom::element(
                    "em",
                    &format!("  — fits as well as: {} (not separable on these data)", s.equally_good_with.join(", ")),
                ));
            }
            let _ = li.append_child(&dom::element("p", &s.evidence));
            // A template's card from its definition (its physics, its share once fitted).
            let info = crate::effects::lookup(&s.effect).map(|e| e.info()).or(template);
            if let Some(info) = info {
                let _ = li.append_child(&effect_card(&info, true));
            }
            let b = dom::element("button", &format!("Add {} and refit", s.effect.replace(',', " + ")));
            let _ = b.set_attribute("type", "button");
            let _ = b.set_attribute("data-testid", "diagnose-add");
            let (effect, dbic, definition) = (s.effect.clone(), s.delta_bic, s.definition.clone());
            // A template the diagnosis tried on its own joins the custom effects first.
            dom::on_element(&b, "click", move |_| match &definition {
                Some(def) => {
                    if let Err(e) = add_custom(def) {
                        dom::set_text("custom-effect-error", &e.to_string());
                    }
                }
                None => add_effect(&effect, Some(dbic)),
            });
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
                if c.heldout_nrmse.is_finite() { format!("{:.4}", c.heldout_nrmse) } else { "—".into() },
                format!("{:.1}", c.delta_bic),
                format!("{:.0} %", 100.0 * c.explained_excess),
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
    refresh_boxes();
    draw_plots();
}

/// An effect explained without hover (touch screens): the physics, its fingerprint in the
/// loops, the reference; a tap opens it.
pub(super) fn effect_card(info: &crate::effects::EffectInfo, open: bool) -> web_sys::Element {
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

/// Adds `effect` (or each of a pair `A,B` the diagnosis suggests) to the model and refits.
pub(super) fn add_effect(effect: &str, delta_bic: Option<f64>) {
    let Ok(model) = Model::parse_with(&current_effects(), &current_customs()) else { return };
    let model = effect.split(',').fold(model, |m, id| m.with(id.trim()));
    set_model(normalise(&model.ids()), delta_bic);
}

/// Adds (or replaces, by name) a user-written effect and refits with it. A bad definition is
/// refused with its position and reason; nothing loaded is touched.
pub(super) fn add_custom(text: &str) -> Result<(), InputError> {
    let e = crate::effects::custom::define(text)?;
    let name = e.info().id;
    let mut customs = current_customs();
    customs.retain(|c| crate::effects::custom::define(c).map(|k| k.info().id != name).unwrap_or(false));
    customs.push(e.text.clone());
    Model::parse_with(&current_effects(), &customs)?;
    with_app(|app| app.scenario.measure.customs = customs);
    dom::set_text("custom-effect-error", "");
    show_customs();
    add_effect(name, None);
    Ok(())
}

/// Removes a user-written effect from the list and from the model.
pub(super) fn remove_custom(name: &str) {
    let customs: Vec<String> =
        current_customs().into_iter().filter(|c| crate::effects::custom::define(c).map(|k| k.info().id != name).unwrap_or(false)).collect();
    let ids: Vec<&str> = model_ids(&current_effects()).into_iter().filter(|i| *i != name).collect();
    with_app(|app| app.scenario.measure.customs = customs);
    show_customs();
    set_model(normalise(&ids), None);
}

/// The list of user-written effects: a checkbox each (in the model or not) and a remove button.
pub(super) fn show_customs() {
    dom::clear("custom-effects");
    let Some(ul) = dom::by_id("custom-effects") else { return };
    let ids = model_ids(&current_effects());
    for text in current_customs() {
        let Ok(e) = crate::effects::custom::define(&text) else { continue };
        let name = e.info().id;
        let li = dom::element("li", "");
        let label = dom::element("label", "");
        let cb = dom::element("input", "");
        let _ = cb.set_attribute("type", "checkbox");
        let _ = cb.set_attribute("id", &format!("measure-eff-{name}"));
        let _ = cb.set_attribute("data-effect", name);
        if ids.contains(&name) {
            let _ = cb.set_attribute("checked", "");
        }
        dom::on_element(&cb, "change", |_| on_effects_changed());
        let _ = label.append_child(&cb);
        let _ = label.append_child(&dom::element("code", &text));
        let _ = li.append_child(&label);
        let params: Vec<String> = with_app(|app| {
            app.measure
                .report
                .as_ref()
                .map(|r| r.params.iter().filter(|p| p.effect == name).map(|p| format!("{} = {}", p.name, sig(p.value))).collect())
        })
        .unwrap_or_default();
        if !params.is_empty() {
            let _ = li.append_child(&dom::element("span", &format!("  fitted: {}", params.join(", "))));
        }
        let b = dom::element("button", "Remove");
        let _ = b.set_attribute("type", "button");
        let n = name.to_string();
        dom::on_element(&b, "click", move |_| remove_custom(&n));
        let _ = li.append_child(&b);
        let _ = ul.append_child(&li);
    }
}

pub(super) fn show_report(r: &FitReport) {
    dom::set_text("fit-nrmse", &format!("{:.5}", r.nrmse));
    dom::set_text("fit-nrmse-pct", &format!("{:.2} %", 100.0 * r.nrmse));
    dom::set_text("fit-noise", &format!("{:.5}", r.noise_floor));
    dom::set_text(
        "fit-noise-detail",
        &format!("cycle-to-cycle {:.5}, high-pass {:.5}: {}", r.noise.cycles, r.noise.highpass, r.noise.note),
    );
    dom::set_text("fit-heldout", &if r.heldout_nrmse.is_finite() { format!("{:.5}", r.heldout_nrmse) } else { "— (one test)".into() });
    dom::set_text("fit-model", &r.effects.join(" + "));
    dom::clear("fit-params");
    if let Some(tb) = dom::by_id("fit-params") {
        for p in &r.params {
            let tr = dom::element("tr", "");
            let ratio = if p.prior.abs() > 0.0 { format!("{:.2}×", p.value / p.prior) } else { String::new() };
            // A no-break space: "±" never ends a line apart from its value.
            let se = if p.std_error.is_finite() { format!("±\u{a0}{}", sig(p.std_error)) } else { "—".into() };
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
            let _ = tr.append_child(&dom::file_cell(&t.file));
            for cell in [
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
    dom::set_text("fit-derivatives", &derivatives_line(&r.tests));
    dom::clear("fit-warnings");
    if let Some(ul) = dom::by_id("fit-warnings") {
        for w in &r.warnings {
            let _ = ul.append_child(&dom::element("li", w));
        }
    }
}

/// How ẋ and ẍ were read, per method: how many tests and, for the first of them, with what
/// and why (the CLI's per-test `derivatives_note`).
fn derivatives_line(tests: &[crate::identify::TestFit]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut seen: Vec<&str> = Vec::new();
    for t in tests {
        if seen.contains(&t.derivatives.as_str()) {
            continue;
        }
        seen.push(&t.derivatives);
        let n = tests.iter().filter(|u| u.derivatives == t.derivatives).count();
        let which = if n == 1 { t.file.clone() } else { format!("{n} tests, e.g. {}", t.file) };
        parts.push(format!("{which}: {}", t.derivatives_note));
    }
    if parts.is_empty() {
        return String::new();
    }
    format!("Velocity and acceleration from the displacement — {}.{}", parts.join("; "), kinds_line(tests))
}

/// What repeats in the tests (the CLI's per-test `period_note`): how many are sines, and each
/// other one by name, at most three.
fn kinds_line(tests: &[crate::identify::TestFit]) -> String {
    use crate::identify::period::TestKind;
    let sines = tests.iter().filter(|t| t.kind() == TestKind::Sine).count();
    let others: Vec<String> =
        tests.iter().filter(|t| t.kind() != TestKind::Sine).map(|t| format!("{}: {}", t.file, t.period_note())).collect();
    if others.is_empty() {
        return String::new();
    }
    let more = if others.len() > 3 { format!("; and {} more", others.len() - 3) } else { String::new() };
    let sines = match sines {
        0 => String::new(),
        1 => "1 sine; ".to_string(),
        n => format!("{n} sines; "),
    };
    format!(" What repeats: {sines}{}{more}.", others[..others.len().min(3)].join("; "))
}

/// The proposed terms, each with its coefficient ± standard error, its share of the measured
/// force (RMS over RMS) and how often it survived the bootstrap resamples (a table in its own
/// scroll box, as the page's other wide tables).
fn proposal_terms(p: &crate::identify::sparse::Proposal) -> web_sys::Element {
    let scroll = dom::element("div", "");
    scroll.set_class_name("scroll");
    let _ = scroll.set_attribute("tabindex", "0");
    let _ = scroll.set_attribute("role", "region");
    let _ = scroll.set_attribute("aria-label", "Proposed terms");
    let table = dom::element("table", "");
    table.set_class_name("list");
    let _ = table.set_attribute("data-testid", "diagnose-proposal-terms");
    let head = dom::element("tr", "");
    for (h, what) in [
        ("term", ""),
        ("coefficient", ""),
        ("std. error", ""),
        ("force share", "the term's RMS over the measured force's RMS"),
        ("stability", "the share of bootstrap resamples of the tests that kept the term"),
    ] {
        let th = dom::element("th", h);
        if !what.is_empty() {
            let _ = th.set_attribute("title", what);
        }
        let _ = head.append_child(&th);
    }
    let thead = dom::element("thead", "");
    let _ = thead.append_child(&head);
    let _ = table.append_child(&thead);
    let body = dom::element("tbody", "");
    let pct = |v: Option<&f64>| v.filter(|v| v.is_finite()).map_or("—".to_string(), |v| format!("{:.1}\u{a0}%", 100.0 * v));
    for (k, term) in p.terms.iter().enumerate() {
        let tr = dom::element("tr", "");
        let _ = tr.append_child(&dom::element("td", term));
        let coef = p.coefficients.get(k).map_or("—".to_string(), |c| sig(*c));
        let se = p.std_errors.get(k).filter(|e| e.is_finite()).map_or("—".to_string(), |e| format!("±\u{a0}{}", sig(*e)));
        for text in [coef, se, pct(p.force_shares.get(k)), pct(p.stability.get(k))] {
            let _ = tr.append_child(&dom::element("td", &text));
        }
        let _ = body.append_child(&tr);
    }
    let _ = table.append_child(&body);
    let _ = scroll.append_child(&table);
    scroll
}

pub(super) fn sig(v: f64) -> String {
    crate::web::page::designer::sig(v, 4)
}
