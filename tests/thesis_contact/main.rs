//! The thesis's contact studies, one test target so that its long runs share the cores:
//! the grooved plate and the bulldozer's counts and settling (§3.6.1, §2.5.2), the
//! bulldozer's rolling run (§2.5.3) and the grooved rubber tire drop (§3.6.3).

#[path = "../common/mod.rs"]
mod common;

mod bulldozer_rolling;
mod plates_and_settling;
mod tire_drop;
