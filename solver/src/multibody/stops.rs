//! Joint stops: a joint's position limits (URDF `<limit lower upper>`) as one-sided
//! penalty spring–dampers on its coordinate s, the same law as the ground contact of
//! eq. 3. The coordinate is the relative rotation φ of the child's frame about the
//! parent's z ([`super::forces::torsion_angle`]) for a revolute joint, or the slide
//! s = e₂·(p_j − p_i) along it ([`super::bushing::slide`]) for a prismatic one, measured
//! from the assembled pose.
//!
//! Past a bound b (s > upper or s < lower) the penetration is δ = |s − b| and the stop
//! pushes back with f = max(0, k δ + c δ̇): a damper that only resists, never pulls. The
//! generalized load on s is τ = −k (s − b) − c ṡ while f > 0 and zero otherwise, so
//! Q = τ g with g = ∂s/∂q, the gradient of V = ½ k (s − b)², and the tangent while active is
//! −∂Q/∂q = (k g + c H q̇) gᵀ − τ H, −∂Q/∂q̇ = c g gᵀ (H = ∂²s/∂q²), zero inside the limits.
//! The project's own.

use super::bushing;
use super::forces::{torsion_coordinates, torsion_hessian};
use super::joints::Endpoint;
use serde::{Deserialize, Serialize};

/// The joint coordinate a stop acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopMeasure {
    /// Rotation of frame j about z_i (rad), in (−π, π].
    Angle,
    /// Slide of frame j's origin along z_i (m).
    Slide,
}

/// A stop's bounds (in the measure's unit) and its k (N/m or N m/rad) and c (N s/m or
/// N m s/rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StopLaw {
    pub measure: StopMeasure,
    pub lower: f64,
    pub upper: f64,
    pub stiffness: f64,
    pub damping: f64,
}

impl StopLaw {
    /// The bound the stop pushes against at s, ṡ, or None when it does not push.
    pub fn active_bound(&self, s: f64, rate: f64) -> Option<f64> {
        let (k, c) = (self.stiffness, self.damping);
        if s > self.upper && k * (s - self.upper) + c * rate > 0.0 {
            Some(self.upper)
        } else if s < self.lower && k * (self.lower - s) - c * rate > 0.0 {
            Some(self.lower)
        } else {
            None
        }
    }

    /// The coordinates the measure depends on (sorted).
    pub(crate) fn coordinates(
        &self,
        i: &Endpoint,
        j: &Endpoint,
        q: &[f64],
        v: &[f64],
    ) -> Vec<usize> {
        match self.measure {
            StopMeasure::Angle => torsion_coordinates(i, j, q, v),
            StopMeasure::Slide => bushing::slide_coordinates(i, j, q, v),
        }
    }

    /// s, ∂s/∂q on `coordinates` and, when `second`, ∂²s/∂q² (row-major).
    fn measure(
        &self,
        (i, j): (&Endpoint, &Endpoint),
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
        second: bool,
    ) -> (f64, Vec<f64>, Vec<f64>) {
        match self.measure {
            StopMeasure::Angle => torsion_hessian(i, j, q, v, coordinates),
            StopMeasure::Slide => bushing::slide(i, j, q, v, coordinates, second),
        }
    }

    /// The generalized forces on `coordinates` and, when `tangent`, −∂Q/∂q and −∂Q/∂q̇
    /// (row-major n × n; zero while the stop does not push, empty when not `tangent`).
    pub(crate) fn evaluate(
        &self,
        ends: (&Endpoint, &Endpoint),
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
        tangent: bool,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = coordinates.len();
        let (mut kt, mut dt) = if tangent {
            (vec![0.0; n * n], vec![0.0; n * n])
        } else {
            (Vec::new(), Vec::new())
        };
        let (s, g, h) = self.measure(ends, q, v, coordinates, tangent);
        let qdot: Vec<f64> = coordinates.iter().map(|&c| v[c]).collect();
        let rate: f64 = g.iter().zip(&qdot).map(|(a, b)| a * b).sum();
        let Some(bound) = self.active_bound(s, rate) else {
            return (vec![0.0; n], kt, dt);
        };
        let (k, c) = (self.stiffness, self.damping);
        let tau = -k * (s - bound) - c * rate;
        let force = g.iter().map(|x| tau * x).collect();
        if tangent {
            for b in 0..n {
                let h_rate: f64 = (0..n).map(|e| h[b * n + e] * qdot[e]).sum();
                let load_gradient = k * g[b] + c * h_rate;
                for a in 0..n {
                    kt[a * n + b] = load_gradient * g[a] - tau * h[a * n + b];
                    dt[a * n + b] = c * g[a] * g[b];
                }
            }
        }
        (force, kt, dt)
    }

    /// The load τ on the joint coordinate (N or N m; 0 inside the limits).
    pub(crate) fn load(&self, ends: (&Endpoint, &Endpoint), q: &[f64], v: &[f64]) -> f64 {
        let coordinates = self.coordinates(ends.0, ends.1, q, v);
        let (s, g, _) = self.measure(ends, q, v, &coordinates, false);
        let rate: f64 = coordinates.iter().zip(&g).map(|(&c, x)| v[c] * x).sum();
        self.active_bound(s, rate)
            .map_or(0.0, |b| -self.stiffness * (s - b) - self.damping * rate)
    }

    /// V = ½ k (s − b)² past a bound (J).
    pub(crate) fn potential(&self, ends: (&Endpoint, &Endpoint), q: &[f64], v: &[f64]) -> f64 {
        let coordinates = self.coordinates(ends.0, ends.1, q, v);
        let (s, _, _) = self.measure(ends, q, v, &coordinates, false);
        let past = (s - self.upper).max(0.0) + (s - self.lower).min(0.0);
        0.5 * self.stiffness * past * past
    }
}

#[cfg(test)]
mod tests {
    use super::super::forces::tests::{
        assert_forces_are_the_potential_gradient, assert_tangent_matches_differences,
    };
    use super::super::forces::{ForceElement, ForceKind};
    use super::super::joints::fixtures::{body_and_flexible_ends, two_body_state};
    use super::*;

    /// A stop between the fixture's tumbling body and FFR node, with its bounds set around
    /// the state's measure so that `side` (+1 upper, −1 lower) is penetrated by 0.05.
    fn stop(measure: StopMeasure, side: f64, damping: f64) -> (ForceElement, Vec<f64>, Vec<f64>) {
        let (q, v) = two_body_state(&[0.05, -0.02, 0.03], &[0.7, -0.4, 0.2]);
        let (i, j) = body_and_flexible_ends(3);
        let probe = StopLaw {
            measure,
            lower: -10.0,
            upper: 10.0,
            stiffness: 1.0,
            damping: 0.0,
        };
        let c = probe.coordinates(&i, &j, &q, &v);
        let (s, _, _) = probe.measure((&i, &j), &q, &v, &c, false);
        let (lower, upper) = if side > 0.0 {
            (s - 1.0, s - 0.05)
        } else {
            (s + 0.05, s + 1.0)
        };
        let law = StopLaw {
            measure,
            lower,
            upper,
            stiffness: 80.0,
            damping,
        };
        let e = ForceElement::new("stop", ForceKind::Stop(law), i, j);
        (e, q, v)
    }

    /// The analytic tangent of a damped stop pushing at either bound, for both measures,
    /// against central differences of its forces.
    #[test]
    fn tangent_matches_finite_differences() {
        for measure in [StopMeasure::Angle, StopMeasure::Slide] {
            for side in [1.0, -1.0] {
                let (e, q, v) = stop(measure, side, 0.01);
                assert_ne!(e.load(&q, &v), 0.0, "{measure:?} {side}");
                let coordinates = e.coordinates(&q, &v);
                assert_tangent_matches_differences(&e, &q, &v, coordinates);
            }
        }
    }

    /// Undamped, the forces are −∇V at either bound; inside the limits there are none.
    #[test]
    fn forces_are_the_potential_gradient_and_vanish_inside() {
        for measure in [StopMeasure::Angle, StopMeasure::Slide] {
            for side in [1.0, -1.0] {
                let (e, q, v) = stop(measure, side, 0.0);
                // ½ k δ² with δ = 0.05.
                assert!((e.potential(&q, &v) - 0.5 * 80.0 * 0.05 * 0.05).abs() < 1e-12);
                let f = assert_forces_are_the_potential_gradient(&e, &q, &v);
                assert!(f.iter().any(|x| x.abs() > 1e-3));
            }
            let (mut e, q, v) = stop(measure, 1.0, 0.0);
            if let ForceKind::Stop(law) = &mut e.kind {
                law.upper += 0.1;
            }
            let mut f = vec![0.0; q.len()];
            e.add_forces(&q, &v, &mut f);
            assert!(f.iter().all(|x| *x == 0.0) && e.potential(&q, &v) == 0.0);
        }
    }

    /// The damper resists but never pulls: leaving the bound faster than k δ / c, the stop
    /// lets go.
    #[test]
    fn the_damper_never_pulls() {
        let law = StopLaw {
            measure: StopMeasure::Angle,
            lower: -0.5,
            upper: 0.5,
            stiffness: 100.0,
            damping: 10.0,
        };
        // δ = 0.1 past the upper bound: k δ = 10, so leaving at ṡ < −1 lets go.
        assert_eq!(law.active_bound(0.6, -0.9), Some(0.5));
        assert_eq!(law.active_bound(0.6, -1.1), None);
        assert_eq!(law.active_bound(-0.6, 0.9), Some(-0.5));
        assert_eq!(law.active_bound(-0.6, 1.1), None);
        assert_eq!(law.active_bound(0.2, 5.0), None);
    }
}
