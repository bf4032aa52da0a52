//! Small DOM helpers. User text only ever reaches the page through `textContent` and
//! `value`, never HTML.
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{Document, Element, HtmlElement, HtmlInputElement, HtmlSelectElement};

pub fn document() -> Document {
    web_sys::window().and_then(|w| w.document()).expect("document")
}

pub fn by_id(id: &str) -> Option<Element> {
    document().get_element_by_id(id)
}

pub fn set_text(id: &str, text: &str) {
    if let Some(e) = by_id(id) {
        e.set_text_content(Some(text));
    }
}

pub fn input(id: &str) -> Option<HtmlInputElement> {
    by_id(id).and_then(|e| e.dyn_into().ok())
}

pub fn select(id: &str) -> Option<HtmlSelectElement> {
    by_id(id).and_then(|e| e.dyn_into().ok())
}

pub fn input_value(id: &str) -> String {
    input(id).map(|i| i.value()).or_else(|| select(id).map(|s| s.value())).unwrap_or_default()
}

pub fn set_value(id: &str, v: &str) {
    if let Some(i) = input(id) {
        i.set_value(v);
    } else if let Some(s) = select(id) {
        s.set_value(v);
    }
}

pub fn checked(id: &str) -> bool {
    input(id).map(|i| i.checked()).unwrap_or(false)
}

pub fn set_checked(id: &str, on: bool) {
    if let Some(i) = input(id) {
        i.set_checked(on);
    }
}

pub fn set_hidden(id: &str, hidden: bool) {
    if let Some(e) = by_id(id).and_then(|e| e.dyn_into::<HtmlElement>().ok()) {
        e.set_hidden(hidden);
    }
}

pub fn set_attr(id: &str, name: &str, value: &str) {
    if let Some(e) = by_id(id) {
        let _ = e.set_attribute(name, value);
    }
}

pub fn set_class(id: &str, class: &str, on: bool) {
    if let Some(e) = by_id(id) {
        let _ = e.class_list().toggle_with_force(class, on);
    }
}

/// Creates an element with text content (no HTML parsing).
pub fn element(tag: &str, text: &str) -> Element {
    let e = document().create_element(tag).expect("create element");
    if !text.is_empty() {
        e.set_text_content(Some(text));
    }
    e
}

/// A table cell holding a file name: whole on one line when short; a long name may break
/// only after a separator (`-`, `_`, `.`, a space), never inside a word.
pub fn file_cell(name: &str) -> Element {
    let td = element("td", "");
    let long = name.chars().count() > 24;
    td.set_class_name(if long { "file long" } else { "file" });
    if !long {
        td.set_text_content(Some(name));
        return td;
    }
    let mut part = String::new();
    for c in name.chars() {
        part.push(c);
        if matches!(c, '-' | '_' | '.' | ' ') {
            let _ = td.append_with_str_1(&part);
            let _ = td.append_child(&element("wbr", ""));
            part.clear();
        }
    }
    if !part.is_empty() {
        let _ = td.append_with_str_1(&part);
    }
    td
}

pub fn clear(id: &str) {
    if let Some(e) = by_id(id) {
        e.set_text_content(None);
    }
}

/// Adds an event listener that lives as long as the page.
pub fn on(id: &str, event: &str, f: impl FnMut(web_sys::Event) + 'static) {
    if let Some(e) = by_id(id) {
        on_element(&e, event, f);
    }
}

pub fn on_element(e: &Element, event: &str, f: impl FnMut(web_sys::Event) + 'static) {
    let cb = Closure::<dyn FnMut(web_sys::Event)>::new(f);
    let _ = e.add_event_listener_with_callback(event, cb.as_ref().unchecked_ref());
    cb.forget();
}
