//! Applied forces on rigid and FFR bodies: gravity, body loads (a force at the centre of mass
//! and a torque, world frame, [F; 2Ḡᵀ Aᵀ M]), the quadratic-velocity force of the Euler-
//! parameter inertia, and for FFR bodies the elastic and modal damping forces
//! −K_ff q_f − D_ff q̇_f (eq. 46, [`crate::multibody::ffr`]). Their tangents are analytic
//! ([`crate::multibody::rigid`], `multibody::ffr_tangent`).

use super::{Block, Context, ForceTerm, State};
use crate::multibody::system::MultibodySystem;

/// The forces every body carries.
#[derive(Debug)]
pub struct BodyForces;

impl ForceTerm for BodyForces {
    fn name(&self) -> &'static str {
        "body-forces"
    }

    fn coupled_groups(&self, system: &MultibodySystem, _q: &[f64], _v: &[f64]) -> Vec<Vec<usize>> {
        (0..system.bodies.len())
            .map(|b| {
                let first = system.body_first(b);
                (first..first + system.bodies[b].coordinate_count()).collect()
            })
            .collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        for (b, &(first, n)) in cx.pattern.blocks.iter().enumerate() {
            let f = cx.system.body_force(b, s.q, s.v, s.loading);
            for (o, x) in out[first..first + n].iter_mut().zip(f) {
                *o += x;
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
        for (b, block) in blocks.iter().enumerate() {
            let (k, d) = cx.system.body_force_tangent(b, s.q, s.v, s.loading);
            block.add(&k, &d, c_k, c_d, values);
        }
    }
}
