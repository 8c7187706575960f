//! icada preprocessor: turns input descriptions into solver models (meshing, e₀,
//! boundary conditions, loads, probes).

pub mod beam_mesh;
pub mod connectivity;
pub mod elimination;
pub mod ffr_frame;
pub mod ffr_input;
pub mod ffr_tables;
pub mod frames;
pub mod multibody_build;
pub mod nurbs;
pub mod package;
pub mod plate_mesh;
pub mod structural;
pub mod tessellate;
pub mod tire_chrono;
pub mod tire_input;
pub mod tire_mesh;
pub mod tread;
pub mod urdf;
