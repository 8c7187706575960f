//! Validation-sweep edits of an assembly: the same sample with another element kind,
//! element count, plate or tire mesh, formulation or plane assumption. An [`Overrides`] is
//! an assembly → assembly edit applied before compiling, so the compiler never sees it; a
//! package is compiled already and takes none.

use crate::package::{OpenError, Package};
use icada_formats::model_file::LoadedModel;
use icada_formats::InputError;
use icada_solver::elements::{ElementKind, Formulation};
use icada_solver::material::Plane;
use std::path::Path;

/// Changes applied to every beam (and the mesh to every plate and pneumatic tire).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub kind: Option<ElementKind>,
    pub elements: Option<usize>,
    /// Plate and pneumatic-tire mesh n × m.
    pub mesh: Option<[usize; 2]>,
    /// Beam and plate formulation.
    pub formulation: Option<Formulation>,
    /// Plane assumption of planar beams.
    pub plane: Option<Plane>,
}

impl Overrides {
    /// The assembly with these changes written into its entries.
    pub fn apply(&self, loaded: &mut LoadedModel) {
        let m = &mut loaded.model;
        for b in &mut m.beams {
            if let Some(kind) = self.kind {
                b.element = kind.name().to_string();
            }
            if let Some(f) = self.formulation {
                b.formulation = f.name().to_string();
            }
            if let Some(n) = self.elements {
                b.elements = n as i64;
            }
            let planar = crate::compile::parse_kind(&b.element).is_some_and(|k| k.dimension() == 2);
            if let (Some(p), true) = (self.plane, planar) {
                b.plane = Some(p.name().to_string());
            }
        }
        for p in &mut m.plates {
            if let Some(f) = self.formulation {
                p.formulation = f.name().to_string();
            }
            if let Some([n, k]) = self.mesh {
                p.mesh = [n as i64, k as i64];
            }
        }
        for t in &mut m.tires {
            if let Some([n, k]) = self.mesh {
                t.mesh = Some([n as i64, k as i64]);
            }
        }
    }

    /// Reads the assembly at `path`, applies the changes and compiles it. A package file is
    /// only accepted without changes.
    pub fn open(&self, path: &Path) -> Result<Package, OpenError> {
        if *self == Overrides::default() {
            return crate::package::open(path);
        }
        if icada_formats::package::is_package(path) {
            return Err(InputError {
                file: path.to_path_buf(),
                position: None,
                key: String::new(),
                message: "a package is already built; element or mesh overrides need the assembly"
                    .to_string(),
            }
            .into());
        }
        crate::package::compile_file(path, |loaded| self.apply(loaded))
    }
}
