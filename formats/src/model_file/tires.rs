//! `[[tire]]`, `[[airless_tire]]` and `[[pressure]]` input tables (see the parent module doc).

use super::*;

/// A pneumatic tire: a cross-section profile revolved about the wheel axis and meshed with
/// `plate-3443` elements, n around × m across. The profile is a NURBS JSON file (a curve or
/// points to fit, coordinates (ρ − `radial_offset`, y) in the meridian plane) or comes with
/// the sections and layers from a Chrono `ANCFTire` JSON file (`chrono`). Paths are relative
/// to this file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireInput {
    pub name: String,
    /// GCM, ECM or SSM; without one, GCM with a warning (it locks in bending).
    #[serde(default)]
    pub formulation: Option<String>,
    #[serde(default)]
    pub profile: Option<String>,
    #[serde(default)]
    pub chrono: Option<String>,
    /// Control points of the fit when the profile is given as points.
    #[serde(default)]
    pub fit_control_points: Option<i64>,
    /// Added to the profile's first coordinate to give ρ (m); a Chrono file's rim radius.
    #[serde(default)]
    pub radial_offset: Option<f64>,
    /// Elements around × across (a Chrono file gives defaults).
    #[serde(default)]
    pub mesh: Option<[i64; 2]>,
    /// A URDF wheel link (with `urdf`): the link becomes an ANCF reference node carrying
    /// its inertia, the tire is centred on the link origin about its joint axis, and both
    /// bead edges are tied rigidly to the node (eq. 7).
    #[serde(default)]
    pub wheel: Option<String>,
    /// Wheel centre (m); default the origin (or the wheel link's origin).
    #[serde(default)]
    pub center: Option<[f64; 3]>,
    /// Spin axis; default +Y (or the wheel joint's axis).
    #[serde(default)]
    pub axis: Option<[f64; 3]>,
    #[serde(default)]
    pub shear_correction: Option<f64>,
    #[serde(default)]
    pub quadrature: Option<PlateQuadratureInput>,
    /// Structural (Kelvin–Voigt) damping σ = D(ε + α ε̇): the retardation time α (s), as
    /// Chrono's "Structural Damping Coefficient" of an ANCF tire.
    #[serde(default)]
    pub structural_damping: Option<f64>,
    /// Sections from the first profile end (bead, sidewall, tread, …).
    #[serde(default, rename = "section")]
    pub sections: Vec<TireSectionInput>,
    #[serde(default, rename = "groove")]
    pub grooves: Vec<GrooveInput>,
}

/// One section across a tire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireSectionInput {
    pub name: String,
    /// Share of the profile arc length (normalized over the sections).
    #[serde(default = "unit")]
    pub share: f64,
    pub thickness: f64,
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub laminate: Option<String>,
    #[serde(default)]
    pub mooney_rivlin: Option<String>,
}

fn unit() -> f64 {
    1.0
}

/// A circumferential tread groove (trimming) or rib (overlapping), ch. 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrooveInput {
    pub name: String,
    /// Centre, as arc length across the profile from its first end (m).
    pub center: f64,
    pub width: f64,
    /// Depth (trim) or height (overlap) at the shape's d = 1 (m).
    pub depth: f64,
    /// `trim` (default) or `overlap`.
    #[serde(default)]
    pub method: Option<String>,
    /// `outer` (default, the tread side) or `inner`.
    #[serde(default)]
    pub side: Option<String>,
    /// NURBS curve JSON (g, d) of the cross-section, g and d in [0, 1]; default a
    /// flat-bottomed groove with rounded walls.
    #[serde(default)]
    pub shape: Option<String>,
    /// `subdomain` (default) or `global`.
    #[serde(default)]
    pub integration: Option<String>,
    /// Gauss points per subdomain (or across the element for `global`); default 3.
    #[serde(default)]
    pub points: Option<i64>,
    /// Subdomains per groove in an element; default 3.
    #[serde(default)]
    pub subdomains: Option<i64>,
}

/// An airless tire (§5.4.2.2, Fig. 56): a tread ring and a hub ring (cylinders about the
/// spin axis, `width` wide) joined by flat radial spokes, all `plate-3443`. Spokes meet the
/// rings at right angles: structural discontinuities the preprocessor handles by eq. 52–53.
/// Meshes are named `NAME/tread`, `NAME/hub` and `NAME/spoke-K`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirlessTireInput {
    pub name: String,
    /// GCM, ECM or SSM; without one, GCM with a warning (it locks in bending).
    #[serde(default)]
    pub formulation: Option<String>,
    pub material: String,
    #[serde(default)]
    pub center: [f64; 3],
    #[serde(default = "y_axis")]
    pub axis: [f64; 3],
    /// Mid-surface radii of the tread and hub rings (m).
    pub outer_radius: f64,
    pub hub_radius: f64,
    pub width: f64,
    pub tread_thickness: f64,
    pub hub_thickness: f64,
    pub spoke_thickness: f64,
    pub spokes: i64,
    /// Tread-ring elements around (a multiple of `spokes`); default 2 per spoke.
    #[serde(default)]
    pub tread_elements: Option<i64>,
    /// Hub-ring elements around (a multiple of `spokes`); default 1 per spoke.
    #[serde(default)]
    pub hub_elements: Option<i64>,
    /// Elements along each spoke; default 2.
    #[serde(default)]
    pub spoke_elements: Option<i64>,
}

/// A follower pressure on every element of a plate or tire mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureInput {
    pub mesh: String,
    /// Pa; positive pushes along the mesh normal r_z (out of a tire's cavity).
    pub pressure: f64,
    /// `inner` (z = −t/2), `mid` (default) or `outer`.
    #[serde(default)]
    pub surface: Option<String>,
    /// Gauss points per direction; default 10 (as the thesis).
    #[serde(default)]
    pub points: Option<i64>,
    #[serde(default)]
    pub time: Option<TimeFunctionInput>,
}
