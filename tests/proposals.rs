//! The probe regression's proposal on SYNTHETIC campaigns (made here with `bench::simulate`,
//! the paper's model plus a user-written term, 5 N force noise): what a person would write.
//! - at most `MAX_TERMS` terms, none with an RMS over 3× the force's, none cancelling;
//! - on an uncentred stroke (x ≥ 0, where |x| ≡ x and x·|x| ≡ x²) no collinear pair;
//! - the hidden term's coefficient within 4 of its standard errors of the value that made it.
use inerter_lab::bench::{self, BenchTest, Noise, Wave};
use inerter_lab::effects::Model;
use inerter_lab::identify::fit::{model_force, prepare};
use inerter_lab::identify::noise::residuals;
use inerter_lab::identify::sparse::{propose, Proposal, MAX_TERMS};
use inerter_lab::identify::{Campaign, Measurement};
use inerter_lab::inerter::Geometry;

/// Three sine tests of the paper's device plus `custom` (NAME=EXPR with its parameter
/// values in `set`); x read `offset` m from the stroke's centre. The proposal for the
/// residual against the paper's model at the values that made the data.
fn proposal_for(custom: &str, set: &[(&str, f64)], offset: f64) -> Option<Proposal> {
    let truth = Model::parse_with(&format!("paper,{}", custom.split('=').next().unwrap()), &[custom.to_string()]).unwrap();
    let derived = Geometry::default().derive().unwrap();
    let mut p = truth.prior(&derived);
    for (name, v) in set {
        truth.set_param(&mut p, name, *v).unwrap();
    }
    let tests = [(1.0, 0.01), (3.0, 0.008), (6.0, 0.005)]
        .iter()
        .enumerate()
        .map(|(k, &(freq, amp))| {
            let test = BenchTest { wave: Wave::Sine, freq, amp, duration: 3.0, rate: 1000.0 };
            let r = bench::simulate(&test, &truth, &p, &Noise { force: 5.0, displacement: 0.0, seed: 7 + k as u64 }).unwrap();
            Measurement::from_arrays(&format!("sine-{freq}hz.csv"), r.t, r.x.iter().map(|x| x + offset).collect(), r.force).unwrap()
        })
        .collect();
    let tests = prepare(&Campaign { tests, ..Default::default() });
    let paper = Model::parse("paper").unwrap();
    let res = residuals(&tests, &model_force(&paper, &paper.prior(&derived), &tests, true));
    let force_rms = {
        let f: Vec<f64> = tests.iter().flat_map(|s| s.full.f.iter().copied()).collect();
        (f.iter().map(|v| v * v).sum::<f64>() / f.len() as f64).sqrt()
    };
    let prop = propose(&tests, &res, None, &["paper"]);
    if let Some(p) = &prop {
        println!("{custom}: {} (force shares {:?}, se {:?})", p.definition, p.force_shares, p.std_errors);
        assert!(p.terms.len() <= MAX_TERMS && !p.terms.is_empty(), "{p:?}");
        assert_eq!((p.coefficients.len(), p.std_errors.len(), p.force_shares.len()), (p.terms.len(), p.terms.len(), p.terms.len()));
        assert!(p.force_shares.iter().all(|s| *s <= 3.0), "a term over 3× the force: {p:?}");
        assert!(force_rms > 0.0);
        // The definition is one the lab's own parser takes.
        Model::parse_with("paper,probe", &[p.definition.clone()]).unwrap();
    }
    prop
}

fn coefficient(p: &Proposal, term: &str) -> (f64, f64) {
    let i = p.terms.iter().position(|t| t == term).unwrap_or_else(|| panic!("{term} not in {:?}", p.terms));
    (p.coefficients[i], p.std_errors[i])
}

#[test]
fn asymmetric_damping_is_proposed_as_abs_v() {
    // c·(v + |v|): damping in one direction only; v itself is the paper's (C2), kept beside.
    let p = proposal_for("asym=c*(v+abs(v))", &[("asym.c", 1500.0)], 0.0).expect("a proposal");
    let (c, se) = coefficient(&p, "abs(v)");
    assert!((c - 1500.0).abs() <= 4.0 * se.max(1.0), "{c} ± {se}");
}

#[test]
fn an_uncentred_stroke_gets_no_collinear_pair() {
    // A one-sided spring k·x² on a stroke read from 12 mm off its centre (x ≥ 0 throughout).
    let p = proposal_for("gas=k*(x+0.012)^2", &[("gas.k", 4.0e6)], 0.012).expect("a proposal");
    for (a, b) in [("x", "abs(x)"), ("x^2", "x*abs(x)")] {
        assert!(!(p.terms.iter().any(|t| t == a) && p.terms.iter().any(|t| t == b)), "{a} and {b} together: {:?}", p.terms);
    }
    assert!(p.terms.iter().any(|t| t == "x^2" || t == "x*abs(x)"), "{:?}", p.terms);
}

/// The backticked words inside `proposal` {…} in docs/contract.md.
fn contract_proposal_fields() -> std::collections::BTreeSet<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/contract.md")).unwrap();
    let from = text.find("`proposal` {").expect("the contract lists the proposal's fields") + "`proposal` {".len();
    let inner = &text[from..from + text[from..].find('}').unwrap()];
    inner.split('`').skip(1).step_by(2).map(str::to_string).collect()
}

#[test]
fn a_proposal_has_the_contracts_fields() {
    let p = proposal_for("asym=c*(v+abs(v))", &[("asym.c", 1500.0)], 0.0).expect("a proposal");
    let v = serde_json::to_value(&p).unwrap();
    let keys: std::collections::BTreeSet<String> = v.as_object().unwrap().keys().cloned().collect();
    assert_eq!(keys, contract_proposal_fields());
}

#[test]
fn nothing_to_propose_in_noise() {
    assert!(proposal_for("none=z*x", &[("none.z", 0.0)], 0.0).is_none());
}
