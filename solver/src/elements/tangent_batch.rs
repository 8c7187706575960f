//! The batched tangent of energy-like kernel terms (the project's own): per point the
//! strain–displacement columns B and the weighted right-hand columns w D B′ are gathered,
//! and each batch of points is one dense product K += B (w D B′)ᵀ by faer's GEMM (its lower
//! triangle when B′ = B and K is symmetric), instead of V-long dot products block by block.
//! The geometric part Σ w g_kᵀ S g_l δ_ac is a second product per batch, the N × N lower
//! triangle of [g_p,i] [w (S g)_p,i]ᵀ over the points p and components i, spread at the end.

use super::continuum::{stress_tensor, voigt_pairs};
use nalgebra::{SMatrix, SVector};

/// Points per matrix product of the batched material tangent.
const BATCH: usize = 16;
/// Largest element (D·N coordinates) and Voigt size the batched tangent holds.
const MAX_DOF: usize = 48;
const MAX_VOIGT: usize = 6;
const BATCH_LEN: usize = MAX_DOF * MAX_VOIGT * BATCH;
/// Largest number of shape functions (N) and dimension (D) of the geometric batch.
const MAX_SHAPES: usize = 16;
const MAX_DIM: usize = 3;
const GEOMETRIC_LEN: usize = MAX_SHAPES * MAX_DIM * BATCH;

thread_local! {
    /// Per-thread B and D·B columns of one batch and the lower triangle of their products,
    /// allocated once per thread.
    pub(super) static TANGENT_SCRATCH: std::cell::RefCell<Vec<f64>> =
        std::cell::RefCell::new(vec![
            0.0;
            2 * BATCH_LEN + MAX_DOF * MAX_DOF + 2 * GEOMETRIC_LEN + MAX_SHAPES * MAX_SHAPES
        ]);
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
    /// Columns g_p,i (the i-th components of the N gradients) and w (S g)_p,i of a batch.
    g: &'a mut [f64],
    sg: &'a mut [f64],
    /// Σ g (w S g)ᵀ, column-major N × N, lower triangle.
    geometric: &'a mut [f64],
}

impl<'a, const D: usize, const N: usize, const V: usize> PlainTangent<'a, D, N, V> {
    pub(super) fn new(scratch: &'a mut [f64], symmetric: bool) -> Self {
        assert!(
            D * N <= MAX_DOF && V <= MAX_VOIGT && N <= MAX_SHAPES && D <= MAX_DIM,
            "element too large"
        );
        let (b, rest) = scratch.split_at_mut(BATCH_LEN);
        let (db, rest) = rest.split_at_mut(BATCH_LEN);
        let (product, rest) = rest.split_at_mut(MAX_DOF * MAX_DOF);
        let (g, rest) = rest.split_at_mut(GEOMETRIC_LEN);
        let (sg, geometric) = rest.split_at_mut(GEOMETRIC_LEN);
        let product = &mut product[..D * N * D * N];
        product.fill(0.0);
        let geometric = &mut geometric[..N * N];
        geometric.fill(0.0);
        PlainTangent {
            b,
            db,
            product,
            symmetric,
            filled: 0,
            g,
            sg,
            geometric,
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

    /// Gathers the point's columns of G_kl = Σ w g_kᵀ S g_l: g_p,i and w (S g_k)_i.
    #[inline]
    fn add_geometric(&mut self, g: &[SVector<f64, D>; N], stress: &SMatrix<f64, D, D>, w: f64) {
        let col0 = self.filled * D;
        let ws = w * stress;
        for (k, gk) in g.iter().enumerate() {
            let sgk = ws * gk;
            for i in 0..D {
                self.g[(col0 + i) * N + k] = gk[i];
                self.sg[(col0 + i) * N + k] = sgk[i];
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
        let m = D * self.filled;
        matmul(
            faer::MatMut::from_column_major_slice_mut(self.geometric, N, N),
            BlockStructure::TriangularLower,
            faer::Accum::Add,
            faer::MatRef::from_column_major_slice(&self.g[..N * m], N, m),
            BlockStructure::Rectangular,
            faer::MatRef::from_column_major_slice(&self.sg[..N * m], N, m).transpose(),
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
        for l in 0..N {
            for k in l..N {
                let v = self.geometric[l * N + k];
                for a in 0..D {
                    kmat[(k * D + a) * n + l * D + a] += v;
                    if k != l {
                        kmat[(l * D + a) * n + k * D + a] += v;
                    }
                }
            }
        }
    }
}
