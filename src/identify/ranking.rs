//! The candidates of a diagnosis in order ([`super::diagnose::assemble`]): effects whose
//! fitted law is another's, the ranking by ΔBIC with those equally good, the pairs the data
//! cannot separate, and the suggestions.
use super::diagnose::{Candidate, Indistinguishable, Status, Suggestion, EQUAL_NRMSE};
use crate::effects::Model;

/// An effect whose fitted law is another's (backlash with no gap is a series spring): the
/// two cannot be told apart. (candidate, the other, why)
pub(super) fn same_laws(model: &Model, cands: &[Candidate]) -> Vec<(String, String, &'static str)> {
    cands
        .iter()
        .filter_map(|c| {
            let e = model.known_effect(&c.effect)?;
            let own: Vec<f64> = c.fit.params.iter().filter(|p| p.effect == c.effect).map(|p| p.value).collect();
            e.same_law_as(&own).map(|(o, why)| (c.effect.clone(), o.to_string(), why))
        })
        .collect()
}

/// Best (lowest ΔBIC) first, each earning candidate with those it cannot be told from: the
/// same law, or earning within [`EQUAL_NRMSE`] of it.
pub(super) fn rank(cands: &mut [Candidate], same_law: &[(String, String, &'static str)]) {
    for c in cands.iter_mut() {
        for (a, o, _) in same_law {
            if *a == c.effect && c.earns {
                c.equally_good_with.push(o.clone());
            }
        }
    }
    crate::sorting::sort_by_f64(cands, |c| c.delta_bic);
    // Equally good: earning candidates within EQUAL_NRMSE of each other.
    let snapshot: Vec<(String, f64, bool)> = cands.iter().map(|c| (c.effect.clone(), c.nrmse, c.earns)).collect();
    for c in cands.iter_mut() {
        if !c.earns {
            continue;
        }
        for (id, n, e) in &snapshot {
            if *e && *id != c.effect && (n / c.nrmse - 1.0).abs() <= EQUAL_NRMSE && !c.equally_good_with.contains(id) {
                c.equally_good_with.push(id.clone());
            }
        }
        for (a, o, _) in same_law {
            if *o == c.effect && snapshot.iter().any(|(id, _, e)| id == a && *e) && !c.equally_good_with.contains(a) {
                c.equally_good_with.push(a.clone());
            }
        }
    }
}

/// Pairs the data cannot separate: effects of the model confounded by nature, a candidate's
/// parameter correlated with another's, and candidates that fit equally well.
pub(super) fn indistinguishable(model: &Model, cands: &[Candidate], same_law: &[(String, String, &'static str)]) -> Vec<Indistinguishable> {
    let mut indist = Vec::new();
    for e in model.effects() {
        if let Some((other, why)) = e.confounded_with() {
            indist.push(Indistinguishable { a: e.info().id.into(), b: other.into(), why: why.into() });
        }
    }
    for c in cands {
        let new: Vec<String> = c.fit.params.iter().filter(|p| p.effect == c.effect).map(|p| p.name.clone()).collect();
        for corr in &c.fit.correlations {
            let (mine, other) = if new.contains(&corr.a) && !new.contains(&corr.b) {
                (&corr.a, &corr.b)
            } else if new.contains(&corr.b) && !new.contains(&corr.a) {
                (&corr.b, &corr.a)
            } else {
                continue;
            };
            let other_eff = c.fit.params.iter().find(|p| &p.name == other).map(|p| p.effect.clone()).unwrap_or_default();
            indist.push(Indistinguishable {
                a: c.effect.clone(),
                b: other_eff.clone(),
                why: format!("with {} added, {mine} and {other} ({other_eff}) are correlated at {:+.2} on these tests", c.effect, corr.r),
            });
        }
        for o in &c.equally_good_with {
            if c.effect < *o {
                let law = same_law.iter().find(|(a, b, _)| (a == &c.effect && b == o) || (a == o && b == &c.effect));
                let why = if let Some((_, _, why)) = law {
                    why.to_string()
                } else {
                    format!(
                        "both bring the NRMSE to within {:.0} % of each other; a test that separates them is needed",
                        EQUAL_NRMSE * 100.0
                    )
                };
                indist.push(Indistinguishable { a: c.effect.clone(), b: o.clone(), why });
            }
        }
    }
    indist
}

/// The earning candidates, best first, when one is the missing effect.
pub(super) fn suggestions(cands: &[Candidate], status: Status) -> Vec<Suggestion> {
    cands
        .iter()
        .filter(|c| c.earns && status == Status::MissingEffect)
        .map(|c| Suggestion {
            effect: c.effect.clone(),
            nrmse: c.nrmse,
            heldout_nrmse: c.heldout_nrmse,
            adequate_after: c.adequate_after,
            evidence: c.evidence.clone(),
            delta_bic: c.delta_bic,
            equally_good_with: c.equally_good_with.clone(),
            definition: c.definition.clone(),
        })
        .collect()
}
