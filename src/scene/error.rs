//! Scene errors and how they are located in the source text.

use std::path::PathBuf;

/// An error while reading or validating a scene file.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: cannot read scene: {source}")]
    Io {
        /// The scene file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The text is not a valid scene: bad syntax, an unknown or missing field, a value out of
    /// range for its field.
    #[error("{file}:{line}:{column}: {}{message}", field_prefix(.field))]
    Parse {
        /// The scene file.
        file: PathBuf,
        /// 1-based line of the offending text.
        line: usize,
        /// 1-based column of the offending text.
        column: usize,
        /// The field being read, when known.
        field: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// The fields parse but contradict each other (e.g. a radius too large for the link length).
    #[error("{file}:{line}:{column}: field `{field}`: {message}")]
    Invalid {
        /// The scene file.
        file: PathBuf,
        /// 1-based line of the field (0 when the field is absent and took its default).
        line: usize,
        /// 1-based column of the field.
        column: usize,
        /// Dotted path of the field, e.g. `dlo.radius`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

fn field_prefix(field: &Option<String>) -> String {
    field
        .as_ref()
        .map(|f| format!("field `{f}`: "))
        .unwrap_or_default()
}

impl SceneError {
    /// The dotted field path the error is about, if known.
    pub fn field(&self) -> Option<&str> {
        match self {
            SceneError::Io { .. } => None,
            SceneError::Parse { field, .. } => field.as_deref(),
            SceneError::Invalid { field, .. } => Some(field),
        }
    }
}

/// The identifier written before the nearest `:` at or before (line, column): the field whose
/// value RON was reading when it failed.
pub(super) fn field_at(text: &str, line: usize, column: usize) -> Option<String> {
    let offset = offset_of(text, line, column)?;
    let before = &text[..offset.min(text.len())];
    let colon = before.rfind(':')?;
    let ident: String = before[..colon]
        .trim_end()
        .chars()
        .rev()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect::<Vec<_>>()
        .into_iter()
        .rev()
        .collect();
    (!ident.is_empty()).then_some(ident)
}

fn offset_of(text: &str, line: usize, column: usize) -> Option<usize> {
    let mut offset = 0;
    for (i, l) in text.split_inclusive('\n').enumerate() {
        if i + 1 == line {
            let col_bytes: usize = l
                .chars()
                .take(column.saturating_sub(1))
                .map(char::len_utf8)
                .sum();
            return Some(offset + col_bytes);
        }
        offset += l.len();
    }
    Some(text.len())
}

/// Finds `a: ... b:` for the dotted path `a.b` in the source; 1-based (line, column).
pub(super) fn locate_field(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut from = 0;
    for name in path.split('.') {
        from = find_ident_colon(text, name, from)?;
    }
    let line = text[..from].matches('\n').count() + 1;
    let column = from - text[..from].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    Some((line, column))
}

fn find_ident_colon(text: &str, name: &str, from: usize) -> Option<usize> {
    let mut start = from;
    while let Some(i) = text[start..].find(name) {
        let at = start + i;
        let prev_ok = text[..at]
            .chars()
            .next_back()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        let rest = text[at + name.len()..].trim_start();
        if prev_ok && rest.starts_with(':') {
            return Some(at);
        }
        start = at + name.len();
    }
    None
}
