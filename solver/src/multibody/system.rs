//! A multibody system: an ANCF structural model, rigid and FFR bodies and joints, with one
//! coordinate vector q = [p (ANCF, all coordinates), then per body r, θ (7) and for FFR
//! bodies the modal coordinates q_f].
//!
//! The unknowns of the implicit solve are the free ANCF coordinates, every rigid-body
//! coordinate and the multipliers of the joints and Euler-parameter normalizations. Their
//! sparse pattern (element blocks, body blocks, constraint Jacobian and its transpose) is
//! built once, so one symbolic LU serves the whole run.

use super::joints::{Endpoint, Joint, Row};
use super::rigid::{g_bar, RigidBody};
use crate::assembly::Assembler;
use crate::model::StructuralModel;
use crate::time_function::TimeFunction;
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// A force (world frame, at the centre of mass) and torque (world frame) on a body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyLoad {
    pub body: usize,
    pub force: Vector3<f64>,
    pub torque: Vector3<f64>,
    pub function: TimeFunction,
}

/// Which loads a residual carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Loading {
    /// The dynamic load histories at time t (s).
    At(f64),
    /// Every load (gravity, nodal and body loads, pressures) at its full magnitude times this
    /// load factor: statics, where time histories do not apply.
    Static(f64),
}

impl Loading {
    /// The factor on a load with time history `f`.
    pub fn factor(&self, f: &TimeFunction) -> f64 {
        match *self {
            Loading::At(t) => f.value(t),
            Loading::Static(s) => s,
        }
    }

    /// The factor on gravity.
    pub fn gravity_factor(&self) -> f64 {
        match *self {
            Loading::At(_) => 1.0,
            Loading::Static(s) => s,
        }
    }
}

/// The described system.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultibodySystem {
    pub structural: StructuralModel,
    pub bodies: Vec<RigidBody>,
    pub joints: Vec<Joint>,
    pub body_loads: Vec<BodyLoad>,
    /// Spring–dampers.
    pub force_elements: Vec<super::forces::ForceElement>,
    /// Gravity on rigid bodies (m/s²); ANCF gravity is the structural model's.
    pub gravity: Vector3<f64>,
}

impl MultibodySystem {
    /// A system of one structural model alone.
    pub fn structural_only(structural: StructuralModel) -> Self {
        MultibodySystem {
            structural,
            bodies: vec![],
            joints: vec![],
            body_loads: vec![],
            force_elements: vec![],
            gravity: Vector3::zeros(),
        }
    }

    /// Number of structural coordinates (offset of the first body).
    pub fn structural_count(&self) -> usize {
        self.structural.coordinate_count()
    }

    pub fn body_first(&self, b: usize) -> usize {
        self.structural_count()
            + self.bodies[..b]
                .iter()
                .map(|x| x.coordinate_count())
                .sum::<usize>()
    }

    /// Coordinates of all bodies together.
    pub fn body_coordinate_count(&self) -> usize {
        self.bodies.iter().map(|b| b.coordinate_count()).sum()
    }

    /// Total mass of the structure and the bodies (kg).
    pub fn total_mass(&self) -> f64 {
        self.structural.mass() + self.bodies.iter().map(|b| b.mass).sum::<f64>()
    }

    /// Initial q and q̇.
    pub fn initial_state(&self) -> (Vec<f64>, Vec<f64>) {
        let s = &self.structural;
        let mut q = s.reference.clone();
        for (i, fixed) in s.fixed.iter().enumerate() {
            if *fixed {
                q[i] += s.prescribed[i];
            }
        }
        s.fill_dependents(&mut q);
        let mut v = vec![0.0; q.len()];
        if s.initial_velocity.len() == v.len() {
            for (i, (vi, &x)) in v.iter_mut().zip(&s.initial_velocity).enumerate() {
                if !s.fixed[i] {
                    *vi = x;
                }
            }
            s.reduction.fill_dependent_rates(&mut v);
        }
        for b in &self.bodies {
            let (qb, vb) = b.initial_state();
            q.extend_from_slice(&qb);
            v.extend_from_slice(&vb);
        }
        (q, v)
    }

    /// All constraint rows: joints, the normalization θᵀθ − 1 of each body, the
    /// reference-node rigidity conditions r_a·r_b − δ_ab, and the constant linear rows
    /// when they are not eliminated.
    pub fn constraint_rows(&self, q: &[f64], v: &[f64], t: f64) -> Vec<Row> {
        let mut rows = Vec::new();
        for j in &self.joints {
            rows.extend(j.rows(q, v, t));
        }
        for b in 0..self.bodies.len() {
            let f = self.body_first(b) + 3;
            let t = Vector4::from_column_slice(&q[f..f + 4]);
            let td = Vector4::from_column_slice(&v[f..f + 4]);
            rows.push(Row {
                value: t.norm_squared() - 1.0,
                jacobian: (0..4).map(|k| (f + k, 2.0 * t[k])).collect(),
                gamma: -2.0 * td.norm_squared(),
                time_rate: 0.0,
            });
        }
        let s = &self.structural;
        let d = s.dimension;
        for rig in &s.rigidity {
            let first = s.nodes[rig.node].first_coordinate;
            for &(a, b) in &rig.pairs {
                let (ia, ib) = (first + a * d, first + b * d);
                let dot = |x: &[f64], i: usize, j: usize| {
                    (0..d).map(|k| x[i + k] * x[j + k]).sum::<f64>()
                };
                let target = if a == b { 1.0 } else { 0.0 };
                let mut jacobian: Vec<(usize, f64)> = Vec::with_capacity(2 * d);
                if a == b {
                    jacobian.extend((0..d).map(|k| (ia + k, 2.0 * q[ia + k])));
                } else {
                    jacobian.extend((0..d).map(|k| (ia + k, q[ib + k])));
                    jacobian.extend((0..d).map(|k| (ib + k, q[ia + k])));
                }
                rows.push(Row {
                    value: dot(q, ia, ib) - target,
                    jacobian,
                    gamma: -2.0 * dot(v, ia, ib),
                    time_rate: 0.0,
                });
            }
        }
        if !s.eliminated {
            for (k, r) in s.linear_rows.iter().enumerate() {
                if s.redundant_rows.binary_search(&k).is_ok() {
                    continue;
                }
                rows.push(Row {
                    value: r.entries.iter().map(|&(i, c)| c * q[i]).sum(),
                    jacobian: r.entries.clone(),
                    gamma: 0.0,
                    time_rate: 0.0,
                });
            }
        }
        rows
    }

    /// Which constraint rows belong to which joint (name, kind, row range), normalizations last.
    pub fn constraint_owners(&self) -> Vec<(String, &'static str, std::ops::Range<usize>)> {
        let mut out = Vec::new();
        let mut r = 0;
        for j in &self.joints {
            let n = j.kind.equations();
            out.push((j.name.clone(), j.kind.name(), r..r + n));
            r += n;
        }
        for b in &self.bodies {
            out.push((b.name.clone(), "euler-normalization", r..r + 1));
            r += 1;
        }
        let s = &self.structural;
        for rig in &s.rigidity {
            let n = rig.pairs.len();
            out.push((
                s.nodes[rig.node].name.clone(),
                "reference-node-rigidity",
                r..r + n,
            ));
            r += n;
        }
        if !s.eliminated && !s.linear_rows.is_empty() {
            let n = s.linear_rows.len() - s.redundant_rows.len();
            out.push(("linear constraints".to_string(), "linear", r..r + n));
        }
        out
    }

    /// Body applied forces on [r, θ(, q_f)] (gravity, loads, quadratic velocity, and the
    /// elastic and damping forces of FFR bodies) under `loading`.
    pub fn body_forces(&self, q: &[f64], v: &[f64], loading: Loading) -> Vec<Vec<f64>> {
        let mut out: Vec<Vec<f64>> = Vec::with_capacity(self.bodies.len());
        let gravity = loading.gravity_factor() * self.gravity;
        for (b, body) in self.bodies.iter().enumerate() {
            let f = self.body_first(b);
            if let Some(flex) = &body.flexible {
                let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
                for l in self.body_loads.iter().filter(|l| l.body == b) {
                    let s = loading.factor(&l.function);
                    force += s * l.force;
                    torque += s * l.torque;
                }
                let n = body.coordinate_count();
                out.push(flex.forces(&q[f..f + n], &v[f..f + n], &gravity, &force, &torque));
                continue;
            }
            let th = Vector4::from_column_slice(&q[f + 3..f + 7]);
            let td = Vector4::from_column_slice(&v[f + 3..f + 7]);
            let qv = body.quadratic_velocity(&th, &td);
            let mut force = body.mass * gravity;
            let mut torque_body = Vector3::zeros();
            for l in self.body_loads.iter().filter(|l| l.body == b) {
                let s = loading.factor(&l.function);
                force += s * l.force;
                torque_body += s * (super::rigid::rotation(&th).transpose() * l.torque);
            }
            let qt = 2.0 * g_bar(&th).transpose() * torque_body + qv;
            out.push(vec![
                force[0], force[1], force[2], qt[0], qt[1], qt[2], qt[3],
            ]);
        }
        out
    }

    /// Generalized forces of the spring–dampers (system coordinates).
    pub fn element_forces(&self, q: &[f64], v: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; q.len()];
        for f in &self.force_elements {
            f.add_forces(q, v, &mut out);
        }
        out
    }

    /// Kinetic energy of the bodies (J).
    pub fn body_kinetic_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        (0..self.bodies.len())
            .map(|b| {
                let f = self.body_first(b);
                let n = self.bodies[b].coordinate_count();
                self.bodies[b].kinetic_energy(&q[f..f + n], &v[f..f + n])
            })
            .sum()
    }

    /// Potential energy of gravity on the bodies (−Σ m g·r) and of the springs (J).
    pub fn body_potential_energy(&self, q: &[f64]) -> f64 {
        let zeros = vec![0.0; q.len()];
        self.force_elements
            .iter()
            .map(|f| f.potential(q, &zeros))
            .sum::<f64>()
            + (0..self.bodies.len())
                .map(|b| {
                    let f = self.body_first(b);
                    let n = self.bodies[b].coordinate_count();
                    -self.bodies[b].mass
                        * self
                            .gravity
                            .dot(&self.bodies[b].centre_of_mass(&q[f..f + n]))
                })
                .sum::<f64>()
    }

    /// Strain energy of the FFR bodies, ½ q_fᵀ K_ff q_f (J).
    pub fn body_strain_energy(&self, q: &[f64]) -> f64 {
        (0..self.bodies.len())
            .filter_map(|b| {
                let f = self.body_first(b);
                self.bodies[b]
                    .flexible
                    .as_ref()
                    .map(|x| x.strain_energy(&q[f..]))
            })
            .sum()
    }

    /// First unknown-coordinate index and size of each body block, with `nf` free ANCF
    /// coordinates before them.
    pub fn body_blocks(&self, nf: usize) -> Vec<(usize, usize)> {
        let mut at = nf;
        self.bodies
            .iter()
            .map(|b| {
                let n = b.coordinate_count();
                at += n;
                (at - n, n)
            })
            .collect()
    }

    /// Endpoint names for reports.
    pub fn endpoint_name(&self, e: &Endpoint) -> String {
        match e {
            Endpoint::Ground { .. } => "ground".to_string(),
            Endpoint::Body { body, .. } => self.bodies[*body].name.clone(),
            Endpoint::Node { node, .. } => self.structural.nodes[*node].name.clone(),
            Endpoint::FlexibleNode { body, node, .. } => format!(
                "{}.{}",
                self.bodies[*body].name,
                self.bodies[*body]
                    .flexible
                    .as_ref()
                    .map_or_else(|| node.to_string(), |f| f.nodes[*node].name.clone())
            ),
        }
    }
}

/// Unknown numbering and the fixed sparse pattern of the iteration matrix
/// [[c_M M + c_K K, c_λ Φ_qᵀ], [Φ_q, 0]].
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
    symbolic: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    /// Per constraint row: the distinct unknown columns of its Jacobian.
    row_columns: Vec<Vec<usize>>,
    /// Per constraint row: (Jacobian entry, position in `row_columns`, coefficient of B).
    row_terms: Vec<Vec<(usize, usize, f64)>>,
    /// Ordered body pairs (i ≠ j) that share a joint: their coupling blocks.
    pub couplings: Vec<(usize, usize)>,
    /// Per body: first unknown and size of its dense block.
    pub blocks: Vec<(usize, usize)>,
    /// (row, column) of every value slot, in value order.
    pub pairs: Vec<(usize, usize)>,
    /// Per force element: where its tangent goes (see [`ForceBlock`]).
    force_blocks: Vec<ForceBlock>,
    /// Value slots appended for force-element couplings not already in the pattern.
    force_extra_slots: usize,
}

/// A force element's place in the Newton matrix: its system coordinates, each one's
/// expansion over the element's local unknowns (local index, coefficient of B), and the
/// value slot of every (local unknown, local unknown) pair, row-major.
#[derive(Debug, Clone)]
struct ForceBlock {
    coordinates: Vec<usize>,
    expansion: Vec<Vec<(usize, f64)>>,
    unknowns: usize,
    slots: Vec<usize>,
}

/// Extra body tangent blocks (row-major): per body (size²), then per coupling (rows of the
/// first body × columns of the second).
#[derive(Debug, Clone, Default)]
pub struct RigidTangent {
    pub diagonal: Vec<Vec<f64>>,
    pub coupling: Vec<Vec<f64>>,
}

impl SystemPattern {
    pub fn new(system: &MultibodySystem) -> Self {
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
        // A Jacobian entry on a structural coordinate spreads over its row of B.
        let mut row_columns: Vec<Vec<usize>> = Vec::with_capacity(n_c);
        let mut row_terms: Vec<Vec<(usize, usize, f64)>> = Vec::with_capacity(n_c);
        for r in &rows {
            let mut cols: Vec<usize> = Vec::new();
            let mut terms = Vec::new();
            for (e, &(c, _)) in r.jacobian.iter().enumerate() {
                let expansion: Vec<(usize, f64)> = if c < ns {
                    asm.expansion[c].clone()
                } else {
                    vec![(nf + c - ns, 1.0)]
                };
                for (u, coef) in expansion {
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
        let mut pairs: Vec<Pair<usize, usize>> = asm
            .slots()
            .iter()
            .map(|&(r, c)| Pair { row: r, col: c })
            .collect();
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
                    pairs.push(Pair {
                        row: first + i,
                        col: first + j,
                    });
                }
            }
        }
        for &(a, b) in &couplings {
            let ((fa, na), (fb, nb)) = (blocks[a], blocks[b]);
            for i in 0..na {
                for j in 0..nb {
                    pairs.push(Pair {
                        row: fa + i,
                        col: fb + j,
                    });
                }
            }
        }
        for (r, cols) in row_columns.iter().enumerate() {
            for &c in cols {
                pairs.push(Pair {
                    row: n_q + r,
                    col: c,
                });
                pairs.push(Pair {
                    row: c,
                    col: n_q + r,
                });
            }
        }
        // Keep the multiplier diagonal in the pattern (zero values) for a well-formed structure.
        for r in 0..n_c {
            pairs.push(Pair {
                row: n_q + r,
                col: n_q + r,
            });
        }
        // Force elements: couple every unknown their forces depend on.
        let mut slot_of: std::collections::HashMap<(usize, usize), usize> = pairs
            .iter()
            .enumerate()
            .map(|(k, p)| ((p.row, p.col), k))
            .collect();
        let base_slots = pairs.len();
        let force_blocks: Vec<ForceBlock> = system
            .force_elements
            .iter()
            .map(|f| {
                let coordinates = f.coordinates(&q, &v);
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
                        let global: Vec<(usize, f64)> = if c < ns {
                            asm.expansion[c].clone()
                        } else {
                            vec![(nf + c - ns, 1.0)]
                        };
                        global.into_iter().map(|(u, x)| (local(u), x)).collect()
                    })
                    .collect();
                let mut slots = Vec::with_capacity(locals.len() * locals.len());
                for &a in &locals {
                    for &b in &locals {
                        let next = pairs.len();
                        let slot = *slot_of.entry((a, b)).or_insert_with(|| {
                            pairs.push(Pair { row: a, col: b });
                            next
                        });
                        slots.push(slot);
                    }
                }
                ForceBlock {
                    coordinates,
                    expansion,
                    unknowns: locals.len(),
                    slots,
                }
            })
            .collect();
        let force_extra_slots = pairs.len() - base_slots;
        let n = n_q + n_c;
        let (symbolic, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
            .expect("pattern indices within the unknowns");
        let pairs = pairs.iter().map(|p| (p.row, p.col)).collect();
        SystemPattern {
            asm,
            unknown_of,
            coordinate_of,
            n_q,
            n_c,
            symbolic,
            argsort,
            row_columns,
            row_terms,
            couplings,
            blocks,
            pairs,
            force_blocks,
            force_extra_slots,
        }
    }

    /// Adds the force elements' tangent c_q (−∂Q/∂q) + c_v (−∂Q/∂q̇), mapped over B, to the
    /// Newton matrix values.
    pub fn add_force_tangents(
        &self,
        system: &MultibodySystem,
        q: &[f64],
        v: &[f64],
        c_q: f64,
        c_v: f64,
        values: &mut [f64],
    ) {
        for (f, block) in system.force_elements.iter().zip(&self.force_blocks) {
            let (k, d) = f.tangent(q, v, &block.coordinates);
            let n = block.coordinates.len();
            let m = block.unknowns;
            let mut local = vec![0.0; m * m];
            for (i, ei) in block.expansion.iter().enumerate() {
                for (j, ej) in block.expansion.iter().enumerate() {
                    let x = c_q * k[i * n + j] + c_v * d[i * n + j];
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
            for (slot, x) in block.slots.iter().zip(local) {
                values[*slot] += x;
            }
        }
    }

    pub fn size(&self) -> usize {
        self.n_q + self.n_c
    }

    pub fn symbolic(&self) -> &SymbolicSparseColMat<usize> {
        &self.symbolic
    }

    /// Values of [[c_M M + c_K K, c_λ Φ_qᵀ], [Φ_q, 0]] in pattern order.
    pub fn values(
        &self,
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
        let mut values = Vec::with_capacity(self.pairs.len());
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
        values.extend(std::iter::repeat_n(0.0, self.n_c + self.force_extra_slots));
        values
    }

    pub fn matrix(&self, values: &[f64]) -> SparseColMat<usize, f64> {
        SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .expect("values match the pattern")
    }

    /// Gathers system-coordinate values into the coordinate unknowns.
    pub fn gather(&self, full: &[f64]) -> Vec<f64> {
        self.coordinate_of.iter().map(|&i| full[i]).collect()
    }

    /// Row `r` of Φ_q B (the Jacobian on the unknowns), on its distinct columns.
    fn reduced_row(&self, r: usize, row: &Row) -> Vec<f64> {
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
        structural_mass: &[f64],
        a: &[f64],
    ) -> Vec<f64> {
        let nf = self.asm.free_count();
        let mut out = vec![0.0; self.n_q];
        out[..nf].copy_from_slice(&self.asm.multiply(structural_mass, &a[..nf]));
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
