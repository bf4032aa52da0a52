//! The second generator's campaigns (`tests/common/rig.rs`, SYNTHETIC) and what the lab must
//! say of each: the cases tests/second_generator.rs runs through the CLI.
use super::rig::{self, Connection, Laws, Thermal};

pub enum Expect {
    /// The paper's physics: the paper's model is adequate.
    Adequate,
    /// One library effect made by another law.
    Missing(&'static str),
    /// Two library effects at once.
    Two(&'static str, &'static str),
    /// Two library effects of like size at once, neither earning alone: the pair `A,B` (either
    /// order) is the first suggestion, from the diagnosis's forward step over pairs.
    Pair(&'static str, &'static str),
    /// A force outside the library, then explained by a custom effect NAME=EXPR.
    /// `signature_follows`: the variable ("x", "v", "a" or "travel") the signature must name first
    /// (largest share) and its parity ("odd" or "even"); `signature_line`: the fixed frequency
    /// the signature must name (Hz, within 0.5 Hz).
    Custom { name: &'static str, expr: &'static str, signature_follows: Option<(&'static str, &'static str)>, signature_line: Option<f64> },
    /// A force outside the library that a template of custom effects holds, tried by the
    /// diagnosis itself when the signature shows memory: `missing_effect`, the template NAME first
    /// with its definition EXPR, the signature as for `Custom`; then refitted with that definition.
    Template { name: &'static str, expr: &'static str, signature_follows: (&'static str, &'static str) },
}

pub struct Case {
    pub name: &'static str,
    pub laws: Laws,
    pub expect: Expect,
    /// Parameters of the effects refitted (Missing: paper + the effect; Two: paper + both;
    /// Custom: paper + the custom effect) with the values that made the data, in the library's
    /// parametrisation. A parameter of the refitted effect whose law has no counterpart in the
    /// generator is left out, with why, where the case is made.
    pub truth: Vec<(&'static str, f64)>,
}

/// The zero re-set before each test of the `zero_per_test` case, N (added to the rig's 12 N).
const ZEROS: [f64; 7] = [3.0, -25.0, 18.0, 40.0, -8.0, 30.0, -36.0];
/// The library's names of tests 2…7's zeros.
const ZERO_NAMES: [&str; 6] = ["f_off_t2", "f_off_t3", "f_off_t4", "f_off_t5", "f_off_t6", "f_off_t7"];

/// The load-cell gain of each test of the `gain_per_test` case.
const GAINS: [f64; 7] = [1.0, 0.985, 1.012, 0.99, 1.015, 0.988, 1.01];
/// The library's names of tests 2…7's gains.
const GAIN_NAMES: [&str; 6] = ["g_t2", "g_t3", "g_t4", "g_t5", "g_t6", "g_t7"];

/// The lab's stateful template for the Bouc–Wen law, as a user would paste it.
const BOUC_WEN: &str = inerter_lab::effects::custom::TEMPLATES[0].1;

pub fn cases() -> Vec<Case> {
    let p = Laws::paper;
    let with = |seed: u64, f: &dyn Fn(&mut Laws)| {
        let mut l = p();
        l.seed = seed;
        f(&mut l);
        l
    };
    let f0 = rig::PAPER_F0;
    // The compliant drives' friction reverses over tanh(v/sign_speed): friction_transition's v_tr.
    let v_tr = p().sign_speed;
    // Tustin's exponential breakaway is the Stribeck law with shape exponent δ = 1.
    let tustin = |fs: f64, vs: f64| [("f0", f0), ("fs", fs), ("vs", vs), ("d_st", 1.0)];
    // The library's contact spring is k_bl·P_REF·(pen/P_REF)^n_bl: Hertz k_h·pen^1.5 is
    // k_bl = k_h·P_REF^0.5 with n_bl = 1.5; the generator has Hunt-Crossley damping only (ζ = 0).
    let p_ref = inerter_lab::effects::backlash::P_REF;
    // The library heats the channel oil, ΔT = ∫P dt / C_th with C_th = fluid mass × its
    // OIL_SPECIFIC_HEAT; the generator with its own c_th: the same thinning exp(−β·ΔT) is the
    // library's β = β_rig·C_th,lab/c_th,rig. The heat kept over a pause is exp(−pause/τ).
    let thermal = Thermal { beta: 0.04, c_th: 960.0, tau: 120.0, pause: 3.0 };
    let c_th_lab = p().device.m * inerter_lab::effects::OIL_SPECIFIC_HEAT;
    vec![
        Case { name: "clean", laws: with(11, &|_| {}), expect: Expect::Adequate, truth: vec![] },
        // Seal breakaway 1.5× the sliding friction, Tustin's exponential decay over 10 mm/s.
        Case {
            name: "breakaway",
            laws: with(12, &|l| l.breakaway = Some((600.0, 0.01))),
            expect: Expect::Missing("stribeck"),
            truth: tustin(600.0, 0.01).to_vec(),
        },
        // 0.2 mm of free play in a greased rod end: steel Hertz contact, restitution ≈ 0.6 at 0.1 m/s.
        Case {
            name: "backlash_hertz",
            // The compliant drive's friction reverses over 0.5 mm/s (tanh), five times the lab's fixed width.
            laws: with(13, &|l| l.connection = Connection::HertzGap { delta: 2e-4, k_h: 2e10, alpha: 10.0 }),
            expect: Expect::Two("backlash", "friction_transition"),
            truth: vec![
                ("delta", 2e-4),
                ("k_bl", 2e10 * p_ref.sqrt()),
                ("zeta_bl", 0.0),
                ("n_bl", 1.5),
                ("alpha_bl", 10.0),
                ("f0", f0),
                ("v_tr", v_tr),
            ],
        },
        // Transition at Re = 3000 (piston 0.40 m/s): the 8, 12 and 15 Hz tests run turbulent.
        // Blasius' loss itself (k_tu = 1). Not compared: w_tu, the generator's switch is sharp
        // (width 0, below the library's bound 0.003).
        Case {
            name: "turbulent_sharp",
            laws: with(14, &|l| l.blasius_above = Some(3000.0)),
            expect: Expect::Missing("turbulent"),
            truth: vec![("re_c", 3000.0), ("k_tu", 1.0)],
        },
        // A quarter of the fully developed Mishra-Gupta excess (short helix, developing flow).
        // Not compared: k_de scales White's correlation, and no k_de makes Mishra-Gupta's.
        Case {
            name: "dean_mishra_gupta",
            laws: with(15, &|l| l.dean_mishra_gupta = Some(0.25)),
            expect: Expect::Missing("dean"),
            truth: vec![],
        },
        // Mount + hose compliance 20 MN/m (37 Hz with b), Maxwell damping branch, τ = 3 ms.
        Case {
            name: "series_zener",
            // Friction reversing over 0.5 mm/s, as in `backlash_hertz`.
            laws: with(16, &|l| l.connection = Connection::Zener { ks: 2e7, km: 6e6, cm: 1.8e4 }),
            expect: Expect::Two("series_stiffness", "friction_transition"),
            // The library's Maxwell arm is km in series with a damper km·τ_m; no parallel damper.
            truth: vec![("ks", 2e7), ("cs", 0.0), ("km", 6e6), ("tau_m", 1.8e4 / 6e6), ("f0", f0), ("v_tr", v_tr)],
        },
        // Anti-alias filter, first order, 530 Hz corner (τ = 0.3 ms): no pure delay.
        Case {
            name: "lowpass_lag",
            laws: with(17, &|l| l.lowpass = Some(3e-4)),
            expect: Expect::Missing("delay"),
            truth: vec![("tau", 0.0), ("tau_f", 3e-4)],
        },
        // Mineral oil β = 0.04/K, channel oil 0.565 kg × 1700 J/(kg K), slow cooling, 3 s between tests.
        // Not compared: run_in_th, one run-in for the campaign, while the generator runs each
        // test in for max(1 period, 0.25 s) (0.25-3.3 s): no single value made the data.
        Case {
            name: "thermal_carried",
            laws: with(18, &|l| l.thermal = Some(thermal)),
            expect: Expect::Missing("thermal"),
            truth: vec![
                ("beta", thermal.beta * c_th_lab / thermal.c_th),
                ("tau_th", thermal.tau),
                ("carry_th", (-thermal.pause / thermal.tau).exp()),
            ],
        },
        Case {
            name: "breakaway+lowpass",
            laws: with(19, &|l| {
                l.breakaway = Some((600.0, 0.01));
                l.lowpass = Some(3e-4);
            }),
            expect: Expect::Two("stribeck", "delay"),
            truth: [tustin(600.0, 0.01).as_slice(), &[("tau", 0.0), ("tau_f", 3e-4)]].concat(),
        },
        // A gas-charged accumulator: 600 N + 400 N at 20 mm stroke; the library's `spring`
        // (k_sp·x + k2_sp·x² + k3_sp·x³) holds it since issue 23.
        Case {
            name: "gas_spring",
            laws: with(20, &|l| l.gas = Some((3e4, 5e7))),
            expect: Expect::Missing("spring"),
            truth: vec![("k_sp", 3e4), ("k2_sp", 0.0), ("k3_sp", 5e7)],
        },
        // Valving that damps compression 30 % more than rebound (C2 ± 600 N·s/m) and the minor
        // losses 20 % more (C1 ± 80): the library's `asymmetry` writes it as d_c·|ẋ| + d_c1·ẋ².
        Case {
            name: "asymmetric_valving",
            laws: with(24, &|l| l.asymmetric = Some((600.0, 80.0))),
            expect: Expect::Missing("asymmetry"),
            truth: vec![("d_c", 600.0), ("d_c1", 80.0)],
        },
        // 25 N of 50 Hz mains pick-up on the force channel, 25·sin(2π·50·t + 0.7).
        Case {
            name: "mains_hum",
            laws: with(21, &|l| l.hum = Some((25.0, 50.0))),
            expect: Expect::Custom {
                name: "hum",
                expr: "hum=hs*sin(314.1592654*t)+hc*cos(314.1592654*t)",
                signature_follows: None,
                signature_line: Some(50.0),
            },
            truth: vec![("hum.hs", 25.0 * 0.7f64.cos()), ("hum.hc", 25.0 * 0.7f64.sin())],
        },
        // A seal that binds towards the stroke ends: +30 % friction at 20 mm, f0·(1 + kx·x²)·sign v.
        Case {
            name: "position_friction",
            laws: with(22, &|l| l.friction_position = Some(750.0)),
            expect: Expect::Custom { name: "pf", expr: "pf=k*x^2*sign(v)", signature_follows: None, signature_line: None },
            truth: vec![("pf.k", f0 * 750.0)],
        },
        // The rig re-tared before each test: zeros within ±40 N of the first test's (the library's
        // `offset_per_test` writes test K's as f_off_tK, its zero minus the first test's).
        Case {
            name: "zero_per_test",
            laws: with(25, &|l| l.offset_per_test = Some(ZEROS.to_vec())),
            expect: Expect::Missing("offset_per_test"),
            truth: (1..ZEROS.len()).map(|k| (ZERO_NAMES[k - 1], ZEROS[k] - ZEROS[0])).chain([("f_off", 12.0 + ZEROS[0])]).collect(),
        },
        // A weaker gas spring (k = 5 kN/m, k3 = 8e6 N/m³) and the valving asymmetry of
        // `asymmetric_valving` at once, each about half of the misfit: neither earns alone.
        Case {
            name: "spring_and_asymmetry",
            laws: with(27, &|l| {
                l.gas = Some((5e3, 8e6));
                l.asymmetric = Some((600.0, 80.0));
            }),
            expect: Expect::Pair("spring", "asymmetry"),
            truth: vec![("k_sp", 5e3), ("k2_sp", 0.0), ("k3_sp", 8e6), ("d_c", 600.0), ("d_c1", 80.0)],
        },
        // A hysteretic end mount beside the device (Bouc–Wen, n = 1): up to k/(β+γ) = 250 N, reached
        // within about a millimetre of travel after each reversal. No library effect holds it; the
        // stateful template `bouc_wen` of custom effects does (its law is the generator's with n = 1).
        Case {
            name: "bouc_wen_mount",
            laws: with(26, &|l| l.bouc_wen = Some(rig::BoucWen { k: 2e5, beta: 600.0, gamma: 200.0, n: 1.0 })),
            expect: Expect::Template { name: "bw", expr: BOUC_WEN, signature_follows: ("travel", "odd") },
            truth: vec![("bw.k", 2e5), ("bw.beta", 600.0), ("bw.gamma", 200.0)],
        },
        // The load-cell amplifier re-zeroed and re-ranged between tests: gains within ±1.5 %.
        // The library's `gain_per_test` writes test K's gain relative to the first's as 1 + g_tK.
        Case {
            name: "gain_per_test",
            laws: with(23, &|l| l.gain_per_test = Some(GAINS.to_vec())),
            expect: Expect::Missing("gain_per_test"),
            truth: (1..GAINS.len()).map(|k| (GAIN_NAMES[k - 1], GAINS[k] / GAINS[0] - 1.0)).collect(),
        },
    ]
}
