//! Follower pressure on plate surfaces (thesis §2.2.1, Nanson's formula).
//!
//! A pressure p acts along the current unit normal n of a surface of the element. The
//! thesis writes its virtual work with Nanson's formula on the reference area,
//! Q_p = ∫_{S₀} Sᵀ (J p n / √(nᵀ J Jᵀ n)) dS₀. Using the element's own coordinates (x, y) as
//! surface parameters (α₁ = x, α₂ = y, as the thesis does), the current area element is
//! n ds = r_x × r_y dx dy exactly, so the same integral is
//!
//!   Q_p = p ∫∫ Sᵀ(x, y, z_s) (r_x × r_y) dx dy,
//!
//! with r_x, r_y the derivatives of r = S e at the loaded surface z = z_s. The load depends
//! on e, so it brings a (non-symmetric) load stiffness
//!
//!   ∂Q_p/∂e = p ∫∫ Sᵀ ( −[r_y]× S_x + [r_x]× S_y ) dx dy.
//!
//! Positive p pushes along +r_x × r_y (the meshers' outward r_z), i.e. the pressurized
//! cavity is on the −z side. This module is the project's own; a unit test checks Q_p against
//! the thesis' Nanson form and the stiffness against finite differences.
//!
//! With r_x = Σ_m g_x,m e_m and r_y = Σ_n g_y,n e_n the area vector is bilinear in the nodal
//! vectors, r_x × r_y = Σ_(m<n) (g_x,m g_y,n − g_x,n g_y,m)(e_m × e_n), so the whole rule
//! folds into the pair form A_k,mn = Σ_points w s_k (g_x,m g_y,n − g_x,n g_y,m) (16 × 120
//! values per element, formed once):
//!
//!   Q_k = p Σ_(m<n) A_k,mn (e_m × e_n),   ∂Q_k/∂e_j = −[u_kj]×,  u_kj = p Σ_n Ã_kjn e_n
//!
//! (Ã the antisymmetric extension, Ã_knm = −Ã_kmn). Its cost does not grow with the points:
//! a rule with more than [`PAIR_FORM_POINTS`] points takes it (the thesis' 10 × 10 costs 100
//! points' sums pointwise against 120 pairs). Position vectors enter relative to the element's
//! first one (the gradients of the position functions sum to zero, so r_x, r_y and A e do not
//! change), which keeps the pair products free of the distance from the origin.

use crate::elements::{madd, plate_3443, relative_vectors, Element, ElementKind};
use crate::quadrature::gauss_legendre;
use crate::time_function::TimeFunction;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which surface of the plate the pressure acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum PressureSurface {
    /// z = −t/2.
    Bottom,
    /// z = 0.
    #[default]
    Mid,
    /// z = +t/2.
    Top,
}

impl PressureSurface {
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "bottom" | "inner" => Some(PressureSurface::Bottom),
            "mid" => Some(PressureSurface::Mid),
            "top" | "outer" => Some(PressureSurface::Top),
            _ => None,
        }
    }

    /// z of the surface for a plate of thickness t (m).
    pub fn z(self, thickness: f64) -> f64 {
        match self {
            PressureSurface::Bottom => -0.5 * thickness,
            PressureSurface::Mid => 0.0,
            PressureSurface::Top => 0.5 * thickness,
        }
    }
}

/// A pressure on a set of plate elements: p(t) = f(t)·pressure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PressureLoad {
    pub name: String,
    /// Model element indices (plates).
    pub elements: Vec<usize>,
    /// Pressure at f = 1 (Pa).
    pub pressure: f64,
    pub surface: PressureSurface,
    /// Gauss points per in-plane direction (the thesis uses 10 × 10).
    pub points: usize,
    pub function: TimeFunction,
}

/// A plate's pressure quadrature on the surface at z: per Gauss point its weight and the
/// shape functions with their in-plane derivatives, formed once per element and load, or
/// the rule folded into its pair form (module doc).
#[derive(Debug, Clone)]
pub struct PressureRule {
    points: Vec<RulePoint>,
    pairs: Option<PairForm>,
}

/// Rules with more points than this take the pair form: 120 pairs of cross products and
/// three 16-wide sums each, against ~150 multiply–adds per point.
pub const PAIR_FORM_POINTS: usize = 48;

/// The nodal vectors of a plate-3443 element: 4 nodes × [r, r_x, r_y, r_z].
const VECTORS: usize = 16;
const PAIRS: usize = VECTORS * (VECTORS - 1) / 2;

/// A_k,mn for the pairs m < n in order (0,1), (0,2) … (14,15), each as its 16 values over k.
#[derive(Debug, Clone)]
struct PairForm {
    a: Vec<[f64; VECTORS]>,
    /// The position vectors (whose gradients sum to zero), the first one the origin.
    positions: Vec<usize>,
}

fn vector_pairs() -> impl Iterator<Item = (usize, usize)> {
    (0..VECTORS).flat_map(|m| (m + 1..VECTORS).map(move |n| (m, n)))
}

impl PairForm {
    fn new(points: &[RulePoint]) -> Self {
        let mut a = vec![[0.0; VECTORS]; PAIRS];
        for p in points {
            for (column, (m, n)) in a.iter_mut().zip(vector_pairs()) {
                let c = p.w * (p.gx[m] * p.gy[n] - p.gx[n] * p.gy[m]);
                for (x, s) in column.iter_mut().zip(&p.s) {
                    *x += c * s;
                }
            }
        }
        let candidates: Vec<usize> = (0..VECTORS).step_by(4).collect();
        let unity = points.iter().all(|p| {
            [&p.gx, &p.gy].iter().all(|g| {
                let sum: f64 = candidates.iter().map(|&k| g[k]).sum();
                let size: f64 = candidates.iter().map(|&k| g[k].abs()).sum();
                sum.abs() <= 1e-10 * size.max(f64::MIN_POSITIVE)
            })
        });
        PairForm {
            a,
            positions: if unity { candidates } else { Vec::new() },
        }
    }

    /// The nodal vectors with the positions relative to the first.
    fn relative(&self, e: &[f64]) -> [[f64; 3]; VECTORS] {
        relative_vectors::<3, VECTORS>(e, &self.positions)
    }

    /// force[a][k] += p Σ_(m<n) A_k,mn (e_m × e_n)_a, and with `t`, t[a][k][j] = −p Σ_n Ã_kjn e_n,a
    /// (the t_kj of the pointwise form).
    fn add(
        &self,
        e: &[f64],
        pressure: f64,
        force: &mut [[f64; VECTORS]; 3],
        t: Option<&mut Tensor>,
    ) {
        let eh = self.relative(e);
        let mut acc = [[0.0; VECTORS]; 3];
        for (column, (m, n)) in self.a.iter().zip(vector_pairs()) {
            let (x, y) = (&eh[m], &eh[n]);
            let cross = [
                x[1] * y[2] - x[2] * y[1],
                x[2] * y[0] - x[0] * y[2],
                x[0] * y[1] - x[1] * y[0],
            ];
            for (row, c) in acc.iter_mut().zip(cross) {
                for (o, &v) in row.iter_mut().zip(column) {
                    *o = madd(c, v, *o);
                }
            }
        }
        for (f, row) in force.iter_mut().zip(&acc) {
            for (x, v) in f.iter_mut().zip(row) {
                *x += pressure * v;
            }
        }
        let Some(t) = t else { return };
        // u_km = p Σ_n Ã_kmn e_n: pair (m, n) adds A e_n to u_km and −A e_m to u_kn.
        let mut u = [[[0.0; VECTORS]; VECTORS]; 3];
        for (column, (m, n)) in self.a.iter().zip(vector_pairs()) {
            for (a, ua) in u.iter_mut().enumerate() {
                let (to_m, to_n) = (eh[n][a], -eh[m][a]);
                for (o, &v) in ua[m].iter_mut().zip(column) {
                    *o = madd(to_m, v, *o);
                }
                for (o, &v) in ua[n].iter_mut().zip(column) {
                    *o = madd(to_n, v, *o);
                }
            }
        }
        // u is stored [a][m][k]; t is [a][k][m].
        for (ta, ua) in t.iter_mut().zip(&u) {
            for (kk, tk) in ta.iter_mut().enumerate() {
                for (m, x) in tk.iter_mut().enumerate() {
                    *x = -pressure * ua[m][kk];
                }
            }
        }
    }
}

/// t[j][k][m]: component j of the (k, m) block's axial vector.
type Tensor = [[[f64; VECTORS]; VECTORS]; 3];

/// Shape functions and derivatives stored per function (16 contiguous values each), so the
/// per-point sums over the element's 16 nodal vectors vectorize.
#[derive(Debug, Clone)]
struct RulePoint {
    w: f64,
    s: [f64; 16],
    gx: [f64; 16],
    gy: [f64; 16],
}

/// The `points` × `points` Gauss rule of a plate element on its surface at `z`: its points,
/// or above [`PAIR_FORM_POINTS`] its pair form alone.
pub fn pressure_rule(element: &Element, z: f64, points: usize) -> PressureRule {
    let rule = pointwise_rule(element, z, points);
    if rule.points.len() > PAIR_FORM_POINTS {
        PressureRule {
            pairs: Some(PairForm::new(&rule.points)),
            points: Vec::new(),
        }
    } else {
        rule
    }
}

/// The rule's points, without the pair form.
fn pointwise_rule(element: &Element, z: f64, points: usize) -> PressureRule {
    debug_assert_eq!(element.kind(), ElementKind::Plate3443);
    let (l, w) = element.extents();
    let xs = gauss_legendre(points, 0.0, l);
    let ys = gauss_legendre(points, 0.0, w);
    let mut rule = Vec::with_capacity(points * points);
    for &(x, wx) in &xs {
        for &(y, wy) in &ys {
            let (s, g) = plate_3443::shape(l, w, x, y, z);
            rule.push(RulePoint {
                w: wx * wy,
                s,
                gx: std::array::from_fn(|k| g[k][0]),
                gy: std::array::from_fn(|k| g[k][1]),
            });
        }
    }
    PressureRule {
        points: rule,
        pairs: None,
    }
}

/// Adds the generalized pressure force of `pressure` (Pa) on the surface at `z` of a plate
/// element at coordinates `e` to `q`, and its derivative ∂Q_p/∂e to `k` (row-major n × n).
pub fn add_plate_pressure(
    element: &Element,
    e: &[f64],
    pressure: f64,
    z: f64,
    points: usize,
    q: &mut [f64],
    k: Option<&mut [f64]>,
) {
    add_rule_pressure(&pressure_rule(element, z, points), e, pressure, q, k);
}

fn dot16(a: &[f64; 16], b: &[f64; 16]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// q_(3k + a) += force[a][k].
#[inline]
fn add_nodal_force(force: &[[f64; 16]; 3], q: &mut [f64]) {
    for (kk, qk) in q.chunks_exact_mut(3).enumerate() {
        for (a, x) in qk.iter_mut().enumerate() {
            *x += force[a][kk];
        }
    }
}

/// [`add_plate_pressure`] on a rule formed beforehand.
///
/// The load stiffness is summed over the points before it is spread into 3 × 3 blocks:
/// ∂(r_x × r_y)/∂e_m = [b_m]× with b_m = g_m,y r_x − g_m,x r_y, so the (k, m) block of
/// ∂Q_p/∂e is the skew matrix [t_km]× of t_km = Σ_points p w s_k b_m.
pub fn add_rule_pressure(
    rule: &PressureRule,
    e: &[f64],
    pressure: f64,
    q: &mut [f64],
    k: Option<&mut [f64]>,
) {
    let n = e.len();
    debug_assert_eq!(n, 48);
    let mut force = [[0.0; 16]; 3];
    if let Some(pairs) = &rule.pairs {
        let Some(k) = k else {
            pairs.add(e, pressure, &mut force, None);
            add_nodal_force(&force, q);
            return;
        };
        let mut t = [[[0.0; 16]; 16]; 3];
        pairs.add(e, pressure, &mut force, Some(&mut t));
        add_nodal_force(&force, q);
        add_skew_blocks(&t, k);
        return;
    }
    // Nodal coordinates by component: nodal[a][k] = e[3k + a].
    let nodal: [[f64; 16]; 3] = std::array::from_fn(|a| std::array::from_fn(|k| e[3 * k + a]));
    let Some(k) = k else {
        // The force alone: no stiffness tensor formed (or zeroed).
        for p in &rule.points {
            let rx = Vector3::from_fn(|a, _| dot16(&p.gx, &nodal[a]));
            let ry = Vector3::from_fn(|a, _| dot16(&p.gy, &nodal[a]));
            let area = rx.cross(&ry) * (pressure * p.w);
            for (fa, aa) in force.iter_mut().zip(area.iter()) {
                for (f, s) in fa.iter_mut().zip(&p.s) {
                    *f += s * aa;
                }
            }
        }
        add_nodal_force(&force, q);
        return;
    };
    // t[j][k][m]: component j of t_km.
    let mut t: Tensor = [[[0.0; 16]; 16]; 3];
    for p in &rule.points {
        let rx = Vector3::from_fn(|a, _| dot16(&p.gx, &nodal[a]));
        let ry = Vector3::from_fn(|a, _| dot16(&p.gy, &nodal[a]));
        let pw = pressure * p.w;
        let area = rx.cross(&ry) * pw;
        for (fa, aa) in force.iter_mut().zip(area.iter()) {
            for (f, s) in fa.iter_mut().zip(&p.s) {
                *f += s * aa;
            }
        }
        let b: [[f64; 16]; 3] =
            std::array::from_fn(|j| std::array::from_fn(|m| p.gy[m] * rx[j] - p.gx[m] * ry[j]));
        for (tj, bj) in t.iter_mut().zip(&b) {
            for (tjk, sk) in tj.iter_mut().zip(&p.s) {
                if *sk == 0.0 {
                    continue;
                }
                let a = sk * pw;
                for (x, bm) in tjk.iter_mut().zip(bj) {
                    *x += a * bm;
                }
            }
        }
    }
    add_nodal_force(&force, q);
    add_skew_blocks(&t, k);
}

/// Block (k, m) of the 48 × 48 row-major `k` += [t_km]×.
fn add_skew_blocks(t: &Tensor, k: &mut [f64]) {
    let n = 48;
    for kk in 0..16 {
        for m in 0..16 {
            let (t1, t2, t3) = (t[0][kk][m], t[1][kk][m], t[2][kk][m]);
            let r = 3 * kk * n + 3 * m;
            k[r + 1] -= t3;
            k[r + 2] += t2;
            k[r + n] += t3;
            k[r + n + 2] -= t1;
            k[r + 2 * n] -= t2;
            k[r + 2 * n + 1] += t1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::{Formulation, PlateMaterial, PlateQuadrature, PlateSpec};
    use crate::material::LinearElastic;
    use nalgebra::Matrix3;

    fn curved_plate() -> (Element, Vec<f64>, f64) {
        let t = 0.02;
        let spec = PlateSpec {
            formulation: Formulation::Gcm,
            material: PlateMaterial::Isotropic(LinearElastic {
                youngs_modulus: 1e7,
                poisson_ratio: 0.3,
                density: 1000.0,
            }),
            length: 0.5,
            width: 0.3,
            thickness: t,
            shear_correction: 1.0,
            quadrature: PlateQuadrature::default(),
            rule: None,
        };
        // A cylindrical panel (radius 1, axis y): nodes at θ = 0, 0.5 and y = 0, 0.3.
        let mut e0 = Vec::new();
        for (th, y) in [(0.0f64, 0.0), (0.5, 0.0), (0.5, 0.3), (0.0, 0.3)] {
            let r = [th.sin(), y, th.cos()];
            let rx = [th.cos(), 0.0, -th.sin()];
            let ry = [0.0, 1.0, 0.0];
            let rz = [th.sin(), 0.0, th.cos()];
            for v in [r, rx, ry, rz] {
                e0.extend_from_slice(&v);
            }
        }
        let el = Element::plate(&spec, &e0).unwrap();
        // A deformed state: stretch and shear the reference.
        let e: Vec<f64> = e0
            .iter()
            .enumerate()
            .map(|(i, v)| v * (1.0 + 0.05 * ((i % 7) as f64 - 3.0) / 3.0) + 0.01 * (i as f64).sin())
            .collect();
        (el, e, t)
    }

    #[test]
    fn shape_values_without_allocation_equal_the_full_shape_functions() {
        let (el, _, t) = curved_plate();
        for x in [[0.0, 0.0, 0.0], [0.17, 0.21, 0.3 * t], [0.5, 0.3, -0.5 * t]] {
            let (s, _) = el.shape_at(x);
            let (values, count) = el.shape_values_at(x);
            assert_eq!(count, s.len());
            assert_eq!(&values[..count], s.as_slice());
        }
    }

    #[test]
    fn matches_the_nanson_form_of_the_thesis() {
        let (el, e, t) = curved_plate();
        let z = -0.5 * t;
        let mut q = vec![0.0; 48];
        add_plate_pressure(&el, &e, 2e5, z, 6, &mut q, None);
        // Thesis form: ∫ Sᵀ J p n/√(nᵀJJᵀn) dS₀ with J = J_e J₀⁻¹, n₀ the reference normal
        // and dS₀ = |X_x × X_y| dx dy.
        let e0 = el.reference().to_vec();
        let (l, w) = el.extents();
        let mut nanson = vec![0.0; 48];
        for &(x, wx) in &gauss_legendre(6, 0.0, l) {
            for &(y, wy) in &gauss_legendre(6, 0.0, w) {
                let (s, g) = el.shape_at([x, y, z]);
                let grad = |c: &[f64]| -> Matrix3<f64> {
                    let mut m: Matrix3<f64> = Matrix3::zeros();
                    for (kk, gk) in g.iter().enumerate() {
                        for a in 0..3 {
                            for b in 0..3 {
                                m[(a, b)] += c[3 * kk + a] * gk[b];
                            }
                        }
                    }
                    m
                };
                let (je, j0) = (grad(&e), grad(&e0));
                let j = je * j0.try_inverse().unwrap();
                let a0 = j0.column(0).cross(&j0.column(1));
                let n0 = a0.normalize();
                let cof = j.determinant() * j.try_inverse().unwrap().transpose() * n0;
                // n ds = J F⁻ᵀ n₀ dS₀ (Nanson): the thesis' J n/√(nᵀJJᵀn) with n current.
                let n = cof.normalize();
                let ratio = j.determinant() / (n.transpose() * j * j.transpose() * n)[0].sqrt();
                let f = 2e5 * ratio * n * a0.norm() * wx * wy;
                for (kk, sk) in s.iter().enumerate() {
                    for a in 0..3 {
                        nanson[3 * kk + a] += sk * f[a];
                    }
                }
            }
        }
        let scale = q.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (a, b) in q.iter().zip(&nanson) {
            assert!((a - b).abs() < 1e-9 * scale, "{a} vs {b}");
        }
    }

    /// The thesis' 10 × 10 rule takes the pair form; it gives the pointwise rule's force and
    /// stiffness to round-off, also 1 km from the origin.
    #[test]
    fn the_pair_form_gives_the_pointwise_rule() {
        let (el, e, t) = curved_plate();
        let z = -0.5 * t;
        let paired = pressure_rule(&el, z, 10);
        assert!(paired.pairs.is_some(), "10 x 10 points take the pair form");
        assert!(pressure_rule(&el, z, 4).pairs.is_none());
        assert!(paired.points.is_empty(), "the pair form keeps no points");
        let pointwise = pointwise_rule(&el, z, 10);
        let run = |rule: &PressureRule, e: &[f64]| {
            let (mut q, mut k) = (vec![0.0; 48], vec![0.0; 48 * 48]);
            add_rule_pressure(rule, e, 2e5, &mut q, Some(&mut k));
            let mut q_alone = vec![0.0; 48];
            add_rule_pressure(rule, e, 2e5, &mut q_alone, None);
            assert_eq!(
                q, q_alone,
                "the force does not depend on the stiffness being asked"
            );
            (q, k)
        };
        let gap = |a: &[f64], b: &[f64]| {
            let scale = b.iter().map(|v| v.abs()).fold(0.0, f64::max);
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                / scale
        };
        // Positions 1 km away (vectors 0, 4, 8, 12 are the nodes' r).
        let far: Vec<f64> = e
            .iter()
            .enumerate()
            .map(|(i, v)| if (i / 3) % 4 == 0 { v + 1000.0 } else { *v })
            .collect();
        let point = run(&pointwise, &e);
        for (what, at, tolerance) in [("here", &e, 1e-13), ("1 km away", &far, 1e-12)] {
            let pair = run(&paired, at);
            let (force, stiffness) = (gap(&pair.0, &point.0), gap(&pair.1, &point.1));
            assert!(force < tolerance, "{what}: force {force:.1e}");
            assert!(stiffness < tolerance, "{what}: stiffness {stiffness:.1e}");
        }
    }

    #[test]
    fn load_stiffness_matches_finite_differences() {
        let (el, e, t) = curved_plate();
        let mut q = vec![0.0; 48];
        let mut k = vec![0.0; 48 * 48];
        add_plate_pressure(&el, &e, 1e5, 0.5 * t, 4, &mut q, Some(&mut k));
        let h = 1e-6;
        for col in 0..48 {
            let mut ep = e.clone();
            let mut em = e.clone();
            ep[col] += h;
            em[col] -= h;
            let (mut qp, mut qm) = (vec![0.0; 48], vec![0.0; 48]);
            add_plate_pressure(&el, &ep, 1e5, 0.5 * t, 4, &mut qp, None);
            add_plate_pressure(&el, &em, 1e5, 0.5 * t, 4, &mut qm, None);
            for row in 0..48 {
                let fd = (qp[row] - qm[row]) / (2.0 * h);
                assert!((fd - k[row * 48 + col]).abs() < 1e-4 * (1.0 + fd.abs()));
            }
        }
    }
}
