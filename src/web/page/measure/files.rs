//! Loading tests: the drop zone, reading files, the worker's list of loaded tests.
use super::*;

pub(super) fn bind_drop_zone() {
    let Some(zone) = dom::by_id("measure-drop") else { return };
    for ev in ["dragenter", "dragover"] {
        dom::on_element(&zone, ev, |e| {
            e.prevent_default();
            dom::set_class("measure-drop", "over", true);
        });
    }
    dom::on_element(&zone, "dragleave", |_| dom::set_class("measure-drop", "over", false));
    dom::on_element(&zone, "drop", |e| {
        e.prevent_default();
        dom::set_class("measure-drop", "over", false);
        if let Some(files) = e.dyn_ref::<web_sys::DragEvent>().and_then(|d| d.data_transfer()).and_then(|dt| dt.files()) {
            read_files(&files);
        }
    });
    // Keyboard users open the file picker from the drop zone.
    dom::on_element(&zone, "keydown", |e| {
        if let Some(k) = e.dyn_ref::<web_sys::KeyboardEvent>() {
            if k.key() == "Enter" || k.key() == " " {
                e.prevent_default();
                if let Some(i) = dom::by_id("measurements-input").and_then(|i| i.dyn_into::<HtmlElement>().ok()) {
                    i.click();
                }
            }
        }
    });
}

/// Reads the chosen files as text (refusing oversized ones before reading) and sends them.
pub(super) fn read_files(list: &FileList) {
    let files: Vec<File> = (0..list.length()).filter_map(|i| list.get(i)).collect();
    if files.is_empty() {
        return;
    }
    let total = files.len();
    let collected: Rc<RefCell<(Vec<(String, String)>, Vec<InputError>, usize)>> = Rc::new(RefCell::new((Vec::new(), Vec::new(), 0)));
    dom::set_text("measure-status", &format!("Reading {total} file(s)…"));
    for f in files {
        let name = f.name();
        if f.size() > MAX_FILE_BYTES as f64 {
            let mut c = collected.borrow_mut();
            c.1.push(InputError::new(
                name.clone(),
                format!("file is {:.1} MB; the limit is {:.0} MB (one bench test per file)", f.size() / 1e6, MAX_FILE_BYTES as f64 / 1e6),
            ));
            c.2 += 1;
            drop(c);
            finish_reading(&collected, total);
            continue;
        }
        let Ok(reader) = FileReader::new() else { continue };
        let r2 = reader.clone();
        let coll = collected.clone();
        let onload = Closure::once(move |_e: web_sys::Event| {
            let text = r2.result().ok().and_then(|v| v.as_string()).unwrap_or_default();
            {
                let mut c = coll.borrow_mut();
                c.0.push((name, text));
                c.2 += 1;
            }
            finish_reading(&coll, total);
        });
        let coll_err = collected.clone();
        let fname = f.name();
        let onerror = Closure::once(move |_e: web_sys::Event| {
            {
                let mut c = coll_err.borrow_mut();
                c.1.push(InputError::new(fname, "the browser could not read the file"));
                c.2 += 1;
            }
            finish_reading(&coll_err, total);
        });
        reader.set_onload(Some(onload.as_ref().unchecked_ref()));
        reader.set_onerror(Some(onerror.as_ref().unchecked_ref()));
        onload.forget();
        onerror.forget();
        let _ = reader.read_as_text(&f);
    }
}

thread_local! {
    static READ_ERRORS: RefCell<Vec<InputError>> = const { RefCell::new(Vec::new()) };
}

pub(super) fn finish_reading(c: &Rc<RefCell<(Vec<(String, String)>, Vec<InputError>, usize)>>, total: usize) {
    if c.borrow().2 < total {
        return;
    }
    let (files, errors, _) = std::mem::take(&mut *c.borrow_mut());
    READ_ERRORS.with(|r| *r.borrow_mut() = errors);
    with_app(|app| {
        app.scenario.measure.sample.clear();
        for (n, text) in &files {
            if !app.scenario.measure.files.contains(n) {
                app.scenario.measure.files.push(n.clone());
            }
            app.measure.files.retain(|(m, _)| m != n);
            app.measure.files.push((n.clone(), text.clone()));
        }
    });
    dom::set_text("measure-files-note", "");
    send(Job::Measure, |id| Request::MeasureFiles { id, files });
}

/// After the worker was restarted (cancel or crash): load the same tests into the new one.
pub fn restore_after_restart() {
    let (sample, files) = with_app(|app| (app.scenario.measure.sample.clone(), app.measure.files.clone()));
    if sample.is_empty() && files.is_empty() {
        return;
    }
    with_app(|app| app.measure.restoring = true);
    if sample.is_empty() {
        send(Job::Measure, |id| Request::MeasureFiles { id, files });
    } else {
        send(Job::Measure, |id| Request::MeasureSample { id, name: sample });
    }
}

/// The worker's list of loaded tests (after any measurement request).
pub fn show_campaign(tests: Vec<TestSummary>, mut errors: Vec<InputError>, sample: Option<SampleInfo>) {
    let mut read_errors = READ_ERRORS.with(|r| std::mem::take(&mut *r.borrow_mut()));
    read_errors.append(&mut errors);
    let errors = read_errors;
    // Files the worker refused are not part of the scenario.
    with_app(|app| {
        app.scenario.measure.files.retain(|f| tests.iter().any(|t| &t.file == f));
        app.measure.files.retain(|(f, _)| tests.iter().any(|t| &t.file == f));
    });
    if with_app(|app| std::mem::take(&mut app.measure.restoring)) {
        return; // the same tests as before the restart: the fit shown still holds
    }
    clear_plots();
    dom::clear("measure-errors");
    if let Some(ul) = dom::by_id("measure-errors") {
        for e in &errors {
            let _ = ul.append_child(&dom::element("li", &e.to_string()));
        }
    }
    dom::set_hidden("measure-errors", errors.is_empty());
    dom::clear("measure-tests");
    if let Some(tb) = dom::by_id("measure-tests") {
        for t in &tests {
            let tr = dom::element("tr", "");
            let _ = tr.append_child(&dom::file_cell(&t.file));
            for cell in [t.samples.to_string(), format!("{:.0}", t.rate), format!("{:.2}", t.duration)] {
                let _ = tr.append_child(&dom::element("td", &cell));
            }
            let td = dom::element("td", "");
            // A narrow button: the table fits its column on a desktop instead of scrolling.
            let b = dom::element("button", "✕");
            let _ = b.set_attribute("type", "button");
            let _ = b.set_attribute("class", "remove");
            let _ = b.set_attribute("aria-label", &format!("remove {}", t.file));
            let _ = b.set_attribute("title", &format!("remove {}", t.file));
            let file = t.file.clone();
            dom::on_element(&b, "click", move |_| {
                let file = file.clone();
                with_app(|app| {
                    app.scenario.measure.files.retain(|f| f != &file);
                    app.measure.files.retain(|(f, _)| f != &file);
                });
                send(Job::Measure, |id| Request::MeasureRemove { id, file });
                scenario_changed();
            });
            let _ = td.append_child(&b);
            let _ = tr.append_child(&td);
            let _ = tb.append_child(&tr);
        }
    }
    let samples: usize = tests.iter().map(|t| t.samples).sum();
    dom::set_text("measure-status", &format!("{} test(s), {samples} samples loaded.", tests.len()));
    dom::set_text("measure-sample-how", sample.as_ref().map(|s| s.how_made.as_str()).unwrap_or(""));
    // Real measurements: say so, with their source, authors and licence (CC BY-SA 4.0).
    let files: Vec<String> = tests.iter().map(|t| t.file.clone()).collect();
    let measured = sample.is_none() && is_measured(&files);
    dom::set_hidden("measure-source", !measured);
    if measured {
        dom::set_value("measure-sample", MEASURED);
    }
    dom::set_hidden("measure-reveal", sample.as_ref().map(|s| s.hidden_effect.is_some() || s.answer.contains("no hidden")).unwrap_or(true));
    if let Some(sel) = dom::select("measure-test") {
        sel.set_text_content(None);
        for t in &tests {
            let o = dom::element("option", &t.file);
            let _ = o.set_attribute("value", &t.file);
            let _ = sel.append_child(&o);
        }
    }
    let has = !tests.is_empty();
    with_app(|app| {
        app.measure.tests = tests;
        app.measure.sample = sample;
        app.measure.report = None;
        app.measure.plots = None;
        app.measure.diagnosis = None;
        app.measure.waterfall.clear();
    });
    dom::set_text("diagnose-empty", DIAGNOSE_EMPTY);
    refresh_boxes();
    scenario_changed();
    if has {
        // A fresh campaign: fit the current model straight away (the first waterfall step).
        with_app(|app| app.measure.waterfall.clear());
        fit();
    } else {
        dom::set_text("fit-nrmse", "—");
    }
}
