//! `[[connection]]` and `[connectivity]`: reference-node ties (rigid or position ties of
//! mesh nodes, rigid or revolute ties between reference nodes, eq. 7–8), the connectivity
//! of meshes that share nodes (T-matrices and constant Jacobians, eq. 47 and 54), and the
//! elimination of every constant linear row by the velocity transformation.

use super::*;
use crate::connectivity::{
    connect_meshes, connect_to_reference, finish, ConstraintRecord, Discontinuity,
    EliminationSummary, Options, Tie,
};
use selection::select_nodes;

/// The constant linear rows with their sources, and how they were eliminated.
#[derive(Debug)]
pub(super) struct Connected {
    pub records: Vec<ConstraintRecord>,
    pub discontinuities: Vec<Discontinuity>,
    pub elimination: EliminationSummary,
}

/// Ties the connections, connects the meshes and eliminates the constant linear rows.
pub(super) fn connect(
    loaded: &LoadedModel,
    structure: &mut Structure,
    reference_nodes: &[(usize, String)],
) -> Result<Connected, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let extents = structure.extents();
    let model = &mut structure.model;
    let meshes = &structure.meshes;
    let mut records: Vec<ConstraintRecord> = Vec::new();
    let mut discontinuities: Vec<Discontinuity> = Vec::new();
    let mut parent_of: HashMap<usize, usize> = HashMap::new();
    let mut rigid_children = Vec::new();
    let mut axis_children = Vec::new();
    let mut connection_names = std::collections::HashSet::new();
    for (i, c) in m.connections.iter().enumerate() {
        let at = |k: &str| root("connection").index(i).key(k);
        if !connection_names.insert(c.name.clone()) {
            return Err(err(
                at("name"),
                format!("duplicate connection name `{}`", c.name),
            ));
        }
        let reference = match meshes.get(&c.reference) {
            Some(MeshInfo::Reference { node, .. }) => *node,
            _ => {
                return Err(err(
                    at("reference"),
                    format!("no reference node named `{}`", c.reference),
                ))
            }
        };
        let owner = records.len();
        let start = model.linear_rows.len();
        let mut entities = vec![c.reference.clone()];
        match (&c.mesh, &c.nodes, &c.child) {
            (Some(mesh), Some(nodes), None) => {
                let tie = match c.kind.as_str() {
                    "rigid" => Tie::Rigid,
                    "position" => Tie::Position,
                    other => {
                        return Err(err(
                            at("kind"),
                            format!(
                            "unknown kind `{other}` for mesh nodes (expected rigid or position)"
                        ),
                        ))
                    }
                };
                let info = match meshes.get(mesh) {
                    Some(info @ (MeshInfo::Beam(_) | MeshInfo::Plate(_))) => info,
                    _ => return Err(err(at("mesh"), format!("no beam or plate named `{mesh}`"))),
                };
                let selected = select_nodes(info, nodes).map_err(|msg| err(at("nodes"), msg))?;
                for node in selected {
                    entities.push(model.nodes[node].name.clone());
                    connect_to_reference(model, owner, reference, node, tie)
                        .map_err(|e| err(root("connection").index(i), e.to_string()))?;
                }
            }
            (None, None, Some(child_name)) => {
                let child = match meshes.get(child_name) {
                    Some(MeshInfo::Reference { node, .. }) if *node != reference => *node,
                    _ => {
                        return Err(err(
                            at("child"),
                            format!("no other reference node named `{child_name}`"),
                        ))
                    }
                };
                if parent_of.insert(child, reference).is_some() {
                    return Err(err(
                        at("child"),
                        format!("reference node `{child_name}` is already connected to a parent"),
                    ));
                }
                let tie = match (c.kind.as_str(), c.axis.as_deref()) {
                    ("rigid", None) => {
                        rigid_children.push(child);
                        Tie::Rigid
                    }
                    ("revolute", Some(axis)) => {
                        let a = ["r_x", "r_y", "r_z"].iter().position(|n| *n == axis).ok_or_else(|| {
                            err(at("axis"), format!("unknown axis `{axis}` (expected r_x, r_y or r_z)"))
                        })? + 1;
                        axis_children.push((child, a));
                        Tie::Axis(a)
                    }
                    ("revolute", None) => return Err(err(at("axis"), "a revolute connection needs `axis` (r_x, r_y or r_z)".to_string())),
                    ("rigid", Some(_)) => return Err(err(at("axis"), "`axis` is only for revolute connections".to_string())),
                    (other, _) => return Err(err(at("kind"), format!("unknown kind `{other}` between reference nodes (expected rigid or revolute)"))),
                };
                entities.push(child_name.clone());
                connect_to_reference(model, owner, reference, child, tie)
                    .map_err(|e| err(root("connection").index(i), e.to_string()))?;
            }
            _ => {
                return Err(err(
                    root("connection").index(i),
                    "give either `mesh` and `nodes`, or `child` (a reference node)".to_string(),
                ))
            }
        }
        records.push(ConstraintRecord {
            name: c.name.clone(),
            kind: format!("connection-{}", c.kind),
            entities,
            rows: start..model.linear_rows.len(),
        });
    }
    // Depth of each reference node in the connection tree (cycles are reported).
    let mut depth = Vec::new();
    for (node, name) in reference_nodes {
        let mut k = 0_i64;
        let mut at = *node;
        while let Some(&p) = parent_of.get(&at) {
            k += 1;
            at = p;
            if k as usize > reference_nodes.len() {
                return Err(err(
                    root("connection"),
                    format!("reference-node connections form a cycle through `{name}`"),
                ));
            }
        }
        depth.push((*node, k));
    }
    let conn = &m.connectivity;
    for (key, v) in [
        ("position_tolerance", conn.position_tolerance),
        ("angle_tolerance", conn.angle_tolerance),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(err(
                root("connectivity").key(key),
                format!("must be positive, got {v}"),
            ));
        }
    }
    connect_meshes(
        model,
        &extents,
        &Options {
            position_tolerance: conn.position_tolerance,
            angle_tolerance: conn.angle_tolerance,
            interior_points: conn.interior_points,
        },
        &mut records,
        &mut discontinuities,
    )
    .map_err(|e| err(KeyPath::default(), e.to_string()))?;
    let reference_list: Vec<usize> = reference_nodes.iter().map(|(n, _)| *n).collect();
    let elimination = finish(
        model,
        &reference_list,
        &depth,
        &rigid_children,
        &axis_children,
        &records,
        conn.eliminate,
    )
    .map_err(|e| err(KeyPath::default(), e.to_string()))?;
    Ok(Connected {
        records,
        discontinuities,
        elimination,
    })
}
