//! One handle for every Web Worker the page starts (the main worker and the optimiser's pool):
//! it starts `worker.js`, holds requests until the worker says it is ready (messages posted
//! before its wasm is initialised would be lost), then posts them in order.
//!
//! The main worker's diagnosis pool is started here too, by the page, and the page relays the
//! messages between the two ([`DiagnosisPool`]): nested workers (a worker starting workers)
//! made Firefox ESR's main worker stop answering now and then (1 layout walk in 5 on
//! 2026-12-18, 3 in 4 before), while the optimiser's pool, started by the page, never did.
use crate::web::protocol::{to_js, Request, Response};
use std::cell::RefCell;
use std::rc::Rc;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{MessageEvent, Worker, WorkerOptions, WorkerType};

struct Inner {
    worker: Worker,
    ready: bool,
    queue: Vec<JsValue>,
}

#[derive(Clone)]
pub struct WorkerHandle(Rc<RefCell<Inner>>);

impl WorkerHandle {
    /// Starts a worker; `on_response` gets every answer after `Ready`, `on_error` is called if
    /// the worker dies.
    pub fn spawn(on_response: impl FnMut(Response) + 'static, on_error: impl FnMut() + 'static) -> Result<Self, String> {
        Self::spawn_with_relay(on_response, on_error, |_| false)
    }

    /// As [`WorkerHandle::spawn`]; `relay` sees every message first and returns true for those
    /// it consumed (the diagnosis pool's, which are no [`Response`]).
    pub fn spawn_with_relay(
        mut on_response: impl FnMut(Response) + 'static,
        mut on_error: impl FnMut() + 'static,
        mut relay: impl FnMut(&JsValue) -> bool + 'static,
    ) -> Result<Self, String> {
        let worker = new_worker().map_err(|e| format!("{e:?}"))?;
        let inner = Rc::new(RefCell::new(Inner { worker: worker.clone(), ready: false, queue: Vec::new() }));
        let weak = Rc::downgrade(&inner);
        let onmessage = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| {
            let data = ev.data();
            if relay(&data) {
                return;
            }
            match serde_wasm_bindgen::from_value::<Response>(data) {
                Ok(Response::Ready) => {
                    if let Some(inner) = weak.upgrade() {
                        let mut i = inner.borrow_mut();
                        i.ready = true;
                        for v in std::mem::take(&mut i.queue) {
                            let _ = i.worker.post_message(&v);
                        }
                    }
                }
                Ok(resp) => on_response(resp),
                Err(e) => web_sys::console::error_1(&format!("page: bad response: {e}").into()),
            }
        });
        worker.set_onmessage(Some(onmessage.as_ref().unchecked_ref()));
        onmessage.forget();
        let onerror = Closure::<dyn FnMut(web_sys::Event)>::new(move |_e: web_sys::Event| on_error());
        worker.set_onerror(Some(onerror.as_ref().unchecked_ref()));
        onerror.forget();
        Ok(Self(inner))
    }

    /// Posts `req` now if the worker is ready, else when it is.
    pub fn post(&self, req: &Request) {
        if let Ok(v) = to_js(req) {
            self.post_raw(v);
        }
    }

    /// Posts an already encoded message now if the worker is ready, else when it is.
    pub fn post_raw(&self, v: JsValue) {
        let mut i = self.0.borrow_mut();
        if i.ready {
            let _ = i.worker.post_message(&v);
        } else {
            i.queue.push(v);
        }
    }

    /// Stops the worker, whatever it is computing.
    pub fn terminate(&self) {
        let mut i = self.0.borrow_mut();
        i.queue.clear();
        i.worker.terminate();
    }
}

/// A module worker running `worker.js` (the lab's wasm in a worker scope).
fn new_worker() -> Result<Worker, JsValue> {
    let opts = WorkerOptions::new();
    opts.set_type(WorkerType::Module);
    Worker::new_with_options("./worker.js", &opts)
}

/// Field names of the relay messages between the main worker and the page (see the module doc).
pub mod relay {
    /// Main worker → page: start this many pool workers.
    pub const START: &str = "pool_start";
    /// Main worker → page: post `data` to pool worker `to_pool_member`.
    pub const TO: &str = "to_pool_member";
    /// Page → main worker: pool worker `pool_member` posted `data`.
    pub const FROM: &str = "pool_member";
    /// Page → main worker: a pool worker died (the page has stopped them all).
    pub const ERROR: &str = "pool_error";
    pub const DATA: &str = "data";
}

/// Reads field `name` of a relay message.
pub fn field(v: &JsValue, name: &str) -> Option<JsValue> {
    if !v.is_object() {
        return None;
    }
    js_sys::Reflect::get(v, &name.into()).ok().filter(|f| !f.is_undefined())
}

/// `{name: index, data}`, a relay message.
pub fn wrap(name: &str, index: usize, data: &JsValue) -> JsValue {
    let o = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&o, &name.into(), &(index as f64).into());
    let _ = js_sys::Reflect::set(&o, &relay::DATA.into(), data);
    o.into()
}

/// The main worker's diagnosis pool, started by the page: raw workers whose messages go to
/// the main worker wrapped as `{pool_member: i, data}`.
#[derive(Default)]
pub struct DiagnosisPool {
    members: Vec<Worker>,
}

impl DiagnosisPool {
    /// Starts `n` pool workers; `to_main` posts a relay message to the main worker.
    pub fn start(&mut self, n: usize, to_main: impl Fn(JsValue) + Clone + 'static) {
        self.stop();
        for i in 0..n {
            let Ok(worker) = new_worker() else { break };
            let send = to_main.clone();
            let onmessage = Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| send(wrap(relay::FROM, i, &ev.data())));
            worker.set_onmessage(Some(onmessage.as_ref().unchecked_ref()));
            onmessage.forget();
            let send = to_main.clone();
            let onerror = Closure::<dyn FnMut(web_sys::Event)>::new(move |_e: web_sys::Event| send(wrap(relay::ERROR, i, &JsValue::NULL)));
            worker.set_onerror(Some(onerror.as_ref().unchecked_ref()));
            onerror.forget();
            self.members.push(worker);
        }
    }

    pub fn post(&self, i: usize, data: &JsValue) {
        if let Some(w) = self.members.get(i) {
            let _ = w.post_message(data);
        }
    }

    pub fn stop(&mut self) {
        for w in self.members.drain(..) {
            w.terminate();
        }
    }
}
