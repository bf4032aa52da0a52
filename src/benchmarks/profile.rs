//! Where a diagnosis spends its time (issue 25): every stage of [`crate::identify::diagnose`]
//! run one after the other on one thread and timed by a [`Clock`], on any host (native, Node,
//! a browser's page thread), so the hosts are profiled on the same work. The stages are the
//! diagnosis's own code, cut by its `lap` calls ([`DiagnosisBase::from_prepared_laps`],
//! [`DiagnosisBase::evaluate_laps`]): nothing is timed that a diagnosis does not run.
use super::Clock;
use crate::effects::Model;
use crate::identify::diagnose::{assemble, DiagnosisBase};
use crate::identify::session::{Answer, Task};
use crate::identify::{fit, Campaign};
use serde::Serialize;

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct DiagnosisProfile {
    pub campaign: String,
    pub tests: usize,
    pub samples: usize,
    /// The diagnosis's status (the same as [`crate::identify::diagnose`]'s: every task is pure).
    pub status: String,
    pub total_s: f64,
    /// Every stage in the order run: `derivatives`, `base: fit`, …, `candidate backlash: fit`,
    /// …, `signature`, `assemble`.
    pub stages: Vec<StageTime>,
    /// Each candidate's stages summed, slowest first.
    pub candidates: Vec<StageTime>,
    /// The stages summed by what they do over the base and every candidate (`candidate fits`,
    /// `held-out folds`, `noise floor`, …), largest first.
    pub by_kind: Vec<StageTime>,
}

/// What a stage of [`profile_diagnosis`] does, for [`DiagnosisProfile::by_kind`].
fn kind(stage: &str) -> &str {
    let (whose, lap) = stage.split_once(": ").unwrap_or(("", stage));
    match (whose, lap) {
        ("base", "fit") => "baseline fit",
        (_, "fit") => "candidate fits",
        (_, "held-out") => "held-out folds",
        (_, "forces") => "model forces and errors",
        (_, "loops") => "equivalent b and c per test",
        ("", other) => other,
        (_, other) => other,
    }
}

/// Stages timed one after the other: each lasts from the previous mark to its own.
struct Stopwatch<'a> {
    clock: &'a dyn Clock,
    last: f64,
    stages: Vec<StageTime>,
}

impl Stopwatch<'_> {
    fn mark_at(&mut self, stage: String, now: f64) {
        self.stages.push(StageTime { stage, seconds: now - self.last });
        self.last = now;
    }
    fn mark(&mut self, stage: &str) {
        let now = self.clock.now();
        self.mark_at(stage.to_string(), now);
    }
    /// Marks the laps a diagnosis step called (`prefix: lap`), each at the time it was called.
    fn laps<T>(&mut self, prefix: &str, step: impl FnOnce(&mut dyn FnMut(&'static str)) -> T) -> T {
        let clock = self.clock;
        let mut laps: Vec<(&'static str, f64)> = Vec::new();
        let out = step(&mut |l| laps.push((l, clock.now())));
        for (l, t) in laps {
            self.mark_at(format!("{prefix}: {l}"), t);
        }
        out
    }
}

/// Profiles the diagnosis of `campaign` with `model` (no geometry), stage by stage.
pub fn profile_diagnosis(name: &str, campaign: &Campaign, model: &Model, clock: &dyn Clock) -> DiagnosisProfile {
    let t_start = clock.now();
    let mut sw = Stopwatch { clock, last: t_start, stages: Vec::new() };
    let tests = fit::prepare(campaign);
    sw.mark("derivatives");
    let samples = tests.iter().map(|t| t.full.len()).sum();
    let base = sw.laps("base", |lap| DiagnosisBase::from_prepared_laps(tests, model, None, lap));
    let cands = base.candidates().iter().map(|id| sw.laps(&format!("candidate {id}"), |lap| base.evaluate_laps(id, lap))).collect();
    let signature = match Task::Signature.run(&base) {
        Answer::Signature(s) => s.map(|s| *s),
        Answer::Candidate(..) => None,
    };
    sw.mark("signature");
    let d = assemble(base, cands, signature, &mut |_, _| {});
    sw.mark("assemble (ranking, verdict, sparse proposal when unexplained)");
    let stages = sw.stages;
    let total_s = clock.now() - t_start;
    let summed = |key: &dyn Fn(&str) -> Option<String>| {
        let mut out: Vec<StageTime> = Vec::new();
        for s in &stages {
            let Some(k) = key(&s.stage) else { continue };
            match out.iter_mut().find(|o| o.stage == k) {
                Some(o) => o.seconds += s.seconds,
                None => out.push(StageTime { stage: k, seconds: s.seconds }),
            }
        }
        crate::sorting::sort_by_f64_desc(&mut out, |s| s.seconds);
        out
    };
    let candidates = summed(&|s| s.strip_prefix("candidate ").and_then(|r| r.split_once(": ")).map(|(id, _)| id.to_string()));
    let by_kind = summed(&|s| Some(kind(s).to_string()));
    DiagnosisProfile {
        campaign: name.to_string(),
        tests: campaign.tests.len(),
        samples,
        status: d.status.as_str().to_string(),
        total_s,
        stages,
        candidates,
        by_kind,
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;
    use crate::identify::samples::custom;

    /// A clock that advances 1 s per reading: every stage then takes a whole number of
    /// readings, so the sums can be checked exactly.
    struct Ticks(std::cell::Cell<f64>);
    impl Clock for Ticks {
        fn now(&self) -> f64 {
            self.0.set(self.0.get() + 1.0);
            self.0.get()
        }
    }

    #[test]
    fn the_profile_runs_the_diagnosis_and_its_stages_add_up() {
        let c = custom(Some(crate::effects::stribeck::ID), &[("fs", 650.0), ("vs", 0.004)], 400.0, 0.25, (2.0, 1e-6), 3);
        let model = Model::parse("paper").unwrap();
        let p = profile_diagnosis("friction with a breakaway peak", &c, &model, &Ticks(Default::default()));
        let d = crate::identify::diagnose(&c, &model, None, &mut |_, _| {});
        assert_eq!(p.status, d.status.as_str(), "the profile diagnoses as the diagnosis does");
        let ids = crate::identify::diagnose::candidates_for(&model.for_tests(c.tests.len()));
        assert_eq!(p.candidates.len(), ids.len(), "every candidate is profiled");
        // Five laps per candidate at least (fit, forces, standard errors, noise floor, loops, …).
        for id in &ids {
            let n = p.stages.iter().filter(|s| s.stage.starts_with(&format!("candidate {id}: "))).count();
            assert!(n >= 5, "{id}: {n} stages");
        }
        let sum: f64 = p.stages.iter().map(|s| s.seconds).sum();
        assert!((sum - p.total_s).abs() < 1.5, "stages {sum} s against total {} s", p.total_s);
        let kinds: f64 = p.by_kind.iter().map(|s| s.seconds).sum();
        assert_eq!(kinds, sum, "by kind sums the same stages");
        assert!(p.by_kind.windows(2).all(|w| w[0].seconds >= w[1].seconds), "largest first");
        for k in ["derivatives", "baseline fit", "candidate fits", "noise floor", "signature"] {
            assert!(p.by_kind.iter().any(|s| s.stage == k), "{k} missing from {:?}", p.by_kind);
        }
    }
}
