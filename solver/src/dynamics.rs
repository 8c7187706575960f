//! Implicit structural dynamics M ä + Q(q) = F(t) on the free coordinates by the HHT-α
//! method (Hilber, Hughes & Taylor 1977), with the ANCF constant mass matrix.
//!
//! Newmark update with β = (1−α)²/4, γ = ½ − α, α ∈ [−⅓, 0] (α = 0: trapezoidal rule):
//! q₁ = q₀ + h v₀ + h²[(½−β) a₀ + β a₁], v₁ = v₀ + h[(1−γ) a₀ + γ a₁]; the equilibrium
//! r(a₁) = M a₁ + (1+α)(Q(q₁) − F₁) − α(Q(q₀) − F₀) = 0 is solved for a₁ by Newton with the
//! iteration matrix M + (1+α)βh² K (sparse LU, symbolic analysis once). Modified Newton keeps
//! the factorization across iterations and steps while the increments contract by at least
//! half per iteration, and refreshes it otherwise; a step that still fails is halved down to
//! `min_step`, then reported with the time, step size and residual history. The initial
//! acceleration is consistent: M a₀ = F(0) − Q(q₀).

use crate::assembly::Assembler;
use crate::model::StructuralModel;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::{Conj, MatMut};

/// Integrator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicSettings {
    pub t_end: f64,
    pub step: f64,
    /// HHT α ∈ [−⅓, 0].
    pub alpha: f64,
    /// Sampling interval of the recorded history (every step when `None`).
    pub output_interval: Option<f64>,
    /// Relative residual tolerance.
    pub tolerance: f64,
    pub max_iterations: usize,
    pub min_step: f64,
}

impl Default for DynamicSettings {
    fn default() -> Self {
        DynamicSettings {
            t_end: 1.0,
            step: 1e-3,
            alpha: -0.05,
            output_interval: None,
            tolerance: 1e-8,
            max_iterations: 20,
            min_step: 1e-9,
        }
    }
}

/// One recorded sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    pub t: f64,
    /// Probe positions, in model probe order (m).
    pub probes: Vec<Vec<f64>>,
    /// Kinetic energy ½ vᵀ M v (J).
    pub kinetic_energy: f64,
    /// Strain energy (J), when the formulation derives from one.
    pub strain_energy: Option<f64>,
    /// Work of the external forces since t = 0 (J), trapezoidal in time.
    pub external_work: f64,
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
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicError {
    #[error("model `{model}` has no free coordinates")]
    NothingToSolve { model: String },
    #[error(
        "the mass matrix of model `{model}` is singular (a free coordinate carries no inertia)"
    )]
    SingularMass { model: String },
    #[error("no convergence at t = {time:.6} s with step {step:.3e} s (minimum {min_step:.1e} s); residual history {history:?}")]
    NoConvergence {
        time: f64,
        step: f64,
        min_step: f64,
        history: Vec<f64>,
    },
}

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

struct Factor {
    lu: Lu<usize, f64>,
    scale: Vec<f64>,
    /// Step size the iteration matrix was formed with.
    h: f64,
}

/// Integrates `model` from rest at its reference configuration.
pub fn solve_dynamic(
    model: &StructuralModel,
    settings: &DynamicSettings,
) -> Result<DynamicSolution, DynamicError> {
    let asm = Assembler::new(model);
    let nf = asm.free_count();
    if nf == 0 {
        return Err(DynamicError::NothingToSolve {
            model: model.name.clone(),
        });
    }
    let symbolic =
        SymbolicLu::try_new(asm.symbolic().as_ref()).expect("symbolic LU of a valid pattern");
    let mass = asm.mass_values(model);
    let (alpha, h0) = (settings.alpha, settings.step);
    let beta = 0.25 * (1.0 - alpha) * (1.0 - alpha);
    let gamma = 0.5 - alpha;

    let mut q = model.reference.clone();
    for (i, fixed) in model.fixed.iter().enumerate() {
        if *fixed {
            q[i] += model.prescribed[i];
        }
    }
    let free_of = |full: &[f64]| -> Vec<f64> { asm.free.iter().map(|&i| full[i]).collect() };
    let mut v = vec![0.0; nf];
    let mut values = Vec::new();
    let mut qint = asm.internal(model, &q, None);
    let mut fext = free_of(&model.external_load_at(0.0));
    // Consistent initial acceleration M a₀ = F − Q.
    let mut a: Vec<f64> = fext.iter().zip(&qint).map(|(f, qi)| f - qi).collect();
    {
        let mut mv = mass.clone();
        let d = asm.equilibrate(&mut mv);
        let lu = Lu::try_new_with_symbolic(symbolic.clone(), asm.matrix(&mv).as_ref()).map_err(
            |_| DynamicError::SingularMass {
                model: model.name.clone(),
            },
        )?;
        a.iter_mut().zip(&d).for_each(|(x, di)| *x *= di);
        lu.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut a, nf, 1));
        a.iter_mut().zip(&d).for_each(|(x, di)| *x *= di);
        if a.iter().any(|x| !x.is_finite()) {
            return Err(DynamicError::SingularMass {
                model: model.name.clone(),
            });
        }
    }
    let mass_times = |x: &[f64]| -> Vec<f64> { asm.multiply(&mass, x) };
    let kinetic = |v: &[f64]| 0.5 * v.iter().zip(mass_times(v)).map(|(a, b)| a * b).sum::<f64>();

    let mut samples = vec![Sample {
        t: 0.0,
        probes: model
            .probes
            .iter()
            .map(|p| model.probe_position(p, &q))
            .collect(),
        kinetic_energy: 0.0,
        strain_energy: model.strain_energy(&q),
        external_work: 0.0,
    }];
    let mut work = 0.0;
    let mut next_output = settings.output_interval.unwrap_or(0.0);
    let mut t = 0.0;
    let mut h = h0;
    let mut factor: Option<Factor> = None;
    let (mut steps, mut iterations, mut jacobians, mut halvings) = (0, 0, 0, 0);
    while t < settings.t_end - 1e-12 * settings.t_end {
        let h_try = h.min(settings.t_end - t);
        let t1 = t + h_try;
        let f1 = free_of(&model.external_load_at(t1));
        let q_pred: Vec<f64> = (0..nf)
            .map(|j| q[asm.free[j]] + h_try * v[j] + h_try * h_try * (0.5 - beta) * a[j])
            .collect();
        let old_term: Vec<f64> = (0..nf).map(|j| alpha * (qint[j] - fext[j])).collect();
        let mut a1 = a.clone();
        let mut q1 = q.clone();
        let mut history = Vec::new();
        let mut converged = false;
        let mut last_increment = f64::INFINITY;
        let mut fresh = false;
        let scale_ref = norm2(&f1)
            .max(norm2(&qint))
            .max(norm2(&mass_times(&a)))
            .max(f64::MIN_POSITIVE);
        for it in 0..settings.max_iterations {
            for j in 0..nf {
                q1[asm.free[j]] = q_pred[j] + beta * h_try * h_try * a1[j];
            }
            let need_k = factor
                .as_ref()
                .is_none_or(|f| (f.h - h_try).abs() > 1e-14 * h_try);
            let qi = asm.internal(model, &q1, need_k.then_some(&mut values));
            iterations += 1;
            let ma = mass_times(&a1);
            let mut r: Vec<f64> = (0..nf)
                .map(|j| ma[j] + (1.0 + alpha) * (qi[j] - f1[j]) - old_term[j])
                .collect();
            let rel = norm2(&r) / scale_ref;
            history.push(rel);
            if !rel.is_finite() {
                break;
            }
            if rel <= settings.tolerance && it > 0 {
                converged = true;
                qint = qi;
                break;
            }
            if need_k {
                let c = (1.0 + alpha) * beta * h_try * h_try;
                let mut s: Vec<f64> = mass.iter().zip(&values).map(|(m, k)| m + c * k).collect();
                let d = asm.equilibrate(&mut s);
                match Lu::try_new_with_symbolic(symbolic.clone(), asm.matrix(&s).as_ref()) {
                    Ok(lu) => {
                        factor = Some(Factor {
                            lu,
                            scale: d,
                            h: h_try,
                        })
                    }
                    Err(_) => break,
                }
                jacobians += 1;
                fresh = true;
            }
            let fct = factor.as_ref().expect("factor formed above");
            r.iter_mut().zip(&fct.scale).for_each(|(x, di)| *x *= di);
            fct.lu.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut r, nf, 1),
            );
            let mut inc: f64 = 0.0;
            for j in 0..nf {
                let da = r[j] * fct.scale[j];
                a1[j] -= da;
                inc = inc
                    .max((beta * h_try * h_try * da * model.coordinate_scale[asm.free[j]]).abs());
            }
            if !inc.is_finite() {
                break;
            }
            // Modified Newton: refresh the iteration matrix when contraction is poor.
            if inc > 0.5 * last_increment && !fresh {
                factor = None;
            }
            fresh = false;
            last_increment = inc;
            if inc <= 1e-14 {
                // Increment at round-off: accept if the residual is small.
                for j in 0..nf {
                    q1[asm.free[j]] = q_pred[j] + beta * h_try * h_try * a1[j];
                }
                let qi = asm.internal(model, &q1, None);
                let ma = mass_times(&a1);
                let rr: Vec<f64> = (0..nf)
                    .map(|j| ma[j] + (1.0 + alpha) * (qi[j] - f1[j]) - old_term[j])
                    .collect();
                let rel = norm2(&rr) / scale_ref;
                history.push(rel);
                if rel <= settings.tolerance.sqrt() {
                    converged = true;
                    qint = qi;
                    break;
                }
            }
        }
        if !converged {
            factor = None;
            if h_try * 0.5 < settings.min_step {
                return Err(DynamicError::NoConvergence {
                    time: t,
                    step: h_try,
                    min_step: settings.min_step,
                    history,
                });
            }
            h = 0.5 * h_try;
            halvings += 1;
            continue;
        }
        for j in 0..nf {
            v[j] += h_try * ((1.0 - gamma) * a[j] + gamma * a1[j]);
            let i = asm.free[j];
            work += 0.5 * (fext[j] + f1[j]) * (q1[i] - q[i]);
        }
        a = a1;
        q = q1;
        fext = f1;
        t = t1;
        steps += 1;
        if h < h0 && history.len() <= 4 {
            h = (2.0 * h).min(h0);
        }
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
            samples.push(Sample {
                t,
                probes: model
                    .probes
                    .iter()
                    .map(|p| model.probe_position(p, &q))
                    .collect(),
                kinetic_energy: kinetic(&v),
                strain_energy: model.strain_energy(&q),
                external_work: work,
            });
        }
    }
    let mut v_full = vec![0.0; model.coordinate_count()];
    for (j, &i) in asm.free.iter().enumerate() {
        v_full[i] = v[j];
    }
    Ok(DynamicSolution {
        samples,
        q,
        v: v_full,
        steps,
        newton_iterations: iterations,
        jacobian_evaluations: jacobians,
        step_halvings: halvings,
    })
}
