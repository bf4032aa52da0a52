//! Measurement import (SPEC "Measurement files"): one CSV per bench test, parsed from text so
//! the page can pass what the browser read; no filesystem here.
use crate::InputError;
use serde::{Deserialize, Serialize};

/// Largest file accepted, bytes (≈ 800 000 samples of 40 characters).
pub const MAX_FILE_BYTES: usize = 32 * 1024 * 1024;
/// Fewest samples accepted in one test.
pub const MIN_SAMPLES: usize = 50;
/// Largest deviation of one time step from the median step, as a fraction of it, accepted as
/// uniform sampling (jitter, rounding of printed times). Larger ones are refused.
pub const SAMPLING_TOLERANCE: f64 = 0.02;

/// One bench test as read from its file (SI units).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    /// File name as given (used in messages and reports).
    pub file: String,
    /// The `#` comment lines, without the `#`.
    pub comments: Vec<String>,
    /// Time, s (strictly increasing, uniform within [`SAMPLING_TOLERANCE`]).
    pub t: Vec<f64>,
    /// Displacement, m.
    pub x: Vec<f64>,
    /// Force, N.
    pub force: Vec<f64>,
    /// Sample rate, Hz (from the mean step).
    pub rate: f64,
}

impl Measurement {
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0) - self.t.first().copied().unwrap_or(0.0)
    }
    /// Builds a measurement from arrays (e.g. a simulated record), checking it like a file.
    pub fn from_arrays(file: &str, t: Vec<f64>, x: Vec<f64>, force: Vec<f64>) -> Result<Measurement, InputError> {
        let lines: Vec<u64> = (0..t.len() as u64).map(|i| i + 2).collect();
        finish(file, Vec::new(), t, x, force, &lines)
    }
}

fn err(file: &str, line: Option<u64>, reason: impl Into<String>) -> InputError {
    match line {
        Some(l) => InputError::new(format!("{file}:{l}"), reason),
        None => InputError::new(file.to_string(), reason),
    }
}

/// Column roles and the factor to SI.
struct Columns {
    time: (usize, f64),
    disp: (usize, f64),
    force: (usize, f64),
}

fn find_columns(file: &str, line: u64, header: &csv::StringRecord) -> Result<Columns, InputError> {
    let names: Vec<String> = header.iter().map(|h| h.trim().trim_start_matches('\u{feff}').to_ascii_lowercase()).collect();
    let find = |choices: &[(&str, f64)]| -> Option<(usize, f64)> {
        choices.iter().find_map(|(name, k)| names.iter().position(|n| n == name).map(|i| (i, *k)))
    };
    let missing = |what: &str, accepted: &str| {
        err(file, Some(line), format!("missing column {what} (accepted: {accepted}; header has: {})", names.join(", ")))
    };
    let time = find(&[("time_s", 1.0), ("time_ms", 1e-3)]).ok_or_else(|| missing("time", "time_s, time_ms"))?;
    let disp = find(&[("displacement_m", 1.0), ("displacement_mm", 1e-3)])
        .ok_or_else(|| missing("displacement", "displacement_m, displacement_mm"))?;
    let force = find(&[("force_n", 1.0), ("force_kn", 1e3)]).ok_or_else(|| missing("force", "force_N, force_kN"))?;
    Ok(Columns { time, disp, force })
}

/// Parses one measurement file (SPEC): `#` comments, a header naming `time_s`,
/// `displacement_m|mm`, `force_N|kN` in any order and case, extra columns ignored. Every
/// problem is an [`InputError`] naming `file:line` and the reason.
pub fn parse_measurement(file: &str, text: &str) -> Result<Measurement, InputError> {
    parse_measurement_bytes(file, text.as_bytes())
}

/// As [`parse_measurement`], from raw bytes (checked for size and UTF-8 first).
pub fn parse_measurement_bytes(file: &str, bytes: &[u8]) -> Result<Measurement, InputError> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(err(
            file,
            None,
            format!("file is {:.1} MiB, over the limit of {} MiB for one test", bytes.len() as f64 / 1048576.0, MAX_FILE_BYTES / 1048576),
        ));
    }
    if let Err(e) = std::str::from_utf8(bytes) {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        return Err(err(file, Some(line), "not text (invalid UTF-8): is this a CSV file?"));
    }
    // Comments are collected by hand (csv's comment option would drop them silently).
    let mut comments = Vec::new();
    for l in std::str::from_utf8(bytes).unwrap_or("").lines() {
        if let Some(c) = l.trim_start().strip_prefix('#') {
            comments.push(c.trim().to_string());
        }
    }
    let mut rdr = csv::ReaderBuilder::new().has_headers(false).comment(Some(b'#')).flexible(true).trim(csv::Trim::All).from_reader(bytes);
    let mut header: Option<(Columns, u64)> = None;
    let (mut t, mut x, mut f, mut lines) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut rec = csv::StringRecord::new();
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map(|p| p.line());
                return Err(err(file, line, format!("not readable as CSV: {e}")));
            }
        }
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        if rec.iter().all(|c| c.is_empty()) {
            continue;
        }
        let Some((cols, _)) = &header else {
            header = Some((find_columns(file, line, &rec)?, line));
            continue;
        };
        let cell = |(i, k): (usize, f64), what: &str| -> Result<f64, InputError> {
            let raw =
                rec.get(i).ok_or_else(|| err(file, Some(line), format!("row has {} cells, no {what} (column {})", rec.len(), i + 1)))?;
            let v: f64 = raw.parse().map_err(|_| err(file, Some(line), format!("{what} '{raw}' is not a number")))?;
            if !v.is_finite() {
                return Err(err(file, Some(line), format!("{what} '{raw}' is not finite")));
            }
            Ok(v * k)
        };
        let tv = cell(cols.time, "time")?;
        let xv = cell(cols.disp, "displacement")?;
        let fv = cell(cols.force, "force")?;
        if let Some(&prev) = t.last() {
            if tv <= prev {
                return Err(err(file, Some(line), format!("time {tv} s is not after the previous sample's {prev} s (time must increase)")));
            }
        }
        t.push(tv);
        x.push(xv);
        f.push(fv);
        lines.push(line);
    }
    if header.is_none() {
        return Err(err(file, None, "no header row (expected time_s, displacement_m, force_N)"));
    }
    finish(file, comments, t, x, f, &lines)
}

fn finish(file: &str, comments: Vec<String>, t: Vec<f64>, x: Vec<f64>, force: Vec<f64>, lines: &[u64]) -> Result<Measurement, InputError> {
    if t.len() < MIN_SAMPLES {
        return Err(err(file, None, format!("only {} samples; at least {MIN_SAMPLES} are needed", t.len())));
    }
    for (i, w) in t.windows(2).enumerate() {
        if !(w[1] > w[0]) || !w[1].is_finite() {
            return Err(err(file, Some(lines[i + 1]), "time must increase"));
        }
    }
    for (v, what) in [(&x, "displacement"), (&force, "force")] {
        if let Some(i) = v.iter().position(|a| !a.is_finite()) {
            return Err(err(file, Some(lines[i]), format!("{what} is not finite")));
        }
    }
    let mut steps: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = steps.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let median = sorted[sorted.len() / 2];
    for (i, s) in steps.iter_mut().enumerate() {
        if (*s - median).abs() > SAMPLING_TOLERANCE * median {
            return Err(err(
                file,
                Some(lines[i + 1]),
                format!(
                    "irregular sampling: step of {:.6} s here, {:.6} s typical (over {:.0} %); resample the record to a uniform rate",
                    *s,
                    median,
                    SAMPLING_TOLERANCE * 100.0
                ),
            ));
        }
    }
    let rate = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    Ok(Measurement { file: file.to_string(), comments, t, x, force, rate })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(n: usize) -> String {
        (0..n).map(|i| format!("{},{},{}\n", i as f64 * 1e-3, 1e-3 * (i as f64 * 0.01).sin(), 10.0 * i as f64)).collect()
    }

    #[test]
    fn columns_in_any_order_case_and_units() {
        let mut s = String::from("# a comment\n# rig: INSTRON\nForce_kN, Extra ,TIME_S,Displacement_mm\n");
        for i in 0..60 {
            s.push_str(&format!("{},7,{},{}\n", 0.5, i as f64 * 0.001, 2.0));
        }
        let m = parse_measurement("a.csv", &s).unwrap();
        assert_eq!(m.comments, vec!["a comment", "rig: INSTRON"]);
        assert_eq!(m.len(), 60);
        assert!((m.force[0] - 500.0).abs() < 1e-9 && (m.x[0] - 0.002).abs() < 1e-12);
        assert!((m.rate - 1000.0).abs() < 1e-6);
    }

    #[test]
    fn bad_files_name_file_line_and_reason() {
        let e = parse_measurement("b.csv", &format!("time_s,force_N\n{}", body(60))).unwrap_err();
        assert!(e.input == "b.csv:1" && e.reason.contains("missing column displacement"), "{e}");
        let mut s = format!("time_s,displacement_m,force_N\n{}", body(60));
        s = s.replacen("0.002,", "0.002x,", 1);
        let e = parse_measurement("c.csv", &s).unwrap_err();
        assert!(e.input == "c.csv:4" && e.reason.contains("not a number"), "{e}");
        let s = format!("time_s,displacement_m,force_N\n{}0.5,0,NaN\n", body(60));
        let e = parse_measurement("d.csv", &s).unwrap_err();
        assert!(e.input == "d.csv:62" && e.reason.contains("not finite"), "{e}");
        let s = format!("time_s,displacement_m,force_N\n{}0.01,0,1\n", body(60));
        let e = parse_measurement("e.csv", &s).unwrap_err();
        assert!(e.input == "e.csv:62" && e.reason.contains("increase"), "{e}");
        let e = parse_measurement("f.csv", &format!("time_s,displacement_m,force_N\n{}", body(10))).unwrap_err();
        assert!(e.input == "f.csv" && e.reason.contains("only 10 samples"), "{e}");
        let mut s = String::from("time_s,displacement_m,force_N\n");
        for i in 0..60 {
            let t = if i < 30 { i as f64 * 1e-3 } else { (i + 5) as f64 * 1e-3 }; // 5 samples missing
            s.push_str(&format!("{t},0,0\n"));
        }
        let e = parse_measurement("g.csv", &s).unwrap_err();
        assert!(e.input == "g.csv:32" && e.reason.contains("irregular sampling"), "{e}");
        let big = vec![b'1'; MAX_FILE_BYTES + 1];
        let e = parse_measurement_bytes("h.csv", &big).unwrap_err();
        assert!(e.input == "h.csv" && e.reason.contains("over the limit"), "{e}");
        let e = parse_measurement("i.csv", "# only comments\n").unwrap_err();
        assert!(e.reason.contains("no header"), "{e}");
        let s = format!("time_s,displacement_m,force_N\n{}0.5,0\n", body(60));
        let e = parse_measurement("j.csv", &s).unwrap_err();
        assert!(e.input == "j.csv:62" && e.reason.contains("no force"), "{e}");
    }
}
