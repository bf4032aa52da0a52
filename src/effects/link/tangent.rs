//! Forward sensitivities of the link integrator: ∂F/∂θ of the force through the link for the
//! device's and the link's own parameters, carried along the same steps as the force (the
//! discrete scheme differentiated, not the ODE: the implicit function theorem at each
//! converged solve). One simulation gives every column of the fit's Jacobian that forward
//! differences got from one simulation per parameter.
use super::super::Kinematics;

/// What a parameter is to the link integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TangentRole {
    /// Parameter `local` of the device law that is term `term` of the [`DevicePlan`](super::super::DevicePlan).
    Device { term: usize, local: usize },
    /// Parameter `local` of the link's law.
    Link { local: usize },
}

/// The sensitivities of one link state (e, ė, q, ë) to each parameter.
pub(super) type StateTangent = [f64; 4];

/// Sensitivities carried by the link integrator: the parameters with their roles and
/// difference steps, what does not change along a test (∂b/∂θ, ∂km/∂θ, ∂τ/∂θ), and the
/// tangents of the current, previous and next states (no allocation per step).
pub(super) struct Tangents<'r> {
    pub(super) roles: &'r [(TangentRole, f64)],
    /// (term, local, step) of the device roles, in order, for [`DevicePlan::force_gradient`](super::super::DevicePlan::force_gradient).
    pub(super) device: Vec<(usize, usize, f64)>,
    /// Per role: its index in `device` (None: a link role).
    pub(super) device_at: Vec<Option<usize>>,
    pub(super) dmass: Vec<f64>,
    pub(super) dkm: Vec<f64>,
    pub(super) dtau: Vec<f64>,
    pub(super) cur: Vec<StateTangent>,
    pub(super) prev: Vec<StateTangent>,
    pub(super) next: Vec<StateTangent>,
    pub(super) mid: Vec<StateTangent>,
    /// Tangent of Y0 (e, ė, q) of the solve at hand.
    pub(super) y0: Vec<[f64; 3]>,
    /// Scratch: ∂G/∂θ of the device roles.
    pub(super) grad: Vec<f64>,
}

impl<'r> Tangents<'r> {
    pub(super) fn new(roles: &'r [(TangentRole, f64)]) -> Tangents<'r> {
        let m = roles.len();
        let mut device = Vec::new();
        let device_at = roles
            .iter()
            .map(|(r, h)| match *r {
                TangentRole::Device { term, local } => {
                    device.push((term, local, *h));
                    Some(device.len() - 1)
                }
                TangentRole::Link { .. } => None,
            })
            .collect();
        let nd = device.len();
        Tangents {
            roles,
            device,
            device_at,
            dmass: vec![0.0; m],
            dkm: vec![0.0; m],
            dtau: vec![0.0; m],
            cur: vec![[0.0; 4]; m],
            prev: vec![[0.0; 4]; m],
            next: vec![[0.0; 4]; m],
            mid: vec![[0.0; 4]; m],
            y0: vec![[0.0; 3]; m],
            grad: vec![0.0; nd],
        }
    }

    /// Y0 = c0·cur − c1·prev (BDF2 and backward Euler).
    pub(super) fn y0_multistep(&mut self, c0: f64, c1: f64) {
        for ((y, c), p) in self.y0.iter_mut().zip(&self.cur).zip(&self.prev) {
            *y = [c0 * c[0] - c1 * p[0], c0 * c[1] - c1 * p[1], c0 * c[2] - c1 * p[2]];
        }
    }

    /// The next state's tangents become the current ones.
    pub(super) fn advance(&mut self) {
        std::mem::swap(&mut self.prev, &mut self.cur);
        std::mem::swap(&mut self.cur, &mut self.next);
    }
}

/// The partial derivatives of one converged implicit solve R(u⁺; Y0, θ) = 0 that its tangent
/// needs (see [`Tangents::solve`] in the integrator): ∂R/∂u⁺, ∂R/∂e0, ∂R/∂u0, ∂R/∂q0.
pub(super) struct SolvePartials {
    pub(super) r_u: f64,
    pub(super) r_e0: f64,
    pub(super) r_u0: f64,
    pub(super) r_q0: f64,
}

/// Forward-difference step for a law's parameter at value `v` whose bounds span `span`:
/// ≈ √ε relative (1e-7), floored at 1e-7 of a thousandth of the span for parameters at 0.
pub fn parameter_step(v: f64, span: f64) -> f64 {
    1e-7 * v.abs().max(1e-3 * span.abs()).max(1e-300)
}

/// The device's kinematics seen through a deflection e at rate u of the actuator at (t, x, ẋ).
#[inline]
pub(super) fn device_kinematics(tr: f64, xa: f64, va: f64, e: f64, u: f64, f: f64) -> Kinematics {
    Kinematics { t: tr, x: xa - e, v: va - u, a: 0.0, f }
}
