//! Joints as nonlinear constraints Φ(q) = 0 with analytic Jacobians Φ_q and the
//! acceleration right-hand sides γ = −(Φ_q q̇)_q q̇ of eq. 55.
//!
//! Every joint relates two endpoints, each the ground, a rigid body (a point ū and axes X̄
//! fixed in it) or an ANCF node (its position r and gradients r_x, r_y, r_z). With
//! p = r + Aū and axis a = A ā on bodies:
//! - spherical: p_i − p_j = 0 (3);
//! - revolute about z: spherical + z_i·x_j = z_i·y_j = 0 (5);
//! - cylindrical along z: z_i·x_j = z_i·y_j = 0, d·x_i = d·y_i = 0, d = p_j − p_i (4);
//! - prismatic along z: cylindrical + x_i·y_j = 0 (5);
//! - fixed: spherical + z_i·x_j = z_i·y_j = x_i·y_j = 0 (6);
//! - node-to-body: r_node − p_body = 0, and with gradients r_α − A ā_α = 0 (3 or 12);
//! - mimic (URDF `<mimic>`): one row coupling two joints' coordinates from their start,
//!   Φ = Δ_f − m Δ_l with Δ = φ − φ₀ for a revolute joint (φ the angle of x_j about z_i,
//!   `forces::torsion_angle`, wrapped to (−π, π]) and Δ = d·z_i − s₀ for a
//!   prismatic one; its Jacobian and Hessian are those of the two coordinates and
//!   γ = −q̇ᵀ(∂²Φ/∂q²)q̇. A rotational follower's row is wrapped as a whole, so it holds for
//!   any number of leader turns when m is an integer, and within half a turn otherwise;
//! - motor: revolute + the prescribed angle φ(t) of x_j about z_i,
//!   cos φ (x_j·y_i) − sin φ (x_j·x_i) = 0 (6), a rheonomic row with
//!   Φ_t = −φ̇ (sin φ D₁ + cos φ D₂) (D₁ = x_j·y_i, D₂ = x_j·x_i) and
//!   γ = cos φ γ₁ − sin φ γ₂ + 2φ̇ (sin φ Ḋ₁ + cos φ Ḋ₂) + φ̈ (sin φ D₁ + cos φ D₂)
//!   + φ̇² (cos φ D₁ − sin φ D₂).
//!
//! On bodies A ū is a homogeneous quadratic B(θ, θ)ū, so its rate is 2B(θ, θ̇)ū and its
//! velocity-only acceleration (Φ_q q̇)_q q̇ is 2B(θ̇, θ̇)ū (= A(ω'×(ω'×ū)) for unit θ,
//! θ̇ ⊥ θ), from which γ of each row follows; ANCF node coordinates enter linearly (γ = 0).
//! At a mesh node of an FFR body the body-frame vector is affine in the modal coordinates,
//! w = w₀ + W q_f (point: ū₀ + Φ_t q_f; axis: ā + (Φ_r q_f) × ā = ā − [ā]×Φ_r q_f), so
//! A w has rate 2B(θ, θ̇)w + AWq̇_f and velocity-only acceleration
//! 2B(θ̇, θ̇)w + 4B(θ, θ̇)Wq̇_f, and ∂(Aw)/∂q_f = AW.

#[cfg(test)]
use super::rotation::g_bar;
use super::rotation::{bilinear, point_jacobian, rotation};
use nalgebra::{Matrix3, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// Where a joint attaches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Endpoint {
    /// The fixed world: a point and axes (columns x, y, z).
    Ground {
        point: Vector3<f64>,
        axes: Matrix3<f64>,
    },
    /// A rigid body (index), a point ū and axes X̄ in its frame; `first` is its first
    /// system coordinate ([r, θ]).
    Body {
        body: usize,
        first: usize,
        point: Vector3<f64>,
        axes: Matrix3<f64>,
    },
    /// An ANCF node with its first coordinate (r, r_x, r_y, r_z follow). With a `frame`
    /// (reference nodes, whose gradients stay orthonormal) the joint point is r + G ū and
    /// axis k is G ā_k, G = [r_x r_y r_z]: linear in the node's coordinates.
    Node {
        node: usize,
        first: usize,
        frame: Option<NodeFrame>,
    },
    /// A mesh node of an FFR body (`first`: the body's first coordinate, modal
    /// coordinates from first + 7): its deformed position and small-rotation frame.
    FlexibleNode {
        body: usize,
        node: usize,
        first: usize,
        attachment: Box<ModalAttachment>,
    },
}

impl Endpoint {
    /// The body (rigid or FFR) this endpoint is on, if any.
    pub fn body(&self) -> Option<usize> {
        match self {
            Endpoint::Body { body, .. } | Endpoint::FlexibleNode { body, .. } => Some(*body),
            Endpoint::Ground { .. } | Endpoint::Node { .. } => None,
        }
    }
}

/// A joint frame at an FFR mesh node: ū₀ and the node's modal translation Φ_t and rotation
/// Φ_r (3 × N, body frame), and the joint axes ā (columns, body frame) at q_f = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalAttachment {
    pub point: Vector3<f64>,
    #[serde(with = "crate::dense_serde::matrix")]
    pub translation: nalgebra::DMatrix<f64>,
    #[serde(with = "crate::dense_serde::matrix")]
    pub rotation: nalgebra::DMatrix<f64>,
    pub axes: Matrix3<f64>,
}

/// A joint frame carried by an ANCF reference node: point ū and axes ā (columns) as
/// coefficients of the node's gradient vectors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeFrame {
    pub point: Vector3<f64>,
    pub axes: Matrix3<f64>,
}

/// Joint kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    Fixed,
    Spherical,
    Revolute,
    Cylindrical,
    Prismatic,
    /// Spherical with the frames' twist about z held: x_i · y_j = 0 (a Hooke joint whose
    /// cross arms are x_i and y_j; it turns freely about both).
    Universal,
    /// ANCF node fixed in a body frame (position, optionally the three gradients).
    NodeToBody {
        gradients: bool,
    },
    /// Revolute about z_i driven to the angle of [`Joint::motor`].
    Motor,
    /// The follower's coordinate (endpoints i, j) tied to a leader's ([`Joint::coupling`]).
    Mimic,
}

/// The prescribed angle of a motor: a smooth spin-up to `rate` over `duration` (Kane, Ryan
/// & Banerjee 1987): φ̇ = Ω (t/T − sin(2πt/T)/(2π)) for t < T, then Ω; `duration` = 0
/// spins at Ω from the start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpinProfile {
    /// Ω (rad/s).
    pub rate: f64,
    /// T (s).
    pub duration: f64,
}

impl SpinProfile {
    /// (φ, φ̇, φ̈) at t.
    pub fn angle(&self, t: f64) -> (f64, f64, f64) {
        let (w, tt) = (self.rate, self.duration);
        if t >= tt {
            return (w * (t - 0.5 * tt), w, 0.0);
        }
        let a = 2.0 * std::f64::consts::PI / tt;
        (
            w * (t * t / (2.0 * tt) + ((a * t).cos() - 1.0) / (a * a * tt)),
            w * (t / tt - (a * t).sin() / (a * tt)),
            w / tt * (1.0 - (a * t).cos()),
        )
    }
}

impl JointKind {
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Fixed => "fixed",
            JointKind::Spherical => "spherical",
            JointKind::Revolute => "revolute",
            JointKind::Cylindrical => "cylindrical",
            JointKind::Prismatic => "prismatic",
            JointKind::Universal => "universal",
            JointKind::NodeToBody { .. } => "node-to-body",
            JointKind::Motor => "motor",
            JointKind::Mimic => "mimic",
        }
    }

    /// Number of constraint equations.
    pub fn equations(self) -> usize {
        match self {
            JointKind::Mimic => 1,
            JointKind::Spherical => 3,
            JointKind::Revolute | JointKind::Prismatic => 5,
            JointKind::Cylindrical | JointKind::Universal => 4,
            JointKind::Fixed | JointKind::Motor => 6,
            JointKind::NodeToBody { gradients } => {
                if gradients {
                    12
                } else {
                    3
                }
            }
        }
    }
}

/// A joint between two endpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub i: Endpoint,
    pub j: Endpoint,
    /// Node-to-body: the node's reference gradients in the body frame (columns r_x, r_y, r_z).
    pub node_gradients: Matrix3<f64>,
    /// Motor: the prescribed angle.
    #[serde(default)]
    pub motor: Option<SpinProfile>,
    /// Mimic: the leader joint and the ratio.
    #[serde(default)]
    pub coupling: Option<Box<Coupling>>,
}

/// A mimic joint's leader (its endpoints), the multiplier m and each joint's coordinate at
/// the start: Δ_f = m Δ_l.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coupling {
    pub leader: String,
    pub leader_i: Endpoint,
    pub leader_j: Endpoint,
    pub multiplier: f64,
    /// Revolute (angle) or prismatic (slide) coordinate, follower and leader.
    pub follower_rotational: bool,
    pub leader_rotational: bool,
    pub follower_start: f64,
    pub leader_start: f64,
}

/// A joint coordinate (the angle of x_j about z_i, or the slide d·z_i) with its sparse
/// gradient, its Hessian triplets and its velocity-only second derivative q̇ᵀHq̇.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCoordinate {
    pub value: f64,
    pub gradient: Vec<(usize, f64)>,
    pub hessian: Vec<(usize, usize, f64)>,
    pub curvature: f64,
}

/// The coordinate of the joint between `i` and `j` ([`JointCoordinate`]).
pub fn joint_coordinate(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
    rotational: bool,
) -> JointCoordinate {
    if rotational {
        let coordinates = super::forces::torsion_coordinates(i, j, q, v);
        let (phi, g, h) = super::forces::torsion_hessian(i, j, q, v, &coordinates);
        let n = coordinates.len();
        let mut hessian = Vec::with_capacity(n * n);
        let mut curvature = 0.0;
        for (a, &ca) in coordinates.iter().enumerate() {
            for (b, &cb) in coordinates.iter().enumerate() {
                let x = 0.5 * (h[a * n + b] + h[b * n + a]);
                hessian.push((ca, cb, x));
                curvature += x * v[ca] * v[cb];
            }
        }
        return JointCoordinate {
            value: phi,
            gradient: coordinates.iter().copied().zip(g).collect(),
            hessian,
            curvature,
        };
    }
    let with_hessian = |e: &Endpoint, kin: Kin, axis: bool| Kin {
        hess: if axis {
            endpoint_axis_hessian(e, q, 2)
        } else {
            endpoint_point_hessian(e, q)
        },
        ..kin
    };
    let pi = with_hessian(i, endpoint_point(i, q, v), false);
    let pj = with_hessian(j, endpoint_point(j, q, v), false);
    let zi = with_hessian(i, endpoint_axis(i, q, v, 2), true);
    let row = dot_row(&relative(&pi, &pj), &zi, true);
    JointCoordinate {
        value: row.value,
        gradient: row.jacobian,
        hessian: row.hessian,
        curvature: -row.gamma,
    }
}

/// Wraps an angle to (−π, π].
fn wrap(angle: f64) -> f64 {
    use std::f64::consts::PI;
    let w = angle - 2.0 * PI * (angle / (2.0 * PI)).round();
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// The mimic row Φ = Δ_f − m Δ_l (module doc).
fn mimic_row(
    i: &Endpoint,
    j: &Endpoint,
    c: &Coupling,
    q: &[f64],
    v: &[f64],
    hessians: bool,
) -> Row {
    let f = joint_coordinate(i, j, q, v, c.follower_rotational);
    let l = joint_coordinate(&c.leader_i, &c.leader_j, q, v, c.leader_rotational);
    let delta = |x: f64, start: f64, rotational: bool| {
        if rotational {
            wrap(x - start)
        } else {
            x - start
        }
    };
    let m = c.multiplier;
    let value = delta(f.value, c.follower_start, c.follower_rotational)
        - m * delta(l.value, c.leader_start, c.leader_rotational);
    let value = if c.follower_rotational {
        wrap(value)
    } else {
        value
    };
    let mut jacobian = f.gradient;
    for (k, x) in l.gradient {
        match jacobian.iter_mut().find(|(c, _)| *c == k) {
            Some((_, y)) => *y -= m * x,
            None => jacobian.push((k, -m * x)),
        }
    }
    let hessian = if hessians {
        f.hessian
            .into_iter()
            .chain(l.hessian.into_iter().map(|(a, b, x)| (a, b, -m * x)))
            .collect()
    } else {
        Vec::new()
    };
    Row {
        value,
        jacobian,
        gamma: -(f.curvature - m * l.curvature),
        time_rate: 0.0,
        hessian,
    }
}

/// One constraint row: value, sparse Jacobian (coordinate, value) and γ.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Row {
    pub value: f64,
    pub jacobian: Vec<(usize, f64)>,
    pub gamma: f64,
    /// ∂Φ/∂t of rheonomic rows (motors), so Φ_q q̇ + Φ_t = 0.
    pub time_rate: f64,
    /// ∂²Φ/∂q_a∂q_b as (a, b, value) triplets (repeats add up); filled only by
    /// [`Joint::rows_with_hessians`].
    pub hessian: Vec<(usize, usize, f64)>,
}

/// A vector quantity of an endpoint with its derivatives: value, time derivative,
/// velocity-only second derivative, and ∂/∂q as (coordinate, column) pairs.
pub(crate) struct Kin {
    pub(crate) value: Vector3<f64>,
    pub(crate) rate: Vector3<f64>,
    accel: Vector3<f64>,
    pub(crate) jac: Vec<(usize, Vector3<f64>)>,
    /// ∂²/∂q_a∂q_b as (a, b, vector) triplets, when asked for.
    hess: Vec<(usize, usize, Vector3<f64>)>,
}

fn theta(q: &[f64], first: usize) -> (Vector4<f64>, Vector3<f64>) {
    (
        Vector4::from_column_slice(&q[first + 3..first + 7]),
        Vector3::from_column_slice(&q[first..first + 3]),
    )
}

/// A body-fixed vector ā (`point` adds the body position).
fn body_vector(q: &[f64], v: &[f64], first: usize, bar: &Vector3<f64>, point: bool) -> Kin {
    modal_vector(q, v, first, bar, None, point)
}

/// A body-frame vector w = w₀ + W q_f (W 3 × N, modal coordinates from first + 7) mapped by A
/// (`point` adds the body position).
fn modal_vector(
    q: &[f64],
    v: &[f64],
    first: usize,
    w0: &Vector3<f64>,
    modal: Option<&nalgebra::DMatrix<f64>>,
    point: bool,
) -> Kin {
    let (t, r) = theta(q, first);
    let td = Vector4::from_column_slice(&v[first + 3..first + 7]);
    let (mut bar, mut wd) = (*w0, Vector3::zeros());
    if let Some(w) = modal {
        for j in 0..w.ncols() {
            let col = Vector3::new(w[(0, j)], w[(1, j)], w[(2, j)]);
            bar += col * q[first + 7 + j];
            wd += col * v[first + 7 + j];
        }
    }
    let bar = &bar;
    let jt = point_jacobian(&t, bar);
    let mut jac = Vec::with_capacity(7);
    let a = rotation(&t);
    let b_td = bilinear(&t, &td);
    let mut value = a * bar;
    let mut rate = 2.0 * b_td * bar + a * wd;
    let accel = 2.0 * bilinear(&td, &td) * bar + 4.0 * b_td * wd;
    if let Some(w) = modal {
        for j in 0..w.ncols() {
            let col = a * Vector3::new(w[(0, j)], w[(1, j)], w[(2, j)]);
            jac.push((first + 7 + j, col));
        }
    }
    if point {
        value += r;
        rate += Vector3::from_column_slice(&v[first..first + 3]);
        for c in 0..3 {
            jac.push((first + c, Vector3::ith(c, 1.0)));
        }
    }
    for c in 0..4 {
        jac.push((first + 3 + c, jt.column(c).into()));
    }
    Kin {
        value,
        rate,
        accel,
        jac,
        hess: Vec::new(),
    }
}

/// −[ā]× Φ_r: the body-frame change of axis ā per modal coordinate.
fn axis_modes(
    axis: &Vector3<f64>,
    rotation_modes: &nalgebra::DMatrix<f64>,
) -> nalgebra::DMatrix<f64> {
    let s = super::rotation::skew(axis);
    let sk = nalgebra::DMatrix::from_fn(3, 3, |i, j| -s[(i, j)]);
    sk * rotation_modes
}

/// Position (`vector` = 0) or gradient `vector` of an endpoint; axes use `axis`.
pub(crate) fn endpoint_point(e: &Endpoint, q: &[f64], v: &[f64]) -> Kin {
    match e {
        Endpoint::Ground { point, .. } => Kin {
            value: *point,
            rate: Vector3::zeros(),
            accel: Vector3::zeros(),
            jac: vec![],
            hess: Vec::new(),
        },
        Endpoint::Body { first, point, .. } => body_vector(q, v, *first, point, true),
        Endpoint::Node {
            first, frame: None, ..
        } => node_vector(q, v, *first),
        Endpoint::Node {
            first,
            frame: Some(f),
            ..
        } => {
            let mut k = node_vector(q, v, *first);
            add_gradient_combination(&mut k, q, v, *first, &f.point);
            k
        }
        Endpoint::FlexibleNode {
            first, attachment, ..
        } => modal_vector(
            q,
            v,
            *first,
            &attachment.point,
            Some(&attachment.translation),
            true,
        ),
    }
}

/// Second derivatives ∂²p/∂q_a∂q_b (system coordinates, every ordered pair) of an endpoint
/// point p: with A(θ) = B(θ, θ) quadratic, p = r + A(θ)(w₀ + W q_f) gives
/// ∂²p/∂θ_a∂θ_b = 2B(e_a, e_b)ū (ū = w₀ + W q_f) and ∂²p/∂θ_a∂q_fj = 2B(θ, e_a)W_j; ground
/// and ANCF-node points are linear in q (none).
pub(crate) fn endpoint_point_hessian(e: &Endpoint, q: &[f64]) -> Vec<(usize, usize, Vector3<f64>)> {
    match e {
        Endpoint::Ground { .. } | Endpoint::Node { .. } => Vec::new(),
        Endpoint::Body { first, point, .. } => body_vector_hessian(q, *first, point, None),
        Endpoint::FlexibleNode {
            first, attachment, ..
        } => body_vector_hessian(q, *first, &attachment.point, Some(&attachment.translation)),
    }
}

/// Second derivatives of axis `k` of an endpoint frame, as [`endpoint_point_hessian`]: a body
/// axis is A ā, an FFR-node axis A(ā + W q_f) with W its small-rotation modes; ground and
/// reference-node axes are linear in q (none).
pub(crate) fn endpoint_axis_hessian(
    e: &Endpoint,
    q: &[f64],
    k: usize,
) -> Vec<(usize, usize, Vector3<f64>)> {
    match e {
        Endpoint::Ground { .. } | Endpoint::Node { .. } => Vec::new(),
        Endpoint::Body { first, axes, .. } => {
            body_vector_hessian(q, *first, &axes.column(k).into(), None)
        }
        Endpoint::FlexibleNode {
            first, attachment, ..
        } => {
            let axis: Vector3<f64> = attachment.axes.column(k).into();
            let w = axis_modes(&axis, &attachment.rotation);
            body_vector_hessian(q, *first, &axis, Some(&w))
        }
    }
}

/// Second derivatives of A(θ)(w₀ + W q_f) over a body's [θ, q_f] (θ from `first` + 3).
fn body_vector_hessian(
    q: &[f64],
    first: usize,
    w0: &Vector3<f64>,
    modal: Option<&nalgebra::DMatrix<f64>>,
) -> Vec<(usize, usize, Vector3<f64>)> {
    let w0 = *w0;
    let t = Vector4::from_column_slice(&q[first + 3..first + 7]);
    let mut bar = w0;
    if let Some(w) = modal {
        for j in 0..w.ncols() {
            bar += Vector3::new(w[(0, j)], w[(1, j)], w[(2, j)]) * q[first + 7 + j];
        }
    }
    let mut out = Vec::new();
    for a in 0..4 {
        for b in 0..4 {
            let second = 2.0 * bilinear(&Vector4::ith(a, 1.0), &Vector4::ith(b, 1.0)) * bar;
            out.push((first + 3 + a, first + 3 + b, second));
        }
        if let Some(w) = modal {
            let along = 2.0 * bilinear(&t, &Vector4::ith(a, 1.0));
            for j in 0..w.ncols() {
                let second = along * Vector3::new(w[(0, j)], w[(1, j)], w[(2, j)]);
                out.push((first + 3 + a, first + 7 + j, second));
                out.push((first + 7 + j, first + 3 + a, second));
            }
        }
    }
    out
}

/// Adds Σ_j c_j r_j (the node's gradients r_x, r_y, r_z) to `k`.
fn add_gradient_combination(k: &mut Kin, q: &[f64], v: &[f64], first: usize, c: &Vector3<f64>) {
    for j in 0..3 {
        let at = first + 3 * (j + 1);
        k.value += c[j] * Vector3::from_column_slice(&q[at..at + 3]);
        k.rate += c[j] * Vector3::from_column_slice(&v[at..at + 3]);
        if c[j] != 0.0 {
            for comp in 0..3 {
                k.jac.push((at + comp, Vector3::ith(comp, c[j])));
            }
        }
    }
}

fn node_vector(q: &[f64], v: &[f64], first: usize) -> Kin {
    Kin {
        value: Vector3::from_column_slice(&q[first..first + 3]),
        rate: Vector3::from_column_slice(&v[first..first + 3]),
        accel: Vector3::zeros(),
        jac: (0..3).map(|c| (first + c, Vector3::ith(c, 1.0))).collect(),
        hess: Vec::new(),
    }
}

pub(crate) fn endpoint_axis(e: &Endpoint, q: &[f64], v: &[f64], k: usize) -> Kin {
    match e {
        Endpoint::Ground { axes, .. } => Kin {
            value: axes.column(k).into(),
            rate: Vector3::zeros(),
            accel: Vector3::zeros(),
            jac: vec![],
            hess: Vec::new(),
        },
        Endpoint::Body { first, axes, .. } => {
            body_vector(q, v, *first, &axes.column(k).into(), false)
        }
        Endpoint::Node {
            first,
            frame: Some(f),
            ..
        } => {
            let mut kin = Kin {
                value: Vector3::zeros(),
                rate: Vector3::zeros(),
                accel: Vector3::zeros(),
                jac: Vec::new(),
                hess: Vec::new(),
            };
            add_gradient_combination(&mut kin, q, v, *first, &f.axes.column(k).into());
            kin
        }
        Endpoint::FlexibleNode {
            first, attachment, ..
        } => {
            let axis: Vector3<f64> = attachment.axes.column(k).into();
            let w = axis_modes(&axis, &attachment.rotation);
            modal_vector(q, v, *first, &axis, Some(&w), false)
        }
        Endpoint::Node { frame: None, .. } => {
            unreachable!("axes of plain ANCF nodes are rejected when the joint is built")
        }
    }
}

fn merge(out: &mut Vec<(usize, f64)>, jac: &[(usize, Vector3<f64>)], w: &Vector3<f64>, sign: f64) {
    for (c, col) in jac {
        let v = sign * w.dot(col);
        match out.iter_mut().find(|(k, _)| k == c) {
            Some((_, x)) => *x += v,
            None => out.push((*c, v)),
        }
    }
}

/// Rows of a − b componentwise.
fn difference_rows(a: &Kin, b: &Kin) -> Vec<Row> {
    (0..3)
        .map(|c| {
            let e = Vector3::ith(c, 1.0);
            let mut jacobian = Vec::new();
            merge(&mut jacobian, &a.jac, &e, 1.0);
            merge(&mut jacobian, &b.jac, &e, -1.0);
            let hessian = a
                .hess
                .iter()
                .map(|&(i, j, h)| (i, j, h[c]))
                .chain(b.hess.iter().map(|&(i, j, h)| (i, j, -h[c])))
                .collect();
            Row {
                value: a.value[c] - b.value[c],
                jacobian,
                gamma: -(a.accel[c] - b.accel[c]),
                time_rate: 0.0,
                hessian,
            }
        })
        .collect()
}

/// Row of a·b; when both carry second derivatives (`hessians`), its Hessian
/// ∂²a·b + a·∂²b + ∂aᵀ∂b + ∂bᵀ∂a.
fn dot_row(a: &Kin, b: &Kin, hessians: bool) -> Row {
    let mut jacobian = Vec::new();
    merge(&mut jacobian, &a.jac, &b.value, 1.0);
    merge(&mut jacobian, &b.jac, &a.value, 1.0);
    let mut hessian = Vec::new();
    if hessians {
        hessian.extend(a.hess.iter().map(|&(i, j, h)| (i, j, h.dot(&b.value))));
        hessian.extend(b.hess.iter().map(|&(i, j, h)| (i, j, h.dot(&a.value))));
        for (ca, ja) in &a.jac {
            for (cb, jb) in &b.jac {
                let x = ja.dot(jb);
                hessian.push((*ca, *cb, x));
                hessian.push((*cb, *ca, x));
            }
        }
    }
    Row {
        value: a.value.dot(&b.value),
        jacobian,
        gamma: -(a.accel.dot(&b.value) + a.value.dot(&b.accel) + 2.0 * a.rate.dot(&b.rate)),
        time_rate: 0.0,
        hessian,
    }
}

/// The motor's angle row from D₁ = x_j·y_i and D₂ = x_j·x_i (module doc).
fn motor_row(d1: (Row, f64), d2: (Row, f64), (phi, rate, accel): (f64, f64, f64)) -> Row {
    let (c, s) = (phi.cos(), phi.sin());
    let ((r1, dot1), (r2, dot2)) = (d1, d2);
    let mut jacobian: Vec<(usize, f64)> = r1.jacobian.iter().map(|&(k, x)| (k, c * x)).collect();
    for &(k, x) in &r2.jacobian {
        match jacobian.iter_mut().find(|(j, _)| *j == k) {
            Some((_, y)) => *y -= s * x,
            None => jacobian.push((k, -s * x)),
        }
    }
    let (v1, v2) = (r1.value, r2.value);
    let hessian = r1
        .hessian
        .iter()
        .map(|&(i, j, h)| (i, j, c * h))
        .chain(r2.hessian.iter().map(|&(i, j, h)| (i, j, -s * h)))
        .collect();
    Row {
        value: c * v1 - s * v2,
        jacobian,
        gamma: c * r1.gamma - s * r2.gamma
            + 2.0 * rate * (s * dot1 + c * dot2)
            + accel * (s * v1 + c * v2)
            + rate * rate * (c * v1 - s * v2),
        time_rate: -rate * (s * v1 + c * v2),
        hessian,
    }
}

/// d = p_j − p_i as a kinematic quantity.
fn relative(pi: &Kin, pj: &Kin) -> Kin {
    let mut jac: Vec<(usize, Vector3<f64>)> = pj.jac.clone();
    for (c, col) in &pi.jac {
        jac.push((*c, -col));
    }
    let mut hess = pj.hess.clone();
    hess.extend(pi.hess.iter().map(|&(a, b, h)| (a, b, -h)));
    Kin {
        value: pj.value - pi.value,
        rate: pj.rate - pi.rate,
        accel: pj.accel - pi.accel,
        jac,
        hess,
    }
}

impl Joint {
    /// Constraint rows at coordinates q, velocities v (system vectors) and time t.
    pub fn rows(&self, q: &[f64], v: &[f64], t: f64) -> Vec<Row> {
        self.rows_at(q, v, t, false)
    }

    /// [`Joint::rows`] with each row's Hessian ∂²Φ/∂q² ([`Row::hessian`]): the points and
    /// axes carry their second derivatives ([`endpoint_point_hessian`],
    /// [`endpoint_axis_hessian`]) and every row is a difference, a dot product or the
    /// motor's fixed combination of two dot products of them.
    pub fn rows_with_hessians(&self, q: &[f64], v: &[f64], t: f64) -> Vec<Row> {
        self.rows_at(q, v, t, true)
    }

    fn rows_at(&self, q: &[f64], v: &[f64], t: f64, hessians: bool) -> Vec<Row> {
        let dot_row = |a: &Kin, b: &Kin| dot_row(a, b, hessians);
        let axis = |e: &Endpoint, k: usize| {
            let mut kin = endpoint_axis(e, q, v, k);
            if hessians {
                kin.hess = endpoint_axis_hessian(e, q, k);
            }
            kin
        };
        let point = |e: &Endpoint| {
            let mut kin = endpoint_point(e, q, v);
            if hessians {
                kin.hess = endpoint_point_hessian(e, q);
            }
            kin
        };
        if self.kind == JointKind::Mimic {
            let c = self
                .coupling
                .as_deref()
                .expect("mimic joints are built with their coupling");
            return vec![mimic_row(&self.i, &self.j, c, q, v, hessians)];
        }
        let (pi, pj) = (point(&self.i), point(&self.j));
        let mut rows = Vec::new();
        match self.kind {
            JointKind::Mimic => unreachable!("handled above"),
            JointKind::Spherical => rows.extend(difference_rows(&pi, &pj)),
            JointKind::Universal => {
                rows.extend(difference_rows(&pi, &pj));
                rows.push(dot_row(&axis(&self.i, 0), &axis(&self.j, 1)));
            }
            JointKind::Revolute | JointKind::Motor => {
                rows.extend(difference_rows(&pi, &pj));
                rows.push(dot_row(&axis(&self.i, 2), &axis(&self.j, 0)));
                rows.push(dot_row(&axis(&self.i, 2), &axis(&self.j, 1)));
                if self.kind == JointKind::Motor {
                    let m = self.motor.unwrap_or(SpinProfile {
                        rate: 0.0,
                        duration: 0.0,
                    });
                    let xj = axis(&self.j, 0);
                    let pair = |b: &Kin| {
                        let rate = xj.rate.dot(&b.value) + xj.value.dot(&b.rate);
                        (dot_row(&xj, b), rate)
                    };
                    rows.push(motor_row(
                        pair(&axis(&self.i, 1)),
                        pair(&axis(&self.i, 0)),
                        m.angle(t),
                    ));
                }
            }
            JointKind::Fixed => {
                rows.extend(difference_rows(&pi, &pj));
                rows.push(dot_row(&axis(&self.i, 2), &axis(&self.j, 0)));
                rows.push(dot_row(&axis(&self.i, 2), &axis(&self.j, 1)));
                rows.push(dot_row(&axis(&self.i, 0), &axis(&self.j, 1)));
            }
            JointKind::Cylindrical | JointKind::Prismatic => {
                let d = relative(&pi, &pj);
                rows.push(dot_row(&axis(&self.i, 2), &axis(&self.j, 0)));
                rows.push(dot_row(&axis(&self.i, 2), &axis(&self.j, 1)));
                rows.push(dot_row(&d, &axis(&self.i, 0)));
                rows.push(dot_row(&d, &axis(&self.i, 1)));
                if self.kind == JointKind::Prismatic {
                    rows.push(dot_row(&axis(&self.i, 0), &axis(&self.j, 1)));
                }
            }
            JointKind::NodeToBody { gradients } => {
                // i is the node, j the body.
                rows.extend(difference_rows(&pi, &pj));
                if gradients {
                    let (Endpoint::Node { first: nf, .. }, Endpoint::Body { first: bf, .. }) =
                        (&self.i, &self.j)
                    else {
                        unreachable!("node-to-body joints connect a node (i) to a body (j)")
                    };
                    for k in 0..3 {
                        let g = node_vector(q, v, nf + 3 * (k + 1));
                        let column: Vector3<f64> = self.node_gradients.column(k).into();
                        let mut b = body_vector(q, v, *bf, &column, false);
                        if hessians {
                            b.hess = body_vector_hessian(q, *bf, &column, None);
                        }
                        rows.extend(difference_rows(&g, &b));
                    }
                }
            }
        }
        rows
    }
}

/// Test states shared by the joint and force-element tests.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::*;

    /// Two bodies in a tumbling state, [r, θ] each (the second followed by `modal` coordinates
    /// with rates `modal_rates`), and their velocities (θ̇ = ½Ḡᵀω').
    pub(crate) fn two_body_state(modal: &[f64], modal_rates: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let t1 = Vector4::new(0.8, 0.1, -0.3, 0.5).normalize();
        let t2 = Vector4::new(0.4, -0.6, 0.2, 0.7).normalize();
        let (w1, w2) = (Vector3::new(0.3, -0.7, 1.1), Vector3::new(-0.4, 0.9, 0.2));
        let mut q = vec![0.1, 0.2, -0.3];
        q.extend(t1.iter());
        q.extend([0.5, -0.1, 0.2]);
        q.extend(t2.iter());
        q.extend(modal);
        let mut v = vec![0.2, 0.1, -0.5];
        v.extend((0.5 * g_bar(&t1).transpose() * w1).iter());
        v.extend([-0.3, 0.4, 0.1]);
        v.extend((0.5 * g_bar(&t2).transpose() * w2).iter());
        v.extend(modal_rates);
        (q, v)
    }

    /// Endpoints on a rigid body (body 0, first 0) and on node 0 of an FFR body (body 1,
    /// first 7) with `modes` smooth made-up translation and rotation mode rows.
    pub(crate) fn body_and_flexible_ends(modes: usize) -> (Endpoint, Endpoint) {
        let shapes = |seed: f64| {
            nalgebra::DMatrix::from_fn(3, modes, |i, j| ((i * 3 + j) as f64 * seed).sin() * 0.3)
        };
        let axes = nalgebra::Rotation3::from_euler_angles(0.2, -0.4, 0.9).into_inner();
        let body = Endpoint::Body {
            body: 0,
            first: 0,
            point: Vector3::new(0.2, -0.1, 0.3),
            axes,
        };
        let flexible = Endpoint::FlexibleNode {
            body: 1,
            node: 0,
            first: 7,
            attachment: Box::new(ModalAttachment {
                point: Vector3::new(-0.3, 0.2, 0.1),
                translation: shapes(0.7),
                rotation: shapes(1.3),
                axes: axes.transpose(),
            }),
        };
        (body, flexible)
    }
}

#[cfg(test)]
#[path = "joints_tests.rs"]
mod tests;
