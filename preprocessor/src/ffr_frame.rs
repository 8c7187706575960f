//! FFR beam frames (thesis §5.1.1, §5.2.1): members along polylines with their cross
//! sections, meshed with the App. C.1 beam ([`icada_solver::ffr_beam`]); element (ECS) and
//! intermediate (ICS) coordinate systems with the constant transformations C̄, so T-, L- and
//! V-junctions are exact; the Boolean assembly B₁ (elements → body nodal coordinates, six
//! per node: three translations, three infinitesimal rotations in the body frame); and the
//! modes K_ff φ = ω² M_ff φ after clamping chosen nodes (dense, faer, Cholesky reduction).
//!
//! Nodes of different members closer than `tolerance` are one node. A frame whose elements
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
    #[error("{asked} modes asked but the frame has {dofs} free coordinates")]
    TooManyModes { asked: usize, dofs: usize },
    #[error("node {node} to clamp does not exist ({nodes} nodes)")]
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
    let mut nodes: Vec<Vector3<f64>> = Vec::new();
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
                let p = w[0] + d * (k as f64 / n as f64);
                let next = node_at(p, &mut nodes);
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
        if let Some(&node) = clamped.iter().find(|&&c| c >= self.nodes.len()) {
            return Err(FrameError::NoSuchNode {
                node,
                nodes: self.nodes.len(),
            });
        }
        let (k, m) = self.matrices();
        let free: Vec<usize> = (0..6 * self.nodes.len())
            .filter(|d| !clamped.contains(&(d / 6)))
            .collect();
        if count > free.len() {
            return Err(FrameError::TooManyModes {
                asked: count,
                dofs: free.len(),
            });
        }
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
