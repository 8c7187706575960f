//! Index-3 generalized-α integration (HHT-α as a special case) of
//! M(q) q̈ + Q(q) + Φ_qᵀλ = F(q, q̇, t), Φ(q) = 0 (eq. 55), in the form of Arnold & Brüls
//! (2007): the equations of motion hold exactly at t₁ for the true accelerations q̈₁, and the
//! Newmark update uses the acceleration-like variable a,
//!   (1−α_m) a₁ + α_m a₀ = (1−α_f) q̈₁ + α_f q̈₀,
//!   q₁ = q₀ + h v₀ + h²[(½−β) a₀ + β a₁],  v₁ = v₀ + h[(1−γ) a₀ + γ a₁],
//! with γ = ½ + α_f − α_m and β = ¼(γ + ½)². This stays second order when the mass matrix
//! depends on q (Euler-parameter bodies), where weighting only the forces (the classical HHT
//! form) drops to first order. HHT-α is α_m = 0, α_f = −α; generalized-α from ρ∞ is
//! α_m = (2ρ∞−1)/(ρ∞+1), α_f = ρ∞/(ρ∞+1); α_f = α_m = 0 is the trapezoidal rule.
//! At each step the unknowns are q̈₁ and λ₁ of
//!   r = M(q₁) q̈₁ + Q₁ − F₁ + Φ_qᵀλ₁ = 0,   Φ(q₁)/(βh²) = 0
//! (the constraint scaled so both blocks have comparable size). Newton uses the iteration
//! matrix [[M + c βh² K + c γh D, Φ_qᵀ], [Φ_q, 0]], c = (1−α_f)/(1−α_m), assembled by
//! [`super::tangent`] from the force terms ([`crate::terms`]), the body inertia and the
//! constraints on the fixed pattern of [`SystemPattern`] and factored by [`crate::linear`]
//! (one symbolic analysis per run, the numeric storage reused). Modified Newton keeps the
//! factorization, across steps, while the increments contract at a rate θ ≤ ½ and the
//! predicted iterations to the tolerance, ln(tol/r)/ln θ, fit in `max_iterations` less a
//! reserve (with step control: θ ≤ 0.9 while at most 4 more iterations, about the cost of
//! a new matrix, are predicted); it refreshes it otherwise. While a matrix is kept, its
//! updates are Anderson-accelerated ([`super::anderson`]: GMRES-like mixing of the last
//! `anderson_depth` iterates, which the kept matrix preconditions); a new matrix, a new step and an
//! iterate accepted on the plain update's prediction take the plain update. An iterate
//! whose last increment grew at a residual of the forces' size is diverging: a matrix the
//! LDLᵀ cannot solve there halves the step instead of paying for an LU. The linear solves
//! are inexact to 1e-4 (1e-3 with step control, where the increment test ends Newton), as
//! the matrix is an approximation already; the consistent start and the projection solve
//! exactly.
//! A step converges when the residual, relative to the largest of |F − Q|, |M q̈| and
//! |Φ_qᵀλ|, is below the tolerance with |Φ| below the constraint tolerance, or when Newton
//! has reached the arithmetic's floor: the residual no longer falls while it is within 10×
//! ‖ε |q_j| |A_jj| / (c β h²)‖ (the force one unit of round-off in every coordinate makes
//! through the Newton matrix's stiffness), or a fresh tangent's position increment is below
//! the coordinates' resolution (round-off of stiff elastic forces, which a tight tolerance on
//! small net forces can sit below).
//! The residual at the last iterate is not evaluated when the step is accepted there
//! anyway: with step control when the increment test passes, and with fixed steps when the
//! matrix, kept since the iteration before, contracts the residual and the increments at
//! ρ < ½ and ρ times the relative residual is below half the tolerance (the residual test
//! would pass unless the rate jumps); only the constraints are checked at that iterate.
//! With `step_control` the step size follows a local error estimate instead, halved and
//! doubled between `min_step` and `max_step` on the output interval's ladder Δ/2^k
//! ([`super::step_control`]), and Newton also
//! stops when the position error its contraction leaves, θ/(1 − θ)·|Δq|_rms, is a tenth of
//! the local error (DASSL's and IDA's increment test): in a quasi-static phase the residual
//! test relative to the small inertial forces asks for far more.
//! A step that fails is halved down to `min_step`; the steps after it are cut to land on
//! the output times again. A run ends [`RunEnd::Failed`] when no step size down to
//! `min_step` converges (time, step, the reason Newton stopped, the worst equation and the
//! residual history), or when steps and halvings exceed 50 per planned step; it ends
//! [`RunEnd::Interrupted`] when its caller says so; either way with the samples and state of
//! the last completed step. The initial accelerations are consistent:
//! [[M, Φ_qᵀ], [Φ_q, 0]][q̈₀; λ₀] = [F − Q; γ], and a₀ = q̈₀.
//! Index-3 constraints leave the velocities free to drift (and the trapezoidal rule does
//! not damp that drift); with `project_velocities` each step ends with the mass-orthogonal
//! projection of q̇ onto Φ_q q̇ = 0 when |Φ_q q̇ + Φ_t| exceeds a tenth of the constraint
//! tolerance (per second), its mass block made definite along the Euler parameters
//! ([`SystemPattern::augment_normalizations`]; the same Δv).

use super::anderson::Anderson;
use super::mass_schur::MassSchur;
use super::newton_report::{describe_worst, worst_equation, worst_owner, Worst};
use super::step_control;
use super::system::{Loading, MultibodySystem};
use super::tangent::{newton_values, Coefficients};
use crate::dynamics::{DynamicError, DynamicSettings, DynamicSolution, RunEnd, RunProfile, Sample};
use crate::linear::Factor;
use crate::terms::{self, Context, State};
use crate::vectors::norm2;
use std::time::Instant;

/// Seconds since `start`.
fn since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// Φ_q q̇ + Φ_t of each constraint row.
fn constraint_rates(rows: &[super::joints::Row], v: &[f64]) -> Vec<f64> {
    rows.iter()
        .map(|r| r.jacobian.iter().map(|&(c, x)| x * v[c]).sum::<f64>() + r.time_rate)
        .collect()
}

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Relative residual of the linear solves inside Newton ([`crate::linear::Factor::solve_within`]):
/// the matrix of modified Newton is an approximation already.
const NEWTON_SOLVE_TOLERANCE: f64 = 1e-4;
/// The same with step control, where the increment test ends Newton: a modified-Newton
/// iteration contracting at θ ≥ 0.01 gains nothing from solving its matrix to better than
/// 1e-3 (the inexact-Newton bound on the rate is the forcing term).
const CONTROLLED_SOLVE_TOLERANCE: f64 = 1e-3;
/// Iterations kept in reserve below `max_iterations` when a kept Newton matrix is predicted
/// to converge.
const STALE_MARGIN: usize = 6;

/// Share of the local error tolerance the Newton increments must reach with step control.
const INCREMENT_SHARE: f64 = 0.1;
/// With step control, a kept Newton matrix contracting slower than this is refreshed; and
/// one predicted to need more iterations than this (the cost of a new tangent and
/// factorization in iterations, on the tire meshes about 4) is too.
const SLOW_RATE: f64 = 0.9;
const REFRESH_COST: f64 = 4.0;

/// Multiple of the estimated round-off floor ([`StepFactor::floor`]) a residual may sit at.
const FLOOR_MARGIN: f64 = 10.0;

/// Position increments (m, scaled coordinates) below which Newton has nothing left to do.
const ROUND_OFF_INCREMENT: f64 = 1e-14;

/// A factorized Newton matrix and the step it was formed for.
struct StepFactor {
    factor: Factor,
    h: f64,
    /// The residual's round-off floor at the configuration it was formed at (N):
    /// ‖ε |q_j| |A_jj| / (c β h²)‖, the force that one unit of round-off in each coordinate
    /// makes through the stiffness the Newton matrix carries.
    floor: f64,
}

/// The applied loads that do work (ANCF loads, pressures, joint drives), at time t and
/// configuration q, on the coordinate unknowns.
fn free_external(cx: &Context, t: f64, q: &[f64], v: &[f64]) -> Vec<f64> {
    terms::working_loads(
        cx,
        &State {
            q,
            v,
            loading: Loading::At(t),
        },
    )
}

/// Integrates the system from its initial state.
pub fn solve_system(
    system: &MultibodySystem,
    settings: &DynamicSettings,
) -> Result<DynamicSolution, DynamicError> {
    solve_system_with_progress(system, settings, None)
}

/// As [`solve_system`], calling `progress` with the completed fraction after every step.
pub fn solve_system_with_progress(
    system: &MultibodySystem,
    settings: &DynamicSettings,
    progress: Option<&mut dyn FnMut(f64)>,
) -> Result<DynamicSolution, DynamicError> {
    let mut report = progress;
    let mut control = |fraction: f64| {
        if let Some(r) = report.as_deref_mut() {
            r(fraction);
        }
        true
    };
    let solution = integrate(system, settings, &mut control)?;
    match solution.end {
        RunEnd::Failed(e) => Err(e),
        _ => Ok(solution),
    }
}

/// Integrates the system, calling `control` with the completed fraction after every step;
/// it returns false to stop there ([`RunEnd::Interrupted`]). A step that fails ends the run
/// with [`RunEnd::Failed`] and the results up to the last completed step; only a start that
/// cannot be solved (no unknowns, a singular mass) is an error.
pub fn integrate(
    system: &MultibodySystem,
    settings: &DynamicSettings,
    control: &mut dyn FnMut(f64) -> bool,
) -> Result<DynamicSolution, DynamicError> {
    let name = system.structural.name.clone();
    system.structural.restart_tangent_counts();
    let pat = terms::compile_pattern(system);
    if pat.n_q == 0 {
        return Err(DynamicError::NothingToSolve { model: name });
    }
    let cx = Context {
        system,
        pattern: &pat,
        rate_weight: 0.0,
    };
    let mut prof = RunProfile::default();
    let factor_of = |values: &[f64], h: f64, spare: Option<StepFactor>, time: &mut f64| {
        let start = Instant::now();
        let f = pat
            .refactor(values, spare.map(|s| s.factor))
            .map(|factor| StepFactor {
                factor,
                h,
                floor: 0.0,
            });
        *time += since(start);
        f
    };
    // With `stiffness = (values, c_D/c_K)`, the element-block tangent for that weight.
    let applied_minus_internal =
        |q: &[f64], v: &[f64], t: f64, stiffness: Option<(&mut Vec<f64>, f64)>| {
            let rate_weight = stiffness.as_ref().map_or(0.0, |s| s.1);
            terms::residual(
                &Context { rate_weight, ..cx },
                &State {
                    q,
                    v,
                    loading: Loading::At(t),
                },
                stiffness.map(|s| s.0),
            )
        };
    let smass = pat.asm.mass_values(&system.structural);
    let smass_rows = pat.asm.compress(&smass);
    let h0 = settings.step;
    let (alpha_m, alpha_f) = (settings.alpha_m, -settings.alpha);
    let gamma = 0.5 + alpha_f - alpha_m;
    let beta = 0.25 * (gamma + 0.5) * (gamma + 0.5);
    // a₁ = c q̈₁ + (α_f q̈₀ − α_m a₀)/(1−α_m).
    let c_acc = (1.0 - alpha_f) / (1.0 - alpha_m);
    let (mut q, mut v_full) = system.initial_state();
    let n_q = pat.n_q;
    let n_c = pat.n_c;
    let mut v = pat.gather(&v_full);

    // Consistent initial accelerations and multipliers.
    let rows0 = system.constraint_rows(&q, &v_full, 0.0);
    let mut f0 = applied_minus_internal(&q, &v_full, 0.0, None);
    let first_normalization = system.first_normalization_row().unwrap_or(0);
    // Saddle-point solves through the constant structural mass, when Φ_q is small enough.
    let schur = if n_c > 0 {
        let start = Instant::now();
        let s = MassSchur::new(&pat, &smass);
        prof.factor_s += since(start);
        s
    } else {
        None
    };
    let gamma0: Vec<f64> = rows0.iter().map(|r| r.gamma).collect();
    let through_mass = schur.as_ref().and_then(|s| {
        s.solve(system, &pat, &q, &rows0, first_normalization, &f0, &gamma0)
            .map(|(x, mu)| [x, mu].concat())
    });
    let sol = match through_mass {
        Some(sol) => sol,
        None => {
            let kkt = pat.mass_constraint_values(system, &q, &smass, &rows0);
            let fct = factor_of(&kkt, 0.0, None, &mut prof.factor_s).ok_or(
                DynamicError::SingularMass {
                    model: name.clone(),
                },
            )?;
            let mut rhs = f0.clone();
            rhs.extend(&gamma0);
            fct.factor.solve(rhs)
        }
    };
    if sol.iter().any(|x| !x.is_finite()) {
        return Err(DynamicError::SingularMass { model: name });
    }
    // True accelerations q̈ and the Newmark acceleration-like variable a.
    let mut qdd = sol[..n_q].to_vec();
    let mut a = qdd.clone();
    let mut lambda = sol[n_q..].to_vec();
    if let Some(start) = system.start.as_ref().filter(|s| s.lambda.len() == n_c) {
        qdd.iter_mut().for_each(|x| *x = 0.0);
        a.iter_mut().for_each(|x| *x = 0.0);
        lambda.clone_from(&start.lambda);
    }

    let sample = |t: f64,
                  q: &[f64],
                  v_full: &[f64],
                  v: &[f64],
                  work: f64,
                  (phi, phid): (f64, f64),
                  counts: (usize, usize)| {
        let s = &system.structural;
        let ns = system.structural_count();
        let mv = smass_rows.multiply(&v[..pat.asm.free_count()]);
        let ke_s = 0.5
            * v[..pat.asm.free_count()]
                .iter()
                .zip(&mv)
                .map(|(a, b)| a * b)
                .sum::<f64>();
        Sample {
            t,
            probes: s
                .probes
                .iter()
                .map(|p| s.probe_position(p, &q[..ns]))
                .collect(),
            probe_velocities: s
                .probes
                .iter()
                .map(|p| s.probe_position(p, &v_full[..ns]))
                .collect(),
            iterations: counts.0,
            jacobians: counts.1,
            bodies: (0..system.bodies.len())
                .map(|b| {
                    let f = system.body_first(b);
                    q[f..f + system.bodies[b].coordinate_count()].to_vec()
                })
                .collect(),
            velocities: (0..system.bodies.len())
                .map(|b| {
                    let f = system.body_first(b);
                    [v_full[f], v_full[f + 1], v_full[f + 2]]
                })
                .collect(),
            angular_velocities: (0..system.bodies.len())
                .map(|b| {
                    let f = system.body_first(b) + 3;
                    let w = super::rigid::RigidInertia::angular_velocity_of(
                        &nalgebra::Vector4::from_column_slice(&q[f..f + 4]),
                        &nalgebra::Vector4::from_column_slice(&v_full[f..f + 4]),
                    );
                    [w[0], w[1], w[2]]
                })
                .collect(),
            angular_momenta: (0..system.bodies.len())
                .map(|b| {
                    let f = system.body_first(b);
                    let n = system.bodies[b].coordinate_count();
                    let h = system.bodies[b].angular_momentum(&q[f..f + n], &v_full[f..f + n]);
                    [h[0], h[1], h[2]]
                })
                .collect(),
            kinetic_energy: ke_s + system.body_kinetic_energy(q, v_full),
            strain_energy: s
                .strain_energy(&q[..ns])
                .map(|e| e + system.body_strain_energy(q)),
            potential_energy: system.body_potential_energy(q),
            external_work: work,
            position_violation: phi,
            velocity_violation: phid,
            coordinates: if settings.record_coordinates {
                q[..ns].to_vec()
            } else {
                Vec::new()
            },
            contacts: crate::terms::contact::summaries(system, q, v_full),
        }
    };
    let violations = |q: &[f64], v_full: &[f64], t: f64| {
        let rows = system.constraint_rows(q, v_full, t);
        let phi = max_abs(rows.iter().map(|r| r.value));
        let phid = max_abs(constraint_rates(&rows, v_full));
        (phi, phid)
    };
    let (phi0, phid0) = violations(&q, &v_full, 0.0);
    let mut samples = vec![sample(0.0, &q, &v_full, &v, 0.0, (phi0, phid0), (0, 0))];
    let (mut max_phi, mut max_phid) = (phi0, phid0);
    let mut next_output = settings.output_interval.unwrap_or(0.0);
    let mut t = 0.0;
    let mut h = match settings.step_control {
        Some(_) => step_control::ladder_start(h0, settings.output_interval),
        None => h0,
    };
    let mut factor: Option<StepFactor> = None;
    // A factor no longer current, whose storage the next factorization reuses.
    let mut spare: Option<StepFactor> = None;
    // The Newton matrix values of the last tangent, their storage reused by the next.
    let mut newton_buffer: Vec<f64> = Vec::new();
    let mut projection: Option<StepFactor> = None;
    let mut k_values = Vec::new();
    let (mut steps, mut iterations, mut jacobians, mut halvings) = (0, 0, 0, 0);
    let mut work = 0.0;
    let mut fe0 = free_external(&cx, 0.0, &q, &v_full);
    let fixed_tol = settings.tolerance;
    // Metres per unit of coordinate unknown j (gradient coordinates: their element's size).
    let length_scale = |j: usize| {
        system
            .structural
            .coordinate_scale
            .get(pat.coordinate_of[j])
            .copied()
            .unwrap_or(1.0)
    };
    // Residuals below 1e-6 N per kg of the system count as zero (a model at rest, unloaded).
    let total_mass = system.total_mass();
    let force_floor = (1e-6 * total_mass).max(f64::MIN_POSITIVE);
    let mut end = RunEnd::Completed;
    while t < settings.t_end - 1e-12 * settings.t_end {
        let mut ht = h.min(settings.t_end - t);
        // After a halving the steps land on the output times again.
        if let Some(dt) = settings.output_interval {
            let gap = next_output - t;
            if gap > 1e-9 * dt && gap < ht {
                ht = gap;
            }
        }
        let t1 = t + ht;
        let q_pred: Vec<f64> = (0..n_q)
            .map(|j| q[pat.coordinate_of[j]] + ht * v[j] + ht * ht * (0.5 - beta) * a[j])
            .collect();
        let v_pred: Vec<f64> = (0..n_q).map(|j| v[j] + ht * (1.0 - gamma) * a[j]).collect();
        let a_off: Vec<f64> = (0..n_q)
            .map(|j| (alpha_f * qdd[j] - alpha_m * a[j]) / (1.0 - alpha_m))
            .collect();
        let (mut qdd1, mut l1) = (qdd.clone(), lambda.clone());
        let mut q1 = q.clone();
        let mut v1_full = v_full.clone();
        let mut history = Vec::new();
        let mut converged = false;
        let mut worst = Worst::Unknown(0, 0.0);
        let mut reason = format!(
            "{} Newton iterations did not reach the tolerance",
            settings.max_iterations
        );
        let mut last_inc = f64::INFINITY;
        let mut fresh = false;
        let mut last_inc_fresh = false;
        let mut increment_converged = false;
        // Fresh Newton matrices after which a large residual did not fall (a diverged iterate).
        let mut fresh_stalls = 0;
        // The last increment grew at a residual of the forces' size: a diverging iterate.
        let mut diverging = false;
        let mut f1 = f0.clone();
        let mut rows1 = Vec::new();
        // The last increment is known to meet the test (see `accepted` below): only the
        // constraints are checked at the updated iterate, not the forces.
        let mut accepted = false;
        let mut anderson = Anderson::new(settings.anderson_depth);
        // Metres per unit of acceleration unknown: the Newton increments' scale.
        let weights: Vec<f64> = (0..n_q)
            .map(|j| c_acc * beta * ht * ht * length_scale(j))
            .collect();
        for it in 0..settings.max_iterations {
            for j in 0..n_q {
                let c = pat.coordinate_of[j];
                let a1 = c_acc * qdd1[j] + a_off[j];
                q1[c] = q_pred[j] + beta * ht * ht * a1;
                v1_full[c] = v_pred[j] + gamma * ht * a1;
            }
            system.structural.reduction.fill_dependents(&mut q1);
            system
                .structural
                .reduction
                .fill_dependent_rates(&mut v1_full);
            if accepted {
                rows1 = system.constraint_rows(&q1, &v1_full, t1);
                if max_abs(rows1.iter().map(|r| r.value)) <= settings.constraint_tolerance {
                    converged = true;
                    break;
                }
                accepted = false;
            }
            let need_k = factor
                .as_ref()
                .is_none_or(|f| (f.h - ht).abs() > 1e-14 * ht);
            let start = Instant::now();
            // c_D/c_K = γh/(βh²) of the Newton matrix below.
            let stiffness = need_k.then_some((&mut k_values, gamma / (beta * ht)));
            f1 = applied_minus_internal(&q1, &v1_full, t1, stiffness);
            rows1 = system.constraint_rows(&q1, &v1_full, t1);
            if need_k {
                prof.tangent_s += since(start);
                prof.tangents += 1;
            } else {
                prof.residual_s += since(start);
                prof.residuals += 1;
            }
            iterations += 1;
            let ma = pat.mass_times(system, &q1, &smass_rows, &qdd1);
            let cf = pat.constraint_force(&rows1, &l1);
            let mut r: Vec<f64> = (0..n_q).map(|j| ma[j] - f1[j] + cf[j]).collect();
            let scale = norm2(&f1).max(norm2(&ma)).max(norm2(&cf)).max(force_floor);
            let phi = max_abs(rows1.iter().map(|r| r.value));
            let rel = norm2(&r) / scale;
            worst = worst_equation(&r, &rows1, scale);
            // (A non-finite residual stays visible in the history; f64::max would drop it.)
            history.push(if rel.is_finite() { rel.max(phi) } else { rel });
            if !rel.is_finite() {
                reason = "the residual is not finite".to_string();
                break;
            }
            // A fresh matrix that leaves the residual at the size of the forces themselves
            // (rel > 1e-2) without reducing it: the iterate has left the region where Newton
            // converges. The second such matrix halves the step.
            if it > 0 && last_inc_fresh && rel > 1e-2 && rel > 0.9 * history[history.len() - 2] {
                fresh_stalls += 1;
                if fresh_stalls >= 2 {
                    reason = "two fresh Newton matrices left the residual growing (diverging)"
                        .to_string();
                    break;
                }
            }
            if it > 0
                && (rel <= fixed_tol || increment_converged)
                && phi <= settings.constraint_tolerance
            {
                converged = true;
                break;
            }
            // At the arithmetic's floor: the residual has stopped falling at the size of the
            // round-off of the stiffness acting on the coordinates' last bits.
            let floor = factor.as_ref().map_or(0.0, |f| f.floor);
            if it > 1
                && norm2(&r) <= FLOOR_MARGIN * floor
                && rel > 0.5 * history[history.len() - 2]
                && phi <= settings.constraint_tolerance
            {
                converged = true;
                break;
            }
            // Increments at round-off (a model at rest: the residual is force noise).
            if it > 1
                && last_inc <= ROUND_OFF_INCREMENT
                && rel <= 1e3 * fixed_tol
                && phi <= settings.constraint_tolerance
            {
                converged = true;
                break;
            }
            // Newton cannot move q any further: the exact (fresh) tangent's last position
            // increment is below the coordinates' resolution and the residual has stopped
            // falling. What is left is the force round-off of stiff directions (EA/L·ε|q|,
            // which a tight tolerance on small net forces can ask to go below).
            if it > 1
                && last_inc_fresh
                && last_inc <= ROUND_OFF_INCREMENT
                && rel > 0.5 * history[history.len() - 2]
                && phi <= settings.constraint_tolerance
            {
                converged = true;
                break;
            }
            // Round-off floor (stiff axial modes): the residual stagnates within 10× the
            // tolerance after a fresh Jacobian; accept.
            if it > 1
                && rel <= 10.0 * fixed_tol
                && rel > 0.5 * history[history.len() - 2]
                && phi <= settings.constraint_tolerance
            {
                converged = true;
                break;
            }
            if need_k {
                let start = Instant::now();
                let state = State {
                    q: &q1,
                    v: &v1_full,
                    loading: Loading::At(t1),
                };
                let vals = newton_values(
                    &cx,
                    &state,
                    t1,
                    &l1,
                    &qdd1,
                    Some(&smass),
                    &k_values,
                    &rows1,
                    Coefficients {
                        c_m: 1.0,
                        c_k: c_acc * beta * ht * ht,
                        c_d: c_acc * gamma * ht,
                    },
                    std::mem::take(&mut newton_buffer),
                );
                prof.tangent_s += since(start);
                let mut diagonal = vec![0.0; n_q];
                for ((r, c), x) in pat.pairs().zip(&vals) {
                    if r == c && r < n_q {
                        diagonal[r] += x;
                    }
                }
                let c_k = c_acc * beta * ht * ht;
                let floor = norm2(
                    &(0..n_q)
                        .map(|j| {
                            f64::EPSILON * q1[pat.coordinate_of[j]].abs() * diagonal[j].abs() / c_k
                        })
                        .collect::<Vec<_>>(),
                );
                // The factor being replaced lends its storage to the new one.
                let recycled = factor.take().or(spare.take());
                let formed = factor_of(&vals, ht, recycled, &mut prof.factor_s);
                newton_buffer = vals;
                match formed {
                    Some(f) => factor = Some(StepFactor { floor, ..f }),
                    None => {
                        reason = "the Newton matrix is singular".to_string();
                        break;
                    }
                }
                jacobians += 1;
                fresh = true;
            }
            r.extend(rows1.iter().map(|row| row.value / (beta * ht * ht)));
            let fct = factor.as_ref().expect("formed above");
            let start = Instant::now();
            // Once a fresh matrix has failed to reduce the residual, no LU for this step.
            let eta = match settings.step_control {
                Some(_) => CONTROLLED_SOLVE_TOLERANCE,
                None => NEWTON_SOLVE_TOLERANCE,
            };
            // A diverging iterate's matrix is not worth an LU: the step is halved instead.
            let d = fct
                .factor
                .solve_within(r, eta, fresh_stalls == 0 && !diverging);
            prof.solve_s += since(start);
            // (f64::max drops a NaN, so a failed solve is caught here, not by `inc`.)
            if d.iter().any(|x| !x.is_finite()) {
                reason = if fresh_stalls > 0 || diverging {
                    "the Newton matrix of a diverging iterate could not be solved".to_string()
                } else {
                    "the Newton increment is not finite".to_string()
                };
                break;
            }
            let (mut inc, mut inc_squares): (f64, f64) = (0.0, 0.0);
            for (j, w) in weights.iter().enumerate() {
                let dq = w * d[j];
                inc = inc.max(dq.abs());
                inc_squares += dq * dq;
            }
            let inc_rms = (inc_squares / n_q.max(1) as f64).sqrt();
            if !inc.is_finite() {
                reason = "the Newton increment is not finite".to_string();
                break;
            }
            // Keep the matrix while it contracts by half and is predicted to reach the
            // tolerance within the iteration budget at its rate θ; refresh it otherwise.
            let theta = inc / last_inc;
            // Error-controlled steps: Newton has converged when the position error left,
            // estimated from the contraction as θ/(1 − θ)·|Δq|_rms, is a tenth of the local
            // error allowed (the increment test of DASSL and IDA); the next residual is
            // still evaluated at the updated iterate.
            let increment_target = settings
                .step_control
                .as_ref()
                .map(|c| INCREMENT_SHARE * c.local_error);
            if let Some(target) = increment_target {
                increment_converged =
                    theta > 0.0 && theta < 1.0 && inc_rms * theta / (1.0 - theta) <= target;
            }
            // The residual at the updated iterate is not needed when the step is accepted
            // there anyway: with step control the increment test accepts it; with fixed
            // steps a matrix kept since the last iteration, contracting the residual and the
            // increments at ρ < ½, is predicted to leave ρ·rel, accepted when below half the
            // tolerance (the residual test then would pass unless the rate jumps).
            let residual_rate = match history.len() {
                n if n >= 2 && !fresh => history[n - 1] / history[n - 2],
                _ => f64::INFINITY,
            };
            let rate = residual_rate.max(theta);
            accepted = match increment_target {
                Some(_) => increment_converged,
                None => it > 0 && rate < 0.5 && rate * rel <= 0.5 * fixed_tol,
            };
            let remaining = match increment_target {
                _ if !(theta > 0.0 && theta < 1.0) => 0.0,
                Some(target) => (target / inc_rms).ln().min(0.0) / theta.ln(),
                None => (fixed_tol / rel).ln() / theta.ln(),
            };
            let budget = settings.max_iterations.saturating_sub(STALE_MARGIN) as f64;
            // With the increment test a slowly contracting matrix is kept while the
            // iterations it still needs cost less than a new one (tangent, factorization and
            // the iteration after it); fixed steps refresh above θ = ½.
            let slow = match increment_target {
                Some(_) => theta > SLOW_RATE || remaining > REFRESH_COST,
                None => theta > 0.5,
            };
            if !fresh && (slow || (it + 1) as f64 + remaining > budget) {
                spare = factor.take();
            }
            // The update: Anderson-accelerated while the matrix is kept, plain with a new
            // matrix and at an iterate accepted on the plain update's prediction.
            if fresh || accepted {
                anderson.reset();
            }
            let x: Vec<f64> = qdd1.iter().chain(&l1).copied().collect();
            let minus_d: Vec<f64> = d.iter().map(|x| -x).collect();
            let update = match accepted {
                true => minus_d,
                false => anderson.update(&x, &minus_d, &weights),
            };
            for (x, u) in qdd1.iter_mut().chain(l1.iter_mut()).zip(&update) {
                *x += u;
            }
            diverging = theta > 1.0 && rel > 1e-2;
            last_inc_fresh = fresh;
            fresh = false;
            last_inc = inc;
        }
        let budget = 50 * ((settings.t_end / h0).ceil() as usize + 1);
        if !converged || steps + halvings > budget {
            spare = factor.take().or(spare);
            if converged {
                end = RunEnd::Failed(DynamicError::StepBudget {
                    time: t,
                    step: ht,
                    steps,
                    halvings,
                    budget,
                    residual: history.last().copied().unwrap_or(0.0),
                });
                break;
            }
            if ht * 0.5 < settings.min_step {
                end = RunEnd::Failed(DynamicError::NoConvergence {
                    time: t,
                    step: ht,
                    min_step: settings.min_step,
                    reason,
                    worst: describe_worst(system, &pat, &worst),
                    history,
                });
                break;
            }
            h = 0.5 * ht;
            halvings += 1;
            let cause = format!("{}; at {}", reason, worst_owner(system, &pat, &worst));
            *prof.halvings_by_cause.entry(cause).or_insert(0) += 1;
            continue;
        }
        // Residual evaluations, counting the check an early acceptance made unnecessary.
        let evaluations = history.len() + usize::from(accepted);
        let a1: Vec<f64> = (0..n_q).map(|j| c_acc * qdd1[j] + a_off[j]).collect();
        let mut grow = false;
        if let Some(control) = &settings.step_control {
            let ratio =
                step_control::error_ratio(beta, ht, &a, &a1, length_scale, control.local_error);
            if ratio > 1.0 && 0.5 * ht >= settings.min_step {
                spare = factor.take().or(spare);
                h = 0.5 * ht;
                halvings += 1;
                let cause = "the local error estimate is above local_error".to_string();
                *prof.halvings_by_cause.entry(cause).or_insert(0) += 1;
                continue;
            }
            grow = ratio <= step_control::GROW_BELOW;
        }
        let mut v1: Vec<f64> = (0..n_q).map(|j| v_pred[j] + gamma * ht * a1[j]).collect();
        if settings.project_velocities && n_c > 0 {
            let start = Instant::now();
            // Mass-orthogonal projection onto Φ_q q̇ + Φ_t = 0:
            // [[M, Φ_qᵀ], [Φ_q, 0]][Δv; μ] = [0; −Φ_q v − Φ_t], skipped while the
            // violation is within a tenth of the constraint tolerance (per second).
            // Through the constant mass (MassSchur) when it applies, else the whole matrix.
            let violation = constraint_rates(&rows1, &v1_full);
            if max_abs(violation.iter().copied()) > 0.1 * settings.constraint_tolerance {
                let g: Vec<f64> = violation.iter().map(|x| -x).collect();
                let zero = vec![0.0; n_q];
                let through_mass = schur.as_ref().and_then(|s| {
                    s.solve(system, &pat, &q1, &rows1, first_normalization, &zero, &g)
                });
                let dv = through_mass.map(|(dv, _)| dv).or_else(|| {
                    let mut kkt = pat.mass_constraint_values(system, &q1, &smass, &rows1);
                    let mut rhs = [zero, g].concat();
                    pat.augment_normalizations(
                        system,
                        &q1,
                        first_normalization,
                        &mut kkt,
                        &mut rhs,
                    );
                    projection = factor_of(&kkt, 0.0, projection.take(), &mut prof.factor_s);
                    projection.as_ref().map(|f| f.factor.solve(rhs))
                });
                if let Some(dv) = dv {
                    for j in 0..n_q {
                        v1[j] += dv[j];
                        v1_full[pat.coordinate_of[j]] = v1[j];
                    }
                    system
                        .structural
                        .reduction
                        .fill_dependent_rates(&mut v1_full);
                }
            }
            prof.projection_s += since(start);
        }
        // Work of the applied loads (trapezoidal); gravity on bodies is a potential.
        let fe1 = free_external(&cx, t1, &q1, &v1_full);
        for (j, &c) in pat.coordinate_of.iter().enumerate() {
            work += 0.5 * (fe0[j] + fe1[j]) * (q1[c] - q[c]);
        }
        fe0 = fe1;
        a = a1;
        qdd = qdd1;
        lambda = l1;
        q = q1;
        v = v1;
        v_full = v1_full;
        f0 = f1;
        t = t1;
        steps += 1;
        prof.largest_step_s = prof.largest_step_s.max(ht);
        prof.smallest_step_s = if steps == 1 {
            ht
        } else {
            prof.smallest_step_s.min(ht)
        };
        match &settings.step_control {
            None => {
                if h < h0 && evaluations <= 4 {
                    h = (2.0 * h).min(h0);
                }
            }
            // Only a full planned step that Newton solved easily grows the next one, and
            // only from a time on the doubled step's ladder.
            Some(control) => {
                if grow
                    && ht >= h * (1.0 - 1e-12)
                    && evaluations <= settings.max_iterations / 2
                    && 2.0 * h <= control.max_step * (1.0 + 1e-12)
                    && step_control::on_ladder(t, 2.0 * h)
                {
                    h *= 2.0;
                }
            }
        }
        let (phi, phid) = violations(&q, &v_full, t);
        max_phi = max_phi.max(phi);
        max_phid = max_phid.max(phid);
        let record = match settings.output_interval {
            None => true,
            Some(dt) => t >= next_output - 1e-9 * dt || t >= settings.t_end - 1e-12,
        };
        if record {
            if let Some(dt) = settings.output_interval {
                while next_output <= t + 1e-9 * dt {
                    next_output += dt;
                }
            }
            let start = Instant::now();
            let counts = (iterations, jacobians);
            samples.push(sample(t, &q, &v_full, &v, work, (phi, phid), counts));
            prof.sample_s += since(start);
        }
        if !control(t / settings.t_end) && t < settings.t_end - 1e-12 * settings.t_end {
            end = RunEnd::Interrupted { time: t };
            break;
        }
    }
    // A run cut short keeps its last completed step as its last sample.
    if end != RunEnd::Completed && samples.last().is_some_and(|s| s.t < t) {
        let (violation, counts) = (violations(&q, &v_full, t), (iterations, jacobians));
        samples.push(sample(t, &q, &v_full, &v, work, violation, counts));
    }
    let _ = (n_c, lambda);
    let stats = pat.solver_stats();
    let count = |c: &std::sync::atomic::AtomicUsize| c.load(std::sync::atomic::Ordering::Relaxed);
    prof.factorizations = count(&stats.factorizations);
    prof.solves = count(&stats.solves);
    prof.krylov_iterations = count(&stats.krylov_iterations);
    prof.lu_fallbacks = count(&stats.lu_fallbacks);
    prof.unchecked_solves = count(&stats.unchecked_solves);
    Ok(DynamicSolution {
        profile: prof,
        samples,
        q,
        v: v_full,
        steps,
        newton_iterations: iterations,
        jacobian_evaluations: jacobians,
        step_halvings: halvings,
        max_position_violation: max_phi,
        max_velocity_violation: max_phid,
        end,
    })
}
