//! icada solver: element kernels, materials, force terms, assembly into sparse matrices,
//! statics, dynamics and modes of a [`multibody::system::MultibodySystem`] (a structure is a
//! system without bodies). It never reads input files.

pub mod assembly;
pub mod brush;
mod cache;
pub mod compiled;
pub mod consistency;
pub mod contact;
pub mod dense_serde;
pub mod dynamics;
pub mod elements;
pub mod ffr_beam;
mod gmres;
pub mod hyperelastic;
pub mod lanczos;
pub mod linear;
pub mod material;
pub mod model;
pub mod modes;
pub mod multibody;
pub mod postprocess;
pub mod pressure;
pub mod quadrature;
pub mod radial_damping;
pub mod reduction;
pub mod statics;
pub mod terms;
pub mod time_function;
mod vectors;
