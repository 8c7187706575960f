//! icada solver: element kernels, materials, assembly into sparse matrices and the
//! nonlinear static solver. It never reads input files: it receives a [`model::StructuralModel`].

pub mod assembly;
pub mod dynamics;
pub mod elements;
pub mod ffr_beam;
pub mod hyperelastic;
pub mod lanczos;
pub mod material;
pub mod model;
pub mod modes;
pub mod multibody;
pub mod pressure;
pub mod quadrature;
pub mod reduction;
pub mod statics;
pub mod time_function;
