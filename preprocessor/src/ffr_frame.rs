//! FFR beam frames (thesis §5.1.1, §5.2.1): members along polylines with their cross
//! sections, meshed with the App. C.1 beam ([`icada_solver::ffr_beam`]); element (ECS) and
//! intermediate (ICS) coordinate systems with the constant transformations C̄, so T-, L- and
//! V-junctions are exact; the Boolean assembly B₁ (elements → body nodal coordinates, six
//! per node: three translations, three infinitesimal rotations in the body frame); and the
//! modes K_ff φ = ω² M_ff φ after clamping chosen nodes (dense, faer, Cholesky reduction).
//!
//! Member end and polyline points closer than `tolerance` are one node (interior mesh
//! nodes never join). A frame whose elements
//! fall apart into several connected parts is refused, naming a member of each part.
//! The project's own.

use icada_solver::ffr_beam::{
    mass_matrix, stiffness_matrix, transformation, BeamMaterial, Matrix12, Section,
};
use icada_solver::modes::{symmetric_generalized, GeneralizedError};
use nalgebra::{Matrix3, Vector3};

/// One member: a polyline, its section and how finely each segment is meshed.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    pub name: String,
    pub points: Vec<Vector3<f64>>,
    pub section: Section,
    pub elements_per_segment: usize,
    /// A vector in the plane of the section's local y axis (default: chosen from the axis).
    pub up: Option<Vector3<f64>>,
}

/// One meshed element.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameElement {
    pub member: usize,
    pub nodes: [usize; 2],
    pub length: f64,
    /// ICS (= initial ECS) axes in the body frame, columns x (along the element), y, z.
    pub axes: Matrix3<f64>,
}

/// A meshed frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub members: Vec<Member>,
    pub nodes: Vec<Vector3<f64>>,
    pub elements: Vec<FrameElement>,
    pub material: BeamMaterial,
}

/// A mode of a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameMode {
    /// Hz.
    pub frequency: f64,
    /// Six values per node (u, v, w, θx, θy, θz in the body frame), mass-normalized.
    pub shape: Vec<f64>,
}

/// Frame input and solution errors, naming the entity.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    #[error("member `{member}`: {detail}")]
    Member { member: String, detail: String },
    #[error("the frame falls apart into {parts} parts (e.g. `{first}` and `{second}` are not connected)")]
    Disconnected {
        parts: usize,
        first: String,
        second: String,
    },
    #[error("node {node} is used by no element")]
    UnusedNode { node: usize },
    #[error("{asked} modes asked but the frame has {dofs} free coordinates")]
    TooManyModes { asked: usize, dofs: usize },
    #[error("node {node} does not exist (the frame has {nodes} nodes)")]
    NoSuchNode { node: usize, nodes: usize },
    #[error("the frame's mass matrix is singular")]
    SingularMass,
    #[error("the eigenvalue solver failed")]
    Eigen,
}

fn element_axes(t: Vector3<f64>, up: Option<Vector3<f64>>) -> Option<Matrix3<f64>> {
    let x = t.try_normalize(1e-300)?;
    let seed = up.unwrap_or_else(|| {
        if x.z.abs() < 0.9 {
            Vector3::z()
        } else {
            Vector3::x()
        }
    });
    // Local y ⊥ x in the plane of x and the seed; z completes the frame.
    let z = x.cross(&seed).try_normalize(1e-9)?;
    let y = z.cross(&x);
    Some(Matrix3::from_columns(&[x, y, z]))
}

/// Meshes the members.
pub fn mesh_frame(
    members: Vec<Member>,
    material: BeamMaterial,
    tolerance: f64,
) -> Result<Frame, FrameError> {
    mesh_frame_with_nodes(Vec::new(), members, material, tolerance)
}

/// Meshes the members after the given nodes, which keep their indices (a node table's ids);
/// member points that coincide with them join them.
pub fn mesh_frame_with_nodes(
    initial: Vec<Vector3<f64>>,
    members: Vec<Member>,
    material: BeamMaterial,
    tolerance: f64,
) -> Result<Frame, FrameError> {
    let mut nodes: Vec<Vector3<f64>> = initial;
    let node_at = |p: Vector3<f64>, nodes: &mut Vec<Vector3<f64>>| -> usize {
        match nodes.iter().position(|q| (q - p).norm() <= tolerance) {
            Some(i) => i,
            None => {
                nodes.push(p);
                nodes.len() - 1
            }
        }
    };
    let mut elements = Vec::new();
    for (mi, m) in members.iter().enumerate() {
        let bad = |detail: String| FrameError::Member {
            member: m.name.clone(),
            detail,
        };
        if m.points.len() < 2 {
            return Err(bad("needs at least two points".into()));
        }
        if m.elements_per_segment == 0 {
            return Err(bad("needs at least one element per segment".into()));
        }
        for (si, w) in m.points.windows(2).enumerate() {
            let d = w[1] - w[0];
            if d.norm() <= tolerance {
                return Err(bad(format!("segment {si} has zero length")));
            }
            let axes = element_axes(d, m.up)
                .ok_or_else(|| bad(format!("segment {si} is parallel to its `up` vector")))?;
            let n = m.elements_per_segment;
            let mut prev = node_at(w[0], &mut nodes);
            for k in 1..=n {
                // Segment ends join coincident nodes; interior mesh nodes are always new, so a
                // tube passing by another member's node does not connect to it.
                let next = if k == n {
                    node_at(w[1], &mut nodes)
                } else {
                    nodes.push(w[0] + d * (k as f64 / n as f64));
                    nodes.len() - 1
                };
                elements.push(FrameElement {
                    member: mi,
                    nodes: [prev, next],
                    length: d.norm() / n as f64,
                    axes,
                });
                prev = next;
            }
        }
    }
    // Connected parts (union–find over the elements' nodes).
    let mut parent: Vec<usize> = (0..nodes.len()).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        let mut r = i;
        while p[r] != r {
            r = p[r];
        }
        let mut j = i;
        while p[j] != r {
            let next = p[j];
            p[j] = r;
            j = next;
        }
        r
    }
    for e in &elements {
        let (a, b) = (find(&mut parent, e.nodes[0]), find(&mut parent, e.nodes[1]));
        parent[a] = b;
    }
    let mut used = vec![false; nodes.len()];
    for e in &elements {
        used[e.nodes[0]] = true;
        used[e.nodes[1]] = true;
    }
    if let Some(node) = used.iter().position(|u| !u) {
        return Err(FrameError::UnusedNode { node });
    }
    let mut roots: Vec<(usize, usize)> = Vec::new();
    for e in &elements {
        let r = find(&mut parent, e.nodes[0]);
        if !roots.iter().any(|x| x.0 == r) {
            roots.push((r, e.member));
        }
    }
    if roots.len() > 1 {
        return Err(FrameError::Disconnected {
            parts: roots.len(),
            first: members[roots[0].1].name.clone(),
            second: members[roots[1].1].name.clone(),
        });
    }
    Ok(Frame {
        members,
        nodes,
        elements,
        material,
    })
}

impl Frame {
    /// Body stiffness and mass (dense, 6 per node): Σ B₁ᵀ C̄ᵀ K_e C̄ B₁.
    pub fn matrices(&self) -> (faer::Mat<f64>, faer::Mat<f64>) {
        let n = 6 * self.nodes.len();
        let mut k = faer::Mat::<f64>::zeros(n, n);
        let mut m = faer::Mat::<f64>::zeros(n, n);
        for e in &self.elements {
            let s = &self.members[e.member].section;
            let t = transformation(&e.axes);
            let ke: Matrix12 = t.transpose() * stiffness_matrix(e.length, s, &self.material) * t;
            let me: Matrix12 = t.transpose() * mass_matrix(e.length, s, self.material.density) * t;
            let dof = |a: usize| 6 * e.nodes[a / 6] + a % 6;
            for a in 0..12 {
                for b in 0..12 {
                    k[(dof(a), dof(b))] += ke[(a, b)];
                    m[(dof(a), dof(b))] += me[(a, b)];
                }
            }
        }
        (k, m)
    }

    /// Total mass (kg).
    pub fn mass(&self) -> f64 {
        self.elements
            .iter()
            .map(|e| self.members[e.member].section.area * e.length * self.material.density)
            .sum()
    }

    /// The `count` lowest modes with the six coordinates of the `clamped` nodes fixed.
    pub fn modes(&self, clamped: &[usize], count: usize) -> Result<Vec<FrameMode>, FrameError> {
        self.modes_using(clamped, count, EigenMethod::Auto)
    }

    /// As [`Frame::modes`] with the eigen solver chosen.
    pub fn modes_using(
        &self,
        clamped: &[usize],
        count: usize,
        method: EigenMethod,
    ) -> Result<Vec<FrameMode>, FrameError> {
        if let Some(&node) = clamped.iter().find(|&&c| c >= self.nodes.len()) {
            return Err(FrameError::NoSuchNode {
                node,
                nodes: self.nodes.len(),
            });
        }
        let fixed: Vec<usize> = (0..6 * self.nodes.len())
            .filter(|d| clamped.contains(&(d / 6)))
            .collect();
        self.modes_by(&fixed, count, method)
    }

    /// The `count` lowest modes of K φ = ω² M φ with the coordinates `fixed` removed
    /// (mass-normalized shapes on all 6n coordinates, zeros at the fixed ones).
    fn modes_with_fixed(
        &self,
        fixed: &[usize],
        count: usize,
    ) -> Result<Vec<FrameMode>, FrameError> {
        self.modes_by(fixed, count, EigenMethod::Auto)
    }

    fn modes_by(
        &self,
        fixed: &[usize],
        count: usize,
        method: EigenMethod,
    ) -> Result<Vec<FrameMode>, FrameError> {
        let mut is_fixed = vec![false; 6 * self.nodes.len()];
        for &d in fixed {
            if let Some(x) = is_fixed.get_mut(d) {
                *x = true;
            }
        }
        let free: Vec<usize> = (0..6 * self.nodes.len())
            .filter(|&d| !is_fixed[d])
            .collect();
        if count > free.len() {
            return Err(FrameError::TooManyModes {
                asked: count,
                dofs: free.len(),
            });
        }
        let sparse = match method {
            EigenMethod::Dense => false,
            EigenMethod::Sparse => true,
            EigenMethod::Auto => free.len() > DENSE_LIMIT,
        };
        if sparse {
            return self.sparse_modes(&free, count);
        }
        let (k, m) = self.matrices();
        let nf = free.len();
        let kf = faer::Mat::from_fn(nf, nf, |i, j| k[(free[i], free[j])]);
        let mf = faer::Mat::from_fn(nf, nf, |i, j| m[(free[i], free[j])]);
        let (values, vectors) = symmetric_generalized(&kf, &mf).map_err(|e| match e {
            GeneralizedError::SingularMass => FrameError::SingularMass,
            GeneralizedError::Eigen => FrameError::Eigen,
        })?;
        Ok((0..count)
            .map(|i| {
                let mut shape = vec![0.0; 6 * self.nodes.len()];
                for (r, &d) in free.iter().enumerate() {
                    shape[d] = vectors[(r, i)];
                }
                FrameMode {
                    frequency: values[i].max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
                    shape,
                }
            })
            .collect())
    }
}

/// Largest number of free coordinates solved densely by [`EigenMethod::Auto`]. Above it the
/// shift-invert Lanczos path is both faster and more accurate: the dense reduction's
/// explicit L⁻¹ of the mass (translational and small rotary inertias together) leaves
/// eigen-residuals near 1e-2 in the shapes on the FSAE frame, the sparse path 3e-8.
pub const DENSE_LIMIT: usize = 60;

/// The eigen solver of a frame's modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EigenMethod {
    /// Dense up to [`DENSE_LIMIT`] free coordinates, sparse shift-invert Lanczos above.
    Auto,
    Dense,
    Sparse,
}

impl Frame {
    /// Shift-invert Lanczos ([`icada_solver::lanczos`]) on the free coordinates, shifted by
    /// σ = −1 s⁻² (K − σM is positive definite even with rigid-body modes left).
    fn sparse_modes(&self, free: &[usize], count: usize) -> Result<Vec<FrameMode>, FrameError> {
        let n = 6 * self.nodes.len();
        let (k, m) = self.triplets(free);
        let (values, vectors) =
            icada_solver::lanczos::lowest_modes(free.len(), &k, &m, count, -1.0)
                .map_err(|_| FrameError::Eigen)?;
        Ok(values
            .iter()
            .zip(vectors)
            .map(|(l, v)| {
                let mut shape = vec![0.0; n];
                for (r, &d) in free.iter().enumerate() {
                    shape[d] = v[r];
                }
                FrameMode {
                    frequency: l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI),
                    shape,
                }
            })
            .collect())
    }

    /// (row, column, value) entries of K and M on the coordinates `free` (renumbered in
    /// their order).
    #[allow(clippy::type_complexity)]
    fn triplets(&self, free: &[usize]) -> (Vec<(usize, usize, f64)>, Vec<(usize, usize, f64)>) {
        let n = 6 * self.nodes.len();
        let mut index = vec![usize::MAX; n];
        for (i, &d) in free.iter().enumerate() {
            index[d] = i;
        }
        let (mut k, mut m) = (Vec::new(), Vec::new());
        for e in &self.elements {
            let s = &self.members[e.member].section;
            let t = transformation(&e.axes);
            let ke: Matrix12 = t.transpose() * stiffness_matrix(e.length, s, &self.material) * t;
            let me: Matrix12 = t.transpose() * mass_matrix(e.length, s, self.material.density) * t;
            let dof = |a: usize| index[6 * e.nodes[a / 6] + a % 6];
            for a in 0..12 {
                for b in 0..12 {
                    let (r, c) = (dof(a), dof(b));
                    if r != usize::MAX && c != usize::MAX {
                        k.push((r, c, ke[(a, b)]));
                        m.push((r, c, me[(a, b)]));
                    }
                }
            }
        }
        (k, m)
    }
}

/// A nodal displacement reference condition (NDRC, §5.4.2.2): translation `component`
/// (0 = x, 1 = y, 2 = z, body frame) of `node` is zero in the body frame; components 3–5 fix
/// the node's small rotation about x, y, z (a clamped node fixes all six, giving the body
/// frame of a cantilever).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReferenceCondition {
    pub node: usize,
    pub component: usize,
}

/// A frame reduced to `modes.len()` deformation modes under reference conditions.
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedFrame {
    /// Frequencies (Hz) and mass-normalized shapes on all 6n nodal coordinates.
    pub modes: Vec<FrameMode>,
    /// Modal damping ratio per mode (§5.4.2.2: 1 % for the first five, 5 % after).
    pub damping: Vec<f64>,
}

/// Modal damping ratios of §5.4.2.2: 1 % for the first five modes, 5 % after.
pub fn thesis_damping(count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| if i < 5 { 0.01 } else { 0.05 })
        .collect()
}

/// Reference-condition errors.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReferenceError {
    #[error("reference condition on node {node} component {component}: no such node or component")]
    NoSuchCoordinate { node: usize, component: usize },
    #[error("reference condition on node {node} component {component} is given twice")]
    Duplicate { node: usize, component: usize },
    #[error("the reference conditions leave {free} rigid-body motion(s) of the frame free (they restrain {rank} of 6)")]
    RigidMotionLeft { free: usize, rank: usize },
    #[error("{count} reference conditions over-constrain the frame: six independent ones remove the rigid-body motion, the other {extra} would restrain its deformation")]
    OverConstrained { count: usize, extra: usize },
    #[error(transparent)]
    Frame(#[from] FrameError),
}

impl Frame {
    /// Rank of the reference conditions against the six rigid-body motions (translations and
    /// infinitesimal rotations about the body origin): 6 when none is left free.
    pub fn reference_rank(
        &self,
        conditions: &[ReferenceCondition],
    ) -> Result<usize, ReferenceError> {
        let mut seen = Vec::new();
        for c in conditions {
            if c.node >= self.nodes.len() || c.component > 5 {
                return Err(ReferenceError::NoSuchCoordinate {
                    node: c.node,
                    component: c.component,
                });
            }
            if seen.contains(&(c.node, c.component)) {
                return Err(ReferenceError::Duplicate {
                    node: c.node,
                    component: c.component,
                });
            }
            seen.push((c.node, c.component));
        }
        // Row of C R: the constrained translation under each rigid motion.
        let rows = conditions.len();
        let scale = self.nodes.iter().map(|p| p.norm()).fold(1e-3, f64::max);
        let cr = faer::Mat::<f64>::from_fn(rows.max(1), 6, |i, j| {
            let Some(c) = conditions.get(i) else {
                return 0.0;
            };
            let p = self.nodes[c.node];
            match j {
                _ if c.component > 2 => f64::from(j == c.component),
                0..=2 => f64::from(j == c.component),
                _ => {
                    let mut axis = Vector3::zeros();
                    axis[j - 3] = 1.0;
                    axis.cross(&p)[c.component] / scale
                }
            }
        });
        let svd = cr.svd().map_err(|_| FrameError::Eigen)?;
        let s = svd.S();
        let smax = (0..s.dim()).map(|i| s[i]).fold(0.0, f64::max);
        Ok((0..s.dim())
            .filter(|&i| s[i] > 1e-9 * smax.max(1e-300))
            .count())
    }

    /// Exactly six independent conditions: fewer leave rigid-body motion, more restrain the
    /// deformation (refused unless `restraining`).
    fn check_reference(
        &self,
        conditions: &[ReferenceCondition],
        restraining: bool,
    ) -> Result<(), ReferenceError> {
        let rank = self.reference_rank(conditions)?;
        if rank < 6 {
            return Err(ReferenceError::RigidMotionLeft {
                free: 6 - rank,
                rank,
            });
        }
        if conditions.len() > 6 && !restraining {
            return Err(ReferenceError::OverConstrained {
                count: conditions.len(),
                extra: conditions.len() - 6,
            });
        }
        Ok(())
    }

    /// Component-mode reduction under NDRC: K_ff φ = ω² M_ff φ on the coordinates the
    /// conditions leave, keeping the `count` lowest modes.
    pub fn reduce(
        &self,
        conditions: &[ReferenceCondition],
        count: usize,
    ) -> Result<ReducedFrame, ReferenceError> {
        self.reduce_restraining(conditions, count, false)
    }

    /// As [`Frame::reduce`]; with `restraining`, more than six conditions are taken as they
    /// are: the extra ones hold the deformation at their nodes (the thesis's chassis, whose
    /// x, y, z are fixed at all eight suspension mounts, §5.4.2.2), so the modes are
    /// fixed-interface modes and loads at those nodes reach the frame's deformation only
    /// through its inertia.
    pub fn reduce_restraining(
        &self,
        conditions: &[ReferenceCondition],
        count: usize,
        restraining: bool,
    ) -> Result<ReducedFrame, ReferenceError> {
        self.check_reference(conditions, restraining)?;
        let fixed: Vec<usize> = conditions
            .iter()
            .map(|c| 6 * c.node + c.component)
            .collect();
        let modes = self.modes_with_fixed(&fixed, count)?;
        let damping = thesis_damping(count);
        Ok(ReducedFrame { modes, damping })
    }
}

impl Frame {
    /// Craig–Bampton reduction under NDRC: `count` fixed-interface normal modes (the
    /// `interface` nodes' six coordinates held as well as the reference conditions) and one
    /// static constraint mode per interface coordinate left free by the conditions,
    /// ψ_b = [−K_ii⁻¹ K_ib e_b; e_b] (K_ii by faer's sparse Cholesky). The basis is neither
    /// M- nor K-orthogonal; [`Frame::modal_body`] projects K and M on it. The damping ratios
    /// apply to the reduced body's own modes (1 % for five, 5 % after).
    pub fn reduce_craig_bampton(
        &self,
        conditions: &[ReferenceCondition],
        interface: &[usize],
        count: usize,
    ) -> Result<ReducedFrame, ReferenceError> {
        use faer::linalg::solvers::SolveCore;
        self.check_reference(conditions, false)?;
        if let Some(&node) = interface.iter().find(|&&i| i >= self.nodes.len()) {
            return Err(FrameError::NoSuchNode {
                node,
                nodes: self.nodes.len(),
            }
            .into());
        }
        let n = 6 * self.nodes.len();
        let mut reference = vec![false; n];
        for c in conditions {
            reference[6 * c.node + c.component] = true;
        }
        let mut boundary: Vec<usize> = interface
            .iter()
            .flat_map(|&i| (0..6).map(move |c| 6 * i + c))
            .filter(|&d| !reference[d])
            .collect();
        boundary.sort_unstable();
        boundary.dedup();
        let held: Vec<usize> = (0..n)
            .filter(|&d| reference[d] || boundary.binary_search(&d).is_ok())
            .collect();
        let mut modes = self.modes_with_fixed(&held, count)?;
        // Static modes: K_ii x = −K_ib e_b on the interior coordinates.
        let interior: Vec<usize> = (0..n)
            .filter(|&d| !reference[d] && boundary.binary_search(&d).is_err())
            .collect();
        let mut at = vec![usize::MAX; n];
        for (i, &d) in interior.iter().enumerate() {
            at[d] = i;
        }
        let (k_ii, _) = self.triplets(&interior);
        let lower: Vec<faer::sparse::Triplet<usize, usize, f64>> = k_ii
            .iter()
            .filter(|e| e.0 >= e.1)
            .map(|&(r, c, v)| faer::sparse::Triplet::new(r, c, v))
            .collect();
        let ni = interior.len();
        let kmat = faer::sparse::SparseColMat::try_new_from_triplets(ni, ni, &lower)
            .map_err(|_| FrameError::Eigen)?;
        let llt = kmat
            .sp_cholesky(faer::Side::Lower)
            .map_err(|_| FrameError::SingularMass)?;
        // K_ib columns from the full assembly.
        let (k_full, _) = self.triplets(&(0..n).collect::<Vec<_>>());
        for &b in &boundary {
            let mut rhs = vec![0.0; ni];
            for &(r, c, v) in &k_full {
                if c == b && at[r] != usize::MAX {
                    rhs[at[r]] -= v;
                }
            }
            llt.solve_in_place_with_conj(
                faer::Conj::No,
                faer::MatMut::from_column_major_slice_mut(&mut rhs, ni, 1),
            );
            let mut shape = vec![0.0; n];
            for (i, &d) in interior.iter().enumerate() {
                shape[d] = rhs[i];
            }
            shape[b] = 1.0;
            modes.push(FrameMode {
                frequency: f64::NAN,
                shape,
            });
        }
        let damping = thesis_damping(modes.len());
        Ok(ReducedFrame { modes, damping })
    }

    /// Mean-axis (Tisserand) reference conditions: the body frame follows the mean motion,
    /// ∫ρ u_f dV = 0 and ∫ρ ū × u_f dV = 0 to first order, which the free–free elastic
    /// modes satisfy by their mass-orthogonality to the six rigid-body modes. Keeps the
    /// `count` lowest of them (so S̄ = 0 and the linear part of m_ωf vanishes).
    pub fn reduce_mean_axis(&self, count: usize) -> Result<ReducedFrame, ReferenceError> {
        let elastic = 6 * self.nodes.len() - 6;
        if count > elastic {
            return Err(FrameError::TooManyModes {
                asked: count,
                dofs: elastic,
            }
            .into());
        }
        let all = self.modes_with_fixed(&[], count + 6)?;
        let modes: Vec<FrameMode> = all.into_iter().skip(6).collect();
        let damping = thesis_damping(count);
        Ok(ReducedFrame { modes, damping })
    }
}

/// The inertia invariants of an FFR body with deformation modes Φ (thesis eq. 46, Shabana's
/// Dynamics of Multibody Systems §5): with ū = ū₀ + N q_n the body-frame position of a point
/// (N = C S C̄ B₁ per element, q_n = Φ p_f),
/// m = ∫ρ dV, first moment ∫ρ ū₀ dV, second moment J₀ = ∫ρ ū₀ ū₀ᵀ dV (so the inertia tensor
/// is tr(J₀) 1 − J₀), S̄ = ∫ρ N Φ dV (3 × N), S̄_kl = ∫ρ (NΦ)_kᵀ (NΦ)_l dV (N × N) and
/// Ī_kl = ∫ρ ū₀_k (NΦ)_l dV (1 × N). They assemble M_rr, M_rf and M_ff and the quadratic
/// velocity vector Q_v once, in the preprocessor. Section integrals are exact (A, I_y, I_z
/// about principal centroidal axes); the length by 6-point Gauss.
#[derive(Debug, Clone, PartialEq)]
pub struct Invariants {
    pub mass: f64,
    pub first_moment: Vector3<f64>,
    pub second_moment: Matrix3<f64>,
    /// 3 × N.
    pub s_bar: nalgebra::DMatrix<f64>,
    /// S̄_kl, k, l ∈ 0..3, each N × N.
    pub s_kl: [[nalgebra::DMatrix<f64>; 3]; 3],
    /// Ī_kl, each of length N.
    pub i_kl: [[nalgebra::DVector<f64>; 3]; 3],
}

impl Invariants {
    /// Inertia tensor about the body origin, tr(J₀) 1 − J₀ (kg m²).
    pub fn inertia(&self) -> Matrix3<f64> {
        Matrix3::identity() * self.second_moment.trace() - self.second_moment
    }

    /// M_ff = S̄₁₁ + S̄₂₂ + S̄₃₃.
    pub fn modal_mass(&self) -> nalgebra::DMatrix<f64> {
        &self.s_kl[0][0] + &self.s_kl[1][1] + &self.s_kl[2][2]
    }
}

impl Frame {
    /// The inertia invariants for the modes of `reduced`.
    pub fn invariants(&self, reduced: &ReducedFrame) -> Invariants {
        use nalgebra::{DMatrix, DVector, SMatrix};
        let nm = reduced.modes.len();
        let phi = DMatrix::from_fn(6 * self.nodes.len(), nm, |r, c| reduced.modes[c].shape[r]);
        let zero_m = || DMatrix::<f64>::zeros(nm, nm);
        let zero_v = || DVector::<f64>::zeros(nm);
        let mut inv = Invariants {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            second_moment: Matrix3::zeros(),
            s_bar: DMatrix::zeros(3, nm),
            s_kl: std::array::from_fn(|_| std::array::from_fn(|_| zero_m())),
            i_kl: std::array::from_fn(|_| std::array::from_fn(|_| zero_v())),
        };
        let rho = self.material.density;
        for e in &self.elements {
            let sec = &self.members[e.member].section;
            let l = e.length;
            let c = e.axes;
            let cbar = transformation(&c);
            // Φ rows of the element's 12 coordinates.
            let dofs: Vec<usize> = (0..12).map(|a| 6 * e.nodes[a / 6] + a % 6).collect();
            let phi_e = DMatrix::from_fn(12, nm, |r, k| phi[(dofs[r], k)]);
            let (b, cz) = (c.column(1).into_owned(), c.column(2).into_owned());
            let start = self.nodes[e.nodes[0]];
            for (xi, w) in icada_solver::quadrature::gauss_legendre(6, 0.0, 1.0) {
                let wl = rho * l * w;
                let [s0, se, sz] = icada_solver::ffr_beam::shape_parts(xi, l);
                let to_modes = |s: SMatrix<f64, 3, 12>| -> DMatrix<f64> {
                    let n: SMatrix<f64, 3, 12> = c * s * cbar;
                    DMatrix::from_fn(3, 12, |r, q| n[(r, q)]) * &phi_e
                };
                let (n0, ne, nz) = (to_modes(s0), to_modes(se), to_modes(sz));
                let a = start + c.column(0) * (xi * l);
                inv.mass += wl * sec.area;
                inv.first_moment += a * (wl * sec.area);
                inv.second_moment += (a * a.transpose() * sec.area
                    + b * b.transpose() * sec.iz
                    + cz * cz.transpose() * sec.iy)
                    * wl;
                inv.s_bar += &n0 * (wl * sec.area);
                for k in 0..3 {
                    for m in 0..3 {
                        let (rk0, rm0) = (n0.row(k), n0.row(m));
                        let (rke, rme) = (ne.row(k), ne.row(m));
                        let (rkz, rmz) = (nz.row(k), nz.row(m));
                        inv.s_kl[k][m] += (rk0.transpose() * rm0 * sec.area
                            + rke.transpose() * rme * (sec.iz / (l * l))
                            + rkz.transpose() * rmz * (sec.iy / (l * l)))
                            * wl;
                        inv.i_kl[k][m] += (rm0.transpose() * (a[k] * sec.area)
                            + rme.transpose() * (b[k] * sec.iz / l)
                            + rmz.transpose() * (cz[k] * sec.iy / l))
                            * wl;
                    }
                }
            }
        }
        inv
    }
}

impl Frame {
    /// The solver's FFR body for the modes of `reduced`: the invariants, K_ff = ΦᵀKΦ
    /// (diag(ω²) for mass-normalized modes), D_ff from the damping ratios of the reduced
    /// body's own modes (diag(2ζω) for mass-normalized modes), every mesh node's modal
    /// translation Φ_t and rotation Φ_r, and each element's axial stress
    /// σ = E e_xᵀ(u_b − u_a)/L per modal coordinate.
    pub fn modal_body(&self, reduced: &ReducedFrame) -> icada_solver::multibody::ffr::ModalBody {
        use icada_solver::multibody::ffr::{ElementStress, ModalBody, ModalNode};
        use nalgebra::{DMatrix, DVector};
        let inv = self.invariants(reduced);
        let nm = reduced.modes.len();
        let shape = |row: usize, k: usize| reduced.modes[k].shape[row];
        // K_ff = Φᵀ K Φ; the reduced body's own modes X (XᵀM_ffX = 1, XᵀK_ffX = Ω²) carry
        // the damping: D_ff = M_ff X diag(2ζω) Xᵀ M_ff.
        let n = 6 * self.nodes.len();
        let (k_all, _) = self.triplets(&(0..n).collect::<Vec<_>>());
        let mut k_phi = DMatrix::<f64>::zeros(n, nm);
        for &(r, c, v) in &k_all {
            for j in 0..nm {
                k_phi[(r, j)] += v * shape(c, j);
            }
        }
        let k_ff = DMatrix::from_fn(nm, nm, |i, j| {
            let v: f64 = (0..n).map(|r| shape(r, i) * k_phi[(r, j)]).sum();
            v
        });
        let k_ff = (&k_ff + k_ff.transpose()) * 0.5;
        let m_ff = inv.modal_mass();
        let to_faer = |a: &DMatrix<f64>| faer::Mat::from_fn(nm, nm, |i, j| a[(i, j)]);
        let (lambda, x) = symmetric_generalized(&to_faer(&k_ff), &to_faer(&m_ff))
            .unwrap_or_else(|_| (vec![0.0; nm], faer::Mat::identity(nm, nm)));
        let omega: Vec<f64> = lambda.iter().map(|l| l.max(0.0).sqrt()).collect();
        let x = DMatrix::from_fn(nm, nm, |i, j| x[(i, j)]);
        let zeta = DVector::from_fn(nm, |k, _| 2.0 * reduced.damping[k] * omega[k]);
        let mx = &m_ff * &x;
        let d_ff = &mx * DMatrix::from_diagonal(&zeta) * mx.transpose();
        let nodes = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, p)| ModalNode {
                name: i.to_string(),
                position: *p,
                translation: DMatrix::from_fn(3, nm, |r, k| shape(6 * i + r, k)),
                rotation: DMatrix::from_fn(3, nm, |r, k| shape(6 * i + 3 + r, k)),
            })
            .collect();
        let mut per_member = vec![0usize; self.members.len()];
        let stresses = self
            .elements
            .iter()
            .map(|e| {
                let k = per_member[e.member];
                per_member[e.member] += 1;
                let x = e.axes.column(0);
                let [a, b] = e.nodes;
                // End forces K_e C̄ u of the element under each mode (ECS): rows 4, 5 and
                // 10, 11 are the moments about y and z at its two ends.
                let section = &self.members[e.member].section;
                let end_forces =
                    stiffness_matrix(e.length, section, &self.material) * transformation(&e.axes);
                let moment = |row: usize| {
                    DVector::from_fn(nm, |m, _| {
                        (0..12)
                            .map(|d| end_forces[(row, d)] * shape(6 * e.nodes[d / 6] + d % 6, m))
                            .sum::<f64>()
                    })
                };
                ElementStress {
                    name: format!("{}.{k}", self.members[e.member].name),
                    nodes: e.nodes,
                    axial: DVector::from_fn(nm, |m, _| {
                        (0..3)
                            .map(|c| x[c] * (shape(6 * b + c, m) - shape(6 * a + c, m)))
                            .sum::<f64>()
                            * self.material.youngs_modulus
                            / e.length
                    }),
                    moments: [[moment(4), moment(5)], [moment(10), moment(11)]],
                    section: *section,
                }
            })
            .collect();
        ModalBody {
            mass: inv.mass,
            first_moment: inv.first_moment,
            second_moment: inv.second_moment,
            s_bar: inv.s_bar.clone(),
            s_kl: inv.s_kl.iter().flatten().cloned().collect(),
            i_kl: inv.i_kl.iter().flatten().cloned().collect(),
            stiffness: k_ff,
            damping: d_ff,
            frequencies: omega
                .iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .collect(),
            nodes,
            stresses,
            probes: Vec::new(),
        }
    }
}
