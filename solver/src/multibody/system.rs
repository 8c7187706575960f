//! A multibody system: an ANCF structural model, rigid and FFR bodies and joints, with one
//! coordinate vector q = [p (ANCF, all coordinates), then per body r, θ (7) and for FFR
//! bodies the modal coordinates q_f].
//!
//! The unknowns of the implicit solve are the free ANCF coordinates, every rigid-body
//! coordinate and the multipliers of the joints and Euler-parameter normalizations. Their
//! sparse pattern (element blocks, body blocks, constraint Jacobian and its transpose) is
//! built once ([`super::pattern`]), so one symbolic LU serves the whole run.

use super::body::{Body, BodyKind};
use super::joints::{Endpoint, Joint, Row};
use super::rotation::g_bar;
use crate::model::StructuralModel;
use crate::time_function::TimeFunction;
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

/// An equilibrium to start a run from: coordinates q and the constraint multipliers λ that
/// hold it ([`MultibodySystem::constraint_rows`] order; empty when unknown). A run from it
/// starts at rest with zero accelerations: the statics residual left in the stiff
/// directions of small mass (ANCF thickness gradients) would otherwise become large
/// spurious initial accelerations.
#[derive(Debug, Clone, PartialEq)]
pub struct StartState {
    pub q: Vec<f64>,
    pub lambda: Vec<f64>,
}

/// The described system.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultibodySystem {
    pub structural: StructuralModel,
    pub bodies: Vec<Body>,
    pub joints: Vec<Joint>,
    pub body_loads: Vec<BodyLoad>,
    /// Spring–dampers.
    pub force_elements: Vec<super::forces::ForceElement>,
    /// Viscous dampers on ANCF nodes.
    #[serde(default)]
    pub nodal_dampers: Vec<super::forces::NodalDamper>,
    /// Gravity on rigid bodies (m/s²); ANCF gravity is the structural model's.
    pub gravity: Vector3<f64>,
    /// Ground surfaces.
    #[serde(default)]
    pub grounds: Vec<crate::contact::Ground>,
    /// Contact sets against the grounds.
    #[serde(default)]
    pub contacts: Vec<crate::contact::ContactSet>,
    /// Driving torques on joints.
    #[serde(default)]
    pub drives: Vec<super::drives::Drive>,
    /// Radial damping of tires against their rims.
    #[serde(default)]
    pub radial_dampers: Vec<crate::radial_damping::RadialDamper>,
    /// Brush-type rigid tires on wheel bodies.
    #[serde(default)]
    pub brush_tires: Vec<crate::brush::BrushTire>,
    /// A start state (a static solution) in place of the described one, at rest; set for a
    /// run, not stored.
    #[serde(skip)]
    pub start: Option<StartState>,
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
            nodal_dampers: vec![],
            gravity: Vector3::zeros(),
            grounds: vec![],
            contacts: vec![],
            drives: vec![],
            radial_dampers: vec![],
            brush_tires: vec![],
            start: None,
        }
    }

    /// Whether anything can touch a ground (contact sets or brush tires).
    pub fn has_ground_contact(&self) -> bool {
        !self.contacts.is_empty() || !self.brush_tires.is_empty()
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
        self.structural.mass() + self.bodies.iter().map(|b| b.mass()).sum::<f64>()
    }

    /// Initial q and q̇: the described configuration and motion, or the start
    /// configuration at rest when one is set.
    pub fn initial_state(&self) -> (Vec<f64>, Vec<f64>) {
        if let Some(start) = &self.start {
            return (start.q.clone(), vec![0.0; start.q.len()]);
        }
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
                hessian: Vec::new(),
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
                    hessian: Vec::new(),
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
                    hessian: Vec::new(),
                });
            }
        }
        rows
    }

    /// The first Euler-parameter normalization row (they come last, one per rigid body);
    /// None without rigid bodies.
    pub fn first_normalization_row(&self) -> Option<usize> {
        self.constraint_owners()
            .iter()
            .find(|(_, kind, _)| *kind == "euler-normalization")
            .map(|(_, _, rows)| rows.start)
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

    /// Applied forces on body `b`'s coordinates [r, θ(, q_f)] (gravity, loads, quadratic
    /// velocity, and the elastic and damping forces of an FFR body) under `loading`.
    pub fn body_force(&self, b: usize, q: &[f64], v: &[f64], loading: Loading) -> Vec<f64> {
        let gravity = loading.gravity_factor() * self.gravity;
        let body = &self.bodies[b];
        let f = self.body_first(b);
        let rigid = match &body.kind {
            BodyKind::Rigid(r) => r,
            BodyKind::Ffr(flex) => {
                let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
                for l in self.body_loads.iter().filter(|l| l.body == b) {
                    let s = loading.factor(&l.function);
                    force += s * l.force;
                    torque += s * l.torque;
                }
                let n = body.coordinate_count();
                return flex.forces(&q[f..f + n], &v[f..f + n], &gravity, &force, &torque);
            }
        };
        let th = Vector4::from_column_slice(&q[f + 3..f + 7]);
        let td = Vector4::from_column_slice(&v[f + 3..f + 7]);
        let qv = rigid.quadratic_velocity(&th, &td);
        let mut force = rigid.mass * gravity;
        let mut torque_body = Vector3::zeros();
        for l in self.body_loads.iter().filter(|l| l.body == b) {
            let s = loading.factor(&l.function);
            force += s * l.force;
            torque_body += s * (super::rotation::rotation(&th).transpose() * l.torque);
        }
        let qt = 2.0 * g_bar(&th).transpose() * torque_body + qv;
        vec![force[0], force[1], force[2], qt[0], qt[1], qt[2], qt[3]]
    }

    /// The tangent (−∂f/∂q, −∂f/∂q̇; row-major, size²) of [`MultibodySystem::body_force`],
    /// analytic ([`super::rigid::RigidInertia::force_tangent`], [`ModalBody::force_tangent`]).
    pub fn body_force_tangent(
        &self,
        b: usize,
        q: &[f64],
        v: &[f64],
        loading: Loading,
    ) -> (Vec<f64>, Vec<f64>) {
        let body = &self.bodies[b];
        let f = self.body_first(b);
        let n = body.coordinate_count();
        let torque: Vector3<f64> = self
            .body_loads
            .iter()
            .filter(|l| l.body == b)
            .map(|l| loading.factor(&l.function) * l.torque)
            .sum();
        let (q, v) = (&q[f..f + n], &v[f..f + n]);
        match &body.kind {
            BodyKind::Rigid(rigid) => {
                let th = Vector4::from_column_slice(&q[3..7]);
                let td = Vector4::from_column_slice(&v[3..7]);
                let (kt, dt) = rigid.force_tangent(&th, &td, &torque);
                let (mut k, mut d) = (vec![0.0; 49], vec![0.0; 49]);
                for i in 0..4 {
                    for j in 0..4 {
                        k[7 * (3 + i) + 3 + j] = kt[(i, j)];
                        d[7 * (3 + i) + 3 + j] = dt[(i, j)];
                    }
                }
                (k, d)
            }
            BodyKind::Ffr(flex) => {
                let gravity = loading.gravity_factor() * self.gravity;
                let (k, d) = flex.force_tangent(q, v, &gravity, &torque);
                let row_major = |m: &nalgebra::DMatrix<f64>| {
                    (0..n * n).map(|i| m[(i / n, i % n)]).collect::<Vec<f64>>()
                };
                (row_major(&k), row_major(&d))
            }
        }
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
                    -self.bodies[b].mass()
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
                self.bodies[b].modal().map(|x| x.strain_energy(&q[f..]))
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
                    .modal()
                    .map_or_else(|| node.to_string(), |f| f.nodes[*node].name.clone())
            ),
        }
    }
}
