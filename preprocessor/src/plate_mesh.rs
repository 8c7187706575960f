//! Plate/shell meshers with e₀ from the exact surface (§2.1): flat rectangle, cylindrical
//! panel and torus ring. A surface X(u, v), (u, v) ∈ [0, 1]², is split into n × m elements
//! with parameter sizes l = L_u/n, w = L_v/m; a node at (u, v) gets r = X, r_x = X_u/L_u,
//! r_y = X_v/L_v (tangents per unit element parameter) and r_z the unit normal, so z
//! measures physical thickness. Closed directions (full revolutions) share their seam nodes.

use icada_solver::elements::{Element, ElementError, PlateSpec};
use icada_solver::model::{Coordinate, ElementRecord, Node, StructuralModel};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Exact mid-surface geometry.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    /// Flat rectangle from `origin` along the unit `axes[0]` (`length`) and the unit,
    /// orthogonal `axes[1]` (`width`), normal axes[0] × axes[1].
    Rectangle {
        origin: [f64; 3],
        length: f64,
        width: f64,
        axes: [[f64; 3]; 2],
    },
    /// Cylindrical panel about the Z axis: θ from `start_deg` over `sweep_deg` (u), axial
    /// extent `length` from z = 0 (v), outward normal. 360° closes the panel.
    Cylinder {
        radius: f64,
        length: f64,
        start_deg: f64,
        sweep_deg: f64,
    },
    /// Torus about the Z axis (a tire-like ring): u around the axis, v around the tube of
    /// circular cross-section (`minor_radius`), outward normal. Closed both ways.
    Torus {
        major_radius: f64,
        minor_radius: f64,
    },
}

impl Surface {
    /// Parameter lengths (L_u, L_v) (m).
    pub fn parameter_lengths(&self) -> (f64, f64) {
        match *self {
            Surface::Rectangle { length, width, .. } => (length, width),
            Surface::Cylinder {
                radius,
                length,
                sweep_deg,
                ..
            } => (radius * sweep_deg.to_radians().abs(), length),
            Surface::Torus {
                major_radius,
                minor_radius,
            } => (2.0 * PI * major_radius, 2.0 * PI * minor_radius),
        }
    }

    /// Whether u, v wrap around.
    pub fn closed(&self) -> (bool, bool) {
        match *self {
            Surface::Cylinder { sweep_deg, .. } => ((sweep_deg.abs() - 360.0).abs() < 1e-12, false),
            Surface::Torus { .. } => (true, true),
            Surface::Rectangle { .. } => (false, false),
        }
    }

    /// Exact volume of a shell of thickness t on this mid-surface (m³).
    pub fn shell_volume(&self, t: f64) -> f64 {
        match *self {
            Surface::Rectangle { length, width, .. } => length * width * t,
            Surface::Cylinder {
                radius,
                length,
                sweep_deg,
                ..
            } => sweep_deg.to_radians().abs() * length * radius * t,
            Surface::Torus {
                major_radius,
                minor_radius,
            } => 4.0 * PI * PI * major_radius * minor_radius * t,
        }
    }

    /// X, X_u, X_v and the unit normal at (u, v).
    pub fn evaluate(&self, u: f64, v: f64) -> [Vector3<f64>; 4] {
        let (x, xu, xv) = match *self {
            Surface::Rectangle {
                origin,
                length,
                width,
                axes,
            } => {
                let (a, b) = (Vector3::from(axes[0]), Vector3::from(axes[1]));
                (
                    Vector3::from(origin) + a * (u * length) + b * (v * width),
                    a * length,
                    b * width,
                )
            }
            Surface::Cylinder {
                radius,
                length,
                start_deg,
                sweep_deg,
            } => {
                let sweep = sweep_deg.to_radians();
                let th = start_deg.to_radians() + u * sweep;
                (
                    Vector3::new(radius * th.cos(), radius * th.sin(), v * length),
                    radius * sweep * Vector3::new(-th.sin(), th.cos(), 0.0),
                    Vector3::new(0.0, 0.0, length),
                )
            }
            Surface::Torus {
                major_radius: r,
                minor_radius: a,
            } => {
                let (th, ph) = (2.0 * PI * u, 2.0 * PI * v);
                let rho = r + a * ph.cos();
                (
                    Vector3::new(rho * th.cos(), rho * th.sin(), a * ph.sin()),
                    2.0 * PI * rho * Vector3::new(-th.sin(), th.cos(), 0.0),
                    2.0 * PI
                        * a
                        * Vector3::new(-ph.sin() * th.cos(), -ph.sin() * th.sin(), ph.cos()),
                )
            }
        };
        let n = xu.cross(&xv).normalize();
        [x, xu, xv, n]
    }
}

/// Node and element indices of a meshed plate, for selecting edges and probes.
#[derive(Debug, Clone, PartialEq)]
pub struct PlateMesh {
    /// Model node index at grid position (i, j), i ∈ 0..=n, j ∈ 0..=m (seams repeat).
    pub grid: Vec<Vec<usize>>,
    /// Model element index of element (i, j).
    pub elements: Vec<Vec<usize>>,
    pub n: usize,
    pub m: usize,
    /// Element parameter sizes (l, w) (m).
    pub element_size: (f64, f64),
}

/// Appends a meshed plate to `model` (`spec.length`/`width` are overwritten), with an
/// explicit quadrature rule for the elements of column j (across, along v) where
/// `column_rules[j]` has one (a groove or rib, ch. 3; empty for none).
pub fn add_plate(
    model: &mut StructuralModel,
    name: &str,
    surface: &Surface,
    n: usize,
    m: usize,
    spec: &PlateSpec,
    column_rules: &[Option<Vec<icada_solver::elements::RulePoint>>],
) -> Result<PlateMesh, (usize, usize, ElementError)> {
    let (lu, lv) = surface.parameter_lengths();
    let mut spec = spec.clone();
    spec.length = lu / n as f64;
    spec.width = lv / m as f64;
    let grid = PlateGrid {
        n,
        m,
        closed: surface.closed(),
    };
    add_plate_grid(
        model,
        name,
        &grid,
        |i, j| {
            let [x, xu, xv, normal] = surface.evaluate(i as f64 / n as f64, j as f64 / m as f64);
            [x, xu / lu, xv / lv, normal]
        },
        |_, j| {
            let mut spec = spec.clone();
            if let Some(Some(rule)) = column_rules.get(j) {
                spec.rule = Some(rule.clone());
            }
            spec
        },
    )
}

/// Appends a plate meshed uniformly in the parameters of a NURBS surface (u along x, v
/// along y). The element sizes are l = L_u/n and w = L_v/m with L_u, L_v the arc lengths
/// of the mid-parameter isocurves, so r_x = X_u Δu/L_u and r_y = X_v Δv/L_v per unit of
/// physical element length, r_z the unit normal. A direction whose first and last
/// isocurves coincide (with matching tangents) closes and shares its seam nodes.
pub fn add_nurbs_plate(
    model: &mut StructuralModel,
    name: &str,
    surface: &crate::nurbs::Surface,
    n: usize,
    m: usize,
    spec: &PlateSpec,
) -> Result<PlateMesh, (usize, usize, ElementError)> {
    let ((u0, u1), (v0, v1)) = surface.domain();
    let at = |u: f64, v: f64| surface.derivatives(u, v);
    let arc = |f: &dyn Fn(f64) -> Vector3<f64>| -> f64 {
        let k = 512;
        (0..k)
            .map(|i| (f((i + 1) as f64 / k as f64) - f(i as f64 / k as f64)).norm())
            .sum()
    };
    let vm = 0.5 * (v0 + v1);
    let um = 0.5 * (u0 + u1);
    let lu = arc(&|t| at(u0 + t * (u1 - u0), vm)[0]);
    let lv = arc(&|t| at(um, v0 + t * (v1 - v0))[0]);
    let seam = |a: [Vector3<f64>; 3], b: [Vector3<f64>; 3], k: usize| {
        let size = lu.max(lv);
        (a[0] - b[0]).norm() <= 1e-9 * size && a[k].normalize().dot(&b[k].normalize()) > 1.0 - 1e-12
    };
    let samples = [0.0, 0.37, 0.71, 1.0];
    let closed_u = samples.iter().all(|&t| {
        let v = v0 + t * (v1 - v0);
        seam(at(u0, v), at(u1, v), 1)
    });
    let closed_v = samples.iter().all(|&t| {
        let u = u0 + t * (u1 - u0);
        seam(at(u, v0), at(u, v1), 2)
    });
    let mut spec = spec.clone();
    spec.length = lu / n as f64;
    spec.width = lv / m as f64;
    let grid = PlateGrid {
        n,
        m,
        closed: (closed_u, closed_v),
    };
    add_plate_grid(
        model,
        name,
        &grid,
        |i, j| {
            let u = u0 + (u1 - u0) * i as f64 / n as f64;
            let v = v0 + (v1 - v0) * j as f64 / m as f64;
            let [x, xu, xv] = at(u, v);
            let rx = xu * (u1 - u0) / lu;
            let ry = xv * (v1 - v0) / lv;
            let normal = rx
                .cross(&ry)
                .try_normalize(1e-300)
                .unwrap_or_else(Vector3::z);
            [x, rx, ry, normal]
        },
        |_, _| spec.clone(),
    )
}

/// Grid of a structured plate mesh: n × m elements, seams shared where closed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlateGrid {
    pub n: usize,
    pub m: usize,
    pub closed: (bool, bool),
}

/// Appends a structured plate mesh whose node (i, j) has the vectors `node(i, j)` =
/// [r, r_x, r_y, r_z] and whose element (i, j) the spec `spec(i, j)` (with its l, w, t set).
pub fn add_plate_grid(
    model: &mut StructuralModel,
    name: &str,
    grid_size: &PlateGrid,
    node: impl Fn(usize, usize) -> [Vector3<f64>; 4],
    spec: impl Fn(usize, usize) -> PlateSpec,
) -> Result<PlateMesh, (usize, usize, ElementError)> {
    let PlateGrid {
        n,
        m,
        closed: (closed_u, closed_v),
    } = *grid_size;
    let names = ["r", "r_x", "r_y", "r_z"];
    let mut grid = vec![vec![usize::MAX; m + 1]; n + 1];
    let specs: Vec<Vec<PlateSpec>> = (0..n)
        .map(|i| (0..m).map(|j| spec(i, j)).collect())
        .collect();
    for i in 0..=n {
        for j in 0..=m {
            if closed_u && i == n {
                grid[i][j] = grid[0][j];
                continue;
            }
            if closed_v && j == m {
                grid[i][j] = grid[i][0];
                continue;
            }
            let vectors = node(i, j);
            let near = &specs[i.min(n - 1)][j.min(m - 1)];
            let scales = [1.0, near.length, near.width, 0.5 * near.thickness];
            let first = model.reference.len();
            let id = model.nodes.len();
            for (v, vec) in vectors.iter().enumerate() {
                for c in 0..3 {
                    model.reference.push(vec[c]);
                    model.coordinates.push(Coordinate {
                        node: id,
                        vector: v,
                        component: c,
                    });
                    model.coordinate_scale.push(scales[v]);
                    model.fixed.push(false);
                    model.prescribed.push(0.0);
                }
            }
            model.nodes.push(Node {
                name: format!("{name}/{i},{j}"),
                vectors: names.iter().map(|s| s.to_string()).collect(),
                first_coordinate: first,
            });
            grid[i][j] = id;
        }
    }
    let mut elements = vec![vec![0; m]; n];
    for i in 0..n {
        for j in 0..m {
            let corners = [
                grid[i][j],
                grid[i + 1][j],
                grid[i + 1][j + 1],
                grid[i][j + 1],
            ];
            let coordinates: Vec<usize> = corners
                .iter()
                .flat_map(|&nd| {
                    let f = model.nodes[nd].first_coordinate;
                    f..f + 12
                })
                .collect();
            let e0: Vec<f64> = coordinates.iter().map(|&c| model.reference[c]).collect();
            let element = Element::plate(&specs[i][j], &e0).map_err(|e| (i, j, e))?;
            elements[i][j] = model.elements.len();
            model.elements.push(ElementRecord {
                name: format!("{name}[{i},{j}]"),
                element,
                coordinates,
            });
        }
    }
    let first = &specs[0][0];
    Ok(PlateMesh {
        grid,
        elements,
        n,
        m,
        element_size: (first.length, first.width),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::beam_mesh::empty_model;
    use icada_solver::elements::{Formulation, PlateMaterial, PlateQuadrature};
    use icada_solver::material::LinearElastic;

    fn spec(t: f64) -> PlateSpec {
        PlateSpec {
            formulation: Formulation::Gcm,
            material: PlateMaterial::Isotropic(LinearElastic {
                youngs_modulus: 1e9,
                poisson_ratio: 0.3,
                density: 1000.0,
            }),
            length: 1.0,
            width: 1.0,
            thickness: t,
            shear_correction: 1.0,
            quadrature: PlateQuadrature::default(),
            rule: None,
        }
    }

    #[test]
    fn surface_derivatives_match_finite_differences() {
        for s in [
            Surface::Cylinder {
                radius: 0.7,
                length: 0.4,
                start_deg: 10.0,
                sweep_deg: 120.0,
            },
            Surface::Torus {
                major_radius: 0.5,
                minor_radius: 0.15,
            },
        ] {
            let (u, v, h) = (0.31, 0.62, 1e-6);
            let [_, xu, xv, n] = s.evaluate(u, v);
            let fu = (s.evaluate(u + h, v)[0] - s.evaluate(u - h, v)[0]) / (2.0 * h);
            let fv = (s.evaluate(u, v + h)[0] - s.evaluate(u, v - h)[0]) / (2.0 * h);
            assert!((fu - xu).norm() < 1e-7 && (fv - xv).norm() < 1e-7);
            assert!((n.norm() - 1.0).abs() < 1e-14 && n.dot(&xu).abs() < 1e-12);
        }
    }

    #[test]
    fn closed_torus_shares_seam_nodes() {
        let mut m = empty_model("ring", 3);
        let mesh = add_plate(
            &mut m,
            "t",
            &Surface::Torus {
                major_radius: 0.5,
                minor_radius: 0.15,
            },
            6,
            4,
            &spec(0.01),
            &[],
        )
        .unwrap();
        assert_eq!(m.nodes.len(), 24);
        assert_eq!(m.elements.len(), 24);
        assert_eq!(mesh.grid[6][2], mesh.grid[0][2]);
        assert_eq!(mesh.grid[3][4], mesh.grid[3][0]);
    }
}
