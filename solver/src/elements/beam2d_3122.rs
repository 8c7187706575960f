//! Omar–Shabana planar shear-deformable ANCF beam (Omar & Shabana 2001; thesis §4.3.3).
//!
//! Two nodes × [r, r_x, r_y] (12 coordinates). With ξ = x/l, η = y/l:
//! s = [h00, l·h10, l·η(1−ξ), h01, l·h11, l·ηξ] (cubic Hermite along x, linear across),
//! r(x, y) = Σ s_k e_k. It is HOEL (`beam2d_ho`) without the two curvature terms.

use super::hermite;
use nalgebra::Vector2;

/// Shape functions per node: r, r_x, r_y.
pub const VECTORS_PER_NODE: usize = 3;
/// Number of scalar shape functions (nodes × vectors).
pub const SHAPE_FUNCTIONS: usize = 6;
/// Names of the nodal vectors, in coordinate order.
pub const VECTOR_NAMES: [&str; VECTORS_PER_NODE] = ["r", "r_x", "r_y"];

/// Values and gradients (∂/∂x, ∂/∂y) of the shape functions at (x, y), element length `l`.
pub fn shape(l: f64, x: f64, y: f64) -> ([f64; 6], [Vector2<f64>; 6]) {
    let xi = x / l;
    let (h, dh) = hermite(xi);
    let s = [h[0], l * h[1], y * (1.0 - xi), h[2], l * h[3], y * xi];
    let g = [
        Vector2::new(dh[0] / l, 0.0),
        Vector2::new(dh[1], 0.0),
        Vector2::new(-y / l, 1.0 - xi),
        Vector2::new(dh[2] / l, 0.0),
        Vector2::new(dh[3], 0.0),
        Vector2::new(y / l, xi),
    ];
    (s, g)
}
