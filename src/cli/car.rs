//! `inerter-lab car` (SPEC). Owned by the full-car work.
use super::{CliError, Report};

#[derive(clap::Args)]
pub struct Args {
    /// linear (ideal inerter), nonlinear (paper's law) or optimized (Table 3 k1, k2, c)
    #[arg(long, default_value = "nonlinear")]
    config: String,
    #[arg(long)]
    k1: Option<f64>,
    #[arg(long)]
    k2: Option<f64>,
    #[arg(long)]
    c: Option<f64>,
    #[arg(long, default_value_t = 20.0)]
    speed: f64,
    #[arg(long, default_value_t = 25.0)]
    duration: f64,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long = "road-gain", default_value_t = 1.0)]
    road_gain: f64,
    /// independent, identical or four
    #[arg(long, default_value = "independent")]
    tracks: String,
}

pub fn run(_a: Args) -> Result<Report, CliError> {
    Err(CliError::Other("car: not built yet".into()))
}
