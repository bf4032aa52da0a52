//! Stage 3's forward steps of a diagnosis, tried after every single candidate
//! ([`super::diagnose::assemble`]): the custom effects with state of [`TEMPLATES`] when the
//! residual shows memory of its path, and pairs of candidates when no single one earns.
use super::diagnose::{Candidate, DiagnosisBase};
use super::signature::{self, Signature};
use crate::effects::custom::{self, TEMPLATES};
use crate::effects::Effect;

/// Least share of the excess over the floor (variance) a candidate must explain alone to be
/// paired: a part of the misfit, not noise.
pub const PAIR_SHARE: f64 = 0.1;
/// How many of the candidates that explain most are paired (at most 3 pairs).
pub const PAIR_TOP: usize = 3;

impl DiagnosisBase {
    /// When the residual's signature is led by the travel since the last reversal (a force with
    /// memory of its path, which no memoryless candidate holds): each custom effect with state of
    /// [`TEMPLATES`] the model does not know yet, fitted and judged like any candidate (its
    /// definition kept for the suggestion). None otherwise.
    pub fn memory_candidates(&self, signature: &Signature, progress: &mut dyn FnMut(f64, &str)) -> Vec<Candidate> {
        if !signature::shows_memory(signature) {
            return Vec::new();
        }
        let mut out = Vec::new();
        for (k, (name, text)) in TEMPLATES.iter().enumerate() {
            progress(
                0.9 + 0.02 * k as f64,
                &format!("trying the {name} template: the residual follows the travel since the last reversal"),
            );
            // One the user defined under the template's name is left to the user's.
            let Ok(id) = custom::define(text).map(|e| e.info().id) else { continue };
            if self.model.customs().iter().any(|k| k.info().id == id) {
                continue;
            }
            let Ok(knowing) = self.model.knowing(text) else { continue };
            let mut c = self.evaluate_in(&knowing, id, &[], &mut |_| {});
            c.evidence = format!(
                "Tried because the residual follows the travel since the last reversal (a force with memory of its path): the {name} template, {text}. {}",
                c.evidence
            );
            c.definition = Some(text.to_string());
            out.push(c);
        }
        out
    }

    /// A forward step over pairs (issue 23): the [`PAIR_TOP`] library candidates that explain
    /// most of the excess over the floor alone (each at least [`PAIR_SHARE`]), fitted two at a
    /// time from their single fits and judged against the base like one candidate, named
    /// `A,B`. Two effects that replace each other, or two links, are not a pair. Tried by the
    /// diagnosis only when no single candidate earns.
    pub fn pair_candidates(&self, singles: &[Candidate], progress: &mut dyn FnMut(f64, &str)) -> Vec<Candidate> {
        let mut top: Vec<&Candidate> =
            singles.iter().filter(|c| c.definition.is_none() && !c.effect.contains(',') && c.explained_excess >= PAIR_SHARE).collect();
        crate::sorting::sort_by_f64_desc(&mut top, |c| c.explained_excess);
        top.truncate(PAIR_TOP);
        let own = |c: &Candidate| -> Vec<(String, f64)> {
            c.fit.params.iter().filter(|p| p.effect == c.effect).map(|p| (p.name.clone(), p.value)).collect()
        };
        let mut out = Vec::new();
        for i in 0..top.len() {
            for j in i + 1..top.len() {
                let (a, b) = (top[i], top[j]);
                let with_a = self.model.with(&a.effect);
                let both = with_a.with(&b.effect);
                if !(both.contains(&a.effect) && both.contains(&b.effect)) {
                    continue;
                }
                progress(0.95, &format!("no single effect earns: trying {} and {} together", a.effect, b.effect));
                let warm: Vec<(String, f64)> = own(a).into_iter().chain(own(b)).collect();
                let mut c = self.evaluate_in(&with_a, &b.effect, &warm, &mut |_| {});
                c.effect = format!("{},{}", a.effect, b.effect);
                c.title = format!("{} and {}", a.title, b.title);
                let fitted: Vec<String> = c
                    .fit
                    .params
                    .iter()
                    .filter(|p| p.effect == a.effect || p.effect == b.effect)
                    .map(|p| format!("{} = {:.4e} ± {:.2e} {}", p.name, p.value, p.std_error, p.unit))
                    .collect();
                c.evidence = format!(
                    "No single effect earns: alone, {} explains {:.0} % of the error above the noise floor and {} {:.0} %. Together they explain {:.0} %, lowering the NRMSE from {:.4} to {:.4} (noise floor {:.4}); the fit finds {}.",
                    a.effect,
                    100.0 * a.explained_excess,
                    b.effect,
                    100.0 * b.explained_excess,
                    100.0 * c.explained_excess,
                    self.fit.nrmse,
                    c.nrmse,
                    self.fit.noise_floor,
                    fitted.join(", ")
                );
                out.push(c);
            }
        }
        out
    }
}
