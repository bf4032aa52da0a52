//! The lab on REAL measurements (tests/data/brfd-ds3: a banded rotary friction damper with
//! free play, ten sine tests at 1024 Hz; see its SOURCE.md, CC BY-SA 4.0). There is no hidden
//! truth here: the lab is held to a classic baseline computed in this test on the same files
//! (zero-phase Butterworth, central differences, plain least squares on eq. 14's terms) and to
//! honesty, never to numbers of its own.
use inerter_lab::effects::Model;
use inerter_lab::identify::{self, parse_measurement, Campaign};
#[path = "common/baseline.rs"]
mod baseline;
use baseline::{baseline, measurement_rate};

fn campaign() -> Campaign {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/brfd-ds3/steady");
    let mut names: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    names.sort();
    let tests = names
        .iter()
        .map(|p| parse_measurement(&p.file_name().unwrap().to_string_lossy(), &std::fs::read_to_string(p).unwrap()).unwrap())
        .collect();
    Campaign { tests, ..Default::default() }
}

#[test]
fn the_paper_fit_is_at_or_below_the_classic_baseline() {
    let c = campaign();
    assert_eq!(c.tests.len(), 10);
    assert!(c.tests.iter().all(|m| (measurement_rate(m) - 1024.0).abs() < 1e-3));
    let lab = identify::fit(&c, &Model::parse("paper").unwrap(), None);
    println!("lab: NRMSE {:.4}, {:?}", lab.nrmse, lab.params.iter().map(|p| (p.name.clone(), p.value)).collect::<Vec<_>>());
    // The baseline at its best over the cut-offs a user of it would try.
    for fc in [5.0, 10.0, 20.0, 50.0, 100.0] {
        let (physical, pc) = baseline(&c, fc, true);
        let (free, fcoef) = baseline(&c, fc, false);
        let e = |c: &[f64]| c.iter().map(|c| format!("{c:.3e}")).collect::<Vec<_>>().join(" ");
        println!(
            "Butterworth {fc} Hz + least squares: {physical:.4} with b, C2, C1, f0 ≥ 0 [{}]; {free:.4} unbounded [{}]",
            e(&pc),
            e(&fcoef)
        );
        assert!(lab.nrmse <= physical * (1.0 + 1e-9), "lab {:.4} above the classic baseline {physical:.4} at {fc} Hz", lab.nrmse);
        // Below the lab only by leaving physics: a negative inertance or damping.
        if free < lab.nrmse {
            assert!(fcoef[..4].iter().any(|c| *c < 0.0), "an unbounded baseline below the lab with physical values: {fcoef:?}");
        }
    }
}

/// The diagnosis of the real campaign is honest: not adequate above its floor, its first
/// suggestion lowers the held-out error, and a proposal (if any) is one a person would write.
#[test]
fn the_diagnosis_of_real_data_is_honest() {
    let c = campaign();
    let d = identify::diagnose(&c, &Model::parse("paper").unwrap(), None, &mut |_, _| {});
    println!("{:?}: NRMSE {:.4} (held out {:.4}), floor {:.5}", d.status, d.fit.nrmse, d.fit.heldout_nrmse, d.noise_floor);
    for s in &d.suggestions {
        println!("  {}: NRMSE {:.4}, held out {:.4}, ΔBIC {:.0}", s.effect, s.nrmse, s.heldout_nrmse, s.delta_bic);
    }
    let level = identify::verdict::LEVEL_FACTOR;
    assert!(!d.adequate || d.fit.nrmse <= level * d.noise_floor, "adequate at {:.4} against the floor {:.5}", d.fit.nrmse, d.noise_floor);
    if let Some(s) = d.suggestions.first() {
        assert!(s.heldout_nrmse < d.fit.heldout_nrmse, "{} does not lower the held-out error", s.effect);
        assert!(!s.adequate_after || s.nrmse <= level * d.noise_floor);
    }
    if let Some(p) = d.signature.as_ref().and_then(|s| s.proposal.as_ref()) {
        assert!(p.terms.len() <= 4 && p.force_shares.iter().all(|s| *s <= 3.0), "{p:?}");
    }
}
