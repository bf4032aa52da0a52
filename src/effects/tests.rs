//! The effects module's own checks: inline laws, the model's layout, links and lags.
use super::*;
use crate::inerter::Geometry;

#[test]
fn every_inline_law_is_its_effects_force_bit_for_bit() {
    let ch = Channel::default();
    let inline: Vec<_> = REGISTRY.iter().filter_map(|e| e.law().force_law().and_then(|d| d.inline_law()).map(|l| (*e, l))).collect();
    assert_eq!(inline.len(), 4, "inertance, viscous, quadratic, coulomb");
    for (e, law) in inline {
        let Law::Device(d) = e.law() else { panic!("{} has an inline law but no device law", e.info().id) };
        assert!(!d.has_state() && d.reads().is_empty(), "{}", e.info().id);
        let mut p = e.prior(&ch);
        for (j, &c) in [0.0, 1.3, -7.5e3, 4.01e3].iter().enumerate() {
            p[0] = c;
            for i in 0..500 {
                let s = (i as f64 * 0.37 + j as f64).sin();
                let k = Kinematics { t: i as f64 * 1e-3, x: 0.02 * s, v: 3e-3 * s * s.abs().powf(3.0 * s.abs()), a: -9.0 * s, f: 2.5 };
                let cx = Ctx { channel: &ch, dep: &[], state: 0.0, test: 0, freq: 0.0 };
                assert_eq!(d.force(&p, &k, &cx).to_bits(), law.force(c, &k).to_bits(), "{} at {k:?}", e.info().id);
            }
        }
    }
    // The plan evaluates them inline, in the same order, the others by their dynamic call.
    let m = Model::parse("paper,turbulent").unwrap();
    let params = m.prior(&Geometry::default().derive().unwrap());
    let states = vec![None; m.effects.len()];
    let plan = m.device_plan(&params, &states);
    assert_eq!((plan.terms.len(), plan.terms.iter().filter(|t| t.inline.is_some()).count()), (5, 4));
    let k = Kinematics { t: 0.1, x: 0.003, v: -2e-4, a: 0.7, f: 1.0 };
    assert_eq!(plan.force(&k, 0), m.force(&params, &k));
}

#[test]
fn paper_model_has_eq14_parameters_with_geometry_prior() {
    let m = Model::parse("paper").unwrap();
    assert_eq!(m.param_names(), vec!["b", "c2", "c1", "f0", "f_off"]);
    let d = Geometry::default().derive().unwrap();
    let p = m.prior(&d);
    assert!((p[0] - d.b).abs() < 1e-9 && (p[1] - d.c2).abs() < 1e-9 && (p[2] - d.c1).abs() < 1e-9);
    assert_eq!(p[3], 400.0);
}

#[test]
fn eq14_force_by_hand() {
    let m = Model::parse("paper").unwrap();
    let p = [370.0, 4000.0, 790.0, 400.0, 5.0];
    let k = Kinematics { t: 0.0, x: 0.0, v: -0.1, a: 2.0, f: 0.0 };
    let expect = 370.0 * 2.0 + 4000.0 * -0.1 + 790.0 * -0.1 * 0.1 - 400.0 + 5.0;
    assert!((m.force(&p, &k) - expect).abs() < 1e-6);
}

#[test]
fn unknown_effect_is_refused_and_offset_always_fitted() {
    assert!(Model::parse("paper,nonsense").unwrap_err().reason.contains("nonsense"));
    assert_eq!(Model::parse("inertance").unwrap().ids(), vec!["inertance", "offset"]);
}

#[test]
fn an_effect_always_fitted_is_in_every_model_and_survives_without() {
    let always: Vec<&str> = REGISTRY.iter().filter(|e| e.always_fitted()).map(|e| e.info().id).collect();
    assert_eq!(always, vec!["offset"]);
    let m = Model::parse("inertance,viscous").unwrap();
    assert!(m.contains("offset") && m.without("offset").contains("offset"));
    assert_eq!(m.without("viscous").ids(), vec!["inertance", "offset"]);
}

#[test]
fn a_custom_effect_is_named_fitted_like_any_effect_and_kept_through_with_and_without() {
    let m = Model::parse_with("paper,gas", &["gas=k*x+k3*x^3".to_string()]).unwrap();
    assert_eq!(m.ids(), vec!["inertance", "viscous", "quadratic", "coulomb", "offset", "gas"]);
    assert!(m.param_names().contains(&"gas.k3"));
    let base = m.without("gas");
    assert!(!base.contains("gas") && base.candidates().contains(&"gas"));
    assert_eq!(base.with("gas").ids(), m.ids());
    let mut p = m.prior(&m.channel().derived);
    m.set_param(&mut p, "gas.k", 1000.0).unwrap();
    let k = Kinematics { t: 0.0, x: 0.01, v: 0.0, a: 0.0, f: 1.0 };
    let without = base.force(&p[..p.len() - 2], &k);
    assert!((m.force(&p, &k) - without - 10.0).abs() < 1e-9);
    assert!(Model::parse_with("paper,gas", &[]).unwrap_err().reason.contains("--custom"));
    assert!(Model::parse_with("paper", &["gas=k*x".into(), "gas=q*v".into()]).is_err());
}

fn sine(n: usize, f: f64, amp: f64, rate: f64) -> [Vec<f64>; 4] {
    let w = 2.0 * std::f64::consts::PI * f;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let x = t.iter().map(|t| amp * (w * t).sin()).collect();
    let v = t.iter().map(|t| amp * w * (w * t).cos()).collect();
    let a = t.iter().map(|t| -amp * w * w * (w * t).sin()).collect();
    [t, x, v, a]
}

/// Fitting, the link is sub-stepped only where the measured force marks it: that must give
/// what sub-stepping every interval gives (a test that fails if the windows miss the
/// impacts: marking only the reversals is far further off), and the force must move
/// smoothly with the gap (windows placed at the model's own events made it jump). A 1 Hz
/// backlash test, 0.2 mm gap, 1e8 N/m, ζ = 0.2 (the prior; the contact rings at 83 Hz).
#[test]
fn link_sub_steps_come_from_the_data_resolve_the_impacts_and_keep_the_force_smooth_in_the_parameters() {
    let [t, x, v, a] = sine(2001, 1.0, 0.02, 1000.0);
    let m = Model::parse("paper,backlash").unwrap();
    let mut p = m.prior(&Geometry::default().derive().unwrap());
    m.set_param(&mut p, "delta", 2e-4).unwrap();
    let mut sim = vec![0.0; t.len()];
    m.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut sim);
    let rms = |f: &[f64]| (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt();
    let dist = |f: &[f64], g: &[f64]| rms(&f.iter().zip(g).map(|(a, b)| a - b).collect::<Vec<_>>());
    let fitted = |p: &[f64], measured: &[f64]| {
        let mut f = vec![0.0; t.len()];
        m.force_series(p, &TestInfo { measured, ..TestInfo::default() }, &t, &x, &v, &a, &mut f);
        f
    };
    let fine = fine_intervals(&sim, &t, &v);
    let share = fine.iter().filter(|&&b| b).count() as f64 / t.len() as f64;
    assert!(share > 0.2 && share < 0.9, "sub-stepped share {share}");
    // Every interval marked (non-finite "measured" samples count as near zero), only the
    // start and the reversals (a measured force far from zero), and the data's windows.
    let every = fitted(&p, &vec![f64::NAN; t.len()]);
    let reversals = fitted(&p, &vec![1e9; t.len()]);
    let windowed = fitted(&p, &sim);
    let (w, r) = (dist(&windowed, &every), dist(&reversals, &every));
    assert!(w < 0.002 * rms(&sim), "windows off by {w} N rms against {} N", rms(&sim));
    assert!(r > 10.0 * w, "reversals only {r} N rms against windows {w} N");
    // Gap swept in steps of 0.1 µm: each step changes the force by about the same amount.
    let j = m.param_names().iter().position(|n| *n == "delta").unwrap();
    let forces: Vec<Vec<f64>> = (0..12)
        .map(|k| {
            let mut q = p.clone();
            q[j] = 2e-4 + k as f64 * 1e-7;
            fitted(&q, &sim)
        })
        .collect();
    let steps: Vec<f64> = forces.windows(2).map(|w| dist(&w[0], &w[1])).collect();
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!(median > 0.0 && sorted[sorted.len() - 1] < 3.0 * median, "force steps along δ: {steps:?}");
    eprintln!("share {share:.2}, windows {w:.3} N, reversals only {r:.1} N, of {:.0} N rms; steps {steps:.3?}", rms(&sim));
}

#[test]
fn a_very_stiff_series_spring_changes_nothing_and_a_soft_one_raises_apparent_inertance() {
    let [t, x, v, a] = sine(3001, 10.0, 0.005, 1000.0);
    let base = Model::parse("paper").unwrap();
    let p = base.prior(&Geometry::default().derive().unwrap());
    let mut f0 = vec![0.0; t.len()];
    base.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut f0);
    let m = base.with("series_stiffness");
    let mut q = m.prior(&Geometry::default().derive().unwrap());
    m.set_param(&mut q, "ks", 1e10).unwrap();
    m.set_param(&mut q, "cs", 0.0).unwrap();
    let mut f1 = vec![0.0; t.len()];
    m.force_series(&q, &TestInfo::default(), &t, &x, &v, &a, &mut f1);
    let amp = |f: &[f64]| f[1000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rms = |f: &[f64]| (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt();
    let diff: Vec<f64> = f0.iter().zip(&f1).map(|(a, b)| a - b).collect();
    // Equal but for single samples at friction reversals (the connection sticks for a step).
    assert!(rms(&diff) < 0.02 * rms(&f0), "{} {}", rms(&diff), rms(&f0));
    // ks = 2·b·ω²: b_eq = b/(1 − bω²/ks) ≈ 2b, the inertia force roughly doubles.
    let b = p[0];
    let ks = 2.0 * b * (2.0 * std::f64::consts::PI * 10.0f64).powi(2);
    m.set_param(&mut q, "ks", ks).unwrap();
    m.force_series(&q, &TestInfo::default(), &t, &x, &v, &a, &mut f1);
    assert!(amp(&f1) > 1.5 * amp(&f0), "{} {}", amp(&f1), amp(&f0));
}

#[test]
fn delay_shifts_the_force_and_thermal_lowers_the_damping_over_a_test() {
    let [t, x, v, a] = sine(2001, 5.0, 0.01, 1000.0);
    let m = Model::parse("paper,delay").unwrap();
    let mut p = m.prior(&Geometry::default().derive().unwrap());
    let mut f0 = vec![0.0; t.len()];
    m.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut f0);
    m.set_param(&mut p, "tau", 0.003).unwrap();
    let mut f1 = vec![0.0; t.len()];
    m.force_series(&p, &TestInfo::default(), &t, &x, &v, &a, &mut f1);
    for i in 10..t.len() {
        assert!((f1[i] - f0[i - 3]).abs() < 1e-9);
    }
    let m = Model::parse("paper,thermal").unwrap();
    let mut p = m.prior(&Geometry::default().derive().unwrap());
    m.set_param(&mut p, "beta", 0.5).unwrap();
    let st = m.states(&p, &TestInfo::default(), &t, &v);
    let dt = st.iter().flatten().next().unwrap();
    assert!(dt[0] == 0.0 && dt[2000] > dt[1000] && dt[1000] > 0.0);
}

#[test]
fn every_effect_is_documented_with_bounded_params() {
    for e in REGISTRY {
        let i = e.info();
        assert!(!i.explanation.is_empty() && !i.fingerprint.is_empty() && !i.reference.is_empty(), "{}", i.id);
        for p in i.params {
            assert!(p.lower < p.upper, "{}.{}", i.id, p.name);
        }
    }
    // Parameter names are unique, except between an effect and the one it replaces, or two
    // that replace the same one (they never sit in one model).
    for a in REGISTRY {
        for b in REGISTRY {
            let (ia, ib) = (a.info(), b.info());
            let siblings = ia.replaces.is_some() && ia.replaces == ib.replaces;
            if ia.id >= ib.id || ia.replaces == Some(ib.id) || ib.replaces == Some(ia.id) || siblings {
                continue;
            }
            for p in ia.params {
                assert!(ib.params.iter().all(|q| q.name != p.name), "{} and {} share {}", ia.id, ib.id, p.name);
            }
        }
    }
}
