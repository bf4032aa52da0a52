//! A diagnosis, its steps written once: stage 1 fits the current model ([`DiagnosisBase`]),
//! stage 2 runs one task per candidate and one for the residual's signature, stage 3 assembles
//! the verdict ([`assemble`]). A [`Session`] holds stage 2 in progress — what has been handed
//! out, what is in — and where the tasks run is a parameter ([`Executor`]): one after the other,
//! over rayon's threads, or handed out to a [`Pool`] of workers (the page's Web Workers; threads
//! in the tests). The page, whose workers answer by message, drives the same session step by
//! step ([`Session::next_task`], [`Session::receive`], [`Session::finish`]). Every task is pure,
//! so every executor gives the same diagnosis.
use super::diagnose::{assemble, Candidate, Diagnosis, DiagnosisBase};
use super::signature::Signature;
use super::Campaign;
use crate::effects::Model;
use crate::inerter::Geometry;
use crate::InputError;

/// One task of stage 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Task {
    /// Candidate `i` of [`DiagnosisBase::candidates`] fitted on top ([`DiagnosisBase::evaluate`]).
    Candidate(usize),
    /// What the current model's residual follows ([`DiagnosisBase::signature`]).
    Signature,
}

/// A task's result.
#[derive(Clone, Debug)]
pub enum Answer {
    Candidate(usize, Box<Candidate>),
    Signature(Option<Box<Signature>>),
}

impl Task {
    /// The task done on `base` (where it runs: here, a thread or a pool worker holding a copy).
    pub fn run(self, base: &DiagnosisBase) -> Answer {
        match self {
            Task::Candidate(i) => Answer::Candidate(i, Box::new(base.evaluate(base.candidates()[i]))),
            Task::Signature => Answer::Signature(base.signature().map(Box::new)),
        }
    }
}

/// Workers that take tasks and answer them, in any order.
pub trait Pool {
    /// How many tasks it works on at once.
    fn workers(&self) -> usize;
    fn send(&mut self, task: Task);
    /// The next answer (waits for one); None when the pool has failed.
    fn recv(&mut self) -> Option<Answer>;
}

/// Where stage 2 runs.
pub enum Executor<'a> {
    /// One task after the other, with progress per candidate (the browser's worker alone).
    Serial,
    /// Every task at once over rayon's threads (native).
    #[cfg(not(target_arch = "wasm32"))]
    Rayon,
    /// Handed out one at a time to a pool, the slowest first ([`DiagnosisBase::stage2_order`]).
    Pool(&'a mut dyn Pool),
}

impl Default for Executor<'_> {
    /// Rayon natively, serial in wasm.
    fn default() -> Self {
        #[cfg(not(target_arch = "wasm32"))]
        return Executor::Rayon;
        #[cfg(target_arch = "wasm32")]
        return Executor::Serial;
    }
}

/// Stage 2 of one diagnosis in progress.
pub struct Session {
    base: DiagnosisBase,
    ids: Vec<&'static str>,
    /// The tasks in the order they are handed out.
    order: Vec<Task>,
    slots: Vec<Option<Candidate>>,
    /// The residual's signature: None while out, Some(None) when the model needs none.
    signature: Option<Option<Signature>>,
    handed: usize,
}

impl Session {
    /// Stage 2 of the diagnosis whose stage 1 is `base`.
    pub fn new(base: DiagnosisBase) -> Session {
        let ids = base.candidates();
        let order = base.stage2_order().into_iter().map(|t| t.map_or(Task::Signature, Task::Candidate)).collect();
        let slots = vec![None; ids.len()];
        // An adequate model reads no signature (nothing to hand out).
        let signature = (!base.needs_signature()).then_some(None);
        Session { base, ids, order, slots, signature, handed: 0 }
    }

    pub fn base(&self) -> &DiagnosisBase {
        &self.base
    }

    /// The next task to hand out, slowest first; None when all are out.
    pub fn next_task(&mut self) -> Option<Task> {
        let task = *self.order.get(self.handed)?;
        self.handed += 1;
        Some(task)
    }

    /// Files an answer; returns (candidates in, candidates) for progress.
    pub fn receive(&mut self, answer: Answer) -> (usize, usize) {
        match answer {
            Answer::Candidate(i, c) => {
                if let Some(s) = self.slots.get_mut(i) {
                    *s = Some(*c);
                }
            }
            Answer::Signature(s) => self.signature = Some(s.map(|s| *s)),
        }
        (self.slots.iter().filter(|s| s.is_some()).count(), self.slots.len())
    }

    /// How many candidates are tried.
    pub fn candidate_count(&self) -> usize {
        self.ids.len()
    }

    /// The id of candidate `i`.
    pub fn effect(&self, i: usize) -> &str {
        self.ids.get(i).copied().unwrap_or("")
    }

    /// Whether every answer is in.
    pub fn done(&self) -> bool {
        self.signature.is_some() && self.slots.iter().all(|s| s.is_some())
    }

    /// Stage 3, once [`Session::done`].
    pub fn finish(self, progress: &mut dyn FnMut(f64, &str)) -> Diagnosis {
        let cands: Vec<Candidate> = self.slots.into_iter().map(|c| c.expect("finish after done")).collect();
        assemble(self.base, cands, self.signature.flatten(), progress)
    }

    /// Stage 2 on `executor`, then stage 3. Progress from 0.1 to 0.95 over stage 2.
    pub fn run(mut self, executor: Executor, progress: &mut dyn FnMut(f64, &str)) -> Diagnosis {
        match executor {
            Executor::Serial => {
                let n = self.ids.len();
                for i in 0..n {
                    progress(0.1 + 0.85 * i as f64 / n as f64, &format!("fitting the model + {}", self.ids[i]));
                    let a = Task::Candidate(i).run(&self.base);
                    self.receive(a);
                }
                progress(0.95, "reading what the residual follows");
                let a = Task::Signature.run(&self.base);
                self.receive(a);
            }
            #[cfg(not(target_arch = "wasm32"))]
            Executor::Rayon => {
                use rayon::prelude::*;
                progress(0.1, &format!("fitting the model + each of {} effects", self.ids.len()));
                let base = &self.base;
                let (signature, answers): (Answer, Vec<Answer>) = rayon::join(
                    || Task::Signature.run(base),
                    || (0..self.ids.len()).into_par_iter().map(|i| Task::Candidate(i).run(base)).collect(),
                );
                self.receive(signature);
                for a in answers {
                    self.receive(a);
                }
            }
            Executor::Pool(pool) => {
                let mut out = 0;
                while out < pool.workers().max(1) {
                    let Some(t) = self.next_task() else { break };
                    pool.send(t);
                    out += 1;
                }
                while out > 0 {
                    let a = pool.recv().expect("a pool worker answered");
                    out -= 1;
                    let (done, all) = self.receive(a);
                    progress(0.1 + 0.85 * done as f64 / all.max(1) as f64, "fitting the model + each effect");
                    if let Some(t) = self.next_task() {
                        pool.send(t);
                        out += 1;
                    }
                }
            }
        }
        self.finish(progress)
    }
}

/// Fits the model, then each candidate on top, and says what is missing. The callback gets
/// progress in 0..1 and what is being fitted.
pub fn diagnose(campaign: &Campaign, model: &Model, geometry: Option<&Geometry>, progress: &mut dyn FnMut(f64, &str)) -> Diagnosis {
    let base = DiagnosisBase::new(campaign, model, geometry, progress);
    run(base, progress)
}

/// [`diagnose`], refusing first a model whose force is not finite along a test
/// ([`super::check_model`]), on the same prepared tests.
pub fn diagnose_checked(
    campaign: &Campaign,
    model: &Model,
    geometry: Option<&Geometry>,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<Diagnosis, InputError> {
    let base = DiagnosisBase::checked(campaign, model, geometry, progress)?;
    Ok(run(base, progress))
}

/// Stages 2 and 3 where this build runs them by default: over rayon's threads natively, one
/// candidate after the other in the browser's worker (the page spreads them over its pool
/// instead, driving a [`Session`] itself).
fn run(base: DiagnosisBase, progress: &mut dyn FnMut(f64, &str)) -> Diagnosis {
    Session::new(base).run(Executor::default(), progress)
}
