//! Selecting coordinates, nodes, edges and probe points of the meshes by their input names.

use super::*;
use icada_formats::model_file::NodeRef;

/// Offsets within a node of a coordinate selection: `all`, a vector name, or `name[i]`.
pub(super) fn select_coordinates(spec: &str, names: &[&str], dim: usize) -> Option<Vec<usize>> {
    if spec == "all" {
        return Some((0..names.len() * dim).collect());
    }
    let (name, component) = match spec.split_once('[') {
        Some((n, rest)) => {
            let c: usize = rest.strip_suffix(']')?.parse().ok()?;
            if c >= dim {
                return None;
            }
            (n, Some(c))
        }
        None => (spec, None),
    };
    let v = names.iter().position(|n| *n == name)?;
    Some(match component {
        Some(c) => vec![v * dim + c],
        None => (0..dim).map(|c| v * dim + c).collect(),
    })
}

/// Model node indices selected by a node reference of mesh `mesh` (for joints).
pub(crate) fn mesh_nodes(
    built: &Structure,
    mesh: &str,
    node: &NodeRef,
) -> Result<Vec<usize>, String> {
    let info = built
        .meshes
        .get(mesh)
        .ok_or_else(|| format!("no beam or plate named `{mesh}`"))?;
    select_nodes(info, node)
}

/// Model node indices selected by a node reference.
pub(super) fn select_nodes(info: &MeshInfo, node: &NodeRef) -> Result<Vec<usize>, String> {
    match info {
        MeshInfo::Beam(b) => {
            let n = b.nodes.len();
            let index = match node {
                NodeRef::Named(s) if s == "all" => return Ok(b.nodes.clone()),
                NodeRef::Named(s) if s == "first" => 0,
                NodeRef::Named(s) if s == "last" => n - 1,
                NodeRef::Index(i) if *i >= 0 && (*i as usize) < n => *i as usize,
                NodeRef::Index(i) => {
                    return Err(format!(
                        "node {i} does not exist (the beam has nodes 0..={})",
                        n - 1
                    ))
                }
                NodeRef::Named(s) => {
                    return Err(format!(
                        "unknown node `{s}` (use \"first\", \"last\", \"all\" or an index)"
                    ))
                }
                NodeRef::Grid(g) => {
                    return Err(format!("grid node {g:?} given for a beam (use an index)"))
                }
            };
            Ok(vec![b.nodes[index]])
        }
        MeshInfo::Reference { node: r, .. } => match node {
            NodeRef::Named(s) if s == "all" || s == "first" => Ok(vec![*r]),
            NodeRef::Index(0) => Ok(vec![*r]),
            _ => Err("a reference node has one node: use \"all\" or 0".to_string()),
        },
        MeshInfo::Plate(p) => {
            let mut out = Vec::new();
            let mut push = |i: usize, j: usize| {
                let nd = p.grid[i][j];
                if !out.contains(&nd) {
                    out.push(nd);
                }
            };
            match node {
                NodeRef::Grid([i, j]) => {
                    if *i < 0 || *j < 0 || *i as usize > p.n || *j as usize > p.m {
                        return Err(format!(
                            "node [{i}, {j}] does not exist (the plate has nodes [0..={}, 0..={}])",
                            p.n, p.m
                        ));
                    }
                    push(*i as usize, *j as usize);
                }
                NodeRef::Named(s) => {
                    let (iu, iv) = parse_edge(s, p.n, p.m).ok_or_else(|| {
                        format!("unknown node set `{s}` (use \"all\", an edge u0/u1/v0/v1, a corner such as u1v0, or [i, j])")
                    })?;
                    for i in 0..=p.n {
                        for j in 0..=p.m {
                            if iu.is_none_or(|u| u == i) && iv.is_none_or(|v| v == j) {
                                push(i, j);
                            }
                        }
                    }
                }
                NodeRef::Index(i) => {
                    return Err(format!(
                        "node index {i} given for a plate (use [i, j] or an edge)"
                    ))
                }
            }
            Ok(out)
        }
    }
}

/// `all`, `u0`, `u1`, `v0`, `v1`, or corners `u0v0` … as fixed grid rows/columns.
pub(super) fn parse_edge(s: &str, n: usize, m: usize) -> Option<(Option<usize>, Option<usize>)> {
    if s == "all" {
        return Some((None, None));
    }
    let mut u = None;
    let mut v = None;
    let mut rest = s;
    while !rest.is_empty() {
        let (head, tail) = rest.split_at(2.min(rest.len()));
        match head {
            "u0" => u = Some(0),
            "u1" => u = Some(n),
            "v0" => v = Some(0),
            "v1" => v = Some(m),
            _ => return None,
        }
        rest = tail;
    }
    Some((u, v))
}

type ProbeError = (Option<&'static str>, String);

/// Element and physical local coordinates of a probe.
pub(super) fn probe_location(
    info: &MeshInfo,
    p: &icada_formats::model_file::ProbeInput,
) -> Result<(usize, [f64; 3]), ProbeError> {
    let fraction = |key: &'static str, v: Option<f64>| -> Result<f64, ProbeError> {
        let v = v.unwrap_or(0.5);
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err((Some(key), format!("must lie in [0, 1], got {v}")))
        }
    };
    if p.x != 0.0 && !matches!(info, MeshInfo::Reference { .. }) {
        return Err((
            Some("x"),
            "is an offset along a reference node's r_x; on a mesh use `node`, or `element` with `xi`".to_string(),
        ));
    }
    match (info, &p.node, &p.element) {
        (MeshInfo::Beam(b), Some(node), None) => {
            let nd = select_nodes(info, node).map_err(|m| (Some("node"), m))?;
            if nd.len() != 1 {
                return Err((Some("node"), "a probe needs a single node".to_string()));
            }
            let k = b.nodes.iter().position(|&x| x == nd[0]).expect("selected from this beam");
            let n_el = b.nodes.len() - 1;
            let (element, xi) = if k == n_el { (n_el - 1, 1.0) } else { (k, 0.0) };
            Ok((b.first_element + element, [xi * b.element_length, p.y, p.z]))
        }
        (MeshInfo::Beam(b), None, Some(NodeRef::Index(e))) => {
            let n_el = b.nodes.len() - 1;
            if *e < 0 || *e as usize >= n_el {
                return Err((Some("element"), format!("element {e} does not exist (the beam has elements 0..={})", n_el - 1)));
            }
            let xi = fraction("xi", p.xi)?;
            Ok((b.first_element + *e as usize, [xi * b.element_length, p.y, p.z]))
        }
        (MeshInfo::Plate(pm), Some(node), None) => {
            let nd = select_nodes(info, node).map_err(|m| (Some("node"), m))?;
            if nd.len() != 1 {
                return Err((Some("node"), "a probe needs a single node".to_string()));
            }
            for i in 0..=pm.n {
                for j in 0..=pm.m {
                    if pm.grid[i][j] == nd[0] {
                        let (ei, xi) = if i == pm.n { (pm.n - 1, 1.0) } else { (i, 0.0) };
                        let (ej, eta) = if j == pm.m { (pm.m - 1, 1.0) } else { (j, 0.0) };
                        let (l, w) = pm.element_size;
                        return Ok((pm.elements[ei][ej], [xi * l, eta * w, p.z]));
                    }
                }
            }
            unreachable!("selected from this plate")
        }
        (MeshInfo::Plate(pm), None, Some(NodeRef::Grid([i, j]))) => {
            if *i < 0 || *j < 0 || *i as usize >= pm.n || *j as usize >= pm.m {
                return Err((Some("element"), format!("element [{i}, {j}] does not exist (the plate has [0..{}, 0..{}])", pm.n, pm.m)));
            }
            let (l, w) = pm.element_size;
            let (xi, eta) = (fraction("xi", p.xi)?, fraction("eta", p.eta)?);
            Ok((pm.elements[*i as usize][*j as usize], [xi * l, eta * w, p.z]))
        }
        (MeshInfo::Reference { element, .. }, Some(_), None) => Ok((*element, [p.x, p.y, p.z])),
        _ => Err((None, "give either `node`, or `element` (an index for beams, [i, j] for plates) with optional `xi`/`eta`".to_string())),
    }
}

/// A Gauss-point count in 1..=20, or an error at `path`.
pub(super) fn check_points(
    err: &impl Fn(KeyPath, String) -> InputError,
    path: KeyPath,
    n: i64,
) -> Result<(), InputError> {
    if (1..=20).contains(&n) {
        Ok(())
    } else {
        Err(err(
            path,
            format!("must be between 1 and 20 points, got {n}"),
        ))
    }
}
