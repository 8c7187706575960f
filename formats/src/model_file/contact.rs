//! Ground and contact input (`[[ground]]`, `[[contact]]`):
//!
//! ```toml
//! [[ground]]
//! name = "floor"
//! point = [0.0, 0.0, 0.0]        # a point of the plane (m)
//! normal = [0.0, 0.0, 1.0]       # outward normal (normalized on input)
//! # or height_map = { file = "road.csv", origin = [x0, y0], spacing = [dx, dy] }
//! # or bump_track = { count, height, width, spacing, rounding, start, half_width, base }
//! # or mesh = "road.obj" (or .stl: a triangle mesh file)
//! [[contact]]
//! name = "box-on-floor"
//! ground = "floor"
//! stiffness = 1.0e6              # k_p (N/m)
//! damping = 2.0e3                # c_p (N s/m)
//! friction = 0.5                 # μ
//! slip_velocity = 1.0e-3         # v_s (m/s)
//! stick_length = 1.0e-3          # statics: u_s (m), friction μ f_n beyond it (default 1 mm)
//! damping_ramp = 1.0e-3          # d_r (m): c_p ramps in over the first d_r of penetration
//!                                # (default 0: the damping acts in full at first touch)
//! body = "box"                   # body-fixed points ū (m) ...
//! points = [[0.5, 0.5, -0.1], [-0.5, 0.5, -0.1]]
//! # ... or plate = "tread" (a plate or tire mesh) with grid = 3: n × n Gauss points per
//! # element on its outer surface (z = +t/2; surface = "inner" for z = −t/2), on a grooved
//! # element the surface of the material
//! ```

use serde::{Deserialize, Serialize};

/// A ground: an infinite plane (`point`, `normal`), a height map or a bump track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundInput {
    pub name: String,
    #[serde(default)]
    pub point: Option<[f64; 3]>,
    #[serde(default)]
    pub normal: Option<[f64; 3]>,
    #[serde(default)]
    pub height_map: Option<HeightMapInput>,
    #[serde(default)]
    pub bump_track: Option<BumpTrackInput>,
    /// A triangle mesh file (`.obj` or `.stl`), relative to the assembly; triangles wound
    /// counter-clockwise seen from above (normals out of the ground).
    #[serde(default)]
    pub mesh: Option<String>,
}

/// A CSV grid of heights z (m): one row per y = y₀ + j Δy, one column per x = x₀ + i Δx.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightMapInput {
    /// Path relative to the assembly file.
    pub file: String,
    /// (x₀, y₀) (m).
    #[serde(default)]
    pub origin: [f64; 2],
    /// (Δx, Δy) (m).
    pub spacing: [f64; 2],
}

/// Curb-like bumps across a flat track along x (thesis §5.4.2.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BumpTrackInput {
    pub count: usize,
    /// Bump height (m).
    pub height: f64,
    /// Flat top length along x (m).
    pub width: f64,
    /// Distance between bump fronts (m).
    pub spacing: f64,
    /// Length of each quarter-cosine flank (m); 0 makes steps.
    #[serde(default)]
    pub rounding: f64,
    /// x of the first bump's front (m).
    pub start: f64,
    /// Flat track before the first and after the last bump (m).
    #[serde(default = "default_lead")]
    pub lead: f64,
    /// Half the track width across y (m).
    pub half_width: f64,
    /// Sampling step along x (m).
    #[serde(default = "default_resolution")]
    pub resolution: f64,
    /// z of the flat track (m).
    #[serde(default)]
    pub base: f64,
}

fn default_lead() -> f64 {
    2.0
}

fn default_resolution() -> f64 {
    0.01
}

/// A contact set: a law and its points, on a body or on a plate mesh's outer surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactInput {
    pub name: String,
    pub ground: String,
    pub stiffness: f64,
    #[serde(default)]
    pub damping: f64,
    #[serde(default)]
    pub friction: f64,
    #[serde(default)]
    pub slip_velocity: Option<f64>,
    /// Statics: the tangential displacement u_s (m) at which friction reaches μ f_n.
    #[serde(default)]
    pub stick_length: Option<f64>,
    /// The penetration d_r (m) over which the damping term ramps in.
    #[serde(default)]
    pub damping_ramp: Option<f64>,
    /// A rigid body or an ANCF reference node carrying the points.
    #[serde(default)]
    pub body: Option<String>,
    /// Points on the body (world, initial pose).
    #[serde(default)]
    pub points: Vec<[f64; 3]>,
    /// A wheel cylinder on the body, as points on its surface.
    #[serde(default)]
    pub cylinder: Option<WheelCylinderInput>,
    #[serde(default)]
    pub plate: Option<String>,
    #[serde(default)]
    pub grid: Option<usize>,
    /// The plate points: `grid` (an n × n Gauss grid per element, the default) or
    /// `quadrature` (each element's own in-plane Gauss points; on a grooved element its
    /// subdomain rule's points, each on the material's surface over it, so that a groove
    /// floor that does not reach the ground carries nothing).
    #[serde(default)]
    pub rule: Option<String>,
    /// The plate face the points lie on: `outer` / `top` (z = +t/2, default), `inner` /
    /// `bottom` (z = −t/2) or `mid`.
    #[serde(default)]
    pub surface: Option<String>,
}

/// A brush-type rigid tire on a wheel body (thesis §5.4.2; the classic isotropic brush model).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrushTireInput {
    pub name: String,
    /// The wheel: a rigid body (a URDF link or a `[[body]]`).
    pub body: String,
    pub ground: String,
    /// Unloaded radius (m).
    pub radius: f64,
    /// Wheel centre (world, initial pose; default the body's position).
    #[serde(default)]
    pub center: Option<[f64; 3]>,
    /// Spin axis (world, initial pose; default the axis of the wheel's joint).
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    /// k (N/m).
    pub radial_stiffness: f64,
    /// c (N s/m).
    #[serde(default)]
    pub radial_damping: f64,
    /// μ.
    pub friction: f64,
    /// C: force per unit theoretical slip at small slip (N).
    pub slip_stiffness: f64,
    /// v_ε: the speed below which the slip is taken over v_ε instead of the rolling speed
    /// (m/s, default 0.05).
    #[serde(default)]
    pub low_speed: Option<f64>,
    /// Statics: the displacement u_s (m) at which the stick law reaches full slip.
    #[serde(default)]
    pub stick_length: Option<f64>,
    /// The rigid tire's own mass (kg), added to its `[[body]]` (with `inertia`).
    #[serde(default)]
    pub mass: f64,
    /// Its principal moments about the wheel centre in the body axes (kg m²).
    #[serde(default)]
    pub inertia: [f64; 3],
}

/// A wheel cylinder of contact points on a body: `around` points per circle on `across`
/// circles spread over the width (world, initial pose).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelCylinderInput {
    pub radius: f64,
    #[serde(default)]
    pub width: f64,
    /// Axis (world).
    pub axis: [f64; 3],
    /// Centre (default the body's position).
    #[serde(default)]
    pub center: Option<[f64; 3]>,
    /// Points per circle (default 72: the polygon's sag is r (1 − cos(π/72)) = 9.5e-4 r).
    #[serde(default)]
    pub around: Option<usize>,
    /// Circles across the width (default 1 when the width is zero, else 3).
    #[serde(default)]
    pub across: Option<usize>,
}
