//! The lab's one plot layer: a chart is plain data ([`Chart`]); [`draw`] lays it out and draws
//! it on any plotters [`DrawingBackend`] — the page's canvas (sized to its box ×
//! devicePixelRatio by the web layer) or, in the native tests, the SVG backend. Every size is
//! given in CSS px and multiplied by `scale` (the device pixel ratio), so a chart looks the
//! same on every screen. The layout never lets two texts overlap: titles wrap or shorten,
//! the legend sits in the plot area's emptiest corner or in its own band above the data, tick counts follow the pixel width and a
//! tick label that would touch its neighbour or the edge is left out.
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub mod check;
pub mod device;
pub mod format;

pub mod axes;
pub mod chart;
pub mod legend;

use axes::*;
pub use chart::*;
use legend::*;
pub use legend::{data_pixels, LegendAt, CROWDED};
/// Okabe & Ito's colour-blind-safe palette (2008). Measured data are drawn in [`INK`];
/// models take the colours.
pub const INK: RGBColor = RGBColor(34, 34, 34);
pub const BLUE: RGBColor = RGBColor(0, 114, 178);
pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
pub const GREEN: RGBColor = RGBColor(0, 158, 115);
pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
pub const SKY: RGBColor = RGBColor(86, 180, 233);
pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
pub const GREY: RGBColor = RGBColor(120, 120, 120);
const GRID: RGBColor = RGBColor(232, 234, 238);
const FRAME: RGBColor = RGBColor(150, 155, 165);

struct Texts<'a, DB: DrawingBackend> {
    root: &'a DrawingArea<DB, Shift>,
    scale: f64,
}

impl<DB: DrawingBackend> Texts<'_, DB> {
    fn style(&self, px: f64, color: &'static RGBColor, h: HPos, v: VPos) -> TextStyle<'static> {
        TextStyle::from(("sans-serif", px * self.scale).into_font()).color(color).pos(Pos::new(h, v))
    }
    fn size(&self, text: &str, style: &TextStyle) -> (i32, i32) {
        self.root.estimate_text_size(text, style).map(|(w, h)| (w as i32, h as i32)).unwrap_or((0, 0))
    }
    /// `text`, shortened with "…" until it is at most `max_w` wide.
    fn fit(&self, text: &str, max_w: i32, style: &TextStyle) -> String {
        if self.size(text, style).0 <= max_w {
            return text.to_string();
        }
        let chars: Vec<char> = text.chars().collect();
        for n in (0..chars.len()).rev() {
            let s: String = chars[..n].iter().collect::<String>().trim_end().to_string() + "…";
            if self.size(&s, style).0 <= max_w {
                return if n == 0 { String::new() } else { s };
            }
        }
        String::new()
    }
    /// `text` wrapped at spaces into at most two lines of at most `max_w`, the second shortened.
    fn wrap2(&self, text: &str, max_w: i32, style: &TextStyle) -> Vec<String> {
        if self.size(text, style).0 <= max_w {
            return vec![text.to_string()];
        }
        let words: Vec<&str> = text.split(' ').collect();
        let mut first = String::new();
        let mut used = 0;
        for (i, w) in words.iter().enumerate() {
            let trial = if first.is_empty() { w.to_string() } else { format!("{first} {w}") };
            if self.size(&trial, style).0 > max_w {
                break;
            }
            first = trial;
            used = i + 1;
        }
        if used == 0 {
            return vec![self.fit(text, max_w, style)];
        }
        let rest = words[used..].join(" ");
        vec![first, self.fit(&rest, max_w, style)]
    }
    fn draw(&self, text: &str, style: &TextStyle, at: (i32, i32)) -> Result<(), String> {
        if text.is_empty() {
            return Ok(());
        }
        self.root.draw_text(text, style, at).map_err(|e| e.to_string())
    }
}

/// Clears the canvas and draws the title (one or two lines, centred): the texts, the size in
/// pixels and the height used.
fn begin<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    scale: f64,
    title: &str,
) -> Result<(Texts<'a, DB>, i32, i32, i32), String> {
    let tx = Texts { root, scale: scale.max(0.5) };
    let (w, h) = root.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let gap = (3.0 * tx.scale).round() as i32;
    let mut y = (6.0 * tx.scale).round() as i32;
    let style = tx.style(14.0, &INK, HPos::Center, VPos::Top);
    for line in tx.wrap2(title, w - 2 * y, &style) {
        tx.draw(&line, &style, (w / 2, y))?;
        y += tx.size("Ag", &style).1 + gap;
    }
    Ok((tx, w, h, y))
}

/// Everything the layout decided before drawing.
struct Layout {
    frame: Frame,
    yt: Vec<(f64, String)>,
    y_label: String,
    top_of_ylabel: i32,
    x_desc_top: i32,
}

/// Axis ranges, ticks and the plot area for a chart whose content starts at `y`.
fn layout<DB: DrawingBackend>(tx: &Texts<DB>, chart: &Chart, w: i32, h: i32, y: i32) -> Result<Layout, String> {
    let s = tx.scale;
    let px = |v: f64| (v * s).round() as i32;
    let pad = px(6.0);
    let bars = chart.is_bars();
    let (x0, x1) = if bars {
        (-0.5, chart.categories.len() as f64 - 0.5)
    } else if let Some(v) = chart.x_view.filter(|v| v.1 > v.0) {
        (axis_value(v.0, chart.x_log).unwrap_or(0.0), axis_value(v.1, chart.x_log).unwrap_or(1.0))
    } else {
        span(chart.series.iter().flat_map(|s| s.x.iter().copied()), chart.x_log, false)
    };
    let in_view = |x: f64| bars || axis_value(x, chart.x_log).is_some_and(|a| a >= x0 - 1e-12 && a <= x1 + 1e-12);
    let ys = chart
        .series
        .iter()
        .flat_map(|s| s.x.iter().zip(&s.y).filter(|(x, _)| in_view(**x)).map(|(_, y)| *y))
        .chain(chart.rules.iter().map(|r| r.y));
    let (y0, y1) = span(ys, chart.y_log, bars);

    // The y-axis label (with its ×10^k factor) on one line above the plot area.
    let tick_style = tx.style(11.0, &INK, HPos::Right, VPos::Center);
    let tick_h = tx.size("0", &tick_style).1;
    let desc_style = tx.style(12.0, &GREY, HPos::Left, VPos::Top);
    let desc_h = tx.size("Ag", &desc_style).1;
    let top_of_ylabel = y;
    let top = y + desc_h + px(6.0);
    let x_desc_top = h - pad - desc_h;
    let bottom = x_desc_top - px(4.0) - tick_h - px(5.0);
    if bottom - top < px(40.0) {
        return Err(format!("a {w}×{h} px canvas is too small for this chart"));
    }
    let plot_h = bottom - top;
    let y_count = ((plot_h as f64 / (tick_h as f64 * 2.2)) as usize).clamp(2, 8);
    let (yt, ye) = axis_ticks(y0, y1, chart.y_log, y_count);
    let y_label = if ye != 0 { format!("{} {}", chart.y_label, format::exponent_note(ye)) } else { chart.y_label.clone() };
    let label_w = yt.iter().map(|(_, l)| tx.size(l, &tick_style).0).max().unwrap_or(0);
    let left = pad + label_w + px(6.0);
    let right = w - pad - px(4.0);
    if right - left < px(60.0) {
        return Err(format!("a {w}×{h} px canvas is too narrow for this chart"));
    }
    let frame = Frame { left, top, right, bottom, x: (x0, x1), y: (y0, y1), x_log: chart.x_log, y_log: chart.y_log, legend: None };
    Ok(Layout { frame, yt, y_label, top_of_ylabel, x_desc_top })
}

/// Lays out and draws `chart` on `root`; `scale` is the device pixel ratio.
pub fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, scale: f64, chart: &Chart) -> Result<Frame, String> {
    let (tx, w, h, y) = begin(root, scale, &chart.title)?;
    let s = tx.scale;
    let px = |v: f64| (v * s).round() as i32;
    let pad = px(6.0);
    let entries = legend_entries(chart);

    // The legend in the emptiest corner of the plot area if one is empty enough, else in its
    // own band of rows under the title; never on the data.
    let mut corner = None;
    let mut lay = layout(&tx, chart, w, h, y)?;
    if !entries.is_empty() && chart.legend == LegendAt::EmptiestCorner {
        let f = &lay.frame;
        let (placed, lw, lh) = legend_layout(&tx, &entries, (f.right - f.left) / 2);
        let (bw, bh) = (lw + 2 * px(4.0), lh + 2 * px(3.0));
        if let Some((at, n, total)) = emptiest_corner(chart, f, bw, bh, px(4.0), px(3.0) as f64) {
            if (n as f64) <= CROWDED * total as f64 {
                corner = Some((placed, at, bw, bh));
            }
        }
    }
    let mut band = None;
    if corner.is_none() && !entries.is_empty() {
        let (placed, _, lh) = legend_layout(&tx, &entries, w - 2 * pad);
        band = Some((placed, y + px(2.0)));
        lay = layout(&tx, chart, w, h, y + px(2.0) + lh + px(4.0))?;
    }
    if let Some((placed, at)) = &band {
        draw_legend(root, &tx, &entries, placed, (pad, *at))?;
    }
    let Layout { mut frame, yt, y_label, top_of_ylabel, x_desc_top } = lay;
    let (left, top, right, bottom) = (frame.left, frame.top, frame.right, frame.bottom);
    let (x0, x1, y0, y1) = (frame.x.0, frame.x.1, frame.y.0, frame.y.1);
    let desc_style = tx.style(12.0, &GREY, HPos::Left, VPos::Top);
    let tick_style = tx.style(11.0, &INK, HPos::Right, VPos::Center);
    let tick_h = tx.size("0", &tick_style).1;
    tx.draw(&tx.fit(&y_label, w - 2 * pad, &desc_style), &desc_style, (pad, top_of_ylabel))?;
    if let Some((_, at, bw, bh)) = &corner {
        frame.legend = Some((at.0, at.1, at.0 + bw, at.1 + bh));
    }

    let map_x = |a: f64| left + ((a - x0) / (x1 - x0) * (right - left) as f64).round() as i32;
    let map_y = |a: f64| bottom - ((a - y0) / (y1 - y0) * (bottom - top) as f64).round() as i32;

    // Grid and y ticks: a label is drawn only if it clears the one below it by half a label
    // height (2 px let "0.02" sit on "0.01").
    let grid = GRID.stroke_width(px(1.0).max(1) as u32);
    let mut last_y = i32::MAX;
    for (a, label) in &yt {
        let py = map_y(*a);
        root.draw(&PathElement::new(vec![(left, py), (right, py)], grid)).map_err(|e| e.to_string())?;
        if py + tick_h / 2 <= last_y.saturating_sub((tick_h + 1) / 2) && py - tick_h / 2 >= 0 && py + tick_h / 2 <= h {
            tx.draw(label, &tick_style, (left - px(5.0), py))?;
            last_y = py - tick_h / 2;
        }
    }

    // X ticks: as many as the width holds at the widest label, each drawn only if it clears
    // its left neighbour and the canvas edges.
    let bars = chart.is_bars();
    let xs_style = tx.style(11.0, &INK, HPos::Center, VPos::Top);
    let (xt, x_label) = if bars {
        let slot = (right - left) / chart.categories.len().max(1) as i32 - px(4.0);
        (chart.categories.iter().enumerate().map(|(i, c)| (i as f64, tx.fit(c, slot, &xs_style))).collect(), chart.x_label.clone())
    } else {
        let probe = axis_ticks(x0, x1, chart.x_log, 6).0;
        let widest = probe.iter().map(|(_, l)| tx.size(l, &xs_style).0).max().unwrap_or(px(30.0));
        let count = (((right - left) as f64 / (widest as f64 + px(18.0) as f64).max(px(70.0) as f64)) as usize).clamp(2, 10);
        let (t, e) = axis_ticks(x0, x1, chart.x_log, count);
        // A ×10^k factor goes into the x label below.
        (t, if e != 0 { format!("{} {}", chart.x_label, format::exponent_note(e)) } else { chart.x_label.clone() })
    };
    let f = draw_rest(root, &tx, chart, &frame, xt, &x_label, x_desc_top, map_x, map_y, bars)?;
    if let Some((placed, at, bw, bh)) = &corner {
        // Over the data, on a white card (the corner chosen holds little of it).
        root.draw(&Rectangle::new([*at, (at.0 + bw, at.1 + bh)], WHITE.mix(0.9).filled())).map_err(|e| e.to_string())?;
        root.draw(&Rectangle::new([*at, (at.0 + bw, at.1 + bh)], GRID.stroke_width(px(1.0).max(1) as u32))).map_err(|e| e.to_string())?;
        draw_legend(root, &tx, &entries, placed, (at.0 + px(4.0), at.1 + px(3.0)))?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(f)
}

#[allow(clippy::too_many_arguments)]
fn draw_rest<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    tx: &Texts<DB>,
    chart: &Chart,
    f: &Frame,
    xt: Vec<(f64, String)>,
    x_label: &str,
    x_desc_top: i32,
    map_x: impl Fn(f64) -> i32,
    map_y: impl Fn(f64) -> i32,
    bars: bool,
) -> Result<Frame, String> {
    let s = tx.scale;
    let px = |v: f64| (v * s).round() as i32;
    let (w, _) = root.dim_in_pixel();
    let w = w as i32;
    let (left, top, right, bottom) = (f.left, f.top, f.right, f.bottom);
    let xs_style = tx.style(11.0, &INK, HPos::Center, VPos::Top);
    let grid = GRID.stroke_width(px(1.0).max(1) as u32);
    let mut last_right = i32::MIN;
    for (a, label) in &xt {
        let pxv = map_x(*a);
        if !bars {
            root.draw(&PathElement::new(vec![(pxv, top), (pxv, bottom)], grid)).map_err(|e| e.to_string())?;
        }
        let lw = tx.size(label, &xs_style).0;
        let (l, r) = (pxv - lw / 2, pxv + lw / 2);
        if l >= last_right + px(6.0) && l >= 0 && r <= w {
            tx.draw(label, &xs_style, (pxv, bottom + px(5.0)))?;
            last_right = r;
        }
    }
    let desc_style = tx.style(12.0, &GREY, HPos::Center, VPos::Top);
    tx.draw(&tx.fit(x_label, w - px(12.0), &desc_style), &desc_style, ((left + right) / 2, x_desc_top))?;
    let frame_style = FRAME.stroke_width(px(1.0).max(1) as u32);
    root.draw(&PathElement::new(vec![(left, top), (left, bottom), (right, bottom)], frame_style)).map_err(|e| e.to_string())?;

    // Data, clipped to the plot area.
    let inside = |p: (i32, i32)| p.0 >= left && p.0 <= right && p.1 >= top && p.1 <= bottom;
    let nbars = chart.series.iter().filter(|s| s.mark == Mark::Bars).count().max(1);
    let mut bar_slot = 0;
    for series in &chart.series {
        let pts = series.x.iter().zip(&series.y).map(|(x, y)| match (axis_value(*x, chart.x_log), axis_value(*y, chart.y_log)) {
            (Some(a), Some(b)) => Some((map_x(a), map_y(b))),
            _ => None,
        });
        match series.mark {
            Mark::Line => {
                let style = series.color.stroke_width(px(1.6).max(1) as u32);
                let mut run: Vec<(i32, i32)> = Vec::new();
                for p in pts.chain(std::iter::once(None)) {
                    match p.filter(|p| inside(*p)) {
                        Some(p) => run.push(p),
                        None => {
                            if run.len() > 1 && series.dashed {
                                for d in dashes(&run, px(7.0).max(2) as f64, px(5.0).max(2) as f64) {
                                    root.draw(&PathElement::new(d, style)).map_err(|e| e.to_string())?;
                                }
                            } else if run.len() > 1 {
                                root.draw(&PathElement::new(std::mem::take(&mut run), style)).map_err(|e| e.to_string())?;
                            }
                            run.clear();
                        }
                    }
                }
            }
            Mark::Dots => {
                let r = px(1.8).max(1);
                for p in pts.flatten().filter(|p| inside(*p)) {
                    root.draw(&Circle::new(p, r, series.color.filled())).map_err(|e| e.to_string())?;
                }
            }
            Mark::Bars => {
                let slot_w = (right - left) as f64 / chart.categories.len().max(1) as f64;
                let bw = slot_w * 0.7 / nbars as f64;
                for (i, v) in series.y.iter().enumerate() {
                    let Some(b) = axis_value(*v, chart.y_log) else { continue };
                    let x_l = left as f64 + slot_w * (i as f64 + 0.15) + bw * bar_slot as f64;
                    let top_px = map_y(b).clamp(top, bottom);
                    root.draw(&Rectangle::new(
                        [(x_l.round() as i32, top_px), ((x_l + bw).round() as i32 - 1, bottom)],
                        series.color.filled(),
                    ))
                    .map_err(|e| e.to_string())?;
                }
                bar_slot += 1;
            }
        }
    }
    for r in &chart.rules {
        if let Some(a) = axis_value(r.y, chart.y_log) {
            let py = map_y(a);
            if py >= top && py <= bottom {
                root.draw(&PathElement::new(vec![(left, py), (right, py)], r.color.stroke_width(px(1.5).max(1) as u32)))
                    .map_err(|e| e.to_string())?;
            }
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(f.clone())
}

/// A polyline cut into dashes `on` px long with `off` px gaps, measured along the line (the
/// pattern runs on across the line's vertices).
pub(super) fn dashes(line: &[(i32, i32)], on: f64, off: f64) -> Vec<Vec<(i32, i32)>> {
    let mut out: Vec<Vec<(i32, i32)>> = Vec::new();
    let (mut drawing, mut left) = (true, on);
    let mut cur: Vec<(i32, i32)> = line.first().map(|p| vec![*p]).unwrap_or_default();
    for w in line.windows(2) {
        let (a, b) = ((w[0].0 as f64, w[0].1 as f64), (w[1].0 as f64, w[1].1 as f64));
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut at = 0.0;
        while len - at > left {
            at += left;
            let q = ((a.0 + (b.0 - a.0) * at / len).round() as i32, (a.1 + (b.1 - a.1) * at / len).round() as i32);
            if drawing {
                cur.push(q);
                out.push(std::mem::take(&mut cur));
            } else {
                cur = vec![q];
            }
            drawing = !drawing;
            left = if drawing { on } else { off };
        }
        left -= len - at;
        if drawing {
            cur.push(w[1]);
        }
    }
    if drawing && cur.len() > 1 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::dashes;

    #[test]
    fn a_dashed_line_alternates_dashes_and_gaps_along_its_length() {
        // 100 px across a vertex at 30 px: dashes of 7 with gaps of 5 → starts 0, 12, 24, …
        let d = dashes(&[(0, 0), (30, 0), (30, 70)], 7.0, 5.0);
        assert_eq!(d.len(), 9, "{d:?}");
        assert_eq!(d[0], vec![(0, 0), (7, 0)]);
        assert_eq!(d[1], vec![(12, 0), (19, 0)]);
        // The third dash turns the corner: 24..30 then 30,0..30,1.
        assert_eq!(d[2], vec![(24, 0), (30, 0), (30, 1)]);
        let drawn: f64 =
            d.iter().flat_map(|s| s.windows(2)).map(|w| (((w[1].0 - w[0].0).pow(2) + (w[1].1 - w[0].1).pow(2)) as f64).sqrt()).sum();
        assert!((drawn - 9.0 * 7.0 + 5.0).abs() <= 6.0, "{drawn} px inked of 100");
        assert!(dashes(&[(0, 0)], 7.0, 5.0).is_empty());
    }
}
