//! The package (ARCHITECTURE "The Package"): the compiled model, MuJoCo's spec → compile →
//! model. An assembly (TOML, with an optional URDF) or a URDF alone is compiled into
//! `Package { model, record }`: the immutable solver [`Model`] the solver runs, and the
//! preprocessing [`Record`] (constraints and their elimination, discontinuities, meshes,
//! tires, FFR reports, warnings) that `icada inspect` shows and the solver never reads.
//! Written and read through the versioned, hashed container of `icada_formats::package`;
//! elements serialize as their spec and e₀ and are rebuilt by the same constructors, so a
//! package runs bit-identically to its assembly. [`open`] is the one way in: a package file
//! is read, anything else is compiled in memory, and both take the same path afterwards.

use crate::compile::{FfrBodyReport, GroovedSurface, MeshSummary, TireReport};
use crate::connectivity::{ConstraintRecord, Discontinuity, EliminationSummary};
use icada_formats::model_file::LoadedModel;
use icada_formats::InputError;
use icada_solver::compiled::Model;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A compiled model: what the solver runs and what preprocessing recorded.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Package {
    pub record: Record,
    pub model: Model,
}

/// What preprocessing found and did, for reports; the solver never reads it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Record {
    pub name: String,
    pub description: String,
    /// The assembly file it was built from.
    pub source: String,
    /// icada version that built it.
    pub producer: String,
    /// Sources of the constant linear rows (connections, connectivity, discontinuities).
    pub constraints: Vec<ConstraintRecord>,
    pub discontinuities: Vec<Discontinuity>,
    pub elimination: EliminationSummary,
    pub meshes: Vec<MeshSummary>,
    /// Meshed tires with their geometric error reports.
    pub tires: Vec<TireReport>,
    /// Grooved elements of `[[plate]]` meshes: their thickness profiles (for tessellation).
    pub grooved_plates: Vec<GroovedSurface>,
    /// FFR bodies: frame size, reference conditions and kept modes (the reduced bodies
    /// themselves are in the model).
    pub ffr: Vec<FfrBodyReport>,
    /// Import warnings (URDF meaning icada does not model), one line each.
    pub warnings: Vec<String>,
    /// What the bodies look like, in their frames, and the mesh files they use.
    #[serde(default)]
    pub visuals: Vec<icada_formats::visuals::BodyVisual>,
    #[serde(default)]
    pub visual_meshes: Vec<icada_formats::visuals::VisualMesh>,
}

/// Why a model could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(transparent)]
    Input(#[from] InputError),
    #[error(transparent)]
    Package(#[from] icada_formats::package::PackageError),
    #[error("{path}: package content is inconsistent: {source}")]
    Inconsistent {
        path: std::path::PathBuf,
        source: icada_solver::consistency::InconsistentModel,
    },
}

impl Package {
    /// Compiles a parsed assembly into a package.
    pub fn compile(loaded: &LoadedModel) -> Result<Package, InputError> {
        let c = crate::compile::compile(loaded)?;
        Ok(Package {
            record: c.record,
            model: c.model,
        })
    }

    /// The grooved surfaces of every tire and plate (for tessellating them).
    pub fn grooved_surfaces(&self) -> Vec<GroovedSurface> {
        crate::compile::all_grooved_surfaces(&self.record.tires, &self.record.grooved_plates)
    }

    /// The ANCF structure of the model.
    pub fn structure(&self) -> &icada_solver::model::StructuralModel {
        &self.model.system.structural
    }
}

/// Reads an assembly (TOML) or a URDF (by extension) into its description; the URDF
/// import's warnings are returned beside it.
pub fn read_input(path: &Path) -> Result<(LoadedModel, Vec<String>), InputError> {
    if path.extension().and_then(|e| e.to_str()) == Some("urdf") {
        let (loaded, report) = crate::urdf::read_urdf(path)?;
        return Ok((loaded, report.warnings));
    }
    Ok((icada_formats::model_file::read_model(path)?, Vec::new()))
}

/// Opens a model: reads a package file, or reads and compiles an assembly or URDF.
pub fn open(path: &Path) -> Result<Package, OpenError> {
    if icada_formats::package::is_package(path) {
        let bytes =
            std::fs::read(path).map_err(|source| icada_formats::package::PackageError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        return decode(path, &bytes);
    }
    compile_file(path, |_| {})
}

/// Decodes package bytes read from `path` and checks that the model's parts fit together
/// ([`icada_solver::consistency`]): an edited package is refused, never run.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Package, OpenError> {
    let (package, _hash) = icada_formats::package::decode::<Package>(path, bytes)?;
    icada_solver::consistency::check(&package.model.system).map_err(|source| {
        OpenError::Inconsistent {
            path: path.to_path_buf(),
            source,
        }
    })?;
    Ok(package)
}

/// Reads the assembly or URDF at `path`, applies `edit` to it and compiles it, keeping the
/// import warnings in the record.
pub(crate) fn compile_file(
    path: &Path,
    edit: impl FnOnce(&mut LoadedModel),
) -> Result<Package, OpenError> {
    let (mut loaded, warnings) = read_input(path)?;
    edit(&mut loaded);
    let mut package = Package::compile(&loaded)?;
    package.record.warnings.extend(warnings);
    Ok(package)
}
