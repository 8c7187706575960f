//! Driving torques on joints ([`crate::multibody::drives`]): Q = τ(t) (∂φ/∂q)ᵀ about the
//! joint axis, tangent −τ ∂²φ/∂q² (analytic). Applied loads: their work is recorded.

use super::{Block, Context, ForceTerm, State};
use crate::multibody::system::MultibodySystem;

/// The joint drives.
#[derive(Debug)]
pub struct Drives;

impl ForceTerm for Drives {
    fn name(&self) -> &'static str {
        "drives"
    }

    fn does_work(&self) -> bool {
        true
    }

    fn coupled_groups(&self, system: &MultibodySystem, q: &[f64], v: &[f64]) -> Vec<Vec<usize>> {
        system.drives.iter().map(|d| d.coordinates(q, v)).collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        if cx.system.drives.is_empty() {
            return;
        }
        let mut forces = vec![0.0; s.q.len()];
        for d in &cx.system.drives {
            d.add_forces(s.q, s.v, s.loading, &mut forces);
        }
        for (c, f) in forces.iter().enumerate().filter(|(_, f)| **f != 0.0) {
            cx.add_force(c, *f, out);
        }
    }

    fn add_tangent(
        &self,
        cx: &Context,
        s: &State,
        blocks: &[Block],
        c_k: f64,
        _c_d: f64,
        values: &mut [f64],
    ) {
        for (d, block) in cx.system.drives.iter().zip(blocks) {
            let k = d.tangent(s.q, s.v, &block.coordinates, s.loading);
            let zero = vec![0.0; k.len()];
            block.add(&k, &zero, c_k, 0.0, values);
        }
    }
}
