//! Ground contact ([`crate::contact`], thesis eq. 3) as a force term: every contact set's
//! points, grouped by what carries them (an ANCF element, p = S(x) e, or a rigid body,
//! p = R + A(θ)ū). Generalized force Sᵀf, or [f; J_θᵀ f] with J_θ = ∂(Aū)/∂θ. Tangent, with
//! ∂f/∂p and ∂f/∂ṗ from the point law:
//! - element point: K = −Sᵀ (∂f/∂p) S, D = −Sᵀ (∂f/∂ṗ) S;
//! - body point (J = [I, J_θ], ṗ = J q̇): D = −Jᵀ (∂f/∂ṗ) J and
//!   K = −Jᵀ (∂f/∂p) J − Jᵀ (∂f/∂ṗ) ∂(J q̇)/∂q − Σ_c f_c ∂²p_c/∂q², with
//!   ∂(J q̇)/∂θ_k = 2B(e_k, θ̇)ū and ∂²p/∂θ_a∂θ_b = 2B(e_a, e_b)ū (A = B(θ, θ)).
//!
//! In statics the law is the stick law in the displacement from the points' start (the
//! system's initial coordinates), whose ∂f/∂ṗ is zero.

use super::{Block, Context, ForceTerm, State};
use crate::contact::{
    point_contact, point_contact_static, ContactPoint, ContactSummary, PointContact,
};
use crate::multibody::rotation::{bilinear, point_jacobian};
use crate::multibody::system::Loading;
use crate::multibody::system::MultibodySystem;
use nalgebra::{DMatrix, Vector3, Vector4};
use std::sync::OnceLock;

/// What carries a group of contact points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Carrier {
    Element(usize),
    Body(usize),
}

fn carrier(p: &ContactPoint) -> Carrier {
    match p {
        ContactPoint::Element { element, .. } => Carrier::Element(*element),
        ContactPoint::Body { body, .. } => Carrier::Body(*body),
    }
}

/// What the contact term derives from a set's points on first use: the groups by carrier
/// (point indices in first-appearance order) and the element points' shape values S(x).
/// The points of a compiled system do not change, so it is formed once per set; equal
/// sets derive equal data, so it takes no part in comparisons, and it is not stored.
#[derive(Default, Clone)]
pub struct Derived(OnceLock<SetGroups>);

#[derive(Clone)]
struct SetGroups {
    groups: Vec<(Carrier, Vec<usize>)>,
    /// Per point: the first `count` shape values for element points, none for body points.
    shapes: Vec<([f64; 16], usize)>,
}

impl PartialEq for Derived {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for Derived {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.0.get() {
            None => write!(f, "Derived(not formed)"),
            Some(d) => write!(f, "Derived({} groups)", d.groups.len()),
        }
    }
}

/// The groups and shape values of set `s`, formed on first use. Linear in the number of
/// points (a tire set has thousands of carriers).
fn derived(system: &MultibodySystem, s: usize) -> &SetGroups {
    let set = &system.contacts[s];
    set.derived.0.get_or_init(|| {
        let mut groups: Vec<(Carrier, Vec<usize>)> = Vec::new();
        let mut slot: std::collections::HashMap<Carrier, usize> = std::collections::HashMap::new();
        for (i, p) in set.points.iter().enumerate() {
            let c = carrier(p);
            let k = *slot.entry(c).or_insert_with(|| {
                groups.push((c, Vec::new()));
                groups.len() - 1
            });
            groups[k].1.push(i);
        }
        let shapes = set
            .points
            .iter()
            .map(|p| match p {
                ContactPoint::Element { element, local } => system.structural.elements[*element]
                    .element
                    .shape_values_at(*local),
                ContactPoint::Body { .. } => ([0.0; 16], 0),
            })
            .collect();
        SetGroups { groups, shapes }
    })
}

/// The groups of every set: (set, carrier, point indices), set by set.
fn groups(system: &MultibodySystem) -> impl Iterator<Item = (usize, Carrier, &[usize])> {
    (0..system.contacts.len()).flat_map(move |s| {
        derived(system, s)
            .groups
            .iter()
            .map(move |(c, points)| (s, *c, points.as_slice()))
    })
}

/// Broad phase: a box holding every point of a carrier's group at coordinates q, or None to
/// test the points always. A plate-3443 element: its nodes' Bézier hull
/// r ± |r_x| l/3 ± |r_y| w/3 ± |r_z| t/2 (per component), grown by a tenth of its diagonal
/// as the incomplete bicubic is not a Bézier patch; a rigid body: the cube about R through
/// the group's farthest point.
fn carrier_box(
    system: &MultibodySystem,
    set: usize,
    c: Carrier,
    points: &[usize],
    q: &[f64],
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    match c {
        Carrier::Element(e) => {
            let rec = &system.structural.elements[e];
            if rec.element.kind() != crate::elements::ElementKind::Plate3443 {
                return None;
            }
            let (l, w) = rec.element.extents();
            let scale = [1.0, l / 3.0, w / 3.0, 0.5 * rec.element.thickness()];
            let (mut lo, mut hi) = (Vector3::repeat(f64::MAX), Vector3::repeat(f64::MIN));
            for node in rec.coordinates.chunks(12) {
                let vector =
                    |k: usize| Vector3::new(q[node[3 * k]], q[node[3 * k + 1]], q[node[3 * k + 2]]);
                let r = vector(0);
                let reach: Vector3<f64> = (1..4).map(|k| vector(k).abs() * scale[k]).sum();
                lo = lo.inf(&(r - reach));
                hi = hi.sup(&(r + reach));
            }
            let grow = Vector3::repeat(0.1 * (hi - lo).norm());
            Some((lo - grow, hi + grow))
        }
        Carrier::Body(b) => {
            let f = system.body_first(b);
            let centre = Vector3::from_column_slice(&q[f..f + 3]);
            let radius = points
                .iter()
                .map(|&i| match &system.contacts[set].points[i] {
                    ContactPoint::Body { point, .. } => point.norm(),
                    ContactPoint::Element { .. } => 0.0,
                })
                .fold(0.0, f64::max);
            let reach = Vector3::repeat(radius);
            Some((centre - reach, centre + reach))
        }
    }
}

/// Whether a group's points can touch their set's ground now (the broad phase).
fn may_touch(
    system: &MultibodySystem,
    set: usize,
    c: Carrier,
    points: &[usize],
    q: &[f64],
) -> bool {
    let ground = &system.grounds[system.contacts[set].ground];
    carrier_box(system, set, c, points, q).is_none_or(|(lo, hi)| ground.reaches(&lo, &hi))
}

/// System coordinates of a carrier.
fn coordinates(system: &MultibodySystem, c: Carrier) -> Vec<usize> {
    match c {
        Carrier::Element(e) => system.structural.elements[e].coordinates.clone(),
        Carrier::Body(b) => {
            let first = system.body_first(b);
            (first..first + 7).collect()
        }
    }
}

/// A contact point's position, velocity and ∂p/∂q (3 × n over the carrier's coordinates),
/// with, for body points, the body-frame point ū and θ̇.
struct PointKinematics {
    p: Vector3<f64>,
    v: Vector3<f64>,
    jacobian: DMatrix<f64>,
    body: Option<(Vector3<f64>, Vector4<f64>)>,
}

/// The position and velocity of an element point from its shape values.
fn element_motion(
    system: &MultibodySystem,
    element: usize,
    shape: &([f64; 16], usize),
    q: &[f64],
    v: &[f64],
) -> (Vector3<f64>, Vector3<f64>) {
    let coordinates = &system.structural.elements[element].coordinates;
    let (mut p, mut pv) = (Vector3::zeros(), Vector3::zeros());
    for (k, sk) in shape.0[..shape.1].iter().enumerate() {
        for a in 0..3 {
            let c = coordinates[3 * k + a];
            p[a] += sk * q[c];
            pv[a] += sk * v[c];
        }
    }
    (p, pv)
}

fn kinematics(
    system: &MultibodySystem,
    point: &ContactPoint,
    shape: &([f64; 16], usize),
    q: &[f64],
    v: &[f64],
) -> PointKinematics {
    match point {
        ContactPoint::Element { element, .. } => {
            let n = system.structural.elements[*element].coordinates.len();
            let mut jacobian = DMatrix::zeros(3, n);
            for (k, sk) in shape.0[..shape.1].iter().enumerate() {
                for a in 0..3 {
                    jacobian[(a, 3 * k + a)] = *sk;
                }
            }
            let (p, v) = element_motion(system, *element, shape, q, v);
            PointKinematics {
                p,
                v,
                jacobian,
                body: None,
            }
        }
        ContactPoint::Body { body, point } => {
            let f = system.body_first(*body);
            let t = Vector4::from_column_slice(&q[f + 3..f + 7]);
            let td = Vector4::from_column_slice(&v[f + 3..f + 7]);
            let jt = point_jacobian(&t, point);
            let mut jacobian = DMatrix::zeros(3, 7);
            for a in 0..3 {
                jacobian[(a, a)] = 1.0;
            }
            jacobian.view_mut((0, 3), (3, 4)).copy_from(&jt);
            let p = Vector3::from_column_slice(&q[f..f + 3]) + bilinear(&t, &t) * point;
            let pv = Vector3::from_column_slice(&v[f..f + 3]) + jt * td;
            PointKinematics {
                p,
                v: pv,
                jacobian,
                body: Some((*point, td)),
            }
        }
    }
}

/// Where the contact law is evaluated: in time, or in statics with the points' start
/// positions from the initial coordinates q₀ (the stick law, [`crate::contact`]).
#[derive(Clone, Copy)]
enum Regime<'a> {
    Dynamic,
    Static { start: &'a [f64] },
}

/// The contact of point `i` of set `set` at position p and velocity ṗ.
fn contact_at(
    system: &MultibodySystem,
    set: usize,
    i: usize,
    (p, v): (&Vector3<f64>, &Vector3<f64>),
    regime: Regime,
) -> Option<PointContact> {
    let contact_set = &system.contacts[set];
    let ground = &system.grounds[contact_set.ground];
    match regime {
        Regime::Dynamic => point_contact(&contact_set.law, ground, p, v),
        Regime::Static { start } => {
            let (p0, _) = motion(system, set, i, start, start);
            point_contact_static(&contact_set.law, ground, p, &p0)
        }
    }
}

/// Position and velocity of point `i` of set `set` (no Jacobian).
fn motion(
    system: &MultibodySystem,
    set: usize,
    i: usize,
    q: &[f64],
    v: &[f64],
) -> (Vector3<f64>, Vector3<f64>) {
    match &system.contacts[set].points[i] {
        ContactPoint::Element { element, .. } => {
            element_motion(system, *element, &derived(system, set).shapes[i], q, v)
        }
        body => {
            let k = kinematics(system, body, &([0.0; 16], 0), q, v);
            (k.p, k.v)
        }
    }
}

/// The points of set `set` among `points` (indices) that touch the ground at (q, q̇), with
/// their kinematics and contact.
fn touching<'a>(
    system: &'a MultibodySystem,
    set: usize,
    points: impl IntoIterator<Item = usize> + 'a,
    s: &'a State<'a>,
    regime: Regime<'a>,
) -> impl Iterator<Item = (PointKinematics, PointContact)> + 'a {
    let shapes = &derived(system, set).shapes;
    points.into_iter().filter_map(move |i| {
        let point = &system.contacts[set].points[i];
        let k = kinematics(system, point, &shapes[i], s.q, s.v);
        contact_at(system, set, i, (&k.p, &k.v), regime).map(|c| (k, c))
    })
}

/// The points of contact set `set` touching the ground at (q, q̇) in a run: (index into the
/// set's points, normal force f_n).
pub fn touching_points(
    system: &MultibodySystem,
    set: usize,
    q: &[f64],
    v: &[f64],
) -> Vec<(usize, f64)> {
    (0..system.contacts[set].points.len())
        .filter_map(|i| {
            let (p, pv) = motion(system, set, i, q, v);
            contact_at(system, set, i, (&p, &pv), Regime::Dynamic).map(|c| (i, c.normal_force))
        })
        .collect()
}

/// The start coordinates for the static stick law (None in time).
fn static_start(system: &MultibodySystem, s: &State) -> Option<Vec<f64>> {
    matches!(s.loading, Loading::Static(_)).then(|| system.initial_state().0)
}

fn regime(start: &Option<Vec<f64>>) -> Regime<'_> {
    match start {
        None => Regime::Dynamic,
        Some(q0) => Regime::Static { start: q0 },
    }
}

/// The contact at every point of set `s` now (None where the point is clear).
pub fn set_contacts(
    system: &MultibodySystem,
    s: usize,
    q: &[f64],
    v: &[f64],
) -> Vec<Option<PointContact>> {
    (0..system.contacts[s].points.len())
        .map(|i| {
            let (p, pv) = motion(system, s, i, q, v);
            contact_at(system, s, i, (&p, &pv), Regime::Dynamic)
        })
        .collect()
}

/// What the broad phase did at (q, q̇) in time: point groups, groups it skipped, and points
/// of skipped groups that touch the ground all the same (zero when it is conservative).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BroadPhase {
    pub groups: usize,
    pub skipped: usize,
    pub missed: usize,
}

/// Runs the broad phase at (q, q̇) and checks every point of the groups it skips.
pub fn broad_phase(system: &MultibodySystem, q: &[f64], v: &[f64]) -> BroadPhase {
    let mut out = BroadPhase {
        groups: 0,
        skipped: 0,
        missed: 0,
    };
    let s = State {
        q,
        v,
        loading: Loading::At(0.0),
    };
    for (set, c, points) in groups(system) {
        out.groups += 1;
        if may_touch(system, set, c, points, q) {
            continue;
        }
        out.skipped += 1;
        out.missed += touching(system, set, points.iter().copied(), &s, Regime::Dynamic).count();
    }
    out
}

/// What every contact set carries at (q, q̇) in time.
pub fn summaries(system: &MultibodySystem, q: &[f64], v: &[f64]) -> Vec<ContactSummary> {
    summaries_under(system, q, v, Loading::At(0.0))
}

/// What every contact set carries at (q, q̇) under `loading` (statics: the stick law), then
/// every brush tire as a one-point set.
pub fn summaries_under(
    system: &MultibodySystem,
    q: &[f64],
    v: &[f64],
    loading: Loading,
) -> Vec<ContactSummary> {
    let s = State { q, v, loading };
    let start = static_start(system, &s);
    system
        .contacts
        .iter()
        .enumerate()
        .map(|(index, set)| {
            let ground = &system.grounds[set.ground];
            let mut out = ContactSummary {
                name: set.name.clone(),
                points_in_contact: 0,
                normal_force: 0.0,
                friction_force: 0.0,
                total_force: [0.0; 3],
                patch_centre: None,
                max_point_force: 0.0,
                max_penetration: 0.0,
                points: Vec::new(),
            };
            let (mut total, mut friction, mut centre) =
                (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
            for (k, c) in touching(system, index, 0..set.points.len(), &s, regime(&start)) {
                let n = ground.closest(&k.p).normal;
                out.points_in_contact += 1;
                out.normal_force += c.normal_force;
                out.max_point_force = out.max_point_force.max(c.normal_force);
                out.max_penetration = out.max_penetration.max(c.penetration);
                total += c.force;
                friction += c.force - c.normal_force * n;
                centre += c.normal_force * k.p;
                out.points.push(([k.p[0], k.p[1], k.p[2]], c.normal_force));
            }
            out.total_force = [total[0], total[1], total[2]];
            out.friction_force = friction.norm();
            if out.normal_force > 0.0 {
                let c = centre / out.normal_force;
                out.patch_centre = Some([c[0], c[1], c[2]]);
            }
            out
        })
        .chain(super::brush::summaries(system, q, v, loading))
        .collect()
}

/// The contacts with the ground.
#[derive(Debug)]
pub struct Contacts;

impl ForceTerm for Contacts {
    fn name(&self) -> &'static str {
        "contacts"
    }

    fn coupled_groups(&self, system: &MultibodySystem, _q: &[f64], _v: &[f64]) -> Vec<Vec<usize>> {
        groups(system)
            .map(|(_, c, _)| coordinates(system, c))
            .collect()
    }

    fn add_residual(
        &self,
        cx: &Context,
        s: &State,
        out: &mut [f64],
        _stiffness: Option<&mut [f64]>,
    ) {
        let system = cx.system;
        let start = static_start(system, s);
        for (set, c, points) in groups(system) {
            if !may_touch(system, set, c, points, s.q) {
                continue;
            }
            match c {
                // Sᵀ f, straight from the shape values.
                Carrier::Element(e) => {
                    let coords = &system.structural.elements[e].coordinates;
                    let shapes = &derived(system, set).shapes;
                    for &i in points {
                        let (p, v) = motion(system, set, i, s.q, s.v);
                        let Some(contact) = contact_at(system, set, i, (&p, &v), regime(&start))
                        else {
                            continue;
                        };
                        let (values, count) = &shapes[i];
                        for (k, sk) in values[..*count].iter().enumerate() {
                            for a in 0..3 {
                                cx.add_force(coords[3 * k + a], sk * contact.force[a], out);
                            }
                        }
                    }
                }
                Carrier::Body(_) => {
                    let coords = coordinates(system, c);
                    let selected = points.iter().copied();
                    for (k, contact) in touching(system, set, selected, s, regime(&start)) {
                        let f = nalgebra::DVector::from_column_slice(contact.force.as_slice());
                        for (&coord, x) in coords.iter().zip(k.jacobian.tr_mul(&f).iter()) {
                            cx.add_force(coord, *x, out);
                        }
                    }
                }
            }
        }
    }

    fn add_tangent(
        &self,
        cx: &Context,
        s: &State,
        blocks: &[Block],
        c_k: f64,
        c_d: f64,
        values: &mut [f64],
    ) {
        let system = cx.system;
        let start = static_start(system, s);
        for ((set, c, points), block) in groups(system).zip(blocks) {
            if !may_touch(system, set, c, points, s.q) {
                continue;
            }
            let n = block.coordinates.len();
            let (mut k_mat, mut d_mat) = (DMatrix::<f64>::zeros(n, n), DMatrix::<f64>::zeros(n, n));
            let selected = points.iter().copied();
            for (k, contact) in touching(system, set, selected, s, regime(&start)) {
                let dp = nalgebra::DMatrix::from_column_slice(3, 3, contact.d_position.as_slice());
                let dv = nalgebra::DMatrix::from_column_slice(3, 3, contact.d_velocity.as_slice());
                let jt = k.jacobian.transpose();
                k_mat -= &jt * &dp * &k.jacobian;
                d_mat -= &jt * &dv * &k.jacobian;
                if let Some((u, td)) = k.body {
                    // ∂ṗ/∂θ and Σ f_c ∂²p_c/∂θ².
                    let mut rate = DMatrix::zeros(3, 7);
                    for a in 0..4 {
                        let ea = Vector4::ith(a, 1.0);
                        let col = 2.0 * bilinear(&ea, &td) * u;
                        rate.view_mut((0, 3 + a), (3, 1)).copy_from(&col);
                        for b in 0..4 {
                            let second = 2.0 * bilinear(&ea, &Vector4::ith(b, 1.0)) * u;
                            k_mat[(3 + a, 3 + b)] -= contact.force.dot(&second);
                        }
                    }
                    k_mat -= &jt * &dv * rate;
                }
            }
            block.add_matrices(&k_mat, &d_mat, c_k, c_d, values);
        }
    }
}
