//! The level check of `verdict::checks` ("level": NRMSE ≤ `LEVEL_FACTOR` × the noise floor)
//! against a counter-case built for it: a clean campaign (the paper's device on the bench
//! simulator, sines only) that the paper's model fits at the floor, then the same campaign with
//! an excess error added to the measured force so that the model's NRMSE is 1.3× (must fail the
//! level check and not be adequate) or 1.1× (must pass the level check) the noise floor.
//!
//! The excess is white noise locked to the motion: one period of Gaussian samples per test,
//! repeated every period. Within a period it is as structureless as the sensor noise (white,
//! independent of x, ẋ, ẍ), so no other check has anything to see; but it repeats from cycle
//! to cycle, as whatever a model misses does, so the floor by cycles (the residual minus itself
//! k periods later) does not count it as noise (module doc of `identify::verdict`); the
//! high-pass estimate does, so on the changed data the floor is the one by cycles. The excess's
//! size per test comes from the clean diagnosis's floor by cycles (`NoiseFloor::cycles` and
//! each test's `sigma_cycles`). The whole diagnosis runs again on the changed campaign: fit,
//! floor, checks and status are the library's, nothing is re-implemented here.
use inerter_lab::bench::{BenchTest, Wave};
use inerter_lab::effects::Model;
use inerter_lab::identify::verdict::{Check, LEVEL_FACTOR};
use inerter_lab::identify::{self, samples, Campaign, Diagnosis, Status};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const RATE: f64 = 1000.0;
/// (Hz, amplitude m, duration s): periods of whole samples at RATE (so the cycle differences
/// compare samples, no interpolation) and at least 3 periods per test.
const TESTS: [(f64, f64, f64); 6] =
    [(0.5, 0.02, 6.0), (2.0, 0.01, 2.0), (4.0, 0.01, 1.0), (5.0, 0.01, 1.0), (8.0, 0.005, 1.0), (10.0, 0.005, 0.5)];

fn clean() -> Campaign {
    let tests: Vec<(String, BenchTest)> = TESTS
        .iter()
        .map(|&(freq, amp, duration)| (format!("sine-{freq}hz"), BenchTest { wave: Wave::Sine, freq, amp, duration, rate: RATE }))
        .collect();
    let sim = samples::simulate_campaign(&tests, None, &[], (samples::FORCE_NOISE, samples::DISPLACEMENT_NOISE), 31);
    Campaign::new(sim.into_iter().map(|(_, m, _)| m).collect())
}

fn diagnose(c: &Campaign) -> Diagnosis {
    identify::diagnose(c, &Model::parse("paper").unwrap(), None, &mut |_, _| {})
}

fn level(d: &Diagnosis) -> &Check {
    d.checks.iter().find(|c| c.name == "level").expect("verdict::checks states a level check")
}

fn ratio(d: &Diagnosis) -> f64 {
    d.fit.nrmse / d.noise_floor
}

/// `c` with a motion-locked white excess added to each test's force, sized from the floor by
/// cycles of `d` (the diagnosis of `c`), the floor the changed data will show, so that the
/// paper model's NRMSE becomes `target` × that floor: the excess variance of test i is
/// (target² − r0²)·σ_i², r0 = NRMSE of `d` / its floor by cycles (the clean fit's own small
/// excess kept), σ_i the cycle-to-cycle σ of test i.
fn with_excess(c: &Campaign, d: &Diagnosis, target: f64, seed: u64) -> Campaign {
    let r0 = d.fit.nrmse / d.fit.noise.cycles;
    assert!(target > r0, "the clean fit is already at {r0:.3}× the floor by cycles");
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let mut out = c.clone();
    for (m, tn) in out.tests.iter_mut().zip(&d.fit.noise.tests) {
        assert_eq!(m.file, tn.file);
        let &(freq, _, _) = TESTS.iter().find(|t| m.file == format!("sine-{}hz.csv", t.0)).expect("a test of TESTS");
        let period = (RATE / freq).round() as usize;
        assert_eq!(period as f64, RATE / freq, "{}: period of whole samples", m.file);
        // One period of white noise, mean 0 and RMS exactly 1, then scaled.
        let mut w: Vec<f64> = (0..period).map(|_| normal.sample(&mut rng)).collect();
        let mean = w.iter().sum::<f64>() / period as f64;
        w.iter_mut().for_each(|v| *v -= mean);
        let rms = (w.iter().map(|v| v * v).sum::<f64>() / period as f64).sqrt();
        let sigma = tn.sigma_cycles.unwrap_or_else(|| panic!("{}: fewer than two cycles", m.file));
        let size = (target * target - r0 * r0).sqrt() * sigma;
        for (i, f) in m.force.iter_mut().enumerate() {
            *f += size * w[i % period] / rms;
        }
    }
    out
}

fn show(what: &str, d: &Diagnosis) {
    println!("{what}: {:?}, NRMSE {:.5}, floor {:.5} ({:.3}×; {})", d.status, d.fit.nrmse, d.noise_floor, ratio(d), d.fit.noise.note);
    for t in &d.fit.noise.tests {
        println!(
            "   {:<14} cycles {:?} highpass {:.4} periods {} offset {:.2e}",
            t.file, t.sigma_cycles, t.sigma_highpass, t.periods, t.offset
        );
    }
    for c in &d.checks {
        println!("   {:<18} {:>8.4} (limit {}) {}", c.name, c.statistic, c.limit, if c.pass { "pass" } else { "FAIL" });
    }
}

#[test]
fn level_check_fails_at_1_3_floors_and_passes_at_1_1() {
    let c = clean();
    let d0 = diagnose(&c);
    show("clean", &d0);
    // The counter-case starts from a model that passes: only the injected excess changes it.
    assert!(
        level(&d0).pass && d0.status == Status::Adequate,
        "the clean campaign is not adequate: {:?}, {:.3}× the floor",
        d0.status,
        ratio(&d0)
    );

    // (NRMSE / floor, seed, whether the level check passes): fixed here, not read from
    // LEVEL_FACTOR, so that a looser limit fails this test.
    for (target, seed, passes) in [(1.3, 1, false), (1.1, 2, true)] {
        let d = diagnose(&with_excess(&c, &d0, target, seed));
        show(&format!("excess for {target}×"), &d);
        let lv = level(&d);
        // The counter-case is what it says: NRMSE at the target against the floor the
        // diagnosis estimates itself (the floor by cycles does not see the motion-locked excess).
        assert!(
            (ratio(&d) - target).abs() <= 0.02,
            "{target}×: the diagnosis finds NRMSE {:.5} = {:.3}× its floor {:.5}",
            d.fit.nrmse,
            ratio(&d),
            d.noise_floor
        );
        assert!(
            (d.noise_floor / d0.fit.noise.cycles - 1.0).abs() <= 0.01,
            "{target}×: the floor {:.5} is not the clean floor by cycles {:.5}",
            d.noise_floor,
            d0.fit.noise.cycles
        );
        assert!(
            (lv.statistic - ratio(&d)).abs() <= 1e-9 && lv.limit == LEVEL_FACTOR,
            "the level check states {} against {}",
            lv.statistic,
            lv.limit
        );
        // Structureless: every other check passes, so the level check alone decides.
        let others: Vec<&Check> = d.checks.iter().filter(|c| c.name != "level" && !c.pass).collect();
        assert!(
            others.is_empty(),
            "{target}×: the excess was meant structureless, yet {:?} fail",
            others.iter().map(|c| (&c.name, c.statistic)).collect::<Vec<_>>()
        );
        if !passes {
            assert!(!lv.pass, "{target}×: the level check passes at {:.3}× the floor: {}", lv.statistic, lv.what);
            assert!(d.status != Status::Adequate && !d.adequate, "{target}×: status {:?} at {:.3}× the floor", d.status, ratio(&d));
        } else {
            assert!(lv.pass, "{target}×: the level check fails at {:.3}× the floor: {}", lv.statistic, lv.what);
            assert!(d.status == Status::Adequate, "{target}×: every check passes, yet status {:?}", d.status);
        }
    }
}
