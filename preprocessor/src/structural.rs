//! Model file → solver [`StructuralModel`]: checks every input with file:line diagnostics,
//! meshes the beams (`beam_mesh`), applies clamps, loads and probes.

use crate::beam_mesh::{add_beam, empty_model, CentreLine};
use crate::connectivity::{
    add_reference_node, connect_meshes, connect_to_reference, finish, ConstraintRecord,
    Discontinuity, EliminationSummary, MeshExtent, Options, Tie,
};
use crate::plate_mesh::{add_plate, PlateMesh, Surface};
use icada_formats::model_file::{DynamicsInput, TimeFunctionInput};
use icada_formats::model_file::{LoadedModel, NodeRef};
use icada_formats::{InputError, KeyPath};
use icada_solver::dynamics::DynamicSettings;
use icada_solver::elements::{
    BeamSpec, ElementKind, Formulation, Layer, Orthotropic, PlateMaterial, PlateSpec,
    QuadratureOrder,
};
use icada_solver::material::{LinearElastic, Plane};
use icada_solver::model::{LoadSet, Probe, StructuralModel};
use icada_solver::statics::StaticSettings;
use icada_solver::time_function::TimeFunction;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Changes applied to every beam, used by validation sweeps over one sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub kind: Option<ElementKind>,
    pub elements: Option<usize>,
    /// Plate mesh n × m.
    pub mesh: Option<[usize; 2]>,
    pub formulation: Option<Formulation>,
    pub plane: Option<Plane>,
}

/// The structural part of a compilation: the solver model with the static (and, if given,
/// dynamic) settings of its file, its preprocessing record and its meshes by name (for the
/// joints that name mesh nodes).
#[derive(Debug)]
pub(crate) struct StructuralBuild {
    pub model: StructuralModel,
    pub settings: StaticSettings,
    pub dynamics: Option<DynamicSettings>,
    /// Sources of the constant linear rows (connections, connectivity, discontinuities).
    pub constraints: Vec<ConstraintRecord>,
    pub discontinuities: Vec<Discontinuity>,
    pub elimination: EliminationSummary,
    /// Meshed tires: geometry and fit errors, grooves, mass.
    pub tires: Vec<crate::tire_input::TireReport>,
    /// Meshes by name, for selecting nodes later (joints).
    meshes: HashMap<String, MeshInfo>,
}

#[derive(Debug)]
struct BeamInfo {
    kind: ElementKind,
    nodes: Vec<usize>,
    first_element: usize,
    element_length: f64,
}

/// One mesh or reference node of a built model, for reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeshSummary {
    pub name: String,
    /// Element kind (`reference-node` for reference nodes).
    pub kind: String,
    pub elements: usize,
    pub nodes: usize,
    /// Mass of its elements (kg).
    pub mass: f64,
}

impl StructuralBuild {
    /// The meshes and reference nodes, sorted by name.
    pub fn mesh_summaries(&self) -> Vec<MeshSummary> {
        let mut names: Vec<&String> = self.meshes.keys().collect();
        names.sort();
        names
            .into_iter()
            .map(|name| {
                let info = &self.meshes[name];
                let (elements, nodes): (Vec<usize>, usize) = match info {
                    MeshInfo::Reference { element, .. } => (vec![*element], 1),
                    _ => {
                        let ext = info.extent(name).expect("a mesh");
                        (ext.elements, ext.nodes.len())
                    }
                };
                MeshSummary {
                    name: name.clone(),
                    kind: info.kind().name().to_string(),
                    mass: elements
                        .iter()
                        .map(|&e| self.model.elements[e].element.mass())
                        .sum(),
                    elements: elements.len(),
                    nodes,
                }
            })
            .collect()
    }
}

/// A meshed beam or plate, or a reference node, by name.
#[derive(Debug)]
enum MeshInfo {
    Beam(BeamInfo),
    Plate(PlateMesh),
    Reference { node: usize, element: usize },
}

impl MeshInfo {
    fn kind(&self) -> ElementKind {
        match self {
            MeshInfo::Beam(b) => b.kind,
            MeshInfo::Plate(_) => ElementKind::Plate3443,
            MeshInfo::Reference { .. } => ElementKind::ReferenceNode,
        }
    }

    /// Nodes and elements of a mesh (None for reference nodes).
    fn extent(&self, name: &str) -> Option<MeshExtent> {
        match self {
            MeshInfo::Beam(b) => Some(MeshExtent {
                name: name.to_string(),
                nodes: b.nodes.clone(),
                elements: (b.first_element..b.first_element + b.nodes.len() - 1).collect(),
            }),
            MeshInfo::Plate(p) => {
                let mut nodes: Vec<usize> = p.grid.iter().flatten().copied().collect();
                nodes.sort_unstable();
                nodes.dedup();
                Some(MeshExtent {
                    name: name.to_string(),
                    nodes,
                    elements: p.elements.iter().flatten().copied().collect(),
                })
            }
            MeshInfo::Reference { .. } => None,
        }
    }
}

fn root(key: &str) -> KeyPath {
    KeyPath::default().key(key)
}

/// Parses an element-kind name.
pub fn parse_kind(s: &str) -> Option<ElementKind> {
    ElementKind::ALL.into_iter().find(|k| k.name() == s)
}

/// Builds the structural model of a parsed model file.
pub(crate) fn build_structural(
    loaded: &LoadedModel,
    overrides: &Overrides,
) -> Result<StructuralBuild, InputError> {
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
        let poisson_ratio = match (mat.poisson_ratio, mat.shear_modulus) {
            (Some(nu), None) => {
                if !(nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        at("poisson_ratio"),
                        format!("must lie in (-1, 0.5), got {nu}"),
                    ));
                }
                nu
            }
            (None, Some(g)) => {
                let nu = mat.youngs_modulus / (2.0 * g) - 1.0;
                if !(g > 0.0 && nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        at("shear_modulus"),
                        format!("G = {g} gives ν = E/(2G) − 1 = {nu}, outside (-1, 0.5)"),
                    ));
                }
                nu
            }
            _ => {
                return Err(err(
                    root("material").index(i),
                    "give exactly one of `poisson_ratio` or `shear_modulus`".to_string(),
                ))
            }
        };
        if !(mat.density >= 0.0 && mat.density.is_finite()) {
            return Err(err(
                at("density"),
                format!("must be non-negative, got {}", mat.density),
            ));
        }
        let value = LinearElastic {
            youngs_modulus: mat.youngs_modulus,
            poisson_ratio,
            density: mat.density,
        };
        if materials.insert(mat.name.clone(), value).is_some() {
            return Err(err(
                at("name"),
                format!("duplicate material name `{}`", mat.name),
            ));
        }
    }
    let mut orthotropics = HashMap::new();
    for (i, o) in m.orthotropics.iter().enumerate() {
        let value = Orthotropic {
            youngs_moduli: o.youngs_moduli,
            poisson_ratios: o.poisson_ratios,
            shear_moduli: o.shear_moduli,
            density: o.density,
        };
        if orthotropics.insert(o.name.clone(), value).is_some() || materials.contains_key(&o.name) {
            return Err(err(
                root("orthotropic").index(i).key("name"),
                format!("duplicate material name `{}`", o.name),
            ));
        }
    }
    let mut laminates = HashMap::new();
    for (i, lam) in m.laminates.iter().enumerate() {
        let mut layers = Vec::new();
        if lam.layers.is_empty() {
            return Err(err(
                root("laminate").index(i).key("layers"),
                "needs at least one layer".to_string(),
            ));
        }
        for (j, ly) in lam.layers.iter().enumerate() {
            let at = |k: &str| root("laminate").index(i).key("layers").index(j).key(k);
            let material = match (orthotropics.get(&ly.material), materials.get(&ly.material)) {
                (Some(o), _) => *o,
                (None, Some(iso)) => Orthotropic::isotropic(iso),
                _ => {
                    return Err(err(
                        at("material"),
                        format!("no material named `{}`", ly.material),
                    ))
                }
            };
            if !(ly.thickness > 0.0 && ly.thickness.is_finite()) {
                return Err(err(
                    at("thickness"),
                    format!("must be positive, got {}", ly.thickness),
                ));
            }
            layers.push(Layer {
                thickness: ly.thickness,
                material,
                angle_deg: ly.angle_deg,
            });
        }
        laminates.insert(lam.name.clone(), layers);
    }
    let mut rubbers = HashMap::new();
    for (i, r) in m.mooney_rivlins.iter().enumerate() {
        let at = |k: &str| root("mooney_rivlin").index(i).key(k);
        for (key, v, strict) in [
            ("mu10", r.mu10, true),
            ("mu01", r.mu01, false),
            ("k", r.k, true),
        ] {
            if !(v.is_finite() && if strict { v > 0.0 } else { v >= 0.0 }) {
                let need = if strict { "positive" } else { "non-negative" };
                return Err(err(
                    at(key),
                    format!("Mooney–Rivlin coefficient must be {need}, got {v}"),
                ));
            }
        }
        rubbers.insert(
            r.name.clone(),
            PlateMaterial::MooneyRivlin {
                mu10: r.mu10,
                mu01: r.mu01,
                k: r.k,
                density: r.density,
            },
        );
    }
    if m.beams.is_empty()
        && m.plates.is_empty()
        && m.bodies.is_empty()
        && m.ffr_bodies.is_empty()
        && m.tires.is_empty()
        && m.airless_tires.is_empty()
        && m.reference_nodes.is_empty()
    {
        return Err(err(
            KeyPath::default(),
            "the model has no [[beam]], [[plate]], [[tire]], [[airless_tire]], [[body]] or [[ffr_body]]"
                .to_string(),
        ));
    }

    let mut dimension = None;
    let mut model = empty_model(
        &m.name,
        if m.beams.is_empty() && m.plates.is_empty() {
            3
        } else {
            2
        },
    );
    let mut beams: HashMap<String, MeshInfo> = HashMap::new();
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
                    check_points(&err, at("quadrature").key(key), n)?;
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
        let info = MeshInfo::Beam(BeamInfo {
            kind,
            nodes,
            first_element,
            element_length: spec.length,
        });
        if beams.insert(b.name.clone(), info).is_some() {
            return Err(err(at("name"), format!("duplicate beam name `{}`", b.name)));
        }
    }

    for (i, pl) in m.plates.iter().enumerate() {
        let at = |k: &str| root("plate").index(i).key(k);
        let formulation = match overrides.formulation {
            Some(f) => f,
            None => Formulation::parse(&pl.formulation).ok_or_else(|| {
                err(
                    at("formulation"),
                    format!("unknown formulation `{}`", pl.formulation),
                )
            })?,
        };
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
        let tables = crate::tire_input::Materials {
            isotropic: &materials,
            laminates: &laminates,
            rubbers: &rubbers,
        };
        let material = tables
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
        let [n, mm] = match overrides.mesh {
            Some([a, b]) => [a as i64, b as i64],
            None => pl.mesh,
        };
        if !(1..=10_000).contains(&n) || !(1..=10_000).contains(&mm) {
            return Err(err(
                at("mesh"),
                format!("needs 1 to 10000 elements each way, got [{n}, {mm}]"),
            ));
        }
        let shear_correction = pl.shear_correction.unwrap_or(1.0);
        if !(shear_correction > 0.0 && shear_correction.is_finite()) {
            return Err(err(
                at("shear_correction"),
                format!("must be positive, got {shear_correction}"),
            ));
        }
        let quadrature = crate::tire_input::plate_quadrature(&pl.quadrature)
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
                let path = crate::tire_input::relative_to(&loaded.path, file);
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
        match dimension {
            None => dimension = Some(3),
            Some(3) => {}
            Some(d) => {
                return Err(err(
                    root("plate").index(i),
                    format!("plates are 3-D but earlier beams are {d}-D"),
                ))
            }
        }
        model.dimension = 3;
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
        let mesh = match &nurbs {
            Some(surface) => crate::plate_mesh::add_nurbs_plate(
                &mut model,
                &pl.name,
                surface,
                n as usize,
                mm as usize,
                &spec,
            ),
            None => add_plate(
                &mut model,
                &pl.name,
                &surface,
                n as usize,
                mm as usize,
                &spec,
            ),
        }
        .map_err(|(ei, ej, e)| err(root("plate").index(i), format!("element [{ei}, {ej}]: {e}")))?;
        if beams
            .insert(pl.name.clone(), MeshInfo::Plate(mesh))
            .is_some()
        {
            return Err(err(
                at("name"),
                format!("duplicate mesh name `{}`", pl.name),
            ));
        }
    }
    let tables = crate::tire_input::Materials {
        isotropic: &materials,
        laminates: &laminates,
        rubbers: &rubbers,
    };
    if !(m.tires.is_empty() && m.airless_tires.is_empty()) {
        match dimension {
            None | Some(3) => {}
            Some(d) => {
                return Err(err(
                    KeyPath::default(),
                    format!("tires are 3-D but earlier beams are {d}-D"),
                ))
            }
        }
        model.dimension = 3;
    }
    let mut tires =
        crate::tire_input::add_tires(loaded, &mut model, &tables, overrides.mesh, |name, mesh| {
            beams
                .insert(name.to_string(), MeshInfo::Plate(mesh))
                .is_none()
        })?;
    tires.extend(crate::tire_input::add_airless_tires(
        loaded,
        &mut model,
        &tables,
        |name, mesh| {
            beams
                .insert(name.to_string(), MeshInfo::Plate(mesh))
                .is_none()
        },
    )?);
    crate::tire_input::add_pressures(
        loaded,
        &mut model,
        |name| match beams.get(name) {
            Some(MeshInfo::Plate(p)) => Some(p.elements.iter().flatten().copied().collect()),
            _ => None,
        },
        time_function_of,
    )?;
    let mut reference_nodes: Vec<(usize, String)> = Vec::new();
    for (i, rn) in m.reference_nodes.iter().enumerate() {
        let at = |k: &str| root("reference_node").index(i).key(k);
        if model.dimension != 3 && !(m.beams.is_empty() && m.plates.is_empty()) {
            return Err(err(
                root("reference_node").index(i),
                "reference nodes need a 3-D model (plates or 3-D beams)".to_string(),
            ));
        }
        model.dimension = 3;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !finite(&rn.position) || !finite(&rn.center_of_mass) || !finite(&rn.inertia) {
            return Err(err(
                root("reference_node").index(i),
                "position, center_of_mass and inertia must be finite".to_string(),
            ));
        }
        let axes = match &rn.orientation {
            None => nalgebra::Matrix3::identity(),
            Some(o) => {
                let axis = nalgebra::Vector3::from(o.axis);
                if axis.norm() == 0.0 || !axis.norm().is_finite() || !o.angle_deg.is_finite() {
                    return Err(err(
                        at("orientation"),
                        "needs a non-zero axis and a finite angle".to_string(),
                    ));
                }
                *nalgebra::Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(axis),
                    o.angle_deg.to_radians(),
                )
                .matrix()
            }
        };
        let [ixx, iyy, izz, ixy, ixz, iyz] = rn.inertia;
        let inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        let node = add_reference_node(
            &mut model,
            &rn.name,
            nalgebra::Vector3::from(rn.position),
            axes,
            rn.mass,
            rn.center_of_mass,
            inertia,
        )
        .map_err(|e| {
            let key = if rn.mass > 0.0 { "inertia" } else { "mass" };
            err(at(key), e.to_string())
        })?;
        let element = model.elements.len() - 1;
        if beams
            .insert(rn.name.clone(), MeshInfo::Reference { node, element })
            .is_some()
        {
            return Err(err(
                at("name"),
                format!("duplicate mesh or reference-node name `{}`", rn.name),
            ));
        }
        reference_nodes.push((node, rn.name.clone()));
    }
    let beam_of = |path: KeyPath, name: &str| {
        beams
            .get(name)
            .ok_or_else(|| err(path, format!("no beam named `{name}`")))
    };
    let nodes_of =
        |path: KeyPath, info: &MeshInfo, node: &NodeRef| -> Result<Vec<usize>, InputError> {
            select_nodes(info, node).map_err(|msg| err(path, msg))
        };
    for (i, c) in m.clamps.iter().enumerate() {
        let at = |k: &str| root("clamp").index(i).key(k);
        let info = beam_of(at("beam"), &c.beam)?;
        let kind = info.kind();
        let nodes = nodes_of(at("node"), info, &c.node)?;
        let names = kind.vector_names();
        let dim = kind.dimension();
        if c.coordinates.is_empty() {
            return Err(err(at("coordinates"), "lists no coordinates".to_string()));
        }
        let mut offsets = Vec::new();
        for (j, sel) in c.coordinates.iter().enumerate() {
            let path = at("coordinates").index(j);
            offsets.extend(select_coordinates(sel, names, dim).ok_or_else(|| {
                err(
                    path,
                    format!(
                        "unknown coordinate `{sel}` for {} (expected all, {} or e.g. r_y[1])",
                        kind.name(),
                        names.join(", ")
                    ),
                )
            })?);
        }
        if let Some(d) = &c.displacement {
            if d.len() != offsets.len() || d.iter().any(|x| !x.is_finite()) {
                return Err(err(
                    at("displacement"),
                    format!(
                        "needs {} finite values (one per selected coordinate), got {}",
                        offsets.len(),
                        d.len()
                    ),
                ));
            }
        }
        for &node in &nodes {
            let first = model.nodes[node].first_coordinate;
            for (j, &offset) in offsets.iter().enumerate() {
                model.fixed[first + offset] = true;
                if let Some(d) = &c.displacement {
                    model.prescribed[first + offset] = d[j];
                }
            }
        }
    }

    let dim = model.dimension;
    for (i, l) in m.loads.iter().enumerate() {
        let at = |k: &str| root("load").index(i).key(k);
        let info = beam_of(at("beam"), &l.beam)?;
        let kind = info.kind();
        let nodes = nodes_of(at("node"), info, &l.node)?;
        let names = kind.vector_names();
        let v = names
            .iter()
            .position(|n| *n == l.coordinate)
            .ok_or_else(|| {
                err(
                    at("coordinate"),
                    format!(
                        "unknown coordinate `{}` for {} (expected {})",
                        l.coordinate,
                        kind.name(),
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
        let function = match &l.time {
            None => TimeFunction::Constant,
            Some(t) => time_function(t).map_err(|msg| err(at("time"), msg))?,
        };
        let mut forces = Vec::new();
        for &node in &nodes {
            let first = model.nodes[node].first_coordinate + v * dim;
            for (a, f) in l.force.iter().enumerate() {
                model.nodal_loads[first + a] += f * l.factor;
                forces.push((first + a, f * l.factor));
            }
        }
        model.load_sets.push(LoadSet { function, forces });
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
        let (element, local) = probe_location(info, p).map_err(|(key, msg)| match key {
            Some(k) => err(at(k), msg),
            None => err(root("probe").index(i), msg),
        })?;
        model.probes.push(Probe {
            name: p.name.clone(),
            element,
            local,
        });
    }

    let mut records: Vec<ConstraintRecord> = Vec::new();
    let mut discontinuities: Vec<Discontinuity> = Vec::new();
    let mut parent_of: HashMap<usize, usize> = HashMap::new();
    let mut rigid_children = Vec::new();
    let mut axis_children = Vec::new();
    let mut connection_names = std::collections::HashSet::new();
    for (i, c) in m.connections.iter().enumerate() {
        let at = |k: &str| root("connection").index(i).key(k);
        if !connection_names.insert(c.name.clone()) {
            return Err(err(
                at("name"),
                format!("duplicate connection name `{}`", c.name),
            ));
        }
        let reference = match beams.get(&c.reference) {
            Some(MeshInfo::Reference { node, .. }) => *node,
            _ => {
                return Err(err(
                    at("reference"),
                    format!("no reference node named `{}`", c.reference),
                ))
            }
        };
        let owner = records.len();
        let start = model.linear_rows.len();
        let mut entities = vec![c.reference.clone()];
        match (&c.mesh, &c.nodes, &c.child) {
            (Some(mesh), Some(nodes), None) => {
                let tie = match c.kind.as_str() {
                    "rigid" => Tie::Rigid,
                    "position" => Tie::Position,
                    other => {
                        return Err(err(
                            at("kind"),
                            format!(
                            "unknown kind `{other}` for mesh nodes (expected rigid or position)"
                        ),
                        ))
                    }
                };
                let info = match beams.get(mesh) {
                    Some(info @ (MeshInfo::Beam(_) | MeshInfo::Plate(_))) => info,
                    _ => return Err(err(at("mesh"), format!("no beam or plate named `{mesh}`"))),
                };
                let selected = select_nodes(info, nodes).map_err(|msg| err(at("nodes"), msg))?;
                for node in selected {
                    entities.push(model.nodes[node].name.clone());
                    connect_to_reference(&mut model, owner, reference, node, tie)
                        .map_err(|e| err(root("connection").index(i), e.to_string()))?;
                }
            }
            (None, None, Some(child_name)) => {
                let child = match beams.get(child_name) {
                    Some(MeshInfo::Reference { node, .. }) if *node != reference => *node,
                    _ => {
                        return Err(err(
                            at("child"),
                            format!("no other reference node named `{child_name}`"),
                        ))
                    }
                };
                if parent_of.insert(child, reference).is_some() {
                    return Err(err(
                        at("child"),
                        format!("reference node `{child_name}` is already connected to a parent"),
                    ));
                }
                let tie = match (c.kind.as_str(), c.axis.as_deref()) {
                    ("rigid", None) => {
                        rigid_children.push(child);
                        Tie::Rigid
                    }
                    ("revolute", Some(axis)) => {
                        let a = ["r_x", "r_y", "r_z"].iter().position(|n| *n == axis).ok_or_else(|| {
                            err(at("axis"), format!("unknown axis `{axis}` (expected r_x, r_y or r_z)"))
                        })? + 1;
                        axis_children.push((child, a));
                        Tie::Axis(a)
                    }
                    ("revolute", None) => return Err(err(at("axis"), "a revolute connection needs `axis` (r_x, r_y or r_z)".to_string())),
                    ("rigid", Some(_)) => return Err(err(at("axis"), "`axis` is only for revolute connections".to_string())),
                    (other, _) => return Err(err(at("kind"), format!("unknown kind `{other}` between reference nodes (expected rigid or revolute)"))),
                };
                entities.push(child_name.clone());
                connect_to_reference(&mut model, owner, reference, child, tie)
                    .map_err(|e| err(root("connection").index(i), e.to_string()))?;
            }
            _ => {
                return Err(err(
                    root("connection").index(i),
                    "give either `mesh` and `nodes`, or `child` (a reference node)".to_string(),
                ))
            }
        }
        records.push(ConstraintRecord {
            name: c.name.clone(),
            kind: format!("connection-{}", c.kind),
            entities,
            rows: start..model.linear_rows.len(),
        });
    }
    // Depth of each reference node in the connection tree (cycles are reported).
    let mut depth = Vec::new();
    for (node, name) in &reference_nodes {
        let mut k = 0_i64;
        let mut at = *node;
        while let Some(&p) = parent_of.get(&at) {
            k += 1;
            at = p;
            if k as usize > reference_nodes.len() {
                return Err(err(
                    root("connection"),
                    format!("reference-node connections form a cycle through `{name}`"),
                ));
            }
        }
        depth.push((*node, k));
    }
    let conn = &m.connectivity;
    for (key, v) in [
        ("position_tolerance", conn.position_tolerance),
        ("angle_tolerance", conn.angle_tolerance),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(err(
                root("connectivity").key(key),
                format!("must be positive, got {v}"),
            ));
        }
    }
    let mut names: Vec<&String> = beams.keys().collect();
    names.sort();
    let extents: Vec<MeshExtent> = names.iter().filter_map(|n| beams[*n].extent(n)).collect();
    connect_meshes(
        &mut model,
        &extents,
        &Options {
            position_tolerance: conn.position_tolerance,
            angle_tolerance: conn.angle_tolerance,
            interior_points: conn.interior_points,
        },
        &mut records,
        &mut discontinuities,
    )
    .map_err(|e| err(KeyPath::default(), e.to_string()))?;
    let reference_list: Vec<usize> = reference_nodes.iter().map(|(n, _)| *n).collect();
    let elimination = finish(
        &mut model,
        &reference_list,
        &depth,
        &rigid_children,
        &axis_children,
        &records,
        conn.eliminate,
    )
    .map_err(|e| err(KeyPath::default(), e.to_string()))?;
    if let Some(motion) = &m.initial_motion {
        let all = motion
            .velocity
            .iter()
            .chain(&motion.angular_velocity)
            .chain(&motion.origin);
        if model.dimension != 3 || !all.clone().all(|x| x.is_finite()) {
            return Err(err(
                root("initial_motion"),
                "needs a 3-D model and finite values".to_string(),
            ));
        }
        let (v0, w, o) = (
            nalgebra::Vector3::from(motion.velocity),
            nalgebra::Vector3::from(motion.angular_velocity),
            nalgebra::Vector3::from(motion.origin),
        );
        let mut rates = vec![0.0; model.coordinate_count()];
        for node in &model.nodes {
            let f = node.first_coordinate;
            for v in 0..node.vectors.len() {
                let x = nalgebra::Vector3::from_column_slice(
                    &model.reference[f + 3 * v..f + 3 * v + 3],
                );
                let rate = if v == 0 {
                    v0 + w.cross(&(x - o))
                } else {
                    w.cross(&x)
                };
                rates[f + 3 * v..f + 3 * v + 3].copy_from_slice(rate.as_slice());
            }
        }
        model.initial_velocity = rates;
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
    let dynamics = match &m.dynamics {
        None => None,
        Some(d) => {
            Some(dynamic_settings(d).map_err(|(key, msg)| err(root("dynamics").key(key), msg))?)
        }
    };
    Ok(StructuralBuild {
        model,
        settings,
        dynamics,
        constraints: records,
        discontinuities,
        elimination,
        tires,
        meshes: beams,
    })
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

/// Model node indices selected by a node reference of mesh `mesh` (for joints).
pub(crate) fn mesh_nodes(
    built: &StructuralBuild,
    mesh: &str,
    node: &NodeRef,
) -> Result<Vec<usize>, String> {
    let info = built
        .meshes
        .get(mesh)
        .ok_or_else(|| format!("no beam or plate named `{mesh}`"))?;
    select_nodes(info, node)
}

/// Model node indices selected by a node reference.
fn select_nodes(info: &MeshInfo, node: &NodeRef) -> Result<Vec<usize>, String> {
    match info {
        MeshInfo::Beam(b) => {
            let n = b.nodes.len();
            let index = match node {
                NodeRef::Named(s) if s == "all" => return Ok(b.nodes.clone()),
                NodeRef::Named(s) if s == "first" => 0,
                NodeRef::Named(s) if s == "last" => n - 1,
                NodeRef::Index(i) if *i >= 0 && (*i as usize) < n => *i as usize,
                NodeRef::Index(i) => {
                    return Err(format!(
                        "node {i} does not exist (the beam has nodes 0..={})",
                        n - 1
                    ))
                }
                NodeRef::Named(s) => {
                    return Err(format!(
                        "unknown node `{s}` (use \"first\", \"last\", \"all\" or an index)"
                    ))
                }
                NodeRef::Grid(g) => {
                    return Err(format!("grid node {g:?} given for a beam (use an index)"))
                }
            };
            Ok(vec![b.nodes[index]])
        }
        MeshInfo::Reference { node: r, .. } => match node {
            NodeRef::Named(s) if s == "all" || s == "first" => Ok(vec![*r]),
            NodeRef::Index(0) => Ok(vec![*r]),
            _ => Err("a reference node has one node: use \"all\" or 0".to_string()),
        },
        MeshInfo::Plate(p) => {
            let mut out = Vec::new();
            let mut push = |i: usize, j: usize| {
                let nd = p.grid[i][j];
                if !out.contains(&nd) {
                    out.push(nd);
                }
            };
            match node {
                NodeRef::Grid([i, j]) => {
                    if *i < 0 || *j < 0 || *i as usize > p.n || *j as usize > p.m {
                        return Err(format!(
                            "node [{i}, {j}] does not exist (the plate has nodes [0..={}, 0..={}])",
                            p.n, p.m
                        ));
                    }
                    push(*i as usize, *j as usize);
                }
                NodeRef::Named(s) => {
                    let (iu, iv) = parse_edge(s, p.n, p.m).ok_or_else(|| {
                        format!("unknown node set `{s}` (use \"all\", an edge u0/u1/v0/v1, a corner such as u1v0, or [i, j])")
                    })?;
                    for i in 0..=p.n {
                        for j in 0..=p.m {
                            if iu.is_none_or(|u| u == i) && iv.is_none_or(|v| v == j) {
                                push(i, j);
                            }
                        }
                    }
                }
                NodeRef::Index(i) => {
                    return Err(format!(
                        "node index {i} given for a plate (use [i, j] or an edge)"
                    ))
                }
            }
            Ok(out)
        }
    }
}

/// `all`, `u0`, `u1`, `v0`, `v1`, or corners `u0v0` … as fixed grid rows/columns.
fn parse_edge(s: &str, n: usize, m: usize) -> Option<(Option<usize>, Option<usize>)> {
    if s == "all" {
        return Some((None, None));
    }
    let mut u = None;
    let mut v = None;
    let mut rest = s;
    while !rest.is_empty() {
        let (head, tail) = rest.split_at(2.min(rest.len()));
        match head {
            "u0" => u = Some(0),
            "u1" => u = Some(n),
            "v0" => v = Some(0),
            "v1" => v = Some(m),
            _ => return None,
        }
        rest = tail;
    }
    Some((u, v))
}

type ProbeError = (Option<&'static str>, String);

/// Element and physical local coordinates of a probe.
fn probe_location(
    info: &MeshInfo,
    p: &icada_formats::model_file::ProbeInput,
) -> Result<(usize, [f64; 3]), ProbeError> {
    let fraction = |key: &'static str, v: Option<f64>| -> Result<f64, ProbeError> {
        let v = v.unwrap_or(0.5);
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err((Some(key), format!("must lie in [0, 1], got {v}")))
        }
    };
    match (info, &p.node, &p.element) {
        (MeshInfo::Beam(b), Some(node), None) => {
            let nd = select_nodes(info, node).map_err(|m| (Some("node"), m))?;
            if nd.len() != 1 {
                return Err((Some("node"), "a probe needs a single node".to_string()));
            }
            let k = b.nodes.iter().position(|&x| x == nd[0]).expect("selected from this beam");
            let n_el = b.nodes.len() - 1;
            let (element, xi) = if k == n_el { (n_el - 1, 1.0) } else { (k, 0.0) };
            Ok((b.first_element + element, [xi * b.element_length, p.y, p.z]))
        }
        (MeshInfo::Beam(b), None, Some(NodeRef::Index(e))) => {
            let n_el = b.nodes.len() - 1;
            if *e < 0 || *e as usize >= n_el {
                return Err((Some("element"), format!("element {e} does not exist (the beam has elements 0..={})", n_el - 1)));
            }
            let xi = fraction("xi", p.xi)?;
            Ok((b.first_element + *e as usize, [xi * b.element_length, p.y, p.z]))
        }
        (MeshInfo::Plate(pm), Some(node), None) => {
            let nd = select_nodes(info, node).map_err(|m| (Some("node"), m))?;
            if nd.len() != 1 {
                return Err((Some("node"), "a probe needs a single node".to_string()));
            }
            for i in 0..=pm.n {
                for j in 0..=pm.m {
                    if pm.grid[i][j] == nd[0] {
                        let (ei, xi) = if i == pm.n { (pm.n - 1, 1.0) } else { (i, 0.0) };
                        let (ej, eta) = if j == pm.m { (pm.m - 1, 1.0) } else { (j, 0.0) };
                        let (l, w) = pm.element_size;
                        return Ok((pm.elements[ei][ej], [xi * l, eta * w, p.z]));
                    }
                }
            }
            unreachable!("selected from this plate")
        }
        (MeshInfo::Plate(pm), None, Some(NodeRef::Grid([i, j]))) => {
            if *i < 0 || *j < 0 || *i as usize >= pm.n || *j as usize >= pm.m {
                return Err((Some("element"), format!("element [{i}, {j}] does not exist (the plate has [0..{}, 0..{}])", pm.n, pm.m)));
            }
            let (l, w) = pm.element_size;
            let (xi, eta) = (fraction("xi", p.xi)?, fraction("eta", p.eta)?);
            Ok((pm.elements[*i as usize][*j as usize], [xi * l, eta * w, p.z]))
        }
        (MeshInfo::Reference { element, .. }, Some(_), None) => Ok((*element, [0.0, p.y, p.z])),
        _ => Err((None, "give either `node`, or `element` (an index for beams, [i, j] for plates) with optional `xi`/`eta`".to_string())),
    }
}

/// Checks and converts a load time history (shared with the multibody builder).
pub fn time_function_of(t: &TimeFunctionInput) -> Result<TimeFunction, String> {
    time_function(t)
}

/// Checks and converts a load time history.
fn time_function(t: &TimeFunctionInput) -> Result<TimeFunction, String> {
    let finite = |v: f64, what: &str| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("{what} must be finite"))
        }
    };
    Ok(match t {
        TimeFunctionInput::Constant => TimeFunction::Constant,
        TimeFunctionInput::Ramp { duration } => {
            if !(*duration > 0.0 && duration.is_finite()) {
                return Err(format!("ramp duration must be positive, got {duration}"));
            }
            TimeFunction::Ramp {
                duration: *duration,
            }
        }
        TimeFunctionInput::Step { time } => TimeFunction::Step {
            time: finite(*time, "step time")?,
        },
        TimeFunctionInput::PiecewiseLinear { points } => {
            if points.is_empty() {
                return Err("piecewise-linear needs at least one point".to_string());
            }
            for w in points.windows(2) {
                if w[1][0] < w[0][0] || w[1][0].is_nan() {
                    return Err(format!(
                        "piecewise-linear times must increase, got {} after {}",
                        w[1][0], w[0][0]
                    ));
                }
            }
            if points.iter().flatten().any(|v| !v.is_finite()) {
                return Err("piecewise-linear points must be finite".to_string());
            }
            TimeFunction::PiecewiseLinear {
                points: points.iter().map(|p| (p[0], p[1])).collect(),
            }
        }
        TimeFunctionInput::Sine {
            amplitude,
            frequency,
            phase,
            offset,
        } => TimeFunction::Sine {
            amplitude: finite(*amplitude, "amplitude")?,
            frequency: finite(*frequency, "frequency")?,
            phase: finite(*phase, "phase")?,
            offset: finite(*offset, "offset")?,
        },
    })
}

/// Checks and converts the `[dynamics]` table.
fn dynamic_settings(d: &DynamicsInput) -> Result<DynamicSettings, (&'static str, String)> {
    if !(d.step > 0.0 && d.step.is_finite()) {
        return Err((
            "step",
            format!("time step must be positive, got {}", d.step),
        ));
    }
    if !(d.t_end > 0.0 && d.t_end.is_finite()) {
        return Err((
            "t_end",
            format!("end time must be after the start (0 s), got {}", d.t_end),
        ));
    }
    if d.method == "generalized-alpha" {
        let r = d.rho_inf.ok_or((
            "rho_inf",
            "generalized-alpha needs `rho_inf` in [0, 1]".to_string(),
        ))?;
        if !(0.0..=1.0).contains(&r) {
            return Err(("rho_inf", format!("must lie in [0, 1], got {r}")));
        }
        if d.alpha != 0.0 {
            return Err((
                "alpha",
                "generalized-alpha takes `rho_inf`, not `alpha`".to_string(),
            ));
        }
        // Chung & Hulbert (1993) in the Arnold–Brüls convention.
        let (alpha_m, alpha_f) = ((2.0 * r - 1.0) / (r + 1.0), r / (r + 1.0));
        return checked_common(d).map(|base| DynamicSettings {
            alpha: -alpha_f,
            alpha_m,
            ..base
        });
    } else if d.method != "hht" {
        return Err((
            "method",
            format!(
                "unknown method `{}` (expected hht or generalized-alpha)",
                d.method
            ),
        ));
    }
    let alpha = match d.rho_inf {
        Some(r) if !(0.5..=1.0).contains(&r) => {
            return Err(("rho_inf", format!("must lie in [0.5, 1], got {r}")))
        }
        Some(_) if d.alpha != 0.0 => {
            return Err(("rho_inf", "give either alpha or rho_inf".to_string()))
        }
        Some(r) => (r - 1.0) / (r + 1.0),
        None => d.alpha,
    };
    if !(-1.0 / 3.0 - 1e-12..=0.0).contains(&alpha) {
        return Err((
            "alpha",
            format!("HHT α must lie in [-1/3, 0], got {}", d.alpha),
        ));
    }
    checked_common(d).map(|base| DynamicSettings { alpha, ..base })
}

/// Output interval and tolerance checks, and the settings shared by both methods.
fn checked_common(d: &DynamicsInput) -> Result<DynamicSettings, (&'static str, String)> {
    if let Some(o) = d.output_interval {
        if !(o > 0.0 && o.is_finite()) {
            return Err(("output_interval", format!("must be positive, got {o}")));
        }
    }
    if !(d.tolerance > 0.0 && d.tolerance < 1.0) {
        return Err((
            "tolerance",
            format!("must lie in (0, 1), got {}", d.tolerance),
        ));
    }
    Ok(DynamicSettings {
        t_end: d.t_end,
        step: d.step,
        output_interval: d.output_interval,
        tolerance: d.tolerance,
        project_velocities: d.project_velocities,
        ..DynamicSettings::default()
    })
}

/// A Gauss-point count in 1..=20, or an error at `path`.
fn check_points(
    err: &impl Fn(KeyPath, String) -> InputError,
    path: KeyPath,
    n: i64,
) -> Result<(), InputError> {
    if (1..=20).contains(&n) {
        Ok(())
    } else {
        Err(err(
            path,
            format!("must be between 1 and 20 points, got {n}"),
        ))
    }
}
