//! `[[suspension]]`: a vehicle suspension read from a Chrono Vehicle data file and placed on
//! both sides of the vehicle (the right side the mirror image y → −y of the file's left).
//!
//! ```toml
//! [[suspension]]
//! name = "front"                     # bodies front-left/upright, front-right/spindle, …
//! kind = "double-wishbone"           # Chrono's DoubleWishbone template
//! data = "chrono/suspension/HMMWV_DoubleWishboneFront.json"
//! location = [1.688965, 0.0, 0.52]   # the suspension frame's origin in the world (m)
//! chassis = "front-subframe"         # the body the arms, spring and shock mount on
//! steering = "front-subframe"        # where the tie rods' inner ends are held (locked rack)
//! body.upright = { mass = 3.6382, inertia = [0.0408, 0.0423, 0.00834] }   # replaces the file's
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Mass properties of one suspension component: mass (kg) and principal moments about its
/// centre of mass along the suspension frame's axes (kg m²; a tie rod's along its own axis z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentInput {
    pub mass: f64,
    pub inertia: [f64; 3],
}

/// A suspension on both sides of the vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionInput {
    pub name: String,
    /// `double-wishbone`.
    pub kind: String,
    /// The Chrono suspension JSON (comments allowed; relative to this file).
    pub data: String,
    /// The suspension frame's origin in the world (m); its axes are the world's (x forward,
    /// y left, z up), as Chrono's.
    pub location: [f64; 3],
    /// The body the control arms pivot on and the spring and shock mount on.
    pub chassis: String,
    /// The body the tie rods' inner ends are held by (default `chassis`).
    #[serde(default)]
    pub steering: Option<String>,
    /// Mass properties replacing the file's, by component: `spindle`, `upright`,
    /// `upper_arm`, `lower_arm`, `tierod` (the file has no tie-rod body: give it here).
    #[serde(default)]
    pub body: BTreeMap<String, ComponentInput>,
    /// The coil springs' free length (m) in place of the file's: a ride-height adjustment,
    /// as a spring seat sets it.
    #[serde(default)]
    pub spring_free_length: Option<f64>,
}
