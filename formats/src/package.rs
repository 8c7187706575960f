//! The package container: a versioned, content-hashed binary file holding one serialized
//! model (its content type is the preprocessor's), and its JSON view.
//!
//! Layout: the 8 magic bytes `ICADAPKG`, the format version (u32, little endian), the
//! SHA-256 of the payload (32 bytes), the payload length (u64, little endian), then the
//! payload: the model encoded with bincode (standard configuration; f64 stored bit for
//! bit). A reader refuses another magic, a newer version, a short file and a hash mismatch
//! with one line naming the file.

use serde::de::DeserializeOwned;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Version written by this build; readers accept exactly this one and refuse older and
/// newer packages (rebuild from the assembly).
pub const FORMAT_VERSION: u32 = 14;
const MAGIC: &[u8; 8] = b"ICADAPKG";
/// Magic, format version, SHA-256 and payload length (bytes).
pub const HEADER: usize = 8 + 4 + 32 + 8;

/// Why a package could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not an icada package (no ICADAPKG header)")]
    NotAPackage { path: PathBuf },
    #[error("{path}: package format version {found} is newer than this icada supports ({supported}); rebuild it or update icada")]
    NewerVersion {
        path: PathBuf,
        found: u32,
        supported: u32,
    },
    #[error("{path}: package format version {found} is older than this icada reads ({supported}); rebuild it from its assembly with `icada build`")]
    OlderVersion {
        path: PathBuf,
        found: u32,
        supported: u32,
    },
    #[error("{path}: truncated package: {got} payload bytes of {expected}")]
    Truncated {
        path: PathBuf,
        expected: u64,
        got: u64,
    },
    #[error(
        "{path}: corrupted package: content hash {found} does not match the header's {expected}"
    )]
    HashMismatch {
        path: PathBuf,
        expected: String,
        found: String,
    },
    #[error("{path}: package content does not decode: {message}")]
    Decode { path: PathBuf, message: String },
    #[error("encoding the package: {0}")]
    Encode(String),
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Whether the file at `path` starts with the package magic.
pub fn is_package(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 8];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok()
        && &head == MAGIC
}

/// The most content a package decodes to (bytes, all containers together): a length
/// prefix that claims more is refused before anything is allocated.
const DECODE_LIMIT: usize = 1 << 32;

/// Encodes `content` into package bytes; returns them with the content hash (hex).
pub fn encode<T: Serialize>(content: &T) -> Result<(Vec<u8>, String), PackageError> {
    let payload = bincode::serde::encode_to_vec(content, bincode::config::standard())
        .map_err(|e| PackageError::Encode(e.to_string()))?;
    let hash = hex(&Sha256::digest(&payload));
    Ok((seal(&payload), hash))
}

/// `payload` behind a package header (magic, format version, its SHA-256, its length).
pub fn seal(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&Sha256::digest(payload));
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// Writes `content` as a package; returns the content hash (hex).
pub fn write<T: Serialize>(path: &Path, content: &T) -> Result<String, PackageError> {
    let (bytes, hash) = encode(content)?;
    std::fs::write(path, bytes).map_err(|source| PackageError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(hash)
}

/// Decodes package bytes read from `path`; returns the content and its hash (hex).
pub fn decode<T: DeserializeOwned>(path: &Path, bytes: &[u8]) -> Result<(T, String), PackageError> {
    let path_buf = || path.to_path_buf();
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(PackageError::NotAPackage { path: path_buf() });
    }
    if bytes.len() < HEADER {
        return Err(PackageError::Truncated {
            path: path_buf(),
            expected: HEADER as u64,
            got: bytes.len() as u64,
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version > FORMAT_VERSION {
        return Err(PackageError::NewerVersion {
            path: path_buf(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    if version < FORMAT_VERSION {
        return Err(PackageError::OlderVersion {
            path: path_buf(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let expected_hash = &bytes[12..44];
    let length = u64::from_le_bytes(bytes[44..52].try_into().expect("8 bytes"));
    let payload = &bytes[HEADER..];
    if (payload.len() as u64) < length {
        return Err(PackageError::Truncated {
            path: path_buf(),
            expected: length,
            got: payload.len() as u64,
        });
    }
    let payload = &payload[..length as usize];
    let found = Sha256::digest(payload);
    if found.as_slice() != expected_hash {
        return Err(PackageError::HashMismatch {
            path: path_buf(),
            expected: hex(expected_hash),
            found: hex(&found),
        });
    }
    let config = bincode::config::standard().with_limit::<DECODE_LIMIT>();
    let (content, used) =
        bincode::serde::decode_from_slice::<T, _>(payload, config).map_err(|e| {
            PackageError::Decode {
                path: path_buf(),
                message: match e {
                    // A content type's own check (`try_from`), in its words.
                    bincode::error::DecodeError::OtherString(message) => message,
                    other => other.to_string(),
                },
            }
        })?;
    if used != payload.len() {
        return Err(PackageError::Decode {
            path: path_buf(),
            message: format!("{} trailing bytes", payload.len() - used),
        });
    }
    Ok((content, hex(&found)))
}

/// Reads a package; returns the content and its hash (hex).
pub fn read<T: DeserializeOwned>(path: &Path) -> Result<(T, String), PackageError> {
    let bytes = std::fs::read(path).map_err(|source| PackageError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode(path, &bytes)
}

/// The JSON view of a package: `format_version`, `content_hash` and the content.
pub fn json_view<T: Serialize>(content: &T, hash: &str) -> serde_json::Value {
    serde_json::json!({
        "format_version": FORMAT_VERSION,
        "content_hash": hash,
        "content": serde_json::to_value(content).unwrap_or(serde_json::Value::Null),
    })
}

/// The path of the first field where two JSON documents differ (depth first, in field
/// order), e.g. `system.structural.reference[12]`, with both values; None when equal.
pub fn first_difference(a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    fn walk(a: &Value, b: &Value, at: &str) -> Option<String> {
        match (a, b) {
            (Value::Object(x), Value::Object(y)) => {
                for (k, va) in x {
                    let here = if at.is_empty() {
                        k.clone()
                    } else {
                        format!("{at}.{k}")
                    };
                    match y.get(k) {
                        Some(vb) => {
                            if let Some(d) = walk(va, vb, &here) {
                                return Some(d);
                            }
                        }
                        None => return Some(format!("{here}: only in the first")),
                    }
                }
                y.keys()
                    .find(|k| !x.contains_key(*k))
                    .map(|k| format!("{at}.{k}: only in the second"))
            }
            (Value::Array(x), Value::Array(y)) => {
                for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                    if let Some(d) = walk(va, vb, &format!("{at}[{i}]")) {
                        return Some(d);
                    }
                }
                (x.len() != y.len()).then(|| format!("{at}: length {} vs {}", x.len(), y.len()))
            }
            _ if a == b => None,
            _ => Some(format!("{at}: {a} vs {b}")),
        }
    }
    walk(a, b, "")
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct Sample {
        name: String,
        values: Vec<f64>,
    }

    fn sample() -> Sample {
        Sample {
            name: "x".into(),
            values: vec![0.1, -2.5e-300, f64::MAX],
        }
    }

    #[test]
    fn round_trip_is_bit_exact_and_damage_is_refused() {
        let (bytes, hash) = encode(&sample()).unwrap();
        let p = Path::new("model.icpkg");
        let (back, h2): (Sample, String) = decode(p, &bytes).unwrap();
        assert_eq!(back, sample());
        assert_eq!(hash, h2);
        let err = |b: &[u8]| decode::<Sample>(p, b).unwrap_err().to_string();
        assert!(err(&bytes[..bytes.len() - 3]).contains("truncated"));
        let mut bad = bytes.clone();
        *bad.last_mut().unwrap() ^= 1;
        assert!(err(&bad).contains("corrupted"));
        let mut newer = bytes.clone();
        newer[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
        assert!(err(&newer).contains("newer"));
        let mut older = bytes.clone();
        older[8..12].copy_from_slice(&(FORMAT_VERSION - 1).to_le_bytes());
        assert!(err(&older).contains("older"));
        assert!(err(b"not a package").contains("not an icada package"));
    }

    /// Content behind a matching hash (hand-made, or written by a broken program) that
    /// claims a huge string or list is refused, not allocated.
    #[test]
    fn a_huge_length_prefix_is_refused_before_allocating() {
        let p = Path::new("model.icpkg");
        // A varint 2^60 (253 = eight bytes follow) as the name's length.
        let mut payload = vec![253u8];
        payload.extend_from_slice(&(1u64 << 60).to_le_bytes());
        let err = decode::<Sample>(p, &seal(&payload))
            .unwrap_err()
            .to_string();
        assert!(err.contains("does not decode"), "{err}");
        // 2^28 values (2 GiB) claimed by a list after a valid name: within the limit, so
        // allocated, and refused at the end of the data.
        let mut payload = bincode::serde::encode_to_vec("x", bincode::config::standard()).unwrap();
        payload.push(252);
        payload.extend_from_slice(&(1u32 << 28).to_le_bytes());
        let err = decode::<Sample>(p, &seal(&payload))
            .unwrap_err()
            .to_string();
        assert!(err.contains("does not decode"), "{err}");
    }

    #[test]
    fn first_difference_names_the_field() {
        let a = serde_json::json!({"m": {"p": [1.0, 2.0]}, "n": "a"});
        let b = serde_json::json!({"m": {"p": [1.0, 2.5]}, "n": "a"});
        assert_eq!(first_difference(&a, &b).unwrap(), "m.p[1]: 2.0 vs 2.5");
        assert_eq!(first_difference(&a, &a), None);
    }
}
