//! `inerter-lab fit`, `diagnose` and `campaign` (SPEC "Command line").
use super::{table, CliError, Report};
use inerter_lab::effects::Model;
use inerter_lab::identify::output::{self, CampaignOutput, DiagnoseOutput, FitOutput};
use inerter_lab::identify::{self, samples, Campaign, DerivativeMethod, FitReport};
use inerter_lab::InputError;

#[derive(clap::Args)]
pub struct FitArgs {
    /// Measurement CSV files (one bench test each)
    #[arg(required = true)]
    files: Vec<std::path::PathBuf>,
    /// Effects of the model (ids or `paper`, comma separated)
    #[arg(long, default_value = "paper")]
    effects: String,
    /// A user-written effect NAME=EXPR (SPEC "Custom effects"), e.g. 'gas=k*x+k3*x^3, k3~1e7';
    /// fitted when --effects names it, a candidate of `diagnose` otherwise. Repeatable.
    #[arg(long = "custom", value_name = "NAME=EXPR")]
    custom: Vec<String>,
    /// How velocity and acceleration are read from the displacement: `auto` (a tuned
    /// Savitzky–Golay window on sines, a zero-phase Butterworth on other waveforms),
    /// `savitzky-golay[:WINDOW]` or `butterworth:CUTOFF_HZ`
    #[arg(long, default_value = "auto", value_name = "METHOD")]
    derivatives: DerivativeMethod,
}

impl FitArgs {
    fn model(&self) -> Result<Model, CliError> {
        Ok(Model::parse_with(&self.effects, &self.custom)?)
    }
}

#[derive(clap::Args)]
pub struct DiagnoseArgs {
    #[command(flatten)]
    fit: FitArgs,
}

pub(super) fn load(files: &[std::path::PathBuf]) -> Result<Campaign, CliError> {
    let mut c = Campaign::default();
    for path in files {
        let name = path.display().to_string();
        let meta = std::fs::metadata(path).map_err(|e| InputError::new(&name, format!("cannot read: {e}")))?;
        if meta.len() as usize > identify::MAX_FILE_BYTES {
            return Err(
                InputError::new(&name, format!("file is over the limit of {} MiB for one test", identify::MAX_FILE_BYTES >> 20)).into()
            );
        }
        let bytes = std::fs::read(path).map_err(|e| InputError::new(&name, format!("cannot read: {e}")))?;
        if c.tests.iter().any(|t| t.file == name) {
            return Err(InputError::new(&name, "given twice").into());
        }
        c.add(identify::parse_measurement_bytes(&name, &bytes)?);
    }
    Ok(c)
}

fn fit_rows(r: &FitReport) -> Vec<(String, String, String)> {
    let mut rows = vec![("effects".to_string(), r.effects.join(","), String::new())];
    for p in &r.params {
        rows.push((
            format!("{} ({})", p.name, p.effect),
            format!("{:.5e} ± {:.2e}", p.value, p.std_error),
            format!("{}  geometry {:.4e}", p.unit, p.prior),
        ));
    }
    rows.push(("NRMSE".into(), format!("{:.5}", r.nrmse), format!("held out (leave one test out) {:.5}", r.heldout_nrmse)));
    rows.push((
        "noise floor".into(),
        format!("{:.5}", r.noise_floor),
        format!("cycle-to-cycle {:.5}, high-pass {:.5}: {}", r.noise.cycles, r.noise.highpass, r.noise.note),
    ));
    for t in &r.tests {
        rows.push((
            format!("  {}", t.file),
            format!("{:.5}", t.nrmse),
            format!(
                "NRMSE, amplitude error {:.2} %, {:.2} Hz; {}; {}",
                100.0 * t.amplitude_error,
                t.freq,
                t.derivatives_note,
                t.period_note()
            ),
        ));
    }
    for w in &r.warnings {
        rows.push(("warning".into(), String::new(), w.clone()));
    }
    rows
}

/// Refuses a model whose force is not finite along a test (a custom expression dividing by
/// zero, ln of a negative number, …) before anything is fitted.
fn check_finite(c: &Campaign, model: &Model) -> Result<(), CliError> {
    Ok(identify::check_model(c, model)?)
}

/// Which column of each file was read as time, displacement and force, with what unit.
fn reading_rows(c: &Campaign) -> Vec<(String, String, String)> {
    c.tests.iter().map(|m| (format!("read {}", m.file), String::new(), m.reading())).collect()
}

pub fn run_fit(a: FitArgs) -> Result<Report, CliError> {
    let model = a.model()?;
    let c = Campaign { derivatives: a.derivatives, ..load(&a.files)? };
    check_finite(&c, &model)?;
    let r = identify::fit(&c, &model, None);
    let mut rows = reading_rows(&c);
    rows.extend(fit_rows(&r));
    Ok(Report { json: output::to_json(&FitOutput::from(&r)), table: table(&rows) })
}

/// `json`: the global `--json` flag (then no progress on stderr).
pub fn run_diagnose(a: DiagnoseArgs, json: bool) -> Result<Report, CliError> {
    let model = a.fit.model()?;
    let c = Campaign { derivatives: a.fit.derivatives, ..load(&a.fit.files)? };
    let quiet = json;
    // The finiteness check runs on the diagnosis's own prepared tests.
    let d = identify::diagnose_checked(&c, &model, None, &mut |f, what| {
        if !quiet {
            eprint!("\r{:3.0} % {what:<50}", 100.0 * f);
        }
    })?;
    if !quiet {
        eprintln!();
    }
    let json = output::to_json(&DiagnoseOutput::from(&d));
    let mut rows = reading_rows(&c);
    rows.extend(fit_rows(&d.fit));
    rows.push(("status".into(), d.status.as_str().into(), String::new()));
    for ch in &d.checks {
        rows.push((format!("check {}", ch.name), if ch.pass { "pass".into() } else { "FAIL".into() }, ch.what.clone()));
    }
    rows.push(("verdict".into(), String::new(), d.verdict.clone()));
    if let Some(p) = d.signature.as_ref().and_then(|s| s.proposal.as_ref()) {
        rows.push(("proposed term".into(), String::new(), format!("--custom '{}'", p.definition)));
    }
    for c in &d.candidates {
        rows.push((
            format!("+ {}", c.effect),
            format!("{:.5}", c.nrmse),
            format!(
                "held out {:.5}, ΔBIC {:.0}, explains {:.0} % of the excess{}",
                c.heldout_nrmse,
                c.delta_bic,
                100.0 * c.explained_excess,
                if c.earns { "  earns its parameters" } else { "" }
            ),
        ));
    }
    for s in &d.suggestions {
        rows.push((format!("why {}", s.effect), String::new(), s.evidence.clone()));
        if let Some(def) = &s.definition {
            rows.push((
                format!("add {}", s.effect),
                String::new(),
                format!("--custom \"{def}\" --effects {},{}", d.fit.effects.join(","), s.effect),
            ));
        }
    }
    for p in &d.indistinguishable {
        rows.push(("cannot tell apart".into(), format!("{} / {}", p.a, p.b), p.why.clone()));
    }
    Ok(Report { json, table: table(&rows) })
}

#[derive(clap::Args)]
pub struct CampaignArgs {
    /// Sample campaign name (omit to list them)
    name: Option<String>,
    /// Folder to write the CSV files into
    #[arg(long)]
    out: Option<std::path::PathBuf>,
}

pub fn run_campaign(a: CampaignArgs) -> Result<Report, CliError> {
    let list = samples::list();
    let Some(name) = a.name else {
        let rows = list.iter().map(|s| (s.name.clone(), format!("{} tests", s.tests), s.how_made.clone())).collect::<Vec<_>>();
        return Ok(Report { json: output::to_json(&CampaignOutput::List { campaigns: list }), table: table(&rows) });
    };
    let files = samples::files(&name).ok_or_else(|| {
        InputError::new(
            "name",
            format!("no sample campaign '{name}' (have: {})", list.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")),
        )
    })?;
    let dir = a.out.unwrap_or_else(|| std::path::PathBuf::from(&name));
    std::fs::create_dir_all(&dir).map_err(|e| InputError::new(dir.display().to_string(), e.to_string()))?;
    let mut written = Vec::new();
    for (f, text) in &files {
        let p = dir.join(f);
        std::fs::write(&p, text).map_err(|e| InputError::new(p.display().to_string(), e.to_string()))?;
        written.push(p.display().to_string());
    }
    let info = list.into_iter().find(|s| s.name == name);
    let rows = written.iter().map(|w| ("wrote".to_string(), w.clone(), String::new())).collect::<Vec<_>>();
    Ok(Report { json: output::to_json(&CampaignOutput::Written { campaign: info, files: written }), table: table(&rows) })
}
