//! The Newton matrix of a system, shared by statics and dynamics:
//!   H = [[c_M M + c_K K + c_D D + c_K ∂(M a)/∂q + c_K ∂(Φ_qᵀλ)/∂q, Φ_qᵀ], [Φ_q, 0]]
//! with K and D the force terms' tangents ([`crate::terms`]), ∂(M(q) a)/∂q the change of the
//! configuration-dependent body inertia (Euler parameters, FFR), and ∂(Φ_qᵀλ)/∂q the
//! multiplier Hessian. Analytic: the rigid-body inertia ([`super::rigid`]), the reference-node
//! rigidity rows r_a·r_b − δ_ab (λ I on the gradient pairs), the Euler-parameter
//! normalizations (2λ I) and the joints' rows on body coordinates
//! ([`super::joints::Joint::rows_with_hessians`]; their second derivatives in ANCF node
//! coordinates, which couple a node frame to a body only through dot products, are left out
//! of the Newton matrix) and the FFR inertia (`ffr_tangent`). Statics is c_M = c_D = 0,
//! c_K = 1 and a = 0.

use super::body::BodyKind;
use super::pattern::{RigidTangent, SystemPattern};
use super::system::MultibodySystem;
use crate::terms::{self, Context, State};
use nalgebra::Vector4;

/// Coefficients of the Newton matrix.
#[derive(Debug, Clone, Copy)]
pub struct Coefficients {
    pub c_m: f64,
    pub c_k: f64,
    pub c_d: f64,
}

/// The Newton matrix values in pattern order at `s`, with multipliers `lambda`, body
/// accelerations `a` (on the coordinate unknowns), the structural mass values (None in
/// statics), the element-block stiffness of the residual pass and the constraint rows at s.
pub fn newton_values(
    cx: &Context,
    s: &State,
    t: f64,
    lambda: &[f64],
    a: &[f64],
    structural_mass: Option<&[f64]>,
    stiffness: &[f64],
    rows: &[super::joints::Row],
    c: Coefficients,
    recycled: Vec<f64>,
) -> Vec<f64> {
    let (system, pat) = (cx.system, cx.pattern);
    let body = body_tangent(system, pat, s.q, s.v, a, lambda, t, c.c_k);
    // A copy of the element-block stiffness only when the rigidity Hessian adds to it.
    let k_total: std::borrow::Cow<'_, [f64]> = if system.structural.rigidity.is_empty() {
        std::borrow::Cow::Borrowed(stiffness)
    } else {
        let mut k = stiffness.to_vec();
        add_rigidity_hessian(system, pat, lambda, &mut k);
        std::borrow::Cow::Owned(k)
    };
    let zeros;
    let mass = match structural_mass {
        Some(m) => m,
        None => {
            zeros = vec![0.0; k_total.len()];
            &zeros
        }
    };
    let mut values = pat.values_into(
        recycled,
        system,
        s.q,
        mass,
        Some(&k_total),
        rows,
        Some(&body),
        c.c_m,
        c.c_k,
        1.0,
    );
    terms::add_tangents(cx, s, c.c_k, c.c_d, &mut values);
    values
}

/// First multiplier row of each joint ([`MultibodySystem::constraint_rows`] order).
fn joint_row_offsets(system: &MultibodySystem) -> Vec<usize> {
    let mut at = 0;
    system
        .joints
        .iter()
        .map(|j| {
            at += j.kind.equations();
            at - j.kind.equations()
        })
        .collect()
}

/// Body blocks c_q ∂(M a)/∂q + c_q ∂(Φ_qᵀλ)/∂q on each body and each jointed body pair.
fn body_tangent(
    system: &MultibodySystem,
    pat: &SystemPattern,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    lambda: &[f64],
    t: f64,
    c_q: f64,
) -> RigidTangent {
    let blocks = &pat.blocks;
    let mut out = RigidTangent {
        diagonal: blocks.iter().map(|&(_, n)| vec![0.0; n * n]).collect(),
        coupling: pat
            .couplings
            .iter()
            .map(|&(a, b)| vec![0.0; blocks[a].1 * blocks[b].1])
            .collect(),
    };
    if system.bodies.is_empty() {
        return out;
    }
    let ns = system.structural_count();
    let nf = pat.asm.free_count();
    let offsets = joint_row_offsets(system);
    let normalization_row = offsets.last().map_or(0, |&o| {
        o + system.joints.last().map_or(0, |j| j.kind.equations())
    });
    // Body of a system coordinate (None for ANCF coordinates).
    let body_of = |c: usize| {
        (c >= ns).then(|| {
            let u = nf + c - ns;
            blocks
                .iter()
                .position(|&(f, n)| (f..f + n).contains(&u))
                .expect("a body coordinate")
        })
    };
    let add = |out: &mut RigidTangent, (ci, cj): (usize, usize), x: f64| {
        let (Some(bi), Some(bj)) = (body_of(ci), body_of(cj)) else {
            return;
        };
        let (row, col) = (ci - system.body_first(bi), cj - system.body_first(bj));
        let width = blocks[bj].1;
        if bi == bj {
            out.diagonal[bi][width * row + col] += x;
        } else if let Some(k) = pat.couplings.iter().position(|&p| p == (bi, bj)) {
            out.coupling[k][width * row + col] += x;
        }
    };
    // Σ_r λ_r ∂²Φ_r/∂q² of the joints (analytic, [`super::joints::Joint::rows_with_hessians`]).
    for (joint, &offset) in system.joints.iter().zip(&offsets) {
        if joint.i.body().is_none() && joint.j.body().is_none() {
            continue;
        }
        for (r, row) in joint.rows_with_hessians(q, v, t).iter().enumerate() {
            let l = c_q * lambda[offset + r];
            if l == 0.0 {
                continue;
            }
            for &(ci, cj, h) in &row.hessian {
                add(&mut out, (ci, cj), l * h);
            }
        }
    }
    for (b, body) in system.bodies.iter().enumerate() {
        let first = system.body_first(b);
        let (unknown, size) = blocks[b];
        let accel = &a[unknown..unknown + size];
        let block = &mut out.diagonal[b];
        match &body.kind {
            BodyKind::Rigid(rigid) => {
                let th = Vector4::from_column_slice(&q[first + 3..first + 7]);
                let k = rigid.inertia_tangent(&th, &Vector4::from_column_slice(&accel[3..7]));
                for i in 0..4 {
                    for j in 0..4 {
                        block[size * (3 + i) + 3 + j] += c_q * k[(i, j)];
                    }
                }
            }
            BodyKind::Ffr(flex) => {
                let k = flex.inertia_tangent(&q[first..first + size], accel);
                for i in 0..size {
                    for j in 0..size {
                        block[size * i + j] += c_q * k[(i, j)];
                    }
                }
            }
        }
        // The normalization θᵀθ − 1: ∂²/∂θ² = 2 I.
        let l = lambda[normalization_row + b];
        for k in 3..7 {
            block[size * k + k] += c_q * 2.0 * l;
        }
    }
    out
}

/// Adds λ ∂²Φ/∂p² of the reference-node rigidity rows r_a·r_b − δ_ab (λ I on the (a, b)
/// and (b, a) gradient blocks, 2λ I when a = b) to the structural tangent values.
pub(crate) fn add_rigidity_hessian(
    system: &MultibodySystem,
    pat: &SystemPattern,
    lambda: &[f64],
    k: &mut [f64],
) {
    let s = &system.structural;
    if s.rigidity.is_empty() {
        return;
    }
    let mut row = system
        .joints
        .iter()
        .map(|j| j.kind.equations())
        .sum::<usize>()
        + system.bodies.len();
    for rig in &s.rigidity {
        let first = s.nodes[rig.node].first_coordinate;
        let Some(e) = s
            .elements
            .iter()
            .position(|r| r.coordinates.first() == Some(&first))
        else {
            row += rig.pairs.len();
            continue;
        };
        let n = s.elements[e].coordinates.len();
        let mut local = vec![0.0; n * n];
        for &(a, b) in &rig.pairs {
            let l = lambda[row];
            row += 1;
            for c in 0..3 {
                let (ia, ib) = (3 * a + c, 3 * b + c);
                if a == b {
                    local[ia * n + ia] += 2.0 * l;
                } else {
                    local[ia * n + ib] += l;
                    local[ib * n + ia] += l;
                }
            }
        }
        pat.asm.add_element_block(e, &local, k);
    }
}
