//! The lab against a generic term library (issue 23, "Done when"): on the real friction
//! damper and on every synthetic case issue 23 added, the lab's best model, reached as a user
//! reaches it (diagnose, then fit with the first suggestion, a template with its definition;
//! when unexplained, with the terms it proposes, or, when the signature names a law with state,
//! with that template), is at or below plain least squares on a generic library
//! computed here (tests/common/baseline.rs `generic`: eq. 14's terms, x, x², x³, ẋ³, x·ẋ, |ẋ|·x
//! with x centred, a constant per test, on Butterworth derivatives at the best of five
//! cutoffs). Where the lab is at its noise floor, more columns can only fit noise: there the
//! lab passes at ≤ 1.02× its floor. On the same data the paper fit is at or below the classic
//! baseline (eq. 14's terms by Butterworth + least squares with the lab's bounds, best cutoff),
//! and every step the lab puts forward as earning (a suggestion, a proposal) lowers the error
//! in sample and held out. There is no hidden truth in the real data; the synthetic
//! campaigns are made by the second generator (tests/common/rig.rs; SYNTHETIC).
use inerter_lab::identify::{parse_measurement, Campaign};
use serde_json::Value;

#[path = "common/rig.rs"]
mod rig;
use rig::{Laws, Stroke, StrokeWave};

#[path = "common/baseline.rs"]
mod baseline;

/// The lab at or below this factor of its own noise floor passes whatever the library gives.
const AT_FLOOR: f64 = 1.02;
/// Models the loop looks at: the paper model diagnosed, then the model with what the diagnosis
/// put forward, fitted (the diagnosis of a model with a link on the measured damper takes
/// minutes, and the loop stops there).
const STEPS: usize = 2;

fn lab(args: &[String]) -> Value {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_inerter-lab")).args(args).output().expect("runs");
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("no number {k} in {v}"))
}

/// One step of the loop: the model, its NRMSE and held-out NRMSE, and whether the lab put it
/// forward as earning (a suggestion, or a proposal, shown only when it lowers the held-out
/// error) rather than as a hint (a template the signature names).
struct Step {
    model: String,
    nrmse: f64,
    heldout: f64,
    earned: bool,
}

/// The lab's best model on `files` as a user reaches it: (NRMSE, floor, the paper model's
/// NRMSE, the steps in words), failing in `fails` where a step the lab put forward as earning
/// did not lower both the in-sample and the held-out error.
fn lab_best(name: &str, files: &[String], fails: &mut Vec<String>) -> (f64, f64, f64, String) {
    let mut effects = vec!["paper".to_string()];
    let mut custom: Vec<String> = Vec::new();
    let mut path = Vec::new();
    let mut steps: Vec<Step> = Vec::new();
    let mut earned = false;
    let (mut best, mut floor) = (f64::INFINITY, f64::NAN);
    for step in 0..STEPS {
        let last = step + 1 == STEPS;
        let mut args: Vec<String> = vec![if last { "fit" } else { "diagnose" }.into()];
        args.extend(files.iter().cloned());
        args.extend(["--effects".to_string(), effects.join(",")]);
        for c in &custom {
            args.extend(["--custom".to_string(), c.clone()]);
        }
        args.push("--json".into());
        let d = lab(&args);
        let (n, status) = (num(&d, "nrmse"), d["status"].as_str().unwrap_or("fitted").to_string());
        best = best.min(n);
        floor = num(&d, "noise_floor");
        path.push(format!("{} {n:.5} {status}", effects.join(",")));
        steps.push(Step { model: effects.join(","), nrmse: n, heldout: num(&d, "heldout_nrmse"), earned });
        let proposal = d["signature"]["proposal"]["definition"].as_str().map(str::to_string);
        if last {
            break;
        }
        match status.as_str() {
            // A template the diagnosis tried itself comes with its definition.
            "missing_effect" => {
                effects.push(d["suggestions"][0]["effect"].as_str().unwrap().to_string());
                if let Some(def) = d["suggestions"][0]["definition"].as_str() {
                    custom.push(def.to_string());
                }
                earned = true;
            }
            // The terms the lab proposes (shown only when they lower the held-out error), added
            // as the custom effect it writes for them.
            "unexplained" if proposal.is_some() && custom.is_empty() => {
                let definition = proposal.unwrap();
                effects.push(definition.split('=').next().unwrap().to_string());
                custom.push(definition);
                earned = true;
            }
            "unexplained" if custom.is_empty() && d["signature"]["term_kind"].as_str().is_some_and(|k| k.contains("templates:")) => {
                let template = inerter_lab::effects::custom::TEMPLATES[0].1;
                effects.push(template.split('=').next().unwrap().to_string());
                custom.push(template.to_string());
                earned = false;
            }
            _ => break,
        }
    }
    // Every step the lab put forward lowers the error in sample and held out (issue 23).
    for w in steps.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if b.earned && !(b.nrmse < a.nrmse && b.heldout < a.heldout) {
            fails.push(format!(
                "{name}: the step {} → {} took NRMSE {:.5} → {:.5}, held out {:.5} → {:.5}",
                a.model, b.model, a.nrmse, b.nrmse, a.heldout, b.heldout
            ));
        }
    }
    (best, floor, steps[0].nrmse, path.join(" → "))
}

fn campaign(files: &[String]) -> Campaign {
    let tests = files.iter().map(|f| parse_measurement(f, &std::fs::read_to_string(f).unwrap()).unwrap()).collect();
    Campaign { tests, ..Default::default() }
}

/// The generic library's best NRMSE over the cutoffs a user would try below 0.4× the rate.
fn generic_best(c: &Campaign) -> (f64, usize, f64) {
    let rate = c.tests.iter().map(baseline::measurement_rate).fold(f64::INFINITY, f64::min);
    let mut best = (f64::INFINITY, 0, 0.0);
    for fc in [5.0, 10.0, 20.0, 50.0, 100.0].into_iter().filter(|fc| *fc < 0.4 * rate) {
        let (n, cols) = baseline::generic(c, fc);
        if n < best.0 {
            best = (n, cols, fc);
        }
    }
    best
}

/// The classic baseline's best (eq. 14's terms with the lab's bounds) over the same cutoffs.
fn baseline_best(c: &Campaign) -> f64 {
    let rate = c.tests.iter().map(baseline::measurement_rate).fold(f64::INFINITY, f64::min);
    [5.0, 10.0, 20.0, 50.0, 100.0]
        .into_iter()
        .filter(|fc| *fc < 0.4 * rate)
        .map(|fc| baseline::baseline(c, fc, true).0)
        .fold(f64::INFINITY, f64::min)
}

fn compare(name: &str, files: &[String], rows: &mut Vec<String>, fails: &mut Vec<String>) {
    let (lab_n, floor, paper, path) = lab_best(name, files, fails);
    let c = campaign(files);
    let (gen_n, cols, fc) = generic_best(&c);
    let classic = baseline_best(&c);
    let ok = lab_n <= gen_n || lab_n <= AT_FLOOR * floor;
    let paper_ok = paper <= classic * (1.0 + 1e-9);
    rows.push(format!(
        "| {name} | {path} | {paper:.5} / {classic:.5} | {lab_n:.5} | {floor:.5} | {gen_n:.5} ({cols} columns, {fc} Hz) | {} |",
        if ok && paper_ok { "yes" } else { "NO" }
    ));
    if !ok {
        fails.push(format!(
            "{name}: the lab's best {lab_n:.5} is above the generic library's {gen_n:.5} and above {AT_FLOOR}× its floor {floor:.5}"
        ));
    }
    if !paper_ok {
        fails.push(format!("{name}: the paper fit {paper:.5} is above the classic baseline's best {classic:.5}"));
    }
}

#[test]
fn the_lab_s_best_model_is_at_or_below_a_generic_library() {
    let mut rows = Vec::new();
    let mut fails = Vec::new();
    // The real friction damper (tests/data/brfd-ds3, CC BY-SA, see its SOURCE.md).
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/brfd-ds3/steady");
    let mut real: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path().display().to_string()).filter(|p| p.ends_with(".csv")).collect();
    real.sort();
    compare("brfd-ds3 (measured)", &real, &mut rows, &mut fails);
    // Strokes that are not sines, one long record each (as tests/waveforms.rs makes them).
    let strokes = [
        ("trapezoid-1khz", Stroke::new(StrokeWave::Trapezoid { stroke: 0.04, v_max: 0.1, a_max: 2.0, dwell: 0.2 }, 0.015, 1000.0, 12.0)),
        ("random-300hz", Stroke::new(StrokeWave::Random { rms: 0.006, lo: 0.3, hi: 3.0, components: 12, seed: 5 }, -0.010, 300.0, 30.0)),
        ("trapezoid-5khz", Stroke::new(StrokeWave::Trapezoid { stroke: 0.02, v_max: 0.15, a_max: 5.0, dwell: 0.05 }, 0.005, 5000.0, 4.0)),
    ];
    for (name, stroke) in strokes {
        let camp = rig::write_campaign(&format!("generic-{name}"), &Laws { seed: 31, ..Laws::paper() }, std::slice::from_ref(&stroke));
        compare(name, &camp.files, &mut rows, &mut fails);
    }
    // The sine campaigns issue 23 added to the second generator (as tests/second_generator.rs).
    let with = |seed: u64, f: &dyn Fn(&mut Laws)| {
        let mut l = Laws { seed, ..Laws::paper() };
        f(&mut l);
        l
    };
    let sines = [
        ("gas_spring", with(20, &|l| l.gas = Some((3e4, 5e7)))),
        ("asymmetric_valving", with(24, &|l| l.asymmetric = Some((600.0, 80.0)))),
        ("zero_per_test", with(25, &|l| l.offset_per_test = Some(vec![3.0, -25.0, 18.0, 40.0, -8.0, 30.0, -36.0]))),
        ("gain_per_test", with(23, &|l| l.gain_per_test = Some(vec![1.0, 0.985, 1.012, 0.99, 1.015, 0.988, 1.01]))),
        ("bouc_wen_mount", with(26, &|l| l.bouc_wen = Some(rig::BoucWen { k: 2e5, beta: 600.0, gamma: 200.0, n: 1.0 }))),
        (
            "spring_and_asymmetry",
            with(27, &|l| {
                l.gas = Some((5e3, 8e6));
                l.asymmetric = Some((600.0, 80.0));
            }),
        ),
    ];
    for (name, laws) in sines {
        let camp = rig::write_campaign(&format!("generic-{name}"), &laws, &rig::short_protocol());
        compare(name, &camp.files, &mut rows, &mut fails);
    }
    println!("| data | the lab's loop (model NRMSE status → …) | paper fit / classic baseline | lab's best | its floor | generic library | passes |");
    println!("|---|---|---|---|---|---|---|");
    for r in &rows {
        println!("{r}");
    }
    assert!(fails.is_empty(), "{}", fails.join("\n"));
}
