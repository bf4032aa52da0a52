//! `Link` effects: the connection between actuator and device, simulated ([`integrator`]).
pub mod integrator;
pub mod tangent;
pub(super) use integrator::simulate_connection;
pub use tangent::{parameter_step, TangentRole};
pub use integrator::{fine_intervals, FINE_FORCE_BAND, FINE_RING, LINK_OMEGA_STEP, RUN_IN, LINK_SUBSTEP, LINK_SUBSTEP_SIMULATED};
