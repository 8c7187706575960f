//! Models from either an assembly file or a package, `icada build`, and `icada inspect`.

use icada_formats::package;
use icada_preprocessor::overrides::Overrides;
use icada_preprocessor::package::Package;
use icada_solver::multibody::forces::ForceKind;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Opens a model (a package file, or an assembly or URDF compiled in memory, with a
/// validation sweep's `overrides` applied); import warnings go to stderr.
pub fn open(path: &Path, overrides: &Overrides) -> anyhow::Result<Package> {
    let pkg = overrides.open(path)?;
    for w in &pkg.record.warnings {
        eprintln!("warning: {w}");
    }
    Ok(pkg)
}

/// `icada build`: preprocesses `assembly` and writes the package (and its JSON view).
pub fn build(
    assembly: &Path,
    output: &Path,
    json_view: Option<&Path>,
) -> anyhow::Result<Inspection> {
    anyhow::ensure!(
        !package::is_package(assembly),
        "{}: is a package already; `icada build` takes an assembly or a URDF",
        assembly.display()
    );
    let pkg = open(assembly, &Overrides::default())?;
    let hash = package::write(output, &pkg)?;
    if let Some(view) = json_view {
        let text = serde_json::to_string_pretty(&package::json_view(&pkg, &hash))?;
        std::fs::write(view, text).map_err(|e| anyhow::anyhow!("{}: {e}", view.display()))?;
    }
    Ok(inspect(&pkg, &hash))
}

#[derive(Debug, Clone, Serialize)]
pub struct BodyEntry {
    pub name: String,
    /// rigid | reference-node | the element kind of an ANCF mesh
    pub kind: String,
    pub mass: f64,
    /// Visual shapes drawn on the body in `/scene`.
    pub visuals: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct JointEntry {
    pub name: String,
    pub kind: String,
    pub parent: String,
    pub child: String,
}

/// A spring–damper and its ends.
#[derive(Debug, Clone, Serialize)]
pub struct SpringEntry {
    pub name: String,
    /// linear | linear-curve | torsional | bushing
    pub kind: String,
    pub parent: String,
    pub child: String,
    /// N/m or N m/rad: one value, a curve's slope at the free length, or a bushing's six
    /// (along and about the parent frame's x, y, z).
    pub stiffness: Vec<f64>,
    /// N s/m or N m s/rad, as `stiffness`.
    pub damping: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Coordinates {
    /// All structural coordinates p plus 7 per rigid body.
    pub full: usize,
    /// Unknown coordinates the solver integrates (independent p, rigid bodies).
    pub independent: usize,
    /// Clamped or prescribed structural coordinates.
    pub fixed: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct LinearConstraints {
    pub equations: usize,
    pub rank: usize,
    pub redundant: usize,
    /// (row, constraint) of every redundant row.
    pub redundant_rows: Vec<(usize, String)>,
    pub by_kind: BTreeMap<String, usize>,
    pub eliminated: bool,
    /// max |C_p B|.
    pub max_cb: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct NonlinearConstraints {
    pub equations: usize,
    pub by_kind: BTreeMap<String, usize>,
}

#[derive(Debug, Clone, Serialize)]
pub struct DiscontinuityEntry {
    pub location: Vec<f64>,
    /// rad
    pub angle: f64,
    pub elements: Vec<String>,
    pub nodes: Vec<String>,
    pub interior: bool,
}

/// A joint drive: its joint and peak torque τ₀ (N m).
#[derive(Debug, Clone, Serialize)]
pub struct DriveEntry {
    pub name: String,
    pub joint: String,
    pub torque: f64,
}

/// A tire's radial damping against its rim: elements, rim node, c (N s/m³).
#[derive(Debug, Clone, Serialize)]
pub struct RadialDamperEntry {
    pub name: String,
    pub elements: usize,
    pub rim: String,
    pub damping: f64,
}

/// A brush tire: its wheel body, radius (m), radial stiffness (N/m), μ and slip stiffness (N).
#[derive(Debug, Clone, Serialize)]
pub struct BrushTireEntry {
    pub name: String,
    pub body: String,
    pub radius: f64,
    pub radial_stiffness: f64,
    pub friction: f64,
    pub slip_stiffness: f64,
}

/// `icada inspect --json`.
#[derive(Debug, Clone, Serialize)]
pub struct Inspection {
    pub model: String,
    pub format_version: u32,
    pub content_hash: String,
    pub bodies: Vec<BodyEntry>,
    pub joints: Vec<JointEntry>,
    pub springs: Vec<SpringEntry>,
    pub contacts: Vec<ContactEntry>,
    pub drives: Vec<DriveEntry>,
    pub radial_dampers: Vec<RadialDamperEntry>,
    pub brush_tires: Vec<BrushTireEntry>,
    pub elements: BTreeMap<String, usize>,
    pub reference_nodes: Vec<String>,
    pub coordinates: Coordinates,
    pub linear_constraints: LinearConstraints,
    pub nonlinear_constraints: NonlinearConstraints,
    pub discontinuities: Vec<DiscontinuityEntry>,
    /// Meshed tires: size, fit and geometric errors, grooves.
    pub tires: Vec<icada_preprocessor::compile::TireReport>,
    /// Follower pressures: mesh, Pa, elements.
    pub pressures: Vec<PressureEntry>,
    /// FFR bodies: frame, reference conditions, kept modes.
    pub ffr_bodies: Vec<icada_preprocessor::compile::FfrBodyReport>,
    pub total_mass: f64,
}

/// A contact set: its ground, points and law.
#[derive(Debug, Clone, Serialize)]
pub struct ContactEntry {
    pub name: String,
    /// plane | mesh (triangles)
    pub ground: String,
    pub points: usize,
    pub law: icada_solver::contact::ContactLaw,
}

#[derive(Debug, Clone, Serialize)]
pub struct PressureEntry {
    pub name: String,
    pub pressure: f64,
    pub elements: usize,
}

/// The inspection summary of a package.
pub fn inspect(pkg: &Package, hash: &str) -> Inspection {
    let sys = &pkg.model.system;
    let s = &sys.structural;
    let mut bodies: Vec<BodyEntry> = pkg
        .record
        .meshes
        .iter()
        .map(|m| BodyEntry {
            name: m.name.clone(),
            kind: m.kind.clone(),
            mass: m.mass,
            visuals: 0,
        })
        .collect();
    bodies.extend(sys.bodies.iter().map(|b| {
        BodyEntry {
            name: b.name.clone(),
            kind: match b.modal() {
                None => "rigid".into(),
                Some(f) => format!("ffr ({} modes)", f.modes()),
            },
            mass: b.mass(),
            visuals: pkg
                .record
                .visuals
                .iter()
                .filter(|v| v.body == b.name)
                .count(),
        }
    }));
    let joints = sys
        .joints
        .iter()
        .map(|j| JointEntry {
            name: j.name.clone(),
            kind: j.kind.name().to_string(),
            parent: sys.endpoint_name(&j.i),
            child: sys.endpoint_name(&j.j),
        })
        .collect();
    let springs = sys
        .force_elements
        .iter()
        .map(|f| {
            let (kind, stiffness, damping) = match &f.kind {
                ForceKind::Linear {
                    curve: Some(c),
                    damping,
                    ..
                } => ("linear-curve", vec![c.tension(0.0).1], vec![*damping]),
                ForceKind::Linear {
                    stiffness, damping, ..
                } => ("linear", vec![*stiffness], vec![*damping]),
                ForceKind::Bushing { stiffness, damping } => {
                    ("bushing", stiffness.to_vec(), damping.to_vec())
                }
                ForceKind::Torsional {
                    stiffness, damping, ..
                } => ("torsional", vec![*stiffness], vec![*damping]),
                ForceKind::Stop(law) => ("joint-stop", vec![law.stiffness], vec![law.damping]),
            };
            SpringEntry {
                name: f.name.clone(),
                kind: kind.to_string(),
                parent: sys.endpoint_name(&f.i),
                child: sys.endpoint_name(&f.j),
                stiffness,
                damping,
            }
        })
        .collect();
    let mut elements = BTreeMap::new();
    for rec in &s.elements {
        *elements
            .entry(rec.element.kind().name().to_string())
            .or_insert(0) += 1;
    }
    let reference_nodes = s
        .elements
        .iter()
        .filter(|r| r.element.kind() == icada_solver::elements::ElementKind::ReferenceNode)
        .map(|r| r.name.clone())
        .collect();
    let asm = icada_solver::assembly::Assembler::new(s);
    let fixed = s.fixed.iter().filter(|f| **f).count();
    let mut by_kind = BTreeMap::new();
    for c in &pkg.record.constraints {
        *by_kind.entry(c.kind.clone()).or_insert(0) += c.rows.len();
    }
    let mut nonlinear = BTreeMap::new();
    for (_, kind, rows) in sys.constraint_owners() {
        *nonlinear.entry(kind.to_string()).or_insert(0) += rows.len();
    }
    let e = &pkg.record.elimination;
    Inspection {
        model: pkg.record.name.clone(),
        format_version: package::FORMAT_VERSION,
        content_hash: hash.to_string(),
        bodies,
        joints,
        springs,
        contacts: sys
            .contacts
            .iter()
            .map(|c| ContactEntry {
                name: c.name.clone(),
                ground: match &sys.grounds[c.ground] {
                    icada_solver::contact::Ground::Plane { .. } => "plane".to_string(),
                    icada_solver::contact::Ground::Mesh(m) => {
                        format!("mesh ({} triangles)", m.triangles.len())
                    }
                },
                points: c.points.len(),
                law: c.law,
            })
            .collect(),
        drives: sys
            .drives
            .iter()
            .map(|d| DriveEntry {
                name: d.name.clone(),
                joint: d.joint.clone(),
                torque: d.torque,
            })
            .collect(),
        radial_dampers: sys
            .radial_dampers
            .iter()
            .map(|d| RadialDamperEntry {
                name: d.name.clone(),
                elements: d.elements.len(),
                rim: sys.structural.elements[d.rim].name.clone(),
                damping: d.damping,
            })
            .collect(),
        brush_tires: sys
            .brush_tires
            .iter()
            .map(|t| BrushTireEntry {
                name: t.name.clone(),
                body: sys.bodies[t.body].name.clone(),
                radius: t.radius,
                radial_stiffness: t.radial_stiffness,
                friction: t.friction,
                slip_stiffness: t.slip_stiffness,
            })
            .collect(),
        elements,
        reference_nodes,
        coordinates: Coordinates {
            full: s.coordinate_count() + sys.body_coordinate_count(),
            independent: asm.free_count() + sys.body_coordinate_count(),
            fixed,
        },
        linear_constraints: LinearConstraints {
            equations: e.equations,
            rank: e.rank,
            redundant: e.redundant.len(),
            redundant_rows: e.redundant.clone(),
            by_kind,
            eliminated: e.eliminated,
            max_cb: e.max_cb,
        },
        nonlinear_constraints: NonlinearConstraints {
            equations: nonlinear.values().sum(),
            by_kind: nonlinear,
        },
        discontinuities: pkg
            .record
            .discontinuities
            .iter()
            .map(|d| DiscontinuityEntry {
                location: d.location.clone(),
                angle: d.angle,
                elements: d.elements.clone(),
                nodes: d.nodes.clone(),
                interior: d.interior,
            })
            .collect(),
        tires: pkg.record.tires.clone(),
        ffr_bodies: pkg.record.ffr.clone(),
        pressures: s
            .pressures
            .iter()
            .map(|p| PressureEntry {
                name: p.name.clone(),
                pressure: p.pressure,
                elements: p.elements.len(),
            })
            .collect(),
        total_mass: s.mass() + sys.bodies.iter().map(|b| b.mass()).sum::<f64>(),
    }
}

/// `icada export --mesh OUT.vtu`: the reference mesh as a VTK XML unstructured grid (beams
/// as lines, plates as quads, reference nodes as vertices), with node and element ids,
/// a discontinuity flag per node and the element kind per cell.
pub fn export_vtu(pkg: &Package, out: &Path) -> anyhow::Result<()> {
    let s = &pkg.model.system.structural;
    let d = s.dimension;
    let mut discontinuity = vec![0u8; s.nodes.len()];
    for disc in &pkg.record.discontinuities {
        for name in &disc.nodes {
            if let Some(k) = s.nodes.iter().position(|n| &n.name == name) {
                discontinuity[k] = 1;
            }
        }
    }
    let node_of_coordinate = |c: usize| s.coordinates[c].node;
    let mut connectivity = Vec::new();
    let mut offsets = Vec::new();
    let mut types = Vec::new();
    let mut kinds = Vec::new();
    for rec in &s.elements {
        let kind = rec.element.kind();
        let per = kind.coordinates_per_node();
        let nodes: Vec<usize> = rec
            .coordinates
            .chunks(per)
            .map(|c| node_of_coordinate(c[0]))
            .collect();
        connectivity.extend(&nodes);
        offsets.push(connectivity.len());
        types.push(match nodes.len() {
            1 => 1, // VTK_VERTEX
            2 => 3, // VTK_LINE
            4 => 9, // VTK_QUAD
            _ => 7, // VTK_POLYGON
        });
        kinds.push(kind.name());
    }
    let points: Vec<[f64; 3]> = s
        .nodes
        .iter()
        .map(|n| {
            let f = n.first_coordinate;
            let z = if d == 3 { s.reference[f + 2] } else { 0.0 };
            [s.reference[f], s.reference[f + 1], z]
        })
        .collect();
    let mesh = icada_formats::mesh_export::ReferenceMesh {
        name: &pkg.record.name,
        points: &points,
        discontinuity: &discontinuity,
        connectivity: &connectivity,
        offsets: &offsets,
        types: &types,
        kinds: &kinds,
    };
    Ok(icada_formats::mesh_export::write_reference_vtu(out, &mesh)?)
}

/// `icada export --surface OUT.glb|OUT.vtu`: the outer surfaces of the plate and tire
/// meshes tessellated from the ANCF reference geometry, tread grooves included.
pub fn export_surfaces(pkg: &Package, out: &Path, divisions: usize) -> anyhow::Result<()> {
    let s = &pkg.model.system.structural;
    let grooves = pkg.grooved_surfaces();
    let meshes =
        icada_preprocessor::tessellate::plate_surfaces(s, &s.reference, &grooves, divisions);
    anyhow::ensure!(
        !meshes.is_empty(),
        "{}: the model has no plate or tire surfaces to export",
        pkg.record.name
    );
    if out.extension().and_then(|e| e.to_str()) == Some("glb") {
        let stats = icada_formats::mesh_export::write_glb(out, &meshes)?;
        eprintln!(
            "{} meshes, {} vertices, {} triangles, {} bytes",
            stats.meshes, stats.vertices, stats.triangles, stats.bytes
        );
    } else {
        icada_formats::mesh_export::write_surface_vtu(out, &meshes)?;
    }
    Ok(())
}

/// Frame mode shapes as a VTK XML unstructured grid of lines: one displacement vector per
/// mode (the translations of each node), named `mode N (F Hz)`.
pub fn write_frame_modes_vtu(
    frame: &icada_preprocessor::ffr_frame::Frame,
    modes: &[icada_preprocessor::ffr_frame::FrameMode],
    out: &Path,
) -> anyhow::Result<()> {
    let points: Vec<[f64; 3]> = frame.nodes.iter().map(|p| [p.x, p.y, p.z]).collect();
    let lines: Vec<[usize; 2]> = frame.elements.iter().map(|e| e.nodes).collect();
    let shapes: Vec<(f64, Vec<[f64; 3]>)> = modes
        .iter()
        .map(|m| {
            let d = (0..points.len())
                .map(|n| [m.shape[6 * n], m.shape[6 * n + 1], m.shape[6 * n + 2]])
                .collect();
            (m.frequency, d)
        })
        .collect();
    Ok(icada_formats::mesh_export::write_line_modes_vtu(
        out, &points, &lines, &shapes,
    )?)
}

/// The kept modes of an FFR body (its nodes' modal translations Φ_t) as VTK lines.
pub fn write_modal_body_vtu(
    body: &icada_solver::multibody::ffr::ModalBody,
    out: &Path,
) -> anyhow::Result<()> {
    let points: Vec<[f64; 3]> = body
        .nodes
        .iter()
        .map(|n| [n.position.x, n.position.y, n.position.z])
        .collect();
    let lines: Vec<[usize; 2]> = body.stresses.iter().map(|e| e.nodes).collect();
    let shapes: Vec<(f64, Vec<[f64; 3]>)> = (0..body.modes())
        .map(|k| {
            let d = body
                .nodes
                .iter()
                .map(|n| {
                    [
                        n.translation[(0, k)],
                        n.translation[(1, k)],
                        n.translation[(2, k)],
                    ]
                })
                .collect();
            (body.frequencies[k], d)
        })
        .collect();
    Ok(icada_formats::mesh_export::write_line_modes_vtu(
        out, &points, &lines, &shapes,
    )?)
}
