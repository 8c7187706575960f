//! The one place where Newton matrices are factorized.
//!
//! A matrix is given by its values on a fixed list of `(row, column)` slots (duplicates
//! summed), the pattern that a system compiles once. It is equilibrated symmetrically,
//! Ã = D A D with d_i = 1/√|A_ii| (1 where A_ii is zero or at round-off of the largest
//! diagonal), and a solve returns x = D ỹ for Ã ỹ = D b.
//!
//! Newton matrices of mechanical systems are symmetric up to a small part (follower
//! pressure, damping and friction, gyroscopic terms), and their pattern is symmetric. So
//! the factorization is the LDLᵀ of the symmetric part S = (Ã + Ãᵀ)/2 on a minimum-degree
//! (AMD) ordering of the symmetric pattern (faer's supernodal Cholesky), and a solve is
//!   ỹ₀ = S⁻¹ b̃,  then, when ‖b̃ − Ã ỹ₀‖ > τ ‖b̃‖, GMRES on Ã ỹ = b̃ right-preconditioned
//! by S⁻¹ from ỹ₀ ([`crate::gmres`]; one product with Ã and one S⁻¹ per iteration, where
//! BiCGStab takes two of each) to τ = 1e-12. Pivots of the wrong sign or
//! below 1e-13 (the zero block of constraint multipliers eliminated before their
//! coordinates) are replaced by ±1e-8 (dynamic regularization), which only the
//! preconditioner sees: the Krylov iteration solves the true matrix. Where chains of such
//! pivots overflow L (each grows it by 1e8; the four-tire Jackal's saddle point does), the
//! LDLᵀ is redone with pivots below 1e-6 replaced by ±1e-3, a weaker preconditioner that the
//! iteration corrects. When the iteration
//! does not reach τ, checked on the true residual (an indefinite or strongly unsymmetric
//! matrix), the solve falls back to faer's sparse LU with partial pivoting (COLAMD
//! ordering) of Ã, computed once per factor. Inexact solves (Newton's, η ≥ 1e-8,
//! [`Factor::solve_within`]) instead keep the Krylov iterate when it reduced the residual
//! (the Newton matrix is an approximation anyway, and the integrator's contraction monitor
//! decides), and for an iterate known to diverge skip the LU and report failure. A
//! double-precision factor whose S⁻¹ b̃ once met Ã ỹ = b̃ to 1e-12 (Ã symmetric, no pivot
//! regularized: the cable, beams, rigid bodies without gyroscopic terms) is a direct solver
//! of Ã; its later inexact solves return S⁻¹ b̃ without the check, whose product with Ã
//! costs as much as the triangular solves on banded patterns.
//! Both symbolic analyses are done once per pattern; the numeric storage of a factor is
//! reused by [`SparseSolver::refactor`].
//!
//! Mixed precision: on patterns of 8,000 unknowns or more, S is factored in single
//! precision (f32 L and D: half the memory traffic of the factorization and of every
//! preconditioner application, which dominate both on the tire meshes), while Ã, the
//! Krylov iteration and its convergence checks stay in double precision, so a solve meets
//! the same tolerance. A single-precision factor must make the iteration converge; where it
//! does not (S too ill-conditioned for f32), the double-precision LDLᵀ of the same S is
//! formed and solves, and every later factor of that pattern is double precision.
//!
//! Why not LU first: faer's LU bounds its fill by the column elimination tree of ÃᵀÃ; on
//! the tire meshes that is 3–4× the fill of the symmetric ordering (issue 17's measurement).

use crate::gmres::gmres;
use crate::vectors::norm2;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::linalg::solvers::SolveCore;
use faer::matrix_free::LinOp;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, Conj, MatMut, MatRef, Par, Side};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// Patterns of at least this many unknowns factor S in single precision first (see the
/// module doc).
const SINGLE_PRECISION_MIN: usize = 8_000;

/// Relative residual to which a solve is iterated.
const SOLVE_TOLERANCE: f64 = 1e-12;
/// Solves asked for this tolerance or a looser one are inexact (Newton's): they never fall
/// back to LU.
const INEXACT: f64 = 1e-8;
/// True relative residual a converged Krylov solve must meet.
const CHECK_TOLERANCE: f64 = 1e-10;
/// GMRES iterations before a solve falls back to LU (each applies Ã and S⁻¹ once), and
/// the iterations between its restarts.
const MAX_KRYLOV_ITERATIONS: usize = 80;
const KRYLOV_RESTART: usize = 40;
/// Dynamic regularization of the LDLᵀ pivots (equilibrated scale, diagonal ≈ ±1).
const PIVOT_THRESHOLD: f64 = 1e-13;
/// The regularization of a second LDLᵀ when the first broke down (non-finite L: chains of
/// pivots replaced by 1e-8 grow the factor by 1e8 each): pivots below 1e-6 become ±1e-3.
const RETRY_PIVOT_THRESHOLD: f64 = 1e-6;
const RETRY_PIVOT_REPLACEMENT: f64 = 1e-3;
const PIVOT_REPLACEMENT: f64 = 1e-8;

/// Counters of the work done on one pattern (all factors and solves).
#[derive(Debug, Default)]
pub struct SolverStats {
    pub factorizations: AtomicUsize,
    pub solves: AtomicUsize,
    pub krylov_iterations: AtomicUsize,
    pub lu_fallbacks: AtomicUsize,
    /// Inexact solves returned without the residual check (see [`Factor::solve_within`]).
    pub unchecked_solves: AtomicUsize,
}

/// A fixed sparsity pattern and its symbolic analyses.
#[derive(Debug)]
struct Structure {
    n: usize,
    slot_count: usize,
    /// `(slot, row)` of the diagonal slots, in slot order.
    diagonal: Vec<(u32, u32)>,
    /// Compressed columns of A, and each slot's position in them.
    csc: SymbolicSparseColMat<usize>,
    csc_position: Vec<u32>,
    /// Lower triangle of the pattern of A + Aᵀ, and for each of its entries (r, c) the
    /// positions in `csc` of (r, c) and of (c, r) ([`NO_ENTRY`] where absent): S is formed
    /// from Ã in one sequential pass, S_rc = (Ã_rc + Ã_cr)/2.
    lower: SymbolicSparseColMat<usize>,
    lower_sources: Vec<(u32, u32)>,
    /// Symbolic LDLᵀ (AMD), None when faer refuses the pattern.
    cholesky: OnceLock<Option<SymbolicCholesky<usize>>>,
    lu: OnceLock<SymbolicLu<usize>>,
    stats: SolverStats,
    /// Set once a single-precision LDLᵀ failed to precondition a solve on this pattern:
    /// its later factors are double precision.
    single_failed: AtomicBool,
    /// Workspace of the numeric LDLᵀ and the single-precision copy of S, kept between
    /// factorizations: on large meshes they take hundreds of MB, which allocated afresh the
    /// kernel zeroes page by page at every factorization.
    scratch: Mutex<LdltScratch>,
}

/// See [`Structure::scratch`].
#[derive(Default)]
struct LdltScratch {
    workspace: Option<(StackReq, MemBuffer)>,
    lower32: Vec<f32>,
}

impl std::fmt::Debug for LdltScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LdltScratch")
            .field(
                "workspace_bytes",
                &self.workspace.as_ref().map(|w| w.0.size_bytes()),
            )
            .field("lower32", &self.lower32.len())
            .finish()
    }
}

impl LdltScratch {
    /// A workspace of at least `req`, the kept one when it is large enough.
    fn workspace(&mut self, req: StackReq) -> &mut MemBuffer {
        let fits = self.workspace.as_ref().is_some_and(|(have, _)| {
            have.size_bytes() >= req.size_bytes() && have.align_bytes() >= req.align_bytes()
        });
        if !fits {
            self.workspace = None;
            self.workspace = Some((req, MemBuffer::new(req)));
        }
        &mut self.workspace.as_mut().expect("formed above").1
    }
}

/// A fixed sparsity pattern and its symbolic analyses.
#[derive(Debug)]
pub struct SparseSolver {
    s: Arc<Structure>,
}

/// A numeric factorization of one matrix on the pattern.
#[derive(Debug)]
pub struct Factor {
    s: Arc<Structure>,
    scale: Vec<f64>,
    /// Ã on the compressed columns.
    values: Vec<f64>,
    /// L and D of S (empty when the pattern has no symbolic LDLᵀ, or when S was factored
    /// in single precision and that factor has served).
    ldlt: Vec<f64>,
    ldlt_ok: bool,
    /// L and D of S in single precision, with the lower triangle of S they came from, for a
    /// double-precision factor formed at the first solve the single one cannot precondition.
    single: Option<SingleLdlt>,
    lu: OnceLock<Option<Lu<usize, f64>>>,
    /// Set once S⁻¹ b̃ of the double-precision LDLᵀ met Ã ỹ = b̃ to [`SOLVE_TOLERANCE`]: Ã
    /// is then S (symmetric) and the factor sound, so later inexact solves skip the check.
    exact_direct: AtomicBool,
}

/// A single-precision LDLᵀ of S and S itself (double precision, lower triangle).
#[derive(Debug)]
struct SingleLdlt {
    ldlt: Vec<f32>,
    lower_values: Vec<f64>,
    signs: Vec<i8>,
    double: OnceLock<Option<Vec<f64>>>,
}

/// The compressed columns of the n × n pattern of `slots` (duplicates merged, rows sorted)
/// and each slot's position in them: a counting sort by column, then each column's distinct
/// rows sorted, O(slots + Σ u log u) for u distinct rows per column. (faer's
/// `try_new_from_indices` sorts all slots, which on a tire's millions of element-block slots
/// took a quarter of a one-step run.)
pub(crate) fn compress(
    n: usize,
    slots: impl Iterator<Item = (usize, usize)> + Clone,
) -> (SymbolicSparseColMat<usize>, Vec<u32>) {
    let mut start = vec![0usize; n + 1];
    for (r, c) in slots.clone() {
        assert!(
            r < n && c < n,
            "slot ({r}, {c}) outside the {n} x {n} matrix"
        );
        start[c + 1] += 1;
    }
    for c in 0..n {
        start[c + 1] += start[c];
    }
    let count = start[n];
    let narrow = |k: usize| u32::try_from(k).expect("fewer than 2^32 matrix slots");
    let mut next = start.clone();
    let (mut slot_of, mut row_of) = (vec![0u32; count], vec![0u32; count]);
    for (k, (r, c)) in slots.enumerate() {
        slot_of[next[c]] = narrow(k);
        row_of[next[c]] = narrow(r);
        next[c] += 1;
    }
    drop(next);
    let mut col_ptr = Vec::with_capacity(n + 1);
    col_ptr.push(0);
    let mut row_idx: Vec<usize> = Vec::new();
    let mut seen_in = vec![usize::MAX; n];
    let mut place = vec![0u32; n];
    let mut position = vec![0u32; count];
    for c in 0..n {
        let first = row_idx.len();
        for &r in &row_of[start[c]..start[c + 1]] {
            let r = r as usize;
            if seen_in[r] != c {
                seen_in[r] = c;
                row_idx.push(r);
            }
        }
        row_idx[first..].sort_unstable();
        for (k, &r) in row_idx[first..].iter().enumerate() {
            place[r] = narrow(first + k);
        }
        for p in start[c]..start[c + 1] {
            position[slot_of[p] as usize] = place[row_of[p] as usize];
        }
        col_ptr.push(row_idx.len());
    }
    (
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        position,
    )
}

impl SparseSolver {
    /// The pattern of an n × n matrix with values on `slots` (indices below n; a slot
    /// outside panics: patterns are compiled by the solver, not read from input).
    pub fn new(n: usize, slots: impl IntoIterator<Item = (usize, usize), IntoIter: Clone>) -> Self {
        let slots = slots.into_iter();
        let (csc, csc_position) = compress(n, slots.clone());
        let (lower, _) = compress(n, slots.clone().map(|(r, c)| (r.max(c), r.min(c))));
        let lower_sources = transposed_sources(&csc, &lower);
        let diagonal = slots
            .enumerate()
            .filter(|(_, (r, c))| r == c)
            .map(|(k, (r, _))| (k as u32, r as u32))
            .collect();
        SparseSolver {
            s: Arc::new(Structure {
                n,
                slot_count: csc_position.len(),
                diagonal,
                csc,
                csc_position,
                lower,
                lower_sources,
                cholesky: OnceLock::new(),
                lu: OnceLock::new(),
                stats: SolverStats::default(),
                single_failed: AtomicBool::new(false),
                scratch: Mutex::new(LdltScratch::default()),
            }),
        }
    }

    pub fn size(&self) -> usize {
        self.s.n
    }

    /// What the factors and solves on this pattern have done so far.
    pub fn stats(&self) -> &SolverStats {
        &self.s.stats
    }

    /// Factors the matrix of `values` (one per slot, equilibrated as above); None when it is
    /// singular.
    pub fn factor(&self, values: &[f64]) -> Option<Factor> {
        self.factor_with(values, None, true)
    }

    /// As [`SparseSolver::factor`], reusing the storage of a factor no longer needed; when
    /// the LDLᵀ fails the LU is left to the first exact solve (an inexact solve then
    /// reports failure), so None means only non-finite values.
    pub fn refactor(&self, values: &[f64], spare: Option<Factor>) -> Option<Factor> {
        self.factor_with(values, spare, false)
    }

    fn factor_with(&self, values: &[f64], spare: Option<Factor>, eager_lu: bool) -> Option<Factor> {
        let s = &self.s;
        s.stats.factorizations.fetch_add(1, Ordering::Relaxed);
        let (mut csc_values, mut ldlt, spare_single) = match spare {
            Some(f) if Arc::ptr_eq(&f.s, s) => (f.values, f.ldlt, f.single),
            _ => (Vec::new(), Vec::new(), None),
        };
        assert_eq!(values.len(), s.slot_count, "one value per pattern slot");
        let mut diagonal = vec![0.0; s.n];
        let mut signs = vec![-1i8; s.n];
        for &(k, r) in &s.diagonal {
            let v = values[k as usize];
            diagonal[r as usize] += v;
            if v > 0.0 {
                signs[r as usize] = 1;
            }
        }
        let scale = equilibration(&diagonal);
        csc_values.clear();
        csc_values.resize(s.csc.row_idx().len(), 0.0);
        for (&p, v) in s.csc_position.iter().zip(values) {
            csc_values[p as usize] += v;
        }
        if !scale_compressed(&s.csc, &scale, &mut csc_values) {
            return None;
        }
        let cholesky = s.cholesky.get_or_init(|| {
            factorize_symbolic_cholesky(
                s.lower.as_ref(),
                Side::Lower,
                SymmetricOrdering::Amd,
                CholeskySymbolicParams::default(),
            )
            .ok()
        });
        let mut ldlt_ok = false;
        let mut single = None;
        if let Some(symbolic) = cholesky {
            let (mut single_ldlt, mut lower_values) = spare_single
                .map(|x| (x.ldlt, x.lower_values))
                .unwrap_or_default();
            let at = |p: u32| csc_values.get(p as usize).copied().unwrap_or(0.0);
            lower_values.clear();
            lower_values.extend(s.lower_sources.iter().map(|&(p, tp)| match p == tp {
                true => at(p),
                false => 0.5 * (at(p) + at(tp)),
            }));
            let mut scratch = s.scratch.lock().unwrap_or_else(|p| p.into_inner());
            let mut lower32 = std::mem::take(&mut scratch.lower32);
            lower32.clear();
            if s.n >= SINGLE_PRECISION_MIN && !s.single_failed.load(Ordering::Relaxed) {
                lower32.extend(lower_values.iter().map(|&x| x as f32));
            }
            let single_ok = !lower32.is_empty()
                && numeric_ldlt(
                    symbolic,
                    &s.lower,
                    &lower32,
                    &signs,
                    &mut single_ldlt,
                    &mut scratch,
                );
            scratch.lower32 = lower32;
            if single_ok {
                ldlt_ok = true;
                ldlt.clear();
                single = Some(SingleLdlt {
                    ldlt: single_ldlt,
                    lower_values,
                    signs: signs.clone(),
                    double: OnceLock::new(),
                });
            } else {
                ldlt_ok = numeric_ldlt(
                    symbolic,
                    &s.lower,
                    &lower_values,
                    &signs,
                    &mut ldlt,
                    &mut scratch,
                );
            }
        }
        let factor = Factor {
            s: s.clone(),
            scale,
            values: csc_values,
            ldlt,
            ldlt_ok,
            single,
            lu: OnceLock::new(),
            exact_direct: AtomicBool::new(false),
        };
        if !ldlt_ok && eager_lu && factor.lu().is_none() {
            return None;
        }
        Some(factor)
    }
}

/// The numeric LDLᵀ of the lower triangle `lower` (values on `pattern`) into `out`,
/// regularized as in the module doc, and more strongly where that breaks down; false when
/// neither gives a finite factor.
fn numeric_ldlt<T>(
    symbolic: &SymbolicCholesky<usize>,
    pattern: &SymbolicSparseColMat<usize>,
    lower: &[T],
    signs: &[i8],
    out: &mut Vec<T>,
    scratch: &mut LdltScratch,
) -> bool
where
    T: faer::traits::RealField + Copy + num_traits::Float,
{
    [
        (PIVOT_THRESHOLD, PIVOT_REPLACEMENT),
        (RETRY_PIVOT_THRESHOLD, RETRY_PIVOT_REPLACEMENT),
    ]
    .into_iter()
    .any(|regularization| {
        regularized_ldlt(
            symbolic,
            pattern,
            lower,
            signs,
            regularization,
            out,
            scratch,
        )
    })
}

/// The numeric LDLᵀ of the lower triangle `lower` (values on `pattern`) into `out`, with
/// pivots of the wrong sign or below `threshold` replaced by ±`replacement`; false when it
/// fails or is not finite.
fn regularized_ldlt<T>(
    symbolic: &SymbolicCholesky<usize>,
    pattern: &SymbolicSparseColMat<usize>,
    lower: &[T],
    signs: &[i8],
    (threshold, replacement): (f64, f64),
    out: &mut Vec<T>,
    scratch: &mut LdltScratch,
) -> bool
where
    T: faer::traits::RealField + Copy + num_traits::Float,
{
    out.clear();
    out.resize(symbolic.len_val(), T::zero());
    let par = faer::get_global_parallelism();
    let mem =
        scratch.workspace(symbolic.factorize_numeric_ldlt_scratch::<T>(par, Default::default()));
    let a = SparseColMatRef::new(pattern.as_ref(), lower);
    let cast = |x: f64| T::from(x).expect("a representable constant");
    symbolic
        .factorize_numeric_ldlt(
            out,
            a,
            Side::Lower,
            LdltRegularization {
                dynamic_regularization_signs: Some(signs),
                dynamic_regularization_delta: cast(replacement),
                dynamic_regularization_epsilon: cast(threshold),
            },
            par,
            MemStack::new(mem),
            Default::default(),
        )
        .is_ok()
        && out.iter().all(|x| x.is_finite())
}

/// S⁻¹ from its LDLᵀ, double or single precision (a single-precision factor solves a
/// copy of the right-hand side rounded to f32).
#[derive(Debug)]
enum Preconditioner<'a> {
    Double(LdltRef<'a, usize, f64>, Par),
    Single(LdltRef<'a, usize, f32>, Par),
}

impl LinOp<f64> for Preconditioner<'_> {
    fn apply_scratch(&self, rhs_ncols: usize, _: Par) -> StackReq {
        match self {
            Preconditioner::Double(l, par) => {
                l.symbolic().solve_in_place_scratch::<f64>(rhs_ncols, *par)
            }
            Preconditioner::Single(l, par) => {
                l.symbolic().solve_in_place_scratch::<f32>(rhs_ncols, *par)
            }
        }
    }
    fn nrows(&self) -> usize {
        match self {
            Preconditioner::Double(l, _) => l.symbolic().nrows(),
            Preconditioner::Single(l, _) => l.symbolic().nrows(),
        }
    }
    fn ncols(&self) -> usize {
        self.nrows()
    }
    fn apply(&self, mut out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _: Par, st: &mut MemStack) {
        match self {
            Preconditioner::Double(l, par) => {
                out.copy_from(rhs);
                l.solve_in_place_with_conj(Conj::No, out, *par, st);
            }
            Preconditioner::Single(l, par) => {
                let (n, m) = (rhs.nrows(), rhs.ncols());
                let mut x = faer::Mat::<f32>::from_fn(n, m, |i, j| rhs[(i, j)] as f32);
                l.solve_in_place_with_conj(Conj::No, x.as_mut(), *par, st);
                out.copy_from(faer::Mat::<f64>::from_fn(n, m, |i, j| f64::from(x[(i, j)])));
            }
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, par: Par, st: &mut MemStack) {
        self.apply(out, rhs, par, st);
    }
}

impl Factor {
    fn matrix(&self) -> SparseColMatRef<'_, usize, f64> {
        SparseColMatRef::new(self.s.csc.as_ref(), &self.values)
    }

    /// The LU of Ã, formed at the first need; None when it is singular.
    fn lu(&self) -> Option<&Lu<usize, f64>> {
        self.lu
            .get_or_init(|| {
                self.s.stats.lu_fallbacks.fetch_add(1, Ordering::Relaxed);
                let symbolic = self.s.lu.get_or_init(|| {
                    SymbolicLu::try_new(self.s.csc.as_ref())
                        .expect("symbolic LU of a valid pattern")
                });
                Lu::try_new_with_symbolic(symbolic.clone(), self.matrix()).ok()
            })
            .as_ref()
    }

    /// x with A x = b (to a relative residual of 1e-12 of the equilibrated system).
    pub fn solve(&self, b: Vec<f64>) -> Vec<f64> {
        self.solve_within(b, SOLVE_TOLERANCE, true)
    }

    /// X with A X = B for the `ncols` columns of B (column-major, overwritten by X), for a
    /// symmetric A (a mass matrix): the LDLᵀ applied to all columns at once, then one step
    /// of iterative refinement X += S⁻¹(B − A X). A matrix whose LDLᵀ failed is solved
    /// column by column ([`Factor::solve`]).
    pub fn solve_symmetric_columns(&self, b: &mut [f64], ncols: usize) {
        let n = self.scale.len();
        assert_eq!(b.len(), n * ncols, "n × ncols right-hand sides");
        let symbolic = self.s.cholesky.get().and_then(Option::as_ref);
        let double = self.ldlt_ok && self.single.is_none() && ncols > 0;
        let Some(symbolic) = symbolic.filter(|_| double) else {
            for col in b.chunks_exact_mut(n.max(1)) {
                let x = self.solve(col.to_vec());
                col.copy_from_slice(&x);
            }
            return;
        };
        self.s.stats.solves.fetch_add(ncols, Ordering::Relaxed);
        for col in b.chunks_exact_mut(n) {
            col.iter_mut().zip(&self.scale).for_each(|(x, d)| *x *= d);
        }
        let precond = Preconditioner::Double(
            LdltRef::new(symbolic, &self.ldlt),
            faer::get_global_parallelism(),
        );
        let mut mem = MemBuffer::new(precond.apply_scratch(ncols, Par::Seq));
        let stack = MemStack::new(&mut mem);
        let mut x = vec![0.0; b.len()];
        let rhs = MatRef::from_column_major_slice(b, n, ncols);
        precond.apply(
            MatMut::from_column_major_slice_mut(&mut x, n, ncols),
            rhs,
            Par::Seq,
            stack,
        );
        let mut r = b.to_vec();
        sparse_dense_matmul(
            MatMut::from_column_major_slice_mut(&mut r, n, ncols),
            Accum::Add,
            self.matrix(),
            MatRef::from_column_major_slice(&x, n, ncols),
            -1.0,
            Par::Seq,
        );
        let mut dx = vec![0.0; b.len()];
        precond.apply(
            MatMut::from_column_major_slice_mut(&mut dx, n, ncols),
            MatRef::from_column_major_slice(&r, n, ncols),
            Par::Seq,
            stack,
        );
        for (k, col) in b.chunks_exact_mut(n).enumerate() {
            for (i, out) in col.iter_mut().enumerate() {
                *out = (x[k * n + i] + dx[k * n + i]) * self.scale[i];
            }
        }
    }

    /// x with ‖D(b − A x)‖ ≤ η ‖D b‖ (η ≥ 1e-12): the inexact solve of a Newton iteration
    /// whose matrix is itself an approximation (modified Newton). Without `allow_lu` an
    /// inexact solve that the preconditioned iteration cannot reduce is reported as failed
    /// (non-finite) instead of falling back to LU: for a Newton iterate already known to
    /// diverge, whose matrix is not worth the LU's time and memory. Once a solve has shown
    /// this factor's double-precision LDLᵀ to solve Ã to 1e-12 (Ã symmetric, no pivot
    /// regularized away), later inexact solves return S⁻¹ b̃ unchecked.
    pub fn solve_within(&self, mut b: Vec<f64>, eta: f64, allow_lu: bool) -> Vec<f64> {
        let eta = eta.max(SOLVE_TOLERANCE);
        let n = b.len();
        self.s.stats.solves.fetch_add(1, Ordering::Relaxed);
        b.iter_mut().zip(&self.scale).for_each(|(x, d)| *x *= d);
        let mut x = self.ldlt_solve(&b, eta).unwrap_or_else(|| {
            let mut x = b.clone();
            let lu = if eta >= INEXACT && !allow_lu {
                None
            } else {
                self.lu()
            };
            if let Some(lu) = lu {
                lu.solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(&mut x, n, 1),
                );
            } else {
                x.iter_mut().for_each(|v| *v = f64::NAN);
            }
            x
        });
        x.iter_mut().zip(&self.scale).for_each(|(x, d)| *x *= d);
        x
    }

    /// ỹ of Ã ỹ = b̃ from the LDLᵀ of S and GMRES; None when that does not converge. A
    /// single-precision factor must reach the tolerance; where it does not, the double
    /// precision factor of the same S is formed (once) and solves, and the pattern's later
    /// factors are double precision.
    fn ldlt_solve(&self, b: &[f64], eta: f64) -> Option<Vec<f64>> {
        if !self.ldlt_ok {
            return None;
        }
        let symbolic = self.s.cholesky.get()?.as_ref()?;
        let par = faer::get_global_parallelism();
        let Some(single) = &self.single else {
            let precond = Preconditioner::Double(LdltRef::new(symbolic, &self.ldlt), par);
            return self.krylov(&precond, b, eta, true, Some(&self.exact_direct));
        };
        let precond = Preconditioner::Single(LdltRef::new(symbolic, &single.ldlt), par);
        if let Some(x) = self.krylov(&precond, b, eta, false, None) {
            return Some(x);
        }
        self.s.single_failed.store(true, Ordering::Relaxed);
        let double = single.double.get_or_init(|| {
            let mut ldlt = Vec::new();
            let mut scratch = self.s.scratch.lock().unwrap_or_else(|p| p.into_inner());
            numeric_ldlt(
                symbolic,
                &self.s.lower,
                &single.lower_values,
                &single.signs,
                &mut ldlt,
                &mut scratch,
            )
            .then_some(ldlt)
        });
        let precond = Preconditioner::Double(LdltRef::new(symbolic, double.as_ref()?), par);
        self.krylov(&precond, b, eta, true, None)
    }

    /// GMRES on Ã ỹ = b̃ preconditioned by `precond`, from ỹ₀ = S⁻¹ b̃ ([`gmres`]). With
    /// `keep_partial`, an inexact solve that did not converge keeps an iterate that reduced
    /// the residual. With `exact_direct` (the factor's own double-precision LDLᵀ), a first
    /// ỹ₀ meeting [`SOLVE_TOLERANCE`] marks the factor as a direct solver of Ã, and later
    /// inexact solves return ỹ₀ without the residual check (a matrix product as costly
    /// as the triangular solves on small models; the result is the ỹ₀ the check accepts).
    fn krylov(
        &self,
        precond: &Preconditioner<'_>,
        b: &[f64],
        eta: f64,
        keep_partial: bool,
        exact_direct: Option<&AtomicBool>,
    ) -> Option<Vec<f64>> {
        let n = b.len();
        let a = self.matrix();
        let product = |v: &[f64], out: &mut [f64]| {
            sparse_dense_matmul(
                MatMut::from_column_major_slice_mut(out, n, 1),
                Accum::Replace,
                a,
                MatRef::from_column_major_slice(v, n, 1),
                1.0,
                Par::Seq,
            );
        };
        let mut mem = MemBuffer::new(precond.apply_scratch(1, Par::Seq));
        let stack = MemStack::new(&mut mem);
        let mut apply_precond = |v: &[f64], out: &mut [f64]| {
            precond.apply(
                MatMut::from_column_major_slice_mut(out, n, 1),
                MatRef::from_column_major_slice(v, n, 1),
                Par::Seq,
                stack,
            );
        };
        let mut x = vec![0.0; n];
        apply_precond(b, &mut x);
        let b_norm = norm2(b);
        let known_direct = exact_direct.is_some_and(|d| d.load(Ordering::Relaxed));
        if known_direct && eta >= INEXACT && x.iter().all(|v| v.is_finite()) {
            self.s
                .stats
                .unchecked_solves
                .fetch_add(1, Ordering::Relaxed);
            return Some(x);
        }
        let mut r = vec![0.0; n];
        let residual_into = |x: &[f64], r: &mut Vec<f64>| {
            product(x, r);
            r.iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
            norm2(r)
        };
        let residual = residual_into(&x, &mut r);
        // (A zero right-hand side proves nothing about the factor.)
        if let Some(d) =
            exact_direct.filter(|_| b_norm > 0.0 && residual <= SOLVE_TOLERANCE * b_norm)
        {
            d.store(true, Ordering::Relaxed);
        }
        if residual.is_finite() && residual <= eta * b_norm {
            return Some(x);
        }
        let info = gmres(
            product,
            &mut apply_precond,
            b,
            &mut x,
            std::mem::take(&mut r),
            eta * b_norm,
            MAX_KRYLOV_ITERATIONS,
            KRYLOV_RESTART,
        );
        self.s
            .stats
            .krylov_iterations
            .fetch_add(info.iterations, Ordering::Relaxed);
        // The rotations' estimate drifts from the true residual in round-off: check the latter.
        let mut r = vec![0.0; n];
        let residual = residual_into(&x, &mut r);
        let check = CHECK_TOLERANCE.max(10.0 * eta);
        if info.converged && residual.is_finite() && residual <= check * b_norm {
            return Some(x);
        }
        // An inexact (Newton) solve keeps a direction that reduced the residual: Newton's
        // contraction monitor judges it, without the LU's cost.
        (keep_partial && eta >= INEXACT && residual.is_finite() && residual < b_norm).then_some(x)
    }
}

/// Marks a transposed entry that the pattern does not hold.
const NO_ENTRY: u32 = u32::MAX;

/// For each entry (r, c) of `lower`, the positions of (r, c) and (c, r) in `csc` (sorted
/// rows; [`NO_ENTRY`] where absent).
fn transposed_sources(
    csc: &SymbolicSparseColMat<usize>,
    lower: &SymbolicSparseColMat<usize>,
) -> Vec<(u32, u32)> {
    let position = |r: usize, c: usize| {
        let (start, end) = (csc.col_ptr()[c], csc.col_ptr()[c + 1]);
        csc.row_idx()[start..end]
            .binary_search(&r)
            .map_or(NO_ENTRY, |k| {
                u32::try_from(start + k).expect("fewer than 2^32 entries")
            })
    };
    let (col_ptr, row_idx) = (lower.col_ptr(), lower.row_idx());
    (0..lower.ncols())
        .flat_map(|c| {
            row_idx[col_ptr[c]..col_ptr[c + 1]]
                .iter()
                .map(move |&r| (r, c))
        })
        .map(|(r, c)| (position(r, c), position(c, r)))
        .collect()
}

/// Symmetric diagonal equilibration d_i = 1/√|A_ii| (1 where A_ii = 0 or is not finite).
fn equilibration(diagonal: &[f64]) -> Vec<f64> {
    let largest = diagonal
        .iter()
        .filter(|k| k.is_finite())
        .fold(0.0f64, |m, k| m.max(k.abs()));
    let zero = f64::EPSILON * largest;
    diagonal
        .iter()
        .map(|&k| {
            if k.abs() > zero && k.is_finite() {
                1.0 / k.abs().sqrt()
            } else {
                1.0
            }
        })
        .collect()
}

/// Ã = D A D on compressed columns; false when an entry is not finite.
fn scale_compressed(pattern: &SymbolicSparseColMat<usize>, d: &[f64], values: &mut [f64]) -> bool {
    let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
    let mut finite = true;
    for (c, &dc) in d.iter().enumerate() {
        for p in col_ptr[c]..col_ptr[c + 1] {
            values[p] *= d[row_idx[p]] * dc;
            finite &= values[p].is_finite();
        }
    }
    finite
}

#[cfg(test)]
#[path = "linear_tests.rs"]
mod tests;
