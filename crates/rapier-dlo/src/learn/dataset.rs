//! Data set files: what offline learning reads.
//!
//! Owns the dataset format: a CSV file readable as-is by pandas or NumPy, one row per sample,
//! with the columns of [`Layout::csv_header`] (`t`, the gripper poses `g1_x ..`, the commands
//! `u1_vx ..`, the feature positions `x1_x .. xm_z`, their velocities `x1dot_x .. xmdot_z`,
//! `episode`), plus a RON sidecar `<file>.meta.ron` with what a trainer needs (m, l, n, the
//! grippers, the sample period) and where the data came from: a simulated rope and its
//! collection settings, or an external source described in words. Collecting data in
//! simulation is the collection layer's job ([`crate::collect`]).
//!
//! A data set from elsewhere (another simulator, a real robot) needs only the CSV and a
//! sidecar such as
//!
//! ```text
//! (meta: (format_version: 3, m: 10, l: 3, n: 12, grippers: [SixDof, SixDof],
//!         sample_period: 0.1, episodes: 1, source: External(description: "lab rope, mocap")))
//! ```
//!
//! without the `csv` check that files written by [`Dataset::save`] carry.

use super::layout::{FEATURE_DIM, GripperKind, Layout};
use crate::common::fs::{WriteError, write_atomically};
use crate::scene::{CollectSpec, DloSpec, Provenance};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The largest feature count a data set may declare: checked before anything is allocated.
pub const MAX_FEATURES: usize = 1_000;

/// The largest number of grippers a data set may declare.
pub const MAX_GRIPPERS: usize = 16;

/// Version of the dataset metadata format. Version 2 files (one translating gripper, columns
/// `r_x .. rdot_z`) are still read.
pub const DATASET_FORMAT_VERSION: u32 = 3;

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
/// Hand-written sidecars of external data may leave the check out.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Sidecar {
    meta: DatasetMeta,
    #[serde(default)]
    csv: Option<CsvCheck>,
}

/// A version 2 sidecar: one translating gripper, always simulated.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SidecarV2 {
    meta: MetaV2,
    csv: CsvCheck,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MetaV2 {
    format_version: u32,
    m: usize,
    l: usize,
    n: usize,
    sample_period: f32,
    seed: u64,
    episodes: usize,
    dlo: DloSpec,
    collect: CollectSpec,
    #[serde(default)]
    provenance: Option<Provenance>,
    #[serde(default)]
    dropped_episodes: Vec<DroppedEpisode>,
}

impl MetaV2 {
    fn upgrade(self) -> DatasetMeta {
        DatasetMeta {
            format_version: self.format_version,
            m: self.m,
            l: self.l,
            n: self.n,
            grippers: vec![GripperKind::Translating],
            sample_period: self.sample_period,
            episodes: self.episodes,
            source: DataSource::Simulated {
                dlo: self.dlo,
                collect: self.collect,
                seed: self.seed,
                provenance: self.provenance,
            },
            dropped_episodes: self.dropped_episodes,
        }
    }
}

/// The CSV header of a version 2 file.
fn header_v2(m: usize) -> String {
    Layout::paper(m).csv_header().replacen(
        "g1_x,g1_y,g1_z,u1_vx,u1_vy,u1_vz",
        "r_x,r_y,r_z,rdot_x,rdot_y,rdot_z",
        1,
    )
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

/// Where a data set came from.
// One per data set: the size of the simulated variant costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum DataSource {
    /// Collected in this library's simulation.
    Simulated {
        /// The DLO the data was collected on.
        dlo: DloSpec,
        /// The collection settings.
        collect: CollectSpec,
        /// Seed the targets were drawn from.
        seed: u64,
        /// The rope, features and dimensions the data came from; `None` for files written
        /// before provenance was recorded, which cannot be checked.
        #[serde(default)]
        provenance: Option<Provenance>,
    },
    /// Made elsewhere: another simulator, a real robot. Its rope cannot be checked.
    External {
        /// What the data is, in words.
        description: String,
    },
}

/// What a trainer needs to know about a data set.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DatasetMeta {
    /// [`DATASET_FORMAT_VERSION`].
    pub format_version: u32,
    /// Number of features.
    pub m: usize,
    /// Dimension of a feature (3).
    pub l: usize,
    /// Dimension of the command: the sum of the grippers' command dimensions.
    pub n: usize,
    /// The grippers, in command order.
    pub grippers: Vec<GripperKind>,
    /// Time between samples, s.
    pub sample_period: f32,
    /// Number of episodes.
    pub episodes: usize,
    /// Where the data came from.
    pub source: DataSource,
    /// Episodes left out because the physics failed in them (a non-finite state or a broken
    /// invariant), with the reason: the data hold only episodes that kept every invariant.
    #[serde(default)]
    pub dropped_episodes: Vec<DroppedEpisode>,
}

impl DatasetMeta {
    /// The features and grippers of a sample.
    pub fn layout(&self) -> Layout {
        Layout::new(self.m, self.grippers.clone())
    }

    /// The rope, features and dimensions of simulated data, when recorded.
    pub fn provenance(&self) -> Option<&Provenance> {
        match &self.source {
            DataSource::Simulated { provenance, .. } => provenance.as_ref(),
            DataSource::External { .. } => None,
        }
    }

    /// Metadata of external data with `layout`, sampled every `sample_period` seconds.
    pub fn external(layout: &Layout, sample_period: f32, description: &str) -> DatasetMeta {
        DatasetMeta {
            format_version: DATASET_FORMAT_VERSION,
            m: layout.m,
            l: FEATURE_DIM,
            n: layout.n(),
            grippers: layout.grippers.clone(),
            sample_period,
            episodes: 1,
            source: DataSource::External {
                description: description.to_string(),
            },
            dropped_episodes: Vec::new(),
        }
    }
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
    /// Gripper poses, [`Layout::pose_dim`] per row (positions, and quaternions of rotating
    /// grippers).
    pub r: Vec<f32>,
    /// Gripper commands, `n` per row.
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

    /// Gripper command of row `i`.
    pub fn command(&self, i: usize) -> &[f32] {
        let n = self.meta.n;
        &self.rdot[i * n..(i + 1) * n]
    }

    /// Gripper poses of row `i`.
    pub fn poses(&self, i: usize) -> &[f32] {
        let p = self.pose_dim();
        &self.r[i * p..(i + 1) * p]
    }

    /// Pose components per row.
    pub fn pose_dim(&self) -> usize {
        crate::common::gripper_kinds::pose_dim(&self.meta.grippers)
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
            if s.meta.grippers != first.meta.grippers {
                return Err(DatasetError::Mismatch(format!(
                    "grippers {:?} and {:?}",
                    first.meta.grippers, s.meta.grippers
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
        let Some(first) = sets.first().map(|s| s.meta.provenance()) else {
            return Ok(Vec::new());
        };
        let mut sources: Vec<Provenance> = Vec::new();
        for (i, s) in sets.iter().enumerate() {
            let this = s.meta.provenance();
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
        let mut text = self.meta.layout().csv_header();
        text.push('\n');
        for i in 0..self.len() {
            // `{}` prints the shortest text that reads back to the same f32: files round-trip
            // bit for bit.
            let _ = write!(text, "{}", self.t[i]);
            for v in self
                .poses(i)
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
            csv: Some(CsvCheck::of(&text, self.len())),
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
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        // Version 2 files keep their header (`r_x .. rdot_z` for the gripper columns).
        let (meta, check, legacy) = match options.from_str::<Sidecar>(&meta_text) {
            Ok(Sidecar { meta, csv }) => (meta, csv, false),
            Err(e) => match options.from_str::<SidecarV2>(&meta_text) {
                Ok(old) if old.meta.format_version == 2 => {
                    if old.meta.n != 3 {
                        return Err(DatasetError::Meta {
                            file: meta_path,
                            message: format!(
                                "n = {}: format version 2 data sets hold one translating gripper (n = 3)",
                                old.meta.n
                            ),
                        });
                    }
                    (old.meta.upgrade(), Some(old.csv), true)
                }
                _ => {
                    return Err(DatasetError::Meta {
                        file: meta_path.clone(),
                        message: format!(
                            "{e} (sidecars of format version {DATASET_FORMAT_VERSION} hold `meta` \
                             and, for files this library wrote, `csv`; version 1 ones cannot be \
                             checked against their CSV: collect again)"
                        ),
                    });
                }
            },
        };
        if !legacy && meta.format_version != DATASET_FORMAT_VERSION {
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
        if meta.l != FEATURE_DIM {
            return Err(meta_error(format!(
                "l = {}: features are points in space (l = 3)",
                meta.l
            )));
        }
        if meta.grippers.is_empty() || meta.grippers.len() > MAX_GRIPPERS {
            return Err(meta_error(format!(
                "grippers: {} listed, a data set has 1 to {MAX_GRIPPERS}",
                meta.grippers.len()
            )));
        }
        let layout = meta.layout();
        if layout.n() != meta.n {
            return Err(meta_error(format!(
                "n = {}, but the grippers {:?} command {} components",
                meta.n,
                meta.grippers,
                layout.n()
            )));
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
        let expected = if legacy {
            header_v2(meta.m)
        } else {
            layout.csv_header()
        };
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        if header.trim() != expected {
            return Err(row_error(
                1,
                header_mismatch(header.trim(), &expected, &meta),
            ));
        }
        let columns = expected.split(',').count();
        let d = meta.m * meta.l;
        let (p, n) = (layout.pose_dim(), meta.n);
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
            let rest = &values[1..];
            data.r.extend_from_slice(&rest[..p]);
            data.rdot.extend_from_slice(&rest[p..p + n]);
            let rest = &rest[p + n..];
            data.x.extend_from_slice(&rest[..d]);
            data.xdot.extend_from_slice(&rest[d..2 * d]);
            let episode = rest[2 * d];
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
        if let Some(check) = check
            && found != check
        {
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

/// Which column of a CSV header differs from the one its sidecar implies.
fn header_mismatch(found: &str, expected: &str, meta: &DatasetMeta) -> String {
    let dims = format!(
        "m = {} and grippers {:?} from the metadata",
        meta.m, meta.grippers
    );
    let (f, e): (Vec<&str>, Vec<&str>) =
        (found.split(',').collect(), expected.split(',').collect());
    match f.iter().zip(&e).position(|(a, b)| a.trim() != *b) {
        Some(c) => format!(
            "header column {} is `{}`, but {dims} make it `{}`; expected `{expected}`",
            c + 1,
            f[c].trim(),
            e[c]
        ),
        None => format!(
            "header has {} columns, but {dims} make {}; expected `{expected}`",
            f.len(),
            e.len()
        ),
    }
}
