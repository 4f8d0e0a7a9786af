//! The benchmark's files: every run in `runs.csv`, the cells in `summary.json`, and figures of
//! success rate and time to goal. Summaries are a pure function of the runs, so merged shards
//! summarise exactly as one run would.

use super::{BenchmarkError, RunRecord};
use crate::plot::{Mark, Panel, Series, draw_grid};
use rapier_dlo::common::fs::write_atomically;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const HEADER: &str = "index,controller,variant,task,target,success,time_to_goal_s,final_error_m,\
rms_tracking_error_m,rms_model_error,step_us,steps,sim_seconds,lost,blow_up";

/// One controller on one variant and task kind: a cell of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cell {
    /// The controller.
    pub controller: String,
    /// The variant.
    pub variant: String,
    /// `fixed_target`, `shape` or `path`.
    pub task: String,
    /// Runs in the cell.
    pub runs: usize,
    /// Fraction of runs that succeeded.
    pub success_rate: f64,
    /// Median time to goal, failures counted as never (`null` when half or more failed).
    pub median_time_s: Option<f64>,
    /// 90th percentile of the time to goal, likewise (`null` when over 10% failed).
    pub p90_time_s: Option<f64>,
    /// Median distance from the goal at the end.
    pub median_final_error_m: f64,
    /// Median RMS tracking error (paths).
    pub median_rms_tracking_error_m: Option<f64>,
    /// RMS over the cell's runs of the model error `||e_w||`, m/s (controllers with a model).
    pub rms_model_error: Option<f64>,
    /// Mean controller call, microseconds.
    pub step_us: f64,
    /// Runs stopped by a physics failure (non-finite state or broken invariant).
    pub blow_ups: usize,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Controllers in run order.
    pub controllers: Vec<String>,
    /// Variants in run order.
    pub variants: Vec<String>,
    /// One cell per controller, variant and task kind.
    pub cells: Vec<Cell>,
}

fn first_seen<'a>(items: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for i in items {
        if !out.iter().any(|o| o == i) {
            out.push(i.to_string());
        }
    }
    out
}

/// The value at quantile `q` of `sorted` (nearest rank), `None` if it is a failure (infinite).
fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    Some(sorted[rank - 1]).filter(|v| v.is_finite())
}

fn median(mut values: Vec<f64>) -> Option<f64> {
    values.sort_by(f64::total_cmp);
    quantile(&values, 0.5)
}

/// The cells of `records` (in run-list order).
pub fn summarise(records: &[RunRecord]) -> Summary {
    let controllers = first_seen(records.iter().map(|r| r.controller.as_str()));
    let variants = first_seen(records.iter().map(|r| r.variant.as_str()));
    let mut cells = Vec::new();
    for task in ["fixed_target", "shape", "path"] {
        for v in &variants {
            for c in &controllers {
                let runs: Vec<&RunRecord> = records
                    .iter()
                    .filter(|r| &r.controller == c && &r.variant == v && r.task == task)
                    .collect();
                if runs.is_empty() {
                    continue;
                }
                let n = runs.len();
                let mut times: Vec<f64> = runs
                    .iter()
                    .map(|r| match (r.success, r.time_to_goal_s) {
                        (true, Some(t)) => t,
                        _ => f64::INFINITY,
                    })
                    .collect();
                times.sort_by(f64::total_cmp);
                let model: Vec<f64> = runs.iter().filter_map(|r| r.rms_model_error).collect();
                let is_fixed = task != "path";
                cells.push(Cell {
                    controller: c.clone(),
                    variant: v.clone(),
                    task: task.into(),
                    runs: n,
                    success_rate: runs.iter().filter(|r| r.success).count() as f64 / n as f64,
                    median_time_s: if is_fixed {
                        quantile(&times, 0.5)
                    } else {
                        None
                    },
                    p90_time_s: if is_fixed {
                        quantile(&times, 0.9)
                    } else {
                        None
                    },
                    median_final_error_m: median(runs.iter().map(|r| r.final_error_m).collect())
                        .unwrap_or(f64::NAN),
                    median_rms_tracking_error_m: median(
                        runs.iter().filter_map(|r| r.rms_tracking_error_m).collect(),
                    ),
                    rms_model_error: (!model.is_empty()).then(|| {
                        (model.iter().map(|e| e * e).sum::<f64>() / model.len() as f64).sqrt()
                    }),
                    step_us: runs.iter().map(|r| r.step_us).sum::<f64>() / n as f64,
                    blow_ups: runs.iter().filter(|r| r.blow_up.is_some()).count(),
                });
            }
        }
    }
    Summary {
        controllers,
        variants,
        cells,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// `runs.csv` text: one row per run; numbers print as the shortest text that reads back to the
/// same value, so merging shards loses nothing.
fn runs_csv(records: &[RunRecord]) -> String {
    let mut text = format!("{HEADER}\n");
    for r in records {
        let blow_up = r.blow_up.as_deref().unwrap_or("").replace([',', '\n'], ";");
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.index,
            r.controller,
            r.variant,
            r.task,
            r.target,
            r.success,
            opt(r.time_to_goal_s),
            r.final_error_m,
            opt(r.rms_tracking_error_m),
            opt(r.rms_model_error),
            r.step_us,
            r.steps,
            r.sim_seconds,
            r.lost,
            blow_up
        );
    }
    text
}

/// Reads a `runs.csv`.
///
/// # Errors
/// [`BenchmarkError::Runs`] naming the file, line and column that is wrong.
pub fn read_runs(path: &Path) -> Result<Vec<RunRecord>, BenchmarkError> {
    let bad = |line: usize, message: String| BenchmarkError::Runs {
        file: path.to_path_buf(),
        line,
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(0, e.to_string()))?;
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some(HEADER) {
        return Err(bad(1, format!("the header must be `{HEADER}`")));
    }
    let names: Vec<&str> = HEADER.split(',').collect();
    let mut records = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let n = k + 2;
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != names.len() {
            return Err(bad(
                n,
                format!("{} columns, expected {}", f.len(), names.len()),
            ));
        }
        let num = |c: usize| -> Result<f64, BenchmarkError> {
            f[c].parse::<f64>().map_err(|_| {
                bad(
                    n,
                    format!("column `{}`: `{}` is not a number", names[c], f[c]),
                )
            })
        };
        let maybe = |c: usize| -> Result<Option<f64>, BenchmarkError> {
            if f[c].is_empty() {
                Ok(None)
            } else {
                num(c).map(Some)
            }
        };
        let int = |c: usize| -> Result<usize, BenchmarkError> {
            f[c].parse::<usize>().map_err(|_| {
                bad(
                    n,
                    format!("column `{}`: `{}` is not a count", names[c], f[c]),
                )
            })
        };
        records.push(RunRecord {
            index: int(0)?,
            controller: f[1].into(),
            variant: f[2].into(),
            task: f[3].into(),
            target: f[4].into(),
            success: f[5]
                .parse()
                .map_err(|_| bad(n, format!("column `success`: `{}` is not true/false", f[5])))?,
            time_to_goal_s: maybe(6)?,
            final_error_m: num(7)?,
            rms_tracking_error_m: maybe(8)?,
            rms_model_error: maybe(9)?,
            step_us: num(10)?,
            steps: int(11)?,
            sim_seconds: num(12)?,
            lost: f[13]
                .parse()
                .map_err(|_| bad(n, format!("column `lost`: `{}` is not true/false", f[13])))?,
            blow_up: (!f[14].is_empty()).then(|| f[14].to_string()),
        });
    }
    Ok(records)
}

/// The runs of several shard directories (their `runs.csv`), in run-list order.
///
/// # Errors
/// [`BenchmarkError::Runs`] for an unreadable file or a run index that appears twice.
pub fn merge(dirs: &[PathBuf]) -> Result<Vec<RunRecord>, BenchmarkError> {
    let mut all = Vec::new();
    for dir in dirs {
        all.extend(read_runs(&dir.join("runs.csv"))?);
    }
    all.sort_by_key(|r| r.index);
    if let Some(w) = all.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(BenchmarkError::Runs {
            file: dirs.first().cloned().unwrap_or_default(),
            line: 0,
            message: format!("run {} appears in two shards", w[0].index),
        });
    }
    Ok(all)
}

const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Writes `runs.csv`, `summary.json`, `success_rate.png` and `time_to_goal.png` into `dir`;
/// returns the files. Every file is written whole or not at all.
///
/// # Errors
/// [`BenchmarkError::Write`] or [`BenchmarkError::Plot`] naming the file.
pub fn write_outputs(dir: &Path, records: &[RunRecord]) -> Result<Vec<PathBuf>, BenchmarkError> {
    let summary = summarise(records);
    let mut files = Vec::new();
    let path = dir.join("runs.csv");
    write_atomically(&path, runs_csv(records).as_bytes())?;
    files.push(path);
    let path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    write_atomically(&path, json.as_bytes())?;
    files.push(path);
    for (file, label, value) in [
        (
            "success_rate.png",
            "success rate",
            (|c: &Cell| Some(c.success_rate)) as fn(&Cell) -> Option<f64>,
        ),
        ("time_to_goal.png", "median time to goal [s]", |c: &Cell| {
            c.median_time_s
        }),
    ] {
        let panels: Vec<Panel> = summary
            .variants
            .iter()
            .enumerate()
            .map(|(vi, v)| Panel {
                title: v.clone(),
                x_label: "controller".into(),
                y_label: label.into(),
                series: summary
                    .controllers
                    .iter()
                    .enumerate()
                    .map(|(ci, c)| {
                        let points = summary
                            .cells
                            .iter()
                            .filter(|cell| {
                                &cell.controller == c && &cell.variant == v && cell.task != "path"
                            })
                            .filter_map(|cell| value(cell).map(|y| ((ci + 1) as f64, y)))
                            .collect();
                        let name = if vi == 0 { c.as_str() } else { "" };
                        Series::line(name, PALETTE[ci % PALETTE.len()], points)
                            .with_mark(Mark::BigDots)
                    })
                    .collect(),
                equal_aspect: false,
                log_x: false,
                log_y: false,
            })
            .collect();
        let path = dir.join(file);
        let tmp = dir.join(format!(".tmp{}-{file}", std::process::id()));
        draw_grid(
            &tmp,
            &format!("Unknown-DLO benchmark: {label}"),
            &panels,
            4,
            (420, 320),
        )?;
        std::fs::rename(&tmp, &path).map_err(|source| rapier_dlo::common::fs::WriteError {
            file: path.clone(),
            source,
        })?;
        files.push(path);
    }
    Ok(files)
}
