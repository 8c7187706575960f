//! Model file → solver [`StructuralModel`]: checks every input with file:line diagnostics,
//! meshes the beams (`beam_mesh`), applies clamps, loads and probes.

use crate::beam_mesh::{add_beam, empty_model, CentreLine};
use icada_formats::model_file::{LoadedModel, NodeRef};
use icada_formats::{InputError, KeyPath};
use icada_solver::elements::{BeamSpec, ElementKind, Formulation, QuadratureOrder};
use icada_solver::material::{LinearElastic, Plane};
use icada_solver::model::{Probe, StructuralModel};
use icada_solver::statics::StaticSettings;
use std::collections::HashMap;

/// Changes applied to every beam, used by validation sweeps over one sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub kind: Option<ElementKind>,
    pub elements: Option<usize>,
    pub formulation: Option<Formulation>,
    pub plane: Option<Plane>,
}

/// A solver model with the static settings of its file.
#[derive(Debug, Clone)]
pub struct BuiltModel {
    pub model: StructuralModel,
    pub settings: StaticSettings,
}

struct BeamInfo {
    kind: ElementKind,
    nodes: Vec<usize>,
    first_element: usize,
    element_length: f64,
}

fn root(key: &str) -> KeyPath {
    KeyPath::default().key(key)
}

/// Parses an element-kind name.
pub fn parse_kind(s: &str) -> Option<ElementKind> {
    ElementKind::ALL.into_iter().find(|k| k.name() == s)
}

/// Builds the structural model of a parsed model file.
pub fn build_structural(
    loaded: &LoadedModel,
    overrides: &Overrides,
) -> Result<BuiltModel, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);

    let mut materials = HashMap::new();
    for (i, mat) in m.materials.iter().enumerate() {
        let at = |k: &str| root("material").index(i).key(k);
        if !(mat.youngs_modulus > 0.0 && mat.youngs_modulus.is_finite()) {
            return Err(err(
                at("youngs_modulus"),
                format!("must be positive, got {}", mat.youngs_modulus),
            ));
        }
        if !(mat.poisson_ratio > -1.0 && mat.poisson_ratio < 0.5) {
            return Err(err(
                at("poisson_ratio"),
                format!("must lie in (-1, 0.5), got {}", mat.poisson_ratio),
            ));
        }
        if !(mat.density >= 0.0 && mat.density.is_finite()) {
            return Err(err(
                at("density"),
                format!("must be non-negative, got {}", mat.density),
            ));
        }
        let value = LinearElastic {
            youngs_modulus: mat.youngs_modulus,
            poisson_ratio: mat.poisson_ratio,
            density: mat.density,
        };
        if materials.insert(mat.name.clone(), value).is_some() {
            return Err(err(
                at("name"),
                format!("duplicate material name `{}`", mat.name),
            ));
        }
    }
    if m.beams.is_empty() {
        return Err(err(
            KeyPath::default(),
            "the model has no [[beam]]".to_string(),
        ));
    }

    let mut dimension = None;
    let mut model = empty_model(&m.name, 2);
    let mut beams: HashMap<String, BeamInfo> = HashMap::new();
    for (i, b) in m.beams.iter().enumerate() {
        let at = |k: &str| root("beam").index(i).key(k);
        let kind = match overrides.kind {
            Some(k) => k,
            None => parse_kind(&b.element).ok_or_else(|| {
                let names: Vec<_> = ElementKind::ALL.iter().map(|k| k.name()).collect();
                err(
                    at("element"),
                    format!(
                        "unknown element `{}` (expected one of {})",
                        b.element,
                        names.join(", ")
                    ),
                )
            })?,
        };
        let formulation = match overrides.formulation {
            Some(f) => f,
            None => Formulation::parse(&b.formulation).ok_or_else(|| {
                let names: Vec<_> = Formulation::ALL.iter().map(|f| f.name()).collect();
                err(
                    at("formulation"),
                    format!(
                        "unknown formulation `{}` (expected one of {})",
                        b.formulation,
                        names.join(", ")
                    ),
                )
            })?,
        };
        if !kind.formulations().contains(&formulation) {
            let names: Vec<_> = kind.formulations().iter().map(|f| f.name()).collect();
            return Err(err(
                at("formulation"),
                format!(
                    "{} is not available for {} (available: {})",
                    formulation.name(),
                    kind.name(),
                    names.join(", ")
                ),
            ));
        }
        let plane = match (overrides.plane, b.plane.as_deref()) {
            (Some(p), _) => p,
            (None, None | Some("stress")) => Plane::Stress,
            (None, Some("strain")) => Plane::Strain,
            (None, Some(other)) => {
                return Err(err(
                    at("plane"),
                    format!("unknown plane assumption `{other}` (expected stress or strain)"),
                ))
            }
        };
        if kind.dimension() == 3 && b.plane.is_some() {
            return Err(err(
                at("plane"),
                format!(
                    "{} is spatial; `plane` applies to planar elements only",
                    kind.name()
                ),
            ));
        }
        let material = *materials.get(&b.material).ok_or_else(|| {
            err(
                at("material"),
                format!("no material named `{}`", b.material),
            )
        })?;
        let elements = match overrides.elements {
            Some(n) => n as i64,
            None => b.elements,
        };
        if !(1..=1_000_000).contains(&elements) {
            return Err(err(
                at("elements"),
                format!("must be between 1 and 1000000, got {elements}"),
            ));
        }
        for (key, value) in [("height", b.height), ("width", b.width)] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(err(at(key), format!("must be positive, got {value}")));
            }
        }
        let shear_correction = match b.shear_correction {
            Some(k) if !(k > 0.0 && k.is_finite()) => {
                return Err(err(
                    at("shear_correction"),
                    format!("must be positive, got {k}"),
                ))
            }
            Some(k) => k,
            None => kind.default_shear_correction(&material),
        };
        let quadrature = match b.quadrature {
            None => QuadratureOrder::default(),
            Some(q) => {
                for (key, n) in [
                    ("length", q.length),
                    ("height", q.height),
                    ("width", q.width),
                ] {
                    if !(1..=20).contains(&n) {
                        return Err(err(
                            at("quadrature").key(key),
                            format!("must be between 1 and 20 points, got {n}"),
                        ));
                    }
                }
                QuadratureOrder {
                    length: q.length as usize,
                    height: q.height as usize,
                    width: q.width as usize,
                }
            }
        };
        let dim = kind.dimension();
        match dimension {
            None => dimension = Some(dim),
            Some(d) if d != dim => {
                return Err(err(
                    at("element"),
                    format!("{} is {dim}-D but earlier beams are {d}-D", kind.name()),
                ))
            }
            _ => {}
        }
        let line = match (&b.line, &b.arc) {
            (Some(l), None) => {
                for (key, v) in [("start", &l.start), ("end", &l.end)] {
                    if v.len() != dim || v.iter().any(|x| !x.is_finite()) {
                        return Err(err(
                            at("line").key(key),
                            format!("needs {dim} finite components, got {:?}", v),
                        ));
                    }
                }
                if let Some(h) = &l.height_direction {
                    if h.len() != 3 || dim != 3 {
                        return Err(err(
                            at("line").key("height_direction"),
                            "needs 3 components and a spatial element".to_string(),
                        ));
                    }
                }
                let c = CentreLine::Line {
                    start: l.start.clone(),
                    end: l.end.clone(),
                    height_direction: l.height_direction.clone(),
                };
                if c.length() <= 0.0 {
                    return Err(err(at("line"), "start and end coincide".to_string()));
                }
                c
            }
            (None, Some(a)) => {
                if dim != 2 {
                    return Err(err(
                        at("arc"),
                        "arcs are available for planar elements only".to_string(),
                    ));
                }
                if !(a.radius > 0.0 && a.radius.is_finite()) {
                    return Err(err(
                        at("arc").key("radius"),
                        format!("must be positive, got {}", a.radius),
                    ));
                }
                if a.sweep_deg == 0.0 || !a.sweep_deg.is_finite() || a.sweep_deg.abs() > 360.0 {
                    return Err(err(
                        at("arc").key("sweep_deg"),
                        format!("must be non-zero and at most 360, got {}", a.sweep_deg),
                    ));
                }
                CentreLine::Arc {
                    center: a.center,
                    radius: a.radius,
                    start_deg: a.start_deg,
                    sweep_deg: a.sweep_deg,
                }
            }
            _ => {
                return Err(err(
                    root("beam").index(i),
                    "give exactly one of `line` or `arc`".to_string(),
                ))
            }
        };
        let spec = BeamSpec {
            kind,
            formulation,
            plane,
            material,
            shear_correction,
            length: line.length() / elements as f64,
            height: b.height,
            width: b.width,
            quadrature,
        };
        let first_element = model.elements.len();
        model.dimension = dim;
        let nodes = add_beam(&mut model, &b.name, &line, elements as usize, &spec)
            .map_err(|e| err(root("beam").index(i), e.to_string()))?;
        let info = BeamInfo {
            kind,
            nodes,
            first_element,
            element_length: spec.length,
        };
        if beams.insert(b.name.clone(), info).is_some() {
            return Err(err(at("name"), format!("duplicate beam name `{}`", b.name)));
        }
    }

    let beam_of = |path: KeyPath, name: &str| {
        beams
            .get(name)
            .ok_or_else(|| err(path, format!("no beam named `{name}`")))
    };
    let node_of = |path: KeyPath, info: &BeamInfo, node: &NodeRef| -> Result<usize, InputError> {
        let n = info.nodes.len();
        let index = match node {
            NodeRef::Named(s) if s == "first" => 0,
            NodeRef::Named(s) if s == "last" => n - 1,
            NodeRef::Index(i) if *i >= 0 && (*i as usize) < n => *i as usize,
            NodeRef::Index(i) => {
                return Err(err(
                    path,
                    format!("node {i} does not exist (the beam has nodes 0..={})", n - 1),
                ))
            }
            NodeRef::Named(s) => {
                return Err(err(
                    path,
                    format!("unknown node `{s}` (use \"first\", \"last\" or an index)"),
                ))
            }
        };
        Ok(index)
    };

    for (i, c) in m.clamps.iter().enumerate() {
        let at = |k: &str| root("clamp").index(i).key(k);
        let info = beam_of(at("beam"), &c.beam)?;
        let node = node_of(at("node"), info, &c.node)?;
        let first = model.nodes[info.nodes[node]].first_coordinate;
        let names = info.kind.vector_names();
        let dim = info.kind.dimension();
        if c.coordinates.is_empty() {
            return Err(err(at("coordinates"), "lists no coordinates".to_string()));
        }
        for (j, spec) in c.coordinates.iter().enumerate() {
            let path = at("coordinates").index(j);
            let selected = select_coordinates(spec, names, dim).ok_or_else(|| {
                err(
                    path,
                    format!(
                        "unknown coordinate `{spec}` for {} (expected all, {} or e.g. r_y[1])",
                        info.kind.name(),
                        names.join(", ")
                    ),
                )
            })?;
            for offset in selected {
                model.fixed[first + offset] = true;
            }
        }
    }

    let dim = model.dimension;
    for (i, l) in m.loads.iter().enumerate() {
        let at = |k: &str| root("load").index(i).key(k);
        let info = beam_of(at("beam"), &l.beam)?;
        let node = node_of(at("node"), info, &l.node)?;
        let names = info.kind.vector_names();
        let v = names
            .iter()
            .position(|n| *n == l.coordinate)
            .ok_or_else(|| {
                err(
                    at("coordinate"),
                    format!(
                        "unknown coordinate `{}` for {} (expected {})",
                        l.coordinate,
                        info.kind.name(),
                        names.join(", ")
                    ),
                )
            })?;
        if l.force.len() != dim || l.force.iter().any(|f| !f.is_finite()) {
            return Err(err(
                at("force"),
                format!("needs {dim} finite components, got {:?}", l.force),
            ));
        }
        if !l.factor.is_finite() {
            return Err(err(at("factor"), "must be finite".to_string()));
        }
        let first = model.nodes[info.nodes[node]].first_coordinate + v * dim;
        for (a, f) in l.force.iter().enumerate() {
            model.nodal_loads[first + a] += f * l.factor;
        }
    }

    if let Some(g) = &m.gravity {
        if g.len() != dim || g.iter().any(|x| !x.is_finite()) {
            return Err(err(
                root("gravity"),
                format!("needs {dim} finite components, got {g:?}"),
            ));
        }
        model.gravity = Some(g.clone());
    }

    let mut probe_names = std::collections::HashSet::new();
    for (i, p) in m.probes.iter().enumerate() {
        let at = |k: &str| root("probe").index(i).key(k);
        if !probe_names.insert(p.name.clone()) {
            return Err(err(
                at("name"),
                format!("duplicate probe name `{}`", p.name),
            ));
        }
        let info = beam_of(at("beam"), &p.beam)?;
        let n_el = info.nodes.len() - 1;
        let (element, xi) = match (&p.node, p.element, p.xi) {
            (Some(node), None, None) => {
                let k = node_of(at("node"), info, node)?;
                if k == n_el {
                    (n_el - 1, 1.0)
                } else {
                    (k, 0.0)
                }
            }
            (None, Some(e), xi) => {
                if e < 0 || e as usize >= n_el {
                    return Err(err(
                        at("element"),
                        format!(
                            "element {e} does not exist (the beam has elements 0..={})",
                            n_el - 1
                        ),
                    ));
                }
                let xi = xi.unwrap_or(0.5);
                if !(0.0..=1.0).contains(&xi) {
                    return Err(err(at("xi"), format!("must lie in [0, 1], got {xi}")));
                }
                (e as usize, xi)
            }
            _ => {
                return Err(err(
                    root("probe").index(i),
                    "give either `node`, or `element` with optional `xi`".to_string(),
                ))
            }
        };
        model.probes.push(Probe {
            name: p.name.clone(),
            element: info.first_element + element,
            local: [xi * info.element_length, p.y, p.z],
        });
    }

    let s = &m.statics;
    let at = |k: &str| root("static").key(k);
    if !(1..=100_000).contains(&s.load_steps) {
        return Err(err(
            at("load_steps"),
            format!("must be between 1 and 100000, got {}", s.load_steps),
        ));
    }
    if !(1..=1000).contains(&s.max_iterations) {
        return Err(err(
            at("max_iterations"),
            format!("must be between 1 and 1000, got {}", s.max_iterations),
        ));
    }
    for (key, v) in [
        ("residual_tolerance", s.residual_tolerance),
        ("increment_tolerance", s.increment_tolerance),
    ] {
        if !(v > 0.0 && v < 1.0) {
            return Err(err(at(key), format!("must lie in (0, 1), got {v}")));
        }
    }
    let settings = StaticSettings {
        load_steps: s.load_steps as usize,
        max_iterations: s.max_iterations as usize,
        residual_tolerance: s.residual_tolerance,
        increment_tolerance: s.increment_tolerance,
        ..StaticSettings::default()
    };
    Ok(BuiltModel { model, settings })
}

/// Offsets within a node of a coordinate selection: `all`, a vector name, or `name[i]`.
fn select_coordinates(spec: &str, names: &[&str], dim: usize) -> Option<Vec<usize>> {
    if spec == "all" {
        return Some((0..names.len() * dim).collect());
    }
    let (name, component) = match spec.split_once('[') {
        Some((n, rest)) => {
            let c: usize = rest.strip_suffix(']')?.parse().ok()?;
            if c >= dim {
                return None;
            }
            (n, Some(c))
        }
        None => (spec, None),
    };
    let v = names.iter().position(|n| *n == name)?;
    Some(match component {
        Some(c) => vec![v * dim + c],
        None => (0..dim).map(|c| v * dim + c).collect(),
    })
}
