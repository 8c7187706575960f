//! URDF `<visual>`s → the bodies' visual shapes ([`VisualInput`], placed in the world at
//! the zero configuration): the link's pose composed with the visual's `<origin>`, boxes,
//! cylinders, spheres and meshes (capsules as cylinders), the colour of the visual's
//! material or of the robot-level material it names. Mesh files (`package://`, `file://` or
//! relative) are looked up beside the URDF and one level up; one not found is dropped
//! with a warning (by the caller).

use icada_formats::model_file::{AxisAngleInput, VisualInput, VisualShapeInput as VisualShape};
use nalgebra::{Matrix3, Rotation3, Vector3};
use std::path::{Path, PathBuf};

/// The file a URDF mesh `filename` names, looked up from the URDF's folder `base`.
pub(crate) fn resolve_mesh(base: &Path, filename: &str) -> Option<PathBuf> {
    let local = filename.strip_prefix("file://").unwrap_or(filename);
    let candidates = if let Some(pkg) = local.strip_prefix("package://") {
        // package://name/rest: beside the file and one level up.
        let rest = pkg.split_once('/').map_or(pkg, |(_, r)| r);
        vec![base.join(pkg), base.join(rest), base.join("..").join(pkg)]
    } else {
        vec![base.join(local)]
    };
    candidates.into_iter().find(|p| p.is_file())
}

/// The visuals of `link` at its world pose (`rotation`, `origin`).
pub(crate) fn link_visuals(
    robot: &urdf_rs::Robot,
    link: &urdf_rs::Link,
    (rotation, origin): (Matrix3<f64>, Vector3<f64>),
    base: &Path,
) -> Vec<VisualInput> {
    let named_color = |name: &str| {
        robot
            .materials
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.color.as_ref())
            .map(|c| c.rgba.0)
    };
    link.visual
        .iter()
        .filter_map(|v| {
            let shape = match &v.geometry {
                urdf_rs::Geometry::Box { size } => VisualShape::Box { size: size.0 },
                urdf_rs::Geometry::Cylinder { radius, length }
                | urdf_rs::Geometry::Capsule { radius, length } => VisualShape::Cylinder {
                    radius: *radius,
                    length: *length,
                },
                urdf_rs::Geometry::Sphere { radius } => VisualShape::Sphere { radius: *radius },
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let file = resolve_mesh(base, filename)?;
                    let file = std::fs::canonicalize(&file).unwrap_or(file);
                    VisualShape::Mesh {
                        file: file.to_string_lossy().into_owned(),
                        scale: scale.as_ref().map_or([1.0; 3], |s| s.0),
                    }
                }
            };
            let r = rotation * super::urdf::rotation(v.origin.rpy.0);
            let x = origin + rotation * Vector3::from(v.origin.xyz.0);
            let color = v.material.as_ref().and_then(|m| {
                m.color
                    .as_ref()
                    .map(|c| c.rgba.0)
                    .or_else(|| named_color(&m.name))
            });
            Some(VisualInput {
                shape,
                position: [x[0], x[1], x[2]],
                orientation: Rotation3::from_matrix(&r)
                    .axis_angle()
                    .map(|(axis, angle)| AxisAngleInput {
                        axis: [axis[0], axis[1], axis[2]],
                        angle_deg: angle.to_degrees(),
                    }),
                color,
            })
        })
        .collect()
}
