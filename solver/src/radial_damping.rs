//! Distributed radial damping of a tire against its rim (thesis §5.4.2.2, Fig. 57). Written
//! here by hand.
//!
//! A material point of the tire's mid-surface, r = S(x, y, 0) e, moves relative to the rim
//! point it started on, r_rim = S_rn(ū) e_rn with S_rn(ū) = [I, ū₁I, ū₂I, ū₃I] on the ANCF
//! reference node e_rn = [R, R_x, R_y, R_z] (eq. 8) and ū fixed by the reference
//! configuration, R₀ + A₀ū = r₀. Its relative velocity is
//!
//!   v_r = S ė − S_rn(ū) ė_rn,
//!
//! zero under any rigid motion of tire and rim together, so the damping leaves rigid-body
//! motion free (the thesis' point). Only its component along the surface's unit normal
//! n = m/‖m‖, m = r_x × r_y, is damped:
//!
//!   Q_d = −∫ Gᵀ c (nᵀ v_r) n ds₀,  G = [S, −S_rn(ū)],
//!
//! over the tire's reference mid-surface (ds₀ = ‖r₀,x × r₀,y‖ dx dy, Gauss–Legendre points
//! per direction). The thesis prints c in N s/m for what is a force per area; here c is the
//! coefficient per unit reference area (N s/m³). Derivatives, for the Newton matrix:
//!
//!   D = −∂Q_d/∂q̇ = ∫ c Gᵀ n nᵀ G ds₀,
//!   K = −∂Q_d/∂e = ∫ c Gᵀ [(nᵀv_r) I + n v_rᵀ] (∂n/∂e) ds₀,
//!   ∂n/∂e = (I − n nᵀ)/‖m‖ · ∂m/∂e,  ∂m/∂e_k = g_k,y [r_x]× − g_k,x [r_y]×,
//!
//! with ∂n/∂e only on the tire element's coordinates.

use crate::cache::Cache;
use crate::elements::{plate_3443, ElementKind};
use crate::model::StructuralModel;
use crate::quadrature::gauss_legendre;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Radial damping of a set of tire plate elements against one rim reference node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadialDamper {
    pub name: String,
    /// The tire's plate elements (model element indices).
    pub elements: Vec<usize>,
    /// The rim's reference-node element.
    pub rim: usize,
    /// c (N s/m³, per unit reference area).
    pub damping: f64,
    /// Gauss points per in-plane direction.
    pub points: usize,
    /// Each damped element's stations (indexed by model element), found once.
    #[serde(skip)]
    stations: Cache<Vec<Vec<Station>>>,
}

/// Why a radial damper cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RadialDamperError {
    #[error("element {0} is not a plate")]
    NotAPlate(usize),
    #[error("element {0} is not an ANCF reference node")]
    NotAReferenceNode(usize),
    #[error("the rim's reference orientation [R_x R_y R_z] is singular")]
    SingularRim,
}

/// One quadrature point of an element: its shape functions and their gradients, its
/// weight c ds₀, and the rim point's shape [1, ū₁, ū₂, ū₃].
#[derive(Debug, Clone, PartialEq)]
struct Station {
    shape: [f64; 16],
    gradients: [Vector3<f64>; 16],
    weight: f64,
    rim_shape: [f64; 4],
}

/// The tire-element force and tangent, over the element's coordinates then the rim's.
#[derive(Debug)]
pub struct ElementDamping {
    /// Q_d (length 48 + 12).
    pub force: DVector<f64>,
    /// K = −∂Q_d/∂q (square, same order).
    pub stiffness: DMatrix<f64>,
    /// D = −∂Q_d/∂q̇.
    pub damping: DMatrix<f64>,
}

impl RadialDamper {
    /// A damper of coefficient `damping` (N s/m³) on `elements` against reference node
    /// `rim`, integrated at `points` × `points` Gauss points per element.
    pub fn new(
        name: String,
        elements: Vec<usize>,
        rim: usize,
        damping: f64,
        points: usize,
    ) -> Self {
        Self {
            name,
            elements,
            rim,
            damping,
            points,
            stations: Cache::default(),
        }
    }

    /// Checks that the elements are plates and the rim a reference node with an invertible
    /// reference frame.
    pub fn check(&self, model: &StructuralModel) -> Result<(), RadialDamperError> {
        for &e in &self.elements {
            if model.elements[e].element.kind() != ElementKind::Plate3443 {
                return Err(RadialDamperError::NotAPlate(e));
            }
        }
        let rim = &model.elements[self.rim].element;
        if rim.kind() != ElementKind::ReferenceNode {
            return Err(RadialDamperError::NotAReferenceNode(self.rim));
        }
        rim_frame(rim.reference())
            .try_inverse()
            .map(|_| ())
            .ok_or(RadialDamperError::SingularRim)
    }

    fn stations<'a>(&'a self, model: &StructuralModel, element: usize) -> &'a [Station] {
        let all = self.stations.get_or_init(|| {
            let mut all = vec![Vec::new(); model.elements.len()];
            for &e in &self.elements {
                if let Some(slot) = all.get_mut(e) {
                    *slot = self.element_stations(model, e);
                }
            }
            all
        });
        all.get(element).map_or(&[], Vec::as_slice)
    }

    fn element_stations(&self, model: &StructuralModel, element: usize) -> Vec<Station> {
        let el = &model.elements[element].element;
        let rim = model.elements[self.rim].element.reference();
        let inverse = rim_frame(rim)
            .try_inverse()
            .unwrap_or_else(Matrix3::identity);
        let origin = Vector3::new(rim[0], rim[1], rim[2]);
        let (l, w) = el.extents();
        let e0 = el.reference();
        let mut out = Vec::new();
        for &(x, wx) in &gauss_legendre(self.points, 0.0, l) {
            for &(y, wy) in &gauss_legendre(self.points, 0.0, w) {
                let (shape, gradients) = plate_3443::shape(l, w, x, y, 0.0);
                let (r, rx, ry) = surface_vectors(&shape, &gradients, e0);
                let u = inverse * (r - origin);
                out.push(Station {
                    shape,
                    gradients,
                    weight: self.damping * wx * wy * rx.cross(&ry).norm(),
                    rim_shape: [1.0, u[0], u[1], u[2]],
                });
            }
        }
        out
    }

    /// The damping of tire element `element` at its coordinates `e`, rates `ed` and the rim's
    /// rates `rim_ed`; K and D only `with_tangent` (zero matrices otherwise).
    ///
    /// G = [S, −S_rn] is applied node by node: its coefficient on node i is the tire's
    /// shape function s_i or minus the rim's 1, ū₁, ū₂, ū₃, so Gᵀ n nᵀ G is c_i c_j n nᵀ in
    /// the 3 × 3 block of nodes i and j.
    pub fn element(
        &self,
        model: &StructuralModel,
        element: usize,
        e: &[f64],
        ed: &[f64],
        rim_ed: &[f64],
        with_tangent: bool,
    ) -> ElementDamping {
        const TIRE_NODES: usize = 16;
        const NODES: usize = TIRE_NODES + 4;
        let n = 3 * NODES;
        let mut force = DVector::zeros(n);
        let size = if with_tangent { n } else { 0 };
        let mut stiffness = DMatrix::zeros(size, size);
        let mut damping = DMatrix::zeros(size, size);
        if e.len() != 3 * TIRE_NODES || ed.len() != e.len() || rim_ed.len() != 12 {
            return ElementDamping {
                force,
                stiffness,
                damping,
            };
        }
        let rate = |i: usize| {
            let (x, k) = if i < TIRE_NODES {
                (ed, i)
            } else {
                (rim_ed, i - TIRE_NODES)
            };
            Vector3::new(x[3 * k], x[3 * k + 1], x[3 * k + 2])
        };
        for st in self.stations(model, element) {
            let (_, rx, ry) = surface_vectors(&st.shape, &st.gradients, e);
            let m = rx.cross(&ry);
            let norm = m.norm();
            if norm == 0.0 {
                continue;
            }
            let normal = m / norm;
            let mut coef = [0.0; NODES];
            coef[..TIRE_NODES].copy_from_slice(&st.shape);
            for (c, r) in coef[TIRE_NODES..].iter_mut().zip(&st.rim_shape) {
                *c = -r;
            }
            let vr: Vector3<f64> = (0..NODES).map(|i| coef[i] * rate(i)).sum();
            let vn = normal.dot(&vr);
            let f = -st.weight * vn * normal;
            for (i, ci) in coef.iter().enumerate() {
                for a in 0..3 {
                    force[3 * i + a] += ci * f[a];
                }
            }
            if !with_tangent {
                continue;
            }
            let nnt = normal * normal.transpose();
            for (j, cj) in coef.iter().enumerate() {
                for (i, ci) in coef.iter().enumerate() {
                    let block = nnt * (st.weight * ci * cj);
                    let mut view = damping.fixed_view_mut::<3, 3>(3 * i, 3 * j);
                    view += block;
                }
            }
            // ∂f/∂n = −c ds₀ [(nᵀv) I + n vᵀ]; ∂n/∂m = (I − n nᵀ)/‖m‖.
            let df_dm = -(Matrix3::identity() * vn + normal * vr.transpose())
                * (Matrix3::identity() - nnt)
                * (st.weight / norm);
            let (cx, cy) = (rx.cross_matrix(), ry.cross_matrix());
            for (k, gk) in st.gradients.iter().enumerate() {
                let df_dek = df_dm * (cx * gk[1] - cy * gk[0]);
                for (i, ci) in coef.iter().enumerate() {
                    let mut view = stiffness.fixed_view_mut::<3, 3>(3 * i, 3 * k);
                    view -= df_dek * *ci;
                }
            }
        }
        ElementDamping {
            force,
            stiffness,
            damping,
        }
    }
}

/// A = [R_x R_y R_z] of reference-node coordinates [R, R_x, R_y, R_z].
fn rim_frame(e: &[f64]) -> Matrix3<f64> {
    Matrix3::from_column_slice(&e[3..12])
}

/// r, r_x, r_y at a point with shape functions `s` and gradients `g`.
fn surface_vectors(
    s: &[f64; 16],
    g: &[Vector3<f64>; 16],
    e: &[f64],
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let (mut r, mut rx, mut ry) = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    for k in 0..16 {
        let ek = Vector3::new(e[3 * k], e[3 * k + 1], e[3 * k + 2]);
        r += s[k] * ek;
        rx += g[k][0] * ek;
        ry += g[k][1] * ek;
    }
    (r, rx, ry)
}
