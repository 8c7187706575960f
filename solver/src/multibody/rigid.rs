//! Rigid bodies in position + Euler-parameter coordinates q = [r (3), θ (4)].
//!
//! A = A(θ) is the rotation from the body frame to the world; ω' = 2Ḡθ̇ (body angular
//! velocity), Ḡ = [−θ₁ θ₀ θ₃ −θ₂; −θ₂ −θ₃ θ₀ θ₁; −θ₃ θ₂ −θ₁ θ₀]. From T = ½m ṙᵀṙ + 2θ̇ᵀḠᵀJ'Ḡθ̇
//! (J' the inertia about the centre of mass in the body frame) Lagrange's equations give
//! M = diag(m I, 4ḠᵀJ'Ḡ) and the quadratic-velocity force Q_v = [0; 8Ḡ̇ᵀJ'Ḡ̇θ] (Ḡ̇ = Ḡ(θ̇)).
//! A body force F (world) and torque M' (body) enter as [F; 2ḠᵀM']. The normalization
//! θᵀθ − 1 = 0 is a constraint of the system. Points: ∂(Aū)/∂θ = −2A[ū]×Ḡ.
//! (Shabana, Computational Dynamics, ch. 7; written here by hand.)

use super::rotation::{g_bar, rotation};
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// The inertia of a rigid body: m and J' about the centre of mass in the body frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidInertia {
    /// m (kg).
    pub mass: f64,
    /// J' about the centre of mass in the body frame (kg m²).
    pub inertia: Matrix3<f64>,
}

impl RigidInertia {
    /// Rotational mass block 4ḠᵀJ'Ḡ.
    pub fn rotational_mass(&self, t: &Vector4<f64>) -> Matrix4<f64> {
        let g = g_bar(t);
        4.0 * g.transpose() * self.inertia * g
    }

    /// Quadratic-velocity force on θ: 8Ḡ(θ̇)ᵀJ'Ḡ(θ̇)θ.
    pub fn quadratic_velocity(&self, t: &Vector4<f64>, td: &Vector4<f64>) -> Vector4<f64> {
        let gd = g_bar(td);
        8.0 * gd.transpose() * self.inertia * gd * t
    }

    /// Body angular velocity ω' = 2Ḡθ̇.
    pub fn angular_velocity_of(t: &Vector4<f64>, td: &Vector4<f64>) -> Vector3<f64> {
        2.0 * g_bar(t) * td
    }

    /// Kinetic energy ½m|ṙ|² + ½ω'ᵀJ'ω' at body coordinates q = [r, θ] and velocities v.
    pub fn kinetic_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let rd = Vector3::new(v[0], v[1], v[2]);
        let w = Self::angular_velocity_of(
            &Vector4::from_column_slice(&q[3..7]),
            &Vector4::from_column_slice(&v[3..7]),
        );
        0.5 * self.mass * rd.norm_squared() + 0.5 * w.dot(&(self.inertia * w))
    }

    /// The mass matrix diag(m I, 4ḠᵀJ'Ḡ) (row-major, 7 × 7) at q = [r, θ].
    pub fn mass_block(&self, q: &[f64]) -> Vec<f64> {
        let mr = self.rotational_mass(&Vector4::from_column_slice(&q[3..7]));
        (0..49)
            .map(|k| {
                let (i, j) = (k / 7, k % 7);
                match (i < 3, j < 3) {
                    (true, true) if i == j => self.mass,
                    (false, false) => mr[(i - 3, j - 3)],
                    _ => 0.0,
                }
            })
            .collect()
    }

    /// Angular momentum about the centre of mass in the world frame, A J' ω'.
    pub fn angular_momentum(&self, q: &[f64], v: &[f64]) -> Vector3<f64> {
        let t = Vector4::from_column_slice(&q[3..7]);
        let w = Self::angular_velocity_of(&t, &Vector4::from_column_slice(&v[3..7]));
        rotation(&t) * (self.inertia * w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multibody::rotation::g_bar;

    fn theta() -> Vector4<f64> {
        Vector4::new(0.7, -0.2, 0.5, 0.3).normalize()
    }

    #[test]
    fn angular_velocity_round_trips() {
        let t = theta();
        let w = Vector3::new(0.3, -1.2, 2.0);
        let td = 0.5 * g_bar(&t).transpose() * w;
        assert!((RigidInertia::angular_velocity_of(&t, &td) - w).amax() < 1e-14);
        assert!(t.dot(&td).abs() < 1e-15);
    }
}
