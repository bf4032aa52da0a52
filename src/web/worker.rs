//! The Web Worker side: receives [`Request`]s, runs them, posts [`Response`]s and progress.
//!
//! A diagnosis is spread over a pool of workers (one per core, started when a campaign is first
//! loaded): this worker fits the current model (stage 1), hands the candidates out one at a
//! time ([`PoolRequest`]), and assembles the answers (stage 3) into the same
//! `Response::Diagnosis` the single-thread path gives. Without a pool it runs [`handle`].
//! The page starts the pool workers and relays the messages both ways
//! ([`crate::web::page::workers::DiagnosisPool`]): this worker starts no worker itself.
use super::page::workers::{field, relay, wrap};
use super::protocol::{handle, handle_pool, to_js, PoolAnswer, PoolRequest, Request, Response, SpreadDiagnosis, WorkerState};
use serde::de::DeserializeOwned;
use std::cell::RefCell;
use wasm_bindgen::prelude::*;
use web_sys::{DedicatedWorkerGlobalScope, MessageEvent};

fn scope() -> DedicatedWorkerGlobalScope {
    js_sys::global().unchecked_into()
}

fn post(resp: &Response) {
    if let Ok(v) = to_js(resp) {
        let _ = scope().post_message(&v);
    }
}

/// What reaches a worker: a page request, or (in a pool worker) a diagnosing worker's.
enum Incoming {
    Page(Request),
    Pool(PoolRequest),
}

/// What a pool worker posts back: `Ready` once, then answers.
enum FromPool {
    Answer(PoolAnswer),
    Page(Response),
}

/// `data` read as an `A`, else as a `B` (both externally tagged, with no variant name in
/// common, so the first fails at once on the other's messages). Not `#[serde(untagged)]`:
/// that buffers the message in serde's `Content` and deserializes every type a second way.
fn either<A: DeserializeOwned, B: DeserializeOwned>(data: JsValue) -> Result<Result<A, B>, String> {
    match serde_wasm_bindgen::from_value::<A>(data.clone()) {
        Ok(a) => Ok(Ok(a)),
        Err(ea) => serde_wasm_bindgen::from_value::<B>(data).map(Err).map_err(|eb| format!("{ea}; {eb}")),
    }
}

/// A pool worker, known by its index at the page.
struct Member {
    ready: bool,
    busy: bool,
    /// The campaign version this member holds.
    version: Option<u32>,
}

#[derive(Default)]
struct Pool {
    members: Vec<Member>,
    /// Started (or tried): a failed start leaves the pool empty and diagnoses run here.
    started: bool,
    job: Option<SpreadDiagnosis>,
    next_job: u32,
}

thread_local! {
    static STATE: RefCell<WorkerState> = RefCell::new(WorkerState::default());
    static POOL: RefCell<Pool> = RefCell::new(Pool::default());
}

fn pool_size() -> usize {
    let n = js_sys::Reflect::get(&js_sys::global(), &"navigator".into())
        .and_then(|nav| js_sys::Reflect::get(&nav, &"hardwareConcurrency".into()))
        .ok()
        .and_then(|v| v.as_f64())
        .unwrap_or(2.0);
    (n as usize).clamp(1, 8)
}

/// Asks the page for the pool workers (once); a page that cannot start them answers nothing
/// and diagnoses keep running here.
fn ensure_pool() {
    if POOL.with(|p| std::mem::replace(&mut p.borrow_mut().started, true)) {
        return;
    }
    let n = pool_size();
    POOL.with(|p| p.borrow_mut().members = (0..n).map(|_| Member { ready: false, busy: false, version: None }).collect());
    let o = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&o, &relay::START.into(), &(n as f64).into());
    let _ = scope().post_message(&o);
}

/// Posts `v` to pool worker `i` through the page.
fn post_member(i: usize, v: &JsValue) -> bool {
    scope().post_message(&wrap(relay::TO, i, v)).is_ok()
}

/// A pool worker died: the pool is dropped, the diagnosis in progress is answered with an error
/// and later ones run here.
fn on_pool_error() {
    // The page has stopped the pool workers.
    let job = POOL.with(|p| {
        let mut p = p.borrow_mut();
        p.members.clear();
        p.job.take()
    });
    if let Some(job) = job {
        post(&Response::Error {
            id: job.id,
            error: crate::InputError::new("diagnose", "a diagnosis worker stopped; run the diagnosis again"),
        });
    }
}

fn on_pool_message(member: usize, data: JsValue) {
    let msg = match either::<PoolAnswer, Response>(data) {
        Ok(Ok(a)) => FromPool::Answer(a),
        Ok(Err(r)) => FromPool::Page(r),
        Err(e) => {
            web_sys::console::error_1(&format!("worker: bad pool answer: {e}").into());
            return;
        }
    };
    match msg {
        FromPool::Page(Response::Ready) => {
            POOL.with(|p| {
                if let Some(m) = p.borrow_mut().members.get_mut(member) {
                    m.ready = true;
                }
            });
            send_campaign();
        }
        FromPool::Page(_) => {}
        FromPool::Answer(PoolAnswer::Candidate { job, index, candidate }) => {
            let progress = POOL.with(|p| {
                let mut p = p.borrow_mut();
                if let Some(m) = p.members.get_mut(member) {
                    m.busy = false;
                }
                let j = p.job.as_mut().filter(|j| j.job == job)?;
                let (done, all) = j.receive(index, *candidate);
                Some((j.id, done, all, j.effect(index).to_string()))
            });
            if let Some((id, done, all, effect)) = progress {
                let fraction = 0.95 * (0.1 + 0.85 * done as f64 / all as f64);
                post(&Response::Progress { id, fraction, message: format!("fitted the model + {effect} ({done} of {all})") });
            }
            finish_if_done();
        }
        FromPool::Answer(PoolAnswer::Signature { job, signature }) => {
            POOL.with(|p| {
                let mut p = p.borrow_mut();
                if let Some(m) = p.members.get_mut(member) {
                    m.busy = false;
                }
                if let Some(j) = p.job.as_mut().filter(|j| j.job == job) {
                    j.receive_signature(signature.map(|s| *s));
                }
            });
            finish_if_done();
        }
        FromPool::Answer(PoolAnswer::Failed { job, error, .. }) => {
            let id = POOL.with(|p| {
                let mut p = p.borrow_mut();
                if let Some(m) = p.members.get_mut(member) {
                    m.busy = false;
                }
                p.job.take_if(|j| j.job == job).map(|j| j.id)
            });
            if let Some(id) = id {
                post(&Response::Error { id, error });
            }
        }
    }
    dispatch();
}

/// Sends the loaded campaign to the pool workers that lack its version (ready or not: a
/// worker not yet ready gets it when it is).
fn send_campaign() {
    let (campaign, version) = STATE.with(|s| {
        let s = s.borrow();
        (s.campaign.clone(), s.campaign_version)
    });
    if campaign.tests.is_empty() {
        return;
    }
    let Ok(v) = to_js(&PoolRequest::Campaign { version, campaign }) else { return };
    POOL.with(|p| {
        for (i, m) in p.borrow_mut().members.iter_mut().enumerate().filter(|(_, m)| m.ready && m.version != Some(version)) {
            if post_member(i, &v) {
                m.version = Some(version);
            }
        }
    });
}

/// Hands the next candidates to the idle, ready pool workers.
fn dispatch() {
    let version = STATE.with(|s| s.borrow().campaign_version);
    // The campaign is copied only when an idle member lacks this version.
    let needs = POOL.with(|p| p.borrow().members.iter().any(|m| m.ready && !m.busy && m.version != Some(version)));
    let campaign = if needs { STATE.with(|s| s.borrow().campaign.clone()) } else { Default::default() };
    POOL.with(|p| {
        let mut p = p.borrow_mut();
        let Pool { members, job, .. } = &mut *p;
        let Some(job) = job.as_mut() else { return };
        for (i, m) in members.iter_mut().enumerate().filter(|(_, m)| m.ready && !m.busy) {
            let send = (m.version != Some(version)).then_some(&campaign);
            let Some(req) = job.next_request(send, version) else { break };
            let Ok(v) = to_js(&req) else { continue };
            if post_member(i, &v) {
                m.busy = true;
                m.version = Some(version);
            }
        }
    });
}

fn finish_if_done() {
    let job = POOL.with(|p| p.borrow_mut().job.take_if(|j| j.done()));
    if let Some(job) = job {
        let id = job.id;
        let resp = STATE.with(|s| {
            job.finish(&s.borrow().campaign, &mut |fraction, message| {
                post(&Response::Progress { id, fraction, message: message.to_string() })
            })
        });
        post(&resp);
    }
}

/// A `Diagnose` request when the pool has ready members: stage 1 here, the candidates to the
/// pool. Returns the request back when there is none.
fn spread(req: Request) -> Option<Request> {
    if !POOL.with(|p| p.borrow().members.iter().any(|m| m.ready)) {
        return Some(req);
    }
    let id = req.id();
    let job = POOL.with(|p| {
        let mut p = p.borrow_mut();
        p.next_job += 1;
        p.next_job
    });
    let started = STATE.with(|s| {
        SpreadDiagnosis::start(&mut s.borrow_mut(), req, job, &mut |fraction, message| {
            post(&Response::Progress { id, fraction, message: message.to_string() })
        })
    });
    match started {
        Ok(j) => {
            post(&Response::Progress { id, fraction: 0.95 * 0.1, message: "fitting the model + each candidate on the worker pool".into() });
            // A newer diagnosis supersedes an older one (the page drops its answer anyway).
            POOL.with(|p| p.borrow_mut().job = Some(j));
            dispatch();
        }
        Err(resp) => post(&resp),
    }
    None
}

pub fn start() {
    let onmessage = Closure::<dyn FnMut(MessageEvent)>::new(|ev: MessageEvent| {
        let data = ev.data();
        // Relayed by the page from a pool worker.
        if let Some(i) = field(&data, relay::FROM).and_then(|i| i.as_f64()) {
            on_pool_message(i as usize, field(&data, relay::DATA).unwrap_or(JsValue::NULL));
            return;
        }
        if field(&data, relay::ERROR).is_some() {
            on_pool_error();
            return;
        }
        let incoming = match either::<Request, PoolRequest>(data) {
            Ok(Ok(r)) => Ok(Incoming::Page(r)),
            Ok(Err(r)) => Ok(Incoming::Pool(r)),
            Err(e) => Err(e),
        };
        let req = match incoming {
            Ok(Incoming::Page(r)) => r,
            Ok(Incoming::Pool(r)) => {
                let answer = STATE.with(|s| handle_pool(&mut s.borrow_mut(), r));
                if let Some(Ok(v)) = answer.map(|a| to_js(&a)) {
                    let _ = scope().post_message(&v);
                }
                return;
            }
            Err(e) => {
                web_sys::console::error_1(&format!("worker: bad request: {e}").into());
                return;
            }
        };
        let req = match req {
            Request::Diagnose { .. } => match spread(req) {
                Some(r) => r,
                None => return,
            },
            r => r,
        };
        let id = req.id();
        let resp = STATE.with(|s| {
            handle(&mut s.borrow_mut(), req, &mut |fraction, message| {
                post(&Response::Progress { id, fraction, message: message.to_string() })
            })
        });
        post(&resp);
        // The pool starts with the first campaign and prepares each campaign as it is loaded,
        // so it is ready by the first diagnosis.
        if matches!(resp, Response::Campaign { .. }) {
            ensure_pool();
            send_campaign();
        }
    });
    scope().set_onmessage(Some(onmessage.as_ref().unchecked_ref()));
    onmessage.forget();
    post(&Response::Ready);
}
