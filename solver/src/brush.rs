//! Brush-type rigid tire (thesis §5.4.2: the HMMWV's brush model). The classic isotropic
//! brush model with a parabolic contact pressure (Pacejka, Tire and Vehicle Dynamics,
//! 3rd ed., §3.2: combined theoretical slip, friction saturation), on a rigid wheel body
//! with one contact point under the wheel centre. Written here by hand.
//!
//! Wheel body: R, Euler parameters θ, A = B(θ, θ) ([`crate::multibody::rotation`]); centre
//! C = R + A ū_c, spin axis a = A ā, unloaded radius r. Against the ground point g with
//! outward normal n nearest to C (held fixed in the derivatives, as in [`crate::contact`]):
//! - the wheel-plane direction to the ground w = −n_⊥/‖n_⊥‖, n_⊥ = n − (n·a)a; the contact
//!   point P = C + r w; the radial deflection δ = (g − C)·n + r‖n_⊥‖ and its rate δ̇;
//! - the normal force F_z = k δ + c δ̇ while δ > 0, never pulling;
//! - the slip velocity of the wheel's material point at P, V_s = (I − n nᵀ) v_P with
//!   v_P = Ṙ + Ȧ ū_P, ū_P = Aᵀ(P − R); the rolling speed V_r = (Ċ − v_P)·e_x along the
//!   heading e_x = a × n/‖a × n‖; the theoretical slip σ = V_s/√(V_r² + v_ε²) (the low-speed
//!   speed v_ε keeps it finite at standstill: below it the force is a viscous
//!   C σ ≈ C V_s/v_ε);
//! - with θ_b = C/(3 μ F_z) (C the slip stiffness, N per unit slip) and u = θ_b ‖σ‖, the
//!   brush force F = μ F_z (1 − (1 − u)³) for u < 1 and μ F_z beyond (full sliding), along −σ:
//!   F_t = −μ F_z h σ, h = θ_b (3 − 3u + u²) (u < 1), 1/‖σ‖ (u ≥ 1); at small slip F_t = −C σ.
//!
//! The force f = F_z n + F_t acts on the wheel's material point at P: Q = [f; (∂(Aū)/∂θ)ᵀ f]
//! at ū = ū_P. In statics (no velocities) the tire neither slides nor rolls (a parked
//! vehicle: a free-rolling one on one-point tires has a neutral rolling mode and no unique
//! equilibrium, and one point force cannot hold both the wheel's spin and its travel). So
//! the brush is split in two halves, each with half of C and half of F_z (the same θ_b), on
//! the stick law of [`crate::contact`]: one on the material point ū₀ that started at the
//! contact point P₀, σ₁ = (I − n nᵀ)(R + A ū₀ − P₀)/u_s, acting there, one on the wheel
//! centre, σ₂ = (I − n nᵀ)(C − C₀)/u_s, acting at ū_c; and F_z = k δ.
//!
//! The tangent K = −∂Q/∂q, D = −∂Q/∂q̇ is exact: Q is evaluated once more on forward-mode
//! dual numbers (the `hyperdual` crate) over the wheel's 7 coordinates and 7 rates.

use crate::contact::{Ground, GroundPoint};
use crate::multibody::rotation::bilinear;
use nalgebra::{Scalar, Vector3, Vector4};
use num_traits::Float;
use serde::{Deserialize, Serialize};

/// A brush tire on a rigid wheel body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BrushTire {
    pub name: String,
    /// The wheel body.
    pub body: usize,
    /// Index into the system's grounds.
    pub ground: usize,
    /// ū_c: the wheel centre in the body frame (m).
    pub centre: Vector3<f64>,
    /// ā: the spin axis in the body frame (unit).
    pub axis: Vector3<f64>,
    /// r: unloaded radius (m).
    pub radius: f64,
    /// k (N/m).
    pub radial_stiffness: f64,
    /// c (N s/m).
    pub radial_damping: f64,
    /// μ.
    pub friction: f64,
    /// C (N per unit slip).
    pub slip_stiffness: f64,
    /// v_ε (m/s).
    pub low_speed: f64,
    /// u_s (m), statics.
    pub stick_length: f64,
}

/// Where the tire is evaluated: in time, or in statics from its start (the wheel's start
/// coordinates).
#[derive(Debug, Clone, Copy)]
pub enum BrushRegime<'a> {
    Dynamic,
    Static { start: &'a [f64; 7] },
}

/// What the tire carries at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrushContact {
    /// Q over the wheel's coordinates (R, θ).
    pub force: [f64; 7],
    /// f (world, N) at the contact point.
    pub world_force: Vector3<f64>,
    pub point: Vector3<f64>,
    pub deflection: f64,
    pub normal_force: f64,
    /// ‖σ‖.
    pub slip: f64,
}

/// The exact tangent over the wheel's coordinates: K = −∂Q/∂q, D = −∂Q/∂q̇ (row-major 7 × 7).
#[derive(Debug, Clone, PartialEq)]
pub struct BrushTangent {
    pub stiffness: [f64; 49],
    pub damping: [f64; 49],
}

type Dual = hyperdual::Hyperdual<f64, 15>;

/// The scalars the tire law is written over: f64 and its dual numbers.
pub trait Real:
    Scalar
    + Float
    + std::ops::AddAssign
    + std::ops::SubAssign
    + std::ops::MulAssign
    + std::ops::DivAssign
{
}

impl<T> Real for T where
    T: Scalar
        + Float
        + std::ops::AddAssign
        + std::ops::SubAssign
        + std::ops::MulAssign
        + std::ops::DivAssign
{
}

/// The real part.
fn re<T: Real>(x: T) -> f64 {
    num_traits::ToPrimitive::to_f64(&x).unwrap_or(f64::NAN)
}

fn c<T: Real>(x: f64) -> T {
    T::from(x).expect("a float")
}

fn lift<T: Real>(v: &Vector3<f64>) -> Vector3<T> {
    Vector3::new(c(v[0]), c(v[1]), c(v[2]))
}

/// ‖v‖ (nalgebra's needs a complex field, which dual numbers are not).
fn norm<T: Real>(v: &Vector3<T>) -> T {
    v.dot(v).sqrt()
}

/// Q and the contact data, over f64 or dual numbers.
struct Evaluated<T: Scalar> {
    force: [T; 7],
    world_force: Vector3<T>,
    point: Vector3<T>,
    deflection: T,
    normal_force: T,
    slip: T,
}

/// The contact point of the wheel at coordinates q against the frozen ground point.
struct Geometry<T: Scalar> {
    point: Vector3<T>,
    deflection: T,
}

impl BrushTire {
    fn geometry<T: Real>(&self, q: &[T], ground: &GroundPoint) -> Option<Geometry<T>> {
        let r = Vector3::new(q[0], q[1], q[2]);
        let t = Vector4::new(q[3], q[4], q[5], q[6]);
        let a_mat = bilinear(&t, &t);
        let centre = r + a_mat * lift::<T>(&self.centre);
        let axis = a_mat * lift::<T>(&self.axis);
        let n = lift::<T>(&ground.normal);
        let n_perp = n - axis * n.dot(&axis);
        let s_perp = norm(&n_perp);
        if re(s_perp) < 1e-9 {
            return None; // The wheel lies flat on the ground.
        }
        let radius: T = c(self.radius);
        let point = centre - n_perp * (radius / s_perp);
        let deflection = (lift::<T>(&ground.point) - centre).dot(&n) + radius * s_perp;
        Some(Geometry { point, deflection })
    }

    /// Q over (R, θ) from the wheel's 7 coordinates and 7 rates `x`, with the contact data.
    fn evaluate<T: Real>(
        &self,
        x: &[T; 14],
        ground: &GroundPoint,
        regime: BrushRegime,
    ) -> Option<Evaluated<T>> {
        let (q, v) = x.split_at(7);
        let geo = self.geometry(q, ground)?;
        if re(geo.deflection) <= 0.0 {
            return None;
        }
        let r = Vector3::new(q[0], q[1], q[2]);
        let t = Vector4::new(q[3], q[4], q[5], q[6]);
        let rd = Vector3::new(v[0], v[1], v[2]);
        let td = Vector4::new(v[3], v[4], v[5], v[6]);
        let a_mat = bilinear(&t, &t);
        let a_rate = bilinear(&t, &td) * c::<T>(2.0);
        let n = lift::<T>(&ground.normal);
        let body_point = a_mat.transpose() * (geo.point - r);
        let tangential = |u: Vector3<T>| u - n * u.dot(&n);
        let centre_body = lift::<T>(&self.centre);
        // The brush's share, its slip and the body point it acts at.
        let (normal_force, brushes) = match regime {
            BrushRegime::Dynamic => {
                // δ̇ = −Ċ·n + r d‖n_⊥‖/dt, d‖n_⊥‖/dt = −(n·a)(n·ȧ)/‖n_⊥‖ (fixed ground).
                let axis = a_mat * lift::<T>(&self.axis);
                let axis_rate = a_rate * lift::<T>(&self.axis);
                let centre_rate = rd + a_rate * centre_body;
                let n_perp = n - axis * n.dot(&axis);
                let s_perp = norm(&n_perp);
                let rate = -centre_rate.dot(&n)
                    - c::<T>(self.radius) * n.dot(&axis) * n.dot(&axis_rate) / s_perp;
                let f_n = c::<T>(self.radial_stiffness) * geo.deflection
                    + c::<T>(self.radial_damping) * rate;
                let v_point = rd + a_rate * body_point;
                let heading = axis.cross(&n);
                let heading = heading * norm(&heading).recip();
                let rolling = (centre_rate - v_point).dot(&heading);
                let low: T = c(self.low_speed);
                let denom = (rolling * rolling + low * low).sqrt();
                let slip = tangential(v_point) * denom.recip();
                (f_n, vec![(c::<T>(1.0), slip, body_point)])
            }
            BrushRegime::Static { start } => {
                // Half the brush on the material point that started at the contact point,
                // half on the wheel centre: a parked wheel neither slides nor rolls.
                let f_n = c::<T>(self.radial_stiffness) * geo.deflection;
                let s: [f64; 7] = *start;
                let start_geo = self.geometry(&s, ground)?;
                let (r0, t0) = (
                    Vector3::new(s[0], s[1], s[2]),
                    Vector4::new(s[3], s[4], s[5], s[6]),
                );
                let a0 = bilinear(&t0, &t0);
                let u0 = lift::<T>(&(a0.transpose() * (start_geo.point - r0)));
                let material = r + a_mat * u0 - lift::<T>(&start_geo.point);
                let centre = r + a_mat * centre_body - lift::<T>(&(r0 + a0 * self.centre));
                let us: T = c(self.stick_length);
                let half: T = c(0.5);
                (
                    f_n,
                    vec![
                        (half, tangential(material) * us.recip(), u0),
                        (half, tangential(centre) * us.recip(), centre_body),
                    ],
                )
            }
        };
        if re(normal_force) <= 0.0 {
            return None;
        }
        let mut out = [c::<T>(0.0); 7];
        // Q = [f; (∂(Aū)/∂θ)ᵀ f] of a force f at body point ū: (∂(Aū)/∂θ_k) = 2B(θ, e_k)ū.
        let mut apply = |f: &Vector3<T>, u: &Vector3<T>| {
            for a in 0..3 {
                out[a] += f[a];
            }
            for k in 0..4 {
                let mut e = Vector4::repeat(c::<T>(0.0));
                e[k] = c(1.0);
                let column = bilinear(&t, &e) * *u * c::<T>(2.0);
                out[3 + k] += column.dot(f);
            }
        };
        let normal = n * normal_force;
        apply(&normal, &body_point);
        let mut f = normal;
        let mut largest_slip = c::<T>(0.0);
        for (share, slip, u) in brushes {
            let s = norm(&slip);
            if re(s) > re(largest_slip) {
                largest_slip = s;
            }
            if self.friction <= 0.0 || self.slip_stiffness <= 0.0 {
                continue;
            }
            let mu: T = c(self.friction);
            let load = share * normal_force;
            let theta = c::<T>(self.slip_stiffness) * share / (c::<T>(3.0) * mu * load);
            let uu = theta * s;
            let h = if re(s) < 1e-300 {
                c::<T>(3.0) * theta
            } else if re(uu) < 1.0 {
                theta * (c::<T>(3.0) - c::<T>(3.0) * uu + uu * uu)
            } else {
                s.recip()
            };
            let ft = slip * -(mu * load * h);
            apply(&ft, &u);
            f += ft;
        }
        let s = largest_slip;
        Some(Evaluated {
            force: out,
            world_force: f,
            point: geo.point,
            deflection: geo.deflection,
            normal_force,
            slip: s,
        })
    }

    /// The ground point under the wheel centre at coordinates `q` (7 values).
    pub fn ground_point(&self, ground: &Ground, q: &[f64]) -> GroundPoint {
        let t = Vector4::new(q[3], q[4], q[5], q[6]);
        let centre = Vector3::new(q[0], q[1], q[2]) + bilinear(&t, &t) * self.centre;
        ground.closest(&centre)
    }

    /// The tire's contact at wheel coordinates `q` and rates `v` (7 values each); None while
    /// it is clear of the ground.
    pub fn contact(
        &self,
        ground: &Ground,
        q: &[f64],
        v: &[f64],
        regime: BrushRegime,
    ) -> Option<BrushContact> {
        let gp = self.ground_point(ground, q);
        let mut x = [0.0; 14];
        x[..7].copy_from_slice(&q[..7]);
        x[7..].copy_from_slice(&v[..7]);
        let e = self.evaluate(&x, &gp, regime)?;
        Some(BrushContact {
            force: e.force,
            world_force: e.world_force,
            point: e.point,
            deflection: e.deflection,
            normal_force: e.normal_force,
            slip: e.slip,
        })
    }

    /// K and D at wheel coordinates `q` and rates `v` (zero while clear).
    pub fn tangent(
        &self,
        ground: &Ground,
        q: &[f64],
        v: &[f64],
        regime: BrushRegime,
    ) -> BrushTangent {
        let gp = self.ground_point(ground, q);
        let mut x = [Dual::from(0.0); 14];
        for (i, xi) in x.iter_mut().enumerate() {
            let mut d = Dual::from(if i < 7 { q[i] } else { v[i - 7] });
            d[i + 1] = 1.0;
            *xi = d;
        }
        let mut out = BrushTangent {
            stiffness: [0.0; 49],
            damping: [0.0; 49],
        };
        if let Some(e) = self.evaluate(&x, &gp, regime) {
            for (row, fq) in e.force.iter().enumerate() {
                for col in 0..7 {
                    out.stiffness[row * 7 + col] = -fq[col + 1];
                    out.damping[row * 7 + col] = -fq[col + 8];
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RADIUS: f64 = 0.3;

    fn tire() -> BrushTire {
        BrushTire {
            name: "t".into(),
            body: 0,
            ground: 0,
            centre: Vector3::zeros(),
            axis: Vector3::y(),
            radius: RADIUS,
            radial_stiffness: 2e5,
            radial_damping: 3e3,
            friction: 0.8,
            slip_stiffness: 5e4,
            low_speed: 0.05,
            stick_length: 1e-3,
        }
    }

    fn floor() -> Ground {
        Ground::Plane {
            point: Vector3::zeros(),
            normal: Vector3::z(),
        }
    }

    /// The wheel upright at height r − δ, moving at (V, 0, ż) and spinning at Ω about +y
    /// (identity Euler parameters: ω = 2 θ̇[1..4]).
    fn upright(deflection: f64, speed: f64, sink: f64, spin: f64) -> ([f64; 7], [f64; 7]) {
        (
            [0.0, 0.0, RADIUS - deflection, 1.0, 0.0, 0.0, 0.0],
            [speed, 0.0, sink, 0.0, 0.0, 0.5 * spin, 0.0],
        )
    }

    /// The classic brush model on an upright wheel in pure longitudinal slip: slip velocity
    /// V − Ω r at the contact point, rolling speed Ω r, σ = (V − Ωr)/√((Ωr)² + v_ε²),
    /// F_z = k δ + c (−ż), F_x = −sign(σ) μ F_z (1 − (1 − u)³) with u = C|σ|/(3 μ F_z) below
    /// full sliding (u < 1) and −sign(σ) μ F_z above; the force's power on the generalized
    /// rates equals f·v_P.
    #[test]
    fn longitudinal_slip_follows_the_brush_formula() {
        let t = tire();
        let (k, c, mu, cs, low) = (2e5, 3e3, 0.8, 5e4, 0.05);
        for (speed, spin_speed, sink) in [(10.0, 9.9, 0.0), (10.0, 9.0, -0.1), (5.0, 5.02, 0.05)] {
            let deflection = 0.01;
            let (q, v) = upright(deflection, speed, sink, spin_speed / RADIUS);
            let got = t.contact(&floor(), &q, &v, BrushRegime::Dynamic).unwrap();
            let f_z = k * deflection - c * sink;
            let sigma = (speed - spin_speed) / (spin_speed * spin_speed + low * low).sqrt();
            let u = cs * sigma.abs() / (3.0 * mu * f_z);
            let magnitude = if u < 1.0 {
                1.0 - (1.0 - u).powi(3)
            } else {
                1.0
            };
            let f_x = -sigma.signum() * mu * f_z * magnitude;
            assert!(
                (got.normal_force - f_z).abs() < 1e-9 * f_z,
                "{} vs {f_z}",
                got.normal_force
            );
            assert!(
                (got.world_force[0] - f_x).abs() < 1e-9 * f_z,
                "{} vs {f_x}",
                got.world_force[0]
            );
            assert!(got.world_force[1].abs() < 1e-12 * f_z);
            assert!((got.point - Vector3::new(0.0, 0.0, -deflection)).norm() < 1e-14);
            let v_point = Vector3::new(speed - spin_speed, 0.0, sink);
            let power: f64 = got.force.iter().zip(&v).map(|(f, x)| f * x).sum();
            assert!((power - got.world_force.dot(&v_point)).abs() < 1e-9 * f_z);
        }
        assert!(t
            .contact(
                &floor(),
                &upright(-0.001, 1.0, 0.0, 1.0).0,
                &[0.0; 7],
                BrushRegime::Dynamic
            )
            .is_none());
    }

    /// K and D from the dual numbers against central differences of Q, on a tilted, spinning,
    /// sliding wheel (combined slip, camber), in both regimes and beyond full sliding.
    #[test]
    fn tangent_matches_finite_differences() {
        let t = tire();
        let ground = floor();
        let tilt = crate::multibody::rotation::from_rotation(
            nalgebra::Rotation3::from_euler_angles(0.05, 0.02, 0.3).matrix(),
        );
        let q = [
            0.01,
            -0.02,
            RADIUS - 0.012,
            tilt[0],
            tilt[1],
            tilt[2],
            tilt[3],
        ];
        let start = [0.0, 0.0, RADIUS - 0.01, 1.0, 0.0, 0.0, 0.0];
        for (v, regime) in [
            ([3.0, 0.4, -0.05, 0.1, -0.3, 4.5, 0.2], BrushRegime::Dynamic),
            ([3.0, 2.4, -0.05, 0.1, -0.3, 1.5, 0.2], BrushRegime::Dynamic),
            ([0.0; 7], BrushRegime::Static { start: &start }),
        ] {
            let tan = t.tangent(&ground, &q, &v, regime);
            let force =
                |q: &[f64; 7], v: &[f64; 7]| t.contact(&ground, q, v, regime).unwrap().force;
            let mut worst = 0.0f64;
            let largest = tan
                .stiffness
                .iter()
                .chain(&tan.damping)
                .fold(0.0f64, |a, x| a.max(x.abs()));
            for col in 0..14 {
                let h = 1e-7;
                let (mut qp, mut qm, mut vp, mut vm) = (q, q, v, v);
                if col < 7 {
                    qp[col] += h;
                    qm[col] -= h;
                } else {
                    vp[col - 7] += h;
                    vm[col - 7] -= h;
                }
                let (fp, fm) = (force(&qp, &vp), force(&qm, &vm));
                for row in 0..7 {
                    let fd = -(fp[row] - fm[row]) / (2.0 * h);
                    let exact = if col < 7 {
                        tan.stiffness[row * 7 + col]
                    } else {
                        tan.damping[row * 7 + col - 7]
                    };
                    worst = worst.max((fd - exact).abs());
                }
            }
            assert!(worst < 1e-6 * largest, "{worst:.3e} of {largest:.3e}");
        }
    }
}
