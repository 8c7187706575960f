//! Outer surfaces of the plate meshes as triangles, from the ANCF geometry r = S(x, y, z) e
//! at z = +t/2, or at the trimmed or overlapped top ζ_hi(η)·t of a grooved element (ch. 3),
//! sampled where the groove profile was, so the grooves are visible. Vertex normals average
//! the adjacent triangles' normals within an element. The project's own.

use crate::compile::GroovedSurface;
use icada_formats::mesh_export::{PointField, SurfaceMesh};
use icada_solver::elements::ElementKind;
use icada_solver::model::StructuralModel;
use nalgebra::{Matrix3, Vector3};
use std::collections::{BTreeMap, HashMap};

/// One surface mesh per plate mesh (elements grouped by the name before `[`), at
/// coordinates `p`, with `divisions` × `divisions` cells per element.
pub fn plate_surfaces(
    model: &StructuralModel,
    p: &[f64],
    grooves: &[GroovedSurface],
    divisions: usize,
) -> Vec<SurfaceMesh> {
    surfaces(model, None, p, grooves, divisions)
}

/// [`plate_surfaces`] at `p` with per-vertex fields against the reference `p0`: the
/// displacement r − r₀ (m) and the Green–Lagrange strain E = ½(FᵀF − I), F = J J₀⁻¹
/// (J = ∂r/∂x, J₀ = ∂r₀/∂x on the element's local x, y, z), in the element's reference
/// frame at the point (t₁ = r₀,x/|r₀,x|, n = r₀,x × r₀,y normalized, t₂ = n × t₁):
/// `E_xx`, `E_yy` (across the element), `E_xy`.
pub fn deformed_plate_surfaces(
    model: &StructuralModel,
    p0: &[f64],
    p: &[f64],
    grooves: &[GroovedSurface],
    divisions: usize,
) -> Vec<SurfaceMesh> {
    surfaces(model, Some(p0), p, grooves, divisions)
}

/// Displacement and (E_xx, E_yy, E_xy) at local point `x` of an element with current and
/// reference coordinates `e`, `e0` ([`deformed_plate_surfaces`]).
fn point_fields(
    element: &icada_solver::elements::Element,
    e0: &[f64],
    e: &[f64],
    x: [f64; 3],
) -> ([f64; 3], [f64; 3]) {
    let (_, gradients) = element.shape_at(x);
    let (mut j, mut j0) = (Matrix3::zeros(), Matrix3::zeros());
    for (k, g) in gradients.iter().enumerate() {
        let (v, v0) = (
            Vector3::from_column_slice(&e[3 * k..3 * k + 3]),
            Vector3::from_column_slice(&e0[3 * k..3 * k + 3]),
        );
        for a in 0..3 {
            j.set_column(a, &(j.column(a) + v * g[a]));
            j0.set_column(a, &(j0.column(a) + v0 * g[a]));
        }
    }
    let (r, r0) = (element.position(e, x), element.position(e0, x));
    let displacement = [r[0] - r0[0], r[1] - r0[1], r[2] - r0[2]];
    let Some(j0_inv) = j0.try_inverse() else {
        return (displacement, [f64::NAN; 3]);
    };
    let f = j * j0_inv;
    let strain = 0.5 * (f.transpose() * f - Matrix3::identity());
    let t1 = j0.column(0).normalize();
    let n = j0.column(0).cross(&j0.column(1)).normalize();
    let q = Matrix3::from_columns(&[t1, n.cross(&t1), n]);
    let local = q.transpose() * strain * q;
    (displacement, [local[(0, 0)], local[(1, 1)], local[(0, 1)]])
}

fn surfaces(
    model: &StructuralModel,
    p0: Option<&[f64]>,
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
            fields: match p0 {
                Some(_) => ["displacement", "E_xx", "E_yy", "E_xy"]
                    .iter()
                    .zip([3, 1, 1, 1])
                    .map(|(name, components)| PointField {
                        name: name.to_string(),
                        components,
                        values: Vec::new(),
                    })
                    .collect(),
                None => Vec::new(),
            },
            ..Default::default()
        });
        let e: Vec<f64> = rec.coordinates.iter().map(|&c| p[c]).collect();
        let e0: Option<Vec<f64>> = p0.map(|p0| rec.coordinates.iter().map(|&c| p0[c]).collect());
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
                let local = [x, eta * w, zeta * t];
                let r = rec.element.position(&e, local);
                points.push(Vector3::new(r[0], r[1], r[2]));
                if let Some(e0) = &e0 {
                    let (u, strain) = point_fields(&rec.element, e0, &e, local);
                    mesh.fields[0].values.extend(u.iter().map(|&v| v as f32));
                    for (field, value) in mesh.fields[1..].iter_mut().zip(strain) {
                        field.values.push(value as f32);
                    }
                }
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
