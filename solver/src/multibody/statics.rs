//! Static equilibrium of a multibody system (rigid, FFR and ANCF bodies, joints, springs):
//!   Q(q) − F(q) + Φ_qᵀλ = 0,   Φ(q) = 0,
//! with the Euler-parameter normalization among the constraints, by Newton–Raphson on
//! [q; λ] with load stepping. The Newton matrix is the one of the implicit integrator
//! ([`super::integrator`]) without inertia, [[K, Φ_qᵀ], [Φ_q, 0]]: K holds the ANCF
//! tangent, the bodies' own (FFR stiffness, gravity on the turning first moment, the
//! multiplier Hessian λ ∂²Φ/∂q², by central differences) and the spring–dampers'. Loads are
//! at their full magnitude times the load factor (time histories are for dynamics); motors
//! hold their angle at t = 0. A step converges when the residual, relative to the largest of
//! |F|, |Q| and |Φ_qᵀλ| (or 1e-6 N per kg of the system when all are smaller), is below the
//! tolerance and |Φ| is below 1e-10, or when Newton's position increment is below the
//! coordinates' resolution while the residual no longer falls. A singular Newton matrix
//! means a free rigid motion or an unrestrained mechanism and is reported as such.

use super::integrator::{add_rigidity_hessian, applied_minus_internal, rigid_tangent};
use super::system::{Loading, MultibodySystem, SystemPattern};
use crate::assembly::equilibrate;
use crate::statics::{StaticSettings, StepRecord};
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::{Conj, MatMut};

/// Largest constraint violation |Φ| accepted at convergence.
const CONSTRAINT_TOLERANCE: f64 = 1e-10;

/// Position increments below which Newton cannot move the coordinates any more (m).
const ROUND_OFF_INCREMENT: f64 = 1e-14;

/// A converged static equilibrium.
#[derive(Debug, Clone)]
pub struct SystemStaticSolution {
    /// System coordinates q at load factor 1.
    pub q: Vec<f64>,
    /// Constraint multipliers λ, in [`MultibodySystem::constraint_rows`] order.
    pub lambda: Vec<f64>,
    pub steps: Vec<StepRecord>,
    /// Newton iterations over all steps (including failed attempts).
    pub iterations: usize,
}

/// Why a multibody static solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SystemStaticError {
    #[error("model `{model}` has nothing to solve")]
    NothingToSolve { model: String },
    #[error("model `{model}`: {bodies}: no chain of joints, springs or clamps reaches the ground, so statics cannot place them (ground contact is not modelled)")]
    Floating { model: String, bodies: String },
    #[error("model `{model}`: the Newton matrix is singular at load factor {load_factor:.6}: a free rigid-body motion, or a mechanism with no stiffness against its load where it starts (a pendulum released sideways): add joints, springs or clamps, or start it near its rest position")]
    Singular { model: String, load_factor: f64 },
    #[error("model `{model}`: no convergence at load factor {load_factor:.6} (increment {increment:.3e}), iteration {iteration}: residual {residual:.3e}; residual history {history:?}")]
    NoConvergence {
        model: String,
        load_factor: f64,
        increment: f64,
        iteration: usize,
        residual: f64,
        history: Vec<f64>,
    },
}

/// The bodies (and "the ANCF meshes", as one part) that no chain of joints and springs ties
/// to the ground or to a clamped ANCF coordinate, if any.
fn floating_bodies(system: &MultibodySystem) -> Option<String> {
    // Union–find over the bodies, the ANCF structure (one part) and the ground.
    let nb = system.bodies.len();
    let (structure, ground) = (nb, nb + 1);
    let mut parent: Vec<usize> = (0..nb + 2).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let part = |e: &super::joints::Endpoint| match e {
        super::joints::Endpoint::Ground { .. } => ground,
        super::joints::Endpoint::Node { .. } => structure,
        other => other.body().expect("body endpoint"),
    };
    let mut links: Vec<(usize, usize)> = system
        .joints
        .iter()
        .map(|j| (part(&j.i), part(&j.j)))
        .chain(
            system
                .force_elements
                .iter()
                .map(|f| (part(&f.i), part(&f.j))),
        )
        .collect();
    if system.structural.fixed.iter().any(|&f| f) {
        links.push((structure, ground));
    }
    for (a, b) in links {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        parent[ra] = rb;
    }
    let grounded = find(&mut parent, ground);
    let mut loose: Vec<String> = (0..nb)
        .filter(|&b| find(&mut parent, b) != grounded)
        .map(|b| format!("body `{}`", system.bodies[b].name))
        .collect();
    if !system.structural.elements.is_empty() && find(&mut parent, structure) != grounded {
        loose.push("the ANCF meshes".to_string());
    }
    (!loose.is_empty()).then(|| loose.join(", "))
}

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The outcome of one load step's Newton iterations.
enum Attempt {
    Converged {
        iterations: usize,
        residual: f64,
    },
    Failed {
        iterations: usize,
        history: Vec<f64>,
    },
    Singular,
}

/// Solves the static equilibrium of `system` from its initial configuration.
pub fn solve_static_system(
    system: &MultibodySystem,
    settings: &StaticSettings,
) -> Result<SystemStaticSolution, SystemStaticError> {
    let model = system.structural.name.clone();
    if let Some(bodies) = floating_bodies(system) {
        return Err(SystemStaticError::Floating { model, bodies });
    }
    let pat = SystemPattern::new(system);
    if pat.n_q == 0 {
        return Err(SystemStaticError::NothingToSolve { model });
    }
    let symbolic =
        SymbolicLu::try_new(pat.symbolic().as_ref()).expect("symbolic LU of a valid pattern");
    let (mut q, _) = system.initial_state();
    let v = vec![0.0; q.len()];
    let mut lambda = vec![0.0; pat.n_c];
    let floor = (1e-6 * system.total_mass()).max(f64::MIN_POSITIVE);
    let mut steps = Vec::new();
    let mut iterations = 0;
    let mut factor = 0.0;
    let mut increment = 1.0 / settings.load_steps.max(1) as f64;
    while factor < 1.0 - 1e-12 {
        let target = (factor + increment).min(1.0);
        let (q_start, lambda_start) = (q.clone(), lambda.clone());
        let attempt = newton(
            system,
            &pat,
            &symbolic,
            settings,
            Loading::Static(target),
            floor,
            &mut q,
            &v,
            &mut lambda,
        );
        match attempt {
            Attempt::Converged {
                iterations: its,
                residual,
            } => {
                iterations += its;
                factor = target;
                steps.push(StepRecord {
                    load_factor: target,
                    iterations: its,
                    residual,
                });
            }
            Attempt::Singular => {
                return Err(SystemStaticError::Singular {
                    model,
                    load_factor: target,
                })
            }
            Attempt::Failed {
                iterations: its,
                history,
            } => {
                iterations += its;
                q = q_start;
                lambda = lambda_start;
                if 0.5 * increment < settings.min_increment {
                    return Err(SystemStaticError::NoConvergence {
                        model,
                        load_factor: target,
                        increment,
                        iteration: its,
                        residual: history.last().copied().unwrap_or(f64::NAN),
                        history,
                    });
                }
                increment *= 0.5;
            }
        }
    }
    Ok(SystemStaticSolution {
        q,
        lambda,
        steps,
        iterations,
    })
}

/// The force (world, N) each joint exerts at equilibrium on its child end (on its parent
/// end when the child is the ground), from the multipliers: −Σ_r λ_r ∂Φ_r/∂r with r the
/// end's position coordinates (a body's or FFR body's R, a node's r): the joint's share of
/// the support of that end.
pub fn joint_reactions(system: &MultibodySystem, q: &[f64], lambda: &[f64]) -> Vec<[f64; 3]> {
    let v = vec![0.0; q.len()];
    let position_of = |e: &super::joints::Endpoint| match e {
        super::joints::Endpoint::Ground { .. } => None,
        super::joints::Endpoint::Body { first, .. }
        | super::joints::Endpoint::FlexibleNode { first, .. }
        | super::joints::Endpoint::Node { first, .. } => Some(*first),
    };
    let mut offset = 0;
    system
        .joints
        .iter()
        .map(|j| {
            let rows = j.rows(q, &v, 0.0);
            let first = position_of(&j.j).or(position_of(&j.i));
            let mut force = [0.0; 3];
            if let Some(first) = first {
                for (row, l) in rows.iter().zip(&lambda[offset..]) {
                    for &(c, x) in &row.jacobian {
                        if (first..first + 3).contains(&c) {
                            force[c - first] -= l * x;
                        }
                    }
                }
            }
            offset += rows.len();
            force
        })
        .collect()
}

/// Full Newton at one load factor from (q, λ); updates them in place.
#[allow(clippy::too_many_arguments)]
fn newton(
    system: &MultibodySystem,
    pat: &SystemPattern,
    symbolic: &SymbolicLu<usize>,
    settings: &StaticSettings,
    loading: Loading,
    floor: f64,
    q: &mut [f64],
    v: &[f64],
    lambda: &mut [f64],
) -> Attempt {
    let n_q = pat.n_q;
    let zeros = vec![0.0; n_q];
    let mut k_values = Vec::new();
    let mut history: Vec<f64> = Vec::new();
    let mut last_inc = f64::INFINITY;
    for it in 0..settings.max_iterations {
        let f = applied_minus_internal(system, pat, q, v, loading, Some(&mut k_values));
        let rows = system.constraint_rows(q, v, 0.0);
        let cf = pat.constraint_force(&rows, lambda);
        let mut r: Vec<f64> = (0..n_q).map(|j| cf[j] - f[j]).collect();
        let scale = norm2(&f).max(norm2(&cf)).max(floor);
        let rel = norm2(&r) / scale;
        let phi = rows.iter().fold(0.0_f64, |m, row| m.max(row.value.abs()));
        history.push(rel.max(phi));
        if !rel.is_finite() {
            return Attempt::Failed {
                iterations: it + 1,
                history,
            };
        }
        let stalled =
            it > 1 && last_inc <= ROUND_OFF_INCREMENT && rel > 0.5 * history[history.len() - 2];
        if (rel <= settings.residual_tolerance || stalled) && phi <= CONSTRAINT_TOLERANCE && it > 0
        {
            return Attempt::Converged {
                iterations: it + 1,
                residual: rel,
            };
        }
        let rigid = rigid_tangent(system, pat, q, v, &zeros, lambda, 0.0, loading, 1.0, 0.0);
        let mut k_total = k_values.clone();
        add_rigidity_hessian(system, pat, lambda, &mut k_total);
        let mut values = pat.values(
            system,
            q,
            &vec![0.0; k_total.len()],
            Some(&k_total),
            &rows,
            Some(&rigid),
            0.0,
            1.0,
            1.0,
        );
        pat.add_force_tangents(system, q, v, 1.0, 0.0, &mut values);
        let d_scale = equilibrate(&pat.pairs, pat.size(), &mut values);
        let Ok(lu) = Lu::try_new_with_symbolic(symbolic.clone(), pat.matrix(&values).as_ref())
        else {
            return Attempt::Singular;
        };
        r.extend(rows.iter().map(|row| row.value));
        let n = r.len();
        r.iter_mut().zip(&d_scale).for_each(|(x, d)| *x *= d);
        lu.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut r, n, 1));
        r.iter_mut().zip(&d_scale).for_each(|(x, d)| *x *= d);
        // A step far beyond the model's size is a null direction of the Newton matrix that
        // round-off kept from being exactly singular.
        let size = q.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        if r.iter().any(|x| !x.is_finite()) || r[..n_q].iter().any(|x| x.abs() > 1e6 * size) {
            return Attempt::Singular;
        }
        let mut inc: f64 = 0.0;
        for j in 0..n_q {
            let c = pat.coordinate_of[j];
            q[c] -= r[j];
            let scale_c = system
                .structural
                .coordinate_scale
                .get(c)
                .copied()
                .unwrap_or(1.0);
            inc = inc.max((r[j] * scale_c).abs());
        }
        for (l, d) in lambda.iter_mut().zip(&r[n_q..]) {
            *l -= d;
        }
        system.structural.reduction.fill_dependents(q);
        last_inc = inc;
    }
    Attempt::Failed {
        iterations: settings.max_iterations,
        history,
    }
}
