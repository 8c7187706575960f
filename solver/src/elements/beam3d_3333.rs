//! Yakoub–Shabana spatial fully parameterized ANCF beam (Yakoub & Shabana 2001).
//!
//! Two nodes × [r, r_x, r_y, r_z] (24 coordinates). With ξ = x/l:
//! s = [h00, l·h10, y(1−ξ), z(1−ξ), h01, l·h11, yξ, zξ] (cubic along x, linear across).

use super::hermite;
use nalgebra::Vector3;

pub const VECTORS_PER_NODE: usize = 4;
pub const SHAPE_FUNCTIONS: usize = 8;
pub const VECTOR_NAMES: [&str; VECTORS_PER_NODE] = ["r", "r_x", "r_y", "r_z"];

/// Values and gradients (∂/∂x, ∂/∂y, ∂/∂z) of the shape functions at (x, y, z).
pub fn shape(l: f64, x: f64, y: f64, z: f64) -> ([f64; 8], [Vector3<f64>; 8]) {
    let xi = x / l;
    let (h, dh) = hermite(xi);
    let s = [
        h[0],
        l * h[1],
        y * (1.0 - xi),
        z * (1.0 - xi),
        h[2],
        l * h[3],
        y * xi,
        z * xi,
    ];
    let g = [
        Vector3::new(dh[0] / l, 0.0, 0.0),
        Vector3::new(dh[1], 0.0, 0.0),
        Vector3::new(-y / l, 1.0 - xi, 0.0),
        Vector3::new(-z / l, 0.0, 1.0 - xi),
        Vector3::new(dh[2] / l, 0.0, 0.0),
        Vector3::new(dh[3], 0.0, 0.0),
        Vector3::new(y / l, xi, 0.0),
        Vector3::new(z / l, 0.0, xi),
    ];
    (s, g)
}
