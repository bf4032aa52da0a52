//! Suspension section: the full car (eqs. 15–20) on the random road (eq. 25), your design
//! beside the ideal inerter and Table 3, with the paper's Table 4 alongside.
use super::{dom, export, scenario_changed, send, with_app, Job};
use crate::car::audit::{Audit, PAPER_CALIBRATED_GAIN, PAPER_CALIBRATED_TRACKS, TABLE4};
use crate::car::Vehicle;
use crate::plot::Chart;
use crate::scenario::CarSettings;
use crate::web::plot::{self, Series};
use crate::web::protocol::{CarResult, IdentifiedInerter, Request};
use crate::InputError;

/// Numeric inputs: `car-<name>`, where name is the [`CarSettings`] field.
const FIELDS: [&str; 7] = ["k1", "k2", "c", "speed", "gain", "seed", "duration"];

/// A numeric field of a settings struct by its serde name (the input ids use the same names).
fn field<T: serde::Serialize>(s: &T, name: &str) -> f64 {
    serde_json::to_value(s).ok().and_then(|v| v.get(name).and_then(|x| x.as_f64())).unwrap_or(f64::NAN)
}

/// Sets a numeric field by name; whole-number fields (the seed) take the value rounded down.
fn set_field<T: serde::Serialize + serde::de::DeserializeOwned>(s: &mut T, name: &str, v: f64) {
    let Ok(mut value) = serde_json::to_value(&*s) else { return };
    let Some(slot) = value.get_mut(name) else { return };
    *slot = if slot.is_u64() { serde_json::Value::from(v.max(0.0) as u64) } else { serde_json::Value::from(v) };
    if let Ok(t) = serde_json::from_value(value) {
        *s = t;
    }
}

pub fn bind() {
    if let Some(box_) = dom::by_id("car-vehicle") {
        for (name, unit, what) in Vehicle::INPUTS {
            let label = dom::element("label", &format!("{what} "));
            let _ = label.set_attribute("for", &format!("car-v-{name}"));
            let _ = label.append_child(&dom::element("span", unit));
            let input = dom::element("input", "");
            let _ = input.set_attribute("id", &format!("car-v-{name}"));
            let _ = input.set_attribute("type", "number");
            let _ = input.set_attribute("step", "any");
            let _ = box_.append_child(&label);
            let _ = box_.append_child(&input);
            dom::on_element(&input, "change", |_| on_change());
        }
    }
    for f in FIELDS {
        dom::on(&format!("car-{f}"), "change", |_| on_change());
    }
    dom::on("car-inerter", "change", |_| on_change());
    dom::on("car-tracks", "change", |_| on_change());
    dom::on("car-run", "click", |_| run());
    dom::on("car-audit", "click", |_| audit());
    dom::on("car-cancel", "click", |_| {
        super::restart_worker();
        dom::set_hidden("car-progress", true);
        dom::set_hidden("car-cancel", true);
        dom::set_text("car-status", "Cancelled.");
    });
    dom::on("car-preset-literal", "click", |_| preset(1.0, crate::car::Tracks::Independent));
    dom::on("car-preset-calibrated", "click", |_| preset(PAPER_CALIBRATED_GAIN, PAPER_CALIBRATED_TRACKS));
    dom::on("car-design-initial", "click", |_| design(crate::car::SuspensionDesign::INITIAL));
    dom::on("car-design-table3", "click", |_| design(crate::car::SuspensionDesign::TABLE3));
    dom::on("car-export-png", "click", |_| {
        for id in ["car-plot-heave", "car-plot-pitch", "car-plot-roll", "car-plot-psd"] {
            export::canvas_png(id, &format!("inerter-{id}.png"));
        }
    });
    dom::on("car-export-csv", "click", |_| export_csv());
    dom::set_text("car-calibrated-note", &format!("gain {PAPER_CALIBRATED_GAIN}, tracks {}", PAPER_CALIBRATED_TRACKS.as_str()));
}

pub fn load() {
    let s = with_app(|app| app.scenario.car.clone());
    for f in FIELDS {
        dom::set_value(&format!("car-{f}"), &format!("{}", field(&s, f)));
    }
    for (name, _, _) in Vehicle::INPUTS {
        dom::set_value(&format!("car-v-{name}"), &format!("{}", field(&s.vehicle, name)));
    }
    dom::set_value("car-inerter", s.inerter.as_str());
    dom::set_value("car-tracks", s.tracks.as_str());
}

fn preset(gain: f64, tracks: crate::car::Tracks) {
    with_app(|app| {
        app.scenario.car.gain = gain;
        app.scenario.car.tracks = tracks;
    });
    load();
    scenario_changed();
}

pub fn design(d: crate::car::SuspensionDesign) {
    with_app(|app| {
        app.scenario.car.k1 = d.k1;
        app.scenario.car.k2 = d.k2;
        app.scenario.car.c = d.c;
    });
    load();
    scenario_changed();
}

fn read_inputs() -> Result<CarSettings, InputError> {
    let mut s = with_app(|app| app.scenario.car.clone());
    let num = |id: &str, name: &str| -> Result<f64, InputError> {
        let t = dom::input_value(id);
        t.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| InputError::new(name, format!("'{t}' is not a number")))
    };
    for f in FIELDS {
        set_field(&mut s, f, num(&format!("car-{f}"), f)?);
    }
    for (name, _, _) in Vehicle::INPUTS {
        set_field(&mut s.vehicle, name, num(&format!("car-v-{name}"), name)?);
    }
    s.inerter = crate::scenario::InerterChoice::parse(&dom::input_value("car-inerter"))?;
    s.tracks = crate::car::Tracks::parse(&dom::input_value("car-tracks"))?;
    s.car_scenario(crate::car::InerterLaw::paper())?;
    Ok(s)
}

fn on_change() {
    match read_inputs() {
        Ok(s) => {
            with_app(|app| app.scenario.car = s);
            dom::set_text("car-input-error", "");
            scenario_changed();
        }
        Err(e) => dom::set_text("car-input-error", &format!("Not accepted: {e}")),
    }
}

fn identified() -> Option<IdentifiedInerter> {
    with_app(|app| app.measure.report.as_ref().map(IdentifiedInerter::from_fit))
}

pub fn run() {
    let settings = match read_inputs() {
        Ok(s) => s,
        Err(e) => return dom::set_text("car-input-error", &format!("Not accepted: {e}")),
    };
    with_app(|app| app.scenario.car = settings.clone());
    dom::set_text("car-input-error", "");
    scenario_changed();
    let identified = identified();
    dom::set_hidden("car-progress", false);
    dom::set_text("car-status", "Simulating…");
    send(Job::Car, |id| Request::Car { id, settings, identified });
}

fn audit() {
    let Ok(settings) = read_inputs() else { return };
    let n: u64 = dom::input_value("car-audit-seeds").trim().parse().unwrap_or(8).clamp(2, 64);
    let seeds: Vec<u64> = (1..=n).collect();
    dom::set_hidden("car-progress", false);
    dom::set_text("car-status", &format!("Auditing Table 4 over {n} road seeds…"));
    dom::set_hidden("car-cancel", false);
    send(Job::Car, |id| Request::CarAudit { id, settings, seeds });
}

pub fn progress(fraction: f64, message: &str) {
    dom::set_attr("car-progress", "value", &format!("{fraction}"));
    dom::set_text("car-status", &format!("{:.0} % — {message}", 100.0 * fraction));
}

pub fn show_error(e: &InputError) {
    dom::set_hidden("car-progress", true);
    dom::set_hidden("car-cancel", true);
    dom::set_text("car-status", &format!("Not run: {e}"));
}

pub fn show(r: CarResult) {
    dom::set_hidden("car-progress", true);
    dom::set_text("car-status", "");
    let cols = &r.columns;
    let ids = [("heave", 0usize), ("pitch", 1), ("roll", 2)];
    for (q, row) in ids {
        for (j, c) in cols.iter().enumerate() {
            let v = c.metrics.rms.as_array()[row];
            let id = if j == 0 { format!("car-rms-{q}") } else { format!("car-rms-{q}-{j}") };
            dom::set_text(&id, &format!("{v:.4}"));
        }
    }
    for (j, c) in cols.iter().enumerate() {
        let m = &c.metrics;
        dom::set_text(&format!("car-defl-{j}"), &format!("{:.2}", m.deflection_3sigma * 100.0));
        dom::set_text(&format!("car-tire-{j}"), &format!("{:.0}", m.tire_load_3sigma));
        dom::set_text(&format!("car-ok-{j}"), if m.constraints_ok { "pass" } else { "FAIL" });
        dom::set_class(&format!("car-ok-{j}"), "bad", !m.constraints_ok);
        dom::set_text(&format!("car-head-{j}"), &c.label);
    }
    // Your car is drawn last, on top. Where it coincides with another column (your design is
    // Table 3's, or the inerter is ideal) it is drawn dashed, so the line under it shows
    // through the gaps, and the legend says which.
    let same = |j: usize| cols.get(j).is_some_and(|c| c.heave == cols[0].heave && c.pitch == cols[0].pitch && c.roll == cols[0].roll);
    let mut labels = ["your car".to_string(), "ideal inerter".to_string(), "Table 3".to_string()];
    let hidden: Vec<&str> = [(1, "ideal inerter"), (2, "Table 3")].into_iter().filter(|(j, _)| same(*j)).map(|(_, l)| l).collect();
    let coincide = !hidden.is_empty();
    if coincide {
        labels[0] = format!("your car (dashed: = {})", hidden.join(", "));
    }
    let line = |j: usize, x: &[f64], y: &[f64], color| {
        let s = Series::line(&labels[j], x, y, color);
        if j == 0 && coincide {
            s.dashed()
        } else {
            s
        }
    };
    let colors = [plot::BLUE, plot::ORANGE, plot::GREEN];
    let order: Vec<usize> = (1..cols.len()).chain(std::iter::once(0)).filter(|j| *j < cols.len()).collect();
    for (q, title, unit) in [
        ("heave", "Vertical body acceleration (Fig. 9)", "body acceleration / (m/s²)"),
        ("pitch", "Pitch angular acceleration (Fig. 10)", "pitch acceleration / (rad/s²)"),
        ("roll", "Roll angular acceleration (Fig. 11)", "roll acceleration / (rad/s²)"),
    ] {
        let mut chart = Chart::new(title, "time t / s (first 5 s; drag to zoom)", unit);
        for &j in &order {
            let c = &cols[j];
            // The first 5 s: three overlaid 25-s records are unreadable (the table has the RMS).
            let n = c.t.iter().position(|t| *t > 5.0).unwrap_or(c.t.len());
            let y: &[f64] = match q {
                "heave" => &c.heave,
                "pitch" => &c.pitch,
                _ => &c.roll,
            };
            chart.series.push(line(j, &c.t[..n], &y[..n.min(y.len())], colors[j]));
        }
        plot::show(&format!("car-plot-{q}"), chart, true);
    }
    // PSD of body vertical acceleration on a log axis (it spans decades).
    let mut psd = Chart::new("PSD of vertical body acceleration", "frequency / Hz", "PSD / ((m/s²)²/Hz)").log_y();
    for &j in &order {
        let c = &cols[j];
        let (f, p): (Vec<f64>, Vec<f64>) =
            c.psd.freq.iter().zip(&c.psd.heave).filter(|(f, p)| **f > 0.0 && **f <= 30.0 && **p > 0.0).map(|(f, p)| (*f, *p)).unzip();
        psd.series.push(line(j, &f, &p, colors[j]));
    }
    plot::show("car-plot-psd", psd, false);
    with_app(|app| app.car = Some(r));
}

pub fn show_audit(a: Audit) {
    dom::set_hidden("car-progress", true);
    dom::set_hidden("car-cancel", true);
    dom::set_text("car-status", "");
    dom::set_hidden("car-audit-empty", true);
    dom::set_hidden("car-audit-box", false);
    dom::clear("car-audit-rows");
    if let Some(tb) = dom::by_id("car-audit-rows") {
        for row in &a.rows {
            let tr = dom::element("tr", "");
            let _ = tr.append_child(&dom::element("td", &format!("{} ({})", row.quantity, row.unit)));
            for c in &row.cells {
                let _ = tr.append_child(&dom::element("td", &format!("{:.4}", c.paper)));
                let _ = tr.append_child(&dom::element("td", &format!("{:.4}\u{a0}±\u{a0}{:.4}", c.lab.mean, c.lab.std)));
                let _ = tr.append_child(&dom::element("td", &format!("{:+.1} %", c.deviation_pct)));
            }
            let _ = tb.append_child(&tr);
        }
    }
    dom::clear("car-audit-claims");
    if let Some(ul) = dom::by_id("car-audit-claims") {
        for c in &a.claims {
            let verdict = match (c.direction_reproduced, c.size_reproduced) {
                (true, true) => "reproduced",
                (true, false) => "direction reproduced, size not",
                _ => "not reproduced",
            };
            let _ = ul.append_child(&dom::element(
                "li",
                &format!("{}: paper {:+.1} %, lab {:+.1} ± {:.1} % — {verdict}", c.text, c.paper_pct, c.lab_pct.mean, c.lab_pct.std),
            ));
        }
    }
    dom::set_text(
        "car-audit-road",
        &format!("Road: gain {}, tracks {}, {} seeds, {} s records.", a.road.gain, a.road.tracks.as_str(), a.seeds.len(), a.duration),
    );
}

fn export_csv() {
    let Some(r) = with_app(|app| app.car.clone()) else { return };
    let mut s = String::from("# inerter-lab full-car run (simulation)\nconfiguration,k1_N_per_m,k2_N_per_m,c_Ns_per_m,rms_heave_m_s2,rms_pitch_rad_s2,rms_roll_rad_s2,deflection_3sigma_m,tire_load_3sigma_N,constraints_ok\n");
    for c in &r.columns {
        let m = &c.metrics;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            c.label,
            c.design.k1,
            c.design.k2,
            c.design.c,
            m.rms.heave,
            m.rms.pitch,
            m.rms.roll,
            m.deflection_3sigma,
            m.tire_load_3sigma,
            m.constraints_ok
        ));
    }
    s.push_str(&format!("paper Table 4 linear,23800,8900,887,{},{},{},,,\n", TABLE4[0][0], TABLE4[1][0], TABLE4[2][0]));
    s.push_str(&format!("paper Table 4 nonlinear,23800,8900,887,{},{},{},,,\n", TABLE4[0][1], TABLE4[1][1], TABLE4[2][1]));
    s.push_str(&format!("paper Table 4 optimized,20100,10200,607,{},{},{},,,\n", TABLE4[0][2], TABLE4[1][2], TABLE4[2][2]));
    export::text_file(&s, "text/csv", "inerter-car.csv");
}
