//! Static equilibrium of any system (ANCF structures, rigid and FFR bodies, joints,
//! springs, reference-node rigidity):
//!   F(q) − Q(q) − Φ_qᵀλ = 0,   Φ(q) = 0,
//! by Newton–Raphson on [q; λ] with load stepping. A structure is a system without bodies:
//! its unknowns are the free ANCF coordinates and no multipliers. The residual is the sum of
//! the force terms ([`crate::terms`]) with every load at its full magnitude times the load
//! factor (time histories are for dynamics) and prescribed displacements scaled by it; motors
//! hold their angle at t = 0. The Newton matrix is the integrator's without inertia,
//! [[K, Φ_qᵀ], [Φ_q, 0]] ([`crate::multibody::tangent`]), factored where every Newton matrix
//! is ([`crate::linear`]).
//!
//! The residual is measured relative to the largest of the applied loads, |F − Q| and
//! |Φ_qᵀλ| (the reactions on the clamped coordinates when a step is driven by prescribed
//! displacements alone, 1e-6 N per kg of the system when all are smaller). A step converges,
//! with |Φ| ≤ 1e-10, when the residual is below the tolerance and the last position
//! increment max |Δq_i|·ℓ_i below the increment tolerance, when the increment is a thousandth
//! of that with the residual below √tol, or when the increment is below the coordinates'
//! resolution while the residual no longer falls (round-off of stiff directions). A failed
//! step (iteration limit, growth, non-finite values, a singular matrix after the first
//! iteration) is retried with half the load increment down to a minimum, then reported with
//! the load factor, iteration and residual history. Before solving, a structure's free
//! rigid-body motions and bodies that nothing ties to the ground are reported; a Newton
//! matrix singular where a step starts is a free motion or an unrestrained mechanism.
//!
//! Contact (penalty, with the stick law for friction, [`crate::contact`]) carries no
//! stiffness while its points are clear of the ground, so a body placed on it leaves the
//! Newton matrix singular. Then the step is relaxed by pseudo-transient continuation
//! (Kelley & Keyes 1998): the matrix gets a pseudo-inertia c_m M with c_m falling as the
//! square of the residual, so the first iterations let the system fall onto the ground and
//! the last ones are plain Newton on the unchanged residual.

use crate::model::StructuralModel;
use crate::multibody::system::{Loading, MultibodySystem};
use crate::multibody::tangent::{newton_values, Coefficients};
use crate::terms::{self, Context, State};
use crate::vectors::norm2;
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// Largest constraint violation |Φ| accepted at convergence.
const CONSTRAINT_TOLERANCE: f64 = 1e-10;

/// Position increments below which Newton cannot move the coordinates any more (m).
const ROUND_OFF_INCREMENT: f64 = 1e-14;

/// Newton and load-stepping settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticSettings {
    /// Initial number of equal load increments.
    pub load_steps: usize,
    pub max_iterations: usize,
    /// Relative residual tolerance ‖R‖/‖λF‖.
    pub residual_tolerance: f64,
    /// Increment tolerance on max |Δp_i|·ℓ_i (m).
    pub increment_tolerance: f64,
    /// Smallest load increment tried before giving up.
    pub min_increment: f64,
}

impl Default for StaticSettings {
    fn default() -> Self {
        StaticSettings {
            load_steps: 1,
            max_iterations: 25,
            residual_tolerance: 1e-9,
            increment_tolerance: 1e-12,
            min_increment: 1e-4,
        }
    }
}

/// One converged load step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    pub load_factor: f64,
    pub iterations: usize,
    pub residual: f64,
}

/// A converged static equilibrium.
#[derive(Debug, Clone)]
pub struct StaticSolution {
    /// System coordinates q at load factor 1 (for a structure, its coordinates p).
    pub q: Vec<f64>,
    /// Constraint multipliers λ, in [`MultibodySystem::constraint_rows`] order.
    pub lambda: Vec<f64>,
    pub steps: Vec<StepRecord>,
    /// Newton iterations over all steps (including failed attempts).
    pub iterations: usize,
}

/// Why a static solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StaticError {
    #[error("model `{model}` has {count} unconstrained rigid-body mode(s) ({modes}); fix more coordinates")]
    RigidBodyModes {
        model: String,
        count: usize,
        modes: String,
    },
    #[error("model `{model}` has nothing to solve")]
    NothingToSolve { model: String },
    #[error("model `{model}`: {bodies}: no chain of joints, springs or clamps reaches the ground and no contact set touches it, so statics cannot place them")]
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

/// Whether a system is a structure alone: ANCF meshes with eliminated constraints and
/// nothing that needs multipliers or ties it to the ground but its clamps.
fn is_structure(system: &MultibodySystem) -> bool {
    let s = &system.structural;
    system.bodies.is_empty()
        && system.joints.is_empty()
        && system.force_elements.is_empty()
        && system.nodal_dampers.is_empty()
        && !system.has_ground_contact()
        && system.drives.is_empty()
        && system.radial_dampers.is_empty()
        && s.rigidity.is_empty()
        && (s.eliminated || s.linear_rows.is_empty())
}

/// Solves the static equilibrium of a structural model (a system without bodies).
pub fn solve_structure(
    model: &StructuralModel,
    settings: &StaticSettings,
) -> Result<StaticSolution, StaticError> {
    solve_static(&MultibodySystem::structural_only(model.clone()), settings)
}

/// Solves the static equilibrium of `system` from its initial configuration.
pub fn solve_static(
    system: &MultibodySystem,
    settings: &StaticSettings,
) -> Result<StaticSolution, StaticError> {
    solve_static_with_progress(system, settings, &mut |_| {})
}

/// As [`solve_static`], calling `progress` with the load factor of every converged step.
pub fn solve_static_with_progress(
    system: &MultibodySystem,
    settings: &StaticSettings,
    progress: &mut dyn FnMut(f64),
) -> Result<StaticSolution, StaticError> {
    let model = system.structural.name.clone();
    system.structural.restart_tangent_counts();
    if is_structure(system) {
        let rigid = unconstrained_rigid_modes(&system.structural);
        if !rigid.is_empty() {
            return Err(StaticError::RigidBodyModes {
                model,
                count: rigid.len(),
                modes: rigid.join(", "),
            });
        }
    } else if let Some(bodies) = floating_bodies(system) {
        return Err(StaticError::Floating { model, bodies });
    }
    let pat = terms::compile_pattern(system);
    if pat.n_q == 0 {
        return Err(StaticError::NothingToSolve { model });
    }
    let cx = Context {
        system,
        pattern: &pat,
        rate_weight: 0.0,
    };
    let (mut q, _) = system.initial_state();
    let s = &system.structural;
    for (i, fixed) in s.fixed.iter().enumerate() {
        if *fixed {
            q[i] = s.reference[i];
        }
    }
    s.fill_dependents(&mut q);
    let v = vec![0.0; q.len()];
    let mut lambda = vec![0.0; pat.n_c];
    let floor = (1e-6 * system.total_mass()).max(f64::MIN_POSITIVE);
    let mut steps = Vec::new();
    let mut iterations = 0;
    let mut factor = 0.0;
    let base_increment = 1.0 / settings.load_steps.max(1) as f64;
    let mut increment = base_increment;
    while factor < 1.0 - 1e-12 {
        let target = (factor + increment).min(1.0);
        let (q_start, lambda_start) = (q.clone(), lambda.clone());
        let attempt = newton(&cx, settings, target, floor, &mut q, &v, &mut lambda);
        match attempt {
            Attempt::Converged {
                iterations: its,
                residual,
            } => {
                iterations += its;
                factor = target;
                progress(factor);
                steps.push(StepRecord {
                    load_factor: target,
                    iterations: its,
                    residual,
                });
                if its <= 6 {
                    increment = (increment * 1.5).min(base_increment);
                }
            }
            Attempt::Singular => {
                return Err(StaticError::Singular {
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
                let actual = target - factor;
                if 0.5 * actual < settings.min_increment {
                    return Err(StaticError::NoConvergence {
                        model,
                        load_factor: target,
                        increment: actual,
                        iteration: its,
                        residual: history.last().copied().unwrap_or(f64::NAN),
                        history,
                    });
                }
                increment = 0.5 * actual;
            }
        }
    }
    Ok(StaticSolution {
        q,
        lambda,
        steps,
        iterations,
    })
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

impl Attempt {
    /// A Newton matrix that cannot be solved: singular where the step starts (a free motion
    /// or a mechanism), a failed attempt later (retried with a smaller load increment).
    fn broken_down(iteration: usize, history: Vec<f64>) -> Attempt {
        if iteration == 0 {
            Attempt::Singular
        } else {
            Attempt::Failed {
                iterations: iteration + 1,
                history,
            }
        }
    }
}

/// Full Newton at load factor `load` from (q, λ); updates them in place.
fn newton(
    cx: &Context,
    settings: &StaticSettings,
    load: f64,
    floor: f64,
    q: &mut [f64],
    v: &[f64],
    lambda: &mut [f64],
) -> Attempt {
    let (system, pat) = (cx.system, cx.pattern);
    let s = &system.structural;
    for (i, fixed) in s.fixed.iter().enumerate() {
        if *fixed {
            q[i] = s.reference[i] + load * s.prescribed[i];
        }
    }
    s.fill_dependents(q);
    let n_q = pat.n_q;
    let zeros = vec![0.0; n_q];
    let loading = Loading::Static(load);
    // Force scale: the applied loads, or the reactions of a displacement-driven step.
    let mut load_scale = norm2(&terms::working_loads(cx, &State { q, v, loading }));
    if load_scale == 0.0 && s.prescribed.iter().any(|&x| x != 0.0) {
        load_scale = reaction_scale(s, &q[..s.coordinate_count()]);
    }
    let mut stiffness = Vec::new();
    let mut history: Vec<f64> = Vec::new();
    let mut last_inc = f64::INFINITY;
    // The element tangent comes with the residual, except where the step is likely to be
    // accepted (small increment, residual near the tolerance): there the residual is taken
    // alone first, and the tangent only if Newton has to go on.
    let mut with_tangent = true;
    let mut relaxation: Option<Relaxation> = None;
    let max_iterations = if !system.has_ground_contact() {
        settings.max_iterations
    } else {
        settings.max_iterations.max(RELAXED_ITERATIONS)
    };
    for it in 0..max_iterations {
        let st = State { q, v, loading };
        let f = terms::residual(cx, &st, with_tangent.then_some(&mut stiffness));
        let rows = system.constraint_rows(q, v, 0.0);
        let cf = pat.constraint_force(&rows, lambda);
        let mut r: Vec<f64> = (0..n_q).map(|j| cf[j] - f[j]).collect();
        let scale = load_scale.max(norm2(&f)).max(norm2(&cf)).max(floor);
        let rel = norm2(&r) / scale;
        let phi = rows.iter().fold(0.0_f64, |m, row| m.max(row.value.abs()));
        history.push(rel.max(phi));
        if !rel.is_finite() || (it > 3 && rel > 1e3 * history[0].max(1.0)) {
            return Attempt::Failed {
                iterations: it + 1,
                history,
            };
        }
        let small_step =
            rel <= settings.residual_tolerance && last_inc <= settings.increment_tolerance;
        let tiny_step = last_inc <= 1e-3 * settings.increment_tolerance
            && rel <= settings.residual_tolerance.sqrt();
        let stalled =
            it > 1 && last_inc <= ROUND_OFF_INCREMENT && rel > 0.5 * history[history.len() - 2];
        if it > 0 && phi <= CONSTRAINT_TOLERANCE && (small_step || tiny_step || stalled) {
            return Attempt::Converged {
                iterations: it + 1,
                residual: rel,
            };
        }
        if !with_tangent {
            terms::residual(cx, &st, Some(&mut stiffness));
        }
        let values_with = |c_m: f64, mass: Option<&[f64]>| {
            newton_values(
                cx,
                &st,
                0.0,
                lambda,
                &zeros,
                mass,
                &stiffness,
                &rows,
                Coefficients {
                    c_m,
                    c_k: 1.0,
                    c_d: 0.0,
                },
                Vec::new(),
            )
        };
        if let Some(relax) = &mut relaxation {
            relax.update(rel);
        }
        r.extend(rows.iter().map(|row| row.value));
        // A step far beyond the model's size is a null direction of the Newton matrix that
        // round-off kept from being exactly singular.
        let size = q.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
        let solve = |values: Vec<f64>| {
            let d = pat.factor(&values)?.solve(r.clone());
            let usable =
                d.iter().all(|x| x.is_finite()) && d[..n_q].iter().all(|x| x.abs() <= 1e6 * size);
            usable.then_some(d)
        };
        let mut step = match &relaxation {
            Some(relax) => solve(values_with(relax.c_m, Some(&relax.mass))),
            None => solve(values_with(0.0, None)),
        };
        if step.is_none() && relaxation.is_none() && system.has_ground_contact() {
            // Points not yet touching leave the bodies they carry free: relax towards the
            // ground (pseudo-transient continuation, module doc).
            let relax = Relaxation::new(system, pat, norm2(&r[..n_q]), rel);
            step = solve(values_with(relax.c_m, Some(&relax.mass)));
            relaxation = Some(relax);
        }
        let Some(d) = step else {
            return Attempt::broken_down(it, history);
        };
        let mut inc: f64 = 0.0;
        for j in 0..n_q {
            let c = pat.coordinate_of[j];
            q[c] -= d[j];
            let scale_c = s.coordinate_scale.get(c).copied().unwrap_or(1.0);
            inc = inc.max((d[j] * scale_c).abs());
        }
        for (l, x) in lambda.iter_mut().zip(&d[n_q..]) {
            *l -= x;
        }
        s.fill_dependents(q);
        last_inc = inc;
        with_tangent =
            !(inc <= settings.increment_tolerance && rel <= settings.residual_tolerance.sqrt());
    }
    Attempt::Failed {
        iterations: max_iterations,
        history,
    }
}

/// Iterations allowed in a load step of a system with contact (relaxed steps take more).
const RELAXED_ITERATIONS: usize = 60;

/// The first relaxed step moves the system about this far (m).
const RELAXATION_LENGTH: f64 = 1e-3;

/// The pseudo-inertia c_m M added to a statics Newton matrix that is singular because
/// contact points do not touch yet: c_m = c₀ (r/r₀)² (switched evolution relaxation), with
/// c₀ = ‖R₀‖/(m ℓ) so that the first step moves the system's mass m about ℓ under its
/// residual. It vanishes as the residual does, so Newton converges quadratically at the end
/// and the equilibrium is unchanged (the residual is never altered).
struct Relaxation {
    mass: Vec<f64>,
    c0: f64,
    r0: f64,
    c_m: f64,
}

impl Relaxation {
    fn new(
        system: &MultibodySystem,
        pat: &crate::multibody::pattern::SystemPattern,
        residual: f64,
        rel: f64,
    ) -> Self {
        let c0 = residual / (system.total_mass().max(f64::MIN_POSITIVE) * RELAXATION_LENGTH);
        Relaxation {
            mass: pat.asm.mass_values(&system.structural),
            c0,
            r0: rel.max(f64::MIN_POSITIVE),
            c_m: c0,
        }
    }

    fn update(&mut self, rel: f64) {
        self.c_m = self.c0 * (rel / self.r0).min(1.0).powi(2);
    }
}

/// Force scale of a displacement-driven step: the norm of the internal forces on the fixed
/// coordinates (the reactions) at the step's start, so residuals stay relative.
fn reaction_scale(model: &StructuralModel, p: &[f64]) -> f64 {
    let mut total = 0.0;
    for rec in &model.elements {
        let e: Vec<f64> = rec.coordinates.iter().map(|&i| p[i]).collect();
        let mut q = vec![0.0; e.len()];
        rec.element.add_elastic(&e, &mut q, None);
        for (qi, &gi) in q.iter().zip(&rec.coordinates) {
            if model.fixed[gi] {
                total += qi * qi;
            }
        }
    }
    total.sqrt().max(f64::MIN_POSITIVE)
}

/// Rigid-body motions of the reference configuration that no fixed coordinate resists.
pub fn unconstrained_rigid_modes(model: &StructuralModel) -> Vec<String> {
    let d = model.dimension;
    let n = model.coordinate_count();
    let mut modes: Vec<(String, Vec<f64>)> = Vec::new();
    for axis in 0..d {
        let mut v = vec![0.0; n];
        for (i, c) in model.coordinates.iter().enumerate() {
            if c.vector == 0 && c.component == axis {
                v[i] = 1.0;
            }
        }
        modes.push((format!("translation {}", ["x", "y", "z"][axis]), v));
    }
    let rotations: Vec<(usize, usize, &str)> = if d == 2 {
        vec![(0, 1, "rotation z")]
    } else {
        vec![
            (1, 2, "rotation x"),
            (2, 0, "rotation y"),
            (0, 1, "rotation z"),
        ]
    };
    for (a, b, name) in rotations {
        let mut v = vec![0.0; n];
        for node in &model.nodes {
            for vec_index in 0..node.vectors.len() {
                let base = node.first_coordinate + vec_index * d;
                v[base + a] = -model.reference[base + b];
                v[base + b] = model.reference[base + a];
            }
        }
        modes.push((name.to_string(), v));
    }
    for (_, v) in &mut modes {
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 {
            v.iter_mut().for_each(|x| *x /= norm);
        }
    }
    let m = modes.len();
    let gram = DMatrix::from_fn(m, m, |i, j| {
        (0..n)
            .filter(|&k| model.fixed[k])
            .map(|k| modes[i].1[k] * modes[j].1[k])
            .sum::<f64>()
    });
    let eig = SymmetricEigen::new(gram);
    let mut free = Vec::new();
    for (idx, &lambda) in eig.eigenvalues.iter().enumerate() {
        if lambda <= 1e-10 {
            let vec = eig.eigenvectors.column(idx);
            let (best, _) = vec
                .iter()
                .enumerate()
                .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
                .expect("at least one mode");
            free.push(modes[best].0.clone());
        }
    }
    free
}

/// The bodies (and "the ANCF meshes", as one part) that no chain of joints, springs and
/// contact sets ties to the ground or to a clamped ANCF coordinate, if any.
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
    let part = |e: &crate::multibody::joints::Endpoint| match e {
        crate::multibody::joints::Endpoint::Ground { .. } => ground,
        crate::multibody::joints::Endpoint::Node { .. } => structure,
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
    for set in &system.contacts {
        for p in &set.points {
            links.push(match p {
                crate::contact::ContactPoint::Body { body, .. } => (*body, ground),
                crate::contact::ContactPoint::Element { .. } => (structure, ground),
            });
        }
    }
    links.extend(system.brush_tires.iter().map(|t| (t.body, ground)));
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

/// The force (world, N) each joint exerts at equilibrium on its child end (on its parent
/// end when the child is the ground), from the multipliers: −Σ_r λ_r ∂Φ_r/∂r with r the
/// end's position coordinates (a body's or FFR body's R, a node's r): the joint's share of
/// the support of that end.
pub fn joint_reactions(system: &MultibodySystem, q: &[f64], lambda: &[f64]) -> Vec<[f64; 3]> {
    let v = vec![0.0; q.len()];
    let position_of = |e: &crate::multibody::joints::Endpoint| match e {
        crate::multibody::joints::Endpoint::Ground { .. } => None,
        crate::multibody::joints::Endpoint::Body { first, .. }
        | crate::multibody::joints::Endpoint::FlexibleNode { first, .. }
        | crate::multibody::joints::Endpoint::Node { first, .. } => Some(*first),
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
