//! Data set files: what offline learning reads.
//!
//! Owns the dataset format: a CSV file readable as-is by pandas or NumPy
//! (`t, r_x, r_y, r_z, rdot_x, rdot_y, rdot_z, x1_x, ..., xm_z, x1dot_x, ..., xmdot_z, episode`)
//! plus a RON sidecar `<file>.meta.ron` with what a trainer needs (m, l, n, sample period) and
//! where the data came from (the DLO and the collection settings). Collecting data in simulation
//! is the experiments layer's job ([`crate::experiments::collect`]).

use crate::common::fs::{WriteError, write_atomically};
use crate::scene::{CollectSpec, DloSpec, Provenance};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The largest feature count a data set may declare: checked before anything is allocated.
pub const MAX_FEATURES: usize = 1_000;

/// Version of the dataset metadata format.
pub const DATASET_FORMAT_VERSION: u32 = 2;

/// An error while collecting, reading or writing a data set.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// A file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The metadata sidecar is malformed.
    #[error("{file}: {message}")]
    Meta {
        /// The sidecar file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A CSV line is malformed: wrong column count, a non-number, or a non-finite value.
    #[error("{file}:{line}: {message}")]
    Row {
        /// The CSV file.
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Data sets that cannot be used together (different m, l, n, sample period, or rope and
    /// features without `mix_ropes`).
    #[error("data sets do not match: {0}")]
    Mismatch(String),
}

impl From<WriteError> for DatasetError {
    fn from(e: WriteError) -> Self {
        DatasetError::Io {
            file: e.file,
            source: e.source,
        }
    }
}

/// The sidecar file: the metadata, and what ties it to its CSV (so a crash between the two
/// renames of [`Dataset::save`] cannot leave a new CSV beside an old sidecar that loads).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    meta: DatasetMeta,
    csv: CsvCheck,
}

/// The CSV a sidecar belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CsvCheck {
    /// Data rows (the header not counted).
    rows: usize,
    /// FNV-1a hash of the CSV's bytes.
    fnv1a: u64,
}

impl CsvCheck {
    fn of(text: &str, rows: usize) -> CsvCheck {
        CsvCheck {
            rows,
            fnv1a: crate::common::hash::fnv1a(text.as_bytes()),
        }
    }
}

/// What a trainer needs to know about a data set.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DatasetMeta {
    /// [`DATASET_FORMAT_VERSION`].
    pub format_version: u32,
    /// Number of features.
    pub m: usize,
    /// Dimension of a feature.
    pub l: usize,
    /// Dimension of the command.
    pub n: usize,
    /// Time between samples, s.
    pub sample_period: f32,
    /// Seed the targets were drawn from.
    pub seed: u64,
    /// Number of episodes.
    pub episodes: usize,
    /// The DLO the data was collected on.
    pub dlo: DloSpec,
    /// The collection settings.
    pub collect: CollectSpec,
    /// The rope, features and dimensions the data came from; `None` for files written before
    /// provenance was recorded (or made elsewhere), which cannot be checked.
    #[serde(default)]
    pub provenance: Option<Provenance>,
    /// Episodes left out because the physics failed in them (a non-finite state or a broken
    /// invariant), with the reason: the data hold only episodes that kept every invariant.
    #[serde(default)]
    pub dropped_episodes: Vec<DroppedEpisode>,
}

/// An episode a collection left out, and why.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DroppedEpisode {
    /// The episode index.
    pub episode: usize,
    /// The physics failure that ended it.
    pub reason: String,
}

/// A data set in memory, one row per sample, columns as flat arrays.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// Metadata.
    pub meta: DatasetMeta,
    /// Time within the episode, s.
    pub t: Vec<f32>,
    /// Episode index of each row.
    pub episode: Vec<u32>,
    /// Gripper positions, `n` per row.
    pub r: Vec<f32>,
    /// Gripper velocities, `n` per row.
    pub rdot: Vec<f32>,
    /// Feature positions, `m * l` per row.
    pub x: Vec<f32>,
    /// Feature velocities, `m * l` per row.
    pub xdot: Vec<f32>,
}

impl Dataset {
    /// A data set with no samples yet.
    pub fn empty(meta: DatasetMeta) -> Self {
        Dataset {
            meta,
            t: Vec::new(),
            episode: Vec::new(),
            r: Vec::new(),
            rdot: Vec::new(),
            x: Vec::new(),
            xdot: Vec::new(),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Shape (all feature positions) of row `i`.
    pub fn shape(&self, i: usize) -> &[f32] {
        let d = self.meta.m * self.meta.l;
        &self.x[i * d..(i + 1) * d]
    }

    /// Feature velocities of row `i`.
    pub fn shape_velocity(&self, i: usize) -> &[f32] {
        let d = self.meta.m * self.meta.l;
        &self.xdot[i * d..(i + 1) * d]
    }

    /// Gripper velocity of row `i`.
    pub fn command(&self, i: usize) -> &[f32] {
        let n = self.meta.n;
        &self.rdot[i * n..(i + 1) * n]
    }

    /// Simulated seconds of data.
    pub fn seconds(&self) -> f64 {
        self.len() as f64 * self.meta.sample_period as f64
    }

    /// Checks that data sets can be trained on together; returns the shared (m, l, n).
    ///
    /// # Errors
    /// [`DatasetError::Mismatch`] saying which dimension or period differs.
    pub fn check_compatible(sets: &[&Dataset]) -> Result<(usize, usize, usize), DatasetError> {
        let first = sets
            .first()
            .ok_or_else(|| DatasetError::Mismatch("no data set given".into()))?;
        let dims = (first.meta.m, first.meta.l, first.meta.n);
        if dims.0 == 0 || dims.1 == 0 || dims.2 == 0 {
            return Err(DatasetError::Mismatch(format!(
                "(m, l, n) = {dims:?}: every dimension must be at least 1"
            )));
        }
        for s in sets {
            let other = (s.meta.m, s.meta.l, s.meta.n);
            if other != dims {
                return Err(DatasetError::Mismatch(format!(
                    "(m, l, n) = {dims:?} and {other:?}"
                )));
            }
            if (s.meta.sample_period - first.meta.sample_period).abs() > 1e-6 {
                return Err(DatasetError::Mismatch(format!(
                    "sample periods {} s and {} s",
                    first.meta.sample_period, s.meta.sample_period
                )));
            }
        }
        Ok(dims)
    }

    /// The distinct provenances of `sets`, in order of first appearance (none known: empty).
    ///
    /// # Errors
    /// Unless `mix_ropes`, [`DatasetError::Mismatch`] when two sets come from different ropes
    /// or feature layouts, or one set's provenance is unknown and another's is not.
    pub fn sources(sets: &[&Dataset], mix_ropes: bool) -> Result<Vec<Provenance>, DatasetError> {
        let Some(first) = sets.first().map(|s| &s.meta.provenance) else {
            return Ok(Vec::new());
        };
        let mut sources: Vec<Provenance> = Vec::new();
        for (i, s) in sets.iter().enumerate() {
            let this = &s.meta.provenance;
            if !mix_ropes && this != first {
                let what = match (first, this) {
                    (Some(a), Some(b)) => a.difference(b).unwrap_or_default(),
                    _ => "the provenance (one is unknown)".into(),
                };
                return Err(DatasetError::Mismatch(format!(
                    "data set {} differs from data set 1 in {what}; set `training.mix_ropes` \
                     to train on both",
                    i + 1
                )));
            }
            if let Some(p) = this
                && !sources.contains(p)
            {
                sources.push(p.clone());
            }
        }
        Ok(sources)
    }

    /// The CSV header.
    pub fn header(m: usize) -> String {
        let mut h = String::from("t,r_x,r_y,r_z,rdot_x,rdot_y,rdot_z");
        for suffix in ["", "dot"] {
            for i in 1..=m {
                for a in ["x", "y", "z"] {
                    let _ = write!(h, ",x{i}{suffix}_{a}");
                }
            }
        }
        h.push_str(",episode");
        h
    }

    /// Path of the metadata sidecar of a CSV file.
    pub fn meta_path(csv: &Path) -> PathBuf {
        let mut name = csv.as_os_str().to_owned();
        name.push(".meta.ron");
        PathBuf::from(name)
    }

    /// Writes `path` and its sidecar, each atomically (temporary file, fsync, rename). The
    /// sidecar records the CSV's row count and hash, which [`Dataset::load`] checks.
    ///
    /// # Errors
    /// [`DatasetError::Io`] naming the file that could not be written.
    pub fn save(&self, path: &Path) -> Result<(), DatasetError> {
        let d = self.meta.m * self.meta.l;
        let n = self.meta.n;
        let mut text = Dataset::header(self.meta.m);
        text.push('\n');
        for i in 0..self.len() {
            // `{}` prints the shortest text that reads back to the same f32: files round-trip
            // bit for bit.
            let _ = write!(text, "{}", self.t[i]);
            for v in self.r[i * n..(i + 1) * n]
                .iter()
                .chain(&self.rdot[i * n..(i + 1) * n])
                .chain(&self.x[i * d..(i + 1) * d])
                .chain(&self.xdot[i * d..(i + 1) * d])
            {
                let _ = write!(text, ",{v}");
            }
            let _ = writeln!(text, ",{}", self.episode[i]);
        }
        let sidecar = Sidecar {
            meta: self.meta.clone(),
            csv: CsvCheck::of(&text, self.len()),
        };
        let meta = ron::ser::to_string_pretty(&sidecar, ron::ser::PrettyConfig::default())
            .expect("metadata serialises");
        // CSV first: a crash between the renames leaves the new CSV beside the old sidecar,
        // whose check then refuses it.
        write_atomically(path, text.as_bytes())?;
        Ok(write_atomically(
            &Dataset::meta_path(path),
            meta.as_bytes(),
        )?)
    }

    /// Reads a data set and its sidecar, checking the header against the metadata, the column
    /// count of every row and that every value is finite.
    ///
    /// # Errors
    /// [`DatasetError::Io`], [`DatasetError::Meta`] for a malformed sidecar, and
    /// [`DatasetError::Row`] naming the line and column of a bad row.
    pub fn load(path: &Path) -> Result<Dataset, DatasetError> {
        let meta_path = Dataset::meta_path(path);
        let meta_text = std::fs::read_to_string(&meta_path).map_err(|source| DatasetError::Io {
            file: meta_path.clone(),
            source,
        })?;
        let Sidecar { meta, csv: check } =
            ron::from_str(&meta_text).map_err(|e| DatasetError::Meta {
                file: meta_path.clone(),
                message: format!(
                    "{e} (sidecars of format version {DATASET_FORMAT_VERSION} hold `meta` and `csv`; \
                     older ones cannot be checked against their CSV: collect again)"
                ),
            })?;
        if meta.format_version != DATASET_FORMAT_VERSION {
            return Err(DatasetError::Meta {
                file: meta_path,
                message: format!(
                    "format version {} is not supported (expected {DATASET_FORMAT_VERSION})",
                    meta.format_version
                ),
            });
        }
        let meta_error = |message: String| DatasetError::Meta {
            file: meta_path.clone(),
            message,
        };
        if meta.m == 0 || meta.m > MAX_FEATURES {
            return Err(meta_error(format!(
                "m = {}: a data set holds 1 to {MAX_FEATURES} features",
                meta.m
            )));
        }
        if !(meta.sample_period.is_finite() && meta.sample_period >= 1e-6) {
            return Err(meta_error(format!(
                "sample_period = {} s: must be a finite number of at least 1e-6 s",
                meta.sample_period
            )));
        }
        if meta.l != 3 || meta.n != 3 {
            return Err(DatasetError::Meta {
                file: meta_path,
                message: format!(
                    "l = {}, n = {}: CSV data sets hold 3-D features and commands",
                    meta.l, meta.n
                ),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| DatasetError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let row_error = |line: usize, message: String| DatasetError::Row {
            file: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        let expected = Dataset::header(meta.m);
        if header.trim() != expected {
            return Err(row_error(
                1,
                format!(
                    "header does not match m = {} from the metadata; expected `{expected}`",
                    meta.m
                ),
            ));
        }
        let columns = expected.split(',').count();
        let d = meta.m * meta.l;
        let mut data = Dataset::empty(meta);
        let mut values = Vec::with_capacity(columns);
        for (k, line) in lines.enumerate() {
            let line_no = k + 2;
            if line.trim().is_empty() {
                continue;
            }
            values.clear();
            for (c, field) in line.split(',').enumerate() {
                let v: f32 = field.trim().parse().map_err(|_| {
                    row_error(
                        line_no,
                        format!(
                            "column {} (`{}`): `{field}` is not a number",
                            c + 1,
                            column_name(&expected, c)
                        ),
                    )
                })?;
                if !v.is_finite() {
                    return Err(row_error(
                        line_no,
                        format!(
                            "column {} (`{}`) is not finite: {v}",
                            c + 1,
                            column_name(&expected, c)
                        ),
                    ));
                }
                values.push(v);
            }
            if values.len() != columns {
                return Err(row_error(
                    line_no,
                    format!("{} columns, expected {columns}", values.len()),
                ));
            }
            data.t.push(values[0]);
            data.r.extend_from_slice(&values[1..4]);
            data.rdot.extend_from_slice(&values[4..7]);
            data.x.extend_from_slice(&values[7..7 + d]);
            data.xdot.extend_from_slice(&values[7 + d..7 + 2 * d]);
            let episode = values[7 + 2 * d];
            if episode < 0.0 || episode.fract() != 0.0 || episode > u32::MAX as f32 {
                return Err(row_error(
                    line_no,
                    format!(
                        "column {columns} (`episode`): `{episode}` is not an episode number (a whole number >= 0)"
                    ),
                ));
            }
            data.episode.push(episode as u32);
        }
        let found = CsvCheck::of(
            &text,
            text.lines()
                .skip(1)
                .filter(|l| !l.trim().is_empty())
                .count(),
        );
        if found != check {
            return Err(DatasetError::Meta {
                file: meta_path.clone(),
                message: format!(
                    "does not belong to {}: it records {} rows (hash {:016x}), the file has {} (hash {:016x}); \
                     the pair was torn (e.g. a crash while saving)",
                    path.display(),
                    check.rows,
                    check.fnv1a,
                    found.rows,
                    found.fnv1a
                ),
            });
        }
        Ok(data)
    }
}

fn column_name(header: &str, c: usize) -> &str {
    header.split(',').nth(c).unwrap_or("?")
}
