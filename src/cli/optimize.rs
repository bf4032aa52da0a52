//! `inerter-lab optimize` (SPEC). Owned by the optimisation work.
use super::{CliError, Report};

#[derive(clap::Args)]
pub struct Args {
    /// qga, ga or de
    #[arg(long, default_value = "qga")]
    algo: String,
    #[arg(long, default_value_t = 100)]
    pop: usize,
    #[arg(long, default_value_t = 200)]
    gens: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long = "road-gain", default_value_t = 1.0)]
    road_gain: f64,
    #[arg(long, default_value = "independent")]
    tracks: String,
    #[arg(long, default_value_t = 25.0)]
    duration: f64,
}

pub fn run(_a: Args) -> Result<Report, CliError> {
    Err(CliError::Other("optimize: not built yet".into()))
}
