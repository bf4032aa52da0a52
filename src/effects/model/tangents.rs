//! What the link integrator's forward sensitivities cover of a model, and the force series
//! with them ([`super::Model::force_series`] differentiated).
use super::super::link::TangentRole;
use super::super::{Law, TestInfo};
use super::Model;

impl Model {
    /// Per flat parameter, its role in the link integrator's forward sensitivities
    /// ([`TangentRole`]): a parameter of a stateless device law or of the link, read by no
    /// other law. None for the others, and for every parameter of a model without a link.
    pub fn tangent_roles(&self) -> Vec<Option<TangentRole>> {
        let mut roles = vec![None; self.slots.last().map_or(0, |sl| sl.off + sl.len)];
        if self.connection().is_none() {
            return roles;
        }
        let read: Vec<usize> = self.slots.iter().flat_map(|sl| sl.deps[..sl.nd].to_vec()).collect();
        let mut term = 0;
        for sl in &self.slots {
            let role = |local: usize| match sl.law {
                Law::Device(d) if !d.has_state() => Some(TangentRole::Device { term, local }),
                Law::Link(_) => Some(TangentRole::Link { local }),
                Law::Device(_) | Law::Lag(_) | Law::Additive(_) => None,
            };
            for k in 0..sl.len {
                if !read.contains(&(sl.off + k)) {
                    roles[sl.off + k] = role(k);
                }
            }
            if let Law::Device(_) = sl.law {
                term += 1;
            }
        }
        roles
    }

    /// [`Model::force_series`] of a model with a link, and in `sens` the force's derivative
    /// along the test with respect to each parameter `roles` lists (role and difference step,
    /// [`Model::tangent_roles`]), by forward sensitivities through the link integrator; the
    /// lag and gain of the force channel are applied to them as to the force.
    #[allow(clippy::too_many_arguments)]
    pub fn force_series_tangents(
        &self,
        params: &[f64],
        roles: &[(TangentRole, f64)],
        test: &TestInfo,
        txva: [&[f64]; 4],
        out: &mut [f64],
        sens: &mut [Vec<f64>],
    ) {
        self.force_series_with(params, test, txva, out, Some((roles, sens)));
    }
}
