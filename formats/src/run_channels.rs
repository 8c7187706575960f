//! The channel layout of a run's results file ([`crate::results::ResultsWriter`]): model
//! metadata, and per sample the JSON channels `/probes` ({name: {position, velocity}}),
//! `/energy` (kinetic, strain, potential, external work), `/constraints` (position and
//! velocity violation), `/solver` (Newton iterations, Jacobian evaluations), one
//! `/ffr/{body}/{probe}` per FFR probe (position, deformation, axial and bending stress per
//! element, and their low-passed values when filtered), one `/contact/{set}` per contact set
//! (totals, patch centre, and the points in contact with their normal forces), `/tf`
//! with every body's pose, and with the structural coordinates kept, `/scene` (the deformed
//! plate and tire surfaces as `foxglove.SceneUpdate`) and `/state` (the coordinates).
//! The solver fills these plain records; the layout and names live only here.

use crate::results::{ResultsError, ResultsWriter};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// What the metadata record says about the run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunHeader {
    pub name: String,
    pub coordinates: usize,
    pub elements: usize,
    pub bodies: Vec<String>,
    /// `name:kind` of every joint.
    pub joints: Vec<String>,
    pub t_end: f64,
    pub step: f64,
    pub alpha: f64,
    /// The program and version that wrote the file.
    pub generator: String,
    /// `completed`, `interrupted` or `failed`, and the time the samples reach.
    pub end: String,
    pub reached: f64,
    /// The failure report of a failed run (time, step, reason, worst equation, residuals).
    pub failure: Option<String>,
}

/// A probe's state in one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeState<'a> {
    pub name: &'a str,
    pub position: &'a [f64],
    pub velocity: &'a [f64],
}

/// One FFR probe in one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct FfrProbeState<'a> {
    pub body: &'a str,
    pub probe: &'a str,
    pub elements: &'a [String],
    pub position: [f64; 3],
    pub deformation: [f64; 3],
    /// Per element (Pa).
    pub axial_stress: Vec<f64>,
    pub bending_stress: Vec<f64>,
    /// Low-passed axial stress per element and deformation, when the run filters.
    pub filtered: Option<(Vec<f64>, [f64; 3])>,
}

/// What a contact set carries in one sample: the count, Σ f_n, ‖Σ f_t‖, Σ f, the
/// normal-force-weighted patch centre, the largest point force and penetration, and each
/// point in contact (position, normal force), written as [x, y, z, f_n].
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSetState<'a> {
    pub name: &'a str,
    pub points_in_contact: usize,
    pub normal_force: f64,
    pub friction_force: f64,
    pub total_force: [f64; 3],
    pub patch_centre: Option<[f64; 3]>,
    pub max_point_force: f64,
    pub max_penetration: f64,
    pub points: &'a [([f64; 3], f64)],
}

/// A body's pose: translation (m) and rotation quaternion [x, y, z, w] in `world`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPose<'a> {
    pub name: &'a str,
    pub translation: [f64; 3],
    pub rotation: [f64; 4],
}

/// Everything one sample writes.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRecord<'a> {
    pub t: f64,
    /// The deformed outer surfaces (`/scene`) and the structural coordinates (`/state`),
    /// when the run keeps them.
    pub surfaces: Vec<crate::mesh_export::SurfaceMesh>,
    pub state: &'a [f64],
    pub probes: Vec<ProbeState<'a>>,
    pub kinetic_energy: f64,
    pub strain_energy: Option<f64>,
    pub potential_energy: f64,
    pub external_work: f64,
    pub position_violation: f64,
    pub velocity_violation: f64,
    pub iterations: usize,
    pub jacobians: usize,
    pub ffr: Vec<FfrProbeState<'a>>,
    /// Per contact set, serialized as it is on `/contact/{name}`.
    pub contacts: Vec<ContactSetState<'a>>,
    pub poses: Vec<BodyPose<'a>>,
}

impl RunHeader {
    fn metadata(&self) -> BTreeMap<String, String> {
        BTreeMap::from([
            ("name".to_string(), self.name.clone()),
            ("coordinates".to_string(), self.coordinates.to_string()),
            ("elements".to_string(), self.elements.to_string()),
            ("bodies".to_string(), self.bodies.join(",")),
            ("joints".to_string(), self.joints.join(",")),
            ("t_end".to_string(), self.t_end.to_string()),
            ("step".to_string(), self.step.to_string()),
            ("alpha".to_string(), self.alpha.to_string()),
            ("generator".to_string(), self.generator.clone()),
            ("end".to_string(), self.end.clone()),
            ("reached".to_string(), self.reached.to_string()),
        ])
        .into_iter()
        .chain(
            self.failure
                .iter()
                .map(|f| ("failure".to_string(), f.clone())),
        )
        .collect()
    }
}

/// {element: value} of a per-element list.
fn by_element(elements: &[String], values: &[f64]) -> Value {
    Value::Object(
        elements
            .iter()
            .zip(values)
            .map(|(name, v)| (name.clone(), json!(v)))
            .collect(),
    )
}

fn write_sample(w: &mut ResultsWriter, s: &SampleRecord) -> Result<(), ResultsError> {
    let t = s.t;
    let mut probes = Map::new();
    for p in &s.probes {
        probes.insert(
            p.name.to_string(),
            json!({ "position": p.position, "velocity": p.velocity }),
        );
    }
    w.json("/probes", t, &json!({ "t": t, "probes": probes }))?;
    w.json(
        "/energy",
        t,
        &json!({
            "t": t,
            "kinetic": s.kinetic_energy,
            "strain": s.strain_energy,
            "potential": s.potential_energy,
            "external_work": s.external_work,
        }),
    )?;
    w.json(
        "/constraints",
        t,
        &json!({ "t": t, "position": s.position_violation, "velocity": s.velocity_violation }),
    )?;
    w.json(
        "/solver",
        t,
        &json!({ "t": t, "newton_iterations": s.iterations, "jacobian_evaluations": s.jacobians }),
    )?;
    for p in &s.ffr {
        let mut record = json!({
            "t": t,
            "position": p.position,
            "deformation": p.deformation,
            "axial_stress": by_element(p.elements, &p.axial_stress),
            "bending_stress": by_element(p.elements, &p.bending_stress),
        });
        if let Some((axial, deformation)) = &p.filtered {
            record["axial_stress_filtered"] = by_element(p.elements, axial);
            record["deformation_filtered"] = json!(deformation);
        }
        w.json(&format!("/ffr/{}/{}", p.body, p.probe), t, &record)?;
    }
    for c in &s.contacts {
        w.json(
            &format!("/contact/{}", c.name),
            t,
            &json!({
                "t": t,
                "points_in_contact": c.points_in_contact,
                "normal_force": c.normal_force,
                "friction_force": c.friction_force,
                "total_force": c.total_force,
                "patch_centre": c.patch_centre,
                "max_point_force": c.max_point_force,
                "max_penetration": c.max_penetration,
                "points": c.points.iter().map(|(p, f)| [p[0], p[1], p[2], *f]).collect::<Vec<_>>(),
            }),
        )?;
    }
    for b in &s.poses {
        w.frame_transform(t, "world", b.name, b.translation, b.rotation)?;
    }
    if !s.surfaces.is_empty() {
        w.scene_update(t, &s.surfaces)?;
    }
    if !s.state.is_empty() {
        w.state(t, s.state)?;
    }
    Ok(())
}

/// Writes a run's results file at `path`.
pub fn write_run<'a>(
    path: &Path,
    header: &RunHeader,
    samples: impl IntoIterator<Item = SampleRecord<'a>>,
) -> Result<(), ResultsError> {
    let mut w = ResultsWriter::create(path, header.metadata())?;
    for s in samples {
        write_sample(&mut w, &s)?;
    }
    w.finish()
}
