//! The Newton matrix of a system, shared by statics and dynamics:
//!   H = [[c_M M + c_K K + c_D D + c_K ∂(M a)/∂q + c_K ∂(Φ_qᵀλ)/∂q, Φ_qᵀ], [Φ_q, 0]]
//! with K and D the force terms' tangents ([`crate::terms`]), ∂(M(q) a)/∂q the change of the
//! configuration-dependent body inertia (Euler parameters, FFR), and ∂(Φ_qᵀλ)/∂q the
//! multiplier Hessian: analytic for the reference-node rigidity rows r_a·r_b − δ_ab (λ I on the
//! gradient pairs) and the Euler-parameter normalizations (2λ I), by central differences over
//! one body's coordinates of the rows of the joints on that body otherwise. Statics is
//! c_M = c_D = 0, c_K = 1 and a = 0.

use super::pattern::{RigidTangent, SystemPattern};
use super::system::MultibodySystem;
use crate::terms::{self, Context, State};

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
) -> Vec<f64> {
    let (system, pat) = (cx.system, cx.pattern);
    let body = body_tangent(system, pat, s.q, s.v, a, lambda, t, c.c_k);
    let mut k_total = stiffness.to_vec();
    add_rigidity_hessian(system, pat, lambda, &mut k_total);
    let zeros;
    let mass = match structural_mass {
        Some(m) => m,
        None => {
            zeros = vec![0.0; k_total.len()];
            &zeros
        }
    };
    let mut values = pat.values(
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
    let mut qq = q.to_vec();
    for b in 0..system.bodies.len() {
        let first = system.body_first(b);
        let (unknown, size) = blocks[b];
        let on_body: Vec<usize> = (0..system.joints.len())
            .filter(|&j| {
                system.joints[j].i.body() == Some(b) || system.joints[j].j.body() == Some(b)
            })
            .collect();
        let accel = &a[unknown..unknown + size];
        // Σ_r λ_r ∂Φ_r/∂q on body coordinates, from the joints on body b, at qq.
        let multiplier_force = |qq: &[f64]| -> Vec<(usize, f64)> {
            let mut acc: Vec<(usize, f64)> = Vec::new();
            for &j in &on_body {
                for (r, row) in system.joints[j].rows(qq, v, t).iter().enumerate() {
                    let l = lambda[offsets[j] + r];
                    for &(c, x) in &row.jacobian {
                        if c < ns {
                            continue;
                        }
                        match acc.iter_mut().find(|(k, _)| *k == c) {
                            Some((_, y)) => *y += l * x,
                            None => acc.push((c, l * x)),
                        }
                    }
                }
            }
            acc
        };
        let inertia = |qq: &[f64]| -> Vec<f64> {
            let m = system.bodies[b].mass_block(&qq[first..first + size]);
            (0..size)
                .map(|i| (0..size).map(|j| m[size * i + j] * accel[j]).sum())
                .collect()
        };
        for k in 0..size {
            let c = first + k;
            let h = 1e-7 * (1.0 + q[c].abs());
            qq[c] = q[c] + h;
            let (mp, lp) = (inertia(&qq), multiplier_force(&qq));
            qq[c] = q[c] - h;
            let (mm, lm) = (inertia(&qq), multiplier_force(&qq));
            qq[c] = q[c];
            for i in 0..size {
                out.diagonal[b][size * i + k] += c_q * (mp[i] - mm[i]) / (2.0 * h);
            }
            for (&(cp, xp), &(cm, xm)) in lp.iter().zip(&lm) {
                debug_assert_eq!(cp, cm);
                let d = c_q * (xp - xm) / (2.0 * h);
                let Some(bi) = body_of(cp) else { continue };
                let row = cp - system.body_first(bi);
                if bi == b {
                    out.diagonal[b][size * row + k] += d;
                } else if let Some(ci) = pat.couplings.iter().position(|&p| p == (bi, b)) {
                    out.coupling[ci][size * row + k] += d;
                }
            }
        }
        // The normalization θᵀθ − 1: ∂²/∂θ² = 2 I.
        let l = lambda[normalization_row + b];
        for k in 3..7 {
            out.diagonal[b][size * k + k] += c_q * 2.0 * l;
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
