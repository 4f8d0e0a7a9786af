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

//! The module holds the in-memory set; [`file`](mod@file) its files (the CSV and its sidecar, older
//! versions included) and `csv` the row reader.

mod csv;
pub mod file;

use super::layout::{FEATURE_DIM, GripperKind, Layout};
use crate::common::fs::WriteError;
use crate::scene::{CollectSpec, DloSpec, Provenance};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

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
    /// Samples over which a gripper stalled, the rope taut (at the gripper's force limit, or
    /// its grasp slipping): their gripper velocity is the motion the gripper achieved, not its
    /// command. Left out when zero.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub taut_samples: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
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
            taut_samples: 0,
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
}
