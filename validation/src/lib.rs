//! icada validation: the measures of the bundled cases ([`measure`]: probe displacements
//! after a static solve, final positions and energies of dynamic runs, frequencies, mesh mass
//! against an exact volume, forces after a rigid motion, the volume ratio J) and the runner
//! that evaluates every run of a case next to its published reference ([`runner`]). The cases
//! and references themselves are data in `icada-samples`.

pub mod measure;
pub mod runner;

pub use measure::{MeasureError, Measured};
pub use runner::{
    case_names, run_one, validate, CaseReport, ResultReport, UnknownCase, ValidationReport,
};
