//! The continuum-mechanics elastic force of fully parameterized ANCF elements and the
//! locking-alleviation formulations of thesis chapter 4, independent of the element's
//! shape functions.
//!
//! An element is given, per quadrature point, the physical gradients g_k = J₀⁻ᵀ ∇ₓs_k of its
//! shape functions and the weight w = w_gauss·|J₀|·(out-of-plane width). With nodal vectors
//! e_k, the deformation gradient is F = J_e J₀⁻¹ = Σ e_k g_kᵀ (eq. 1–2) and the Green–Lagrange
//! strain ε = ½(FᵀF − I). The elastic force is the virtual work Q = ∫ (∂ε/∂e)ᵀ σ dV₀ and its
//! tangent K = ∫ (∂ε/∂e)ᵀ (∂σ/∂e) dV₀ + ∫ δ_ab g_kᵀ S g_l dV₀ (S the stress tensor).
//!
//! Formulations (Table 14):
//! - **GCM**: σ = D ε at every point.
//! - **ECM** (Gerstmayr et al. 2008): D = D₀ + D_ν, D₀ without Poisson coupling; the D₀
//!   energy with the full rule, the D_ν energy on the centre line (one point through the
//!   height carrying the whole height's weight).
//! - **SSM** (eq. 19–29, covariant form eq. 32–35): ε^c from the centre-line gradients
//!   F^c = J_e(x, 0) J₀⁻¹(x, y), ε^c = ½(F^cᵀF^c − F₀^cᵀF₀^c), ε^k = ε − ε^c;
//!   σ = E^c ε^c + E^k ε^k, and Q is the work of σ on δε (so K is not symmetric).
//! - **EAS** (eq. 37–45): ε = ε^com + M_s α with constant M_s per point; since g is linear in
//!   α it is condensed exactly per element: α = −G⁻¹∫M_sᵀDε^com, K ← K − P G⁻¹ Pᵀ (eq. 41).
//! - Local variants (ECM-L, SSM-L, §4.6.3) use the same kernels with D matrices rotated to
//!   the element frame A: D_global = Tᵀ D_local T, T the Voigt map of ε ↦ Aᵀ ε A. This is
//!   algebraically the thesis's "rotate strains, apply the law, rotate stresses back".
//!
//! The kernel is the project's own science, written here by hand.

use super::pair_tensor::{covered, PairCache, PairTensor};
pub use super::point_blocks::{PointBlocks, PointState};
use super::tangent_batch::{PlainTangent, TANGENT_SCRATCH};
use crate::hyperelastic::MooneyRivlinPart;
use nalgebra::{SMatrix, SVector};

/// Most enhanced-strain parameters any formulation uses (EAS-2 has four).
pub const MAX_ALPHA: usize = 4;

/// Gradients of the N shape functions at a quadrature point and its weight.
#[derive(Debug, Clone)]
pub struct Point<const D: usize, const N: usize> {
    /// g_k = J₀⁻ᵀ ∇ₓ s_k (1/m).
    pub g: [SVector<f64, D>; N],
    /// Gauss weight × |J₀| × width (m³).
    pub w: f64,
}

/// A point of the strain split: full gradients plus the centre-line gradients.
#[derive(Debug, Clone)]
pub struct SplitPoint<const D: usize, const N: usize> {
    pub full: Point<D, N>,
    /// g^c_k = J₀⁻ᵀ(x, y) ∇ₓ s_k(x, 0).
    pub gc: [SVector<f64, D>; N],
    /// F₀^c = Σ e₀_k g^c_kᵀ of the reference configuration.
    pub f0c: SMatrix<f64, D, D>,
}

/// A point of an enhanced-assumed-strain rule: gradients plus the columns of M_s.
#[derive(Debug, Clone)]
pub struct EasPoint<const D: usize, const N: usize, const V: usize> {
    pub p: Point<D, N>,
    pub m: [SVector<f64, V>; MAX_ALPHA],
}

/// A constitutive law evaluated pointwise: σ(ε) and ∂σ/∂ε.
#[derive(Debug, Clone, PartialEq)]
pub enum Constitutive<const V: usize> {
    /// σ = D ε with one D for every point of the term.
    Linear(SMatrix<f64, V, V>),
    /// Mooney–Rivlin part (spatial elements only, V = 6).
    MooneyRivlin(MooneyRivlinPart),
    /// Isotropic Saint Venant–Kirchhoff law S = λ tr(ε) I + 2μ ε (spatial, no shear
    /// correction), its stress and tangent in closed form.
    Isotropic { lambda: f64, mu: f64 },
}

impl<const V: usize> Constitutive<V> {
    /// Energy density U(ε) (J/m³).
    fn energy(&self, eps: &SVector<f64, V>) -> f64 {
        match self {
            Constitutive::Linear(d) => 0.5 * eps.dot(&(d * eps)),
            Constitutive::MooneyRivlin(part) => {
                part.energy(&SVector::<f64, 6>::from_column_slice(eps.as_slice()))
            }
            Constitutive::Isotropic { .. } => {
                let (s, _) = self.stress_tangent(eps);
                0.5 * eps.dot(&s)
            }
        }
    }

    /// D of a linear law (None for Mooney–Rivlin, whose D depends on ε).
    pub(super) fn linear_matrix(&self) -> Option<SMatrix<f64, V, V>> {
        match self {
            Constitutive::Linear(d) => Some(*d),
            Constitutive::Isotropic { .. } => Some(self.stress_tangent(&SVector::zeros()).1),
            Constitutive::MooneyRivlin(_) => None,
        }
    }

    /// σ(ε) alone (the force pass): no tangent formed or copied.
    #[inline]
    pub(super) fn stress(&self, eps: &SVector<f64, V>) -> SVector<f64, V> {
        match self {
            Constitutive::Linear(d) => d * eps,
            Constitutive::Isotropic { lambda, mu } => isotropic_stress(*lambda, *mu, eps),
            Constitutive::MooneyRivlin(_) => self.stress_tangent(eps).0,
        }
    }

    #[inline]
    pub(super) fn stress_tangent(
        &self,
        eps: &SVector<f64, V>,
    ) -> (SVector<f64, V>, SMatrix<f64, V, V>) {
        match self {
            Constitutive::Linear(d) => (d * eps, *d),
            Constitutive::Isotropic { lambda, mu } => {
                let s = isotropic_stress(*lambda, *mu, eps);
                let mut d = SMatrix::<f64, V, V>::zeros();
                for i in 0..3 {
                    for j in 0..3 {
                        d[(i, j)] = *lambda;
                    }
                    d[(i, i)] += 2.0 * mu;
                    d[(i + 3, i + 3)] = *mu;
                }
                (s, d)
            }
            Constitutive::MooneyRivlin(part) => {
                assert_eq!(V, 6, "Mooney–Rivlin needs a spatial strain");
                let e6 = SVector::<f64, 6>::from_column_slice(eps.as_slice());
                let (s, c) = part.stress_tangent(&e6);
                (
                    SVector::<f64, V>::from_column_slice(s.as_slice()),
                    SMatrix::<f64, V, V>::from_column_slice(c.as_slice()),
                )
            }
        }
    }
}

/// S = λ tr(ε) I + 2μ ε in Voigt form with engineering shear (spatial, V = 6).
#[inline]
fn isotropic_stress<const V: usize>(
    lambda: f64,
    mu: f64,
    eps: &SVector<f64, V>,
) -> SVector<f64, V> {
    assert_eq!(V, 6, "the isotropic closed form is spatial");
    let tr = eps[0] + eps[1] + eps[2];
    let mut s = SVector::<f64, V>::zeros();
    for i in 0..3 {
        s[i] = lambda * tr + 2.0 * mu * eps[i];
        s[i + 3] = mu * eps[i + 3];
    }
    s
}

/// One additive part of an element's elastic force, with its own points and law.
#[derive(Debug, Clone)]
pub enum Term<const D: usize, const N: usize, const V: usize> {
    /// Q = ∫ Bᵀ σ(ε) dV₀ (GCM, each half of ECM, layers, Mooney–Rivlin parts).
    Plain {
        points: PointBlocks<D, N>,
        law: Constitutive<V>,
    },
    /// Strain split σ = E^c ε^c + E^k ε^k; `ec`, `ek` shared (len 1) or per point.
    Split {
        points: Vec<SplitPoint<D, N>>,
        ec: Vec<SMatrix<f64, V, V>>,
        ek: Vec<SMatrix<f64, V, V>>,
    },
    /// Enhanced assumed strain with exact condensation.
    Eas {
        points: Vec<EasPoint<D, N, V>>,
        d: SMatrix<f64, V, V>,
        n_alpha: usize,
        /// G⁻¹ (n_alpha × n_alpha in the leading block).
        g_inv: [[f64; MAX_ALPHA]; MAX_ALPHA],
    },
}

/// The constitutive treatment of one element: a sum of terms.
#[derive(Debug, Clone)]
pub struct Law<const D: usize, const N: usize, const V: usize> {
    pub terms: Vec<Term<D, N, V>>,
    /// Vectors per node (the first of each is a position), for the pair tensor.
    vectors_per_node: usize,
    /// The pair tensor of the linear plain terms, formed on the first tangent
    /// ([`super::pair_tensor`]).
    pairs: PairCache,
}

const PAIRS_2D: [(usize, usize); 3] = [(0, 0), (1, 1), (0, 1)];
const PAIRS_3D: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];

/// Voigt index pairs for a Voigt size V (3 planar, 6 spatial).
pub fn voigt_pairs<const V: usize>() -> &'static [(usize, usize)] {
    match V {
        3 => &PAIRS_2D,
        6 => &PAIRS_3D,
        _ => unreachable!("Voigt size must be 3 or 6"),
    }
}

/// F = Σ e_k g_kᵀ.
#[inline]
pub fn deformation<const D: usize, const N: usize>(
    e: &[f64],
    g: &[SVector<f64, D>; N],
) -> SMatrix<f64, D, D> {
    let mut f = SMatrix::<f64, D, D>::zeros();
    for k in 0..N {
        for a in 0..D {
            let eka = e[k * D + a];
            for i in 0..D {
                f[(a, i)] += eka * g[k][i];
            }
        }
    }
    f
}

/// Voigt Green–Lagrange strain of F = F₀ + H, ½(FᵀF − F₀ᵀF₀) = ½(F₀ᵀH + HᵀF₀ + HᵀH),
/// with engineering shear. Written in H = Σ u_k g_kᵀ (u = e − e₀) so that small strains
/// carry no cancellation error; `f0 = None` means F₀ = I.
#[inline]
pub fn green<const D: usize, const V: usize>(
    h: &SMatrix<f64, D, D>,
    f0: Option<&SMatrix<f64, D, D>>,
) -> SVector<f64, V> {
    let f0h = match f0 {
        Some(f0) => f0.transpose() * h,
        None => *h,
    };
    let c = f0h + f0h.transpose() + h.transpose() * h;
    let mut eps = SVector::<f64, V>::zeros();
    for (v, &(i, j)) in voigt_pairs::<V>().iter().enumerate() {
        eps[v] = if i == j { 0.5 * c[(i, i)] } else { c[(i, j)] };
    }
    eps
}

/// ∂ε_v/∂e_{k,a}: for each shape function k and component a, a Voigt vector.
#[inline]
pub fn strain_derivative<const D: usize, const N: usize, const V: usize>(
    f: &SMatrix<f64, D, D>,
    g: &[SVector<f64, D>; N],
) -> [[SVector<f64, V>; D]; N] {
    let mut b = [[SVector::<f64, V>::zeros(); D]; N];
    let pairs = voigt_pairs::<V>();
    for k in 0..N {
        for a in 0..D {
            for (v, &(i, j)) in pairs.iter().enumerate() {
                b[k][a][v] = if i == j {
                    f[(a, i)] * g[k][i]
                } else {
                    f[(a, i)] * g[k][j] + f[(a, j)] * g[k][i]
                };
            }
        }
    }
    b
}

/// Symmetric stress tensor from a Voigt stress vector.
#[inline]
pub fn stress_tensor<const D: usize, const V: usize>(s: &SVector<f64, V>) -> SMatrix<f64, D, D> {
    let mut t = SMatrix::<f64, D, D>::zeros();
    for (v, &(i, j)) in voigt_pairs::<V>().iter().enumerate() {
        t[(i, j)] = s[v];
        t[(j, i)] = s[v];
    }
    t
}

/// Q_k += w F S g_k: the virtual work of S on δε = sym(Fᵀ δF), δF = δe_k g_kᵀ, written
/// with the first Piola–Kirchhoff stress P = F S so no strain–displacement matrix is needed.
#[inline]
pub(super) fn add_force<const D: usize, const N: usize, const V: usize>(
    q: &mut [f64],
    f: &SMatrix<f64, D, D>,
    g: &[SVector<f64, D>; N],
    sigma: &SVector<f64, V>,
    w: f64,
) {
    let p = w * (f * stress_tensor::<D, V>(sigma));
    for k in 0..N {
        let pk = p * g[k];
        for a in 0..D {
            q[k * D + a] += pk[a];
        }
    }
}

/// K += w · B_leftᵀ (DB_right), with DB_right already multiplied.
#[inline]
fn add_material<const D: usize, const N: usize, const V: usize>(
    kmat: &mut [f64],
    b_left: &[[SVector<f64, V>; D]; N],
    db_right: &[[SVector<f64, V>; D]; N],
    w: f64,
) {
    let n = D * N;
    for k in 0..N {
        for a in 0..D {
            let row = (k * D + a) * n;
            let bl = w * b_left[k][a];
            for l in 0..N {
                for c in 0..D {
                    kmat[row + l * D + c] += bl.dot(&db_right[l][c]);
                }
            }
        }
    }
}

#[inline]
fn multiply<const D: usize, const N: usize, const V: usize>(
    d: &SMatrix<f64, V, V>,
    b: &[[SVector<f64, V>; D]; N],
) -> [[SVector<f64, V>; D]; N] {
    let mut out = [[SVector::<f64, V>::zeros(); D]; N];
    for k in 0..N {
        for a in 0..D {
            out[k][a] = d * b[k][a];
        }
    }
    out
}

/// Geometric stiffness K[(k,a),(l,a)] += w · g_kᵀ S g_l.
#[inline]
fn add_geometric<const D: usize, const N: usize>(
    kmat: &mut [f64],
    g: &[SVector<f64, D>; N],
    stress: &SMatrix<f64, D, D>,
    w: f64,
) {
    let n = D * N;
    for k in 0..N {
        let sg = stress * g[k];
        for l in 0..N {
            let v = w * sg.dot(&g[l]);
            for a in 0..D {
                kmat[(k * D + a) * n + l * D + a] += v;
            }
        }
    }
}

/// The material and geometric tangent parts of σ(ε) at one point of the force pass,
/// gathered into `tangent`.
#[inline]
fn plain_point_tangent<const D: usize, const N: usize, const V: usize>(
    s: &PointState<D, N, V>,
    law: &Constitutive<V>,
    linear: Option<&SMatrix<f64, V, V>>,
    tangent: &mut PlainTangent<'_, D, N, V>,
) {
    // D of a linear law is formed once per term (`linear`), else at the point's strain.
    let d = linear
        .copied()
        .unwrap_or_else(|| law.stress_tangent(&s.strain).1);
    let p = &s.point;
    tangent.push(&s.f, &p.g, &d, &stress_tensor::<D, V>(&s.sigma), p.w);
}

impl<const D: usize, const N: usize, const V: usize> Law<D, N, V> {
    /// A law of `terms` for an element with `vectors_per_node` nodal vectors per node.
    pub fn new(terms: Vec<Term<D, N, V>>, vectors_per_node: usize) -> Self {
        Law {
            terms,
            vectors_per_node,
            pairs: PairCache::default(),
        }
    }

    /// The same law with the pointwise tangent only (tests compare the two).
    #[cfg(test)]
    pub(super) fn pointwise(&self) -> Self {
        Law {
            pairs: PairCache::pointwise(),
            ..self.clone()
        }
    }

    /// A run begins ([`super::pair_tensor::PairCache::restart`]).
    pub(super) fn restart_tangent_count(&self) {
        self.pairs.restart();
    }

    /// The pair tensor of the linear plain terms for this tangent, when it is the cheaper
    /// one and the run has taken enough tangents.
    pub(super) fn pair_tensor(&self) -> Option<&PairTensor> {
        self.pairs.get(&self.terms, self.vectors_per_node)
    }

    /// Adds the elastic force Q (length D·N) and, if asked, its tangent ∂Q/∂e
    /// (row-major, (D·N)²) at element coordinates `e` with displacement `u = e − e₀`.
    pub fn add_elastic(&self, e: &[f64], u: &[f64], q: &mut [f64], mut k: Option<&mut [f64]>) {
        // With the tangent, the plain terms' force pass hands each point's F and σ to it,
        // except for the terms the pair tensor covers.
        let plain_done = k.is_some();
        if let Some(kmat) = k.as_deref_mut() {
            let pairs = self.pair_tensor();
            let pointwise = self.terms.iter().any(|term| match term {
                Term::Plain { law, .. } => pairs.is_none() || !covered(law),
                _ => false,
            });
            TANGENT_SCRATCH.with_borrow_mut(|scratch| {
                if !pointwise {
                    // The pair tensor covers every plain term: their forces alone.
                    for term in &self.terms {
                        if let Term::Plain { points, law } = term {
                            points.add_force(law, u, None, true, q, None);
                        }
                    }
                    return;
                }
                let mut tangent = PlainTangent::<D, N, V>::new(scratch, true);
                for term in &self.terms {
                    if let Term::Plain { points, law } = term {
                        if pairs.is_some() && covered(law) {
                            points.add_force(law, u, None, true, q, None);
                            continue;
                        }
                        let linear = law.linear_matrix();
                        let mut visit = |s: &PointState<D, N, V>| {
                            tangent.make_room();
                            plain_point_tangent(s, law, linear.as_ref(), &mut tangent);
                        };
                        points.add_force(law, u, None, true, q, Some(&mut visit));
                    }
                }
                tangent.finish(kmat);
            });
            if let Some(pairs) = pairs {
                pairs.add_tangent::<D, N>(e, u, None, true, 1.0, 1.0, kmat);
            }
        }
        for term in &self.terms {
            match term {
                Term::Plain { points, law } => {
                    if !plain_done {
                        points.add_force(law, u, None, true, q, None);
                    }
                }
                Term::Split { points, ec, ek } => {
                    for (i, sp) in points.iter().enumerate() {
                        let (ec, ek) = (&ec[i.min(ec.len() - 1)], &ek[i.min(ek.len() - 1)]);
                        split_point(sp, ec, ek, e, u, q, &mut k);
                    }
                }
                Term::Eas {
                    points,
                    d,
                    n_alpha,
                    g_inv,
                } => {
                    eas(points, d, *n_alpha, g_inv, e, u, q, k.as_deref_mut());
                }
            }
        }
    }

    /// Strain energy ∫U dV₀ (J) when every term derives from an energy (plain terms); `None`
    /// for the strain split and enhanced strains, whose forces are not energy gradients.
    pub fn strain_energy(&self, u: &[f64]) -> Option<f64> {
        let mut total = 0.0;
        for term in &self.terms {
            let Term::Plain { points, law } = term else {
                return None;
            };
            total += points.strain_energy(u, |eps| law.energy(eps));
        }
        Some(total)
    }

    /// det F at every point of the plain and split terms (volume ratio J).
    pub fn volume_ratios(&self, e: &[f64]) -> Vec<f64> {
        let mut out = Vec::new();
        for term in &self.terms {
            match term {
                Term::Plain { points, .. } => {
                    out.extend(points.iter().map(|p| det_inverse(&deformation(e, &p.g)).0))
                }
                Term::Split { points, .. } => out.extend(
                    points
                        .iter()
                        .map(|p| det_inverse(&deformation(e, &p.full.g)).0),
                ),
                Term::Eas { points, .. } => out.extend(
                    points
                        .iter()
                        .map(|p| det_inverse(&deformation(e, &p.p.g)).0),
                ),
            }
        }
        out
    }
}

#[inline]
fn split_point<const D: usize, const N: usize, const V: usize>(
    sp: &SplitPoint<D, N>,
    ec: &SMatrix<f64, V, V>,
    ek: &SMatrix<f64, V, V>,
    e: &[f64],
    u: &[f64],
    q: &mut [f64],
    k: &mut Option<&mut [f64]>,
) {
    let dc = ec - ek;
    let p = &sp.full;
    let f = deformation(e, &p.g);
    let fc = deformation(e, &sp.gc);
    let eps: SVector<f64, V> = green(&deformation(u, &p.g), None);
    let eps_c: SVector<f64, V> = green(&deformation(u, &sp.gc), Some(&sp.f0c));
    let sigma = ek * eps + dc * eps_c;
    add_force(q, &f, &p.g, &sigma, p.w);
    if let Some(kmat) = k.as_deref_mut() {
        let b = strain_derivative::<D, N, V>(&f, &p.g);
        let bc = strain_derivative::<D, N, V>(&fc, &sp.gc);
        let mut db = multiply(ek, &b);
        let dbc = multiply(&dc, &bc);
        for kk in 0..N {
            for a in 0..D {
                db[kk][a] += dbc[kk][a];
            }
        }
        add_material(kmat, &b, &db, p.w);
        add_geometric(kmat, &p.g, &stress_tensor::<D, V>(&sigma), p.w);
    }
}

fn eas<const D: usize, const N: usize, const V: usize>(
    points: &[EasPoint<D, N, V>],
    d: &SMatrix<f64, V, V>,
    n_alpha: usize,
    g_inv: &[[f64; MAX_ALPHA]; MAX_ALPHA],
    e: &[f64],
    u: &[f64],
    q: &mut [f64],
    k: Option<&mut [f64]>,
) {
    // Pass 1: h = ∫ M_sᵀ D ε^com, α = −G⁻¹ h.
    let mut h = [0.0; MAX_ALPHA];
    for ep in points {
        let eps: SVector<f64, V> = green(&deformation(u, &ep.p.g), None);
        let de = d * eps;
        for (i, hi) in h.iter_mut().enumerate().take(n_alpha) {
            *hi += ep.p.w * ep.m[i].dot(&de);
        }
    }
    let mut alpha = [0.0; MAX_ALPHA];
    for i in 0..n_alpha {
        alpha[i] = -(0..n_alpha).map(|j| g_inv[i][j] * h[j]).sum::<f64>();
    }
    // Pass 2: σ = D(ε + M α), force, tangent and the coupling P = ∫ Bᵀ D M_s.
    let ndof = D * N;
    assert!(ndof <= 24, "EAS is implemented for planar beams");
    let mut pmat = [[0.0; MAX_ALPHA]; 24];
    let want_k = k.is_some();
    let mut k = k;
    for ep in points {
        let p = &ep.p;
        let f = deformation(e, &p.g);
        let mut eps: SVector<f64, V> = green(&deformation(u, &p.g), None);
        for i in 0..n_alpha {
            eps += alpha[i] * ep.m[i];
        }
        let sigma = d * eps;
        add_force(q, &f, &p.g, &sigma, p.w);
        if let Some(kmat) = k.as_deref_mut() {
            let b = strain_derivative::<D, N, V>(&f, &p.g);
            add_material(kmat, &b, &multiply(d, &b), p.w);
            add_geometric(kmat, &p.g, &stress_tensor::<D, V>(&sigma), p.w);
            for i in 0..n_alpha {
                let dm = d * ep.m[i];
                for kk in 0..N {
                    for a in 0..D {
                        pmat[kk * D + a][i] += p.w * b[kk][a].dot(&dm);
                    }
                }
            }
        }
    }
    if want_k {
        let kmat = k.expect("tangent requested");
        for r in 0..ndof {
            let mut pg = [0.0; MAX_ALPHA];
            for j in 0..n_alpha {
                pg[j] = (0..n_alpha).map(|i| pmat[r][i] * g_inv[i][j]).sum();
            }
            for c in 0..ndof {
                let v: f64 = (0..n_alpha).map(|j| pg[j] * pmat[c][j]).sum();
                kmat[r * ndof + c] -= v;
            }
        }
    }
}

/// Determinant and inverse of a 2×2 or 3×3 matrix (cofactor formulas); `None` if singular.
pub fn det_inverse<const D: usize>(m: &SMatrix<f64, D, D>) -> (f64, Option<SMatrix<f64, D, D>>) {
    let mut inv = SMatrix::<f64, D, D>::zeros();
    let det = match D {
        2 => {
            let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
            inv[(0, 0)] = m[(1, 1)];
            inv[(0, 1)] = -m[(0, 1)];
            inv[(1, 0)] = -m[(1, 0)];
            inv[(1, 1)] = m[(0, 0)];
            det
        }
        3 => {
            for i in 0..3 {
                for j in 0..3 {
                    let (r0, r1) = ((j + 1) % 3, (j + 2) % 3);
                    let (c0, c1) = ((i + 1) % 3, (i + 2) % 3);
                    inv[(i, j)] = m[(r0, c0)] * m[(r1, c1)] - m[(r0, c1)] * m[(r1, c0)];
                }
            }
            (0..3).map(|k| m[(0, k)] * inv[(k, 0)]).sum()
        }
        _ => unreachable!("only 2-D and 3-D elements"),
    };
    if det == 0.0 || !det.is_finite() {
        return (det, None);
    }
    (det, Some(inv / det))
}
