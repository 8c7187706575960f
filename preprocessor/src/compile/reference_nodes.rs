//! `[[reference_node]]` → ANCF reference nodes (eq. 7–8): a rigid frame at a position and
//! orientation, with the mass, centre of mass and inertia it carries (a rim, a hub).

use super::*;
use crate::connectivity::add_reference_node;

/// Adds every `[[reference_node]]`; returns their (node, name) in input order.
pub(super) fn add_reference_nodes(
    loaded: &LoadedModel,
    structure: &mut Structure,
) -> Result<Vec<(usize, String)>, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let mut reference_nodes: Vec<(usize, String)> = Vec::new();
    for (i, rn) in m.reference_nodes.iter().enumerate() {
        let at = |k: &str| root("reference_node").index(i).key(k);
        if structure.model.dimension != 3 && !(m.beams.is_empty() && m.plates.is_empty()) {
            return Err(err(
                root("reference_node").index(i),
                "reference nodes need a 3-D model (plates or 3-D beams)".to_string(),
            ));
        }
        structure.model.dimension = 3;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&rn.position) || !finite(&rn.center_of_mass) || !finite(&rn.inertia) {
            return Err(err(
                root("reference_node").index(i),
                "position, center_of_mass and inertia must be finite".to_string(),
            ));
        }
        let axes = match &rn.orientation {
            None => nalgebra::Matrix3::identity(),
            Some(o) => {
                let axis = nalgebra::Vector3::from(o.axis);
                if axis.norm() == 0.0 || !axis.norm().is_finite() || !o.angle_deg.is_finite() {
                    return Err(err(
                        at("orientation"),
                        "needs a non-zero axis and a finite angle".to_string(),
                    ));
                }
                *nalgebra::Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(axis),
                    o.angle_deg.to_radians(),
                )
                .matrix()
            }
        };
        let [ixx, iyy, izz, ixy, ixz, iyz] = rn.inertia;
        let inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        let node = add_reference_node(
            &mut structure.model,
            &rn.name,
            nalgebra::Vector3::from(rn.position),
            axes,
            rn.mass,
            rn.center_of_mass,
            inertia,
        )
        .map_err(|e| {
            let key = if rn.mass > 0.0 { "inertia" } else { "mass" };
            err(at(key), e.to_string())
        })?;
        let element = structure.model.elements.len() - 1;
        if !structure.insert(&rn.name, MeshInfo::Reference { node, element }) {
            return Err(err(
                at("name"),
                format!("duplicate mesh or reference-node name `{}`", rn.name),
            ));
        }
        reference_nodes.push((node, rn.name.clone()));
    }
    Ok(reference_nodes)
}
