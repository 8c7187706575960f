//! Beam meshers: straight lines (2-D or 3-D) and circular arcs (2-D), split into N equal
//! elements, with nodal e₀ taken from the exact centre line: r on the curve, r_x the unit
//! tangent, r_y (and r_z) the unit section directions, r_yy = 0 (§2.1, §4.6.3). With unit
//! gradients the element parameter length l is the arc length of the element.

use icada_solver::elements::{BeamSpec, Element, ElementError, ElementKind};
use icada_solver::model::{Coordinate, ElementRecord, Node, StructuralModel};
use nalgebra::Vector3;

/// Centre-line geometry of one beam.
#[derive(Debug, Clone, PartialEq)]
pub enum CentreLine {
    /// From `start` to `end`; `height_direction` (3-D) fixes r_y (default: the global axis
    /// least aligned with the line, made orthogonal).
    Line {
        start: Vec<f64>,
        end: Vec<f64>,
        height_direction: Option<Vec<f64>>,
    },
    /// Planar arc about `center` with `radius`, from angle `start_deg` sweeping `sweep_deg`
    /// (positive counter-clockwise). r_y is the tangent turned by +90°.
    Arc {
        center: [f64; 2],
        radius: f64,
        start_deg: f64,
        sweep_deg: f64,
    },
}

impl CentreLine {
    pub fn length(&self) -> f64 {
        match self {
            CentreLine::Line { start, end, .. } => start
                .iter()
                .zip(end)
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt(),
            CentreLine::Arc {
                radius, sweep_deg, ..
            } => radius * sweep_deg.to_radians().abs(),
        }
    }

    /// Nodal vectors [r, r_x, r_y, (r_z)] at arc-length fraction t ∈ [0, 1].
    fn frame(&self, t: f64, dim: usize) -> Vec<Vec<f64>> {
        match self {
            CentreLine::Line {
                start,
                end,
                height_direction,
            } => {
                let s =
                    Vector3::from_iterator((0..3).map(|i| start.get(i).copied().unwrap_or(0.0)));
                let e = Vector3::from_iterator((0..3).map(|i| end.get(i).copied().unwrap_or(0.0)));
                let tangent = (e - s).normalize();
                let r = s + t * (e - s);
                if dim == 2 {
                    return vec![
                        vec![r[0], r[1]],
                        vec![tangent[0], tangent[1]],
                        vec![-tangent[1], tangent[0]],
                    ];
                }
                let hint = match height_direction {
                    Some(h) => Vector3::new(h[0], h[1], h[2]),
                    None => {
                        let least = (0..3)
                            .min_by(|&a, &b| tangent[a].abs().total_cmp(&tangent[b].abs()))
                            .expect("three axes");
                        Vector3::ith(least, 1.0)
                    }
                };
                let ny = (hint - tangent * tangent.dot(&hint)).normalize();
                let nz = tangent.cross(&ny);
                vec![
                    r.as_slice().to_vec(),
                    tangent.as_slice().to_vec(),
                    ny.as_slice().to_vec(),
                    nz.as_slice().to_vec(),
                ]
            }
            CentreLine::Arc {
                center,
                radius,
                start_deg,
                sweep_deg,
            } => {
                let sweep = sweep_deg.to_radians();
                let th = start_deg.to_radians() + t * sweep;
                let sign = sweep.signum();
                let tangent = [-th.sin() * sign, th.cos() * sign];
                vec![
                    vec![center[0] + radius * th.cos(), center[1] + radius * th.sin()],
                    tangent.to_vec(),
                    vec![-tangent[1], tangent[0]],
                ]
            }
        }
    }
}

/// Appends a meshed beam to `model`: `elements` equal elements of `spec` (its `length` is
/// overwritten with the element length). Returns the indices of the new nodes.
pub fn add_beam(
    model: &mut StructuralModel,
    name: &str,
    line: &CentreLine,
    elements: usize,
    spec: &BeamSpec,
) -> Result<Vec<usize>, ElementError> {
    let kind = spec.kind;
    let dim = kind.dimension();
    let names = kind.vector_names();
    let mut spec = spec.clone();
    spec.length = line.length() / elements as f64;
    let mut node_ids = Vec::with_capacity(elements + 1);
    for i in 0..=elements {
        let frame = line.frame(i as f64 / elements as f64, dim);
        let first = model.reference.len();
        let node_index = model.nodes.len();
        for (v, vname) in names.iter().enumerate() {
            let values = match frame.get(v) {
                Some(values) if *vname != "r_yy" => values.clone(),
                _ => vec![0.0; dim],
            };
            let scale = match *vname {
                "r" => 1.0,
                "r_x" => spec.length,
                "r_y" => 0.5 * spec.height,
                "r_z" => 0.5 * spec.width,
                "r_yy" => spec.height * spec.height / 8.0,
                _ => 1.0,
            };
            for (c, value) in values.iter().enumerate() {
                model.reference.push(*value);
                model.coordinate_scale.push(scale);
                model.coordinates.push(Coordinate {
                    node: node_index,
                    vector: v,
                    component: c,
                });
                model.fixed.push(false);
                model.prescribed.push(0.0);
            }
        }
        model.nodes.push(Node {
            name: format!("{name}/{i}"),
            vectors: names.iter().map(|s| s.to_string()).collect(),
            first_coordinate: first,
        });
        node_ids.push(node_index);
    }
    let per_node = kind.coordinates_per_node();
    for i in 0..elements {
        let a = model.nodes[node_ids[i]].first_coordinate;
        let b = model.nodes[node_ids[i + 1]].first_coordinate;
        let coordinates: Vec<usize> = (a..a + per_node).chain(b..b + per_node).collect();
        let e0: Vec<f64> = coordinates.iter().map(|&c| model.reference[c]).collect();
        let element = Element::beam(&spec, &e0)?;
        model.elements.push(ElementRecord {
            name: format!("{name}[{i}]"),
            element,
            coordinates,
        });
    }
    Ok(node_ids)
}

/// An empty model of the given dimension.
pub fn empty_model(name: &str, dimension: usize) -> StructuralModel {
    StructuralModel {
        name: name.to_string(),
        dimension,
        nodes: Vec::new(),
        coordinates: Vec::new(),
        reference: Vec::new(),
        elements: Vec::new(),
        coordinate_scale: Vec::new(),
        fixed: Vec::new(),
        prescribed: Vec::new(),
        load_sets: Vec::new(),
        probes: Vec::new(),
        linear_rows: Vec::new(),
        reduction: Default::default(),
        eliminated: true,
        redundant_rows: Vec::new(),
        rigidity: Vec::new(),
        initial_velocity: Vec::new(),
        pressures: Vec::new(),
    }
}

/// Dimension of a kind (re-exported for callers building models).
pub fn dimension_of(kind: ElementKind) -> usize {
    kind.dimension()
}

#[cfg(test)]
mod tests {
    use super::*;
    use icada_solver::elements::{Formulation, QuadratureOrder};
    use icada_solver::material::{LinearElastic, Plane};

    fn spec(kind: ElementKind) -> BeamSpec {
        let material = LinearElastic {
            youngs_modulus: 2e11,
            poisson_ratio: 0.3,
            density: 1000.0,
        };
        BeamSpec {
            kind,
            formulation: Formulation::Gcm,
            plane: Plane::Stress,
            material,
            shear_correction: 1.0,
            length: 1.0,
            height: 0.05,
            width: 0.05,
            quadrature: QuadratureOrder::default(),
        }
    }

    #[test]
    fn quarter_arc_nodes_lie_on_the_circle_with_unit_tangents() {
        let r = 2.0 / std::f64::consts::PI;
        let arc = CentreLine::Arc {
            center: [0.0, r],
            radius: r,
            start_deg: -90.0,
            sweep_deg: 90.0,
        };
        assert!((arc.length() - 1.0).abs() < 1e-15);
        let mut m = empty_model("arc", 2);
        let nodes = add_beam(&mut m, "b", &arc, 8, &spec(ElementKind::Beam2dOmarShabana)).unwrap();
        for &n in &nodes {
            let c = m.nodes[n].first_coordinate;
            let p = &m.reference[c..c + 6];
            assert!(((p[0]).hypot(p[1] - r) - r).abs() < 1e-14);
            assert!((p[2].hypot(p[3]) - 1.0).abs() < 1e-14);
            assert!((p[2] * p[4] + p[3] * p[5]).abs() < 1e-14);
        }
        let first = &m.reference[0..4];
        for (a, b) in first.iter().zip([0.0, 0.0, 1.0, 0.0]) {
            assert!((a - b).abs() < 1e-15, "{first:?}");
        }
        let last = m.nodes[*nodes.last().unwrap()].first_coordinate;
        assert!(
            (m.reference[last + 2]).abs() < 1e-15 && (m.reference[last + 3] - 1.0).abs() < 1e-15
        );
    }

    #[test]
    fn mesh_mass_equals_density_times_volume() {
        let r = 2.0 / std::f64::consts::PI;
        let arc = CentreLine::Arc {
            center: [0.0, r],
            radius: r,
            start_deg: -90.0,
            sweep_deg: 90.0,
        };
        let line = CentreLine::Line {
            start: vec![0.0, 0.0, 0.0],
            end: vec![1.0, 2.0, 2.0],
            height_direction: None,
        };
        let mut m = empty_model("line", 3);
        add_beam(
            &mut m,
            "b",
            &line,
            4,
            &spec(ElementKind::Beam3dYakoubShabana),
        )
        .unwrap();
        let exact = 1000.0 * 3.0 * 0.05 * 0.05;
        assert!((m.mass() - exact).abs() <= 1e-12 * exact);
        // Curved: r_y is interpolated linearly between unit nodal normals, so its length dips
        // by ≈ Δθ²/8 inside an element and the area converges at second order.
        let mut errors = Vec::new();
        for n in [4, 8, 16] {
            let mut m = empty_model("arc", 2);
            add_beam(&mut m, "b", &arc, n, &spec(ElementKind::Beam2dOmarShabana)).unwrap();
            let exact = 1000.0 * 1.0 * 0.05 * 0.05;
            errors.push((m.mass() - exact).abs() / exact);
        }
        assert!(
            errors[0] / errors[1] > 3.8 && errors[1] / errors[2] > 3.8,
            "{errors:?}"
        );
        assert!(errors[2] < 1e-3, "{errors:?}");
    }
}
