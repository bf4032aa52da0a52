//! Stable sorts by an `f64` key, every one through a single copy of the standard library's
//! sort: `slice::sort_by` is generic over its comparator, so each call site with its own
//! closure compiled its own 8.5 kB copy of driftsort (12 copies, 103 kB of the page's wasm).
//! Here one comparator, on indices into a key array, serves all; the order is exactly
//! `sort_by(|a, b| key(a).total_cmp(&key(b)))`'s, ties in their original order.

/// Indices of `keys` in ascending total order ([`f64::total_cmp`]), ties in index order.
pub fn stable_order(keys: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..keys.len()).collect();
    idx.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
    idx
}

/// Puts `v[order[k]]` at position k, for every k (`order` a permutation), by swaps along its
/// cycles.
fn apply_order<T>(v: &mut [T], order: &[usize]) {
    let mut done = vec![false; v.len()];
    for start in 0..v.len() {
        let mut k = start;
        while !done[k] {
            done[k] = true;
            let next = order[k];
            if next == start {
                break;
            }
            v.swap(k, next);
            k = next;
        }
    }
}

/// Sorts `v` stably, ascending by `key` in total order.
pub fn sort_by_f64<T>(v: &mut [T], key: impl Fn(&T) -> f64) {
    let keys: Vec<f64> = v.iter().map(key).collect();
    apply_order(v, &stable_order(&keys));
}

/// Sorts `v` stably, descending by `key` in total order (as `sort_by(|a, b| key(b).total_cmp(&key(a)))`:
/// negation reverses the total order exactly).
pub fn sort_by_f64_desc<T>(v: &mut [T], key: impl Fn(&T) -> f64) {
    sort_by_f64(v, |t| -key(t))
}

/// Sorts numbers ascending in total order.
pub fn sort_floats(v: &mut [f64]) {
    let order = stable_order(v);
    apply_order(v, &order);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records with many tied keys, signed zeros, infinities and NaNs of both signs; the tag
    /// tells tied records apart.
    fn records() -> Vec<(f64, usize)> {
        let pool = [1.0, -1.0, 0.0, -0.0, 2.5, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN, 1.0, 1e-300];
        let mut s: u64 = 7;
        (0..200)
            .map(|i| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (pool[(s >> 33) as usize % pool.len()], i)
            })
            .collect()
    }

    fn bits(v: &[(f64, usize)]) -> Vec<(u64, usize)> {
        v.iter().map(|(k, i)| (k.to_bits(), *i)).collect()
    }

    #[test]
    fn the_orders_are_the_standard_stable_sorts() {
        for n in [0, 1, 2, 3, 17, 200] {
            let r: Vec<(f64, usize)> = records().into_iter().take(n).collect();
            let (mut a, mut b) = (r.clone(), r.clone());
            a.sort_by(|x, y| x.0.total_cmp(&y.0));
            sort_by_f64(&mut b, |x| x.0);
            assert_eq!(bits(&a), bits(&b), "ascending, n = {n}");
            let (mut a, mut b) = (r.clone(), r.clone());
            a.sort_by(|x, y| y.0.total_cmp(&x.0));
            sort_by_f64_desc(&mut b, |x| x.0);
            assert_eq!(bits(&a), bits(&b), "descending, n = {n}");
            let mut f: Vec<f64> = r.iter().map(|x| x.0).collect();
            let mut g = f.clone();
            f.sort_by(f64::total_cmp);
            sort_floats(&mut g);
            assert_eq!(f.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), g.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        }
    }
}
