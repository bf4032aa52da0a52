//! Line charts on `<canvas>` with plotters-canvas, sharp on high-DPI screens (the backing
//! store is sized to CSS size × devicePixelRatio; plotters-canvas does not do this itself).
use plotters::prelude::*;
use plotters_canvas::CanvasBackend;
use wasm_bindgen::JsCast;
use web_sys::HtmlCanvasElement;

#[derive(Clone, Copy)]
pub struct Series<'a> {
    pub label: &'a str,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub color: RGBColor,
    /// Draw as dots instead of a line (scatter of residuals, etc.).
    pub points: bool,
}

pub const BLUE: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(230, 120, 20);
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
pub const RED: RGBColor = RGBColor(214, 39, 40);
pub const GREY: RGBColor = RGBColor(120, 120, 120);
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);

pub struct Axes<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
}

fn range<'a>(series: &[Series<'a>], pick: impl Fn(&Series<'a>) -> &'a [f64]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &v in pick(s) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        return (lo - 0.5 - lo.abs() * 0.05, hi + 0.5 + hi.abs() * 0.05);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Draws `series` on the canvas with id `canvas_id`. Errors are returned as text.
pub fn line_chart(canvas_id: &str, axes: &Axes, series: &[Series]) -> Result<(), String> {
    let doc = web_sys::window().and_then(|w| w.document()).ok_or("no document")?;
    let canvas: HtmlCanvasElement =
        doc.get_element_by_id(canvas_id).ok_or_else(|| format!("no canvas {canvas_id}"))?.dyn_into().map_err(|_| "not a canvas")?;
    let dpr = web_sys::window().map(|w| w.device_pixel_ratio()).unwrap_or(1.0).max(1.0);
    let css_w = canvas.client_width().max(200) as f64;
    let css_h = canvas.client_height().max(150) as f64;
    canvas.set_width((css_w * dpr).round() as u32);
    canvas.set_height((css_h * dpr).round() as u32);
    let backend = CanvasBackend::with_canvas_object(canvas).ok_or("canvas backend")?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let px = |v: f64| (v * dpr).round() as i32;
    let font = |size: f64| ("sans-serif", size * dpr).into_font();
    let (x0, x1) = range(series, |s| s.x);
    let (y0, y1) = range(series, |s| s.y);
    let mut chart = ChartBuilder::on(&root)
        .caption(axes.title, font(14.0))
        .margin(px(8.0))
        .x_label_area_size(px(34.0))
        .y_label_area_size(px(62.0))
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(axes.x_label)
        .y_desc(axes.y_label)
        .label_style(font(11.0))
        .axis_desc_style(font(12.0))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for s in series {
        let color = s.color;
        let pts = s.x.iter().zip(s.y.iter()).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b));
        let anno = if s.points {
            chart.draw_series(pts.map(|p| Circle::new(p, px(1.5) as u32, color.filled()))).map_err(|e| e.to_string())?
        } else {
            chart.draw_series(LineSeries::new(pts, color.stroke_width(px(1.5) as u32))).map_err(|e| e.to_string())?
        };
        if !s.label.is_empty() {
            let w = px(16.0);
            anno.label(s.label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + w, y)], color.stroke_width(3)));
        }
    }
    if series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font(font(11.0))
            .background_style(WHITE.mix(0.85))
            .border_style(GREY)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}
