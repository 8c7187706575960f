//! ANCF beam elements: shape functions (one file per kind), the continuum kernel shared by
//! all of them (`continuum`), and the element record that binds a kind, a formulation and
//! a reference configuration e₀ into precomputed quadrature data.
//!
//! Curved references enter through J₀ = ∂X/∂x = Σ e₀_k ∇ₓs_kᵀ at every quadrature point
//! (eq. 1–2); the kernel only ever sees the physical gradients g_k = J₀⁻ᵀ∇ₓs_k and the
//! weights w·|J₀|.

pub mod beam2d_3122;
pub mod beam2d_ho;
pub mod beam3d_3333;
pub mod continuum;

use crate::material::{planar_strain_transform, LinearElastic, Plane};
use crate::quadrature::gauss_legendre;
use continuum::{EasPoint, Law, Point, SplitPoint, MAX_ALPHA};
use nalgebra::{DMatrix, Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Cubic Hermite basis on [0, 1] and its derivative with respect to ξ:
/// h00 = 1−3ξ²+2ξ³, h10 = ξ−2ξ²+ξ³, h01 = 3ξ²−2ξ³, h11 = −ξ²+ξ³.
pub fn hermite(xi: f64) -> ([f64; 4], [f64; 4]) {
    let (x2, x3) = (xi * xi, xi * xi * xi);
    (
        [
            1.0 - 3.0 * x2 + 2.0 * x3,
            xi - 2.0 * x2 + x3,
            3.0 * x2 - 2.0 * x3,
            -x2 + x3,
        ],
        [
            -6.0 * xi + 6.0 * x2,
            1.0 - 4.0 * xi + 3.0 * x2,
            6.0 * xi - 6.0 * x2,
            -2.0 * xi + 3.0 * x2,
        ],
    )
}

/// Element kinds of the beam library.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ElementKind {
    /// `beam2d_3122`: Omar–Shabana planar shear-deformable beam, 2 × [r, r_x, r_y].
    Beam2dOmarShabana,
    /// `beam2d_ho`: HOEL planar higher-order beam, 2 × [r, r_x, r_y, r_yy].
    Beam2dHigherOrder,
    /// `beam3d_3333`: Yakoub–Shabana spatial beam, 2 × [r, r_x, r_y, r_z].
    Beam3dYakoubShabana,
}

impl ElementKind {
    pub const ALL: [ElementKind; 3] = [
        ElementKind::Beam2dOmarShabana,
        ElementKind::Beam2dHigherOrder,
        ElementKind::Beam3dYakoubShabana,
    ];

    /// Name used in input files and reports.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Beam2dOmarShabana => "beam2d-omar-shabana",
            ElementKind::Beam2dHigherOrder => "beam2d-hoel",
            ElementKind::Beam3dYakoubShabana => "beam3d-yakoub-shabana",
        }
    }

    /// Spatial dimension of the nodal vectors.
    pub fn dimension(self) -> usize {
        match self {
            ElementKind::Beam3dYakoubShabana => 3,
            _ => 2,
        }
    }

    /// Names of the nodal vectors in coordinate order.
    pub fn vector_names(self) -> &'static [&'static str] {
        match self {
            ElementKind::Beam2dOmarShabana => &beam2d_3122::VECTOR_NAMES,
            ElementKind::Beam2dHigherOrder => &beam2d_ho::VECTOR_NAMES,
            ElementKind::Beam3dYakoubShabana => &beam3d_3333::VECTOR_NAMES,
        }
    }

    /// Coordinates per node.
    pub fn coordinates_per_node(self) -> usize {
        self.vector_names().len() * self.dimension()
    }

    /// Default shear correction: k_s = 10(1+ν)/(12+11ν) for the Om-Sh and spatial beams,
    /// none for HOEL (§4.6).
    pub fn default_shear_correction(self, material: &LinearElastic) -> f64 {
        match self {
            ElementKind::Beam2dHigherOrder => 1.0,
            _ => material.rectangular_shear_correction(),
        }
    }

    /// Formulations this kind implements.
    pub fn formulations(self) -> &'static [Formulation] {
        use Formulation::*;
        match self {
            ElementKind::Beam2dOmarShabana => &[Gcm, Ecm, Ssm, EcmLocal, SsmLocal, Eas1, Eas2],
            ElementKind::Beam2dHigherOrder => &[Gcm],
            ElementKind::Beam3dYakoubShabana => &[Gcm, Ecm, Ssm],
        }
    }
}

/// Elastic-force formulations (thesis Table 14).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Formulation {
    Gcm,
    Ecm,
    Ssm,
    EcmLocal,
    SsmLocal,
    Eas1,
    Eas2,
}

impl Formulation {
    pub const ALL: [Formulation; 7] = [
        Formulation::Gcm,
        Formulation::Ecm,
        Formulation::Ssm,
        Formulation::EcmLocal,
        Formulation::SsmLocal,
        Formulation::Eas1,
        Formulation::Eas2,
    ];

    /// Abbreviation as in Table 14.
    pub fn name(self) -> &'static str {
        match self {
            Formulation::Gcm => "GCM",
            Formulation::Ecm => "ECM",
            Formulation::Ssm => "SSM",
            Formulation::EcmLocal => "ECM-L",
            Formulation::SsmLocal => "SSM-L",
            Formulation::Eas1 => "EAS-1",
            Formulation::Eas2 => "EAS-2",
        }
    }

    /// Parses a Table 14 abbreviation, case-insensitively.
    pub fn parse(s: &str) -> Option<Formulation> {
        Formulation::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s))
    }
}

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

/// Errors building an element from its reference configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ElementError {
    #[error(
        "formulation {formulation} is not available for element {kind} (available: {available})"
    )]
    Unsupported {
        kind: &'static str,
        formulation: &'static str,
        available: String,
    },
    #[error(
        "reference configuration is degenerate or inverted (|J0| = {det:.3e} at x = {x:.4} m)"
    )]
    DegenerateReference { det: f64, x: f64 },
    #[error("enhanced-strain matrix G is singular for {formulation}")]
    SingularEnhancement { formulation: &'static str },
    #[error("{what} must be positive, got {value}")]
    NonPositive { what: &'static str, value: f64 },
}

#[derive(Debug, Clone)]
enum Kernel {
    Planar6(Law<2, 6, 3>),
    Planar8(Law<2, 8, 3>),
    Spatial8(Box<Law<3, 8, 6>>),
}

/// A beam element with its precomputed quadrature data; pure functions of e.
#[derive(Debug, Clone)]
pub struct BeamElement {
    spec: BeamSpec,
    kernel: Kernel,
    /// ∫ρ s_k dV₀ per shape function (kg), for body forces.
    mass_moments: Vec<f64>,
    /// Reference coordinates e₀.
    reference: Vec<f64>,
}

/// Physical local coordinates (x, y, z) of a quadrature point with its weight.
type RulePoint = ([f64; 3], f64);

impl BeamElement {
    /// Builds an element from its spec and reference coordinates e₀ (length `ndof`).
    pub fn new(spec: &BeamSpec, e0: &[f64]) -> Result<Self, ElementError> {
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
        if !spec.kind.formulations().contains(&spec.formulation) {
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
        };
        let mut mass_moments = vec![0.0; shape_count(spec.kind)];
        for (x, w) in full_rule(spec) {
            let (s, det) = values_and_det(spec, e0, x);
            let dv = w
                * det
                * if spec.kind.dimension() == 2 {
                    spec.width
                } else {
                    1.0
                };
            for (m, sk) in mass_moments.iter_mut().zip(&s) {
                *m += spec.material.density * sk * dv;
            }
        }
        Ok(BeamElement {
            spec: spec.clone(),
            kernel,
            mass_moments,
            reference: e0.to_vec(),
        })
    }

    pub fn spec(&self) -> &BeamSpec {
        &self.spec
    }

    /// Number of element coordinates.
    pub fn ndof(&self) -> usize {
        shape_count(self.spec.kind) * self.spec.kind.dimension()
    }

    /// Reference coordinates e₀ of this element.
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    /// Adds the elastic force Q(e) and optionally its tangent ∂Q/∂e (row-major ndof²).
    pub fn add_elastic(&self, e: &[f64], q: &mut [f64], k: Option<&mut [f64]>) {
        let mut u = [0.0; 24];
        let n = self.ndof();
        for i in 0..n {
            u[i] = e[i] - self.reference[i];
        }
        let u = &u[..n];
        match &self.kernel {
            Kernel::Planar6(law) => law.add_elastic(e, u, q, k),
            Kernel::Planar8(law) => law.add_elastic(e, u, q, k),
            Kernel::Spatial8(law) => law.add_elastic(e, u, q, k),
        }
    }

    /// Generalized body force ∫ρ Sᵀ g dV₀ for an acceleration field g (length = dimension).
    pub fn add_body_force(&self, g: &[f64], q: &mut [f64]) {
        let d = self.spec.kind.dimension();
        for (k, m) in self.mass_moments.iter().enumerate() {
            for a in 0..d {
                q[k * d + a] += m * g[a];
            }
        }
    }

    /// Total element mass ∫ρ dV₀ (kg): the sum of the translational shape-function moments.
    pub fn mass(&self) -> f64 {
        let per_node = self.spec.kind.vector_names().len();
        self.mass_moments.iter().step_by(per_node).sum()
    }

    /// Position r = S(x) e at physical local coordinates (x along, y, z across).
    pub fn position(&self, e: &[f64], local: [f64; 3]) -> Vec<f64> {
        let d = self.spec.kind.dimension();
        let s = shape_values(&self.spec, local);
        let mut r = vec![0.0; d];
        for (k, sk) in s.iter().enumerate() {
            for a in 0..d {
                r[a] += sk * e[k * d + a];
            }
        }
        r
    }
}

fn shape_count(kind: ElementKind) -> usize {
    match kind {
        ElementKind::Beam2dOmarShabana => beam2d_3122::SHAPE_FUNCTIONS,
        ElementKind::Beam2dHigherOrder => beam2d_ho::SHAPE_FUNCTIONS,
        ElementKind::Beam3dYakoubShabana => beam3d_3333::SHAPE_FUNCTIONS,
    }
}

fn shape_values(spec: &BeamSpec, x: [f64; 3]) -> Vec<f64> {
    let l = spec.length;
    match spec.kind {
        ElementKind::Beam2dOmarShabana => beam2d_3122::shape(l, x[0], x[1]).0.to_vec(),
        ElementKind::Beam2dHigherOrder => beam2d_ho::shape(l, x[0], x[1]).0.to_vec(),
        ElementKind::Beam3dYakoubShabana => beam3d_3333::shape(l, x[0], x[1], x[2]).0.to_vec(),
    }
}

fn values_and_det(spec: &BeamSpec, e0: &[f64], x: [f64; 3]) -> (Vec<f64>, f64) {
    let l = spec.length;
    match spec.kind {
        ElementKind::Beam2dOmarShabana => {
            let (s, g) = beam2d_3122::shape(l, x[0], x[1]);
            (
                s.to_vec(),
                continuum::det_inverse(&continuum::deformation(e0, &g)).0,
            )
        }
        ElementKind::Beam2dHigherOrder => {
            let (s, g) = beam2d_ho::shape(l, x[0], x[1]);
            (
                s.to_vec(),
                continuum::det_inverse(&continuum::deformation(e0, &g)).0,
            )
        }
        ElementKind::Beam3dYakoubShabana => {
            let (s, g) = beam3d_3333::shape(l, x[0], x[1], x[2]);
            (
                s.to_vec(),
                continuum::det_inverse(&continuum::deformation(e0, &g)).0,
            )
        }
    }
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

/// Reference Jacobian J₀, its determinant check, and g_k = J₀⁻ᵀ ∇s_k.
fn physical_gradients<const D: usize, const N: usize>(
    e0: &[f64],
    grad: &[SVector<f64, D>; N],
    x: f64,
) -> Result<(SMatrix<f64, D, D>, [SVector<f64, D>; N]), ElementError> {
    let j0 = continuum::deformation(e0, grad);
    let (det, inv) = continuum::det_inverse(&j0);
    let inv_t = match inv {
        Some(inv) if det > 0.0 => inv.transpose(),
        _ => return Err(ElementError::DegenerateReference { det, x }),
    };
    let mut g = [SVector::<f64, D>::zeros(); N];
    for k in 0..N {
        g[k] = inv_t * grad[k];
    }
    Ok((j0, g))
}

fn points<const D: usize, const N: usize>(
    e0: &[f64],
    rule: &[RulePoint],
    width: f64,
    shape: &impl Fn([f64; 3]) -> ([f64; N], [SVector<f64, D>; N]),
) -> Result<Vec<Point<D, N>>, ElementError> {
    rule.iter()
        .map(|&(x, w)| {
            let (_, grad) = shape(x);
            let (j0, g) = physical_gradients(e0, &grad, x[0])?;
            Ok(Point {
                g,
                w: w * continuum::det_inverse(&j0).0 * width,
            })
        })
        .collect()
}

fn split_points<const D: usize, const N: usize>(
    e0: &[f64],
    rule: &[RulePoint],
    width: f64,
    shape: &impl Fn([f64; 3]) -> ([f64; N], [SVector<f64, D>; N]),
) -> Result<Vec<SplitPoint<D, N>>, ElementError> {
    rule.iter()
        .map(|&(x, w)| {
            let (_, grad) = shape(x);
            let (j0, g) = physical_gradients(e0, &grad, x[0])?;
            let (_, grad_c) = shape([x[0], 0.0, 0.0]);
            let inv_t = continuum::det_inverse(&j0)
                .1
                .expect("checked above")
                .transpose();
            let mut gc = [SVector::<f64, D>::zeros(); N];
            for k in 0..N {
                gc[k] = inv_t * grad_c[k];
            }
            Ok(SplitPoint {
                full: Point {
                    g,
                    w: w * continuum::det_inverse(&j0).0 * width,
                },
                gc,
                f0c: continuum::deformation(e0, &gc),
            })
        })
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
        Formulation::Gcm => Law::Gcm {
            points: points(e0, &full, width, &shape)?,
            d,
        },
        Formulation::Ecm | Formulation::EcmLocal => {
            let (d0, dd) = if spec.formulation == Formulation::EcmLocal {
                let a = first_node_frame(e0);
                (rotate_law(&d_uncoupled, &a), rotate_law(&d, &a))
            } else {
                (d_uncoupled, d)
            };
            Law::Ecm {
                full: points(e0, &full, width, &shape)?,
                line: points(e0, &line_rule(spec), width, &shape)?,
                d0,
                dnu: dd - d0,
            }
        }
        Formulation::Ssm | Formulation::SsmLocal => {
            let (ec, ek) = if spec.formulation == Formulation::SsmLocal {
                let a = first_node_frame(e0);
                (rotate_law(&d, &a), rotate_law(&d_uncoupled, &a))
            } else {
                (d, d_uncoupled)
            };
            Law::Ssm {
                points: split_points(e0, &full, width, &shape)?,
                ec,
                ek,
            }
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
            x: 0.5 * l,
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
    Ok(Law::Eas {
        points: pts,
        d,
        n_alpha,
        g_inv,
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
        Formulation::Gcm => Law::Gcm {
            points: points(e0, &full, 1.0, &shape)?,
            d,
        },
        Formulation::Ecm => Law::Ecm {
            full: points(e0, &full, 1.0, &shape)?,
            line: points(e0, &line_rule(spec), 1.0, &shape)?,
            d0,
            dnu: d - d0,
        },
        Formulation::Ssm => Law::Ssm {
            points: split_points(e0, &full, 1.0, &shape)?,
            ec: d,
            ek: d0,
        },
        other => unreachable!("{} rejected above for the spatial beam", other.name()),
    })
}
