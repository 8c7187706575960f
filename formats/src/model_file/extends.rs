//! `extends = "base.toml"`: an assembly written as changes to another, so variants of one
//! vehicle (tires, materials, settings) share it instead of copying it.
//!
//! The base is read first (itself possibly extending another, up to 8 deep), then this
//! file's keys are laid over it: an array entry (`[[tire]]`, `[[material]]`, …) whose
//! `name` matches one of the base's replaces it whole and in place, other entries are
//! appended; a table (`[dynamics]`, `[static]`, …) takes this file's keys over the base's;
//! any other key (`name`, `gravity`, …) is replaced. The base must sit in the same folder,
//! so that the relative paths both files give (profiles, URDFs, road meshes) mean the same.
//! Every file is checked on its own first, so syntax and type errors name their file and
//! line; later checks on the merged model are located through [`Origins`] in the file that
//! gave the entry.

use crate::diagnostic::{InputError, KeyPath, Seg, Source};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Deepest chain of `extends`.
const MAX_DEPTH: usize = 8;

/// Which file each part of a merged model came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Origins {
    /// (path, text) of every file of the chain, the base first.
    files: Vec<(PathBuf, String)>,
    /// Per top-level array key, for each merged entry: (file, index in that file).
    arrays: HashMap<String, Vec<(usize, usize)>>,
    /// Per other top-level key: the file that gave it.
    keys: HashMap<String, usize>,
}

impl Origins {
    /// The file and key path in it of `path` in the merged model; None without `extends`.
    pub fn locate(&self, path: &KeyPath) -> Option<(&Path, &str, KeyPath)> {
        if self.files.is_empty() {
            return None;
        }
        let last = self.files.len() - 1;
        let (file, rewritten) = match path.0.as_slice() {
            [Seg::Key(k), Seg::Index(i), rest @ ..] => {
                match self.arrays.get(k).and_then(|v| v.get(*i)) {
                    Some(&(f, j)) => {
                        let mut segs = vec![Seg::Key(k.clone()), Seg::Index(j)];
                        segs.extend(rest.iter().cloned());
                        (f, KeyPath(segs))
                    }
                    None => (last, path.clone()),
                }
            }
            [Seg::Key(k), ..] => (self.keys.get(k).copied().unwrap_or(last), path.clone()),
            _ => (last, path.clone()),
        };
        let (p, text) = &self.files[file];
        Some((p, text, rewritten))
    }
}

/// The merged table of the file at `path` (text `text`, already checked on its own) and
/// where its parts came from. `chain` holds the files that extend it, to refuse cycles.
pub(super) fn merged_table(
    path: &Path,
    text: &str,
    chain: &mut Vec<PathBuf>,
) -> Result<(toml::Table, Origins), InputError> {
    let source = Source { file: path, text };
    let table: toml::Table = toml::from_str(text).map_err(|e| source.from_toml(&e))?;
    let Some(base) = table.get("extends") else {
        let origins = own_origins(path, text, &table);
        return Ok((table, origins));
    };
    let at = KeyPath::default().key("extends");
    let Some(base) = base.as_str() else {
        return Err(source.error(&at, "must be a file name"));
    };
    if base.contains(['/', '\\']) || base.is_empty() {
        return Err(source.error(
            &at,
            format!(
                "`{base}`: name a file in this folder, so both files' relative paths mean the same"
            ),
        ));
    }
    let base_path = path.parent().unwrap_or(Path::new("")).join(base);
    let canonical = std::fs::canonicalize(&base_path).unwrap_or(base_path.clone());
    chain.push(std::fs::canonicalize(path).unwrap_or(path.to_path_buf()));
    if chain.contains(&canonical) {
        return Err(source.error(&at, format!("`{base}` extends this file again (a cycle)")));
    }
    if chain.len() > MAX_DEPTH {
        return Err(source.error(
            &at,
            format!("more than {MAX_DEPTH} files extend each other"),
        ));
    }
    let base_text =
        std::fs::read_to_string(&base_path).map_err(|e| InputError::unreadable(&base_path, &e))?;
    super::check_alone(&base_path, &base_text)?;
    let (mut merged, mut origins) = merged_table(&base_path, &base_text, chain)?;
    let me = origins.files.len();
    origins.files.push((path.to_path_buf(), text.to_string()));
    merged.remove("extends");
    for (key, value) in table {
        if key == "extends" {
            continue;
        }
        match (merged.get_mut(&key), value) {
            (Some(toml::Value::Array(into)), toml::Value::Array(entries)) => {
                let slots = origins.arrays.entry(key.clone()).or_default();
                for (j, entry) in entries.into_iter().enumerate() {
                    let name = entry
                        .get("name")
                        .and_then(|n| n.as_str())
                        .map(str::to_string);
                    let same = name.as_deref().and_then(|n| {
                        into.iter()
                            .position(|e| e.get("name").and_then(|x| x.as_str()) == Some(n))
                    });
                    match same {
                        Some(k) => {
                            into[k] = entry;
                            slots[k] = (me, j);
                        }
                        None => {
                            into.push(entry);
                            slots.push((me, j));
                        }
                    }
                }
            }
            (Some(toml::Value::Table(into)), toml::Value::Table(over)) => {
                into.extend(over);
                origins.keys.insert(key, me);
            }
            (_, value) => {
                if let toml::Value::Array(entries) = &value {
                    origins
                        .arrays
                        .insert(key.clone(), (0..entries.len()).map(|j| (me, j)).collect());
                } else {
                    origins.keys.insert(key.clone(), me);
                }
                merged.insert(key, value);
            }
        }
    }
    Ok((merged, origins))
}

/// Origins of a file that extends nothing: everything is its own.
fn own_origins(path: &Path, text: &str, table: &toml::Table) -> Origins {
    let mut origins = Origins {
        files: vec![(path.to_path_buf(), text.to_string())],
        ..Origins::default()
    };
    for (key, value) in table {
        match value {
            toml::Value::Array(v) => {
                origins
                    .arrays
                    .insert(key.clone(), (0..v.len()).map(|j| (0, j)).collect());
            }
            _ => {
                origins.keys.insert(key.clone(), 0);
            }
        }
    }
    origins
}
