//! The tangent of an element's linear energy terms through its pair tensor (the
//! precomputed "invariant" form of Saint Venant–Kirchhoff ANCF elements; cf. Garcia-Vallejo
//! et al. 2004, Nonlinear Dyn. 35, for the cable and beam version).
//!
//! With nodal vectors e_k and F = Σ e_k g_kᵀ, the Green strain at a point is linear in the
//! N(N+1)/2 pair products s_u = e_k·e_b (u = (k, b), k ≤ b):
//!   ε = ½(FᵀF − F₀ᵀF₀) = Σ_u Δs_u γ_u,
//! γ_u the Voigt vector (engineering shear) of ½ m_u sym(g_k g_bᵀ), m_u = 1 for k = b and 2
//! otherwise. A linear law σ = D ε makes the energy of all linear terms and points
//!   U = ½ Σ_p w_p εᵀ D ε = ½ Δsᵀ T Δs,  T = Σ_p w_p Γ_pᵀ D Γ_p  (P × P, P = N(N+1)/2),
//! and T is formed once per element. With σ = T Δs and Π_kb = c_kb σ_(kb) (c = 2 for k = b,
//! 1 otherwise) the force is f_k = Σ_b Π_kb e_b, and its tangent
//!   ∂f_k/∂e_l = Π_kl I + Σ_b Σ_d c_kb c_ld T_(kb)(ld) e_b e_dᵀ.
//! The structural damping σ = D(ε + α ε̇) ([`super::viscous`]) is the same with Δs + α ṡ,
//! ṡ_u = ė_k·e_b + e_k·ė_b, and the Newton matrix c_K ∂f/∂e + c_D ∂f/∂ė replaces e_dᵀ by
//! ((c_K + c_D α) e_d + c_K α ė_d)ᵀ and Π by c_K Π.
//!
//! Per tangent this costs P·N²·D + N³·D² multiply–adds, independent of the number of points,
//! against (D N)² V / 2 per point of the pointwise product ([`super::tangent_batch`]); the
//! layered tire plate (3–4 plies × 32 points, P = 136) does about 7× fewer, and its tangent
//! takes 43 µs instead of 175 µs (4-ply laminate, divan). Forming T, a rank-V·n_points
//! update of P × P, costs about four to five pointwise tangents of such an element (0.64 ms
//! against 0.145 ms in the tire run), so an element takes the first [`PAIR_AFTER`] − 1
//! tangents of a run pointwise and forms T at the next one, once the pointwise tangents
//! have cost as much as forming it (the rent-or-buy rule: never more than twice the better
//! choice in hindsight); a run that stops earlier would not earn the cost back (the
//! four-tire Jackal keeps its one matrix for 50 steps, a 5-step check of the 90 × 24 tire
//! takes five). It keeps T. The count restarts with every run
//! ([`crate::model::StructuralModel::restart_tangent_counts`]), so the path a tangent takes
//! depends only on its place in the run: two runs of one model are bit-identical (runs of
//! one model object must not overlap in time).
//! The force itself stays the pointwise pass: T streams more memory than the points do.
//! Both products of the tangent run in register tiles (eight rows, or eight columns, of the
//! three components at once), which read T and X from cache without a store per
//! multiply–add: 0.67× the time of the column-by-column form on the 4×4×2 plate and
//! 0.76× on the laminate (divan, paired).
//!
//! Round-off: position vectors enter the pair products relative to the element's first
//! position vector (ê_k = e_k − e_c), which the strain does not see (Σ g_k = 0 over the
//! position functions), so the products do not grow with the distance from the origin; and
//! Δs_u = ê_k·û_b + û_k·ê_b − û_k·û_b from the displacement û carries no cancellation.
//!
//! The kernel is the project's own, written here by hand.

use super::continuum::{voigt_pairs, Constitutive, Term};
use super::point_blocks::madd;
use std::cell::RefCell;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;

/// T of an element's linear energy terms.
#[derive(Clone)]
pub(crate) struct PairTensor {
    /// H, the lower triangle of T with its diagonal halved (T = H + Hᵀ), column by column
    /// (P(P+1)/2 values).
    packed: Vec<f64>,
    /// Shape functions whose vectors are positions, the first one the origin of the others;
    /// empty when the shape functions are not a partition of unity over them.
    positions: Vec<usize>,
}

/// Tangents of a run an element takes pointwise before it takes them from its pair tensor
/// (module doc).
pub(super) const PAIR_AFTER: u32 = 6;

/// An element's pair tensor, formed at its [`PAIR_AFTER`]-th tangent of a run (None when
/// the pointwise product is cheaper or the law has no linear energy term) and kept.
#[derive(Default)]
pub struct PairCache {
    tensor: OnceLock<Option<PairTensor>>,
    /// Tangents asked for since the run began ([`PairCache::restart`]).
    requests: AtomicU32,
}

impl Clone for PairCache {
    fn clone(&self) -> Self {
        PairCache {
            tensor: self.tensor.clone(),
            requests: AtomicU32::new(self.requests.load(Ordering::Relaxed)),
        }
    }
}

impl std::fmt::Debug for PairCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.tensor.get() {
            None => write!(f, "PairCache(not formed)"),
            Some(None) => write!(f, "PairCache(pointwise)"),
            Some(Some(t)) => write!(f, "PairCache({} values)", t.packed.len()),
        }
    }
}

thread_local! {
    /// The products X = L R, their transpose, Z and the pair strains and stresses of one
    /// tangent, per thread.
    static PAIR_SCRATCH: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

const fn pair_count(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Index of the pair (k, b) (either order) in the order (0,0), (0,1) … (0,N−1), (1,1) …
#[inline]
fn pair_index(n: usize, k: usize, b: usize) -> usize {
    let (k, b) = if k <= b { (k, b) } else { (b, k) };
    k * n - k * k.saturating_sub(1) / 2 + (b - k)
}

/// Start of column v of a packed lower triangle of size p.
#[inline]
fn column_start(p: usize, v: usize) -> usize {
    v * p - v * v.saturating_sub(1) / 2
}

/// The terms the pair tensor covers: plain terms with a constant D.
pub(super) fn covered<const V: usize>(law: &Constitutive<V>) -> bool {
    law.linear_matrix().is_some()
}

impl PairCache {
    /// The tensor of `terms` for this tangent: None for the run's first [`PAIR_AFTER`] − 1
    /// tangents, then the tensor (formed once). `vectors_per_node` tells which shape
    /// functions are positions (the first of each node's vectors).
    pub(super) fn get<const D: usize, const N: usize, const V: usize>(
        &self,
        terms: &[Term<D, N, V>],
        vectors_per_node: usize,
    ) -> Option<&PairTensor> {
        if self.requests.fetch_add(1, Ordering::Relaxed) + 1 < PAIR_AFTER {
            return None;
        }
        self.tensor
            .get_or_init(|| PairTensor::build(terms, vectors_per_node))
            .as_ref()
    }

    /// A run begins: its first tangents are pointwise again, whether or not an earlier run
    /// formed the tensor, so that every run takes the same path.
    pub(super) fn restart(&self) {
        self.requests.store(0, Ordering::Relaxed);
    }
}

impl PairTensor {
    fn build<const D: usize, const N: usize, const V: usize>(
        terms: &[Term<D, N, V>],
        vectors_per_node: usize,
    ) -> Option<Self> {
        let linear: Vec<_> = terms
            .iter()
            .filter_map(|t| match t {
                Term::Plain { points, law } => law.linear_matrix().map(|d| (points, d)),
                _ => None,
            })
            .collect();
        let n_points: usize = linear.iter().map(|(points, _)| points.len()).sum();
        let p = pair_count(N);
        // Multiply–adds of one tangent either way (module doc); the pair form also forms
        // σ = T x from the packed triangle (2·p² counted for it).
        let pointwise = n_points * (D * N) * (D * N) * V / 2;
        let paired = p * N * N * D + N * N * N * D * D + 2 * p * p;
        // (The fused products below are written for spatial elements.)
        if D != 3 || n_points == 0 || paired > pointwise {
            return None;
        }
        let pairs = voigt_pairs::<V>();
        // T's lower triangle from batches of points: T += A Wᵀ, the columns of A the rows of
        // Γ_p and those of W the rows of w D Γ_p.
        const BATCH: usize = 64;
        let mut full = vec![0.0; p * p];
        let mut a = vec![0.0; p * V * BATCH];
        let mut w_cols = vec![0.0; p * V * BATCH];
        let mut gamma = vec![0.0; V * p];
        for (points, d) in &linear {
            let mut filled = 0;
            let count = points.len();
            for (index, point) in points.iter().enumerate() {
                let g = &point.g;
                for k in 0..N {
                    for b in k..N {
                        let u = pair_index(N, k, b);
                        let m = if k == b { 0.5 } else { 1.0 };
                        for (v, &(i, j)) in pairs.iter().enumerate() {
                            gamma[v * p + u] = if i == j {
                                m * g[k][i] * g[b][i]
                            } else {
                                m * (g[k][i] * g[b][j] + g[k][j] * g[b][i])
                            };
                        }
                    }
                }
                for v in 0..V {
                    let col = filled * V + v;
                    a[col * p..(col + 1) * p].copy_from_slice(&gamma[v * p..(v + 1) * p]);
                    let out = &mut w_cols[col * p..(col + 1) * p];
                    out.fill(0.0);
                    for s in 0..V {
                        let c = point.w * d[(v, s)];
                        if c != 0.0 {
                            for (o, x) in out.iter_mut().zip(&gamma[s * p..(s + 1) * p]) {
                                *o += c * x;
                            }
                        }
                    }
                }
                filled += 1;
                if filled == BATCH || index + 1 == count {
                    accumulate_lower(&mut full, &a, &w_cols, p, filled * V);
                    filled = 0;
                }
            }
        }
        let mut packed = Vec::with_capacity(p * (p + 1) / 2);
        for v in 0..p {
            packed.extend_from_slice(&full[v * p + v..(v + 1) * p]);
            // H stores T's lower triangle with the diagonal halved: T = H + Hᵀ.
            let diagonal = column_start(p, v);
            packed[diagonal] *= 0.5;
        }
        Some(PairTensor {
            packed,
            positions: positions::<D, N, V>(terms, vectors_per_node),
        })
    }

    /// Adds to `kmat` (row-major (D·N)²) the tangent of the covered terms' force:
    /// c_K Π ⊗ I + Σ c c T e_b ẽ_dᵀ with ẽ_d = own e_d + c_K α ė_d (module doc). `u = e − e₀`;
    /// with `rate = (ė, α)` the stress is that of Δs (when `elastic`) + α ṡ.
    ///
    /// In matrix form K = R_eᵀ T R + c_K Π ⊗ I, where row u = (a, b) of R (P × D·N) holds
    /// c_u ẽ_b in the columns of vector a and c_u ẽ_a in those of b (R_e the same with ê).
    /// T = H + Hᵀ with H its stored lower triangle (diagonal halved), so
    /// K = R_eᵀ (H R) + (Rᵀ (H R_e))ᵀ, and without rates (R = R_e) the second product is the
    /// transpose of the first: every product runs down the stored columns.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn add_tangent<const D: usize, const N: usize>(
        &self,
        e: &[f64],
        u: &[f64],
        rate: Option<(&[f64], f64)>,
        elastic: bool,
        c_k: f64,
        own: f64,
        kmat: &mut [f64],
    ) {
        let p = pair_count(N);
        let nd = N * D;
        // ê, û and ê̇ with positions relative to the first one.
        let relative = |x: &[f64]| relative_vectors::<D, N>(x, &self.positions);
        let eh = relative(e);
        let uh = relative(u);
        let vh = rate.map(|(v, _)| relative(v));
        let alpha = rate.map_or(0.0, |(_, a)| a);
        let dot = |a: &[f64; D], b: &[f64; D]| (0..D).map(|i| a[i] * b[i]).sum::<f64>();
        // ẽ_d = own ê_d + c_K α ê̇_d.
        let mut right = eh;
        for d in 0..N {
            for i in 0..D {
                let rate = vh.as_ref().map_or(0.0, |vh| c_k * alpha * vh[d][i]);
                right[d][i] = own * eh[d][i] + rate;
            }
        }
        let symmetric = vh.is_none() && own == 1.0;
        PAIR_SCRATCH.with_borrow_mut(|scratch| {
            scratch.resize(2 * p * nd + 2 * nd * nd + 2 * p, 0.0);
            let (x, rest) = scratch.split_at_mut(p * nd);
            let (xt, rest) = rest.split_at_mut(p * nd);
            let (z, rest) = rest.split_at_mut(nd * nd);
            let (z_rates, rest) = rest.split_at_mut(nd * nd);
            let (strain, sigma) = rest.split_at_mut(p);
            // The strain-like pair values and σ = T (Δs + α ṡ) = H x + Hᵀ x.
            for (v, (k, b)) in pairs(N).enumerate() {
                let mut s = 0.0;
                if elastic {
                    s += dot(&eh[k], &uh[b]) + dot(&uh[k], &eh[b]) - dot(&uh[k], &uh[b]);
                }
                if let Some(vh) = &vh {
                    s += alpha * (dot(&vh[k], &eh[b]) + dot(&eh[k], &vh[b]));
                }
                strain[v] = s;
            }
            sigma.fill(0.0);
            for v in 0..p {
                let column = self.column(p, v);
                let along = dot_lanes(column, &strain[v..]);
                axpy(&mut sigma[v..], strain[v], column);
                sigma[v] += along;
            }
            // z holds rows (k, i) of R_eᵀ H R contiguously: z[(k·D + i)·nd + (l·D + j)].
            self.contract::<D, N>(&eh, &right, x, xt, z);
            if symmetric {
                add_with_transpose(kmat, z, z, nd);
            } else {
                // Rᵀ H R_e, whose transpose is the second half.
                self.contract::<D, N>(&right, &eh, x, xt, z_rates);
                add_with_transpose(kmat, z, z_rates, nd);
            }
            // c_K Π_kl on the diagonal of block (k, l).
            for (v, (k, l)) in pairs(N).enumerate() {
                let pi = c_k * sigma[v] * if k == l { 2.0 } else { 1.0 };
                for i in 0..D {
                    kmat[(k * D + i) * nd + l * D + i] += pi;
                    if k != l {
                        kmat[(l * D + i) * nd + k * D + i] += pi;
                    }
                }
            }
        });
    }

    /// z = R_leftᵀ (H R_right) (rows (k, i) contiguous), through x = H R_right (column-major
    /// p × nd) and its transpose xt. Both products are register-tiled: column (a, i) of x
    /// is Σ_b c_ab right_b[i] · (column (a, b) of H), and row (k, i) of z is
    /// Σ_b c_kb left_b[i] · (row (k, b) of xt), c = 2 on the diagonal pairs.
    fn contract<const D: usize, const N: usize>(
        &self,
        left: &[[f64; D]; N],
        right: &[[f64; D]; N],
        x: &mut [f64],
        xt: &mut [f64],
        z: &mut [f64],
    ) {
        const ROWS: usize = 8;
        const COLS: usize = 8;
        let (p, nd) = (pair_count(N), N * D);
        // Pair columns of vector a and their coefficients; the pair index grows with b.
        let pairs_of = |a: usize, vectors: &[[f64; D]; N]| {
            let mut columns = [0usize; N];
            let mut coef = [[0.0; 3]; N];
            for b in 0..N {
                columns[b] = pair_index(N, a, b);
                let c = if a == b { 2.0 } else { 1.0 };
                for i in 0..D.min(3) {
                    coef[b][i] = c * vectors[b][i];
                }
            }
            (columns, coef)
        };
        for a in 0..N {
            let (columns, coef) = pairs_of(a, right);
            for r0 in (0..p).step_by(ROWS) {
                let len = ROWS.min(p - r0);
                let out = |i: usize| (a * D + i) * p + r0;
                // Columns that cover the whole tile, in registers; row r of column v sits at
                // column[r − v].
                let mut acc = [[0.0; ROWS]; 3];
                let full = if len == ROWS {
                    columns.partition_point(|&v| v <= r0)
                } else {
                    0
                };
                for (&v, c) in columns[..full].iter().zip(&coef) {
                    let at = column_start(p, v) + r0 - v;
                    let tile: &[f64; ROWS] =
                        self.packed[at..at + ROWS].try_into().expect("ROWS rows");
                    madd_rows(&mut acc, c, tile);
                }
                for (i, row) in acc.iter().enumerate().take(D) {
                    for (o, &value) in x[out(i)..][..len].iter_mut().zip(row) {
                        *o = value;
                    }
                }
                // The columns that begin inside the tile (or a short last tile).
                for (&v, c) in columns.iter().zip(&coef).skip(full) {
                    if v >= r0 + len {
                        break;
                    }
                    let column = self.column(p, v);
                    for r in r0.max(v)..r0 + len {
                        for (i, &ci) in c.iter().enumerate().take(D) {
                            x[out(i) + r - r0] = madd(ci, column[r - v], x[out(i) + r - r0]);
                        }
                    }
                }
            }
        }
        transpose(x, p, nd, xt);
        for k in 0..N {
            let (rows, coef) = pairs_of(k, left);
            for c0 in (0..nd).step_by(COLS) {
                let len = COLS.min(nd - c0);
                let out = |i: usize| (k * D + i) * nd + c0;
                if len == COLS {
                    let mut acc = [[0.0; COLS]; 3];
                    for (&v, c) in rows.iter().zip(&coef) {
                        let tile: &[f64; COLS] =
                            xt[v * nd + c0..][..COLS].try_into().expect("COLS columns");
                        madd_rows(&mut acc, c, tile);
                    }
                    for (i, row) in acc.iter().enumerate().take(D) {
                        z[out(i)..][..COLS].copy_from_slice(row);
                    }
                } else {
                    for i in 0..D {
                        z[out(i)..][..len].fill(0.0);
                    }
                    for (&v, c) in rows.iter().zip(&coef) {
                        for (i, &ci) in c.iter().enumerate().take(D) {
                            axpy(&mut z[out(i)..][..len], ci, &xt[v * nd + c0..][..len]);
                        }
                    }
                }
            }
        }
    }

    /// Column v of the stored lower triangle (rows v..p).
    #[inline]
    fn column(&self, p: usize, v: usize) -> &[f64] {
        let start = column_start(p, v);
        &self.packed[start..start + p - v]
    }
}

/// kmat += a + bᵀ (all n × n row-major), by tiles.
fn add_with_transpose(kmat: &mut [f64], a: &[f64], b: &[f64], n: usize) {
    for (out, &av) in kmat.iter_mut().zip(a) {
        *out += av;
    }
    for r0 in (0..n).step_by(TILE) {
        for c0 in (0..n).step_by(TILE) {
            for r in r0..(r0 + TILE).min(n) {
                for c in c0..(c0 + TILE).min(n) {
                    kmat[r * n + c] += b[c * n + r];
                }
            }
        }
    }
}

/// The pairs (k, b), k ≤ b, in index order.
fn pairs(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |k| (k..n).map(move |b| (k, b)))
}

/// acc_i += c_i · tile for the three rows i (a register tile).
#[inline(always)]
fn madd_rows<const L: usize>(acc: &mut [[f64; L]; 3], c: &[f64; 3], tile: &[f64; L]) {
    for (row, &ci) in acc.iter_mut().zip(c) {
        for (o, &t) in row.iter_mut().zip(tile) {
            *o = madd(ci, t, *o);
        }
    }
}

/// y += a x, fused where the target has FMA.
#[inline(always)]
fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    for (o, &xv) in y.iter_mut().zip(x) {
        *o = madd(a, xv, *o);
    }
}

/// Σ a_i b_i in four lanes (so that it vectorizes), summed at the end.
#[inline]
fn dot_lanes(a: &[f64], b: &[f64]) -> f64 {
    let mut lanes = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            lanes[l] = madd(x[l], y[l], lanes[l]);
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

/// Tiles of the blocked transposes.
const TILE: usize = 8;

/// out (rows × cols, column-major) = inᵀ for `input` cols × rows column-major, by tiles.
fn transpose(input: &[f64], rows: usize, cols: usize, out: &mut [f64]) {
    for c0 in (0..cols).step_by(TILE) {
        for r0 in (0..rows).step_by(TILE) {
            for c in c0..(c0 + TILE).min(cols) {
                for r in r0..(r0 + TILE).min(rows) {
                    out[r * cols + c] = input[c * rows + r];
                }
            }
        }
    }
}

/// T += A Wᵀ (lower triangle), A and W p × m column-major.
fn accumulate_lower(full: &mut [f64], a: &[f64], w: &[f64], p: usize, m: usize) {
    use faer::linalg::matmul::triangular::{matmul, BlockStructure};
    matmul(
        faer::MatMut::from_column_major_slice_mut(full, p, p),
        BlockStructure::TriangularLower,
        faer::Accum::Add,
        faer::MatRef::from_column_major_slice(&a[..p * m], p, m),
        BlockStructure::Rectangular,
        faer::MatRef::from_column_major_slice(&w[..p * m], p, m).transpose(),
        BlockStructure::Rectangular,
        1.0,
        faer::Par::Seq,
    );
}

/// The N vectors of length D in `x`, those listed in `positions` taken relative to the
/// first of them (which becomes zero).
pub(crate) fn relative_vectors<const D: usize, const N: usize>(
    x: &[f64],
    positions: &[usize],
) -> [[f64; D]; N] {
    let mut out: [[f64; D]; N] = std::array::from_fn(|k| std::array::from_fn(|i| x[k * D + i]));
    if let Some((&c, rest)) = positions.split_first() {
        let origin = out[c];
        for &k in rest.iter().chain(std::iter::once(&c)) {
            for i in 0..D {
                out[k][i] -= origin[i];
            }
        }
    }
    out
}

/// The first vector of each node when the shape functions of those vectors sum to one
/// (their gradients to zero at every point of the covered terms), else none.
fn positions<const D: usize, const N: usize, const V: usize>(
    terms: &[Term<D, N, V>],
    vectors_per_node: usize,
) -> Vec<usize> {
    if vectors_per_node == 0 || !N.is_multiple_of(vectors_per_node) {
        return Vec::new();
    }
    let candidates: Vec<usize> = (0..N).step_by(vectors_per_node).collect();
    let unity = terms.iter().all(|t| match t {
        Term::Plain { points, law } if covered(law) => points.iter().all(|point| {
            (0..D).all(|i| {
                let sum: f64 = candidates.iter().map(|&k| point.g[k][i]).sum();
                let size: f64 = candidates.iter().map(|&k| point.g[k][i].abs()).sum();
                sum.abs() <= 1e-10 * size.max(f64::MIN_POSITIVE)
            })
        }),
        _ => true,
    });
    if unity {
        candidates
    } else {
        Vec::new()
    }
}

#[cfg(test)]
impl PairCache {
    /// A cache that never forms the tensor (the pointwise tangent), for comparisons.
    pub(super) fn pointwise() -> Self {
        let tensor = OnceLock::new();
        let _ = tensor.set(None);
        PairCache {
            tensor,
            requests: AtomicU32::new(0),
        }
    }
}

#[cfg(test)]
#[path = "pair_tensor_tests.rs"]
mod tests;
