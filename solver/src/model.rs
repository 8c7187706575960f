//! The solver's structural model: coordinates p (with names), reference configuration e₀,
//! elements with their global coordinate indices, fixed coordinates, loads and probes.
//! Built by the preprocessor; the solver only reads it.

use crate::elements::Element;
use serde::{Deserialize, Serialize};

/// One generalized coordinate: component `component` of vector `vector` at node `node`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coordinate {
    pub node: usize,
    /// Index of the nodal vector (0 = r, then the gradients and curvatures in kind order).
    pub vector: usize,
    pub component: usize,
}

/// A node: its name for reports, the names of its vectors, its first coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Node {
    pub name: String,
    pub vectors: Vec<String>,
    pub first_coordinate: usize,
}

/// An element and the global coordinates its local coordinates map to.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ElementRecord {
    pub name: String,
    pub element: Element,
    /// Global coordinate index of each element coordinate (length ndof).
    pub coordinates: Vec<usize>,
}

/// A named output point: a material point of an element at physical local coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub name: String,
    pub element: usize,
    /// (x, y, z) in the element parameter space (m).
    pub local: [f64; 3],
}

/// Nodal forces scaled by one time function.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadSet {
    pub function: crate::time_function::TimeFunction,
    /// (coordinate, force at f = 1) pairs (N).
    pub forces: Vec<(usize, f64)>,
}

/// The six (or fewer) rigidity conditions of an ANCF reference node (§2.3.3):
/// r_a·r_b = δ_ab for the listed pairs of its gradient vectors (1-based vector indices).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rigidity {
    pub node: usize,
    pub pairs: Vec<(usize, usize)>,
}

/// The assembled structural model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StructuralModel {
    pub name: String,
    /// Dimension of the nodal vectors (2 or 3).
    pub dimension: usize,
    pub nodes: Vec<Node>,
    /// Per coordinate: node, vector, component.
    pub coordinates: Vec<Coordinate>,
    /// Reference configuration p₀ (length = number of coordinates; m and –).
    pub reference: Vec<f64>,
    pub elements: Vec<ElementRecord>,
    /// Length ℓ over which each coordinate moves material points (m per unit): 1 for
    /// positions, l for r_x, half the section for r_y / r_z, h²/8 for r_yy.
    pub coordinate_scale: Vec<f64>,
    /// Fixed (clamped or prescribed) coordinates, per coordinate.
    pub fixed: Vec<bool>,
    /// Prescribed change of each fixed coordinate at load factor 1 (zero for clamps).
    pub prescribed: Vec<f64>,
    /// The nodal loads with their time functions: F(t) = Σ f_i(t) F_i (statics takes every
    /// set at its full magnitude times the load factor).
    pub load_sets: Vec<LoadSet>,
    pub probes: Vec<Probe>,
    /// Every constant linear constraint row C_p p = 0 (connections, discontinuities).
    pub linear_rows: Vec<crate::reduction::LinearRow>,
    /// The rows' elimination p = B q + D p_x; empty when they are enforced by multipliers.
    pub reduction: crate::reduction::Reduction,
    /// Whether `linear_rows` are eliminated (true) or kept as multiplier constraints.
    pub eliminated: bool,
    /// Rows found redundant (skipped when the rows are kept with multipliers).
    pub redundant_rows: Vec<usize>,
    /// Rigidity constraints of reference nodes, kept nonlinear in the solver.
    pub rigidity: Vec<Rigidity>,
    /// Initial rates ṗ(0) (empty: at rest); dependent entries are recomputed.
    pub initial_velocity: Vec<f64>,
    /// Follower pressures on plate surfaces (§2.2.1).
    pub pressures: Vec<crate::pressure::PressureLoad>,
}

impl StructuralModel {
    /// A run (dynamics, statics, modes) begins: element tangents take the same path in every
    /// run ([`crate::elements::Element::restart_tangent_count`]).
    pub fn restart_tangent_counts(&self) {
        for rec in &self.elements {
            rec.element.restart_tangent_count();
        }
    }

    pub fn coordinate_count(&self) -> usize {
        self.reference.len()
    }

    /// Sets the dependent coordinates of `p` (full length or longer) from the others.
    pub fn fill_dependents(&self, p: &mut [f64]) {
        self.reduction.fill_dependents(p);
    }

    /// Human-readable name of a coordinate, e.g. `beam/3 r_y[1]`.
    pub fn coordinate_name(&self, i: usize) -> String {
        let c = &self.coordinates[i];
        let node = &self.nodes[c.node];
        format!("{} {}[{}]", node.name, node.vectors[c.vector], c.component)
    }

    /// The nodal load sets Σ s_i F_i, s_i = `scale` of set i's time function (full
    /// coordinates; gravity is [`StructuralModel::add_gravity_load`]).
    pub fn nodal_load(
        &self,
        scale: impl Fn(&crate::time_function::TimeFunction) -> f64,
    ) -> Vec<f64> {
        let mut f = vec![0.0; self.coordinate_count()];
        for set in &self.load_sets {
            let s = scale(&set.function);
            for &(c, v) in &set.forces {
                f[c] += s * v;
            }
        }
        f
    }

    /// Adds the elements' gravity load ∫ρSᵀg dV₀ onto `f` (full coordinates; `gravity`: the
    /// model's `dimension` components, nothing added if zero).
    pub fn add_gravity_load(&self, gravity: &[f64], f: &mut [f64]) {
        if gravity.iter().any(|&g| g != 0.0) {
            for rec in &self.elements {
                let mut q = [0.0; crate::elements::MAX_COORDINATES];
                let q = &mut q[..rec.coordinates.len()];
                rec.element.add_body_force(gravity, q);
                for (qi, &gi) in q.iter().zip(&rec.coordinates) {
                    f[gi] += qi;
                }
            }
        }
    }

    /// Total mass of the elements (kg).
    pub fn mass(&self) -> f64 {
        self.elements.iter().map(|r| r.element.mass()).sum()
    }

    /// Total strain energy (J) at `p`, if every element's formulation has one.
    pub fn strain_energy(&self, p: &[f64]) -> Option<f64> {
        let mut total = 0.0;
        for rec in &self.elements {
            let e: Vec<f64> = rec.coordinates.iter().map(|&i| p[i]).collect();
            total += rec.element.strain_energy(&e)?;
        }
        Some(total)
    }

    /// Position of a probe for global coordinates `p`.
    pub fn probe_position(&self, probe: &Probe, p: &[f64]) -> Vec<f64> {
        let rec = &self.elements[probe.element];
        let e: Vec<f64> = rec.coordinates.iter().map(|&i| p[i]).collect();
        rec.element.position(&e, probe.local)
    }
}
