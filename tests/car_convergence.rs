//! Evidence for the integrator step and the friction law: results do not depend on either.
use inerter_lab::car::{self, audit, CarConfig, CarMetrics, CarScenario, FrictionLaw, Road, SuspensionDesign};

fn metrics(sc: &CarScenario, road: &Road) -> CarMetrics {
    car::evaluate(sc, road, &SuspensionDesign::INITIAL).unwrap()
}

fn max_rel(a: &CarMetrics, b: &CarMetrics) -> (f64, f64) {
    let acc = (0..3).map(|q| (a.rms.as_array()[q] / b.rms.as_array()[q] - 1.0).abs()).fold(0.0, f64::max);
    let con = (0..4)
        .flat_map(|i| {
            [
                a.corners[i].deflection_3sigma / b.corners[i].deflection_3sigma - 1.0,
                a.corners[i].tire_load_3sigma / b.corners[i].tire_load_3sigma - 1.0,
            ]
        })
        .fold(0.0, |m: f64, x| m.max(x.abs()));
    (100.0 * acc, 100.0 * con)
}

/// The default step (2 ms) against half and twice that, on the literal and calibrated roads.
#[test]
fn doubling_the_step_changes_rms_less_than_half_a_percent() {
    for road_opts in [car::RoadOptions::default(), audit::paper_calibrated(car::RoadOptions::default())] {
        let base = CarScenario { road: road_opts, ..CarScenario::for_config(CarConfig::Nonlinear) };
        assert_eq!(base.dt, 2e-3);
        let road = Road::generate(&base);
        let m2 = metrics(&base, &road);
        let m1 = metrics(&CarScenario { dt: 1e-3, ..base.clone() }, &road);
        let m4 = metrics(&CarScenario { dt: 4e-3, ..base.clone() }, &road);
        let (a1, c1) = max_rel(&m2, &m1);
        let (a4, c4) = max_rel(&m4, &m2);
        assert!(a1 < 0.1 && c1 < 0.5, "2 ms vs 1 ms: accelerations {a1:.3} %, deflection/tire load {c1:.3} %");
        assert!(a4 < 0.5 && c4 < 1.0, "4 ms vs 2 ms: accelerations {a4:.3} %, deflection/tire load {c4:.3} %");
    }
}

/// Regularised friction clamp(ẏ/v_s): halving v_s changes the RMS < 0.5 %, and the stick–slip
/// law (the default) is its v_s → 0 limit.
#[test]
fn friction_smoothing_does_not_matter() {
    for road_opts in [car::RoadOptions::default(), audit::paper_calibrated(car::RoadOptions::default())] {
        let base = CarScenario { road: road_opts, duration: 15.0, dt: 2.5e-4, ..CarScenario::for_config(CarConfig::Nonlinear) };
        let road = Road::generate(&base);
        let smooth = |v_s: f64| metrics(&CarScenario { friction: FrictionLaw::Smooth { v_s }, ..base.clone() }, &road);
        let (s1, s2) = (smooth(1e-3), smooth(5e-4));
        let stick = metrics(&base, &road);
        let stick_default = metrics(&CarScenario { dt: car::DEFAULT_DT, ..base.clone() }, &road);
        let (a, c) = max_rel(&s2, &s1);
        assert!(a < 0.5 && c < 0.5, "halving v_s: {a:.3} % / {c:.3} %");
        let (a, c) = max_rel(&stick, &s2);
        assert!(a < 0.5 && c < 0.5, "stick–slip vs smooth 0.5 mm/s: {a:.3} % / {c:.3} %");
        let (a, _) = max_rel(&stick_default, &s2);
        assert!(a < 0.5, "stick–slip at 2 ms vs smooth 0.5 mm/s at 0.25 ms: {a:.3} %");
        // The friction matters at all: it sticks the inerter for a good part of the time.
        assert!(stick.corners[0].stuck_fraction > 0.2);
    }
}
