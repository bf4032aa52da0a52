//! Export of what is shown: a canvas as PNG, a table of numbers as CSV, a JSON document.
use super::dom;
use wasm_bindgen::JsCast;
use web_sys::{Blob, BlobPropertyBag, HtmlAnchorElement, HtmlCanvasElement, Url};

fn download_url(url: &str, file_name: &str) {
    let a: HtmlAnchorElement = dom::document().create_element("a").unwrap().unchecked_into();
    a.set_href(url);
    a.set_download(file_name);
    let _ = dom::document().body().map(|b| b.append_child(&a));
    a.click();
    a.remove();
}

pub fn canvas_png(canvas_id: &str, file_name: &str) {
    if let Some(c) = dom::by_id(canvas_id).and_then(|e| e.dyn_into::<HtmlCanvasElement>().ok()) {
        if let Ok(url) = c.to_data_url_with_type("image/png") {
            download_url(&url, file_name);
        }
    }
}

pub fn text_file(text: &str, mime: &str, file_name: &str) {
    let parts = js_sys::Array::of1(&text.into());
    let opts = BlobPropertyBag::new();
    opts.set_type(mime);
    if let Ok(blob) = Blob::new_with_str_sequence_and_options(&parts, &opts) {
        if let Ok(url) = Url::create_object_url_with_blob(&blob) {
            download_url(&url, file_name);
            let _ = Url::revoke_object_url(&url);
        }
    }
}

/// CSV with a header row and equal-length columns.
pub fn columns_csv(header: &[&str], cols: &[&[f64]]) -> String {
    let mut s = header.join(",");
    s.push('\n');
    let n = cols.iter().map(|c| c.len()).min().unwrap_or(0);
    for i in 0..n {
        let row: Vec<String> = cols.iter().map(|c| format!("{}", c[i])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}
