//! Subcommands, one file each. Each `run` returns a [`Report`] (JSON + readable table).
use clap::{Parser, Subcommand};
use inerter_lab::InputError;

mod bench;
mod bench_suite;
mod car;
mod geometry;
mod identify;
mod optimize;
mod scenario;

#[derive(Parser)]
#[command(
    name = "inerter-lab",
    version,
    about = "Nonlinear fluid inerter lab (Shen et al. 2016): designer, bench, identification, full car, optimisation"
)]
struct Cli {
    /// Print exactly one JSON object on stdout instead of a table (and no progress on stderr).
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Inertance designer: b, C1, C2 from the helical-channel geometry (eqs. 2–6, 13).
    Geometry(geometry::Args),
    /// Simulate a bench test and write it in the measurement CSV format.
    Bench(bench::Args),
    /// Fit a model of named effects to bench measurements.
    Fit(identify::FitArgs),
    /// Fit, then find which missing effect explains the misfit.
    Diagnose(identify::DiagnoseArgs),
    /// Full-car model on a random road (eqs. 15–20, 25).
    Car(car::Args),
    /// Write a built-in synthetic sample campaign (one CSV per bench test) to a folder.
    Campaign(identify::CampaignArgs),
    /// Optimise k1, k2, c (eqs. 21–24).
    Optimize(optimize::Args),
    /// Read a scenario the page exported (JSON) or a link, and recompute what it shows.
    Scenario(scenario::Args),
    /// Benchmarks: samples/s of the bench simulator and force model, and more.
    BenchSuite(bench_suite::Args),
}

/// What a subcommand produced.
pub struct Report {
    pub json: serde_json::Value,
    pub table: String,
}

pub enum CliError {
    Input(InputError),
    Other(String),
}

impl From<InputError> for CliError {
    fn from(e: InputError) -> Self {
        CliError::Input(e)
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Other(e.to_string())
    }
}

pub fn main() -> i32 {
    // A usage error exits with 2 and its message on stderr; --help and --version with 0.
    let cli = Cli::try_parse().unwrap_or_else(|e| e.exit());
    let result = match cli.cmd {
        Cmd::Geometry(a) => geometry::run(a),
        Cmd::Bench(a) => bench::run(a, cli.json),
        Cmd::Fit(a) => identify::run_fit(a),
        Cmd::Diagnose(a) => identify::run_diagnose(a, cli.json),
        Cmd::Campaign(a) => identify::run_campaign(a),
        Cmd::Car(a) => car::run(a),
        Cmd::Optimize(a) => optimize::run(a, cli.json),
        Cmd::Scenario(a) => scenario::run(a),
        Cmd::BenchSuite(a) => bench_suite::run(a),
    };
    match result {
        Ok(r) => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            let written = if cli.json { writeln!(out, "{}", r.json) } else { write!(out, "{}", r.table) };
            match written.and_then(|_| out.flush()) {
                // A reader that stopped early (`| head`) is not an error of ours.
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                    eprintln!("inerter-lab: cannot write the result: {e}");
                    1
                }
                _ => 0,
            }
        }
        Err(CliError::Input(e)) => {
            eprintln!("inerter-lab: bad input: {e}");
            2
        }
        Err(CliError::Other(e)) => {
            eprintln!("inerter-lab: {e}");
            1
        }
    }
}

/// Formats rows of (name, value, unit) as an aligned table.
pub fn table(rows: &[(String, String, String)]) -> String {
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows.iter().map(|r| r.1.chars().count()).max().unwrap_or(0);
    let mut s = String::new();
    for (a, b, c) in rows {
        s.push_str(&format!("{a:<w0$}  {b:>w1$}  {c}\n"));
    }
    s
}

/// Parses repeated `NAME=VALUE` options.
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, f64)>, InputError> {
    sets.iter()
        .map(|s| {
            let (k, v) = s.split_once('=').ok_or_else(|| InputError::new("set", format!("'{s}' is not NAME=VALUE")))?;
            let x: f64 = v.trim().parse().map_err(|_| InputError::new(k.trim(), format!("'{v}' is not a number")))?;
            Ok((k.trim().to_string(), x))
        })
        .collect()
}
