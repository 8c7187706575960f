//! Pneumatic tire mesher (thesis §2.1, §5.4.2.2): a cross-section profile, a NURBS curve
//! c(s) = (ρ, y) in the wheel's meridian plane (ρ from the wheel axis, y along it),
//! revolved about the axis and meshed with `plate_3443` elements, n around × m across.
//!
//! e₀ comes from the exact geometry. In the wheel frame (axis e_y) a mid-surface point is
//! X(θ, s) = ρ(s) e_r(θ) + y(s) e_y with e_r = (sin θ, 0, cos θ), e_θ = (cos θ, 0, −sin θ).
//! Elements are l = 2πR_ref/n long around (R_ref the largest ρ) and as wide as their arc
//! length across, so at a node r = X, r_x = (ρ/R_ref) e_θ, r_y = the unit profile tangent τ
//! and r_z = r_x × r_y/|r_x × r_y| = τ_y e_r − τ_ρ e_y (outward from the air cavity), with z
//! the physical thickness coordinate. Nodes are spaced evenly in arc length; elements are
//! assigned to the sections (bead, sidewall, tread, …) whose arc-length range holds their
//! centre line, each section with its own thickness and layer stack. The bead edges (j = 0
//! and j = m) are returned for tying to the rim.
//!
//! The geometric error report samples the ANCF mid-surface S(x, y, 0) e₀ and measures the
//! distance to the exact surface of revolution, which is the distance in the meridian plane
//! to the profile. Volumes compare Σ∫|J₀| dV with the exact shell volume by Pappus,
//! V = 2π ∫∫ (ρ + z n_ρ)(1 − κz) dz ds over the offset band of each section (n = (τ_y, −τ_ρ),
//! κ = τ′·n). This module is the project's own.

use crate::nurbs::Curve;
use crate::plate_mesh::{add_plate_grid, PlateGrid, PlateMesh};
use icada_solver::elements::{ElementError, PlateSpec};
use icada_solver::model::StructuralModel;
use icada_solver::quadrature::gauss_legendre;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// A tire cross-section revolved about the wheel axis, placed in the world.
#[derive(Debug, Clone)]
pub struct RevolvedProfile {
    /// Profile c(s) = (ρ, y, ·) in the wheel frame (m).
    pub profile: Curve,
    /// Wheel centre in the world (m).
    pub origin: Vector3<f64>,
    /// Columns: the wheel frame's x, y (the spin axis) and z in world axes.
    pub rotation: Matrix3<f64>,
}

/// One section across the tire (bead, sidewall, tread…) with its element spec.
#[derive(Debug, Clone)]
pub struct TireSection {
    pub name: String,
    /// Share of the profile's arc length (normalized over all sections).
    pub share: f64,
    /// Thickness, material/layers, formulation, quadrature (l and w are set by the mesher).
    pub spec: PlateSpec,
}

/// A pneumatic tire to mesh.
#[derive(Debug, Clone)]
pub struct PneumaticTire {
    pub geometry: RevolvedProfile,
    pub around: usize,
    pub across: usize,
    /// Sections from the first profile end to the last.
    pub sections: Vec<TireSection>,
    /// Per column across, an explicit quadrature rule (tread grooves, [`crate::tread`]);
    /// empty or None for the section's Gauss rule.
    pub rules: Vec<Option<Vec<icada_solver::elements::RulePoint>>>,
}

/// The meshed tire: the plate grid, its bead node rows and each column's section.
#[derive(Debug, Clone)]
pub struct TireMesh {
    pub mesh: PlateMesh,
    /// Nodes of the two bead edges (j = 0 and j = m), one per circumferential position.
    pub beads: [Vec<usize>; 2],
    /// Section index of each element column j.
    pub section_of: Vec<usize>,
    /// R_ref (m).
    pub reference_radius: f64,
}

/// Tire meshing failures.
#[derive(Debug, thiserror::Error)]
pub enum TireError {
    #[error("tire `{tire}`: {detail}")]
    Input { tire: String, detail: String },
    #[error("tire `{tire}`: element [{i},{j}]: {source}")]
    Element {
        tire: String,
        i: usize,
        j: usize,
        source: ElementError,
    },
}

/// Geometric error of a meshed tire against its exact surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometryReport {
    pub elements: usize,
    pub samples: usize,
    /// Largest and mean distance of the ANCF mid-surface from the exact one (m).
    pub max_distance: f64,
    pub mean_distance: f64,
    /// Σ∫|J₀| dV over the elements and the exact shell volume (m³).
    pub ancf_volume: f64,
    pub exact_volume: f64,
}

impl GeometryReport {
    /// (V_ANCF − V_exact)/V_exact.
    pub fn volume_error(&self) -> f64 {
        (self.ancf_volume - self.exact_volume) / self.exact_volume
    }
}

impl RevolvedProfile {
    /// World point and frame vectors at (θ, profile parameter u): X, ρ e_θ, τ, n (unit).
    fn frame(&self, theta: f64, u: f64) -> [Vector3<f64>; 4] {
        let [c, d, _] = self.profile.derivatives(u);
        let tau = d / d.norm();
        let er = Vector3::new(theta.sin(), 0.0, theta.cos());
        let et = Vector3::new(theta.cos(), 0.0, -theta.sin());
        let ey = Vector3::y();
        let x = c.x * er + c.y * ey;
        let ty = tau.x * er + tau.y * ey;
        let n = tau.y * er - tau.x * ey;
        let r = &self.rotation;
        [self.origin + r * x, r * (c.x * et), r * ty, r * n]
    }

    /// Largest ρ of the profile (m), sampled.
    pub fn max_radius(&self) -> f64 {
        let (a, b) = self.profile.domain();
        (0..=400)
            .map(|i| self.profile.point(a + (b - a) * i as f64 / 400.0).x)
            .fold(f64::MIN, f64::max)
    }

    /// ∫ g(ρ, y, τ, n, κ) ds over the arc-length range [s0, s1] (fractions of the length),
    /// by Gauss on the knot spans cut to the range.
    fn meridian_integral(
        &self,
        range: (f64, f64),
        g: impl Fn(Vector3<f64>, Vector3<f64>, Vector3<f64>, f64) -> f64,
    ) -> f64 {
        let us = self
            .profile
            .parameters_at_length_fractions(&[range.0, range.1]);
        let mut cuts = vec![us[0]];
        cuts.extend(
            self.profile
                .breakpoints()
                .into_iter()
                .filter(|&k| k > us[0] && k < us[1]),
        );
        cuts.push(us[1]);
        let mut total = 0.0;
        for w in cuts.windows(2) {
            for sub in 0..4 {
                let a = w[0] + (w[1] - w[0]) * sub as f64 / 4.0;
                let b = w[0] + (w[1] - w[0]) * (sub + 1) as f64 / 4.0;
                for (u, wt) in gauss_legendre(10, a, b) {
                    let [c, d1, d2] = self.profile.derivatives(u);
                    let speed = d1.norm();
                    let tau = d1 / speed;
                    let n = Vector3::new(tau.y, -tau.x, 0.0);
                    let kappa = d2.dot(&n) / (speed * speed);
                    total += wt * speed * g(c, tau, n, kappa);
                }
            }
        }
        total
    }

    /// Exact volume of a shell of thickness t on the arc-length range (m³).
    pub fn shell_volume(&self, range: (f64, f64), t: f64) -> f64 {
        let zs = gauss_legendre(2, -0.5 * t, 0.5 * t);
        2.0 * PI
            * self.meridian_integral(range, |c, _, n, kappa| {
                zs.iter()
                    .map(|&(z, w)| w * (c.x + z * n.x) * (1.0 - kappa * z))
                    .sum()
            })
    }

    /// Net pressure force p·2∫ρ dy on the half θ ∈ [0, π] of the offset surface z = z_s
    /// (along the wheel frame's x) per unit pressure (m²): the projected area.
    pub fn half_projected_area(&self, range: (f64, f64), z_s: f64) -> f64 {
        2.0 * self.meridian_integral(range, |c, tau, n, kappa| {
            (c.x + z_s * n.x) * tau.y * (1.0 - kappa * z_s)
        })
    }

    /// Distance of a world point from the surface of revolution (m).
    pub fn distance(&self, p: &Vector3<f64>) -> f64 {
        let q = self.meridian(p);
        self.profile.distance(&q)
    }

    /// Distance from a world point near the profile parameter `u` (Newton from there).
    pub fn distance_near(&self, p: &Vector3<f64>, u: f64) -> f64 {
        let q = self.meridian(p);
        let u = self.profile.closest_parameter_from(&q, u);
        (self.profile.point(u) - q).norm()
    }

    /// (ρ, y, 0) of a world point in the meridian plane.
    fn meridian(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let local = self.rotation.transpose() * (p - self.origin);
        let rho = (local.x * local.x + local.z * local.z).sqrt();
        Vector3::new(rho, local.y, 0.0)
    }
}

/// Section index of each of `m` columns (by the column centre's arc-length fraction) and
/// the sections' arc-length ranges. Section edges that fall inside a column move to its
/// edge; the volume report therefore compares with the design as meshed.
pub(crate) fn section_layout(sections: &[TireSection], m: usize) -> (Vec<usize>, Vec<(f64, f64)>) {
    let total: f64 = sections.iter().map(|s| s.share).sum();
    let mut ranges = Vec::new();
    let mut s = 0.0;
    for sec in sections {
        let e = s + sec.share / total;
        ranges.push((s, e));
        s = e;
    }
    if let Some(last) = ranges.last_mut() {
        last.1 = 1.0;
    }
    let of = (0..m)
        .map(|j| {
            let mid = (j as f64 + 0.5) / m as f64;
            ranges
                .iter()
                .position(|r| mid < r.1)
                .unwrap_or(ranges.len() - 1)
        })
        .collect();
    (of, ranges)
}

/// Meshes a pneumatic tire into `model`.
pub fn add_pneumatic_tire(
    model: &mut StructuralModel,
    name: &str,
    tire: &PneumaticTire,
) -> Result<TireMesh, TireError> {
    let input = |detail: String| TireError::Input {
        tire: name.to_string(),
        detail,
    };
    if tire.around < 3 || tire.across < 1 {
        return Err(input(format!(
            "{} × {} elements: need at least 3 around and 1 across",
            tire.around, tire.across
        )));
    }
    if tire.sections.is_empty() {
        return Err(input("no sections".into()));
    }
    if let Some(s) = tire
        .sections
        .iter()
        .find(|s| s.share.is_nan() || s.share <= 0.0)
    {
        return Err(input(format!(
            "section `{}` has a non-positive share",
            s.name
        )));
    }
    let g = &tire.geometry;
    let (a, b) = g.profile.domain();
    if let Some(i) = (0..=200).find(|&i| g.profile.point(a + (b - a) * i as f64 / 200.0).x <= 0.0) {
        return Err(input(format!(
            "the profile reaches the wheel axis (ρ ≤ 0) near sample {i} of 200"
        )));
    }
    let (n, m) = (tire.around, tire.across);
    let r_ref = g.max_radius();
    let length = g.profile.length();
    let fractions: Vec<f64> = (0..=m).map(|j| j as f64 / m as f64).collect();
    let us = g.profile.parameters_at_length_fractions(&fractions);
    let (section_of, _) = section_layout(&tire.sections, m);
    let l = 2.0 * PI * r_ref / n as f64;
    let w = length / m as f64;
    let grid = PlateGrid {
        n,
        m,
        closed: (true, false),
    };
    let mesh = add_plate_grid(
        model,
        name,
        &grid,
        |i, j| {
            let theta = 2.0 * PI * i as f64 / n as f64;
            let [x, t_round, tau, normal] = g.frame(theta, us[j]);
            [x, t_round / r_ref, tau, normal]
        },
        |_, j| {
            let mut spec = tire.sections[section_of[j]].spec.clone();
            spec.length = l;
            spec.width = w;
            if let Some(Some(rule)) = tire.rules.get(j) {
                spec.rule = Some(rule.clone());
            }
            spec
        },
    )
    .map_err(|(i, j, source)| TireError::Element {
        tire: name.to_string(),
        i,
        j,
        source,
    })?;
    let beads = [
        (0..n).map(|i| mesh.grid[i][0]).collect(),
        (0..n).map(|i| mesh.grid[i][m]).collect(),
    ];
    Ok(TireMesh {
        mesh,
        beads,
        section_of,
        reference_radius: r_ref,
    })
}

/// Volume Σ∫|J₀| dV of one plate element (m³), by Gauss (6 × 6 in-plane, 2 through).
pub fn element_volume(element: &icada_solver::elements::Element) -> f64 {
    let (l, w) = element.extents();
    let t = element.thickness();
    let e0 = element.reference();
    let mut v = 0.0;
    for (x, wx) in gauss_legendre(6, 0.0, l) {
        for (y, wy) in gauss_legendre(6, 0.0, w) {
            for (z, wz) in gauss_legendre(2, -0.5 * t, 0.5 * t) {
                let (_, g) = element.shape_at([x, y, z]);
                let mut j0: Matrix3<f64> = Matrix3::zeros();
                for (k, gk) in g.iter().enumerate() {
                    for a in 0..3 {
                        for c in 0..3 {
                            j0[(a, c)] += e0[3 * k + a] * gk[c];
                        }
                    }
                }
                v += wx * wy * wz * j0.determinant().abs();
            }
        }
    }
    v
}

/// Geometric error of a meshed tire: `samples` × `samples` points per element.
pub fn geometry_report(
    model: &StructuralModel,
    mesh: &TireMesh,
    tire: &PneumaticTire,
    samples: usize,
) -> GeometryReport {
    let mut max: f64 = 0.0;
    let mut sum = 0.0;
    let mut count = 0;
    let mut ancf_volume = 0.0;
    let m = tire.across;
    let fractions: Vec<f64> = (0..m * samples)
        .map(|k| (k as f64 + 0.5) / (m * samples) as f64)
        .collect();
    let guesses = tire
        .geometry
        .profile
        .parameters_at_length_fractions(&fractions);
    for row in &mesh.mesh.elements {
        for (j, &e) in row.iter().enumerate() {
            let el = &model.elements[e].element;
            let (l, w) = el.extents();
            for a in 0..samples {
                for b in 0..samples {
                    let x = l * (a as f64 + 0.5) / samples as f64;
                    let y = w * (b as f64 + 0.5) / samples as f64;
                    let p = el.position(el.reference(), [x, y, 0.0]);
                    let guess = guesses[j * samples + b];
                    let d = tire
                        .geometry
                        .distance_near(&Vector3::new(p[0], p[1], p[2]), guess);
                    max = max.max(d);
                    sum += d;
                    count += 1;
                }
            }
            ancf_volume += element_volume(el);
        }
    }
    // Exact volume of the design as meshed: each column's arc-length range with the
    // thickness of the section it was assigned to.
    let exact_volume = mesh
        .section_of
        .iter()
        .enumerate()
        .map(|(j, &sec)| {
            let range = (j as f64 / m as f64, (j + 1) as f64 / m as f64);
            tire.geometry
                .shell_volume(range, tire.sections[sec].spec.thickness)
        })
        .sum();
    GeometryReport {
        elements: mesh.mesh.n * mesh.mesh.m,
        samples: count,
        max_distance: max,
        mean_distance: sum / count as f64,
        ancf_volume,
        exact_volume,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam_mesh::empty_model;
    use icada_solver::elements::{Formulation, PlateMaterial, PlateQuadrature};
    use icada_solver::material::LinearElastic;

    /// A circular cross-section (a torus) from a rational quadratic full circle.
    fn torus_profile(r: f64, a: f64) -> Curve {
        let w = std::f64::consts::FRAC_1_SQRT_2;
        // Start at the inner point (ρ = r − a, y = 0) going to −y first, so the normal
        // (τ_y, −τ_ρ) points away from the tube centre.
        let pts = [
            [r - a, 0.0],
            [r - a, -a],
            [r, -a],
            [r + a, -a],
            [r + a, 0.0],
            [r + a, a],
            [r, a],
            [r - a, a],
            [r - a, 0.0],
        ];
        let knots = vec![
            0.0, 0.0, 0.0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1.0, 1.0, 1.0,
        ];
        let rows: Vec<Vec<f64>> = pts.iter().map(|p| p.to_vec()).collect();
        let weights = [1.0, w, 1.0, w, 1.0, w, 1.0, w, 1.0];
        Curve::new("torus", 2, knots, &rows, Some(&weights)).unwrap()
    }

    fn tire(around: usize, across: usize, t: f64) -> PneumaticTire {
        PneumaticTire {
            geometry: RevolvedProfile {
                profile: torus_profile(0.5, 0.15),
                origin: Vector3::zeros(),
                rotation: Matrix3::identity(),
            },
            around,
            across,
            sections: vec![TireSection {
                name: "all".into(),
                share: 1.0,
                spec: PlateSpec {
                    formulation: Formulation::Gcm,
                    material: PlateMaterial::Isotropic(LinearElastic {
                        youngs_modulus: 1e7,
                        poisson_ratio: 0.3,
                        density: 1000.0,
                    }),
                    length: 1.0,
                    width: 1.0,
                    thickness: t,
                    shear_correction: 1.0,
                    quadrature: PlateQuadrature::default(),
                    rule: None,
                },
            }],
            rules: Vec::new(),
        }
    }

    #[test]
    fn exact_integrals_of_a_torus() {
        let t = tire(8, 4, 0.02);
        let (r, a) = (0.5, 0.15);
        // Pappus: V = 2πR · 2πa t exactly for a torus shell.
        let v = t.geometry.shell_volume((0.0, 1.0), 0.02);
        assert!((v - 4.0 * PI * PI * r * a * 0.02).abs() < 1e-12 * v, "{v}");
        // For a closed section 2∮ρ dy is twice the enclosed area (Green), whatever R is.
        let area = t.geometry.half_projected_area((0.0, 1.0), 0.0);
        assert!((area - 2.0 * PI * a * a).abs() < 1e-10, "{area}");
    }

    /// The mid-surface is cubic Hermite around and across: distance error O(h⁴). The
    /// thickness direction r_z is bilinear between unit nodal normals, so |r_z| < 1 between
    /// nodes and the volume converges at second order (−22 % at 8 × 4 on this fat torus).
    #[test]
    fn geometric_error_falls_with_refinement() {
        let mut last: Option<GeometryReport> = None;
        for k in [1, 2, 4] {
            let t = tire(8 * k, 4 * k, 0.02);
            let mut model = empty_model("tire", 3);
            let mesh = add_pneumatic_tire(&mut model, "t", &t).unwrap();
            let rep = geometry_report(&model, &mesh, &t, 4);
            if let Some(prev) = last {
                let rate_d = (prev.max_distance / rep.max_distance).log2();
                let rate_v = (prev.volume_error() / rep.volume_error()).log2();
                assert!(rate_d > 3.0, "distance order {rate_d}: {rep:?}");
                assert!(rate_v > 1.9, "volume order {rate_v}: {rep:?}");
            }
            last = Some(rep);
        }
    }
}
