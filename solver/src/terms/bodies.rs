//! Applied forces on rigid and FFR bodies: gravity, body loads (a force at the centre of mass
//! and a torque, world frame, [F; 2Ḡᵀ Aᵀ M]), the quadratic-velocity force of the Euler-
//! parameter inertia, and for FFR bodies the elastic and modal damping forces
//! −K_ff q_f − D_ff q̇_f (eq. 46, [`crate::multibody::ffr`]). Their tangent is taken by
//! central differences of one body's own force over its own coordinates and rates (7, plus
//! the modal ones): the quadratic-velocity and FFR terms have no closed form here yet.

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
            let n = block.coordinates.len();
            let first = block.coordinates[0];
            let force = |q: &[f64], v: &[f64]| cx.system.body_force(b, q, v, s.loading);
            let (mut k, mut d) = (vec![0.0; n * n], vec![0.0; n * n]);
            // One copy of q and q̇, perturbed in place.
            let (mut qq, mut vv) = (s.q.to_vec(), s.v.to_vec());
            for col in 0..n {
                let c = first + col;
                let h = 1e-7 * (1.0 + s.q[c].abs());
                qq[c] = s.q[c] + h;
                let fqp = force(&qq, s.v);
                qq[c] = s.q[c] - h;
                let fqm = force(&qq, s.v);
                qq[c] = s.q[c];
                let hv = 1e-7 * (1.0 + s.v[c].abs());
                vv[c] = s.v[c] + hv;
                let fvp = force(s.q, &vv);
                vv[c] = s.v[c] - hv;
                let fvm = force(s.q, &vv);
                vv[c] = s.v[c];
                for row in 0..n {
                    k[row * n + col] = -(fqp[row] - fqm[row]) / (2.0 * h);
                    d[row * n + col] = -(fvp[row] - fvm[row]) / (2.0 * hv);
                }
            }
            block.add(&k, &d, c_k, c_d, values);
        }
    }
}
