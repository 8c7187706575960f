//! The bodies of a system: rigid ([`super::rigid`], coordinates [r, θ]) and FFR
//! ([`super::ffr`], coordinates [r, θ, q_f]) are siblings with a common frame: a name, the
//! initial pose (for an FFR body, of its reference frame) and the initial twist.

use super::ffr::ModalBody;
use super::rigid::RigidInertia;
use super::rotation::{from_rotation, g_bar};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A rigid or FFR body with its initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Body {
    pub name: String,
    /// Initial position (m): the centre of mass of a rigid body, the frame origin of an FFR
    /// body.
    pub position: Vector3<f64>,
    /// Initial orientation A₀ (body → world).
    pub orientation: Matrix3<f64>,
    /// Initial velocity of `position` (m/s).
    pub velocity: Vector3<f64>,
    /// Initial angular velocity in the body frame ω' (rad/s).
    pub angular_velocity: Vector3<f64>,
    pub kind: BodyKind,
}

/// What a body is made of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum BodyKind {
    Rigid(RigidInertia),
    /// Floating frame of reference with N modal coordinates.
    Ffr(Box<ModalBody>),
}

impl Body {
    /// The modal description of an FFR body (None: rigid).
    pub fn modal(&self) -> Option<&ModalBody> {
        match &self.kind {
            BodyKind::Ffr(m) => Some(m.as_ref()),
            BodyKind::Rigid(_) => None,
        }
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        match &self.kind {
            BodyKind::Rigid(r) => r.mass,
            BodyKind::Ffr(m) => m.mass,
        }
    }

    /// Number of coordinates: 7, plus the modal coordinates of an FFR body.
    pub fn coordinate_count(&self) -> usize {
        7 + self.modal().map_or(0, |f| f.modes())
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

    /// Kinetic energy at body coordinates q and velocities v (J).
    pub fn kinetic_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        match &self.kind {
            BodyKind::Rigid(r) => r.kinetic_energy(q, v),
            BodyKind::Ffr(m) => m.kinetic_energy(q, v),
        }
    }

    /// The body's mass matrix (row-major, size²) at its coordinates q.
    pub fn mass_block(&self, q: &[f64]) -> Vec<f64> {
        match &self.kind {
            BodyKind::Rigid(r) => r.mass_block(q),
            BodyKind::Ffr(f) => {
                let m = f.mass_matrix(q);
                let n = m.nrows();
                (0..n * n).map(|k| m[(k / n, k % n)]).collect()
            }
        }
    }

    /// World centre of mass at body coordinates q.
    pub fn centre_of_mass(&self, q: &[f64]) -> Vector3<f64> {
        match &self.kind {
            BodyKind::Rigid(_) => Vector3::from_column_slice(&q[..3]),
            BodyKind::Ffr(f) => f.centre_of_mass(q),
        }
    }

    /// Angular momentum about the centre of mass in the world frame.
    pub fn angular_momentum(&self, q: &[f64], v: &[f64]) -> Vector3<f64> {
        match &self.kind {
            BodyKind::Rigid(r) => r.angular_momentum(q, v),
            BodyKind::Ffr(f) => f.angular_momentum(q, v),
        }
    }
}
