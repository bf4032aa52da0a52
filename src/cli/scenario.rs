//! `inerter-lab scenario FILE.json`: reads a scenario the page exported ("Export scenario"), or
//! a URL fragment, checks it and recomputes what it describes: the designer's b, C1, C2, the
//! bench test's force amplitude and the car's RMS values, so a page result can be checked or
//! scripted from the command line.
use super::{table, CliError, Report};
use inerter_lab::bench::{self, Noise};
use inerter_lab::car::{self, InerterLaw, Road};
use inerter_lab::effects::Model;
use inerter_lab::scenario::Scenario;
use inerter_lab::InputError;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// A JSON file exported by the page (the scenario, or an object with a "scenario" field),
    /// or a URL / fragment (anything containing '#' or starting with "v=")
    source: String,
}

fn read(source: &str) -> Result<(Scenario, Vec<String>), InputError> {
    if let Some(frag) = source.split_once('#').map(|(_, f)| f).or_else(|| source.starts_with("v=").then_some(source)) {
        let (s, notices) = Scenario::from_fragment(frag);
        return Ok((s, notices.into_iter().map(|n| n.message).collect()));
    }
    let text = std::fs::read_to_string(source).map_err(|e| InputError::new(source, e.to_string()))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| InputError::new(source, format!("not JSON: {e}")))?;
    let inner = v.get("scenario").cloned().unwrap_or(v);
    let s: Scenario = serde_json::from_value(inner).map_err(|e| InputError::new(source, format!("not an inerter-lab scenario: {e}")))?;
    s.validate().map_err(|e| InputError::new(source, e.to_string()))?;
    Ok((s, Vec::new()))
}

pub fn run(a: Args) -> Result<Report, CliError> {
    let (s, notices) = read(&a.source)?;
    let d = s.geometry.derive()?;
    let test = s.bench.bench_test();
    let model = Model::parse(&s.bench.effects)?;
    let rec = bench::simulate(&test, &model, &model.prior(&d), &Noise::default())?;
    let amplitude = bench::half_peak_to_peak_last_period(&rec, &test);
    let inerter = if s.car.inerter == "ideal" { InerterLaw::ideal(InerterLaw::paper().b) } else { InerterLaw::paper() };
    let sc = s.car.car_scenario(inerter)?;
    let m = car::evaluate(&sc, &Road::generate(&sc), &s.car.design()).map_err(|e| CliError::Other(e.to_string()))?;
    let json = json!({
        "fragment": s.to_fragment(),
        "notices": notices,
        "geometry": {"b": d.b, "c1": d.c1, "c2": d.c2},
        "bench": {"test": test.label(), "effects": model.ids(), "force_amplitude": amplitude},
        "car": {"inerter": s.car.inerter, "rms": {"heave": m.rms.heave, "pitch": m.rms.pitch, "roll": m.rms.roll},
                "deflection_3sigma": m.deflection_3sigma, "tire_load_3sigma": m.tire_load_3sigma, "constraints_ok": m.constraints_ok},
        "scenario": s,
    });
    let r = |n: &str, v: String, u: &str| (n.to_string(), v, u.to_string());
    let mut rows = vec![
        r("fragment", format!("#{}", s.to_fragment()), ""),
        r("inertance b", format!("{:.4}", d.b), "kg"),
        r("C1", format!("{:.4}", d.c1), "N·s²/m²"),
        r("C2", format!("{:.4}", d.c2), "N·s/m"),
        r(&format!("bench force amplitude ({})", test.label()), format!("{amplitude:.2}"), "N"),
        r(&format!("car RMS heave ({} inerter)", s.car.inerter), format!("{:.4}", m.rms.heave), "m/s²"),
        r("car RMS pitch", format!("{:.4}", m.rms.pitch), "rad/s²"),
        r("car RMS roll", format!("{:.4}", m.rms.roll), "rad/s²"),
    ];
    for n in notices {
        rows.push(r("notice", n, ""));
    }
    Ok(Report { json, table: table(&rows) })
}
