//! The diagnosing worker's pool: stage 2 of a diagnosis spread over pool workers, one task at
//! a time ([`PoolRequest`], [`PoolAnswer`], [`SpreadDiagnosis`]).
use super::{model_inputs, Request, Response, WorkerState};
use crate::effects::Model;
use crate::identify::session::{Answer, Session, Task};
use crate::identify::{self, diagnose::DiagnosisBase, verdict::Signature, Campaign, Candidate, FitReport};
use crate::inerter::Geometry;
use crate::InputError;
use serde::{Deserialize, Serialize};

/// What the diagnosing worker asks of its pool workers: stage 2 of a diagnosis, one task at a
/// time (a candidate, [`DiagnosisBase::evaluate`], or the residual's signature,
/// [`DiagnosisBase::signature`], when `candidate` is None).
#[derive(Clone, Debug, Serialize, Deserialize)]
// Externally tagged (`{"diagnose": {…}}`): an internally tagged enum buffers every message
// in serde's `Content` first, whose deserializers were 0.48 MB of the page's 2.48 MB of code.
#[serde(rename_all = "snake_case")]
pub enum PoolRequest {
    /// The campaign of `version`, sent to every pool worker when it is loaded: the worker
    /// prepares it at once (no answer), so a diagnosis finds its derivatives ready.
    Campaign { version: u32, campaign: Campaign },
    DiagnoseCandidate {
        job: u32,
        index: usize,
        candidate: Option<String>,
        /// The campaign, sent once per pool worker and `version`.
        campaign: Option<Campaign>,
        version: u32,
        effects: String,
        customs: Vec<String>,
        geometry: Geometry,
        /// The current model's fit (stage 1).
        base: FitReport,
    },
}

/// A pool worker's answer.
#[derive(Clone, Debug, Serialize, Deserialize)]
// Externally tagged (`{"diagnose": {…}}`): an internally tagged enum buffers every message
// in serde's `Content` first, whose deserializers were 0.48 MB of the page's 2.48 MB of code.
#[serde(rename_all = "snake_case")]
pub enum PoolAnswer {
    Candidate { job: u32, index: usize, candidate: Box<Candidate> },
    Signature { job: u32, signature: Option<Box<Signature>> },
    Failed { job: u32, index: usize, error: InputError },
}

/// Answers one [`PoolRequest`] (pure, like [`handle`]); None for `Campaign`.
pub fn handle_pool(state: &mut WorkerState, req: PoolRequest) -> Option<PoolAnswer> {
    Some(match req {
        PoolRequest::Campaign { version, campaign } => {
            state.campaign = campaign;
            state.campaign_version = version;
            state.pool_base = None;
            let _ = state.prepared();
            return None;
        }
        PoolRequest::DiagnoseCandidate { job, index, candidate, campaign, version, effects, customs, geometry, base } => {
            if let Some(c) = campaign {
                state.campaign = c;
                state.campaign_version += 1;
                state.campaign_version = version;
                state.pool_base = None;
            }
            if state.campaign_version != version {
                return Some(PoolAnswer::Failed {
                    job,
                    index,
                    error: InputError::new("diagnose", "the pool worker holds another campaign"),
                });
            }
            if state.pool_base.as_ref().map(|(j, _)| *j) != Some(job) {
                let model = match Model::parse_with(&effects, &customs) {
                    Ok(m) => m.with_geometry(&geometry),
                    Err(error) => return Some(PoolAnswer::Failed { job, index, error }),
                };
                let tests = state.prepared();
                state.pool_base = Some((job, DiagnosisBase::from_fit_prepared(tests, &model, Some(&geometry), base)));
            }
            let b = &state.pool_base.as_ref().expect("set above").1;
            match candidate {
                Some(id) => PoolAnswer::Candidate { job, index, candidate: Box::new(b.evaluate(&id)) },
                None => PoolAnswer::Signature { job, signature: b.signature().map(Box::new) },
            }
        }
    })
}

/// A diagnosis spread over pool workers: stage 1 (the base fit) where it starts, then the
/// [`Session`]'s tasks handed out one at a time as [`PoolRequest`]s by
/// [`SpreadDiagnosis::next_request`], stage 3 by [`SpreadDiagnosis::finish`] once every answer
/// is in. The result equals [`handle`](super::handle)'s.
pub struct SpreadDiagnosis {
    /// The page's request id.
    pub id: u32,
    pub job: u32,
    effects: String,
    customs: Vec<String>,
    geometry: Geometry,
    session: Session,
}

impl SpreadDiagnosis {
    /// Stage 1 of a `Request::Diagnose`; Err is the page's answer (bad input).
    pub fn start(
        state: &mut WorkerState,
        req: Request,
        job: u32,
        progress: &mut dyn FnMut(f64, &str),
    ) -> Result<SpreadDiagnosis, Response> {
        let Request::Diagnose { id, effects, customs, geometry, derivatives } = req else {
            return Err(Response::Error { id: req.id(), error: InputError::new("diagnose", "not a diagnosis request") });
        };
        super::set_derivatives(state, derivatives);
        let err = |error| Response::Error { id, error };
        let model = model_inputs(state, &effects, &customs, &geometry).map_err(err)?;
        progress(0.0, "deriving velocity and acceleration");
        let tests = state.prepared();
        identify::check_prepared(&tests, &model).map_err(err)?;
        let base = DiagnosisBase::from_prepared(tests, &model, Some(&geometry), &mut |f, m| progress(0.95 * f, m));
        Ok(SpreadDiagnosis { id, job, effects, customs, geometry, session: Session::new(base) })
    }

    /// The next task to hand out, with the campaign if that worker lacks `version`.
    pub fn next_request(&mut self, campaign: Option<&Campaign>, version: u32) -> Option<PoolRequest> {
        let (index, candidate) = match self.session.next_task()? {
            Task::Candidate(i) => (i, Some(self.session.effect(i).to_string())),
            Task::Signature => (self.session.candidate_count(), None),
        };
        Some(PoolRequest::DiagnoseCandidate {
            job: self.job,
            index,
            candidate,
            campaign: campaign.cloned(),
            version,
            effects: self.effects.clone(),
            customs: self.customs.clone(),
            geometry: self.geometry,
            base: self.session.base().fit.clone(),
        })
    }

    /// Files an answer; returns (answers in, candidates) for progress.
    pub fn receive(&mut self, index: usize, candidate: Candidate) -> (usize, usize) {
        self.session.receive(Answer::Candidate(index, Box::new(candidate)))
    }

    pub fn receive_signature(&mut self, signature: Option<Signature>) {
        self.session.receive(Answer::Signature(signature.map(Box::new)));
    }

    pub fn effect(&self, index: usize) -> &str {
        self.session.effect(index)
    }

    pub fn done(&self) -> bool {
        self.session.done()
    }

    /// Stage 3 and the plots: the page's `Response::Diagnosis`.
    pub fn finish(self, campaign: &Campaign, progress: &mut dyn FnMut(f64, &str)) -> Response {
        let model = self.session.base().model.clone();
        let diagnosis = self.session.finish(&mut |f, m| progress(0.95 * f, m));
        progress(0.97, "computing diagnostics");
        let plots = identify::diagnostics(campaign, &model, &diagnosis.fit);
        Response::Diagnosis { id: self.id, diagnosis, plots }
    }
}
