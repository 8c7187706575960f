//! Assembly → compiled model (ARCHITECTURE "Compile"), one module per entity: the material
//! table (`materials`, shared by beams, plates, tires and FFR frames), `beams`, `plates`,
//! `tires` (with pressures), `reference_nodes`, `loads` (clamps, nodal loads, gravity,
//! initial motion, probes), `connections` (reference-node ties, mesh connectivity and the
//! elimination of constant linear rows), `bodies` (rigid bodies and their loads), `ffr`
//! (FFR frames, reference conditions and reduction), `joints`, `springs`, `contacts` (grounds
//! and contact sets), `drives` (joint torques) and `settings`.
//! Every input is checked where it is read, and errors name the file, line and key.

use crate::beam_mesh::empty_model;
use crate::connectivity::MeshExtent;
use crate::package::Record;
use crate::plate_mesh::PlateMesh;
use icada_formats::model_file::LoadedModel;
use icada_formats::{InputError, KeyPath};
use icada_solver::compiled::Model;
use icada_solver::dynamics::{DynamicSettings, StepControl};
use icada_solver::elements::ElementKind;
use icada_solver::model::StructuralModel;
use icada_solver::multibody::system::MultibodySystem;
use icada_solver::statics::StaticSettings;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

mod beams;
mod bodies;
mod brush;
mod connections;
mod contacts;
mod dampers;
mod drives;
mod ffr;
mod grooves;
mod joints;
mod loads;
mod materials;
mod plates;
mod reference_nodes;
mod selection;
mod settings;
mod springs;
mod stops;
mod suspensions;
mod tires;
mod visuals;

pub use ffr::FfrBodyReport;
pub(crate) use materials::MaterialTables;
pub use settings::time_function_of;
pub(crate) use tires::plate_quadrature;
pub use tires::{default_groove_shape, GroovedSurface, TireReport};

/// What compiling an assembly produces: the solver model and the preprocessing record.
#[derive(Debug)]
pub(crate) struct Compiled {
    pub model: Model,
    pub record: Record,
}

/// The ANCF structure while it is compiled: the solver model, its meshes and reference
/// nodes by name (for the entities that select their nodes), and the dimension fixed by
/// the first beam or plate.
#[derive(Debug)]
pub(crate) struct Structure {
    pub model: StructuralModel,
    meshes: HashMap<String, MeshInfo>,
    dimension: Option<usize>,
}

impl Structure {
    /// Registers mesh `name`; false if the name is taken.
    fn insert(&mut self, name: &str, info: MeshInfo) -> bool {
        self.meshes.insert(name.to_string(), info).is_none()
    }

    /// Fixes the model as spatial; `Err(d)` if earlier beams are d-D.
    fn spatial(&mut self) -> Result<(), usize> {
        match self.dimension {
            None | Some(3) => {}
            Some(d) => return Err(d),
        }
        self.dimension = Some(3);
        self.model.dimension = 3;
        Ok(())
    }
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

impl Structure {
    /// The meshes and reference nodes, sorted by name.
    fn mesh_summaries(&self) -> Vec<MeshSummary> {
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

    /// The meshes' node and element extents, sorted by name (reference nodes left out).
    fn extents(&self) -> Vec<MeshExtent> {
        let mut names: Vec<&String> = self.meshes.keys().collect();
        names.sort();
        names
            .iter()
            .filter_map(|n| self.meshes[*n].extent(n))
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

/// The grooved elements' thickness profiles of every tire and then every plate (for the
/// contact grids and for tessellation).
pub(crate) fn all_grooved_surfaces(
    tires: &[TireReport],
    plates: &[GroovedSurface],
) -> Vec<GroovedSurface> {
    tires
        .iter()
        .flat_map(|t| t.grooved_surfaces.iter().cloned())
        .chain(plates.iter().cloned())
        .collect()
}

/// Parses an element-kind name.
pub fn parse_kind(s: &str) -> Option<ElementKind> {
    ElementKind::ALL.into_iter().find(|k| k.name() == s)
}

/// Compiles a parsed assembly (merged with its URDF, if it names one).
pub(crate) fn compile(loaded: &LoadedModel) -> Result<Compiled, InputError> {
    let expanded = suspensions::expand(loaded)?;
    let loaded = expanded.as_ref().unwrap_or(loaded);
    if loaded.model.urdf.is_some() {
        let (merged, _) = crate::urdf::merge_urdf(loaded.clone())?;
        return compile_merged(&merged);
    }
    compile_merged(loaded)
}

fn compile_merged(loaded: &LoadedModel) -> Result<Compiled, InputError> {
    let m = &loaded.model;
    let materials = materials::read_materials(loaded)?;
    if m.beams.is_empty()
        && m.plates.is_empty()
        && m.bodies.is_empty()
        && m.ffr_bodies.is_empty()
        && m.tires.is_empty()
        && m.airless_tires.is_empty()
        && m.reference_nodes.is_empty()
    {
        return Err(loaded.error(
            &KeyPath::default(),
            "the model has no [[beam]], [[plate]], [[tire]], [[airless_tire]], [[body]] or [[ffr_body]]",
        ));
    }
    let planar_free = m.beams.is_empty() && m.plates.is_empty();
    let mut structure = Structure {
        model: empty_model(&m.name, if planar_free { 3 } else { 2 }),
        meshes: HashMap::new(),
        dimension: None,
    };
    beams::add_beams(loaded, &materials, &mut structure)?;
    let grooved_plates = plates::add_plates(loaded, &materials, &mut structure)?;
    let tires = tires::add_all(loaded, &materials, &mut structure)?;
    let reference_nodes = reference_nodes::add_reference_nodes(loaded, &mut structure)?;
    let gravity = loads::add_conditions(loaded, &mut structure)?;
    let connected = connections::connect(loaded, &mut structure, &reference_nodes)?;
    loads::initial_motion(loaded, &mut structure.model)?;
    let (settings, dynamics) = settings::read_settings(loaded)?;
    let meshes = structure.mesh_summaries();

    // The structure moves into the system; its meshes stay for the joints' node lookups.
    let placeholder = empty_model(&structure.model.name, 3);
    let mut system =
        MultibodySystem::structural_only(std::mem::replace(&mut structure.model, placeholder));
    system.gravity = gravity;
    let mut names = bodies::add_bodies(loaded, &mut system)?;
    let ffr = ffr::add_ffr_bodies(loaded, &materials, &mut system, &mut names)?;
    joints::add_joints(loaded, &structure, &names, &mut system)?;
    springs::add_springs(loaded, &structure, &names, &mut system)?;
    springs::add_bushings(loaded, &structure, &names, &mut system)?;
    bodies::add_body_loads(loaded, &names, &mut system)?;
    let grooved = all_grooved_surfaces(&tires, &grooved_plates);
    let grounds = contacts::add_contacts(loaded, &structure, &names, &grooved, &mut system)?;
    brush::add_brush_tires(loaded, &names, &grounds, &mut system)?;
    drives::add_drives(loaded, &mut system)?;
    dampers::add_radial_dampers(loaded, &structure, &mut system)?;
    joints::check_joint_set(&system).map_err(|msg| loaded.error(&root("joint"), msg))?;
    let (visuals, visual_meshes, mut warnings) = visuals::body_visuals(loaded, &names, &system)?;
    warnings.splice(0..0, tires::formulation_warnings(loaded));
    Ok(Compiled {
        record: Record {
            name: system.structural.name.clone(),
            description: m.description.clone(),
            source: loaded.path.display().to_string(),
            producer: format!("icada {}", env!("CARGO_PKG_VERSION")),
            constraints: connected.records,
            discontinuities: connected.discontinuities,
            elimination: connected.elimination,
            meshes,
            tires,
            grooved_plates,
            ffr,
            warnings,
            visuals,
            visual_meshes,
        },
        model: Model {
            system,
            statics: settings,
            dynamics,
        },
    })
}
