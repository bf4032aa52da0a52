//! Property and fuzz tests of the two doors hostile input comes through: the scenario URL
//! decoder and the measurement CSV reader. Seeded, so a failure reproduces; the inputs that
//! once broke something are kept in `CORPUS` below.
use inerter_lab::identify::parse_measurement;
use inerter_lab::scenario::{Scenario, Section};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Fragments worth keeping: each once exercised a distinct path (integer fields, percent
/// escapes cut short, multi-byte text after '%', deep paths, enormous numbers).
const CORPUS: &[&str] = &[
    "#v=1&optimize.pop=2.5",
    "#v=1&geometry.r3=%",
    "#v=1&geometry.r3=%4",
    "#v=1&bench.effects=%E2%82%AC%",
    "#v=1&section=%C3%A9",
    "#v=1&car.vehicle.kt=-1",
    "#v=1&car.seed=18446744073709551616",
    "#v=1&geometry.r3.deeper=1",
    "#v=1&measure.files=a.csv,b.csv",
    "#v=1&car.tracks=<svg/onload=alert(1)>",
    "#=&=&&v&v=&v=99999999999999999999",
    "#v=1&geometry.mu=1e308&geometry.rho=1e308",
];

fn check_decoder(frag: &str) {
    let (s, notices) = Scenario::from_fragment(frag);
    // Whatever came in, what comes out is a valid scenario that survives its own round trip.
    assert!(s.validate().is_ok(), "{frag:?} decoded to an invalid scenario");
    let (back, n2) = Scenario::from_fragment(&s.to_fragment());
    assert!(n2.is_empty(), "{frag:?}: re-encoding gave notices {n2:?}");
    assert_eq!(back, s, "{frag:?}");
    for n in notices {
        assert!(n.message.len() < 2000, "notice too long");
    }
}

#[test]
fn corpus_fragments_are_inert() {
    for f in CORPUS {
        check_decoder(f);
    }
}

#[test]
fn random_fragments_never_break_the_decoder() {
    let mut rng = StdRng::seed_from_u64(2026);
    let keys = [
        "v",
        "section",
        "geometry.r1",
        "geometry.r3",
        "geometry.turns",
        "bench.test",
        "bench.freq",
        "bench.as_printed",
        "bench.effects",
        "measure.sample",
        "measure.files",
        "car.k1",
        "car.seed",
        "car.tracks",
        "car.vehicle.ix",
        "optimize.pop",
        "optimize.algo",
        "x.y",
    ];
    let pieces = ["%", "%2", "%41", "&", "=", "<", ">", "\"", "'", "1e400", "-0", "NaN", "inf", "0.004", "paper", "é", "💥", ",", ".", " "];
    let mut tried = 0;
    for _ in 0..3000 {
        let mut f = String::from("#");
        for _ in 0..rng.random_range(0..6) {
            f.push_str(keys[rng.random_range(0..keys.len())]);
            f.push('=');
            for _ in 0..rng.random_range(0..4) {
                f.push_str(pieces[rng.random_range(0..pieces.len())]);
            }
            f.push('&');
        }
        check_decoder(&f);
        tried += 1;
    }
    // Raw random bytes (lossy UTF-8) as well.
    for _ in 0..2000 {
        let n = rng.random_range(0..80);
        let bytes: Vec<u8> = (0..n).map(|_| rng.random::<u8>()).collect();
        check_decoder(&String::from_utf8_lossy(&bytes));
        tried += 1;
    }
    assert_eq!(tried, 5000);
}

#[test]
fn random_scenarios_survive_the_url_round_trip() {
    let mut rng = StdRng::seed_from_u64(7);
    let tests = ["sine-0.1hz", "sine-12hz", "triangle-0.1hz", "custom"];
    let effects = ["paper", "inertance,viscous", "paper,turbulent", "inertance"];
    let sections = [Section::Designer, Section::Bench, Section::Measure, Section::Car, Section::Optimize];
    let mut kept = 0;
    for _ in 0..500 {
        let mut s = Scenario::default();
        s.section = sections[rng.random_range(0..sections.len())];
        s.geometry.r3 = rng.random_range(0.001..0.0055);
        s.geometry.r4 = rng.random_range(0.05..0.2);
        s.geometry.turns = rng.random_range(1.0..40.0);
        s.geometry.mu = rng.random_range(0.001..0.5);
        s.bench.test = tests[rng.random_range(0..tests.len())].into();
        s.bench.freq = rng.random_range(0.05..20.0);
        s.bench.amp = rng.random_range(0.001..0.05);
        s.bench.effects = effects[rng.random_range(0..effects.len())].into();
        s.bench.as_printed = rng.random::<bool>();
        s.car.k1 = rng.random_range(10e3..30e3);
        s.car.c = rng.random_range(100.0..3000.0);
        s.car.seed = rng.random_range(0..1_000_000);
        s.car.gain = rng.random_range(0.05..2.0);
        s.optimize.pop = rng.random_range(4..200);
        s.optimize.algo = inerter_lab::optimize::Algo::ALL[rng.random_range(0..3)];
        s.measure.files = (0..rng.random_range(0..3)).map(|i| format!("test {i}, 50% & co.csv")).collect();
        if s.validate().is_err() {
            continue; // e.g. a channel wider than its pitch: not a scenario a user can make
        }
        let (back, notices) = Scenario::from_fragment(&s.to_fragment());
        assert!(notices.is_empty(), "{notices:?}");
        assert_eq!(back, s);
        kept += 1;
    }
    assert!(kept > 300, "only {kept} valid random scenarios");
}

/// Mutates `good` `n` times (byte removal, junk insertion, random bytes): every mutant is read
/// with finite, increasing values or refused with an error naming the file.
fn fuzz_csv(good: &str, seed: u64, n: usize) {
    assert!(parse_measurement("good.csv", good).is_ok());
    let mut rng = StdRng::seed_from_u64(seed);
    let junk = [
        "", ",", "\n", "\"", "nan", "inf", "-", "1e999", "x", "\r\n", ";", "#", "0x10", "٣", "\u{feff}", "\t", "(mm)", "[kN]", " (s)",
        ",5", "1.5", "Load", "_kN",
    ];
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..n {
        let mut bytes = good.as_bytes().to_vec();
        for _ in 0..rng.random_range(1..6) {
            let at = rng.random_range(0..bytes.len());
            match rng.random_range(0..3) {
                0 => {
                    bytes.remove(at);
                }
                1 => {
                    let j = junk[rng.random_range(0..junk.len())].as_bytes();
                    bytes.splice(at..at, j.iter().copied());
                }
                _ => bytes[at] = rng.random::<u8>(),
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        match parse_measurement("fuzz.csv", &text) {
            Ok(m) => {
                assert!(m.t.iter().chain(&m.x).chain(&m.force).all(|v| v.is_finite()), "non-finite value accepted");
                assert!(m.t.windows(2).all(|w| w[1] > w[0]), "time not increasing accepted");
                assert_eq!(m.columns.len(), 3, "every file read says what its three columns were");
                ok += 1;
            }
            Err(e) => {
                assert!(e.input.starts_with("fuzz.csv"), "error must name the file: {e}");
                refused += 1;
            }
        }
    }
    assert!(ok > 0 && refused > 0, "ok {ok}, refused {refused}");
}

/// 400 samples of a synthetic 1 Hz record (x = 10 mm·sin 6t, F = 400 N·cos 6t).
fn synthetic_rows(row: impl Fn(f64, f64, f64) -> String) -> String {
    (0..400)
        .map(|i| {
            let t = i as f64 * 1e-3;
            row(t, 0.01 * (6.0 * t).sin(), 400.0 * (6.0 * t).cos())
        })
        .collect()
}

#[test]
fn mutated_csv_files_are_refused_or_read_never_panic() {
    let good = format!("# synthetic\ntime_s,displacement_m,force_N\n{}", synthetic_rows(|t, x, f| format!("{t},{x},{f}\n")));
    fuzz_csv(&good, 99, 1500);
}

/// The rig layouts: `;` with decimal commas and a units row; quoted INSTRON-style headers in kN.
#[test]
fn mutated_rig_layouts_are_refused_or_read_never_panic() {
    let europe = format!(
        "# synthetic\nTime;Position;Load\n[s];[mm];[kN]\n{}",
        synthetic_rows(|t, x, f| format!("{};{};{}\n", t, x * 1e3, f / 1e3).replace('.', ","))
    );
    fuzz_csv(&europe, 5, 500);
    let instron = format!(
        "\"Time (s)\",\"Position (mm)\",\"Load (kN)\"\n{}",
        synthetic_rows(|t, x, f| format!("\"{t}\",\"{}\",\"{}\"\n", x * 1e3, f / 1e3))
    );
    fuzz_csv(&instron, 6, 500);
}

/// Custom-effect definitions (SPEC "Custom effects") are the third door: random expressions
/// from the grammar, then mutated (cut, doubled, nested, characters swapped in). Each is
/// accepted or refused with a position and a reason, never a panic or a hang; an accepted one
/// evaluates to a finite force or is refused by `check_model` before any fit (no NaN gets in).
#[test]
fn random_custom_effects_are_read_or_refused_never_break() {
    use inerter_lab::effects::{custom, Model};
    use inerter_lab::identify::{check_model, Campaign, Measurement};
    let mut rng = StdRng::seed_from_u64(77);
    let atoms = ["x", "v", "a", "t", "f", "k", "k3", "vs", "0", "1e7", "1e308", "1e-300", "2.5", "-1"];
    let funcs = ["abs", "sign", "tanh", "exp", "ln", "sqrt", "sin", "cos", "min", "max", "foo"];
    let ops = ["+", "-", "*", "/", "^"];
    fn gen(rng: &mut StdRng, depth: usize, atoms: &[&str], funcs: &[&str], ops: &[&str]) -> String {
        let pick = |rng: &mut StdRng, v: &[&str]| v[rng.random_range(0..v.len())].to_string();
        if depth == 0 || rng.random_range(0..3) == 0 {
            return pick(rng, atoms);
        }
        match rng.random_range(0..3) {
            0 => format!("{}{}{}", gen(rng, depth - 1, atoms, funcs, ops), pick(rng, ops), gen(rng, depth - 1, atoms, funcs, ops)),
            1 => {
                let f = pick(rng, funcs);
                if f == "min" || f == "max" {
                    format!("{f}({},{})", gen(rng, depth - 1, atoms, funcs, ops), gen(rng, depth - 1, atoms, funcs, ops))
                } else {
                    format!("{f}({})", gen(rng, depth - 1, atoms, funcs, ops))
                }
            }
            _ => format!("({})", gen(rng, depth - 1, atoms, funcs, ops)),
        }
    }
    // A tiny campaign to evaluate accepted effects on.
    let t: Vec<f64> = (0..400).map(|i| i as f64 / 200.0).collect();
    let x: Vec<f64> = t.iter().map(|t| 0.01 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()).collect();
    let f: Vec<f64> = x.iter().map(|x| 1e5 * x).collect();
    let campaign = Campaign::new(vec![Measurement::from_arrays("fuzz.csv", t, x, f).unwrap()]);
    let (mut accepted, mut refused) = (0, 0);
    let started = std::time::Instant::now();
    for i in 0..1500 {
        let mut body = gen(&mut rng, 5, &atoms, &funcs, &ops);
        match i % 6 {
            0 => body = format!("{}{}{}", "(".repeat(rng.random_range(0..40)), body, ")".repeat(rng.random_range(0..40))),
            1 => body = body.repeat(rng.random_range(1..60)),
            2 if !body.is_empty() => {
                let cut = rng.random_range(0..body.len());
                body.truncate(cut);
            }
            3 => body.insert(rng.random_range(0..=body.len()), ['#', '{', 'é', '~', ',', '=', '\0'][rng.random_range(0..7)]),
            _ => {}
        }
        let text = format!("fz{i}={body}");
        match custom::define(&text) {
            Ok(e) => {
                accepted += 1;
                let m = Model::parse_with(&format!("paper,fz{i}"), &[text.clone()]).expect("defined effect is usable");
                assert!(m.contains(inerter_lab::effects::Effect::info(e).id));
                if check_model(&campaign, &m).is_ok() {
                    let r = inerter_lab::identify::fit(&campaign, &m, None);
                    assert!(r.nrmse.is_finite(), "{text}: accepted, checked, but the fit is not finite");
                }
            }
            Err(e) => {
                refused += 1;
                assert!(e.input.contains("position") && !e.reason.is_empty(), "{text}: {e}");
            }
        }
    }
    println!("custom effects: {accepted} accepted, {refused} refused in {:.1} s", started.elapsed().as_secs_f64());
    assert!(accepted > 100 && refused > 100, "the generator should exercise both doors: {accepted} / {refused}");
}
