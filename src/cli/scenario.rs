//! `inerter-lab scenario FILE.json`: reads a scenario the page exported ("Export scenario"), or
//! a URL fragment, checks it and recomputes what it describes: the designer's b, C1, C2, the
//! bench test's force amplitude and the car's RMS values, so a page result can be checked or
//! scripted from the command line.
use super::{table, CliError, Report};
use inerter_lab::car::{self, Road};
use inerter_lab::identify::FitReport;
use inerter_lab::run::{self as lab, IdentifiedInerter};
use inerter_lab::scenario::Scenario;
use inerter_lab::InputError;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// A JSON file exported by the page (the scenario, or an object with a "scenario" field),
    /// or a URL / fragment (anything containing '#' or starting with "v=")
    source: String,
}

/// The scenario, the fit exported with it (the page's identified inerter), and notices.
fn read(source: &str) -> Result<(Scenario, Option<IdentifiedInerter>, Vec<String>), InputError> {
    if let Some(frag) = source.split_once('#').map(|(_, f)| f).or_else(|| source.starts_with("v=").then_some(source)) {
        let (s, notices) = Scenario::from_fragment(frag);
        return Ok((s, None, notices.into_iter().map(|n| n.message).collect()));
    }
    let text = std::fs::read_to_string(source).map_err(|e| InputError::new(source, e.to_string()))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| InputError::new(source, format!("not JSON: {e}")))?;
    let fit = v.get("fit").cloned().and_then(|f| serde_json::from_value::<FitReport>(f).ok()).map(|r| IdentifiedInerter::from_fit(&r));
    let inner = v.get("scenario").cloned().unwrap_or(v);
    let s: Scenario = serde_json::from_value(inner).map_err(|e| InputError::new(source, format!("not an inerter-lab scenario: {e}")))?;
    s.validate().map_err(|e| InputError::new(source, e.to_string()))?;
    Ok((s, fit, Vec::new()))
}

pub fn run(a: Args) -> Result<Report, CliError> {
    let (s, identified, notices) = read(&a.source)?;
    let d = s.geometry.derive()?;
    // The page's computations (C1·ẋ² as printed, the identified inerter) from the library.
    let bench = lab::bench(&s, &mut |_, _| {})?;
    let (test, model, amplitude) = (bench.test, bench.model, bench.amplitude_model);
    let sc = s.car.car_scenario(lab::chosen_inerter(&s.car, identified.as_ref())?)?;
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
        r(&format!("car RMS heave ({} inerter)", s.car.inerter.as_str()), format!("{:.4}", m.rms.heave), "m/s²"),
        r("car RMS pitch", format!("{:.4}", m.rms.pitch), "rad/s²"),
        r("car RMS roll", format!("{:.4}", m.rms.roll), "rad/s²"),
    ];
    for n in notices {
        rows.push(r("notice", n, ""));
    }
    Ok(Report { json, table: table(&rows) })
}
