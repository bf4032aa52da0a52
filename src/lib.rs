//! inerter-lab: the nonlinear helical-channel fluid inerter of Shen, Chen, Liu & Zhang,
//! "Modeling and Optimization of Vehicle Suspension Employing a Nonlinear Fluid Inerter",
//! Shock and Vibration 2016. Equation numbers in comments are the paper's.
//!
//! The library knows nothing of the browser: `web` (wasm32 only) and the `inerter-lab`
//! binary are thin layers over the public API below.

pub mod bench;
pub mod benchmarks;
pub mod car;
pub mod effects;
pub mod history;
pub mod identify;
pub mod inerter;
pub mod numerics;
pub mod optimize;
pub mod plot;
pub mod run;
pub mod scenario;
pub mod sorting;

#[cfg(target_arch = "wasm32")]
pub mod web;

/// Error for bad user input: names the input and says why (CLI exit 2, page shows it by the field).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InputError {
    /// The input at fault: a flag name (`r3`), a file and line (`a.csv:12`), ...
    pub input: String,
    pub reason: String,
}

impl InputError {
    pub fn new(input: impl Into<String>, reason: impl Into<String>) -> Self {
        Self { input: input.into(), reason: reason.into() }
    }
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.input, self.reason)
    }
}

impl std::error::Error for InputError {}
