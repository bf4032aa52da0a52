//! Issue 9's acceptance criteria checked on data from a second, independent generator
//! (`tests/common/rig.rs`, other laws, own integrator; SYNTHETIC), through the CLI's JSON only
//! (SPEC "Command line"), so these tests do not lean on the library's internal API.
//! Flags relied on: `diagnose FILES --json`, `diagnose FILES --effects LIST --json`,
//! `diagnose FILES --effects paper,NAME --custom NAME=EXPR --json`, `fit FILES --effects LIST --json`.
//! Fields relied on: nrmse, heldout_nrmse, noise_floor, status (and the boolean adequate), signature
//! (follows[].variable, follows[].parity, fixed_frequency), suggestions[].effect,
//! suggestions[].equally_good_with, suggestions[].adequate_after, params, std_errors.
//! From the library only the limit of its level check, `LEVEL_FACTOR`, and the two constants the
//! library's parametrisation of a true value needs (`backlash::P_REF`, `OIL_SPECIFIC_HEAT`).
#[path = "common/rig.rs"]
mod rig;

use inerter_lab::identify::verdict::LEVEL_FACTOR;
use rig::Laws;
use serde_json::Value;
use std::time::Instant;

/// A refit with the effects that made the data is within this many noise floors (issue 9).
/// (An adequate model's error is held to the library's own limit, `LEVEL_FACTOR`.)
const FLOOR_FACTOR: f64 = 1.5;
/// Standard errors (`std_errors` of the refit's JSON) a refitted parameter may lie from the
/// value that made the data. 4: were the standard errors right and the estimate unbiased, |z| > 4
/// has probability 6e-5 per parameter, ~2e-3 over the ~35 parameters compared here.
const K_SE: f64 = 4.0;
/// The lab's noise floor must lie within ±30 % of the force-noise NRMSE the generator knows.
/// Not tighter: displacement noise (1 µm) reaches the model force through the derived velocity
/// and acceleration (b·ẍ, C2·ẋ), which adds a little to what is irreducible, and a floor
/// estimated from the data itself (e.g. from the residual's high-frequency part) has a few
/// percent of scatter on ~7000 samples. Not looser: a floor off by more than 30 % would let
/// "adequate" be said of a model missing an effect of the size of the noise.
const FLOOR_TRUTH_TOLERANCE: f64 = 0.30;

#[path = "second_generator/cases.rs"]
mod cases;
use cases::{cases, Case, Expect};

#[path = "second_generator/cli.rs"]
mod cli;
use cli::{adequate_after, cmd, lab, num, params_match, signature_first, suggestion, text, top_suggestion};

// ---------------------------------------------------------------- one campaign

#[derive(Default)]
struct Row {
    campaign: String,
    status: String,
    top: String,
    nrmse: Option<f64>,
    nrmse_after: Option<f64>,
    heldout: Option<f64>,
    heldout_after: Option<f64>,
    floor: Option<f64>,
    true_floor: f64,
    seconds: f64,
    samples: usize,
}

fn fmt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.5}"))
}

impl Row {
    fn line(&self) -> String {
        format!(
            "| {:<18} | {:<20} | {:<18} | {} → {} | {} → {} | {} | {:.5} | {:5.1} |",
            self.campaign,
            self.status,
            self.top,
            fmt(self.nrmse),
            fmt(self.nrmse_after),
            fmt(self.heldout),
            fmt(self.heldout_after),
            fmt(self.floor),
            self.true_floor,
            self.seconds
        )
    }
}

/// The property that holds for every campaign: whenever a diagnose output says adequate (its
/// `status` is "adequate", or its boolean `adequate` is true), nrmse ≤ LEVEL_FACTOR × noise_floor,
/// the library's own level check.
fn adequacy_property(case: &str, what: &str, d: &Value, fails: &mut Vec<String>) {
    let says = text(d, "status").is_ok_and(|s| s == "adequate") || d.get("adequate").and_then(Value::as_bool) == Some(true);
    if let (true, Ok(n), Ok(fl)) = (says, num(d, "nrmse"), num(d, "noise_floor")) {
        if n > LEVEL_FACTOR * fl {
            fails.push(format!("{case}: {what} says adequate with nrmse {n:.5} > {LEVEL_FACTOR} × floor {fl:.5}"));
        }
    }
}

/// Fails unless the step to the refitted model lowered the held-out error (issue 23: the loop
/// lowers in-sample and held-out error at every step).
fn held_out_falls(what: &str, row: &Row, fail: &mut dyn FnMut(String)) {
    if let (Some(h0), Some(h1)) = (row.heldout, row.heldout_after) {
        if !(h1 < h0) {
            fail(format!("{what}: heldout_nrmse {h1:.5} is not below the paper model's {h0:.5}"));
        }
    }
}

/// `fit --effects EFFECTS`: its NRMSE and held-out into `row`, and a failure unless the NRMSE is
/// within FLOOR_FACTOR of `floor`. Returns the fit's JSON.
fn refit_to_floor(files: &[String], effects: &str, floor: f64, row: &mut Row, fail: &mut dyn FnMut(String)) -> Option<Value> {
    match lab(&cmd("fit", files, &["--effects", effects])) {
        Ok(f) => {
            row.nrmse_after = num(&f, "nrmse").ok();
            row.heldout_after = num(&f, "heldout_nrmse").ok();
            match row.nrmse_after {
                Some(n) if n <= FLOOR_FACTOR * floor => {}
                Some(n) => fail(format!("fit --effects {effects}: nrmse {n:.5} > {FLOOR_FACTOR} × floor {floor:.5}")),
                None => fail(format!("fit --effects {effects}: field nrmse missing")),
            }
            held_out_falls(&format!("fit --effects {effects}"), row, fail);
            Some(f)
        }
        Err(e) => {
            fail(e);
            None
        }
    }
}

/// One campaign: its table row, its unmet criteria, and the log of its parameter comparisons.
fn run_case(case: &Case) -> (Row, Vec<String>, Vec<String>) {
    let start = Instant::now();
    let camp = rig::write_campaign(case.name, &case.laws, &rig::short_protocol());
    let files = &camp.files;
    let name = case.name;
    let mut fails: Vec<String> = Vec::new();
    let mut params_log: Vec<String> = Vec::new();
    let mut row = Row { campaign: name.into(), true_floor: camp.true_floor, samples: camp.samples, ..Default::default() };
    let fail = |fails: &mut Vec<String>, m: String| fails.push(format!("{name}: {m}"));

    let d = match lab(&cmd("diagnose", files, &[])) {
        Ok(d) => d,
        Err(e) => {
            fail(&mut fails, e);
            row.seconds = start.elapsed().as_secs_f64();
            return (row, fails, params_log);
        }
    };
    row.nrmse = num(&d, "nrmse").ok();
    row.heldout = num(&d, "heldout_nrmse").ok();
    row.floor = num(&d, "noise_floor").ok();
    let status = text(&d, "status");
    // Without a status field, show the older boolean (`adequate`) so the table still says something.
    row.status = status.clone().unwrap_or_else(|_| match d.get("adequate").and_then(Value::as_bool) {
        Some(a) => format!("(none) adequate={a}"),
        None => "(none)".into(),
    });
    row.top = top_suggestion(&d).map(|(e, eq)| if eq.is_empty() { e } else { format!("{e}~{}", eq.join("~")) }).unwrap_or("-".into());
    for key in ["nrmse", "heldout_nrmse", "noise_floor"] {
        if let Err(e) = num(&d, key) {
            fail(&mut fails, format!("diagnose: {e}"));
        }
    }
    if let Err(e) = &status {
        fail(&mut fails, format!("diagnose: {e}"));
    }
    adequacy_property(name, "diagnose --effects paper", &d, &mut fails);
    // 5. The noise floor against the truth the generator knows.
    if let Some(fl) = row.floor {
        if (fl / camp.true_floor - 1.0).abs() > FLOOR_TRUTH_TOLERANCE {
            fail(
                &mut fails,
                format!("noise_floor {fl:.5} is not within ±30 % of the force-noise NRMSE {:.5} (5 N / RMS force)", camp.true_floor),
            );
        }
    }
    let floor = row.floor.unwrap_or(f64::NAN);
    // With no status field the failure above says so once; the expectations below then skip it.
    let status_is = |want: &str| status.as_ref().map_or(true, |s| s == want);
    let status = status.clone().unwrap_or_default();

    match &case.expect {
        Expect::Adequate => {
            if !status_is("adequate") {
                fail(&mut fails, format!("status {status:?}, expected \"adequate\" (data made by the paper's physics)"));
            }
            if let Some(n) = row.nrmse {
                if !(n <= LEVEL_FACTOR * floor) {
                    fail(&mut fails, format!("paper model nrmse {n:.5} > {LEVEL_FACTOR} × noise floor {floor:.5}"));
                }
                // Leave-one-test-out prediction cannot be much better than the in-sample fit.
                if let Some(h) = row.heldout {
                    if h < 0.95 * n {
                        fail(&mut fails, format!("heldout_nrmse {h:.5} < 0.95 × nrmse {n:.5}"));
                    }
                }
            }
        }
        Expect::Missing(id) => {
            if !status_is("missing_effect") {
                fail(&mut fails, format!("status {status:?}, expected \"missing_effect\" ({id})"));
            }
            match top_suggestion(&d) {
                Ok((eff, eq)) if eff == *id || eq.iter().any(|e| e == id) => {}
                Ok((eff, eq)) => fail(&mut fails, format!("first suggestion {eff} (equally good: {eq:?}), expected {id}")),
                Err(e) => fail(&mut fails, format!("diagnose: {e}")),
            }
            // The one missing effect found: with it the model passes every check.
            adequate_after(name, &d, id, "diagnose", &mut |m| fail(&mut fails, m));
            let effects = format!("paper,{id}");
            if let Some(f) = refit_to_floor(files, &effects, floor, &mut row, &mut |m| fail(&mut fails, m)) {
                params_log = params_match(name, &format!("fit --effects {effects}"), &f, &case.truth, &mut |m| fail(&mut fails, m));
            }
        }
        Expect::Pair(a, b) => {
            if !status_is("missing_effect") {
                fail(&mut fails, format!("status {status:?}, expected \"missing_effect\" (the pair {a},{b})"));
            }
            let pair = [format!("{a},{b}"), format!("{b},{a}")];
            let single = |id: &str| suggestion(&d, id).is_some();
            match top_suggestion(&d) {
                Ok((eff, _)) if pair.contains(&eff) => adequate_after(name, &d, &eff, "diagnose", &mut |m| fail(&mut fails, m)),
                Ok((eff, _)) => fail(&mut fails, format!("first suggestion {eff}, expected the pair {a},{b}")),
                Err(e) => fail(&mut fails, format!("diagnose: {e}")),
            }
            if single(a) || single(b) {
                fail(&mut fails, format!("{a} or {b} earns alone: the case no longer tests the forward step over pairs"));
            }
            let effects = format!("paper,{a},{b}");
            if let Some(f) = refit_to_floor(files, &effects, floor, &mut row, &mut |m| fail(&mut fails, m)) {
                params_log = params_match(name, &format!("fit --effects {effects}"), &f, &case.truth, &mut |m| fail(&mut fails, m));
            }
        }
        Expect::Two(a, b) => {
            if !status_is("missing_effect") {
                fail(&mut fails, format!("status {status:?}, expected \"missing_effect\" ({a} and {b})"));
            }
            let first = match top_suggestion(&d) {
                Ok((eff, _)) if eff == *a || eff == *b => eff,
                Ok((eff, _)) => {
                    fail(&mut fails, format!("first suggestion {eff}, expected {a} or {b}"));
                    a.to_string()
                }
                Err(e) => {
                    fail(&mut fails, format!("diagnose: {e}"));
                    a.to_string()
                }
            };
            let other = if first == *a { *b } else { *a };
            let effects = format!("paper,{first}");
            match lab(&cmd("diagnose", files, &["--effects", &effects])) {
                Ok(d2) => {
                    adequacy_property(name, &format!("diagnose --effects {effects}"), &d2, &mut fails);
                    match top_suggestion(&d2) {
                        Ok((eff, eq)) if eff == other || eq.iter().any(|e| e == other) => {}
                        Ok((eff, _)) => fail(&mut fails, format!("after adding {first}: first suggestion {eff}, expected {other}")),
                        Err(e) => fail(&mut fails, format!("diagnose --effects {effects}: {e}")),
                    }
                    // The second effect completes the model: with it every check passes.
                    adequate_after(name, &d2, other, &format!("diagnose --effects {effects}"), &mut |m| fail(&mut fails, m));
                }
                Err(e) => fail(&mut fails, e),
            }
            // Both effects found: the fit with both at the floor.
            let effects = format!("paper,{a},{b}");
            if let Some(f) = refit_to_floor(files, &effects, floor, &mut row, &mut |m| fail(&mut fails, m)) {
                params_log = params_match(name, &format!("fit --effects {effects}"), &f, &case.truth, &mut |m| fail(&mut fails, m));
            }
        }
        Expect::Custom { .. } | Expect::Template { .. } => {
            let (cname, expr, signature_follows, signature_line) = match &case.expect {
                Expect::Custom { name, expr, signature_follows, signature_line } => (*name, *expr, *signature_follows, *signature_line),
                Expect::Template { name, expr, signature_follows } => (*name, *expr, Some(*signature_follows), None),
                _ => unreachable!(),
            };
            if let Expect::Template { .. } = case.expect {
                if !status_is("missing_effect") {
                    fail(&mut fails, format!("status {status:?}, expected \"missing_effect\" (the template {cname}, tried on memory)"));
                }
                let first = d["suggestions"].get(0);
                match first.map(|s| (s["effect"].as_str(), s["definition"].as_str())) {
                    Some((Some(e), Some(def))) if e == cname && def == expr => {}
                    got => fail(&mut fails, format!("first suggestion (effect, definition) {got:?}, expected ({cname}, {expr})")),
                }
                adequate_after(name, &d, cname, "diagnose", &mut |m| fail(&mut fails, m));
            } else if !status_is("unexplained") {
                fail(&mut fails, format!("status {status:?}, expected \"unexplained\" (a force outside the library)"));
            }
            match d.get("signature") {
                None => fail(&mut fails, "field signature missing".into()),
                Some(sig) if !sig.is_object() => fail(&mut fails, format!("field signature is not an object: {sig}")),
                Some(sig) => {
                    if let Some((var, parity)) = signature_follows {
                        match signature_first(sig) {
                            Some((v, p)) if v == var && p.as_deref() == Some(parity) => {}
                            got => fail(
                                &mut fails,
                                format!(
                                    "signature: the residual follows {got:?} first, expected ({var:?}, {parity:?}); follows: {}",
                                    sig["follows"]
                                ),
                            ),
                        }
                    }
                    if let Some(hz) = &signature_line {
                        let got = sig["fixed_frequency"].as_f64();
                        if got.is_none_or(|f| (f - hz).abs() > 0.5) {
                            fail(&mut fails, format!("signature names the line {got:?} Hz, not {hz} Hz: {sig}"));
                        }
                    }
                }
            }
            let effects = format!("paper,{cname}");
            match lab(&cmd("diagnose", files, &["--effects", &effects, "--custom", expr])) {
                Ok(d2) => {
                    adequacy_property(name, &format!("diagnose --effects {effects} --custom"), &d2, &mut fails);
                    row.nrmse_after = num(&d2, "nrmse").ok();
                    row.heldout_after = num(&d2, "heldout_nrmse").ok();
                    let s2 = text(&d2, "status").unwrap_or_else(|e| format!("({e})"));
                    let fl2 = num(&d2, "noise_floor").unwrap_or(floor);
                    if s2 != "adequate" {
                        fail(&mut fails, format!("with --custom '{expr}': status {s2:?}, expected \"adequate\""));
                    }
                    match row.nrmse_after {
                        Some(n) if n <= FLOOR_FACTOR * fl2 => {}
                        Some(n) => fail(&mut fails, format!("with --custom '{expr}': nrmse {n:.5} > {FLOOR_FACTOR} × floor {fl2:.5}")),
                        None => fail(&mut fails, format!("with --custom '{expr}': field nrmse missing")),
                    }
                    held_out_falls(&format!("diagnose --effects {effects} --custom"), &row, &mut |m| fail(&mut fails, m));
                    params_log = params_match(name, &format!("diagnose --effects {effects} --custom"), &d2, &case.truth, &mut |m| {
                        fail(&mut fails, m)
                    });
                }
                Err(e) => fail(&mut fails, e),
            }
        }
    }
    row.seconds = start.elapsed().as_secs_f64();
    // INERTER_RIG2_KEEP=1 keeps the CSV files (in the temp dir, inerter-lab-rig2-PID-CAMPAIGN) to look at.
    if std::env::var_os("INERTER_RIG2_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(std::path::Path::new(&files[0]).parent().unwrap());
    }
    (row, fails, params_log)
}

/// Issue 9 on the second generator's campaigns: prints one table row per campaign, then fails
/// with every unmet criterion listed (campaign: what).
#[test]
fn issue9_on_second_generator_campaigns() {
    let t0 = Instant::now();
    let mut rows = Vec::new();
    let mut fails = Vec::new();
    let mut params_log = Vec::new();
    // INERTER_RIG2_ONLY=a,b runs only those campaigns (to look at one).
    let only = std::env::var("INERTER_RIG2_ONLY").ok();
    for case in cases() {
        if only.as_ref().is_some_and(|o| !o.split(',').any(|c| c == case.name)) {
            continue;
        }
        let (r, f, p) = run_case(&case);
        eprintln!("{}", r.line());
        rows.push(r);
        fails.extend(f);
        params_log.extend(p);
    }
    println!("\nSecond generator (tests/common/rig.rs), {} samples per campaign at {} Hz:", rows[0].samples, rig::RATE);
    println!("| campaign | status | top suggestion | nrmse paper → refit | heldout paper → refit | noise floor | true floor | s |");
    println!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!("{}", r.line());
    }
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
    println!("\nRefitted parameters against the values that made the data (±{K_SE} standard errors):\n{}", params_log.join("\n"));
    assert!(fails.is_empty(), "{} unmet criteria:\n  {}", fails.len(), fails.join("\n  "));
}

/// The effects the campaigns carry stand well above the 5 N noise: RMS of (effect − clean) over
/// the tests where it shows is several noise sd.
#[test]
fn effects_are_visible_above_the_noise() {
    let tests = rig::short_protocol();
    let quiet = |mut l: Laws| {
        l.force_noise = 0.0;
        l.disp_noise = 0.0;
        l
    };
    let clean = quiet(Laws::paper());
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(2);
    let base: Vec<_> = tests.iter().map(|t| rig::simulate_test(&clean, t, 0.0, 1.0, &mut rng)).collect();
    for case in cases().into_iter().filter(|c| c.name != "clean") {
        let l = quiet(case.laws.clone());
        let camp = rig::write_campaign(&format!("vis-{}", case.name), &l, &tests);
        let best = camp
            .records
            .iter()
            .zip(&base)
            .map(|(r, b)| {
                let ss: f64 = r.f_true.iter().zip(&b.f_true).map(|(a, c)| (a - c) * (a - c)).sum();
                (ss / r.f_true.len() as f64).sqrt()
            })
            .fold(0.0, f64::max);
        eprintln!("{:<18} largest per-test RMS effect {best:8.1} N", case.name);
        assert!(best > 3.0 * 5.0, "{}: effect RMS {best} N is not several times the 5 N noise", case.name);
        let _ = std::fs::remove_dir_all(std::path::Path::new(&camp.files[0]).parent().unwrap());
    }
}

/// Writes every campaign's files for a developer to inspect or to run the CLI on
/// (`cargo test --test second_generator write_campaigns -- --ignored`): target/rig2/NAME/*.csv.
#[test]
#[ignore]
fn write_campaigns_for_inspection() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/rig2");
    for case in cases() {
        let camp = rig::write_campaign(case.name, &case.laws, &rig::short_protocol());
        let dir = root.join(case.name);
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("target/rig2");
        for f in &camp.files {
            let p = std::path::Path::new(f);
            std::fs::copy(p, dir.join(p.file_name().unwrap())).expect("copy campaign file");
        }
        let _ = std::fs::remove_dir_all(std::path::Path::new(&camp.files[0]).parent().unwrap());
        println!("{}: {} files in {}", case.name, camp.files.len(), dir.display());
    }
}

/// Issue 9's property on randomised campaigns: laws drawn at random (each hidden effect present
/// or not, with a random size; random sensor noise; a random subset of the protocol), made by
/// the second generator, diagnosed by the CLI. Whenever the status is adequate, the NRMSE is at
/// most LEVEL_FACTOR × the noise floor; and a campaign with a hidden effect of more than twice the noise
/// in force is never called adequate with the paper's model.
#[test]
fn adequacy_property_on_randomised_campaigns() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(2026_12_18);
    let protocol = rig::short_protocol();
    let mut fails = Vec::new();
    let mut lines = Vec::new();
    for k in 0..6 {
        let mut l = Laws::paper();
        l.seed = 100 + k;
        l.force_noise = rng.random_range(2.0..10.0);
        let mut hidden = Vec::new();
        // Two of the six draw no hidden effect at all (random noise and protocol only).
        let p = if k % 3 == 0 { 0.0 } else { 0.5 };
        if rng.random_bool(p) {
            let fs = rng.random_range(450.0..700.0);
            l.breakaway = Some((fs, rng.random_range(0.005..0.02)));
            hidden.push(format!("breakaway {fs:.0} N"));
        }
        if rng.random_bool(p) {
            let k1 = rng.random_range(1e4..5e4);
            l.gas = Some((k1, 0.0));
            hidden.push(format!("gas spring {k1:.0} N/m"));
        }
        if rng.random_bool(p) {
            let a = rng.random_range(3.0..30.0);
            l.hum = Some((a, 50.0));
            hidden.push(format!("hum {a:.1} N"));
        }
        if rng.random_bool(0.6 * p) {
            let tau = rng.random_range(1e-4..5e-4);
            l.lowpass = Some(tau);
            hidden.push(format!("low-pass {tau:.1e} s"));
        }
        let tests: Vec<rig::SineTest> = protocol.iter().filter(|_| rng.random_bool(0.7)).cloned().collect();
        let tests = if tests.len() < 3 { protocol[..4].to_vec() } else { tests };
        let name = format!("random{k}");
        let camp = rig::write_campaign(&name, &l, &tests);
        match lab(&cmd("diagnose", &camp.files, &[])) {
            Err(e) => fails.push(format!("{name}: {e}")),
            Ok(d) => {
                adequacy_property(&name, "diagnose --effects paper", &d, &mut fails);
                let status = text(&d, "status").unwrap_or_default();
                // The hidden effects' size in force, against the noise: a big one must not pass.
                let big = l.breakaway.is_some_and(|(fs, _)| fs - 400.0 > 2.0 * l.force_noise)
                    || l.gas.is_some_and(|(k1, _)| k1 * 0.005 > 2.0 * l.force_noise)
                    || l.hum.is_some_and(|(a, _)| a > 2.0 * l.force_noise);
                if big && status == "adequate" {
                    fails.push(format!("{name}: hidden {} (noise {:.1} N) called adequate", hidden.join(", "), l.force_noise));
                }
                lines.push(format!(
                    "{name}: {} tests, noise {:.1} N, hidden [{}]: {status}, nrmse {:.5}, floor {:.5}",
                    tests.len(),
                    l.force_noise,
                    hidden.join(", "),
                    num(&d, "nrmse").unwrap_or(f64::NAN),
                    num(&d, "noise_floor").unwrap_or(f64::NAN)
                ));
            }
        }
        let _ = std::fs::remove_dir_all(std::path::Path::new(&camp.files[0]).parent().unwrap());
    }
    println!("{}", lines.join("\n"));
    assert!(fails.is_empty(), "{}", fails.join("\n"));
}
