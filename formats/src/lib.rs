//! icada formats: input files and their diagnostics (and, later, packages and results).
//! Plain data and I/O only; no physics.

pub mod diagnostic;
pub mod mesh_export;
pub mod model_file;
pub mod package;
pub mod results;
pub mod run_channels;
pub mod state;
pub mod visuals;

pub use diagnostic::{InputError, KeyPath};
