//! The velocity transformation of the constant linear constraints (thesis §2.3.1, §5.2.2).
//!
//! All constant linear constraints C_p p = 0 (reference-node connections eq. 7,
//! structural discontinuities eq. 52–54) are eliminated before the solve: the coordinates
//! are partitioned into independent ones q (a subset of p), dependent ones and fixed ones
//! (clamped or prescribed), and every dependent coordinate is a constant linear combination
//!   p_d = Σ_i b_di q_i + Σ_x d_dx p_x,
//! so p = B q + D p_x with C_p B = 0. The solver works in q: the mass Bᵀ M B is constant,
//! forces map by Bᵀ, and the full p is recovered by [`Reduction::fill_dependents`].
//! The partition itself is chosen by the preprocessor; this type only applies it.

use serde::{Deserialize, Serialize};
/// A dependent coordinate and its combination of independent and fixed coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dependent {
    /// Full coordinate index.
    pub coordinate: usize,
    /// (full index of an independent coordinate, coefficient).
    pub independent: Vec<(usize, f64)>,
    /// (full index of a fixed coordinate, coefficient).
    pub fixed: Vec<(usize, f64)>,
}

/// A constant linear constraint row kept for reports and for the multiplier alternative.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinearRow {
    /// Index of the constraint record (connection, discontinuity) that emitted it.
    pub owner: usize,
    /// (full coordinate, coefficient); the row reads Σ c_k p_k = 0.
    pub entries: Vec<(usize, f64)>,
}

/// p = B q + D p_x over the structural coordinates.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Reduction {
    /// Dependent coordinates in evaluation order.
    pub dependents: Vec<Dependent>,
}

impl Reduction {
    /// Number of dependent coordinates.
    pub fn len(&self) -> usize {
        self.dependents.len()
    }

    pub fn is_empty(&self) -> bool {
        self.dependents.is_empty()
    }

    /// Overwrites every dependent coordinate of `p` from the independent and fixed ones.
    pub fn fill_dependents(&self, p: &mut [f64]) {
        for d in &self.dependents {
            let value = d.independent.iter().map(|&(i, c)| c * p[i]).sum::<f64>()
                + d.fixed.iter().map(|&(i, c)| c * p[i]).sum::<f64>();
            p[d.coordinate] = value;
        }
    }

    /// As [`Reduction::fill_dependents`] for a rate: fixed coordinates have zero rate.
    pub fn fill_dependent_rates(&self, v: &mut [f64]) {
        for d in &self.dependents {
            v[d.coordinate] = d.independent.iter().map(|&(i, c)| c * v[i]).sum::<f64>();
        }
    }

    /// Largest |C p| over `rows`, for checks.
    pub fn residual(rows: &[LinearRow], p: &[f64]) -> f64 {
        rows.iter()
            .map(|r| r.entries.iter().map(|&(i, c)| c * p[i]).sum::<f64>().abs())
            .fold(0.0, f64::max)
    }
}
