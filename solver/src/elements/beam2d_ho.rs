//! Higher-order planar ANCF beam HOEL (thesis §4.3.3, eq. 18, App. B.1).
//!
//! Two nodes × [r, r_x, r_y, r_yy] (16 coordinates), quadratic across the height so that
//! the transverse normal strain varies linearly in y. With ξ = x/l, η = y/l (eq. B.1):
//! s = [h00, l·h10, l·η(1−ξ), (l²/2)η²(1−ξ), h01, l·h11, l·ηξ, (l²/2)η²ξ].

use super::hermite;
use nalgebra::Vector2;

pub const VECTORS_PER_NODE: usize = 4;
pub const SHAPE_FUNCTIONS: usize = 8;
pub const VECTOR_NAMES: [&str; VECTORS_PER_NODE] = ["r", "r_x", "r_y", "r_yy"];

/// Values and gradients (∂/∂x, ∂/∂y) of the shape functions at (x, y), element length `l`.
pub fn shape(l: f64, x: f64, y: f64) -> ([f64; 8], [Vector2<f64>; 8]) {
    let xi = x / l;
    let (h, dh) = hermite(xi);
    let q = 0.5 * y * y;
    let s = [
        h[0],
        l * h[1],
        y * (1.0 - xi),
        q * (1.0 - xi),
        h[2],
        l * h[3],
        y * xi,
        q * xi,
    ];
    let g = [
        Vector2::new(dh[0] / l, 0.0),
        Vector2::new(dh[1], 0.0),
        Vector2::new(-y / l, 1.0 - xi),
        Vector2::new(-q / l, y * (1.0 - xi)),
        Vector2::new(dh[2] / l, 0.0),
        Vector2::new(dh[3], 0.0),
        Vector2::new(y / l, xi),
        Vector2::new(q / l, y * xi),
    ];
    (s, g)
}

/// The two curvature shape functions s4, s8 alone, used as the EAS-2 enhanced field
/// (eq. 43–44): values and gradients.
pub fn curvature_shape(l: f64, x: f64, y: f64) -> ([f64; 2], [Vector2<f64>; 2]) {
    let (s, g) = shape(l, x, y);
    ([s[3], s[7]], [g[3], g[7]])
}
