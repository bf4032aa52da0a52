//! What an effect is: its description ([`EffectInfo`], [`ParamSpec`]), where it acts ([`Law`]),
//! what its law sees ([`Ctx`]), the [`Effect`] trait every effect implements and the law
//! traits by kind ([`DeviceLaw`], [`LinkLaw`], [`LagLaw`]).
use super::{Channel, EvidenceCtx, InlineLaw, Kinematics, Motion};
use serde::Serialize;

/// One parameter of an effect.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ParamSpec {
    /// Unique across all effects; used by `--set NAME=VALUE` and in fit results.
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    /// Bounds the fitter respects.
    pub lower: f64,
    pub upper: f64,
}

/// Where an effect acts (see the module doc), with its law: what [`Effect::law`] returns.
#[derive(Clone, Copy)]
pub enum Law<'a> {
    /// A force of the device terminal's motion, summed (eq. 14).
    Device(&'a dyn DeviceLaw),
    /// The connection between actuator and device.
    Link(&'a dyn LinkLaw),
    /// The force channel's lag.
    Lag(&'a dyn LagLaw),
    /// A force the load cell adds after link and lag (`offset`).
    Additive(&'a dyn DeviceLaw),
}

/// Which [`Law`] an effect has, without its payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    Device,
    Link,
    Lag,
    Additive,
}

impl<'a> Law<'a> {
    pub fn kind(&self) -> LawKind {
        match self {
            Law::Device(_) => LawKind::Device,
            Law::Link(_) => LawKind::Link,
            Law::Lag(_) => LawKind::Lag,
            Law::Additive(_) => LawKind::Additive,
        }
    }
    /// The force law of a `Device` or `Additive` effect.
    pub fn force_law(&self) -> Option<&'a dyn DeviceLaw> {
        match *self {
            Law::Device(d) | Law::Additive(d) => Some(d),
            Law::Link(_) | Law::Lag(_) => None,
        }
    }
    /// [`DeviceLaw::linear`] of a force law; none for a link or a lag.
    pub fn linear(&self) -> &'a [bool] {
        self.force_law().map_or(&[], |d| d.linear())
    }
    /// [`DeviceLaw::reads`] of a force law; none for a link or a lag.
    pub fn reads(&self) -> &'static [&'static str] {
        self.force_law().map_or(&[], |d| d.reads())
    }
    /// Whether a force law has internal state ([`DeviceLaw::has_state`]).
    pub fn has_state(&self) -> bool {
        self.force_law().is_some_and(|d| d.has_state())
    }
    /// Whether the force depends on the history: a stateful force law, a link or a lag.
    pub fn has_memory(&self) -> bool {
        match self {
            Law::Device(d) | Law::Additive(d) => d.has_state(),
            Law::Link(_) | Law::Lag(_) => true,
        }
    }
}

impl std::fmt::Debug for Law<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.kind().fmt(f)
    }
}

/// What an effect is, for people: shown in the page and the CLI.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct EffectInfo {
    /// Stable id (SPEC's effect table).
    pub id: &'static str,
    pub title: &'static str,
    pub params: &'static [ParamSpec],
    /// One paragraph of physics.
    pub explanation: &'static str,
    /// How it shows in the force–displacement and force–velocity loops.
    pub fingerprint: &'static str,
    pub reference: &'static str,
    /// Id of the effect this one replaces when added (e.g. `stribeck` replaces `coulomb`).
    pub replaces: Option<&'static str>,
    /// Whether the diagnosis tries it as a missing effect (false for `offset`, always fitted,
    /// and for `quadratic_as_printed`, which is not physics).
    pub candidate: bool,
}

/// What a force law may look at besides its own parameters.
#[derive(Clone, Copy)]
pub struct Ctx<'a> {
    pub channel: &'a Channel,
    /// Values of the parameters named by [`DeviceLaw::reads`] (0 when the model lacks them).
    pub dep: &'a [f64],
    /// This effect's internal state at this sample; in [`DeviceLaw::state_series`], its state at
    /// the test's first sample (0, or what [`DeviceLaw::carry`] brings from the test before).
    pub state: f64,
    /// The test's place in the campaign, 0 for the first ([`TestInfo::index`](super::TestInfo::index));
    /// 0 where no test is known. Per-test laws ([`Effect::per_test`]) read their values by it.
    pub test: usize,
    /// The test's main frequency, Hz, in [`DeviceLaw::state_series`] (0 elsewhere and when
    /// unknown): a law may run its state in over the first period, as a rig records a running test.
    pub freq: f64,
}

/// One named physical effect: what every kind has; its law is [`Effect::law`].
pub trait Effect: Sync + Send {
    fn info(&self) -> &EffectInfo;
    /// Parameter values the channel geometry predicts (same order as `info().params`).
    fn prior(&self, channel: &Channel) -> Vec<f64>;
    /// Where it acts, with its law.
    fn law(&self) -> Law<'_>;
    /// The effect's own words for the diagnosis when it is tried as a candidate: what the data
    /// show and what the fit found ("consistent with", never the mechanism as fact), `p` its
    /// fitted parameters. None: the diagnosis's generic text (fitted values and fingerprint).
    fn evidence(&self, _p: &[f64], _ev: &EvidenceCtx) -> Option<String> {
        None
    }
    /// Whether every model carries it, chosen or not (`offset`: a load-cell zero is always
    /// fitted so it is not mistaken for physics, SPEC).
    fn always_fitted(&self) -> bool {
        false
    }
    /// Something outside the model that force–displacement data cannot tell apart from this
    /// effect, and why (SPEC: such pairs are reported, not silently traded).
    fn confounded_with(&self) -> Option<(&'static str, &'static str)> {
        None
    }
    /// At parameters `p`, the library effect whose law this one then is, and why (backlash
    /// with no gap is a series spring): the diagnosis reports the two as indistinguishable.
    fn same_law_as(&self, _p: &[f64]) -> Option<(&'static str, &'static str)> {
        None
    }
    /// Whether its parameters are one set per test after the first (a load-cell zero per file):
    /// the model lays `info().params` out once for each of tests 2…n, named `NAMEK` (`f_off_t2`), and the
    /// law gets them all with [`Ctx::test`] (a `Lag` law: its `test` argument) to pick its own.
    /// Only an `Additive` effect or a `Lag` gain may be per test: the force is linear in a
    /// held-out test's own values, which are fitted on it alone.
    fn per_test(&self) -> bool {
        false
    }
    /// Whether the page lists it among the effects a user may add (false: a variant kept for a
    /// demonstration, as eq. 14 printed).
    fn listed(&self) -> bool {
        true
    }
    /// How the effect enters the full car's inerter law (eq. 20) at parameters `p`.
    fn car_term(&self, _p: &[f64]) -> CarTerm {
        CarTerm::Unsupported("the full car's inerter law (eq. 20) has no term for it".into())
    }
}

/// A force law (`Device` and `Additive` effects, custom effects): a force of the device
/// terminal's kinematics, possibly with internal state along a test.
pub trait DeviceLaw: Sync + Send {
    /// Force contribution at one sample, N.
    fn force(&self, p: &[f64], k: &Kinematics, cx: &Ctx) -> f64;
    /// The law as p[0]·φ(kinematics) with φ one of the [`InlineLaw`]s (no state, no reads), if
    /// it is one: the link integrator evaluates those inline instead of by a dynamic call per
    /// sample. `force` must then be `InlineLaw::force` itself (tested for every effect).
    fn inline_law(&self) -> Option<InlineLaw> {
        None
    }
    /// `out[i] += force(p, k_i, cx with state[i])` along one test, k_i from the samples (t
    /// from t[0]). One dynamic call per test: each effect's copy of this default loop calls
    /// its own `force` directly, so the law is inlined (per-sample trait calls were ~30 % of
    /// a wasm diagnosis). The same bits as calling `force` per sample.
    #[allow(clippy::too_many_arguments)]
    fn add_force_series(
        &self,
        p: &[f64],
        cx: &Ctx,
        state: Option<&[f64]>,
        t: &[f64],
        x: &[f64],
        v: &[f64],
        a: &[f64],
        freq: f64,
        out: &mut [f64],
    ) {
        let n = out.len().min(t.len()).min(x.len()).min(v.len()).min(a.len());
        let t0 = t.first().copied().unwrap_or(0.0);
        for i in 0..n {
            let k = Kinematics { t: t[i] - t0, x: x[i], v: v[i], a: a[i], f: freq };
            let c = Ctx { state: state.map_or(0.0, |s| s[i]), ..*cx };
            out[i] += self.force(p, &k, &c);
        }
    }
    /// Which parameters the force is linear in, jointly and without a constant term (the
    /// fitter solves those by linear least squares). Empty = none.
    fn linear(&self) -> &[bool] {
        &[]
    }
    /// Names of other effects' parameters this law reads (e.g. `thermal` reads `c2`).
    fn reads(&self) -> &'static [&'static str] {
        &[]
    }
    /// Whether the effect has internal state along a test.
    fn has_state(&self) -> bool {
        false
    }
    /// Internal state along a test from `cx.state` at its first sample, from the actuator
    /// motion; `out[i]` is passed back as `Ctx::state` at sample i.
    fn state_series(&self, _p: &[f64], _cx: &Ctx, _t: &[f64], _v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
    }
    /// Fraction of the state at the end of one test still there at the start of the next (the
    /// tests in the order loaded, [`TestInfo::before`]); 0: every test starts fresh.
    fn carry(&self, _p: &[f64]) -> f64 {
        0.0
    }
    /// The state at the end of test `m` from `cx.state` at its start, for the test after it (a
    /// law may answer cheaper than [`DeviceLaw::state_series`], e.g. from the speed moments).
    fn state_after(&self, p: &[f64], cx: &Ctx, m: &Motion) -> f64 {
        let mut s = vec![0.0; m.t.len()];
        self.state_series(p, cx, &m.t, &m.v, &mut s);
        s.last().copied().unwrap_or(cx.state)
    }
}

/// A `Link` law: the connection between actuator and device (`series_stiffness`, `backlash`).
pub trait LinkLaw: Sync + Send {
    /// Force through the link at deflection e = x − y and rate ė, with
    /// ∂F/∂e and ∂F/∂ė; `mass` is the device's inertance (for contact damping).
    fn connection(&self, p: &[f64], e: f64, ed: f64, mass: f64) -> (f64, f64, f64);
    /// A Maxwell arm (spring km, N/m, in series with a
    /// damper km·τ) parallel to the link, as (km, τ in s); its deflection q obeys q̇ = ė − q/τ
    /// (q = 0 at the start) and adds km·q to the force through the link. The integrator
    /// advances q implicitly with its step ([`simulate_connection`]). None: no internal state.
    fn maxwell_arm(&self, _p: &[f64]) -> Option<(f64, f64)> {
        None
    }
}

/// A `Lag` law: what the force channel does to the force (`delay`).
pub trait LagLaw: Sync + Send {
    /// Lag of the force channel behind the displacement channel, s.
    fn delay(&self, p: &[f64]) -> f64;
    /// Time constant of a first-order low-pass on the force channel, s.
    fn lowpass(&self, p: &[f64]) -> f64;
    /// Joint start points for this effect's parameters, from their current values `p`, that
    /// the fitter's one-at-a-time scan cannot reach: parameters that trade against each other
    /// along a valley (e.g. `delay`: the same total lag as a pure delay or as a low-pass).
    fn joint_trials(&self, _p: &[f64]) -> Vec<Vec<f64>> {
        Vec::new()
    }
    /// Gain of the force channel in test number `test` (after delay and low-pass, before the
    /// additive terms); 1 by default (`gain_per_test`: one per test).
    fn gain(&self, _p: &[f64], _test: usize) -> f64 {
        1.0
    }
}

/// What one effect contributes to the full car's inerter law (eq. 20),
/// F = b·ÿ + C2·ẏ + C1·ẏ·|ẏ| + friction(ẏ); `car::InerterLaw::from_model` folds them.
#[derive(Clone, Debug, PartialEq)]
pub enum CarTerm {
    /// Inertance b, kg (eq. 1).
    Inertance(f64),
    /// Viscous damping C2, N·s/m (eq. 13).
    Viscous(f64),
    /// Quadratic damping C1, N·s²/m², force C1·ẏ·|ẏ| (eq. 13).
    Quadratic(f64),
    /// Friction (f0 + (fs − f0)·exp(−|ẏ/vs|^exponent))·sign(ẏ) (eq. 8 when fs = f0).
    /// `smoothing`: the speed over which the bench model rounds sign(ẏ) (tanh); the car's
    /// stick–slip law has no such speed, so the two agree for |ẏ| ≫ smoothing.
    Friction { f0: f64, fs: f64, vs: f64, exponent: f64, smoothing: f64 },
    /// A property of the measurement (load-cell zero, channel lag), not of the device: left out.
    MeasurementOnly,
    /// Not in the car's law; the reason, for the user.
    Unsupported(String),
}
