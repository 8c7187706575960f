//! Radial damping of tires against their rims ([`crate::radial_damping`], thesis §5.4.2.2):
//! one block per tire element over its coordinates and the rim node's; the force is
//! dissipative (no recorded work).

use super::{Block, Context, ForceTerm, State};
use crate::multibody::system::MultibodySystem;

/// The element and rim coordinates of every damped element: (damper, element, coordinates).
fn groups(system: &MultibodySystem) -> impl Iterator<Item = (usize, usize, Vec<usize>)> + '_ {
    let elements = &system.structural.elements;
    system
        .radial_dampers
        .iter()
        .enumerate()
        .flat_map(move |(d, damper)| {
            damper.elements.iter().map(move |&e| {
                let coords = elements[e]
                    .coordinates
                    .iter()
                    .chain(&elements[damper.rim].coordinates)
                    .copied()
                    .collect();
                (d, e, coords)
            })
        })
}

fn element_damping(
    system: &MultibodySystem,
    d: usize,
    e: usize,
    s: &State,
    with_tangent: bool,
) -> crate::radial_damping::ElementDamping {
    let damper = &system.radial_dampers[d];
    let elements = &system.structural.elements;
    let pick = |c: &[usize], x: &[f64]| c.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    let coords = &elements[e].coordinates;
    let rim = &elements[damper.rim].coordinates;
    damper.element(
        &system.structural,
        e,
        &pick(coords, s.q),
        &pick(coords, s.v),
        &pick(rim, s.v),
        with_tangent,
    )
}

/// The radial dampers.
#[derive(Debug)]
pub struct RadialDampers;

impl ForceTerm for RadialDampers {
    fn name(&self) -> &'static str {
        "radial-dampers"
    }

    fn coupled_groups(&self, system: &MultibodySystem, _q: &[f64], _v: &[f64]) -> Vec<Vec<usize>> {
        groups(system).map(|(_, _, c)| c).collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        for (d, e, coords) in groups(cx.system) {
            let damping = element_damping(cx.system, d, e, s, false);
            for (&c, f) in coords.iter().zip(damping.force.iter()) {
                cx.add_force(c, *f, out);
            }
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
        for ((d, e, _), block) in groups(cx.system).zip(blocks) {
            let damping = element_damping(cx.system, d, e, s, true);
            block.add_matrices(&damping.stiffness, &damping.damping, c_k, c_d, values);
        }
    }
}
