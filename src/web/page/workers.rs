//! One handle for every Web Worker the page starts (the main worker and the optimiser's pool):
//! it starts `worker.js`, holds requests until the worker says it is ready (messages posted
//! before its wasm is initialised would be lost), then posts them in order.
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
    pub fn spawn(mut on_response: impl FnMut(Response) + 'static, mut on_error: impl FnMut() + 'static) -> Result<Self, String> {
        let opts = WorkerOptions::new();
        opts.set_type(WorkerType::Module);
        let worker = Worker::new_with_options("./worker.js", &opts).map_err(|e| format!("{e:?}"))?;
        let inner = Rc::new(RefCell::new(Inner { worker: worker.clone(), ready: false, queue: Vec::new() }));
        let weak = Rc::downgrade(&inner);
        let onmessage =
            Closure::<dyn FnMut(MessageEvent)>::new(move |ev: MessageEvent| match serde_wasm_bindgen::from_value::<Response>(ev.data()) {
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
        let Ok(v) = to_js(req) else { return };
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
