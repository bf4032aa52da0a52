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

/// README ("Where the paper does not reproduce") states these numbers; they are what
/// `inerter-lab car --audit --calibrated` prints (seeds 1–8, 25-s records, dt = 2 ms). Each
/// stated value must stay within two standard errors of the recomputed mean over the seeds
/// (std/√8): a change of the model larger than the seed-to-seed noise fails here, and the
/// README is then updated from that command.
#[test]
fn readme_claims_on_the_calibrated_road() {
    let base = CarScenario { road: audit::paper_calibrated(RoadOptions::default()), ..Default::default() };
    assert_eq!((base.duration, base.dt), (25.0, 2e-3), "the README's record length and step");
    let seeds: Vec<u64> = (1..=8).collect();
    let a = audit::paper_audit(&base, &seeds, &mut |_| {}).unwrap();
    let sem = |std: f64| std / (seeds.len() as f64).sqrt();
    // Table 4's linear and nonlinear columns: largest deviation 5.2 % (roll, linear); fit error 2.6 %.
    let mut cell_sem_pct = Vec::new();
    for row in &a.rows {
        for c in &row.cells[..2] {
            let s = 100.0 * sem(c.lab.std) / c.paper;
            assert!(c.deviation_pct.abs() <= 5.2 + 2.0 * s, "{}: {:+.1} % ± {s:.1}", row.quantity, c.deviation_pct);
            cell_sem_pct.push(s);
        }
    }
    let worst_sem = cell_sem_pct.iter().cloned().fold(0.0, f64::max);
    assert!((a.fit_error_pct - 2.6).abs() <= 2.0 * worst_sem, "fit error {:.2} %", a.fit_error_pct);
    // The nonlinear inerter is worse: heave +10.9 %, pitch +10.5 %, roll +8.6 %.
    for (claim, stated) in a.claims[..3].iter().zip([10.9, 10.5, 8.6]) {
        let s = sem(claim.lab_pct.std);
        assert!(claim.direction_reproduced, "{}", claim.text);
        assert!(
            (claim.lab_pct.mean - stated).abs() <= 2.0 * s,
            "{}: lab {:+.2} ± {s:.2} %, README {stated}",
            claim.text,
            claim.lab_pct.mean
        );
    }
    // Table 3's design is not better than the initial design (its change is within ±2 %).
    for claim in &a.claims[3..] {
        let s = sem(claim.lab_pct.std);
        assert!(!claim.direction_reproduced && claim.lab_pct.mean.abs() <= 2.0 + 2.0 * s, "{}: {:+.2} %", claim.text, claim.lab_pct.mean);
    }
}
