//! Plate/shell element laws (thesis §2.1, §2.4, §3.5, eq. 30–31): quadrature rules as data,
//! materials (isotropic, layered orthotropic with ply angles, Mooney–Rivlin) and the GCM,
//! ECM and SSM formulations, all as sums of kernel terms.
//!
//! - Rules: per element a list of integration points (x, y, z) and weights; by default the
//!   tensor Gauss rule n_x × n_y in-plane and n_z points through the thickness of each layer
//!   (7 × 7 × 3, §2.5.3). Layers are thickness subdomains of the integration (§2.4).
//! - Local frame per point: a₁ along J₀ e_x, a₃ the mid-surface normal, a₂ = a₃ × a₁; ply
//!   angles rotate the material axes about a₃ (eq. 9–10). Laws are written in that frame and
//!   pushed to the global reference frame as D = Tᵀ D_local T, T the Voigt map ε ↦ Aᵀ ε A.
//! - SSM for plates (eq. 30–31): ε^c from the mid-surface gradients (z = 0), E^c the full
//!   law, E^k without coupling between the thickness strain ε33 and the others. Unlike the
//!   beams (eq. 25/29, E^k diagonal), the in-plane block of E^k keeps the plane-stress
//!   coupling Q = E/(1−ν²)[[1, ν], [ν, 1]]: Poisson locking of plates comes from the ε33
//!   coupling, and a diagonal in-plane block would turn plate bending into beam bending
//!   (δ would miss the (1−ν²) of the plate-strip solution). ECM uses the same E^k as D₀ on
//!   the full rule and D − D₀ on the mid-surface of each layer.
//! - Mooney–Rivlin: deviatoric energy on the full rule, volumetric energy on a rule with
//!   fewer points through the thickness and, with `reduced_in_plane`, in the plane
//!   (selectively reduced integration, §3.6.3). On a grooved element's explicit rule the
//!   reduced rule has one point through the material of each lateral abscissa, at its
//!   centroid, and optionally fewer along x; the lateral subdomain points stay (the thesis
//!   leaves reduced subdomain integration open).

use super::continuum::{Constitutive, Law, Point, PointBlocks, Term};
use super::{
    physical_gradients, plate_3443, points, split_points, ElementError, Formulation, MassPoint,
    RulePoint,
};
use crate::hyperelastic::MooneyRivlinPart;
use crate::material::LinearElastic;
use crate::quadrature::gauss_legendre;
use nalgebra::{Matrix3, Matrix6, Vector3};
use serde::{Deserialize, Serialize};

/// Orthotropic elastic constants in the material axes (1 along the fibres, 3 the normal).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Orthotropic {
    /// E1, E2, E3 (Pa).
    pub youngs_moduli: [f64; 3],
    /// ν12, ν13, ν23 (–).
    pub poisson_ratios: [f64; 3],
    /// G23, G13, G12 (Pa).
    pub shear_moduli: [f64; 3],
    /// ρ (kg/m³).
    pub density: f64,
}

impl Orthotropic {
    /// Isotropic constants as an orthotropic set.
    pub fn isotropic(m: &LinearElastic) -> Self {
        let g = m.shear_modulus();
        Orthotropic {
            youngs_moduli: [m.youngs_modulus; 3],
            poisson_ratios: [m.poisson_ratio; 3],
            shear_moduli: [g; 3],
            density: m.density,
        }
    }

    /// Compliance S (Voigt [11, 22, 33, 23, 13, 12], engineering shear).
    fn compliance(&self) -> Matrix6<f64> {
        let [e1, e2, e3] = self.youngs_moduli;
        let [n12, n13, n23] = self.poisson_ratios;
        let [g23, g13, g12] = self.shear_moduli;
        let mut s = Matrix6::zeros();
        s[(0, 0)] = 1.0 / e1;
        s[(1, 1)] = 1.0 / e2;
        s[(2, 2)] = 1.0 / e3;
        s[(0, 1)] = -n12 / e1;
        s[(1, 0)] = -n12 / e1;
        s[(0, 2)] = -n13 / e1;
        s[(2, 0)] = -n13 / e1;
        s[(1, 2)] = -n23 / e2;
        s[(2, 1)] = -n23 / e2;
        s[(3, 3)] = 1.0 / g23;
        s[(4, 4)] = 1.0 / g13;
        s[(5, 5)] = 1.0 / g12;
        s
    }

    /// Full stiffness C = S⁻¹ with shear correction `ks` on the transverse shears 23, 13.
    pub fn stiffness(&self, ks: f64) -> Option<Matrix6<f64>> {
        let mut c = self.compliance().try_inverse()?;
        c[(3, 3)] *= ks;
        c[(4, 4)] *= ks;
        Some(c)
    }

    /// E^k: plane-stress in-plane block Q (from S), E3 on ε33 alone, transverse shears.
    pub fn uncoupled(&self, ks: f64) -> Option<Matrix6<f64>> {
        let s = self.compliance();
        let idx = [0, 1, 5];
        let sp = Matrix3::from_fn(|i, j| s[(idx[i], idx[j])]);
        let q = sp.try_inverse()?;
        let mut c = Matrix6::zeros();
        for i in 0..3 {
            for j in 0..3 {
                c[(idx[i], idx[j])] = q[(i, j)];
            }
        }
        c[(2, 2)] = self.youngs_moduli[2];
        c[(3, 3)] = ks * self.shear_moduli[0];
        c[(4, 4)] = ks * self.shear_moduli[1];
        Some(c)
    }

    fn check(&self) -> Result<(), ElementError> {
        for (i, v) in self
            .youngs_moduli
            .iter()
            .chain(&self.shear_moduli)
            .enumerate()
        {
            if !(*v > 0.0 && v.is_finite()) {
                return Err(ElementError::NonPositiveParameter {
                    what: format!("elastic modulus #{}", i + 1),
                    value: *v,
                });
            }
        }
        if self.density.is_nan() || self.density < 0.0 {
            return Err(ElementError::NonPositiveParameter {
                what: "density".into(),
                value: self.density,
            });
        }
        let c = self
            .stiffness(1.0)
            .ok_or(ElementError::NonPositiveParameter {
                what: "orthotropic stiffness determinant".into(),
                value: 0.0,
            })?;
        let eig = nalgebra::SymmetricEigen::new(c).eigenvalues;
        if eig.iter().any(|&l| l <= 0.0) {
            return Err(ElementError::NonPositiveParameter {
                what:
                    "smallest eigenvalue of the orthotropic stiffness (Poisson ratios inadmissible)"
                        .into(),
                value: eig.min(),
            });
        }
        Ok(())
    }
}

/// One layer of a laminate, bottom (z = −t/2) to top.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Layer thickness (m).
    pub thickness: f64,
    pub material: Orthotropic,
    /// Fibre angle about the normal from the element x direction (degrees).
    pub angle_deg: f64,
}

/// Plate materials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum PlateMaterial {
    Isotropic(LinearElastic),
    Layered(Vec<Layer>),
    /// U = μ10(Ī1−3) + μ01(Ī2−3) + ½k(J−1)² (Pa), density ρ (kg/m³).
    MooneyRivlin {
        mu10: f64,
        mu01: f64,
        k: f64,
        density: f64,
    },
}

/// Integration points of the plate rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlateQuadrature {
    /// Gauss points along x and y.
    pub in_plane: [usize; 2],
    /// Gauss points through the thickness of each layer.
    pub thickness: usize,
    /// Points through the thickness for the reduced (Mooney–Rivlin volumetric) rule.
    pub reduced_thickness: usize,
    /// Gauss points along x and y of the reduced rule (None: those of the full rule). On an
    /// element with an explicit (grooved) rule only the x count applies: its lateral
    /// subdomain points stay.
    #[serde(default)]
    pub reduced_in_plane: Option<[usize; 2]>,
}

impl Default for PlateQuadrature {
    fn default() -> Self {
        PlateQuadrature {
            in_plane: [7, 7],
            thickness: 3,
            reduced_thickness: 1,
            reduced_in_plane: None,
        }
    }
}

/// Everything that defines one plate element except its nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlateSpec {
    pub formulation: Formulation,
    pub material: PlateMaterial,
    /// Element parameter length l along x (m).
    pub length: f64,
    /// Element parameter width w along y (m).
    pub width: f64,
    /// Thickness t along z (m).
    pub thickness: f64,
    /// Shear correction on the transverse shears (default 1).
    pub shear_correction: f64,
    pub quadrature: PlateQuadrature,
    /// Explicit rule replacing the Gauss rule: (ξ, η, ζ) ∈ [0,1]² × [−½,½] and weights as
    /// fractions of the element's parameter volume (single-material plates only).
    pub rule: Option<Vec<RulePoint>>,
}

/// Points of one material region: (x, y, z) physical parameters and weights (m³ per unit
/// |J₀|), with the layer index.
struct Region {
    points: Vec<RulePoint>,
    reduced: Vec<RulePoint>,
    layer: usize,
}

fn regions(spec: &PlateSpec, layers: &[(f64, f64)]) -> Vec<Region> {
    let (l, w, t) = (spec.length, spec.width, spec.thickness);
    if let Some(rule) = &spec.rule {
        let pts: Vec<RulePoint> = rule
            .iter()
            .map(|&(p, wt)| ([p[0] * l, p[1] * w, p[2] * t], wt * l * w * t))
            .collect();
        let reduced = reduce_through_thickness(&pts, spec.quadrature.reduced_in_plane, l);
        return vec![Region {
            points: pts,
            reduced,
            layer: 0,
        }];
    }
    let q = spec.quadrature;
    let [rx, ry] = q.reduced_in_plane.unwrap_or(q.in_plane);
    layers
        .iter()
        .enumerate()
        .map(|(layer, &(z0, z1))| {
            let tensor = |nx: usize, ny: usize, nz: usize| {
                let (xs, ys) = (gauss_legendre(nx, 0.0, l), gauss_legendre(ny, 0.0, w));
                let zs = gauss_legendre(nz, z0, z1);
                let mut pts = Vec::with_capacity(xs.len() * ys.len() * zs.len());
                for &(x, wx) in &xs {
                    for &(y, wy) in &ys {
                        for &(z, wz) in &zs {
                            pts.push(([x, y, z], wx * wy * wz));
                        }
                    }
                }
                pts
            };
            Region {
                points: tensor(q.in_plane[0], q.in_plane[1], q.thickness),
                reduced: tensor(rx, ry, q.reduced_thickness),
                layer,
            }
        })
        .collect()
}

/// For explicit rules: one point through the material of each in-plane point, at the
/// weighted mean z of its thickness points (the midpoint of the material interval, where the
/// one-point Gauss rule lies) carrying their weight. With a reduced count n_x along x, each
/// lateral abscissa's column is then integrated by n_x Gauss points along [0, l] at its
/// mean z, with the column's weight shared by the Gauss weights.
fn reduce_through_thickness(
    points: &[RulePoint],
    reduced_in_plane: Option<[usize; 2]>,
    l: f64,
) -> Vec<RulePoint> {
    let same = |a: f64, b: f64| (a - b).abs() < 1e-14 * (1.0 + a.abs());
    // (x, y) → (Σ w z, Σ w)
    let mut columns: Vec<([f64; 2], f64, f64)> = Vec::new();
    for &(p, w) in points {
        match columns
            .iter_mut()
            .find(|(q, _, _)| same(q[0], p[0]) && same(q[1], p[1]))
        {
            Some((_, wz, wq)) => {
                *wz += w * p[2];
                *wq += w;
            }
            None => columns.push(([p[0], p[1]], w * p[2], w)),
        }
    }
    let Some([nx, _]) = reduced_in_plane else {
        return columns
            .into_iter()
            .map(|(q, wz, w)| ([q[0], q[1], wz / w], w))
            .collect();
    };
    // y → (Σ w z, Σ w) over the column's x points.
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    for (q, wz, w) in columns {
        match rows.iter_mut().find(|(y, _, _)| same(*y, q[1])) {
            Some((_, rz, rw)) => {
                *rz += wz;
                *rw += w;
            }
            None => rows.push((q[1], wz, w)),
        }
    }
    let xs = gauss_legendre(nx, 0.0, l);
    rows.into_iter()
        .flat_map(|(y, wz, w)| xs.iter().map(move |&(x, wx)| ([x, y, wz / w], w * wx / l)))
        .collect()
}

fn positive(v: f64) -> bool {
    v > 0.0 && v.is_finite()
}

/// Voigt map T with ε' = Aᵀ ε A (engineering shear) for a 3 × 3 frame A.
pub fn solid_strain_transform(a: &Matrix3<f64>) -> Matrix6<f64> {
    const P: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];
    Matrix6::from_fn(|vt, vs| {
        let (i, j) = P[vt];
        let (p, q) = P[vs];
        let c = if p == q {
            a[(p, i)] * a[(p, j)]
        } else {
            a[(p, i)] * a[(q, j)] + a[(q, i)] * a[(p, j)]
        };
        let source = if p == q { 1.0 } else { 0.5 };
        let target = if i == j { 1.0 } else { 2.0 };
        target * source * c
    })
}

/// Local frame [a₁, a₂, a₃] at a point from J₀ (a₃ the mid-surface normal).
fn local_frame(j0: &Matrix3<f64>) -> Matrix3<f64> {
    let tx: Vector3<f64> = j0.column(0).into();
    let ty: Vector3<f64> = j0.column(1).into();
    let n = tx.cross(&ty).normalize();
    let a1 = (tx - n * n.dot(&tx)).normalize();
    let a2 = n.cross(&a1);
    Matrix3::from_columns(&[a1, a2, n])
}

fn rotation_about_normal(deg: f64) -> Matrix3<f64> {
    let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Lamé constants when the plate law is frame-independent (isotropic, k_s = 1).
fn isotropic_law(material: &PlateMaterial, ks: f64) -> Option<(f64, f64)> {
    match material {
        PlateMaterial::Isotropic(m) if ks == 1.0 => Some((m.lame_lambda(), m.shear_modulus())),
        _ => None,
    }
}

impl PlateMaterial {
    /// A tread-like laminate for kernel benchmarks and tests: rubber, two ±20° steel-cord
    /// plies, rubber (the tire's kind of law), with the given rubber and cord thicknesses (m).
    #[doc(hidden)]
    pub fn tread_laminate_sample(rubber: f64, cord: f64) -> Self {
        let rubber_ply = Orthotropic::isotropic(&LinearElastic {
            youngs_modulus: 2.0e7,
            poisson_ratio: 0.45,
            density: 1100.0,
        });
        let cord_ply = Orthotropic {
            youngs_moduli: [1.0e10, 2.0e7, 2.0e7],
            poisson_ratios: [0.3, 0.3, 0.45],
            shear_moduli: [5.0e6, 5.0e6, 5.0e6],
            density: 2500.0,
        };
        let layer = |thickness: f64, material: Orthotropic, angle_deg: f64| Layer {
            thickness,
            material,
            angle_deg,
        };
        PlateMaterial::Layered(vec![
            layer(rubber, rubber_ply, 0.0),
            layer(cord, cord_ply, 20.0),
            layer(cord, cord_ply, -20.0),
            layer(rubber, rubber_ply, 0.0),
        ])
    }
}

/// Builds the law and mass rule of a plate element.
pub(super) fn build(
    spec: &PlateSpec,
    e0: &[f64],
) -> Result<(Law<3, 16, 6>, Vec<MassPoint>), ElementError> {
    for (what, value) in [
        ("element length", spec.length),
        ("element width", spec.width),
        ("thickness", spec.thickness),
        ("shear correction", spec.shear_correction),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(ElementError::NonPositive { what, value });
        }
    }
    let q = spec.quadrature;
    let [rx, ry] = q.reduced_in_plane.unwrap_or(q.in_plane);
    super::check_gauss_points(&[
        ("plate rule along x", q.in_plane[0]),
        ("plate rule along y", q.in_plane[1]),
        ("plate rule through the thickness", q.thickness),
        (
            "reduced plate rule through the thickness",
            q.reduced_thickness,
        ),
        ("reduced plate rule along x", rx),
        ("reduced plate rule along y", ry),
    ])?;
    let (l, w, t) = (spec.length, spec.width, spec.thickness);
    let shape = |x: [f64; 3]| plate_3443::shape(l, w, x[0], x[1], x[2]);
    let mid = |x: [f64; 3]| [x[0], x[1], 0.0];
    let ks = spec.shear_correction;
    // Layer stack: (z0, z1), material constants, angle.
    let stack: Vec<(f64, f64, Orthotropic, f64)> = match &spec.material {
        PlateMaterial::Isotropic(m) => {
            if !positive(m.youngs_modulus)
                || m.poisson_ratio.is_nan()
                || m.poisson_ratio <= -1.0
                || m.poisson_ratio >= 0.5
            {
                return Err(ElementError::NonPositiveParameter {
                    what: "Young's modulus / admissible ν".into(),
                    value: m.youngs_modulus,
                });
            }
            vec![(-0.5 * t, 0.5 * t, Orthotropic::isotropic(m), 0.0)]
        }
        PlateMaterial::Layered(layers) => {
            if layers.is_empty() {
                return Err(ElementError::LayerThickness {
                    total: 0.0,
                    thickness: t,
                });
            }
            let total: f64 = layers.iter().map(|ly| ly.thickness).sum();
            if layers.iter().any(|ly| !positive(ly.thickness)) || (total - t).abs() > 1e-9 * t {
                return Err(ElementError::LayerThickness {
                    total,
                    thickness: t,
                });
            }
            if spec.rule.is_some() {
                return Err(ElementError::Unsupported {
                    kind: "plate-3443",
                    formulation: "explicit quadrature rule with layers",
                    available: "explicit rules for single-material plates".into(),
                });
            }
            let mut z = -0.5 * t;
            let mut out = Vec::new();
            for ly in layers {
                ly.material.check()?;
                out.push((z, z + ly.thickness, ly.material, ly.angle_deg));
                z += ly.thickness;
            }
            out
        }
        PlateMaterial::MooneyRivlin {
            mu10,
            mu01,
            k,
            density,
        } => {
            for (what, v, strict) in [
                ("mu10", *mu10, true),
                ("mu01", *mu01, false),
                ("k", *k, true),
                ("density", *density, false),
            ] {
                if !(v.is_finite() && (if strict { v > 0.0 } else { v >= 0.0 })) {
                    return Err(ElementError::NonPositiveParameter {
                        what: format!("Mooney–Rivlin {what}"),
                        value: v,
                    });
                }
            }
            if spec.formulation != Formulation::Gcm {
                return Err(ElementError::Unsupported {
                    kind: "plate-3443",
                    formulation: spec.formulation.name(),
                    available: "GCM with Mooney–Rivlin".into(),
                });
            }
            let placeholder = Orthotropic {
                youngs_moduli: [1.0; 3],
                poisson_ratios: [0.0; 3],
                shear_moduli: [1.0; 3],
                density: *density,
            };
            vec![(-0.5 * t, 0.5 * t, placeholder, 0.0)]
        }
    };
    let bounds: Vec<(f64, f64)> = stack.iter().map(|s| (s.0, s.1)).collect();
    let regions = regions(spec, &bounds);
    let mut terms = Vec::new();
    let mut mass_rule = Vec::new();
    for region in &regions {
        let (_, _, mat, angle) = stack[region.layer];
        let full = points(e0, &region.points, 1.0, &shape)?;
        for (p, &(x, _)) in full.iter().zip(&region.points) {
            mass_rule.push((x, p.w, mat.density));
        }
        if let PlateMaterial::MooneyRivlin { mu10, mu01, k, .. } = spec.material {
            terms.push(Term::Plain {
                points: full.into(),
                law: Constitutive::MooneyRivlin(MooneyRivlinPart::Deviatoric { mu10, mu01 }),
            });
            let reduced = points(e0, &region.reduced, 1.0, &shape)?;
            terms.push(Term::Plain {
                points: reduced.into(),
                law: Constitutive::MooneyRivlin(MooneyRivlinPart::Volumetric { k }),
            });
            continue;
        }
        let bad = || ElementError::NonPositiveParameter {
            what: "orthotropic stiffness".into(),
            value: 0.0,
        };
        let c_local = mat.stiffness(ks).ok_or_else(bad)?;
        let ek_local = mat.uncoupled(ks).ok_or_else(bad)?;
        // The ply's material axes at each point: the local frame of J₀ turned by the ply
        // angle. The law is given in them (PointBlocks::in_axes), or rotated (SSM).
        let frames = |pts: &[RulePoint]| -> Result<Vec<Matrix3<f64>>, ElementError> {
            pts.iter()
                .map(|&(x, _)| {
                    let (_, grad) = shape(x);
                    let (j0, _) = physical_gradients(e0, &grad, x)?;
                    Ok(local_frame(&j0) * rotation_about_normal(angle))
                })
                .collect()
        };
        let rotate =
            |pts: &[RulePoint], d: &Matrix6<f64>| -> Result<Vec<Matrix6<f64>>, ElementError> {
                Ok(frames(pts)?
                    .iter()
                    .map(|a| {
                        let tm = solid_strain_transform(a);
                        tm.transpose() * d * tm
                    })
                    .collect())
            };
        let ply = |points: Vec<Point<3, 16>>, rule: &[RulePoint], d: Matrix6<f64>| {
            Ok::<_, ElementError>(Term::Plain {
                points: PointBlocks::in_axes(points, &frames(rule)?),
                law: Constitutive::Linear(d),
            })
        };
        match spec.formulation {
            Formulation::Gcm if isotropic_law(&spec.material, ks).is_some() => {
                let (lambda, mu) = isotropic_law(&spec.material, ks).expect("checked");
                terms.push(Term::Plain {
                    points: full.into(),
                    law: Constitutive::Isotropic { lambda, mu },
                });
            }
            Formulation::Gcm => {
                terms.push(ply(full, &region.points, c_local)?);
            }
            Formulation::Ecm => {
                let mid_rule: Vec<RulePoint> = region
                    .reduced
                    .iter()
                    .map(|&(x, wt)| {
                        (
                            [
                                x[0],
                                x[1],
                                0.5 * (bounds[region.layer].0 + bounds[region.layer].1),
                            ],
                            wt,
                        )
                    })
                    .collect();
                let reduced = points(e0, &mid_rule, 1.0, &shape)?;
                // D₀ on the full rule, D_ν on the centre line (beam::ecm), each in ply axes.
                terms.push(ply(full, &region.points, ek_local)?);
                terms.push(ply(reduced, &mid_rule, c_local - ek_local)?);
            }
            Formulation::Ssm => {
                let split = split_points(e0, &region.points, 1.0, &shape, mid)?;
                terms.push(Term::Split {
                    points: split,
                    ec: rotate(&region.points, &c_local)?,
                    ek: rotate(&region.points, &ek_local)?,
                });
            }
            other => {
                return Err(ElementError::Unsupported {
                    kind: "plate-3443",
                    formulation: other.name(),
                    available: "GCM, ECM, SSM".into(),
                })
            }
        }
    }
    Ok((Law::new(terms, 4), mass_rule))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reduced rule of an explicit (grooved) rule keeps each column's volume and its
    /// material centroid, with or without fewer points along x: a column whose material is
    /// z ∈ [−0.3, 0.5] (trimmed from below) gets its point at z = 0.1, not at the mid-plane.
    #[test]
    fn reduced_explicit_rule_keeps_volume_and_centroid() {
        let (l, w) = (2.0, 1.0);
        let mut rule = Vec::new();
        for &(x, wx) in &gauss_legendre(3, 0.0, l) {
            for (y, wy, lo) in [(0.25, 0.5, -0.5), (0.75, 0.5, -0.3)] {
                for &(z, wz) in &gauss_legendre(3, lo, 0.5) {
                    rule.push(([x, y * w, z], wx * wy * wz));
                }
            }
        }
        let volume: f64 = rule.iter().map(|p| p.1).sum();
        for reduced in [None, Some([2, 1]), Some([1, 1])] {
            let r = reduce_through_thickness(&rule, reduced, l);
            let v: f64 = r.iter().map(|p| p.1).sum();
            assert!((v - volume).abs() < 1e-14, "{reduced:?}: {v} vs {volume}");
            let trimmed: Vec<_> = r.iter().filter(|p| p.0[1] > 0.5).collect();
            assert!(trimmed.iter().all(|p| (p.0[2] - 0.1).abs() < 1e-14));
            let along_x = reduced.map_or(3, |[nx, _]| nx);
            assert_eq!(r.len(), 2 * along_x, "{reduced:?}");
        }
    }

    #[test]
    fn strain_transform_matches_tensor_rotation() {
        let a = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        let eps = Matrix3::new(0.1, 0.02, -0.03, 0.02, -0.2, 0.05, -0.03, 0.05, 0.07);
        let rotated = a.transpose() * eps * a;
        let v = |m: &Matrix3<f64>| {
            nalgebra::Vector6::new(
                m[(0, 0)],
                m[(1, 1)],
                m[(2, 2)],
                2.0 * m[(1, 2)],
                2.0 * m[(0, 2)],
                2.0 * m[(0, 1)],
            )
        };
        let t = solid_strain_transform(&a);
        assert!((t * v(&eps) - v(&rotated)).amax() < 1e-15);
    }

    fn ply() -> Orthotropic {
        Orthotropic {
            youngs_moduli: [1.4e11, 1.0e10, 8.0e9],
            poisson_ratios: [0.3, 0.25, 0.4],
            shear_moduli: [3.5e9, 5.0e9, 4.5e9],
            density: 1600.0,
        }
    }

    /// σ = C ε is the gradient of U = ½ εᵀ C ε: C is symmetric and matches a central
    /// difference of U; the same for the uncoupled E^k.
    #[test]
    fn orthotropic_stress_is_the_energy_gradient() {
        let eps = nalgebra::Vector6::new(1e-3, -2e-3, 5e-4, 3e-4, -1e-3, 2e-3);
        for c in [ply().stiffness(0.9).unwrap(), ply().uncoupled(0.9).unwrap()] {
            assert!((c - c.transpose()).amax() <= 1e-9 * c.amax());
            let energy = |e: &nalgebra::Vector6<f64>| 0.5 * e.dot(&(c * e));
            let s = c * eps;
            for v in 0..6 {
                let h = 1e-7;
                let (mut a, mut b) = (eps, eps);
                a[v] += h;
                b[v] -= h;
                let fd = (energy(&a) - energy(&b)) / (2.0 * h);
                assert!((fd - s[v]).abs() <= 1e-6 * s.amax(), "σ[{v}]");
            }
        }
    }

    /// An explicit rule equal to the default Gauss rule gives the same element.
    #[test]
    fn explicit_rule_reproduces_the_tensor_gauss_rule() {
        let iso = LinearElastic {
            youngs_modulus: 2e9,
            poisson_ratio: 0.3,
            density: 1000.0,
        };
        let base = PlateSpec {
            formulation: Formulation::Ssm,
            material: PlateMaterial::Isotropic(iso),
            length: 0.5,
            width: 0.4,
            thickness: 0.05,
            shear_correction: 1.0,
            quadrature: PlateQuadrature {
                in_plane: [3, 4],
                thickness: 2,
                reduced_thickness: 1,
                reduced_in_plane: None,
            },
            rule: None,
        };
        let mut rule = Vec::new();
        for (x, wx) in gauss_legendre(3, 0.0, 1.0) {
            for (y, wy) in gauss_legendre(4, 0.0, 1.0) {
                for (z, wz) in gauss_legendre(2, -0.5, 0.5) {
                    rule.push(([x, y, z], wx * wy * wz));
                }
            }
        }
        let explicit = PlateSpec {
            rule: Some(rule),
            ..base.clone()
        };
        let mut e0 = Vec::new();
        for (x, y) in [(0.0, 0.0), (0.5, 0.0), (0.5, 0.4), (0.0, 0.4)] {
            e0.extend_from_slice(&[x, y, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
        }
        let e: Vec<f64> = e0
            .iter()
            .enumerate()
            .map(|(i, v)| v + 1e-3 * ((i % 7) as f64 - 3.0))
            .collect();
        let (a, b) = (
            super::super::Element::plate(&base, &e0).unwrap(),
            super::super::Element::plate(&explicit, &e0).unwrap(),
        );
        let (mut qa, mut qb) = (vec![0.0; 48], vec![0.0; 48]);
        a.add_elastic(&e, &mut qa, None);
        b.add_elastic(&e, &mut qb, None);
        let scale = qa.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for (x, y) in qa.iter().zip(&qb) {
            assert!((x - y).abs() <= 1e-12 * scale);
        }
        assert!((a.mass() - b.mass()).abs() <= 1e-14 * a.mass());
    }

    #[test]
    fn isotropic_orthotropic_stiffness_is_the_lame_matrix() {
        let m = LinearElastic {
            youngs_modulus: 2e11,
            poisson_ratio: 0.3,
            density: 1.0,
        };
        let c = Orthotropic::isotropic(&m).stiffness(1.0).unwrap();
        assert!((c - m.solid(1.0)).amax() <= 1e-9 * c.amax());
    }
}
