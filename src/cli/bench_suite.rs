//! `inerter-lab bench-suite`: native benchmark figures (the wasm side is measured by
//! `./lab bench` in Node with the same workloads, see `inerter_lab::benchmarks`), or with
//! `--profile` the diagnosis stage by stage (`inerter_lab::benchmarks::profile`).
use super::{table, CliError, Report};
use inerter_lab::benchmarks::{self, profile};
use inerter_lab::effects::Model;
use inerter_lab::identify::{samples, Campaign, DerivativeMethod};
use inerter_lab::InputError;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Scale of the workloads (1 = the standard sizes)
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Run only the workloads whose name contains this text (for profiling one of them)
    #[arg(long, default_value = "")]
    only: String,
    /// Instead of the workloads: the paper model's diagnosis stage by stage, on one thread, of
    /// each --sample and of the campaign in FILES (every sample campaign when neither is given)
    #[arg(long)]
    profile: bool,
    /// A sample campaign to profile (with --profile); repeatable
    #[arg(long = "sample", value_name = "NAME")]
    samples: Vec<String>,
    /// Measurement CSV files profiled as one campaign (with --profile)
    files: Vec<std::path::PathBuf>,
    /// How the profiled campaigns' velocity and acceleration are read (as `fit --derivatives`)
    #[arg(long, default_value = "auto", value_name = "METHOD")]
    derivatives: DerivativeMethod,
}

pub fn run(a: Args) -> Result<Report, CliError> {
    if a.profile {
        return run_profile(a);
    }
    if !a.files.is_empty() || !a.samples.is_empty() || a.derivatives != DerivativeMethod::Auto {
        return Err(InputError::new("bench-suite", "FILES, --sample and --derivatives are for --profile").into());
    }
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

fn run_profile(a: Args) -> Result<Report, CliError> {
    let mut campaigns = Vec::new();
    let names: Vec<String> = if a.samples.is_empty() && a.files.is_empty() {
        samples::list().into_iter().map(|s| s.name.to_string()).collect()
    } else {
        a.samples
    };
    for n in names {
        let c = samples::campaign(&n).ok_or_else(|| InputError::new("--sample", format!("no sample campaign '{n}'")))?;
        campaigns.push((n, c));
    }
    if !a.files.is_empty() {
        let name = a.files[0].parent().map(|p| p.display().to_string()).unwrap_or_default();
        campaigns.push((name, super::identify::load(&a.files)?));
    }
    let model = Model::parse("paper")?;
    let clock = benchmarks::NativeClock::start();
    let mut rows = Vec::new();
    let mut profiles = Vec::new();
    for (name, c) in campaigns {
        let c = Campaign { derivatives: a.derivatives, ..c };
        let p = profile::profile_diagnosis(&name, &c, &model, &clock);
        rows.push((name.clone(), format!("{:.2} s", p.total_s), format!("{} tests, {} samples: {}", p.tests, p.samples, p.status)));
        for k in p.by_kind.iter().take(4) {
            rows.push((
                format!("  {}", k.stage),
                format!("{:.2} s", k.seconds),
                format!("{:.0} %", 100.0 * k.seconds / p.total_s.max(1e-12)),
            ));
        }
        let slow: Vec<String> = p.candidates.iter().take(3).map(|c| format!("{} {:.2} s", c.stage, c.seconds)).collect();
        rows.push(("  slowest candidates".into(), String::new(), slow.join(", ")));
        profiles.push(p);
    }
    Ok(Report { json: json!({ "target": "native", "threads": rayon::current_num_threads(), "profiles": profiles }), table: table(&rows) })
}
