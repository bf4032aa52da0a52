//! Bench section: a test of the paper's protocol (or any), force–time, force–displacement and
//! force–velocity, ideal vs nonlinear inerter.
use super::{dom, export, scenario_changed, send, with_app};
use crate::bench::{paper_protocol, Wave};
use crate::effects::Model;
use crate::web::plot::{self, Axes, Series};
use crate::web::protocol::{BenchResult, Request};
use crate::InputError;

const PAPER_EFFECTS: [&str; 4] = ["inertance", "viscous", "quadratic", "coulomb"];

pub fn bind() {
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
    for e in PAPER_EFFECTS {
        dom::on(&format!("bench-eff-{e}"), "change", |_| on_change());
    }
    dom::on("bench-export-png", "click", |_| {
        for (id, name) in [("bench-plot-time", "force-time"), ("bench-plot-fx", "force-displacement"), ("bench-plot-fv", "force-velocity")] {
            export::canvas_png(id, &format!("inerter-bench-{name}.png"));
        }
    });
    dom::on("bench-export-csv", "click", |_| {
        if let Some(r) = with_app(|app| app.bench.clone()) {
            let csv = export::columns_csv(
                &["time_s", "displacement_m", "velocity_m_per_s", "force_ideal_N", "force_model_N"],
                &[&r.t, &r.x, &r.v, &r.force_ideal, &r.force_model],
            );
            export::text_file(&format!("# inerter-lab bench simulation (synthetic): {}, effects {}\n{csv}", r.label, r.effects.join(",")), "text/csv", "inerter-bench.csv");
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
    for e in PAPER_EFFECTS {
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
    let chosen: Vec<&str> = PAPER_EFFECTS.iter().copied().filter(|e| dom::checked(&format!("bench-eff-{e}"))).collect();
    b.effects = if chosen.len() == PAPER_EFFECTS.len() { "paper".into() } else { chosen.join(",") };
    b.as_printed = dom::checked("bench-as-printed");
    if let Err(e) = b.bench_test().validate() {
        return show_error(&e);
    }
    with_app(|app| app.scenario.bench = b);
    scenario_changed();
    super::designer::recompute(); // Reynolds number follows the test
    run();
}

pub fn run() {
    let scenario = with_app(|app| app.scenario.clone());
    dom::set_text("bench-status", "Simulating…");
    dom::set_hidden("bench-progress", false);
    send("bench", |id| Request::Bench { id, scenario });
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
    let printed = r.effects.iter().any(|e| e == "quadratic_as_printed");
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
    let t_axes = Axes { title: &format!("Force in time — {}", r.label), x_label: "time t / s", y_label: "force F / N" };
    let draw = |id: &str, axes: &Axes, x: &[f64]| {
        let s = [
            Series { label: "ideal inerter (b·ẍ)", x, y: &r.force_ideal, color: plot::GREY, points: false },
            Series { label: "nonlinear model", x, y: &r.force_model, color: plot::BLUE, points: false },
        ];
        if let Err(e) = plot::line_chart(id, axes, &s) {
            web_sys::console::error_1(&format!("plot {id}: {e}").into());
        } else {
            dom::set_attr(id, "data-drawn", "1");
        }
    };
    draw("bench-plot-time", &t_axes, &r.t);
    let xmm: Vec<f64> = r.x.iter().map(|x| x * 1000.0).collect();
    draw("bench-plot-fx", &Axes { title: "Force–displacement loop", x_label: "displacement x / mm", y_label: "force F / N" }, &xmm);
    draw("bench-plot-fv", &Axes { title: "Force–velocity loop", x_label: "velocity ẋ / (m/s)", y_label: "force F / N" }, &r.v);
    with_app(|app| app.bench = Some(r));
}
