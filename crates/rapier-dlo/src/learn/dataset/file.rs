//! A data set's files: the CSV and its RON sidecar `<file>.meta.ron` (see [the module
//! above](super)), written atomically and read back with every field checked; version 2 files
//! (one translating gripper) still load.

use super::csv::{header_mismatch, read_rows};
use super::{
    DATASET_FORMAT_VERSION, DataSource, Dataset, DatasetError, DatasetMeta, DroppedEpisode,
};
use super::{MAX_FEATURES, MAX_GRIPPERS};
use crate::common::fs::write_atomically;
use crate::learn::layout::{FEATURE_DIM, GripperKind, Layout};
use crate::scene::{CollectSpec, DloSpec, Provenance};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
            taut_samples: 0,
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

impl Dataset {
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
        let (meta, check, legacy) = read_sidecar(&meta_path)?;
        check_meta(&meta, &meta_path)?;
        let text = std::fs::read_to_string(path).map_err(|source| DatasetError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let expected = if legacy {
            header_v2(meta.m)
        } else {
            meta.layout().csv_header()
        };
        let header = text.lines().next().unwrap_or("").trim();
        if header != expected {
            return Err(DatasetError::Row {
                file: path.to_path_buf(),
                line: 1,
                message: header_mismatch(header, &expected, &meta),
            });
        }
        let mut data = Dataset::empty(meta);
        read_rows(path, &text, &expected, &mut data)?;
        if let Some(check) = check {
            check_belongs(check, &text, path, &meta_path)?;
        }
        Ok(data)
    }
}

/// The sidecar's metadata, its CSV check (if it has one), and whether it is of format version 2.
fn read_sidecar(meta_path: &Path) -> Result<(DatasetMeta, Option<CsvCheck>, bool), DatasetError> {
    let meta_text = std::fs::read_to_string(meta_path).map_err(|source| DatasetError::Io {
        file: meta_path.to_path_buf(),
        source,
    })?;
    let meta_error = |message: String| DatasetError::Meta {
        file: meta_path.to_path_buf(),
        message,
    };
    let options =
        ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
    // Version 2 files keep their header (`r_x .. rdot_z` for the gripper columns).
    match options.from_str::<Sidecar>(&meta_text) {
        Ok(Sidecar { meta, csv }) if meta.format_version == DATASET_FORMAT_VERSION => {
            Ok((meta, csv, false))
        }
        Ok(Sidecar { meta, .. }) => Err(meta_error(format!(
            "format version {} is not supported (expected {DATASET_FORMAT_VERSION})",
            meta.format_version
        ))),
        Err(e) => match options.from_str::<SidecarV2>(&meta_text) {
            Ok(old) if old.meta.format_version == 2 => {
                if old.meta.n != 3 {
                    return Err(meta_error(format!(
                        "n = {}: format version 2 data sets hold one translating gripper (n = 3)",
                        old.meta.n
                    )));
                }
                Ok((old.meta.upgrade(), Some(old.csv), true))
            }
            _ => Err(meta_error(format!(
                "{e} (sidecars of format version {DATASET_FORMAT_VERSION} hold `meta` \
                 and, for files this library wrote, `csv`; version 1 ones cannot be \
                 checked against their CSV: collect again)"
            ))),
        },
    }
}

/// The metadata's dimensions are within the documented bounds and agree with each other.
fn check_meta(meta: &DatasetMeta, meta_path: &Path) -> Result<(), DatasetError> {
    let refuse = |message: String| {
        Err(DatasetError::Meta {
            file: meta_path.to_path_buf(),
            message,
        })
    };
    if meta.m == 0 || meta.m > MAX_FEATURES {
        return refuse(format!(
            "m = {}: a data set holds 1 to {MAX_FEATURES} features",
            meta.m
        ));
    }
    if !(meta.sample_period.is_finite() && meta.sample_period >= 1e-6) {
        return refuse(format!(
            "sample_period = {} s: must be a finite number of at least 1e-6 s",
            meta.sample_period
        ));
    }
    if meta.l != FEATURE_DIM {
        return refuse(format!(
            "l = {}: features are points in space (l = 3)",
            meta.l
        ));
    }
    if meta.grippers.is_empty() || meta.grippers.len() > MAX_GRIPPERS {
        return refuse(format!(
            "grippers: {} listed, a data set has 1 to {MAX_GRIPPERS}",
            meta.grippers.len()
        ));
    }
    let layout = meta.layout();
    if layout.n() != meta.n {
        return refuse(format!(
            "n = {}, but the grippers {:?} command {} components",
            meta.n,
            meta.grippers,
            layout.n()
        ));
    }
    Ok(())
}

/// The CSV is the one its sidecar was written with: same row count and hash.
fn check_belongs(
    check: CsvCheck,
    text: &str,
    path: &Path,
    meta_path: &Path,
) -> Result<(), DatasetError> {
    let rows = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .count();
    let found = CsvCheck::of(text, rows);
    if found == check {
        return Ok(());
    }
    Err(DatasetError::Meta {
        file: meta_path.to_path_buf(),
        message: format!(
            "does not belong to {}: it records {} rows (hash {:016x}), the file has {} (hash {:016x}); \
             the pair was torn (e.g. a crash while saving)",
            path.display(),
            check.rows,
            check.fnv1a,
            found.rows,
            found.fnv1a
        ),
    })
}
