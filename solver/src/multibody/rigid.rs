//! Rigid bodies in position + Euler-parameter coordinates q = [r (3), θ (4)].
//!
//! A = A(θ) is the rotation from the body frame to the world; ω' = 2Ḡθ̇ (body angular
//! velocity), Ḡ = [−θ₁ θ₀ θ₃ −θ₂; −θ₂ −θ₃ θ₀ θ₁; −θ₃ θ₂ −θ₁ θ₀]. From T = ½m ṙᵀṙ + 2θ̇ᵀḠᵀJ'Ḡθ̇
//! (J' the inertia about the centre of mass in the body frame) Lagrange's equations give
//! M = diag(m I, 4ḠᵀJ'Ḡ) and the quadratic-velocity force Q_v = [0; 8Ḡ̇ᵀJ'Ḡ̇θ] (Ḡ̇ = Ḡ(θ̇)).
//! A body force F (world) and torque M' (body) enter as [F; 2ḠᵀM']. The normalization
//! θᵀθ − 1 = 0 is a constraint of the system. Points: ∂(Aū)/∂θ = −2A[ū]×Ḡ.
//!
//! Tangents, with Ḡ linear in its argument (Ḡ(θ) = Σθ_k Ḡ(e_k)) and A = B(θ, θ) bilinear:
//! ∂Q_v/∂θ = 8Ḡ(θ̇)ᵀJ'Ḡ(θ̇), column k of ∂Q_v/∂θ̇ = 8[Ḡ(e_k)ᵀJ'Ḡ(θ̇)θ + Ḡ(θ̇)ᵀJ'Ḡ(e_k)θ];
//! for a world torque M, column k of ∂(2ḠᵀAᵀM)/∂θ = 2Ḡ(e_k)ᵀAᵀM + 4ḠᵀB(θ, e_k)ᵀM; column k
//! of ∂(4ḠᵀJ'Ḡ a)/∂θ = 4[Ḡ(e_k)ᵀJ'Ḡa + ḠᵀJ'Ḡ(e_k)a].
//! (Shabana, Computational Dynamics, ch. 7; written here by hand.)

use super::rotation::{bilinear, g_bar, rotation};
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

    /// −∂/∂θ and −∂/∂θ̇ of the θ force 2ḠᵀAᵀM + Q_v, with M the world torque (module doc).
    pub fn force_tangent(
        &self,
        t: &Vector4<f64>,
        td: &Vector4<f64>,
        torque: &Vector3<f64>,
    ) -> (Matrix4<f64>, Matrix4<f64>) {
        let (g, gd) = (g_bar(t), g_bar(td));
        let j = self.inertia;
        let mut k = -8.0 * gd.transpose() * j * gd;
        let mut d = Matrix4::zeros();
        let torque_body = rotation(t).transpose() * torque;
        let jgdt = j * gd * t;
        for c in 0..4 {
            let e = Vector4::ith(c, 1.0);
            let ge = g_bar(&e);
            let dqv = 8.0 * (ge.transpose() * jgdt + gd.transpose() * (j * (ge * t)));
            d.set_column(c, &(-dqv));
            let dm = 2.0 * ge.transpose() * torque_body
                + 4.0 * g.transpose() * (bilinear(t, &e).transpose() * torque);
            let column = k.column(c) - dm;
            k.set_column(c, &column);
        }
        (k, d)
    }

    /// ∂(4ḠᵀJ'Ḡ a)/∂θ: the change of the rotational inertia force with θ at accelerations a.
    pub fn inertia_tangent(&self, t: &Vector4<f64>, a: &Vector4<f64>) -> Matrix4<f64> {
        let g = g_bar(t);
        let jga = self.inertia * (g * a);
        let gtj = g.transpose() * self.inertia;
        let mut out = Matrix4::zeros();
        for c in 0..4 {
            let ge = g_bar(&Vector4::ith(c, 1.0));
            out.set_column(c, &(4.0 * (ge.transpose() * jga + gtj * (ge * a))));
        }
        out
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

    fn body() -> RigidInertia {
        RigidInertia {
            mass: 3.0,
            inertia: Matrix3::new(2.0, 0.3, -0.2, 0.3, 1.5, 0.1, -0.2, 0.1, 0.9),
        }
    }

    /// The θ-force and inertia tangents against central differences (h = 1e-6: truncation
    /// and round-off both below 1e-8 on entries of order 10).
    #[test]
    fn tangents_match_finite_differences() {
        let (b, t) = (body(), theta());
        let td = Vector4::new(0.3, -0.5, 0.2, 0.7);
        let m = Vector3::new(0.4, -1.1, 0.6);
        let a = Vector4::new(-0.2, 0.9, 0.4, -0.6);
        let force = |t: &Vector4<f64>, td: &Vector4<f64>| {
            2.0 * g_bar(t).transpose() * (rotation(t).transpose() * m) + b.quadratic_velocity(t, td)
        };
        let (k, d) = b.force_tangent(&t, &td, &m);
        let inertia = b.inertia_tangent(&t, &a);
        let h = 1e-6;
        for c in 0..4 {
            let e = Vector4::ith(c, h);
            let fk = -(force(&(t + e), &td) - force(&(t - e), &td)) / (2.0 * h);
            let fd = -(force(&t, &(td + e)) - force(&t, &(td - e))) / (2.0 * h);
            let fm =
                (b.rotational_mass(&(t + e)) * a - b.rotational_mass(&(t - e)) * a) / (2.0 * h);
            assert!((k.column(c) - fk).amax() < 1e-8, "K column {c}");
            assert!((d.column(c) - fd).amax() < 1e-8, "D column {c}");
            assert!((inertia.column(c) - fm).amax() < 1e-8, "inertia column {c}");
        }
        assert!(k.amax() > 1.0 && d.amax() > 1.0 && inertia.amax() > 1.0);
    }
}
