//! Euler-parameter rotation kinematics shared by rigid and FFR bodies and joints.
//!
//! A = A(θ) is the rotation from the body frame to the world; ω' = 2Ḡθ̇ (body angular
//! velocity), Ḡ = [−θ₁ θ₀ θ₃ −θ₂; −θ₂ −θ₃ θ₀ θ₁; −θ₃ θ₂ −θ₁ θ₀]; points: ∂(Aū)/∂θ = −2A[ū]×Ḡ.
//! (Shabana, Computational Dynamics, ch. 7; written here by hand.)

use nalgebra::{Matrix3, Matrix3x4, Rotation3, UnitQuaternion, Vector3, Vector4};

/// Ḡ(θ): ω' = 2Ḡθ̇.
pub fn g_bar(t: &Vector4<f64>) -> Matrix3x4<f64> {
    Matrix3x4::new(
        -t[1], t[0], t[3], -t[2], -t[2], -t[3], t[0], t[1], -t[3], t[2], -t[1], t[0],
    )
}

/// Symmetric bilinear form B(a, b) with A(θ) = B(θ, θ): the rotation matrix written as a
/// homogeneous quadratic in θ, equal to the rotation for unit θ. Derivatives of A ū are
/// then exact: ∂(Aū)/∂θ_k = 2B(θ, e_k)ū and (Φ_q q̇)_q q̇ = 2B(θ̇, θ̇)ū.
pub fn bilinear<T: nalgebra::Scalar + num_traits::Float>(
    a: &Vector4<T>,
    b: &Vector4<T>,
) -> Matrix3<T> {
    let half = T::from(0.5).expect("a float");
    let two = half + half + half + half;
    let p = |i: usize, j: usize| half * (a[i] * b[j] + a[j] * b[i]);
    Matrix3::new(
        p(0, 0) + p(1, 1) - p(2, 2) - p(3, 3),
        two * (p(1, 2) - p(0, 3)),
        two * (p(1, 3) + p(0, 2)),
        two * (p(1, 2) + p(0, 3)),
        p(0, 0) - p(1, 1) + p(2, 2) - p(3, 3),
        two * (p(2, 3) - p(0, 1)),
        two * (p(1, 3) - p(0, 2)),
        two * (p(2, 3) + p(0, 1)),
        p(0, 0) - p(1, 1) - p(2, 2) + p(3, 3),
    )
}

/// The rotation matrix A(θ) = B(θ, θ).
pub fn rotation(t: &Vector4<f64>) -> Matrix3<f64> {
    bilinear(t, t)
}

/// Skew matrix [a]× with [a]× b = a × b.
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)
}

/// ∂(A ū)/∂θ (3 × 4), column k = 2B(θ, e_k)ū; for unit θ it is −2A[ū]×Ḡ + 2Aūθᵀ (the
/// last term acts only along θ, which the normalization constraint fixes).
pub fn point_jacobian(t: &Vector4<f64>, u: &Vector3<f64>) -> Matrix3x4<f64> {
    let mut j = Matrix3x4::zeros();
    for k in 0..4 {
        j.set_column(k, &(2.0 * bilinear(t, &Vector4::ith(k, 1.0)) * u));
    }
    j
}

/// Euler parameters of a rotation matrix (θ₀ ≥ 0).
pub fn from_rotation(r: &Matrix3<f64>) -> Vector4<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let v = Vector4::new(q.w, q.i, q.j, q.k);
    if v[0] < 0.0 {
        -v
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn theta() -> Vector4<f64> {
        Vector4::new(0.7, -0.2, 0.5, 0.3).normalize()
    }

    #[test]
    fn rotation_is_orthonormal_and_matches_nalgebra() {
        let t = theta();
        let a = rotation(&t);
        assert!((a.transpose() * a - Matrix3::identity()).amax() < 1e-14);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(t[0], t[1], t[2], t[3]));
        assert!((a - q.to_rotation_matrix().into_inner()).amax() < 1e-14);
        assert!((from_rotation(&a) - t).amax() < 1e-12);
    }

    #[test]
    fn point_jacobian_matches_finite_differences() {
        let t = theta();
        let u = Vector3::new(0.3, -0.1, 0.4);
        let j = point_jacobian(&t, &u);
        // Tangent to the unit sphere it is −2A[ū]×Ḡ; along θ (scaling) it is 2Aū θᵀ.
        let manifold =
            -2.0 * rotation(&t) * skew(&u) * g_bar(&t) + 2.0 * rotation(&t) * u * t.transpose();
        assert!((j - manifold).amax() < 1e-14);
        for k in 0..4 {
            let h = 1e-7;
            let (mut a, mut b) = (t, t);
            a[k] += h;
            b[k] -= h;
            let fd = (rotation(&a) * u - rotation(&b) * u) / (2.0 * h);
            assert!((fd - j.column(k)).amax() < 1e-8, "column {k}");
        }
    }
}
