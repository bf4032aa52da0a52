//! Full-car model (eqs. 15–20): basic behaviour, errors, progress, simulate outputs.
use inerter_lab::car::{self, CarConfig, CarError, CarScenario, InerterLaw, Road, RoadOptions, SuspensionDesign, Tracks};
use inerter_lab::effects::Model;

fn short(config: CarConfig) -> CarScenario {
    CarScenario { duration: 10.0, ..CarScenario::for_config(config) }
}

#[test]
fn table2_and_table3_values() {
    let v = car::Vehicle::default();
    assert_eq!((v.body_mass, v.unsprung_front, v.unsprung_rear, v.tread), (770.0, 37.0, 33.0, 1.36));
    assert_eq!((v.lf, v.lr, v.ix, v.iy, v.kt), (0.955, 1.380, 293.0, 1074.0, 192e3));
    assert_eq!(SuspensionDesign::INITIAL, SuspensionDesign { k1: 23.8e3, k2: 8.9e3, c: 887.0 });
    assert_eq!(SuspensionDesign::TABLE3, SuspensionDesign { k1: 20.1e3, k2: 10.2e3, c: 607.0 });
    let p = InerterLaw::paper();
    assert_eq!((p.b, p.c1, p.c2, p.f0), (370.0, 790.0, 4001.0, 400.0));
    assert!(CarConfig::Linear.inerter().is_linear());
}

#[test]
fn flat_road_leaves_the_car_at_rest() {
    let mut sc = short(CarConfig::Nonlinear);
    sc.road.gain = 0.0;
    let m = car::evaluate(&sc, &Road::generate(&sc), &SuspensionDesign::INITIAL).unwrap();
    assert_eq!(m.rms.as_array(), [0.0; 3]);
    assert_eq!(m.tire_load_3sigma, 0.0);
    assert!(m.constraints_ok);
}

#[test]
fn identical_tracks_give_no_roll_and_symmetric_corners() {
    let mut sc = short(CarConfig::Nonlinear);
    sc.road.tracks = Tracks::Identical;
    let m = car::evaluate(&sc, &Road::generate(&sc), &SuspensionDesign::INITIAL).unwrap();
    assert!(m.rms.roll < 1e-9 * m.rms.heave, "roll {}", m.rms.roll);
    assert!((m.corners[0].tire_load_3sigma - m.corners[1].tire_load_3sigma).abs() < 1e-6);
}

#[test]
fn friction_sticks_the_inerter_and_the_ideal_one_never_sticks() {
    let nl = short(CarConfig::Nonlinear);
    let road = Road::generate(&nl);
    let m = car::evaluate(&nl, &road, &SuspensionDesign::INITIAL).unwrap();
    assert!(m.corners.iter().all(|c| c.stuck_fraction > 0.05 && c.stuck_fraction < 0.95), "{:?}", m.corners);
    let lin = short(CarConfig::Linear);
    let ml = car::evaluate(&lin, &road, &SuspensionDesign::INITIAL).unwrap();
    assert!(ml.corners.iter().all(|c| c.stuck_fraction == 0.0));
    assert_ne!(m.rms, ml.rms);
}

#[test]
fn inerter_from_an_effect_model_matches_the_preset() {
    let sc = short(CarConfig::Nonlinear);
    let road = Road::generate(&sc);
    let model = Model::parse("paper").unwrap();
    let law = InerterLaw::from_model(&model, &[370.0, 4001.0, 790.0, 400.0, -3.0]).unwrap();
    let a = car::evaluate(&CarScenario { inerter: law, ..sc.clone() }, &road, &SuspensionDesign::INITIAL).unwrap();
    let b = car::evaluate(&sc, &road, &SuspensionDesign::INITIAL).unwrap();
    assert_eq!(a, b);
}

#[test]
fn divergence_is_an_error_not_nan() {
    let mut sc = short(CarConfig::Linear);
    sc.vehicle.kt = 5e7; // wheel hop ≈ 200 Hz: far beyond what dt = 20 ms resolves
    sc.dt = 0.02;
    let e = car::evaluate(&sc, &Road::generate(&sc), &SuspensionDesign::INITIAL).unwrap_err();
    assert!(matches!(e, CarError::Diverged { .. }), "{e}");
    assert!(e.to_string().contains("diverged"));
}

#[test]
fn bad_input_and_mismatched_roads_are_refused() {
    let sc = short(CarConfig::Nonlinear);
    let road = Road::generate(&sc);
    let bad = SuspensionDesign { k1: -1.0, ..SuspensionDesign::INITIAL };
    assert!(matches!(car::evaluate(&sc, &road, &bad), Err(CarError::Input(_))));
    let longer = CarScenario { duration: 20.0, ..sc.clone() };
    assert!(matches!(car::evaluate(&longer, &road, &SuspensionDesign::INITIAL), Err(CarError::Road(_))));
    let other = CarScenario { road: RoadOptions { seed: 9, ..sc.road }, ..sc.clone() };
    assert!(matches!(car::evaluate(&other, &road, &SuspensionDesign::INITIAL), Err(CarError::Road(_))));
    let nan = CarScenario { dt: f64::NAN, ..sc.clone() };
    assert!(matches!(car::evaluate(&nan, &road, &SuspensionDesign::INITIAL), Err(CarError::Input(_))));
    let stiff = CarScenario { friction: car::FrictionLaw::Smooth { v_s: 1e-5 }, ..sc.clone() };
    assert!(matches!(car::evaluate(&stiff, &road, &SuspensionDesign::INITIAL), Err(CarError::Input(_))));
}

#[test]
fn progress_rises_to_one_and_simulate_matches_evaluate() {
    let sc = CarScenario { duration: 60.0, ..CarScenario::for_config(CarConfig::Optimized) };
    let road = Road::generate(&sc);
    let mut seen = Vec::new();
    let run = car::simulate_with_progress(&sc, &road, &SuspensionDesign::TABLE3, &mut |f| seen.push(f)).unwrap();
    assert!(!seen.is_empty() && seen.windows(2).all(|w| w[1] >= w[0]) && (seen.last().unwrap() - 1.0).abs() < 1e-12);
    let m = car::evaluate(&sc, &road, &SuspensionDesign::TABLE3).unwrap();
    assert_eq!(run.metrics, m);
    // Series at 100 Hz over 60 s; the RMS of the decimated heave series is close to the full one.
    let s = &run.series;
    assert_eq!(s.t.len(), 6000);
    assert!(s.deflection.iter().chain(&s.tire_load).chain(&s.road).all(|v| v.len() == 6000));
    let rms_dec = (s.heave.iter().map(|x| x * x).sum::<f64>() / s.heave.len() as f64).sqrt();
    assert!((rms_dec / m.rms.heave - 1.0).abs() < 0.03, "{rms_dec} vs {}", m.rms.heave);
    // The Welch PSD integrates to the variance (up to the part above 50 Hz and window leakage).
    let df = run.psd.freq[1] - run.psd.freq[0];
    for (p, r) in [(&run.psd.heave, m.rms.heave), (&run.psd.pitch, m.rms.pitch), (&run.psd.roll, m.rms.roll)] {
        let var: f64 = p.iter().sum::<f64>() * df;
        assert!((var.sqrt() / r - 1.0).abs() < 0.05, "{} vs {r}", var.sqrt());
    }
}
