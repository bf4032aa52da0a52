//! What a force law is evaluated at: the device terminal's [`Kinematics`] at one sample, the
//! [`TestInfo`] of its test and the [`Motion`] of the tests before it.

/// Kinematics of the device's moving terminal at one sample (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Time from the test's first sample, s.
    pub t: f64,
    /// Displacement x, m.
    pub x: f64,
    /// Velocity ẋ, m/s.
    pub v: f64,
    /// Acceleration ẍ, m/s².
    pub a: f64,
    /// Main frequency of the test, Hz (0 when unknown).
    pub f: f64,
}

/// What one test gives the force laws besides the kinematics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TestInfo<'a> {
    /// Main frequency of the test, Hz (`f` of custom effects).
    pub freq: f64,
    /// The motion of the tests run before this one on the rig, in the order they were loaded
    /// (empty: a test on its own). Stateful laws that carry their state from test to test
    /// ([`DeviceLaw::carry`](super::DeviceLaw::carry)) integrate through these first.
    pub before: &'a [Motion],
    /// The measured force on the same samples as the kinematics, if there is one (empty when
    /// simulating): the link integrator places its sub-steps from it, so that where they go
    /// does not move with the parameters being fitted.
    pub measured: &'a [f64],
}

impl TestInfo<'_> {
    /// The test's place in the campaign, 0 for the first: the number of tests run before it.
    pub fn index(&self) -> usize {
        self.before.len()
    }
}

/// A test's actuator motion as stateful laws see it: time (s) and velocity ẋ (m/s), with its
/// speed moments for laws that follow cycle-averaged power.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Motion {
    pub t: Vec<f64>,
    pub v: Vec<f64>,
    /// [duration, ∫|ẋ| dt, ∫ẋ² dt, ∫|ẋ|³ dt] over the record, each sample held to the next.
    pub moments: [f64; 4],
}

impl Motion {
    pub fn new(t: Vec<f64>, v: Vec<f64>) -> Motion {
        let moments = speed_moments(&t, &v);
        Motion { t, v, moments }
    }
}

/// [duration, ∫|ẋ| dt, ∫ẋ² dt, ∫|ẋ|³ dt] of a record, each sample held to the next.
pub fn speed_moments(t: &[f64], v: &[f64]) -> [f64; 4] {
    let mut m = [0.0; 4];
    for i in 0..t.len().saturating_sub(1) {
        let (h, a) = (t[i + 1] - t[i], v[i].abs());
        m[0] += h;
        m[1] += h * a;
        m[2] += h * a * a;
        m[3] += h * a * a * a;
    }
    m
}

/// Kinematics at fraction s of the interval (t[i−1], t[i]): ẋ and ẍ linear, x the cubic
/// Hermite through x and ẋ at both ends; time from `t0`.
#[allow(clippy::too_many_arguments)]
pub fn kinematics_between(t: &[f64], x: &[f64], v: &[f64], a: &[f64], i: usize, s: f64, t0: f64, freq: f64) -> Kinematics {
    let h = t[i] - t[i - 1];
    let (s2, s3) = (s * s, s * s * s);
    let xs =
        (2.0 * s3 - 3.0 * s2 + 1.0) * x[i - 1] + (s3 - 2.0 * s2 + s) * h * v[i - 1] + (3.0 * s2 - 2.0 * s3) * x[i] + (s3 - s2) * h * v[i];
    Kinematics { t: t[i - 1] + s * h - t0, x: xs, v: v[i - 1] + s * (v[i] - v[i - 1]), a: a[i - 1] + s * (a[i] - a[i - 1]), f: freq }
}
