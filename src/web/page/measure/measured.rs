//! The measured sample: real bench tests of a banded rotary friction damper with free play
//! (ARTS-Laboratory's dataset-3, CC BY-SA 4.0), shipped as static CSV files beside the page
//! (`data/brfd-ds3/steady/`, copied from `tests/data/brfd-ds3/` by Trunk). The page fetches
//! them and loads them exactly as a user's own files: the same reading, the same request, the
//! same campaign in the worker. A link carries their file names as it does a user's.
use super::*;

/// The value of the measured sample in the sample list (not a library campaign: the scenario
/// knows only those, so the URL holds the file names instead).
pub(super) const MEASURED: &str = "measured:brfd-ds3";
pub(super) const MEASURED_TITLE: &str = "Friction damper with free play (measured)";
const DIR: &str = "data/brfd-ds3/steady/";
/// The ten full-amplitude tests of `tests/data/brfd-ds3/steady/`.
pub(super) const MEASURED_FILES: [&str; 10] = [
    "f0.25Hz_amp0.5in_30lb.csv",
    "f0.25Hz_amp1in_30lb.csv",
    "f0.25Hz_amp1.5in_30lb.csv",
    "f0.5Hz_amp0.5in_30lb.csv",
    "f0.5Hz_amp1in_30lb.csv",
    "f0.5Hz_amp1.5in_30lb.csv",
    "f1Hz_amp0.5in_30lb.csv",
    "f1Hz_amp1in_30lb.csv",
    "f1Hz_amp1.5in_30lb.csv",
    "f2Hz_amp0.5in_30lb.csv",
];

/// Whether every loaded test is one of the measured sample's files (then its source and
/// licence are shown).
pub(super) fn is_measured(files: &[String]) -> bool {
    !files.is_empty() && files.iter().all(|f| MEASURED_FILES.contains(&f.as_str()))
}

/// Fetches `names` (all of the measured files when empty) and hands them to the file path.
pub(super) fn load_measured(names: &[String]) {
    let names: Vec<String> = if names.is_empty() { MEASURED_FILES.iter().map(|s| s.to_string()).collect() } else { names.to_vec() };
    with_app(|app| {
        app.scenario.measure.sample.clear();
        app.scenario.measure.files.clear();
        app.measure.waterfall.clear();
        app.measure.history.clear();
        app.measure.files.clear();
        app.measure.diagnosis = None;
    });
    // The measured tests replace what is loaded (a user's files are added to it): empty the
    // worker's campaign first.
    send(Job::Measure, |id| Request::MeasureClear { id });
    dom::set_text("measure-answer", "");
    dom::set_text("measure-files-note", "");
    dom::set_text("measure-status", &format!("Fetching the measured campaign ({} files)…", names.len()));
    let total = names.len();
    let collected: Rc<RefCell<(Vec<(String, String)>, Vec<InputError>, usize)>> = Rc::new(RefCell::new((Vec::new(), Vec::new(), 0)));
    for name in names {
        let done = collected.clone();
        let failed = collected.clone();
        let (n1, n2) = (name.clone(), name.clone());
        fetch_text(
            &format!("{DIR}{name}"),
            move |text| {
                {
                    let mut c = done.borrow_mut();
                    c.0.push((n1, text));
                    c.2 += 1;
                }
                finish_reading(&done, total);
            },
            move |why| {
                {
                    let mut c = failed.borrow_mut();
                    c.1.push(InputError::new(n2, format!("the page could not fetch the measured sample's file: {why}")));
                    c.2 += 1;
                }
                finish_reading(&failed, total);
            },
        );
    }
}

/// `fetch(url)` then `response.text()`, through js_sys only (web-sys has no fetch feature here).
fn fetch_text(url: &str, ok: impl FnOnce(String) + 'static, err: impl FnOnce(String) + 'static) {
    let err = Rc::new(RefCell::new(Some(Box::new(err) as Box<dyn FnOnce(String)>)));
    let fail = move |why: String| {
        if let Some(f) = err.borrow_mut().take() {
            f(why)
        }
    };
    let global = js_sys::global();
    let fetch = js_sys::Reflect::get(&global, &"fetch".into()).ok().and_then(|f| f.dyn_into::<js_sys::Function>().ok());
    let Some(promise) = fetch.and_then(|f| f.call1(&global, &url.into()).ok()).and_then(|p| p.dyn_into::<js_sys::Promise>().ok()) else {
        fail("no fetch in this browser".into());
        return;
    };
    // This js-sys's `then` takes callbacks that return nothing: the text promise is chained
    // inside the first callback.
    let (f1, f2) = (fail.clone(), fail.clone());
    let on_response = Closure::once(move |resp: JsValue| {
        let status = js_sys::Reflect::get(&resp, &"status".into()).ok().and_then(|s| s.as_f64()).unwrap_or(0.0);
        let is_ok = js_sys::Reflect::get(&resp, &"ok".into()).ok().and_then(|s| s.as_bool()).unwrap_or(false);
        let text = js_sys::Reflect::get(&resp, &"text".into()).ok().and_then(|f| f.dyn_into::<js_sys::Function>().ok());
        let p = text.and_then(|t| t.call0(&resp).ok()).and_then(|p| p.dyn_into::<js_sys::Promise>().ok());
        match (is_ok, p) {
            (true, Some(p)) => {
                let f3 = f1.clone();
                let on_text = Closure::once(move |text: JsValue| match text.as_string() {
                    Some(t) => ok(t),
                    None => f1("no text in the answer".into()),
                });
                let on_error = Closure::once(move |e: JsValue| f3(js_message(&e)));
                let _ = p.then(&on_text).catch(&on_error);
                on_text.forget();
                on_error.forget();
            }
            _ => f1(format!("HTTP status {status}")),
        }
    });
    let on_error = Closure::once(move |e: JsValue| f2(js_message(&e)));
    let _ = promise.then(&on_response).catch(&on_error);
    on_response.forget();
    on_error.forget();
}

fn js_message(e: &JsValue) -> String {
    e.as_string()
        .or_else(|| js_sys::Reflect::get(e, &"message".into()).ok().and_then(|m| m.as_string()))
        .unwrap_or_else(|| "network error".into())
}
