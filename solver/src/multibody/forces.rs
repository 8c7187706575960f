//! Force elements between joint endpoints (ground, rigid bodies, ANCF nodes).
//!
//! - Linear spring–damper: d = p_j − p_i, ℓ = |d|, n = d/ℓ, ℓ̇ = n·(ṗ_j − ṗ_i);
//!   tension f = k(ℓ − ℓ₀) + c ℓ̇ acts as +f n on i and −f n on j, i.e.
//!   Q = f (∂p_i/∂q − ∂p_j/∂q)ᵀ n.
//! - Torsional spring–damper about the axis z_i of a joint frame: φ = atan2((x_i × x_j)·z_i,
//!   x_i·x_j), φ̇ = (ω_j − ω_i)·z_i; torque τ = −k(φ − φ₀) − c φ̇ acts as +τ z_i on j and
//!   −τ z_i on i; on a body a world torque T enters as Q_θ = 2ḠᵀAᵀT.

use super::joints::{endpoint_axis, endpoint_point, Endpoint};
use super::rigid::{g_bar, rotation};
use nalgebra::{Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// Force element kinds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ForceKind {
    Linear {
        stiffness: f64,
        damping: f64,
        free_length: f64,
    },
    Torsional {
        stiffness: f64,
        damping: f64,
        angle0: f64,
    },
}

/// A force element between two endpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceElement {
    pub name: String,
    pub kind: ForceKind,
    pub i: Endpoint,
    pub j: Endpoint,
}

fn body_world_angular_velocity(e: &Endpoint, q: &[f64], v: &[f64]) -> Vector3<f64> {
    match e {
        Endpoint::Body { first, .. } => {
            let t = Vector4::from_column_slice(&q[first + 3..first + 7]);
            let td = Vector4::from_column_slice(&v[first + 3..first + 7]);
            rotation(&t) * (2.0 * g_bar(&t) * td)
        }
        _ => Vector3::zeros(),
    }
}

fn add_torque(e: &Endpoint, q: &[f64], torque: &Vector3<f64>, out: &mut [f64]) {
    if let Endpoint::Body { first, .. } = e {
        let t = Vector4::from_column_slice(&q[first + 3..first + 7]);
        let qt = 2.0 * g_bar(&t).transpose() * (rotation(&t).transpose() * torque);
        for k in 0..4 {
            out[first + 3 + k] += qt[k];
        }
    }
}

/// Relative rotation φ = atan2((x_i × x_j)·z_i, x_i·x_j) about z_i and the axis z_i.
fn torsion_angle(i: &Endpoint, j: &Endpoint, q: &[f64], v: &[f64]) -> (f64, Vector3<f64>) {
    let (xi, zi) = (
        endpoint_axis(i, q, v, 0).value,
        endpoint_axis(i, q, v, 2).value,
    );
    let xj = endpoint_axis(j, q, v, 0).value;
    (xi.cross(&xj).dot(&zi).atan2(xi.dot(&xj)), zi)
}

impl ForceElement {
    /// Adds the generalized forces (system coordinates) at q, v to `out`.
    pub fn add_forces(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        match self.kind {
            ForceKind::Linear {
                stiffness,
                damping,
                free_length,
            } => {
                let (pi, pj) = (endpoint_point(&self.i, q, v), endpoint_point(&self.j, q, v));
                let d = pj.value - pi.value;
                let l = d.norm();
                if l == 0.0 {
                    return;
                }
                let n = d / l;
                let f = stiffness * (l - free_length) + damping * n.dot(&(pj.rate - pi.rate));
                for (c, col) in &pi.jac {
                    out[*c] += f * n.dot(col);
                }
                for (c, col) in &pj.jac {
                    out[*c] -= f * n.dot(col);
                }
            }
            ForceKind::Torsional {
                stiffness,
                damping,
                angle0,
            } => {
                let (phi, zi) = torsion_angle(&self.i, &self.j, q, v);
                let rate = (body_world_angular_velocity(&self.j, q, v)
                    - body_world_angular_velocity(&self.i, q, v))
                .dot(&zi);
                let tau = -stiffness * (phi - angle0) - damping * rate;
                add_torque(&self.j, q, &(tau * zi), out);
                add_torque(&self.i, q, &(-tau * zi), out);
            }
        }
    }

    /// Potential energy of the spring part (J).
    pub fn potential(&self, q: &[f64], v: &[f64]) -> f64 {
        match self.kind {
            ForceKind::Linear {
                stiffness,
                free_length,
                ..
            } => {
                let d = endpoint_point(&self.j, q, v).value - endpoint_point(&self.i, q, v).value;
                0.5 * stiffness * (d.norm() - free_length).powi(2)
            }
            ForceKind::Torsional {
                stiffness, angle0, ..
            } => {
                let (phi, _) = torsion_angle(&self.i, &self.j, q, v);
                0.5 * stiffness * (phi - angle0).powi(2)
            }
        }
    }
}
