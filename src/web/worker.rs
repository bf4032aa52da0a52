//! The Web Worker side: receives [`Request`]s, runs them, posts [`Response`]s and progress.
use super::protocol::{handle, to_js, Request, Response, WorkerState};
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

thread_local! {
    static STATE: RefCell<WorkerState> = RefCell::new(WorkerState::default());
}

pub fn start() {
    let onmessage = Closure::<dyn FnMut(MessageEvent)>::new(|ev: MessageEvent| {
        let req: Request = match serde_wasm_bindgen::from_value(ev.data()) {
            Ok(r) => r,
            Err(e) => {
                web_sys::console::error_1(&format!("worker: bad request: {e}").into());
                return;
            }
        };
        let id = req.id();
        let resp = STATE.with(|s| {
            handle(&mut s.borrow_mut(), req, &mut |fraction, message| post(&Response::Progress { id, fraction, message: message.to_string() }))
        });
        post(&resp);
    });
    scope().set_onmessage(Some(onmessage.as_ref().unchecked_ref()));
    onmessage.forget();
    post(&Response::Ready);
}

