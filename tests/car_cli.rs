//! `inerter-lab car` as SPEC prints it.
use std::process::Command;

fn car(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_inerter-lab")).arg("car").args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn json_has_spec_fields() {
    let (code, out, err) = car(&["--config", "linear", "--duration", "5", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    // The same run through the library: the CLI prints its numbers, not others.
    use inerter_lab::car::{self, CarConfig, CarScenario, Road};
    let sc = CarScenario { duration: 5.0, ..CarScenario::for_config(CarConfig::Linear) };
    let m = car::evaluate(&sc, &Road::generate(&sc), &CarConfig::Linear.design()).unwrap();
    // serde_json's default float parsing may differ from the printed value in the last bit.
    let same = |got: &serde_json::Value, want: f64, what: &str| {
        let g = got.as_f64().unwrap();
        assert!((g - want).abs() <= 1e-14 * want.abs(), "{what}: CLI {g}, library {want}");
    };
    for (k, want) in ["heave", "pitch", "roll"].iter().zip(m.rms.as_array()) {
        same(&v["rms"][k], want, k);
    }
    same(&v["deflection_3sigma"], m.deflection_3sigma, "deflection");
    same(&v["tire_load_3sigma"], m.tire_load_3sigma, "tire load");
    assert_eq!(v["constraints_ok"].as_bool().unwrap(), m.constraints_ok);
    assert_eq!(v["corners"].as_array().unwrap().len(), 4);
}

#[test]
fn options_change_the_run() {
    let j = |a: &[&str]| -> serde_json::Value {
        let (code, out, err) = car(a);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str(out.trim()).unwrap()
    };
    let base = j(&["--duration", "5", "--json"]);
    let half = j(&["--duration", "5", "--road-gain", "0.5", "--json"]);
    assert!(half["rms"]["heave"].as_f64().unwrap() < base["rms"]["heave"].as_f64().unwrap());
    let id = j(&["--duration", "5", "--tracks", "identical", "--json"]);
    assert!(id["rms"]["roll"].as_f64().unwrap() < 1e-9);
    let cal = j(&["--duration", "5", "--calibrated", "--json"]);
    assert_eq!(cal["road"]["gain"].as_f64().unwrap(), inerter_lab::car::audit::PAPER_CALIBRATED_GAIN);
    let k = j(&["--duration", "5", "--k1", "15000", "--k2", "12000", "--c", "1500", "--json"]);
    assert_eq!(k["design"]["k1"].as_f64().unwrap(), 15000.0);
    let (code, out, _) = car(&["--duration", "5", "--config", "optimized"]);
    assert_eq!(code, 0);
    assert!(out.contains("RMS vertical body acceleration") && out.contains("20100"));
}

#[test]
fn bad_input_exits_2_with_a_reason() {
    for args in [
        &["--config", "sporty"][..],
        &["--tracks", "two"],
        &["--k1", "-5"],
        &["--duration", "0"],
        &["--speed", "nan"],
        &["--calibrated", "--road-gain", "2"],
    ] {
        let (code, out, err) = car(args);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert!(err.contains("bad input"), "{args:?}: {err}");
    }
}
