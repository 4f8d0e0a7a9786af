//! The benchmark's files: every run in `runs.csv`, the cells and the paired comparisons in
//! `summary.json`. Summaries are a pure function of the runs, so merged shards summarise
//! exactly as one run would. Both files carry the revision and settings they came from
//! ([`RunInfo`]).
//!
//! Intervals are 95% percentile bootstraps over models and goals together
//! ([`crate::experiments::intervals::crossed_interval`]): a cell's figure depends on which
//! models were trained and which targets were drawn, and both are resampled.

use super::{BenchmarkError, ControllerKind, RunInfo, RunRecord, Runs, Shard};
use crate::common::fs::write_atomically;
use crate::experiments::intervals::{crossed_interval, mcnemar_exact, mean, median};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const HEADER: &str = "index,draw,controller,variant,task,target,success,time_to_goal_s,\
final_error_m,rms_tracking_error_m,rms_model_error,step_us,steps,sim_seconds,lost,stalled_s,\
ended_stalled,blow_up";

/// The first line of `runs.csv`: this, then the [`RunInfo`] as JSON.
const INFO_PREFIX: &str = "# rapier-dlo benchmark: ";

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
    /// Model draws in the cell (1 for a controller without a model on a rope seen exactly).
    pub draws: usize,
    /// Goals in the cell.
    pub goals: usize,
    /// Fraction of runs that succeeded.
    pub success_rate: f64,
    /// Its 95% interval over models and goals.
    pub success_rate_interval: [f64; 2],
    /// The success rate of each model draw: the spread across models.
    pub success_rate_by_draw: Vec<f64>,
    /// Median time to goal, failures counted as never (`null` when half or more failed).
    pub median_time_s: Option<f64>,
    /// Its 95% interval (`null` ends: half or more of a resample failed).
    pub median_time_interval_s: [Option<f64>; 2],
    /// 90th percentile of the time to goal, likewise (`null` when over 10% failed).
    pub p90_time_s: Option<f64>,
    /// Median distance from the goal at the end.
    pub median_final_error_m: f64,
    /// Its 95% interval.
    pub median_final_error_interval_m: [f64; 2],
    /// Median RMS tracking error (paths).
    pub median_rms_tracking_error_m: Option<f64>,
    /// Its 95% interval (paths).
    pub median_rms_tracking_error_interval_m: [Option<f64>; 2],
    /// RMS over the cell's runs of the model error `||e_w||`, m/s (controllers with a model).
    pub rms_model_error: Option<f64>,
    /// Mean controller call, microseconds.
    pub step_us: f64,
    /// Runs stopped by a physics failure (non-finite state or broken invariant).
    pub blow_ups: usize,
    /// Failed runs that ended with a gripper stalled on a taut rope (the controller's
    /// failure, not the physics').
    pub ended_stalled: usize,
}

/// An adaptive controller against its offline model on one variant and task kind, run for
/// run on the same model and goal: a paired comparison of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The adaptive controller.
    pub adaptive: String,
    /// The same model offline.
    pub offline: String,
    /// The variant.
    pub variant: String,
    /// The task kind.
    pub task: String,
    /// Pairs (model draw, goal) run by both.
    pub pairs: usize,
    /// Adaptive success rate minus offline, over the pairs.
    pub success_difference: f64,
    /// Its 95% interval over models and goals.
    pub success_difference_interval: [f64; 2],
    /// Pairs only the adaptive controller succeeded on.
    pub only_adaptive: usize,
    /// Pairs only the offline model succeeded on.
    pub only_offline: usize,
    /// The exact McNemar test of the pairs: the probability of a split of the discordant
    /// pairs this uneven if both were equally good.
    pub mcnemar_p: f64,
    /// What `median_difference` measures: `time_to_goal_s` (fixed targets and shapes) or
    /// `rms_tracking_error_m` (paths).
    pub measure: String,
    /// Median of adaptive minus offline: over the pairs both reached (time to goal), or over
    /// every pair (a path's tracking error, defined whether or not the path ended in
    /// tolerance).
    pub median_difference: Option<f64>,
    /// Its 95% interval.
    pub median_difference_interval: [Option<f64>; 2],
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
    /// Every adaptive controller against its offline model, per variant and task kind.
    pub comparisons: Vec<Comparison>,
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

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// A run's time to goal, infinite for a failure.
fn time_or_never(r: &RunRecord) -> f64 {
    match (r.success, r.time_to_goal_s) {
        (true, Some(t)) => t,
        _ => f64::INFINITY,
    }
}

/// A run's success as a number to average: 1 or 0.
fn success_value(r: &RunRecord) -> f64 {
    if r.success { 1.0 } else { 0.0 }
}

/// The runs of a cell as a grid over model draws and goals (in first-seen order).
struct Grid<'a> {
    draws: Vec<usize>,
    goals: Vec<&'a str>,
    runs: Vec<Vec<Option<&'a RunRecord>>>,
}

impl<'a> Grid<'a> {
    fn of(runs: &[&'a RunRecord]) -> Grid<'a> {
        let mut draws: Vec<usize> = runs.iter().map(|r| r.draw).collect();
        draws.sort_unstable();
        draws.dedup();
        let mut goals: Vec<&str> = Vec::new();
        for r in runs {
            if !goals.contains(&r.target.as_str()) {
                goals.push(&r.target);
            }
        }
        let mut grid = vec![vec![None; goals.len()]; draws.len()];
        for r in runs {
            let d = draws.binary_search(&r.draw).expect("seen");
            let g = goals.iter().position(|g| *g == r.target).expect("seen");
            grid[d][g] = Some(*r);
        }
        Grid {
            draws,
            goals,
            runs: grid,
        }
    }

    fn values(&self, value: impl Fn(&RunRecord) -> Option<f64>) -> Vec<Vec<Option<f64>>> {
        self.runs
            .iter()
            .map(|row| row.iter().map(|r| r.and_then(&value)).collect())
            .collect()
    }
}

fn cell(controller: &str, variant: &str, task: &str, runs: &[&RunRecord]) -> Cell {
    let n = runs.len();
    let grid = Grid::of(runs);
    let mut times: Vec<f64> = runs.iter().map(|r| time_or_never(r)).collect();
    times.sort_by(f64::total_cmp);
    let model: Vec<f64> = runs.iter().filter_map(|r| r.rms_model_error).collect();
    let is_fixed = task != "path";
    let [time_low, time_high] = if is_fixed {
        crossed_interval(&grid.values(|r| Some(time_or_never(r))), median)
    } else {
        [f64::NAN; 2]
    };
    let mut finals: Vec<f64> = runs.iter().map(|r| r.final_error_m).collect();
    Cell {
        controller: controller.into(),
        variant: variant.into(),
        task: task.into(),
        runs: n,
        draws: grid.draws.len(),
        goals: grid.goals.len(),
        success_rate: runs.iter().filter(|r| r.success).count() as f64 / n as f64,
        success_rate_interval: crossed_interval(&grid.values(|r| Some(success_value(r))), mean),
        success_rate_by_draw: grid
            .runs
            .iter()
            .map(|row| {
                let ran: Vec<&RunRecord> = row.iter().flatten().copied().collect();
                ran.iter().filter(|r| r.success).count() as f64 / ran.len().max(1) as f64
            })
            .collect(),
        median_time_s: if is_fixed {
            quantile(&times, 0.5)
        } else {
            None
        },
        median_time_interval_s: [finite(time_low), finite(time_high)],
        p90_time_s: if is_fixed {
            quantile(&times, 0.9)
        } else {
            None
        },
        median_final_error_m: median(&mut finals),
        median_final_error_interval_m: crossed_interval(
            &grid.values(|r| Some(r.final_error_m)),
            median,
        ),
        median_rms_tracking_error_m: finite(median(
            &mut runs
                .iter()
                .filter_map(|r| r.rms_tracking_error_m)
                .collect::<Vec<_>>(),
        )),
        median_rms_tracking_error_interval_m: if is_fixed {
            [None; 2]
        } else {
            crossed_interval(&grid.values(|r| r.rms_tracking_error_m), median).map(finite)
        },
        rms_model_error: (!model.is_empty())
            .then(|| (model.iter().map(|e| e * e).sum::<f64>() / model.len() as f64).sqrt()),
        step_us: runs.iter().map(|r| r.step_us).sum::<f64>() / n as f64,
        blow_ups: runs.iter().filter(|r| r.blow_up.is_some()).count(),
        ended_stalled: runs
            .iter()
            .filter(|r| !r.success && r.ended_stalled)
            .count(),
    }
}

/// The paired comparison of `adaptive` against `offline` over the (draw, goal) pairs both ran.
fn comparison(
    (adaptive, offline): (&str, &str),
    variant: &str,
    task: &str,
    with: &[&RunRecord],
    without: &[&RunRecord],
) -> Option<Comparison> {
    let pairs: Vec<(&RunRecord, &RunRecord)> = with
        .iter()
        .filter_map(|a| {
            without
                .iter()
                .find(|o| o.draw == a.draw && o.target == a.target)
                .map(|o| (*a, *o))
        })
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let firsts: Vec<&RunRecord> = pairs.iter().map(|p| p.0).collect();
    let grid = Grid::of(&firsts);
    let partner = |a: &RunRecord| pairs.iter().find(|p| std::ptr::eq(p.0, a)).map(|p| p.1);
    let paths = task == "path";
    let measure = |r: &RunRecord| {
        if paths {
            r.rms_tracking_error_m
        } else {
            r.time_to_goal_s
        }
    };
    let difference = |a: &RunRecord| partner(a).map(|o| success_value(a) - success_value(o));
    let both = |a: &RunRecord| {
        let o = partner(a)?;
        if paths || (a.success && o.success) {
            Some(measure(a)? - measure(o)?)
        } else {
            None
        }
    };
    let (only_adaptive, only_offline) = pairs.iter().fold((0, 0), |(a, o), (x, y)| {
        (
            a + usize::from(x.success && !y.success),
            o + usize::from(y.success && !x.success),
        )
    });
    let mut both_differences: Vec<f64> = firsts.iter().filter_map(|a| both(a)).collect();
    let [low, high] = crossed_interval(&grid.values(both), median);
    Some(Comparison {
        adaptive: adaptive.into(),
        offline: offline.into(),
        variant: variant.into(),
        task: task.into(),
        pairs: pairs.len(),
        success_difference: firsts.iter().filter_map(|a| difference(a)).sum::<f64>()
            / pairs.len() as f64,
        success_difference_interval: crossed_interval(&grid.values(difference), mean),
        only_adaptive,
        only_offline,
        mcnemar_p: mcnemar_exact(only_adaptive, only_offline),
        measure: if paths {
            "rms_tracking_error_m"
        } else {
            "time_to_goal_s"
        }
        .into(),
        median_difference: finite(median(&mut both_differences)),
        median_difference_interval: [finite(low), finite(high)],
    })
}

/// The cells and paired comparisons of `records` (in run-list order).
pub fn summarise(records: &[RunRecord]) -> Summary {
    let controllers = first_seen(records.iter().map(|r| r.controller.as_str()));
    let variants = first_seen(records.iter().map(|r| r.variant.as_str()));
    let of = |c: &str, v: &str, task: &str| -> Vec<&RunRecord> {
        records
            .iter()
            .filter(|r| r.controller == c && r.variant == v && r.task == task)
            .collect()
    };
    let mut cells = Vec::new();
    let mut comparisons = Vec::new();
    for task in ["fixed_target", "shape", "path"] {
        for v in &variants {
            for c in &controllers {
                let runs = of(c, v, task);
                if !runs.is_empty() {
                    cells.push(cell(c, v, task, &runs));
                }
            }
            for (adaptive, offline) in ControllerKind::offline_pairs() {
                let (with, without) = (of(adaptive.name(), v, task), of(offline.name(), v, task));
                if let Some(c) =
                    comparison((adaptive.name(), offline.name()), v, task, &with, &without)
                {
                    comparisons.push(c);
                }
            }
        }
    }
    Summary {
        controllers,
        variants,
        cells,
        comparisons,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// `runs.csv` text: where the runs came from, then one row per run; numbers print as the
/// shortest text that reads back to the same value, so merging shards loses nothing.
pub fn runs_csv(runs: &Runs) -> String {
    let info = serde_json::to_string(&runs.info).expect("run info serialises");
    let mut text = format!("{INFO_PREFIX}{info}\n{HEADER}\n");
    for r in &runs.records {
        let blow_up = r.blow_up.as_deref().unwrap_or("").replace([',', '\n'], ";");
        let _ = writeln!(
            text,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.index,
            r.draw,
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
            r.stalled_s,
            r.ended_stalled,
            blow_up
        );
    }
    text
}

/// Reads a `runs.csv`.
///
/// # Errors
/// [`BenchmarkError::Runs`] naming the file, line and column that is wrong.
pub fn read_runs(path: &Path) -> Result<Runs, BenchmarkError> {
    let bad = |line: usize, message: String| BenchmarkError::Runs {
        file: path.to_path_buf(),
        line,
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|e| bad(0, e.to_string()))?;
    let mut lines = text.lines();
    let info = lines
        .next()
        .and_then(|l| l.strip_prefix(INFO_PREFIX))
        .ok_or_else(|| {
            bad(
                1,
                format!(
                    "the first line must be `{INFO_PREFIX}{{...}}`, the revision and settings \
                     the runs came from (files from before outputs recorded them cannot merge)"
                ),
            )
        })?;
    let info: RunInfo = serde_json::from_str(info)
        .map_err(|e| bad(1, format!("the revision and settings: {e}")))?;
    if lines.next().map(str::trim) != Some(HEADER) {
        return Err(bad(2, format!("the header must be `{HEADER}`")));
    }
    let names: Vec<&str> = HEADER.split(',').collect();
    let mut records = Vec::new();
    for (k, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let n = k + 3;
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
        let flag = |c: usize| -> Result<bool, BenchmarkError> {
            f[c].parse().map_err(|_| {
                bad(
                    n,
                    format!("column `{}`: `{}` is not true/false", names[c], f[c]),
                )
            })
        };
        records.push(RunRecord {
            index: int(0)?,
            draw: int(1)?,
            controller: f[2].into(),
            variant: f[3].into(),
            task: f[4].into(),
            target: f[5].into(),
            success: flag(6)?,
            time_to_goal_s: maybe(7)?,
            final_error_m: num(8)?,
            rms_tracking_error_m: maybe(9)?,
            rms_model_error: maybe(10)?,
            step_us: num(11)?,
            steps: int(12)?,
            sim_seconds: num(13)?,
            lost: flag(14)?,
            stalled_s: num(15)?,
            ended_stalled: flag(16)?,
            blow_up: (!f[17].is_empty()).then(|| f[17].to_string()),
        });
    }
    Ok(Runs { info, records })
}

/// The runs of the shard directories (their `runs.csv`), in run-list order, as one whole run.
///
/// # Errors
/// [`BenchmarkError::Runs`] for an unreadable file, shards of different revisions or settings
/// (naming the difference), a shard given twice or missing, or a run index that appears twice.
pub fn merge(dirs: &[PathBuf]) -> Result<Runs, BenchmarkError> {
    let refuse = |file: &Path, message: String| BenchmarkError::Runs {
        file: file.to_path_buf(),
        line: 0,
        message,
    };
    let mut parts: Vec<(PathBuf, Runs)> = Vec::new();
    for dir in dirs {
        let file = dir.join("runs.csv");
        let runs = read_runs(&file)?;
        if let Some((first, theirs)) = parts.first()
            && let Some(why) = theirs.info.mismatch(&runs.info)
        {
            return Err(refuse(
                &file,
                format!("cannot merge with {}: {why}", first.display()),
            ));
        }
        if let Some((other, _)) = parts
            .iter()
            .find(|(_, p)| p.info.shard.index == runs.info.shard.index)
        {
            return Err(refuse(
                &file,
                format!(
                    "shard {}/{} is also {}",
                    runs.info.shard.index,
                    runs.info.shard.count,
                    other.display()
                ),
            ));
        }
        parts.push((file, runs));
    }
    let Some((first, head)) = parts.first() else {
        return Err(refuse(Path::new(""), "no shard directories given".into()));
    };
    let count = head.info.shard.count;
    let missing: Vec<String> = (1..=count)
        .filter(|k| !parts.iter().any(|(_, p)| p.info.shard.index == *k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(refuse(
            first,
            format!("the shards {} are missing", missing.join(", ")),
        ));
    }
    let info = RunInfo {
        shard: Shard::ALL,
        ..head.info.clone()
    };
    let mut records: Vec<RunRecord> = parts.into_iter().flat_map(|(_, p)| p.records).collect();
    records.sort_by_key(|r| r.index);
    if let Some(w) = records.windows(2).find(|w| w[0].index == w[1].index) {
        return Err(refuse(
            dirs.first().map_or(Path::new(""), |d| d.as_path()),
            format!("run {} appears in two shards", w[0].index),
        ));
    }
    Ok(Runs { info, records })
}

/// `summary.json`: where the runs came from, then their summary.
#[derive(Serialize)]
struct SummaryFile<'a> {
    revision: &'a str,
    shard: Shard,
    settings: &'a super::Settings,
    #[serde(flatten)]
    summary: &'a Summary,
}

/// Writes `runs.csv` and `summary.json` (`summary`, which is [`summarise`] of the runs) into
/// `dir`; returns the files. Every file is written whole or not at all. The heat maps of a
/// summary are the experiment harness's (`rapier_dlo_experiments::benchmark::write_outputs`,
/// which writes these two first).
///
/// # Errors
/// [`BenchmarkError::Write`] naming the file.
pub fn write_tables(
    dir: &Path,
    runs: &Runs,
    summary: &Summary,
) -> Result<Vec<PathBuf>, BenchmarkError> {
    let mut files = Vec::new();
    let path = dir.join("runs.csv");
    write_atomically(&path, runs_csv(runs).as_bytes())?;
    files.push(path);
    let path = dir.join("summary.json");
    let file = SummaryFile {
        revision: &runs.info.revision,
        shard: runs.info.shard,
        settings: &runs.info.settings,
        summary,
    };
    let json = serde_json::to_string_pretty(&file).expect("summary serialises");
    write_atomically(&path, json.as_bytes())?;
    files.push(path);
    Ok(files)
}
