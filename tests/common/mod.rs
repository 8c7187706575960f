//! Helpers shared by the integration tests: one temporary-directory helper and sample
//! building.
#![allow(dead_code)]

use icada_preprocessor::overrides::Overrides;
use icada_preprocessor::package::Package;
use std::path::{Path, PathBuf};

/// A temporary directory removed when dropped.
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("icada-test-")
        .tempdir()
        .expect("a temporary directory")
}

/// A sample's path under `samples/cases/`.
pub fn sample(name: &str) -> PathBuf {
    icada_samples::cases_dir().join(name)
}

/// Builds a sample assembly with `overrides`.
pub fn build_sample_with(name: &str, overrides: &Overrides) -> Package {
    build_file(&sample(name), overrides)
}

/// Builds a sample assembly.
pub fn build_sample(name: &str) -> Package {
    build_sample_with(name, &Overrides::default())
}

/// Builds an assembly file.
pub fn build_file(path: &Path, overrides: &Overrides) -> Package {
    let mut loaded = icada_formats::model_file::read_model(path).expect("a valid assembly");
    overrides.apply(&mut loaded);
    Package::compile(&loaded).expect("a buildable assembly")
}

/// Builds an assembly from its text as if read from `path` (relative paths resolve there).
pub fn build_text(path: &Path, text: &str) -> Package {
    build_text_with(path, text, &Overrides::default())
}

/// [`build_text`] with `overrides` (a mesh, element kind, …) applied before compiling.
pub fn build_text_with(path: &Path, text: &str, overrides: &Overrides) -> Package {
    let mut loaded =
        icada_formats::model_file::parse_model(path, text.to_string()).expect("a valid assembly");
    overrides.apply(&mut loaded);
    Package::compile(&loaded).expect("a buildable assembly")
}

/// An override of the plate and tire meshes only.
pub fn mesh(around: usize, across: usize) -> Overrides {
    Overrides {
        mesh: Some([around, across]),
        ..Default::default()
    }
}

/// A file in its own temporary directory, removed with it when dropped; derefs to its path.
#[derive(Debug)]
pub struct TempFile {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

impl std::ops::Deref for TempFile {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

/// Writes `text` to `name` in a new temporary directory.
pub fn temp_file(name: &str, text: &str) -> TempFile {
    let dir = temp_dir();
    let path = dir.path().join(name);
    std::fs::write(&path, text).expect("a writable temporary file");
    TempFile { _dir: dir, path }
}

/// Runs the `icada` binary: exit code, stdout, stderr.
pub fn icada(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_icada"))
        .args(args)
        .output()
        .expect("run icada");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A file of the shared real input data beside the repository.
pub fn shared_data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel)
}

/// Every MCAP message of a file as (topic, payload).
pub fn payloads(path: &Path) -> Vec<(String, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.data.to_vec())
        })
        .collect()
}

/// The one-line message with which `text` (an assembly at `path`) is refused; panics if it
/// builds or the message spans lines.
#[allow(dead_code)]
pub fn refusal(path: &Path, text: String) -> String {
    let message = match icada_formats::model_file::parse_model(path, text) {
        Err(e) => e.to_string(),
        Ok(loaded) => Package::compile(&loaded).expect_err("refused").to_string(),
    };
    assert_eq!(message.lines().count(), 1, "{message}");
    message
}
