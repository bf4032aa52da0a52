//! What the per-test effects (`offset_per_test`, `gain_per_test`, [`super::Effect::per_test`])
//! share: the names of their copies per test, and the words their evidence uses.

/// `NAMEK`, test K's copy of a per-test parameter (`f_off_t` → `f_off_t2`), interned
/// (parameter names are `'static`; one string per name and test, however often models are built).
pub fn name(base: &'static str, k: usize) -> &'static str {
    use std::sync::Mutex;
    static NAMES: Mutex<Vec<(&'static str, usize, &'static str)>> = Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&(_, _, n)) = names.iter().find(|(b, kk, _)| *b == base && *kk == k) {
        return n;
    }
    let n: &'static str = Box::leak(format!("{base}{k}").into_boxed_str());
    names.push((base, k, n));
    n
}

/// The largest magnitude of one value per test after the first (0 for none): how far the
/// tests' zeros or gains stray from the first test's.
pub fn largest(p: &[f64]) -> f64 {
    p.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
