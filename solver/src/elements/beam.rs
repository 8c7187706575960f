//! Beam element laws: quadrature rules over [0, l] × section, the Table 14 formulations
//! for the planar beams (GCM, ECM, SSM, ECM-L, SSM-L, EAS-1, EAS-2) and GCM/ECM/SSM for
//! the spatial beam, each as a sum of kernel terms.

use super::continuum::{self, Constitutive, EasPoint, Law, Term, MAX_ALPHA};
use super::{
    beam2d_3122, beam2d_ho, beam3d_3333, points, reference_det, split_points, ElementError,
    ElementKind, Formulation, Kernel, MassPoint, RulePoint,
};
use crate::material::{planar_strain_transform, LinearElastic, Plane};
use crate::quadrature::gauss_legendre;
use nalgebra::{DMatrix, Matrix2, Matrix3, SVector, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Gauss points along the length, through the height and through the width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct QuadratureOrder {
    pub length: usize,
    pub height: usize,
    pub width: usize,
}

impl Default for QuadratureOrder {
    /// 5 × 3 (× 3): exact for the GCM energy of the cubic–linear beams.
    fn default() -> Self {
        QuadratureOrder {
            length: 5,
            height: 3,
            width: 3,
        }
    }
}

impl QuadratureOrder {
    /// The default rule of an element and formulation:
    /// - HOEL (`beam2d-hoel`): 5 × 5. Its position is quadratic through the height, so the
    ///   Green strain is of degree 4 and the GCM energy of degree 8 in y: 5 points are exact
    ///   on straight references (3 points, exact for the linear-through-height elements,
    ///   under-integrate it: 5e-6 of the thick cantilever's tip deflection at 5 elements).
    /// - EAS-1 and EAS-2: 5 × 4, because their pushed-forward enhanced strains carry 1/|J₀|
    ///   and are not polynomial through the height on curved references.
    /// - otherwise 5 × 3 (× 3).
    pub fn for_element(kind: ElementKind, formulation: Formulation) -> Self {
        let height = match (kind, formulation) {
            (ElementKind::Beam2dHigherOrder, _) => 5,
            (_, Formulation::Eas1 | Formulation::Eas2) => 4,
            _ => 3,
        };
        QuadratureOrder {
            height,
            ..Self::default()
        }
    }
}

/// Everything that defines one beam element except its nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeamSpec {
    pub kind: ElementKind,
    pub formulation: Formulation,
    /// Planar assumption (ignored by the spatial beam).
    pub plane: Plane,
    pub material: LinearElastic,
    /// Shear correction k_s applied to the transverse shear moduli.
    pub shear_correction: f64,
    /// Element parameter length l (m).
    pub length: f64,
    /// Cross-section height along y (m).
    pub height: f64,
    /// Cross-section width along z, the out-of-plane thickness of planar beams (m).
    pub width: f64,
    pub quadrature: QuadratureOrder,
}

/// Builds the kernel and mass rule of a beam element.
pub(super) fn build(spec: &BeamSpec, e0: &[f64]) -> Result<(Kernel, Vec<MassPoint>), ElementError> {
    for (what, value) in [
        ("element length", spec.length),
        ("height", spec.height),
        ("width", spec.width),
        ("Young's modulus", spec.material.youngs_modulus),
        ("shear correction", spec.shear_correction),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(ElementError::NonPositive { what, value });
        }
    }
    super::check_gauss_points(&[
        ("beam rule along x", spec.quadrature.length),
        ("beam rule across the height", spec.quadrature.height),
        ("beam rule across the width", spec.quadrature.width),
    ])?;
    if spec.kind == ElementKind::Cable2d && spec.formulation == Formulation::Gcm {
        return cable(spec, e0);
    }
    if !spec.kind.formulations().contains(&spec.formulation)
        || matches!(
            spec.kind,
            ElementKind::Plate3443 | ElementKind::ReferenceNode
        )
    {
        return Err(ElementError::Unsupported {
            kind: spec.kind.name(),
            formulation: spec.formulation.name(),
            available: spec
                .kind
                .formulations()
                .iter()
                .map(|f| f.name())
                .collect::<Vec<_>>()
                .join(", "),
        });
    }
    let l = spec.length;
    let kernel = match spec.kind {
        ElementKind::Beam2dOmarShabana => {
            Kernel::Planar6(planar_law(spec, e0, |x| beam2d_3122::shape(l, x[0], x[1]))?)
        }
        ElementKind::Beam2dHigherOrder => {
            Kernel::Planar8(planar_law(spec, e0, |x| beam2d_ho::shape(l, x[0], x[1]))?)
        }
        ElementKind::Beam3dYakoubShabana => Kernel::Spatial8(Box::new(spatial_law(spec, e0)?)),
        ElementKind::Plate3443 | ElementKind::Cable2d | ElementKind::ReferenceNode => {
            unreachable!("handled above")
        }
    };
    let width = if spec.kind.dimension() == 2 {
        spec.width
    } else {
        1.0
    };
    let mass_rule = full_rule(spec)
        .into_iter()
        .map(|(x, w)| {
            let det = match spec.kind {
                ElementKind::Beam2dOmarShabana => {
                    reference_det(e0, &beam2d_3122::shape(l, x[0], x[1]).1)
                }
                ElementKind::Beam2dHigherOrder => {
                    reference_det(e0, &beam2d_ho::shape(l, x[0], x[1]).1)
                }
                _ => reference_det(e0, &beam3d_3333::shape(l, x[0], x[1], x[2]).1),
            };
            (x, w * det * width, spec.material.density)
        })
        .collect();
    Ok((kernel, mass_rule))
}

/// The cable: EA = E h w, EI = E w h³/12 of the rectangular section, Gauss points along x,
/// κ₀ from the reference e₀.
fn cable(spec: &BeamSpec, e0: &[f64]) -> Result<(Kernel, Vec<MassPoint>), ElementError> {
    use super::cable2d::{curvature, shape, CableLaw, CablePoint};
    let l = spec.length;
    let e = spec.material.youngs_modulus;
    let area = spec.height * spec.width;
    let mut points = Vec::new();
    let mut mass_rule = Vec::new();
    for (x, w) in gauss_legendre(spec.quadrature.length, 0.0, l) {
        let (_, ds, dds) = shape(l, x);
        let mut a = Vector2::zeros();
        let mut b = Vector2::zeros();
        for k in 0..4 {
            a += ds[k] * Vector2::new(e0[2 * k], e0[2 * k + 1]);
            b += dds[k] * Vector2::new(e0[2 * k], e0[2 * k + 1]);
        }
        let jac = a.norm();
        if jac.is_nan() || jac <= 0.0 {
            return Err(ElementError::DegenerateReference {
                det: jac,
                point: [x, 0.0, 0.0],
            });
        }
        points.push(CablePoint {
            ds,
            dds,
            w: w * jac,
            kappa0: curvature(&a, &b),
            n0: jac * jac,
            a0: a,
        });
        mass_rule.push(([x, 0.0, 0.0], w * jac * area, spec.material.density));
    }
    let law = CableLaw {
        ea: e * area,
        ei: e * spec.width * spec.height.powi(3) / 12.0,
        points,
    };
    Ok((Kernel::Cable(law), mass_rule))
}

fn beam_centre(x: [f64; 3]) -> [f64; 3] {
    [x[0], 0.0, 0.0]
}
/// Tensor-product Gauss rule over [0, l] × [−h/2, h/2] (× [−w/2, w/2] in 3-D).
fn full_rule(spec: &BeamSpec) -> Vec<RulePoint> {
    let q = spec.quadrature;
    let xs = gauss_legendre(q.length, 0.0, spec.length);
    let ys = gauss_legendre(q.height, -0.5 * spec.height, 0.5 * spec.height);
    let zs = if spec.kind.dimension() == 3 {
        gauss_legendre(q.width, -0.5 * spec.width, 0.5 * spec.width)
    } else {
        vec![(0.0, 1.0)]
    };
    let mut rule = Vec::with_capacity(xs.len() * ys.len() * zs.len());
    for &(x, wx) in &xs {
        for &(y, wy) in &ys {
            for &(z, wz) in &zs {
                rule.push(([x, y, z], wx * wy * wz));
            }
        }
    }
    rule
}

/// Centre-line rule: the length points at y = z = 0, each carrying the section's area.
fn line_rule(spec: &BeamSpec) -> Vec<RulePoint> {
    let area = if spec.kind.dimension() == 3 {
        spec.height * spec.width
    } else {
        spec.height
    };
    gauss_legendre(spec.quadrature.length, 0.0, spec.length)
        .into_iter()
        .map(|(x, w)| ([x, 0.0, 0.0], w * area))
        .collect()
}

/// Element frame A = [t, n] from the reference tangent at the first node (§4.6.3).
fn first_node_frame(e0: &[f64]) -> Matrix2<f64> {
    let t = Vector2::new(e0[2], e0[3]).normalize();
    Matrix2::new(t[0], -t[1], t[1], t[0])
}

fn rotate_law(d: &Matrix3<f64>, frame: &Matrix2<f64>) -> Matrix3<f64> {
    let t = planar_strain_transform(frame);
    t.transpose() * d * t
}

fn planar_law<const N: usize>(
    spec: &BeamSpec,
    e0: &[f64],
    shape: impl Fn([f64; 3]) -> ([f64; N], [SVector<f64, 2>; N]),
) -> Result<Law<2, N, 3>, ElementError> {
    let m = &spec.material;
    let ks = spec.shear_correction;
    let d = m.planar(spec.plane, ks);
    let d_uncoupled = m.planar_uncoupled(ks);
    let full = full_rule(spec);
    let width = spec.width;
    Ok(match spec.formulation {
        Formulation::Gcm => gcm(points(e0, &full, width, &shape)?, d),
        Formulation::Ecm | Formulation::EcmLocal => {
            let (d0, dd) = if spec.formulation == Formulation::EcmLocal {
                let a = first_node_frame(e0);
                (rotate_law(&d_uncoupled, &a), rotate_law(&d, &a))
            } else {
                (d_uncoupled, d)
            };
            ecm(
                points(e0, &full, width, &shape)?,
                points(e0, &line_rule(spec), width, &shape)?,
                d0,
                dd - d0,
            )
        }
        Formulation::Ssm | Formulation::SsmLocal => {
            let (ec, ek) = if spec.formulation == Formulation::SsmLocal {
                let a = first_node_frame(e0);
                (rotate_law(&d, &a), rotate_law(&d_uncoupled, &a))
            } else {
                (d, d_uncoupled)
            };
            ssm(split_points(e0, &full, width, &shape, beam_centre)?, ec, ek)
        }
        Formulation::Eas1 | Formulation::Eas2 => eas_law(spec, e0, &full, d, &shape)?,
    })
}

/// The enhanced-strain interpolation M̄ in the parametric domain (columns, one per enhanced
/// parameter). EAS-1 (eq. 42): [0, η, 0]ᵀ with η = y/l. EAS-2 (eq. 44): the linearized strain
/// of the HOEL curvature functions s_j, [s_j,x, 0, s_j,y]ᵀ and [0, s_j,y, s_j,x]ᵀ.
fn parametric_enhancement(formulation: Formulation, l: f64, x: [f64; 3]) -> Vec<Vector3<f64>> {
    if formulation == Formulation::Eas1 {
        return vec![Vector3::new(0.0, x[1] / l, 0.0)];
    }
    let (_, gh) = beam2d_ho::curvature_shape(l, x[0], x[1]);
    gh.iter()
        .flat_map(|g| [Vector3::new(g[0], 0.0, g[1]), Vector3::new(0.0, g[1], g[0])])
        .collect()
}

/// Enhanced-strain rules: M̄ ([`parametric_enhancement`]) pushed forward with the element
/// centre's Jacobian as M_s = (|J₀c|/|J₀|) T(J₀c⁻¹) M̄ (eq. B.4, Simo–Rifai; T the Voigt form
/// of ε ↦ J₀c⁻ᵀ ε J₀c⁻¹), the same for EAS-1 and EAS-2, so that the enhanced strain is a
/// tensor of the element and not of its placement. EAS-2 adds the constant correction
/// M_c = −(1/V₀)∫M_s dV₀ (eq. 45). With 1/|J₀| the integrands are not polynomial through the
/// height on curved references: EAS elements default to 4 points there
/// ([`QuadratureOrder::for_element`]).
fn eas_law<const N: usize>(
    spec: &BeamSpec,
    e0: &[f64],
    full: &[RulePoint],
    d: Matrix3<f64>,
    shape: &impl Fn([f64; 3]) -> ([f64; N], [SVector<f64, 2>; N]),
) -> Result<Law<2, N, 3>, ElementError> {
    let l = spec.length;
    let base = points(e0, full, spec.width, shape)?;
    let n_alpha = if spec.formulation == Formulation::Eas1 {
        1
    } else {
        4
    };
    let (_, grad_c) = shape([0.5 * l, 0.0, 0.0]);
    let j0c = continuum::deformation(e0, &grad_c);
    let det_c = j0c.determinant();
    let tc =
        planar_strain_transform(&j0c.try_inverse().ok_or(ElementError::DegenerateReference {
            det: det_c,
            point: [0.5 * l, 0.0, 0.0],
        })?);
    let mut pts = Vec::with_capacity(full.len());
    for (p, &(x, _)) in base.into_iter().zip(full) {
        let (_, grad) = shape(x);
        let j0 = continuum::deformation(e0, &grad);
        let mut m = [SVector::<f64, 3>::zeros(); MAX_ALPHA];
        for (i, mi) in parametric_enhancement(spec.formulation, l, x)
            .iter()
            .enumerate()
        {
            m[i] = (det_c / j0.determinant()) * (tc * mi);
        }
        pts.push(EasPoint { p, m });
    }
    if n_alpha == 4 {
        let volume: f64 = pts.iter().map(|ep| ep.p.w).sum();
        let mut mean = [SVector::<f64, 3>::zeros(); MAX_ALPHA];
        for ep in &pts {
            for i in 0..n_alpha {
                mean[i] += ep.p.w * ep.m[i] / volume;
            }
        }
        for ep in &mut pts {
            for i in 0..n_alpha {
                ep.m[i] -= mean[i];
            }
        }
    }
    let mut g = DMatrix::<f64>::zeros(n_alpha, n_alpha);
    for ep in &pts {
        for i in 0..n_alpha {
            let dm = d * ep.m[i];
            for j in 0..n_alpha {
                g[(j, i)] += ep.p.w * ep.m[j].dot(&dm);
            }
        }
    }
    let formulation = spec.formulation.name();
    let inv = g
        .try_inverse()
        .ok_or(ElementError::SingularEnhancement { formulation })?;
    let mut g_inv = [[0.0; MAX_ALPHA]; MAX_ALPHA];
    for i in 0..n_alpha {
        for j in 0..n_alpha {
            g_inv[i][j] = inv[(i, j)];
        }
    }
    Ok(Law::new(
        vec![Term::Eas {
            points: pts,
            d,
            n_alpha,
            g_inv,
        }],
        N / 2,
    ))
}

fn spatial_law(spec: &BeamSpec, e0: &[f64]) -> Result<Law<3, 8, 6>, ElementError> {
    let l = spec.length;
    let shape = |x: [f64; 3]| beam3d_3333::shape(l, x[0], x[1], x[2]);
    let m = &spec.material;
    let ks = spec.shear_correction;
    let d = m.solid(ks);
    let d0 = m.solid_uncoupled(ks);
    let full = full_rule(spec);
    Ok(match spec.formulation {
        Formulation::Gcm => gcm(points(e0, &full, 1.0, &shape)?, d),
        Formulation::Ecm => ecm(
            points(e0, &full, 1.0, &shape)?,
            points(e0, &line_rule(spec), 1.0, &shape)?,
            d0,
            d - d0,
        ),
        Formulation::Ssm => ssm(split_points(e0, &full, 1.0, &shape, beam_centre)?, d, d0),
        other => unreachable!("{} rejected above for the spatial beam", other.name()),
    })
}

/// GCM: one plain term with the full law.
pub(crate) fn gcm<const D: usize, const N: usize, const V: usize>(
    points: Vec<super::Point<D, N>>,
    d: nalgebra::SMatrix<f64, V, V>,
) -> Law<D, N, V> {
    Law::new(
        vec![Term::Plain {
            points: points.into(),
            law: Constitutive::Linear(d),
        }],
        N / 2,
    )
}

/// ECM: D₀ on the full rule plus D_ν on the reduced (centre) rule.
pub(crate) fn ecm<const D: usize, const N: usize, const V: usize>(
    full: Vec<super::Point<D, N>>,
    reduced: Vec<super::Point<D, N>>,
    d0: nalgebra::SMatrix<f64, V, V>,
    dnu: nalgebra::SMatrix<f64, V, V>,
) -> Law<D, N, V> {
    Law::new(
        vec![
            Term::Plain {
                points: full.into(),
                law: Constitutive::Linear(d0),
            },
            Term::Plain {
                points: reduced.into(),
                law: Constitutive::Linear(dnu),
            },
        ],
        N / 2,
    )
}

/// SSM: one split term with shared E^c, E^k.
pub(crate) fn ssm<const D: usize, const N: usize, const V: usize>(
    points: Vec<super::SplitPoint<D, N>>,
    ec: nalgebra::SMatrix<f64, V, V>,
    ek: nalgebra::SMatrix<f64, V, V>,
) -> Law<D, N, V> {
    Law::new(
        vec![Term::Split {
            points,
            ec: vec![ec],
            ek: vec![ek],
        }],
        N / 2,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(formulation: Formulation) -> BeamSpec {
        BeamSpec {
            kind: ElementKind::Beam2dOmarShabana,
            formulation,
            plane: Plane::Stress,
            material: LinearElastic {
                youngs_modulus: 2e11,
                poisson_ratio: 0.3,
                density: 7800.0,
            },
            shear_correction: 1.0,
            length: 0.2,
            height: 0.05,
            width: 0.05,
            quadrature: QuadratureOrder::for_element(ElementKind::Beam2dOmarShabana, formulation),
        }
    }

    /// A circular-arc reference of length l and radius `radius` (straight when infinite),
    /// rotated by `angle` and moved by `offset`: [r, r_x, r_y] at both nodes.
    fn arc(l: f64, radius: f64, angle: f64, offset: Vector2<f64>) -> Vec<f64> {
        let rot = Matrix2::new(angle.cos(), -angle.sin(), angle.sin(), angle.cos());
        let (phi, end) = if radius.is_finite() {
            let phi = l / radius;
            (
                phi,
                Vector2::new(radius * phi.sin(), radius * (1.0 - phi.cos())),
            )
        } else {
            (0.0, Vector2::new(l, 0.0))
        };
        let mut e0 = Vec::new();
        for (r, a) in [(Vector2::zeros(), 0.0), (end, phi)] {
            let (t, n) = (
                Vector2::new(a.cos(), a.sin()),
                Vector2::new(-a.sin(), a.cos()),
            );
            for v in [rot * r + offset, rot * t, rot * n] {
                e0.extend([v[0], v[1]]);
            }
        }
        e0
    }

    fn enhanced(formulation: Formulation, e0: &[f64]) -> Vec<[SVector<f64, 3>; MAX_ALPHA]> {
        let s = spec(formulation);
        let shape = |x: [f64; 3]| beam2d_3122::shape(s.length, x[0], x[1]);
        let d = s.material.planar(s.plane, s.shear_correction);
        let law = eas_law(&s, e0, &full_rule(&s), d, &shape).expect("a regular element");
        let Term::Eas { points, .. } = &law.terms[0] else {
            panic!("EAS law")
        };
        points.iter().map(|p| p.m).collect()
    }

    /// On a straight element (J₀ = I) the centre-Jacobian push-forward is the identity, so
    /// EAS-2's M_s is the per-point J₀⁻ᵀ mapping it replaces: M̄ itself, less its mean.
    #[test]
    fn eas2_on_a_straight_element_is_the_parametric_field() {
        let s = spec(Formulation::Eas2);
        let e0 = arc(s.length, f64::INFINITY, 0.0, Vector2::zeros());
        let rule = full_rule(&s);
        let m = enhanced(Formulation::Eas2, &e0);
        let raw: Vec<Vec<Vector3<f64>>> = rule
            .iter()
            .map(|&(x, _)| parametric_enhancement(Formulation::Eas2, s.length, x))
            .collect();
        let volume: f64 = rule.iter().map(|&(_, w)| w).sum();
        for i in 0..4 {
            let mean: Vector3<f64> = rule
                .iter()
                .zip(&raw)
                .map(|(&(_, w), r)| w * r[i])
                .sum::<Vector3<f64>>()
                / volume;
            for (mp, r) in m.iter().zip(&raw) {
                assert!((mp[i] - (r[i] - mean)).amax() < 1e-12, "parameter {i}");
            }
        }
    }

    /// On a curved element, rotating and moving the reference rotates M_s as a strain tensor,
    /// ε' = R ε Rᵀ (T(Rᵀ) in Voigt form), for EAS-1 and EAS-2; the per-point J₀⁻ᵀ mapping of
    /// the enhanced gradients alone, without the frame on the left, would not.
    #[test]
    fn eas_strains_follow_the_element_placement() {
        let s = spec(Formulation::Eas2);
        let angle = 0.7;
        let e0 = arc(s.length, 0.5, 0.0, Vector2::zeros());
        let moved = arc(s.length, 0.5, angle, Vector2::new(1.3, -0.4));
        let r = Matrix2::new(angle.cos(), -angle.sin(), angle.sin(), angle.cos());
        let t = planar_strain_transform(&r.transpose());
        for (formulation, n_alpha) in [(Formulation::Eas1, 1), (Formulation::Eas2, 4)] {
            let (a, b) = (enhanced(formulation, &e0), enhanced(formulation, &moved));
            let mut largest: f64 = 0.0;
            for (ma, mb) in a.iter().zip(&b) {
                for i in 0..n_alpha {
                    largest = largest.max(ma[i].amax());
                    assert!(
                        (t * ma[i] - mb[i]).amax() < 1e-12 * (1.0 + ma[i].amax()),
                        "{} parameter {i}",
                        formulation.name()
                    );
                }
            }
            assert!(largest > 1e-3, "{}: nothing to compare", formulation.name());
        }
    }

    /// HOEL's default 5-point height rule is exact for its GCM energy (degree 8 in y): the
    /// elastic forces of a strongly deformed thick element agree with a 6-point rule to
    /// round-off (measured 9e-16 of the largest force; tolerance 1e-12), while the 3-point
    /// rule of the linear-through-height elements differs (measured 1.3e-4; asserted above
    /// 1e-6). On the thick cantilever 3 → 5 points moves the tip by 5.1e-6 (5 elements) to
    /// 2.6e-5 (100).
    #[test]
    fn hoel_height_rule_is_exact() {
        let forces = |height: usize| {
            let mut s = spec(Formulation::Gcm);
            s.kind = ElementKind::Beam2dHigherOrder;
            s.height = 0.5;
            s.length = 0.4;
            s.quadrature = QuadratureOrder {
                height,
                ..QuadratureOrder::for_element(s.kind, s.formulation)
            };
            let l = s.length;
            let e0 = [
                0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, l, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0,
            ];
            let element = super::super::Element::beam(&s, &e0).expect("a regular element");
            let e: Vec<f64> = e0
                .iter()
                .enumerate()
                .map(|(k, x)| {
                    // r_yy (coordinates 6, 7, 14, 15) carries the quadratic-through-height part.
                    let amplitude = if k % 8 >= 6 { 2.0 } else { 0.08 };
                    x + amplitude * (1.7 * k as f64).sin()
                })
                .collect();
            let mut q = vec![0.0; 16];
            element.add_elastic(&e, &mut q, None);
            nalgebra::DVector::from_vec(q)
        };
        assert_eq!(
            QuadratureOrder::for_element(ElementKind::Beam2dHigherOrder, Formulation::Gcm).height,
            5
        );
        let (three, five, six) = (forces(3), forces(5), forces(6));
        let scale = six.amax();
        eprintln!(
            "HOEL height rule: |3 − 6| {:.2e}, |5 − 6| {:.2e} of the largest force",
            (&three - &six).amax() / scale,
            (&five - &six).amax() / scale
        );
        assert!((&five - &six).amax() < 1e-12 * scale, "5 vs 6 points");
        assert!(
            (&three - &six).amax() > 1e-9 * scale,
            "3 points should under-integrate"
        );
    }
}
