//! The lowest eigenpairs of K φ = λ M φ (K symmetric positive semi-definite, M symmetric
//! positive definite, both sparse) by shift-invert Lanczos: with σ < 0 below the spectrum,
//! A = (K − σM)⁻¹ M is self-adjoint in the M-inner product and its largest eigenvalues
//! θ = 1/(λ − σ) belong to the lowest λ. The Krylov basis Q (QᵀMQ = 1) is built with full
//! reorthogonalization (twice, classical Gram–Schmidt), T = QᵀMAQ is tridiagonal
//! (α on the diagonal, β beside it) and its eigenpairs (θ, s) give λ = σ + 1/θ and φ = Q s.
//! A pair has converged when the residual bound β_m |s_m| ≤ tol θ; otherwise the basis grows.
//! K − σM is factored once by faer's sparse Cholesky (supernodal, AMD ordering).
//! (Parlett, The Symmetric Eigenvalue Problem, ch. 13; Ericsson & Ruhe 1980; written here
//! by hand.)

use crate::vectors::dot;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Side};

/// Failures of the sparse eigen solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LanczosError {
    #[error("K − σM is not positive definite (σ = {shift}); the mass or stiffness is not symmetric positive (semi-)definite")]
    NotPositiveDefinite { shift: f64 },
    #[error("{asked} modes asked of a problem of size {size}")]
    TooMany { asked: usize, size: usize },
    #[error("shift-invert Lanczos did not converge ({converged} of {asked} modes with a basis of {basis})")]
    NoConvergence {
        converged: usize,
        asked: usize,
        basis: usize,
    },
    #[error("the eigenvalue solver failed")]
    Eigen,
}

/// Eigenvalues (ascending) and M-orthonormal vectors (one per value, length n).
pub type EigenPairs = (Vec<f64>, Vec<Vec<f64>>);

fn csc(n: usize, entries: &[(usize, usize, f64)]) -> SparseColMat<usize, f64> {
    let t: Vec<Triplet<usize, usize, f64>> = entries
        .iter()
        .map(|&(r, c, v)| Triplet::new(r, c, v))
        .collect();
    SparseColMat::try_new_from_triplets(n, n, &t).expect("indices within n")
}

fn multiply(a: &SparseColMat<usize, f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    let (cp, ri, v) = (a.col_ptr(), a.row_idx(), a.val());
    for c in 0..x.len() {
        for k in cp[c]..cp[c + 1] {
            y[ri[k]] += v[k] * x[c];
        }
    }
    y
}

/// The `count` lowest eigenpairs of K φ = λ M φ, given as (row, column, value) entries of
/// the full symmetric matrices (duplicates add), with the shift σ < λ_min.
pub fn lowest_modes(
    n: usize,
    k: &[(usize, usize, f64)],
    m: &[(usize, usize, f64)],
    count: usize,
    shift: f64,
) -> Result<EigenPairs, LanczosError> {
    if count > n {
        return Err(LanczosError::TooMany {
            asked: count,
            size: n,
        });
    }
    let mass = csc(n, m);
    let mut shifted: Vec<(usize, usize, f64)> = k.iter().filter(|e| e.0 >= e.1).copied().collect();
    shifted.extend(
        m.iter()
            .filter(|e| e.0 >= e.1)
            .map(|&(r, c, v)| (r, c, -shift * v)),
    );
    let a = csc(n, &shifted);
    let symbolic = SymbolicLlt::try_new(a.symbolic(), Side::Lower)
        .map_err(|_| LanczosError::NotPositiveDefinite { shift })?;
    let llt = Llt::try_new_with_symbolic(symbolic, a.as_ref(), Side::Lower)
        .map_err(|_| LanczosError::NotPositiveDefinite { shift })?;
    let apply = |x: &[f64]| -> Vec<f64> {
        let mut b = multiply(&mass, x);
        llt.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut b, n, 1));
        b
    };
    let tol = 1e-10;
    let mut basis = (2 * count + 20).min(n);
    loop {
        // A deterministic start with every component present.
        let mut q0: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * ((i as f64) * 0.754_877_666).fract())
            .collect();
        let norm = dot(&q0, &multiply(&mass, &q0)).sqrt();
        q0.iter_mut().for_each(|x| *x /= norm);
        let mut q: Vec<Vec<f64>> = vec![q0];
        let mut mq: Vec<Vec<f64>> = vec![multiply(&mass, &q[0])];
        let (mut alpha, mut beta) = (Vec::new(), Vec::new());
        let mut last_beta = 0.0;
        for j in 0..basis {
            let mut w = apply(&q[j]);
            alpha.push(dot(&mq[j], &w));
            for _ in 0..2 {
                for (qi, mqi) in q.iter().zip(&mq) {
                    let c = dot(mqi, &w);
                    w.iter_mut().zip(qi).for_each(|(x, y)| *x -= c * y);
                }
            }
            let mw = multiply(&mass, &w);
            let b = dot(&w, &mw).max(0.0).sqrt();
            last_beta = b;
            if j + 1 == basis || b <= 1e-14 * alpha[j].abs() {
                break;
            }
            beta.push(b);
            q.push(w.iter().map(|x| x / b).collect());
            mq.push(mw.iter().map(|x| x / b).collect());
        }
        let size = alpha.len();
        let t = faer::Mat::<f64>::from_fn(size, size, |i, j| {
            if i == j {
                alpha[i]
            } else if i == j + 1 {
                beta[j]
            } else if j == i + 1 {
                beta[i]
            } else {
                0.0
            }
        });
        let eig = t
            .self_adjoint_eigen(Side::Lower)
            .map_err(|_| LanczosError::Eigen)?;
        let (s, u) = (eig.S(), eig.U());
        // Largest θ first.
        let mut order: Vec<usize> = (0..size).collect();
        order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
        let exhausted = size < basis || size == n;
        let converged = order
            .iter()
            .take(count)
            .filter(|&&i| exhausted || last_beta * u[(size - 1, i)].abs() <= tol * s[i].abs())
            .count();
        if converged >= count && order.len() >= count {
            let mut values = Vec::with_capacity(count);
            let mut vectors = Vec::with_capacity(count);
            for &i in order.iter().take(count) {
                values.push(shift + 1.0 / s[i]);
                let mut phi = vec![0.0; n];
                for (j, qj) in q.iter().enumerate().take(size) {
                    let c = u[(j, i)];
                    phi.iter_mut().zip(qj).for_each(|(x, y)| *x += c * y);
                }
                vectors.push(phi);
            }
            return Ok((values, vectors));
        }
        if basis >= n {
            return Err(LanczosError::NoConvergence {
                converged,
                asked: count,
                basis,
            });
        }
        basis = (2 * basis).min(n);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fixed–fixed spring–mass chain: λ_k = 4(k/m) sin²(kπ/(2(n+1))).
    #[test]
    fn chain_eigenvalues_match_the_closed_form() {
        let n = 400;
        let (stiff, mass) = (1e4, 2.0);
        let mut k = Vec::new();
        let mut m = Vec::new();
        for i in 0..n {
            k.push((i, i, 2.0 * stiff));
            m.push((i, i, mass));
            if i + 1 < n {
                k.push((i, i + 1, -stiff));
                k.push((i + 1, i, -stiff));
            }
        }
        let (values, vectors) = lowest_modes(n, &k, &m, 8, -1.0).unwrap();
        for (j, l) in values.iter().enumerate() {
            let s = ((j + 1) as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
            let exact = 4.0 * stiff / mass * s * s;
            assert!((l - exact).abs() < 1e-9 * exact, "mode {j}: {l} vs {exact}");
        }
        // M-orthonormal.
        let mm = csc(n, &m);
        for a in 0..8 {
            for b in 0..8 {
                let p = dot(&vectors[a], &multiply(&mm, &vectors[b]));
                let expect = f64::from(u8::from(a == b));
                assert!((p - expect).abs() < 1e-9, "{a} {b}: {p}");
            }
        }
        assert!(matches!(
            lowest_modes(3, &k[..3], &m[..3], 4, -1.0),
            Err(LanczosError::TooMany { asked: 4, size: 3 })
        ));
    }
}
