//! `[[plate]]` → fully parameterized ANCF plate meshes (3443) on a rectangle, cylinder,
//! torus or NURBS surface: formulation, material (isotropic, laminate or Mooney–Rivlin),
//! mesh, shear correction and quadrature, each checked with its key.

use super::grooves::{groove_columns, GrooveColumns};
use super::GroovedSurface;
use super::*;
use crate::plate_mesh::{add_plate, Surface};
use icada_solver::elements::{Formulation, PlateSpec};

/// Meshes every `[[plate]]`, registering each under its name; returns the grooved
/// elements' thickness profiles (for tessellation).
pub(super) fn add_plates(
    loaded: &LoadedModel,
    materials: &MaterialTables,
    structure: &mut Structure,
) -> Result<Vec<GroovedSurface>, InputError> {
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let mut grooved_surfaces = Vec::new();
    for (i, pl) in loaded.model.plates.iter().enumerate() {
        let at = |k: &str| root("plate").index(i).key(k);
        let formulation = Formulation::parse(&pl.formulation).ok_or_else(|| {
            err(
                at("formulation"),
                format!("unknown formulation `{}`", pl.formulation),
            )
        })?;
        if !ElementKind::Plate3443.formulations().contains(&formulation) {
            return Err(err(
                at("formulation"),
                format!(
                    "{} is not available for plate-3443 (available: GCM, ECM, SSM)",
                    formulation.name()
                ),
            ));
        }
        if !(pl.thickness > 0.0 && pl.thickness.is_finite()) {
            return Err(err(
                at("thickness"),
                format!("must be positive, got {}", pl.thickness),
            ));
        }
        let material = materials
            .plate_material(&pl.material, &pl.laminate, &pl.mooney_rivlin, pl.thickness)
            .map_err(|(key, msg)| {
                err(
                    if key.is_empty() {
                        root("plate").index(i)
                    } else {
                        at(key)
                    },
                    msg,
                )
            })?;
        let [n, mm] = pl.mesh;
        if !(1..=10_000).contains(&n) || !(1..=10_000).contains(&mm) {
            return Err(err(
                at("mesh"),
                format!("needs 1 to 10000 elements each way, got [{n}, {mm}]"),
            ));
        }
        crate::memory::check_unknowns(
            &format!("a [{n}, {mm}] plate"),
            ((n + 1) * (mm + 1)) as f64 * 12.0,
        )
        .map_err(|msg| err(at("mesh"), msg))?;
        let shear_correction = pl.shear_correction.unwrap_or(1.0);
        if !(shear_correction > 0.0 && shear_correction.is_finite()) {
            return Err(err(
                at("shear_correction"),
                format!("must be positive, got {shear_correction}"),
            ));
        }
        let quadrature = plate_quadrature(&pl.quadrature)
            .map_err(|(key, msg)| err(at("quadrature").key(key), msg))?;
        let positive = |key: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(err(at(key), format!("must be positive, got {v}")))
            }
        };
        let nurbs = match &pl.nurbs {
            None => None,
            Some(_) if pl.rectangle.is_some() || pl.cylinder.is_some() || pl.torus.is_some() => {
                return Err(err(
                    root("plate").index(i),
                    "give exactly one of `rectangle`, `cylinder`, `torus` or `nurbs`".to_string(),
                ))
            }
            Some(file) => {
                let path = crate::input::relative_to(&loaded.path, file);
                match crate::nurbs::Geometry::read(&path)
                    .map_err(|e| err(at("nurbs"), e.to_string()))?
                {
                    crate::nurbs::Geometry::Surface(s) => Some(s),
                    _ => {
                        return Err(err(
                            at("nurbs"),
                            format!("{} holds a curve; a plate needs a surface", path.display()),
                        ))
                    }
                }
            }
        };
        let surface = match (pl.rectangle, pl.cylinder, pl.torus) {
            _ if nurbs.is_some() => Surface::Rectangle {
                origin: [0.0; 3],
                length: 1.0,
                width: 1.0,
                axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            },
            (Some(r), None, None) => {
                positive("rectangle", r.length.min(r.width))?;
                let (a, b) = (
                    nalgebra::Vector3::from(r.length_direction),
                    nalgebra::Vector3::from(r.width_direction),
                );
                if !(a.norm() > 0.0 && b.norm() > 0.0)
                    || a.normalize().dot(&b.normalize()).abs() > 1e-9
                {
                    return Err(err(
                        at("rectangle"),
                        "`length_direction` and `width_direction` must be non-zero and orthogonal"
                            .to_string(),
                    ));
                }
                let (a, b) = (a.normalize(), b.normalize());
                Surface::Rectangle {
                    origin: r.origin,
                    length: r.length,
                    width: r.width,
                    axes: [[a[0], a[1], a[2]], [b[0], b[1], b[2]]],
                }
            }
            (None, Some(c), None) => {
                positive("cylinder", c.radius.min(c.length))?;
                if c.sweep_deg == 0.0 || c.sweep_deg.abs() > 360.0 || !c.sweep_deg.is_finite() {
                    return Err(err(
                        at("cylinder").key("sweep_deg"),
                        format!("must be non-zero and at most 360, got {}", c.sweep_deg),
                    ));
                }
                Surface::Cylinder {
                    radius: c.radius,
                    length: c.length,
                    start_deg: c.start_deg,
                    sweep_deg: c.sweep_deg,
                }
            }
            (None, None, Some(t)) => {
                positive("torus", t.major_radius.min(t.minor_radius))?;
                if t.minor_radius >= t.major_radius {
                    return Err(err(
                        at("torus").key("minor_radius"),
                        "must be smaller than major_radius".to_string(),
                    ));
                }
                Surface::Torus {
                    major_radius: t.major_radius,
                    minor_radius: t.minor_radius,
                }
            }
            _ => {
                return Err(err(
                    root("plate").index(i),
                    "give exactly one of `rectangle`, `cylinder` or `torus`".to_string(),
                ))
            }
        };
        structure.spatial().map_err(|d| {
            err(
                root("plate").index(i),
                format!("plates are 3-D but earlier beams are {d}-D"),
            )
        })?;
        let spec = PlateSpec {
            formulation,
            material,
            length: 1.0,
            width: 1.0,
            thickness: pl.thickness,
            shear_correction,
            quadrature,
            rule: None,
        };
        if nurbs.is_some() && !pl.grooves.is_empty() {
            return Err(err(
                at("groove"),
                "grooves are for `rectangle`, `cylinder` and `torus` plates".to_string(),
            ));
        }
        let (lu, lv) = surface.parameter_lengths();
        let mut column_spec = spec.clone();
        column_spec.length = lu / n as f64;
        column_spec.width = lv / mm as f64;
        let GrooveColumns { rules, profiles } = groove_columns(
            loaded,
            &root("plate").index(i),
            &pl.grooves,
            lv,
            mm as usize,
            |_| (&column_spec, pl.name.as_str()),
        )?;
        let mesh = match &nurbs {
            Some(surface) => crate::plate_mesh::add_nurbs_plate(
                &mut structure.model,
                &pl.name,
                surface,
                n as usize,
                mm as usize,
                &spec,
            ),
            None => add_plate(
                &mut structure.model,
                &pl.name,
                &surface,
                n as usize,
                mm as usize,
                &spec,
                &rules,
            ),
        }
        .map_err(|(ei, ej, e)| err(root("plate").index(i), format!("element [{ei}, {ej}]: {e}")))?;
        for row in &mesh.elements {
            for (j, &e) in row.iter().enumerate() {
                if let Some(Some(samples)) = profiles.get(j) {
                    grooved_surfaces.push(GroovedSurface {
                        element: e,
                        samples: samples.clone(),
                    });
                }
            }
        }
        if !structure.insert(&pl.name, MeshInfo::Plate(mesh)) {
            return Err(err(
                at("name"),
                format!("duplicate mesh name `{}`", pl.name),
            ));
        }
    }
    Ok(grooved_surfaces)
}
