//! Implicit dynamics settings and results. The
//! integrator itself (index-3 generalized-α in the Arnold–Brüls form, HHT-α when α_m = 0,
//! with rigid bodies and joints) is [`crate::multibody::integrator`], whose module doc
//! states the method; a structural model is a system without bodies. Settings: HHT
//! α ∈ [−⅓, 0] (the force weight α_f = −α; α = 0 is the trapezoidal rule) and the inertia
//! weight α_m (0 for HHT; from ρ∞ for generalized-α).

use serde::{Deserialize, Serialize};

/// Integrator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicSettings {
    pub t_end: f64,
    pub step: f64,
    /// HHT α ∈ [−⅓, 0]: the force weight α_f = −α of the generalized-α scheme.
    pub alpha: f64,
    /// Inertia weight α_m of the generalized-α scheme (0 for HHT).
    pub alpha_m: f64,
    /// Sampling interval of the recorded history (every step when `None`).
    pub output_interval: Option<f64>,
    /// Relative residual tolerance.
    pub tolerance: f64,
    /// Largest accepted constraint violation |Φ| at convergence (m, –).
    pub constraint_tolerance: f64,
    pub max_iterations: usize,
    pub min_step: f64,
    /// Project velocities onto the velocity constraints after each step.
    pub project_velocities: bool,
    /// Keep the full structural coordinates p in every sample.
    pub record_coordinates: bool,
    /// Error-controlled step size ([`crate::multibody::integrator`]); fixed steps when `None`.
    pub step_control: Option<StepControl>,
    /// Iterates mixed by the Anderson acceleration of modified Newton
    /// ([`crate::multibody::integrator`]); 0 takes the plain updates.
    pub anderson_depth: usize,
}

/// The step follows a local error estimate: halved when the estimate exceeds the
/// tolerance, doubled while it is far below, between `min_step` and `max_step`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepControl {
    /// Root-mean-square local position error per step (m).
    pub local_error: f64,
    /// Largest step (s).
    pub max_step: f64,
}

impl Default for DynamicSettings {
    fn default() -> Self {
        DynamicSettings {
            t_end: 1.0,
            step: 1e-3,
            alpha: -0.05,
            alpha_m: 0.0,
            output_interval: None,
            tolerance: 1e-8,
            constraint_tolerance: 1e-10,
            max_iterations: 20,
            min_step: 1e-9,
            project_velocities: true,
            record_coordinates: false,
            step_control: None,
            anderson_depth: 5,
        }
    }
}

/// One recorded sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Probe positions, in model probe order (m).
    pub probes: Vec<Vec<f64>>,
    /// Probe velocities (m/s).
    pub probe_velocities: Vec<Vec<f64>>,
    /// Newton iterations and Jacobian evaluations since t = 0.
    pub iterations: usize,
    pub jacobians: usize,
    /// Rigid-body coordinates [r, θ] per body.
    pub bodies: Vec<Vec<f64>>,
    /// Velocity of each body's frame origin (world, m/s).
    pub velocities: Vec<[f64; 3]>,
    /// Body angular velocity ω' (body frame, rad/s) per body.
    pub angular_velocities: Vec<[f64; 3]>,
    /// Angular momentum about the centre of mass, world frame (kg m²/s) per body.
    pub angular_momenta: Vec<[f64; 3]>,
    /// Kinetic energy ½ vᵀ M v (J).
    pub kinetic_energy: f64,
    /// Strain energy (J), when the formulation derives from one.
    pub strain_energy: Option<f64>,
    /// Gravitational potential energy of the rigid bodies (J).
    pub potential_energy: f64,
    /// Work of the applied loads (ANCF loads, pressures, joint drives) since t = 0 (J),
    /// trapezoidal in time.
    pub external_work: f64,
    /// max |Φ| and max |Φ_q q̇| of the constraints at this sample.
    pub position_violation: f64,
    pub velocity_violation: f64,
    /// Structural coordinates p (when `record_coordinates` is set; empty otherwise).
    pub coordinates: Vec<f64>,
    /// What each contact set carries.
    pub contacts: Vec<crate::contact::ContactSummary>,
}

/// Result of a run.
#[derive(Debug, Clone)]
pub struct DynamicSolution {
    pub samples: Vec<Sample>,
    /// Final coordinates and velocities.
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub steps: usize,
    pub newton_iterations: usize,
    pub jacobian_evaluations: usize,
    pub step_halvings: usize,
    /// Largest |Φ| and |Φ_q q̇| over the run.
    pub max_position_violation: f64,
    pub max_velocity_violation: f64,
    /// Where the run's time went.
    pub profile: RunProfile,
    /// Whether the run reached its end time; the samples and the final state are those of
    /// the last completed step either way.
    pub end: RunEnd,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    Completed,
    /// Stopped by the caller (Ctrl-C) after the step that reached this time.
    Interrupted {
        time: f64,
    },
    /// A step failed after the last completed one.
    Failed(DynamicError),
}

/// Wall time (s) of a run's parts and the linear solver's work.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunProfile {
    /// Residual evaluations without a tangent.
    pub residual_s: f64,
    /// Residual evaluations that also formed the force terms' tangent, and the assembly of
    /// the Newton matrix.
    pub tangent_s: f64,
    /// Numeric factorizations (Newton and projection matrices).
    pub factor_s: f64,
    /// Linear solves.
    pub solve_s: f64,
    /// Velocity projections (their factorizations and solves included).
    pub projection_s: f64,
    /// Recorded samples (energies, probes, contact summaries).
    pub sample_s: f64,
    pub residuals: usize,
    pub tangents: usize,
    pub factorizations: usize,
    pub solves: usize,
    /// GMRES iterations and sparse-LU fallbacks of the solves ([`crate::linear`]).
    pub krylov_iterations: usize,
    pub lu_fallbacks: usize,
    /// Newton solves by a factor known to solve its matrix directly, returned without the
    /// residual check.
    #[serde(default)]
    pub unchecked_solves: usize,
    /// Step halvings by why Newton stopped and where its worst equation was (a mesh, body
    /// or constraint): where a run spends its extra steps.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub halvings_by_cause: std::collections::BTreeMap<String, usize>,
    /// Smallest and largest accepted step (s).
    #[serde(default)]
    pub smallest_step_s: f64,
    #[serde(default)]
    pub largest_step_s: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicError {
    #[error("model `{model}` has no free coordinates")]
    NothingToSolve { model: String },
    #[error(
        "the mass matrix of model `{model}` is singular (a free coordinate carries no inertia)"
    )]
    SingularMass { model: String },
    #[error("no convergence at t = {time:.6} s with step {step:.3e} s (minimum {min_step:.1e} s): {reason}; {worst}; residual history {history:?}")]
    NoConvergence {
        time: f64,
        step: f64,
        min_step: f64,
        /// Why the last Newton iteration stopped.
        reason: String,
        /// The equation with the largest residual at the last iterate and its entity.
        worst: String,
        history: Vec<f64>,
    },
    #[error("gave up at t = {time:.6} s with step {step:.3e} s: {halvings} step halvings in {steps} steps exceed the budget of {budget} steps (50 per step of the run); the last step converged (residual {residual:.3e}), so the step size keeps failing elsewhere: a smaller --dt, or a looser tolerance")]
    StepBudget {
        time: f64,
        step: f64,
        steps: usize,
        halvings: usize,
        budget: usize,
        residual: f64,
    },
}
