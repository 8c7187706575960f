//! Fully parameterized ANCF plate/shell element 3443 (Mikkola & Shabana 2003; thesis §2.1,
//! App. C.2–C.3, with ζ in S4, S8, S12, S16 as corrected in ANCF_NOTES).
//!
//! Four nodes (1 (0,0), 2 (1,0), 3 (1,1), 4 (0,1) in (ξ, η) = (x/l, y/w)) × [r, r_x, r_y, r_z]
//! (48 coordinates). In-plane it is the tensor product of cubic Hermite functions without
//! twist terms; through the thickness it is linear: r = r^m(ξ, η) + z r_z(ξ, η), z = ζt.
//! Node 1: h00(ξ)h00(η), l·h10(ξ)h00(η), w·h00(ξ)h10(η), z(1−ξ)(1−η); nodes 2–4 alike.

use super::hermite;
use nalgebra::Vector3;

pub const VECTORS_PER_NODE: usize = 4;
pub const SHAPE_FUNCTIONS: usize = 16;
pub const VECTOR_NAMES: [&str; VECTORS_PER_NODE] = ["r", "r_x", "r_y", "r_z"];

/// Values and gradients (∂/∂x, ∂/∂y, ∂/∂z) at physical parameters (x, y, z) of an
/// l × w × t element.
pub fn shape(l: f64, w: f64, x: f64, y: f64, z: f64) -> ([f64; 16], [Vector3<f64>; 16]) {
    let (xi, eta) = (x / l, y / w);
    let (hx, dhx) = hermite(xi);
    let (hy, dhy) = hermite(eta);
    // Per node: (Hermite index along ξ for position / tangent, along η, linear factors).
    // Node corners: (0,0) uses h00/h10, (1,0) h01/h11 in ξ, etc.
    let corners = [(0usize, 0usize), (2, 0), (2, 2), (0, 2)];
    let lin_x = [1.0 - xi, xi];
    let lin_y = [1.0 - eta, eta];
    let mut s = [0.0; 16];
    let mut g = [Vector3::zeros(); 16];
    for (n, &(ix, iy)) in corners.iter().enumerate() {
        let (ax, ay) = (ix / 2, iy / 2);
        let (fx, fy) = (lin_x[ax], lin_y[ay]);
        let (dfx, dfy) = (
            if ax == 0 { -1.0 } else { 1.0 } / l,
            if ay == 0 { -1.0 } else { 1.0 } / w,
        );
        let k = 4 * n;
        // r
        s[k] = hx[ix] * hy[iy];
        g[k] = Vector3::new(dhx[ix] / l * hy[iy], hx[ix] * dhy[iy] / w, 0.0);
        // r_x: l·h1·(ξ)·h0·(η)
        s[k + 1] = l * hx[ix + 1] * hy[iy];
        g[k + 1] = Vector3::new(dhx[ix + 1] * hy[iy], l * hx[ix + 1] * dhy[iy] / w, 0.0);
        // r_y: w·h0·(ξ)·h1·(η)
        s[k + 2] = w * hx[ix] * hy[iy + 1];
        g[k + 2] = Vector3::new(w * dhx[ix] / l * hy[iy + 1], hx[ix] * dhy[iy + 1], 0.0);
        // r_z: z·(bilinear)
        s[k + 3] = z * fx * fy;
        g[k + 3] = Vector3::new(z * dfx * fy, z * fx * dfy, fx * fy);
    }
    (s, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_appendix_c3_at_a_sample_point() {
        let (l, w) = (0.7, 0.4);
        let (xi, eta, zeta, t) = (0.3, 0.8, 0.25, 0.05);
        let (s, _) = shape(l, w, xi * l, eta * w, zeta * t);
        let c3 = [
            (2.0 * xi + 1.0) * (xi - 1.0f64).powi(2) * (2.0 * eta + 1.0) * (eta - 1.0f64).powi(2),
            l * xi * (xi - 1.0f64).powi(2) * (2.0 * eta + 1.0) * (eta - 1.0f64).powi(2),
            w * eta * (xi - 1.0f64).powi(2) * (2.0 * xi + 1.0) * (eta - 1.0f64).powi(2),
            t * zeta * (1.0 - xi) * (1.0 - eta),
            -xi * xi * (2.0 * xi - 3.0) * (2.0 * eta + 1.0) * (eta - 1.0f64).powi(2),
            l * xi * xi * (xi - 1.0) * (2.0 * eta + 1.0) * (eta - 1.0f64).powi(2),
            -w * eta * xi * xi * (2.0 * xi - 3.0) * (eta - 1.0f64).powi(2),
            t * zeta * xi * (1.0 - eta),
            eta * eta * xi * xi * (2.0 * xi - 3.0) * (2.0 * eta - 3.0),
            -l * eta * eta * xi * xi * (xi - 1.0) * (2.0 * eta - 3.0),
            -w * eta * eta * xi * xi * (eta - 1.0) * (2.0 * xi - 3.0),
            t * zeta * xi * eta,
            -eta * eta * (2.0 * xi + 1.0) * (xi - 1.0f64).powi(2) * (2.0 * eta - 3.0),
            -l * xi * eta * eta * (xi - 1.0f64).powi(2) * (2.0 * eta - 3.0),
            w * eta * eta * (xi - 1.0f64).powi(2) * (2.0 * xi + 1.0) * (eta - 1.0),
            t * zeta * eta * (1.0 - xi),
        ];
        for k in 0..16 {
            assert!(
                (s[k] - c3[k]).abs() < 1e-14,
                "S{}: {} vs {}",
                k + 1,
                s[k],
                c3[k]
            );
        }
    }

    #[test]
    fn gradients_match_finite_differences() {
        let (l, w) = (0.7, 0.4);
        let p = [0.21, 0.33, 0.011];
        let (_, g) = shape(l, w, p[0], p[1], p[2]);
        for d in 0..3 {
            let h = 1e-6;
            let (mut a, mut b) = (p, p);
            a[d] += h;
            b[d] -= h;
            let (sa, _) = shape(l, w, a[0], a[1], a[2]);
            let (sb, _) = shape(l, w, b[0], b[1], b[2]);
            for k in 0..16 {
                let fd = (sa[k] - sb[k]) / (2.0 * h);
                assert!((fd - g[k][d]).abs() < 1e-8, "dS{}/dx{d}", k + 1);
            }
        }
    }
}
