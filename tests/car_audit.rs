//! Paper audit (Table 4) and the paper-calibrated road preset.
use inerter_lab::car::audit::{self, TABLE4};
use inerter_lab::car::{CarScenario, RoadOptions};

#[test]
fn the_papers_percentages_follow_from_its_table4() {
    for q in 0..3 {
        let worse = 100.0 * (TABLE4[q][1] / TABLE4[q][0] - 1.0);
        let better = 100.0 * (1.0 - TABLE4[q][2] / TABLE4[q][1]);
        assert!((worse - audit::CLAIM_NONLINEAR_WORSE_PCT[q]).abs() < 0.1, "{q}: {worse}");
        assert!((better - audit::CLAIM_OPTIMIZED_BETTER_PCT[q]).abs() < 0.1, "{q}: {better}");
    }
}

#[test]
fn audit_has_every_cell_and_claim() {
    let sc = CarScenario { duration: 5.0, ..Default::default() };
    let mut calls = 0;
    let a = audit::paper_audit(&sc, &[1, 2], &mut |_| calls += 1).unwrap();
    assert_eq!(calls, 6);
    assert_eq!(a.rows.len(), 3);
    assert_eq!(a.claims.len(), 6);
    for row in &a.rows {
        for c in &row.cells {
            assert_eq!(c.lab.n, 2);
            assert!(c.lab.mean > 0.0 && c.lab.std >= 0.0);
            assert!((c.deviation_pct - 100.0 * (c.lab.mean / c.paper - 1.0)).abs() < 1e-9);
        }
    }
    // The literal road is several times the paper's Table 4.
    assert!(a.rows[0].cells[0].deviation_pct > 100.0);
}

/// The preset is a minimum of the calibration error in the gain (±15 %), on 4 seeds.
#[test]
fn calibrated_preset_is_a_local_minimum() {
    let base = CarScenario { road: audit::paper_calibrated(RoadOptions::default()), ..Default::default() };
    let seeds = [1, 2, 3, 4];
    let g = audit::PAPER_CALIBRATED_GAIN;
    let e = |gain: f64| audit::calibration_error(&base, audit::PAPER_CALIBRATED_TRACKS, gain, &seeds).unwrap();
    let (lo, mid, hi) = (e(g / 1.15), e(g), e(g * 1.15));
    assert!(mid <= lo && mid <= hi, "{lo} {mid} {hi}");
}
