//! `[[radial_damping]]` → radial dampers of tire meshes against their rims (thesis
//! §5.4.2.2, [`icada_solver::radial_damping`]).

use super::*;
use icada_solver::radial_damping::RadialDamper;

/// Adds every `[[radial_damping]]`.
pub(super) fn add_radial_dampers(
    loaded: &LoadedModel,
    structure: &Structure,
    system: &mut MultibodySystem,
) -> Result<(), InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    for (i, d) in m.radial_dampings.iter().enumerate() {
        let at = |k: &str| root("radial_damping").index(i).key(k);
        let Some(MeshInfo::Plate(mesh)) = structure.meshes.get(&d.tire) else {
            return Err(err(
                at("tire"),
                format!("no tire or plate mesh named `{}`", d.tire),
            ));
        };
        if !(d.damping > 0.0 && d.damping.is_finite()) {
            return Err(err(
                at("damping"),
                format!("must be positive (N s/m³), got {}", d.damping),
            ));
        }
        let points = d.points.unwrap_or(3);
        if !(1..=10).contains(&points) {
            return Err(err(
                at("points"),
                format!("must be 1 to 10 points per direction, got {points}"),
            ));
        }
        let rim_name = match &d.rim {
            Some(r) => r.clone(),
            None => {
                let rims: Vec<&str> = m
                    .connections
                    .iter()
                    .filter(|c| c.kind == "rigid" && c.mesh.as_deref() == Some(d.tire.as_str()))
                    .map(|c| c.reference.as_str())
                    .collect();
                match rims.first() {
                    Some(first) if rims.iter().all(|r| r == first) => first.to_string(),
                    Some(_) => {
                        return Err(err(
                            at("rim"),
                            format!(
                                "`{}` is tied to several reference nodes ({}); name the rim",
                                d.tire,
                                rims.join(", ")
                            ),
                        ))
                    }
                    None => {
                        return Err(err(
                            at("rim"),
                            format!(
                                "`{}` has no rigid connection to a reference node; name the rim",
                                d.tire
                            ),
                        ))
                    }
                }
            }
        };
        let Some(MeshInfo::Reference { element, .. }) = structure.meshes.get(&rim_name) else {
            return Err(err(
                at("rim"),
                format!("no reference node named `{rim_name}`"),
            ));
        };
        let damper = RadialDamper::new(
            d.name.clone().unwrap_or_else(|| d.tire.clone()),
            mesh.elements.iter().flatten().copied().collect(),
            *element,
            d.damping,
            points,
        );
        damper
            .check(&system.structural)
            .map_err(|e| err(at("tire"), e.to_string()))?;
        system.radial_dampers.push(damper);
    }
    Ok(())
}
