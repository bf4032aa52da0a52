//! `inerter-lab bench-suite`: native benchmark figures (the wasm side is measured by
//! `./lab bench` in Node with the same workloads, see `inerter_lab::benchmarks`).
use super::{table, CliError, Report};
use inerter_lab::benchmarks;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Scale of the workloads (1 = the standard sizes)
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Run only the workloads whose name contains this text (for profiling one of them)
    #[arg(long, default_value = "")]
    only: String,
}

pub fn run(a: Args) -> Result<Report, CliError> {
    let results = benchmarks::run_all(a.scale, &a.only);
    let rows: Vec<(String, String, String)> = results
        .iter()
        .map(|r| {
            (
                r.name.clone(),
                format!("{:.3e}", r.per_second),
                format!("{}/s  ({} in {:.3} s; checksum {:.12e})", r.unit, r.count, r.seconds, r.checksum),
            )
        })
        .collect();
    Ok(Report {
        json: json!({ "target": "native", "checksum_tolerance": benchmarks::CHECKSUM_TOLERANCE, "results": results }),
        table: table(&rows),
    })
}
