//! The compiled model the solver runs (the `model` of a package): the system (ANCF
//! structure, rigid and FFR bodies, joints, force terms, the velocity transformation B) and
//! its solver settings. Immutable; statics and dynamics make their own state from it.

use crate::dynamics::DynamicSettings;
use crate::multibody::system::MultibodySystem;
use crate::statics::StaticSettings;
use serde::{Deserialize, Serialize};

/// A compiled model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Model {
    pub system: MultibodySystem,
    pub statics: StaticSettings,
    /// The `[dynamics]` settings, when the input gives them.
    pub dynamics: Option<DynamicSettings>,
}
