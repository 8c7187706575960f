//! Restarted, right-preconditioned flexible GMRES (Saad & Schultz 1986; Saad 1993) for the
//! Newton solves of [`crate::linear`]: A x = b from a first iterate x₀ and its residual
//! r₀ = b − A x₀, with the Arnoldi basis v_j of A M⁻¹ built by modified Gram–Schmidt, its
//! Hessenberg matrix reduced by Givens rotations as it grows (so |g_{j+1}| is the residual
//! norm of the current least-squares iterate, without forming it), and x = x₀ + Σ y_j z_j
//! with the preconditioned directions z_j = M⁻¹ v_j kept (one preconditioner application
//! per iteration, none at the end). Restarted every `restart` iterations.
//!
//! Why not BiCGStab: each of its iterations applies A and M⁻¹ twice. With the symmetric
//! part's LDLᵀ as M and Newton's loose tolerances, most solves need one or two Krylov
//! steps, where GMRES reaches the same residual with half the applications. The loops are
//! sequential with a fixed summation order, so a solve is deterministic.
//!
//! faer 0.24 has no GMRES, so it is written here (the algorithm is textbook; no code was
//! taken from elsewhere).

use crate::vectors::{dot, norm2};
/// What a GMRES run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GmresInfo {
    pub iterations: usize,
    /// ‖b − A x‖ as the rotations estimate it (exact in exact arithmetic).
    pub residual: f64,
    pub converged: bool,
}

/// Improves `x` (on entry x₀, with `r` = b − A x₀) until ‖b − A x‖ ≤ `target` or
/// `max_iterations`, applying `a(v, out)` (out = A v) and `precond(v, out)` (out = M⁻¹ v).
/// A restart recomputes the residual from `b`.
pub(crate) fn gmres(
    mut a: impl FnMut(&[f64], &mut [f64]),
    mut precond: impl FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    mut r: Vec<f64>,
    target: f64,
    max_iterations: usize,
    restart: usize,
) -> GmresInfo {
    let n = x.len();
    let restart = restart.max(1);
    let mut residual = norm2(&r);
    let mut iterations = 0;
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut directions: Vec<Vec<f64>> = Vec::new();
    let mut w = vec![0.0; n];
    while residual.is_finite() && residual > target && iterations < max_iterations {
        let cycle = restart.min(max_iterations - iterations);
        basis.clear();
        directions.clear();
        basis.push(r.iter().map(|v| v / residual).collect());
        // Columns of the rotated Hessenberg matrix (column j: its j + 1 entries above the
        // zeroed subdiagonal), the rotations and the rotated right-hand side β e₁.
        let mut hessenberg: Vec<Vec<f64>> = Vec::with_capacity(cycle);
        let mut rotations: Vec<(f64, f64)> = Vec::with_capacity(cycle);
        let mut g = vec![residual];
        for j in 0..cycle {
            let mut z = vec![0.0; n];
            precond(&basis[j], &mut z);
            a(&z, &mut w);
            directions.push(z);
            let mut column = Vec::with_capacity(j + 1);
            for v in &basis {
                let h = dot(&w, v);
                w.iter_mut().zip(v).for_each(|(wi, vi)| *wi -= h * vi);
                column.push(h);
            }
            let subdiagonal = norm2(&w);
            for (i, &(c, s)) in rotations.iter().enumerate() {
                let (upper, lower) = (column[i], column.get(i + 1).copied().unwrap_or(0.0));
                column[i] = c * upper + s * lower;
                if i + 1 < column.len() {
                    column[i + 1] = -s * upper + c * lower;
                }
            }
            let diagonal = column[j];
            let rho = diagonal.hypot(subdiagonal);
            let (c, s) = if rho > 0.0 {
                (diagonal / rho, subdiagonal / rho)
            } else {
                (1.0, 0.0)
            };
            column[j] = rho;
            rotations.push((c, s));
            g.push(-s * g[j]);
            g[j] *= c;
            hessenberg.push(column);
            iterations += 1;
            residual = g[j + 1].abs();
            // A vanishing subdiagonal: the Krylov space holds the solution.
            let breakdown = subdiagonal <= f64::EPSILON * rho;
            if residual <= target || breakdown || j + 1 == cycle {
                break;
            }
            basis.push(w.iter().map(|v| v / subdiagonal).collect());
        }
        // Back substitution of the triangular k × k system, then x += Z y.
        let k = hessenberg.len();
        let mut y = g[..k].to_vec();
        for i in (0..k).rev() {
            for (jj, column) in hessenberg.iter().enumerate().skip(i + 1) {
                y[i] -= column[i] * y[jj];
            }
            y[i] /= hessenberg[i][i];
        }
        if y.iter().any(|v| !v.is_finite()) {
            residual = f64::NAN;
            break;
        }
        for (yi, z) in y.iter().zip(&directions) {
            x.iter_mut().zip(z).for_each(|(xi, zi)| *xi += yi * zi);
        }
        if residual > target && iterations < max_iterations {
            a(x, &mut w);
            r.iter_mut()
                .zip(b.iter().zip(&w))
                .for_each(|(ri, (bi, wi))| *ri = bi - wi);
            residual = norm2(&r);
        }
    }
    GmresInfo {
        iterations,
        residual,
        converged: residual <= target,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row-major dense product.
    fn product(a: &[f64], n: usize) -> impl FnMut(&[f64], &mut [f64]) + '_ {
        move |v, out| {
            for i in 0..n {
                out[i] = (0..n).map(|j| a[i * n + j] * v[j]).sum();
            }
        }
    }

    /// An unsymmetric 12 × 12 system, preconditioned by its diagonal: GMRES reaches the
    /// target, its residual estimate matches the true residual, and without restarts it
    /// ends within n iterations (exact arithmetic would solve it in at most n).
    #[test]
    fn solves_an_unsymmetric_system_and_estimates_its_residual() {
        let n = 12;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = if i == j {
                    4.0 + i as f64
                } else {
                    ((3 * i + 5 * j) % 7) as f64 * 0.1 - 0.3 + if j == i + 1 { 0.8 } else { 0.0 }
                };
            }
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.9).sin() + 0.1).collect();
        for restart in [n, 3] {
            let mut x = vec![0.0; n];
            let diag: Vec<f64> = (0..n).map(|i| a[i * n + i]).collect();
            let info = gmres(
                product(&a, n),
                |v, out| {
                    out.iter_mut()
                        .zip(v.iter().zip(&diag))
                        .for_each(|(o, (vi, d))| *o = vi / d)
                },
                &b,
                &mut x,
                b.clone(),
                1e-12 * norm2(&b),
                200,
                restart,
            );
            let mut ax = vec![0.0; n];
            product(&a, n)(&x, &mut ax);
            let true_residual = norm2(&b.iter().zip(&ax).map(|(b, ax)| b - ax).collect::<Vec<_>>());
            assert!(info.converged, "{info:?}");
            assert!(
                true_residual <= 1e-11 * norm2(&b),
                "{true_residual:e} {info:?}"
            );
            assert!(
                (true_residual - info.residual).abs() <= 1e-12 * norm2(&b),
                "{info:?}"
            );
            if restart == n {
                assert!(info.iterations <= n, "{info:?}");
            }
        }
    }

    /// An exact preconditioner: one iteration, and a start that is already the solution:
    /// none.
    #[test]
    fn an_exact_preconditioner_converges_in_one_iteration() {
        let a = [2.0, 1.0, 0.0, 3.0];
        let inverse = [0.5, -1.0 / 6.0, 0.0, 1.0 / 3.0];
        let b = [1.0, 2.0];
        let mut x = vec![0.0; 2];
        let info = gmres(
            product(&a, 2),
            product(&inverse, 2),
            &b,
            &mut x,
            b.to_vec(),
            1e-14,
            10,
            10,
        );
        assert_eq!(info.iterations, 1, "{info:?}");
        assert!((x[0] - (1.0 / 2.0 - 1.0 / 3.0)).abs() < 1e-15 && (x[1] - 2.0 / 3.0).abs() < 1e-15);
        let r = vec![0.0; 2];
        let info = gmres(
            product(&a, 2),
            product(&inverse, 2),
            &b,
            &mut x,
            r,
            1e-14,
            10,
            10,
        );
        assert_eq!(info.iterations, 0);
    }
}
