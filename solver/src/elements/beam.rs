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

/// Enhanced-strain rules. EAS-1 (eq. 42): M̄ = [0, η, 0]ᵀ in the parametric domain,
/// pushed forward as M_s = (|J₀c|/|J₀|) Tᵀ(J₀c⁻¹) M̄ (eq. B.4, Simo–Rifai), η = y/l.
/// EAS-2 (eq. 43–45): the linearized strain of the HOEL curvature functions s4, s8 with
/// the constant correction M_c = −(1/V₀)∫M_s dV₀.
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
        if n_alpha == 1 {
            m[0] = (det_c / j0.determinant()) * (tc * Vector3::new(0.0, x[1] / l, 0.0));
        } else {
            let (_, gh) = beam2d_ho::curvature_shape(l, x[0], x[1]);
            let inv_t = j0.try_inverse().expect("checked").transpose();
            for (j, ghj) in gh.iter().enumerate() {
                let gp = inv_t * ghj;
                m[2 * j] = Vector3::new(gp[0], 0.0, gp[1]);
                m[2 * j + 1] = Vector3::new(0.0, gp[1], gp[0]);
            }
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
    Ok(Law {
        terms: vec![Term::Eas {
            points: pts,
            d,
            n_alpha,
            g_inv,
        }],
    })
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
    Law {
        terms: vec![Term::Plain {
            points,
            law: Constitutive::Linear(d),
        }],
    }
}

/// ECM: D₀ on the full rule plus D_ν on the reduced (centre) rule.
pub(crate) fn ecm<const D: usize, const N: usize, const V: usize>(
    full: Vec<super::Point<D, N>>,
    reduced: Vec<super::Point<D, N>>,
    d0: nalgebra::SMatrix<f64, V, V>,
    dnu: nalgebra::SMatrix<f64, V, V>,
) -> Law<D, N, V> {
    Law {
        terms: vec![
            Term::Plain {
                points: full,
                law: Constitutive::Linear(d0),
            },
            Term::Plain {
                points: reduced,
                law: Constitutive::Linear(dnu),
            },
        ],
    }
}

/// SSM: one split term with shared E^c, E^k.
pub(crate) fn ssm<const D: usize, const N: usize, const V: usize>(
    points: Vec<super::SplitPoint<D, N>>,
    ec: nalgebra::SMatrix<f64, V, V>,
    ek: nalgebra::SMatrix<f64, V, V>,
) -> Law<D, N, V> {
    Law {
        terms: vec![Term::Split {
            points,
            ec: vec![ec],
            ek: vec![ek],
        }],
    }
}
