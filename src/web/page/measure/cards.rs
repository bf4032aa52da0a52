//! The explanation cards' plots: on the user's own test (the one shown in the section), the
//! effect's share of the force from the fitted parameters
//! ([`crate::identify::contribution::contributions`]), beside the model's total and the
//! measured force — or, on a suggestion, beside the residual of the current model, which the
//! suggested effect should follow. The test is prepared here from the data as loaded (the
//! user's files as read, or the sample's files regenerated once), kept until the data change.
use super::*;
use crate::identify::contribution::{self, Contributions, Share};
use crate::identify::fit::{prepare, Prepared};

/// Points drawn per card plot (over at most [`PERIODS`] periods of the test).
const CARD_POINTS: usize = 600;
const PERIODS: f64 = 3.0;

/// (file, CSV text) pairs.
type Files = Rc<Vec<(String, String)>>;

thread_local! {
    /// (key of the data it came from, the prepared test).
    static PREPARED: RefCell<Option<(String, Rc<Prepared>)>> = const { RefCell::new(None) };
    /// The sample campaign's files as generated (name, then (file, CSV text) pairs).
    static SAMPLE: RefCell<Option<(String, Files)>> = const { RefCell::new(None) };
}

fn sample_files(name: &str) -> Option<Files> {
    if let Some(f) = SAMPLE.with(|c| c.borrow().as_ref().filter(|(n, _)| n == name).map(|(_, f)| f.clone())) {
        return Some(f);
    }
    let f = Rc::new(crate::identify::samples::files(name)?);
    SAMPLE.with(|c| *c.borrow_mut() = Some((name.to_string(), f.clone())));
    Some(f)
}

/// The file shown in the section (the selected test, else the one with the largest residual).
fn shown_file(report: &FitReport) -> Option<String> {
    let chosen = dom::input_value("measure-test");
    if report.tests.iter().any(|t| t.file == chosen) {
        return Some(chosen);
    }
    report.tests.iter().max_by(|a, b| a.rms_residual.total_cmp(&b.rms_residual)).map(|t| t.file.clone())
}

/// The test `file` as loaded, prepared for the force laws with the tests loaded before it
/// (stateful laws carry their state from test to test, [`crate::effects::TestInfo::before`]),
/// cached.
fn prepared(file: &str) -> Option<Rc<Prepared>> {
    // The user's files (in the order loaded) or the sample's, up to and with `file`.
    let own = with_app(|app| {
        let k = app.measure.files.iter().position(|(f, _)| f == file)?;
        Some((k, app.measure.files[..=k].iter().map(|(_, t)| t.len()).sum::<usize>()))
    });
    let sample = with_app(|app| app.measure.sample.as_ref().map(|s| s.name.clone()));
    // Read as the section reads them (`--derivatives`).
    let derivatives = with_app(|app| app.scenario.measure.derivatives);
    let key = match (own, &sample) {
        (Some((k, size)), _) => format!("file:{file}:{k}:{size}:{derivatives}"),
        (None, Some(s)) => format!("sample:{s}:{file}:{derivatives}"),
        (None, None) => return None,
    };
    if let Some(p) = PREPARED.with(|c| c.borrow().as_ref().filter(|(k, _)| *k == key).map(|(_, p)| p.clone())) {
        return Some(p);
    }
    let read = |files: &[(String, String)]| -> Vec<crate::identify::Measurement> {
        files.iter().filter_map(|(f, text)| crate::identify::parse_measurement(f, text).ok()).collect()
    };
    let tests = match own {
        Some((k, _)) => with_app(|app| read(&app.measure.files[..=k])),
        None => {
            let all = sample_files(sample.as_deref()?)?;
            read(&all[..=all.iter().position(|(f, _)| f == file)?])
        }
    };
    let campaign = crate::identify::Campaign { derivatives, ..crate::identify::Campaign::new(tests) };
    let p = Rc::new(prepare(&campaign).pop().filter(|p| p.file == file)?);
    PREPARED.with(|c| *c.borrow_mut() = Some((key, p.clone())));
    Some(p)
}

/// Every effect's share on `test` for the model of `report` (seeing the section's geometry),
/// knowing the custom effect `extra` too (a template the diagnosis tried on its own).
fn shares(report: &FitReport, test: &Prepared, extra: Option<&str>) -> Option<Contributions> {
    let customs: Vec<String> = current_customs().into_iter().chain(extra.map(str::to_string)).collect();
    let model = Model::parse_with(&report.effects.join(","), &customs).ok()?;
    let model = model.with_geometry(&with_app(|app| app.scenario.geometry)).for_tests(report.tests.len());
    let params = contribution::params_from(&model, report)?;
    Some(contribution::contributions(&model, &params, test))
}

/// Indexes of the last `PERIODS` periods of a test, thinned to about `CARD_POINTS`.
fn window(len: usize, rate: f64, freq: f64) -> Vec<usize> {
    let span = ((PERIODS * rate / freq.max(1e-6)).ceil() as usize).clamp(2, len.max(2)).min(len);
    let start = len - span;
    let step = span.div_ceil(CARD_POINTS).max(1);
    (start..len).step_by(step).collect()
}

fn how(share: Share, effect: &str) -> String {
    match share {
        Share::Alone => format!("the force law of {effect} alone along your test, at the fitted values"),
        Share::WithMinusWithout => {
            format!("the model's force with {effect} minus the same model without it (a link or lag has no force of its own)")
        }
    }
}

/// The card's figure (canvas and caption), made once per card.
fn figure(card: &web_sys::Element, canvas_id: &str) -> Option<(web_sys::Element, web_sys::Element)> {
    if let (Some(c), Some(cap)) = (dom::by_id(canvas_id), dom::by_id(&format!("{canvas_id}-caption"))) {
        return Some((c, cap));
    }
    let fig = dom::element("figure", "");
    fig.set_class_name("card-figure");
    let c = dom::element("canvas", "");
    c.set_id(canvas_id);
    c.set_class_name("card-plot");
    let _ = c.set_attribute("role", "img");
    let _ = c.set_attribute("data-testid", "effect-card-plot");
    // Its name is its caption (what is drawn, or why nothing is).
    let _ = c.set_attribute("aria-labelledby", &format!("{canvas_id}-caption"));
    let cap = dom::element("figcaption", "");
    cap.set_id(&format!("{canvas_id}-caption"));
    let _ = fig.append_child(&c);
    let _ = fig.append_child(&cap);
    let _ = card.append_child(&fig);
    Some((c, cap))
}

/// Draws the share of `effect` on the card, or says why there is none.
fn draw_card(card: &web_sys::Element, canvas_id: &str, effect: &str, shares: Option<&Contributions>, residual_of: Option<&Contributions>) {
    let Some((canvas, caption)) = figure(card, canvas_id) else { return };
    let Some(c) = shares else {
        plot::clear(canvas_id);
        caption
            .set_text_content(Some("Not in the fitted model: add it (or run the diagnosis) to see its share of the force on your test."));
        return;
    };
    let Some(share) = c.of(effect) else {
        plot::clear(canvas_id);
        caption.set_text_content(Some("Not in the fitted model."));
        return;
    };
    let rate = if c.t.len() > 1 { (c.t.len() - 1) as f64 / (c.t[c.t.len() - 1] - c.t[0]).max(1e-12) } else { 1.0 };
    let freq =
        with_app(|app| app.measure.report.as_ref().and_then(|r| r.tests.iter().find(|t| t.file == c.file).map(|t| t.freq))).unwrap_or(1.0);
    let idx = window(c.t.len(), rate, freq);
    let pick = |v: &[f64]| idx.iter().map(|&i| v[i]).collect::<Vec<f64>>();
    let t = pick(&c.t);
    let title = crate::effects::lookup(effect).map(|e| e.info().title).unwrap_or(effect);
    let mut chart = Chart::new(&format!("{title} on {}", c.file), "time t / s", "force / N");
    match residual_of {
        // A suggestion: what the current model misses, and what the effect adds when fitted.
        Some(now) => {
            let r: Vec<f64> = now.measured.iter().zip(&now.model).map(|(m, f)| m - f).collect();
            chart = chart.with(Series::line("residual of your model now", &t, &pick(&r), plot::INK));
        }
        None => {
            chart = chart.with(Series::line("measured", &t, &pick(&c.measured), plot::GREY)).with(Series::line(
                "model (total)",
                &t,
                &pick(&c.model),
                plot::BLUE,
            ));
        }
    }
    chart = chart.with(Series::line(&format!("{effect}'s share"), &t, &pick(&share.force), plot::VERMILLION));
    let _ = canvas.set_attribute("aria-label", &format!("{effect}'s share of the force on {}", c.file));
    plot::show(canvas_id, chart, false);
    let fitted = if residual_of.is_some() { " in the fit with it added" } else { "" };
    let span = if idx.first() == Some(&0) { "the whole test".to_string() } else { format!("its last {PERIODS:.0} periods") };
    let replaces = crate::effects::lookup(effect)
        .and_then(|e| e.info().replaces)
        .map(|r| format!(" It replaces {r} in the model, so its share includes what {r} gave."))
        .unwrap_or_default();
    caption.set_text_content(Some(&format!(
        "Its share on {} ({span}){fitted}: {}.{}{replaces}",
        c.file,
        how(share.share, effect),
        if share.share == Share::Alone && !c.shares_add_up { " With a link in the model this is at the actuator's motion." } else { "" }
    )));
}

/// Draws every card's plot: the model list's (from the current fit) and the suggestions'
/// (from the diagnosis's fit with the suggested effect).
pub(super) fn draw_cards() {
    let Some(report) = with_app(|app| app.measure.report.clone()) else { return };
    let Some(file) = shown_file(&report) else { return };
    let Some(test) = prepared(&file) else { return };
    let now = shares(&report, &test, None);
    let in_model: Vec<String> = report.effects.clone();
    for id in addable() {
        let Some(card) = dom::by_id(&format!("card-{id}")) else { continue };
        let c = if in_model.iter().any(|e| e == id) { now.as_ref() } else { None };
        draw_card(&card, &format!("card-plot-model-{id}"), id, c, None);
    }
    let candidates = with_app(|app| app.measure.diagnosis.as_ref().map(|d| d.candidates.clone())).unwrap_or_default();
    let Ok(items) = dom::document().query_selector_all("#diagnose-suggestions > li[data-effect]") else { return };
    for i in 0..items.length() {
        let Some(li) = items.item(i).and_then(|n| n.dyn_into::<web_sys::Element>().ok()) else { continue };
        let Some(effect) = li.get_attribute("data-effect") else { continue };
        let Ok(Some(card)) = li.query_selector("details.card") else { continue };
        let with_it = candidates.iter().find(|c| c.effect == effect).and_then(|c| shares(&c.fit, &test, c.definition.as_deref()));
        draw_card(&card, &format!("card-plot-suggestion-{effect}"), &effect, with_it.as_ref(), now.as_ref());
    }
}
