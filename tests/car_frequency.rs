//! Independent verification: the linear car's RMS from the frequency domain (22-state system,
//! road cross-spectra with the rear delay) against long time-domain runs.
use inerter_lab::car::frequency::{linear_metrics, rms_standard_errors, RoadSpectrum};
use inerter_lab::car::{self, CarConfig, CarMetrics, CarScenario, Road, RoadOptions, SuspensionDesign, Tracks};

/// Pools RMS² over seeds (equivalent to one long run).
fn pooled(sc: &CarScenario, d: &SuspensionDesign, seeds: std::ops::RangeInclusive<u64>) -> [f64; 11] {
    let mut acc = [0.0; 11];
    let n = seeds.clone().count() as f64;
    for seed in seeds {
        let s = CarScenario { road: RoadOptions { seed, ..sc.road }, ..sc.clone() };
        let m = car::evaluate(&s, &Road::generate(&s), d).unwrap();
        for (k, v) in flat(&m).iter().enumerate() {
            acc[k] += v * v / n;
        }
    }
    acc.map(f64::sqrt)
}

fn flat(m: &CarMetrics) -> [f64; 11] {
    let mut v = [0.0; 11];
    v[..3].copy_from_slice(&m.rms.as_array());
    for i in 0..4 {
        v[3 + i] = m.corners[i].deflection_3sigma;
        v[7 + i] = m.corners[i].tire_load_3sigma;
    }
    v
}

#[test]
fn time_domain_agrees_with_frequency_domain_within_one_percent() {
    for (tracks, design) in [(Tracks::Independent, SuspensionDesign::INITIAL), (Tracks::Four, SuspensionDesign::TABLE3)] {
        let sc = CarScenario {
            duration: 600.0,
            warmup: 5.0,
            road: RoadOptions { tracks, ..Default::default() },
            ..CarScenario::for_config(CarConfig::Linear)
        };
        let seeds = 1..=16u64; // 9600 s of road
        let record = 600.0 * seeds.clone().count() as f64;
        let td = pooled(&sc, &design, seeds);
        let fd = flat(&linear_metrics(&sc, &design, RoadSpectrum::AsGenerated).unwrap());
        let fd25 = flat(&linear_metrics(&sc, &design, RoadSpectrum::Eq25).unwrap());
        let se = rms_standard_errors(&sc, &design, record).unwrap();
        let names = ["heave", "pitch", "roll", "defl 1", "defl 2", "defl 3", "defl 4", "tire 1", "tire 2", "tire 3", "tire 4"];
        for k in 0..11 {
            let dev = 100.0 * (td[k] / fd[k] - 1.0);
            println!(
                "{tracks:?} {:<7} time {:.5e}  freq {:.5e}  dev {:+.3} %  (standard error {:.3} %)  eq.25 exact {:.5e}",
                names[k],
                td[k],
                fd[k],
                dev,
                100.0 * se[k],
                fd25[k]
            );
            if tracks == Tracks::Four && k >= 3 {
                // Four independent tracks warp the car at the road's 0.01-Hz cut-off: the
                // deflection and tire load are then dominated by a slow random walk (standard
                // error 1–3 % even here; 5 s of warmup do not make it stationary).
                continue;
            }
            // The test's record is long enough for 1 % to be ≥ 3 standard errors.
            assert!(100.0 * se[k] < 0.34, "{}: record too short for the test", names[k]);
            assert!(dev.abs() < 1.0, "{tracks:?} {}: {dev:.3} %", names[k]);
            if k < 7 {
                // Body accelerations and deflections do not see the road above 100 Hz.
                assert!((fd[k] / fd25[k] - 1.0).abs() < 0.002);
            }
        }
    }
}

#[test]
fn frequency_domain_refuses_a_nonlinear_inerter() {
    let sc = CarScenario::for_config(CarConfig::Nonlinear);
    assert!(matches!(linear_metrics(&sc, &SuspensionDesign::INITIAL, RoadSpectrum::Eq25), Err(car::CarError::NotLinear(_))));
}
