//! Designer section: helical-channel geometry in, b, C1, C2 and flow numbers out (eqs. 2–6, 13).
use super::{dom, scenario_changed, send, with_app, Job};
use crate::inerter::{ChannelFlow, Derived, Geometry};
use crate::web::protocol::Request;
use crate::InputError;

/// Significant-digit formatting for readouts (plain SI numbers, machine-readable).
pub fn sig(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "NaN".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    if !(-4..=7).contains(&mag) {
        return format!("{:.*e}", digits - 1, v);
    }
    format!("{v:.decimals$}")
}

pub fn bind() {
    for (name, _, _) in Geometry::INPUTS {
        dom::on(&format!("g-{name}"), "input", move |_| on_input(name));
    }
    dom::on("designer-reset", "click", |_| {
        with_app(|app| app.scenario.geometry = Geometry::default());
        load();
        recompute();
        scenario_changed();
    });
}

/// Fills the inputs from the scenario.
pub fn load() {
    let g = with_app(|app| app.scenario.geometry);
    for (name, _, _) in Geometry::INPUTS {
        dom::set_value(&format!("g-{name}"), &format!("{}", g.get(name).unwrap()));
        dom::set_text(&format!("g-{name}-err"), "");
        dom::set_attr(&format!("g-{name}"), "aria-invalid", "false");
    }
}

fn on_input(name: &'static str) {
    let text = dom::input_value(&format!("g-{name}"));
    let Ok(value) = text.trim().parse::<f64>() else {
        show_error(&InputError::new(name, format!("'{text}' is not a number")));
        return;
    };
    // Start from the page's current inputs, so two fields can be fixed in either order.
    let mut g = with_app(|app| app.scenario.geometry);
    for (other, _, _) in Geometry::INPUTS {
        if let Ok(v) = dom::input_value(&format!("g-{other}")).trim().parse::<f64>() {
            let _ = g.set(other, v);
        }
    }
    let _ = g.set(name, value);
    if let Err(e) = g.validate() {
        show_error(&e);
        return;
    }
    with_app(|app| app.scenario.geometry = g);
    scenario_changed();
    super::device_changed();
}

/// Asks the worker for b, C1, C2 of the scenario's geometry.
pub fn recompute() {
    let (geometry, test) = with_app(|app| (app.scenario.geometry, app.scenario.bench.bench_test()));
    draw_device(&geometry);
    send(Job::Geometry, |id| Request::Geometry { id, geometry, test });
}

/// The device drawn from the current geometry and the ±20 % sensitivity strip (the library's
/// [`Geometry::sensitivity`]), both straight from the inputs as the user types.
fn draw_device(g: &Geometry) {
    crate::web::plot::show_device("designer-device", *g);
    let Ok(rows) = g.sensitivity(0.2) else { return };
    dom::clear("designer-sensitivity");
    let Some(tb) = dom::by_id("designer-sensitivity") else { return };
    let pct = |v: Option<[f64; 3]>, i: usize| {
        v.map(|v| if (100.0 * v[i]).abs() < 0.5 { "0 %".to_string() } else { format!("{:+.0} %", 100.0 * v[i]).replace('-', "−") })
            .unwrap_or_else(|| "impossible".into())
    };
    for r in rows {
        let tr = dom::element("tr", "");
        let _ = tr.append_child(&dom::element("td", r.input));
        for i in 0..3 {
            let td = dom::element("td", &format!("{} / {}", pct(r.minus, i), pct(r.plus, i)));
            let big = [r.minus, r.plus].iter().flatten().any(|v| v[i].abs() >= 0.1);
            if big {
                td.set_class_name("big");
            }
            let _ = tr.append_child(&td);
        }
        let _ = tb.append_child(&tr);
    }
}

pub fn show(d: &Derived, flow: &ChannelFlow) {
    for (name, _, _) in Geometry::INPUTS {
        dom::set_text(&format!("g-{name}-err"), "");
        dom::set_attr(&format!("g-{name}"), "aria-invalid", "false");
    }
    dom::set_text("designer-status", "");
    dom::set_text("geometry-b", &sig(d.b, 5));
    dom::set_text("geometry-c1", &sig(d.c1, 5));
    dom::set_text("geometry-c2", &sig(d.c2, 5));
    dom::set_text("geometry-s1", &sig(d.s1, 5));
    dom::set_text("geometry-s2", &sig(d.s2, 5));
    dom::set_text("geometry-l", &sig(d.channel_length, 5));
    dom::set_text("geometry-m", &sig(d.fluid_mass, 5));
    dom::set_text("geometry-ratio", &sig(d.velocity_ratio, 5));
    dom::set_text("geometry-speed", &sig(flow.piston_speed, 4));
    dom::set_text("geometry-re", &sig(flow.reynolds, 4));
    dom::set_text("geometry-de", &sig(flow.dean, 4));
    let regime = if flow.reynolds < crate::inerter::geometry::REYNOLDS_CRITICAL {
        "laminar: Hagen–Poiseuille (eq. 9) holds"
    } else {
        "above Re ≈ 2300: the flow is likely turbulent and eq. 9 underestimates the loss"
    };
    dom::set_text("geometry-regime", regime);
}

/// Shows a refused input next to its field; the last valid readouts stay.
pub fn show_error(e: &InputError) {
    let field = if Geometry::default().get(&e.input).is_some() { e.input.as_str() } else { "r1" };
    dom::set_text(&format!("g-{field}-err"), &e.reason);
    dom::set_attr(&format!("g-{field}"), "aria-invalid", "true");
    dom::set_text("designer-status", &format!("Not updated: {} — {}. The readouts show the last valid geometry.", e.input, e.reason));
}
