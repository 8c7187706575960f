//! Tangents of an FFR body ([`super::ffr`], coordinates q = [R, θ, q_f]): K = −∂f/∂q and
//! D = −∂f/∂q̇ of its applied, elastic and quadratic-velocity forces f, and ∂(M(q) a)/∂q.
//! Analytic, by the chain rule through ω̄ = 2Ḡ(θ)θ̇ (∂ω̄/∂θ_k = 2Ḡ(e_k)θ̇, ∂ω̄/∂θ̇ = 2Ḡ),
//! ∂A/∂θ_k = 2B(θ, e_k) (A = B(θ, θ), [`super::rotation::bilinear`]), and the q_f-linear
//! invariants: ∂S_t/∂q_fj = S̄_j, ∂P_ab/∂q_fj = row j of S̄_ab,
//! ∂J_ab/∂q_fj = Ī_ab,j + Ī_ba,j + ((S̄_ab + S̄_abᵀ) q_f)_j, ∂W_kl/∂q_fj = (S̄_lk q̇_f)_j and
//! ∂W_kl/∂q̇_fj = P_lk,j. With α = 2Ḡa_θ, b = Aᵀa_R and y = S_t × b + I_θθ α + m_ωf a_f the
//! inertia force is M a = [m a_R + A(S̄a_f − S_t × α); 2Ḡᵀy; S̄ᵀb + m_ωfᵀα + M_ff a_f].
//! Written here by hand.

use super::ffr::ModalBody;
use super::rotation::{bilinear, g_bar, skew};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector4};

fn column3(m: &DMatrix<f64>, j: usize) -> Vector3<f64> {
    Vector3::new(m[(0, j)], m[(1, j)], m[(2, j)])
}

fn vector3(v: &DVector<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn set_column(
    m: &mut DMatrix<f64>,
    c: usize,
    r: &Vector3<f64>,
    t: &Vector4<f64>,
    f: &DVector<f64>,
) {
    m.view_mut((0, c), (3, 1)).copy_from(r);
    m.view_mut((3, c), (4, 1)).copy_from(t);
    m.view_mut((7, c), (f.len(), 1)).copy_from(f);
}

/// The (a, b) pairs of the rows of m_ωf.
const CROSS_PAIRS: [(usize, usize); 3] = [(1, 2), (2, 0), (0, 1)];

impl ModalBody {
    /// ∂J/∂q_fj for every j (J = ∫ρ ūūᵀ dV).
    fn second_moment_rates(&self, qf: &DVector<f64>) -> Vec<Matrix3<f64>> {
        let sym: Vec<DVector<f64>> = (0..9)
            .map(|k| &self.s_kl[k] * qf + self.s_kl[k].tr_mul(qf))
            .collect();
        (0..self.modes())
            .map(|j| {
                Matrix3::from_fn(|a, b| {
                    self.i_kl[3 * a + b][j] + self.i_kl[3 * b + a][j] + sym[3 * a + b][j]
                })
            })
            .collect()
    }

    /// K = −∂f/∂q and D = −∂f/∂q̇ of [`ModalBody::forces`] with the same arguments.
    pub fn force_tangent(
        &self,
        q: &[f64],
        v: &[f64],
        g: &Vector3<f64>,
        torque: &Vector3<f64>,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.modes();
        let s = self.state(q);
        let t = Vector4::from_column_slice(&q[3..7]);
        let td = Vector4::from_column_slice(&v[3..7]);
        let qfd = DVector::from_column_slice(&v[7..7 + n]);
        let w = 2.0 * s.g * td;
        let st = self.first_moment_at(&s.qf);
        let sqd = vector3(&(&self.s_bar * &qfd));
        let p: Vec<DVector<f64>> = (0..9).map(|k| self.p(k / 3, k % 3, &s.qf)).collect();
        let gb = s.a.transpose() * g;
        let inertia = self.inertia_at(&s.qf);
        let wm = Matrix3::from_fn(|k, l| p[3 * l + k].dot(&qfd));
        let om = skew(&w);
        let om2 = om * om;
        let u = w.cross(&w.cross(&st)) + 2.0 * w.cross(&sqd);
        let q_w = -w.cross(&(inertia * w)) - 2.0 * (w * wm.trace() - wm * w)
            + st.cross(&gb)
            + s.a.transpose() * torque;
        let gt2 = 2.0 * s.g.transpose();
        // The forces' change along a change δω̄ of the angular velocity.
        let along_w = |dw: &Vector3<f64>| {
            let du = dw.cross(&w.cross(&st)) + w.cross(&dw.cross(&st)) + 2.0 * dw.cross(&sqd);
            let dq_w = -dw.cross(&(inertia * w))
                - w.cross(&(inertia * dw))
                - 2.0 * (dw * wm.trace() - wm * dw);
            let dom = skew(dw);
            let dom2 = dom * om + om * dom;
            let mut dq_f = DVector::zeros(n);
            for k in 0..3 {
                for l in 0..3 {
                    dq_f -= &p[3 * l + k] * dom2[(k, l)];
                    if dom[(k, l)] != 0.0 {
                        dq_f -= (&self.s_kl[3 * k + l] * &qfd) * (2.0 * dom[(k, l)]);
                    }
                }
            }
            (-s.a * du, dq_w, dq_f)
        };
        let size = 7 + n;
        let (mut df_dq, mut df_dv) = (DMatrix::zeros(size, size), DMatrix::zeros(size, size));
        for k in 0..4 {
            let e = Vector4::ith(k, 1.0);
            let (ak, ge) = (2.0 * bilinear(&t, &e), g_bar(&e));
            let (r, mut dq_w, mut dq_f) = along_w(&(2.0 * ge * td));
            let dgb = ak.transpose() * g;
            dq_w += st.cross(&dgb) + ak.transpose() * torque;
            dq_f += self
                .s_bar
                .tr_mul(&DVector::from_column_slice(dgb.as_slice()));
            let dq_t = 2.0 * ge.transpose() * q_w + gt2 * dq_w;
            set_column(&mut df_dq, 3 + k, &(r - ak * u), &dq_t, &dq_f);
            let (r, dq_w, dq_f) = along_w(&(2.0 * s.g.column(k)));
            set_column(&mut df_dv, 3 + k, &r, &(gt2 * dq_w), &dq_f);
        }
        let rates = self.second_moment_rates(&s.qf);
        for j in 0..n {
            let sj = column3(&self.s_bar, j);
            // q_f.
            let ij = Matrix3::identity() * rates[j].trace() - rates[j];
            let wj = Matrix3::from_fn(|k, l| (&self.s_kl[3 * l + k] * &qfd)[j]);
            let dq_w = -w.cross(&(ij * w)) - 2.0 * (w * wj.trace() - wj * w) + sj.cross(&gb);
            let mut dq_f = -self.stiffness.column(j).into_owned();
            for k in 0..3 {
                for l in 0..3 {
                    dq_f -= self.s_kl[3 * l + k].row(j).transpose() * om2[(k, l)];
                }
            }
            let r = -s.a * w.cross(&w.cross(&sj));
            set_column(&mut df_dq, 7 + j, &r, &(gt2 * dq_w), &dq_f);
            // q̇_f.
            let wj = Matrix3::from_fn(|k, l| p[3 * l + k][j]);
            let dq_w = -2.0 * (w * wj.trace() - wj * w);
            let mut dq_f = -self.damping.column(j).into_owned();
            for k in 0..3 {
                for l in 0..3 {
                    if om[(k, l)] != 0.0 {
                        dq_f -= self.s_kl[3 * k + l].column(j) * (2.0 * om[(k, l)]);
                    }
                }
            }
            let r = -s.a * (2.0 * w.cross(&sj));
            set_column(&mut df_dv, 7 + j, &r, &(gt2 * dq_w), &dq_f);
        }
        (-df_dq, -df_dv)
    }

    /// ∂(M(q) a)/∂q at body coordinates q (module doc).
    pub fn inertia_tangent(&self, q: &[f64], a: &[f64]) -> DMatrix<f64> {
        let n = self.modes();
        let s = self.state(q);
        let t = Vector4::from_column_slice(&q[3..7]);
        let a_r = Vector3::from_column_slice(&a[..3]);
        let a_t = Vector4::from_column_slice(&a[3..7]);
        let a_f = DVector::from_column_slice(&a[7..7 + n]);
        let alpha = 2.0 * s.g * a_t;
        let b = s.a.transpose() * a_r;
        let st = self.first_moment_at(&s.qf);
        let inertia = self.inertia_at(&s.qf);
        let m_wf = self.rotation_coupling(&s.qf);
        let y = st.cross(&b) + inertia * alpha + vector3(&(&m_wf * &a_f));
        let sa = vector3(&(&self.s_bar * &a_f));
        let gt2 = 2.0 * s.g.transpose();
        let size = 7 + n;
        let mut out = DMatrix::zeros(size, size);
        for k in 0..4 {
            let e = Vector4::ith(k, 1.0);
            let (ak, ge) = (2.0 * bilinear(&t, &e), g_bar(&e));
            let da = 2.0 * ge * a_t;
            let db = ak.transpose() * a_r;
            let r = ak * (sa - st.cross(&alpha)) - s.a * st.cross(&da);
            let th = 2.0 * ge.transpose() * y + gt2 * (st.cross(&db) + inertia * da);
            let f = self
                .s_bar
                .tr_mul(&DVector::from_column_slice(db.as_slice()))
                + m_wf.tr_mul(&DVector::from_column_slice(da.as_slice()));
            set_column(&mut out, 3 + k, &r, &th, &f);
        }
        let rates = self.second_moment_rates(&s.qf);
        // (S̄_ab − S̄_ba) of each row of m_ωf.
        let cross: Vec<DMatrix<f64>> = CROSS_PAIRS
            .iter()
            .map(|&(a, b)| &self.s_kl[3 * a + b] - &self.s_kl[3 * b + a])
            .collect();
        let cross_af: Vec<DVector<f64>> = cross.iter().map(|c| c * &a_f).collect();
        for j in 0..n {
            let sj = column3(&self.s_bar, j);
            let ij = Matrix3::identity() * rates[j].trace() - rates[j];
            let dmwf_af = Vector3::new(cross_af[0][j], cross_af[1][j], cross_af[2][j]);
            let r = -s.a * sj.cross(&alpha);
            let th = gt2 * (sj.cross(&b) + ij * alpha + dmwf_af);
            let mut f = DVector::zeros(n);
            for (row, c) in cross.iter().enumerate() {
                f += c.row(j).transpose() * alpha[row];
            }
            set_column(&mut out, 7 + j, &r, &th, &f);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::ffr::tests::{point_cloud, state};
    use super::*;

    /// Force and inertia tangents against central differences (h = 1e-6; truncation and
    /// round-off stay below 1e-7 of the largest entry) on a tumbling, deforming body with
    /// stiffness, damping, gravity and a torque.
    #[test]
    fn tangents_match_finite_differences() {
        let n = 3;
        let (mut body, _) = point_cloud(n);
        body.stiffness = DMatrix::from_fn(n, n, |i, j| if i == j { 50.0 + i as f64 } else { 3.0 });
        body.damping = DMatrix::from_fn(n, n, |i, j| if i == j { 0.4 } else { 0.05 });
        let (q, v) = state(n);
        let (g, force, torque) = (
            Vector3::new(0.3, -9.81, 1.2),
            Vector3::new(1.0, 2.0, -0.5),
            Vector3::new(-0.7, 0.4, 0.9),
        );
        let a: Vec<f64> = (0..7 + n).map(|i| ((i as f64) * 0.83).cos()).collect();
        let f = |q: &[f64], v: &[f64]| DVector::from_vec(body.forces(q, v, &g, &force, &torque));
        let ma = |q: &[f64]| body.mass_matrix(q) * DVector::from_column_slice(&a);
        let (k, d) = body.force_tangent(&q, &v, &g, &torque);
        let m = body.inertia_tangent(&q, &a);
        let h = 1e-6;
        let (mut fk, mut fd, mut fm) = (k.clone(), d.clone(), m.clone());
        for c in 0..7 + n {
            let (mut qa, mut qb) = (q.clone(), q.clone());
            qa[c] += h;
            qb[c] -= h;
            let (mut va, mut vb) = (v.clone(), v.clone());
            va[c] += h;
            vb[c] -= h;
            fk.set_column(c, &(-(f(&qa, &v) - f(&qb, &v)) / (2.0 * h)));
            fd.set_column(c, &(-(f(&q, &va) - f(&q, &vb)) / (2.0 * h)));
            fm.set_column(c, &((ma(&qa) - ma(&qb)) / (2.0 * h)));
        }
        for (name, an, fdm) in [("K", &k, &fk), ("D", &d, &fd), ("inertia", &m, &fm)] {
            let scale = fdm.amax();
            assert!(scale > 1.0, "{name}: nothing to check");
            assert!((an - fdm).amax() < 1e-7 * scale, "{name}: {}", an - fdm);
        }
    }
}
