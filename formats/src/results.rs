//! Simulation results as MCAP (zstd chunks): JSON channels (probes, energies, constraint
//! residuals, solver statistics) with a permissive JSON schema, rigid-body poses as
//! Foxglove `foxglove.FrameTransform` (protobuf), and model metadata. Log times are the
//! simulation time in nanoseconds, so identical runs give identical payloads.

use foxglove::messages::{FrameTransform, Quaternion, Timestamp, Vector3};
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

/// An open MCAP results file.
pub struct ResultsWriter {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    json_schema: u16,
    channels: HashMap<String, u16>,
    tf_channel: Option<u16>,
    sequence: u32,
}

impl std::fmt::Debug for ResultsWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ResultsWriter")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .finish()
    }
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
        let json_schema = writer
            .add_schema("icada.Record", "jsonschema", br#"{"type":"object"}"#)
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
            json_schema,
            channels: HashMap::new(),
            tf_channel: None,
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

    /// A JSON record on `topic` at simulation time `t` (s).
    pub fn json(
        &mut self,
        topic: &str,
        t: f64,
        value: &serde_json::Value,
    ) -> Result<(), ResultsError> {
        let channel = match self.channels.get(topic) {
            Some(c) => *c,
            None => {
                let c = self
                    .writer
                    .add_channel(self.json_schema, topic, "json", &BTreeMap::new())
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
        let channel = match self.tf_channel {
            Some(c) => c,
            None => {
                let schema = FrameTransform::get_schema()
                    .ok_or_else(|| self.err("no FrameTransform schema"))?;
                let s = self
                    .writer
                    .add_schema(&schema.name, &schema.encoding, &schema.data)
                    .map_err(|e| self.err(e))?;
                let c = self
                    .writer
                    .add_channel(
                        s,
                        "/tf",
                        &FrameTransform::get_message_encoding(),
                        &BTreeMap::new(),
                    )
                    .map_err(|e| self.err(e))?;
                self.tf_channel = Some(c);
                c
            }
        };
        let ns = nanos(t);
        let msg = FrameTransform {
            timestamp: Some(Timestamp::new(
                (ns / 1_000_000_000) as u32,
                (ns % 1_000_000_000) as u32,
            )),
            parent_frame_id: parent.to_string(),
            child_frame_id: child.to_string(),
            translation: Some(Vector3 {
                x: translation[0],
                y: translation[1],
                z: translation[2],
            }),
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

    /// Writes the summary and closes the file.
    pub fn finish(mut self) -> Result<(), ResultsError> {
        self.writer.finish().map_err(|e| self.err(e))?;
        Ok(())
    }
}
