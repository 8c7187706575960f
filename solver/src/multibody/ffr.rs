//! Floating-frame-of-reference (FFR) bodies (thesis §5.1.1, eq. 46; Shabana, Dynamics of
//! Multibody Systems, ch. 5): coordinates q = [R (3), θ (4, Euler parameters), q_f (N)],
//! a point of the body at ū = ū₀ + S q_f in the body frame (S the mode shapes), so
//! r = R + A ū and, with ω̄ = 2Ḡθ̇ the body angular velocity (Ḡ(θ̇)θ̇ = 0 makes ω̄̇ = 2Ḡθ̈),
//!   ṙ = Ṙ − A[ū]× ω̄ + A S q̇_f.
//! From T = ½∫ρ ṙᵀṙ dV the mass matrix in (R, ω̄, q_f) is
//!   m_RR = m 1,  m_Rω = −A[S_t]×,  m_Rf = A S̄,  m_ωω = I_θθ = tr(J) 1 − J,
//!   m_ωf = ∫ρ [ū]× S dV,  m_ff = Σ_k S̄_kk,
//! with S_t = ∫ρū = ∫ρū₀ + S̄ q_f and J = ∫ρ ūūᵀ, all from the invariants m, ∫ρū₀, J₀,
//! S̄, S̄_kl = ∫ρ S_kᵀ S_l, Ī_kl = ∫ρ ū₀_k S_l (S_k row k of S): with
//! P_ab = ∫ρ ū_a S_b = Ī_ab + S̄_abᵀ q_f (an N-vector),
//! J_ab = J₀_ab + Ī_ab·q_f + Ī_ba·q_f + q_fᵀ S̄_ab q_f and column j of m_ωf is ∫ρ ū × S_j.
//! The quadratic-velocity vector (eq. 46) is −∫ρ (∂r/∂q)ᵀ a_v dV with
//! a_v = A[ω̄×(ω̄×ū) + 2ω̄×(S q̇_f)]:
//!   Q_R = −A[ω̄×(ω̄×S_t) + 2ω̄×(S̄ q̇_f)],
//!   Q_ω = −ω̄×(I_θθ ω̄) − 2(ω̄ tr W − W ω̄),  W_kl = ∫ρ (S q̇_f)_k ū_l = P_lk·q̇_f,
//!   Q_f = −Σ_kl (Ω²)_kl P_lk − 2 Σ_kl Ω_kl S̄_kl q̇_f,  Ω = [ω̄]×,
//! and on θ every ω̄ row maps through 2Ḡᵀ (M_Rθ = 2 m_Rω Ḡ, M_θθ = 4ḠᵀI_θθḠ, M_θf = 2Ḡᵀm_ωf).
//! The elastic and damping forces are −K_ff q_f − D_ff q̇_f; gravity is ∫ρ (∂r/∂q)ᵀ g dV.
//! A mesh node moves with ū = ū₀ + Φ_t q_f and turns by the small rotation Φ_r q_f, so a
//! joint frame axis there is A(ā + (Φ_r q_f) × ā). Stresses at a node: the axial stress
//! E(u_b − u_a)·x/L of each element meeting it, and its extreme-fiber bending stress from
//! the end moments K_e C̄ Φ_e q_f over the section modulus (√(M_y² + M_z²)/W for round
//! sections, |M_y|/W_y + |M_z|/W_z otherwise). Written here by hand.

use super::rotation::{g_bar, rotation, skew};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector4};
use serde::{Deserialize, Serialize};

/// A lumped mass of [`ModalBody::from_point_masses`]: m, ū₀ and its shapes S (3 × N).
pub type PointMass = (f64, Vector3<f64>, DMatrix<f64>);

/// A mesh node of an FFR body: reference position and its modal translation and rotation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalNode {
    /// Node label (mesh node index, or a table's node id).
    pub name: String,
    /// ū₀ in the body frame (m).
    pub position: Vector3<f64>,
    /// Φ_t: body-frame translation per unit modal coordinate (3 × N).
    #[serde(with = "crate::dense_serde::matrix")]
    pub translation: DMatrix<f64>,
    /// Φ_r: body-frame small rotation per unit modal coordinate (3 × N).
    #[serde(with = "crate::dense_serde::matrix")]
    pub rotation: DMatrix<f64>,
}

/// Axial stress recovery of one beam element: σ = E (u_b − u_a)·e/L = s·q_f.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ElementStress {
    /// Element label (member and index).
    pub name: String,
    /// The element's end nodes (indices into [`ModalBody::nodes`]).
    pub nodes: [usize; 2],
    /// s (Pa per unit modal coordinate), length N.
    pub axial: DVector<f64>,
    /// Bending moments (N m per unit modal coordinate) about the element's y and z axes at
    /// its first and second node, [[M_y, M_z] at nodes[0], [M_y, M_z] at nodes[1]]: the
    /// end forces K_e C̄ Φ_e of the App. C.1 stiffness (without the fixed-end moments of loads
    /// between the nodes).
    pub moments: [[DVector<f64>; 2]; 2],
    /// The section, for the extreme-fiber stress.
    pub section: crate::ffr_beam::Section,
}

/// A probe at a mesh node: its deformation and the axial and bending stresses of the elements
/// meeting it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModalProbe {
    pub name: String,
    pub node: usize,
    /// Elements (indices into [`ModalBody::stresses`]) that meet at the node.
    pub elements: Vec<usize>,
}

/// What a probe reads at one instant.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeReading {
    /// World position (m).
    pub position: [f64; 3],
    /// Deformation Φ_t q_f in the body frame (m).
    pub deformation: [f64; 3],
    /// (element, axial stress (Pa)) of each element meeting the node.
    pub axial_stress: Vec<(String, f64)>,
    /// (element, extreme-fiber bending stress (Pa)) of each element meeting the node, at the
    /// node.
    pub bending_stress: Vec<(String, f64)>,
    /// (element, |axial| + bending stress (Pa)): the largest normal stress in the section.
    pub max_normal_stress: Vec<(String, f64)>,
}

/// The reduced (modal) description of a flexible body: the inertia invariants, modal
/// stiffness and damping, and the nodes joints and probes attach to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "super::ffr_check::ModalBodyData")]
pub struct ModalBody {
    pub mass: f64,
    /// ∫ρ ū₀ dV (kg m).
    pub first_moment: Vector3<f64>,
    /// J₀ = ∫ρ ū₀ ū₀ᵀ dV (kg m²).
    pub second_moment: Matrix3<f64>,
    /// S̄ = ∫ρ S dV (3 × N).
    #[serde(with = "crate::dense_serde::matrix")]
    pub s_bar: DMatrix<f64>,
    /// S̄_kl, row-major k·3 + l, each N × N.
    #[serde(with = "crate::dense_serde::matrices")]
    pub s_kl: Vec<DMatrix<f64>>,
    /// Ī_kl, row-major k·3 + l, each of length N.
    pub i_kl: Vec<DVector<f64>>,
    /// K_ff (N × N).
    #[serde(with = "crate::dense_serde::matrix")]
    pub stiffness: DMatrix<f64>,
    /// D_ff (N × N).
    #[serde(with = "crate::dense_serde::matrix")]
    pub damping: DMatrix<f64>,
    /// Mode frequencies (Hz), for reports.
    pub frequencies: Vec<f64>,
    pub nodes: Vec<ModalNode>,
    pub stresses: Vec<ElementStress>,
    #[serde(default)]
    pub probes: Vec<ModalProbe>,
}

/// The FFR body's state pieces.
pub(super) struct State {
    pub(super) a: Matrix3<f64>,
    pub(super) g: nalgebra::Matrix3x4<f64>,
    pub(super) qf: DVector<f64>,
}

impl ModalBody {
    /// A body of lumped masses m_p at ū₀_p that move with shapes S_p (3 × N): the invariants
    /// are the sums m = Σm_p, ∫ρū₀ = Σm_p ū₀_p, S̄_kl = Σm_p S_p,kᵀ S_p,l, … (no nodes).
    pub fn from_point_masses(
        points: &[PointMass],
        stiffness: DMatrix<f64>,
        damping: DMatrix<f64>,
    ) -> ModalBody {
        let n = stiffness.nrows();
        let mut b = ModalBody {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            second_moment: Matrix3::zeros(),
            s_bar: DMatrix::zeros(3, n),
            s_kl: vec![DMatrix::zeros(n, n); 9],
            i_kl: vec![DVector::zeros(n); 9],
            stiffness,
            damping,
            frequencies: vec![0.0; n],
            nodes: vec![],
            stresses: vec![],
            probes: vec![],
        };
        for (m, u, s) in points {
            b.mass += m;
            b.first_moment += u * *m;
            b.second_moment += u * u.transpose() * *m;
            b.s_bar += s * *m;
            for k in 0..3 {
                for l in 0..3 {
                    b.s_kl[3 * k + l] += s.row(k).transpose() * s.row(l) * *m;
                    b.i_kl[3 * k + l] += s.row(l).transpose() * (u[k] * m);
                }
            }
        }
        b
    }

    /// Number of modal coordinates N.
    pub fn modes(&self) -> usize {
        self.s_bar.ncols()
    }

    pub(super) fn state(&self, q: &[f64]) -> State {
        let t = Vector4::from_column_slice(&q[3..7]);
        State {
            a: rotation(&t),
            g: g_bar(&t),
            qf: DVector::from_column_slice(&q[7..7 + self.modes()]),
        }
    }

    /// P_ab = ∫ρ ū_a S_b dV = Ī_ab + S̄_abᵀ q_f.
    pub(super) fn p(&self, a: usize, b: usize, qf: &DVector<f64>) -> DVector<f64> {
        &self.i_kl[3 * a + b] + self.s_kl[3 * a + b].tr_mul(qf)
    }

    /// S_t = ∫ρ ū dV.
    pub(super) fn first_moment_at(&self, qf: &DVector<f64>) -> Vector3<f64> {
        let sq = &self.s_bar * qf;
        self.first_moment + Vector3::new(sq[0], sq[1], sq[2])
    }

    /// I_θθ = tr(J) 1 − J, J = ∫ρ ūūᵀ dV.
    pub(super) fn inertia_at(&self, qf: &DVector<f64>) -> Matrix3<f64> {
        let mut j = self.second_moment;
        for a in 0..3 {
            for b in 0..3 {
                j[(a, b)] += self.i_kl[3 * a + b].dot(qf)
                    + self.i_kl[3 * b + a].dot(qf)
                    + qf.dot(&(&self.s_kl[3 * a + b] * qf));
            }
        }
        Matrix3::identity() * j.trace() - j
    }

    /// m_ωf = ∫ρ [ū]× S dV (3 × N).
    pub(super) fn rotation_coupling(&self, qf: &DVector<f64>) -> DMatrix<f64> {
        let n = self.modes();
        let mut m = DMatrix::zeros(3, n);
        for (row, (a, b)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
            let r = self.p(a, b, qf) - self.p(b, a, qf);
            m.row_mut(row).copy_from(&r.transpose());
        }
        m
    }

    /// M_ff = Σ_k S̄_kk.
    pub fn modal_mass(&self) -> DMatrix<f64> {
        &self.s_kl[0] + &self.s_kl[4] + &self.s_kl[8]
    }

    /// The (7 + N)² mass matrix at body coordinates q = [R, θ, q_f].
    pub fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let n = self.modes();
        let s = self.state(q);
        let st = self.first_moment_at(&s.qf);
        let mut m = DMatrix::zeros(7 + n, 7 + n);
        for i in 0..3 {
            m[(i, i)] = self.mass;
        }
        let m_rt = -s.a * skew(&st) * (2.0 * s.g);
        let m_rf = s.a * &self.s_bar;
        let m_tt = 4.0 * s.g.transpose() * self.inertia_at(&s.qf) * s.g;
        let gt2 = DMatrix::from_fn(4, 3, |r, c| 2.0 * s.g[(c, r)]);
        let m_tf = &gt2 * self.rotation_coupling(&s.qf);
        m.view_mut((0, 3), (3, 4)).copy_from(&m_rt);
        m.view_mut((3, 0), (4, 3)).copy_from(&m_rt.transpose());
        m.view_mut((3, 3), (4, 4)).copy_from(&m_tt);
        m.view_mut((0, 7), (3, n)).copy_from(&m_rf);
        m.view_mut((7, 0), (n, 3)).copy_from(&m_rf.transpose());
        m.view_mut((3, 7), (4, n)).copy_from(&m_tf);
        m.view_mut((7, 3), (n, 4)).copy_from(&m_tf.transpose());
        m.view_mut((7, 7), (n, n)).copy_from(&self.modal_mass());
        m
    }

    /// Forces on [R, θ, q_f] at body coordinates q and rates v: the quadratic-velocity
    /// vector, the elastic and damping forces, gravity `g`, and a force `force` (world) at the
    /// frame origin with a torque `torque` (world).
    pub fn forces(
        &self,
        q: &[f64],
        v: &[f64],
        g: &Vector3<f64>,
        force: &Vector3<f64>,
        torque: &Vector3<f64>,
    ) -> Vec<f64> {
        let n = self.modes();
        let s = self.state(q);
        let td = Vector4::from_column_slice(&v[3..7]);
        let qfd = DVector::from_column_slice(&v[7..7 + n]);
        let w = 2.0 * s.g * td;
        let st = self.first_moment_at(&s.qf);
        let sq = &self.s_bar * &qfd;
        let sqd = Vector3::new(sq[0], sq[1], sq[2]);
        let p: Vec<DVector<f64>> = (0..9).map(|k| self.p(k / 3, k % 3, &s.qf)).collect();
        let gb = s.a.transpose() * g;
        // R.
        let q_r = -s.a * (w.cross(&w.cross(&st)) + 2.0 * w.cross(&sqd)) + self.mass * g + force;
        // ω̄.
        let inertia = self.inertia_at(&s.qf);
        let wm = Matrix3::from_fn(|k, l| p[3 * l + k].dot(&qfd));
        let q_w = -w.cross(&(inertia * w)) - 2.0 * (w * wm.trace() - wm * w)
            + st.cross(&gb)
            + s.a.transpose() * torque;
        let q_t = 2.0 * s.g.transpose() * q_w;
        // q_f.
        let om = skew(&w);
        let om2 = om * om;
        let mut q_f = -(&self.stiffness * &s.qf) - &self.damping * &qfd;
        for k in 0..3 {
            for l in 0..3 {
                q_f -= &p[3 * l + k] * om2[(k, l)];
                if om[(k, l)] != 0.0 {
                    q_f -= (&self.s_kl[3 * k + l] * &qfd) * (2.0 * om[(k, l)]);
                }
            }
        }
        let sg = self
            .s_bar
            .tr_mul(&DVector::from_column_slice(gb.as_slice()));
        q_f += sg;
        let mut out = Vec::with_capacity(7 + n);
        out.extend_from_slice(q_r.as_slice());
        out.extend_from_slice(q_t.as_slice());
        out.extend(q_f.iter());
        out
    }

    /// Kinetic energy ½ vᵀ M(q) v (J).
    pub fn kinetic_energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let vv = DVector::from_column_slice(&v[..7 + self.modes()]);
        0.5 * vv.dot(&(self.mass_matrix(q) * &vv))
    }

    /// Strain energy ½ q_fᵀ K_ff q_f (J).
    pub fn strain_energy(&self, q: &[f64]) -> f64 {
        let qf = DVector::from_column_slice(&q[7..7 + self.modes()]);
        0.5 * qf.dot(&(&self.stiffness * &qf))
    }

    /// World centre of mass R + A S_t/m.
    pub fn centre_of_mass(&self, q: &[f64]) -> Vector3<f64> {
        let s = self.state(q);
        Vector3::from_column_slice(&q[..3]) + s.a * self.first_moment_at(&s.qf) / self.mass
    }

    /// Angular momentum about the centre of mass, world frame:
    /// ∫ρ (r − r_c) × ṙ dV = h_R − m (r_c − R) × v_c with
    /// h_R = A[S_t × AᵀṘ + I_θθ ω̄ + m_ωf q̇_f] the momentum about R.
    pub fn angular_momentum(&self, q: &[f64], v: &[f64]) -> Vector3<f64> {
        let n = self.modes();
        let s = self.state(q);
        let td = Vector4::from_column_slice(&v[3..7]);
        let qfd = DVector::from_column_slice(&v[7..7 + n]);
        let w = 2.0 * s.g * td;
        let rd = Vector3::from_column_slice(&v[..3]);
        let st = self.first_moment_at(&s.qf);
        let cf = self.rotation_coupling(&s.qf) * &qfd;
        let h_r = s.a
            * (st.cross(&(s.a.transpose() * rd))
                + self.inertia_at(&s.qf) * w
                + Vector3::new(cf[0], cf[1], cf[2]));
        // Linear momentum: the first block row of M times v.
        let m = self.mass_matrix(q);
        let vv = DVector::from_column_slice(&v[..7 + n]);
        let p = m.rows(0, 3) * vv;
        let p = Vector3::new(p[0], p[1], p[2]);
        let offset = s.a * st / self.mass;
        h_r - offset.cross(&p)
    }

    /// Node `k`'s world position R + A(ū₀ + Φ_t q_f).
    pub fn node_position(&self, k: usize, q: &[f64]) -> Vector3<f64> {
        let s = self.state(q);
        let nd = &self.nodes[k];
        let u = &nd.translation * &s.qf;
        Vector3::from_column_slice(&q[..3]) + s.a * (nd.position + Vector3::new(u[0], u[1], u[2]))
    }

    /// Node `k`'s deformation Φ_t q_f in the body frame.
    pub fn node_deformation(&self, k: usize, q: &[f64]) -> Vector3<f64> {
        let qf = DVector::from_column_slice(&q[7..7 + self.modes()]);
        let u = &self.nodes[k].translation * qf;
        Vector3::new(u[0], u[1], u[2])
    }

    /// A probe at body node `node`, reading the elements that meet there.
    pub fn probe_at(&self, name: &str, node: usize) -> ModalProbe {
        ModalProbe {
            name: name.to_string(),
            node,
            elements: (0..self.stresses.len())
                .filter(|&e| self.stresses[e].nodes.contains(&node))
                .collect(),
        }
    }

    /// Probe `k`'s reading at body coordinates q.
    pub fn read_probe(&self, k: usize, q: &[f64]) -> ProbeReading {
        let p = &self.probes[k];
        let x = self.node_position(p.node, q);
        let d = self.node_deformation(p.node, q);
        ProbeReading {
            position: [x[0], x[1], x[2]],
            deformation: [d[0], d[1], d[2]],
            axial_stress: p
                .elements
                .iter()
                .map(|&e| (self.stresses[e].name.clone(), self.axial_stress(e, q)))
                .collect(),
            bending_stress: p
                .elements
                .iter()
                .map(|&e| {
                    (
                        self.stresses[e].name.clone(),
                        self.bending_stress(e, p.node, q),
                    )
                })
                .collect(),
            max_normal_stress: p
                .elements
                .iter()
                .map(|&e| {
                    let sigma = self.axial_stress(e, q).abs() + self.bending_stress(e, p.node, q);
                    (self.stresses[e].name.clone(), sigma)
                })
                .collect(),
        }
    }

    /// Axial stress of element `e` (Pa).
    pub fn axial_stress(&self, e: usize, q: &[f64]) -> f64 {
        let qf = DVector::from_column_slice(&q[7..7 + self.modes()]);
        self.stresses[e].axial.dot(&qf)
    }

    /// Extreme-fiber bending stress (Pa) of element `e` at its end on node `node`.
    pub fn bending_stress(&self, e: usize, node: usize, q: &[f64]) -> f64 {
        let qf = DVector::from_column_slice(&q[7..7 + self.modes()]);
        let st = &self.stresses[e];
        let end = usize::from(st.nodes[1] == node);
        let [my, mz] = &st.moments[end];
        st.section.bending_stress(my.dot(&qf), mz.dot(&qf))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A cloud of point masses with arbitrary "mode shapes": its invariants, and the
    /// point data for direct sums.
    pub(crate) fn point_cloud(n: usize) -> (ModalBody, Vec<PointMass>) {
        let mut pts = Vec::new();
        let mut seed = 0.37_f64;
        let mut rnd = || {
            seed = (seed * 9301.0 + 0.49297).fract();
            seed - 0.5
        };
        for _ in 0..7 {
            let m = 1.0 + rnd();
            let u = Vector3::new(rnd(), rnd(), rnd()) * 2.0;
            let s = DMatrix::from_fn(3, n, |_, _| rnd() * 0.3);
            pts.push((m, u, s));
        }
        let stiffness = DMatrix::from_diagonal(&DVector::from_fn(n, |i, _| 10.0 * (i + 1) as f64));
        let b = ModalBody::from_point_masses(&pts, stiffness, DMatrix::zeros(n, n));
        (b, pts)
    }

    /// ∂r_p/∂q (3 × (7 + N)) of a point of the cloud.
    fn point_jac(q: &[f64], u0: &Vector3<f64>, s: &DMatrix<f64>) -> DMatrix<f64> {
        let n = s.ncols();
        let t = Vector4::from_column_slice(&q[3..7]);
        let qf = DVector::from_column_slice(&q[7..7 + n]);
        let su = s * &qf;
        let u = u0 + Vector3::new(su[0], su[1], su[2]);
        let mut j = DMatrix::zeros(3, 7 + n);
        for i in 0..3 {
            j[(i, i)] = 1.0;
        }
        // On the unit sphere: −2A[ū]×Ḡ (ω̄ = 2Ḡθ̇).
        let jt = -2.0 * rotation(&t) * skew(&u) * g_bar(&t);
        j.view_mut((0, 3), (3, 4)).copy_from(&jt);
        j.view_mut((0, 7), (3, n)).copy_from(&(rotation(&t) * s));
        j
    }

    pub(crate) fn state(n: usize) -> (Vec<f64>, Vec<f64>) {
        let t = Vector4::new(0.8, 0.1, -0.3, 0.5).normalize();
        let w = Vector3::new(0.7, -1.3, 0.4);
        let td = 0.5 * g_bar(&t).transpose() * w;
        let mut q = vec![0.3, -0.2, 0.5];
        q.extend(t.iter());
        q.extend((0..n).map(|i| 0.1 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 }));
        let mut v = vec![0.4, 0.1, -0.6];
        v.extend(td.iter());
        v.extend((0..n).map(|i| 0.5 - 0.3 * i as f64));
        (q, v)
    }

    /// M = Σ m Jᵀ J and Q_v = −Σ m Jᵀ (J̇ v) of the same points summed directly.
    #[test]
    fn mass_and_quadratic_velocity_match_point_sums() {
        let n = 3;
        let (body, pts) = point_cloud(n);
        let (q, v) = state(n);
        let dim = 7 + n;
        let mut m_ref = DMatrix::zeros(dim, dim);
        let mut qv_ref = DVector::zeros(dim);
        let vv = DVector::from_column_slice(&v);
        for (m, u, s) in &pts {
            let j = point_jac(&q, u, s);
            m_ref += j.transpose() * &j * *m;
            // J̇ v by central differences along the flow.
            let h = 1e-6;
            let qa: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + h * b).collect();
            let qb: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a - h * b).collect();
            let jdv = (point_jac(&qa, u, s) - point_jac(&qb, u, s)) * &vv / (2.0 * h);
            qv_ref -= j.transpose() * jdv * *m;
        }
        let mm = body.mass_matrix(&q);
        assert!((&mm - &m_ref).amax() < 1e-12 * m_ref.amax(), "mass");
        let mut still = body.clone();
        still.stiffness.fill(0.0);
        let f = still.forces(
            &q,
            &v,
            &Vector3::zeros(),
            &Vector3::zeros(),
            &Vector3::zeros(),
        );
        let f = DVector::from_vec(f);
        let diff = &f - &qv_ref;
        assert!(diff.amax() < 1e-7 * qv_ref.amax(), "Q_v: {diff}");
        // Kinetic energy and gravity as point sums.
        let ke: f64 = pts
            .iter()
            .map(|(m, u, s)| 0.5 * m * (point_jac(&q, u, s) * &vv).norm_squared())
            .sum();
        assert!((body.kinetic_energy(&q, &v) - ke).abs() < 1e-12 * ke);
        let g = Vector3::new(0.0, -9.81, 1.0);
        let fg =
            DVector::from_vec(still.forces(&q, &v, &g, &Vector3::zeros(), &Vector3::zeros())) - &f;
        let mut fg_ref = DVector::zeros(dim);
        for (m, u, s) in &pts {
            fg_ref +=
                point_jac(&q, u, s).transpose() * DVector::from_column_slice(g.as_slice()) * *m;
        }
        let d = fg - fg_ref;
        assert!(d.amax() < 1e-10, "gravity {d}");
    }

    /// The angular momentum about the centre of mass equals the point sum.
    #[test]
    fn angular_momentum_matches_point_sum() {
        let n = 2;
        let (body, pts) = point_cloud(n);
        let (q, v) = state(n);
        let vv = DVector::from_column_slice(&v);
        let rc = body.centre_of_mass(&q);
        let mut h = Vector3::zeros();
        for (m, u, s) in &pts {
            let t = Vector4::from_column_slice(&q[3..7]);
            let su = s * DVector::from_column_slice(&q[7..]);
            let r = Vector3::from_column_slice(&q[..3])
                + rotation(&t) * (u + Vector3::new(su[0], su[1], su[2]));
            let rd = point_jac(&q, u, s) * &vv;
            h += (r - rc).cross(&Vector3::new(rd[0], rd[1], rd[2])) * *m;
        }
        assert!((body.angular_momentum(&q, &v) - h).amax() < 1e-12 * h.amax());
    }
}
