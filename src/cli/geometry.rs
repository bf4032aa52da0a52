//! `inerter-lab geometry`: the inertance designer (eqs. 2–6, 13).
use super::{table, CliError, Report};
use inerter_lab::inerter::Geometry;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Radius of the piston rod r1, m
    #[arg(long, allow_hyphen_values = true)]
    r1: Option<f64>,
    /// Inner radius of the cylinder r2, m
    #[arg(long, allow_hyphen_values = true)]
    r2: Option<f64>,
    /// Radius of the helical channel r3, m
    #[arg(long, allow_hyphen_values = true)]
    r3: Option<f64>,
    /// Helix radius of the channel r4, m
    #[arg(long, allow_hyphen_values = true)]
    r4: Option<f64>,
    /// Pitch of the helical channel h, m
    #[arg(long, allow_hyphen_values = true)]
    pitch: Option<f64>,
    /// Circle number (turns) of the helical channel n
    #[arg(long, allow_hyphen_values = true)]
    turns: Option<f64>,
    /// Length of each transition section l0, m
    #[arg(long, allow_hyphen_values = true)]
    l0: Option<f64>,
    /// Oil density ρ, kg/m³
    #[arg(long, allow_hyphen_values = true)]
    rho: Option<f64>,
    /// Dynamic viscosity μ, Pa·s
    #[arg(long, allow_hyphen_values = true)]
    mu: Option<f64>,
    /// Peak piston speed for the Reynolds and Dean numbers, m/s (default: 10 mm at 15 Hz, the fastest paper test)
    #[arg(long)]
    speed: Option<f64>,
}

impl Args {
    pub fn geometry(&self) -> Result<Geometry, inerter_lab::InputError> {
        let mut g = Geometry::default();
        for (name, v) in [
            ("r1", self.r1),
            ("r2", self.r2),
            ("r3", self.r3),
            ("r4", self.r4),
            ("pitch", self.pitch),
            ("turns", self.turns),
            ("l0", self.l0),
            ("rho", self.rho),
            ("mu", self.mu),
        ] {
            if let Some(v) = v {
                g.set(name, v)?;
            }
        }
        g.validate()?;
        Ok(g)
    }
}

pub fn run(a: Args) -> Result<Report, CliError> {
    let g = a.geometry()?;
    let d = g.derive()?;
    let speed = a.speed.unwrap_or(2.0 * std::f64::consts::PI * 15.0 * 0.005);
    let flow = g.flow(&d, speed);
    let json = json!({
        "b": d.b, "c1": d.c1, "c2": d.c2, "s1": d.s1, "s2": d.s2,
        "channel_length": d.channel_length, "fluid_mass": d.fluid_mass,
        "velocity_ratio": d.velocity_ratio,
        "flow": {"piston_speed": flow.piston_speed, "channel_velocity": flow.channel_velocity,
                 "reynolds": flow.reynolds, "dean": flow.dean},
        "geometry": g,
    });
    let r = |n: &str, v: f64, u: &str| (n.to_string(), format!("{v:.4}"), u.to_string());
    let rows = vec![
        r("inertance b", d.b, "kg"),
        r("C1 (quadratic)", d.c1, "N·s²/m²"),
        r("C2 (viscous)", d.c2, "N·s/m"),
        r("S1 piston area", d.s1 * 1e4, "cm²"),
        r("S2 channel area", d.s2 * 1e4, "cm²"),
        r("channel length l", d.channel_length, "m"),
        r("fluid mass m", d.fluid_mass, "kg"),
        r("velocity ratio S1/S2", d.velocity_ratio, ""),
        r("piston speed", flow.piston_speed, "m/s"),
        r("Reynolds number", flow.reynolds, ""),
        r("Dean number", flow.dean, ""),
    ];
    Ok(Report { json, table: table(&rows) })
}
