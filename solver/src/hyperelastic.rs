//! Nearly incompressible Mooney–Rivlin material (thesis §3.5):
//! U = μ10(Ī1 − 3) + μ01(Ī2 − 3) + ½k(J − 1)², Ī1 = I1 I3^{−1/3}, Ī2 = I2 I3^{−2/3}, J = √I3,
//! with the invariants of C = FᵀF = I + 2ε. The second Piola–Kirchhoff stress S = 2∂U/∂C:
//! S_dev = 2μ10 I3^{−1/3}(I − I1/3 C⁻¹) + 2μ01 I3^{−2/3}(I1 I − C − ⅔ I2 C⁻¹),
//! S_vol = k(J − 1) J C⁻¹. The tangent ℂ = 2∂S/∂C is formed exactly by applying the
//! linearization dS(dC) to the six Voigt basis strains. Deviatoric and volumetric parts are
//! separate so the volumetric one can be integrated on a reduced rule (§3.6.3).
//! Written by hand: the project's own science.

use nalgebra::{Matrix3, SMatrix, SVector};

/// Which part of the Mooney–Rivlin energy a term carries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MooneyRivlinPart {
    Deviatoric { mu10: f64, mu01: f64 },
    Volumetric { k: f64 },
}

const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)];

/// Strain tensor from a Voigt strain with engineering shear.
pub fn strain_tensor(eps: &SVector<f64, 6>) -> Matrix3<f64> {
    let mut e = Matrix3::zeros();
    for (v, &(i, j)) in PAIRS.iter().enumerate() {
        if i == j {
            e[(i, i)] = eps[v];
        } else {
            e[(i, j)] = 0.5 * eps[v];
            e[(j, i)] = 0.5 * eps[v];
        }
    }
    e
}

fn voigt_stress(s: &Matrix3<f64>) -> SVector<f64, 6> {
    SVector::<f64, 6>::from_fn(|v, _| s[PAIRS[v]])
}

fn ddot(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    a.component_mul(b).sum()
}

#[derive(Clone, Copy)]
struct Invariants {
    c: Matrix3<f64>,
    a: Matrix3<f64>,
    i1: f64,
    i2: f64,
    i3: f64,
}

fn invariants(eps: &SVector<f64, 6>) -> Option<Invariants> {
    let c = Matrix3::identity() + 2.0 * strain_tensor(eps);
    let i3 = c.determinant();
    if i3.is_nan() || i3 <= 0.0 {
        return None;
    }
    let a = c.try_inverse()?;
    let i1 = c.trace();
    let i2 = 0.5 * (i1 * i1 - (c * c).trace());
    Some(Invariants { c, a, i1, i2, i3 })
}

impl MooneyRivlinPart {
    /// Strain energy density (J/m³) at Voigt strain ε; infinite for an inverted state.
    pub fn energy(&self, eps: &SVector<f64, 6>) -> f64 {
        let Some(inv) = invariants(eps) else {
            return f64::INFINITY;
        };
        match *self {
            MooneyRivlinPart::Deviatoric { mu10, mu01 } => {
                mu10 * (inv.i1 * inv.i3.powf(-1.0 / 3.0) - 3.0)
                    + mu01 * (inv.i2 * inv.i3.powf(-2.0 / 3.0) - 3.0)
            }
            MooneyRivlinPart::Volumetric { k } => 0.5 * k * (inv.i3.sqrt() - 1.0).powi(2),
        }
    }

    /// S = 2∂U/∂C at the invariants.
    fn stress(&self, inv: &Invariants) -> Matrix3<f64> {
        let id = Matrix3::identity();
        let Invariants { c, a, i1, i2, i3 } = *inv;
        match *self {
            MooneyRivlinPart::Deviatoric { mu10, mu01 } => {
                2.0 * mu10 * i3.powf(-1.0 / 3.0) * (id - i1 / 3.0 * a)
                    + 2.0 * mu01 * i3.powf(-2.0 / 3.0) * (i1 * id - c - 2.0 / 3.0 * i2 * a)
            }
            MooneyRivlinPart::Volumetric { k } => k * (i3 - i3.sqrt()) * a,
        }
    }

    /// dS for a change dC of the right Cauchy–Green tensor.
    fn stress_change(&self, inv: &Invariants, dc: &Matrix3<f64>) -> Matrix3<f64> {
        let id = Matrix3::identity();
        let Invariants { c, a, i1, i2, i3 } = *inv;
        let adc = ddot(&a, dc);
        let da = -(a * dc * a);
        match *self {
            MooneyRivlinPart::Deviatoric { mu10, mu01 } => {
                let p1 = i3.powf(-1.0 / 3.0);
                let p2 = i3.powf(-2.0 / 3.0);
                let tr = dc.trace();
                let di2 = ddot(&(i1 * id - c), dc);
                let s1 = 2.0
                    * mu10
                    * p1
                    * (-(adc / 3.0) * (id - i1 / 3.0 * a) - tr / 3.0 * a - i1 / 3.0 * da);
                let s2 = 2.0
                    * mu01
                    * p2
                    * (-(2.0 / 3.0) * adc * (i1 * id - c - 2.0 / 3.0 * i2 * a) + tr * id
                        - dc
                        - 2.0 / 3.0 * di2 * a
                        - 2.0 / 3.0 * i2 * da);
                s1 + s2
            }
            MooneyRivlinPart::Volumetric { k } => {
                let j = i3.sqrt();
                k * ((i3 - 0.5 * j) * adc * a + (i3 - j) * da)
            }
        }
    }

    /// Stress S (Voigt) and tangent ℂ = ∂S/∂ε (Voigt, engineering shear) at strain ε.
    /// An inverted state (det C ≤ 0) gives non-finite values, which the solver rejects.
    pub fn stress_tangent(&self, eps: &SVector<f64, 6>) -> (SVector<f64, 6>, SMatrix<f64, 6, 6>) {
        let Some(inv) = invariants(eps) else {
            return (SVector::repeat(f64::NAN), SMatrix::repeat(f64::NAN));
        };
        let mut tangent = SMatrix::<f64, 6, 6>::zeros();
        for w in 0..6 {
            let mut basis = SVector::<f64, 6>::zeros();
            basis[w] = 1.0;
            let dc = 2.0 * strain_tensor(&basis);
            tangent.set_column(w, &voigt_stress(&self.stress_change(&inv, &dc)));
        }
        (voigt_stress(&self.stress(&inv)), tangent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strain() -> SVector<f64, 6> {
        SVector::<f64, 6>::from_column_slice(&[0.05, -0.08, 0.03, 0.04, -0.02, 0.06])
    }

    fn parts() -> [MooneyRivlinPart; 2] {
        [
            MooneyRivlinPart::Deviatoric {
                mu10: 2.5e6,
                mu01: 2.0e6,
            },
            MooneyRivlinPart::Volumetric { k: 1.33e8 },
        ]
    }

    #[test]
    fn stress_is_the_energy_gradient() {
        for part in parts() {
            let eps = strain();
            let (s, _) = part.stress_tangent(&eps);
            for v in 0..6 {
                let h = 1e-7;
                let (mut ep, mut em) = (eps, eps);
                ep[v] += h;
                em[v] -= h;
                let fd = (part.energy(&ep) - part.energy(&em)) / (2.0 * h);
                assert!(
                    (fd - s[v]).abs() <= 1e-6 * s.amax().max(1.0),
                    "{part:?} S[{v}] {} vs {fd}",
                    s[v]
                );
            }
        }
    }

    #[test]
    fn tangent_is_the_stress_derivative_and_symmetric() {
        for part in parts() {
            let eps = strain();
            let (_, c) = part.stress_tangent(&eps);
            for w in 0..6 {
                let h = 1e-7;
                let (mut ep, mut em) = (eps, eps);
                ep[w] += h;
                em[w] -= h;
                let fd = (part.stress_tangent(&ep).0 - part.stress_tangent(&em).0) / (2.0 * h);
                for v in 0..6 {
                    assert!(
                        (fd[v] - c[(v, w)]).abs() <= 1e-6 * c.amax(),
                        "{part:?} C[{v},{w}]"
                    );
                }
            }
            assert!((c - c.transpose()).amax() <= 1e-9 * c.amax());
        }
    }

    #[test]
    fn undeformed_state_is_stress_free_with_small_strain_moduli() {
        let (mu10, mu01, k) = (2.5e6, 2.0e6, 1.33e8);
        let zero = SVector::<f64, 6>::zeros();
        let (s, c) = MooneyRivlinPart::Deviatoric { mu10, mu01 }.stress_tangent(&zero);
        assert!(s.amax() < 1e-6);
        // Small-strain shear modulus μ = 2(μ10 + μ01).
        assert!((c[(5, 5)] - 2.0 * (mu10 + mu01)).abs() < 1e-6 * c[(5, 5)]);
        let (_, cv) = MooneyRivlinPart::Volumetric { k }.stress_tangent(&zero);
        assert!((cv[(0, 1)] - k).abs() < 1e-6 * k);
    }
}
