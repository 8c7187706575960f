//! Linear viscous dampers on ANCF nodes: F = −c ṙ on the node's position vector r (an
//! absolute damper, to ground, as used to settle a structure onto its static shape). Its
//! tangent is K = 0, D = c I on the node's position coordinates.

use super::{Block, Context, ForceTerm, State};
use crate::multibody::system::MultibodySystem;

pub use crate::multibody::forces::NodalDamper;

/// The damper's node position coordinates.
fn coordinates(damper: &NodalDamper, system: &MultibodySystem) -> Vec<usize> {
    let s = &system.structural;
    let first = s.nodes[damper.node].first_coordinate;
    (first..first + s.dimension).collect()
}

/// The nodal dampers.
#[derive(Debug)]
pub struct NodalDampers;

impl ForceTerm for NodalDampers {
    fn name(&self) -> &'static str {
        "nodal-dampers"
    }

    fn coupled_groups(&self, system: &MultibodySystem, _q: &[f64], _v: &[f64]) -> Vec<Vec<usize>> {
        system
            .nodal_dampers
            .iter()
            .map(|d| coordinates(d, system))
            .collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        for damper in &cx.system.nodal_dampers {
            for c in coordinates(damper, cx.system) {
                cx.add_force(c, -damper.damping * s.v[c], out);
            }
        }
    }

    fn add_tangent(
        &self,
        cx: &Context,
        _s: &State,
        blocks: &[Block],
        c_k: f64,
        c_d: f64,
        values: &mut [f64],
    ) {
        for (damper, block) in cx.system.nodal_dampers.iter().zip(blocks) {
            let n = block.coordinates.len();
            let k = vec![0.0; n * n];
            let d: Vec<f64> = (0..n * n)
                .map(|i| if i / n == i % n { damper.damping } else { 0.0 })
                .collect();
            block.add(&k, &d, c_k, c_d, values);
        }
    }
}
