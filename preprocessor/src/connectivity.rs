//! Constant linear constraints of an ANCF mesh and their elimination (thesis §2.3, §5.2.2).
//!
//! - **Reference nodes** (§2.3): nodes with r, r_x, r_y, r_z outside any element, carrying a
//!   rigid body through the constant mass of eq. 8 (solver `Element::reference_node`), kept
//!   rigid by r_a·r_b = δ_ab (§2.3.3), which stay nonlinear in the solver.
//! - **Connections** (eq. 7): an element node k tied to reference node R,
//!   r^k − r^R − Σ_a x_a r_a^R = 0 and [r_x r_y r_z]^k − [r_x r_y r_z]^R J^{kR} = 0, with
//!   x = (J^R)⁻¹(r^k − r^R) and J^{kR} = (J^R)⁻¹ J^k from the reference configuration; a
//!   reference node tied to another one rigidly (all gradients) or by a revolute connection
//!   (position and the axis gradient shared).
//! - **Mesh connectivity** (eq. 47–54): where nodes of different meshes coincide, their
//!   body-coordinate gradients are equated, [r_x̄ r_ȳ r_z̄] J₀⁻¹ (eq. 50–51), together with
//!   the positions (eq. 52–53). Equal coordinate lines give ordinary connectivity (the
//!   rows then read e^b = e^a); different ones are a structural discontinuity, recorded
//!   with the J₀ of each side (the entries j_mn of T, eq. 47). A node lying inside another
//!   mesh's element is tied to that material point P with S(P), S_x(P) … (eq. 53–54).
//!
//! All rows are homogeneous, C_p p = 0, and hold at the reference configuration. They are
//! then eliminated ([`crate::elimination`]) or, on request, kept with multipliers.
//! Written here: the constraint construction is the thesis' method itself.

use crate::elimination::{eliminate, max_cb};
use icada_solver::elements::{Element, ElementError, ElementKind};
use icada_solver::model::{Coordinate, ElementRecord, Node, Rigidity, StructuralModel};
use icada_solver::reduction::LinearRow;
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One source of constant linear rows, for reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConstraintRecord {
    pub name: String,
    /// connection-rigid | connection-position | connection-revolute | connectivity |
    /// discontinuity | discontinuity-point
    pub kind: String,
    /// Nodes and elements involved.
    pub entities: Vec<String>,
    /// Rows in `StructuralModel::linear_rows`.
    pub rows: Range<usize>,
}

/// A detected structural discontinuity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Discontinuity {
    /// Location in the reference configuration (m).
    pub location: Vec<f64>,
    /// Largest angle between corresponding coordinate lines of the two sides (rad).
    pub angle: f64,
    /// Elements meeting there.
    pub elements: Vec<String>,
    /// The two nodes (or node and material point) joined.
    pub nodes: Vec<String>,
    /// J₀ (row-major d × d) of each side: T = diag(I, [j_mn I]) of eq. 47.
    pub jacobians: Vec<Vec<f64>>,
    /// At an element's interior material point rather than at a node.
    pub interior: bool,
}

/// Summary of the elimination.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EliminationSummary {
    pub equations: usize,
    pub rank: usize,
    /// (row, owner record name) of every redundant row.
    pub redundant: Vec<(usize, String)>,
    /// max |C_p B| (round-off when exact).
    pub max_cb: f64,
    pub eliminated: bool,
}

/// Why constraints could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConnectError {
    #[error("element `{element}` has degenerate reference gradients at node `{node}` (det J₀ = {det:.3e})")]
    Degenerate {
        element: String,
        node: String,
        det: f64,
    },
    #[error("meshes meet at node `{a}` and `{b}` with coordinate lines {angle:.3e} rad apart, but `{kind}` nodes lack a full set of gradients for a discontinuity")]
    Unsupported {
        a: String,
        b: String,
        angle: f64,
        kind: &'static str,
    },
    #[error("node `{node}` cannot be connected to a reference node: {why}")]
    NotConnectable { node: String, why: String },
    #[error("constraints are inconsistent: a row of `{row}` contradicts {others} for the clamped/prescribed coordinates (residual {residual:.3e})")]
    Inconsistent {
        row: String,
        others: String,
        residual: f64,
    },
    #[error("reference node `{name}`: {source}")]
    ReferenceNode { name: String, source: ElementError },
}

/// Mesh membership, for connectivity between meshes.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshExtent {
    pub name: String,
    pub nodes: Vec<usize>,
    pub elements: Vec<usize>,
}

/// Tolerances of the automatic connectivity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    pub position_tolerance: f64,
    pub angle_tolerance: f64,
    pub interior_points: bool,
}

fn push_row(model: &mut StructuralModel, owner: usize, entries: Vec<(usize, f64)>) {
    model.linear_rows.push(LinearRow { owner, entries });
}

/// Reference gradient matrix J (d × d, columns r_x, r_y, r_z) of a node whose vectors are
/// r and d gradients; None for other layouts.
fn node_gradients(model: &StructuralModel, node: usize) -> Option<DMatrix<f64>> {
    let d = model.dimension;
    let n = &model.nodes[node];
    if n.vectors.len() != d + 1 {
        return None;
    }
    let f = n.first_coordinate;
    Some(DMatrix::from_fn(d, d, |c, k| {
        model.reference[f + (k + 1) * d + c]
    }))
}

fn position(model: &StructuralModel, node: usize) -> Vec<f64> {
    let d = model.dimension;
    let f = model.nodes[node].first_coordinate;
    model.reference[f..f + d].to_vec()
}

fn inverse_checked(j: &DMatrix<f64>) -> Option<(f64, DMatrix<f64>)> {
    let det = j.determinant();
    let scale: f64 = j.column_iter().map(|c| c.norm()).product();
    if det.is_nan() || det.abs() <= 1e-10 * scale {
        return None;
    }
    j.clone().try_inverse().map(|inv| (det, inv))
}

/// Adds a reference node with its eq. 8 mass; returns the node index.
#[allow(clippy::too_many_arguments)]
pub fn add_reference_node(
    model: &mut StructuralModel,
    name: &str,
    position: Vector3<f64>,
    axes: Matrix3<f64>,
    mass: f64,
    centre: [f64; 3],
    inertia: [[f64; 3]; 3],
) -> Result<usize, ConnectError> {
    let mut e0 = position.as_slice().to_vec();
    for k in 0..3 {
        e0.extend(axes.column(k).iter());
    }
    let element = Element::reference_node(mass, centre, inertia, &e0).map_err(|source| {
        ConnectError::ReferenceNode {
            name: name.to_string(),
            source,
        }
    })?;
    let gyration = (inertia[0][0] + inertia[1][1] + inertia[2][2]) / (2.0 * mass);
    let size = gyration.sqrt().max(1e-3);
    let node = model.nodes.len();
    let first = model.reference.len();
    for (v, &value) in e0.iter().enumerate() {
        model.reference.push(value);
        model.coordinates.push(Coordinate {
            node,
            vector: v / 3,
            component: v % 3,
        });
        model.coordinate_scale.push(if v < 3 { 1.0 } else { size });
        model.fixed.push(false);
        model.prescribed.push(0.0);
    }
    model.nodes.push(Node {
        name: name.to_string(),
        vectors: ElementKind::ReferenceNode
            .vector_names()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        first_coordinate: first,
    });
    model.elements.push(ElementRecord {
        name: name.to_string(),
        element,
        coordinates: (first..first + 12).collect(),
    });
    Ok(node)
}

/// Which gradients of a node a connection ties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tie {
    /// Position only.
    Position,
    /// Position and all gradients.
    Rigid,
    /// Position and one gradient (1-based vector index).
    Axis(usize),
}

/// Rows of eq. 7 tying `node` to reference node `reference`; returns the row count.
pub fn connect_to_reference(
    model: &mut StructuralModel,
    owner: usize,
    reference: usize,
    node: usize,
    tie: Tie,
) -> Result<usize, ConnectError> {
    let d = model.dimension;
    let name = model.nodes[node].name.clone();
    if d != 3 {
        return Err(ConnectError::NotConnectable {
            node: name,
            why: "reference nodes need a 3-D model".to_string(),
        });
    }
    let jr = node_gradients(model, reference).expect("reference nodes carry three gradients");
    let (_, jr_inv) = inverse_checked(&jr).ok_or_else(|| ConnectError::NotConnectable {
        node: name.clone(),
        why: "the reference node's axes are degenerate".to_string(),
    })?;
    let (fr, fk) = (
        model.nodes[reference].first_coordinate,
        model.nodes[node].first_coordinate,
    );
    let dr: Vec<f64> = (0..3)
        .map(|c| model.reference[fk + c] - model.reference[fr + c])
        .collect();
    let x = &jr_inv * DMatrix::from_column_slice(3, 1, &dr);
    let start = model.linear_rows.len();
    for c in 0..3 {
        let mut entries = vec![(fk + c, 1.0), (fr + c, -1.0)];
        for a in 0..3 {
            entries.push((fr + (a + 1) * 3 + c, -x[a]));
        }
        push_row(model, owner, entries);
    }
    let gradients: Vec<usize> = match tie {
        Tie::Position => vec![],
        Tie::Axis(a) => vec![a],
        Tie::Rigid => {
            let count = model.nodes[node].vectors.len() - 1;
            if node_gradients(model, node).is_none() {
                return Err(ConnectError::NotConnectable {
                    node: name,
                    why: format!(
                        "its vectors {:?} are not r with three gradients (use kind = \"position\")",
                        model.nodes[node].vectors
                    ),
                });
            }
            (1..=count).collect()
        }
    };
    for n in gradients {
        // J^{kR} column n: the node's gradient in the reference node's material coordinates.
        let g: Vec<f64> = (0..3).map(|c| model.reference[fk + n * 3 + c]).collect();
        let jkr = &jr_inv * DMatrix::from_column_slice(3, 1, &g);
        for c in 0..3 {
            let mut entries = vec![(fk + n * 3 + c, 1.0)];
            for a in 0..3 {
                if jkr[a] != 0.0 {
                    entries.push((fr + (a + 1) * 3 + c, -jkr[a]));
                }
            }
            push_row(model, owner, entries);
        }
    }
    Ok(model.linear_rows.len() - start)
}

/// Entries of body gradient m, component c at a node with J₀⁻¹ = `h`.
fn nodal_body_gradient(
    first: usize,
    d: usize,
    h: &DMatrix<f64>,
    m: usize,
    c: usize,
    sign: f64,
) -> Vec<(usize, f64)> {
    (0..d)
        .filter(|&n| h[(n, m)] != 0.0)
        .map(|n| (first + (n + 1) * d + c, sign * h[(n, m)]))
        .collect()
}

fn largest_angle(a: &DMatrix<f64>, b: &DMatrix<f64>) -> (f64, f64) {
    let mut angle: f64 = 0.0;
    let mut stretch: f64 = 0.0;
    for k in 0..a.ncols() {
        let (ca, cb) = (a.column(k), b.column(k));
        let cos = (ca.dot(&cb) / (ca.norm() * cb.norm())).clamp(-1.0, 1.0);
        angle = angle.max(cos.acos());
        stretch = stretch.max((ca.norm() - cb.norm()).abs() / ca.norm());
    }
    (angle, stretch)
}

/// Finds where meshes meet and emits connectivity and discontinuity rows.
pub fn connect_meshes(
    model: &mut StructuralModel,
    meshes: &[MeshExtent],
    options: &Options,
    records: &mut Vec<ConstraintRecord>,
    discontinuities: &mut Vec<Discontinuity>,
) -> Result<(), ConnectError> {
    let d = model.dimension;
    let tol = options.position_tolerance;
    let mut mesh_of = vec![usize::MAX; model.nodes.len()];
    for (m, mesh) in meshes.iter().enumerate() {
        for &n in &mesh.nodes {
            mesh_of[n] = m;
        }
    }
    let mut candidates: Vec<usize> = (0..model.nodes.len())
        .filter(|&n| mesh_of[n] != usize::MAX)
        .collect();
    candidates.sort_by(|&a, &b| {
        position(model, a)[0]
            .total_cmp(&position(model, b)[0])
            .then(a.cmp(&b))
    });
    // Union of coincident nodes of different meshes (sweep along x).
    let mut master: Vec<usize> = (0..model.nodes.len()).collect();
    fn find(master: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while master[r] != r {
            r = master[r];
        }
        master[x] = r;
        r
    }
    for (i, &a) in candidates.iter().enumerate() {
        let pa = position(model, a);
        for &b in &candidates[i + 1..] {
            let pb = position(model, b);
            if pb[0] - pa[0] > tol {
                break;
            }
            if mesh_of[a] == mesh_of[b] {
                continue;
            }
            let dist = pa
                .iter()
                .zip(&pb)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt();
            if dist <= tol {
                let (ra, rb) = (find(&mut master, a), find(&mut master, b));
                if ra != rb {
                    master[ra.max(rb)] = ra.min(rb);
                }
            }
        }
    }
    let elements_at = |model: &StructuralModel, node: usize| -> Vec<String> {
        let f = model.nodes[node].first_coordinate;
        model
            .elements
            .iter()
            .filter(|r| r.coordinates.contains(&f))
            .map(|r| r.name.clone())
            .collect()
    };
    let mut matched = vec![false; model.nodes.len()];
    for &b in &candidates {
        let a = find(&mut master, b);
        if a == b {
            continue;
        }
        matched[a] = true;
        matched[b] = true;
        let (ja, jb) = (node_gradients(model, a), node_gradients(model, b));
        let same_layout = model.nodes[a].vectors == model.nodes[b].vectors;
        let (angle, stretch) = match (&ja, &jb) {
            (Some(ja), Some(jb)) => largest_angle(ja, jb),
            _ => {
                // Compare the leading gradient columns the layouts share.
                let shared = model.nodes[a]
                    .vectors
                    .len()
                    .min(model.nodes[b].vectors.len());
                let (fa, fb) = (
                    model.nodes[a].first_coordinate,
                    model.nodes[b].first_coordinate,
                );
                let mut worst: (f64, f64) = (0.0, 0.0);
                for v in 1..shared {
                    let ca = DMatrix::from_fn(d, 1, |c, _| model.reference[fa + v * d + c]);
                    let cb = DMatrix::from_fn(d, 1, |c, _| model.reference[fb + v * d + c]);
                    let (an, st) = largest_angle(&ca, &cb);
                    worst = (worst.0.max(an), worst.1.max(st));
                }
                worst
            }
        };
        let (na, nb) = (model.nodes[a].name.clone(), model.nodes[b].name.clone());
        let (fa, fb) = (
            model.nodes[a].first_coordinate,
            model.nodes[b].first_coordinate,
        );
        let owner = records.len();
        let start = model.linear_rows.len();
        if same_layout && angle <= options.angle_tolerance && stretch <= options.angle_tolerance {
            let count = model.nodes[a].vectors.len() * d;
            for k in 0..count {
                push_row(model, owner, vec![(fb + k, 1.0), (fa + k, -1.0)]);
            }
            records.push(ConstraintRecord {
                name: format!("{na} = {nb}"),
                kind: "connectivity".to_string(),
                entities: vec![na, nb],
                rows: start..model.linear_rows.len(),
            });
            continue;
        }
        let (Some(ja), Some(jb)) = (ja, jb) else {
            let bad = if node_gradients(model, a).is_none() {
                a
            } else {
                b
            };
            let kind = model
                .elements
                .iter()
                .find(|r| r.coordinates.contains(&model.nodes[bad].first_coordinate))
                .map_or("node", |r| r.element.kind().name());
            return Err(ConnectError::Unsupported {
                a: na,
                b: nb,
                angle,
                kind,
            });
        };
        let mut inverses = Vec::new();
        for (node, j) in [(a, &ja), (b, &jb)] {
            let (_, inv) = inverse_checked(j).ok_or_else(|| ConnectError::Degenerate {
                element: elements_at(model, node).join(", "),
                node: model.nodes[node].name.clone(),
                det: j.determinant(),
            })?;
            inverses.push(inv);
        }
        for c in 0..d {
            push_row(model, owner, vec![(fb + c, 1.0), (fa + c, -1.0)]);
        }
        for m in 0..d {
            for c in 0..d {
                let mut entries = nodal_body_gradient(fb, d, &inverses[1], m, c, 1.0);
                entries.extend(nodal_body_gradient(fa, d, &inverses[0], m, c, -1.0));
                push_row(model, owner, entries);
            }
        }
        let mut elements = elements_at(model, a);
        elements.extend(elements_at(model, b));
        records.push(ConstraintRecord {
            name: format!("discontinuity {na} / {nb}"),
            kind: "discontinuity".to_string(),
            entities: vec![na.clone(), nb.clone()],
            rows: start..model.linear_rows.len(),
        });
        discontinuities.push(Discontinuity {
            location: position(model, a),
            angle,
            elements,
            nodes: vec![na, nb],
            jacobians: vec![
                ja.transpose().as_slice().to_vec(),
                jb.transpose().as_slice().to_vec(),
            ],
            interior: false,
        });
    }
    if options.interior_points {
        connect_interior_points(model, meshes, &matched, options, records, discontinuities)?;
    }
    Ok(())
}

/// Local coordinates of the material point of element `rec` nearest to `target` on its
/// centre line (beams) or mid-surface (plates), by Gauss–Newton; with the distance.
fn locate(rec: &ElementRecord, target: &[f64]) -> Option<([f64; 3], f64)> {
    let kind = rec.element.kind();
    let e0 = rec.element.reference();
    let d = kind.dimension();
    let (l, w) = rec.element.extents();
    let params = match kind {
        ElementKind::Plate3443 => 2,
        ElementKind::ReferenceNode => return None,
        _ => 1,
    };
    let mut x = [0.5 * l, 0.5 * w, 0.0];
    let eval = |x: [f64; 3]| {
        let (s, g) = rec.element.shape_at(x);
        let mut r = vec![0.0; d];
        let mut t = vec![vec![0.0; d]; params];
        for (k, sk) in s.iter().enumerate() {
            for c in 0..d {
                r[c] += sk * e0[k * d + c];
                for p in 0..params {
                    t[p][c] += g[k][p] * e0[k * d + c];
                }
            }
        }
        (r, t)
    };
    for _ in 0..30 {
        let (r, t) = eval(x);
        let res: Vec<f64> = r.iter().zip(target).map(|(a, b)| a - b).collect();
        let jt_r: Vec<f64> = t
            .iter()
            .map(|tp| tp.iter().zip(&res).map(|(a, b)| a * b).sum())
            .collect();
        let g = DMatrix::from_fn(params, params, |i, j| {
            t[i].iter().zip(&t[j]).map(|(a, b)| a * b).sum()
        });
        let step = g
            .lu()
            .solve(&DMatrix::from_column_slice(params, 1, &jt_r))?;
        for p in 0..params {
            x[p] -= step[p];
        }
        x[0] = x[0].clamp(0.0, l);
        if params == 2 {
            x[1] = x[1].clamp(0.0, w);
        }
        if step.norm() < 1e-14 * l {
            break;
        }
    }
    let (r, _) = eval(x);
    let dist = r
        .iter()
        .zip(target)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    Some((x, dist))
}

fn connect_interior_points(
    model: &mut StructuralModel,
    meshes: &[MeshExtent],
    matched: &[bool],
    options: &Options,
    records: &mut Vec<ConstraintRecord>,
    discontinuities: &mut Vec<Discontinuity>,
) -> Result<(), ConnectError> {
    let d = model.dimension;
    let tol = options.position_tolerance;
    for (mb, mesh) in meshes.iter().enumerate() {
        for &b in &mesh.nodes {
            if matched[b] {
                continue;
            }
            let pb = position(model, b);
            let Some(jb) = node_gradients(model, b) else {
                continue;
            };
            for (ma, other) in meshes.iter().enumerate() {
                if ma == mb {
                    continue;
                }
                let mut found = None;
                for &e in &other.elements {
                    let rec = &model.elements[e];
                    // Reference bounding box of the element's nodal positions, padded by its size.
                    let e0 = rec.element.reference();
                    let per = rec.element.kind().coordinates_per_node();
                    let (l, w) = rec.element.extents();
                    let pad = l.max(w) + tol;
                    let inside = (0..d).all(|c| {
                        let vals = e0.chunks(per).map(|node| node[c]);
                        let (lo, hi) =
                            vals.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
                        pb[c] >= lo - pad && pb[c] <= hi + pad
                    });
                    if !inside {
                        continue;
                    }
                    if let Some((x, dist)) = locate(rec, &pb) {
                        let at_node = rec.coordinates.chunks(per).any(|c| {
                            position(model, model.coordinates[c[0]].node)
                                .iter()
                                .zip(&pb)
                                .map(|(a, b)| (a - b).powi(2))
                                .sum::<f64>()
                                .sqrt()
                                <= tol
                        });
                        if dist <= tol && !at_node {
                            found = Some((e, x));
                            break;
                        }
                    }
                }
                let Some((e, x)) = found else {
                    continue;
                };
                let rec = model.elements[e].clone();
                let e0 = rec.element.reference().to_vec();
                let (s, g) = rec.element.shape_at(x);
                let ja = DMatrix::from_fn(d, d, |c, n| {
                    s.iter()
                        .enumerate()
                        .map(|(k, _)| g[k][n] * e0[k * d + c])
                        .sum()
                });
                let nb = model.nodes[b].name.clone();
                let (_, ha) = inverse_checked(&ja).ok_or_else(|| ConnectError::Degenerate {
                    element: rec.name.clone(),
                    node: format!("material point {x:?}"),
                    det: ja.determinant(),
                })?;
                let (_, hb) = inverse_checked(&jb).ok_or_else(|| ConnectError::Degenerate {
                    element: mesh.name.clone(),
                    node: nb.clone(),
                    det: jb.determinant(),
                })?;
                let fb = model.nodes[b].first_coordinate;
                let owner = records.len();
                let start = model.linear_rows.len();
                for c in 0..d {
                    let mut entries = vec![(fb + c, 1.0)];
                    for (k, sk) in s.iter().enumerate() {
                        if *sk != 0.0 {
                            entries.push((rec.coordinates[k * d + c], -sk));
                        }
                    }
                    push_row(model, owner, entries);
                }
                for m in 0..d {
                    for c in 0..d {
                        let mut entries = nodal_body_gradient(fb, d, &hb, m, c, 1.0);
                        for (k, gk) in g.iter().enumerate() {
                            let coef: f64 = (0..d).map(|n| gk[n] * ha[(n, m)]).sum();
                            if coef != 0.0 {
                                entries.push((rec.coordinates[k * d + c], -coef));
                            }
                        }
                        push_row(model, owner, entries);
                    }
                }
                let (angle, _) = largest_angle(&ja, &jb);
                records.push(ConstraintRecord {
                    name: format!("{nb} on {}", rec.name),
                    kind: "discontinuity-point".to_string(),
                    entities: vec![nb.clone(), rec.name.clone()],
                    rows: start..model.linear_rows.len(),
                });
                let mut elements = vec![rec.name.clone()];
                let fb_coord = fb;
                elements.extend(
                    model
                        .elements
                        .iter()
                        .filter(|r| r.coordinates.contains(&fb_coord))
                        .map(|r| r.name.clone()),
                );
                discontinuities.push(Discontinuity {
                    location: pb.clone(),
                    angle,
                    elements,
                    nodes: vec![nb, format!("{} at {x:?}", rec.name)],
                    jacobians: vec![
                        ja.transpose().as_slice().to_vec(),
                        jb.transpose().as_slice().to_vec(),
                    ],
                    interior: true,
                });
                break;
            }
        }
    }
    Ok(())
}

/// Rigidity rows of every reference node not already made rigid by a connection, then the
/// elimination (or the multiplier alternative). `depth` gives each reference node's depth
/// in the connection tree (pivot preference), `rigid_children` the nodes whose gradients are
/// all tied and `axis_children` (node, axis) the revolute ones.
pub fn finish(
    model: &mut StructuralModel,
    reference_nodes: &[usize],
    depth: &[(usize, i64)],
    rigid_children: &[usize],
    axis_children: &[(usize, usize)],
    records: &[ConstraintRecord],
    eliminate_rows: bool,
) -> Result<EliminationSummary, ConnectError> {
    let all_pairs = [(1, 1), (2, 2), (3, 3), (1, 2), (1, 3), (2, 3)];
    for &node in reference_nodes {
        if rigid_children.contains(&node) {
            continue;
        }
        let axis = axis_children
            .iter()
            .find(|(n, _)| *n == node)
            .map(|(_, a)| *a);
        let first = model.nodes[node].first_coordinate;
        let pairs: Vec<(usize, usize)> = all_pairs
            .iter()
            .copied()
            .filter(|&(a, b)| Some(a) != axis || a != b)
            .filter(|&(a, b)| {
                // A pair whose gradients are all clamped holds already.
                (0..3).any(|c| !model.fixed[first + a * 3 + c] || !model.fixed[first + b * 3 + c])
            })
            .collect();
        if !pairs.is_empty() {
            model.rigidity.push(Rigidity { node, pairs });
        }
    }
    let equations = model.linear_rows.len();
    if equations == 0 {
        model.eliminated = true;
        return Ok(EliminationSummary {
            equations,
            rank: 0,
            redundant: vec![],
            max_cb: 0.0,
            eliminated: true,
        });
    }
    let big = 1_i64 << 40;
    let mut priority: Vec<i64> = model.coordinates.iter().map(|c| -(c.node as i64)).collect();
    for &(node, dpt) in depth {
        let first = model.nodes[node].first_coordinate;
        for p in priority.iter_mut().skip(first).take(12) {
            *p = big - dpt;
        }
    }
    let owner_name = |row: usize| records[model.linear_rows[row].owner].name.clone();
    let result = eliminate(
        &model.linear_rows,
        &model.fixed,
        &model.reference,
        &model.prescribed,
        &priority,
    )
    .map_err(|e| {
        let mut others: Vec<String> = e.combination.iter().map(|&r| owner_name(r)).collect();
        others.sort();
        others.dedup();
        ConnectError::Inconsistent {
            row: owner_name(e.row),
            others: if others.is_empty() {
                "the clamps".to_string()
            } else {
                others.join(", ")
            },
            residual: e.residual,
        }
    })?;
    let redundant = result
        .redundant
        .iter()
        .map(|&r| (r, owner_name(r)))
        .collect();
    model.redundant_rows = result.redundant.clone();
    let cb = max_cb(&model.linear_rows, &result.reduction, &model.fixed);
    if eliminate_rows {
        model.reduction = result.reduction;
        model.eliminated = true;
    } else {
        model.reduction = Default::default();
        model.eliminated = false;
    }
    Ok(EliminationSummary {
        equations,
        rank: result.rank,
        redundant,
        max_cb: cb,
        eliminated: eliminate_rows,
    })
}
