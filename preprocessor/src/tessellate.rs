//! Outer surfaces of the plate meshes as triangles, from the ANCF geometry r = S(x, y, z) e
//! at z = +t/2, or at the trimmed or overlapped top ζ_hi(η)·t of a grooved element (ch. 3),
//! sampled where the groove profile was, so the grooves are visible. Vertex normals average
//! the adjacent triangles' normals within an element. The project's own.

use crate::compile::GroovedSurface;
use icada_formats::mesh_export::SurfaceMesh;
use icada_solver::elements::ElementKind;
use icada_solver::model::StructuralModel;
use nalgebra::Vector3;
use std::collections::{BTreeMap, HashMap};

/// One surface mesh per plate mesh (elements grouped by the name before `[`), at
/// coordinates `p`, with `divisions` × `divisions` cells per element.
pub fn plate_surfaces(
    model: &StructuralModel,
    p: &[f64],
    grooves: &[GroovedSurface],
    divisions: usize,
) -> Vec<SurfaceMesh> {
    let by_element: HashMap<usize, &GroovedSurface> =
        grooves.iter().map(|g| (g.element, g)).collect();
    let mut meshes: BTreeMap<String, SurfaceMesh> = BTreeMap::new();
    let k = divisions.max(1);
    for (index, rec) in model.elements.iter().enumerate() {
        if rec.element.kind() != ElementKind::Plate3443 {
            continue;
        }
        let name = rec.name.split('[').next().unwrap_or(&rec.name).to_string();
        let mesh = meshes.entry(name.clone()).or_insert_with(|| SurfaceMesh {
            name,
            ..Default::default()
        });
        let e: Vec<f64> = rec.coordinates.iter().map(|&c| p[c]).collect();
        let (l, w) = rec.element.extents();
        let t = rec.element.thickness();
        let columns: Vec<(f64, f64)> = match by_element.get(&index) {
            Some(g) => g.samples.iter().map(|s| (s[0], s[2])).collect(),
            None => (0..=k).map(|j| (j as f64 / k as f64, 0.5)).collect(),
        };
        let base = mesh.positions.len() as u32;
        let rows = k + 1;
        let mut points = Vec::with_capacity(rows * columns.len());
        for i in 0..rows {
            let x = l * i as f64 / k as f64;
            for &(eta, zeta) in &columns {
                let r = rec.element.position(&e, [x, eta * w, zeta * t]);
                points.push(Vector3::new(r[0], r[1], r[2]));
            }
        }
        let nc = columns.len();
        let mut normals = vec![Vector3::zeros(); points.len()];
        for i in 0..k {
            for j in 0..nc - 1 {
                let a = i * nc + j;
                let (b, c, d) = (a + nc, a + nc + 1, a + 1);
                for tri in [[a, b, c], [a, c, d]] {
                    let n =
                        (points[tri[1]] - points[tri[0]]).cross(&(points[tri[2]] - points[tri[0]]));
                    for &v in &tri {
                        normals[v] += n;
                    }
                    mesh.indices.extend(tri.iter().map(|&v| base + v as u32));
                    mesh.triangle_elements.push(index as u32);
                }
            }
        }
        for (pt, n) in points.iter().zip(&normals) {
            let n = n.try_normalize(1e-300).unwrap_or_else(Vector3::z);
            mesh.positions.push([pt.x as f32, pt.y as f32, pt.z as f32]);
            mesh.normals.push([n.x as f32, n.y as f32, n.z as f32]);
        }
    }
    meshes.into_values().collect()
}
