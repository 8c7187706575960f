//! Bushings and bearings: 6-DOF linear spring–dampers between two frames (thesis Table 20),
//! the compliant mounts of a chassis and car body on their sub-frames.
//!
//! Frame i (parent) has axes e₀, e₁, e₂ and origin p_i; frame j has axes f₀, f₁, f₂ and
//! origin p_j, coincident with frame i at the start. Six measures of their relative pose:
//! - translations s_k = e_k·(p_j − p_i), k = 0, 1, 2 (along the parent's axes);
//! - rotations s_{3+k} = ½(e_{k+2}·f_{k+1} − e_{k+1}·f_{k+2}) (indices mod 3), the
//!   components of the axial vector of the relative rotation's skew part, sin θ n in the
//!   parent's axes: θ_k for small angles.
//!
//! Each measure carries its own load τ_k = −k_k s_k − c_k ṡ_k (ṡ_k = g_k·q̇, g_k = ∂s_k/∂q),
//! Q = Σ τ_k g_k, the exact gradient of V = ½ Σ k_k s_k² plus the dampers. With
//! H_k = ∂²s_k/∂q² from the points' and axes' second derivatives (a dot product a·b has
//! ∂²(a·b) = ∂a·∂b + ∂b·∂a + a·∂²b + b·∂²a), the tangent is
//! −∂Q/∂q = Σ_k (k_k g_k + c_k H_k q̇) g_kᵀ − τ_k H_k and −∂Q/∂q̇ = Σ_k c_k g_k g_kᵀ.
//! The project's own.

use super::forces::coordinates_of;
use super::joints::{
    endpoint_axis, endpoint_axis_hessian, endpoint_point, endpoint_point_hessian, Endpoint, Kin,
};
use nalgebra::Vector3;

/// A vector on a block of coordinates: value, Jacobian columns and (optionally) second
/// derivatives (row-major n × n).
struct Dense {
    value: Vector3<f64>,
    jac: Vec<Vector3<f64>>,
    second: Vec<Vector3<f64>>,
}

impl Dense {
    fn new(
        kin: Kin,
        hessian: Option<Vec<(usize, usize, Vector3<f64>)>>,
        coordinates: &[usize],
    ) -> Dense {
        let n = coordinates.len();
        let index = |c: usize| coordinates.binary_search(&c).ok();
        let mut jac = vec![Vector3::zeros(); n];
        for (c, col) in &kin.jac {
            if let Some(a) = index(*c) {
                jac[a] += col;
            }
        }
        let mut second = Vec::new();
        if let Some(h) = hessian {
            second = vec![Vector3::zeros(); n * n];
            for (a, b, t) in h {
                if let (Some(ia), Some(ib)) = (index(a), index(b)) {
                    second[ia * n + ib] += t;
                }
            }
        }
        Dense {
            value: kin.value,
            jac,
            second,
        }
    }

    /// An endpoint's point, with second derivatives when `second`.
    fn point(e: &Endpoint, q: &[f64], v: &[f64], coordinates: &[usize], second: bool) -> Dense {
        let h = second.then(|| endpoint_point_hessian(e, q));
        Dense::new(endpoint_point(e, q, v), h, coordinates)
    }

    /// An endpoint's axis k, with second derivatives when `second`.
    fn axis(
        e: &Endpoint,
        k: usize,
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
        second: bool,
    ) -> Dense {
        let h = second.then(|| endpoint_axis_hessian(e, q, k));
        Dense::new(endpoint_axis(e, q, v, k), h, coordinates)
    }

    fn minus(&self, other: &Dense) -> Dense {
        let sub = |a: &[Vector3<f64>], b: &[Vector3<f64>]| {
            a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<_>>()
        };
        Dense {
            value: self.value - other.value,
            jac: sub(&self.jac, &other.jac),
            second: sub(&self.second, &other.second),
        }
    }
}

/// A scalar measure with its gradient and (optionally) Hessian on the block.
struct Measure {
    value: f64,
    grad: Vec<f64>,
    hess: Vec<f64>,
}

/// w (a·b) with its derivatives.
fn dot(a: &Dense, b: &Dense, w: f64) -> Measure {
    let n = a.jac.len();
    let grad = (0..n)
        .map(|k| w * (a.jac[k].dot(&b.value) + a.value.dot(&b.jac[k])))
        .collect();
    let mut hess = Vec::new();
    if !a.second.is_empty() {
        hess = vec![0.0; n * n];
        for k in 0..n {
            for l in 0..n {
                let kl = k * n + l;
                hess[kl] = w
                    * (a.jac[k].dot(&b.jac[l])
                        + a.jac[l].dot(&b.jac[k])
                        + a.second[kl].dot(&b.value)
                        + a.value.dot(&b.second[kl]));
            }
        }
    }
    Measure {
        value: w * a.value.dot(&b.value),
        grad,
        hess,
    }
}

fn sum(a: Measure, b: Measure) -> Measure {
    let add = |x: Vec<f64>, y: Vec<f64>| x.iter().zip(&y).map(|(p, q)| p + q).collect();
    Measure {
        value: a.value + b.value,
        grad: add(a.grad, b.grad),
        hess: add(a.hess, b.hess),
    }
}

/// The coordinates a bushing's measures depend on (sorted).
pub(crate) fn coordinates(i: &Endpoint, j: &Endpoint, q: &[f64], v: &[f64]) -> Vec<usize> {
    let mut kins = vec![endpoint_point(i, q, v), endpoint_point(j, q, v)];
    for k in 0..3 {
        kins.push(endpoint_axis(i, q, v, k));
        kins.push(endpoint_axis(j, q, v, k));
    }
    coordinates_of(&kins)
}

/// The six measures (module doc) on `coordinates`, with Hessians when `second`.
fn measures(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
    coordinates: &[usize],
    second: bool,
) -> Vec<Measure> {
    let point = |e: &Endpoint| Dense::point(e, q, v, coordinates, second);
    let axis = |e: &Endpoint, k: usize| Dense::axis(e, k, q, v, coordinates, second);
    let d = point(j).minus(&point(i));
    let e: Vec<Dense> = (0..3).map(|k| axis(i, k)).collect();
    let f: Vec<Dense> = (0..3).map(|k| axis(j, k)).collect();
    let mut out: Vec<Measure> = (0..3).map(|k| dot(&e[k], &d, 1.0)).collect();
    for k in 0..3 {
        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
        out.push(sum(dot(&e[b], &f[a], 0.5), dot(&e[a], &f[b], -0.5)));
    }
    out
}

/// The slide s = e₂·(p_j − p_i) along the parent frame's z (a prismatic joint's coordinate)
/// on `coordinates`: value, gradient and, when `second`, Hessian (row-major).
pub(crate) fn slide(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
    coordinates: &[usize],
    second: bool,
) -> (f64, Vec<f64>, Vec<f64>) {
    let d = Dense::point(j, q, v, coordinates, second).minus(&Dense::point(
        i,
        q,
        v,
        coordinates,
        second,
    ));
    let s = dot(&Dense::axis(i, 2, q, v, coordinates, second), &d, 1.0);
    (s.value, s.grad, s.hess)
}

/// The coordinates [`slide`] depends on (sorted).
pub(crate) fn slide_coordinates(i: &Endpoint, j: &Endpoint, q: &[f64], v: &[f64]) -> Vec<usize> {
    coordinates_of(&[
        endpoint_point(i, q, v),
        endpoint_point(j, q, v),
        endpoint_axis(i, q, v, 2),
    ])
}

/// The generalized forces on `coordinates` and, when `tangent`, −∂Q/∂q and −∂Q/∂q̇
/// (row-major n × n; empty otherwise).
pub(crate) fn evaluate(
    (i, j): (&Endpoint, &Endpoint),
    q: &[f64],
    v: &[f64],
    coordinates: &[usize],
    (stiffness, damping): (&[f64; 6], &[f64; 6]),
    tangent: bool,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = coordinates.len();
    let qdot: Vec<f64> = coordinates.iter().map(|&c| v[c]).collect();
    let mut force = vec![0.0; n];
    let (mut kt, mut dt) = if tangent {
        (vec![0.0; n * n], vec![0.0; n * n])
    } else {
        (Vec::new(), Vec::new())
    };
    for (m, s) in measures(i, j, q, v, coordinates, tangent)
        .iter()
        .enumerate()
    {
        let (k, c) = (stiffness[m], damping[m]);
        let rate: f64 = s.grad.iter().zip(&qdot).map(|(g, x)| g * x).sum();
        let tau = -k * s.value - c * rate;
        for (out, g) in force.iter_mut().zip(&s.grad) {
            *out += tau * g;
        }
        if !tangent {
            continue;
        }
        for b in 0..n {
            let h_rate: f64 = (0..n).map(|e| s.hess[b * n + e] * qdot[e]).sum();
            let load_gradient = k * s.grad[b] + c * h_rate;
            for a in 0..n {
                kt[a * n + b] += load_gradient * s.grad[a] - tau * s.hess[a * n + b];
                dt[a * n + b] += c * s.grad[a] * s.grad[b];
            }
        }
    }
    (force, kt, dt)
}

/// The translational load on the child, −Σ_k (k_k s_k + c_k ṡ_k) e_k (world, N).
pub(crate) fn translational_force(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
    (stiffness, damping): (&[f64; 6], &[f64; 6]),
) -> Vector3<f64> {
    let coordinates = coordinates(i, j, q, v);
    let qdot: Vec<f64> = coordinates.iter().map(|&c| v[c]).collect();
    let s = measures(i, j, q, v, &coordinates, false);
    (0..3)
        .map(|k| {
            let rate: f64 = s[k].grad.iter().zip(&qdot).map(|(g, x)| g * x).sum();
            let axis = endpoint_axis(i, q, v, k).value;
            -(stiffness[k] * s[k].value + damping[k] * rate) * axis
        })
        .sum()
}

/// V = ½ Σ k_k s_k² (J).
pub(crate) fn potential(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
    stiffness: &[f64; 6],
) -> f64 {
    let coordinates = coordinates(i, j, q, v);
    measures(i, j, q, v, &coordinates, false)
        .iter()
        .zip(stiffness)
        .map(|(s, k)| 0.5 * k * s.value * s.value)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::super::forces::tests::{
        assert_forces_are_the_potential_gradient, assert_tangent_matches_differences,
    };
    use super::super::forces::{ForceElement, ForceKind};
    use super::super::joints::fixtures::{body_and_flexible_ends, two_body_state};
    use super::*;

    fn bushing(damping: f64) -> ForceElement {
        let (body, flexible) = body_and_flexible_ends(3);
        ForceElement::new(
            "b",
            ForceKind::Bushing {
                stiffness: [40.0, 25.0, 60.0, 3.0, 5.0, 2.0],
                damping: [damping, 2.0 * damping, 0.5 * damping, 0.1, 0.2, 0.3].map(|c| {
                    if damping == 0.0 {
                        0.0
                    } else {
                        c
                    }
                }),
            },
            body,
            flexible,
        )
    }

    /// The analytic tangent of a damped bushing between a tumbling rigid body and an FFR
    /// mesh node against central differences of its forces (tolerance as the springs').
    #[test]
    fn tangent_matches_finite_differences() {
        let (q, v) = two_body_state(&[0.05, -0.02, 0.03], &[0.7, -0.4, 0.2]);
        let b = bushing(2.5);
        let coordinates = b.coordinates(&q, &v);
        assert_tangent_matches_differences(&b, &q, &v, coordinates);
    }

    /// Without damping the forces are −∇V (central differences of the potential).
    #[test]
    fn forces_are_the_potential_gradient() {
        let (q, v) = two_body_state(&[0.05, -0.02, 0.03], &[0.7, -0.4, 0.2]);
        let b = bushing(0.0);
        assert!(b.potential(&q, &v) > 0.0);
        assert_forces_are_the_potential_gradient(&b, &q, &v);
    }

    /// Two ground frames: a child offset by u along the parent's rotated axes and turned by
    /// a small θ about the parent's y feels k_k u_k and k_ry sin θ.
    #[test]
    fn measures_are_offsets_and_rotations_in_the_parent_axes() {
        let parent_axes = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 0.5).into_inner();
        let u = Vector3::new(0.01, -0.02, 0.005);
        let theta = 0.02;
        let turn = nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), theta).into_inner();
        let i = Endpoint::Ground {
            point: Vector3::new(1.0, 2.0, 3.0),
            axes: parent_axes,
        };
        let j = Endpoint::Ground {
            point: Vector3::new(1.0, 2.0, 3.0) + parent_axes * u,
            axes: parent_axes * turn,
        };
        let s = measures(&i, &j, &[], &[], &[], false);
        for k in 0..3 {
            assert!((s[k].value - u[k]).abs() < 1e-14, "{k}");
        }
        assert!(s[3].value.abs() < 1e-14 && s[5].value.abs() < 1e-14);
        assert!((s[4].value - theta.sin()).abs() < 1e-14);
        let stiffness = [10.0, 20.0, 30.0, 1.0, 2.0, 3.0];
        let force = translational_force(&i, &j, &[], &[], (&stiffness, &[0.0; 6]));
        let expected = -(parent_axes * Vector3::new(10.0 * u[0], 20.0 * u[1], 30.0 * u[2]));
        assert!((force - expected).norm() < 1e-12);
    }
}
