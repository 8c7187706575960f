//! `[[ffr_body]]` → FFR bodies (§5.1.1, §5.4.2.2): the beam frame from its members or its
//! node/element/section tables, the nodal reference conditions, the mode reduction and the
//! modal body the solver integrates. Every error names the file, line and entity.

use super::bodies::BodyNames;
use super::{root, MaterialTables};
use crate::ffr_frame::{mesh_frame, Frame, Member, ReferenceCondition};
use crate::ffr_tables::read_frame_dir;
use crate::input::relative_to;
use icada_formats::model_file::{FfrBodyInput, FrameNodeRef, LoadedModel, SectionInput};
use icada_formats::{InputError, KeyPath};
use icada_solver::ffr_beam::Section;
use icada_solver::multibody::body::{Body, BodyKind};
use icada_solver::multibody::system::MultibodySystem;
use nalgebra::Vector3;

/// What was built for one FFR body, for reports (kept in the package).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FfrBodyReport {
    pub name: String,
    pub frame_nodes: usize,
    pub beam_elements: usize,
    /// Nodal coordinates of the frame (6 per node) before reduction.
    pub coordinates: usize,
    /// Kept mode frequencies (Hz) under the reference conditions.
    pub frequencies: Vec<f64>,
    pub damping: Vec<f64>,
    /// (node, component) pairs fixed in the body frame; components 0–2 translations, 3–5
    /// rotations (empty with mean-axis conditions).
    pub conditions: Vec<(usize, usize)>,
    /// "nodal" or "mean-axis".
    pub reference_frame: String,
    pub mass: f64,
}

fn component(name: &str) -> Option<Vec<usize>> {
    Some(match name {
        "x" => vec![0],
        "y" => vec![1],
        "z" => vec![2],
        "rx" => vec![3],
        "ry" => vec![4],
        "rz" => vec![5],
        "all" => (0..6).collect(),
        _ => return None,
    })
}

fn frame_of(
    loaded: &LoadedModel,
    materials: &MaterialTables,
    i: usize,
    b: &FfrBodyInput,
) -> Result<Frame, InputError> {
    let at = |k: &str| KeyPath::default().key("ffr_body").index(i).key(k);
    let err = |p: KeyPath, m: String| loaded.error(&p, m);
    match (&b.tables, b.members.is_empty()) {
        (Some(_), false) | (None, true) => Err(err(
            KeyPath::default().key("ffr_body").index(i),
            "give either `tables` (a node/element/section directory) or `[[ffr_body.member]]`"
                .into(),
        )),
        (Some(t), true) => {
            if !(1..=64).contains(&b.elements_per_member) {
                return Err(err(
                    at("elements_per_member"),
                    format!("must be 1 to 64, got {}", b.elements_per_member),
                ));
            }
            read_frame_dir(&relative_to(&loaded.path, t), b.elements_per_member)
                .map_err(|e| err(at("tables"), e.to_string()))
        }
        (None, false) => {
            let name = b
                .material
                .as_ref()
                .ok_or_else(|| err(at("material"), "members need a `material`".into()))?;
            let material = materials
                .beam_material(name)
                .map_err(|msg| err(at("material"), msg))?;
            let mut members = Vec::with_capacity(b.members.len());
            for (k, m) in b.members.iter().enumerate() {
                let mat_at = |key: &str| at("member").index(k).key(key);
                let section = match m.section {
                    SectionInput::Rectangle { width, height } => Section::rectangle(width, height),
                    SectionInput::Tube {
                        outer_diameter,
                        wall,
                    } => Section::tube(0.5 * outer_diameter, 0.5 * outer_diameter - wall),
                }
                .map_err(|e| err(mat_at("section"), format!("member `{}`: {e}", m.name)))?;
                if m.elements == 0 {
                    return Err(err(mat_at("elements"), "must be at least 1".into()));
                }
                members.push(Member {
                    name: m.name.clone(),
                    points: m.points.iter().map(|p| Vector3::from(*p)).collect(),
                    section,
                    elements_per_segment: m.elements,
                    up: m.up.map(Vector3::from),
                });
            }
            mesh_frame(members, material, 1e-9).map_err(|e| err(at("member"), e.to_string()))
        }
    }
}

/// The frame node `r` names among `nodes` (body-frame positions): an index in range, or the
/// node within 1 mm of a point.
pub(super) fn frame_node(
    body: &str,
    nodes: &[Vector3<f64>],
    r: &FrameNodeRef,
) -> Result<usize, String> {
    match *r {
        FrameNodeRef::Index(n) if n < nodes.len() => Ok(n),
        FrameNodeRef::Index(n) => Err(format!(
            "FFR body `{body}` has nodes 0..={}, not {n}",
            nodes.len().saturating_sub(1)
        )),
        FrameNodeRef::At { at } => {
            let p = Vector3::from(at);
            let (best, distance) = nodes
                .iter()
                .enumerate()
                .map(|(k, x)| (k, (x - p).norm()))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .ok_or_else(|| format!("FFR body `{body}` has no nodes"))?;
            if distance <= 1e-3 {
                Ok(best)
            } else {
                Err(format!(
                    "FFR body `{body}` has no node within 1 mm of {at:?} (nearest: node {best}, {:.1} mm away)",
                    1e3 * distance
                ))
            }
        }
    }
}

/// Builds `[[ffr_body]]` number `i`: the body (with its modal description) and its report.
fn build_ffr_body(
    loaded: &LoadedModel,
    materials: &MaterialTables,
    i: usize,
) -> Result<(Body, FfrBodyReport), InputError> {
    let b = &loaded.model.ffr_bodies[i];
    let at = |k: &str| KeyPath::default().key("ffr_body").index(i).key(k);
    let err = |p: KeyPath, m: String| loaded.error(&p, m);
    let frame = frame_of(loaded, materials, i, b)?;
    let mean_axis = match b.reference_frame.as_deref() {
        None | Some("nodal") => false,
        Some("mean-axis") => true,
        Some(other) => {
            return Err(err(
                at("reference_frame"),
                format!("unknown reference frame `{other}` (nodal, mean-axis)"),
            ))
        }
    };
    if mean_axis && !b.references.is_empty() {
        return Err(err(
            at("reference"),
            format!(
                "FFR body `{}`: mean-axis conditions take no nodal reference conditions",
                b.name
            ),
        ));
    }
    if !mean_axis && b.references.is_empty() {
        return Err(err(
            at("reference"),
            format!("FFR body `{}` needs reference conditions ([[ffr_body.reference]] node, components), e.g. a clamped node or six nodal translations, or reference_frame = \"mean-axis\"", b.name),
        ));
    }
    let mut conditions = Vec::new();
    for (k, r) in b.references.iter().enumerate() {
        let node = frame_node(&b.name, &frame.nodes, &r.node)
            .map_err(|m| err(at("reference").index(k).key("node"), m))?;
        for c in &r.components {
            let comps = component(c).ok_or_else(|| {
                err(
                    at("reference").index(k).key("components"),
                    format!("unknown component `{c}` (x, y, z, rx, ry, rz, all)"),
                )
            })?;
            conditions.extend(
                comps
                    .into_iter()
                    .map(|component| ReferenceCondition { node, component }),
            );
        }
    }
    if b.modes == 0 {
        return Err(err(at("modes"), "must be at least 1".into()));
    }
    if let Some((k, &node)) = b
        .interface
        .iter()
        .enumerate()
        .find(|(_, &n)| n >= frame.nodes.len())
    {
        return Err(err(
            at("interface").index(k),
            format!(
                "FFR body `{}` has nodes 0..={}, not {node}",
                b.name,
                frame.nodes.len() - 1
            ),
        ));
    }
    if mean_axis && !b.interface.is_empty() {
        return Err(err(
            at("interface"),
            "Craig–Bampton interface modes need nodal reference conditions".into(),
        ));
    }
    let reduced = if mean_axis {
        frame.reduce_mean_axis(b.modes)
    } else if !b.interface.is_empty() {
        frame.reduce_craig_bampton(&conditions, &b.interface, b.modes)
    } else {
        frame.reduce_restraining(&conditions, b.modes, b.restraining_references)
    };
    let mut reduced = reduced.map_err(|e| {
        let key = if matches!(
            e,
            crate::ffr_frame::ReferenceError::Frame(
                crate::ffr_frame::FrameError::TooManyModes { .. }
            )
        ) {
            at("modes")
        } else {
            at("reference")
        };
        err(key, format!("FFR body `{}`: {e}", b.name))
    })?;
    if let Some(d) = &b.damping {
        let n = reduced.modes.len();
        if d.len() != n || d.iter().any(|z| !(0.0..1.0).contains(z)) {
            return Err(err(
                at("damping"),
                format!(
                    "needs {n} ratios in [0, 1), one per mode of the reduced body (got {})",
                    d.len()
                ),
            ));
        }
        reduced.damping = d.clone();
    }
    let mut modal = frame.modal_body(&reduced);
    for (k, p) in b.probes.iter().enumerate() {
        let node = frame_node(&b.name, &frame.nodes, &p.node).map_err(|m| {
            err(
                at("probe").index(k).key("node"),
                format!("probe `{}`: {m}", p.name),
            )
        })?;
        let probe = modal.probe_at(&p.name, node);
        modal.probes.push(probe);
    }
    let orientation = crate::frames::orientation_of(b.orientation).ok_or_else(|| {
        err(
            at("orientation").key("axis"),
            "must be a non-zero vector".into(),
        )
    })?;
    let report = FfrBodyReport {
        name: b.name.clone(),
        frame_nodes: frame.nodes.len(),
        beam_elements: frame.elements.len(),
        coordinates: 6 * frame.nodes.len(),
        frequencies: modal.frequencies.clone(),
        damping: reduced.damping.clone(),
        conditions: conditions.iter().map(|c| (c.node, c.component)).collect(),
        reference_frame: if mean_axis { "mean-axis" } else { "nodal" }.into(),
        mass: modal.mass,
    };
    let body = Body {
        name: b.name.clone(),
        position: Vector3::from(b.position),
        orientation,
        velocity: Vector3::from(b.velocity),
        angular_velocity: Vector3::from(b.angular_velocity),
        kind: BodyKind::Ffr(Box::new(modal)),
    };
    Ok((body, report))
}

/// Adds every `[[ffr_body]]`, naming each in `names`; returns their reports.
pub(super) fn add_ffr_bodies(
    loaded: &LoadedModel,
    materials: &MaterialTables,
    system: &mut MultibodySystem,
    names: &mut BodyNames,
) -> Result<Vec<FfrBodyReport>, InputError> {
    let m = &loaded.model;
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let mut ffr = Vec::new();
    for i in 0..m.ffr_bodies.len() {
        let (body, report) = build_ffr_body(loaded, materials, i)?;
        if names.contains_key(&body.name) || body.name == "ground" {
            return Err(err(
                root("ffr_body").index(i).key("name"),
                format!("duplicate or reserved body name `{}`", body.name),
            ));
        }
        names.insert(body.name.clone(), system.bodies.len());
        system.bodies.push(body);
        ffr.push(report);
    }
    Ok(ffr)
}
