//! The full car's inerter law (eq. 20) is the bench model's force law (eq. 14 and its
//! effects), for every effect the car takes: `InerterLaw::from_model` then `InerterLaw::force`
//! against `Model::force` on a grid of states (x, ẋ, ẍ), at the priors and at random in-bounds
//! parameters. And every effect the car does not take is refused with its id and a reason.
use inerter_lab::car::InerterLaw;
use inerter_lab::effects::{CarTerm, Kinematics, Law, Model, REGISTRY};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

/// Models made only of effects the car takes (offset is always in a model: a measurement
/// effect the car leaves out).
const CAR_MODELS: &[&str] = &[
    "inertance",
    "inertance,viscous",
    "inertance,quadratic",
    "inertance,coulomb",
    "inertance,stribeck",
    "paper",
    "paper,stribeck",
    "paper,friction_transition",
    "paper,delay",
];

/// The car's node needs b ≥ 1 kg (`InerterLaw::validate`); the inertance's bounds start at 0.
const CAR_MIN_B: f64 = 1.0;

fn random_params(m: &Model, rng: &mut StdRng) -> Vec<f64> {
    m.param_specs()
        .iter()
        .map(|(_, s)| {
            let lo = if s.name == "b" { s.lower.max(CAR_MIN_B) } else { s.lower };
            // Half uniform, half log-uniform over the positive part (bounds span decades).
            if lo > 0.0 && rng.random_range(0.0..1.0) < 0.5 {
                (lo.ln() + rng.random_range(0.0..1.0) * (s.upper.ln() - lo.ln())).exp()
            } else {
                rng.random_range(lo..=s.upper)
            }
        })
        .collect()
}

/// The speed below which the model rounds sign(ẋ) (0 without friction).
fn smoothing(m: &Model, p: &[f64]) -> f64 {
    let mut s = 0.0f64;
    for (e, &o) in m.effects().iter().zip(m.offsets()) {
        if let CarTerm::Friction { smoothing, .. } = e.car_term(&p[o..o + e.info().params.len()]) {
            s = s.max(smoothing);
        }
    }
    s
}

/// Compares the two laws at one parameter vector; returns the number of states compared.
fn compare(m: &Model, p: &[f64], what: &str) -> usize {
    let law = InerterLaw::from_model(m, p).unwrap_or_else(|e| panic!("{what}: {e}"));
    let off = m.measurement_offset(p, 0);
    let vsm = smoothing(m, p);
    // Away from ẋ = 0 the model's tanh(ẋ/v_sm) and the car's sign(ẋ) differ by at most
    // 2·exp(−2|ẋ|/v_sm): beyond 20·v_sm that is 8e-18, below rounding, so the laws must agree
    // to rounding there. Speeds from just outside that band to beyond the paper's fastest test.
    let v_min = (20.0 * vsm).max(1e-6);
    let speeds: Vec<f64> = (0..=24).map(|i| v_min * (2.0 / v_min).powf(i as f64 / 24.0)).collect();
    let mut n = 0;
    for &x in &[-0.02, 0.0, 0.013] {
        for &a in &[-60.0, -1.0, 0.0, 2.5, 45.0] {
            for &s in &[-1.0, 1.0] {
                for &v0 in &speeds {
                    let v = s * v0;
                    let k = Kinematics { t: 0.0, x, v, a, f: 1.0 };
                    let fm = m.force(p, &k) - off;
                    let fc = law.force(a, v);
                    let scale = law.b * a.abs() + law.c2 * v0 + law.c1 * v0 * v0 + law.f0.max(law.f_static) + 1.0;
                    assert!((fm - fc).abs() <= 1e-10 * scale, "{what}: x={x} v={v} a={a}: model {fm} car {fc} ({law:?})");
                    n += 1;
                }
            }
            // At ẋ = 0 the car's inerter is stuck: the friction holds any force up to f_static,
            // so only the rest of the law is fixed (b·ẍ); the model's regularised friction is 0
            // there, inside the car's stuck band.
            let k = Kinematics { t: 0.0, x, v: 0.0, a, f: 1.0 };
            let fm = m.force(p, &k) - off;
            assert!((fm - law.b * a).abs() <= 1e-10 * (law.b * a.abs() + 1.0), "{what}: ẋ = 0, a={a}: model {fm} vs b·ẍ {}", law.b * a);
            assert!((law.force(a, 0.0) - law.b * a).abs() <= 1e-10 * (law.b * a.abs() + 1.0));
            assert!((fm - law.b * a).abs() <= law.f_static + 1e-9);
            n += 1;
        }
    }
    // The car's friction starts from its breakaway level.
    assert!((law.sliding_friction(0.0) - law.f_static).abs() <= 1e-12 * (1.0 + law.f_static), "{what}");
    n
}

/// `stribeck` and `friction_transition` both refine `coulomb`: the later one in a list wins.
#[test]
fn two_refinements_of_the_friction_replace_each_other() {
    for (list, kept) in [("paper,stribeck,friction_transition", "friction_transition"), ("paper,friction_transition,stribeck", "stribeck")] {
        let m = Model::parse(list).unwrap();
        let frictions: Vec<&str> = m.ids().into_iter().filter(|id| ["coulomb", "stribeck", "friction_transition"].contains(id)).collect();
        assert_eq!(frictions, [kept], "{list}");
    }
}

#[test]
fn the_car_law_is_the_bench_model_at_the_priors() {
    for list in CAR_MODELS {
        let m = Model::parse(list).unwrap();
        let mut p = m.prior(&m.channel().derived);
        // A load-cell offset and a delay, measurement effects, must not reach the car.
        m.set_param(&mut p, "f_off", 17.0).unwrap();
        if m.contains("delay") {
            m.set_param(&mut p, "tau", 2e-3).unwrap();
        }
        if m.contains("stribeck") {
            // The prior has fs = f0 (no Stribeck excess): give it one.
            m.set_param(&mut p, "fs", 650.0).unwrap();
        }
        assert!(compare(&m, &p, &format!("{list} at the prior")) > 500);
    }
}

#[test]
fn the_car_law_is_the_bench_model_at_random_in_bounds_parameters() {
    let mut rng = StdRng::seed_from_u64(9_7);
    for list in CAR_MODELS {
        let m = Model::parse(list).unwrap();
        for trial in 0..40 {
            let p = random_params(&m, &mut rng);
            compare(&m, &p, &format!("{list} trial {trial} {p:?}"));
        }
    }
}

#[test]
fn a_stribeck_curve_of_any_shape_and_a_friction_rising_with_speed_reach_the_car_as_fitted() {
    // δ = 1 (Tustin) and fs < f0: both inside the stribeck effect's bounds.
    let m = Model::parse("paper,stribeck").unwrap();
    let mut p = m.prior(&m.channel().derived);
    for (fs, d) in [(650.0, 1.0), (250.0, 2.0), (500.0, 0.6)] {
        m.set_param(&mut p, "fs", fs).unwrap();
        m.set_param(&mut p, "d_st", d).unwrap();
        let law = InerterLaw::from_model(&m, &p).unwrap();
        assert_eq!((law.f_static, law.stribeck_exponent), (fs, d));
        compare(&m, &p, &format!("fs={fs} δ={d}"));
    }
}

#[test]
fn every_effect_the_car_does_not_take_is_refused_with_its_id_and_a_reason() {
    let ch = inerter_lab::effects::Channel::default();
    let mut refused = 0;
    for e in REGISTRY {
        let id = e.info().id;
        let CarTerm::Unsupported(why) = e.car_term(&e.prior(&ch)) else { continue };
        assert!(!why.is_empty(), "{id}");
        let m = Model::parse(&format!("paper,{id}")).unwrap();
        let p = m.prior(&m.channel().derived);
        let err = InerterLaw::from_model(&m, &p).unwrap_err().to_string();
        assert!(err.contains(&format!("'{id}'")) && err.contains(&why), "{id}: {err}");
        assert!(err.contains("supported: inertance, viscous, quadratic, coulomb, stribeck"), "{err}");
        refused += 1;
    }
    // series_stiffness, backlash, turbulent, thermal, dean, asymmetry, spring, quadratic_as_printed.
    assert_eq!(refused, 8);
    let m = Model::parse_with("paper,gas", &["gas=k*x".to_string()]).unwrap();
    let err = InerterLaw::from_model(&m, &m.prior(&m.channel().derived)).unwrap_err().to_string();
    assert!(err.contains("'gas'") && err.contains("custom expression"), "{err}");
}

/// Every effect's own evidence reads parameters it has: on a synthetic two-test sine campaign
/// (made here with the paper's model, labelled synthetic) no number in its words is NaN.
#[test]
fn every_effect_s_evidence_reads_its_own_parameters() {
    use inerter_lab::effects::evidence::{EvidenceCtx, EvidenceTest, Reading};
    use inerter_lab::effects::TestInfo;
    let base = Model::parse("paper").unwrap();
    let sine = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        let t: Vec<f64> = (0..2000).map(|i| i as f64 / 1000.0).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.01 * (w * t).sin()).collect();
        let v: Vec<f64> = t.iter().map(|t| 0.01 * w * (w * t).cos()).collect();
        let a: Vec<f64> = t.iter().map(|t| -0.01 * w * w * (w * t).sin()).collect();
        (t, x, v, a)
    };
    let runs: Vec<_> = [1.0, 6.0]
        .iter()
        .map(|&f| {
            let (t, x, v, a) = sine(f);
            let pb = base.prior(&base.channel().derived);
            let mut fb = vec![0.0; t.len()];
            base.force_series(&pb, &TestInfo { freq: f, before: &[], measured: &[] }, &t, &x, &v, &a, &mut fb);
            let fm: Vec<f64> = fb.iter().enumerate().map(|(i, f)| f * 1.05 + (i as f64 * 0.37).sin()).collect();
            (f, t, v, fm, fb)
        })
        .collect();
    let tests: Vec<EvidenceTest> = runs
        .iter()
        .map(|(f, t, v, fm, fb)| EvidenceTest {
            file: "synthetic.csv",
            freq: *f,
            t,
            v,
            f: fm,
            base: fb,
            c_eq_first_last: Some((4100.0, 3900.0)),
        })
        .collect();
    let r = |f| Reading { freq: f, b_measured: 380.0, b_model: 370.0, c_measured: 4100.0, c_model: 4001.0 };
    let mut spoke = 0;
    for e in REGISTRY.iter().filter(|e| e.info().candidate) {
        let cm = base.for_tests(tests.len()).with(e.info().id);
        let p = cm.prior(&cm.channel().derived);
        let (j, eff) = cm.effects().iter().enumerate().find(|(_, x)| x.info().id == e.info().id).unwrap();
        let o = cm.offsets()[j];
        for trend in [Some((r(1.0), r(6.0))), None] {
            let ev = EvidenceCtx { model: &cm, params: &p, tests: &tests, trend };
            if let Some(text) = eff.evidence(&p[o..o + cm.param_count(j)], &ev) {
                let bad = text.split(|c: char| !(c.is_alphanumeric() || c == '.')).any(|w| w == "NaN" || w == "inf");
                assert!(!bad, "{}: {text}", e.info().id);
                spoke += 1;
            }
        }
    }
    // stribeck, friction_transition, series_stiffness, backlash, turbulent, thermal, dean, delay,
    // asymmetry, spring, offset_per_test, gain_per_test, with and without a trend.
    assert_eq!(spoke, 24);
}

#[path = "common/complex.rs"]
mod complex;
use complex::{cdiv, cmul};

/// `series_stiffness` with its Maxwell arm is a standard linear solid: in steady state on a
/// sine its complex stiffness is E*(ω) = ks + iω·cs + km·iωτ_m/(1 + iωτ_m), in series with the
/// device's Z(ω) = −b·ω² + iω·C2 (no friction, no C1), so F = E*·Z/(E* + Z)·X. The lab's
/// simulated force (integrator and all) against that, to 1 % of |F|, at 2.5, 8 and 12.5 Hz; and,
/// at 8 and 12.5 Hz (nearer the link's resonance), against the same with km = 0 (Kelvin–Voigt)
/// to show the arm is felt.
#[test]
fn series_stiffness_with_a_maxwell_arm_has_the_standard_linear_solids_modulus() {
    use inerter_lab::effects::TestInfo;
    let m = Model::from_ids(&["inertance", "viscous", "series_stiffness"]);
    let mut p = m.prior(&m.channel().derived);
    // A soft mount (resonance with b near 16 Hz) so that the arm is felt.
    let (ks, cs, km, tau) = (3e6, 3e3, 2e6, 5e-3);
    for (n, v) in [("ks", ks), ("cs", cs), ("km", km), ("tau_m", tau)] {
        m.set_param(&mut p, n, v).unwrap();
    }
    let (b, c2) = (p[0], p[1]);
    for (freq, amp) in [(2.5, 0.01), (8.0, 0.01), (12.5, 0.005)] {
        let om = 2.0 * std::f64::consts::PI * freq;
        let t: Vec<f64> = (0..=2000).map(|i| i as f64 / 1000.0).collect();
        let x: Vec<f64> = t.iter().map(|t| amp * (om * t).sin()).collect();
        let v: Vec<f64> = t.iter().map(|t| amp * om * (om * t).cos()).collect();
        let a: Vec<f64> = t.iter().map(|t| -amp * om * om * (om * t).sin()).collect();
        let steady = |q: &[f64]| {
            let mut f = vec![0.0; t.len()];
            m.force_series(q, &TestInfo { freq, before: &[], measured: &[] }, &t, &x, &v, &a, &mut f);
            // Sin/cos components over the whole periods of the second second.
            let n = ((1.0 * freq).floor() / freq * 1000.0).round() as usize;
            let (mut s, mut c) = (0.0, 0.0);
            for i in t.len() - n..t.len() {
                s += 2.0 / n as f64 * f[i] * (om * t[i]).sin();
                c += 2.0 / n as f64 * f[i] * (om * t[i]).cos();
            }
            (s, c)
        };
        let want = |km: f64| {
            let arm = cdiv((0.0, km * om * tau), (1.0, om * tau));
            let k = (ks + arm.0, om * cs + arm.1);
            let z = (-b * om * om, om * c2);
            cmul(cdiv(cmul(k, z), (k.0 + z.0, k.1 + z.1)), (amp, 0.0))
        };
        let (got, zener, kelvin) = (steady(&p), want(km), want(0.0));
        let mag = zener.0.hypot(zener.1);
        let err = (got.0 - zener.0).hypot(got.1 - zener.1);
        assert!(err < 0.01 * mag, "{freq} Hz: simulated ({:.1}, {:.1}), E*(ω) gives ({:.1}, {:.1})", got.0, got.1, zener.0, zener.1);
        let arm = (kelvin.0 - zener.0).hypot(kelvin.1 - zener.1);
        println!("{freq} Hz: |F| {mag:.1} N, simulated − E*(ω) {err:.3} N, the arm's share {arm:.1} N");
        if freq >= 8.0 {
            assert!(arm > 5.0 * err && arm > 0.05 * mag, "{freq} Hz: the arm is not felt ({arm:.1} N)");
        }
    }
}

/// At its prior (km = 0) `series_stiffness` is SPEC's Kelvin–Voigt link bit for bit:
/// F = ks·e + cs·ė with ∂F/∂e = ks, ∂F/∂ė = cs, and a Maxwell arm of no stiffness (its
/// deflection is integrated for the force's derivative in km, and adds 0·q).
#[test]
fn series_stiffness_prior_is_the_kelvin_link() {
    let Law::Link(e) = inerter_lab::effects::lookup("series_stiffness").unwrap().law() else { panic!("series_stiffness is a link") };
    let m = Model::parse("paper,series_stiffness").unwrap();
    let j = m.ids().iter().position(|id| *id == "series_stiffness").unwrap();
    let o = m.offsets()[j];
    let prior = m.prior(&m.channel().derived);
    let p = &prior[o..o + 4];
    assert_eq!(p[2], 0.0);
    assert_eq!(e.maxwell_arm(p), Some((0.0, p[3])));
    assert!(e.maxwell_arm(&p[..2]).is_none());
    for (ks, cs) in [(p[0], p[1]), (3e7, 2e4)] {
        for (de, ded) in [(1e-4, 0.3), (-2e-5, -0.01), (0.0, 0.0), (3e-3, 1e-3)] {
            assert_eq!(e.connection(&[ks, cs, 0.0, p[3]], de, ded, 370.0), (ks * de + cs * ded, ks, cs));
            assert_eq!(e.connection(&[ks, cs], de, ded, 370.0), (ks * de + cs * ded, ks, cs));
        }
    }
    assert_eq!(e.maxwell_arm(&[2e7, 0.0, 6e6, 3e-3]), Some((6e6, 3e-3)));
    // With km = 0 the arm's τ_m changes no bit of the force along a test.
    let t: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-3).collect();
    let w = 2.0 * std::f64::consts::PI * 3.0;
    let x: Vec<f64> = t.iter().map(|t| 0.01 * (w * t).sin()).collect();
    let v: Vec<f64> = t.iter().map(|t| 0.01 * w * (w * t).cos()).collect();
    let a: Vec<f64> = t.iter().map(|t| -0.01 * w * w * (w * t).sin()).collect();
    let force = |tau: f64| {
        let mut q = prior.clone();
        q[o + 3] = tau;
        let mut out = vec![0.0; t.len()];
        m.force_series(&q, &inerter_lab::effects::TestInfo { freq: 3.0, before: &[], measured: &[] }, &t, &x, &v, &a, &mut out);
        out
    };
    let (f1, f2) = (force(1e-3), force(0.5));
    assert!(f1.iter().zip(&f2).all(|(a, b)| a.to_bits() == b.to_bits()), "τ_m moved the force at km = 0");
}
