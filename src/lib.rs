//! The `icada` command-line tool's library half: running models and
//! shaping their reports. Numerics live in the member crates.

pub mod contact_plot;
pub mod field_plot;
pub mod fuzz_entry;
pub mod package_io;
pub mod plot;
pub mod progress;
pub mod report_print;
pub mod results_view;
pub mod run_dynamic;
pub mod run_static;
