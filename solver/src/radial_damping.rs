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

/// One quadrature point of an element: where, its weight c ds₀, and the rim point ū.
struct Station {
    x: f64,
    y: f64,
    weight: f64,
    rim_local: Vector3<f64>,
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

    fn stations(&self, model: &StructuralModel, element: usize) -> Vec<Station> {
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
                let (s, g) = plate_3443::shape(l, w, x, y, 0.0);
                let (r, rx, ry) = surface_vectors(&s, &g, e0);
                out.push(Station {
                    x,
                    y,
                    weight: self.damping * wx * wy * rx.cross(&ry).norm(),
                    rim_local: inverse * (r - origin),
                });
            }
        }
        out
    }

    /// The damping of tire element `element` at its coordinates `e`, rates `ed` and the rim's
    /// rates `rim_ed`; K and D only `with_tangent` (zero matrices otherwise).
    pub fn element(
        &self,
        model: &StructuralModel,
        element: usize,
        e: &[f64],
        ed: &[f64],
        rim_ed: &[f64],
        with_tangent: bool,
    ) -> ElementDamping {
        let el = &model.elements[element].element;
        let (l, w) = el.extents();
        let (nt, nr) = (e.len(), rim_ed.len());
        let n = nt + nr;
        let mut force = DVector::zeros(n);
        let size = if with_tangent { n } else { 0 };
        let mut stiffness = DMatrix::zeros(size, size);
        let mut damping = DMatrix::zeros(size, size);
        for st in self.stations(model, element) {
            let (s, g) = plate_3443::shape(l, w, st.x, st.y, 0.0);
            let (_, rx, ry) = surface_vectors(&s, &g, e);
            let m = rx.cross(&ry);
            let norm = m.norm();
            if norm == 0.0 {
                continue;
            }
            let normal = m / norm;
            let rim_shape = [1.0, st.rim_local[0], st.rim_local[1], st.rim_local[2]];
            // G (3 × n): the tire shape, then minus the rim shape.
            let mut jac = DMatrix::zeros(3, n);
            for (k, sk) in s.iter().enumerate() {
                for a in 0..3 {
                    jac[(a, 3 * k + a)] = *sk;
                }
            }
            for (j, sj) in rim_shape.iter().enumerate() {
                for a in 0..3 {
                    jac[(a, nt + 3 * j + a)] = -sj;
                }
            }
            let rates = DVector::from_iterator(n, ed.iter().chain(rim_ed).copied());
            let vr = &jac * rates;
            let vr = Vector3::new(vr[0], vr[1], vr[2]);
            let vn = normal.dot(&vr);
            let f = -st.weight * vn * normal;
            force += jac.tr_mul(&DVector::from_column_slice(f.as_slice()));
            if !with_tangent {
                continue;
            }
            let nnt = normal * normal.transpose();
            let gn = jac.tr_mul(&DMatrix::from_column_slice(3, 1, normal.as_slice()));
            damping += st.weight * &gn * gn.transpose();
            // ∂f/∂n = −c ds₀ [(nᵀv) I + n vᵀ]; ∂n/∂m = (I − n nᵀ)/‖m‖.
            let df_dm = -(Matrix3::identity() * vn + normal * vr.transpose())
                * (Matrix3::identity() - nnt)
                * (st.weight / norm);
            let (cx, cy) = (rx.cross_matrix(), ry.cross_matrix());
            let mut df_de = DMatrix::zeros(3, n);
            for (k, gk) in g.iter().enumerate() {
                let block = df_dm * (cx * gk[1] - cy * gk[0]);
                df_de.view_mut((0, 3 * k), (3, 3)).copy_from(&block);
            }
            stiffness -= jac.transpose() * df_de;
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
