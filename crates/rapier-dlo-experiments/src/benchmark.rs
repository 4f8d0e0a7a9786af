//! The unknown-DLO benchmark (the library's [`rapier_dlo::experiments::benchmark`], all of it
//! re-exported here) and its figures: the heat maps of success rate and time to goal that
//! [`write_outputs`] adds to the library's tables.

pub use rapier_dlo::experiments::benchmark::*;

use crate::plot::{HeatCell, PlotError, draw_heat_map};
use rapier_dlo::common::fs::WriteError;
use std::path::{Path, PathBuf};

/// An error writing the benchmark's outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A table could not be written.
    #[error(transparent)]
    Benchmark(#[from] BenchmarkError),
    /// A heat map could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A drawn heat map could not be moved into place.
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// Writes `runs.csv` and `summary.json` ([`write_tables`]), and the heat maps
/// `success_rate.png` and `time_to_goal.png` (variants by controllers, with the 95% intervals)
/// into `dir`; returns the files. Every file is written whole or not at all.
///
/// # Errors
/// [`OutputError`] naming the file.
pub fn write_outputs(dir: &Path, runs: &Runs) -> Result<Vec<PathBuf>, OutputError> {
    let summary = summarise(&runs.records);
    let mut files = write_tables(dir, runs, &summary)?;
    // Point and shape goals: one cell per variant and controller.
    let goal_cell = |v: &str, c: &str| {
        summary
            .cells
            .iter()
            .find(|x| x.variant == v && x.controller == c && x.task != "path")
    };
    let times: Vec<f64> = summary
        .cells
        .iter()
        .filter_map(|c| c.median_time_s)
        .collect();
    let (fastest, slowest) = times
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(*t), b.max(*t))
        });
    let pct = |v: f64| format!("{:.0}", 100.0 * v);
    let secs = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.1}"));
    let draws = runs.info.settings.seeds;
    for (file, label) in [
        ("success_rate.png", "success rate, % [95% interval]"),
        ("time_to_goal.png", "median time to goal, s [95% interval]"),
    ] {
        let cells: Vec<Vec<Option<HeatCell>>> = summary
            .variants
            .iter()
            .map(|v| {
                summary
                    .controllers
                    .iter()
                    .map(|c| {
                        let cell = goal_cell(v, c)?;
                        Some(if file == "success_rate.png" {
                            let [lo, hi] = cell.success_rate_interval;
                            HeatCell {
                                value: cell.success_rate,
                                lines: vec![
                                    format!("{}%", pct(cell.success_rate)),
                                    format!("[{}, {}]", pct(lo), pct(hi)),
                                ],
                            }
                        } else {
                            let [lo, hi] = cell.median_time_interval_s;
                            // Fastest green, slowest (or never) red.
                            let value = cell.median_time_s.map_or(0.0, |t| {
                                1.0 - (t - fastest) / (slowest - fastest).max(1e-9)
                            });
                            HeatCell {
                                value,
                                lines: vec![
                                    secs(cell.median_time_s),
                                    format!("[{}, {}]", secs(lo), secs(hi)),
                                ],
                            }
                        })
                    })
                    .collect()
            })
            .collect();
        let path = dir.join(file);
        let tmp = dir.join(format!(".tmp{}-{file}", std::process::id()));
        draw_heat_map(
            &tmp,
            &format!("Unknown-DLO benchmark ({draws} model draws): {label}"),
            &summary.variants,
            &summary.controllers,
            &cells,
        )?;
        std::fs::rename(&tmp, &path).map_err(|source| WriteError {
            file: path.clone(),
            source,
        })?;
        files.push(path);
    }
    Ok(files)
}
