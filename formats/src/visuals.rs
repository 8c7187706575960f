//! What bodies look like (URDF `<visual>`): boxes, cylinders, spheres and meshes fixed in a
//! body's frame, carried by the package and drawn in the results' `/scene` on the body's
//! `/tf` frame. Presentation only: no mass, no contact.

use serde::{Deserialize, Serialize};

/// A visual shape, in its own frame (a cylinder along its z, centred; a box centred).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VisualShape {
    /// Edge lengths (m).
    Box {
        size: [f64; 3],
    },
    Cylinder {
        radius: f64,
        length: f64,
    },
    Sphere {
        radius: f64,
    },
    /// A mesh file (STL, COLLADA, OBJ, glTF), scaled per axis.
    Mesh {
        file: String,
        scale: [f64; 3],
    },
}

/// A shape fixed in a body's frame (the frame its `/tf` transform places): `position` (m)
/// and `rotation` (quaternion x, y, z, w) of the shape's frame in the body's, and its RGBA
/// colour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyVisual {
    pub body: String,
    pub shape: VisualShape,
    pub position: [f64; 3],
    pub rotation: [f64; 4],
    pub color: [f64; 4],
}

/// A mesh file's content, carried by the package so that results are self-contained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VisualMesh {
    /// The file as the visual names it.
    pub file: String,
    /// Its media type (`model/stl`, …).
    pub media_type: String,
    pub data: Vec<u8>,
}

/// The media type of a mesh file by its extension, or None for a kind viewers do not read.
pub fn mesh_media_type(file: &str) -> Option<&'static str> {
    let extension = file.rsplit('.').next()?.to_ascii_lowercase();
    Some(match extension.as_str() {
        "stl" => "model/stl",
        "dae" => "model/vnd.collada+xml",
        "obj" => "model/obj",
        "glb" => "model/gltf-binary",
        "gltf" => "model/gltf+json",
        _ => return None,
    })
}

/// The grey of a visual without a colour.
pub const DEFAULT_COLOR: [f64; 4] = [0.6, 0.6, 0.62, 1.0];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_media_types_follow_the_extension() {
        assert_eq!(mesh_media_type("a/b/wheel.STL"), Some("model/stl"));
        assert_eq!(mesh_media_type("base.dae"), Some("model/vnd.collada+xml"));
        assert_eq!(mesh_media_type("x.ply"), None);
    }
}
