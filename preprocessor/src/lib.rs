//! icada preprocessor: turns input descriptions into solver models (meshing, e₀,
//! boundary conditions, loads, probes).

pub mod beam_mesh;
pub mod compile;
pub mod connectivity;
pub mod elimination;
pub mod ffr_frame;
pub mod ffr_tables;
pub mod frames;
pub mod ground;
pub mod input;
pub mod memory;
pub mod nurbs;
pub mod overrides;
pub mod package;
pub mod plate_mesh;
pub mod tessellate;
pub mod tire_chrono;
pub mod tire_mesh;
pub mod tread;
pub mod urdf;
pub mod urdf_check;
pub mod urdf_visuals;
