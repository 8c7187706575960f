//! Anderson acceleration of modified Newton (Anderson 1965; Walker and Ni, SIAM J. Numer.
//! Anal. 49, 2011).
//!
//! Modified Newton keeps a factored matrix P across iterations and steps: it is the
//! fixed-point iteration x_{k+1} = x_k + f_k with f_k = −P⁻¹ r(x_k), which contracts
//! linearly at the rate θ at which P differs from the current tangent. Anderson mixing of
//! depth m (`anderson_depth` of the settings, 5 by default) replaces the plain update by
//!   γ = argmin ‖W (f_k − ΔF γ)‖₂,   x_{k+1} = x_k + f_k − (ΔX + ΔF) γ,
//! where the columns of ΔX and ΔF are the differences of the last m iterates and updates
//! and W weights the unknowns (the integrator passes the metres a unit of each moves the
//! coordinates by, so the least squares compares positions; constraint multipliers take
//! no part in it and follow with the same γ). On a linear problem this is GMRES on P⁻¹A
//! (Walker–Ni): the kept matrix becomes the preconditioner of a Krylov method built from
//! residuals alone, so it stays useful for longer than plain modified Newton's rate allows.
//!
//! The least squares is solved by its normal equations G γ = ΔFᵀW²f with the Gram matrix
//! G = (WΔF)ᵀ(WΔF) kept up to date column by column (2m dot products per iteration, not a
//! QR of an n × m matrix). Its LDLᵀ runs from the newest difference to the oldest; where a
//! pivot falls below [`DEPENDENT`] times its diagonal entry (that difference lies within
//! 1e-6 of the span of the newer ones) it and all older differences are dropped. That
//! test needs every pivot, so this LDLᵀ of at most 20 × 20 is written here rather than
//! taken from nalgebra (whose Cholesky only reports failure). The history is cleared with
//! every new matrix and every new step.

use crate::vectors::dot;
use std::collections::VecDeque;

/// Pivot of the Gram matrix's LDLᵀ, relative to its diagonal entry, below which a
/// difference counts as dependent on the newer ones (1e-6 in norm).
const DEPENDENT: f64 = 1e-12;

/// One difference: W Δf (the weighted unknowns) and Δx + Δf (all unknowns).
#[derive(Debug)]
struct Difference {
    weighted_df: Vec<f64>,
    dx_plus_df: Vec<f64>,
}

/// The last iterates and updates of one modified-Newton iteration.
#[derive(Debug)]
pub(crate) struct Anderson {
    /// Differences kept (0: the plain updates).
    depth: usize,
    last: Option<(Vec<f64>, Vec<f64>)>,
    /// Oldest first.
    differences: VecDeque<Difference>,
    /// G_ij = ⟨W Δf_i, W Δf_j⟩ in the order of `differences`.
    gram: VecDeque<VecDeque<f64>>,
}

impl Anderson {
    pub(crate) fn new(depth: usize) -> Self {
        Anderson {
            depth,
            last: None,
            differences: VecDeque::new(),
            gram: VecDeque::new(),
        }
    }

    /// Forgets the history: the next update is the plain one.
    pub(crate) fn reset(&mut self) {
        self.last = None;
        self.differences.clear();
        self.gram.clear();
    }

    /// The update to add to the iterate `x`, given its plain update `f` = −P⁻¹ r(x);
    /// `weights[j]` scales unknown j in the least squares (unknowns beyond `weights` take
    /// no part in it).
    pub(crate) fn update(&mut self, x: &[f64], f: &[f64], weights: &[f64]) -> Vec<f64> {
        if self.depth == 0 {
            return f.to_vec();
        }
        let weighted =
            |v: &[f64]| -> Vec<f64> { weights.iter().zip(v).map(|(w, a)| w * a).collect() };
        match self.last.take() {
            Some((mut x0, mut f0)) => {
                let df: Vec<f64> = f.iter().zip(&f0).map(|(a, b)| a - b).collect();
                let dx_plus_df = x.iter().zip(&x0).zip(&df).map(|((a, b), d)| a - b + d);
                self.push(Difference {
                    weighted_df: weighted(&df),
                    dx_plus_df: dx_plus_df.collect(),
                });
                x0.copy_from_slice(x);
                f0.copy_from_slice(f);
                self.last = Some((x0, f0));
            }
            None => self.last = Some((x.to_vec(), f.to_vec())),
        }
        let mut out = f.to_vec();
        if self.differences.is_empty() {
            return out;
        }
        let wf = weighted(f);
        let rhs: Vec<f64> = self
            .differences
            .iter()
            .map(|d| dot(&d.weighted_df, &wf))
            .collect();
        let gamma = self.solve(&rhs);
        let kept = self.differences.len() - gamma.len();
        for (d, g) in self.differences.iter().skip(kept).zip(&gamma) {
            for (o, a) in out.iter_mut().zip(&d.dx_plus_df) {
                *o -= g * a;
            }
        }
        out
    }

    /// Forgets the oldest difference and its row and column of G.
    fn drop_oldest(&mut self) {
        self.differences.pop_front();
        self.gram.pop_front();
        for row in &mut self.gram {
            row.pop_front();
        }
    }

    fn push(&mut self, difference: Difference) {
        if self.differences.len() == self.depth {
            self.drop_oldest();
        }
        let row: VecDeque<f64> = self
            .differences
            .iter()
            .map(|d| dot(&d.weighted_df, &difference.weighted_df))
            .chain(std::iter::once(dot(
                &difference.weighted_df,
                &difference.weighted_df,
            )))
            .collect();
        for (g, &x) in self.gram.iter_mut().zip(&row) {
            g.push_back(x);
        }
        self.gram.push_back(row);
        self.differences.push_back(difference);
    }

    /// γ of G γ = rhs over the newest differences whose LDLᵀ pivots stay independent (the
    /// oldest first in the result, as in `differences`); the dependent and older ones are
    /// dropped from the history.
    fn solve(&mut self, rhs: &[f64]) -> Vec<f64> {
        let m = rhs.len();
        // Newest first: index k is difference m − 1 − k.
        let g = |i: usize, j: usize| self.gram[m - 1 - i][m - 1 - j];
        let mut l = vec![vec![0.0; m]; m];
        let mut d = vec![0.0; m];
        let mut kept = 0;
        for k in 0..m {
            let mut pivot = g(k, k);
            for j in 0..k {
                let mut s = g(k, j);
                for i in 0..j {
                    s -= l[k][i] * l[j][i] * d[i];
                }
                l[k][j] = s / d[j];
                pivot -= l[k][j] * l[k][j] * d[j];
            }
            // (A NaN pivot stops the factorization too.)
            let independent = pivot > DEPENDENT * g(k, k);
            if !independent {
                break;
            }
            d[k] = pivot;
            kept = k + 1;
        }
        for _ in kept..m {
            self.drop_oldest();
        }
        // L D Lᵀ y = b over the kept, newest first.
        let mut y = vec![0.0; m];
        for k in 0..kept {
            y[k] = rhs[m - 1 - k] - (0..k).map(|i| l[k][i] * y[i]).sum::<f64>();
        }
        for k in 0..kept {
            y[k] /= d[k];
        }
        for k in (0..kept).rev() {
            y[k] -= (k + 1..kept).map(|i| l[i][k] * y[i]).sum::<f64>();
        }
        (0..kept).rev().map(|k| y[k]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The fixed-point iteration x ← x − P⁻¹(Ax − b) with a diagonal P far from A.
    fn iterations(n: usize, accelerate: bool, repeat_first: bool) -> usize {
        let a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 4.0 + i as f64,
            1 => -1.5,
            _ => 0.3,
        });
        let b = DVector::from_fn(n, |i, _| 1.0 + i as f64);
        let exact = a.clone().lu().solve(&b).expect("regular");
        let p = |r: &DVector<f64>| DVector::from_fn(n, |i, _| r[i] / (3.0 + i as f64));
        let weights = vec![1.0; n];
        let mut anderson = Anderson::new(5);
        let mut x = DVector::zeros(n);
        for it in 0..200 {
            if (&x - &exact).norm() < 1e-12 * exact.norm() {
                return it;
            }
            let f = -p(&(&a * &x - &b));
            if repeat_first && it == 1 {
                // The same iterate twice: a zero difference, which must be dropped.
                let _ = anderson.update(x.as_slice(), f.as_slice(), &weights);
            }
            x += match accelerate {
                true => DVector::from_vec(anderson.update(x.as_slice(), f.as_slice(), &weights)),
                false => f,
            };
        }
        usize::MAX
    }

    /// On a linear problem Anderson of depth m ≥ n converges in about n + 1 iterations, as
    /// GMRES would (Walker–Ni); the plain iteration only linearly.
    #[test]
    fn it_solves_a_linear_system_as_gmres_would() {
        let accelerated = iterations(4, true, false);
        let plain = iterations(4, false, false);
        assert!(
            accelerated <= 4 + 2,
            "Anderson took {accelerated} iterations"
        );
        assert!(plain > 3 * accelerated, "plain {plain} vs {accelerated}");
        // A repeated iterate gives a zero difference: it is dropped, not divided by.
        assert!(iterations(4, true, true) <= 4 + 3);
    }

    /// Beyond its depth the history is a sliding window: a 12-unknown system still
    /// converges much faster than the plain iteration.
    #[test]
    fn the_window_keeps_converging_beyond_the_depth() {
        let accelerated = iterations(12, true, false);
        let plain = iterations(12, false, false);
        assert!(
            accelerated < plain / 2,
            "Anderson {accelerated}, plain {plain}"
        );
    }
}
