//! The package content (ARCHITECTURE "The Package"): the compiled, reduced model the solver
//! runs, with the preprocessing record (constraints and their elimination, discontinuities,
//! meshes). Written and read through the versioned, hashed container of
//! `icada_formats::package`; elements serialize as their spec and e₀ and are rebuilt by the
//! same constructors, so a package runs bit-identically to its assembly.

use crate::connectivity::{ConstraintRecord, Discontinuity, EliminationSummary};
use crate::multibody_build::{build_system, BuiltSystem};
use crate::structural::{BuiltModel, MeshSummary, Overrides};
use icada_formats::model_file::LoadedModel;
use icada_formats::InputError;
use icada_solver::dynamics::DynamicSettings;
use icada_solver::multibody::system::MultibodySystem;
use icada_solver::statics::StaticSettings;
use serde::{Deserialize, Serialize};

/// A compiled model.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Package {
    pub name: String,
    pub description: String,
    /// The assembly file it was built from.
    pub source: String,
    /// icada version that built it.
    pub producer: String,
    pub system: MultibodySystem,
    pub statics: StaticSettings,
    pub dynamics: Option<DynamicSettings>,
    pub constraints: Vec<ConstraintRecord>,
    pub discontinuities: Vec<Discontinuity>,
    pub elimination: EliminationSummary,
    pub meshes: Vec<MeshSummary>,
    /// Meshed tires with their geometric error reports.
    pub tires: Vec<crate::tire_input::TireReport>,
    /// FFR bodies: frame size, reference conditions and kept modes (the reduced bodies
    /// themselves are in `system`).
    pub ffr: Vec<crate::ffr_input::FfrBodyReport>,
}

impl Package {
    /// Preprocesses an assembly into a package.
    pub fn build(loaded: &LoadedModel) -> Result<Package, InputError> {
        let built = build_system(loaded, &Overrides::default())?;
        Ok(Package::from_built(
            &built,
            &loaded.path.display().to_string(),
            &loaded.model.description,
        ))
    }

    pub fn from_built(built: &BuiltSystem, source: &str, description: &str) -> Package {
        let s = &built.structural;
        Package {
            name: built.system.structural.name.clone(),
            description: description.to_string(),
            source: source.to_string(),
            producer: format!("icada {}", env!("CARGO_PKG_VERSION")),
            system: built.system.clone(),
            statics: s.settings.clone(),
            dynamics: built.dynamics.clone(),
            constraints: s.constraints.clone(),
            discontinuities: s.discontinuities.clone(),
            elimination: s.elimination.clone(),
            meshes: s.mesh_summaries(),
            tires: s.tires.clone(),
            ffr: built.ffr.clone(),
        }
    }

    /// The built system this package describes.
    pub fn into_built(self) -> BuiltSystem {
        let structural = BuiltModel::from_parts(
            self.system.structural.clone(),
            self.statics,
            self.dynamics.clone(),
            self.constraints,
            self.discontinuities,
            self.elimination,
            self.tires,
        );
        BuiltSystem {
            system: self.system,
            structural,
            dynamics: self.dynamics,
            ffr: self.ffr,
        }
    }
}
