//! A campaign of one record (a rig that ran one long test) still gets held-out evidence:
//! contiguous time blocks held out in turn, with gaps (SYNTHETIC record made here with
//! `bench::simulate`: the paper's device plus a one-direction damper c·(ẋ + |ẋ|), 5 N noise).
use inerter_lab::bench::{self, BenchTest, Noise, Wave};
use inerter_lab::effects::Model;
use inerter_lab::identify::{self, Campaign, Measurement};
use inerter_lab::inerter::Geometry;

fn one_record() -> Campaign {
    let custom = "asym=c*(v+abs(v))".to_string();
    let truth = Model::parse_with("paper,asym", std::slice::from_ref(&custom)).unwrap();
    let mut p = truth.prior(&Geometry::default().derive().unwrap());
    truth.set_param(&mut p, "asym.c", 1500.0).unwrap();
    let test = BenchTest { wave: Wave::Sine, freq: 0.5, amp: 0.01, duration: 12.0, rate: 1000.0 };
    let r = bench::simulate(&test, &truth, &p, &Noise { force: 5.0, displacement: 0.0, seed: 3 }).unwrap();
    Campaign { tests: vec![Measurement::from_arrays("sine-0.5hz.csv", r.t, r.x, r.force).unwrap()], ..Default::default() }
}

#[test]
fn held_out_blocks_of_one_record() {
    let c = one_record();
    let paper = identify::fit(&c, &Model::parse("paper").unwrap(), None);
    let right = identify::fit(&c, &Model::parse_with("paper,asym", &["asym=c*(v+abs(v))".to_string()]).unwrap(), None);
    println!(
        "paper: {:.5} held out {:.5}; with asym: {:.5} held out {:.5}",
        paper.nrmse, paper.heldout_nrmse, right.nrmse, right.heldout_nrmse
    );
    for r in [&paper, &right] {
        assert!(r.heldout_nrmse.is_finite() && r.heldout_nrmse >= 0.98 * r.nrmse, "{} {}", r.nrmse, r.heldout_nrmse);
        assert_eq!(r.tests[0].heldout_nrmse, r.heldout_nrmse);
    }
    // The right model predicts the held-out blocks near its in-sample error, and far better.
    assert!(right.heldout_nrmse <= 1.2 * right.nrmse && right.heldout_nrmse < 0.5 * paper.heldout_nrmse);
}
