//! The designer's sensitivity strip against the scaling laws of eqs. 2–6 and 13, worked out by
//! hand: C1 = 3ρS1³/(4S2²) and C2 = 8μlS1²/(r3²S2) with S2 = πr3², b ∝ ρ·l·S1²/S2.
use inerter_lab::inerter::Geometry;

fn row(name: &str) -> ([f64; 3], [f64; 3]) {
    let s = Geometry::default().sensitivity(0.2).unwrap();
    let r = s.iter().find(|r| r.input == name).unwrap();
    (r.minus.unwrap(), r.plus.unwrap())
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9 * (1.0 + b.abs())
}

#[test]
fn density_scales_b_and_c1_only() {
    let (m, p) = row("rho");
    assert!(close(p[0], 0.2) && close(p[1], 0.2) && close(p[2], 0.0), "{p:?}");
    assert!(close(m[0], -0.2) && close(m[1], -0.2) && close(m[2], 0.0), "{m:?}");
}

#[test]
fn viscosity_scales_c2_only() {
    let (_, p) = row("mu");
    assert!(close(p[0], 0.0) && close(p[1], 0.0) && close(p[2], 0.2), "{p:?}");
}

#[test]
fn channel_radius_acts_with_its_powers() {
    // r3 × 0.8: S2 × 0.64, so C1 ∝ S2⁻² × 1/0.4096, C2 ∝ 1/(r3²S2) ∝ r3⁻⁴ likewise, b ∝ 1/S2.
    let (m, _) = row("r3");
    assert!(close(m[1], 0.8f64.powi(-4) - 1.0), "C1 {m:?}");
    assert!(close(m[2], 0.8f64.powi(-4) - 1.0), "C2 {m:?}");
    assert!(close(m[0], 0.8f64.powi(-2) - 1.0), "b {m:?}");
}

#[test]
fn impossible_changes_are_none() {
    // r3 + 20 % = 6 mm: 2·r3 = 12 mm is not above the 12 mm pitch, still possible; the pitch
    // − 20 % (9.6 mm) is below 2·r3 = 10 mm: impossible.
    let s = Geometry::default().sensitivity(0.2).unwrap();
    let pitch = s.iter().find(|r| r.input == "pitch").unwrap();
    assert!(pitch.minus.is_none() && pitch.plus.is_some(), "{pitch:?}");
    assert_eq!(s.len(), Geometry::INPUTS.len());
}
