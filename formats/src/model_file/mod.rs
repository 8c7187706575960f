//! The TOML model file for structural (beam) models: materials, beam meshes, clamps,
//! loads, probes and static-solver settings. SI units throughout; unknown keys are errors.
//!
//! ```toml
//! name = "slender-cantilever"
//! [[material]]
//! name = "steel"
//! youngs_modulus = 2.0e11   # Pa
//! poisson_ratio = 0.3       # –
//! density = 7850.0          # kg/m³
//! [[beam]]
//! name = "beam"
//! element = "beam2d-omar-shabana"   # | beam2d-hoel | beam3d-yakoub-shabana
//! formulation = "SSM"               # GCM ECM SSM ECM-L SSM-L EAS-1 EAS-2
//! plane = "stress"                  # | strain (planar elements)
//! material = "steel"
//! elements = 10
//! height = 0.01                     # m, along r_y
//! width = 0.01                      # m, along r_z / out of plane
//! line = { start = [0.0, 0.0], end = [1.0, 0.0] }
//! [[clamp]]
//! beam = "beam"
//! node = "first"                    # | "last" | node index
//! coordinates = ["r", "r_x", "r_y"] # | ["all"] | "r_y[1]" for one component
//! [[load]]
//! beam = "beam"
//! node = "last"
//! coordinate = "r"
//! force = [0.0, -10.0]              # N (generalized force on that nodal vector)
//! [[probe]]
//! name = "tip"
//! beam = "beam"
//! node = "last"
//! ```
//!
//! An FFR body (a beam frame reduced to its modes) with a motor driving one of its nodes:
//!
//! ```toml
//! [[ffr_body]]
//! name = "arm"
//! material = "steel"              # or tables = "frame-dir" (nodes/elements/sections CSV)
//! modes = 4
//! damping = [0.0, 0.0, 0.0, 0.0]  # default: 1 % for five modes, 5 % after
//! [[ffr_body.member]]
//! name = "arm"
//! points = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]
//! section = { kind = "rectangle", width = 0.02, height = 0.02 }  # | { kind = "tube", outer_diameter, wall }
//! elements = 8
//! [[ffr_body.reference]]          # or reference_frame = "mean-axis"
//! node = 0
//! components = ["all"]            # x y z rx ry rz: exactly six independent conditions
//! [[ffr_body.probe]]
//! name = "tip"
//! node = 8
//! [[joint]]
//! name = "drive"
//! kind = "motor"
//! parent = "ground"
//! child = { body = "arm", node = 0 }
//! axis = [0.0, 0.0, 1.0]
//! motor = { rate = 2.0, duration = 2.0 }   # rad/s, s (smooth spin-up)
//! ```

use crate::diagnostic::{InputError, KeyPath, Source};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod contact;
mod extends;
mod ffr;
mod joints;
mod tires;
mod vehicle;
pub use contact::*;
pub use extends::Origins;
pub use ffr::*;
pub use joints::*;
pub use tires::*;
pub use vehicle::*;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Another assembly in the same folder this one changes (see [`extends`]).
    #[serde(default)]
    pub extends: Option<String>,
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Uniform gravitational acceleration (m/s²), one component per dimension.
    #[serde(default)]
    pub gravity: Option<Vec<f64>>,
    #[serde(default, rename = "material")]
    pub materials: Vec<MaterialInput>,
    #[serde(default, rename = "orthotropic")]
    pub orthotropics: Vec<OrthotropicInput>,
    #[serde(default, rename = "laminate")]
    pub laminates: Vec<LaminateInput>,
    #[serde(default, rename = "mooney_rivlin")]
    pub mooney_rivlins: Vec<MooneyRivlinInput>,
    #[serde(default, rename = "beam")]
    pub beams: Vec<BeamInput>,
    #[serde(default, rename = "plate")]
    pub plates: Vec<PlateInput>,
    #[serde(default, rename = "clamp")]
    pub clamps: Vec<ClampInput>,
    #[serde(default, rename = "load")]
    pub loads: Vec<LoadInput>,
    #[serde(default, rename = "probe")]
    pub probes: Vec<ProbeInput>,
    #[serde(default, rename = "body")]
    pub bodies: Vec<BodyInput>,
    /// Flexible bodies in the floating frame of reference (§5.1.1): beam frames reduced to
    /// their modes under reference conditions.
    #[serde(default, rename = "ffr_body")]
    pub ffr_bodies: Vec<FfrBodyInput>,
    #[serde(default, rename = "joint")]
    pub joints: Vec<JointInput>,
    #[serde(default, rename = "spring")]
    pub springs: Vec<SpringInput>,
    #[serde(default, rename = "bushing")]
    pub bushings: Vec<BushingInput>,
    /// Suspensions from Chrono Vehicle data, generated on both sides.
    #[serde(default, rename = "suspension")]
    pub suspensions: Vec<SuspensionInput>,
    #[serde(default, rename = "body_load")]
    pub body_loads: Vec<BodyLoadInput>,
    #[serde(default, rename = "drive")]
    pub drives: Vec<DriveInput>,
    #[serde(default, rename = "radial_damping")]
    pub radial_dampings: Vec<RadialDampingInput>,
    #[serde(default, rename = "reference_node")]
    pub reference_nodes: Vec<ReferenceNodeInput>,
    #[serde(default, rename = "connection")]
    pub connections: Vec<ConnectionInput>,
    #[serde(default, rename = "ground")]
    pub grounds: Vec<GroundInput>,
    #[serde(default, rename = "contact")]
    pub contacts: Vec<ContactInput>,
    #[serde(default, rename = "brush_tire")]
    pub brush_tires: Vec<BrushTireInput>,
    /// A URDF whose links and joints join this assembly (path relative to this file); links
    /// named by a tire's `wheel` become ANCF reference nodes carrying the tire.
    #[serde(default)]
    pub urdf: Option<String>,
    /// Pneumatic tires meshed from a revolved profile (§2.1).
    #[serde(default, rename = "tire")]
    pub tires: Vec<TireInput>,
    /// Airless tires: tread ring, hub ring and spokes (§5.4.2.2).
    #[serde(default, rename = "airless_tire")]
    pub airless_tires: Vec<AirlessTireInput>,
    /// Follower pressures on plate meshes (§2.2.1).
    #[serde(default, rename = "pressure")]
    pub pressures: Vec<PressureInput>,
    /// Automatic connectivity of meshes that meet (structural discontinuities, §5.2.2).
    #[serde(default)]
    pub connectivity: ConnectivityInput,
    /// A rigid motion given to every ANCF coordinate at t = 0.
    #[serde(default)]
    pub initial_motion: Option<InitialMotionInput>,
    #[serde(default, rename = "static")]
    pub statics: StaticInput,
    #[serde(default)]
    pub dynamics: Option<DynamicsInput>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialInput {
    pub name: String,
    /// E (Pa).
    pub youngs_modulus: f64,
    /// ν (–), in (−1, 0.5); or give `shear_modulus` instead.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// G (Pa); ν = E/(2G) − 1.
    #[serde(default)]
    pub shear_modulus: Option<f64>,
    /// ρ (kg/m³).
    #[serde(default)]
    pub density: f64,
}

/// Orthotropic constants in the material axes (1 along the fibres, 3 the layer normal).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrthotropicInput {
    pub name: String,
    /// [E1, E2, E3] (Pa).
    pub youngs_moduli: [f64; 3],
    /// [ν12, ν13, ν23] (–).
    pub poisson_ratios: [f64; 3],
    /// [G23, G13, G12] (Pa).
    pub shear_moduli: [f64; 3],
    #[serde(default)]
    pub density: f64,
}

/// A laminate: layers from the bottom (z = −t/2) up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaminateInput {
    pub name: String,
    pub layers: Vec<LayerInput>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerInput {
    /// An `[[orthotropic]]` or isotropic `[[material]]` name.
    pub material: String,
    /// Layer thickness (m).
    pub thickness: f64,
    /// Fibre angle from the element x direction about the normal (degrees).
    #[serde(default)]
    pub angle_deg: f64,
}

/// Nearly incompressible Mooney–Rivlin rubber (§3.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MooneyRivlinInput {
    pub name: String,
    /// μ10 (Pa).
    pub mu10: f64,
    /// μ01 (Pa).
    pub mu01: f64,
    /// Bulk penalty k (Pa).
    pub k: f64,
    #[serde(default)]
    pub density: f64,
}

/// A plate/shell mesh of `plate-3443` elements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateInput {
    pub name: String,
    pub formulation: String,
    /// Exactly one of: an isotropic `[[material]]`, a `[[laminate]]`, a `[[mooney_rivlin]]`.
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub laminate: Option<String>,
    #[serde(default)]
    pub mooney_rivlin: Option<String>,
    /// Thickness (m).
    pub thickness: f64,
    /// Elements along u and v.
    pub mesh: [i64; 2],
    #[serde(default)]
    pub shear_correction: Option<f64>,
    #[serde(default)]
    pub quadrature: Option<PlateQuadratureInput>,
    #[serde(default)]
    pub rectangle: Option<RectangleInput>,
    #[serde(default)]
    pub cylinder: Option<CylinderInput>,
    #[serde(default)]
    pub torus: Option<TorusInput>,
    /// A NURBS surface JSON file (path relative to this file), meshed uniformly in its
    /// parameters; u along the element x, v along y.
    #[serde(default)]
    pub nurbs: Option<String>,
    /// Grooves (trim) or ribs (overlap) along the element x (ch. 3); `center` is the
    /// distance across the mesh from its `v0` edge (m), `side` `outer` (z = +t/2, default)
    /// or `inner` (z = −t/2).
    #[serde(default, rename = "groove")]
    pub grooves: Vec<GrooveInput>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateQuadratureInput {
    /// Gauss points along x and y.
    pub in_plane: [i64; 2],
    /// Points through each layer.
    pub thickness: i64,
    /// Points through the thickness for the Mooney–Rivlin volumetric term.
    #[serde(default = "one_point")]
    pub reduced_thickness: i64,
    /// Gauss points along x and y for the Mooney–Rivlin volumetric term (default: those of
    /// `in_plane`; on a grooved element only x applies).
    #[serde(default)]
    pub reduced_in_plane: Option<[i64; 2]>,
}

fn one_point() -> i64 {
    1
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleInput {
    #[serde(default)]
    pub origin: [f64; 3],
    /// Extent along `length_direction` (m).
    pub length: f64,
    /// Extent along `width_direction` (m).
    pub width: f64,
    /// Direction of the length (x) edges; default +X.
    #[serde(default = "x_axis")]
    pub length_direction: [f64; 3],
    /// Direction of the width (y) edges, orthogonal to the length; default +Y.
    #[serde(default = "y_axis")]
    pub width_direction: [f64; 3],
}

fn x_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}
fn y_axis() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderInput {
    pub radius: f64,
    /// Axial extent along +Z (m).
    pub length: f64,
    #[serde(default)]
    pub start_deg: f64,
    pub sweep_deg: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorusInput {
    pub major_radius: f64,
    pub minor_radius: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamInput {
    pub name: String,
    pub element: String,
    pub formulation: String,
    #[serde(default)]
    pub plane: Option<String>,
    pub material: String,
    pub elements: i64,
    /// Section height along r_y (m).
    pub height: f64,
    /// Section width along r_z, out-of-plane thickness for planar beams (m).
    pub width: f64,
    /// k_s on the transverse shear moduli; default per element (§4.6).
    #[serde(default)]
    pub shear_correction: Option<f64>,
    #[serde(default)]
    pub quadrature: Option<QuadratureInput>,
    #[serde(default)]
    pub line: Option<LineInput>,
    #[serde(default)]
    pub arc: Option<ArcInput>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuadratureInput {
    pub length: i64,
    pub height: i64,
    #[serde(default = "three")]
    pub width: i64,
}

fn three() -> i64 {
    3
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineInput {
    /// Start point (m), 2 or 3 components.
    pub start: Vec<f64>,
    /// End point (m).
    pub end: Vec<f64>,
    /// Direction of r_y for spatial beams.
    #[serde(default)]
    pub height_direction: Option<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArcInput {
    /// Centre of curvature (m).
    pub center: [f64; 2],
    /// Radius (m).
    pub radius: f64,
    /// Angle of the first node about the centre (degrees).
    pub start_deg: f64,
    /// Swept angle, positive counter-clockwise (degrees).
    pub sweep_deg: f64,
}

/// Nodes of a mesh: for beams `"first"`, `"last"` or a 0-based index; for plates a grid
/// position `[i, j]`, or a set: `"all"`, or an edge `"u0"`, `"u1"`, `"v0"`, `"v1"`
/// (i = 0, i = n, j = 0, j = m), or a corner such as `"u1v0"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum NodeRef {
    Index(i64),
    Grid([i64; 2]),
    Named(String),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClampInput {
    /// The beam or plate the nodes belong to.
    #[serde(alias = "plate")]
    pub beam: String,
    pub node: NodeRef,
    pub coordinates: Vec<String>,
    /// Prescribed change of the selected coordinates at load factor 1 (one value per
    /// selected coordinate, in order); omitted: held at the reference.
    #[serde(default)]
    pub displacement: Option<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadInput {
    /// The beam or plate; `node` may select several nodes, each gets `force`.
    #[serde(alias = "plate")]
    pub beam: String,
    pub node: NodeRef,
    /// Nodal vector the generalized force acts on (`r`, `r_x`, …).
    #[serde(default = "position")]
    pub coordinate: String,
    /// Force components (N), one per dimension.
    pub force: Vec<f64>,
    /// Multiplier on `force`.
    #[serde(default = "one")]
    pub factor: f64,
    /// Time history for dynamics (statics uses the full value).
    #[serde(default)]
    pub time: Option<TimeFunctionInput>,
}

/// A load's time history, e.g. `time = { kind = "ramp", duration = 1.0 }`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TimeFunctionInput {
    Constant,
    /// 0 → 1 linearly over `duration` (s), then 1.
    Ramp {
        duration: f64,
    },
    /// 0 before `time` (s), 1 after.
    Step {
        time: f64,
    },
    /// [t (s), f] points, linear in between.
    PiecewiseLinear {
        points: Vec<[f64; 2]>,
    },
    /// offset + amplitude · sin(2π frequency t + phase), frequency in Hz, phase in rad.
    Sine {
        amplitude: f64,
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
    },
}

/// A rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyInput {
    pub name: String,
    /// m (kg).
    pub mass: f64,
    /// Inertia about the centre of mass in the body frame [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg m²).
    pub inertia: [f64; 6],
    /// Initial centre of mass (m).
    pub position: [f64; 3],
    /// Initial orientation as a rotation about `axis` by `angle_deg`.
    #[serde(default)]
    pub orientation: Option<AxisAngleInput>,
    /// Initial velocity of the centre of mass (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Initial angular velocity in the body frame (rad/s).
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// What the body looks like in the results' `/scene` (URDF `<visual>`s).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub visual: Vec<VisualInput>,
}

/// A visual shape as the model file writes it, `{ kind = "box", size = [..] }`: the
/// internally tagged form of [`crate::visuals::VisualShape`], which the binary package
/// format cannot decode (it carries the externally tagged one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum VisualShapeInput {
    Box {
        size: [f64; 3],
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    Mesh {
        file: String,
        #[serde(default = "unit_scale")]
        scale: [f64; 3],
    },
}

fn unit_scale() -> [f64; 3] {
    [1.0; 3]
}

impl From<&VisualShapeInput> for crate::visuals::VisualShape {
    fn from(input: &VisualShapeInput) -> Self {
        use crate::visuals::VisualShape as S;
        match input.clone() {
            VisualShapeInput::Box { size } => S::Box { size },
            VisualShapeInput::Cylinder { radius, length } => S::Cylinder { radius, length },
            VisualShapeInput::Sphere { radius } => S::Sphere { radius },
            VisualShapeInput::Mesh { file, scale } => S::Mesh { file, scale },
        }
    }
}

/// A visual shape of a body, placed in the world at the initial configuration:
/// `visual = [{ shape = { kind = "box", size = [0.4, 0.3, 0.1] }, position = [0, 0, 0.2] }]`
/// (kinds `box`, `cylinder` {radius, length}, `sphere` {radius}, `mesh` {file, scale}; a
/// mesh file relative to the assembly), optionally `orientation` and `color` (RGBA, 0–1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisualInput {
    pub shape: VisualShapeInput,
    pub position: [f64; 3],
    #[serde(default)]
    pub orientation: Option<AxisAngleInput>,
    #[serde(default)]
    pub color: Option<[f64; 4]>,
}

/// An ANCF reference node (§2.3): r, r_x, r_y, r_z not belonging to any element, carrying
/// a rigid body's inertia (eq. 8) and kept rigid by nonlinear constraints (§2.3.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceNodeInput {
    pub name: String,
    /// Node position (m), world frame.
    pub position: [f64; 3],
    /// Node axes (its reference gradients) as a rotation of the world axes.
    #[serde(default)]
    pub orientation: Option<AxisAngleInput>,
    /// Mass of the rigid body the node carries (kg).
    pub mass: f64,
    /// Centre of mass relative to the node, in the node axes (m).
    #[serde(default)]
    pub center_of_mass: [f64; 3],
    /// Inertia about the centre of mass in the node axes [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg m²).
    pub inertia: [f64; 6],
}

/// A constant linear connection (eq. 7) between a reference node and mesh nodes, or
/// between two reference nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionInput {
    pub name: String,
    /// rigid (position and gradients) | position (position only) | revolute (ref ↔ ref:
    /// position and the `axis` gradient shared).
    pub kind: String,
    /// The reference node the others are connected to.
    pub reference: String,
    /// Mesh whose `nodes` are connected.
    #[serde(default)]
    pub mesh: Option<String>,
    #[serde(default)]
    pub nodes: Option<NodeRef>,
    /// A second reference node connected to `reference`.
    #[serde(default)]
    pub child: Option<String>,
    /// Revolute axis: the child's gradient (`r_x`, `r_y`, `r_z`) kept equal to the parent's.
    #[serde(default)]
    pub axis: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectivityInput {
    /// Nodes of different meshes closer than this are joined (m).
    #[serde(default = "position_tolerance")]
    pub position_tolerance: f64,
    /// Coordinate lines differing by more than this angle (rad) make a discontinuity.
    #[serde(default = "angle_tolerance")]
    pub angle_tolerance: f64,
    /// Eliminate the constant linear constraints (true) or keep them with multipliers.
    #[serde(default = "yes")]
    pub eliminate: bool,
    /// Also join a mesh node lying inside another mesh's element (arbitrary point, eq. 53).
    #[serde(default = "yes")]
    pub interior_points: bool,
}

fn position_tolerance() -> f64 {
    1e-9
}
fn angle_tolerance() -> f64 {
    1e-6
}
fn yes() -> bool {
    true
}

impl Default for ConnectivityInput {
    fn default() -> Self {
        ConnectivityInput {
            position_tolerance: position_tolerance(),
            angle_tolerance: angle_tolerance(),
            eliminate: true,
            interior_points: true,
        }
    }
}

/// Initial rigid motion of the ANCF coordinates: ṙ = v + ω × (r − origin), ṙ_a = ω × r_a.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialMotionInput {
    #[serde(default)]
    pub velocity: [f64; 3],
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    #[serde(default)]
    pub origin: [f64; 3],
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisAngleInput {
    pub axis: [f64; 3],
    pub angle_deg: f64,
}

/// What a joint attaches to: `"ground"`, a body name, an ANCF node `{ mesh, node }`, or a
/// mesh node of an FFR body `{ body, node }` (its frame-node index or `{ at = [x, y, z] }`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointEnd {
    Named(String),
    Node { mesh: String, node: NodeRef },
    FlexibleNode { body: String, node: FrameNodeRef },
}

/// Implicit dynamics settings (`icada run`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsInput {
    /// End time (s).
    pub t_end: f64,
    /// Time step (s).
    pub step: f64,
    /// HHT α ∈ [−1/3, 0]; 0 is the trapezoidal rule.
    #[serde(default)]
    pub alpha: f64,
    /// Alternatively the spectral radius at infinity ρ∞: HHT needs ρ∞ ∈ [0.5, 1]
    /// (α = (ρ∞ − 1)/(ρ∞ + 1)); generalized-α takes ρ∞ ∈ [0, 1].
    #[serde(default)]
    pub rho_inf: Option<f64>,
    /// `hht` (default) or `generalized-alpha` (Chung–Hulbert weights from `rho_inf`).
    #[serde(default = "hht")]
    pub method: String,
    /// Interval between recorded samples (s); default every step.
    #[serde(default)]
    pub output_interval: Option<f64>,
    /// Relative residual tolerance of the Newton iterations.
    #[serde(default = "dynamic_tolerance")]
    pub tolerance: f64,
    /// Largest constraint violation |Φ| a converged step may leave (m, rad; default 1e-10).
    #[serde(default)]
    pub constraint_tolerance: Option<f64>,
    /// Project the velocities onto Φ_q q̇ = 0 after every step.
    #[serde(default = "yes")]
    pub project_velocities: bool,
    /// Error-controlled steps: the root-mean-square local position error per step (m).
    /// `step` is then the first step; steps halve and double between `max_step` and the
    /// smallest step.
    #[serde(default)]
    pub local_error: Option<f64>,
    /// Largest step with `local_error` (s; default the output interval, or t_end/100).
    #[serde(default)]
    pub max_step: Option<f64>,
    /// Iterates the Anderson acceleration of modified Newton mixes (default 5; 0 for the
    /// plain modified-Newton updates).
    #[serde(default)]
    pub anderson_depth: Option<i64>,
}

fn hht() -> String {
    "hht".to_string()
}

fn dynamic_tolerance() -> f64 {
    1e-8
}

fn position() -> String {
    "r".to_string()
}
fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeInput {
    pub name: String,
    #[serde(alias = "plate")]
    pub beam: String,
    /// A node (a single one), or …
    #[serde(default)]
    pub node: Option<NodeRef>,
    /// … an element (index, or `[i, j]` for plates) with ξ = x/l (and η = y/w) ∈ [0, 1].
    #[serde(default)]
    pub element: Option<NodeRef>,
    #[serde(default)]
    pub xi: Option<f64>,
    #[serde(default)]
    pub eta: Option<f64>,
    /// Offset along the node's r_x (m), default 0; reference nodes only (a probe at x = 1
    /// reads r + r_x, so its difference from the node's own probe is the gradient r_x).
    #[serde(default)]
    pub x: f64,
    /// Offset across the section (m), default 0 (centre line); beams and reference nodes.
    #[serde(default)]
    pub y: f64,
    /// Offset through the thickness (m), default 0 (mid-surface / centre line).
    #[serde(default)]
    pub z: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticInput {
    #[serde(default = "one_step")]
    pub load_steps: i64,
    #[serde(default = "max_iterations")]
    pub max_iterations: i64,
    #[serde(default = "residual_tolerance")]
    pub residual_tolerance: f64,
    #[serde(default = "increment_tolerance")]
    pub increment_tolerance: f64,
}

fn one_step() -> i64 {
    1
}
fn max_iterations() -> i64 {
    25
}
fn residual_tolerance() -> f64 {
    1e-9
}
fn increment_tolerance() -> f64 {
    1e-12
}

impl Default for StaticInput {
    fn default() -> Self {
        StaticInput {
            load_steps: one_step(),
            max_iterations: max_iterations(),
            residual_tolerance: residual_tolerance(),
            increment_tolerance: increment_tolerance(),
        }
    }
}

/// A parsed model file with its source text, so later checks can point at lines.
#[derive(Debug, Clone)]
pub struct LoadedModel {
    pub path: std::path::PathBuf,
    pub text: String,
    pub model: ModelFile,
    /// With `extends`: the files the model was merged from, to locate its keys.
    pub origins: Origins,
}

impl LoadedModel {
    pub fn source(&self) -> Source<'_> {
        Source {
            file: &self.path,
            text: &self.text,
        }
    }

    /// An error at key `path` of this file.
    pub fn error(&self, path: &KeyPath, message: impl Into<String>) -> InputError {
        match self.origins.locate(path) {
            Some((file, text, in_file)) => {
                let mut e = Source { file, text }.error(&in_file, message);
                e.key = path.to_string();
                e
            }
            None => self.source().error(path, message),
        }
    }
}

/// Reads and parses a model file (syntax, types and unknown keys).
pub fn read_model(path: &Path) -> Result<LoadedModel, InputError> {
    let text = std::fs::read_to_string(path).map_err(|e| InputError::unreadable(path, &e))?;
    parse_model(path, text)
}

/// Parses model text that came from `path`.
pub fn parse_model(path: &Path, text: String) -> Result<LoadedModel, InputError> {
    if let Some(model) = check_alone(path, &text)? {
        return Ok(LoadedModel {
            path: path.to_path_buf(),
            text,
            model,
            origins: Origins::default(),
        });
    }
    let (table, origins) = extends::merged_table(path, &text, &mut Vec::new())?;
    let model = ModelFile::deserialize(table).map_err(|e| InputError {
        file: path.to_path_buf(),
        position: None,
        key: String::new(),
        message: format!("merged with the file it extends: {}", e.message()),
    })?;
    Ok(LoadedModel {
        path: path.to_path_buf(),
        text,
        model,
        origins,
    })
}

/// One model file checked on its own (syntax, types, unknown keys): the model, or None for
/// a file that extends another (its required keys may come from there, so a missing one is
/// left to the merged model).
fn check_alone(path: &Path, text: &str) -> Result<Option<ModelFile>, InputError> {
    let source = Source { file: path, text };
    match toml::from_str::<ModelFile>(text) {
        Ok(model) if model.extends.is_none() => Ok(Some(model)),
        Ok(_) => Ok(None),
        Err(e) => {
            let extends =
                toml::from_str::<toml::Table>(text).is_ok_and(|t| t.contains_key("extends"));
            if extends && e.message().starts_with("missing field") {
                Ok(None)
            } else {
                Err(source.from_toml(&e))
            }
        }
    }
}
