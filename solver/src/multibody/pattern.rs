//! The unknowns of a system and the fixed sparse pattern of its Newton matrix. The unknowns
//! are the free ANCF coordinates (columns of the velocity transformation B), every body
//! coordinate and the multipliers; the pattern holds the element blocks, each body's block
//! and the coupling blocks of jointed body pairs, the constraint Jacobian and its transpose,
//! and a dense block for every group of coordinates a force term couples. It is compiled
//! once, with one symbolic factorization ([`crate::linear`]).

use super::joints::Row;
use super::system::MultibodySystem;
use crate::assembly::Assembler;
use crate::linear::{Factor, SparseSolver};
use std::collections::HashMap;

/// A dense group of system coordinates in the Newton matrix: each coordinate's expansion
/// over the group's local unknowns (local index, coefficient of B) and the value slot of
/// every (local unknown, local unknown) pair, row-major.
#[derive(Debug, Clone)]
pub struct Block {
    pub coordinates: Vec<usize>,
    expansion: Vec<Vec<(usize, f64)>>,
    unknowns: usize,
    slots: Vec<usize>,
}

impl Block {
    /// The block of `coordinates`, with `expansion(c)` the unknowns (and B coefficients) of
    /// system coordinate c and `slot(a, b)` the value slot of unknowns (a, b).
    pub fn new(
        coordinates: Vec<usize>,
        expansion: impl Fn(usize) -> Vec<(usize, f64)>,
        mut slot: impl FnMut(usize, usize) -> usize,
    ) -> Block {
        let mut locals: Vec<usize> = Vec::new();
        let mut local = |u: usize| {
            locals.iter().position(|&x| x == u).unwrap_or_else(|| {
                locals.push(u);
                locals.len() - 1
            })
        };
        let expansion: Vec<Vec<(usize, f64)>> = coordinates
            .iter()
            .map(|&c| {
                expansion(c)
                    .into_iter()
                    .map(|(u, x)| (local(u), x))
                    .collect()
            })
            .collect();
        let mut slots = Vec::with_capacity(locals.len() * locals.len());
        for &a in &locals {
            for &b in &locals {
                slots.push(slot(a, b));
            }
        }
        Block {
            coordinates,
            expansion,
            unknowns: locals.len(),
            slots,
        }
    }

    /// [`Block::add`] of dense n × n matrices.
    pub fn add_matrices(
        &self,
        k: &nalgebra::DMatrix<f64>,
        d: &nalgebra::DMatrix<f64>,
        c_k: f64,
        c_d: f64,
        values: &mut [f64],
    ) {
        self.add(
            k.transpose().as_slice(),
            d.transpose().as_slice(),
            c_k,
            c_d,
            values,
        );
    }

    /// Adds c_k K + c_d D (row-major on the block's coordinates) mapped over B onto `values`.
    pub fn add(&self, k: &[f64], d: &[f64], c_k: f64, c_d: f64, values: &mut [f64]) {
        let n = self.coordinates.len();
        let m = self.unknowns;
        let mut local = vec![0.0; m * m];
        for (i, ei) in self.expansion.iter().enumerate() {
            for (j, ej) in self.expansion.iter().enumerate() {
                let x = c_k * k[i * n + j] + c_d * d[i * n + j];
                if x == 0.0 {
                    continue;
                }
                for &(a, ca) in ei {
                    for &(b, cb) in ej {
                        local[a * m + b] += ca * cb * x;
                    }
                }
            }
        }
        for (slot, x) in self.slots.iter().zip(local) {
            values[*slot] += x;
        }
    }
}

/// The slot of a `(row, column)` pair: the last slot of the pair among the pattern's slots
/// (their compressed columns, binary-searched), or one appended since.
struct SlotLookup {
    pattern: faer::sparse::SymbolicSparseColMat<usize>,
    last_slot: Vec<usize>,
    appended: HashMap<(usize, usize), usize>,
}

impl SlotLookup {
    fn new(n: usize, slots: impl Iterator<Item = (usize, usize)> + Clone) -> Self {
        let (pattern, position) = crate::linear::compress(n, slots);
        let mut last_slot = vec![0; pattern.row_idx().len()];
        for (k, &p) in position.iter().enumerate() {
            last_slot[p as usize] = k;
        }
        SlotLookup {
            pattern,
            last_slot,
            appended: HashMap::new(),
        }
    }

    fn slot(&self, row: usize, column: usize) -> Option<usize> {
        let col_ptr = self.pattern.col_ptr();
        (column + 1 < col_ptr.len())
            .then(|| {
                let (a, b) = (col_ptr[column], col_ptr[column + 1]);
                self.pattern.row_idx()[a..b]
                    .binary_search(&row)
                    .ok()
                    .map(|i| self.last_slot[a + i])
            })
            .flatten()
            .or_else(|| self.appended.get(&(row, column)).copied())
    }
}

/// Unknown numbering and the fixed sparse pattern of the iteration matrix
/// [[c_M M + c_K K, c_λ Φ_qᵀ], [Φ_q, 0]]: the element blocks, each body's block and the
/// coupling blocks of jointed body pairs, the constraint Jacobian and its transpose, and the
/// blocks the force terms ask for ([`crate::terms`]); compiled once, with one symbolic LU.
#[derive(Debug)]
pub struct SystemPattern {
    pub asm: Assembler,
    /// System coordinate → unknown index (None for fixed ANCF coordinates).
    pub unknown_of: Vec<Option<usize>>,
    /// Unknown index → system coordinate (first `n_q` unknowns).
    pub coordinate_of: Vec<usize>,
    /// Number of coordinate unknowns; multipliers follow.
    pub n_q: usize,
    pub n_c: usize,
    /// Per constraint row: the distinct unknown columns of its Jacobian.
    row_columns: Vec<Vec<usize>>,
    /// Per constraint row: (Jacobian entry, position in `row_columns`, coefficient of B).
    row_terms: Vec<Vec<(usize, usize, f64)>>,
    /// Ordered body pairs (i ≠ j) that share a joint: their coupling blocks.
    pub couplings: Vec<(usize, usize)>,
    /// Per body: first unknown and size of its dense block.
    pub blocks: Vec<(usize, usize)>,
    /// (row, column) of the value slots after the element blocks', in value order.
    appended: Vec<(usize, usize)>,
    /// Per force term: the blocks its tangent goes to.
    pub term_blocks: Vec<Vec<Block>>,
    /// Value slots appended for force-term couplings not already in the pattern.
    term_extra_slots: usize,
    solver: SparseSolver,
}

/// Extra body tangent blocks (row-major): per body (size²), then per coupling (rows of the
/// first body × columns of the second).
#[derive(Debug, Clone, Default)]
pub struct RigidTangent {
    pub diagonal: Vec<Vec<f64>>,
    pub coupling: Vec<Vec<f64>>,
}

impl SystemPattern {
    /// The pattern of `system`, with one [`Block`] per coordinate group of `term_groups`
    /// (per force term, its groups).
    pub fn new(system: &MultibodySystem, term_groups: Vec<Vec<Vec<usize>>>) -> Self {
        let asm = Assembler::new(&system.structural);
        let ns = system.structural_count();
        let nbc = system.body_coordinate_count();
        let nf = asm.free_count();
        let blocks = system.body_blocks(nf);
        let mut unknown_of: Vec<Option<usize>> = asm.free_index.clone();
        let mut coordinate_of: Vec<usize> = asm.free.clone();
        for k in 0..nbc {
            unknown_of.push(Some(nf + k));
            coordinate_of.push(ns + k);
        }
        let n_q = nf + nbc;
        let (q, v) = system.initial_state();
        let rows = system.constraint_rows(&q, &v, 0.0);
        let n_c = rows.len();
        let expansion = |c: usize| -> Vec<(usize, f64)> {
            if c < ns {
                asm.expansion[c].clone()
            } else {
                vec![(nf + c - ns, 1.0)]
            }
        };
        // A Jacobian entry on a structural coordinate spreads over its row of B.
        let mut row_columns: Vec<Vec<usize>> = Vec::with_capacity(n_c);
        let mut row_terms: Vec<Vec<(usize, usize, f64)>> = Vec::with_capacity(n_c);
        for r in &rows {
            let mut cols: Vec<usize> = Vec::new();
            let mut terms = Vec::new();
            for (e, &(c, _)) in r.jacobian.iter().enumerate() {
                for (u, coef) in expansion(c) {
                    let pos = cols.iter().position(|&x| x == u).unwrap_or_else(|| {
                        cols.push(u);
                        cols.len() - 1
                    });
                    terms.push((e, pos, coef));
                }
            }
            row_columns.push(cols);
            row_terms.push(terms);
        }
        // The element blocks' slots come first (the assembler's); `pairs` holds the rest.
        let element_slots = asm.slots().len();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut couplings = Vec::new();
        for joint in &system.joints {
            if let (Some(a), Some(b)) = (joint.i.body(), joint.j.body()) {
                for pair in [(a, b), (b, a)] {
                    if a != b && !couplings.contains(&pair) {
                        couplings.push(pair);
                    }
                }
            }
        }
        for &(first, n) in &blocks {
            for i in 0..n {
                for j in 0..n {
                    pairs.push((first + i, first + j));
                }
            }
        }
        for &(a, b) in &couplings {
            let ((fa, na), (fb, nb)) = (blocks[a], blocks[b]);
            for i in 0..na {
                for j in 0..nb {
                    pairs.push((fa + i, fb + j));
                }
            }
        }
        for (r, cols) in row_columns.iter().enumerate() {
            for &c in cols {
                pairs.push((n_q + r, c));
                pairs.push((c, n_q + r));
            }
        }
        // Keep the multiplier diagonal in the pattern (zero values) for a well-formed structure.
        for r in 0..n_c {
            pairs.push((n_q + r, n_q + r));
        }
        // Force terms: a dense block over every group of unknowns a term couples, on the
        // slots already there or on new ones.
        let base_slots = element_slots + pairs.len();
        let mut lookup: Option<SlotLookup> = None;
        let term_blocks: Vec<Vec<Block>> = term_groups
            .into_iter()
            .map(|groups| {
                if !groups.is_empty() && lookup.is_none() {
                    lookup = Some(SlotLookup::new(
                        n_q + n_c,
                        asm.slots().iter().chain(&pairs).copied(),
                    ));
                }
                groups
                    .into_iter()
                    .map(|coordinates| {
                        let lookup = lookup.as_mut().expect("formed above");
                        Block::new(coordinates, expansion, |a, b| {
                            lookup.slot(a, b).unwrap_or_else(|| {
                                let next = element_slots + pairs.len();
                                pairs.push((a, b));
                                lookup.appended.insert((a, b), next);
                                next
                            })
                        })
                    })
                    .collect()
            })
            .collect();
        let term_extra_slots = element_slots + pairs.len() - base_slots;
        let solver = SparseSolver::new(n_q + n_c, asm.slots().iter().chain(&pairs).copied());
        SystemPattern {
            asm,
            unknown_of,
            coordinate_of,
            n_q,
            n_c,
            row_columns,
            row_terms,
            couplings,
            blocks,
            appended: pairs,
            term_blocks,
            term_extra_slots,
            solver,
        }
    }

    /// (row, column) of every value slot, in value order.
    pub fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + Clone + '_ {
        self.asm.slots().iter().chain(&self.appended).copied()
    }

    /// Number of value slots.
    pub fn slot_count(&self) -> usize {
        self.asm.slots().len() + self.appended.len()
    }

    /// Factors Newton matrix values (equilibrated, see [`crate::linear`]).
    pub fn factor(&self, values: &[f64]) -> Option<Factor> {
        self.solver.factor(values)
    }

    /// As [`SystemPattern::factor`], reusing the storage of a factor no longer needed.
    pub fn refactor(&self, values: &[f64], spare: Option<Factor>) -> Option<Factor> {
        self.solver.refactor(values, spare)
    }

    /// The linear solver's work on this pattern so far.
    pub fn solver_stats(&self) -> &crate::linear::SolverStats {
        self.solver.stats()
    }

    pub fn size(&self) -> usize {
        self.n_q + self.n_c
    }

    /// The saddle-point matrix [[M, Φ_qᵀ], [Φ_q, 0]] of the initial accelerations and the
    /// velocity projection, in pattern order.
    pub fn mass_constraint_values(
        &self,
        system: &MultibodySystem,
        q: &[f64],
        structural_mass: &[f64],
        rows: &[Row],
    ) -> Vec<f64> {
        let values = Vec::with_capacity(self.slot_count());
        self.values_into(
            values,
            system,
            q,
            structural_mass,
            None,
            rows,
            None,
            1.0,
            0.0,
            1.0,
        )
    }

    /// Values of [[c_M M + c_K K, c_λ Φ_qᵀ], [Φ_q, 0]] in pattern order, written into
    /// `recycled` (its storage reused: on large meshes a fresh vector of this size is a fresh
    /// set of pages at every tangent).
    #[allow(clippy::too_many_arguments)]
    pub fn values_into(
        &self,
        recycled: Vec<f64>,
        system: &MultibodySystem,
        q: &[f64],
        structural_mass: &[f64],
        structural_k: Option<&[f64]>,
        rows: &[Row],
        rigid: Option<&RigidTangent>,
        c_m: f64,
        c_k: f64,
        c_l: f64,
    ) -> Vec<f64> {
        let mut values = recycled;
        values.clear();
        values.reserve(self.slot_count());
        for (i, m) in structural_mass.iter().enumerate() {
            values.push(c_m * m + structural_k.map_or(0.0, |k| c_k * k[i]));
        }
        for (b, body) in system.bodies.iter().enumerate() {
            let f = system.body_first(b);
            let mass = body.mass_block(&q[f..f + self.blocks[b].1]);
            for (k, m) in mass.iter().enumerate() {
                values.push(c_m * m + rigid.map_or(0.0, |r| r.diagonal[b][k]));
            }
        }
        for (c, &(a, b)) in self.couplings.iter().enumerate() {
            for k in 0..self.blocks[a].1 * self.blocks[b].1 {
                values.push(rigid.map_or(0.0, |r| r.coupling[c][k]));
            }
        }
        for (r, row) in rows.iter().enumerate() {
            for x in self.reduced_row(r, row) {
                values.push(x);
                values.push(c_l * x);
            }
        }
        values.extend(std::iter::repeat_n(0.0, self.n_c + self.term_extra_slots));
        values
    }

    /// Makes the mass block of a projection matrix [[M, Φ_qᵀ], [Φ_q, 0]] (values from
    /// [`SystemPattern::mass_constraint_values`]) positive definite without
    /// changing the solution's Δv: each body's M_θθ = 4GᵀJG is singular along θ, so
    /// w_b n_bᵀn_b is added for its normalization row n_b = 2θᵀ with w_b = tr(M_θθ)/12 (the
    /// added eigenvalue 4w_b|θ|² is M_θθ's mean), and n_bᵀ w_b c_b to the right-hand side,
    /// c_b the row's own right-hand side. With n_b Δv = c_b the first block is unchanged:
    /// M̂Δv + Φ_qᵀμ = n_bᵀw_b c_b ⇔ MΔv + Φ_qᵀμ = 0 (the multipliers too). A sparse LDLᵀ
    /// of the augmented matrix meets no zero pivot in the mass block, whatever its order.
    /// `first_normalization` is the normalizations' first row
    /// ([`MultibodySystem::constraint_owners`]).
    pub fn augment_normalizations(
        &self,
        system: &MultibodySystem,
        q: &[f64],
        first_normalization: usize,
        values: &mut [f64],
        rhs: &mut [f64],
    ) {
        let mut offset = self.asm.slots().len();
        for (b, &(first, n)) in self.blocks.iter().enumerate() {
            let theta = &q[system.body_first(b) + 3..system.body_first(b) + 7];
            let c = rhs[self.n_q + first_normalization + b];
            super::mass_schur::augment_body(
                &mut values[offset..offset + n * n],
                n,
                theta,
                c,
                &mut rhs[first + 3..first + 7],
            );
            offset += n * n;
        }
    }

    /// Gathers system-coordinate values into the coordinate unknowns.
    pub fn gather(&self, full: &[f64]) -> Vec<f64> {
        self.coordinate_of.iter().map(|&i| full[i]).collect()
    }

    /// The distinct unknown columns of constraint row `r`'s Jacobian.
    pub(crate) fn row_columns(&self, r: usize) -> &[usize] {
        &self.row_columns[r]
    }

    /// Row `r` of Φ_q B (the Jacobian on the unknowns), on its distinct columns.
    pub(crate) fn reduced_row(&self, r: usize, row: &Row) -> Vec<f64> {
        let mut acc = vec![0.0; self.row_columns[r].len()];
        for &(e, pos, coef) in &self.row_terms[r] {
            acc[pos] += coef * row.jacobian[e].1;
        }
        acc
    }

    /// Φ_qᵀ μ on the coordinate unknowns.
    pub fn constraint_force(&self, rows: &[Row], mu: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.n_q];
        for (r, (row, m)) in rows.iter().zip(mu).enumerate() {
            for (x, &c) in self.reduced_row(r, row).iter().zip(&self.row_columns[r]) {
                out[c] += x * m;
            }
        }
        out
    }

    /// M a on the coordinate unknowns (structural constant mass, body blocks at q).
    pub fn mass_times(
        &self,
        system: &MultibodySystem,
        q: &[f64],
        structural_mass: &crate::assembly::SparseRows,
        a: &[f64],
    ) -> Vec<f64> {
        let nf = self.asm.free_count();
        let mut out = vec![0.0; self.n_q];
        out[..nf].copy_from_slice(&structural_mass.multiply(&a[..nf]));
        for (b, body) in system.bodies.iter().enumerate() {
            let f = system.body_first(b);
            let (o, n) = self.blocks[b];
            let mass = body.mass_block(&q[f..f + n]);
            for i in 0..n {
                out[o + i] = (0..n).map(|j| mass[n * i + j] * a[o + j]).sum();
            }
        }
        out
    }
}
