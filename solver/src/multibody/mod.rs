//! Multibody systems: rigid and FFR bodies (position + Euler parameters), ANCF meshes, joints, and
//! the index-3 implicit integrator of eq. 55.

mod anderson;
pub mod body;
pub mod bushing;
pub mod drives;
pub mod ffr;
pub mod ffr_check;
mod ffr_tangent;
pub mod forces;
pub mod integrator;
pub mod joints;
pub mod mass_schur;
mod newton_report;
pub mod pattern;
pub mod rigid;
pub mod rotation;
mod step_control;
pub mod stops;
pub mod system;
pub mod tangent;
