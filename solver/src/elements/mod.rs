//! ANCF elements: shape functions (one file per kind), the continuum kernel shared by all
//! of them (`continuum`), the law builders for beams (`beam`) and plates (`plate`), and the
//! element record that binds a kind, a formulation and a reference configuration e₀ into
//! precomputed quadrature data, a constant mass matrix M = ∫ρSᵀS dV₀ and body-force moments.
//!
//! Curved references enter through J₀ = ∂X/∂x = Σ e₀_k ∇ₓs_kᵀ at every quadrature point
//! (eq. 1–2); the kernel only ever sees the physical gradients g_k = J₀⁻ᵀ∇ₓs_k and the
//! weights w·|J₀|.

pub mod beam;
pub mod beam2d_3122;
pub mod beam2d_ho;
pub mod beam3d_3333;
pub mod cable2d;
pub mod continuum;
mod pair_tensor;
pub mod plate;
pub mod plate_3443;
mod point_blocks;
pub(crate) use pair_tensor::relative_vectors;
pub(crate) use point_blocks::madd;
mod tangent_batch;
mod viscous;

pub use beam::{BeamSpec, QuadratureOrder};

/// Most coordinates of one element (the plate-3443: 16 vectors of 3).
pub const MAX_COORDINATES: usize = 48;
pub use plate::{Layer, Orthotropic, PlateMaterial, PlateQuadrature, PlateSpec};

use crate::material::LinearElastic;
#[allow(unused_imports)]
use continuum::Term;
use continuum::{Law, Point, SplitPoint};
use nalgebra::{SMatrix, SVector};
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
    /// `plate_3443`: fully parameterized plate/shell, 4 × [r, r_x, r_y, r_z].
    Plate3443,
    /// `cable2d`: planar gradient-deficient cable, 2 × [r, r_x], elastic-line energy.
    Cable2d,
    /// ANCF reference node (§2.3): one node [r, r_x, r_y, r_z] carrying a rigid body's
    /// inertia through r(x) = r + [r_x r_y r_z] x (eq. 8); no elastic energy.
    ReferenceNode,
}

impl ElementKind {
    pub const ALL: [ElementKind; 5] = [
        ElementKind::Beam2dOmarShabana,
        ElementKind::Beam2dHigherOrder,
        ElementKind::Beam3dYakoubShabana,
        ElementKind::Plate3443,
        ElementKind::Cable2d,
    ];

    /// Name used in input files and reports.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Beam2dOmarShabana => "beam2d-omar-shabana",
            ElementKind::Beam2dHigherOrder => "beam2d-hoel",
            ElementKind::Beam3dYakoubShabana => "beam3d-yakoub-shabana",
            ElementKind::Plate3443 => "plate-3443",
            ElementKind::Cable2d => "cable2d",
            ElementKind::ReferenceNode => "reference-node",
        }
    }

    /// Spatial dimension of the nodal vectors.
    pub fn dimension(self) -> usize {
        match self {
            ElementKind::Beam3dYakoubShabana
            | ElementKind::Plate3443
            | ElementKind::ReferenceNode => 3,
            _ => 2,
        }
    }

    /// Names of the nodal vectors in coordinate order.
    pub fn vector_names(self) -> &'static [&'static str] {
        match self {
            ElementKind::Beam2dOmarShabana => &beam2d_3122::VECTOR_NAMES,
            ElementKind::Beam2dHigherOrder => &beam2d_ho::VECTOR_NAMES,
            ElementKind::Beam3dYakoubShabana => &beam3d_3333::VECTOR_NAMES,
            ElementKind::Plate3443 => &plate_3443::VECTOR_NAMES,
            ElementKind::Cable2d => &cable2d::VECTOR_NAMES,
            ElementKind::ReferenceNode => &plate_3443::VECTOR_NAMES,
        }
    }

    /// Number of nodes of one element.
    pub fn nodes(self) -> usize {
        match self {
            ElementKind::Plate3443 => 4,
            ElementKind::ReferenceNode => 1,
            _ => 2,
        }
    }

    /// Number of scalar shape functions (nodes × vectors per node).
    pub fn shape_functions(self) -> usize {
        self.nodes() * self.vector_names().len()
    }

    /// Coordinates per node.
    pub fn coordinates_per_node(self) -> usize {
        self.vector_names().len() * self.dimension()
    }

    /// Default shear correction: k_s = 10(1+ν)/(12+11ν) for the Om-Sh and spatial beams,
    /// none for HOEL (§4.6).
    pub fn default_shear_correction(self, material: &LinearElastic) -> f64 {
        match self {
            ElementKind::Beam2dHigherOrder | ElementKind::Plate3443 => 1.0,
            _ => material.rectangular_shear_correction(),
        }
    }

    /// Formulations this kind implements.
    pub fn formulations(self) -> &'static [Formulation] {
        use Formulation::*;
        match self {
            ElementKind::Beam2dOmarShabana => &[Gcm, Ecm, Ssm, EcmLocal, SsmLocal, Eas1, Eas2],
            ElementKind::Beam2dHigherOrder => &[Gcm],
            ElementKind::Beam3dYakoubShabana | ElementKind::Plate3443 => &[Gcm, Ecm, Ssm],
            // The cable has one (elastic-line) energy; it is selected as GCM.
            ElementKind::Cable2d => &[Gcm],
            ElementKind::ReferenceNode => &[],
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
    #[error("reference configuration is degenerate or inverted: |J0| = {det:.3e} at the integration point (x, y, z) = ({:.4}, {:.4}, {:.4}) m", point[0], point[1], point[2])]
    DegenerateReference { det: f64, point: [f64; 3] },
    #[error("layer thicknesses add up to {total} m but the element is {thickness} m thick")]
    LayerThickness { total: f64, thickness: f64 },
    #[error("{what} must be positive, got {value}")]
    NonPositiveParameter { what: String, value: f64 },
    #[error("enhanced-strain matrix G is singular for {formulation}")]
    SingularEnhancement { formulation: &'static str },
    #[error("{what} must be positive, got {value}")]
    NonPositive { what: &'static str, value: f64 },
    #[error("a {kind} element has {expected} reference coordinates, not {got}")]
    ReferenceLength {
        kind: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what}: {count} Gauss points; 1 to {} are allowed", MAX_GAUSS_POINTS)]
    GaussPoints { what: &'static str, count: usize },
    #[error("structural damping needs a linear elastic law with GCM or ECM (this element is {kind} {formulation})")]
    DampingUnsupported {
        kind: &'static str,
        formulation: &'static str,
    },
}

/// The most Gauss points an element takes along one direction (the model file allows 20).
pub const MAX_GAUSS_POINTS: usize = 64;

/// Checks each (direction, count) of an element's rule: 1 to [`MAX_GAUSS_POINTS`].
pub(crate) fn check_gauss_points(counts: &[(&'static str, usize)]) -> Result<(), ElementError> {
    match counts
        .iter()
        .find(|(_, n)| !(1..=MAX_GAUSS_POINTS).contains(n))
    {
        Some(&(what, count)) => Err(ElementError::GaussPoints { what, count }),
        None => Ok(()),
    }
}

/// Physical local coordinates (x, y, z) of a quadrature point with its weight.
pub type RulePoint = ([f64; 3], f64);

#[derive(Debug, Clone)]
enum Kernel {
    Planar6(Law<2, 6, 3>),
    Planar8(Law<2, 8, 3>),
    Spatial8(Box<Law<3, 8, 6>>),
    Plate16(Box<Law<3, 16, 6>>),
    Cable(cable2d::CableLaw),
    /// No elastic energy (reference node).
    Rigid,
}

/// Element dimensions entering the shape functions.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dimensions {
    /// Length l along x (m).
    l: f64,
    /// Width w along y for plates (m); unused by beams.
    w: f64,
}

/// What an element was built from; an element serializes as its source and e₀ and is
/// rebuilt by the same constructor on reading, so a package gives bit-identical kernels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ElementSource {
    Beam(BeamSpec),
    Plate(PlateSpec),
    ReferenceNode {
        mass: f64,
        centre: [f64; 3],
        inertia: [[f64; 3]; 3],
    },
}

/// Serialized form of an [`Element`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ElementData {
    pub source: ElementSource,
    pub reference: Vec<f64>,
}

impl From<Element> for ElementData {
    fn from(e: Element) -> Self {
        ElementData {
            source: e.source,
            reference: e.reference,
        }
    }
}

impl TryFrom<ElementData> for Element {
    type Error = ElementError;
    fn try_from(d: ElementData) -> Result<Self, ElementError> {
        let kind = match &d.source {
            ElementSource::Beam(spec) => spec.kind,
            ElementSource::Plate(_) => ElementKind::Plate3443,
            ElementSource::ReferenceNode { .. } => ElementKind::ReferenceNode,
        };
        let expected = kind.nodes() * kind.coordinates_per_node();
        if d.reference.len() != expected {
            return Err(ElementError::ReferenceLength {
                kind: kind.name(),
                expected,
                got: d.reference.len(),
            });
        }
        match d.source {
            ElementSource::Beam(spec) => Element::beam(&spec, &d.reference),
            ElementSource::Plate(spec) => Element::plate(&spec, &d.reference),
            ElementSource::ReferenceNode {
                mass,
                centre,
                inertia,
            } => Element::reference_node(mass, centre, inertia, &d.reference),
        }
    }
}

/// An element with its precomputed quadrature data; pure functions of e.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(into = "ElementData", try_from = "ElementData")]
pub struct Element {
    source: ElementSource,
    kind: ElementKind,
    formulation: Formulation,
    dims: Dimensions,
    kernel: Kernel,
    /// Scalar mass matrix m_kl = ∫ρ s_k s_l dV₀ (N × N, kg), M = m ⊗ I.
    mass: Vec<f64>,
    /// ∫ρ s_k dV₀ per shape function (kg), for body forces.
    mass_moments: Vec<f64>,
    /// Reference coordinates e₀.
    reference: Vec<f64>,
    /// Retardation time α of the structural (Kelvin–Voigt) damping σ = D(ε + α ε̇) (s).
    damping: f64,
}

/// A point of the mass rule: local coordinates, weight × |J₀| × width (m³), density.
pub(crate) type MassPoint = ([f64; 3], f64, f64);

impl Element {
    /// A beam element from its spec and reference coordinates e₀.
    pub fn beam(spec: &BeamSpec, e0: &[f64]) -> Result<Self, ElementError> {
        let (kernel, mass_rule) = beam::build(spec, e0)?;
        let dims = Dimensions {
            l: spec.length,
            w: 0.0,
        };
        Ok(Element::assemble(
            ElementSource::Beam(spec.clone()),
            spec.kind,
            spec.formulation,
            dims,
            kernel,
            &mass_rule,
            e0,
        ))
    }

    /// An ANCF reference node (eq. 8) at reference coordinates e₀ = [r, r_x, r_y, r_z]
    /// carrying a rigid body of mass `mass` with centre of mass `centre` and inertia tensor
    /// `inertia` about the centre of mass, both in the node's material coordinates x (the
    /// frame of its reference gradients). The scalar mass matrix is
    /// [[m, sᵀ], [s, Q]] with s = m c and Q = m c cᵀ + ½ tr(I_c) 1 − I_c (second moments
    /// ∫ρ x xᵀ dV), positive definite when every second moment about the centre is.
    pub fn reference_node(
        mass: f64,
        centre: [f64; 3],
        inertia: [[f64; 3]; 3],
        e0: &[f64],
    ) -> Result<Self, ElementError> {
        if !(mass > 0.0 && mass.is_finite()) {
            return Err(ElementError::NonPositive {
                what: "reference-node mass",
                value: mass,
            });
        }
        let i_c = nalgebra::Matrix3::from_fn(|r, c| inertia[r][c]);
        let q_c = nalgebra::Matrix3::identity() * (0.5 * i_c.trace()) - i_c;
        let eig = nalgebra::SymmetricEigen::new(0.5 * (q_c + q_c.transpose()));
        let smallest = eig.eigenvalues.min();
        let scale = i_c.norm().max(f64::MIN_POSITIVE);
        if smallest.is_nan()
            || smallest <= 1e-12 * scale
            || (i_c - i_c.transpose()).norm() > 1e-9 * scale
        {
            return Err(ElementError::NonPositive {
                what: "smallest second moment of the reference-node inertia (kg·m²; needs a symmetric inertia tensor with strict triangle inequalities)",
                value: smallest,
            });
        }
        let c = nalgebra::Vector3::from(centre);
        let q = c * c.transpose() * mass + q_c;
        let mut m = vec![0.0; 16];
        m[0] = mass;
        for a in 0..3 {
            m[a + 1] = mass * c[a];
            m[(a + 1) * 4] = mass * c[a];
            for b in 0..3 {
                m[(a + 1) * 4 + b + 1] = q[(a, b)];
            }
        }
        Ok(Element {
            source: ElementSource::ReferenceNode {
                mass,
                centre,
                inertia,
            },
            kind: ElementKind::ReferenceNode,
            formulation: Formulation::Gcm,
            dims: Dimensions { l: 1.0, w: 1.0 },
            kernel: Kernel::Rigid,
            mass_moments: vec![mass, mass * c[0], mass * c[1], mass * c[2]],
            mass: m,
            reference: e0.to_vec(),
            damping: 0.0,
        })
    }

    /// A plate element from its spec and reference coordinates e₀ (48 values).
    pub fn plate(spec: &PlateSpec, e0: &[f64]) -> Result<Self, ElementError> {
        let (law, mass_rule) = plate::build(spec, e0)?;
        let dims = Dimensions {
            l: spec.length,
            w: spec.width,
        };
        let kernel = Kernel::Plate16(Box::new(law));
        Ok(Element::assemble(
            ElementSource::Plate(spec.clone()),
            ElementKind::Plate3443,
            spec.formulation,
            dims,
            kernel,
            &mass_rule,
            e0,
        ))
    }

    fn assemble(
        source: ElementSource,
        kind: ElementKind,
        formulation: Formulation,
        dims: Dimensions,
        kernel: Kernel,
        mass_rule: &[MassPoint],
        e0: &[f64],
    ) -> Self {
        let n = kind.shape_functions();
        let mut mass = vec![0.0; n * n];
        let mut mass_moments = vec![0.0; n];
        for &(x, dv, rho) in mass_rule {
            let (s, _) = shape_values(kind, dims, x);
            for k in 0..n {
                mass_moments[k] += rho * s[k] * dv;
                for l in 0..n {
                    mass[k * n + l] += rho * s[k] * s[l] * dv;
                }
            }
        }
        Element {
            source,
            kind,
            formulation,
            dims,
            kernel,
            mass,
            mass_moments,
            reference: e0.to_vec(),
            damping: 0.0,
        }
    }

    pub fn kind(&self) -> ElementKind {
        self.kind
    }

    pub fn formulation(&self) -> Formulation {
        self.formulation
    }

    /// Number of element coordinates.
    pub fn ndof(&self) -> usize {
        self.kind.shape_functions() * self.kind.dimension()
    }

    /// Reference coordinates e₀ of this element.
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    /// Sets the structural damping's retardation time `alpha` (s, ≥ 0; [`viscous`]): energy
    /// terms with linear laws only.
    pub fn set_structural_damping(&mut self, alpha: f64) -> Result<(), ElementError> {
        if !(alpha >= 0.0 && alpha.is_finite()) {
            return Err(ElementError::NonPositive {
                what: "structural damping",
                value: alpha,
            });
        }
        let supported = match &self.kernel {
            Kernel::Planar6(law) => law.supports_structural_damping(),
            Kernel::Planar8(law) => law.supports_structural_damping(),
            Kernel::Spatial8(law) => law.supports_structural_damping(),
            Kernel::Plate16(law) => law.supports_structural_damping(),
            Kernel::Cable(_) | Kernel::Rigid => false,
        };
        if alpha > 0.0 && !supported {
            return Err(ElementError::DampingUnsupported {
                kind: self.kind.name(),
                formulation: self.formulation.name(),
            });
        }
        self.damping = alpha;
        Ok(())
    }

    /// Retardation time of the structural damping (s; 0 without).
    pub fn structural_damping(&self) -> f64 {
        self.damping
    }

    /// Adds the structural damping force Q_d(e, ė) and, with `tangent = (c_K, c_D, K)`,
    /// c_K ∂Q_d/∂e + c_D ∂Q_d/∂ė onto K (row-major ndof²). Nothing without damping.
    pub fn add_damping(
        &self,
        e: &[f64],
        v: &[f64],
        q: &mut [f64],
        tangent: Option<(f64, f64, &mut [f64])>,
    ) {
        if self.damping == 0.0 {
            return;
        }
        let mut u = [0.0; 48];
        let n = self.ndof();
        for i in 0..n {
            u[i] = e[i] - self.reference[i];
        }
        self.viscoelastic(e, &u[..n], v, q, tangent, false);
    }

    /// The elastic and structural damping forces in one pass, Q_e(e) + Q_d(e, ė), and with
    /// `tangent = (w, K)` their ∂Q/∂e + w ∂Q/∂ė onto K (row-major ndof²). Without damping
    /// this is [`Element::add_elastic`].
    pub fn add_elastic_damped(
        &self,
        e: &[f64],
        v: &[f64],
        q: &mut [f64],
        tangent: Option<(f64, &mut [f64])>,
    ) {
        if self.damping == 0.0 {
            return self.add_elastic(e, q, tangent.map(|(_, k)| k));
        }
        let mut u = [0.0; 48];
        let n = self.ndof();
        for i in 0..n {
            u[i] = e[i] - self.reference[i];
        }
        let tangent = tangent.map(|(w, k)| (1.0, w, k));
        self.viscoelastic(e, &u[..n], v, q, tangent, true);
    }

    fn viscoelastic(
        &self,
        e: &[f64],
        u: &[f64],
        v: &[f64],
        q: &mut [f64],
        tangent: Option<(f64, f64, &mut [f64])>,
        elastic: bool,
    ) {
        let a = self.damping;
        match &self.kernel {
            Kernel::Planar6(law) => law.add_viscoelastic(a, e, u, v, q, tangent, elastic),
            Kernel::Planar8(law) => law.add_viscoelastic(a, e, u, v, q, tangent, elastic),
            Kernel::Spatial8(law) => law.add_viscoelastic(a, e, u, v, q, tangent, elastic),
            Kernel::Plate16(law) => law.add_viscoelastic(a, e, u, v, q, tangent, elastic),
            Kernel::Cable(_) | Kernel::Rigid => {}
        }
    }

    /// Adds the elastic force Q(e) and optionally its tangent ∂Q/∂e (row-major ndof²).
    pub fn add_elastic(&self, e: &[f64], q: &mut [f64], k: Option<&mut [f64]>) {
        let mut u = [0.0; 48];
        let n = self.ndof();
        for i in 0..n {
            u[i] = e[i] - self.reference[i];
        }
        let u = &u[..n];
        match &self.kernel {
            Kernel::Planar6(law) => law.add_elastic(e, u, q, k),
            Kernel::Planar8(law) => law.add_elastic(e, u, q, k),
            Kernel::Spatial8(law) => law.add_elastic(e, u, q, k),
            Kernel::Plate16(law) => law.add_elastic(e, u, q, k),
            Kernel::Cable(law) => law.add_elastic(e, u, q, k),
            Kernel::Rigid => {}
        }
    }

    /// A run begins: its first tangents are pointwise again ([`pair_tensor`]).
    pub fn restart_tangent_count(&self) {
        match &self.kernel {
            Kernel::Planar6(law) => law.restart_tangent_count(),
            Kernel::Planar8(law) => law.restart_tangent_count(),
            Kernel::Spatial8(law) => law.restart_tangent_count(),
            Kernel::Plate16(law) => law.restart_tangent_count(),
            Kernel::Cable(_) | Kernel::Rigid => {}
        }
    }

    /// Strain energy (J) at element coordinates `e`, when the formulation has one.
    pub fn strain_energy(&self, e: &[f64]) -> Option<f64> {
        let n = self.ndof();
        let mut u = [0.0; 48];
        for i in 0..n {
            u[i] = e[i] - self.reference[i];
        }
        let u = &u[..n];
        match &self.kernel {
            Kernel::Planar6(law) => law.strain_energy(u),
            Kernel::Planar8(law) => law.strain_energy(u),
            Kernel::Spatial8(law) => law.strain_energy(u),
            Kernel::Plate16(law) => law.strain_energy(u),
            Kernel::Cable(law) => Some(law.strain_energy(e)),
            Kernel::Rigid => Some(0.0),
        }
    }

    /// Volume ratio J = det F at every integration point of the elastic terms.
    pub fn volume_ratios(&self, e: &[f64]) -> Vec<f64> {
        match &self.kernel {
            Kernel::Planar6(law) => law.volume_ratios(e),
            Kernel::Planar8(law) => law.volume_ratios(e),
            Kernel::Spatial8(law) => law.volume_ratios(e),
            Kernel::Plate16(law) => law.volume_ratios(e),
            Kernel::Cable(law) => law.points.iter().map(|_| 1.0).collect(),
            Kernel::Rigid => Vec::new(),
        }
    }

    /// Generalized body force ∫ρ Sᵀ g dV₀ for an acceleration field g (length = dimension).
    pub fn add_body_force(&self, g: &[f64], q: &mut [f64]) {
        let d = self.kind.dimension();
        for (k, m) in self.mass_moments.iter().enumerate() {
            for a in 0..d {
                q[k * d + a] += m * g[a];
            }
        }
    }

    /// Scalar mass matrix m (N × N, row-major); the element mass matrix is m ⊗ I_dim.
    pub fn scalar_mass(&self) -> &[f64] {
        &self.mass
    }

    /// Total element mass ∫ρ dV₀ (kg): the sum of the position-function moments.
    pub fn mass(&self) -> f64 {
        let per_node = self.kind.vector_names().len();
        self.mass_moments.iter().step_by(per_node).sum()
    }

    /// Position r = S(x) e at physical local coordinates (x, y, z).
    pub fn position(&self, e: &[f64], local: [f64; 3]) -> Vec<f64> {
        let d = self.kind.dimension();
        let (s, count) = shape_values(self.kind, self.dims, local);
        let mut r = vec![0.0; d];
        for (k, sk) in s[..count].iter().enumerate() {
            for a in 0..d {
                r[a] += sk * e[k * d + a];
            }
        }
        r
    }
}

impl Element {
    /// Element parameter extents (l, w) (m); w is 0 for beams.
    pub fn extents(&self) -> (f64, f64) {
        (self.dims.l, self.dims.w)
    }

    /// Plate thickness parameter t (m); 0 for other kinds.
    pub fn thickness(&self) -> f64 {
        match &self.source {
            ElementSource::Plate(spec) => spec.thickness,
            _ => 0.0,
        }
    }

    /// The spec of a plate element.
    pub fn plate_spec(&self) -> Option<&PlateSpec> {
        match &self.source {
            ElementSource::Plate(spec) => Some(spec),
            _ => None,
        }
    }

    /// The shape functions s_k alone at physical local coordinates x, without allocating:
    /// the first `count` entries of the array (at most 16).
    pub fn shape_values_at(&self, x: [f64; 3]) -> ([f64; 16], usize) {
        shape_values(self.kind, self.dims, x)
    }

    /// Shape functions s_k and their gradients ∂s_k/∂x (one entry per dimension) at
    /// physical local coordinates x.
    pub fn shape_at(&self, x: [f64; 3]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let (l, w) = (self.dims.l, self.dims.w);
        fn v2(g: &[nalgebra::Vector2<f64>]) -> Vec<Vec<f64>> {
            g.iter().map(|g| vec![g[0], g[1]]).collect()
        }
        fn v3(g: &[nalgebra::Vector3<f64>]) -> Vec<Vec<f64>> {
            g.iter().map(|g| vec![g[0], g[1], g[2]]).collect()
        }
        match self.kind {
            ElementKind::Beam2dOmarShabana => {
                let (s, g) = beam2d_3122::shape(l, x[0], x[1]);
                (s.to_vec(), v2(&g))
            }
            ElementKind::Beam2dHigherOrder => {
                let (s, g) = beam2d_ho::shape(l, x[0], x[1]);
                (s.to_vec(), v2(&g))
            }
            ElementKind::Beam3dYakoubShabana => {
                let (s, g) = beam3d_3333::shape(l, x[0], x[1], x[2]);
                (s.to_vec(), v3(&g))
            }
            ElementKind::Plate3443 => {
                let (s, g) = plate_3443::shape(l, w, x[0], x[1], x[2]);
                (s.to_vec(), v3(&g))
            }
            ElementKind::Cable2d => {
                let (s, sx, _) = cable2d::shape(l, x[0]);
                (s.to_vec(), sx.iter().map(|d| vec![*d]).collect())
            }
            ElementKind::ReferenceNode => (
                vec![1.0, x[0], x[1], x[2]],
                vec![
                    vec![0.0, 0.0, 0.0],
                    vec![1.0, 0.0, 0.0],
                    vec![0.0, 1.0, 0.0],
                    vec![0.0, 0.0, 1.0],
                ],
            ),
        }
    }
}

/// The shape functions at x: the first `count` entries (at most 16), no allocation.
fn shape_values(kind: ElementKind, dims: Dimensions, x: [f64; 3]) -> ([f64; 16], usize) {
    fn first<const K: usize>(s: [f64; K]) -> ([f64; 16], usize) {
        let mut out = [0.0; 16];
        out[..K].copy_from_slice(&s);
        (out, K)
    }
    let l = dims.l;
    match kind {
        ElementKind::Beam2dOmarShabana => first(beam2d_3122::shape(l, x[0], x[1]).0),
        ElementKind::Beam2dHigherOrder => first(beam2d_ho::shape(l, x[0], x[1]).0),
        ElementKind::Beam3dYakoubShabana => first(beam3d_3333::shape(l, x[0], x[1], x[2]).0),
        ElementKind::Plate3443 => first(plate_3443::shape(l, dims.w, x[0], x[1], x[2]).0),
        ElementKind::Cable2d => first(cable2d::shape(l, x[0]).0),
        ElementKind::ReferenceNode => first([1.0, x[0], x[1], x[2]]),
    }
}

/// Determinant of J₀ at a point (for mass rules).
pub(crate) fn reference_det<const D: usize, const N: usize>(
    e0: &[f64],
    grad: &[SVector<f64, D>; N],
) -> f64 {
    continuum::det_inverse(&continuum::deformation(e0, grad)).0
}

/// Reference Jacobian J₀, its determinant check, and g_k = J₀⁻ᵀ ∇s_k.
pub(crate) fn physical_gradients<const D: usize, const N: usize>(
    e0: &[f64],
    grad: &[SVector<f64, D>; N],
    point: [f64; 3],
) -> Result<(SMatrix<f64, D, D>, [SVector<f64, D>; N]), ElementError> {
    let j0 = continuum::deformation(e0, grad);
    let (det, inv) = continuum::det_inverse(&j0);
    let inv_t = match inv {
        Some(inv) if det > 0.0 => inv.transpose(),
        _ => return Err(ElementError::DegenerateReference { det, point }),
    };
    let mut g = [SVector::<f64, D>::zeros(); N];
    for k in 0..N {
        g[k] = inv_t * grad[k];
    }
    Ok((j0, g))
}

pub(crate) fn points<const D: usize, const N: usize>(
    e0: &[f64],
    rule: &[RulePoint],
    width: f64,
    shape: &impl Fn([f64; 3]) -> ([f64; N], [SVector<f64, D>; N]),
) -> Result<Vec<Point<D, N>>, ElementError> {
    rule.iter()
        .map(|&(x, w)| {
            let (_, grad) = shape(x);
            let (j0, g) = physical_gradients(e0, &grad, x)?;
            Ok(Point {
                g,
                w: w * continuum::det_inverse(&j0).0 * width,
            })
        })
        .collect()
}

pub(crate) fn split_points<const D: usize, const N: usize>(
    e0: &[f64],
    rule: &[RulePoint],
    width: f64,
    shape: &impl Fn([f64; 3]) -> ([f64; N], [SVector<f64, D>; N]),
    centre: impl Fn([f64; 3]) -> [f64; 3],
) -> Result<Vec<SplitPoint<D, N>>, ElementError> {
    rule.iter()
        .map(|&(x, w)| {
            let (_, grad) = shape(x);
            let (j0, g) = physical_gradients(e0, &grad, x)?;
            let (_, grad_c) = shape(centre(x));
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
