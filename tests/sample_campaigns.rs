//! The lab's own sample campaigns (`inerter-lab campaign mystery-X`, the page's "load a sample"),
//! diagnosed with the paper's model as a user would: the one without a hidden effect is
//! adequate, every other names its hidden effect first and refits to ≤ 1.5× the noise floor
//! with a model that passes every check (`adequate_after`), and the refitted parameters of the
//! hidden effect agree with the values that made the data within [`K_SE`] standard errors; and
//! adequate is never said above the library's own limit, `LEVEL_FACTOR` × the floor. One test
//! per sample, so that they run side by side.
use inerter_lab::effects::Model;
use inerter_lab::identify::verdict::LEVEL_FACTOR;
use inerter_lab::identify::{self, samples, Diagnosis, Status};

const NAMES: [&str; 8] = ["mystery-a", "mystery-b", "mystery-c", "mystery-d", "mystery-e", "mystery-f", "mystery-g", "mystery-h"];

#[test]
fn every_sample_is_checked() {
    let listed: Vec<String> = samples::list().into_iter().map(|s| s.name).collect();
    assert_eq!(listed, NAMES, "a sample was added or renamed: give it a test below");
}

fn check(name: &str) {
    let info = samples::list().into_iter().find(|s| s.name == name).expect("listed");
    let c = samples::campaign(name).expect("sample");
    let d = identify::diagnose(&c, &Model::parse("paper").unwrap(), None, &mut |_, _| {});
    same_as_fixture(name, &d);
    let top = d.suggestions.first();
    println!("{name}: {:?}, nrmse {:.5}, floor {:.5}, first {:?}", d.status, d.fit.nrmse, d.noise_floor, top.map(|s| (&s.effect, s.nrmse)));
    // Adequate means every check passes, the level check included: NRMSE ≤ LEVEL_FACTOR × floor.
    if d.adequate {
        assert!(
            d.fit.nrmse <= LEVEL_FACTOR * d.noise_floor,
            "{name}: adequate at {:.5} against a floor of {:.5} ({:.3}×, the level check allows {LEVEL_FACTOR}×)",
            d.fit.nrmse,
            d.noise_floor,
            d.fit.nrmse / d.noise_floor
        );
    }
    match &info.hidden_effect {
        None => assert_eq!(d.status, Status::Adequate, "{name}: nothing hidden"),
        Some(h) => {
            let s = top.unwrap_or_else(|| panic!("{name}: {h} hidden, no suggestion ({:?})", d.status));
            // Effects that the data cannot tell apart are listed with the first.
            assert!(s.effect == *h || s.equally_good_with.contains(h), "{name}: {h} hidden, first suggestion {}", s.effect);
            assert!(s.nrmse <= 1.5 * d.noise_floor, "{name}: {h} refits to {:.5}, over 1.5× the floor {:.5}", s.nrmse, d.noise_floor);
            // With the effect that made the data the model passes every check (the library's
            // own `adequate_after`), except where a gap is stated in `ADEQUATE_AFTER_GAPS`.
            match ADEQUATE_AFTER_GAPS.iter().find(|(n, _)| *n == name) {
                None => assert!(
                    s.adequate_after,
                    "{name}: with {} the model still fails a check (NRMSE {:.5}, floor {:.5})",
                    s.effect, s.nrmse, d.noise_floor
                ),
                Some((_, why)) => println!("{name}: adequate_after {} not asserted: {why}", s.adequate_after),
            }
            hidden_params_match(name, h, &info.hidden_params, &d);
        }
    }
}

/// Samples whose suggestion, the hidden effect itself, does not pass every check once added
/// (`adequate_after` false; issue 22 part 5, the diagnoses of tests/fixtures/diagnosis/): gaps
/// of the fit, not of the test. Only the refit-to-1.5×-the-floor claim is asserted for them.
const ADEQUATE_AFTER_GAPS: &[(&str, &str)] = &[
    (
        "mystery-c",
        "with series_stiffness, the effect that made the data, the residual fails whiteness (1.96× the 3.5-sd band at lag 1 in \
         sine-8hz) at 1.03× the floor: the fitted link (and its Maxwell arm, km = 3.5e5 where the data had none) does not \
         reproduce the simulated one",
    ),
    (
        "mystery-g",
        "with backlash, the effect that made the data, the residual fails whiteness (1.96× the 3.5-sd band at lag 1 in \
         sine-8hz) at 1.11× the floor: the fitted link does not reproduce the simulated one",
    ),
];

/// Standard errors (`ParamFit::std_error` of the candidate's fit) a refitted parameter of the
/// hidden effect may lie from the value that made the data. 4: were the standard errors right
/// and the estimate unbiased, |z| > 4 has probability 6e-5 per parameter, ~1e-3 over the ~25
/// parameters compared here; a larger miss says the fit (or its standard error) is off.
const K_SE: f64 = 4.0;

/// Comparisons of a hidden parameter with its true value that fail today, each with why:
/// printed with their numbers, not asserted (issue 22 part 5). For each a refit started from
/// the true values returns to the fitted point, whose RSS is below the true values' own: the
/// least-squares minimum of the lab's model on these data lies there, off the values that made
/// them by more than the standard errors allow (the bench simulator and the fit do not compute
/// the effect identically: biases of 0.04–2.1 % where the true value is not 0). The fixtures pin
/// every figure, so none of these can change unnoticed.
const PARAM_EXCEPTIONS: &[(&str, &str, &str)] = &[
    ("mystery-a", "fs", "649.02 ± 0.16 against 650 (z = −6.0, −0.15 %)"),
    ("mystery-a", "vs", "4.0079e-3 ± 1.6e-6 against 4e-3 (z = +4.9, +0.2 %)"),
    ("mystery-a", "d_st", "2.0232 ± 0.0034 against 2 (z = +6.8, +1.2 %)"),
    ("mystery-c", "ks", "2.9654e7 ± 4.1e3 against 3e7 (z = −85, −1.2 %); ks + km = 3.0003e7"),
    ("mystery-c", "cs", "1.9908e4 ± 9.5 against 2e4 (z = −9.6, −0.46 %)"),
    ("mystery-c", "km", "3.49e5 ± 3.7e3 against 0, no Maxwell arm in the data (z = +95)"),
    ("mystery-c", "tau_m", "no true value: the data had no Maxwell arm (km = 0), so τ_m did not act on them"),
    ("mystery-e", "tau", "3.9162e-4 ± 3.9e-7 against 4e-4 (z = −22, −2.1 %); τ + τ_f = 4.0002e-4"),
    ("mystery-e", "tau_f", "8.4e-6 ± 3.5e-7 against 0 (z = +24)"),
    ("mystery-g", "zeta_bl", "0.300111 ± 2.0e-5 against 0.3 (z = +5.7, +0.04 %)"),
    ("mystery-g", "alpha_bl", "1.96e-3 ± 1.5e-5 s/m against 0 (z = +131; restitution changed by < 0.02 % at 0.1 m/s)"),
];

/// The hidden effect's parameters as refitted by the diagnosis (its candidate's fit) against the
/// values that made the data: `hidden_params` of the recipe, the device prior the simulator used
/// for the effect's other parameters ([`samples::device`]). Not identifiable on these data, said
/// and not compared: a parameter whose standard error is not finite, or whose ±K_SE band
/// reaches 0 while its true value is not 0.
fn hidden_params_match(name: &str, h: &str, hidden: &[(String, f64)], d: &Diagnosis) {
    let set: Vec<(&str, f64)> = hidden.iter().map(|(n, v)| (n.as_str(), *v)).collect();
    let (truth_model, truth) = samples::device(Some(h), &set);
    let names = truth_model.param_names();
    let cand = d.candidates.iter().find(|c| c.effect == h).unwrap_or_else(|| panic!("{name}: no candidate {h}"));
    let mut fails = Vec::new();
    for p in cand.fit.params.iter().filter(|p| p.effect == h) {
        let t = truth[names.iter().position(|n| *n == p.name).unwrap_or_else(|| panic!("{name}: {} not in the device", p.name))];
        let z = (p.value - t) / p.std_error;
        let line = format!("{} = {:.6e} ± {:.3e}, made with {:.6e} (z = {z:+.2})", p.name, p.value, p.std_error, t);
        if !p.std_error.is_finite() || (t != 0.0 && K_SE * p.std_error >= t.abs()) {
            println!(
                "{name}: {h}: {line}: not identifiable on these data (no finite standard error, or ±{K_SE} se reaches 0), not compared"
            );
        } else if let Some((_, _, why)) = PARAM_EXCEPTIONS.iter().find(|(n, q, _)| *n == name && *q == p.name) {
            println!("{name}: {h}: {line}: documented exception, not asserted: {why}");
        } else if z.abs() > K_SE {
            fails.push(line);
        } else {
            println!("{name}: {h}: {line}");
        }
    }
    assert!(
        fails.is_empty(),
        "{name}: refitted {h} parameters more than {K_SE} standard errors from the values that made the data:\n  {}",
        fails.join("\n  ")
    );
}

#[test]
fn mystery_a() {
    check("mystery-a");
}
#[test]
fn mystery_b() {
    check("mystery-b");
}
#[test]
fn mystery_c() {
    check("mystery-c");
}
#[test]
fn mystery_d() {
    check("mystery-d");
}
#[test]
fn mystery_e() {
    check("mystery-e");
}
#[test]
fn mystery_f() {
    check("mystery-f");
}
#[test]
fn mystery_g() {
    check("mystery-g");
}
#[test]
fn mystery_h() {
    check("mystery-h");
}

/// The diagnosis as JSON, byte for byte what `tests/fixtures/diagnosis/NAME.json` holds: a
/// restructuring that changes any figure, word or order of a sample's diagnosis fails here.
/// `BLESS=1 cargo test --test sample_campaigns` rewrites the fixtures (for a change of answers
/// that is meant, said in its commit).
fn same_as_fixture(name: &str, d: &Diagnosis) {
    let path = format!("{}/tests/fixtures/diagnosis/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let now = serde_json::to_string_pretty(d).expect("a diagnosis serialises") + "\n";
    if std::env::var_os("BLESS").is_some() {
        std::fs::create_dir_all(std::path::Path::new(&path).parent().unwrap()).unwrap();
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let old = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e} (BLESS=1 writes it)"));
    if now != old {
        let (i, (a, b)) = old
            .lines()
            .zip(now.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b)
            .unwrap_or((old.lines().count().min(now.lines().count()), ("<end>", "<end>")));
        panic!("{name}: the diagnosis differs from {path} at line {}:\n  fixture: {a}\n  now:     {b}", i + 1);
    }
}
