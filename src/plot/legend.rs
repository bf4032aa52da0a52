//! Where the legend goes: the emptiest corner of the plot area, or a band of its own.
use super::*;

/// Where the legend goes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LegendAt {
    /// In the plot area's corner that covers the fewest data points, or in its own band above
    /// the data when every corner is crowded.
    #[default]
    EmptiestCorner,
    /// Always in its own band of rows under the title.
    Band,
}

/// A corner is crowded when more than this fraction of the drawn data (points, and line
/// samples every few pixels) falls under the legend there or within a few pixels of it.
pub const CROWDED: f64 = 0.002;

/// The legend's entries: label, colour, mark, dashed.
pub(super) fn legend_entries(chart: &Chart) -> Vec<(String, RGBColor, Mark, bool)> {
    chart
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| (s.label.clone(), s.color, s.mark, s.dashed && s.mark == Mark::Line))
        .chain(chart.rules.iter().filter(|r| !r.label.is_empty()).map(|r| (r.label.clone(), r.color, Mark::Line, false)))
        .collect()
}

/// The legend laid out in rows no wider than `max_w`: each entry's label (shortened to fit)
/// and its offset from the legend's top left, and the legend's size.
pub(super) fn legend_layout<DB: DrawingBackend>(
    tx: &Texts<DB>,
    entries: &[(String, RGBColor, Mark, bool)],
    max_w: i32,
) -> (Vec<(String, i32, i32)>, i32, i32) {
    let px = |v: f64| (v * tx.scale).round() as i32;
    let style = tx.style(11.0, &INK, HPos::Left, VPos::Top);
    let (sw, gap, lh) = (px(16.0), px(12.0), tx.size("Ag", &style).1);
    let (mut x, mut y, mut width) = (0, 0, 0);
    let mut out = Vec::new();
    for (label, _, _, _) in entries {
        let label = tx.fit(label, max_w - sw - px(4.0), &style);
        let ew = sw + px(4.0) + tx.size(&label, &style).0;
        if x > 0 && x + ew > max_w {
            x = 0;
            y += lh + px(3.0);
        }
        out.push((label, x, y));
        width = width.max(x + ew);
        x += ew + gap;
    }
    (out, width, y + lh)
}

pub(super) fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    tx: &Texts<DB>,
    entries: &[(String, RGBColor, Mark, bool)],
    placed: &[(String, i32, i32)],
    at: (i32, i32),
) -> Result<(), String> {
    let px = |v: f64| (v * tx.scale).round() as i32;
    let style = tx.style(11.0, &INK, HPos::Left, VPos::Top);
    let (sw, lh) = (px(16.0), tx.size("Ag", &style).1);
    for ((_, color, mark, dashed), (label, dx, dy)) in entries.iter().zip(placed) {
        let (x, y) = (at.0 + dx, at.1 + dy);
        let cy = y + lh / 2;
        match mark {
            Mark::Line if *dashed => {
                // The dash as the plot draws it, shorter so two dashes show in the swatch.
                let style = color.stroke_width(px(2.5).max(1) as u32);
                dashes(&[(x, cy), (x + sw, cy)], px(5.0).max(2) as f64, px(3.0).max(1) as f64)
                    .into_iter()
                    .try_for_each(|d| root.draw(&PathElement::new(d, style)))
            }
            Mark::Line => root.draw(&PathElement::new(vec![(x, cy), (x + sw, cy)], color.stroke_width(px(2.5).max(1) as u32))),
            Mark::Dots => root.draw(&Circle::new((x + sw / 2, cy), px(3.0).max(1), color.filled())),
            Mark::Bars => root.draw(&Rectangle::new([(x + px(3.0), y + 1), (x + sw - px(3.0), y + lh - 1)], color.filled())),
        }
        .map_err(|e| e.to_string())?;
        tx.draw(label, &style, (x + sw + px(4.0), y))?;
    }
    Ok(())
}

/// The data as drawn, in backend pixels: every point, and along lines a sample every few
/// pixels (a line crossing a box counts even between its points); bars and rules as the
/// pixels they cover, sampled on the same spacing.
pub fn data_pixels(chart: &Chart, f: &Frame, step: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let step = step.max(1.0);
    let bars = chart.is_bars();
    let nbars = chart.series.iter().filter(|s| s.mark == Mark::Bars).count().max(1);
    let mut bar_slot = 0;
    for s in &chart.series {
        match s.mark {
            Mark::Bars => {
                let slot_w = (f.right - f.left) as f64 / chart.categories.len().max(1) as f64;
                let bw = slot_w * 0.7 / nbars as f64;
                for (i, v) in s.y.iter().enumerate() {
                    let Some((_, top)) = f.to_pixel(if bars { i as f64 } else { s.x[i] }, *v) else { continue };
                    let x_l = f.left as f64 + slot_w * (i as f64 + 0.15) + bw * bar_slot as f64;
                    let top = top.clamp(f.top as f64, f.bottom as f64);
                    let mut y = top;
                    while y <= f.bottom as f64 {
                        let mut x = x_l;
                        while x <= x_l + bw {
                            out.push((x, y));
                            x += step;
                        }
                        y += step;
                    }
                }
                bar_slot += 1;
            }
            Mark::Dots | Mark::Line => {
                let mut last: Option<(f64, f64)> = None;
                for (x, y) in s.x.iter().zip(&s.y) {
                    let p = f.to_pixel(*x, *y).filter(|p| f.contains(p.0, p.1));
                    if let (Some(a), Some(b), Mark::Line) = (last, p, s.mark) {
                        let n = ((b.0 - a.0).hypot(b.1 - a.1) / step).floor() as usize;
                        for k in 1..n {
                            let u = k as f64 / n as f64;
                            out.push((a.0 + u * (b.0 - a.0), a.1 + u * (b.1 - a.1)));
                        }
                    }
                    if let Some(p) = p {
                        out.push(p);
                    }
                    last = p;
                }
            }
        }
    }
    for r in &chart.rules {
        if let Some(a) = axis_value(r.y, f.y_log).filter(|a| *a >= f.y.0 && *a <= f.y.1) {
            let py = f.bottom as f64 - (a - f.y.0) / (f.y.1 - f.y.0) * (f.bottom - f.top) as f64;
            let mut x = f.left as f64;
            while x <= f.right as f64 {
                out.push((x, py));
                x += step;
            }
        }
    }
    out
}

/// The corner of the plot area where a `lw`×`lh` legend covers the fewest data pixels, with
/// that count and the total; `None` when the legend does not fit in the area.
pub(super) fn emptiest_corner(chart: &Chart, f: &Frame, lw: i32, lh: i32, inset: i32, step: f64) -> Option<((i32, i32), usize, usize)> {
    let (aw, ah) = (f.right - f.left, f.bottom - f.top);
    if lw + 2 * inset > aw * 3 / 5 || lh + 2 * inset > ah * 2 / 5 {
        return None;
    }
    let pts = data_pixels(chart, f, step);
    let (xl, xr) = (f.left + inset, f.right - inset - lw);
    let (yt, yb) = (f.top + inset, f.bottom - inset - lh);
    // Top right first: on a tie the legend sits where people look for it.
    let corners = [(xr, yt), (xl, yt), (xr, yb), (xl, yb)];
    let pad = 2.0 * inset as f64;
    let under = |(cx, cy): (i32, i32)| {
        let (x0, y0, x1, y1) = (cx as f64 - pad, cy as f64 - pad, (cx + lw) as f64 + pad, (cy + lh) as f64 + pad);
        pts.iter().filter(|p| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1).count()
    };
    corners.into_iter().map(|c| (c, under(c))).min_by_key(|(_, n)| *n).map(|(c, n)| (c, n, pts.len()))
}
