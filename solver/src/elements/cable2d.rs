//! Planar gradient-deficient ANCF cable (2 nodes × [r, r_x], 8 coordinates) with the
//! Euler–Bernoulli elastic-line energy (Gerstmayr & Shabana 2006; Berzeri & Shabana 2000):
//! U = ∫ ½EA ε² + ½EI (κ − κ₀)² dX, ε = ½(r_xᵀr_x − n₀)/n₀ (n₀ = |r_x0|², the Green strain
//! of the centre line), κ = (r_x × r_xx)/|r_x|³ (geometric curvature),
//! with s = [h00, l·h10, h01, l·h11] along x ∈ [0, l] and κ₀ the reference curvature.
//! Force Q = ∫ (EA ε ∂ε/∂e + EI (κ−κ₀) ∂κ/∂e) dx and its exact tangent (second derivatives
//! of ε and κ with respect to a = r_x, b = r_xx). Written by hand.

use super::hermite;
use nalgebra::{Matrix2, Vector2};

pub const VECTORS_PER_NODE: usize = 2;
pub const SHAPE_FUNCTIONS: usize = 4;
pub const VECTOR_NAMES: [&str; VECTORS_PER_NODE] = ["r", "r_x"];

/// Values, first and second x-derivatives of the shape functions at x.
pub fn shape(l: f64, x: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let xi = x / l;
    let (h, dh) = hermite(xi);
    let d2 = [
        (-6.0 + 12.0 * xi) / (l * l),
        (-4.0 + 6.0 * xi) / l,
        (6.0 - 12.0 * xi) / (l * l),
        (-2.0 + 6.0 * xi) / l,
    ];
    (
        [h[0], l * h[1], h[2], l * h[3]],
        [dh[0] / l, dh[1], dh[2] / l, dh[3]],
        d2,
    )
}

/// Precomputed data of one integration point.
#[derive(Debug, Clone)]
pub struct CablePoint {
    pub ds: [f64; 4],
    pub dds: [f64; 4],
    /// Gauss weight × |r_x0| (m).
    pub w: f64,
    /// Reference curvature κ₀ (1/m).
    pub kappa0: f64,
    /// n₀ = |r_x0|² of the reference.
    pub n0: f64,
    /// r_x0 of the reference.
    pub a0: Vector2<f64>,
}

/// Cable law: axial and bending stiffness with the integration points.
#[derive(Debug, Clone)]
pub struct CableLaw {
    pub ea: f64,
    pub ei: f64,
    pub points: Vec<CablePoint>,
}

const P: Matrix2<f64> = Matrix2::new(0.0, 1.0, -1.0, 0.0);

/// Σ s_k e_k over the four vectors, summed in pairs (a shorter dependency chain).
#[inline]
fn gather(e: &[f64], s: &[f64; 4]) -> Vector2<f64> {
    let term = |k: usize| s[k] * Vector2::new(e[2 * k], e[2 * k + 1]);
    (term(0) + term(1)) + (term(2) + term(3))
}

/// κ = (a × b)/|a|³ with a = r_x, b = r_xx.
pub fn curvature(a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    let n = a.norm_squared();
    (a[0] * b[1] - a[1] * b[0]) / (n * n.sqrt())
}

impl CableLaw {
    /// Adds Q(e) and optionally ∂Q/∂e (row-major 8 × 8); `u = e − e₀` keeps the axial
    /// strain free of cancellation (a·a − n₀ = 2a₀·Δa + Δa·Δa).
    pub fn add_elastic(&self, e: &[f64], u: &[f64], q: &mut [f64], mut k: Option<&mut [f64]>) {
        // Q accumulates in registers over the points (no store–load chain between them).
        let mut force = [0.0; 8];
        for p in &self.points {
            let a = gather(e, &p.ds);
            let b = gather(e, &p.dds);
            let da = gather(u, &p.ds);
            let n = a.norm_squared();
            let inv_n0 = 1.0 / p.n0;
            let eps = (p.a0.dot(&da) + 0.5 * da.norm_squared()) * inv_n0;
            let c = a[0] * b[1] - a[1] * b[0];
            // n^(−3/2) and n^(−5/2) from one square root and one division.
            let rs = 1.0 / n.sqrt();
            let f = rs * rs * rs;
            let f5 = f * rs * rs;
            let kappa = c * f;
            let dk = kappa - p.kappa0;
            // ∂c/∂a = P b, ∂c/∂b = Pᵀ a; ∂f/∂a = −3 n^(−5/2) a.
            let dca = P * b;
            let dcb = P.transpose() * a;
            let dfa = -3.0 * f5 * a;
            let dka = f * dca + c * dfa;
            let dkb = f * dcb;
            // d/de_k = s'_k ∂/∂a + s''_k ∂/∂b of w (½EA ε² + ½EI (κ − κ₀)²).
            let bend = p.w * self.ei * dk;
            let along_a = (p.w * self.ea * eps * inv_n0) * a + bend * dka;
            let along_b = bend * dkb;
            for kk in 0..4 {
                for c2 in 0..2 {
                    force[2 * kk + c2] += p.ds[kk] * along_a[c2] + p.dds[kk] * along_b[c2];
                }
            }
            if let Some(kmat) = k.as_deref_mut() {
                let d2f = -3.0 * f5 * Matrix2::identity() + 15.0 * (f5 / n) * a * a.transpose();
                let kaa = dca * dfa.transpose() + dfa * dca.transpose() + c * d2f;
                let kab = f * P + dfa * dcb.transpose();
                for r in 0..4 {
                    for s in 0..4 {
                        let (sr, ss) = (p.ds[r], p.ds[s]);
                        let (tr, ts) = (p.dds[r], p.dds[s]);
                        let gr = sr * dka + tr * dkb;
                        let gs = ss * dka + ts * dkb;
                        // Second derivative of κ along (r, s) blocks: sr ss Kaa + sr ts Kab + tr ss Kabᵀ.
                        let hk = sr * ss * kaa + sr * ts * kab + tr * ss * kab.transpose();
                        let ea_part = self.ea
                            * ((sr * inv_n0 * a) * (ss * inv_n0 * a).transpose()
                                + eps * sr * ss * inv_n0 * Matrix2::identity());
                        let ei_part = self.ei * (gr * gs.transpose() + dk * hk);
                        let blk = p.w * (ea_part + ei_part);
                        for i in 0..2 {
                            for j in 0..2 {
                                kmat[(2 * r + i) * 8 + 2 * s + j] += blk[(i, j)];
                            }
                        }
                    }
                }
            }
        }
        for (qi, fi) in q.iter_mut().zip(force) {
            *qi += fi;
        }
    }

    /// U(e) (J).
    pub fn strain_energy(&self, e: &[f64]) -> f64 {
        self.points
            .iter()
            .map(|p| {
                let a = gather(e, &p.ds);
                let b = gather(e, &p.dds);
                let eps = 0.5 * (a.norm_squared() - p.n0) / p.n0;
                let dk = curvature(&a, &b) - p.kappa0;
                p.w * 0.5 * (self.ea * eps * eps + self.ei * dk * dk)
            })
            .sum()
    }
}
