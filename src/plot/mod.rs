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

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    Line,
    Dots,
    /// One bar per category slot; several bar series sit side by side in each slot.
    Bars,
}

#[derive(Clone, Debug)]
pub struct Series {
    /// Shown in the legend; empty = not listed.
    pub label: String,
    pub x: Vec<f64>,
    /// NaN = no value here (a gap in a line, a missing bar).
    pub y: Vec<f64>,
    pub color: RGBColor,
    pub mark: Mark,
}

impl Series {
    pub fn line(label: &str, x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Self { label: label.into(), x: x.to_vec(), y: y.to_vec(), color, mark: Mark::Line }
    }
    pub fn dots(label: &str, x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Self { mark: Mark::Dots, ..Self::line(label, x, y, color) }
    }
    /// Bars, one per category; `None` leaves the slot empty (e.g. no held-out figure yet).
    pub fn bars(label: &str, y: &[Option<f64>], color: RGBColor) -> Self {
        let x = (0..y.len()).map(|i| i as f64).collect();
        Self { label: label.into(), x, y: y.iter().map(|v| v.unwrap_or(f64::NAN)).collect(), color, mark: Mark::Bars }
    }
}

/// A horizontal reference line across the plot (noise floor, confidence band).
#[derive(Clone, Debug)]
pub struct Rule {
    pub label: String,
    pub y: f64,
    pub color: RGBColor,
}

#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_log: bool,
    pub y_log: bool,
    pub series: Vec<Series>,
    pub rules: Vec<Rule>,
    /// Bar charts: the label of each x slot 0, 1, …
    pub categories: Vec<String>,
    /// Shown x range (zoom); `None` = all data.
    pub x_view: Option<(f64, f64)>,
    pub legend: LegendAt,
}

impl Chart {
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Default::default() }
    }
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
    pub fn rule(mut self, label: &str, y: f64, color: RGBColor) -> Self {
        self.rules.push(Rule { label: label.into(), y, color });
        self
    }
    pub fn log_y(mut self) -> Self {
        self.y_log = true;
        self
    }

    /// The error waterfall: one bar per model step, labelled by the effect it added, the
    /// in-sample NRMSE and (when known) the held-out NRMSE side by side, the noise floor as a
    /// line, log y.
    pub fn waterfall(steps: &[(String, f64, Option<f64>)], noise_floor: f64) -> Self {
        let ins: Vec<Option<f64>> = steps.iter().map(|s| Some(s.1)).collect();
        let held: Vec<Option<f64>> = steps.iter().map(|s| s.2).collect();
        let mut c = Chart::new("Error waterfall: NRMSE after each model step", "", "NRMSE (log)").log_y();
        c.categories = steps.iter().map(|s| s.0.clone()).collect();
        c.series.push(Series::bars("in-sample", &ins, BLUE));
        if held.iter().any(|h| h.is_some()) {
            c.series.push(Series::bars("held-out", &held, ORANGE));
        }
        if noise_floor.is_finite() && noise_floor > 0.0 {
            c = c.rule("noise floor", noise_floor, INK);
        }
        c
    }

    fn is_bars(&self) -> bool {
        !self.categories.is_empty()
    }
}

/// Where the data landed, for turning a pointer position back into data (hover readout, zoom).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Plot area in backend pixels.
    pub left: i32,
    pub top: i32,
    pub right: i32,
    pub bottom: i32,
    /// Shown ranges in axis space (log10 of the value on a log axis).
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_log: bool,
    pub y_log: bool,
    /// The legend's box (x0, y0, x1, y1) when it sits in a corner of the plot area.
    pub legend: Option<(i32, i32, i32, i32)>,
}

impl Frame {
    /// Data value at pixel (px, py).
    pub fn to_data(&self, px: f64, py: f64) -> (f64, f64) {
        let fx = (px - self.left as f64) / (self.right - self.left).max(1) as f64;
        let fy = (self.bottom as f64 - py) / (self.bottom - self.top).max(1) as f64;
        let ax = self.x.0 + fx * (self.x.1 - self.x.0);
        let ay = self.y.0 + fy * (self.y.1 - self.y.0);
        (if self.x_log { 10f64.powf(ax) } else { ax }, if self.y_log { 10f64.powf(ay) } else { ay })
    }
    /// Pixel of data value (x, y); `None` if it cannot be shown (≤ 0 on a log axis).
    pub fn to_pixel(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        let ax = axis_value(x, self.x_log)?;
        let ay = axis_value(y, self.y_log)?;
        let px = self.left as f64 + (ax - self.x.0) / (self.x.1 - self.x.0) * (self.right - self.left) as f64;
        let py = self.bottom as f64 - (ay - self.y.0) / (self.y.1 - self.y.0) * (self.bottom - self.top) as f64;
        Some((px, py))
    }
    pub fn contains(&self, px: f64, py: f64) -> bool {
        px >= self.left as f64 && px <= self.right as f64 && py >= self.top as f64 && py <= self.bottom as f64
    }
}

fn axis_value(v: f64, log: bool) -> Option<f64> {
    if !v.is_finite() {
        return None;
    }
    if log {
        (v > 0.0).then(|| v.log10())
    } else {
        Some(v)
    }
}

/// Range of the values in axis space, padded by 5 %.
fn span(values: impl Iterator<Item = f64>, log: bool, include_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter_map(|v| axis_value(v, log)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if include_zero && !log {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = if log { 0.5 } else { 0.5 + 0.05 * lo.abs() };
        return (lo - d, hi + d);
    }
    let pad = 0.05 * (hi - lo);
    (if include_zero && lo == 0.0 { 0.0 } else { lo - pad }, hi + pad)
}

/// Ticks of an axis in axis space with their labels, about `count` of them.
fn axis_ticks(lo: f64, hi: f64, log: bool, count: usize) -> (Vec<(f64, String)>, i32) {
    if log {
        let (k0, k1) = (lo.ceil() as i32, hi.floor() as i32);
        let decades = (k1 - k0 + 1).max(0) as usize;
        if decades >= 2 {
            let every = decades.div_ceil(count.max(1)).max(1);
            return ((k0..=k1).filter(|k| (k - k0) as usize % every == 0).map(|k| (k as f64, format::decade_label(k))).collect(), 0);
        }
        // Less than two decades shown: 1, 2, 5 × 10^k.
        let mut t = Vec::new();
        for k in (lo.floor() as i32)..=(hi.ceil() as i32) {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(k);
                let a = v.log10();
                if a >= lo && a <= hi {
                    t.push((a, format::readout(v)));
                }
            }
        }
        return (t, 0);
    }
    let e = format::axis_exponent(lo, hi);
    // At least two ticks: one alone gives no scale (a short plot asks for few).
    let (mut t, mut step) = format::ticks(lo, hi, count);
    for more in count + 1..count + 6 {
        if t.len() >= 2 {
            break;
        }
        (t, step) = format::ticks(lo, hi, more);
    }
    (t.into_iter().map(|v| (v, format::tick_label(v, step, e))).collect(), e)
}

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

/// The legend's entries: label, colour, mark.
fn legend_entries(chart: &Chart) -> Vec<(String, RGBColor, Mark)> {
    chart
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| (s.label.clone(), s.color, s.mark))
        .chain(chart.rules.iter().filter(|r| !r.label.is_empty()).map(|r| (r.label.clone(), r.color, Mark::Line)))
        .collect()
}

/// The legend laid out in rows no wider than `max_w`: each entry's label (shortened to fit)
/// and its offset from the legend's top left, and the legend's size.
fn legend_layout<DB: DrawingBackend>(
    tx: &Texts<DB>,
    entries: &[(String, RGBColor, Mark)],
    max_w: i32,
) -> (Vec<(String, i32, i32)>, i32, i32) {
    let px = |v: f64| (v * tx.scale).round() as i32;
    let style = tx.style(11.0, &INK, HPos::Left, VPos::Top);
    let (sw, gap, lh) = (px(16.0), px(12.0), tx.size("Ag", &style).1);
    let (mut x, mut y, mut width) = (0, 0, 0);
    let mut out = Vec::new();
    for (label, _, _) in entries {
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

fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    tx: &Texts<DB>,
    entries: &[(String, RGBColor, Mark)],
    placed: &[(String, i32, i32)],
    at: (i32, i32),
) -> Result<(), String> {
    let px = |v: f64| (v * tx.scale).round() as i32;
    let style = tx.style(11.0, &INK, HPos::Left, VPos::Top);
    let (sw, lh) = (px(16.0), tx.size("Ag", &style).1);
    for ((_, color, mark), (label, dx, dy)) in entries.iter().zip(placed) {
        let (x, y) = (at.0 + dx, at.1 + dy);
        let cy = y + lh / 2;
        match mark {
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

/// The corner of the plot area where a `lw`×`lh` legend covers the fewest data pixels, with
/// that count and the total; `None` when the legend does not fit in the area.
fn emptiest_corner(chart: &Chart, f: &Frame, lw: i32, lh: i32, inset: i32, step: f64) -> Option<((i32, i32), usize, usize)> {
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

    // Grid and y ticks: a label is drawn only if it clears the one below it.
    let grid = GRID.stroke_width(px(1.0).max(1) as u32);
    let mut last_y = i32::MAX;
    for (a, label) in &yt {
        let py = map_y(*a);
        root.draw(&PathElement::new(vec![(left, py), (right, py)], grid)).map_err(|e| e.to_string())?;
        if py + tick_h / 2 <= last_y - px(2.0) && py - tick_h / 2 >= 0 && py + tick_h / 2 <= h {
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
                            if run.len() > 1 {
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
