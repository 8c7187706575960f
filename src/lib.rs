//! The `icada` command-line tool's library half: running models and validation cases and
//! shaping their reports. Numerics live in the member crates.

pub mod measure;
pub mod package_io;
pub mod run_dynamic;
pub mod run_static;
pub mod validate;
