//! Global assembly of elastic forces and tangents over the independent coordinates q, on a
//! sparsity pattern fixed once per model (faer symbolic structure and value order), element
//! loops in parallel (rayon). With constant linear constraints eliminated (p = B q + D p_x,
//! [`crate::reduction`]) each element block maps through its rows of B: f_q = B_eᵀ Q_e,
//! K_q = B_eᵀ K_e B_e, M_q = B_eᵀ M_e B_e; without them B_e is a selection.

use crate::model::StructuralModel;
use rayon::prelude::*;

/// Total Σ ndof² (a proxy for an element loop's work) from which element loops run on the
/// rayon pool: 16 plates, or 576 two-node cables (below that the hand-off costs more).
const PARALLEL_WORK: usize = 16 * 48 * 48;

use crate::elements::MAX_COORDINATES as MAX_ELEMENT_COORDINATES;

/// One element of a pass: its record, block map, force slice and tangent block.
type ElementJob<'a, 'b> = (
    (
        (&'a crate::model::ElementRecord, &'a BlockMap),
        &'a mut &'b mut [f64],
    ),
    Option<&'b mut [f64]>,
);

/// Adds sign · B_eᵀ a_e B_e (a_e row-major n × n) onto the element's m × m block.
fn scatter_into(map: &BlockMap, local: &[f64], sign: f64, block: &mut [f64]) {
    let m = map.columns.len();
    let n = map.rows.len();
    for (r, row) in map.rows.iter().enumerate() {
        for (c, col) in map.rows.iter().enumerate() {
            let k = local[r * n + c];
            if k == 0.0 {
                continue;
            }
            let k = sign * k;
            for &(a, ca) in row {
                for &(b, cb) in col {
                    block[a * m + b] += ca * cb * k;
                }
            }
        }
    }
}

/// Element block in the reduced coordinates: its q columns and the local rows of B.
#[derive(Debug)]
struct BlockMap {
    /// Offset of the block's m × m values in the value array.
    offset: usize,
    /// q indices the element touches (m of them).
    columns: Vec<usize>,
    /// Per local coordinate: (position in `columns`, coefficient).
    rows: Vec<Vec<(usize, f64)>>,
    /// Every coordinate free and distinct (B_e = I): the element's block is its own tangent.
    identity: bool,
}

/// A sparse matrix by rows (compressed; see [`Assembler::compress`]).
#[derive(Debug, Clone, Default)]
pub struct SparseRows {
    row_start: Vec<usize>,
    columns: Vec<usize>,
    coefficients: Vec<f64>,
}

impl SparseRows {
    /// y = A x.
    pub fn multiply(&self, x: &[f64]) -> Vec<f64> {
        self.row_start
            .windows(2)
            .map(|w| {
                self.columns[w[0]..w[1]]
                    .iter()
                    .zip(&self.coefficients[w[0]..w[1]])
                    .map(|(&c, v)| v * x[c])
                    .sum()
            })
            .collect()
    }
}

/// Independent-coordinate numbering and the fixed sparsity pattern of the tangent.
#[derive(Debug)]
pub struct Assembler {
    /// Global coordinate → index in q when the coordinate is independent.
    pub free_index: Vec<Option<usize>>,
    /// q index → global coordinate (independent coordinates are a subset of p).
    pub free: Vec<usize>,
    /// Per global coordinate: its row of B as (q index, coefficient); empty when fixed.
    pub expansion: Vec<Vec<(usize, f64)>>,
    layout: Vec<BlockMap>,
    /// (row, column) of every value slot, in pattern order.
    slots: Vec<(usize, usize)>,
    value_count: usize,
    /// Per pressure load: its elements' quadrature, formed at the first evaluation.
    pressure_rules: Vec<std::sync::OnceLock<Vec<crate::pressure::PressureRule>>>,
    /// Start of each element's force in [`Assembler::element_forces`] (one past the last
    /// element at the end).
    force_offsets: Vec<usize>,
    /// The element forces of one pass, kept between passes (no allocation per pass).
    element_forces: std::sync::Mutex<Vec<f64>>,
    /// Per axis, Bᵀ of the elements' load under unit gravity along it (formed at first use:
    /// the load is linear in g and the elements do not change during a solve).
    unit_gravity: std::sync::OnceLock<Vec<Vec<f64>>>,
}

impl Assembler {
    /// The independent coordinates: per global coordinate its index in q (None when fixed
    /// or dependent), and q's coordinates.
    pub fn free_numbering(model: &StructuralModel) -> (Vec<Option<usize>>, Vec<usize>) {
        let n = model.coordinate_count();
        let mut dependent = vec![false; n];
        for d in &model.reduction.dependents {
            dependent[d.coordinate] = true;
        }
        let mut free_index = vec![None; n];
        let mut free = Vec::new();
        for i in 0..n {
            if !model.fixed[i] && !dependent[i] {
                free_index[i] = Some(free.len());
                free.push(i);
            }
        }
        (free_index, free)
    }

    pub fn new(model: &StructuralModel) -> Self {
        let (free_index, free) = Self::free_numbering(model);
        let mut expansion: Vec<Vec<(usize, f64)>> = free_index
            .iter()
            .map(|f| f.map(|j| vec![(j, 1.0)]).unwrap_or_default())
            .collect();
        for d in &model.reduction.dependents {
            expansion[d.coordinate] = d
                .independent
                .iter()
                .filter_map(|&(i, c)| free_index[i].map(|j| (j, c)))
                .collect();
        }
        let mut slots = Vec::new();
        let mut layout = Vec::with_capacity(model.elements.len());
        for rec in &model.elements {
            let mut columns: Vec<usize> = Vec::new();
            let rows: Vec<Vec<(usize, f64)>> = rec
                .coordinates
                .iter()
                .map(|&g| {
                    expansion[g]
                        .iter()
                        .map(|&(j, c)| {
                            let pos = columns.iter().position(|&x| x == j).unwrap_or_else(|| {
                                columns.push(j);
                                columns.len() - 1
                            });
                            (pos, c)
                        })
                        .collect()
                })
                .collect();
            let offset = slots.len();
            for &r in &columns {
                for &c in &columns {
                    slots.push((r, c));
                }
            }
            let identity = rows.len() == columns.len()
                && rows
                    .iter()
                    .enumerate()
                    .all(|(r, row)| row.as_slice() == [(r, 1.0)]);
            layout.push(BlockMap {
                offset,
                columns,
                rows,
                identity,
            });
        }
        let value_count = slots.len();
        let mut force_offsets = vec![0];
        for rec in &model.elements {
            force_offsets.push(force_offsets.last().copied().unwrap_or(0) + rec.coordinates.len());
        }
        let force_total = force_offsets.last().copied().unwrap_or(0);
        Assembler {
            force_offsets,
            element_forces: std::sync::Mutex::new(vec![0.0; force_total]),
            unit_gravity: std::sync::OnceLock::new(),
            free_index,
            free,
            expansion,
            layout,
            slots,
            value_count,
            pressure_rules: model
                .pressures
                .iter()
                .map(|_| std::sync::OnceLock::new())
                .collect(),
        }
    }

    /// Adds `factor` · Bᵀ ∫ρSᵀg dV₀, the elements' gravity load on q, onto `out`.
    pub fn add_gravity_load(
        &self,
        model: &StructuralModel,
        gravity: &[f64],
        factor: f64,
        out: &mut [f64],
    ) {
        if gravity.iter().all(|&g| g == 0.0) {
            return;
        }
        let unit = self.unit_gravity.get_or_init(|| {
            (0..model.dimension)
                .map(|axis| {
                    let mut g = vec![0.0; model.dimension];
                    g[axis] = 1.0;
                    let mut f = vec![0.0; model.coordinate_count()];
                    model.add_gravity_load(&g, &mut f);
                    self.reduce(&f)
                })
                .collect()
        });
        for (axis, load) in unit.iter().enumerate() {
            let scale = factor * gravity[axis];
            if scale != 0.0 {
                for (o, x) in out.iter_mut().zip(load) {
                    *o += scale * x;
                }
            }
        }
    }

    /// Bᵀ f: a force on the full coordinates mapped onto q.
    pub fn reduce(&self, f: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.free.len()];
        for (fi, exp) in f.iter().zip(&self.expansion) {
            for &(j, c) in exp {
                out[j] += c * fi;
            }
        }
        out
    }

    /// Adds B_eᵀ a_e B_e (a_e row-major n × n) to the block values of element `e`.
    pub fn add_element_block(&self, e: usize, local: &[f64], values: &mut [f64]) {
        self.scatter_block(e, local, values);
    }

    fn scatter_block(&self, e: usize, local: &[f64], values: &mut [f64]) {
        let map = &self.layout[e];
        let m = map.columns.len();
        scatter_into(map, local, 1.0, &mut values[map.offset..map.offset + m * m]);
    }

    /// `values` cut into the element blocks (in element order), each `None` when absent.
    fn element_blocks<'a>(&self, values: Option<&'a mut [f64]>) -> Vec<Option<&'a mut [f64]>> {
        let Some(mut rest) = values else {
            return self.layout.iter().map(|_| None).collect();
        };
        let mut at = 0;
        self.layout
            .iter()
            .map(|map| {
                let m = map.columns.len();
                let (_, tail) = std::mem::take(&mut rest).split_at_mut(map.offset - at);
                let (block, tail) = tail.split_at_mut(m * m);
                rest = tail;
                at = map.offset + m * m;
                Some(block)
            })
            .collect()
    }

    /// Adds Bᵀ q_e of every element force (flat, at `force_offsets`) onto `force`.
    fn reduce_element_forces(&self, forces: &[f64], force: &mut [f64]) {
        for e in 0..self.layout.len() {
            let q = &forces[self.force_offsets[e]..self.force_offsets[e + 1]];
            self.add_element_force(e, q, force);
        }
    }

    /// Adds B_eᵀ q_e, the force of element `e` on its local coordinates, onto `force` (q).
    fn add_element_force(&self, e: usize, q: &[f64], force: &mut [f64]) {
        let map = &self.layout[e];
        for (qi, row) in q.iter().zip(&map.rows) {
            for &(a, c) in row {
                force[map.columns[a]] += c * qi;
            }
        }
    }

    /// (row, column) of every value slot, in pattern order.
    pub fn slots(&self) -> &[(usize, usize)] {
        &self.slots
    }

    pub fn free_count(&self) -> usize {
        self.free.len()
    }

    /// Number of element-block value slots.
    pub fn value_count(&self) -> usize {
        self.value_count
    }

    /// Internal elastic force at `p` (full length) and, when `values` is given, the tangent
    /// added onto the values in pattern order. Returns the free-coordinate internal force.
    pub fn internal(
        &self,
        model: &StructuralModel,
        p: &[f64],
        values: Option<&mut [f64]>,
    ) -> Vec<f64> {
        self.internal_with_rates(model, p, None, values)
    }

    /// [`Assembler::internal`] with the structural damping of the elements at rates
    /// `rates = (ṗ, w)`: the force adds Q_d(p, ṗ) and the tangent ∂Q_d/∂p + w ∂Q_d/∂ṗ, w the
    /// ratio c_D/c_K of the Newton matrix the tangent values are scaled into.
    pub fn internal_with_rates(
        &self,
        model: &StructuralModel,
        p: &[f64],
        rates: Option<(&[f64], f64)>,
        values: Option<&mut [f64]>,
    ) -> Vec<f64> {
        let mut forces = self
            .element_forces
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let mut parts: Vec<&mut [f64]> = Vec::with_capacity(self.layout.len());
        let mut rest = forces.as_mut_slice();
        for w in self.force_offsets.windows(2) {
            let (part, tail) = std::mem::take(&mut rest).split_at_mut(w[1] - w[0]);
            parts.push(part);
            rest = tail;
        }
        let blocks = self.element_blocks(values);
        let job = |(((rec, map), q), block): ElementJob<'_, '_>| {
            let n = rec.coordinates.len();
            let mut e = [0.0; MAX_ELEMENT_COORDINATES];
            for (x, &i) in e.iter_mut().zip(&rec.coordinates) {
                *x = p[i];
            }
            let e = &e[..n];
            q.fill(0.0);
            let mut run = |k: Option<&mut [f64]>| match rates
                .filter(|_| rec.element.structural_damping() > 0.0)
            {
                Some((v, w)) => {
                    let mut ve = [0.0; MAX_ELEMENT_COORDINATES];
                    for (x, &i) in ve.iter_mut().zip(&rec.coordinates) {
                        *x = v[i];
                    }
                    rec.element
                        .add_elastic_damped(e, &ve[..n], q, k.map(|k| (w, k)));
                }
                None => rec.element.add_elastic(e, q, k),
            };
            // The tangent goes straight into the element's block when B_e = I, else through
            // a local block on the stack and B_eᵀ K_e B_e.
            match block {
                Some(block) if !map.identity => {
                    let mut local = [0.0; MAX_ELEMENT_COORDINATES * MAX_ELEMENT_COORDINATES];
                    run(Some(&mut local[..n * n]));
                    scatter_into(map, &local[..n * n], 1.0, block);
                }
                block => run(block),
            }
        };
        // Small meshes are cheaper on one thread than the pool's hand-off.
        let work: usize = model
            .elements
            .iter()
            .map(|r| r.coordinates.len().pow(2))
            .sum();
        if work >= PARALLEL_WORK {
            model
                .elements
                .par_iter()
                .zip(self.layout.par_iter())
                .zip(parts.par_iter_mut())
                .zip(blocks.into_par_iter())
                .for_each(job);
        } else {
            model
                .elements
                .iter()
                .zip(self.layout.iter())
                .zip(parts.iter_mut())
                .zip(blocks)
                .for_each(job);
        }
        drop(parts);
        let mut force = vec![0.0; self.free.len()];
        self.reduce_element_forces(&forces, &mut force);
        force
    }

    /// Follower pressure forces Σ Q_p (§2.2.1, [`crate::pressure`]) on the free coordinates at
    /// `p`, each load scaled by `scale(load)` (Pa); with `values`, their load stiffness is
    /// subtracted from the (internal-force) tangent values.
    pub fn follower(
        &self,
        model: &StructuralModel,
        p: &[f64],
        scale: impl Fn(&crate::pressure::PressureLoad) -> f64,
        mut values: Option<&mut [f64]>,
    ) -> Vec<f64> {
        let mut force = vec![0.0; self.free.len()];
        for (load, rules) in model.pressures.iter().zip(&self.pressure_rules) {
            let pressure = scale(load);
            if pressure == 0.0 {
                continue;
            }
            let rules = rules.get_or_init(|| {
                load.elements
                    .par_iter()
                    .map(|&e| {
                        let element = &model.elements[e].element;
                        let z = load.surface.z(element.thickness());
                        crate::pressure::pressure_rule(element, z, load.points)
                    })
                    .collect()
            });
            let want_k = values.is_some();
            let mut element_blocks = self.element_blocks(values.as_deref_mut());
            // An element listed twice has its block taken already: its stiffness is returned
            // and added after the parallel pass.
            let jobs: Vec<_> = load
                .elements
                .iter()
                .zip(rules)
                .map(|(&e, rule)| (e, rule, element_blocks[e].take()))
                .collect();
            let results: Vec<(usize, [f64; MAX_ELEMENT_COORDINATES], Option<Vec<f64>>)> = jobs
                .into_par_iter()
                .map(|(e, rule, block)| {
                    let rec = &model.elements[e];
                    let n = rec.coordinates.len();
                    let mut local = [0.0; MAX_ELEMENT_COORDINATES];
                    for (x, &i) in local.iter_mut().zip(&rec.coordinates) {
                        *x = p[i];
                    }
                    let mut q = [0.0; MAX_ELEMENT_COORDINATES];
                    let x = &local[..n];
                    if !want_k {
                        crate::pressure::add_rule_pressure(rule, x, pressure, &mut q[..n], None);
                        return (e, q, None);
                    }
                    let mut k = [0.0; MAX_ELEMENT_COORDINATES * MAX_ELEMENT_COORDINATES];
                    let k = &mut k[..n * n];
                    crate::pressure::add_rule_pressure(rule, x, pressure, &mut q[..n], Some(k));
                    let left = match block {
                        Some(block) => {
                            scatter_into(&self.layout[e], k, -1.0, block);
                            None
                        }
                        None => Some(k.iter().map(|v| -v).collect()),
                    };
                    (e, q, left)
                })
                .collect();
            drop(element_blocks);
            for (e, q, left) in results {
                self.add_element_force(e, &q, &mut force);
                if let (Some(values), Some(k)) = (values.as_deref_mut(), left) {
                    self.scatter_block(e, &k, values);
                }
            }
        }
        force
    }

    /// Constant mass matrix Bᵀ (Σ m_e ⊗ I) B in pattern order.
    pub fn mass_values(&self, model: &StructuralModel) -> Vec<f64> {
        let mut values = vec![0.0; self.value_count];
        let d = model.dimension;
        for (e, rec) in model.elements.iter().enumerate() {
            let n = rec.coordinates.len();
            let nshape = n / d;
            let m = rec.element.scalar_mass();
            let mut local = vec![0.0; n * n];
            for r in 0..n {
                for c in (r % d..n).step_by(d) {
                    local[r * n + c] = m[(r / d) * nshape + c / d];
                }
            }
            self.scatter_block(e, &local, &mut values);
        }
        values
    }

    /// The nonzero entries of a matrix given by values in pattern order, duplicates summed,
    /// by rows: the constant mass multiplied at every residual without its zero blocks.
    pub fn compress(&self, values: &[f64]) -> SparseRows {
        let n = self.free.len();
        // The transposed slots' compressed columns are the rows.
        let (pattern, position) =
            crate::linear::compress(n, self.slots.iter().map(|&(r, c)| (c, r)));
        let mut sums = vec![0.0; pattern.row_idx().len()];
        for (&p, v) in position.iter().zip(values) {
            sums[p as usize] += v;
        }
        let mut row_start = Vec::with_capacity(n + 1);
        row_start.push(0);
        let (mut columns, mut coefficients) = (Vec::new(), Vec::new());
        let col_ptr = pattern.col_ptr();
        for r in 0..n {
            for p in col_ptr[r]..col_ptr[r + 1] {
                if sums[p] != 0.0 {
                    columns.push(pattern.row_idx()[p]);
                    coefficients.push(sums[p]);
                }
            }
            row_start.push(columns.len());
        }
        SparseRows {
            row_start,
            columns,
            coefficients,
        }
    }
}
