//! Input diagnostics that name the file, line, column and key of a problem.
//!
//! Semantic checks run on the typed model; their key paths (`beam[0].height`) are located
//! in the source text by re-reading it with toml_edit, which keeps spans.

use std::fmt;
use std::path::{Path, PathBuf};

/// One segment of a key path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    Key(String),
    Index(usize),
}

/// A key path such as `beam[0].height`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    pub fn key(mut self, k: &str) -> Self {
        self.0.push(Seg::Key(k.to_string()));
        self
    }
    pub fn index(mut self, i: usize) -> Self {
        self.0.push(Seg::Index(i));
        self
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// An error in an input file, printed on one line as `file:line:col: key: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct InputError {
    pub file: PathBuf,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    pub key: String,
    pub message: String,
}

impl InputError {
    /// A file that cannot be read.
    pub fn unreadable(path: &Path, e: &std::io::Error) -> Self {
        InputError {
            file: path.to_path_buf(),
            position: None,
            key: String::new(),
            message: format!("cannot read: {e}"),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, col)) = self.position {
            write!(f, ":{line}:{col}")?;
        }
        if !self.key.is_empty() {
            write!(f, ": `{}`", self.key)?;
        }
        write!(f, ": {}", self.message)
    }
}

/// Source text of one input file, for locating keys.
#[derive(Debug)]
pub struct Source<'a> {
    pub file: &'a Path,
    pub text: &'a str,
}

impl Source<'_> {
    /// 1-based (line, column) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before
            .rfind('\n')
            .map_or(before.len(), |p| before.len() - p - 1)
            + 1;
        (line, col)
    }

    /// An error at the deepest part of `path` found in the text.
    pub fn error(&self, path: &KeyPath, message: impl Into<String>) -> InputError {
        let position = toml_edit::ImDocument::parse(self.text)
            .ok()
            .and_then(|doc| locate(doc.as_item(), &path.0))
            .map(|offset| self.line_col(offset));
        InputError {
            file: self.file.to_path_buf(),
            position,
            key: path.to_string(),
            message: message.into(),
        }
    }

    /// Converts a serde/toml error (syntax, unknown key, wrong type) into a one-line error.
    pub fn from_toml(&self, err: &toml::de::Error) -> InputError {
        let position = err.span().map(|s| self.line_col(s.start));
        let message = err.message().replace('\n', " ").trim().to_string();
        let message = with_suggestion(message);
        InputError {
            file: self.file.to_path_buf(),
            position,
            key: String::new(),
            message,
        }
    }
}

/// "unknown field `tyre`, expected one of `name`, …, `tire`, …" gains "; did you mean
/// `tire`?" when one expected key is close (Jaro–Winkler similarity ≥ 0.8).
fn with_suggestion(message: String) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return message;
    };
    let Some((field, expected)) = rest.split_once("`, expected one of ") else {
        return message;
    };
    let best = expected
        .split(", ")
        .map(|k| k.trim_matches('`'))
        .map(|k| (strsim::jaro_winkler(field, k), k))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    match best {
        Some((score, key)) if score >= 0.8 => format!("{message}; did you mean `{key}`?"),
        _ => message,
    }
}

fn locate(item: &toml_edit::Item, path: &[Seg]) -> Option<usize> {
    use toml_edit::{Item, Value};
    let here = item.span().map(|s| s.start);
    let Some((first, rest)) = path.split_first() else {
        return here;
    };
    let next: Option<Item> = match (item, first) {
        (Item::Table(t), Seg::Key(k)) => {
            if let Some((key, _)) = t.get_key_value(k) {
                if rest.is_empty() {
                    if let Some(span) = key.span() {
                        return Some(span.start);
                    }
                }
            }
            t.get(k).cloned()
        }
        (Item::ArrayOfTables(a), Seg::Index(i)) => a.get(*i).map(|t| Item::Table(t.clone())),
        (Item::Value(Value::InlineTable(t)), Seg::Key(k)) => {
            t.get(k).map(|v| Item::Value(v.clone()))
        }
        (Item::Value(Value::Array(a)), Seg::Index(i)) => a.get(*i).map(|v| Item::Value(v.clone())),
        _ => None,
    };
    match next {
        Some(n) => locate(&n, rest).or(here),
        None => here,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_keys_in_arrays_of_tables_and_inline_tables() {
        let text = "name = \"x\"\n\n[[beam]]\nname = \"a\"\n\n[[beam]]\nname = \"b\"\nheight = -1\nline = { start = [0, 0], end = [1, 0] }\n";
        let src = Source {
            file: Path::new("m.toml"),
            text,
        };
        let e = src.error(
            &KeyPath::default().key("beam").index(1).key("height"),
            "must be positive",
        );
        assert_eq!(e.position, Some((8, 1)));
        assert_eq!(
            e.to_string(),
            "m.toml:8:1: `beam[1].height`: must be positive"
        );
        let e = src.error(
            &KeyPath::default()
                .key("beam")
                .index(1)
                .key("line")
                .key("end"),
            "bad",
        );
        assert_eq!(e.position.map(|p| p.0), Some(9));
    }
}
