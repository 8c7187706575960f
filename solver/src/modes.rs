//! Natural modes of a structural model about its reference configuration.
//!
//! Linearized at p₀ (unstressed), on the independent coordinates q of the velocity
//! transformation p = B q: K_q φ = ω² M_q φ with M_q = Bᵀ M B and K_q = Bᵀ K B. Constraints
//! still kept with multipliers (reference-node rigidity, linear rows not eliminated) are
//! imposed through the null space N of their Jacobian G at p₀ (G N = 0, from the SVD), so the
//! problem solved is (Nᵀ K N) y = ω² (Nᵀ M N) y, φ = N y. It is reduced to a standard
//! symmetric one with the Cholesky factor of the mass, Nᵀ M N = L Lᵀ, A = L⁻¹ Nᵀ K N L⁻ᵀ, and
//! solved densely (faer). Rigid-body (zero-frequency) modes appear with |λ| at round-off,
//! at most [`RIGID_FRACTION`] of the largest |λ|: they are marked `rigid` and given ω = 0.

use crate::assembly::Assembler;
use crate::model::StructuralModel;
use crate::multibody::system::MultibodySystem;
use faer::{Mat, Side};

/// One mode.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Angular frequency ω (rad/s); negative eigenvalues (an unstable reference) give −√|λ|.
    pub omega: f64,
    /// f = ω / 2π (Hz).
    pub frequency: f64,
    /// Shape on the full structural coordinates p, mass-normalized (φᵀ M φ = 1).
    pub shape: Vec<f64>,
    /// A rigid-body (zero-frequency) mode: |λ| within round-off of 0 (ω and f are 0).
    pub rigid: bool,
}

/// |λ| ≤ this fraction of the largest |λ| is a zero eigenvalue: dense symmetric eigen
/// round-off is about ε‖A‖ = 2e-16 λ_max, so 1e-11 leaves a margin of 10⁴–10⁵.
pub const RIGID_FRACTION: f64 = 1e-11;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModesError {
    #[error("model `{model}` has no free coordinates")]
    NothingToSolve { model: String },
    #[error("the mass matrix of model `{model}` is not positive definite on the free coordinates")]
    SingularMass { model: String },
    #[error("model `{model}` has {count} unknowns; dense modal analysis is limited to {limit}")]
    TooLarge {
        model: String,
        count: usize,
        limit: usize,
    },
    #[error("eigenvalue solver failed for model `{model}`")]
    Eigen { model: String },
}

/// Largest reduced problem solved densely.
pub const DENSE_LIMIT: usize = 6000;

/// The `count` lowest modes of `model`.
pub fn modes(model: &StructuralModel, count: usize) -> Result<Vec<Mode>, ModesError> {
    let name = || model.name.clone();
    model.restart_tangent_counts();
    let asm = Assembler::new(model);
    let n = asm.free_count();
    if n == 0 {
        return Err(ModesError::NothingToSolve { model: name() });
    }
    if n > DENSE_LIMIT {
        return Err(ModesError::TooLarge {
            model: name(),
            count: n,
            limit: DENSE_LIMIT,
        });
    }
    let mut k_values = vec![0.0; asm.value_count()];
    let mut p = model.reference.clone();
    model.fill_dependents(&mut p);
    asm.internal(model, &p, Some(&mut k_values));
    let m_values = asm.mass_values(model);
    let dense = |values: &[f64]| {
        let mut a = Mat::<f64>::zeros(n, n);
        for (&(r, c), v) in asm.slots().iter().zip(values) {
            a[(r, c)] += v;
        }
        a
    };
    let (m, k) = (dense(&m_values), dense(&k_values));
    // Null space of the kept constraint rows at the reference.
    let system = MultibodySystem::structural_only(model.clone());
    let rows = system.constraint_rows(&p, &vec![0.0; p.len()], 0.0);
    let basis: Mat<f64> = if rows.is_empty() {
        Mat::identity(n, n)
    } else {
        let mut g = Mat::<f64>::zeros(rows.len(), n);
        for (i, row) in rows.iter().enumerate() {
            for &(c, x) in &row.jacobian {
                for &(j, coef) in &asm.expansion[c] {
                    g[(i, j)] += x * coef;
                }
            }
        }
        let svd = g.svd().map_err(|_| ModesError::Eigen { model: name() })?;
        let s = svd.S();
        let smax = (0..s.dim()).map(|i| s[i]).fold(0.0, f64::max);
        let rank = (0..s.dim()).filter(|&i| s[i] > 1e-10 * smax).count();
        let v = svd.V();
        Mat::from_fn(n, n - rank, |i, j| v[(i, rank + j)])
    };
    let nb = basis.ncols();
    let mr = basis.transpose() * &m * &basis;
    let kr = basis.transpose() * &k * &basis;
    let (values, vectors) = symmetric_generalized(&kr, &mr).map_err(|e| match e {
        GeneralizedError::SingularMass => ModesError::SingularMass { model: name() },
        GeneralizedError::Eigen => ModesError::Eigen { model: name() },
    })?;
    let shapes_q = &basis * vectors;
    let s = values;
    let largest = s.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut out = Vec::new();
    for i in 0..count.min(nb) {
        let lambda = s[i];
        let rigid = lambda.abs() <= RIGID_FRACTION * largest;
        let omega = if rigid {
            0.0
        } else {
            lambda.signum() * lambda.abs().sqrt()
        };
        let mut shape = vec![0.0; model.coordinate_count()];
        for (c, exp) in asm.expansion.iter().enumerate() {
            shape[c] = exp.iter().map(|&(j, coef)| coef * shapes_q[(j, i)]).sum();
        }
        out.push(Mode {
            omega,
            frequency: omega / (2.0 * std::f64::consts::PI),
            shape,
            rigid,
        });
    }
    Ok(out)
}

/// Why a generalized eigenproblem failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeneralizedError {
    SingularMass,
    Eigen,
}

/// K φ = λ M φ for symmetric K and positive-definite M (dense): M = L Lᵀ,
/// A = L⁻¹ K L⁻ᵀ (symmetrized), A y = λ y, φ = L⁻ᵀ y (M-orthonormal). Eigenvalues ascending.
pub fn symmetric_generalized(
    k: &Mat<f64>,
    m: &Mat<f64>,
) -> Result<(Vec<f64>, Mat<f64>), GeneralizedError> {
    let nb = m.nrows();
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| GeneralizedError::SingularMass)?;
    let l = llt.L();
    // L⁻¹ by forward substitution (the project's own few lines; L is dense lower triangular).
    let mut linv = Mat::<f64>::zeros(nb, nb);
    for col in 0..nb {
        for i in col..nb {
            let mut sum = if i == col { 1.0 } else { 0.0 };
            for j in col..i {
                sum -= l[(i, j)] * linv[(j, col)];
            }
            linv[(i, col)] = sum / l[(i, i)];
        }
    }
    let a = &linv * k * linv.transpose();
    let a = Mat::from_fn(nb, nb, |i, j| 0.5 * (a[(i, j)] + a[(j, i)]));
    let eig = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| GeneralizedError::Eigen)?;
    let (s, u) = (eig.S(), eig.U());
    let values = (0..nb).map(|i| s[i]).collect();
    Ok((values, linv.transpose() * u))
}
