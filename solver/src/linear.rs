//! The one place where Newton matrices are factorized.
//!
//! A matrix is given by its values on a fixed list of `(row, column)` slots (duplicates
//! summed), the pattern that a system compiles once. It is equilibrated symmetrically,
//! Ã = D A D with d_i = 1/√|A_ii| (1 where A_ii = 0), and Ã is factored by faer's sparse LU:
//! the symbolic analysis is done once per pattern (at its first factorization), a numeric factorization per call. A solve
//! returns x = D ỹ for Ã ỹ = D b. This is the site where orderings, LDLᵀ/Cholesky for the
//! symmetric cases and factor reuse are to be tried.

use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut};
use std::sync::OnceLock;

/// A fixed sparsity pattern and its symbolic LU.
#[derive(Debug)]
pub struct SparseSolver {
    n: usize,
    slots: Vec<(usize, usize)>,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    /// The symbolic LU, analysed at the first factorization.
    symbolic_lu: OnceLock<SymbolicLu<usize>>,
}

/// A numeric factorization of one matrix on the pattern.
#[derive(Debug)]
pub struct Factor {
    lu: Lu<usize, f64>,
    scale: Vec<f64>,
}

impl SparseSolver {
    /// The pattern of an n × n matrix with values on `slots` (indices below n).
    pub fn new(n: usize, slots: Vec<(usize, usize)>) -> Self {
        let pairs: Vec<Pair<usize, usize>> =
            slots.iter().map(|&(row, col)| Pair { row, col }).collect();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
            .expect("pattern indices are within the matrix");
        SparseSolver {
            n,
            slots,
            symbolic,
            argsort,
            symbolic_lu: OnceLock::new(),
        }
    }

    pub fn size(&self) -> usize {
        self.n
    }

    /// `(row, column)` of every value slot.
    pub fn slots(&self) -> &[(usize, usize)] {
        &self.slots
    }

    /// The sparse matrix of values on the slots (duplicates summed).
    pub fn matrix(&self, values: &[f64]) -> SparseColMat<usize, f64> {
        SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .expect("values match the pattern")
    }

    /// Equilibrates `values` in place and factors them; None when the matrix is singular.
    pub fn factor(&self, values: &mut [f64]) -> Option<Factor> {
        let scale = equilibrate(&self.slots, self.n, values);
        let symbolic_lu = self.symbolic_lu.get_or_init(|| {
            SymbolicLu::try_new(self.symbolic.as_ref()).expect("symbolic LU of a valid pattern")
        });
        Lu::try_new_with_symbolic(symbolic_lu.clone(), self.matrix(values).as_ref())
            .ok()
            .map(|lu| Factor { lu, scale })
    }
}

impl Factor {
    /// x with A x = b.
    pub fn solve(&self, mut b: Vec<f64>) -> Vec<f64> {
        let n = b.len();
        b.iter_mut().zip(&self.scale).for_each(|(x, d)| *x *= d);
        self.lu
            .solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut b, n, 1));
        b.iter_mut().zip(&self.scale).for_each(|(x, d)| *x *= d);
        b
    }
}

/// Symmetric diagonal equilibration d_i = 1/√|A_ii| (1 where A_ii = 0 or is not finite) of a
/// matrix given by values on `(row, column)` slots (duplicates summed), in place:
/// Ã = D A D. Returns d.
pub fn equilibrate(slots: &[(usize, usize)], n: usize, values: &mut [f64]) -> Vec<f64> {
    let mut diag = vec![0.0; n];
    for (&(r, c), v) in slots.iter().zip(values.iter()) {
        if r == c {
            diag[r] += v;
        }
    }
    let d: Vec<f64> = diag
        .iter()
        .map(|&k| {
            if k.abs() > 0.0 && k.is_finite() {
                1.0 / k.abs().sqrt()
            } else {
                1.0
            }
        })
        .collect();
    for (&(r, c), v) in slots.iter().zip(values.iter_mut()) {
        *v *= d[r] * d[c];
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_an_unsymmetric_badly_scaled_system() {
        // [[1e8, 2], [3, 1e-4]] x = b, with a duplicate slot summing to the (0, 0) entry.
        let slots = vec![(0, 0), (0, 1), (1, 0), (1, 1), (0, 0)];
        let solver = SparseSolver::new(2, slots);
        let mut values = vec![0.5e8, 2.0, 3.0, 1e-4, 0.5e8];
        let factor = solver.factor(&mut values).expect("regular");
        let x = factor.solve(vec![1.0, 2.0]);
        // Residuals at round-off of each row's terms.
        let r0 = (1e8 * x[0] + 2.0 * x[1] - 1.0) / (1e8 * x[0].abs() + 2.0 * x[1].abs());
        let r1 = (3.0 * x[0] + 1e-4 * x[1] - 2.0) / (3.0 * x[0].abs() + 1e-4 * x[1].abs());
        assert!(r0.abs() < 1e-14 && r1.abs() < 1e-14, "{r0} {r1}");
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        let solver = SparseSolver::new(2, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
        let mut values = vec![1.0, 2.0, 2.0, 4.0];
        let solved = solver.factor(&mut values).map(|f| f.solve(vec![1.0, 0.0]));
        assert!(solved.is_none_or(|x| x.iter().any(|v| !v.is_finite() || v.abs() > 1e12)));
    }
}
