//! What a scenario computes, in one place: the page's worker and `inerter-lab scenario` call
//! these, so the command line gives exactly the numbers the page shows.
use crate::bench::{self, BenchRecord, BenchTest, Noise};
use crate::car::{self, InerterLaw, Road, SuspensionDesign};
use crate::effects::{inertance, quadratic_as_printed, Model};
use crate::identify::FitReport;
use crate::inerter::{ChannelFlow, Geometry};
use crate::scenario::{CarSettings, InerterChoice, Scenario};
use crate::InputError;
use serde::{Deserialize, Serialize};

/// An inerter identified from measurements: a model and its fitted parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IdentifiedInerter {
    pub effects: String,
    pub params: Vec<(String, f64)>,
}

impl IdentifiedInerter {
    pub fn from_fit(r: &FitReport) -> Self {
        Self { effects: r.effects.join(","), params: r.named() }
    }
}

/// The bench section's simulation: the ideal inerter and the chosen nonlinear model.
pub struct BenchRun {
    pub test: BenchTest,
    /// The model's effects, with `quadratic_as_printed` when eq. 14 is taken as printed.
    pub model: Model,
    pub ideal: BenchRecord,
    pub record: BenchRecord,
    pub amplitude_ideal: f64,
    pub amplitude_model: f64,
    pub mean_force_model: f64,
    pub flow: ChannelFlow,
}

/// The bench's model: the scenario's effects, C1·ẋ² as printed in eq. 14 if asked for.
pub fn bench_model(s: &Scenario) -> Result<Model, InputError> {
    let model = Model::parse(&s.bench.effects)?;
    Ok(if s.bench.as_printed { quadratic_as_printed::in_place_of_quadratic(&model) } else { model })
}

pub fn bench(s: &Scenario, progress: &mut dyn FnMut(f64, &str)) -> Result<BenchRun, InputError> {
    let derived = s.geometry.derive()?;
    let test = s.bench.bench_test();
    let model = bench_model(s)?;
    let ideal_model = Model::from_ids(&[inertance::ID]);
    progress(0.1, "simulating ideal inerter");
    let ideal = bench::simulate(&test, &ideal_model, &ideal_model.prior(&derived), &Noise::default())?;
    progress(0.5, "simulating nonlinear inerter");
    let record = bench::simulate(&test, &model, &model.prior(&derived), &Noise::default())?;
    Ok(BenchRun {
        amplitude_ideal: bench::half_peak_to_peak_last_period(&ideal, &test),
        amplitude_model: bench::half_peak_to_peak_last_period(&record, &test),
        mean_force_model: record.force.iter().sum::<f64>() / record.force.len().max(1) as f64,
        flow: s.geometry.flow(&derived, test.peak_speed()),
        test,
        model,
        ideal,
        record,
    })
}

/// The car's inerter as the settings choose it: the paper's nonlinear one, the ideal one, or
/// the one identified from measurements (an error without one).
pub fn chosen_inerter(settings: &CarSettings, identified: Option<&IdentifiedInerter>) -> Result<InerterLaw, InputError> {
    match settings.inerter {
        InerterChoice::Ideal => Ok(InerterLaw::ideal(InerterLaw::paper().b)),
        InerterChoice::Identified => {
            let id = identified.ok_or_else(|| {
                InputError::new("car.inerter", "no identified inerter: fit measurements in the Measurements section first")
            })?;
            let model = Model::parse(&id.effects)?;
            let mut p = model.prior(&Geometry::default().derive()?);
            for (n, v) in &id.params {
                model.set_param(&mut p, n, *v)?;
            }
            InerterLaw::from_model(&model, &p).map_err(|e| InputError::new("car.inerter", e.to_string()))
        }
        InerterChoice::Paper => Ok(InerterLaw::paper()),
    }
}

/// One configuration of the Suspension section's comparison.
pub struct CarConfig {
    pub label: &'static str,
    pub design: SuspensionDesign,
    pub inerter: InerterLaw,
    pub run: car::CarRun,
}

/// The Suspension section: your car, the ideal inerter with the same springs and damper, and
/// the paper's nonlinear inerter with Table 3's, all on one road.
pub fn car(
    settings: &CarSettings,
    identified: Option<&IdentifiedInerter>,
    progress: &mut dyn FnMut(f64, &str),
) -> Result<(Vec<CarConfig>, car::Limits), InputError> {
    let base = settings.car_scenario(chosen_inerter(settings, identified)?)?;
    let road = Road::generate(&base);
    let runs = [
        ("your car", base.inerter.clone(), settings.design()),
        ("ideal inerter, same k1, k2, c", InerterLaw::ideal(base.inerter.b), settings.design()),
        ("paper's nonlinear inerter, Table 3 k1, k2, c", InerterLaw::paper(), SuspensionDesign::TABLE3),
    ];
    let mut out = Vec::new();
    for (i, (label, inerter, design)) in runs.into_iter().enumerate() {
        let sc = car::CarScenario { inerter: inerter.clone(), ..base.clone() };
        let msg = format!("simulating {label}");
        let run = car::simulate_with_progress(&sc, &road, &design, &mut |f| progress((i as f64 + f) / 3.0, &msg))
            .map_err(|e| InputError::new("car", e.to_string()))?;
        out.push(CarConfig { label, design, inerter, run });
    }
    Ok((out, base.limits))
}
