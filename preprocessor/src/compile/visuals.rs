//! `[[body]] visual` (and URDF `<visual>`s) → shapes in the body frames for the results'
//! `/scene`: a shape placed at x_w with axes R_w in the world at the start sits at
//! x_b = A₀ᵀ (x_w − x₀) with axes A₀ᵀ R_w in the frame of a body at x₀ with A₀ (the pose
//! `/tf` publishes). Mesh files are read into the package (one copy per file); a mesh that
//! cannot be read, or of a kind viewers do not know, is dropped with a warning.

use super::bodies::BodyNames;
use super::*;
use crate::frames::orientation_of;
use icada_formats::visuals::{mesh_media_type, BodyVisual, VisualMesh, VisualShape, DEFAULT_COLOR};
use nalgebra::{UnitQuaternion, Vector3};

/// The bodies' visuals, the mesh files they use, and the warnings for dropped meshes.
type Visuals = (Vec<BodyVisual>, Vec<VisualMesh>, Vec<String>);

/// [`Visuals`] of every body with `visual`.
pub(super) fn body_visuals(
    loaded: &LoadedModel,
    names: &BodyNames,
    system: &MultibodySystem,
) -> Result<Visuals, InputError> {
    let folder = loaded.path.parent().unwrap_or(std::path::Path::new("."));
    let (mut visuals, mut meshes, mut warnings) =
        (Vec::new(), Vec::<VisualMesh>::new(), Vec::new());
    let mut unreadable: Vec<String> = Vec::new();
    for (i, b) in loaded.model.bodies.iter().enumerate() {
        let Some(&index) = names.get(&b.name) else {
            continue;
        };
        let body = &system.bodies[index];
        for (k, v) in b.visual.iter().enumerate() {
            let at = |key: &str| root("body").index(i).key("visual").index(k).key(key);
            let err = |key: &str, msg: String| loaded.error(&at(key), msg);
            let shape = VisualShape::from(&v.shape);
            let sizes: Vec<f64> = match &shape {
                VisualShape::Box { size } => size.to_vec(),
                VisualShape::Cylinder { radius, length } => vec![*radius, *length],
                VisualShape::Sphere { radius } => vec![*radius],
                VisualShape::Mesh { scale, .. } => scale.to_vec(),
            };
            if sizes.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(err(
                    "shape",
                    format!("sizes must be finite and non-negative, got {sizes:?}"),
                ));
            }
            let color = v.color.unwrap_or(DEFAULT_COLOR);
            if color.iter().any(|c| !(0.0..=1.0).contains(c)) {
                return Err(err(
                    "color",
                    format!("RGBA components lie in [0, 1], got {color:?}"),
                ));
            }
            if let VisualShape::Mesh { file, .. } = &shape {
                if unreadable.contains(file) {
                    continue;
                }
                if !meshes.iter().any(|m| &m.file == file) {
                    let Some(media_type) = mesh_media_type(file) else {
                        warnings.push(format!(
                            "body `{}`: mesh `{file}` is not STL, COLLADA, OBJ or glTF; not drawn",
                            b.name
                        ));
                        unreadable.push(file.clone());
                        continue;
                    };
                    match std::fs::read(folder.join(file)) {
                        Ok(data) => meshes.push(VisualMesh {
                            file: file.clone(),
                            media_type: media_type.to_string(),
                            data,
                        }),
                        Err(e) => {
                            warnings.push(format!(
                                "body `{}`: mesh `{file}` cannot be read ({e}); not drawn",
                                b.name
                            ));
                            unreadable.push(file.clone());
                            continue;
                        }
                    }
                }
            }
            let axes = orientation_of(v.orientation).ok_or_else(|| {
                err(
                    "orientation",
                    "the axis must be a non-zero vector".to_string(),
                )
            })?;
            let a0t = body.orientation.transpose();
            let x = a0t * (Vector3::from(v.position) - body.position);
            let q = UnitQuaternion::from_matrix(&(a0t * axes));
            visuals.push(BodyVisual {
                body: b.name.clone(),
                shape: shape.clone(),
                position: [x[0], x[1], x[2]],
                rotation: [q.i, q.j, q.k, q.w],
                color,
            });
        }
    }
    Ok((visuals, meshes, warnings))
}
