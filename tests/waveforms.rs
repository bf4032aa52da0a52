//! Strokes that are not sines (issue 23 items 1, 2 and 8), from the second generator
//! (`tests/common/rig.rs`, own laws and RK4; all SYNTHETIC): trapezoidal velocity strokes with
//! bang-bang acceleration and band-limited random motion, off centre, sampled at 300 Hz, 1 kHz
//! and 5 kHz, one long record each. Through the CLI's JSON (`fit FILE --json`, `--derivatives`)
//! the lab is held to
//! - its choice: `auto` reads these records by a Butterworth, not a window tuned to a sine;
//! - the classic baseline computed here (tests/common/baseline.rs): its paper fit is at or below
//!   zero-phase Butterworth + least squares at every cutoff a user of the baseline would try;
//! - the truth: the paper's device made the data, so on smooth motion the fit is at the
//!   generator's noise and b, C2 and f0 lie within [`K_SE`] standard errors (or [`REL_TOL`]) of
//!   the values that made it; on bang-bang strokes b and the coast force do, and the diagnosis
//!   says the error above the floor is left (it is: the acceleration steps);
//! The counter-case: the same records read by the sine-tuned Savitzky–Golay window (what the
//! lab did before `auto`) fit worse, at 1 kHz above the baseline.
use inerter_lab::identify::{self, Campaign};
use serde_json::Value;

#[path = "common/rig.rs"]
mod rig;
use rig::{Laws, Stroke, StrokeWave};

#[path = "common/baseline.rs"]
mod baseline;

/// Standard errors a refitted parameter may lie from the value that made the data.
const K_SE: f64 = 4.0;
/// Or this fraction of the true value: the generator's friction switches by an exact sign
/// where the lab's is tanh(v/0.1 mm/s), a bias no standard error covers.
const REL_TOL: f64 = 0.02;

struct Case {
    name: &'static str,
    stroke: Stroke,
    /// Bang-bang acceleration: ẍ steps by b·Δa (740 N at 1 kHz) at every phase change, which
    /// no differentiator of noisy x reads sharply, so the fit cannot reach the force noise there.
    steps: bool,
}

fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "trapezoid-1khz",
            stroke: Stroke::new(StrokeWave::Trapezoid { stroke: 0.04, v_max: 0.1, a_max: 2.0, dwell: 0.2 }, 0.015, 1000.0, 12.0),
            steps: true,
        },
        Case {
            name: "random-300hz",
            stroke: Stroke::new(StrokeWave::Random { rms: 0.006, lo: 0.3, hi: 3.0, components: 12, seed: 5 }, -0.010, 300.0, 30.0),
            steps: false,
        },
        Case {
            name: "trapezoid-5khz",
            stroke: Stroke::new(StrokeWave::Trapezoid { stroke: 0.02, v_max: 0.15, a_max: 5.0, dwell: 0.05 }, 0.005, 5000.0, 4.0),
            steps: true,
        },
    ]
}

fn lab(args: &[&str]) -> Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerter-lab")).args(args).output().expect("runs");
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("no number {k} in {v}"))
}

fn check(case: &Case) {
    let laws = Laws { seed: 31, ..Laws::paper() };
    let camp = rig::write_campaign(case.name, &laws, std::slice::from_ref(&case.stroke));
    let file = camp.files[0].as_str();
    let auto = lab(&["fit", file, "--json"]);
    let sg = lab(&["fit", file, "--derivatives", "savitzky-golay", "--json"]);
    let t = &auto["tests"][0];
    println!("{}: {}", case.name, t["derivatives_note"]);
    assert_eq!(t["derivatives"], "butterworth", "{}: auto chose {}", case.name, t["derivatives_note"]);
    let (lab_nrmse, sg_nrmse) = (num(&auto, "nrmse"), num(&sg, "nrmse"));
    // The baseline on the same file, the same samples.
    let text = std::fs::read_to_string(file).unwrap();
    let c = Campaign { tests: vec![identify::parse_measurement(file, &text).unwrap()], ..Default::default() };
    let rate = case.stroke.rate;
    let mut best = f64::INFINITY;
    for fc in [5.0, 10.0, 20.0, 50.0, 100.0].into_iter().filter(|fc| *fc < 0.4 * rate) {
        let (physical, coef) = baseline::baseline(&c, fc, true);
        println!(
            "  Butterworth {fc} Hz + least squares: {physical:.5} (b {:.1}, C2 {:.0}, C1 {:.0}, f0 {:.1})",
            coef[0], coef[1], coef[2], coef[3]
        );
        assert!(lab_nrmse <= physical * (1.0 + 1e-9), "{}: lab {lab_nrmse:.5} above the baseline {physical:.5} at {fc} Hz", case.name);
        best = best.min(physical);
    }
    println!(
        "  lab auto {lab_nrmse:.5}, lab savitzky-golay {sg_nrmse:.5}, best baseline {best:.5}, generator's noise {:.5}",
        camp.true_floor
    );
    // The counter-case: the window tuned to a sine (the lab's reading before `auto`) fits these
    // strokes worse, and above the baseline: the comparison above is one the lab can fail.
    assert!(sg_nrmse > best, "{}: the sine-tuned window {sg_nrmse:.5} is not above the baseline {best:.5}", case.name);
    assert!(sg_nrmse > lab_nrmse, "{}: the sine-tuned window {sg_nrmse:.5} is not worse than auto {lab_nrmse:.5}", case.name);
    let d = &laws.device;
    let param = |name: &str| (num(&auto["params"], name), num(&auto["std_errors"], name));
    let near = |name: &str, v: f64, se: f64, truth: f64| {
        let off = (v - truth).abs();
        println!("  {name}: {v:.4e} ± {se:.2e} (made with {truth:.4e})");
        assert!(off <= K_SE * se || off <= REL_TOL * truth.abs(), "{}: {name} = {v:.4e} ± {se:.2e}, made with {truth:.4e}", case.name);
    };
    if !case.steps {
        // Smooth motion of the paper's device: the fit is at the force noise and finds b, C2, f0.
        assert!(lab_nrmse <= 1.5 * camp.true_floor, "{}: {lab_nrmse:.5} against the noise's {:.5}", case.name, camp.true_floor);
        for (name, truth) in [("b", d.b), ("c2", d.c2), ("f0", rig::PAPER_F0)] {
            let (v, se) = param(name);
            near(name, v, se, truth);
        }
        return;
    }
    // Strokes at one coast speed: b is read from the acceleration phases; C2, C1 and f0 only
    // as the force they give at that speed (one speed cannot part a viscous loss from friction).
    let (b, se_b) = param("b");
    near("b", b, se_b, d.b);
    let StrokeWave::Trapezoid { v_max, .. } = case.stroke.wave else { unreachable!() };
    let coast = |c2: f64, c1: f64, f0: f64| c2 * v_max + c1 * v_max * v_max + f0;
    let fitted = coast(param("c2").0, param("c1").0, param("f0").0);
    near("coast force", fitted, f64::NAN, coast(d.c2, d.c1, rig::PAPER_F0));
    // Honesty: the steps leave an error above the floor, and the diagnosis does not call the
    // model adequate; a proposal it makes is one a person would write.
    let dg = lab(&["diagnose", file, "--json"]);
    let status = dg["status"].as_str().unwrap().to_string();
    println!("  diagnose: {status}, NRMSE {:.5}, floor {:.5}", num(&dg, "nrmse"), num(&dg, "noise_floor"));
    if status == "adequate" {
        assert!(num(&dg, "nrmse") <= 1.5 * num(&dg, "noise_floor"), "{}: adequate above its floor", case.name);
    }
    // The device has every effect of the paper's model and no other: no effect may be named
    // as missing. (The counter-case: read by the sine-tuned window, the 1 kHz record is said to
    // miss a `spring`, which the acceleration smeared by that window imitates.)
    assert_ne!(
        status, "missing_effect",
        "{}: names {} as missing from the device that made the data",
        case.name, dg["suggestions"][0]["effect"]
    );
    if case.name == "trapezoid-1khz" {
        let wrong = lab(&["diagnose", file, "--derivatives", "savitzky-golay", "--json"]);
        println!("  diagnose with the sine-tuned window: {}, {}", wrong["status"], wrong["suggestions"][0]["effect"]);
        assert_eq!(wrong["status"], "missing_effect", "{}: the counter-case no longer shows what the check catches", case.name);
    }
    if let Some(p) = dg["signature"].get("proposal").filter(|p| !p.is_null()) {
        println!("  proposal: {}", p["definition"]);
        let shares: Vec<f64> = p["force_shares"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!(shares.len() <= 4 && shares.iter().all(|s| *s <= 3.0), "{}: proposal {p}", case.name);
    }
}

#[test]
fn trapezoid_at_1khz() {
    let case = cases().into_iter().find(|c| c.name == "trapezoid-1khz").unwrap();
    check(&case);
}

#[test]
fn random_motion_at_300hz() {
    let case = cases().into_iter().find(|c| c.name == "random-300hz").unwrap();
    check(&case);
}

#[test]
fn trapezoid_at_5khz() {
    let case = cases().into_iter().find(|c| c.name == "trapezoid-5khz").unwrap();
    check(&case);
}
