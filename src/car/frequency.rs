//! The linear car (ideal or viscous inerter) solved exactly in the frequency domain: an
//! independent check of the time-domain integrator.
//!
//! Built separately from [`super::dynamics`]: the paper's coordinates x = (z_a, φ, θ, Z_1..4,
//! Z_b1..4), mass, damping and stiffness matrices assembled element by element (the inerter
//! adds b·r·rᵀ to the mass matrix, r = e_Zbi − corner_i), the 22-state system
//! ẋ = A·x + B·Q, and per frequency the complex solve (iωI − A)·X = B·P(ω). P maps the
//! independent road tracks to the wheels, with the rear delay e^{−iωτ}. Output PSDs are
//! Σ_k |Y_k|²·G_Q(f) with eq. 25's road PSD G_Q; variances are their integrals.
use super::road::Tracks;
use super::{CarError, CarMetrics, CarScenario, CornerMetrics, Psd, Rms, SuspensionDesign};
use nalgebra::{Complex, SMatrix};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

type M11 = SMatrix<f64, 11, 11>;
type V11 = SMatrix<f64, 11, 1>;
type C22 = SMatrix<Complex<f64>, 22, 22>;

/// The linear car's matrices.
#[derive(Clone, Debug)]
pub struct LinearCar {
    pub mass: M11,
    pub damping: M11,
    pub stiffness: M11,
    /// Road force input k_t·Q_i on Z_i.
    pub input: SMatrix<f64, 11, 4>,
    pub a: SMatrix<f64, 22, 22>,
    pub b: SMatrix<f64, 22, 4>,
    corner: [V11; 4],
    kt: f64,
}

const ZA: usize = 0;
const PHI: usize = 1;
const THETA: usize = 2;
const fn wheel(i: usize) -> usize {
    3 + i
}
const fn node(i: usize) -> usize {
    7 + i
}

fn e(i: usize) -> V11 {
    let mut v = V11::zeros();
    v[i] = 1.0;
    v
}

impl LinearCar {
    pub fn new(sc: &CarScenario, d: &SuspensionDesign) -> Result<Self, CarError> {
        sc.validate()?;
        d.validate()?;
        let law = &sc.inerter;
        if !law.is_linear() {
            return Err(CarError::NotLinear(format!(
                "the inerter has C1 = {} and f0 = {}; only an ideal or viscous inerter is linear",
                law.c1, law.f0
            )));
        }
        let v = &sc.vehicle;
        let mut m = M11::zeros();
        let mut c = M11::zeros();
        let mut k = M11::zeros();
        let mut input = SMatrix::<f64, 11, 4>::zeros();
        m[(ZA, ZA)] = v.body_mass;
        m[(PHI, PHI)] = v.iy;
        m[(THETA, THETA)] = v.ix;
        let corner: [V11; 4] = std::array::from_fn(|i| e(ZA) + e(PHI) * v.pitch_lever(i) + e(THETA) * v.roll_lever(i)); // eq. 18
        for i in 0..4 {
            m[(wheel(i), wheel(i))] = v.unsprung(i);
            let main = e(wheel(i)) - corner[i]; // k1: wheel – body corner
            let deputy = e(wheel(i)) - e(node(i)); // k2 ∥ c: wheel – node
            let inerter = e(node(i)) - corner[i]; // b, C2: node – body corner
            k += main * main.transpose() * d.k1 + deputy * deputy.transpose() * d.k2;
            c += deputy * deputy.transpose() * d.c + inerter * inerter.transpose() * law.c2;
            m += inerter * inerter.transpose() * law.b;
            k[(wheel(i), wheel(i))] += v.kt;
            input[(wheel(i), i)] = v.kt;
        }
        let minv = m.try_inverse().ok_or_else(|| CarError::BadInerter("singular mass matrix".into()))?;
        let mut a = SMatrix::<f64, 22, 22>::zeros();
        let mut b = SMatrix::<f64, 22, 4>::zeros();
        a.fixed_view_mut::<11, 11>(0, 11).copy_from(&M11::identity());
        a.fixed_view_mut::<11, 11>(11, 0).copy_from(&(-minv * k));
        a.fixed_view_mut::<11, 11>(11, 11).copy_from(&(-minv * c));
        b.fixed_view_mut::<11, 4>(11, 0).copy_from(&(minv * input));
        Ok(Self { mass: m, damping: c, stiffness: k, input, a, b, corner, kt: v.kt })
    }

    /// Natural frequencies (Hz) and damping ratios of the oscillatory modes, and the real
    /// (overdamped) rates, sorted by |λ|.
    pub fn modes(&self) -> Vec<Mode> {
        let ev = self.a.complex_eigenvalues();
        let mut out: Vec<Mode> = ev
            .iter()
            .filter(|l| l.im >= 0.0)
            .map(|l| {
                let w = l.norm();
                Mode { frequency_hz: w / (2.0 * PI), damping_ratio: if w > 0.0 { -l.re / w } else { 1.0 }, rate: w }
            })
            .collect();
        crate::sorting::sort_by_f64(&mut out, |m| m.rate);
        out
    }

    /// Responses at frequency f (Hz) to each independent track: rows = outputs
    /// (heave, pitch, roll accelerations; deflection 1–4; tire load 1–4), one column per track.
    fn response(&self, f: f64, tracks: Tracks, delay: f64) -> Vec<[Complex<f64>; 11]> {
        let w = 2.0 * PI * f;
        let iw = Complex::new(0.0, w);
        let mut s = C22::from_fn(|r, c| Complex::new(-self.a[(r, c)], 0.0));
        for i in 0..22 {
            s[(i, i)] += iw;
        }
        let lu = s.lu();
        let lag = Complex::from_polar(1.0, -w * delay);
        (0..tracks.count())
            .map(|k| {
                // P: which wheels this track drives, with the rear delay.
                let p: [Complex<f64>; 4] = std::array::from_fn(|wh| {
                    let (src, delayed) = tracks.source(wh);
                    if src != k {
                        Complex::new(0.0, 0.0)
                    } else if delayed {
                        lag
                    } else {
                        Complex::new(1.0, 0.0)
                    }
                });
                let rhs = SMatrix::<Complex<f64>, 22, 1>::from_fn(|r, _| (0..4).map(|j| p[j] * self.b[(r, j)]).sum());
                let x = lu.solve(&rhs).unwrap_or_else(SMatrix::zeros);
                let mut y = [Complex::new(0.0, 0.0); 11];
                let w2 = Complex::new(-w * w, 0.0);
                y[0] = w2 * x[ZA];
                y[1] = w2 * x[PHI];
                y[2] = w2 * x[THETA];
                for i in 0..4 {
                    let z0: Complex<f64> = (0..11).map(|j| x[j] * self.corner[i][j]).sum();
                    y[3 + i] = z0 - x[wheel(i)];
                    y[7 + i] = (p[i] - x[wheel(i)]) * self.kt;
                }
                y
            })
            .collect()
    }
}

/// One mode of the linear car.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    /// |λ|, 1/s.
    pub rate: f64,
}

/// How the road spectrum is taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RoadSpectrum {
    /// Eq. 25 exactly: G_Q = 2·G0·V/(f² + f_cut²).
    Eq25,
    /// As generated: white noise held over each road step adds sinc²(f·dt_road); the rear
    /// delay in whole road steps.
    AsGenerated,
}

fn road_two_sided(sc: &CarScenario, f: f64, spec: RoadSpectrum) -> f64 {
    let o = &sc.road;
    let base = 0.5 * super::Road::psd_eq25(o, f);
    match spec {
        RoadSpectrum::Eq25 => base,
        RoadSpectrum::AsGenerated => {
            let x = PI * f * o.dt;
            let s = if x.abs() < 1e-8 { 1.0 } else { x.sin() / x };
            base * s * s
        }
    }
}

/// One-sided PSDs of the 11 outputs at f (heave, pitch, roll, deflection 1–4, tire load 1–4).
fn output_psd(car: &LinearCar, sc: &CarScenario, f: f64, spec: RoadSpectrum) -> [f64; 11] {
    let tracks = sc.road.tracks;
    // Eq. 25 exactly: (l_f + l_r)/V; as generated: the road's whole-step delay.
    let delay = match (tracks, spec) {
        (Tracks::Four, _) => 0.0,
        (_, RoadSpectrum::Eq25) => sc.vehicle.wheelbase_delay(sc.road.speed),
        (_, RoadSpectrum::AsGenerated) => super::Road::rear_delay_for(&sc.road, &sc.vehicle),
    };
    let s = 2.0 * road_two_sided(sc, f, spec);
    let mut out = [0.0; 11];
    for col in car.response(f, tracks, delay) {
        for j in 0..11 {
            out[j] += col[j].norm_sqr() * s;
        }
    }
    out
}

/// ∫ PSD df and ∫ PSD² df of the 11 outputs (Simpson in s = ln f, 1e-5 Hz … f_hi).
fn integrate(car: &LinearCar, sc: &CarScenario, spec: RoadSpectrum) -> ([f64; 11], [f64; 11]) {
    let f_lo: f64 = 1e-5;
    let f_hi: f64 = match spec {
        RoadSpectrum::Eq25 => 5e3,
        RoadSpectrum::AsGenerated => 40.0 / sc.road.dt,
    };
    let n = 12_001usize;
    let (s0, s1) = (f_lo.ln(), f_hi.ln());
    let hs = (s1 - s0) / (n - 1) as f64;
    let (mut var, mut sq) = ([0.0; 11], [0.0; 11]);
    for i in 0..n {
        let f = (s0 + hs * i as f64).exp();
        let wgt = if i == 0 || i == n - 1 {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let p = output_psd(car, sc, f, spec);
        for j in 0..11 {
            var[j] += wgt * p[j] * f * hs / 3.0;
            sq[j] += wgt * p[j] * p[j] * f * hs / 3.0;
        }
    }
    if spec == RoadSpectrum::Eq25 {
        // Tail above f_hi: the tire load tends to k_t·Q, G_Q ≈ 2·gain²·G0·V/f².
        let o = &sc.road;
        let g = 2.0 * o.gain * o.gain * o.g0 * o.speed * sc.vehicle.kt * sc.vehicle.kt;
        for j in 7..11 {
            var[j] += g / f_hi;
            sq[j] += g * g / (3.0 * f_hi.powi(3));
        }
    }
    (var, sq)
}

/// Exact stationary metrics of the linear car (same fields as [`super::evaluate`]; steps = 0).
pub fn linear_metrics(sc: &CarScenario, d: &SuspensionDesign, spec: RoadSpectrum) -> Result<CarMetrics, CarError> {
    let car = LinearCar::new(sc, d)?;
    let (var, _) = integrate(&car, sc, spec);
    let rms = Rms::from_array([var[0].sqrt(), var[1].sqrt(), var[2].sqrt()]);
    let corners: [CornerMetrics; 4] = std::array::from_fn(|i| CornerMetrics {
        deflection_3sigma: 3.0 * var[3 + i].sqrt(),
        tire_load_3sigma: 3.0 * var[7 + i].sqrt(),
        stuck_fraction: 0.0,
    });
    Ok(CarMetrics::from_corners(rms, corners, &sc.limits, 0))
}

/// Relative standard error of an RMS (or σ) estimated from a record of `seconds`, for the 11
/// outputs (heave, pitch, roll, deflection 1–4, tire load 1–4) of the linear car:
/// Var(σ̂²) ≈ (1/T)·∫G² df for a Gaussian process, so SE(σ̂)/σ = ½·sqrt(∫G² df / T)/∫G df.
/// The spread a seed gives to one run's numbers.
pub fn rms_standard_errors(sc: &CarScenario, d: &SuspensionDesign, seconds: f64) -> Result<[f64; 11], CarError> {
    let car = LinearCar::new(sc, d)?;
    let (var, sq) = integrate(&car, sc, RoadSpectrum::AsGenerated);
    Ok(std::array::from_fn(|j| if var[j] > 0.0 { 0.5 * (sq[j] / seconds).sqrt() / var[j] } else { 0.0 }))
}

/// Exact one-sided PSDs of the body accelerations at `freq` (for plots beside Welch estimates).
pub fn linear_psd(sc: &CarScenario, d: &SuspensionDesign, freq: &[f64]) -> Result<Psd, CarError> {
    let car = LinearCar::new(sc, d)?;
    let mut psd = Psd { freq: freq.to_vec(), ..Default::default() };
    for &f in freq {
        let p = output_psd(&car, sc, f.max(1e-9), RoadSpectrum::AsGenerated);
        psd.heave.push(p[0]);
        psd.pitch.push(p[1]);
        psd.roll.push(p[2]);
    }
    Ok(psd)
}

/// Modes of the linear car (the nonlinear car's inerter taken as ideal with the same b).
pub fn modes(sc: &CarScenario, d: &SuspensionDesign) -> Result<Vec<Mode>, CarError> {
    let mut lin = sc.clone();
    lin.inerter = super::InerterLaw { c1: 0.0, f0: 0.0, f_static: 0.0, v_stribeck: 0.0, ..sc.inerter };
    Ok(LinearCar::new(&lin, d)?.modes())
}

#[cfg(test)]
mod tests {
    use super::super::dynamics::{accel, Coef, Dof, NoFriction};
    use super::*;

    /// The time-domain right-hand side (stroke coordinates, explicit node solve) and the
    /// assembled 22-state A, B (paper coordinates, inerter in the mass matrix) agree.
    #[test]
    fn explicit_rhs_equals_assembled_state_space() {
        let mut sc = CarScenario {
            inerter: super::super::InerterLaw { c2: 4001.0, ..super::super::InerterLaw::ideal(370.0) },
            ..Default::default()
        };
        sc.vehicle.unsprung_rear = 31.0;
        let d = SuspensionDesign { k1: 21e3, k2: 9.5e3, c: 700.0 };
        let car = LinearCar::new(&sc, &d).unwrap();
        let p = Coef::new(&sc, &d);
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for _ in 0..20 {
            let x: [f64; 22] = std::array::from_fn(|_| 0.1 * rnd());
            let road: [f64; 4] = std::array::from_fn(|_| 0.05 * rnd());
            let corner = |i: usize, s: &[f64]| s[ZA] + sc.vehicle.pitch_lever(i) * s[PHI] + sc.vehicle.roll_lever(i) * s[THETA];
            let (qp, vp) = (&x[..11], &x[11..]);
            let q = Dof {
                body: [qp[0], qp[1], qp[2]],
                wheel: std::array::from_fn(|i| qp[wheel(i)]),
                stroke: std::array::from_fn(|i| qp[node(i)] - corner(i, qp)),
            };
            let v = Dof {
                body: [vp[0], vp[1], vp[2]],
                wheel: std::array::from_fn(|i| vp[wheel(i)]),
                stroke: std::array::from_fn(|i| vp[node(i)] - corner(i, vp)),
            };
            let mut a = Dof::default();
            accel(&p, &NoFriction, &q, &v, &road, &[1.0; 4], &mut a);
            let xv = SMatrix::<f64, 22, 1>::from_column_slice(&x);
            let rv = SMatrix::<f64, 4, 1>::from_column_slice(&road);
            let xdot = car.a * xv + car.b * rv;
            let mut want = [0.0; 11];
            want[..3].copy_from_slice(&a.body);
            for i in 0..4 {
                want[wheel(i)] = a.wheel[i];
                want[node(i)] = a.stroke[i] + corner(i, &a.body); // Z̈_bi = ÿ_i + Z̈_i0
            }
            for j in 0..11 {
                let got = xdot[11 + j];
                assert!((got - want[j]).abs() <= 1e-9 * (1.0 + want[j].abs()), "dof {j}: {got} vs {}", want[j]);
            }
        }
    }

    #[test]
    fn modes_include_body_and_wheel_hop() {
        let sc = CarScenario::for_config(super::super::CarConfig::Linear);
        let m = LinearCar::new(&sc, &SuspensionDesign::INITIAL).unwrap().modes();
        let fmax = m.iter().map(|x| x.frequency_hz).fold(0.0, f64::max);
        assert!(fmax > 11.0 && fmax < 15.0, "wheel hop {fmax} Hz");
        assert!(m.iter().any(|x| (0.5..2.5).contains(&x.frequency_hz)), "body modes");
        assert!(m.iter().all(|x| x.damping_ratio > 0.0), "stable");
    }
}
