//! Force elements between joint endpoints (ground, rigid bodies, ANCF nodes, FFR mesh
//! nodes).
//!
//! - Linear spring–damper: d = p_j − p_i, ℓ = |d|, n = d/ℓ, ℓ̇ = n·(ṗ_j − ṗ_i);
//!   tension f = k(ℓ − ℓ₀) + c ℓ̇ acts as +f n on i and −f n on j, i.e.
//!   Q = f (∂p_i/∂q − ∂p_j/∂q)ᵀ n. With g_a = ∂d/∂q_a, w = ḋ, P = (1 − n nᵀ)/ℓ and the
//!   endpoints' second derivatives T_ab = ∂²d/∂q_a∂q_b ([`super::joints`]), its tangent is
//!   −∂Q_a/∂q_b = (n·g_a) ∂f/∂q_b + f (g_a·P g_b + n·T_ab) with
//!   ∂f/∂q_b = k n·g_b + c (w·P g_b + n·Σ_c T_bc q̇_c), and −∂Q_a/∂q̇_b = c (n·g_a)(n·g_b).
//! - Torsional spring–damper about the axis z_i of a joint frame: φ = atan2((x_i × x_j)·z_i,
//!   x_i·x_j), φ̇ = (∂φ/∂q) q̇; the moment τ = −k(φ − φ₀) − c φ̇ enters as Q = τ (∂φ/∂q)ᵀ,
//!   the exact gradient of the potential ½k(φ − φ₀)² for any endpoint with axes (bodies,
//!   reference-node frames, FFR mesh nodes), where z_j need not stay along z_i. With
//!   g = ∂φ/∂q and H = ∂²φ/∂q² (from the axes' first and second derivatives), its tangent is
//!   −∂Q/∂q = (k g + c H q̇) gᵀ − τ H and −∂Q/∂q̇ = c g gᵀ.

use super::bushing;
use super::joints::{
    endpoint_axis, endpoint_axis_hessian, endpoint_point, endpoint_point_hessian, Endpoint, Kin,
};
use super::stops::StopLaw;
use crate::cache::Cache;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A linear element's (k, c, ℓ₀, curve).
type LinearLaw<'a> = (f64, f64, f64, &'a Option<SpringCurve>);

/// Force element kinds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ForceKind {
    /// Tension k x (or `curve`(x)) + c ℓ̇ with the stretch x = ℓ − ℓ₀.
    Linear {
        stiffness: f64,
        damping: f64,
        free_length: f64,
        /// A tabulated tension in place of k x (a coil spring's measured curve).
        #[serde(default)]
        curve: Option<SpringCurve>,
    },
    Torsional {
        stiffness: f64,
        damping: f64,
        angle0: f64,
    },
    /// A 6-DOF linear spring–damper between two frames ([`super::bushing`]): stiffness and
    /// damping along and about the parent frame's x, y, z (N/m, N m/rad; N s/m, N m s/rad).
    Bushing {
        stiffness: [f64; 6],
        damping: [f64; 6],
    },
    /// A joint's position limits as a one-sided spring–damper ([`super::stops`]).
    Stop(StopLaw),
}

/// A spring's tension as a function of its stretch x = ℓ − ℓ₀: piecewise linear through
/// `points` [x, f] (x strictly increasing), continued linearly past its ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpringCurve {
    pub points: Vec<[f64; 2]>,
}

impl SpringCurve {
    /// The segment [a, b] that x falls in (the end segments beyond the table).
    fn segment(&self, x: f64) -> ([f64; 2], [f64; 2]) {
        let p = &self.points;
        let right = p.partition_point(|e| e[0] <= x).clamp(1, p.len() - 1);
        (p[right - 1], p[right])
    }

    /// The tension f(x) and its slope df/dx.
    pub fn tension(&self, x: f64) -> (f64, f64) {
        let (a, b) = self.segment(x);
        let slope = (b[1] - a[1]) / (b[0] - a[0]);
        (a[1] + slope * (x - a[0]), slope)
    }

    /// The stored energy ∫₀ˣ f(s) ds, exact for the piecewise-linear f.
    pub fn energy(&self, x: f64) -> f64 {
        let (lo, hi) = if x < 0.0 { (x, 0.0) } else { (0.0, x) };
        let mut cuts: Vec<f64> = vec![lo];
        cuts.extend(
            self.points
                .iter()
                .map(|e| e[0])
                .filter(|&s| s > lo && s < hi),
        );
        cuts.push(hi);
        let area: f64 = cuts
            .windows(2)
            .map(|w| 0.5 * (w[1] - w[0]) * (self.tension(w[0]).0 + self.tension(w[1]).0))
            .sum();
        if x < 0.0 {
            -area
        } else {
            area
        }
    }
}

/// A linear element's spring tension and its slope at stretch x.
fn spring_tension(stiffness: f64, curve: &Option<SpringCurve>, x: f64) -> (f64, f64) {
    match curve {
        Some(c) => c.tension(x),
        None => (stiffness * x, stiffness),
    }
}

/// A force element between two endpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceElement {
    pub name: String,
    pub kind: ForceKind,
    pub i: Endpoint,
    pub j: Endpoint,
    /// The coordinates the element depends on, found at the first evaluation (they follow
    /// from the endpoints' kinds alone, not from q).
    #[serde(skip)]
    coordinates: Cache<Vec<usize>>,
}

/// A linear viscous damper F = −c ṙ on the position of one ANCF node (the force term is
/// [`crate::terms::nodal_dampers`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodalDamper {
    pub name: String,
    /// Structural node index.
    pub node: usize,
    /// c (N s/m).
    pub damping: f64,
}

/// Relative rotation φ = atan2((x_i × x_j)·z_i, x_i·x_j) about z_i and its gradient ∂φ/∂q
/// (sparse, system coordinates) from the axes' Jacobians:
/// dφ = (c ds − s dc)/(s² + c²), ds = dx_i·(x_j × z_i) + dx_j·(z_i × x_i) + dz_i·(x_i × x_j),
/// dc = dx_i·x_j + dx_j·x_i.
pub(crate) fn torsion_angle(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
) -> (f64, Vec<(usize, f64)>) {
    let (xi, zi, xj) = (
        endpoint_axis(i, q, v, 0),
        endpoint_axis(i, q, v, 2),
        endpoint_axis(j, q, v, 0),
    );
    let (s, c) = (
        xi.value.cross(&xj.value).dot(&zi.value),
        xi.value.dot(&xj.value),
    );
    let r2 = s * s + c * c;
    let mut gradient: Vec<(usize, f64)> = Vec::new();
    let mut add = |kin: &super::joints::Kin, ds: Vector3<f64>, dc: Vector3<f64>| {
        for (k, col) in &kin.jac {
            let g = (c * ds.dot(col) - s * dc.dot(col)) / r2;
            match gradient.iter_mut().find(|(m, _)| m == k) {
                Some((_, x)) => *x += g,
                None => gradient.push((*k, g)),
            }
        }
    };
    add(&xi, xj.value.cross(&zi.value), xj.value);
    add(&xj, zi.value.cross(&xi.value), xi.value);
    add(&zi, xi.value.cross(&xj.value), Vector3::zeros());
    (s.atan2(c), gradient)
}

/// The relative rotation φ of endpoint j about z_i (as [`torsion_angle`]) with its gradient
/// g = ∂φ/∂q and Hessian H = ∂²φ/∂q² (row-major) on `coordinates` (sorted): s = (x_i × x_j)·z_i,
/// c = x_i·x_j, φ = atan2(s, c), g = (c ∇s − s ∇c)/(s² + c²), H from the second derivatives
/// of s (a triple product) and c (a dot product) of the three axes.
pub(crate) fn torsion_hessian(
    i: &Endpoint,
    j: &Endpoint,
    q: &[f64],
    v: &[f64],
    coordinates: &[usize],
) -> (f64, Vec<f64>, Vec<f64>) {
    let n = coordinates.len();
    let index = |c: usize| coordinates.binary_search(&c).ok();
    // x_i, z_i, x_j: values, dense Jacobian columns and second derivatives on the block.
    let axis = |e: &Endpoint, k: usize| {
        let kin = endpoint_axis(e, q, v, k);
        let mut jac = vec![Vector3::zeros(); n];
        for (c, col) in &kin.jac {
            if let Some(a) = index(*c) {
                jac[a] += col;
            }
        }
        let mut second = vec![Vector3::zeros(); n * n];
        for (a, b, t) in endpoint_axis_hessian(e, q, k) {
            if let (Some(ia), Some(ib)) = (index(a), index(b)) {
                second[ia * n + ib] += t;
            }
        }
        (kin.value, jac, second)
    };
    let (x, jx, hx) = axis(i, 0);
    let (z, jz, hz) = axis(i, 2);
    let (y, jy, hy) = axis(j, 0);
    let (s, c) = (x.cross(&y).dot(&z), x.dot(&y));
    let r2 = s * s + c * c;
    let (yz, zx, xy) = (y.cross(&z), z.cross(&x), x.cross(&y));
    let ds: Vec<f64> = (0..n)
        .map(|a| jx[a].dot(&yz) + jy[a].dot(&zx) + jz[a].dot(&xy))
        .collect();
    let dc: Vec<f64> = (0..n).map(|a| jx[a].dot(&y) + jy[a].dot(&x)).collect();
    let g: Vec<f64> = (0..n).map(|a| (c * ds[a] - s * dc[a]) / r2).collect();
    let mut h = vec![0.0; n * n];
    for a in 0..n {
        for b in 0..n {
            let ab = a * n + b;
            let d2c = jx[a].dot(&jy[b]) + jy[a].dot(&jx[b]) + y.dot(&hx[ab]) + x.dot(&hy[ab]);
            let d2s = (jx[a].cross(&jy[b]) + jx[b].cross(&jy[a])).dot(&z)
                + jx[a].cross(&y).dot(&jz[b])
                + jx[b].cross(&y).dot(&jz[a])
                + x.cross(&jy[a]).dot(&jz[b])
                + x.cross(&jy[b]).dot(&jz[a])
                + hx[ab].dot(&yz)
                + hy[ab].dot(&zx)
                + hz[ab].dot(&xy);
            h[ab] = (dc[b] * ds[a] + c * d2s - ds[b] * dc[a] - s * d2c) / r2
                - g[a] * 2.0 * (s * ds[b] + c * dc[b]) / r2;
        }
    }
    (s.atan2(c), g, h)
}

/// The system coordinates the relative rotation of j about z_i depends on (sorted).
pub(crate) fn torsion_coordinates(i: &Endpoint, j: &Endpoint, q: &[f64], v: &[f64]) -> Vec<usize> {
    coordinates_of(&[
        endpoint_axis(i, q, v, 0),
        endpoint_axis(i, q, v, 2),
        endpoint_axis(j, q, v, 0),
    ])
}

/// The sorted distinct coordinates the vectors `kins` depend on.
pub(crate) fn coordinates_of(kins: &[Kin]) -> Vec<usize> {
    let mut out: Vec<usize> = kins
        .iter()
        .flat_map(|k| k.jac.iter().map(|&(c, _)| c))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

impl ForceElement {
    /// A linear element's end kinematics, unit direction n (i → j), tension f and its slope
    /// df/dℓ, or None when its ends coincide (no direction).
    fn linear_state(
        &self,
        q: &[f64],
        v: &[f64],
        (stiffness, damping, free_length, curve): LinearLaw,
    ) -> Option<(Kin, Kin, Vector3<f64>, f64, f64)> {
        let (pi, pj) = (endpoint_point(&self.i, q, v), endpoint_point(&self.j, q, v));
        let d = pj.value - pi.value;
        let l = d.norm();
        if l == 0.0 {
            return None;
        }
        let n = d / l;
        let (spring, slope) = spring_tension(stiffness, curve, l - free_length);
        let f = spring + damping * n.dot(&(pj.rate - pi.rate));
        Some((pi, pj, n, f, slope))
    }

    /// A torsional element's angle gradient ∂φ/∂q and moment τ.
    fn torsional_state(
        &self,
        q: &[f64],
        v: &[f64],
        stiffness: f64,
        damping: f64,
        angle0: f64,
    ) -> (Vec<(usize, f64)>, f64) {
        let (phi, gradient) = torsion_angle(&self.i, &self.j, q, v);
        let rate: f64 = gradient.iter().map(|&(k, g)| g * v[k]).sum();
        (gradient, -stiffness * (phi - angle0) - damping * rate)
    }

    /// Adds the generalized forces (system coordinates) at q, v to `out`.
    pub fn add_forces(&self, q: &[f64], v: &[f64], out: &mut [f64]) {
        match &self.kind {
            ForceKind::Linear {
                stiffness,
                damping,
                free_length,
                curve,
            } => {
                let law = (*stiffness, *damping, *free_length, curve);
                let Some((pi, pj, n, f, _)) = self.linear_state(q, v, law) else {
                    return;
                };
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
                let (gradient, tau) = self.torsional_state(q, v, *stiffness, *damping, *angle0);
                for (k, g) in gradient {
                    out[k] += tau * g;
                }
            }
            ForceKind::Bushing { stiffness, damping } => {
                let coordinates = self.coordinates(q, v);
                let (force, _, _) = bushing::evaluate(
                    (&self.i, &self.j),
                    q,
                    v,
                    coordinates,
                    (stiffness, damping),
                    false,
                );
                for (c, f) in coordinates.iter().zip(force) {
                    out[*c] += f;
                }
            }
            ForceKind::Stop(law) => {
                let coordinates = self.coordinates(q, v);
                let (force, _, _) = law.evaluate((&self.i, &self.j), q, v, coordinates, false);
                for (c, f) in coordinates.iter().zip(force) {
                    out[*c] += f;
                }
            }
        }
    }

    /// The element's load at q, q̇: the tension f (N) of a linear spring–damper (0 when its
    /// ends coincide), the moment τ = −k(φ − φ₀) − c φ̇ (N m) of a torsional one, the
    /// magnitude of the translational force (N) of a bushing, the load on a stop's joint
    /// coordinate (N or N m).
    pub fn load(&self, q: &[f64], v: &[f64]) -> f64 {
        match &self.kind {
            ForceKind::Linear {
                stiffness,
                damping,
                free_length,
                curve,
            } => self
                .linear_state(q, v, (*stiffness, *damping, *free_length, curve))
                .map_or(0.0, |(_, _, _, f, _)| f),
            ForceKind::Torsional {
                stiffness,
                damping,
                angle0,
            } => self.torsional_state(q, v, *stiffness, *damping, *angle0).1,
            ForceKind::Bushing { stiffness, damping } => {
                bushing::translational_force(&self.i, &self.j, q, v, (stiffness, damping)).norm()
            }
            ForceKind::Stop(law) => law.load((&self.i, &self.j), q, v),
        }
    }

    pub fn new(name: impl Into<String>, kind: ForceKind, i: Endpoint, j: Endpoint) -> Self {
        ForceElement {
            name: name.into(),
            kind,
            i,
            j,
            coordinates: Cache::default(),
        }
    }

    /// The system coordinates the element's forces depend on (its endpoints' coordinates,
    /// sorted).
    pub fn coordinates(&self, q: &[f64], v: &[f64]) -> &[usize] {
        self.coordinates.get_or_init(|| self.find_coordinates(q, v))
    }

    fn find_coordinates(&self, q: &[f64], v: &[f64]) -> Vec<usize> {
        match self.kind {
            ForceKind::Torsional { .. } => torsion_coordinates(&self.i, &self.j, q, v),
            ForceKind::Bushing { .. } => bushing::coordinates(&self.i, &self.j, q, v),
            ForceKind::Stop(law) => law.coordinates(&self.i, &self.j, q, v),
            ForceKind::Linear { .. } => {
                coordinates_of(&[endpoint_point(&self.i, q, v), endpoint_point(&self.j, q, v)])
            }
        }
    }

    /// −∂Q/∂q and −∂Q/∂q̇ on `coordinates` (sorted; row-major, n × n), analytic (module
    /// doc). Computed per element, so bodies or nodes that only a spring connects are coupled
    /// in the Newton matrix.
    pub fn tangent(&self, q: &[f64], v: &[f64], coordinates: &[usize]) -> (Vec<f64>, Vec<f64>) {
        match &self.kind {
            ForceKind::Linear {
                stiffness,
                damping,
                free_length,
                curve,
            } => self.linear_tangent(
                q,
                v,
                coordinates,
                (*stiffness, *damping, *free_length, curve),
            ),
            ForceKind::Torsional {
                stiffness,
                damping,
                angle0,
            } => self.torsional_tangent(q, v, coordinates, *stiffness, *damping, *angle0),
            ForceKind::Bushing { stiffness, damping } => {
                let (_, k, d) = bushing::evaluate(
                    (&self.i, &self.j),
                    q,
                    v,
                    coordinates,
                    (stiffness, damping),
                    true,
                );
                (k, d)
            }
            ForceKind::Stop(law) => {
                let (_, k, d) = law.evaluate((&self.i, &self.j), q, v, coordinates, true);
                (k, d)
            }
        }
    }

    /// The analytic tangent of a torsional spring–damper from the angle's gradient g and
    /// Hessian H ([`torsion_hessian`]).
    fn torsional_tangent(
        &self,
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
        stiffness: f64,
        damping: f64,
        angle0: f64,
    ) -> (Vec<f64>, Vec<f64>) {
        let n = coordinates.len();
        let (phi, g, h) = torsion_hessian(&self.i, &self.j, q, v, coordinates);
        let rate: f64 = (0..n).map(|a| g[a] * v[coordinates[a]]).sum();
        let tau = -stiffness * (phi - angle0) - damping * rate;
        let (mut k, mut d) = (vec![0.0; n * n], vec![0.0; n * n]);
        for b in 0..n {
            let h_rate: f64 = (0..n).map(|e| h[b * n + e] * v[coordinates[e]]).sum();
            let tau_gradient = -stiffness * g[b] - damping * h_rate;
            for a in 0..n {
                k[a * n + b] = -tau_gradient * g[a] - tau * h[a * n + b];
                d[a * n + b] = damping * g[a] * g[b];
            }
        }
        (k, d)
    }

    /// The analytic tangent of a linear spring–damper (zero when its ends coincide); with a
    /// curve the spring's k is the curve's local slope.
    fn linear_tangent(
        &self,
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
        law: LinearLaw,
    ) -> (Vec<f64>, Vec<f64>) {
        let damping = law.1;
        let n = coordinates.len();
        let (mut k, mut d) = (vec![0.0; n * n], vec![0.0; n * n]);
        let Some((pi, pj, dir, f, stiffness)) = self.linear_state(q, v, law) else {
            return (k, d);
        };
        let index = |c: usize| coordinates.binary_search(&c).ok();
        let mut g = vec![Vector3::zeros(); n];
        for (sign, kin) in [(1.0, &pj), (-1.0, &pi)] {
            for (c, col) in &kin.jac {
                if let Some(a) = index(*c) {
                    g[a] += sign * col;
                }
            }
        }
        let length = (pj.value - pi.value).norm();
        let rate = pj.rate - pi.rate;
        let across = (nalgebra::Matrix3::identity() - dir * dir.transpose()) / length;
        // n·T_ab and Σ_b T_ab q̇_b.
        let mut normal_second = vec![0.0; n * n];
        let mut rate_gradient = vec![Vector3::zeros(); n];
        for (sign, end) in [(1.0, &self.j), (-1.0, &self.i)] {
            for (a, b, t) in endpoint_point_hessian(end, q) {
                if let (Some(ia), Some(ib)) = (index(a), index(b)) {
                    normal_second[ia * n + ib] += sign * dir.dot(&t);
                    rate_gradient[ia] += sign * v[b] * t;
                }
            }
        }
        let along: Vec<f64> = g.iter().map(|ga| dir.dot(ga)).collect();
        let tension_gradient: Vec<f64> = (0..n)
            .map(|b| {
                stiffness * along[b]
                    + damping * (rate.dot(&(across * g[b])) + dir.dot(&rate_gradient[b]))
            })
            .collect();
        for a in 0..n {
            for b in 0..n {
                k[a * n + b] = along[a] * tension_gradient[b]
                    + f * (g[a].dot(&(across * g[b])) + normal_second[a * n + b]);
                d[a * n + b] = damping * along[a] * along[b];
            }
        }
        (k, d)
    }

    /// −∂Q/∂q and −∂Q/∂q̇ on `coordinates` by central differences of [`Self::add_forces`]:
    /// the check of the analytic tangent.
    #[cfg(test)]
    fn tangent_by_differences(
        &self,
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
    ) -> (Vec<f64>, Vec<f64>) {
        let n = coordinates.len();
        let forces = |qq: &[f64], vv: &[f64]| {
            let mut out = vec![0.0; q.len()];
            self.add_forces(qq, vv, &mut out);
            coordinates.iter().map(|&c| out[c]).collect::<Vec<f64>>()
        };
        // Column `col` of −∂Q/∂x by central differences, x = q (`of_rates` false) or q̇.
        let column = |col: usize, of_rates: bool| {
            let c = coordinates[col];
            let (mut plus, mut minus) = if of_rates {
                (v.to_vec(), v.to_vec())
            } else {
                (q.to_vec(), q.to_vec())
            };
            let h = 1e-7 * (1.0 + plus[c].abs());
            plus[c] += h;
            minus[c] -= h;
            let (fp, fm) = if of_rates {
                (forces(q, &plus), forces(q, &minus))
            } else {
                (forces(&plus, v), forces(&minus, v))
            };
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| -(a - b) / (2.0 * h))
                .collect::<Vec<f64>>()
        };
        let (mut k, mut d) = (vec![0.0; n * n], vec![0.0; n * n]);
        for col in 0..n {
            for (of_rates, target) in [(false, &mut k), (true, &mut d)] {
                for (row, x) in column(col, of_rates).into_iter().enumerate() {
                    target[row * n + col] = x;
                }
            }
        }
        (k, d)
    }

    /// Potential energy of the spring part (J).
    pub fn potential(&self, q: &[f64], v: &[f64]) -> f64 {
        match &self.kind {
            ForceKind::Linear {
                stiffness,
                free_length,
                curve,
                ..
            } => {
                let d = endpoint_point(&self.j, q, v).value - endpoint_point(&self.i, q, v).value;
                let x = d.norm() - free_length;
                match curve {
                    Some(c) => c.energy(x),
                    None => 0.5 * stiffness * x * x,
                }
            }
            ForceKind::Torsional {
                stiffness, angle0, ..
            } => {
                let (phi, _) = torsion_angle(&self.i, &self.j, q, v);
                0.5 * stiffness * (phi - angle0).powi(2)
            }
            ForceKind::Bushing { stiffness, .. } => {
                bushing::potential(&self.i, &self.j, q, v, stiffness)
            }
            ForceKind::Stop(law) => law.potential((&self.i, &self.j), q, v),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::joints::fixtures::{body_and_flexible_ends, two_body_state};
    use super::*;
    use nalgebra::Matrix3;

    /// Checks the analytic −∂Q/∂q and −∂Q/∂q̇ of `e` on `coordinates` against central
    /// differences of its forces, within 1e-6 of the largest |K| entry (h = 1e-7 (1 + |x|):
    /// O(h²) truncation and O(ε/h) ≈ 1e-9 relative round-off).
    pub(crate) fn assert_tangent_matches_differences(
        e: &ForceElement,
        q: &[f64],
        v: &[f64],
        coordinates: &[usize],
    ) {
        let (ka, da) = e.tangent(q, v, coordinates);
        let (kf, df) = e.tangent_by_differences(q, v, coordinates);
        let scale = kf.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let worst = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0_f64, f64::max)
        };
        let (dk, dd) = (worst(&ka, &kf), worst(&da, &df));
        eprintln!(
            "{:?}: |K − K_fd| {dk:.2e}, |D − D_fd| {dd:.2e}, max |K_fd| {scale:.2e}",
            e.kind
        );
        assert!(scale > 0.0, "{:?}: a zero tangent checks nothing", e.kind);
        assert!(dk < 1e-6 * scale, "{:?} K", e.kind);
        assert!(dd < 1e-6 * scale, "{:?} D", e.kind);
    }

    /// Checks Q = −∇V (central differences of the potential, h = 1e-6) of an undamped
    /// element and returns Q.
    pub(crate) fn assert_forces_are_the_potential_gradient(
        e: &ForceElement,
        q: &[f64],
        v: &[f64],
    ) -> Vec<f64> {
        let mut f = vec![0.0; q.len()];
        e.add_forces(q, v, &mut f);
        let h = 1e-6;
        for c in 0..q.len() {
            let (mut qa, mut qb) = (q.to_vec(), q.to_vec());
            qa[c] += h;
            qb[c] -= h;
            let dv = (e.potential(&qa, v) - e.potential(&qb, v)) / (2.0 * h);
            assert!(
                (f[c] + dv).abs() < 1e-7,
                "{:?} coordinate {c}: {} vs {}",
                e.kind,
                f[c],
                -dv
            );
        }
        f
    }

    /// A tabulated tension interpolates, continues its end slopes past the table, and its
    /// energy is the exact area under the broken line (trapezoids by hand).
    #[test]
    fn spring_curve_interpolates_and_integrates() {
        let c = SpringCurve {
            points: vec![[-0.1, -2.0], [0.0, 0.0], [0.1, 1.0], [0.2, 4.0]],
        };
        assert_eq!(c.tension(0.05), (0.5, 10.0));
        assert_eq!(c.tension(-0.3), (-6.0, 20.0));
        let (f, slope) = c.tension(0.3);
        assert!((f - 7.0).abs() < 1e-12 && (slope - 30.0).abs() < 1e-12);
        // ∫₀^0.15: 0.05 (0→1 over 0.1) + 0.05 (1 + 2.5)/2 = 0.05 + 0.0875.
        assert!((c.energy(0.15) - 0.1375).abs() < 1e-14);
        // ∫₀^-0.2 f = ∫_{-0.2}^0 (-f): 0.1 (2/2) + 0.1 (2 + 4)/2 = 0.4.
        assert!((c.energy(-0.2) - 0.4).abs() < 1e-14);
    }

    /// The finite-difference tangent of a linear spring–damper between two points (ANCF node
    /// positions) against the analytic one: −∂Q_j/∂p_j = k n nᵀ + (f/ℓ)(1 − n nᵀ) (f the
    /// spring tension) and −∂Q_j/∂ṗ_j = c n nᵀ, with the opposite sign on the i–j blocks.
    #[test]
    fn linear_spring_tangent_matches_the_analytic_one() {
        let (k, c, l0) = (250.0, 3.0, 0.4);
        let spring = ForceElement::new(
            "s",
            ForceKind::Linear {
                stiffness: k,
                damping: c,
                free_length: l0,
                curve: None,
            },
            Endpoint::Node {
                node: 0,
                first: 0,
                frame: None,
            },
            Endpoint::Node {
                node: 1,
                first: 3,
                frame: None,
            },
        );
        let q = [0.1, -0.2, 0.3, 0.5, 0.2, -0.1];
        let v = [0.0, 0.0, 0.0, 0.3, -0.2, 0.1];
        let coordinates = spring.coordinates(&q, &v);
        assert_eq!(coordinates, vec![0, 1, 2, 3, 4, 5]);
        let (kt, dt) = spring.tangent(&q, &v, coordinates);
        let d: Vector3<f64> = Vector3::new(0.4, 0.4, -0.4);
        let rel: Vector3<f64> = Vector3::new(0.3, -0.2, 0.1);
        let l = d.norm();
        let n = d / l;
        let f = k * (l - l0) + c * n.dot(&rel);
        let across = Matrix3::identity() - n * n.transpose();
        // ∂(f n)/∂p_j = n (k nᵀ + c relᵀ(1 − n nᵀ)/ℓ) + f (1 − n nᵀ)/ℓ: the damping force
        // turns with n too.
        let kk: Matrix3<f64> =
            k * n * n.transpose() + (c / l) * n * (rel.transpose() * across) + (f / l) * across;
        let dd: Matrix3<f64> = c * n * n.transpose();
        for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            let sign = if a == b { 1.0 } else { -1.0 };
            for r in 0..3 {
                for s in 0..3 {
                    let at = (3 * a + r) * 6 + 3 * b + s;
                    let (ek, ed) = (sign * kk[(r, s)], sign * dd[(r, s)]);
                    assert!(
                        (kt[at] - ek).abs() < 1e-5,
                        "K ({a},{b}) [{r},{s}]: {} vs {ek}",
                        kt[at]
                    );
                    assert!(
                        (dt[at] - ed).abs() < 1e-6,
                        "D ({a},{b}) [{r},{s}]: {} vs {ed}",
                        dt[at]
                    );
                }
            }
        }
    }

    /// The analytic tangents of a damped linear and a damped torsional spring between a
    /// tumbling rigid body and an FFR mesh node (both endpoints curved in q) against central
    /// differences of their forces.
    /// Tolerance 1e-6 of the largest entry: the central differences (h = 1e-7 (1 + |x|))
    /// carry O(h²) truncation and O(ε/h) ≈ 1e-9 relative round-off.
    #[test]
    fn tangents_match_finite_differences_on_curved_ends() {
        let (q, v) = two_body_state(&[0.05, -0.02, 0.03], &[0.7, -0.4, 0.2]);
        let (body, flexible) = body_and_flexible_ends(3);
        for kind in [
            ForceKind::Linear {
                stiffness: 40.0,
                damping: 2.5,
                free_length: 0.3,
                curve: None,
            },
            ForceKind::Torsional {
                stiffness: 40.0,
                damping: 2.5,
                angle0: 0.4,
            },
            ForceKind::Linear {
                stiffness: 0.0,
                damping: 2.5,
                free_length: 0.3,
                curve: Some(SpringCurve {
                    points: vec![[-0.2, -30.0], [0.0, 0.0], [0.05, 1.0], [0.3, 50.0]],
                }),
            },
        ] {
            let spring = ForceElement::new("s", kind.clone(), body.clone(), flexible.clone());
            let coordinates = spring.coordinates(&q, &v);
            // [r, θ] and [r, θ, q_f] for a point; axes do not move with r.
            let expected = match kind {
                ForceKind::Linear { .. } => 17,
                ForceKind::Torsional { .. } => 11,
                ForceKind::Bushing { .. } | ForceKind::Stop(_) => unreachable!("not in this list"),
            };
            assert_eq!(coordinates.len(), expected);
            assert_tangent_matches_differences(&spring, &q, &v, coordinates);
        }
    }

    /// A spring–damper between a rigid body and an FFR mesh node in a tumbling state: the
    /// stiffness part of Q is −∂V/∂q (central differences of the potential), and the
    /// damping part is −c (dℓ/dt or dφ/dt along q̇) times the same gradient.
    #[test]
    fn forces_are_the_potential_gradient_and_rate() {
        let (q, v) = two_body_state(&[0.05, -0.02, 0.03], &[0.7, -0.4, 0.2]);
        let (body, flexible) = body_and_flexible_ends(3);
        for kind in [
            ForceKind::Linear {
                stiffness: 3.0,
                damping: 0.0,
                free_length: 0.2,
                curve: None,
            },
            ForceKind::Torsional {
                stiffness: 3.0,
                damping: 0.0,
                angle0: 0.4,
            },
        ] {
            let spring = ForceElement::new("s", kind.clone(), body.clone(), flexible.clone());
            let f = assert_forces_are_the_potential_gradient(&spring, &q, &v);
            let mut rate = 0.0;
            for c in 0..q.len() {
                rate += -f[c] * v[c];
            }
            // Damping alone: Q_d = −c ξ̇ ∇ξ with ξ the stretch or angle, V = ½kξ².
            let damped = ForceElement {
                kind: match kind {
                    ForceKind::Linear { free_length, .. } => ForceKind::Linear {
                        stiffness: 0.0,
                        damping: 2.0,
                        free_length,
                        curve: None,
                    },
                    ForceKind::Torsional { angle0, .. } => ForceKind::Torsional {
                        stiffness: 0.0,
                        damping: 2.0,
                        angle0,
                    },
                    ForceKind::Bushing { .. } | ForceKind::Stop(_) => {
                        unreachable!("not in this list")
                    }
                },
                ..spring.clone()
            };
            let mut fd = vec![0.0; q.len()];
            damped.add_forces(&q, &v, &mut fd);
            // With V = ½kξ²: ∇V = kξ∇ξ and dV/dt = kξ ξ̇, so ξ̇∇ξ = (dV/dt) ∇V / (2 k V).
            let potential = spring.potential(&q, &v);
            // |load| = k|ξ| = √(2kV) (tension or moment, sign aside).
            let load = spring.load(&q, &v);
            assert!((load * load - 2.0 * 3.0 * potential).abs() < 1e-12 * (1.0 + potential));
            for c in 0..q.len() {
                let expected = -2.0 * rate * (-f[c]) / (2.0 * 3.0 * potential);
                assert!(
                    (fd[c] - expected).abs() < 1e-6 * (1.0 + expected.abs()),
                    "{kind:?} damping {c}: {} vs {expected}",
                    fd[c]
                );
            }
        }
    }
}
