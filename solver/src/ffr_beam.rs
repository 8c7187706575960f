//! The FE/FFR beam element (thesis §5.1.1, App. C.1): a 3-D Euler–Bernoulli beam with
//! 12 nodal coordinates e = [u₁ v₁ w₁ θx₁ θy₁ θz₁ u₂ … θz₂] (translations and infinitesimal
//! rotations) in its element coordinate system (ECS, x along the centre line).
//!
//! The displacement field is w = S(ξ, η, ζ) e with the C.1 shape function matrix, ξ = x/l,
//! η = y/l, ζ = z/l. S is linear in (η, ζ): S = S₀ + η S_η + ζ S_ζ, so the consistent mass
//! M = ∫ρ SᵀS dV integrates over the section exactly with A, I_z = ∫y² dA and I_y = ∫z² dA
//! (centroidal, principal axes): M = ρ∫₀ˡ (A S₀ᵀS₀ + I_z/l² S_ηᵀS_η + I_y/l² S_ζᵀS_ζ) dx,
//! which includes the rotary inertia of bending and torsion. The stiffness is the exact
//! Euler–Bernoulli one of the same field, EA/l axially, GJ/l in torsion and the cubic
//! bending blocks with E I_z (in x–y) and E I_y (in x–z).
//!
//! Elements of other orientations enter the body (BCS) through the constant orthogonal
//! transformation of §5.1.1: with C the ICS axes in the BCS (columns), ē_ICS = C̄ q_n,
//! C̄ = diag(Cᵀ, Cᵀ, Cᵀ, Cᵀ), so K = C̄ᵀ K_e C̄ and M = C̄ᵀ M_e C̄ (exact at T-, L- and
//! V-junctions). The project's own.

use crate::quadrature::gauss_legendre;
use nalgebra::{Matrix3, SMatrix};
use serde::{Deserialize, Serialize};

/// 12 × 12 element matrix.
pub type Matrix12 = SMatrix<f64, 12, 12>;

/// Cross-section properties about centroidal principal axes (y, z of the ECS).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Section {
    /// Area (m²).
    pub area: f64,
    /// ∫z² dA: bending in the x–z plane (m⁴).
    pub iy: f64,
    /// ∫y² dA: bending in the x–y plane (m⁴).
    pub iz: f64,
    /// Saint-Venant torsion constant (m⁴).
    pub j: f64,
    /// Elastic section moduli (m³) for bending about y and z: I_y/c_z and I_z/c_y, with c the
    /// extreme-fiber distances.
    pub moduli: [f64; 2],
    /// Round section: the bending stresses of the two planes combine as √(M_y² + M_z²)/W
    /// (one extreme fiber); otherwise |M_y|/W_y + |M_z|/W_z (a corner).
    pub round: bool,
}

/// Why a section is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SectionError {
    #[error("{what} must be positive, got {value}")]
    NonPositive { what: &'static str, value: f64 },
    #[error("the inner radius {inner} must be smaller than the outer radius {outer}")]
    Tube { inner: f64, outer: f64 },
}

fn positive(what: &'static str, value: f64) -> Result<f64, SectionError> {
    if value > 0.0 && value.is_finite() {
        Ok(value)
    } else {
        Err(SectionError::NonPositive { what, value })
    }
}

impl Section {
    /// Solid rectangle, `width` along y and `height` along z. J by the series of
    /// Saint-Venant's solution (Timoshenko & Goodier), truncated where it converges.
    pub fn rectangle(width: f64, height: f64) -> Result<Self, SectionError> {
        let (b, h) = (positive("width", width)?, positive("height", height)?);
        let (a, c) = if b >= h { (b, h) } else { (h, b) };
        let mut sum = 0.0;
        for k in 0..50 {
            let n = (2 * k + 1) as f64;
            sum += (n * std::f64::consts::PI * a / (2.0 * c)).tanh() / n.powi(5);
        }
        let j = a * c.powi(3) / 3.0 * (1.0 - 192.0 / std::f64::consts::PI.powi(5) * c / a * sum);
        let (iy, iz) = (b * h.powi(3) / 12.0, h * b.powi(3) / 12.0);
        Ok(Section {
            area: b * h,
            iy,
            iz,
            j,
            moduli: [iy / (0.5 * h), iz / (0.5 * b)],
            round: false,
        })
    }

    /// Circular tube (`inner` = 0: solid): J = I_p = I_y + I_z exactly.
    pub fn tube(outer: f64, inner: f64) -> Result<Self, SectionError> {
        let ro = positive("outer radius", outer)?;
        if !(inner >= 0.0 && inner < ro) {
            return Err(SectionError::Tube { inner, outer });
        }
        let i = std::f64::consts::FRAC_PI_4 * (ro.powi(4) - inner.powi(4));
        Ok(Section {
            area: std::f64::consts::PI * (ro * ro - inner * inner),
            iy: i,
            iz: i,
            j: 2.0 * i,
            moduli: [i / ro, i / ro],
            round: true,
        })
    }

    /// A section from its properties, each checked; `fiber` = (c_y, c_z), the extreme-fiber
    /// distances from the centroid along y and z.
    pub fn from_properties(
        area: f64,
        iy: f64,
        iz: f64,
        j: f64,
        fiber: [f64; 2],
        round: bool,
    ) -> Result<Self, SectionError> {
        let (iy, iz) = (positive("iy", iy)?, positive("iz", iz)?);
        let (cy, cz) = (positive("c_y", fiber[0])?, positive("c_z", fiber[1])?);
        Ok(Section {
            area: positive("area", area)?,
            iy,
            iz,
            j: positive("j", j)?,
            moduli: [iy / cz, iz / cy],
            round,
        })
    }

    /// The extreme-fiber bending stress (Pa) of moments M_y, M_z (N m) about the ECS axes.
    pub fn bending_stress(&self, my: f64, mz: f64) -> f64 {
        if self.round {
            my.hypot(mz) / self.moduli[0]
        } else {
            my.abs() / self.moduli[0] + mz.abs() / self.moduli[1]
        }
    }
}

/// Material of an FFR beam.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BeamMaterial {
    pub youngs_modulus: f64,
    pub shear_modulus: f64,
    pub density: f64,
}

/// The App. C.1 shape function matrix split as S = S₀ + η S_η + ζ S_ζ (3 × 12 each) at ξ
/// (η = y/l, ζ = z/l).
pub fn shape_parts(xi: f64, l: f64) -> [SMatrix<f64, 3, 12>; 3] {
    let (x, x2, x3) = (xi, xi * xi, xi * xi * xi);
    let mut s0 = SMatrix::<f64, 3, 12>::zeros();
    let mut se = SMatrix::<f64, 3, 12>::zeros();
    let mut sz = SMatrix::<f64, 3, 12>::zeros();
    // Row 1 (u): 1−ξ, 6(ξ−ξ²)η, 6(ξ−ξ²)ζ, 0, (1−4ξ+3ξ²)lζ, (−1+4ξ−3ξ²)lη, then node 2.
    s0[(0, 0)] = 1.0 - x;
    se[(0, 1)] = 6.0 * (x - x2);
    sz[(0, 2)] = 6.0 * (x - x2);
    sz[(0, 4)] = (1.0 - 4.0 * x + 3.0 * x2) * l;
    se[(0, 5)] = (-1.0 + 4.0 * x - 3.0 * x2) * l;
    s0[(0, 6)] = x;
    se[(0, 7)] = 6.0 * (-x + x2);
    sz[(0, 8)] = 6.0 * (-x + x2);
    sz[(0, 10)] = (-2.0 * x + 3.0 * x2) * l;
    se[(0, 11)] = (2.0 * x - 3.0 * x2) * l;
    // Row 2 (v): 1−3ξ²+2ξ³, −(1−ξ)lζ θx, (ξ−2ξ²+ξ³)l θz; node 2 alike.
    s0[(1, 1)] = 1.0 - 3.0 * x2 + 2.0 * x3;
    sz[(1, 3)] = -(1.0 - x) * l;
    s0[(1, 5)] = (x - 2.0 * x2 + x3) * l;
    s0[(1, 7)] = 3.0 * x2 - 2.0 * x3;
    sz[(1, 9)] = -l * x;
    s0[(1, 11)] = (-x2 + x3) * l;
    // Row 3 (w): 1−3ξ²+2ξ³, (1−ξ)lη θx, (−ξ+2ξ²−ξ³)l θy; node 2 alike.
    s0[(2, 2)] = 1.0 - 3.0 * x2 + 2.0 * x3;
    se[(2, 3)] = (1.0 - x) * l;
    s0[(2, 4)] = (-x + 2.0 * x2 - x3) * l;
    s0[(2, 8)] = 3.0 * x2 - 2.0 * x3;
    se[(2, 9)] = l * x;
    s0[(2, 10)] = (x2 - x3) * l;
    [s0, se, sz]
}

/// Consistent mass matrix in the ECS (kg, kg m, kg m²).
pub fn mass_matrix(l: f64, section: &Section, density: f64) -> Matrix12 {
    let mut m = Matrix12::zeros();
    for (xi, w) in gauss_legendre(6, 0.0, 1.0) {
        let [s0, se, sz] = shape_parts(xi, l);
        m += (s0.transpose() * s0 * section.area
            + se.transpose() * se * (section.iz / (l * l))
            + sz.transpose() * sz * (section.iy / (l * l)))
            * (density * l * w);
    }
    m
}

/// Euler–Bernoulli stiffness matrix in the ECS.
pub fn stiffness_matrix(l: f64, section: &Section, material: &BeamMaterial) -> Matrix12 {
    let e = material.youngs_modulus;
    let mut k = Matrix12::zeros();
    let axial = e * section.area / l;
    let torsion = material.shear_modulus * section.j / l;
    for (a, b, v) in [(0, 0, axial), (6, 6, axial), (0, 6, -axial)] {
        k[(a, b)] += v;
    }
    for (a, b, v) in [(3, 3, torsion), (9, 9, torsion), (3, 9, -torsion)] {
        k[(a, b)] += v;
    }
    // Bending in x–y (v, θz): dofs 1, 5, 7, 11 with E I_z; in x–z (w, θy): 2, 4, 8, 10 with
    // E I_y, where θy = −w′ flips the coupling signs.
    let planes = [
        ([1usize, 5, 7, 11], section.iz, 1.0),
        ([2, 4, 8, 10], section.iy, -1.0),
    ];
    for (d, i, s) in planes {
        let c = e * i / l.powi(3);
        let l2 = l * l;
        let block = [
            [12.0, s * 6.0 * l, -12.0, s * 6.0 * l],
            [s * 6.0 * l, 4.0 * l2, -s * 6.0 * l, 2.0 * l2],
            [-12.0, -s * 6.0 * l, 12.0, -s * 6.0 * l],
            [s * 6.0 * l, 2.0 * l2, -s * 6.0 * l, 4.0 * l2],
        ];
        for r in 0..4 {
            for q in 0..4 {
                if d[r] <= d[q] {
                    k[(d[r], d[q])] += c * block[r][q];
                }
            }
        }
    }
    // Symmetrize the upper triangle filled above.
    for r in 0..12 {
        for q in 0..r {
            k[(r, q)] = k[(q, r)];
        }
    }
    k
}

/// C̄ = diag(Cᵀ, Cᵀ, Cᵀ, Cᵀ) for ICS axes C (columns) in the BCS: ē = C̄ q.
pub fn transformation(c: &Matrix3<f64>) -> Matrix12 {
    let mut t = Matrix12::zeros();
    let ct = c.transpose();
    for b in 0..4 {
        t.fixed_view_mut::<3, 3>(3 * b, 3 * b).copy_from(&ct);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Extreme-fiber stresses: a 40 × 20 mm rectangle (width along y) under M_y, M_z adds
    /// σ = M c / I of each plane at the corner; a round tube combines them as a vector.
    #[test]
    fn bending_stress_uses_the_section_moduli() {
        let r = Section::rectangle(0.04, 0.02).unwrap();
        let (my, mz): (f64, f64) = (30.0, -50.0);
        let expected = my * 0.01 / (0.04 * 0.02f64.powi(3) / 12.0)
            + mz.abs() * 0.02 / (0.02 * 0.04f64.powi(3) / 12.0);
        assert!((r.bending_stress(my, mz) - expected).abs() < 1e-9 * expected);
        let t = Section::tube(0.02, 0.016).unwrap();
        let i = std::f64::consts::FRAC_PI_4 * (0.02f64.powi(4) - 0.016f64.powi(4));
        let expected = (my * my + mz * mz).sqrt() * 0.02 / i;
        assert!((t.bending_stress(my, mz) - expected).abs() < 1e-9 * expected);
        assert!(Section::from_properties(1e-4, 1e-8, 1e-8, 2e-8, [0.0, 0.01], false).is_err());
    }

    fn steel() -> BeamMaterial {
        BeamMaterial {
            youngs_modulus: 2.1e11,
            shear_modulus: 8.0e10,
            density: 7850.0,
        }
    }

    /// The mass matrix holds the element mass for every rigid translation, and the
    /// stiffness matrix gives no force under rigid motions (C.1 reproduces them).
    #[test]
    fn rigid_motions_are_free_and_carry_the_mass() {
        let s = Section::rectangle(0.03, 0.05).unwrap();
        let l = 0.7;
        let m = mass_matrix(l, &s, 7850.0);
        let k = stiffness_matrix(l, &s, &steel());
        let mass = 7850.0 * s.area * l;
        for d in 0..3 {
            let mut v = SMatrix::<f64, 12, 1>::zeros();
            v[d] = 1.0;
            v[6 + d] = 1.0;
            assert!(((v.transpose() * m * v)[0] - mass).abs() < 1e-9 * mass);
            assert!((k * v).norm() < 1e-6);
        }
        // Rigid rotation about z by ε: v = ε x, θz = ε.
        let mut v = SMatrix::<f64, 12, 1>::zeros();
        v[5] = 1.0;
        v[7] = l;
        v[11] = 1.0;
        assert!((k * v).norm() < 1e-3, "{}", (k * v).norm());
        // About y: w = −ε x, θy = ε.
        let mut v = SMatrix::<f64, 12, 1>::zeros();
        v[4] = 1.0;
        v[8] = -l;
        v[10] = 1.0;
        assert!((k * v).norm() < 1e-3, "{}", (k * v).norm());
        assert!((m - m.transpose()).norm() < 1e-12 * m.norm());
    }

    #[test]
    fn sections_check_their_input() {
        let t = Section::tube(0.02, 0.016).unwrap();
        assert!((t.j - t.iy - t.iz).abs() < 1e-20);
        assert!(Section::tube(0.02, 0.03).is_err());
        assert!(Section::rectangle(-1.0, 0.1).is_err());
        // Square: J = 0.1406 a⁴ (Roark).
        let sq = Section::rectangle(0.1, 0.1).unwrap();
        assert!((sq.j / 1e-4 - 0.1406).abs() < 2e-4, "{}", sq.j / 1e-4);
    }
}
