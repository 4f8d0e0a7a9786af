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

/// Where a RON parse error is, in scene terms: the dotted path of the field it concerns.
///
/// RON reports an unknown field at the unknown name, a missing one at the closing bracket of
/// its struct, and anything else where the reader stopped; the field is worked out from the
/// text's nesting at that point, with the names RON's error carries.
pub(super) fn parse_error_field(text: &str, error: &ron::error::SpannedError) -> Option<String> {
    use ron::Error as E;
    let offset = offset_of(text, error.span.start.line, error.span.start.col)?;
    let at = RonOutline::scan(&text[..offset.min(text.len())]);
    let path = match &error.code {
        E::NoSuchStructField { found, .. } => join(&at.container, found),
        E::MissingStructField { field, .. } | E::DuplicateStructField { field, .. } => {
            join(&at.container, field)
        }
        _ => match &at.pending {
            Some(key) => join(&at.container, key),
            None => at.container.clone(),
        },
    };
    (!path.is_empty()).then_some(path)
}

fn join(container: &str, field: &str) -> String {
    if container.is_empty() {
        field.to_string()
    } else {
        format!("{container}.{field}")
    }
}

/// 1-based (line, column) of the field at dotted `path` (`dlo.radius`, `obstacles[1]`) in
/// the source, or of its nearest written ancestor when it took its default.
pub(super) fn locate_field(text: &str, path: &str) -> Option<(usize, usize)> {
    let outline = RonOutline::scan(text);
    let mut wanted = path;
    loop {
        if let Some(&(_, offset)) = outline.places.iter().find(|(p, _)| p == wanted) {
            return Some(line_column(text, offset));
        }
        let cut = wanted.rfind(['.', '['])?;
        wanted = &wanted[..cut];
    }
}

fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The nesting of RON text up to its end: the dotted path of the innermost open struct, list
/// or tuple, the field whose value is being read there, and where every field and list item
/// starts. Strings and comments are skipped; the text need not be well formed.
#[derive(Default)]
struct RonOutline {
    container: String,
    pending: Option<String>,
    places: Vec<(String, usize)>,
}

struct Frame {
    path: String,
    list_index: Option<usize>,
    pending: Option<String>,
}

impl RonOutline {
    fn scan(text: &str) -> RonOutline {
        let bytes = text.as_bytes();
        let mut stack = vec![Frame {
            path: String::new(),
            list_index: None,
            pending: None,
        }];
        let mut places = Vec::new();
        // The identifier just read (start, end), until something other than blanks follows.
        let mut ident: Option<(usize, usize)> = None;
        // Where the value of the current list item starts (its variant name, if any).
        let mut item_start: Option<usize> = None;
        let mut i = 0;
        while i < bytes.len() {
            let c = bytes[i];
            match c {
                b'/' if bytes.get(i + 1) == Some(&b'/') => {
                    i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                    continue;
                }
                b'/' if bytes.get(i + 1) == Some(&b'*') => {
                    i = text[i + 2..]
                        .find("*/")
                        .map_or(bytes.len(), |n| i + 2 + n + 2);
                    continue;
                }
                b'"' => {
                    i += 1;
                    while i < bytes.len() && bytes[i] != b'"' {
                        i += if bytes[i] == b'\\' { 2 } else { 1 };
                    }
                    ident = None;
                }
                c if c.is_ascii_whitespace() => {}
                c if c.is_ascii_alphabetic() || c == b'_' => {
                    let start = i;
                    while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_')
                    {
                        i += 1;
                    }
                    let top = stack.last().expect("root frame");
                    if top.list_index.is_some() && top.pending.is_none() && item_start.is_none() {
                        item_start = Some(start);
                    }
                    ident = Some((start, i));
                    continue;
                }
                b':' => {
                    let top = stack.last_mut().expect("root frame");
                    if let Some((start, end)) = ident.take() {
                        let key = text[start..end].to_string();
                        places.push((join(&top.path, &key), start));
                        top.pending = Some(key);
                    }
                }
                b'(' | b'[' | b'{' => {
                    let top = stack.last_mut().expect("root frame");
                    let path = if let Some(key) = top.pending.take() {
                        join(&top.path, &key)
                    } else if let Some(index) = top.list_index {
                        let path = format!("{}[{index}]", top.path);
                        places.push((path.clone(), item_start.take().unwrap_or(i)));
                        path
                    } else {
                        top.path.clone()
                    };
                    stack.push(Frame {
                        path,
                        list_index: (c == b'[').then_some(0),
                        pending: None,
                    });
                    ident = None;
                    item_start = None;
                }
                b')' | b']' | b'}' => {
                    if stack.len() > 1 {
                        stack.pop();
                    }
                    ident = None;
                }
                b',' => {
                    let top = stack.last_mut().expect("root frame");
                    top.pending = None;
                    if let Some(index) = &mut top.list_index {
                        *index += 1;
                    }
                    ident = None;
                    item_start = None;
                }
                _ => ident = None,
            }
            i += 1;
        }
        let top = stack.pop().expect("root frame");
        RonOutline {
            container: top.path,
            pending: top.pending,
            places,
        }
    }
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
