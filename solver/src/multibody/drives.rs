//! Driving torques on joints: a moment τ(t) about the axis z_i of a joint's parent frame,
//! acting on the child end relative to the parent (a wheel driven against its carrier).
//!
//! Its virtual work is τ δφ, φ the relative rotation of x_j about z_i
//! ([`super::forces::torsion_angle`]), so the generalized force is Q = τ (∂φ/∂q)ᵀ, exact for
//! any endpoint with axes (rigid bodies, ANCF reference-node frames, FFR mesh nodes) and
//! with +τ on the child and −τ on the parent by construction. τ does not depend on q or q̇,
//! so the tangent is −∂Q/∂q = −τ ∂²φ/∂q² and −∂Q/∂q̇ = 0. In statics a drive holds its
//! value at t = 0 (times the load factor), as motors hold their angle at t = 0.

use super::forces::{torsion_angle, torsion_coordinates, torsion_hessian};
use super::joints::Endpoint;
use super::system::Loading;
use crate::time_function::TimeFunction;
use serde::{Deserialize, Serialize};

/// A time-profiled torque about a joint's axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Drive {
    pub name: String,
    /// The joint it acts through (for reports).
    pub joint: String,
    /// Peak torque τ₀ (N m); τ(t) = τ₀ f(t).
    pub torque: f64,
    pub function: TimeFunction,
    /// The joint's parent end (its z axis is the drive axis) and child end.
    pub i: Endpoint,
    pub j: Endpoint,
}

impl Drive {
    /// τ (N m) under `loading`.
    pub fn moment(&self, loading: Loading) -> f64 {
        match loading {
            Loading::At(t) => self.torque * self.function.value(t),
            Loading::Static(s) => s * self.torque * self.function.value(0.0),
        }
    }

    /// The system coordinates the drive's force depends on (sorted).
    pub fn coordinates(&self, q: &[f64], v: &[f64]) -> Vec<usize> {
        torsion_coordinates(&self.i, &self.j, q, v)
    }

    /// Adds Q = τ (∂φ/∂q)ᵀ (system coordinates) to `out`.
    pub fn add_forces(&self, q: &[f64], v: &[f64], loading: Loading, out: &mut [f64]) {
        let tau = self.moment(loading);
        if tau == 0.0 {
            return;
        }
        let (_, gradient) = torsion_angle(&self.i, &self.j, q, v);
        for (k, g) in gradient {
            out[k] += tau * g;
        }
    }

    /// −∂Q/∂q on `coordinates` (sorted; row-major n × n): −τ ∂²φ/∂q².
    pub fn tangent(
        &self,
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
        loading: Loading,
    ) -> Vec<f64> {
        let tau = self.moment(loading);
        let n = coordinates.len();
        if tau == 0.0 {
            return vec![0.0; n * n];
        }
        let (_, _, h) = torsion_hessian(&self.i, &self.j, q, v, coordinates);
        h.iter().map(|x| -tau * x).collect()
    }

    /// The relative angle φ (rad) and rate φ̇ (rad/s) of the driven joint.
    pub fn angle(&self, q: &[f64], v: &[f64]) -> (f64, f64) {
        let (phi, gradient) = torsion_angle(&self.i, &self.j, q, v);
        (phi, gradient.iter().map(|&(k, g)| g * v[k]).sum())
    }
}
