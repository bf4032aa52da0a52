//! Paper audit: Table 4 beside the lab's numbers, the paper's claims checked with their spread
//! over road seeds, and the road gain (and track option) that best reproduces Table 4's linear
//! and nonlinear columns ("paper-calibrated" preset).
//!
//! The paper gives neither the noise intensity of w in eq. 25, nor the track correlation, the
//! simulation length or the solver. Nothing here changes the model to match: only the road's
//! amplitude and track option are searched, and every number is recomputed from the model.
use super::road::{RoadOptions, Tracks};
use super::{evaluate, CarConfig, CarError, CarScenario, Road};
use serde::{Deserialize, Serialize};

/// Table 4: rows heave (m/s²), pitch (rad/s²), roll (rad/s²); columns linear, nonlinear, optimized.
pub const TABLE4: [[f64; 3]; 3] = [[0.5230, 0.5668, 0.5156], [0.4201, 0.4764, 0.3815], [0.9359, 0.9478, 0.8566]];
/// Section 5: the nonlinear inerter raises the RMS by 8.3 / 13.4 / 1.3 % (heave, pitch, roll).
pub const CLAIM_NONLINEAR_WORSE_PCT: [f64; 3] = [8.3, 13.4, 1.3];
/// Section 5 and Table 4: Table 3's design lowers the nonlinear RMS by 9.0 / 19.9 / 9.6 %.
pub const CLAIM_OPTIMIZED_BETTER_PCT: [f64; 3] = [9.0, 19.9, 9.6];
pub const QUANTITIES: [(&str, &str); 3] =
    [("vertical body acceleration", "m/s²"), ("pitch angular acceleration", "rad/s²"), ("roll angular acceleration", "rad/s²")];

/// Road gain found by [`calibrate_paper_road`] with seeds 1–8, 25-s records, dt = 2 ms,
/// stick–slip friction: 0.2334 (fit error 2.6 %; independent tracks: 0.2413, 8.0 %;
/// identical tracks give no roll). `inerter-lab car --audit --calibrate` reproduces it.
/// A preset, not a model change: it only scales eq. 25's road. (The n0 = 0.1 m⁻¹ of the
/// usual filter form would mean a gain of 0.1, which does not fit.)
pub const PAPER_CALIBRATED_GAIN: f64 = 0.233;
/// Track option found with [`PAPER_CALIBRATED_GAIN`]: four independent tracks. Caveat: four
/// tracks also differ at eq. 25's 0.01-Hz cut-off, which warps the car (the rigid body cannot
/// follow); the 3σ deflection then grows with the record (25 s: 0.039 ± 0.015 m over 16 seeds,
/// stationary ≈ 0.058 m). Independent tracks (rear follows front) fit worse but have no warp.
pub const PAPER_CALIBRATED_TRACKS: Tracks = Tracks::Four;

/// The "paper-calibrated" road: eq. 25 scaled by [`PAPER_CALIBRATED_GAIN`], tracks as found.
pub fn paper_calibrated(road: RoadOptions) -> RoadOptions {
    RoadOptions { gain: PAPER_CALIBRATED_GAIN, tracks: PAPER_CALIBRATED_TRACKS, ..road }
}

/// Mean, standard deviation (n − 1), min and max over seeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    pub mean: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub n: usize,
}

impl Spread {
    pub fn of(x: &[f64]) -> Spread {
        let n = x.len();
        if n == 0 {
            return Spread::default();
        }
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = if n > 1 { x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
        Spread {
            mean,
            std: var.sqrt(),
            min: x.iter().copied().fold(f64::INFINITY, f64::min),
            max: x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            n,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AuditCell {
    pub paper: f64,
    pub lab: Spread,
    /// (lab mean / paper − 1)·100.
    pub deviation_pct: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AuditRow {
    pub quantity: String,
    pub unit: String,
    /// Linear, nonlinear, optimized.
    pub cells: [AuditCell; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    pub text: String,
    pub paper_pct: f64,
    /// The same percentage per seed (paired: the three cars share each seed's road).
    pub lab_pct: Spread,
    /// Same sign as the paper and the mean more than two standard errors from zero.
    pub direction_reproduced: bool,
    /// The paper's value inside the lab's mean ± 2 seed-to-seed standard deviations.
    pub size_reproduced: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConfigConstraints {
    pub config: CarConfig,
    pub deflection_3sigma: Spread,
    pub tire_load_3sigma: Spread,
    /// Fraction of seeds on which both limits hold.
    pub constraints_ok_fraction: f64,
    /// Mean over corners of the fraction of time the inerter is stuck.
    pub stuck_fraction: Spread,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Audit {
    pub road: RoadOptions,
    pub seeds: Vec<u64>,
    pub duration: f64,
    pub rows: Vec<AuditRow>,
    pub claims: Vec<Claim>,
    pub constraints: Vec<ConfigConstraints>,
    /// RMS over the six linear and nonlinear cells of ln(lab/paper), as a percentage.
    pub fit_error_pct: f64,
}

/// Per seed, per config: metrics.
fn run_seeds(
    base: &CarScenario,
    seeds: &[u64],
    configs: &[CarConfig],
    progress: &mut dyn FnMut(f64),
) -> Result<Vec<Vec<super::CarMetrics>>, CarError> {
    let mut out = Vec::with_capacity(seeds.len());
    let total = (seeds.len() * configs.len()).max(1) as f64;
    for (si, &seed) in seeds.iter().enumerate() {
        let sc = CarScenario { road: RoadOptions { seed, ..base.road }, ..base.clone() };
        let road = Road::generate(&sc);
        let mut row = Vec::with_capacity(configs.len());
        for (ci, &cfg) in configs.iter().enumerate() {
            row.push(evaluate(&cfg.scenario(&sc), &road, &cfg.design())?);
            progress((si * configs.len() + ci + 1) as f64 / total);
        }
        out.push(row);
    }
    Ok(out)
}

/// RMS of ln(lab/paper) over the linear and nonlinear cells, %.
fn fit_error(linear: [f64; 3], nonlinear: [f64; 3]) -> f64 {
    let mut s = 0.0;
    for q in 0..3 {
        s += (linear[q] / TABLE4[q][0]).ln().powi(2) + (nonlinear[q] / TABLE4[q][1]).ln().powi(2);
    }
    100.0 * (s / 6.0).sqrt()
}

/// Table 4 beside the lab on `base`'s road (its gain and tracks), over `seeds`.
pub fn paper_audit(base: &CarScenario, seeds: &[u64], progress: &mut dyn FnMut(f64)) -> Result<Audit, CarError> {
    if seeds.is_empty() {
        return Err(CarError::Input(crate::InputError::new("seeds", "at least one seed")));
    }
    let runs = run_seeds(base, seeds, &CarConfig::ALL, progress)?;
    let rms = |s: usize, c: usize, q: usize| runs[s][c].rms.as_array()[q];
    let ns = seeds.len();
    let mut rows = Vec::new();
    let mut means = [[0.0; 3]; 3];
    for q in 0..3 {
        let cells: [AuditCell; 3] = std::array::from_fn(|c| {
            let lab = Spread::of(&(0..ns).map(|s| rms(s, c, q)).collect::<Vec<_>>());
            means[c][q] = lab.mean;
            AuditCell { paper: TABLE4[q][c], lab, deviation_pct: 100.0 * (lab.mean / TABLE4[q][c] - 1.0) }
        });
        rows.push(AuditRow { quantity: QUANTITIES[q].0.into(), unit: QUANTITIES[q].1.into(), cells });
    }
    let mut claims = Vec::new();
    let claim = |text: String, paper: f64, vals: Vec<f64>| {
        let lab = Spread::of(&vals);
        let sem = lab.std / (lab.n as f64).sqrt();
        Claim {
            text,
            paper_pct: paper,
            lab_pct: lab,
            direction_reproduced: lab.mean.signum() == paper.signum() && lab.mean.abs() > 2.0 * sem,
            size_reproduced: (paper - lab.mean).abs() <= 2.0 * lab.std,
        }
    };
    for q in 0..3 {
        claims.push(claim(
            format!("nonlinear inerter raises RMS {} by {} %", QUANTITIES[q].0, CLAIM_NONLINEAR_WORSE_PCT[q]),
            CLAIM_NONLINEAR_WORSE_PCT[q],
            (0..ns).map(|s| 100.0 * (rms(s, 1, q) / rms(s, 0, q) - 1.0)).collect(),
        ));
    }
    for q in 0..3 {
        claims.push(claim(
            format!("Table 3 design lowers RMS {} by {} %", QUANTITIES[q].0, CLAIM_OPTIMIZED_BETTER_PCT[q]),
            CLAIM_OPTIMIZED_BETTER_PCT[q],
            (0..ns).map(|s| 100.0 * (1.0 - rms(s, 2, q) / rms(s, 1, q))).collect(),
        ));
    }
    let constraints = CarConfig::ALL
        .iter()
        .enumerate()
        .map(|(c, &config)| ConfigConstraints {
            config,
            deflection_3sigma: Spread::of(&(0..ns).map(|s| runs[s][c].deflection_3sigma).collect::<Vec<_>>()),
            tire_load_3sigma: Spread::of(&(0..ns).map(|s| runs[s][c].tire_load_3sigma).collect::<Vec<_>>()),
            constraints_ok_fraction: (0..ns).filter(|&s| runs[s][c].constraints_ok).count() as f64 / ns as f64,
            stuck_fraction: Spread::of(
                &(0..ns).map(|s| runs[s][c].corners.iter().map(|k| k.stuck_fraction).sum::<f64>() / 4.0).collect::<Vec<_>>(),
            ),
        })
        .collect();
    Ok(Audit {
        road: base.road,
        seeds: seeds.to_vec(),
        duration: base.duration,
        rows,
        claims,
        constraints,
        fit_error_pct: fit_error(means[0], means[1]),
    })
}

/// Result of the road calibration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub gain: f64,
    pub tracks: Tracks,
    pub fit_error_pct: f64,
    /// Best gain and its fit error for every track option.
    pub by_tracks: Vec<TrackFit>,
    pub seeds: Vec<u64>,
}

/// The calibration of one track option.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackFit {
    pub tracks: Tracks,
    /// Best gain (None when the option cannot produce all three rows, e.g. identical tracks
    /// give no roll).
    pub gain: Option<f64>,
    pub fit_error_pct: Option<f64>,
    /// Gain that matches the linear column alone (the linear car scales exactly with the gain).
    pub linear_only_gain: Option<f64>,
}

/// Mean RMS (heave, pitch, roll) of one config over the seeds at road gain g.
fn mean_rms(base: &CarScenario, tracks: Tracks, gain: f64, seeds: &[u64], config: CarConfig) -> Result<[f64; 3], CarError> {
    let mut acc = [0.0; 3];
    for &seed in seeds {
        let sc = CarScenario { road: RoadOptions { seed, gain, tracks, ..base.road }, ..config.scenario(base) };
        let road = Road::generate(&sc);
        let m = evaluate(&sc, &road, &config.design())?;
        for q in 0..3 {
            acc[q] += m.rms.as_array()[q] / seeds.len() as f64;
        }
    }
    Ok(acc)
}

/// Fit error of the linear and nonlinear columns at road gain g (linear RMS scales with g).
pub fn calibration_error(base: &CarScenario, tracks: Tracks, gain: f64, seeds: &[u64]) -> Result<f64, CarError> {
    let lin1 = mean_rms(base, tracks, 1.0, seeds, CarConfig::Linear)?;
    let nl = mean_rms(base, tracks, gain, seeds, CarConfig::Nonlinear)?;
    Ok(fit_error(lin1.map(|x| x * gain), nl))
}

/// Searches the road gain (golden section in ln g over [0.003, 3]) for each track option and
/// returns the best. `base` supplies everything else (duration, dt, speed, friction law).
pub fn calibrate_paper_road(base: &CarScenario, seeds: &[u64], progress: &mut dyn FnMut(f64)) -> Result<Calibration, CarError> {
    if seeds.is_empty() {
        return Err(CarError::Input(crate::InputError::new("seeds", "at least one seed")));
    }
    const ITER: usize = 24;
    let mut by_tracks = Vec::new();
    for (ti, &tracks) in Tracks::ALL.iter().enumerate() {
        let lin1 = mean_rms(base, tracks, 1.0, seeds, CarConfig::Linear)?;
        if lin1.iter().any(|&x| x.is_nan() || x <= 0.0) {
            by_tracks.push(TrackFit { tracks, gain: None, fit_error_pct: None, linear_only_gain: None });
            continue;
        }
        // Linear column alone: least squares in ln g.
        let lg = (0..3).map(|q| (TABLE4[q][0] / lin1[q]).ln()).sum::<f64>() / 3.0;
        let err = |g: f64| -> Result<f64, CarError> {
            Ok(fit_error(lin1.map(|x| x * g), mean_rms(base, tracks, g, seeds, CarConfig::Nonlinear)?))
        };
        let (mut a, mut b) = (0.003f64.ln(), 3.0f64.ln());
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = b - r * (b - a);
        let mut x2 = a + r * (b - a);
        let mut f1 = err(x1.exp())?;
        let mut f2 = err(x2.exp())?;
        for it in 0..ITER {
            if f1 < f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - r * (b - a);
                f1 = err(x1.exp())?;
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + r * (b - a);
                f2 = err(x2.exp())?;
            }
            progress((ti as f64 + (it + 1) as f64 / ITER as f64) / Tracks::ALL.len() as f64);
        }
        let (g, e) = if f1 < f2 { (x1.exp(), f1) } else { (x2.exp(), f2) };
        by_tracks.push(TrackFit { tracks, gain: Some(g), fit_error_pct: Some(e), linear_only_gain: Some(lg.exp()) });
    }
    let best = by_tracks
        .iter()
        .filter_map(|t| Some((t.tracks, t.gain?, t.fit_error_pct?)))
        .min_by(|x, y| x.2.total_cmp(&y.2))
        .ok_or_else(|| CarError::Road("no track option produces all three rows".into()))?;
    Ok(Calibration { gain: best.1, tracks: best.0, fit_error_pct: best.2, by_tracks, seeds: seeds.to_vec() })
}
