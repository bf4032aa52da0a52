//! Identification on the lab's own synthetic campaigns: every effect of the library, hidden in
//! a campaign, is diagnosed on top (status `missing_effect`) and adding it brings the NRMSE to
//! the noise floor; a clean campaign is judged adequate; the inertance estimate stays unbiased
//! with displacement noise. (Campaigns from an independent simulator: tests/second_generator.rs.)
//! Short campaigns (paper protocol, half the durations, 500 Hz) keep the suite fast.
use inerter_lab::effects::{Model, PAPER};
use inerter_lab::identify::verdict::LEVEL_FACTOR;
use inerter_lab::identify::{self, samples, Campaign, Diagnosis};

const RATE: f64 = 500.0;
const SCALE: f64 = 0.5;
const NOISE: (f64, f64) = (5.0, 1e-6);

fn short(hidden: Option<&str>, set: &[(&str, f64)], seed: u64) -> Campaign {
    samples::custom(hidden, set, RATE, SCALE, NOISE, seed)
}

fn diagnose(c: &Campaign, model: &Model) -> Diagnosis {
    identify::diagnose(c, model, None, &mut |f, _| assert!((0.0..=1.0).contains(&f)))
}

/// `id` is the top suggestion, or presented as equally good as the top one.
fn on_top(d: &Diagnosis, id: &str) -> bool {
    d.suggestions.first().is_some_and(|s| s.effect == id || s.equally_good_with.iter().any(|e| e == id))
}

fn check_hidden(id: &str, set: &[(&str, f64)], seed: u64, near_floor: f64) {
    check_hidden_on(id, set, seed, near_floor, |_| true);
}

/// As `check_hidden`, the floor bound asked on the tests `counted` picks (residual energy of
/// those tests against their noise).
fn check_hidden_on(id: &str, set: &[(&str, f64)], seed: u64, near_floor: f64, counted: impl Fn(&str) -> bool) {
    let c = short(Some(id), set, seed);
    let model = Model::parse("paper").unwrap();
    let d = diagnose(&c, &model);
    let ranked: Vec<(&str, f64, f64, f64, f64, bool)> =
        d.candidates.iter().map(|c| (c.effect.as_str(), c.nrmse, c.heldout_nrmse, c.delta_bic, c.explained_excess, c.earns)).collect();
    println!("{id}: {:?} base NRMSE {:.5} held out {:.5}; {ranked:?}", d.status, d.fit.nrmse, d.fit.heldout_nrmse);
    assert!(!d.adequate, "{id}: judged adequate ({ranked:?})");
    assert!(on_top(&d, id), "{id}: not on top: {ranked:?}");
    let cand = d.candidates.iter().find(|c| c.effect == id).unwrap();
    assert!(!cand.evidence.is_empty());
    let refit = identify::fit(&c, &model.with(id), None);
    let ps: Vec<String> = refit.params.iter().map(|p| format!("{}={:.4e}", p.name, p.value)).collect();
    println!("{id}: NRMSE {:.5} -> {:.5} (floor {:.5}) {}", d.fit.nrmse, refit.nrmse, d.noise_floor, ps.join(" "));
    for t in &refit.tests {
        println!("   {} {:.1} N vs floor {:.1}", t.file, t.rms_residual, t.noise_floor);
    }
    let picked: Vec<_> = refit.tests.iter().filter(|t| counted(&t.file)).collect();
    let ratio = (picked.iter().map(|t| t.samples as f64 * t.rms_residual.powi(2)).sum::<f64>()
        / picked.iter().map(|t| t.samples as f64 * t.noise_floor.powi(2)).sum::<f64>())
    .sqrt();
    println!("{id}: residual / noise on the counted tests {ratio:.3}");
    assert!(ratio <= near_floor, "{id}: {:.5} -> {:.5}, floor {:.5}; counted tests at {ratio:.3}× their noise", d.fit.nrmse, refit.nrmse, d.noise_floor);
}

#[test]
fn hidden_stribeck_is_found() {
    check_hidden("stribeck", &[("fs", 650.0), ("vs", 0.004)], 1, 1.3);
}

#[test]
fn hidden_turbulent_is_found() {
    check_hidden("turbulent", &[("re_c", 2000.0), ("k_tu", 0.6)], 2, 1.3);
}

#[test]
fn hidden_dean_is_found() {
    check_hidden("dean", &[("k_de", 0.5)], 3, 1.3);
}

#[test]
fn hidden_delay_is_found() {
    check_hidden("delay", &[("tau", 8e-4)], 4, 1.3);
}

#[test]
fn hidden_thermal_is_suggested_first_and_refits_within_1_3_noise() {
    check_hidden("thermal", &[("beta", 0.3), ("tau_th", 300.0)], 5, 1.3);
}

/// Seals reversing over 2 mm/s (20× the lab's fixed width): shows only around the reversals.
#[test]
fn hidden_friction_transition_is_found() {
    check_hidden("friction_transition", &[("v_tr", 2e-3)], 8, 1.3);
}

// Effects simulated through the connection, both bench and fit running the link in over whole
// periods first (a rig records a running test).
#[test]
fn hidden_series_stiffness_is_found() {
    check_hidden("series_stiffness", &[("ks", 3e7), ("cs", 2e4)], 6, 1.3);
}

#[test]
fn hidden_backlash_is_found() {
    // The triangle test is not counted: at its corner blends (2 % of the period) the
    // Savitzky–Golay window (0.2 s at 500 Hz) rounds the actuator's reversal, so the gap is
    // crossed at slightly the wrong time (11 N RMS against 5 N of noise, measured 2026-12-15).
    check_hidden_on("backlash", &[("delta", 3e-4), ("k_bl", 1e8)], 7, 1.3, |f| f.starts_with("sine"));
}

#[test]
fn each_term_of_eq14_left_out_is_found_again() {
    let c = short(None, &[], 8);
    for id in ["inertance", "viscous", "quadratic", "coulomb"] {
        let ids: Vec<&str> = PAPER.iter().copied().filter(|e| *e != id).collect();
        let model = Model::from_ids(&ids);
        let d = diagnose(&c, &model);
        assert!(on_top(&d, id), "{id}: {:?}", d.candidates.iter().map(|c| (&c.effect, c.nrmse)).collect::<Vec<_>>());
        let refit = identify::fit(&c, &model.with(id), None);
        println!("{id}: NRMSE {:.5} -> {:.5} (floor {:.5})", d.fit.nrmse, refit.nrmse, d.noise_floor);
        assert!(refit.nrmse <= 1.3 * d.noise_floor, "{id}: {} vs floor {}", refit.nrmse, d.noise_floor);
    }
}

#[test]
fn clean_campaign_is_adequate() {
    for seed in [9, 10] {
        let c = short(None, &[], seed);
        let d = diagnose(&c, &Model::parse("paper").unwrap());
        assert!(d.adequate, "seed {seed}: {:?}", d.suggestions.iter().map(|s| (&s.effect, s.nrmse, s.delta_bic)).collect::<Vec<_>>());
        assert!(d.suggestions.is_empty() && d.verdict.contains("adequate"));
        // Adequate holds the error to the level check's own limit.
        assert!(
            d.fit.nrmse <= LEVEL_FACTOR * d.noise_floor,
            "seed {seed}: adequate at {:.5}, {:.3}× the floor {:.5} (the level check allows {LEVEL_FACTOR}×)",
            d.fit.nrmse,
            d.fit.nrmse / d.noise_floor,
            d.noise_floor
        );
    }
}

#[test]
fn inertance_estimate_is_unbiased_with_displacement_noise() {
    // Sines only, 20 µm of displacement noise (20× the samples'), three seeds.
    let model = Model::parse("paper").unwrap();
    let b_true = model.prior(&model.channel().derived)[0];
    let mut errs = Vec::new();
    for seed in 0..3 {
        let tests: Vec<(String, inerter_lab::bench::BenchTest)> = inerter_lab::bench::paper_protocol()
            .into_iter()
            .filter(|p| p.test.freq >= 3.0)
            .map(|p| (p.name.to_string(), inerter_lab::bench::BenchTest { rate: RATE, ..p.test }))
            .collect();
        let sim = samples::simulate_campaign(&tests, None, &[], (5.0, 2e-5), 100 + seed);
        let c = Campaign::new(sim.into_iter().map(|(_, m, _)| m).collect());
        let r = identify::fit(&c, &model, None);
        let b = r.param("b").unwrap();
        let se = r.params[0].std_error;
        errs.push((b - b_true) / b_true);
        assert!(((b - b_true) / b_true).abs() < 5e-3 && se > 0.0, "b {b} vs {b_true} ± {se}");
    }
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    assert!(mean.abs() < 3e-3, "mean relative error of b {mean}");
}

#[test]
fn sample_campaigns_are_labelled_synthetic_and_reproducible() {
    let list = samples::list();
    assert!(list.len() >= 8 && list.iter().all(|s| s.synthetic && s.how_made.contains("SYNTHETIC")));
    assert_eq!(list.iter().filter(|s| s.hidden_effect.is_none()).count(), 1);
    let a = samples::files("mystery-a").unwrap();
    let b = samples::files("mystery-a").unwrap();
    assert_eq!(a, b);
    assert!(a[0].1.starts_with("# SYNTHETIC"));
    assert_eq!(a.len(), inerter_lab::bench::paper_protocol().len());
    assert!(samples::files("nope").is_none());
}

#[test]
fn diagnostics_are_decimated_plain_data() {
    let c = short(Some("delay"), &[("tau", 8e-4)], 11);
    let m = Model::parse("paper").unwrap();
    let r = identify::fit(&c, &m, None);
    let p = identify::diagnostics(&c, &m, &r);
    assert_eq!(p.tests.len(), c.tests.len());
    for t in &p.tests {
        assert!(t.t.len() <= identify::PLOT_MAX_POINTS && t.t.len() == t.residual.len() && t.measured.len() == t.model.len());
        assert_eq!(t.residual_harmonics.len(), 7);
    }
    // The lag adds b·ω²·τ to the measured damping, which no damping of eq. 14 does: the fit's
    // constant C2 absorbs part of it, so the excess (measured − model c_eq) grows from the
    // slowest fast test (≥ 3 Hz, where friction's equivalent damping 4f0/(πAω) is small) to the
    // fastest by about b·τ·(ω_fast² − ω_slow²), less what C1 takes; half of that is asked.
    let sines: Vec<_> = p.equivalent.iter().filter(|e| e.c_measured.is_finite() && e.freq >= 2.5).collect();

    let (slow, fast) = (sines.iter().min_by(|a, b| a.freq.total_cmp(&b.freq)).unwrap(), sines.iter().max_by(|a, b| a.freq.total_cmp(&b.freq)).unwrap());
    let b = r.param("b").unwrap();
    let w = |f: f64| 2.0 * std::f64::consts::PI * f;
    let expected = b * 8e-4 * (w(fast.freq).powi(2) - w(slow.freq).powi(2));
    let grown = (fast.c_measured - fast.c_model) - (slow.c_measured - slow.c_model);
    assert!(fast.c_measured > fast.c_model, "fastest test: measured c_eq {} not above the model's {}", fast.c_measured, fast.c_model);
    assert!(grown > 0.5 * expected, "excess damping grew by {grown:.0} N·s/m from {} Hz to {} Hz; the lag alone predicts {expected:.0}", slow.freq, fast.freq);
    let json = serde_json::to_string(&p).unwrap();
    assert!(json.contains("residual_harmonics"));
}

/// The held-out folds by secant updates ([`fit::Folds::Secant`], what the diagnosis runs) give
/// the held-out NRMSE of the folds with a Jacobian by differences at each of 6 iterations
/// (the reference) to within `HELDOUT_SECANT_TOLERANCE` overall and 5 % per test, and the same
/// count of tests held out better than the current model (what `earns` reads), for a friction,
/// a transition, a lag and both links hidden in short campaigns.
#[test]
fn secant_folds_match_the_differences_folds() {
    use identify::fit::{self, Folds, Solution};
    use identify::DiagnosisBase;
    let cases: [(&str, &[(&str, f64)], u64); 5] = [
        ("stribeck", &[("fs", 650.0), ("vs", 0.004)], 1),
        ("turbulent", &[("re_c", 2000.0), ("k_tu", 0.6)], 2),
        ("delay", &[("tau", 8e-4)], 4),
        ("series_stiffness", &[("ks", 3e7), ("cs", 2e4)], 6),
        ("backlash", &[("delta", 3e-4), ("k_bl", 1e8)], 7),
    ];
    for (id, set, seed) in cases {
        let c = short(Some(id), set, seed);
        let base = DiagnosisBase::new(&c, &Model::parse("paper").unwrap(), None, &mut |_, _| {});
        let k = base.evaluate(id);
        let cm = base.model.with(id);
        let sol = Solution { params: k.fit.values(), rss: k.fit.fit_rss, iterations: k.fit.iterations, converged: k.fit.converged };
        let held = |folds: Folds| {
            let mut rep = k.fit.clone();
            fit::add_heldout_with(&cm, &base.tests, &sol, &mut rep, folds);
            rep
        };
        let (d, s) = (held(Folds::Differences), held(Folds::Secant));
        let rel = |a: f64, b: f64| (b / a - 1.0).abs();
        let worst = d.tests.iter().zip(&s.tests).map(|(a, b)| rel(a.heldout_nrmse, b.heldout_nrmse)).fold(0.0, f64::max);
        let better =
            |r: &identify::FitReport| r.tests.iter().zip(&base.fit.tests).filter(|(c, b)| c.heldout_nrmse < b.heldout_nrmse).count();
        println!(
            "{id}: held out {:.6} (differences) vs {:.6} (secant), {:.2e} apart, worst test {worst:.2e}; better in {} vs {} tests",
            d.heldout_nrmse,
            s.heldout_nrmse,
            rel(d.heldout_nrmse, s.heldout_nrmse),
            better(&d),
            better(&s)
        );
        assert!(rel(d.heldout_nrmse, s.heldout_nrmse) <= fit::HELDOUT_SECANT_TOLERANCE, "{id}: {} vs {}", d.heldout_nrmse, s.heldout_nrmse);
        assert!(worst <= 0.05, "{id}: a test's held-out NRMSE differs by {worst:.3}");
        assert_eq!(better(&d), better(&s), "{id}");
    }
}
