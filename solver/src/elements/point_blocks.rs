//! Quadrature points of an energy term stored in blocks of four, component by component
//! with the four points side by side, and the force pass over them.
//!
//! The force of a plain term is, per point, F = I + Σ u_k g_kᵀ, ε = ½(FᵀF − I),
//! σ = σ(ε) and Q_k += w F S g_k ([`super::continuum`]). Every point does the same
//! arithmetic on its own g_k, so four points run in the four lanes of one vector register:
//! u_k is broadcast, g_k, F, ε, S and w F S are lane vectors, and each lane accumulates its
//! own share of Q_k across the blocks. The lanes are summed once per term. Nothing in the
//! pass needs a horizontal sum per point, which is what made a per-point vector layout lose
//! to the scalar one. A block's unused lanes carry g = 0 and w = 0 and add nothing.
//!
//! The structural damping σ = D(ε + α ε̇) ([`super::viscous`]) runs in the same pass with
//! Ḟ = Σ u̇_k g_kᵀ and ε̇ = ½(ḞᵀF + FᵀḞ).
//!
//! Points in their own axes ([`PointBlocks::in_axes`]: the plies of a layered shell, whose
//! law is given in the ply's material axes a, orthonormal columns) keep g̃_k = aᵀ g_k and
//! F₀ = a. Then F̃ = F a = F₀ + Σ u_k g̃_kᵀ, and the same pass gives the ply's strain
//! ε̃ = aᵀ ε a = ½(F₀ᵀH + HᵀF₀ + HᵀH) and its force Q_k += w F̃ S̃ g̃_k (δε̃ = sym(F̃ᵀ δe_k g̃_kᵀ)),
//! with the ply's own D for every point: no 6 × 6 rotated law per point (a quarter of the
//! data a layered element streams per force pass), and the tangent is the plain one written
//! with F̃, g̃ and S̃ (g̃_kᵀ S̃ g̃_l = g_kᵀ S g_l).
//!
//! The kernel is the project's own, written here by hand.

use super::continuum::{voigt_pairs, Constitutive, Point};
use nalgebra::{SMatrix, SVector};

/// Points per block (the f64 lanes of a 256-bit register).
pub const LANES: usize = 4;

type Lane = [f64; LANES];

/// a·b + c, fused where the target has FMA (one rounding, one instruction).
#[inline(always)]
pub(crate) fn madd(a: f64, b: f64, c: f64) -> f64 {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

const ZERO: Lane = [0.0; LANES];

/// Four quadrature points: g_k component i of point l at `g[k][i][l]`.
#[derive(Debug, Clone)]
struct Block<const D: usize, const N: usize> {
    g: [[Lane; D]; N],
    w: Lane,
}

/// One point's state in a force pass ([`PointBlocks::add_force`]).
#[derive(Debug)]
pub struct PointState<const D: usize, const N: usize, const V: usize> {
    /// The point's index in the term.
    pub index: usize,
    pub point: Point<D, N>,
    /// F = I + Σ u_k g_kᵀ and Ḟ = Σ u̇_k g_kᵀ (zero without rates).
    pub f: SMatrix<f64, D, D>,
    pub fdot: SMatrix<f64, D, D>,
    /// The strain σ is evaluated at (ε, ε + α ε̇ or α ε̇, Voigt).
    pub strain: SVector<f64, V>,
    pub sigma: SVector<f64, V>,
}

/// The points of a term in blocks of [`LANES`].
#[derive(Debug, Clone)]
pub struct PointBlocks<const D: usize, const N: usize> {
    blocks: Vec<Block<D, N>>,
    /// F₀ = a of each block's points (`f0[a][i][l]`) when they are in their own axes;
    /// empty when F₀ = I.
    axes: Vec<[[Lane; D]; D]>,
    len: usize,
}

impl<const D: usize, const N: usize> From<Vec<Point<D, N>>> for PointBlocks<D, N> {
    fn from(points: Vec<Point<D, N>>) -> Self {
        let blocks = points
            .chunks(LANES)
            .map(|chunk| {
                let mut b = Block {
                    g: [[ZERO; D]; N],
                    w: ZERO,
                };
                for (l, p) in chunk.iter().enumerate() {
                    b.w[l] = p.w;
                    for k in 0..N {
                        for i in 0..D {
                            b.g[k][i][l] = p.g[k][i];
                        }
                    }
                }
                b
            })
            .collect();
        Self {
            blocks,
            axes: Vec::new(),
            len: points.len(),
        }
    }
}

impl<const D: usize, const N: usize> PointBlocks<D, N> {
    /// The points with their strain in the axes `axes[i]` (orthonormal columns, one per
    /// point): stored as g̃_k = aᵀ g_k with F₀ = a (module doc). Their law is given in those
    /// axes, and [`PointBlocks::get`] returns the g̃_k.
    pub fn in_axes(points: Vec<Point<D, N>>, axes: &[SMatrix<f64, D, D>]) -> Self {
        assert_eq!(points.len(), axes.len(), "one frame per point");
        let rotated: Vec<Point<D, N>> = points
            .into_iter()
            .zip(axes)
            .map(|(p, a)| Point {
                g: std::array::from_fn(|k| a.transpose() * p.g[k]),
                w: p.w,
            })
            .collect();
        let mut out = Self::from(rotated);
        out.axes = axes
            .chunks(LANES)
            .map(|chunk| {
                let mut f0 = [[ZERO; D]; D];
                for (l, a) in chunk.iter().enumerate() {
                    for (i, row) in f0.iter_mut().enumerate() {
                        for (j, x) in row.iter_mut().enumerate() {
                            x[l] = a[(i, j)];
                        }
                    }
                }
                f0
            })
            .collect();
        out
    }

    /// F₀ of point `index` (the identity unless the points are in their own axes).
    pub fn reference_gradient(&self, index: usize) -> SMatrix<f64, D, D> {
        match self.axes.get(index / LANES) {
            Some(f0) => SMatrix::from_fn(|a, i| f0[a][i][index % LANES]),
            None => SMatrix::identity(),
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Point `index` (< len) as a plain point.
    pub fn get(&self, index: usize) -> Point<D, N> {
        let (b, l) = (&self.blocks[index / LANES], index % LANES);
        Point {
            g: std::array::from_fn(|k| SVector::<f64, D>::from_fn(|i, _| b.g[k][i][l])),
            w: b.w[l],
        }
    }

    /// The points in order, each unpacked.
    pub fn iter(&self) -> impl Iterator<Item = Point<D, N>> + '_ {
        (0..self.len).map(|i| self.get(i))
    }

    /// Strain energy Σ w U(ε) of the points at displacement `u` (J).
    pub fn strain_energy<const V: usize>(
        &self,
        u: &[f64],
        energy: impl Fn(&SVector<f64, V>) -> f64,
    ) -> f64 {
        let mut total = 0.0;
        for (bi, b) in self.blocks.iter().enumerate() {
            let strain: [Lane; V] = green(&gradient::<D, N>(u, &b.g), self.axes.get(bi));
            let first = bi * LANES;
            for l in 0..LANES.min(self.len - first) {
                let eps = SVector::<f64, V>::from_fn(|v, _| strain[v][l]);
                total += b.w[l] * energy(&eps);
            }
        }
        total
    }

    /// Adds the term's force Q (length D·N) for displacement `u = e − e₀`: the elastic
    /// force of σ(ε) when `elastic`, and with `rate = (u̇, α)` the viscous force of α D ε̇
    /// (linear laws only, as the damping requires). With `visit`, each point's state is
    /// handed to it in point order (the tangent takes F, Ḟ and σ from this pass).
    pub fn add_force<const V: usize>(
        &self,
        law: &Constitutive<V>,
        u: &[f64],
        rate: Option<(&[f64], f64)>,
        elastic: bool,
        q: &mut [f64],
        mut visit: Option<&mut dyn FnMut(&PointState<D, N, V>)>,
    ) {
        let pairs = voigt_pairs::<V>();
        let mut acc = [[ZERO; D]; N];
        for (bi, b) in self.blocks.iter().enumerate() {
            let mut fdot = [[ZERO; D]; D];
            let mut f = gradient::<D, N>(u, &b.g);
            let f0 = self.axes.get(bi);
            let mut strain = if elastic { green(&f, f0) } else { [ZERO; V] };
            match f0 {
                Some(f0) => {
                    for a in 0..D {
                        for i in 0..D {
                            for l in 0..LANES {
                                f[a][i][l] += f0[a][i][l];
                            }
                        }
                    }
                }
                None => {
                    for a in 0..D {
                        for l in 0..LANES {
                            f[a][a][l] += 1.0;
                        }
                    }
                }
            }
            if let Some((v_rate, alpha)) = rate {
                // α ε̇ = α ½(ḞᵀF + FᵀḞ), engineering shear.
                fdot = gradient::<D, N>(v_rate, &b.g);
                for (v, &(i, j)) in pairs.iter().enumerate() {
                    let mut c = ZERO;
                    for a in 0..D {
                        for l in 0..LANES {
                            c[l] = madd(fdot[a][i][l], f[a][j][l], c[l]);
                            if i != j {
                                c[l] = madd(fdot[a][j][l], f[a][i][l], c[l]);
                            }
                        }
                    }
                    for l in 0..LANES {
                        strain[v][l] = madd(alpha, c[l], strain[v][l]);
                    }
                }
            }
            let sigma = stress(law, bi * LANES, self.len, &strain);
            if let Some(visit) = visit.as_deref_mut() {
                let first = bi * LANES;
                for l in 0..LANES.min(self.len - first) {
                    let lane =
                        |m: &[[Lane; D]; D]| SMatrix::<f64, D, D>::from_fn(|a, i| m[a][i][l]);
                    visit(&PointState {
                        index: first + l,
                        point: self.get(first + l),
                        f: lane(&f),
                        fdot: lane(&fdot),
                        strain: SVector::<f64, V>::from_fn(|v, _| strain[v][l]),
                        sigma: SVector::<f64, V>::from_fn(|v, _| sigma[v][l]),
                    });
                }
            }
            // P = w F S, S the symmetric tensor of σ.
            let mut s = [[ZERO; D]; D];
            for (v, &(i, j)) in pairs.iter().enumerate() {
                s[i][j] = sigma[v];
                s[j][i] = sigma[v];
            }
            let mut p = [[ZERO; D]; D];
            for a in 0..D {
                for i in 0..D {
                    for j in 0..D {
                        for l in 0..LANES {
                            p[a][i][l] = madd(f[a][j][l], s[j][i][l], p[a][i][l]);
                        }
                    }
                    for l in 0..LANES {
                        p[a][i][l] *= b.w[l];
                    }
                }
            }
            for k in 0..N {
                for a in 0..D {
                    for i in 0..D {
                        for l in 0..LANES {
                            acc[k][a][l] = madd(p[a][i][l], b.g[k][i][l], acc[k][a][l]);
                        }
                    }
                }
            }
        }
        for k in 0..N {
            for a in 0..D {
                q[k * D + a] += acc[k][a].iter().sum::<f64>();
            }
        }
    }
}

/// ε = ½(F₀ᵀH + HᵀF₀ + HᵀH) per lane (F = F₀ + H; F₀ = I when `f0` is None), Voigt with
/// engineering shear.
#[inline(always)]
fn green<const D: usize, const V: usize>(
    h: &[[Lane; D]; D],
    f0: Option<&[[Lane; D]; D]>,
) -> [Lane; V] {
    let mut strain = [ZERO; V];
    for (v, &(i, j)) in voigt_pairs::<V>().iter().enumerate() {
        let mut c = ZERO;
        match f0 {
            None => {
                for l in 0..LANES {
                    c[l] = h[i][j][l] + h[j][i][l];
                }
            }
            Some(f0) => {
                for a in 0..D {
                    for l in 0..LANES {
                        c[l] = madd(f0[a][i][l], h[a][j][l], c[l]);
                        c[l] = madd(h[a][i][l], f0[a][j][l], c[l]);
                    }
                }
            }
        }
        for a in 0..D {
            for l in 0..LANES {
                c[l] = madd(h[a][i][l], h[a][j][l], c[l]);
            }
        }
        let scale = if i == j { 0.5 } else { 1.0 };
        for l in 0..LANES {
            strain[v][l] = scale * c[l];
        }
    }
    strain
}

/// H = Σ x_k g_kᵀ per lane: `h[a][i][l]`.
#[inline(always)]
fn gradient<const D: usize, const N: usize>(x: &[f64], g: &[[Lane; D]; N]) -> [[Lane; D]; D] {
    let mut h = [[ZERO; D]; D];
    for k in 0..N {
        for a in 0..D {
            let xka = x[k * D + a];
            for i in 0..D {
                for l in 0..LANES {
                    h[a][i][l] = madd(xka, g[k][i][l], h[a][i][l]);
                }
            }
        }
    }
    h
}

/// σ(ε) per lane for the block whose first point is `first` (lanes past `len` stay zero).
#[inline(always)]
fn stress<const V: usize>(
    law: &Constitutive<V>,
    first: usize,
    len: usize,
    strain: &[Lane; V],
) -> [Lane; V] {
    let mut sigma = [ZERO; V];
    match law {
        Constitutive::Linear(d) => {
            for v in 0..V {
                for w in 0..V {
                    let dvw = d[(v, w)];
                    for l in 0..LANES {
                        sigma[v][l] = madd(dvw, strain[w][l], sigma[v][l]);
                    }
                }
            }
        }
        Constitutive::Isotropic { lambda, mu } => {
            assert_eq!(V, 6, "the isotropic closed form is spatial");
            let mut tr = ZERO;
            for l in 0..LANES {
                tr[l] = strain[0][l] + strain[1][l] + strain[2][l];
            }
            for i in 0..3 {
                for l in 0..LANES {
                    sigma[i][l] = lambda * tr[l] + 2.0 * mu * strain[i][l];
                    sigma[i + 3][l] = mu * strain[i + 3][l];
                }
            }
        }
        Constitutive::MooneyRivlin(_) => {
            for l in 0..LANES.min(len - first) {
                let eps = SVector::<f64, V>::from_fn(|v, _| strain[v][l]);
                let s = law.stress(&eps);
                for v in 0..V {
                    sigma[v][l] = s[v];
                }
            }
        }
    }
    sigma
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::continuum::{add_force, deformation, green as green_voigt};
    use crate::hyperelastic::MooneyRivlinPart;
    use nalgebra::{SMatrix, SVector};

    /// Rates and retardation time of the viscous part.
    type Rate<'a> = Option<(&'a [f64], f64)>;

    /// A deterministic value in [-1, 1) for index i.
    fn wave(i: usize) -> f64 {
        ((i as f64 * 0.7548776662).fract() * 2.0) - 1.0
    }

    fn points(count: usize) -> Vec<Point<3, 16>> {
        (0..count)
            .map(|p| Point {
                g: std::array::from_fn(|k| {
                    SVector::<f64, 3>::from_fn(|i, _| 4.0 * wave(1 + p * 48 + k * 3 + i))
                }),
                w: 1e-4 * (1.5 + wave(7 * p + 3)),
            })
            .collect()
    }

    /// The per-point force of σ = law(ε + α ε̇), written with the scalar kernels.
    fn reference(
        pts: &[Point<3, 16>],
        law: &Constitutive<6>,
        u: &[f64],
        rate: Option<(&[f64], f64)>,
        elastic: bool,
    ) -> Vec<f64> {
        let mut q = vec![0.0; 48];
        for p in pts {
            let h = deformation(u, &p.g);
            let f = SMatrix::<f64, 3, 3>::identity() + h;
            let mut eps = SVector::<f64, 6>::zeros();
            if elastic {
                eps += green_voigt::<3, 6>(&h, None);
            }
            if let Some((v, alpha)) = rate {
                let c = f.transpose() * deformation(v, &p.g);
                for (n, &(a, b)) in voigt_pairs::<6>().iter().enumerate() {
                    eps[n] += alpha
                        * if a == b {
                            c[(a, a)]
                        } else {
                            c[(a, b)] + c[(b, a)]
                        };
                }
            }
            add_force(&mut q, &f, &p.g, &law.stress(&eps), p.w);
        }
        q
    }

    fn d_matrix(seed: usize) -> SMatrix<f64, 6, 6> {
        let a = SMatrix::<f64, 6, 6>::from_fn(|i, j| wave(seed + 6 * i + j));
        1e6 * (a * a.transpose() + SMatrix::<f64, 6, 6>::identity())
    }

    #[test]
    fn blocks_give_the_per_point_force_and_energy_for_every_law_and_fill() {
        let u: Vec<f64> = (0..48).map(|i| 1e-2 * wave(100 + i)).collect();
        let v: Vec<f64> = (0..48).map(|i| 0.3 * wave(200 + i)).collect();
        for count in [1, 4, 7, 32] {
            let pts = points(count);
            let blocks = PointBlocks::from(pts.clone());
            assert_eq!(blocks.len(), count);
            let laws = [
                Constitutive::Linear(d_matrix(1)),
                Constitutive::Isotropic {
                    lambda: 3e6,
                    mu: 1e6,
                },
                Constitutive::MooneyRivlin(MooneyRivlinPart::Deviatoric {
                    mu10: 8e5,
                    mu01: 2e5,
                }),
            ];
            for law in &laws {
                let linear = !matches!(law, Constitutive::MooneyRivlin(_));
                let cases: &[(Rate, bool)] = if linear {
                    &[
                        (None, true),
                        (Some((&v, 0.15)), true),
                        (Some((&v, 0.15)), false),
                    ]
                } else {
                    &[(None, true)]
                };
                for &(rate, elastic) in cases {
                    let expected = reference(&pts, law, &u, rate, elastic);
                    let mut q = vec![0.0; 48];
                    blocks.add_force(law, &u, rate, elastic, &mut q, None);
                    // The visiting pass: the same force bitwise, each point's F, Ḟ and σ.
                    let mut visited = Vec::new();
                    let mut q_visit = vec![0.0; 48];
                    let mut visit = |s: &PointState<3, 16, 6>| {
                        visited.push((s.index, s.f, s.fdot, s.sigma, s.point.w))
                    };
                    blocks.add_force(law, &u, rate, elastic, &mut q_visit, Some(&mut visit));
                    assert_eq!(q_visit, q);
                    assert_eq!(visited.len(), count);
                    for (i, (index, f, fdot, sigma, w)) in visited.iter().enumerate() {
                        let p = &pts[i];
                        assert_eq!((*index, *w), (i, p.w));
                        let f_ref = SMatrix::<f64, 3, 3>::identity() + deformation(&u, &p.g);
                        assert!((f - f_ref).amax() <= 1e-14 * f_ref.amax());
                        let fdot_ref = rate.map_or(SMatrix::zeros(), |(v, _)| deformation(v, &p.g));
                        assert!((fdot - fdot_ref).amax() <= 1e-14 * fdot_ref.amax().max(1.0));
                        let mut eps = SVector::<f64, 6>::zeros();
                        if elastic {
                            eps += green_voigt::<3, 6>(&deformation(&u, &p.g), None);
                        }
                        if let Some((_, alpha)) = rate {
                            let c = f_ref.transpose() * fdot_ref;
                            for (n, &(a, b)) in voigt_pairs::<6>().iter().enumerate() {
                                eps[n] += alpha
                                    * if a == b {
                                        c[(a, a)]
                                    } else {
                                        c[(a, b)] + c[(b, a)]
                                    };
                            }
                        }
                        let sigma_ref = law.stress(&eps);
                        assert!((sigma - sigma_ref).amax() <= 1e-12 * sigma_ref.amax());
                    }
                    let scale = expected.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                    assert!(scale > 0.0);
                    for (a, b) in q.iter().zip(&expected) {
                        // Same sums in another order (and fused where the target has FMA).
                        assert!(
                            (a - b).abs() <= 1e-12 * scale,
                            "{a} vs {b} ({count} points)"
                        );
                    }
                }
                let energy: f64 = pts
                    .iter()
                    .map(|p| {
                        let eps = green_voigt::<3, 6>(&deformation(&u, &p.g), None);
                        p.w * 0.5 * eps.dot(&law.stress(&eps))
                    })
                    .sum();
                if linear {
                    let got = blocks
                        .strain_energy(&u, |eps: &SVector<f64, 6>| 0.5 * eps.dot(&law.stress(eps)));
                    assert!(
                        (got - energy).abs() <= 1e-12 * energy.abs(),
                        "{got} vs {energy}"
                    );
                }
            }
            for (i, p) in pts.iter().enumerate() {
                let back = blocks.get(i);
                assert_eq!(back.w, p.w);
                assert_eq!(back.g, p.g);
            }
        }
    }

    /// Points in their own axes with the law D given in those axes: the force and energy of
    /// the rotated law Tᵀ D T on the points in global axes, F̃ = F a, ε̃ = aᵀ ε a, and the
    /// volume ratio unchanged (det a = 1).
    #[test]
    fn points_in_axes_give_the_rotated_law() {
        let u: Vec<f64> = (0..48).map(|i| 1e-2 * wave(300 + i)).collect();
        let v: Vec<f64> = (0..48).map(|i| 0.3 * wave(400 + i)).collect();
        let d = d_matrix(5);
        for count in [1, 6, 32] {
            let pts = points(count);
            let axes: Vec<SMatrix<f64, 3, 3>> = (0..count)
                .map(|i| {
                    nalgebra::Rotation3::from_euler_angles(wave(3 * i), wave(3 * i + 1), 2.0)
                        .into_inner()
                })
                .collect();
            let blocks = PointBlocks::in_axes(pts.clone(), &axes);
            let law = Constitutive::Linear(d);
            for (rate, elastic) in [(None, true), (Some((v.as_slice(), 0.15)), true)] {
                // Reference: global axes, σ = Tᵀ D T (ε + α ε̇) point by point.
                let mut expected = vec![0.0; 48];
                for (p, a) in pts.iter().zip(&axes) {
                    let t = crate::elements::plate::solid_strain_transform(a);
                    let global = Constitutive::Linear(t.transpose() * d * t);
                    expected = {
                        let mut q = reference(std::slice::from_ref(p), &global, &u, rate, elastic);
                        for (x, e) in q.iter_mut().zip(&expected) {
                            *x += e;
                        }
                        q
                    };
                }
                let mut q = vec![0.0; 48];
                let mut visited = Vec::new();
                let mut visit = |s: &PointState<3, 16, 6>| visited.push((s.index, s.f, s.strain));
                blocks.add_force(&law, &u, rate, elastic, &mut q, Some(&mut visit));
                let scale = expected.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                for (a, b) in q.iter().zip(&expected) {
                    assert!(
                        (a - b).abs() <= 1e-12 * scale,
                        "{a} vs {b} ({count} points)"
                    );
                }
                assert_eq!(visited.len(), count);
                for (i, f, strain) in visited {
                    let (p, a) = (&pts[i], &axes[i]);
                    let f_global = SMatrix::<f64, 3, 3>::identity() + deformation(&u, &p.g);
                    assert!((f - f_global * a).amax() <= 1e-14);
                    assert_eq!(blocks.reference_gradient(i), *a);
                    if rate.is_none() {
                        let t = crate::elements::plate::solid_strain_transform(a);
                        let eps = green_voigt::<3, 6>(&deformation(&u, &p.g), None);
                        assert!((strain - t * eps).amax() <= 1e-14);
                    }
                }
            }
            let energy: f64 = pts
                .iter()
                .zip(&axes)
                .map(|(p, a)| {
                    let t = crate::elements::plate::solid_strain_transform(a);
                    let eps = t * green_voigt::<3, 6>(&deformation(&u, &p.g), None);
                    p.w * 0.5 * eps.dot(&(d * eps))
                })
                .sum();
            let got = blocks.strain_energy(&u, |eps: &SVector<f64, 6>| 0.5 * eps.dot(&(d * eps)));
            assert!(
                (got - energy).abs() <= 1e-12 * energy.abs(),
                "{got} vs {energy}"
            );
        }
    }
}
