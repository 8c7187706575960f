//! Model-file tires: `[[tire]]` (pneumatic, from a NURBS profile or a Chrono `ANCFTire`
//! JSON file, with tread grooves), `[[airless_tire]]` (tread ring, hub ring and spokes) and
//! `[[pressure]]` (follower pressure on a mesh). Checks every input with file:line
//! diagnostics and meshes with [`crate::tire_mesh`], [`crate::tread`] and
//! [`crate::plate_mesh`].

use super::grooves::{groove_columns, ColumnProfile, GrooveColumns};
use super::{root, time_function_of, MaterialTables, MeshInfo, Structure};
use crate::nurbs::{Curve, FitReport, Geometry};
use crate::plate_mesh::{add_plate_grid, PlateGrid, PlateMesh};
use crate::tire_mesh::{
    add_pneumatic_tire, geometry_report, GeometryReport, PneumaticTire, RevolvedProfile,
    TireSection,
};
use crate::tread::Shape;
use icada_formats::model_file::{AirlessTireInput, LoadedModel, PressureInput, TireInput};
use icada_formats::{InputError, KeyPath};
use icada_solver::elements::{Formulation, PlateMaterial, PlateQuadrature, PlateSpec};
use icada_solver::model::StructuralModel;
use icada_solver::pressure::{PressureLoad, PressureSurface};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A plate quadrature input checked (1 to 20 points each); errors carry the key.
pub(crate) fn plate_quadrature(
    q: &Option<icada_formats::model_file::PlateQuadratureInput>,
) -> Result<PlateQuadrature, (&'static str, String)> {
    let Some(q) = q else {
        return Ok(PlateQuadrature::default());
    };
    for (key, v) in [
        ("in_plane", q.in_plane[0]),
        ("in_plane", q.in_plane[1]),
        ("thickness", q.thickness),
        ("reduced_thickness", q.reduced_thickness),
    ]
    .into_iter()
    .chain(
        q.reduced_in_plane
            .iter()
            .flatten()
            .map(|&v| ("reduced_in_plane", v)),
    ) {
        if !(1..=20).contains(&v) {
            return Err((key, format!("must be between 1 and 20 points, got {v}")));
        }
    }
    Ok(PlateQuadrature {
        in_plane: [q.in_plane[0] as usize, q.in_plane[1] as usize],
        thickness: q.thickness as usize,
        reduced_thickness: q.reduced_thickness as usize,
        reduced_in_plane: q.reduced_in_plane.map(|[x, y]| [x as usize, y as usize]),
    })
}

/// What the preprocessor reports about a meshed tire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TireReport {
    pub name: String,
    pub kind: String,
    pub around: usize,
    pub across: usize,
    pub elements: usize,
    /// Profile fit to points: max and RMS distance (m), if the profile was fitted.
    pub fit_max_error: Option<f64>,
    pub fit_rms_error: Option<f64>,
    /// Largest and mean distance of the ANCF mid-surface from the exact surface (m).
    pub max_surface_distance: f64,
    pub mean_surface_distance: f64,
    pub ancf_volume: f64,
    pub exact_volume: f64,
    pub volume_error: f64,
    /// Elements whose quadrature includes a groove or rib.
    pub grooved_elements: usize,
    /// Total mass of the tire's elements (kg).
    pub mass: f64,
    /// Thickness interval (η, ζ_lo, ζ_hi) sampled across each grooved element, for
    /// tessellating the grooves.
    pub grooved_surfaces: Vec<GroovedSurface>,
}

/// The material's thickness interval across a grooved element.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroovedSurface {
    pub element: usize,
    /// (η = y/w, ζ_lo, ζ_hi) with ζ = z/t, sorted by η.
    pub samples: Vec<[f64; 3]>,
}

/// The default groove cross-section: a flat bottom with rounded walls, d(g) from a quadratic
/// B-spline through (0, 0), (0.1, 1), (0.9, 1), (1, 0).
pub fn default_groove_shape() -> Shape {
    Shape {
        curve: Curve::new(
            "default groove",
            2,
            vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0],
            &[
                vec![0.0, 0.0],
                vec![0.1, 1.0],
                vec![0.9, 1.0],
                vec![1.0, 0.0],
            ],
            None,
        )
        .expect("valid default groove"),
    }
}

/// The formulation of a tire that names none.
const DEFAULT_FORMULATION: &str = "GCM";

/// One warning per tire without a `formulation`: the default GCM plate is about 18 % too
/// stiff in bending at any mesh (its transverse normal and shear locking), where ECM and SSM
/// are within 0.2 % (the `plate-bending` validation).
pub(crate) fn formulation_warnings(loaded: &LoadedModel) -> Vec<String> {
    let m = &loaded.model;
    let unnamed = m
        .tires
        .iter()
        .map(|t| ("tire", &t.name, &t.formulation))
        .chain(
            m.airless_tires
                .iter()
                .map(|t| ("airless_tire", &t.name, &t.formulation)),
        );
    let mut counts = std::collections::HashMap::new();
    let mut out = Vec::new();
    for (table, name, formulation) in unnamed {
        let index = counts.entry(table).or_insert(0usize);
        if formulation.is_none() {
            out.push(
                loaded
                    .error(
                        &root(table).index(*index),
                        format!("tire `{name}` names no `formulation`, so GCM, which is about 18 % too stiff in bending at any mesh; `formulation = \"ECM\"` or `\"SSM\"` is locking-free (within 0.2 %), `\"GCM\"` keeps it without this warning"),
                    )
                    .to_string(),
            );
        }
        *index += 1;
    }
    out
}

fn formulation_of(s: &str) -> Option<Formulation> {
    Formulation::parse(s).filter(|f| {
        icada_solver::elements::ElementKind::Plate3443
            .formulations()
            .contains(f)
    })
}

/// Meshes every `[[tire]]` and `[[airless_tire]]` (registering their meshes by name) and
/// applies the `[[pressure]]` loads on plate and tire meshes.
pub(super) fn add_all(
    loaded: &LoadedModel,
    tables: &MaterialTables,
    structure: &mut Structure,
) -> Result<Vec<TireReport>, InputError> {
    let m = &loaded.model;
    if !(m.tires.is_empty() && m.airless_tires.is_empty()) {
        structure.spatial().map_err(|d| {
            loaded.error(
                &KeyPath::default(),
                format!("tires are 3-D but earlier beams are {d}-D"),
            )
        })?;
    }
    let Structure { model, meshes, .. } = structure;
    let mut register = |name: &str, mesh: PlateMesh| {
        meshes
            .insert(name.to_string(), MeshInfo::Plate(mesh))
            .is_none()
    };
    let mut tires = add_tires(loaded, model, tables, &mut register)?;
    tires.extend(add_airless_tires(loaded, model, tables, &mut register)?);
    add_pressures(
        loaded,
        model,
        |name| match meshes.get(name) {
            Some(MeshInfo::Plate(p)) => Some(p.elements.iter().flatten().copied().collect()),
            _ => None,
        },
        time_function_of,
    )?;
    Ok(tires)
}

/// Builds the `[[tire]]` entries.
fn add_tires(
    loaded: &LoadedModel,
    model: &mut StructuralModel,
    tables: &MaterialTables,
    mut register: impl FnMut(&str, PlateMesh) -> bool,
) -> Result<Vec<TireReport>, InputError> {
    let mut reports = Vec::new();
    for (i, tin) in loaded.model.tires.iter().enumerate() {
        let at = |k: &str| root("tire").index(i).key(k);
        let here = root("tire").index(i);
        let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
        let (tire, fit, profiles) = pneumatic_input(loaded, i, tin, tables)?;
        let start = model.elements.len();
        let mesh = add_pneumatic_tire(model, &tin.name, &tire)
            .map_err(|e| err(here.clone(), e.to_string()))?;
        if let Some(alpha) = tin.structural_damping {
            for rec in &mut model.elements[start..] {
                rec.element
                    .set_structural_damping(alpha)
                    .map_err(|e| err(at("structural_damping"), e.to_string()))?;
            }
        }
        let geometry: GeometryReport = geometry_report(model, &mesh, &tire, 4);
        let grooved = model.elements[start..]
            .iter()
            .filter(|r| r.element.plate_spec().is_some_and(|s| s.rule.is_some()))
            .count();
        let mass = model.elements[start..]
            .iter()
            .map(|r| r.element.mass())
            .sum();
        let mut grooved_surfaces = Vec::new();
        for row in &mesh.mesh.elements {
            for (j, &e) in row.iter().enumerate() {
                if let Some(Some(samples)) = profiles.get(j) {
                    grooved_surfaces.push(GroovedSurface {
                        element: e,
                        samples: samples.clone(),
                    });
                }
            }
        }
        reports.push(TireReport {
            name: tin.name.clone(),
            kind: "pneumatic".into(),
            around: tire.around,
            across: tire.across,
            elements: tire.around * tire.across,
            fit_max_error: fit.map(|f| f.max_error),
            fit_rms_error: fit.map(|f| f.rms_error),
            max_surface_distance: geometry.max_distance,
            mean_surface_distance: geometry.mean_distance,
            ancf_volume: geometry.ancf_volume,
            exact_volume: geometry.exact_volume,
            volume_error: geometry.volume_error(),
            grooved_elements: grooved,
            mass,
            grooved_surfaces,
        });
        if !register(&tin.name, mesh.mesh) {
            return Err(err(
                at("name"),
                format!("duplicate mesh name `{}`", tin.name),
            ));
        }
    }
    Ok(reports)
}

/// The mesher input of one `[[tire]]`.
fn pneumatic_input(
    loaded: &LoadedModel,
    i: usize,
    tin: &TireInput,
    tables: &MaterialTables,
) -> Result<(PneumaticTire, Option<FitReport>, Vec<ColumnProfile>), InputError> {
    let at = |k: &str| root("tire").index(i).key(k);
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let name = tin.formulation.as_deref().unwrap_or(DEFAULT_FORMULATION);
    let formulation = formulation_of(name).ok_or_else(|| {
        err(
            at("formulation"),
            format!("unknown or unavailable formulation `{name}` for plate-3443 (GCM, ECM, SSM)"),
        )
    })?;
    let shear_correction = tin.shear_correction.unwrap_or(1.0);
    if !(shear_correction > 0.0 && shear_correction.is_finite()) {
        return Err(err(at("shear_correction"), "must be positive".into()));
    }
    let quadrature = plate_quadrature(&tin.quadrature)
        .map_err(|(key, msg)| err(at("quadrature").key(key), msg))?;
    let spec = |thickness: f64, material: PlateMaterial| PlateSpec {
        formulation,
        material,
        length: 1.0,
        width: 1.0,
        thickness,
        shear_correction,
        quadrature,
        rule: None,
    };
    let fit_count = tin.fit_control_points.unwrap_or(24);
    if !(4..=1000).contains(&fit_count) {
        return Err(err(
            at("fit_control_points"),
            format!("must be 4 to 1000, got {fit_count}"),
        ));
    }
    let (mut profile_points, mut curve, mut sections, mut around, mut across, mut offset) =
        (None, None, Vec::new(), None, None, 0.0);
    match (&tin.profile, &tin.chrono) {
        (Some(p), None) => {
            let path = crate::input::relative_to(&loaded.path, p);
            match Geometry::read(&path).map_err(|e| err(at("profile"), e.to_string()))? {
                Geometry::Curve(c) => curve = Some(c),
                Geometry::Fitted(c, _) => {
                    // Refit below with the offset applied to the points.
                    curve = Some(c);
                }
                Geometry::Surface(_) => {
                    return Err(err(
                        at("profile"),
                        format!(
                            "{} holds a surface; a tire profile is a curve",
                            path.display()
                        ),
                    ))
                }
            }
        }
        (None, Some(c)) => {
            let path = crate::input::relative_to(&loaded.path, c);
            let ch = crate::tire_chrono::read_chrono(&path)
                .map_err(|e| err(at("chrono"), format!("{}: {e}", path.display())))?;
            offset = ch.rim_radius;
            profile_points = Some(ch.profile);
            around = Some(ch.around);
            across = Some(ch.sections.iter().map(|s| s.1).sum::<usize>());
            for (name, n, layers) in ch.sections {
                let t: f64 = layers.iter().map(|l| l.thickness).sum();
                sections.push(TireSection {
                    name,
                    share: n as f64,
                    spec: spec(t, PlateMaterial::Layered(layers)),
                });
            }
        }
        _ => {
            return Err(err(
                root("tire").index(i),
                "give exactly one of `profile` (NURBS JSON) or `chrono` (ANCFTire JSON)".into(),
            ))
        }
    }
    if let Some(o) = tin.radial_offset {
        if !o.is_finite() {
            return Err(err(at("radial_offset"), "must be finite".into()));
        }
        offset = o;
    }
    let mut fit = None;
    let profile = match (profile_points, curve) {
        (Some(points), _) => {
            let shifted: Vec<Vector3<f64>> = points
                .iter()
                .map(|p| Vector3::new(p.x + offset, p.y, 0.0))
                .collect();
            let (c, report) = Curve::fit(
                &tin.name,
                &shifted,
                (fit_count as usize).min(shifted.len()),
                3,
            )
            .map_err(|e| err(at("chrono"), e.to_string()))?;
            fit = Some(report);
            c
        }
        (None, Some(c)) => c.translated(offset, 0.0),
        (None, None) => unreachable!("one of profile or chrono was given"),
    };
    if !tin.sections.is_empty() {
        sections.clear();
        for (k, s) in tin.sections.iter().enumerate() {
            let sat = |key: &str| root("tire").index(i).key("section").index(k).key(key);
            if !(s.thickness > 0.0 && s.thickness.is_finite()) {
                return Err(err(sat("thickness"), "must be positive".into()));
            }
            if !(s.share > 0.0 && s.share.is_finite()) {
                return Err(err(sat("share"), "must be positive".into()));
            }
            let material = tables
                .plate_material(&s.material, &s.laminate, &s.mooney_rivlin, s.thickness)
                .map_err(|(key, msg)| {
                    let path = root("tire").index(i).key("section").index(k);
                    err(if key.is_empty() { path } else { path.key(key) }, msg)
                })?;
            sections.push(TireSection {
                name: s.name.clone(),
                share: s.share,
                spec: spec(s.thickness, material),
            });
        }
    }
    if sections.is_empty() {
        return Err(err(
            root("tire").index(i),
            "needs [[tire.section]] entries (or a `chrono` file)".into(),
        ));
    }
    let [n, m] = match (tin.mesh, around, across) {
        (Some(mesh), _, _) => mesh,
        (None, Some(a), Some(b)) => [a as i64, b as i64],
        _ => return Err(err(at("mesh"), "missing: elements [around, across]".into())),
    };
    if !(3..=10_000).contains(&n) || !(1..=10_000).contains(&m) {
        return Err(err(
            at("mesh"),
            format!("needs 3 to 10000 around and 1 to 10000 across, got [{n}, {m}]"),
        ));
    }
    crate::memory::check_unknowns(&format!("a [{n}, {m}] tire"), (n * (m + 1)) as f64 * 12.0)
        .map_err(|msg| err(at("mesh"), msg))?;
    let rotation =
        crate::frames::frame_with_axis(&Vector3::from(tin.axis.unwrap_or([0.0, 1.0, 0.0])), 1)
            .ok_or_else(|| err(at("axis"), "must be a non-zero vector".into()))?;
    let mut tire = PneumaticTire {
        geometry: RevolvedProfile {
            profile,
            origin: Vector3::from(tin.center.unwrap_or_default()),
            rotation,
        },
        around: n as usize,
        across: m as usize,
        sections,
        rules: Vec::new(),
    };
    let GrooveColumns { rules, profiles } = groove_rules(loaded, i, tin, &tire)?;
    tire.rules = rules;
    Ok((tire, fit, profiles))
}

/// Per column across the tire, the explicit quadrature rule of the grooves that cross it
/// and the sampled thickness interval (for tessellation).
fn groove_rules(
    loaded: &LoadedModel,
    i: usize,
    tin: &TireInput,
    tire: &PneumaticTire,
) -> Result<GrooveColumns, InputError> {
    let (section_of, _) = crate::tire_mesh::section_layout(&tire.sections, tire.across);
    groove_columns(
        loaded,
        &root("tire").index(i),
        &tin.grooves,
        tire.geometry.profile.length(),
        tire.across,
        |j| {
            let section = &tire.sections[section_of[j]];
            (&section.spec, section.name.as_str())
        },
    )
}

/// Builds the `[[airless_tire]]` entries; returns their meshes' names.
fn add_airless_tires(
    loaded: &LoadedModel,
    model: &mut StructuralModel,
    tables: &MaterialTables,
    mut register: impl FnMut(&str, PlateMesh) -> bool,
) -> Result<Vec<TireReport>, InputError> {
    let mut reports = Vec::new();
    for (i, a) in loaded.model.airless_tires.iter().enumerate() {
        let at = |k: &str| root("airless_tire").index(i).key(k);
        let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
        let start = model.elements.len();
        let meshes = airless_meshes(loaded, i, a, tables, model)?;
        for (name, mesh) in meshes {
            if !register(&name, mesh) {
                return Err(err(at("name"), format!("duplicate mesh name `{name}`")));
            }
        }
        let elements = model.elements.len() - start;
        let mass = model.elements[start..]
            .iter()
            .map(|r| r.element.mass())
            .sum();
        let ancf_volume = model.elements[start..]
            .iter()
            .map(|r| crate::tire_mesh::element_volume(&r.element))
            .sum::<f64>();
        let exact_volume = 2.0
            * PI
            * a.width
            * (a.outer_radius * a.tread_thickness + a.hub_radius * a.hub_thickness)
            + a.spokes as f64 * (a.outer_radius - a.hub_radius) * a.width * a.spoke_thickness;
        reports.push(TireReport {
            name: a.name.clone(),
            kind: "airless".into(),
            around: a.tread_elements.unwrap_or(2 * a.spokes) as usize,
            across: 1,
            elements,
            fit_max_error: None,
            fit_rms_error: None,
            max_surface_distance: f64::NAN,
            mean_surface_distance: f64::NAN,
            ancf_volume,
            exact_volume,
            volume_error: (ancf_volume - exact_volume) / exact_volume,
            grooved_elements: 0,
            mass,
            grooved_surfaces: Vec::new(),
        });
    }
    Ok(reports)
}

fn airless_meshes(
    loaded: &LoadedModel,
    i: usize,
    a: &AirlessTireInput,
    tables: &MaterialTables,
    model: &mut StructuralModel,
) -> Result<Vec<(String, PlateMesh)>, InputError> {
    let at = |k: &str| root("airless_tire").index(i).key(k);
    let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
    let name = a.formulation.as_deref().unwrap_or(DEFAULT_FORMULATION);
    let formulation = formulation_of(name).ok_or_else(|| {
        err(
            at("formulation"),
            format!("unknown or unavailable formulation `{name}`"),
        )
    })?;
    let material = *tables.isotropic.get(&a.material).ok_or_else(|| {
        err(
            at("material"),
            format!("no isotropic material `{}`", a.material),
        )
    })?;
    for (key, v) in [
        ("outer_radius", a.outer_radius),
        ("hub_radius", a.hub_radius),
        ("width", a.width),
        ("tread_thickness", a.tread_thickness),
        ("hub_thickness", a.hub_thickness),
        ("spoke_thickness", a.spoke_thickness),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(err(at(key), format!("must be positive, got {v}")));
        }
    }
    if a.hub_radius + 0.5 * (a.hub_thickness + a.tread_thickness) >= a.outer_radius {
        return Err(err(
            at("hub_radius"),
            "the hub ring must lie inside the tread ring with room for the spokes".into(),
        ));
    }
    if !(3..=1000).contains(&a.spokes) {
        return Err(err(
            at("spokes"),
            format!("must be 3 to 1000, got {}", a.spokes),
        ));
    }
    let spokes = a.spokes as usize;
    let mut counts = [0usize; 3];
    for (slot, (key, v, default)) in [
        ("tread_elements", a.tread_elements, 2 * a.spokes),
        ("hub_elements", a.hub_elements, a.spokes),
        ("spoke_elements", a.spoke_elements, 2),
    ]
    .into_iter()
    .enumerate()
    {
        let v = v.unwrap_or(default);
        if !(1..=10_000).contains(&v) || (slot < 2 && v % a.spokes != 0) {
            return Err(err(
                at(key),
                format!(
                    "{v}: must be positive{}",
                    if slot < 2 {
                        " and a multiple of `spokes`"
                    } else {
                        ""
                    }
                ),
            ));
        }
        counts[slot] = v as usize;
    }
    let rotation = crate::frames::frame_with_axis(&Vector3::from(a.axis), 1)
        .ok_or_else(|| err(at("axis"), "must be a non-zero vector".into()))?;
    let origin = Vector3::from(a.center);
    let spec = |l: f64, w: f64, t: f64| PlateSpec {
        formulation,
        material: PlateMaterial::Isotropic(material),
        length: l,
        width: w,
        thickness: t,
        shear_correction: 1.0,
        quadrature: PlateQuadrature::default(),
        rule: None,
    };
    let er = |th: f64| Vector3::new(th.sin(), 0.0, th.cos());
    let et = |th: f64| Vector3::new(th.cos(), 0.0, -th.sin());
    let ey = Vector3::y();
    let half = 0.5 * a.width;
    let mut out = Vec::new();
    let element_err = |what: &str, e: (usize, usize, icada_solver::elements::ElementError)| {
        err(
            root("airless_tire").index(i),
            format!("{what} element [{}, {}]: {}", e.0, e.1, e.2),
        )
    };
    for (label, radius, n, t) in [
        ("tread", a.outer_radius, counts[0], a.tread_thickness),
        ("hub", a.hub_radius, counts[1], a.hub_thickness),
    ] {
        let grid = PlateGrid {
            n,
            m: 1,
            closed: (true, false),
        };
        let l = 2.0 * PI * radius / n as f64;
        let mesh = add_plate_grid(
            model,
            &format!("{}/{label}", a.name),
            &grid,
            |ii, j| {
                let th = 2.0 * PI * ii as f64 / n as f64;
                let x = radius * er(th) + (-half + a.width * j as f64) * ey;
                [
                    origin + rotation * x,
                    rotation * et(th),
                    rotation * ey,
                    rotation * er(th),
                ]
            },
            |_, _| spec(l, a.width, t),
        )
        .map_err(|e| element_err(label, e))?;
        out.push((format!("{}/{label}", a.name), mesh));
    }
    let ns = counts[2];
    let span = a.outer_radius - a.hub_radius;
    for k in 0..spokes {
        let th = 2.0 * PI * k as f64 / spokes as f64;
        let grid = PlateGrid {
            n: ns,
            m: 1,
            closed: (false, false),
        };
        let name = format!("{}/spoke-{k}", a.name);
        let mesh = add_plate_grid(
            model,
            &name,
            &grid,
            |ii, j| {
                let rho = a.hub_radius + span * ii as f64 / ns as f64;
                let x = rho * er(th) + (-half + a.width * j as f64) * ey;
                [
                    origin + rotation * x,
                    rotation * er(th),
                    rotation * ey,
                    rotation * (-et(th)),
                ]
            },
            |_, _| spec(span / ns as f64, a.width, a.spoke_thickness),
        )
        .map_err(|e| element_err(&name, e))?;
        out.push((name, mesh));
    }
    Ok(out)
}

/// Builds the `[[pressure]]` entries on meshes found by `elements_of`.
fn add_pressures(
    loaded: &LoadedModel,
    model: &mut StructuralModel,
    elements_of: impl Fn(&str) -> Option<Vec<usize>>,
    time_function: impl Fn(
        &icada_formats::model_file::TimeFunctionInput,
    ) -> Result<icada_solver::time_function::TimeFunction, String>,
) -> Result<(), InputError> {
    for (i, p) in loaded.model.pressures.iter().enumerate() {
        let pin: &PressureInput = p;
        let at = |k: &str| root("pressure").index(i).key(k);
        let err = |path: KeyPath, msg: String| loaded.error(&path, msg);
        let elements = elements_of(&pin.mesh).ok_or_else(|| {
            err(
                at("mesh"),
                format!("no plate or tire mesh named `{}`", pin.mesh),
            )
        })?;
        if !pin.pressure.is_finite() {
            return Err(err(at("pressure"), "must be finite".into()));
        }
        let surface = match pin.surface.as_deref() {
            None => PressureSurface::Mid,
            Some(s) => PressureSurface::parse(s).ok_or_else(|| {
                err(
                    at("surface"),
                    format!("`{s}`: use `inner`, `mid` or `outer`"),
                )
            })?,
        };
        let points = pin.points.unwrap_or(10);
        if !(1..=20).contains(&points) {
            return Err(err(at("points"), format!("must be 1 to 20, got {points}")));
        }
        let function = match &pin.time {
            None => icada_solver::time_function::TimeFunction::Constant,
            Some(t) => time_function(t).map_err(|e| err(at("time"), e))?,
        };
        model.pressures.push(PressureLoad {
            name: format!("pressure on {}", pin.mesh),
            elements,
            pressure: pin.pressure,
            surface,
            points: points as usize,
            function,
        });
    }
    Ok(())
}
