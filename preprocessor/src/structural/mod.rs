//! Model file → solver [`StructuralModel`]: checks every input with file:line diagnostics,
//! reads the material tables (`materials`), meshes the beams (`beams`, `beam_mesh`), plates
//! and tires, applies clamps, loads and probes (`selection`), and reads the time functions
//! and solver settings (`settings`).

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

mod beams;
mod materials;
mod selection;
mod settings;

pub(crate) use selection::mesh_nodes;
use selection::*;
pub use settings::time_function_of;
use settings::*;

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

    let materials::MaterialTables {
        isotropic: materials,
        laminates,
        rubbers,
    } = materials::read_materials(loaded)?;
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
        let info = beams::beam(
            loaded,
            i,
            b,
            overrides,
            &materials,
            &mut model,
            &mut dimension,
        )?;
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
