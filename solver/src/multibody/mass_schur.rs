//! Saddle-point solves through the constant structural mass (issue 17's projection lever).
//!
//! The velocity projection and the initial accelerations solve
//!   [[M̂, Φ_qᵀ], [Φ_q, 0]] [x; μ] = [f̂; g]
//! with M = diag(M_s, M_1(q), …, M_k(q)): the structural mass M_s on the free ANCF
//! unknowns is constant (the ANCF mass, reduced by the constant velocity transformation),
//! and each body's block is small and dense. A body's M_θθ = 4GᵀJG is singular along θ, so
//! its block is made definite as in [`SystemPattern::augment_normalizations`]:
//! M̂_b = M_b + w_b n_bᵀn_b and f̂_b = f_b + n_bᵀ w_b g_b, with n_b = 2θᵀ its normalization
//! row, g_b that row's right-hand side and w_b = tr(M_θθ)/12; x and μ are unchanged.
//!
//! Eliminating x (the Schur complement on the multipliers):
//!   y = M̂⁻¹ f̂,   S = Φ_q M̂⁻¹ Φ_qᵀ,   S μ = Φ_q y − g,   x = y − M̂⁻¹ Φ_qᵀ μ.
//! Φ_q touches few structural unknowns C (reference nodes, joint ends), so W = M_s⁻¹ P_C
//! (the columns of M_s⁻¹ on C) and Z = P_Cᵀ W are formed once per run from one LDLᵀ of M_s;
//! per solve the structural part of S is G_C Z G_Cᵀ (G_C: Φ_q on C), the bodies add
//! G_b M̂_b⁻¹ G_bᵀ (dense Cholesky), S is factored densely (Cholesky) and
//! x_s = y_s − W G_Cᵀ μ. A solve costs O((|C| + n_c) nnz(Φ_q) + n_s |C|) instead of a
//! sparse factorization of the whole system. The project's own algebra, written here.

use super::joints::Row;
use super::pattern::SystemPattern;
use super::system::MultibodySystem;
use crate::linear::{Factor, SparseSolver};
use nalgebra::{DMatrix, DVector};

/// At most this many entries of W = M_s⁻¹ P_C are kept (64 MB); a larger model solves the
/// whole saddle-point matrix instead.
const MAX_W_ENTRIES: usize = 8_000_000;
/// At most this many constraint rows: S is dense.
const MAX_ROWS: usize = 2_000;

/// One LDLᵀ of the structural mass and its inverse's columns on the constrained unknowns.
#[derive(Debug)]
pub struct MassSchur {
    /// Free structural unknowns (the first unknowns of the pattern).
    nf: usize,
    mass: Option<Factor>,
    /// Position of each free structural unknown in C (usize::MAX outside).
    local: Vec<usize>,
    /// W = M_s⁻¹ P_C, column-major nf × |C|.
    w: Vec<f64>,
    /// Z = P_Cᵀ M_s⁻¹ P_C.
    z: DMatrix<f64>,
}

/// Makes a body's row-major n × n mass block definite along its Euler parameters θ
/// (coordinates 3..7): M̂ = M + w nᵀn with n = 2θᵀ and w = tr(M_θθ)/12, and adds nᵀ w c to
/// the block's right-hand side on θ (`rhs_theta`), c the normalization row's right-hand
/// side ([`SystemPattern::augment_normalizations`] explains why Δv is unchanged).
pub(crate) fn augment_body(
    mass: &mut [f64],
    n: usize,
    theta: &[f64],
    c: f64,
    rhs_theta: &mut [f64],
) {
    let w = (3..7).map(|k| mass[k * n + k]).sum::<f64>() / 12.0;
    for i in 0..4 {
        for j in 0..4 {
            mass[(3 + i) * n + 3 + j] += 4.0 * w * theta[i] * theta[j];
        }
        rhs_theta[i] += 2.0 * theta[i] * w * c;
    }
}

impl MassSchur {
    /// The solver on `pat`, with `structural_mass` the mass values on the
    /// assembler's slots; None when the constrained structural unknowns are too many (or the
    /// rows), or when M_s is singular.
    pub fn new(pat: &SystemPattern, structural_mass: &[f64]) -> Option<MassSchur> {
        let nf = pat.asm.free_count();
        if pat.n_c > MAX_ROWS {
            return None;
        }
        let mut local = vec![usize::MAX; nf];
        let mut columns = Vec::new();
        for r in 0..pat.n_c {
            for &u in pat.row_columns(r) {
                if u < nf && local[u] == usize::MAX {
                    local[u] = 0;
                    columns.push(u);
                }
            }
        }
        columns.sort_unstable();
        for (k, &u) in columns.iter().enumerate() {
            local[u] = k;
        }
        let m = columns.len();
        if nf.saturating_mul(m) > MAX_W_ENTRIES {
            return None;
        }
        let mass = if nf > 0 {
            let solver = SparseSolver::new(nf, pat.asm.slots().iter().copied());
            Some(solver.factor(structural_mass)?)
        } else {
            None
        };
        let mut w = vec![0.0; nf * m];
        if let Some(factor) = &mass {
            for (k, &u) in columns.iter().enumerate() {
                w[k * nf + u] = 1.0;
            }
            factor.solve_symmetric_columns(&mut w, m);
            if w.iter().any(|x| !x.is_finite()) {
                return None;
            }
        }
        let z = DMatrix::from_fn(m, m, |i, j| w[j * nf + columns[i]]);
        Some(MassSchur {
            nf,
            mass,
            local,
            w,
            z,
        })
    }

    /// Number of constrained structural unknowns |C|.
    pub fn constrained_unknowns(&self) -> usize {
        self.z.nrows()
    }

    /// [x; μ] of [[M̂, Φ_qᵀ], [Φ_q, 0]] [x; μ] = [f̂; g] at configuration q (system
    /// coordinates), `rows` Φ there, f on the coordinate unknowns and g per row;
    /// `first_normalization` is the bodies' first normalization row. None when a body block
    /// or S is not positive definite (redundant rows): the caller factors the whole matrix.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &self,
        system: &MultibodySystem,
        pat: &SystemPattern,
        q: &[f64],
        rows: &[Row],
        first_normalization: usize,
        f: &[f64],
        g: &[f64],
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let (nf, n_q, n_c) = (self.nf, pat.n_q, rows.len());
        let m = self.constrained_unknowns();
        // Φ_q on the unknowns, per row: (unknown, value).
        let phi: Vec<Vec<(usize, f64)>> = rows
            .iter()
            .enumerate()
            .map(|(r, row)| {
                pat.row_columns(r)
                    .iter()
                    .copied()
                    .zip(pat.reduced_row(r, row))
                    .filter(|&(_, x)| x != 0.0)
                    .collect()
            })
            .collect();
        let mut y = vec![0.0; n_q];
        if let Some(mass) = self
            .mass
            .as_ref()
            .filter(|_| f[..nf].iter().any(|&x| x != 0.0))
        {
            y[..nf].copy_from_slice(&mass.solve(f[..nf].to_vec()));
        }
        // Bodies: M̂_b, y_b = M̂_b⁻¹ f̂_b and Y_b = M̂_b⁻¹ G_bᵀ (n_b × n_c).
        let mut body_inverse_g: Vec<DMatrix<f64>> = Vec::with_capacity(pat.blocks.len());
        for (b, &(first, n)) in pat.blocks.iter().enumerate() {
            let body_first = system.body_first(b);
            let mut mass = system.bodies[b].mass_block(&q[body_first..body_first + n]);
            let theta = &q[body_first + 3..body_first + 7];
            let mut fb = DVector::from_column_slice(&f[first..first + n]);
            let c = g[first_normalization + b];
            augment_body(&mut mass, n, theta, c, &mut fb.as_mut_slice()[3..7]);
            let chol = DMatrix::from_row_slice(n, n, &mass).cholesky()?;
            y[first..first + n].copy_from_slice(chol.solve(&fb).as_slice());
            let mut gt = DMatrix::<f64>::zeros(n, n_c);
            for (r, entries) in phi.iter().enumerate() {
                for &(u, x) in entries {
                    if (first..first + n).contains(&u) {
                        gt[(u - first, r)] += x;
                    }
                }
            }
            body_inverse_g.push(chol.solve(&gt));
        }
        // T = Z G_Cᵀ (|C| × n_c), then S = G_C T + Σ_b G_b Y_b.
        let mut t = DMatrix::<f64>::zeros(m, n_c);
        for (s, entries) in phi.iter().enumerate() {
            for &(u, x) in entries {
                if u < nf {
                    let j = self.local[u];
                    for i in 0..m {
                        t[(i, s)] += self.z[(i, j)] * x;
                    }
                }
            }
        }
        let mut s = DMatrix::<f64>::zeros(n_c, n_c);
        for (r, entries) in phi.iter().enumerate() {
            for &(u, x) in entries {
                if u < nf {
                    let i = self.local[u];
                    for c in 0..n_c {
                        s[(r, c)] += x * t[(i, c)];
                    }
                } else if let Some(b) = pat
                    .blocks
                    .iter()
                    .position(|&(fb, nb)| (fb..fb + nb).contains(&u))
                {
                    let local = u - pat.blocks[b].0;
                    for c in 0..n_c {
                        s[(r, c)] += x * body_inverse_g[b][(local, c)];
                    }
                }
            }
        }
        let s = (&s + s.transpose()) * 0.5;
        let residual = DVector::from_iterator(
            n_c,
            phi.iter()
                .zip(g)
                .map(|(entries, &g)| entries.iter().map(|&(u, x)| x * y[u]).sum::<f64>() - g),
        );
        let mu = s.cholesky()?.solve(&residual);
        // x = y − M̂⁻¹ Φ_qᵀ μ.
        let mut force = vec![0.0; m];
        for (entries, &mu_r) in phi.iter().zip(mu.iter()) {
            for &(u, x) in entries {
                if u < nf {
                    force[self.local[u]] += x * mu_r;
                }
            }
        }
        for (k, &fk) in force.iter().enumerate() {
            if fk != 0.0 {
                let col = &self.w[k * nf..(k + 1) * nf];
                y[..nf]
                    .iter_mut()
                    .zip(col)
                    .for_each(|(yi, wi)| *yi -= wi * fk);
            }
        }
        for (b, &(first, n)) in pat.blocks.iter().enumerate() {
            let change = &body_inverse_g[b] * &mu;
            for i in 0..n {
                y[first + i] -= change[i];
            }
        }
        Some((y, mu.as_slice().to_vec()))
    }
}
