//! Rigid bodies in position + Euler-parameter coordinates q = [r (3), θ (4)].
//!
//! A = A(θ) is the rotation from the body frame to the world; ω' = 2Ḡθ̇ (body angular
//! velocity), Ḡ = [−θ₁ θ₀ θ₃ −θ₂; −θ₂ −θ₃ θ₀ θ₁; −θ₃ θ₂ −θ₁ θ₀]. From T = ½m ṙᵀṙ + 2θ̇ᵀḠᵀJ'Ḡθ̇
//! (J' the inertia about the centre of mass in the body frame) Lagrange's equations give
//! M = diag(m I, 4ḠᵀJ'Ḡ) and the quadratic-velocity force Q_v = [0; 8Ḡ̇ᵀJ'Ḡ̇θ] (Ḡ̇ = Ḡ(θ̇)).
//! A body force F (world) and torque M' (body) enter as [F; 2ḠᵀM']. The normalization
//! θᵀθ − 1 = 0 is a constraint of the system. Points: ∂(Aū)/∂θ = −2A[ū]×Ḡ.
//! (Shabana, Computational Dynamics, ch. 7; written here by hand.)

use super::rotation::{from_rotation, g_bar, rotation};
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// A body: rigid (inertia about its centre of mass, initial pose and twist), or with
/// `flexible` an FFR body ([`super::ffr`]) whose `position` is its frame origin and whose
/// coordinates go on with its N modal coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidBody {
    pub name: String,
    /// m (kg).
    pub mass: f64,
    /// J' about the centre of mass in the body frame (kg m²).
    pub inertia: Matrix3<f64>,
    /// Initial centre-of-mass position (m).
    pub position: Vector3<f64>,
    /// Initial orientation A₀ (body → world).
    pub orientation: Matrix3<f64>,
    /// Initial velocity of the centre of mass (m/s).
    pub velocity: Vector3<f64>,
    /// Initial angular velocity in the body frame ω' (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// FFR modal description (None: rigid).
    #[serde(default)]
    pub flexible: Option<super::ffr::ModalBody>,
}

impl RigidBody {
    /// Number of coordinates: 7, plus the modal coordinates of an FFR body.
    pub fn coordinate_count(&self) -> usize {
        7 + self.flexible.as_ref().map_or(0, |f| f.modes())
    }

    /// Initial coordinates [r, θ, (q_f = 0)] and velocities [ṙ, θ̇, (0)] (θ̇ = ½Ḡᵀω').
    pub fn initial_state(&self) -> (Vec<f64>, Vec<f64>) {
        let t = from_rotation(&self.orientation);
        let td = 0.5 * g_bar(&t).transpose() * self.angular_velocity;
        let mut q = vec![0.0; self.coordinate_count()];
        let mut v = vec![0.0; self.coordinate_count()];
        q[..3].copy_from_slice(self.position.as_slice());
        q[3..7].copy_from_slice(t.as_slice());
        v[..3].copy_from_slice(self.velocity.as_slice());
        v[3..7].copy_from_slice(td.as_slice());
        (q, v)
    }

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

    /// Kinetic energy ½m|ṙ|² + ½ω'ᵀJ'ω' at body coordinates q and velocities v (½vᵀMv for
    /// an FFR body).
    pub fn kinetic_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        if let Some(f) = &self.flexible {
            return f.kinetic_energy(q, v);
        }
        let rd = Vector3::new(v[0], v[1], v[2]);
        let w = Self::angular_velocity_of(
            &Vector4::from_column_slice(&q[3..7]),
            &Vector4::from_column_slice(&v[3..7]),
        );
        0.5 * self.mass * rd.norm_squared() + 0.5 * w.dot(&(self.inertia * w))
    }

    /// The body's mass matrix (row-major, size²) at its coordinates q.
    pub fn mass_block(&self, q: &[f64]) -> Vec<f64> {
        if let Some(f) = &self.flexible {
            let m = f.mass_matrix(q);
            let n = m.nrows();
            return (0..n * n).map(|k| m[(k / n, k % n)]).collect();
        }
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

    /// World centre of mass at body coordinates q.
    pub fn centre_of_mass(&self, q: &[f64]) -> Vector3<f64> {
        match &self.flexible {
            Some(f) => f.centre_of_mass(q),
            None => Vector3::from_column_slice(&q[..3]),
        }
    }

    /// Angular momentum about the centre of mass in the world frame, A J' ω'.
    pub fn angular_momentum(&self, q: &[f64], v: &[f64]) -> Vector3<f64> {
        if let Some(f) = &self.flexible {
            return f.angular_momentum(q, v);
        }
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
        assert!((RigidBody::angular_velocity_of(&t, &td) - w).amax() < 1e-14);
        assert!(t.dot(&td).abs() < 1e-15);
    }
}
