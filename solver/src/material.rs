//! Linear elastic (Saint Venant–Kirchhoff) constitutive matrices in Voigt form.
//!
//! Strains are Green–Lagrange in Voigt order with engineering shear:
//! 2-D `[ε11, ε22, γ12]`, 3-D `[ε11, ε22, ε33, γ23, γ13, γ12]`; stresses are second
//! Piola–Kirchhoff in the same order, σ = D ε.
//! Plane stress: D = E/(1−ν²)[[1, ν, 0], [ν, 1, 0], [0, 0, k_s(1−ν)/2]];
//! plane strain: D = [[λ+2μ, λ, 0], [λ, λ+2μ, 0], [0, 0, k_s μ]] (thesis eq. 25).
//! 3-D (eq. 29): isotropic with shear moduli μ (23), k_s μ (13, 12).
//! The Poisson-free matrices E^k (eq. 25, 29) are diag(E, E, k_s μ) and
//! diag(E, E, E, μ, k_s μ, k_s μ).

use nalgebra::{Matrix3, Matrix6};
use serde::{Deserialize, Serialize};

/// Isotropic linear elastic material.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearElastic {
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (–), in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Mass density ρ (kg/m³).
    pub density: f64,
}

/// Two-dimensional kinematic assumption for planar elements (§4.3.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Plane {
    Stress,
    Strain,
}

impl Plane {
    pub fn name(self) -> &'static str {
        match self {
            Plane::Stress => "stress",
            Plane::Strain => "strain",
        }
    }
}

impl LinearElastic {
    /// Shear modulus μ = E / (2(1+ν)).
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Lamé's first parameter λ = Eν / ((1+ν)(1−2ν)).
    pub fn lame_lambda(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }

    /// Timoshenko–Cowper shear correction of a rectangular section, k_s = 10(1+ν)/(12+11ν).
    pub fn rectangular_shear_correction(&self) -> f64 {
        let nu = self.poisson_ratio;
        10.0 * (1.0 + nu) / (12.0 + 11.0 * nu)
    }

    /// Full planar matrix D (plane stress or plane strain) with shear correction `ks`.
    pub fn planar(&self, plane: Plane, ks: f64) -> Matrix3<f64> {
        let (e, nu, mu) = (
            self.youngs_modulus,
            self.poisson_ratio,
            self.shear_modulus(),
        );
        match plane {
            Plane::Stress => {
                let c = e / (1.0 - nu * nu);
                Matrix3::new(c, c * nu, 0.0, c * nu, c, 0.0, 0.0, 0.0, ks * mu)
            }
            Plane::Strain => {
                let l = self.lame_lambda();
                Matrix3::new(
                    l + 2.0 * mu,
                    l,
                    0.0,
                    l,
                    l + 2.0 * mu,
                    0.0,
                    0.0,
                    0.0,
                    ks * mu,
                )
            }
        }
    }

    /// Planar matrix without Poisson coupling, E^k = diag(E, E, k_s μ).
    pub fn planar_uncoupled(&self, ks: f64) -> Matrix3<f64> {
        Matrix3::from_diagonal(&nalgebra::Vector3::new(
            self.youngs_modulus,
            self.youngs_modulus,
            ks * self.shear_modulus(),
        ))
    }

    /// Full 3-D matrix (eq. 29) with shear correction `ks` on the transverse shears 13, 12.
    pub fn solid(&self, ks: f64) -> Matrix6<f64> {
        let (l, mu) = (self.lame_lambda(), self.shear_modulus());
        let mut d = Matrix6::zeros();
        for i in 0..3 {
            for j in 0..3 {
                d[(i, j)] = if i == j { l + 2.0 * mu } else { l };
            }
        }
        d[(3, 3)] = mu;
        d[(4, 4)] = ks * mu;
        d[(5, 5)] = ks * mu;
        d
    }

    /// 3-D matrix without Poisson coupling, E^k = diag(E, E, E, μ, k_s μ, k_s μ).
    pub fn solid_uncoupled(&self, ks: f64) -> Matrix6<f64> {
        let (e, mu) = (self.youngs_modulus, self.shear_modulus());
        Matrix6::from_diagonal(&nalgebra::Vector6::new(e, e, e, mu, ks * mu, ks * mu))
    }
}

/// Voigt transformation `ε'_v = T ε_v` for the planar tensor map ε' = Aᵀ ε A
/// (engineering shear). Used for local frames (§4.6.3) and for EAS push-forward (B.4).
pub fn planar_strain_transform(a: &nalgebra::Matrix2<f64>) -> Matrix3<f64> {
    let (a11, a12, a21, a22) = (a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]);
    Matrix3::new(
        a11 * a11,
        a21 * a21,
        a11 * a21,
        a12 * a12,
        a22 * a22,
        a12 * a22,
        2.0 * a11 * a12,
        2.0 * a21 * a22,
        a11 * a22 + a21 * a12,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector3};

    fn steel() -> LinearElastic {
        LinearElastic {
            youngs_modulus: 2e11,
            poisson_ratio: 0.3,
            density: 7800.0,
        }
    }

    #[test]
    fn plane_stress_reduces_solid_law_with_zero_out_of_plane_stress() {
        // σ33 = 0 condensation of the 3-D law must equal the plane-stress matrix.
        let m = steel();
        let d = m.solid(1.0);
        let mut cond = Matrix3::zeros();
        let idx = [0, 1, 5];
        for (i, &a) in idx.iter().enumerate() {
            for (j, &b) in idx.iter().enumerate() {
                cond[(i, j)] = d[(a, b)] - d[(a, 2)] * d[(2, b)] / d[(2, 2)];
            }
        }
        let ps = m.planar(Plane::Stress, 1.0);
        assert!((cond - ps).norm() <= 1e-6 * ps.norm());
    }

    #[test]
    fn strain_transform_matches_tensor_rotation() {
        let th: f64 = 0.7;
        let a = Matrix2::new(th.cos(), -th.sin(), th.sin(), th.cos());
        let eps = Matrix2::new(0.1, 0.03, 0.03, -0.2);
        let rotated = a.transpose() * eps * a;
        let t = planar_strain_transform(&a);
        let v = t * Vector3::new(0.1, -0.2, 0.06);
        assert!(
            (v - Vector3::new(rotated[(0, 0)], rotated[(1, 1)], 2.0 * rotated[(0, 1)])).norm()
                < 1e-15
        );
    }
}
