//! Global assembly of elastic forces and tangents over the free coordinates, on a sparsity
//! pattern fixed once per model (faer symbolic structure and value order), element loops in
//! parallel (rayon); each element's kept entries land at a fixed offset of the value array.

use crate::model::StructuralModel;
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use rayon::prelude::*;

/// Element count from which element loops run on the rayon pool.
const PARALLEL_ELEMENTS: usize = 64;

/// Free-coordinate numbering and the fixed sparsity pattern of the tangent.
#[derive(Debug)]
pub struct Assembler {
    /// Global coordinate → free index.
    pub free_index: Vec<Option<usize>>,
    /// Free index → global coordinate.
    pub free: Vec<usize>,
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    /// Per element: offset into the value array and the local entries (r·n + c) kept.
    layout: Vec<(usize, Vec<usize>)>,
    /// (row, column) of every value slot, in pattern order.
    slots: Vec<(usize, usize)>,
    value_count: usize,
}

impl Assembler {
    pub fn new(model: &StructuralModel) -> Self {
        let mut free_index = vec![None; model.coordinate_count()];
        let mut free = Vec::new();
        for (i, fixed) in model.fixed.iter().enumerate() {
            if !fixed {
                free_index[i] = Some(free.len());
                free.push(i);
            }
        }
        let mut pairs = Vec::new();
        let mut layout = Vec::with_capacity(model.elements.len());
        for rec in &model.elements {
            let n = rec.coordinates.len();
            let offset = pairs.len();
            let mut kept = Vec::new();
            for (r, &gr) in rec.coordinates.iter().enumerate() {
                for (c, &gc) in rec.coordinates.iter().enumerate() {
                    if let (Some(fr), Some(fc)) = (free_index[gr], free_index[gc]) {
                        pairs.push(Pair { row: fr, col: fc });
                        kept.push(r * n + c);
                    }
                }
            }
            layout.push((offset, kept));
        }
        let nfree = free.len();
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(nfree, nfree, &pairs)
            .expect("pattern indices are within the free coordinates");
        let value_count = pairs.len();
        let slots = pairs.iter().map(|p| (p.row, p.col)).collect();
        Assembler {
            free_index,
            free,
            symbolic,
            argsort,
            layout,
            slots,
            value_count,
        }
    }

    /// (row, column) of every value slot, in pattern order.
    pub fn slots(&self) -> &[(usize, usize)] {
        &self.slots
    }

    pub fn free_count(&self) -> usize {
        self.free.len()
    }

    pub fn symbolic(&self) -> &SymbolicSparseColMat<usize> {
        &self.symbolic
    }

    /// Internal elastic force at `p` (full length) and, when `values` is given, the tangent
    /// values in pattern order. Returns the free-coordinate internal force.
    pub fn internal(
        &self,
        model: &StructuralModel,
        p: &[f64],
        values: Option<&mut Vec<f64>>,
    ) -> Vec<f64> {
        let want_k = values.is_some();
        let local = |rec: &crate::model::ElementRecord| {
            let n = rec.coordinates.len();
            let e: Vec<f64> = rec.coordinates.iter().map(|&i| p[i]).collect();
            let mut q = vec![0.0; n];
            let mut k = if want_k { vec![0.0; n * n] } else { Vec::new() };
            rec.element
                .add_elastic(&e, &mut q, want_k.then_some(k.as_mut_slice()));
            (q, k)
        };
        // Small meshes are cheaper on one thread than the pool's hand-off.
        let locals: Vec<(Vec<f64>, Vec<f64>)> = if model.elements.len() >= PARALLEL_ELEMENTS {
            model.elements.par_iter().map(local).collect()
        } else {
            model.elements.iter().map(local).collect()
        };
        let mut force = vec![0.0; self.free.len()];
        for (rec, (q, _)) in model.elements.iter().zip(&locals) {
            for (qi, &gi) in q.iter().zip(&rec.coordinates) {
                if let Some(f) = self.free_index[gi] {
                    force[f] += qi;
                }
            }
        }
        if let Some(values) = values {
            values.resize(self.value_count, 0.0);
            for ((offset, kept), (_, k)) in self.layout.iter().zip(&locals) {
                for (slot, &local) in kept.iter().enumerate() {
                    values[offset + slot] = k[local];
                }
            }
        }
        force
    }

    /// Constant mass matrix M = Σ m_e ⊗ I in pattern order (free coordinates only).
    pub fn mass_values(&self, model: &StructuralModel) -> Vec<f64> {
        let mut values = vec![0.0; self.value_count];
        let d = model.dimension;
        for ((offset, kept), rec) in self.layout.iter().zip(&model.elements) {
            let n = rec.coordinates.len();
            let nshape = n / d;
            let m = rec.element.scalar_mass();
            for (slot, &local) in kept.iter().enumerate() {
                let (r, c) = (local / n, local % n);
                if r % d == c % d {
                    values[offset + slot] = m[(r / d) * nshape + c / d];
                }
            }
        }
        values
    }

    /// y = A x for a matrix given by values in pattern order (free coordinates).
    pub fn multiply(&self, values: &[f64], x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.free.len()];
        for (&(r, c), v) in self.slots.iter().zip(values) {
            y[r] += v * x[c];
        }
        y
    }

    /// Symmetric diagonal equilibration of the tangent values, see [`equilibrate`].
    pub fn equilibrate(&self, values: &mut [f64]) -> Vec<f64> {
        equilibrate(&self.slots, self.free.len(), values)
    }

    /// Sparse matrix from values in pattern order (duplicates summed).
    pub fn matrix(&self, values: &[f64]) -> SparseColMat<usize, f64> {
        SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .expect("values match the pattern")
    }
}

/// Symmetric diagonal equilibration d_i = 1/√|A_ii| (1 where A_ii = 0) of a matrix given by
/// values on `(row, column)` slots (duplicates summed), in place: Ã = D A D. Returns d.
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
