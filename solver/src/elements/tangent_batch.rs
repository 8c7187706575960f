//! The batched tangent of energy-like kernel terms (the project's own): per point the
//! strain–displacement columns B and the weighted right-hand columns w D B′ are gathered,
//! and each batch of points is one dense product K += B (w D B′)ᵀ by faer's GEMM (its lower
//! triangle when B′ = B and K is symmetric), instead of V-long dot products block by block.
//! The geometric part Σ w g_kᵀ S g_l δ_ac is summed as an N × N matrix and spread at the end.

use super::continuum::{stress_tensor, voigt_pairs};
use nalgebra::{SMatrix, SVector};

/// Points per matrix product of the batched material tangent.
const BATCH: usize = 16;
/// Largest element (D·N coordinates) and Voigt size the batched tangent holds.
const MAX_DOF: usize = 48;
const MAX_VOIGT: usize = 6;
const BATCH_LEN: usize = MAX_DOF * MAX_VOIGT * BATCH;

thread_local! {
    /// Per-thread B and D·B columns of one batch and the lower triangle of their products,
    /// allocated once per thread.
    pub(super) static TANGENT_SCRATCH: std::cell::RefCell<Vec<f64>> =
        std::cell::RefCell::new(vec![0.0; 2 * BATCH_LEN + MAX_DOF * MAX_DOF]);
}

/// K = Σ_p w_p B_pᵀ D_p B′_p + Σ_p w_p g_kᵀ S_p g_l δ_ac, with B_p = ∂ε/∂e at point p and
/// B′_p = B_p (the elastic tangent) or a combination Σ c_i B(F_i) of strain–displacement
/// matrices of other deformation-like gradients (the viscous tangent).
pub(super) struct PlainTangent<'a, const D: usize, const N: usize, const V: usize> {
    b: &'a mut [f64],
    db: &'a mut [f64],
    /// Σ B (w D B′)ᵀ, column-major n × n (its lower triangle when `symmetric`).
    product: &'a mut [f64],
    symmetric: bool,
    filled: usize,
    geometric: [[f64; N]; N],
}

impl<'a, const D: usize, const N: usize, const V: usize> PlainTangent<'a, D, N, V> {
    pub(super) fn new(scratch: &'a mut [f64], symmetric: bool) -> Self {
        assert!(D * N <= MAX_DOF && V <= MAX_VOIGT, "element too large");
        let (b, rest) = scratch.split_at_mut(BATCH_LEN);
        let (db, product) = rest.split_at_mut(BATCH_LEN);
        let product = &mut product[..D * N * D * N];
        product.fill(0.0);
        PlainTangent {
            b,
            db,
            product,
            symmetric,
            filled: 0,
            geometric: [[0.0; N]; N],
        }
    }

    /// Writes the V columns of B(F) (∂ε/∂e at deformation gradient F) to `out`.
    #[inline]
    fn strain_columns(
        out: &mut [f64],
        f: &SMatrix<f64, D, D>,
        g: &[SVector<f64, D>; N],
        scale: f64,
    ) {
        let n = D * N;
        for (v, &(i, j)) in voigt_pairs::<V>().iter().enumerate() {
            let column = &mut out[v * n..(v + 1) * n];
            for k in 0..N {
                for a in 0..D {
                    column[k * D + a] += scale
                        * if i == j {
                            f[(a, i)] * g[k][i]
                        } else {
                            f[(a, i)] * g[k][j] + f[(a, j)] * g[k][i]
                        };
                }
            }
        }
    }

    /// One point of the elastic tangent (B′ = B).
    #[inline]
    pub(super) fn push(
        &mut self,
        f: &SMatrix<f64, D, D>,
        g: &[SVector<f64, D>; N],
        d: &SMatrix<f64, V, V>,
        stress: &SMatrix<f64, D, D>,
        w: f64,
    ) {
        let n = D * N;
        let col0 = self.filled * V;
        let b = &mut self.b[col0 * n..(col0 + V) * n];
        b.fill(0.0);
        Self::strain_columns(b, f, g, 1.0);
        Self::weighted_columns(&mut self.db[col0 * n..(col0 + V) * n], f, g, d, w);
        self.add_geometric(g, stress, w);
        self.filled += 1;
    }

    /// One point with B′ = c₀ B + Σ c_i B(F_i) (a non-symmetric tangent; `new(.., false)`).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn push_combined(
        &mut self,
        f: &SMatrix<f64, D, D>,
        own: f64,
        right: &[(&SMatrix<f64, D, D>, f64)],
        g: &[SVector<f64, D>; N],
        d: &SMatrix<f64, V, V>,
        stress: &SMatrix<f64, D, D>,
        w: f64,
    ) {
        debug_assert!(!self.symmetric);
        let n = D * N;
        let col0 = self.filled * V;
        let b = &mut self.b[col0 * n..(col0 + V) * n];
        b.fill(0.0);
        Self::strain_columns(b, f, g, 1.0);
        // B is linear in F: c₀ B(F) + Σ c_i B(F_i) = B(c₀ F + Σ c_i F_i).
        let mut combined = own * f;
        for (fi, ci) in right {
            combined += *ci * *fi;
        }
        Self::weighted_columns(&mut self.db[col0 * n..(col0 + V) * n], &combined, g, d, w);
        self.add_geometric(g, stress, w);
        self.filled += 1;
    }

    /// The V columns of w D B(F), column v written as (w F T_v) contracted with the g_k:
    /// B(F)[(k, a), s] = (F P_s)_an g_k,n with P_s the symmetric selector of Voigt pair s, so
    /// Σ_s D_sv B(F)[·, s] = (F T_v) g_k with T_v = Σ_s D_sv P_s the tensor of D's column v.
    #[inline]
    fn weighted_columns(
        out: &mut [f64],
        f: &SMatrix<f64, D, D>,
        g: &[SVector<f64, D>; N],
        d: &SMatrix<f64, V, V>,
        w: f64,
    ) {
        let n = D * N;
        for v in 0..V {
            let t = stress_tensor::<D, V>(&d.column(v).into_owned());
            let r = w * f * t;
            let column = &mut out[v * n..(v + 1) * n];
            for (k, gk) in g.iter().enumerate() {
                let rg = r * gk;
                column[k * D..(k + 1) * D].copy_from_slice(rg.as_slice());
            }
        }
    }

    /// G_kl += w g_kᵀ S g_l, with g by component so the inner loop runs over l.
    #[inline]
    fn add_geometric(&mut self, g: &[SVector<f64, D>; N], stress: &SMatrix<f64, D, D>, w: f64) {
        let by_component: [[f64; N]; D] = std::array::from_fn(|i| std::array::from_fn(|l| g[l][i]));
        let ws = w * stress;
        for (row, gk) in self.geometric.iter_mut().zip(g) {
            let sgk = ws * gk;
            for (c, gi) in sgk.iter().zip(&by_component) {
                for (x, gli) in row.iter_mut().zip(gi) {
                    *x += c * gli;
                }
            }
        }
    }

    /// Σ B (w D B′)ᵀ over the gathered points (its lower triangle when symmetric).
    fn flush(&mut self) {
        if self.filled == 0 {
            return;
        }
        use faer::linalg::matmul::triangular::{matmul, BlockStructure};
        let (n, m) = (D * N, V * self.filled);
        let b = faer::MatRef::from_column_major_slice(&self.b[..n * m], n, m);
        let db = faer::MatRef::from_column_major_slice(&self.db[..n * m], n, m);
        matmul(
            faer::MatMut::from_column_major_slice_mut(self.product, n, n),
            if self.symmetric {
                BlockStructure::TriangularLower
            } else {
                BlockStructure::Rectangular
            },
            faer::Accum::Add,
            b,
            BlockStructure::Rectangular,
            db.transpose(),
            BlockStructure::Rectangular,
            1.0,
            faer::Par::Seq,
        );
        self.filled = 0;
    }

    pub(super) fn make_room(&mut self) {
        if self.filled == BATCH {
            self.flush();
        }
    }

    pub(super) fn finish(mut self, kmat: &mut [f64]) {
        self.flush();
        let n = D * N;
        if !self.symmetric {
            for c in 0..n {
                for r in 0..n {
                    kmat[r * n + c] += self.product[c * n + r];
                }
            }
        }
        for c in (0..n).filter(|_| self.symmetric) {
            let column = &self.product[c * n..(c + 1) * n];
            kmat[c * n + c] += column[c];
            for r in c + 1..n {
                kmat[r * n + c] += column[r];
                kmat[c * n + r] += column[r];
            }
        }
        for k in 0..N {
            for l in 0..N {
                let v = self.geometric[k][l];
                for a in 0..D {
                    kmat[(k * D + a) * n + l * D + a] += v;
                }
            }
        }
    }
}
