//! Measurement files as rig software writes them (INSTRON-style headers with units, units rows,
//! quoted cells, `;` with decimal commas, tabs), read to the same SI record as SPEC's format;
//! and what stays ambiguous refused with the reason.
//!
//! The record is SYNTHETIC: 200 samples at 1 kHz of a 3 Hz sine, x = 10 mm·sin(2π·3t),
//! F = 400 N·cos(2π·3t) + 50 N, written with 6 significant decimals in each layout.
use inerter_lab::identify::measurement::Measurement;
use inerter_lab::identify::parse_measurement;

const N: usize = 200;

/// (t s, x m, F N) of the synthetic record.
fn sample(i: usize) -> (f64, f64, f64) {
    let t = i as f64 * 1e-3;
    let w = 2.0 * std::f64::consts::PI * 3.0 * t;
    (t, 0.01 * w.sin(), 400.0 * w.cos() + 50.0)
}

/// The record written as rows: `cells(t, x, F)` gives the cells, joined by `sep`.
fn file(head: &str, sep: &str, cells: impl Fn(f64, f64, f64) -> [String; 3]) -> String {
    let mut s = String::from(head);
    for i in 0..N {
        let (t, x, f) = sample(i);
        s.push_str(&cells(t, x, f).join(sep));
        s.push('\n');
    }
    s
}

fn comma(v: String) -> String {
    v.replace('.', ",")
}

/// Every value equals the synthetic record to the printed precision (SI units).
fn same_record(m: &Measurement, x_step: f64, f_step: f64) {
    assert_eq!(m.len(), N, "{}", m.file);
    for i in 0..N {
        let (t, x, f) = sample(i);
        assert!((m.t[i] - t).abs() < 1e-9, "{} t[{i}] = {}", m.file, m.t[i]);
        assert!((m.x[i] - x).abs() <= x_step, "{} x[{i}] = {} vs {x}", m.file, m.x[i]);
        assert!((m.force[i] - f).abs() <= f_step, "{} F[{i}] = {} vs {f}", m.file, m.force[i]);
    }
    assert!((m.rate - 1000.0).abs() < 1e-6);
}

/// Reads `text`, checks it against the synthetic record (force to `f_step` N, the printed
/// precision) and checks which (column, unit) was read as time, displacement and force.
fn read_as(name: &str, text: &str, f_step: f64, columns: [(usize, &str); 3]) -> Measurement {
    let m = parse_measurement(name, text).unwrap();
    same_record(&m, 1e-9, f_step);
    let got: Vec<(&str, usize, &str)> = m.columns.iter().map(|c| (c.quantity.as_str(), c.column, c.unit.as_str())).collect();
    let want: Vec<(&str, usize, &str)> = ["time", "displacement", "force"].iter().zip(columns).map(|(q, (c, u))| (*q, c, u)).collect();
    assert_eq!(got, want, "{name}");
    m
}

#[test]
fn spec_format_reports_its_columns() {
    let text =
        file("# SYNTHETIC\ntime_s,displacement_m,force_N\n", ",", |t, x, f| [format!("{t:.6}"), format!("{x:.9}"), format!("{f:.6}")]);
    let m = read_as("spec.csv", &text, 1e-6, [(1, "s"), (2, "m"), (3, "N")]);
    assert_eq!((m.layout.separator, m.layout.decimal_comma, m.layout.units_line), (',', false, None));
    assert_eq!(
        m.reading(),
        "time = 'time_s' (column 1, s); displacement = 'displacement_m' (column 2, m); force = 'force_N' (column 3, N); ','-separated, decimal point"
    );
}

/// INSTRON-style: quoted header cells with units in parentheses, mm and kN.
#[test]
fn instron_headers_with_units_in_parentheses() {
    let text = file("\"Time (s)\",\"Position (mm)\",\"Load (kN)\"\n", ",", |t, x, f| {
        [format!("\"{t:.6}\""), format!("\"{:.6}\"", x * 1e3), format!("\"{:.6}\"", f / 1e3)]
    });
    let m = read_as("instron.csv", &text, 1e-3, [(1, "s"), (2, "mm"), (3, "kN")]);
    assert_eq!(m.columns[2].header, "Load (kN)");
    assert_eq!(m.columns[2].to_si, 1e3);
    // Windows tools often start the file with a byte-order mark, here before a quote.
    let m = read_as("bom.csv", &format!("\u{feff}{text}"), 1e-3, [(1, "s"), (2, "mm"), (3, "kN")]);
    assert_eq!(m.columns[0].header, "Time (s)");
}

/// A WaveMatrix-style export: channel names in brackets before the unit, extra columns, a
/// units row whose cells agree with the header.
#[test]
fn channel_qualified_headers_extra_columns_and_a_units_row() {
    let head = "Total Time (s),Elapsed Cycles,Position(Linear:Position) (mm),Load(Linear:Load) (kN)\n(s),,(mm),(kN)\n";
    let text = file(head, ",", |t, x, f| [format!("{t:.6},7"), format!("{:.6}", x * 1e3), format!("{:.6}", f / 1e3)]);
    let m = read_as("wavematrix.csv", &text, 1e-3, [(1, "s"), (3, "mm"), (4, "kN")]);
    assert_eq!(m.layout.units_line, Some(2));
}

/// A units row supplies the units a plain header lacks: `Time, Extension, Load` over `s, mm, N`.
#[test]
fn units_row_under_a_plain_header() {
    let text = file("# SYNTHETIC\nTime,Extension,Load\ns,[mm],N\n", ",", |t, x, f| {
        [format!("{t:.6}"), format!("{:.6}", x * 1e3), format!("{f:.6}")]
    });
    let m = read_as("units-row.csv", &text, 1e-6, [(1, "s"), (2, "mm"), (3, "N")]);
    assert_eq!(m.layout.units_line, Some(3));
}

/// A European spreadsheet export: `;` between cells, decimal commas, units in square brackets,
/// time in ms.
#[test]
fn semicolon_separated_with_decimal_commas() {
    let text = file("Time [ms];Position [mm];Force [kN]\n", ";", |t, x, f| {
        [comma(format!("{:.3}", t * 1e3)), comma(format!("{:.6}", x * 1e3)), comma(format!("{:.6}", f / 1e3))]
    });
    assert!(text.contains("\n1,000;"), "the file really has decimal commas");
    let m = read_as("europe.csv", &text, 1e-3, [(1, "ms"), (2, "mm"), (3, "kN")]);
    assert!(m.layout.decimal_comma && m.layout.separator == ';');
    assert!(m.reading().ends_with("';'-separated, decimal comma"), "{}", m.reading());
}

#[test]
fn tab_separated_with_a_units_row_and_columns_in_another_order() {
    let text = file("Load\tStroke\tTime\n(N)\t(m)\t(s)\n", "\t", |t, x, f| [format!("{f:.6}"), format!("{x:.9}"), format!("{t:.6}")]);
    let m = read_as("tabs.txt", &text, 1e-6, [(3, "s"), (2, "m"), (1, "N")]);
    assert_eq!(m.layout.separator, '\t');
}

/// In a `,`-separated file a decimal comma is unambiguous inside quotes.
#[test]
fn quoted_decimal_commas_in_a_comma_separated_file() {
    let text = file("Time (s),Position (mm),Load (N)\n", ",", |t, x, f| {
        [
            format!("\"{}\"", comma(format!("{t:.6}"))),
            format!("\"{}\"", comma(format!("{:.6}", x * 1e3))),
            format!("\"{}\"", comma(format!("{f:.6}"))),
        ]
    });
    let m = read_as("quoted.csv", &text, 1e-6, [(1, "s"), (2, "mm"), (3, "N")]);
    assert!(m.layout.decimal_comma);
}

/// (file text, expected `input`, words the reason must contain).
fn refused(name: &str, text: &str, input: &str, words: &[&str]) {
    let e = parse_measurement(name, text).unwrap_err();
    assert_eq!(e.input, input, "{e}");
    for w in words {
        assert!(e.reason.contains(w), "'{w}' not in: {e}");
    }
}

#[test]
fn what_stays_ambiguous_is_refused_with_the_reason() {
    let rows = |sep: &str| file("", sep, |t, x, f| [format!("{t:.6}"), format!("{:.6}", x * 1e3), format!("{f:.6}")]);
    // Two columns could be the force.
    refused(
        "two.csv",
        &format!("Time (s),Position (mm),Load (kN),Force (N)\n{}", rows(",")),
        "two.csv:1",
        &["2 columns could be the force", "'Load (kN)' (column 3)", "'Force (N)' (column 4)"],
    );
    // A unit the reader does not know.
    refused("lbf.csv", &format!("Time (s),Position (mm),Load (lbf)\n{}", rows(",")), "lbf.csv:1", &["unknown unit 'lbf'", "N, kN"]);
    refused("in.csv", &format!("Time,Position,Load\ns,in,N\n{}", rows(",")), "in.csv:2", &["unknown unit 'in'", "displacement"]);
    // No unit at all: m or mm, N or kN cannot be guessed.
    refused(
        "bare.csv",
        &format!("Time (s),Position,Load (N)\n{}", rows(",")),
        "bare.csv:1",
        &["'Position' (column 2) has no unit", "m or mm"],
    );
    // Header and units row disagree.
    refused("clash.csv", &format!("Time (s),Position (mm),Load (N)\ns,m,N\n{}", rows(",")), "clash.csv:2", &["'mm' in the header but 'm'"]);
    // Decimal commas in a `,`-separated file, unquoted: cells and decimals cannot be told apart.
    let europe = file("Time (s),Position (mm),Load (N)\n", ",", |t, x, f| {
        [comma(format!("{t:.6}")), comma(format!("{:.6}", x * 1e3)), comma(format!("{f:.6}"))]
    });
    refused("commas.csv", &europe, "commas.csv:2", &["row has 6 cells but the header has 3", "decimal commas"]);
    // Both decimal marks in one file: '1.500' could be one and a half or fifteen hundred.
    let mut mixed = file("Time (s);Position (mm);Load (N)\n", ";", |t, x, f| {
        [comma(format!("{t:.6}")), comma(format!("{:.6}", x * 1e3)), comma(format!("{f:.6}"))]
    });
    mixed.push_str("0,2;0,0;1.500\n");
    refused("mixed.csv", &mixed, &format!("mixed.csv:{}", N + 2), &["force '1.500' has a decimal point", "one decimal mark"]);
    refused(
        "thousands.csv",
        &format!("Time (s);Position (mm);Load (N)\n0;0;1.234,5\n{}", rows(";")),
        "thousands.csv:2",
        &["both '.' and ','"],
    );
    // A time column in a length unit.
    refused(
        "mm-time.csv",
        &format!("Time (mm),Position (mm),Load (N)\n{}", rows(",")),
        "mm-time.csv:1",
        &["unknown unit 'mm' for the time"],
    );
}

/// The SPEC rules hold in every layout: the error names file and line; a bad cell in a
/// `;` file is reported like one in a `,` file.
#[test]
fn spec_rules_hold_in_the_new_layouts() {
    let mut text = file("Time [s];Position [mm];Load [N]\n", ";", |t, x, f| {
        [comma(format!("{t:.6}")), comma(format!("{:.6}", x * 1e3)), comma(format!("{f:.6}"))]
    });
    text = text.replacen("0,003000;", "0,003000x;", 1);
    refused("bad-cell.csv", &text, "bad-cell.csv:5", &["time '0,003000x' is not a number"]);
    let short = file("Time\tPosition\tLoad\n(s)\t(mm)\t(N)\n", "\t", |t, x, f| [format!("{t}"), format!("{x}"), format!("{f}")]);
    let short: String = short.lines().take(12).map(|l| format!("{l}\n")).collect();
    refused("short.tsv", &short, "short.tsv", &["only 10 samples"]);
}

/// The CLI's `fit` and `diagnose` tables say which column was read as what; `--json` (a clap
/// flag, here before the subcommand) gives one JSON object and no progress on stderr. The
/// file is a SYNTHETIC bench test (`inerter-lab bench`, 3 Hz, 10 mm, 2 s, 2 N noise) rewritten
/// as a European rig export.
#[test]
fn cli_tables_name_the_columns_read() {
    let bin = env!("CARGO_BIN_EXE_inerter-lab");
    let dir = std::env::temp_dir().join(format!("inerter-lab-formats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("spec.csv");
    let out = std::process::Command::new(bin)
        .args(["bench", "--freq", "3", "--amp", "0.01", "--duration", "2", "--noise", "2", "--out"])
        .arg(&spec)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let m = parse_measurement("spec.csv", &std::fs::read_to_string(&spec).unwrap()).unwrap();
    let mut rig = String::from("Time [s];Position [mm];Load [kN]\n");
    for i in 0..m.len() {
        rig.push_str(&format!("{:.6};{:.6};{:.6}\n", m.t[i], m.x[i] * 1e3, m.force[i] / 1e3).replace('.', ","));
    }
    let rig_path = dir.join("rig.csv");
    std::fs::write(&rig_path, rig).unwrap();

    let table = std::process::Command::new(bin).args(["fit", "--effects", "paper"]).arg(&rig_path).output().unwrap();
    assert!(table.status.success(), "{}", String::from_utf8_lossy(&table.stderr));
    let table = String::from_utf8(table.stdout).unwrap();
    for want in [
        "time = 'Time [s]' (column 1, s)",
        "displacement = 'Position [mm]' (column 2, mm)",
        "force = 'Load [kN]' (column 3, kN)",
        "';'-separated, decimal comma",
    ] {
        assert!(table.contains(want), "'{want}' not in the fit table:\n{table}");
    }

    let quiet = std::process::Command::new(bin).args(["--json", "diagnose"]).arg(&rig_path).output().unwrap();
    assert!(quiet.status.success(), "{}", String::from_utf8_lossy(&quiet.stderr));
    assert!(quiet.stderr.is_empty(), "progress printed with --json: {}", String::from_utf8_lossy(&quiet.stderr));
    let v: serde_json::Value = serde_json::from_slice(&quiet.stdout).expect("one JSON object");
    assert!(v["verdict"].is_string());
    let loud = std::process::Command::new(bin).arg("diagnose").arg(&rig_path).output().unwrap();
    assert!(String::from_utf8_lossy(&loud.stderr).contains('%'), "progress on stderr without --json");
    assert!(String::from_utf8_lossy(&loud.stdout).contains("read "), "the diagnose table names the columns too");
    std::fs::remove_dir_all(&dir).unwrap();
}
