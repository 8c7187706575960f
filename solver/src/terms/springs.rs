//! Spring–dampers between joint endpoints ([`crate::multibody::forces`]): linear (tension
//! k(ℓ − ℓ₀) + c ℓ̇ along the line of its ends) and torsional (moment −k(φ − φ₀) − c φ̇). Each
//! element couples the unknowns its ends depend on, so bodies and nodes joined only by a
//! spring are coupled in the Newton matrix; its tangent is the element's own
//! ([`crate::multibody::forces::ForceElement::tangent`], analytic).

use super::{Block, Context, ForceTerm, State};
use crate::multibody::system::MultibodySystem;

/// The spring–dampers.
#[derive(Debug)]
pub struct Springs;

impl ForceTerm for Springs {
    fn name(&self) -> &'static str {
        "springs"
    }

    fn coupled_groups(&self, system: &MultibodySystem, q: &[f64], v: &[f64]) -> Vec<Vec<usize>> {
        system
            .force_elements
            .iter()
            .map(|f| f.coordinates(q, v).to_vec())
            .collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        if cx.system.force_elements.is_empty() {
            return;
        }
        for (c, f) in cx.system.element_forces(s.q, s.v).iter().enumerate() {
            cx.add_force(c, *f, out);
        }
    }

    fn add_tangent(
        &self,
        cx: &Context,
        s: &State,
        blocks: &[Block],
        c_k: f64,
        c_d: f64,
        values: &mut [f64],
    ) {
        for (f, block) in cx.system.force_elements.iter().zip(blocks) {
            let (k, d) = f.tangent(s.q, s.v, &block.coordinates);
            block.add(&k, &d, c_k, c_d, values);
        }
    }
}
