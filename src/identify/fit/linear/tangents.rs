//! The projected residual's Jacobian from the link integrator's forward sensitivities
//! ([`Model::force_series_tangents`](crate::effects::Model::force_series_tangents)): one simulation per test for every parameter it covers.
use super::{bounded_lls, key, put_weighted, Projector};
use crate::effects::{parameter_step, TangentRole};
use crate::identify::fit::prepare::simulate_tangents;
use nalgebra::{DMatrix, DVector};

impl Projector<'_> {
    /// Which of the nonlinear parameters `nl` (their positions in it) the link integrator's
    /// sensitivities cover ([`Model::tangent_roles`](crate::effects::Model::tangent_roles)), with their roles and difference steps at θ.
    pub(super) fn tangent_plan(&self, theta: &[f64], nl: &[usize]) -> (Vec<usize>, Vec<(TangentRole, f64)>) {
        let roles = self.model.tangent_roles();
        let specs = self.model.param_specs();
        nl.iter()
            .enumerate()
            .filter_map(|(k, &j)| roles[j].map(|r| (k, (r, parameter_step(theta[j], specs[j].1.upper - specs[j].1.lower)))))
            .unzip()
    }

    /// Test `ti`'s simulated force at `q` (linear entries 0) and its sensitivities to `roles`,
    /// unweighted, from the seeds where they are.
    pub(super) fn tangent_block(&self, ti: usize, q: &[f64], roles: &[(TangentRole, f64)]) -> (Vec<f64>, Vec<Vec<f64>>) {
        if let Some(b) = self.seeds.and_then(|sd| sd.tangents.get(&(self.tests[ti].index, key(q)))) {
            if b.1.len() == roles.len() {
                return b.clone();
            }
        }
        let (mut f, mut d) = (Vec::new(), Vec::new());
        simulate_tangents(self.model, q, self.tests[ti], roles, &mut f, &mut d);
        (f, d)
    }

    /// Columns ∂r/∂θ_j of the projected residual for the nonlinear parameters `nl` the link
    /// integrator's sensitivities cover (None for the others; None altogether when it covers
    /// none): −(I − P)·W·∂F/∂θ_j, P the projection on the weighted columns of the linear
    /// parameters that are free at θ (the derivative of the re-solved residual while the active
    /// bounds stay the same, as forward differences see it).
    pub(in crate::identify::fit) fn tangent_columns(&self, theta: &[f64], nl: &[usize]) -> Option<Vec<Option<Vec<f64>>>> {
        let (at, roles) = self.tangent_plan(theta, nl);
        if roles.is_empty() {
            return None;
        }
        let q = self.zero_linear(theta);
        let one = |ti: usize| self.tangent_block(ti, &q, &roles);
        #[cfg(not(target_arch = "wasm32"))]
        let blocks: Vec<(Vec<f64>, Vec<Vec<f64>>)> = {
            use rayon::prelude::*;
            (0..self.tests.len()).into_par_iter().map(one).collect()
        };
        #[cfg(target_arch = "wasm32")]
        let blocks: Vec<(Vec<f64>, Vec<Vec<f64>>)> = (0..self.tests.len()).map(one).collect();
        let total = self.y.len();
        let mut sens = DMatrix::<f64>::zeros(total, roles.len());
        let mut cols = DMatrix::<f64>::zeros(total, self.lin_idx.len());
        let mut rest = Vec::with_capacity(total);
        let mut row0 = 0;
        for (ti, (f, d)) in blocks.iter().enumerate() {
            let g = &self.tests[ti].fit;
            let n = g.len();
            rest.extend(f.iter().zip(&g.w).map(|(a, w)| a * w));
            for (k, col) in d.iter().enumerate() {
                put_weighted(&mut sens, (row0, k), col, &g.w);
            }
            for (ci, col) in self.link_columns(ti, &q).iter().enumerate() {
                put_weighted(&mut cols, (row0, ci), col, &g.w);
            }
            row0 += n;
        }
        if !self.lin_idx.is_empty() {
            let target = DVector::from_iterator(total, self.y.iter().zip(&rest).map(|(a, b)| a - b));
            let sol = bounded_lls(&cols, &target, &self.lower, &self.upper);
            let free: Vec<usize> = (0..sol.len()).filter(|&c| sol[c] != self.lower[c] && sol[c] != self.upper[c]).collect();
            if !free.is_empty() {
                // An orthonormal basis of the free columns (their left singular vectors).
                let a = DMatrix::from_fn(total, free.len(), |r, c| cols[(r, free[c])]);
                let svd = a.svd(true, false);
                let u = svd.u.expect("asked for");
                let smax = svd.singular_values.max();
                for (k, sv) in svd.singular_values.iter().enumerate() {
                    if *sv > 1e-12 * smax {
                        let uk = u.column(k).into_owned();
                        for mut c in sens.column_iter_mut() {
                            let dot = uk.dot(&c);
                            c.axpy(-dot, &uk, 1.0);
                        }
                    }
                }
            }
        }
        let mut out = vec![None; nl.len()];
        for (k, &pos) in at.iter().enumerate() {
            out[pos] = Some(sens.column(k).iter().map(|v| -v).collect());
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::Projector;
    use crate::bench::{self, BenchTest, Noise, Wave};
    use crate::effects::Model;
    use crate::identify::fit::{prepare, Prepared};
    use crate::identify::{Campaign, Measurement};
    use crate::inerter::Geometry;

    /// SYNTHETIC: sine tests simulated by the lab's bench through the model at `p`, 5 N noise.
    fn link_tests(model: &Model, p: &[f64]) -> Vec<Prepared> {
        let tests = [(2.0, 0.01), (6.0, 0.004)]
            .iter()
            .enumerate()
            .map(|(k, &(freq, amp))| {
                let test = BenchTest { wave: Wave::Sine, freq, amp, duration: 1.0, rate: 1000.0 };
                let r = bench::simulate(&test, model, p, &Noise { force: 5.0, displacement: 0.0, seed: 3 + k as u64 }).unwrap();
                Measurement::from_arrays(&format!("sine-{freq}hz.csv"), r.t, r.x, r.force).unwrap()
            })
            .collect();
        prepare(&Campaign { tests, ..Default::default() })
    }

    /// The link integrator's sensitivities, projected, against central differences of the
    /// projected residual, for every device and link parameter: backlash (gap, Hertz contact,
    /// Hunt–Crossley damping) and a series link with a Maxwell arm, the offset re-solved.
    /// (Dropping the Maxwell arm's ∂relax/∂τ term makes τ_m's column 2 % off: caught.)
    #[test]
    fn tangent_columns_match_differences_of_the_projected_residual() {
        let derived = Geometry::default().derive().unwrap();
        for (ids, set) in [
            ("paper,backlash", vec![("delta", 2e-4), ("k_bl", 2e8), ("zeta_bl", 0.15), ("n_bl", 1.3), ("alpha_bl", 2.0)]),
            ("paper,series_stiffness", vec![("ks", 3e7), ("cs", 2e3), ("km", 1e7), ("tau_m", 0.02)]),
            // A massless device behind the gap (b at its bound 0, as fits of tests/data/brfd-ds3
            // reach): b's column is the one-sided derivative b → 0⁺.
            ("paper,backlash", vec![("b", 0.0), ("delta", 2e-4), ("k_bl", 2e8), ("zeta_bl", 0.15)]),
        ] {
            let model = Model::parse(ids).unwrap();
            let mut p = model.prior(&derived);
            for (name, v) in &set {
                model.set_param(&mut p, name, *v).unwrap();
            }
            let tests = link_tests(&model, &p);
            let refs: Vec<&Prepared> = tests.iter().collect();
            let proj = Projector::new(&model, &refs);
            // Away from the truth, so that the residual is not noise alone.
            let mut theta = p.clone();
            for (j, v) in theta.iter_mut().enumerate() {
                if !proj.lin[j] && *v != 0.0 {
                    *v *= 1.05;
                }
            }
            let nl: Vec<usize> = (0..theta.len()).filter(|&j| !proj.lin[j]).collect();
            let cols = proj.tangent_columns(&theta, &nl).expect("a link model has tangents");
            let names = model.param_names();
            let specs = model.param_specs();
            let mut covered = 0;
            for (k, &j) in nl.iter().enumerate() {
                let Some(col) = &cols[k] else { continue };
                covered += 1;
                // Central differences at three steps, the best kept: small steps meet the
                // integrator's Newton tolerance (1e-10 relative), large ones the curvature and
                // the integrator's choice of scheme (from the link's resonance).
                let scale = theta[j].abs().max(1e-2 * (specs[j].1.upper - specs[j].1.lower).clamp(1e-6, 1.0));
                let at = |d: f64| {
                    let mut t2 = theta.clone();
                    t2[j] += d;
                    proj.project(&t2).1
                };
                // At a lower bound, forward differences (the law is clamped below it).
                let at_bound = theta[j] == specs[j].1.lower;
                let (mut err, mut norm) = (f64::INFINITY, 0.0);
                for rel in [1e-3, 1e-4, 1e-5] {
                    let h = rel * scale;
                    let (rp, rm, span) = if at_bound { (at(h), at(0.0), h) } else { (at(h), at(-h), 2.0 * h) };
                    let fd: Vec<f64> = rp.iter().zip(&rm).map(|(a, b)| (a - b) / span).collect();
                    norm = fd.iter().map(|v| v * v).sum::<f64>().sqrt();
                    err = err.min(col.iter().zip(&fd).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt());
                }
                println!("{ids} {}: |J| {norm:.4e}, |tangent − difference| {err:.3e}", names[j]);
                assert!(norm > 0.0 && err <= 2e-3 * norm, "{ids} {}: |J| {norm:e}, error {err:e}", names[j]);
            }
            assert_eq!(covered, nl.len(), "{ids}: every nonlinear parameter is a device or link parameter");
        }
    }
}
