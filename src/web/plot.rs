//! The page's side of the plot layer ([`crate::plot`]): every chart is kept with its canvas id
//! and drawn at the canvas's laid-out box × devicePixelRatio *when it is visible*; a
//! ResizeObserver redraws it whenever that box changes (a section shown by its tab, a window
//! resized, a phone turned), and a window `resize` catches a changed devicePixelRatio (zoom).
//! A canvas with no chart carries no `data-drawn` and the style sheet hides it.
//!
//! Hover: a second canvas lies over each plot (`<id>-hover`, pointer events off); moving the
//! pointer or the arrow keys over a plot draws a crosshair and the values under it there,
//! without redrawing the plot. Time plots zoom by dragging and reset by double-click.
use crate::plot::{self, Chart, Frame, Mark};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, BackendTextStyle, DrawingErrorKind};
use plotters_canvas::CanvasBackend;
use std::cell::RefCell;
use std::collections::HashMap;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ResizeObserver, ResizeObserverEntry};

pub use crate::plot::{Series, BLUE, GREEN, GREY, INK, ORANGE, PURPLE, SKY, VERMILLION};

struct Entry {
    chart: Chart,
    /// The designer's device drawing instead of a chart.
    device: Option<crate::inerter::Geometry>,
    frame: Option<Frame>,
    /// Backing-store size and DPR of the last drawing.
    drawn: (u32, u32, f64),
    /// Zoom on x by dragging (time plots).
    zoomable: bool,
    drag_from: Option<f64>,
    /// Keyboard readout: index of the point shown.
    key_index: Option<usize>,
}

thread_local! {
    static CHARTS: RefCell<HashMap<String, Entry>> = RefCell::new(HashMap::new());
    static OBSERVER: RefCell<Option<ResizeObserver>> = const { RefCell::new(None) };
}

fn canvas(id: &str) -> Option<HtmlCanvasElement> {
    super::page::dom::by_id(id).and_then(|e| e.dyn_into().ok())
}

fn dpr() -> f64 {
    web_sys::window().map(|w| w.device_pixel_ratio()).unwrap_or(1.0).max(0.5)
}

/// Sets the chart of canvas `id` and draws it if the canvas is shown; `zoomable` lets the user
/// zoom in x by dragging (time records).
pub fn show(id: &str, chart: Chart, zoomable: bool) {
    put(id, chart, None, zoomable);
}

/// Draws the inerter of geometry `g` on canvas `id` (redrawn on resize like a chart).
pub fn show_device(id: &str, g: crate::inerter::Geometry) {
    put(id, Chart::default(), Some(g), false);
}

fn put(id: &str, chart: Chart, device: Option<crate::inerter::Geometry>, zoomable: bool) {
    let Some(c) = canvas(id) else { return };
    let first = CHARTS.with(|m| {
        let mut m = m.borrow_mut();
        let first = !m.contains_key(id);
        m.insert(id.to_string(), Entry { chart, device, frame: None, drawn: (0, 0, 0.0), zoomable, drag_from: None, key_index: None });
        first
    });
    let _ = c.set_attribute("data-drawn", "1");
    if first {
        bind(&c, id);
    }
    draw(id);
}

/// Forgets the chart of canvas `id`: the canvas is hidden until it has one again.
pub fn clear(id: &str) {
    CHARTS.with(|m| m.borrow_mut().remove(id));
    if let Some(c) = canvas(id) {
        let _ = c.remove_attribute("data-drawn");
    }
}

/// Draws the chart of `id` at its canvas's current box × DPR, if the canvas is laid out.
fn draw(id: &str) {
    let Some(c) = canvas(id) else { return };
    let (cw, ch) = (c.client_width(), c.client_height());
    if cw <= 0 || ch <= 0 {
        return; // hidden: the ResizeObserver draws it when it is shown
    }
    let d = dpr();
    let (w, h) = ((cw as f64 * d).round() as u32, (ch as f64 * d).round() as u32);
    let Some((chart, device)) = CHARTS.with(|m| m.borrow().get(id).map(|e| (e.chart.clone(), e.device))) else { return };
    c.set_width(w);
    c.set_height(h);
    let result = CanvasBackend::with_canvas_object(c.clone()).ok_or_else(|| "canvas backend".to_string()).and_then(|b| {
        let root = TextSizeCache(b).into_drawing_area();
        match device {
            Some(g) => plot::device::draw(&root, d, &g).map(|_| None),
            None => plot::draw(&root, d, &chart).map(Some),
        }
    });
    match result {
        Ok(frame) => {
            let _ = c.set_attribute("data-size", &format!("{w}x{h}"));
            if let Some(hc) = canvas(&format!("{id}-hover")) {
                hc.set_width(w);
                hc.set_height(h);
            }
            CHARTS.with(|m| {
                if let Some(e) = m.borrow_mut().get_mut(id) {
                    e.frame = frame;
                    e.drawn = (w, h, d);
                }
            });
            clear_hover(id);
        }
        // A box too small for a chart (a squeezed layout) is not an error of the page.
        Err(e) => web_sys::console::warn_1(&format!("plot {id}: {e}").into()),
    }
}

thread_local! {
    /// Text sizes by font and text, as plotters measured them (see [`TextSizeCache`]).
    static TEXT_SIZES: RefCell<HashMap<String, (u32, u32)>> = RefCell::new(HashMap::new());
}

/// The canvas backend with its text sizes remembered. plotters measures a text by adding a
/// span to the document and reading its offsetHeight, a forced layout per tick label: 126 of
/// the 270 ms that drawing a diagnosis's plots took in Chromium (2026-12-20). The same labels
/// recur across plots and redraws; the page has no web fonts, so a size does not change.
struct TextSizeCache(CanvasBackend);

impl DrawingBackend for TextSizeCache {
    type ErrorType = <CanvasBackend as DrawingBackend>::ErrorType;
    crate::forward_drawing_backend!(0);
    fn draw_text<T: BackendTextStyle>(&mut self, text: &str, style: &T, pos: BackendCoord) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_text(text, style, pos)
    }
    fn estimate_text_size<T: BackendTextStyle>(&self, text: &str, style: &T) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let key = format!("{} {} {}|{text}", style.style().as_str(), style.size(), style.family().as_str());
        if let Some(size) = TEXT_SIZES.with(|m| m.borrow().get(&key).copied()) {
            return Ok(size);
        }
        let size = self.0.estimate_text_size(text, style)?;
        TEXT_SIZES.with(|m| {
            let mut m = m.borrow_mut();
            if m.len() >= 4096 {
                m.clear();
            }
            m.insert(key, size);
        });
        Ok(size)
    }
}

/// Redraws every chart whose canvas box or DPR changed since it was last drawn.
pub fn redraw_stale() {
    let ids: Vec<String> = CHARTS.with(|m| m.borrow().keys().cloned().collect());
    let d = dpr();
    for id in ids {
        let Some(c) = canvas(&id) else { continue };
        let want = ((c.client_width() as f64 * d).round() as u32, (c.client_height() as f64 * d).round() as u32);
        let have = CHARTS.with(|m| m.borrow().get(&id).map(|e| e.drawn)).unwrap_or_default();
        if want.0 > 0 && (want.0, want.1, d) != have {
            draw(&id);
        }
    }
}

fn observer() -> Option<ResizeObserver> {
    OBSERVER.with(|o| {
        if o.borrow().is_none() {
            let cb = Closure::<dyn FnMut(js_sys::Array)>::new(|entries: js_sys::Array| {
                for e in entries.iter() {
                    if let Ok(e) = e.dyn_into::<ResizeObserverEntry>() {
                        let id = e.target().id();
                        let stale = CHARTS.with(|m| m.borrow().contains_key(&id));
                        if stale {
                            draw(&id);
                        }
                    }
                }
            });
            *o.borrow_mut() = ResizeObserver::new(cb.as_ref().unchecked_ref()).ok();
            cb.forget();
            if let Some(w) = web_sys::window() {
                super::page::dom::on_element(w.unchecked_ref(), "resize", |_| redraw_stale());
            }
        }
        o.borrow().clone()
    })
}

/// Once per canvas: observe its size, add the hover layer and its pointer and key handlers.
fn bind(c: &HtmlCanvasElement, id: &str) {
    if let Some(o) = observer() {
        o.observe(c);
    }
    let doc = super::page::dom::document();
    // The hover layer: a canvas of the same box over the plot (both in a positioned stack),
    // the readout in words under it.
    let (Ok(wrap), Ok(stack), Ok(hover)) = (doc.create_element("div"), doc.create_element("div"), doc.create_element("canvas")) else {
        return;
    };
    wrap.set_class_name("plot-box");
    stack.set_class_name("plot-stack");
    if let Some(parent) = c.parent_node() {
        let _ = parent.insert_before(&wrap, Some(c));
        let _ = wrap.append_child(&stack);
        let _ = stack.append_child(c);
    }
    hover.set_id(&format!("{id}-hover"));
    hover.set_class_name("hover");
    let _ = hover.set_attribute("aria-hidden", "true");
    let _ = stack.append_child(&hover);
    let readout = super::page::dom::element("output", "");
    readout.set_id(&format!("{id}-readout"));
    readout.set_class_name("readout");
    let _ = readout.set_attribute("aria-live", "polite");
    let _ = wrap.append_child(&readout);
    let _ = c.set_attribute("tabindex", "0");
    let _ = c.set_attribute("title", "Hover or use ← → for values; drag to zoom in time, double-click to reset");
    let el: &web_sys::Element = c.unchecked_ref();
    for ev in ["mousemove", "mousedown", "mouseup", "mouseleave", "dblclick", "keydown", "blur"] {
        let id = id.to_string();
        super::page::dom::on_element(el, ev, move |e| on_event(&id, ev, &e));
    }
}

fn on_event(id: &str, kind: &str, e: &web_sys::Event) {
    let d = dpr();
    let pos = e.dyn_ref::<web_sys::MouseEvent>().map(|m| (m.offset_x() as f64 * d, m.offset_y() as f64 * d));
    match kind {
        "mousemove" => {
            if let Some((x, y)) = pos {
                hover_at(id, x, y, None);
            }
        }
        "mousedown" => {
            if let Some((x, y)) = pos {
                CHARTS.with(|m| {
                    if let Some(en) = m.borrow_mut().get_mut(id) {
                        if en.zoomable && en.frame.as_ref().is_some_and(|f| f.contains(x, y)) {
                            en.drag_from = Some(x);
                        }
                    }
                });
            }
        }
        "mouseup" => {
            let Some((x, _)) = pos else { return };
            let zoom = CHARTS.with(|m| {
                let mut m = m.borrow_mut();
                let en = m.get_mut(id)?;
                let from = en.drag_from.take()?;
                let f = en.frame.as_ref()?;
                if (x - from).abs() < 6.0 * d {
                    return None;
                }
                let (a, _) = f.to_data(from.min(x), f.top as f64);
                let (b, _) = f.to_data(from.max(x), f.top as f64);
                en.chart.x_view = Some((a, b));
                Some(())
            });
            if zoom.is_some() {
                draw(id);
            }
        }
        "dblclick" => {
            let reset = CHARTS.with(|m| m.borrow_mut().get_mut(id).map(|en| en.chart.x_view.take().is_some()).unwrap_or(false));
            if reset {
                draw(id);
            }
        }
        "mouseleave" | "blur" => {
            CHARTS.with(|m| {
                if let Some(en) = m.borrow_mut().get_mut(id) {
                    en.drag_from = None;
                }
            });
            clear_hover(id);
        }
        "keydown" => {
            let Some(k) = e.dyn_ref::<web_sys::KeyboardEvent>() else { return };
            let step: i64 = match k.key().as_str() {
                "ArrowRight" => 1,
                "ArrowLeft" => -1,
                "PageUp" => 20,
                "PageDown" => -20,
                "Escape" => {
                    clear_hover(id);
                    return;
                }
                _ => return,
            };
            e.prevent_default();
            let at = CHARTS.with(|m| {
                let mut m = m.borrow_mut();
                let en = m.get_mut(id)?;
                let s = en.chart.series.first()?;
                let n = s.x.len() as i64;
                if n == 0 {
                    return None;
                }
                let i = (en.key_index.map(|i| i as i64).unwrap_or(if step > 0 { -1 } else { n }) + step).clamp(0, n - 1) as usize;
                en.key_index = Some(i);
                let f = en.frame.as_ref()?;
                let (px, _) = f.to_pixel(if en.chart.categories.is_empty() { s.x[i] } else { i as f64 }, 1.0).or(f.to_pixel(s.x[i], 1.0))?;
                Some((px, (f.top + f.bottom) as f64 / 2.0, i))
            });
            if let Some((x, y, i)) = at {
                hover_at(id, x, y, Some(i));
            }
        }
        _ => {}
    }
}

fn hover_layer(id: &str) -> Option<(HtmlCanvasElement, CanvasRenderingContext2d)> {
    let c = canvas(&format!("{id}-hover"))?;
    let ctx = c.get_context("2d").ok()??.dyn_into::<CanvasRenderingContext2d>().ok()?;
    Some((c, ctx))
}

fn clear_hover(id: &str) {
    if let Some((c, ctx)) = hover_layer(id) {
        ctx.clear_rect(0.0, 0.0, c.width() as f64, c.height() as f64);
    }
    super::page::dom::set_text(&format!("{id}-readout"), "");
}

/// The crosshair at backend pixel (x, y) and, per series, the point nearest in x.
fn hover_at(id: &str, x: f64, y: f64, index: Option<usize>) {
    let Some((text, frame, (w, h, d), marks)) = CHARTS.with(|m| {
        let m = m.borrow();
        let en = m.get(id)?;
        let f = en.frame.clone()?;
        if !f.contains(x, y) {
            return None;
        }
        let (dx, dy) = f.to_data(x, y);
        let mut parts = Vec::new();
        let mut marks = Vec::new();
        if en.chart.categories.is_empty() {
            parts.push(format!("{} = {}", short(&en.chart.x_label), plot::format::readout(dx)));
        }
        for s in &en.chart.series {
            let best = match (index, s.mark) {
                (Some(i), _) if i < s.x.len() => Some(i),
                (_, Mark::Bars) => Some(dx.round().max(0.0) as usize).filter(|i| *i < s.y.len()),
                _ => nearest(&s.x, &s.y, dx, if s.mark == Mark::Dots { Some(dy) } else { None }),
            };
            if let Some(i) = best {
                let (px, py) = if s.mark == Mark::Bars { (i as f64, s.y[i]) } else { (s.x[i], s.y[i]) };
                let label = if s.label.is_empty() { short(&en.chart.y_label) } else { s.label.clone() };
                let name = en.chart.categories.get(i).map(|c| format!(" ({c})")).unwrap_or_default();
                parts.push(format!("{label}{name}: {}", plot::format::readout(py)));
                if let Some(p) = f.to_pixel(px, py) {
                    marks.push((p, s.color));
                }
            }
        }
        Some((parts.join(" · "), f, en.drawn, marks))
    }) else {
        clear_hover(id);
        return;
    };
    let Some((c, ctx)) = hover_layer(id) else { return };
    if c.width() != w || c.height() != h {
        c.set_width(w);
        c.set_height(h);
    }
    ctx.clear_rect(0.0, 0.0, w as f64, h as f64);
    ctx.set_stroke_style_str("rgba(0,0,0,0.45)");
    ctx.set_line_width(d);
    ctx.begin_path();
    ctx.move_to(x, frame.top as f64);
    ctx.line_to(x, frame.bottom as f64);
    ctx.move_to(frame.left as f64, y);
    ctx.line_to(frame.right as f64, y);
    ctx.stroke();
    for ((px, py), col) in marks {
        ctx.set_fill_style_str(&format!("rgb({},{},{})", col.0, col.1, col.2));
        ctx.begin_path();
        let _ = ctx.arc(px, py, 3.5 * d, 0.0, std::f64::consts::TAU);
        ctx.fill();
    }
    super::page::dom::set_text(&format!("{id}-readout"), &text);
}

/// The axis label up to its unit ("time t / s" → "time t").
fn short(label: &str) -> String {
    label.split(" / ").next().unwrap_or(label).trim().to_string()
}

/// Index of the point nearest to x (and to y too, for scatters).
fn nearest(xs: &[f64], ys: &[f64], x: f64, y: Option<f64>) -> Option<usize> {
    let (sx, sy) = (spread(xs), spread(ys));
    xs.iter()
        .zip(ys)
        .enumerate()
        .filter(|(_, (a, b))| a.is_finite() && b.is_finite())
        .map(|(i, (a, b))| {
            let dx = (a - x) / sx;
            let dy = y.map(|y| (b - y) / sy).unwrap_or(0.0);
            (i, dx * dx + dy * dy)
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

fn spread(v: &[f64]) -> f64 {
    let (lo, hi) = v.iter().filter(|x| x.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(*x), h.max(*x)));
    if hi > lo {
        hi - lo
    } else {
        1.0
    }
}
