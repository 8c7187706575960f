//! Joint, spring, body-load and drive input (`[[joint]]`, `[[spring]]`, `[[body_load]]`,
//! `[[drive]]`):
//!
//! ```toml
//! [[drive]]
//! name = "front-left"
//! joint = "front_left_wheel"         # a revolute, cylindrical or motor joint, also a URDF one
//! torque = 2.5                       # τ₀ (N m) about the joint axis, on the child
//! time = { kind = "step", time = 0.5 }   # τ(t) = τ₀ f(t)
//! ```
//!
//! A `[[joint]]` named like a joint of the assembly's URDF replaces it (a motor in place of
//! a continuous wheel joint, say); its `position` and `axis` default to the URDF joint's.
//!
//! A revolute or prismatic joint may follow another one (URDF's `<mimic>`): its angle or
//! slide from the start is `multiplier` times the leader's,
//! `mimic = { joint = "rocker_L_joint", multiplier = -1.0 }` (multiplier 1 by default).
//!
//! A revolute or prismatic joint's `limits = { lower = -0.5, upper = 0.5 }` (rad or m, from
//! the assembled pose) are enforced by a one-sided spring–damper; `stiffness` and `damping`
//! are optional ([`JointLimitsInput`]). URDF `<limit>`s become these.

use super::{JointEnd, TimeFunctionInput};
use serde::{Deserialize, Serialize};

/// A motor's prescribed angle: a smooth spin-up to `rate` (rad/s) over `duration` (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorInput {
    pub rate: f64,
    #[serde(default)]
    pub duration: f64,
}

/// A follower joint's leader and ratio: Δq_follower = multiplier Δq_leader from the start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MimicInput {
    pub joint: String,
    #[serde(default = "one")]
    pub multiplier: f64,
}

fn one() -> f64 {
    1.0
}

/// A joint; its frame is given in the world at the initial configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointInput {
    pub name: String,
    /// fixed | spherical | revolute | cylindrical | prismatic | node-to-body | motor
    pub kind: String,
    pub parent: JointEnd,
    pub child: JointEnd,
    /// Joint location (m), world frame; defaults to the ANCF node's position.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    /// Joint axis (revolute, cylindrical, prismatic), world frame.
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// Node-to-body: also fix the node's gradients in the body frame.
    #[serde(default)]
    pub gradients: bool,
    /// Motor: the prescribed rotation about `axis`.
    #[serde(default)]
    pub motor: Option<MotorInput>,
    /// Follow another joint's coordinate (URDF `<mimic>`).
    #[serde(default)]
    pub mimic: Option<MimicInput>,
    /// Position limits of a revolute or prismatic joint, enforced by a stop.
    #[serde(default)]
    pub limits: Option<JointLimitsInput>,
}

/// A revolute or prismatic joint's position limits (URDF `<limit lower upper>`): its angle
/// (rad, within ±π) or slide (m) from the assembled pose stays in [lower, upper] through a
/// one-sided spring–damper. Its stiffness (N m/rad or N/m) and damping (N m s/rad or
/// N s/m) default to a 50 Hz, critically damped stop on the two bodies' reduced inertia
/// about (or mass along) the axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimitsInput {
    pub lower: f64,
    pub upper: f64,
    #[serde(default)]
    pub stiffness: Option<f64>,
    #[serde(default)]
    pub damping: Option<f64>,
}

/// A spring–damper: `linear` between two points, or `torsional` about a joint axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringInput {
    pub name: String,
    /// linear | torsional
    pub kind: String,
    pub parent: JointEnd,
    pub child: JointEnd,
    /// Linear: attachment points (world, initial; default the body centre or node).
    #[serde(default)]
    pub parent_point: Option<[f64; 3]>,
    #[serde(default)]
    pub child_point: Option<[f64; 3]>,
    /// Torsional: frame location and axis (world, initial).
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// N/m or N m/rad (0 for a damper alone or with `curve`).
    #[serde(default)]
    pub stiffness: f64,
    /// Linear: a tabulated tension [stretch ℓ − ℓ₀ (m), tension (N)] in place of k, x strictly
    /// increasing and f non-decreasing (a coil spring's curve, Chrono's "Spring Curve Data").
    #[serde(default)]
    pub curve: Option<Vec<[f64; 2]>>,
    /// N s/m or N m s/rad.
    #[serde(default)]
    pub damping: f64,
    /// Linear: free length (m), default the initial length. Torsional: free angle (rad).
    #[serde(default)]
    pub free_length: Option<f64>,
    #[serde(default)]
    pub free_angle: f64,
}

/// A bushing or bearing (thesis Table 20): a 6-DOF linear spring–damper between a frame on
/// the parent and one on the child, coincident at the start; forces along and moments
/// about the parent frame's axes. Without rotational stiffness it is a bearing that
/// carries forces only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BushingInput {
    pub name: String,
    pub parent: JointEnd,
    pub child: JointEnd,
    /// Frame origin (world, initial); default the child's FFR node or body centre.
    #[serde(default)]
    pub position: Option<[f64; 3]>,
    /// Frame axes as a rotation of the world axes (default the world axes).
    #[serde(default)]
    pub orientation: Option<super::AxisAngleInput>,
    /// Along x, y, z (N/m).
    pub stiffness: [f64; 3],
    /// Along x, y, z (N s/m).
    #[serde(default)]
    pub damping: [f64; 3],
    /// About x, y, z (N m/rad).
    #[serde(default)]
    pub rotational_stiffness: [f64; 3],
    /// About x, y, z (N m s/rad).
    #[serde(default)]
    pub rotational_damping: [f64; 3],
}

/// A force (world, at the centre of mass) and torque (world) on a body, with a time history.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyLoadInput {
    pub body: String,
    #[serde(default)]
    pub force: [f64; 3],
    #[serde(default)]
    pub torque: [f64; 3],
    #[serde(default)]
    pub time: Option<TimeFunctionInput>,
}

/// A time-profiled torque about a joint's axis, on its child relative to its parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveInput {
    pub name: String,
    /// The joint it acts through.
    pub joint: String,
    /// τ₀ (N m).
    pub torque: f64,
    #[serde(default)]
    pub time: Option<TimeFunctionInput>,
}

/// Radial damping of a tire against the rim its beads are tied to (thesis §5.4.2.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadialDampingInput {
    /// Name in reports (default: the tire's).
    #[serde(default)]
    pub name: Option<String>,
    /// The tire or plate mesh.
    pub tire: String,
    /// The reference node of the rim (default: the one the mesh is rigidly connected to).
    #[serde(default)]
    pub rim: Option<String>,
    /// c (N s/m³: force per unit reference area per unit normal relative velocity).
    pub damping: f64,
    /// Gauss points per in-plane direction (default 3).
    #[serde(default)]
    pub points: Option<usize>,
}
