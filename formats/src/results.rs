//! Simulation results as MCAP (zstd chunks): JSON channels (probes, energies, constraint
//! residuals, solver statistics) each with its JSON Schema ([`JsonSchema`]), rigid-body poses as
//! Foxglove `foxglove.FrameTransform` (protobuf), deformed surfaces as `foxglove.SceneUpdate`
//! triangle lists (`/scene`), the structural coordinates as little-endian f64 (`/state`,
//! encoding [`STATE_ENCODING`], for `icada export --results`), and model metadata. Log times are the
//! simulation time in nanoseconds, so identical runs give identical payloads.

use crate::mesh_export::SurfaceMesh;
use crate::visuals::{BodyVisual, VisualMesh, VisualShape, DEFAULT_COLOR};
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, ModelPrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, TriangleListPrimitive,
    Vector3,
};
use foxglove::Encode;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    #[error("{path}: cannot create the results file: {source}")]
    Create {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: writing MCAP failed: {message}")]
    Write { path: PathBuf, message: String },
}

fn timestamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

fn vector([x, y, z]: [f64; 3]) -> Vector3 {
    Vector3 { x, y, z }
}

/// An open MCAP results file.
pub struct ResultsWriter {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    schemas: HashMap<&'static str, u16>,
    channels: HashMap<String, u16>,
    tf_channel: Option<u16>,
    scene_channel: Option<u16>,
    state_channel: Option<u16>,
    sequence: u32,
}

/// Message encoding of `/state`: the structural coordinates as little-endian f64.
pub const STATE_ENCODING: &str = "icada.f64le";

impl std::fmt::Debug for ResultsWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ResultsWriter")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .finish()
    }
}

/// A JSON Schema (draft 2020-12 text) naming a JSON channel's fields and their types, so
/// that viewers (Foxglove's plot panel) offer them by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JsonSchema {
    pub name: &'static str,
    pub text: &'static str,
}

fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

impl ResultsWriter {
    /// Creates `path` and writes the `model` metadata record.
    pub fn create(path: &Path, metadata: BTreeMap<String, String>) -> Result<Self, ResultsError> {
        let file = File::create(path).map_err(|source| ResultsError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        let werr = |e: mcap::McapError| ResultsError::Write {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            .profile("icada")
            .create(BufWriter::new(file))
            .map_err(werr)?;
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "model".into(),
                metadata,
            })
            .map_err(werr)?;
        Ok(ResultsWriter {
            path: path.to_path_buf(),
            writer,
            schemas: HashMap::new(),
            channels: HashMap::new(),
            tf_channel: None,
            scene_channel: None,
            state_channel: None,
            sequence: 0,
        })
    }

    fn err(&self, e: impl std::fmt::Display) -> ResultsError {
        ResultsError::Write {
            path: self.path.clone(),
            message: e.to_string(),
        }
    }

    fn write(&mut self, channel: u16, t: f64, data: &[u8]) -> Result<(), ResultsError> {
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: nanos(t),
            publish_time: nanos(t),
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| self.err(e))
    }

    /// A JSON record on `topic` at simulation time `t` (s), its channel described by
    /// `schema` (registered once per name).
    pub fn json(
        &mut self,
        topic: &str,
        t: f64,
        value: &serde_json::Value,
        schema: &JsonSchema,
    ) -> Result<(), ResultsError> {
        let channel = match self.channels.get(topic) {
            Some(c) => *c,
            None => {
                let id = match self.schemas.get(schema.name) {
                    Some(id) => *id,
                    None => {
                        let id = self
                            .writer
                            .add_schema(schema.name, "jsonschema", schema.text.as_bytes())
                            .map_err(|e| self.err(e))?;
                        self.schemas.insert(schema.name, id);
                        id
                    }
                };
                let c = self
                    .writer
                    .add_channel(id, topic, "json", &BTreeMap::new())
                    .map_err(|e| self.err(e))?;
                self.channels.insert(topic.to_string(), c);
                c
            }
        };
        let data = serde_json::to_vec(value).map_err(|e| self.err(e))?;
        self.write(channel, t, &data)
    }

    /// A `foxglove.FrameTransform` on `/tf`: `child` in `parent` with translation (m) and
    /// rotation quaternion [x, y, z, w].
    pub fn frame_transform(
        &mut self,
        t: f64,
        parent: &str,
        child: &str,
        translation: [f64; 3],
        rotation: [f64; 4],
    ) -> Result<(), ResultsError> {
        let channel = self.foxglove_channel::<FrameTransform>(|w| &mut w.tf_channel, "/tf")?;
        let msg = FrameTransform {
            timestamp: Some(timestamp(t)),
            parent_frame_id: parent.to_string(),
            child_frame_id: child.to_string(),
            translation: Some(vector(translation)),
            rotation: Some(Quaternion {
                x: rotation[0],
                y: rotation[1],
                z: rotation[2],
                w: rotation[3],
            }),
        };
        let mut buf = Vec::new();
        msg.encode(&mut buf).map_err(|e| self.err(e))?;
        self.write(channel, t, &buf)
    }

    /// The channel of a Foxglove message type on `topic`, created once.
    fn foxglove_channel<M: Encode>(
        &mut self,
        slot: fn(&mut Self) -> &mut Option<u16>,
        topic: &str,
    ) -> Result<u16, ResultsError> {
        if let Some(c) = *slot(self) {
            return Ok(c);
        }
        let schema = M::get_schema().ok_or_else(|| self.err(format!("no schema for {topic}")))?;
        let s = self
            .writer
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .map_err(|e| self.err(e))?;
        let c = self
            .writer
            .add_channel(s, topic, &M::get_message_encoding(), &BTreeMap::new())
            .map_err(|e| self.err(e))?;
        *slot(self) = Some(c);
        Ok(c)
    }

    /// A `foxglove.SceneUpdate` on `/scene`: one entity per surface (id = its name, in
    /// `world`), a triangle list of its vertices and indices in one colour.
    pub fn scene_update(&mut self, t: f64, surfaces: &[SurfaceMesh]) -> Result<(), ResultsError> {
        let channel = self.foxglove_channel::<SceneUpdate>(|w| &mut w.scene_channel, "/scene")?;
        let stamp = timestamp(t);
        let entities = surfaces
            .iter()
            .map(|m| SceneEntity {
                timestamp: Some(stamp),
                frame_id: "world".to_string(),
                id: m.name.clone(),
                frame_locked: true,
                triangles: vec![TriangleListPrimitive {
                    pose: Some(Pose {
                        position: Some(Vector3 {
                            x: 0.0,
                            y: 0.0,
                            z: 0.0,
                        }),
                        orientation: Some(Quaternion {
                            x: 0.0,
                            y: 0.0,
                            z: 0.0,
                            w: 1.0,
                        }),
                    }),
                    points: m
                        .positions
                        .iter()
                        .map(|p| Point3 {
                            x: p[0] as f64,
                            y: p[1] as f64,
                            z: p[2] as f64,
                        })
                        .collect(),
                    color: Some(Color {
                        r: 0.25,
                        g: 0.3,
                        b: 0.35,
                        a: 1.0,
                    }),
                    colors: Vec::new(),
                    indices: m.indices.clone(),
                }],
                ..Default::default()
            })
            .collect();
        let msg = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        let mut buf = Vec::new();
        msg.encode(&mut buf).map_err(|e| self.err(e))?;
        self.write(channel, t, &buf)
    }

    /// The bodies' visual shapes on `/scene`, once: one entity per body (id `BODY/visual`)
    /// in the body's `/tf` frame and locked to it, so that it follows the body; meshes are
    /// embedded.
    pub fn body_visuals(
        &mut self,
        t: f64,
        visuals: &[BodyVisual],
        meshes: &[VisualMesh],
    ) -> Result<(), ResultsError> {
        let channel = self.foxglove_channel::<SceneUpdate>(|w| &mut w.scene_channel, "/scene")?;
        let stamp = timestamp(t);
        let mut entities: Vec<SceneEntity> = Vec::new();
        for v in visuals {
            let index = match entities.iter().position(|e| e.frame_id == v.body) {
                Some(i) => i,
                None => {
                    entities.push(SceneEntity {
                        timestamp: Some(stamp),
                        frame_id: v.body.clone(),
                        id: format!("{}/visual", v.body),
                        frame_locked: true,
                        ..Default::default()
                    });
                    entities.len() - 1
                }
            };
            let e = &mut entities[index];
            let pose = Some(Pose {
                position: Some(vector(v.position)),
                orientation: Some(Quaternion {
                    x: v.rotation[0],
                    y: v.rotation[1],
                    z: v.rotation[2],
                    w: v.rotation[3],
                }),
            });
            let [r, g, b, a] = v.color;
            let color = Some(Color { r, g, b, a });
            match &v.shape {
                VisualShape::Box { size } => e.cubes.push(CubePrimitive {
                    pose,
                    size: Some(vector(*size)),
                    color,
                }),
                VisualShape::Cylinder { radius, length } => e.cylinders.push(CylinderPrimitive {
                    pose,
                    size: Some(vector([2.0 * radius, 2.0 * radius, *length])),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color,
                }),
                VisualShape::Sphere { radius } => e.spheres.push(SpherePrimitive {
                    pose,
                    size: Some(vector([2.0 * radius; 3])),
                    color,
                }),
                VisualShape::Mesh { file, scale } => {
                    let Some(mesh) = meshes.iter().find(|m| &m.file == file) else {
                        continue;
                    };
                    e.models.push(ModelPrimitive {
                        pose,
                        scale: Some(vector(*scale)),
                        color,
                        override_color: v.color != DEFAULT_COLOR,
                        url: String::new(),
                        media_type: mesh.media_type.clone(),
                        data: mesh.data.clone().into(),
                    })
                }
            }
        }
        let msg = SceneUpdate {
            deletions: Vec::new(),
            entities,
        };
        let mut buf = Vec::new();
        msg.encode(&mut buf).map_err(|e| self.err(e))?;
        self.write(channel, t, &buf)
    }

    /// The structural coordinates on `/state` ([`STATE_ENCODING`]).
    pub fn state(&mut self, t: f64, q: &[f64]) -> Result<(), ResultsError> {
        let channel = match self.state_channel {
            Some(c) => c,
            None => {
                let c = self
                    .writer
                    .add_channel(0, "/state", STATE_ENCODING, &BTreeMap::new())
                    .map_err(|e| self.err(e))?;
                self.state_channel = Some(c);
                c
            }
        };
        let data: Vec<u8> = q.iter().flat_map(|x| x.to_le_bytes()).collect();
        self.write(channel, t, &data)
    }

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), ResultsError> {
        self.writer.finish().map_err(|e| self.err(e))?;
        Ok(())
    }
}
