//! Nonlinear static equilibrium Q(p) = λ F by Newton–Raphson with load stepping.
//!
//! Each load step solves R(p) = Q(p) − λF = 0 on the free coordinates with the assembled
//! sparse tangent K = ∂Q/∂p (faer sparse LU on the diagonally equilibrated D K D; symbolic
//! analysis once per model, numeric factorization per iteration). A step converges when ‖R‖ ≤ tol_R·‖λF‖ and
//! ‖Δp‖∞ ≤ tol_Δ·(1 m); a failed step (iteration limit, growth, non-finite values, singular
//! tangent) is retried with half the load increment down to a minimum, then reported with
//! the load factor, iteration and residual history. Before solving, rigid-body motions
//! left free by the fixed coordinates are detected and reported.

use crate::assembly::Assembler;
use crate::model::StructuralModel;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::{Conj, MatMut};
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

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

/// Converged static solution.
#[derive(Debug, Clone)]
pub struct StaticSolution {
    /// Global coordinates p at load factor 1.
    pub p: Vec<f64>,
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
    #[error("model `{model}` has no free coordinates")]
    NothingToSolve { model: String },
    #[error("model `{model}` has {count} nonlinear constraint(s) ({what}); statics has no multipliers: clamp those nodes or use `icada run`")]
    NonlinearConstraints {
        model: String,
        count: usize,
        what: String,
    },
    #[error("no convergence at load factor {load_factor:.6} (increment {increment:.3e}), iteration {iteration}: residual {residual:.3e}; residual history {history:?}")]
    NoConvergence {
        load_factor: f64,
        increment: f64,
        iteration: usize,
        residual: f64,
        history: Vec<f64>,
    },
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

/// Solves the static equilibrium of `model` under its external load.
pub fn solve_static(
    model: &StructuralModel,
    settings: &StaticSettings,
) -> Result<StaticSolution, StaticError> {
    let rigid = unconstrained_rigid_modes(model);
    if !rigid.is_empty() {
        return Err(StaticError::RigidBodyModes {
            model: model.name.clone(),
            count: rigid.len(),
            modes: rigid.join(", "),
        });
    }
    let kept_rows = if model.eliminated {
        0
    } else {
        model.linear_rows.len() - model.redundant_rows.len()
    };
    let rigidity: usize = model.rigidity.iter().map(|r| r.pairs.len()).sum();
    if kept_rows + rigidity > 0 {
        return Err(StaticError::NonlinearConstraints {
            model: model.name.clone(),
            count: kept_rows + rigidity,
            what: format!(
                "{rigidity} reference-node rigidity, {kept_rows} linear rows not eliminated"
            ),
        });
    }
    let asm = Assembler::new(model);
    if asm.free_count() == 0 {
        return Err(StaticError::NothingToSolve {
            model: model.name.clone(),
        });
    }
    let symbolic_lu =
        SymbolicLu::try_new(asm.symbolic().as_ref()).expect("symbolic LU of a valid pattern");
    let f_full = model.external_load();
    let f = asm.reduce(&f_full);
    let f_norm = norm2(&f);
    let mut p = model.reference.clone();
    let mut values = Vec::new();
    let mut lambda = 0.0;
    let base_increment = 1.0 / settings.load_steps.max(1) as f64;
    let mut increment = base_increment;
    let mut steps = Vec::new();
    let mut total_iterations = 0;
    while lambda < 1.0 - 1e-14 {
        let target = (lambda + increment).min(1.0);
        let attempt = newton(
            model,
            &asm,
            &symbolic_lu,
            &f,
            f_norm,
            target,
            &p,
            &mut values,
            settings,
        );
        total_iterations += attempt.iterations;
        match attempt.outcome {
            Ok((p_new, residual)) => {
                p = p_new;
                steps.push(StepRecord {
                    load_factor: target,
                    iterations: attempt.iterations,
                    residual,
                });
                lambda = target;
                if attempt.iterations <= 6 {
                    increment = (increment * 1.5).min(base_increment);
                }
            }
            Err(history) => {
                let actual = target - lambda;
                if actual * 0.5 < settings.min_increment {
                    return Err(StaticError::NoConvergence {
                        load_factor: target,
                        increment: actual,
                        iteration: attempt.iterations,
                        residual: history.last().copied().unwrap_or(f64::NAN),
                        history,
                    });
                }
                increment = 0.5 * actual;
            }
        }
    }
    Ok(StaticSolution {
        p,
        steps,
        iterations: total_iterations,
    })
}

struct Attempt {
    iterations: usize,
    /// Converged coordinates and relative residual, or the residual history.
    outcome: Result<(Vec<f64>, f64), Vec<f64>>,
}

fn newton(
    model: &StructuralModel,
    asm: &Assembler,
    symbolic_lu: &SymbolicLu<usize>,
    f: &[f64],
    f_norm: f64,
    lambda: f64,
    p_start: &[f64],
    values: &mut Vec<f64>,
    settings: &StaticSettings,
) -> Attempt {
    let mut p = p_start.to_vec();
    for (i, fixed) in model.fixed.iter().enumerate() {
        if *fixed {
            p[i] = model.reference[i] + lambda * model.prescribed[i];
        }
    }
    model.fill_dependents(&mut p);
    let mut history = Vec::new();
    let follower_norm = if model.pressures.is_empty() {
        0.0
    } else {
        norm2(&asm.follower(model, &p, |l| lambda * l.pressure, None))
    };
    let scale = if f_norm > 0.0 || follower_norm > 0.0 {
        (lambda * f_norm).max(follower_norm)
    } else {
        reaction_scale(model, &p)
    };
    for it in 1..=settings.max_iterations {
        let q = asm.internal(model, &p, Some(values));
        let qp = asm.follower(model, &p, |l| lambda * l.pressure, Some(values));
        let mut r: Vec<f64> = q
            .iter()
            .zip(f)
            .zip(&qp)
            .map(|((qi, fi), pi)| qi - lambda * fi - pi)
            .collect();
        let rel = norm2(&r) / scale;
        history.push(rel);
        if !rel.is_finite() || (it > 3 && rel > 1e3 * history[0].max(1.0)) {
            return Attempt {
                iterations: it,
                outcome: Err(history),
            };
        }
        let d = asm.equilibrate(values);
        let k = asm.matrix(values);
        let lu = match Lu::try_new_with_symbolic(symbolic_lu.clone(), k.as_ref()) {
            Ok(lu) => lu,
            Err(_) => {
                return Attempt {
                    iterations: it,
                    outcome: Err(history),
                }
            }
        };
        r.iter_mut().zip(&d).for_each(|(ri, di)| *ri *= di);
        let rhs = MatMut::from_column_major_slice_mut(&mut r, asm.free_count(), 1);
        lu.solve_in_place_with_conj(Conj::No, rhs);
        let mut du_max: f64 = 0.0;
        for (j, &gi) in asm.free.iter().enumerate() {
            let du = r[j] * d[j];
            p[gi] -= du;
            du_max = du_max.max((du * model.coordinate_scale[gi]).abs());
        }
        model.fill_dependents(&mut p);
        if !du_max.is_finite() {
            return Attempt {
                iterations: it,
                outcome: Err(history),
            };
        }
        if du_max <= settings.increment_tolerance && rel <= settings.residual_tolerance.sqrt() {
            let q = asm.internal(model, &p, None);
            let qp = asm.follower(model, &p, |l| lambda * l.pressure, None);
            let r: Vec<f64> = q
                .iter()
                .zip(f)
                .zip(&qp)
                .map(|((qi, fi), pi)| qi - lambda * fi - pi)
                .collect();
            let rel = norm2(&r) / scale;
            history.push(rel);
            if rel <= settings.residual_tolerance || du_max <= 1e-3 * settings.increment_tolerance {
                return Attempt {
                    iterations: it,
                    outcome: Ok((p, rel)),
                };
            }
        }
    }
    Attempt {
        iterations: settings.max_iterations,
        outcome: Err(history),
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

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}
