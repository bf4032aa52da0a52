//! The fluid inerter itself (Section 2): geometry → inertance and damping coefficients.
pub mod geometry;
pub use geometry::{ChannelFlow, Derived, Geometry, Sensitivity};
