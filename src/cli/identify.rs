//! `inerter-lab fit` and `inerter-lab diagnose` (SPEC). Owned by the identification work.
use super::{CliError, Report};

#[derive(clap::Args)]
pub struct FitArgs {
    /// Measurement CSV files (one bench test each)
    #[arg(required = true)]
    files: Vec<std::path::PathBuf>,
    /// Effects of the model (ids or `paper`, comma separated)
    #[arg(long, default_value = "paper")]
    effects: String,
}

#[derive(clap::Args)]
pub struct DiagnoseArgs {
    #[command(flatten)]
    fit: FitArgs,
}

pub fn run_fit(_a: FitArgs) -> Result<Report, CliError> {
    Err(CliError::Other("fit: not built yet".into()))
}

pub fn run_diagnose(_a: DiagnoseArgs) -> Result<Report, CliError> {
    Err(CliError::Other("diagnose: not built yet".into()))
}

#[derive(clap::Args)]
pub struct CampaignArgs {
    /// Sample campaign name (omit to list them)
    name: Option<String>,
    /// Folder to write the CSV files into
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

pub fn run_campaign(_a: CampaignArgs) -> Result<Report, CliError> {
    Err(CliError::Other("campaign: not built yet".into()))
}
