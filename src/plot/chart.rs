//! What a chart is, as plain data: its series, rules, axes and the frame it was drawn in.
use super::*;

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
    /// A line drawn in dashes (legend too): tells apart a line that can lie on another, whose
    /// colour then shows through the gaps.
    pub dashed: bool,
}

impl Series {
    pub fn line(label: &str, x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Self { label: label.into(), x: x.to_vec(), y: y.to_vec(), color, mark: Mark::Line, dashed: false }
    }
    /// The same series drawn dashed (lines only).
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    pub fn dots(label: &str, x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Self { mark: Mark::Dots, ..Self::line(label, x, y, color) }
    }
    /// Bars, one per category; `None` leaves the slot empty (e.g. no held-out figure yet).
    pub fn bars(label: &str, y: &[Option<f64>], color: RGBColor) -> Self {
        let x = (0..y.len()).map(|i| i as f64).collect();
        Self { label: label.into(), x, y: y.iter().map(|v| v.unwrap_or(f64::NAN)).collect(), color, mark: Mark::Bars, dashed: false }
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

    pub(super) fn is_bars(&self) -> bool {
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
