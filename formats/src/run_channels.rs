//! The channel layout of a run's results file ([`crate::results::ResultsWriter`]): model
//! metadata, and per sample the JSON channels `/probes` ({name: {position, velocity}}),
//! `/energy` (kinetic, strain, potential, external work), `/constraints` (position and
//! velocity violation), `/solver` (Newton iterations, Jacobian evaluations), one
//! `/ffr/{body}/{probe}` per FFR probe (position, deformation, axial and bending stress per
//! element, and their low-passed values when filtered), one `/contact/{set}` per contact set
//! (totals, patch centre, and the points in contact with their normal forces), `/tf`
//! with every body's pose, `/bodies` (every body's origin, velocity and angular velocity),
//! `/scene` with the bodies' visual shapes once (on their `/tf` frames) and, with the
//! structural coordinates kept, the deformed plate and tire surfaces
//! (`foxglove.SceneUpdate`), and `/state` (the coordinates).
//! The solver fills these plain records; the layout and names live only here.

use crate::results::{JsonSchema, ResultsError, ResultsWriter};
use crate::visuals::{BodyVisual, VisualMesh};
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
    /// Quaternion [x, y, z, w].
    pub rotation: [f64; 4],
    /// Velocity of the frame origin (world, m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (body frame, rad/s).
    pub angular_velocity: [f64; 3],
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

/// `/probes`: each probe's position and velocity by name.
pub const PROBES: JsonSchema = JsonSchema {
    name: "icada.Probes",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.Probes","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"probes":{"type":"object","description":"by probe name","additionalProperties":{"type":"object","properties":{"position":{"type":"array","items":{"type":"number"},"description":"m"},"velocity":{"type":"array","items":{"type":"number"},"description":"m/s"}}}}}}"#,
};

/// `/energy` (J).
pub const ENERGY: JsonSchema = JsonSchema {
    name: "icada.Energy",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.Energy","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"kinetic":{"type":"number","description":"J"},"strain":{"type":["number","null"],"description":"J (null where an element has no strain energy)"},"potential":{"type":"number","description":"J, gravity on bodies"},"external_work":{"type":"number","description":"J, work of the applied loads"}}}"#,
};

/// `/constraints`: the largest |Φ| (m) and |Φ_q q̇ + Φ_t| (m/s).
pub const CONSTRAINTS: JsonSchema = JsonSchema {
    name: "icada.Constraints",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.Constraints","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"position":{"type":"number","description":"largest |Φ|"},"velocity":{"type":"number","description":"largest |Φ_q q̇ + Φ_t|"}}}"#,
};

/// `/solver`: Newton iterations and Jacobian evaluations so far.
pub const SOLVER: JsonSchema = JsonSchema {
    name: "icada.Solver",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.Solver","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"newton_iterations":{"type":"integer"},"jacobian_evaluations":{"type":"integer"}}}"#,
};

/// `/bodies`: each rigid or FFR body's frame origin, its velocity and angular velocity.
pub const BODIES: JsonSchema = JsonSchema {
    name: "icada.Bodies",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.Bodies","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"bodies":{"type":"object","additionalProperties":{"type":"object","properties":{"position":{"type":"array","items":{"type":"number"},"description":"frame origin, world (m)"},"velocity":{"type":"array","items":{"type":"number"},"description":"world (m/s)"},"angular_velocity":{"type":"array","items":{"type":"number"},"description":"body frame (rad/s)"}}}}}}"#,
};

/// `/ffr/{body}/{probe}`: position and deformation (m), stresses per element (Pa).
pub const FFR_PROBE: JsonSchema = JsonSchema {
    name: "icada.FfrProbe",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.FfrProbe","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"position":{"type":"array","items":{"type":"number"},"description":"m"},"deformation":{"type":"array","items":{"type":"number"},"description":"m"},"axial_stress":{"type":"object","additionalProperties":{"type":"number"},"description":"Pa by element"},"bending_stress":{"type":"object","additionalProperties":{"type":"number"},"description":"Pa by element"},"axial_stress_filtered":{"type":"object","additionalProperties":{"type":"number"},"description":"Pa by element, low-passed"},"deformation_filtered":{"type":"array","items":{"type":"number"},"description":"m, low-passed"}}}"#,
};

/// `/contact/{set}`: totals (N), the patch centre (m) and the points in contact.
pub const CONTACT_SET: JsonSchema = JsonSchema {
    name: "icada.ContactSet",
    text: r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"icada.ContactSet","type":"object","properties":{"t":{"type":"number","description":"simulation time (s)"},"points_in_contact":{"type":"integer"},"normal_force":{"type":"number","description":"N"},"friction_force":{"type":"number","description":"N"},"total_force":{"type":"array","items":{"type":"number"},"description":"N"},"patch_centre":{"type":["array","null"],"items":{"type":"number"},"description":"m"},"max_point_force":{"type":"number","description":"N"},"max_penetration":{"type":"number","description":"m"},"points":{"type":"array","items":{"type":"array","items":{"type":"number"}},"description":"[x, y, z (m), normal force (N)]"}}}"#,
};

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
    w.json("/probes", t, &json!({ "t": t, "probes": probes }), &PROBES)?;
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
        &ENERGY,
    )?;
    w.json(
        "/constraints",
        t,
        &json!({ "t": t, "position": s.position_violation, "velocity": s.velocity_violation }),
        &CONSTRAINTS,
    )?;
    w.json(
        "/solver",
        t,
        &json!({ "t": t, "newton_iterations": s.iterations, "jacobian_evaluations": s.jacobians }),
        &SOLVER,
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
        w.json(
            &format!("/ffr/{}/{}", p.body, p.probe),
            t,
            &record,
            &FFR_PROBE,
        )?;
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
            &CONTACT_SET,
        )?;
    }
    let mut bodies = Map::new();
    for b in &s.poses {
        w.frame_transform(t, "world", b.name, b.translation, b.rotation)?;
        bodies.insert(
            b.name.to_string(),
            json!({
                "position": b.translation,
                "velocity": b.velocity,
                "angular_velocity": b.angular_velocity,
            }),
        );
    }
    if !bodies.is_empty() {
        w.json("/bodies", t, &json!({ "t": t, "bodies": bodies }), &BODIES)?;
    }
    if !s.surfaces.is_empty() {
        w.scene_update(t, &s.surfaces)?;
    }
    if !s.state.is_empty() {
        w.state(t, s.state)?;
    }
    Ok(())
}

/// Writes a run's results file at `path`; the bodies' `visuals` (with their `meshes`) go
/// on `/scene` once, at the first sample.
pub fn write_run<'a>(
    path: &Path,
    header: &RunHeader,
    (visuals, meshes): (&[BodyVisual], &[VisualMesh]),
    samples: impl IntoIterator<Item = SampleRecord<'a>>,
) -> Result<(), ResultsError> {
    let mut w = ResultsWriter::create(path, header.metadata())?;
    for (k, s) in samples.into_iter().enumerate() {
        if k == 0 && !visuals.is_empty() {
            w.body_visuals(s.t, visuals, meshes)?;
        }
        write_sample(&mut w, &s)?;
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The JSON type names a value satisfies.
    fn types_of(v: &Value) -> Vec<&'static str> {
        match v {
            Value::Null => vec!["null"],
            Value::Bool(_) => vec!["boolean"],
            Value::Number(n) if n.is_i64() || n.is_u64() => vec!["integer", "number"],
            Value::Number(_) => vec!["number"],
            Value::String(_) => vec!["string"],
            Value::Array(_) => vec!["array"],
            Value::Object(_) => vec!["object"],
        }
    }

    /// Every JSON message of a written run has a schema of its own whose properties name
    /// each field of the message with a type the value has.
    #[test]
    fn every_json_channel_has_a_schema_naming_its_fields() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.mcap");
        let header = RunHeader {
            name: "m".into(),
            coordinates: 3,
            elements: 1,
            bodies: vec!["b".into()],
            joints: vec![],
            t_end: 1.0,
            step: 0.1,
            alpha: 0.0,
            generator: "test".into(),
            end: "completed".into(),
            reached: 1.0,
            failure: None,
        };
        let elements = vec!["e0".to_string()];
        let points = vec![([0.0, 0.0, 0.0], 1.0)];
        let record = SampleRecord {
            t: 0.5,
            surfaces: vec![],
            state: &[],
            probes: vec![ProbeState {
                name: "tip",
                position: &[0.0, 1.0, 2.0],
                velocity: &[0.0, 0.0, 0.0],
            }],
            kinetic_energy: 1.0,
            strain_energy: None,
            potential_energy: 0.0,
            external_work: 0.0,
            position_violation: 0.0,
            velocity_violation: 0.0,
            iterations: 3,
            jacobians: 1,
            ffr: vec![FfrProbeState {
                body: "b",
                probe: "p",
                elements: &elements,
                position: [0.0; 3],
                deformation: [0.0; 3],
                axial_stress: vec![1.0],
                bending_stress: vec![2.0],
                filtered: Some((vec![1.0], [0.0; 3])),
            }],
            contacts: vec![ContactSetState {
                name: "c",
                points_in_contact: 1,
                normal_force: 1.0,
                friction_force: 0.0,
                total_force: [0.0, 0.0, 1.0],
                patch_centre: Some([0.0; 3]),
                max_point_force: 1.0,
                max_penetration: 1e-3,
                points: &points,
            }],
            poses: vec![],
        };
        write_run(&path, &header, (&[], &[]), [record]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let mut checked = 0;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            if m.channel.message_encoding != "json" {
                continue;
            }
            let schema = m.channel.schema.as_ref().expect("a schema");
            assert_ne!(schema.name, "icada.Record", "{}", m.channel.topic);
            let schema: Value = serde_json::from_slice(&schema.data).unwrap();
            let value: Value = serde_json::from_slice(&m.data).unwrap();
            for (key, field) in value.as_object().unwrap() {
                let declared = &schema["properties"][key]["type"];
                let declared: Vec<&str> = match declared {
                    Value::String(s) => vec![s.as_str()],
                    Value::Array(a) => a.iter().map(|x| x.as_str().unwrap()).collect(),
                    _ => panic!("{}: `{key}` has no type in its schema", m.channel.topic),
                };
                assert!(
                    types_of(field).iter().any(|t| declared.contains(t)),
                    "{}: `{key}` = {field} is not {declared:?}",
                    m.channel.topic
                );
            }
            checked += 1;
        }
        assert_eq!(
            checked, 6,
            "probes, energy, constraints, solver, ffr, contact"
        );
    }
}
