//! The diagnosis in three stages (base fit, one candidate at a time, assembly), as the page's
//! worker pool runs it, gives the same Diagnosis as `identify::diagnose` in one place: with
//! the base rebuilt from a copy of its fit (what a pool worker receives), candidates evaluated
//! in reverse order and a custom effect among them. Synthetic campaigns (samples.rs).
use inerter_lab::effects::Model;
use inerter_lab::identify::{self, samples, Campaign, Candidate, DiagnosisBase, FitReport};

fn split(c: &Campaign, model: &Model) -> identify::Diagnosis {
    let base = DiagnosisBase::new(c, model, None, &mut |_, _| {});
    // A pool worker gets the fit (a copy of the data) and prepares the campaign itself.
    let sent: FitReport = base.fit.clone();
    let remote = DiagnosisBase::from_fit(c, model, None, sent);
    let ids = base.candidates();
    let mut cands: Vec<(usize, Candidate)> = ids.iter().enumerate().rev().map(|(i, id)| (i, remote.evaluate(id))).collect();
    cands.sort_by_key(|(i, _)| *i);
    let signature = remote.signature();
    identify::assemble(base, cands.into_iter().map(|(_, c)| c).collect(), signature, &mut |_, _| {})
}

/// Equal as data (NaN held-out errors compare equal through JSON, where they are null).
fn same(a: &identify::Diagnosis, b: &identify::Diagnosis) -> bool {
    serde_json::to_string(a).unwrap() == serde_json::to_string(b).unwrap()
}

#[test]
fn split_diagnosis_equals_the_single_thread_one() {
    let c = samples::campaign("mystery-a").expect("sample");
    let model = Model::parse_with("paper", &["gas=k*x+k3*x^3, k3~1e7".to_string()]).unwrap();
    let whole = identify::diagnose(&c, &model, None, &mut |_, _| {});
    assert!(whole.candidates.iter().any(|k| k.effect == "gas"), "the custom effect is a candidate");
    let parts = split(&c, &model);
    assert!(same(&whole, &parts), "split diagnosis differs:\n{}\nvs\n{}", whole.verdict, parts.verdict);
}

#[test]
fn split_diagnosis_equals_on_a_link_campaign() {
    let c = samples::campaign("mystery-g").expect("sample");
    let model = Model::parse("paper").unwrap();
    let whole = identify::diagnose(&c, &model, None, &mut |_, _| {});
    assert!(same(&whole, &split(&c, &model)));
}
