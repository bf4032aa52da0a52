//! Bench section: a test of the paper's protocol (or any), force–time, force–displacement and
//! force–velocity, ideal vs nonlinear inerter.
use super::{dom, export, scenario_changed, send, with_app, Job};
use crate::bench::{paper_protocol, Wave};
use crate::effects::Model;
use crate::plot::Chart;
use crate::web::plot::{self, Series};
use crate::web::protocol::{BenchResult, Request};
use crate::InputError;
use wasm_bindgen::JsCast;

/// The device effects of eq. 14 the bench can switch: the paper's model without the load
/// cell's offset (a measurement term, not a force of the device).
fn paper_effects() -> impl Iterator<Item = &'static str> {
    crate::effects::PAPER.into_iter().filter(|e| crate::effects::lookup(e).is_some_and(|e| e.info().candidate))
}

pub fn bind() {
    // One checkbox per effect of the paper's model, named by the library.
    if let Some(box_) = dom::by_id("bench-effects") {
        let anchor = dom::by_id("bench-as-printed-label");
        for e in paper_effects() {
            let Some(info) = crate::effects::lookup(e).map(|x| x.info()) else { continue };
            let label = dom::element("label", "");
            let cb = dom::element("input", "");
            let _ = cb.set_attribute("type", "checkbox");
            let _ = cb.set_attribute("id", &format!("bench-eff-{e}"));
            let _ = label.append_child(&cb);
            let _ = label.append_child(&dom::element("span", &format!(" {}", info.title)));
            let _ = box_.insert_before(&label, anchor.as_ref().map(|a| a.unchecked_ref::<web_sys::Node>()));
        }
    }
    if let Some(sel) = dom::select("bench-test") {
        for p in paper_protocol() {
            let o = dom::element("option", &p.test.label());
            let _ = o.set_attribute("value", p.name);
            let _ = sel.append_child(&o);
        }
        let o = dom::element("option", "custom…");
        let _ = o.set_attribute("value", "custom");
        let _ = sel.append_child(&o);
    }
    for id in ["bench-test", "bench-wave", "bench-freq", "bench-amp", "bench-as-printed"] {
        dom::on(id, "change", |_| on_change());
    }
    for e in paper_effects() {
        dom::on(&format!("bench-eff-{e}"), "change", |_| on_change());
    }
    dom::on("bench-export-png", "click", |_| {
        for (id, name) in [("bench-plot-time", "force-time"), ("bench-plot-fx", "force-displacement"), ("bench-plot-fv", "force-velocity")]
        {
            export::canvas_png(id, &format!("inerter-bench-{name}.png"));
        }
    });
    dom::on("bench-export-csv", "click", |_| {
        if let Some(r) = with_app(|app| app.bench.clone()) {
            let csv = export::columns_csv(
                &["time_s", "displacement_m", "velocity_m_per_s", "force_ideal_N", "force_model_N"],
                &[&r.t, &r.x, &r.v, &r.force_ideal, &r.force_model],
            );
            export::text_file(
                &format!("# inerter-lab bench simulation (synthetic): {}, effects {}\n{csv}", r.label, r.effects.join(",")),
                "text/csv",
                "inerter-bench.csv",
            );
        }
    });
}

pub fn load() {
    let b = with_app(|app| app.scenario.bench.clone());
    dom::set_value("bench-test", if crate::bench::protocol::find(&b.test).is_some() { &b.test } else { "custom" });
    dom::set_value("bench-wave", if b.wave == Wave::Sine { "sine" } else { "triangle" });
    dom::set_value("bench-freq", &format!("{}", b.freq));
    dom::set_value("bench-amp", &format!("{}", b.amp * 1000.0));
    let ids = Model::parse(&b.effects).map(|m| m.ids()).unwrap_or_default();
    for e in paper_effects() {
        dom::set_checked(&format!("bench-eff-{e}"), ids.contains(&e));
    }
    dom::set_checked("bench-as-printed", b.as_printed);
    dom::set_hidden("bench-custom", b.test != "custom" && crate::bench::protocol::find(&b.test).is_some());
}

fn on_change() {
    let test = dom::input_value("bench-test");
    let custom = test == "custom";
    dom::set_hidden("bench-custom", !custom);
    let parse = |id: &str, what: &str| -> Result<f64, InputError> {
        let t = dom::input_value(id);
        t.trim().parse::<f64>().map_err(|_| InputError::new(what, format!("'{t}' is not a number")))
    };
    let mut b = with_app(|app| app.scenario.bench.clone());
    b.test = test;
    if custom {
        match (parse("bench-freq", "freq"), parse("bench-amp", "amp")) {
            (Ok(f), Ok(a)) => {
                b.freq = f;
                b.amp = a / 1000.0;
            }
            (Err(e), _) | (_, Err(e)) => return show_error(&e),
        }
        b.wave = if dom::input_value("bench-wave") == "triangle" { Wave::Triangle } else { Wave::Sine };
    }
    let chosen: Vec<&str> = paper_effects().filter(|e| dom::checked(&format!("bench-eff-{e}"))).collect();
    b.effects = if chosen.len() == paper_effects().count() { "paper".into() } else { chosen.join(",") };
    b.as_printed = dom::checked("bench-as-printed");
    if let Err(e) = b.bench_test().validate() {
        return show_error(&e);
    }
    with_app(|app| app.scenario.bench = b);
    scenario_changed();
    super::device_changed();
}

pub fn run() {
    let scenario = with_app(|app| app.scenario.clone());
    dom::set_text("bench-status", "Simulating…");
    dom::set_hidden("bench-progress", false);
    send(Job::Bench, |id| Request::Bench { id, scenario });
}

pub fn progress(fraction: f64, message: &str) {
    dom::set_attr("bench-progress", "value", &format!("{fraction}"));
    dom::set_text("bench-status", message);
}

pub fn show_error(e: &InputError) {
    dom::set_hidden("bench-progress", true);
    dom::set_text("bench-status", &format!("Not run: {e}"));
}

pub fn show(r: BenchResult) {
    dom::set_hidden("bench-progress", true);
    dom::set_text("bench-status", "");
    dom::set_text("bench-amp-ideal", &format!("{:.1}", r.amplitude_ideal));
    dom::set_text("bench-amp-model", &format!("{:.1}", r.amplitude_model));
    dom::set_text("bench-mean-model", &format!("{:.1}", r.mean_force_model));
    dom::set_text("bench-re", &format!("{:.0}", r.flow.reynolds));
    let printed = r.effects.iter().any(|e| e == crate::effects::quadratic_as_printed::ID);
    dom::set_text(
        "bench-printed-note",
        &if printed {
            format!(
                "Eq. 14 as printed (C1·ẋ²): the force never changes sign with the motion, so the whole record is lifted — mean force {:.1} N over the test instead of ≈ 0. A minor loss must oppose the flow: the lab uses C1·ẋ·|ẋ|.",
                r.mean_force_model
            )
        } else {
            String::new()
        },
    );
    // Fig. 4–6: the ideal inerter in orange under the nonlinear model in blue.
    let chart = |title: &str, x_label: &str, x: &[f64]| {
        Chart::new(title, x_label, "force F / N")
            .with(Series::line("ideal inerter (b·ẍ)", x, &r.force_ideal, plot::ORANGE))
            .with(Series::line("nonlinear model", x, &r.force_model, plot::BLUE))
    };
    plot::show("bench-plot-time", chart(&format!("Force in time — {}", r.label), "time t / s", &r.t), true);
    let xmm: Vec<f64> = r.x.iter().map(|x| x * 1000.0).collect();
    plot::show("bench-plot-fx", chart("Force–displacement loop", "displacement x / mm", &xmm), false);
    plot::show("bench-plot-fv", chart("Force–velocity loop", "velocity ẋ / (m/s)", &r.v), false);
    with_app(|app| app.bench = Some(r));
}
