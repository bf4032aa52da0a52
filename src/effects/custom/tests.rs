//! Unit tests of custom effects: parsing, refusals, linearity, the state equation.
use super::*;

fn k(x: f64, v: f64) -> Kinematics {
    Kinematics { t: 0.5, x, v, a: 2.0, f: 3.0 }
}

#[test]
fn a_gas_spring_is_linear_in_its_parameters_and_evaluates_by_hand() {
    let e = define("gas=k*x+k3*x^3, k3~1e7").unwrap();
    assert_eq!(e.info().id, "gas");
    assert_eq!(e.info().params.iter().map(|p| p.name).collect::<Vec<_>>(), vec!["gas.k", "gas.k3"]);
    assert_eq!(e.linear(), &[true, true]);
    assert_eq!(e.prior(&Channel::default()), vec![0.0, 1e7]);
    let f = e.force_at(&[2000.0, 1e7], &k(0.01, 0.1), 0.0);
    assert!((f - (2000.0 * 0.01 + 1e7 * 1e-6)).abs() < 1e-9, "{f}");
    // Interned: the same text is the same effect.
    assert!(std::ptr::eq(e, define(" gas=k*x+k3*x^3, k3~1e7 ").unwrap()));
}

#[test]
fn nonlinear_parameters_are_found_and_inputs_are_read() {
    let e = define("seal=c*tanh(v/vs)+d*sin(2*3.14159265*f*t), vs~0.01").unwrap();
    assert_eq!(e.short_params(), vec!["c", "vs", "d"]);
    assert_eq!(e.linear(), &[true, false, true], "c and d by least squares, vs (inside tanh) by LM");
    let g = define("hum=c*sin(2*3.14159265*50*t)+d*cos(2*3.14159265*50*t)").unwrap();
    assert_eq!(g.linear(), &[true, true]);
    let f = g.force_at(&[3.0, 0.0], &Kinematics { t: 0.005, ..k(0.0, 0.0) }, 0.0);
    assert!((f - 3.0).abs() < 1e-6, "sin(π/2)·3 = {f}");
    let s = define("stick=q*sign(v)+w*min(abs(x),0.001)").unwrap();
    assert_eq!(s.force_at(&[2.0, 1000.0], &k(-0.5, -1.0), 0.0), -2.0 + 1.0);
}

#[test]
fn bad_definitions_are_refused_with_a_position_and_a_reason() {
    let cases = [
        ("gas", "NAME=EXPRESSION"),
        ("Gas=k*x", "not a valid name"),
        ("viscous=k*x", "library effect"),
        ("g=k*x)", "position 6"),
        ("g=(k*x", "never closed"),
        ("g=k*x#2", "'#' is not allowed"),
        ("g=foo(x)*k", "unknown function 'foo'"),
        ("g=tanh*k", "needs parentheses"),
        ("g=2*x", "no parameter"),
        ("g=k*x, q~1", "'q' is not a parameter"),
        ("g=k*x, k~abc", "not a number"),
        ("g=k*x^1e999", "too large"),
        ("g=2k*x", "runs into a name"),
        ("g={x}*k", "not allowed"),
        ("g=k*x+ä", "not allowed"),
        ("g=", "empty"),
        ("g=0*k3+x*q", "does not depend on the parameter 'k3'"),
    ];
    for (text, want) in cases {
        let e = define(text).unwrap_err();
        let msg = format!("{e}");
        assert!(msg.contains(want), "{text}: {msg}");
        assert!(e.input.contains("position"), "{text}: {msg}");
    }
    let deep = format!("g=k*{}x{}", "(".repeat(40), ")".repeat(40));
    assert!(format!("{}", define(&deep).unwrap_err()).contains("deeper"));
    let long = format!("g=k*x{}", "+x".repeat(300));
    assert!(format!("{}", define(&long).unwrap_err()).contains("longer"));
    let many = "g=a1*x+a2*x+a3*x+a4*x+a5*x+a6*x+a7*x+a8*x+a9*x";
    assert!(format!("{}", define(many).unwrap_err()).contains("at most"));
}

#[test]
fn a_stateful_law_integrates_its_state_as_the_closed_form_does() {
    let e = define(TEMPLATES[0].1).unwrap();
    assert_eq!(e.short_params(), vec!["k", "beta", "gamma"]);
    assert_eq!(e.linear(), &[true, false, false], "k scales z; beta and gamma move it");
    assert!(e.has_state());
    // A stroke at constant ẋ > 0 from z = 0: z' = v·(1 − (β+γ)·z), so with x = v·t
    // z = (1 − exp(−(β+γ)·x))/(β+γ), saturating at 1/(β+γ).
    let (p, v) = ([2e5, 600.0, 200.0], 0.05);
    let t: Vec<f64> = (0..200).map(|i| i as f64 * 1e-3).collect();
    let vs = vec![v; t.len()];
    let mut z = vec![0.0; t.len()];
    let cx = Ctx { channel: &Channel::default(), dep: &[], state: 0.0, test: 0, freq: 0.0 };
    e.state_series(&p, &cx, &t, &vs, &mut z);
    for (ti, zi) in t.iter().zip(&z) {
        let want = (1.0 - (-(800.0) * v * ti).exp()) / 800.0;
        assert!((zi - want).abs() < 1e-9, "t = {ti}: z = {zi}, closed form {want}");
    }
    // Just after a reversal (z > 0, ẋ < 0): z' = v·(1 + (β − γ)·z), faster than loading.
    assert!((e.rate_at(&p, 1e-3, -0.05) - (-0.05 * (1.0 + 400.0 * 1e-3))).abs() < 1e-12);
    for (name, text) in TEMPLATES {
        let t = define(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(t.has_state(), "{name}");
    }
    let dahl = define(TEMPLATES[1].1).unwrap();
    assert_eq!(dahl.linear(), &[true, false]);
}

#[test]
fn bad_stateful_definitions_are_refused_with_a_position() {
    let cases = [
        ("g=k*z; y'=v", "state equation z'=RATE", 8),
        ("g=k*z; z'=x*v-q*z", "may read only z, v and parameters, not 'x'", 11),
        ("g=k*x; z'=v-q*z", "does not read the state z", 3),
        ("g=k*z; z'=", "empty", 11),
        ("g=k*z; z'=v-q*z)", "position 16", 16),
    ];
    for (text, want, pos) in cases {
        let e = define(text).unwrap_err();
        let msg = format!("{e}");
        assert!(msg.contains(want), "{text}: {msg}");
        assert!(e.input.contains(&format!("position {pos}")), "{text}: {msg}");
    }
    // Without a state equation, z is a parameter as before.
    assert_eq!(define("g=z*x").unwrap().short_params(), vec!["z"]);
}

#[test]
fn division_by_zero_and_domain_errors_give_nan_not_a_panic() {
    let e = define("d=k/x+q*ln(x)").unwrap();
    assert!(e.force_at(&[1.0, 1.0], &k(0.0, 0.0), 0.0).is_nan());
    assert!(e.force_at(&[1.0, 1.0], &k(-1.0, 0.0), 0.0).is_nan());
}
