//! Measurement import (SPEC "Measurement files"): one CSV per bench test, parsed from text so
//! the page can pass what the browser read; no filesystem here. Besides SPEC's layout it reads
//! what rig software exports (headers with units, a units row, `;` or tab separators, decimal
//! commas, quoted cells) and records which column was read as what ([`ColumnReading`]).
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
    /// Which column was read as time, displacement and force, in which unit (empty for a
    /// record made from arrays, e.g. a simulation).
    #[serde(default)]
    pub columns: Vec<ColumnReading>,
    /// How the file was laid out (separator, decimal mark, units row).
    #[serde(default)]
    pub layout: Layout,
}

/// What one column of a measurement file was read as.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColumnReading {
    /// `time`, `displacement` or `force`.
    pub quantity: String,
    /// Column number as a spreadsheet counts (1 = first).
    pub column: usize,
    /// The header cell as written.
    pub header: String,
    /// The unit as written in the header or the units row (`s`, `ms`, `m`, `mm`, `N`, `kN`).
    pub unit: String,
    /// Factor from that unit to SI (s, m, N).
    pub to_si: f64,
}

/// The layout a measurement file was read with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Layout {
    /// Cell separator: `,`, `;` or a tab.
    pub separator: char,
    /// Numbers written with a decimal comma (`0,25`).
    pub decimal_comma: bool,
    /// Line of the units row under the header, if the file has one.
    pub units_line: Option<u64>,
}

impl Default for Layout {
    fn default() -> Self {
        Self { separator: ',', decimal_comma: false, units_line: None }
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sep = match self.separator {
            '\t' => "tab",
            ';' => "';'",
            _ => "','",
        };
        write!(f, "{sep}-separated, decimal {}", if self.decimal_comma { "comma" } else { "point" })?;
        if let Some(l) = self.units_line {
            write!(f, ", units row on line {l}")?;
        }
        Ok(())
    }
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
    /// One line saying which column was read as what: "time = 'Time (s)' (column 1, s);
    /// displacement = 'Position (mm)' (column 2, mm); …; ';'-separated, decimal comma".
    /// Empty for a record made from arrays.
    pub fn reading(&self) -> String {
        if self.columns.is_empty() {
            return String::new();
        }
        let cols: Vec<String> =
            self.columns.iter().map(|c| format!("{} = '{}' (column {}, {})", c.quantity, c.header, c.column, c.unit)).collect();
        format!("{}; {}", cols.join("; "), self.layout)
    }
}

fn err(file: &str, line: Option<u64>, reason: impl Into<String>) -> InputError {
    match line {
        Some(l) => InputError::new(format!("{file}:{l}"), reason),
        None => InputError::new(file.to_string(), reason),
    }
}

/// A quantity the reader looks for: its header names (lower case, unit removed) and units.
struct Quantity {
    name: &'static str,
    headers: &'static [&'static str],
    units: &'static [(&'static str, f64)],
}

/// SPEC's names (`time_s`, `displacement_mm`, `force_kN`) and the spellings rig software
/// writes (INSTRON: `Time (s)`, `Position (mm)`, `Load (kN)`, `Total Time (s)`,
/// `Position(Linear:Position) (mm)`; others: `Extension`, `Stroke`), matched without case.
const QUANTITIES: [Quantity; 3] = [
    Quantity {
        name: "time",
        headers: &["time", "t", "total time", "test time", "elapsed time", "running time"],
        units: &[("s", 1.0), ("sec", 1.0), ("ms", 1e-3)],
    },
    Quantity {
        name: "displacement",
        headers: &["displacement", "position", "extension", "stroke", "disp", "x"],
        units: &[("m", 1.0), ("mm", 1e-3)],
    },
    Quantity { name: "force", headers: &["force", "load", "f"], units: &[("n", 1.0), ("kn", 1e3)] },
];

/// Every unit token any quantity accepts (for SPEC's `name_unit` spelling).
fn is_unit_token(u: &str) -> bool {
    QUANTITIES.iter().any(|q| q.units.iter().any(|(n, _)| *n == u))
}

/// Strips one pair of enclosing brackets, `(mm)` or `[mm]`.
fn unbracket(s: &str) -> &str {
    let s = s.trim();
    for (o, c) in [('(', ')'), ('[', ']')] {
        if let Some(inner) = s.strip_prefix(o).and_then(|r| r.strip_suffix(c)) {
            return inner.trim();
        }
    }
    s
}

/// Splits a header cell into its name (lower case, channel qualifiers such as
/// `(Linear:Position)` removed) and its unit, if written: `Load (kN)`, `Time [ms]`, `force_kN`.
fn split_header(cell: &str) -> (String, Option<String>) {
    let s = cell.trim().trim_start_matches('\u{feff}').trim().to_lowercase();
    let (mut base, unit) = match s.chars().last() {
        Some(close @ (')' | ']')) => {
            let open = if close == ')' { '(' } else { '[' };
            match s.rfind(open) {
                Some(i) => (s[..i].to_string(), Some(s[i + 1..s.len() - 1].trim().to_string())),
                None => (s.clone(), None),
            }
        }
        _ => match s.rsplit_once('_') {
            Some((b, u)) if is_unit_token(u) => (b.to_string(), Some(u.to_string())),
            _ => (s.clone(), None),
        },
    };
    // Remove what is left in brackets (a channel name) and tidy the spaces.
    while let (Some(i), Some(j)) = (base.find('('), base.find(')')) {
        if j < i {
            break;
        }
        base.replace_range(i..=j, " ");
    }
    let base = base.replace('_', " ").split_whitespace().collect::<Vec<_>>().join(" ");
    (base, unit.filter(|u| !u.is_empty()))
}

/// The three columns found in the header (and the units row), with their readings.
struct Columns {
    /// (index, factor to SI) for time, displacement, force.
    at: [(usize, f64); 3],
    readings: Vec<ColumnReading>,
}

/// Finds time, displacement and force in the header. Refuses a missing column, two columns
/// that could be the same quantity, and a unit that is missing, unknown or contradicted by
/// the units row.
fn find_columns(
    file: &str,
    line: u64,
    header: &csv::StringRecord,
    units_row: Option<(&csv::StringRecord, u64)>,
) -> Result<Columns, InputError> {
    let split: Vec<(String, Option<String>)> = header.iter().map(split_header).collect();
    let mut at = [(0, 1.0); 3];
    let mut readings = Vec::new();
    for (qi, q) in QUANTITIES.iter().enumerate() {
        let found: Vec<usize> = (0..split.len()).filter(|&i| q.headers.contains(&split[i].0.as_str())).collect();
        let shown = |i: usize| format!("'{}' (column {})", header[i].trim(), i + 1);
        let i = match found.as_slice() {
            [] => {
                return Err(err(
                    file,
                    Some(line),
                    format!(
                        "missing column {} (accepted names: {}, with the unit in brackets, e.g. 'Load (kN)', or as in SPEC, e.g. time_s, displacement_mm, force_N; header has: {})",
                        q.name,
                        q.headers.join(", "),
                        header.iter().map(|h| h.trim()).collect::<Vec<_>>().join(", ")
                    ),
                ))
            }
            [i] => *i,
            many => {
                return Err(err(
                    file,
                    Some(line),
                    format!(
                        "{} columns could be the {}: {}; remove or rename all but one",
                        many.len(),
                        q.name,
                        many.iter().map(|&i| shown(i)).collect::<Vec<_>>().join(" and ")
                    ),
                ))
            }
        };
        let from_header = split[i].1.clone();
        let from_row = units_row.and_then(|(r, _)| r.get(i)).map(|c| unbracket(c).to_lowercase()).filter(|u| !u.is_empty());
        let units_line = units_row.map(|(_, l)| l);
        let unit = match (from_header, from_row) {
            (Some(h), Some(r)) if h != r => {
                return Err(err(
                    file,
                    units_line,
                    format!("column {} says its unit is '{h}' in the header but '{r}' in the units row", shown(i)),
                ))
            }
            (Some(u), _) | (None, Some(u)) => u,
            (None, None) => {
                return Err(err(
                    file,
                    Some(line),
                    format!(
                        "column {} has no unit: is the {} in {}? Write it in the header, e.g. '{} ({})', or in a units row under it",
                        shown(i),
                        q.name,
                        q.units.iter().map(|(u, _)| display_unit(u)).collect::<Vec<_>>().join(" or "),
                        header[i].trim(),
                        display_unit(q.units[q.units.len() - 1].0)
                    ),
                ))
            }
        };
        let Some(&(_, k)) = q.units.iter().find(|(u, _)| *u == unit) else {
            return Err(err(
                file,
                if split[i].1.is_some() { Some(line) } else { units_line },
                format!(
                    "unknown unit '{unit}' for the {} in column {} (accepted: {})",
                    q.name,
                    shown(i),
                    q.units.iter().map(|(u, _)| display_unit(u)).collect::<Vec<_>>().join(", ")
                ),
            ));
        };
        at[qi] = (i, k);
        readings.push(ColumnReading {
            quantity: q.name.to_string(),
            column: i + 1,
            header: header[i].trim().trim_start_matches('\u{feff}').to_string(),
            unit: display_unit(&unit).to_string(),
            to_si: k,
        });
    }
    Ok(Columns { at, readings })
}

/// A unit in its usual spelling (`kN`, `N`, not `kn`).
fn display_unit(u: &str) -> &str {
    match u {
        "n" => "N",
        "kn" => "kN",
        other => other,
    }
}

/// The separator of the header line: a tab or `;` if it has one (outside quotes), else `,`.
fn detect_separator(header_line: &str) -> u8 {
    let (mut quoted, mut tabs, mut semis) = (false, 0, 0);
    for c in header_line.chars() {
        match c {
            '"' => quoted = !quoted,
            '\t' if !quoted => tabs += 1,
            ';' if !quoted => semis += 1,
            _ => {}
        }
    }
    if tabs > 0 {
        b'\t'
    } else if semis > 0 {
        b';'
    } else {
        b','
    }
}

/// The decimal mark of the numbers seen so far in a file: one file uses one.
#[derive(Clone, Copy, PartialEq)]
enum Decimal {
    Unknown,
    Point,
    Comma,
}

/// Reads one number cell. A `,` inside a cell is a decimal comma (the CSV reader has already
/// split the cells); a file may not use both marks, since `1.234` next to `0,5` could be a
/// thousands separator.
fn number(raw: &str, mark: &mut Decimal) -> Result<f64, String> {
    let (comma, point) = (raw.contains(','), raw.contains('.'));
    let seen = match (comma, point) {
        (true, true) => return Err(format!("'{raw}' has both '.' and ',' (a thousands separator?); export numbers without one")),
        (true, false) => Decimal::Comma,
        (false, true) => Decimal::Point,
        (false, false) => Decimal::Unknown,
    };
    if seen != Decimal::Unknown {
        if *mark != Decimal::Unknown && *mark != seen {
            let (now, before) = if seen == Decimal::Comma { ("comma", "points") } else { ("point", "commas") };
            return Err(format!(
                "'{raw}' has a decimal {now} but earlier numbers have decimal {before}; one file must use one decimal mark"
            ));
        }
        *mark = seen;
    }
    let v: f64 = if comma { raw.replace(',', ".").parse() } else { raw.parse() }.map_err(|_| format!("'{raw}' is not a number"))?;
    Ok(v)
}

/// Whether a record is a units row: no cell is a number, and some cell is not empty.
fn is_units_row(rec: &csv::StringRecord) -> bool {
    rec.iter().any(|c| !c.is_empty()) && rec.iter().all(|c| number(c, &mut Decimal::Unknown).is_err())
}

/// Parses one measurement file (SPEC, and the layouts rig software writes): `#` comments; a
/// header naming time, displacement and force (SPEC's `time_s`, `displacement_m|mm`,
/// `force_N|kN`, or `Time (s)`, `Position [mm]`, `Load (kN)` …) in any order and case, extra
/// columns ignored; optionally a units row under it (`(s)`, `mm`, `[kN]`); cells separated by
/// `,`, `;` or tabs, quoted or not; decimal points or, where a `,` cannot be the separator
/// (`;`, tab or quoted cells), decimal commas. Every problem is an [`InputError`] naming
/// `file:line` and the reason; what stays ambiguous (two force columns, no unit, decimal
/// commas in a `,`-separated file, both decimal marks) is refused with the reason.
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
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
            return Err(err(file, Some(line), "not text (invalid UTF-8): is this a CSV file?"));
        }
    };
    // Comments are collected by hand (csv's comment option would drop them silently).
    let mut comments = Vec::new();
    for l in text.lines() {
        if let Some(c) = l.trim_start().strip_prefix('#') {
            comments.push(c.trim().to_string());
        }
    }
    let header_line = text.lines().find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#')).unwrap_or("");
    let separator = detect_separator(header_line);
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .delimiter(separator)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let mut header: Option<(csv::StringRecord, u64)> = None;
    let mut cols: Option<Columns> = None;
    let mut units_line = None;
    let mut mark = Decimal::Unknown;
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
        let Some((head, head_line)) = &header else {
            header = Some((rec.clone(), line));
            continue;
        };
        if cols.is_none() {
            // The first record under the header: a units row, or the first data row.
            let units = is_units_row(&rec).then_some((&rec, line));
            cols = Some(find_columns(file, *head_line, head, units)?);
            if units.is_some() {
                units_line = Some(line);
                continue;
            }
        }
        let c = cols.as_ref().expect("found above");
        read_row(file, line, &rec, head.len(), separator, c, &mut mark, (&mut t, &mut x, &mut f))?;
        lines.push(line);
    }
    let Some((head, head_line)) = &header else {
        return Err(err(file, None, "no header row (expected time_s, displacement_m, force_N or e.g. Time (s), Position (mm), Load (kN))"));
    };
    let cols = match cols {
        Some(c) => c,
        None => find_columns(file, *head_line, head, None)?,
    };
    let mut m = finish(file, comments, t, x, f, &lines)?;
    m.columns = cols.readings;
    m.layout = Layout { separator: separator as char, decimal_comma: mark == Decimal::Comma, units_line };
    Ok(m)
}

/// Reads time, displacement and force from one data row and appends them.
#[allow(clippy::too_many_arguments)]
fn read_row(
    file: &str,
    line: u64,
    rec: &csv::StringRecord,
    header_len: usize,
    separator: u8,
    cols: &Columns,
    mark: &mut Decimal,
    (t, x, f): (&mut Vec<f64>, &mut Vec<f64>, &mut Vec<f64>),
) -> Result<(), InputError> {
    let used = (0..rec.len()).rev().find(|&i| !rec[i].is_empty()).map_or(0, |i| i + 1);
    if used > header_len {
        let why = if separator == b',' {
            "; with ',' between cells, are these decimal commas? Export with ';' between cells, or quote the numbers"
        } else {
            ""
        };
        return Err(err(file, Some(line), format!("row has {used} cells but the header has {header_len}{why}")));
    }
    let mut v = [0.0; 3];
    for (k, (&(i, to_si), q)) in cols.at.iter().zip(&QUANTITIES).enumerate() {
        let what = q.name;
        let raw = rec.get(i).ok_or_else(|| err(file, Some(line), format!("row has {} cells, no {what} (column {})", rec.len(), i + 1)))?;
        let n = number(raw, mark).map_err(|reason| err(file, Some(line), format!("{what} {reason}")))?;
        if !n.is_finite() {
            return Err(err(file, Some(line), format!("{what} '{raw}' is not finite")));
        }
        v[k] = n * to_si;
    }
    if let Some(&prev) = t.last() {
        if v[0] <= prev {
            return Err(err(file, Some(line), format!("time {} s is not after the previous sample's {prev} s (time must increase)", v[0])));
        }
    }
    t.push(v[0]);
    x.push(v[1]);
    f.push(v[2]);
    Ok(())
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
    crate::sorting::sort_floats(&mut sorted);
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
    Ok(Measurement { file: file.to_string(), comments, t, x, force, rate, ..Default::default() })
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
