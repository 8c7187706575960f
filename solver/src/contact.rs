//! Ground contact by penalty with Coulomb friction (thesis §2.2.2, eq. 3; the belt-drive
//! model of Dufva et al. 2007). Written here by hand.
//!
//! A contact point p (velocity ṗ) against a ground with outward unit normal n at the ground
//! point r_g nearest to p penetrates by d = (r_g − p)·n, at the rate ḋ = −ṗ·n (a fixed
//! ground). While d > 0 it carries the normal force f_n = max(0, k_p d + c_p w(d) ḋ) along
//! n, never pulling, and the friction force
//!   f_t = −μ f_n g(‖v_t‖) v_t/‖v_t‖,  v_t = ṗ − (ṗ·n) n,
//!   g(s) = sin(π s / (2 v_s)) for s ≤ v_s, 1 above (eq. 3),
//! so f = f_n n + f_t. The damping weight w is 1 (the thesis' law) unless a ramp d_r > 0 is
//! given: then w(d) = 3x² − 2x³, x = d/d_r, below d_r, so the normal force starts from zero
//! at first touch instead of jumping to c_p ḋ (a jump that leaves an implicit step with no
//! root when a point enters the ground within it). The generalized force of a point p = S(x) e is Sᵀ f; of a point
//! p = R + A(θ)ū on a rigid body [f; (∂(Aū)/∂θ)ᵀ f].
//!
//! Derivatives of f, for the Newton matrix (P = I − n nᵀ, φ(v) = g(‖v‖) v/‖v‖,
//! k' = k_p + c_p w'(d) ḋ, c' = c_p w(d)):
//!   ∂f/∂p = −k' n nᵀ + μ k' φ nᵀ,
//!   ∂f/∂ṗ = −c' n nᵀ + μ c' φ nᵀ − μ f_n (∂φ/∂v) P,
//!   ∂φ/∂v = g'(s) t tᵀ + (g(s)/s)(I − t tᵀ), t = v/s, which tends to π/(2 v_s) I as s → 0.
//!
//! Statics has no velocities, so friction there is a stick law in the tangential
//! displacement u_t = P (p − p₀) from the point's start p₀: f_t = −μ f_n φ(u_t) with the
//! same smoothing over the stick length u_s in place of v_s, and f_n = k_p d. It holds a
//! resting point where it started (tangential stiffness μ f_n π/(2u_s) at u_t = 0) and caps
//! the tangential force at μ f_n, so a load beyond the friction limit has no static solution.
//! Its derivative is ∂f/∂p = −k_p n nᵀ + μ k_p φ nᵀ − μ f_n (∂φ/∂u) P.
//!
//! The normal is that of the plane or of the ground-mesh triangle nearest to p (closest
//! point by parry3d-f64 over the mesh's BVH), held fixed in the derivatives: they are exact
//! for a plane and inside a triangle, and miss only the turn of n across mesh edges.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The penalty and friction parameters of a contact set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// k_p (N/m).
    pub stiffness: f64,
    /// c_p (N s/m).
    pub damping: f64,
    /// μ (–).
    pub friction: f64,
    /// v_s (m/s).
    pub slip_velocity: f64,
    /// u_s (m): in statics, the tangential displacement from where a point started at which
    /// its friction reaches μ f_n (the stick law below).
    #[serde(default = "default_stick_length")]
    pub stick_length: f64,
    /// d_r (m): the penetration over which the damping ramps in; 0 for none.
    #[serde(default)]
    pub damping_ramp: f64,
}

impl ContactLaw {
    /// The damping weight w(d) and its derivative w'(d) at penetration d > 0.
    fn damping_weight(&self, d: f64) -> (f64, f64) {
        if self.damping_ramp <= 0.0 || d >= self.damping_ramp {
            return (1.0, 0.0);
        }
        let x = d / self.damping_ramp;
        (
            x * x * (3.0 - 2.0 * x),
            6.0 * x * (1.0 - x) / self.damping_ramp,
        )
    }
}

/// The default stick length u_s (m).
pub const DEFAULT_STICK_LENGTH: f64 = 1e-3;

fn default_stick_length() -> f64 {
    DEFAULT_STICK_LENGTH
}

/// A point that can touch the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ContactPoint {
    /// A point of a 3-D ANCF element at local coordinates (x, y, z): p = S(x) e.
    Element { element: usize, local: [f64; 3] },
    /// A body-fixed point ū of a rigid body: p = R + A(θ)ū.
    Body { body: usize, point: Vector3<f64> },
}

/// A named set of contact points against one ground with one law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactSet {
    pub name: String,
    /// Index into the system's grounds.
    pub ground: usize,
    pub law: ContactLaw,
    pub points: Vec<ContactPoint>,
    /// What the contact term derives from the points on first use; not stored.
    #[serde(skip)]
    pub derived: crate::terms::contact::Derived,
}

/// What a contact set carries at one instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactSummary {
    pub name: String,
    /// Points in contact.
    pub points_in_contact: usize,
    /// Σ f_n (N).
    pub normal_force: f64,
    /// ‖Σ f_t‖ (N).
    pub friction_force: f64,
    /// Σ f (world, N).
    pub total_force: [f64; 3],
    /// Normal-force-weighted centre of the points in contact (world, m); None when none.
    pub patch_centre: Option<[f64; 3]>,
    /// Largest point normal force (N).
    pub max_point_force: f64,
    /// Deepest penetration (m).
    pub max_penetration: f64,
    /// Every point in contact: world position (m) and normal force (N).
    pub points: Vec<([f64; 3], f64)>,
}

/// A ground surface.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Ground {
    /// An infinite plane through `point` with outward unit `normal`.
    Plane {
        point: Vector3<f64>,
        normal: Vector3<f64>,
    },
    /// A triangle mesh (a height map, a bump track, a road read from a file) whose
    /// triangles' normals point out of the ground.
    Mesh(Box<GroundMesh>),
}

/// A ground triangle mesh with its point-query structure (a parry3d-f64 `TriMesh` and its
/// BVH, built on first use and not stored in packages).
#[derive(Clone, Serialize, Deserialize)]
pub struct GroundMesh {
    pub vertices: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    #[serde(skip)]
    query: std::sync::OnceLock<parry3d_f64::shape::TriMesh>,
}

impl std::fmt::Debug for GroundMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GroundMesh")
            .field("vertices", &self.vertices.len())
            .field("triangles", &self.triangles.len())
            .finish()
    }
}

impl PartialEq for GroundMesh {
    fn eq(&self, other: &Self) -> bool {
        self.vertices == other.vertices && self.triangles == other.triangles
    }
}

/// Why a ground mesh cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the ground mesh is not usable: {0}")]
pub struct GroundMeshError(String);

impl GroundMesh {
    /// A mesh of `vertices` and `triangles`, checked: finite vertices, triangles that
    /// index them, no degenerate triangle, at least one triangle.
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Result<Self, GroundMeshError> {
        if triangles.is_empty() {
            return Err(GroundMeshError("it has no triangles".into()));
        }
        if let Some(k) = vertices
            .iter()
            .position(|v| v.iter().any(|x| !x.is_finite()))
        {
            return Err(GroundMeshError(format!("vertex {k} is not finite")));
        }
        let mesh = GroundMesh {
            vertices,
            triangles,
            query: std::sync::OnceLock::new(),
        };
        for (k, t) in mesh.triangles.iter().enumerate() {
            if t.iter().any(|&i| i as usize >= mesh.vertices.len()) {
                return Err(GroundMeshError(format!(
                    "triangle {k} names a vertex beyond the {} given",
                    mesh.vertices.len()
                )));
            }
            let [a, b, c] = t.map(|i| Vector3::from(mesh.vertices[i as usize]));
            if (b - a).cross(&(c - a)).norm() < 1e-14 {
                return Err(GroundMeshError(format!("triangle {k} is degenerate")));
            }
        }
        Ok(mesh)
    }

    fn query(&self) -> &parry3d_f64::shape::TriMesh {
        self.query.get_or_init(|| {
            let vertices = self
                .vertices
                .iter()
                .map(|v| parry3d_f64::math::Vector::new(v[0], v[1], v[2]))
                .collect();
            parry3d_f64::shape::TriMesh::new(vertices, self.triangles.clone())
                .expect("a mesh checked by GroundMesh::new")
        })
    }

    /// The closest point of the mesh to `p` and the normal of its triangle.
    fn closest(&self, p: &Vector3<f64>) -> GroundPoint {
        use parry3d_f64::query::PointQueryWithLocation;
        let mesh = self.query();
        let (proj, (triangle, _)) = mesh.project_local_point_and_get_location(
            parry3d_f64::math::Vector::new(p[0], p[1], p[2]),
            false,
        );
        let [a, b, c] =
            self.triangles[triangle as usize].map(|i| Vector3::from(self.vertices[i as usize]));
        GroundPoint {
            point: Vector3::new(proj.point.x, proj.point.y, proj.point.z),
            normal: (b - a).cross(&(c - a)).normalize(),
        }
    }
}

/// The ground point nearest to a query point and the outward normal there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundPoint {
    pub point: Vector3<f64>,
    pub normal: Vector3<f64>,
}

impl Ground {
    /// The ground point under `p` and its normal.
    pub fn closest(&self, p: &Vector3<f64>) -> GroundPoint {
        match self {
            Ground::Plane { point, normal } => GroundPoint {
                point: p - normal * (p - point).dot(normal),
                normal: *normal,
            },
            Ground::Mesh(mesh) => mesh.closest(p),
        }
    }

    /// Broad phase: whether anything in the box [lo, hi] can touch the ground. A plane: the
    /// box's lowest corner along −n is not above it. A mesh (a ground facing +z): the box,
    /// extended down to the mesh's bottom so that a box sunk under the surface still counts,
    /// meets the box of a triangle (parry3d-f64's BVH).
    pub fn reaches(&self, lo: &Vector3<f64>, hi: &Vector3<f64>) -> bool {
        match self {
            Ground::Plane { point, normal } => {
                let centre = 0.5 * (lo + hi);
                let half = 0.5 * (hi - lo);
                (centre - point).dot(normal) - half.dot(&normal.abs()) <= 0.0
            }
            Ground::Mesh(mesh) => mesh.reaches(lo, hi),
        }
    }
}

impl GroundMesh {
    fn reaches(&self, lo: &Vector3<f64>, hi: &Vector3<f64>) -> bool {
        use parry3d_f64::bounding_volume::Aabb;
        use parry3d_f64::math::Vector;
        let mesh = self.query();
        let bounds = mesh.local_aabb();
        let inside = (0..3).all(|a| lo[a] <= bounds.maxs[a] && hi[a] >= bounds.mins[a]);
        if !inside {
            return false;
        }
        let bottom = lo[2].min(bounds.mins[2]);
        let query = Aabb::new(
            Vector::new(lo[0], lo[1], bottom),
            Vector::new(hi[0], hi[1], hi[2]),
        );
        let hit = mesh.bvh().intersect_aabb(&query).next().is_some();
        hit
    }
}

/// The force at one contact point and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointContact {
    /// Penetration d (m), positive.
    pub penetration: f64,
    /// Normal force magnitude f_n (N).
    pub normal_force: f64,
    /// f = f_n n + f_t (N).
    pub force: Vector3<f64>,
    /// ∂f/∂p.
    pub d_position: Matrix3<f64>,
    /// ∂f/∂ṗ.
    pub d_velocity: Matrix3<f64>,
}

/// g(s) and g'(s) of the friction smoothing.
fn smoothing(s: f64, slip: f64) -> (f64, f64) {
    if s <= slip {
        let a = std::f64::consts::FRAC_PI_2 / slip;
        ((a * s).sin(), a * (a * s).cos())
    } else {
        (1.0, 0.0)
    }
}

/// The friction direction φ(v) = g(‖v‖) v/‖v‖ and ∂φ/∂v.
fn friction_direction(v: &Vector3<f64>, slip: f64) -> (Vector3<f64>, Matrix3<f64>) {
    let s = v.norm();
    let a = std::f64::consts::FRAC_PI_2 / slip;
    // Below s ~ 1e-6 v_s the sine is linear to round-off: φ = a v.
    if s < 1e-6 * slip {
        return (a * v, a * Matrix3::identity());
    }
    let t = v / s;
    let (g, dg) = smoothing(s, slip);
    let tt = t * t.transpose();
    (g * t, dg * tt + (g / s) * (Matrix3::identity() - tt))
}

/// The ground normal n and the penetration d > 0 of `p`; None while it is clear.
fn penetration(ground: &Ground, p: &Vector3<f64>) -> Option<(Vector3<f64>, f64)> {
    let g = ground.closest(p);
    let d = (g.point - p).dot(&g.normal);
    (d > 0.0).then_some((g.normal, d))
}

/// The contact force at a point `p` moving at `pv` against `ground` under `law`; None while
/// the point is clear of the ground or the normal force would pull.
pub fn point_contact(
    law: &ContactLaw,
    ground: &Ground,
    p: &Vector3<f64>,
    pv: &Vector3<f64>,
) -> Option<PointContact> {
    let (n, d) = penetration(ground, p)?;
    let d_rate = -pv.dot(&n);
    let (w, dw) = law.damping_weight(d);
    let f_n = law.stiffness * d + law.damping * w * d_rate;
    if f_n <= 0.0 {
        return None;
    }
    let (k, c) = (law.stiffness + law.damping * dw * d_rate, law.damping * w);
    let nn = n * n.transpose();
    let projector = Matrix3::identity() - nn;
    let v_t = projector * pv;
    let mut force = f_n * n;
    let mut d_position = -k * nn;
    let mut d_velocity = -c * nn;
    if law.friction > 0.0 {
        let (phi, d_phi) = friction_direction(&v_t, law.slip_velocity);
        let mu = law.friction;
        force -= mu * f_n * phi;
        d_position += mu * k * phi * n.transpose();
        d_velocity += mu * c * phi * n.transpose() - mu * f_n * d_phi * projector;
    }
    Some(PointContact {
        penetration: d,
        normal_force: f_n,
        force,
        d_position,
        d_velocity,
    })
}

/// The static contact force at `p` for a point that started at `start` (the stick law of
/// the module doc); None while the point is clear of the ground.
pub fn point_contact_static(
    law: &ContactLaw,
    ground: &Ground,
    p: &Vector3<f64>,
    start: &Vector3<f64>,
) -> Option<PointContact> {
    let (n, d) = penetration(ground, p)?;
    let f_n = law.stiffness * d;
    let nn = n * n.transpose();
    let mut force = f_n * n;
    let mut d_position = -law.stiffness * nn;
    if law.friction > 0.0 {
        let projector = Matrix3::identity() - nn;
        let (phi, d_phi) = friction_direction(&(projector * (p - start)), law.stick_length);
        let mu = law.friction;
        force -= mu * f_n * phi;
        d_position += mu * law.stiffness * phi * n.transpose() - mu * f_n * d_phi * projector;
    }
    Some(PointContact {
        penetration: d,
        normal_force: f_n,
        force,
        d_position,
        d_velocity: Matrix3::zeros(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> ContactLaw {
        ContactLaw {
            stiffness: 1e6,
            damping: 2e3,
            friction: 0.5,
            slip_velocity: 1e-3,
            stick_length: 1e-4,
            damping_ramp: 0.0,
        }
    }

    fn slope() -> Ground {
        Ground::Plane {
            point: Vector3::new(0.1, -0.2, 0.3),
            normal: Vector3::new(0.2, -0.3, 1.0).normalize(),
        }
    }

    /// Central differences of the force in p and ṗ (h = 1e-9 m, 1e-9 m/s: the force is
    /// smooth there; truncation and round-off stay below 1e-6 of the largest entry).
    fn check(law: ContactLaw, p: Vector3<f64>, v: Vector3<f64>) {
        let ground = slope();
        let c = point_contact(&law, &ground, &p, &v).expect("in contact");
        let f =
            |p: Vector3<f64>, v: Vector3<f64>| point_contact(&law, &ground, &p, &v).unwrap().force;
        let h = 1e-9;
        let scale = c.d_position.amax().max(c.d_velocity.amax());
        for k in 0..3 {
            let e = Vector3::ith(k, h);
            let dp = (f(p + e, v) - f(p - e, v)) / (2.0 * h);
            let dv = (f(p, v + e) - f(p, v - e)) / (2.0 * h);
            assert!(
                (c.d_position.column(k) - dp).amax() < 1e-6 * scale,
                "∂f/∂p col {k}"
            );
            assert!(
                (c.d_velocity.column(k) - dv).amax() < 1e-6 * scale,
                "∂f/∂ṗ col {k}"
            );
        }
    }

    #[test]
    fn derivatives_match_finite_differences_sliding_and_sticking() {
        let n = Vector3::new(0.2, -0.3, 1.0).normalize();
        let along = Vector3::new(0.3, 0.3, 0.0);
        let below = Vector3::new(0.1, -0.2, 0.3) + along - n * along.dot(&n) - 0.002 * n;
        // Sliding (‖v_t‖ > v_s), in the smoothed range, and nearly at rest.
        for v in [
            Vector3::new(0.3, -0.1, 0.05),
            Vector3::new(4e-4, -2e-4, 1e-4),
            Vector3::new(3e-7, 1e-7, -2e-7),
        ] {
            check(law(), below, v);
            // 2 mm deep inside a 5 mm damping ramp, entering and leaving.
            let ramped = ContactLaw {
                damping_ramp: 5e-3,
                ..law()
            };
            check(ramped, below, v);
            check(ramped, below, v - 0.02 * n);
        }
    }

    /// With a damping ramp the normal force starts from zero at first touch, where the
    /// thesis' law jumps to c_p ḋ; beyond the ramp the two agree.
    #[test]
    fn a_damping_ramp_starts_the_normal_force_from_zero() {
        let ground = slope();
        let n = Vector3::new(0.2, -0.3, 1.0).normalize();
        let at = |d: f64| Vector3::new(0.1, -0.2, 0.3) - d * n;
        let entering = -0.1 * n;
        let ramped = ContactLaw {
            damping_ramp: 1e-3,
            ..law()
        };
        let f_n = |law: &ContactLaw, d: f64| {
            point_contact(law, &ground, &at(d), &entering).map_or(0.0, |c| c.normal_force)
        };
        let jump = law().damping * 0.1;
        assert!((f_n(&law(), 1e-12) - jump).abs() < 1e-3 * jump);
        assert!(f_n(&ramped, 1e-12) < 1e-3 * jump);
        assert!((f_n(&ramped, 5e-4) - (1e6 * 5e-4 + 0.5 * jump)).abs() < 1e-9 * jump);
        assert_eq!(f_n(&ramped, 2e-3), f_n(&law(), 2e-3));
    }

    /// The static stick law's ∂f/∂p against central differences, at rest where it started,
    /// inside the stick length and beyond it.
    #[test]
    fn static_derivative_matches_finite_differences() {
        let (law, ground) = (law(), slope());
        let n = Vector3::new(0.2, -0.3, 1.0).normalize();
        let start = Vector3::new(0.1, -0.2, 0.3) - 0.002 * n;
        let f = |p: Vector3<f64>| point_contact_static(&law, &ground, &p, &start).unwrap();
        for shift in [
            Vector3::zeros(),
            Vector3::new(3e-5, -2e-5, 1e-5),
            Vector3::new(4e-4, 1e-4, 0.0),
        ] {
            let p = start + shift;
            let c = f(p);
            let h = 1e-9;
            let scale = c.d_position.amax();
            for k in 0..3 {
                let e = Vector3::ith(k, h);
                let dp = (f(p + e).force - f(p - e).force) / (2.0 * h);
                assert!(
                    (c.d_position.column(k) - dp).amax() < 1e-6 * scale,
                    "col {k}"
                );
            }
        }
        // Beyond u_s the friction is μ f_n against the displacement.
        let shift = Vector3::new(1e-3, 0.0, 0.0);
        let u_t = shift - n * shift.dot(&n);
        let c = f(start + shift);
        let f_t = c.force - n * c.force.dot(&n);
        assert!((f_t + 0.5 * c.normal_force * u_t.normalize()).amax() < 1e-9);
    }

    #[test]
    fn no_force_clear_of_the_ground_or_when_it_would_pull() {
        let (law, ground) = (law(), slope());
        let n = Vector3::new(0.2, -0.3, 1.0).normalize();
        let on = Vector3::new(0.1, -0.2, 0.3);
        assert!(point_contact(&law, &ground, &(on + 1e-3 * n), &Vector3::zeros()).is_none());
        // 1 mm deep, leaving at 1 m/s: k d + c ḋ = 1e3 − 2e3 < 0.
        assert!(point_contact(&law, &ground, &(on - 1e-3 * n), &n).is_none());
        let rest = point_contact(&law, &ground, &(on - 1e-3 * n), &Vector3::zeros()).unwrap();
        assert!((rest.force - 1e3 * n).amax() < 1e-9);
        assert!((rest.penetration - 1e-3).abs() < 1e-15);
    }

    /// Above the slip velocity the friction is μ f_n against the sliding direction.
    #[test]
    fn sliding_friction_is_coulomb() {
        let (law, ground) = (law(), slope());
        let n = Vector3::new(0.2, -0.3, 1.0).normalize();
        let p = Vector3::new(0.1, -0.2, 0.3) - 1e-3 * n;
        let slide = Vector3::new(1.0, 0.0, 0.0);
        let v_t = slide - n * slide.dot(&n);
        let c = point_contact(&law, &ground, &p, &slide).unwrap();
        let f_t = c.force - n * c.force.dot(&n);
        assert!((f_t + 0.5 * c.normal_force * v_t.normalize()).amax() < 1e-9);
    }
}
