//! Boundary conditions and loads of the ANCF structure: `[[clamp]]` (fixed or prescribed
//! coordinates), `[[load]]` (nodal forces with time histories), `gravity`, `[[probe]]`
//! (output points) and `[initial_motion]`, each naming its mesh and checked with its key.

use super::*;
use icada_formats::model_file::NodeRef;
use icada_solver::model::{LoadSet, Probe};
use icada_solver::time_function::TimeFunction;
use nalgebra::Vector3;
use selection::{probe_location, select_coordinates, select_nodes};
use settings::time_function;

/// Applies every `[[clamp]]` (fixed or prescribed coordinates of the selected nodes), every
/// `[[load]]` (a force on one nodal vector of the selected nodes, with its time history)
/// and every `[[probe]]`; returns the checked `gravity`.
pub(super) fn add_conditions(
    loaded: &LoadedModel,
    structure: &mut Structure,
) -> Result<Vector3<f64>, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let model = &mut structure.model;
    let meshes = &structure.meshes;
    let beam_of = |path: KeyPath, name: &str| {
        meshes
            .get(name)
            .ok_or_else(|| err(path, format!("no beam named `{name}`")))
    };
    let nodes_of =
        |path: KeyPath, info: &MeshInfo, node: &NodeRef| -> Result<Vec<usize>, InputError> {
            select_nodes(info, node).map_err(|msg| err(path, msg))
        };
    for (i, c) in m.clamps.iter().enumerate() {
        let at = |k: &str| root("clamp").index(i).key(k);
        let info = beam_of(at("beam"), &c.beam)?;
        let kind = info.kind();
        let nodes = nodes_of(at("node"), info, &c.node)?;
        let names = kind.vector_names();
        let dim = kind.dimension();
        if c.coordinates.is_empty() {
            return Err(err(at("coordinates"), "lists no coordinates".to_string()));
        }
        let mut offsets = Vec::new();
        for (j, sel) in c.coordinates.iter().enumerate() {
            let path = at("coordinates").index(j);
            offsets.extend(select_coordinates(sel, names, dim).ok_or_else(|| {
                err(
                    path,
                    format!(
                        "unknown coordinate `{sel}` for {} (expected all, {} or e.g. r_y[1])",
                        kind.name(),
                        names.join(", ")
                    ),
                )
            })?);
        }
        if let Some(d) = &c.displacement {
            if d.len() != offsets.len() || d.iter().any(|x| !x.is_finite()) {
                return Err(err(
                    at("displacement"),
                    format!(
                        "needs {} finite values (one per selected coordinate), got {}",
                        offsets.len(),
                        d.len()
                    ),
                ));
            }
        }
        for &node in &nodes {
            let first = model.nodes[node].first_coordinate;
            for (j, &offset) in offsets.iter().enumerate() {
                model.fixed[first + offset] = true;
                if let Some(d) = &c.displacement {
                    model.prescribed[first + offset] = d[j];
                }
            }
        }
    }

    let dim = model.dimension;
    for (i, l) in m.loads.iter().enumerate() {
        let at = |k: &str| root("load").index(i).key(k);
        let info = beam_of(at("beam"), &l.beam)?;
        let kind = info.kind();
        let nodes = nodes_of(at("node"), info, &l.node)?;
        let names = kind.vector_names();
        let v = names
            .iter()
            .position(|n| *n == l.coordinate)
            .ok_or_else(|| {
                err(
                    at("coordinate"),
                    format!(
                        "unknown coordinate `{}` for {} (expected {})",
                        l.coordinate,
                        kind.name(),
                        names.join(", ")
                    ),
                )
            })?;
        if l.force.len() != dim || l.force.iter().any(|f| !f.is_finite()) {
            return Err(err(
                at("force"),
                format!("needs {dim} finite components, got {:?}", l.force),
            ));
        }
        if !l.factor.is_finite() {
            return Err(err(at("factor"), "must be finite".to_string()));
        }
        let function = match &l.time {
            None => TimeFunction::Constant,
            Some(t) => time_function(t).map_err(|msg| err(at("time"), msg))?,
        };
        let mut forces = Vec::new();
        for &node in &nodes {
            let first = model.nodes[node].first_coordinate + v * dim;
            for (a, f) in l.force.iter().enumerate() {
                forces.push((first + a, f * l.factor));
            }
        }
        model.load_sets.push(LoadSet { function, forces });
    }

    let gravity = gravity(loaded, dim)?;
    let mut probe_names = std::collections::HashSet::new();
    for (i, p) in m.probes.iter().enumerate() {
        let at = |k: &str| root("probe").index(i).key(k);
        if !probe_names.insert(p.name.clone()) {
            return Err(err(
                at("name"),
                format!("duplicate probe name `{}`", p.name),
            ));
        }
        let info = beam_of(at("beam"), &p.beam)?;
        let (element, local) = probe_location(info, p).map_err(|(key, msg)| match key {
            Some(k) => err(at(k), msg),
            None => err(root("probe").index(i), msg),
        })?;
        model.probes.push(Probe {
            name: p.name.clone(),
            element,
            local,
        });
    }

    Ok(gravity)
}

/// The `gravity` vector, checked against the model's dimension (zero if not given; a
/// planar model's in the x–y plane).
fn gravity(loaded: &LoadedModel, dim: usize) -> Result<Vector3<f64>, InputError> {
    let Some(g) = &loaded.model.gravity else {
        return Ok(Vector3::zeros());
    };
    if g.len() != dim || g.iter().any(|x| !x.is_finite()) {
        return Err(loaded.error(
            &root("gravity"),
            format!("needs {dim} finite components, got {g:?}"),
        ));
    }
    Ok(Vector3::from_fn(|i, _| g.get(i).copied().unwrap_or(0.0)))
}

/// The `[initial_motion]`: every node's rates from a rigid velocity and angular velocity.
pub(super) fn initial_motion(
    loaded: &LoadedModel,
    model: &mut StructuralModel,
) -> Result<(), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    if let Some(motion) = &m.initial_motion {
        let all = motion
            .velocity
            .iter()
            .chain(&motion.angular_velocity)
            .chain(&motion.origin);
        if model.dimension != 3 || !all.clone().all(|x| x.is_finite()) {
            return Err(err(
                root("initial_motion"),
                "needs a 3-D model and finite values".to_string(),
            ));
        }
        let (v0, w, o) = (
            nalgebra::Vector3::from(motion.velocity),
            nalgebra::Vector3::from(motion.angular_velocity),
            nalgebra::Vector3::from(motion.origin),
        );
        let mut rates = vec![0.0; model.coordinate_count()];
        for node in &model.nodes {
            let f = node.first_coordinate;
            for v in 0..node.vectors.len() {
                let x = nalgebra::Vector3::from_column_slice(
                    &model.reference[f + 3 * v..f + 3 * v + 3],
                );
                let rate = if v == 0 {
                    v0 + w.cross(&(x - o))
                } else {
                    w.cross(&x)
                };
                rates[f + 3 * v..f + 3 * v + 3].copy_from_slice(rate.as_slice());
            }
        }
        model.initial_velocity = rates;
    }

    Ok(())
}
