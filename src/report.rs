//! Task outputs: per-run CSV logs and link poses, `summary.json`, error and path plots,
//! snapshots of the scene drawn as top (x-y) and side (x-z) projections, and in perspective
//! (through [`super::render3d`]) the snapshots, their overlaid sequence and each run's
//! animation.
//!
//! Reads finished [`TaskRun`]s and the scene; writes files; changes nothing else.

use super::plot::{Mark, Panel, PlotError, Series, colors, draw_grid};
use super::render3d::{
    self, ANIMATION_FRAME_MS, ANIMATION_FRAME_SECONDS, Moment, centre_line_from_poses,
};
use super::task_log::{write_link_poses, write_log};
use super::tasks::{LogRow, Snapshot, TaskError, TaskRun, TaskRunSummary, path_goal, task_of};
use glam::Vec3;
use rapier_dlo::learn::Layout;
use rapier_dlo::scene::{Obstacle, Scene, TaskKind, TaskSpec};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// An error while writing task outputs.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("{file}: cannot write: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The scene has no task.
    #[error(transparent)]
    Task(#[from] TaskError),
}

/// `summary.json`: the task's name and one summary per run.
#[derive(Clone, Debug, Serialize)]
pub struct TaskSummary<'a> {
    /// The task's name.
    pub task: &'a str,
    /// With the online update first, then without.
    pub runs: Vec<&'a TaskRunSummary>,
}

fn run_label(run: &TaskRun) -> &'static str {
    if run.summary.online_update {
        "with online update"
    } else {
        "offline model only"
    }
}

fn run_slug(run: &TaskRun) -> &'static str {
    if run.summary.online_update {
        "online"
    } else {
        "offline"
    }
}

/// Writes every output of a task's runs into `dir`; returns the files written.
///
/// # Errors
/// [`ReportError`] naming the file that could not be written or the figure that failed.
pub fn write_task_outputs(
    dir: &Path,
    scene: &Scene,
    runs: &[TaskRun],
) -> Result<Vec<PathBuf>, ReportError> {
    let task = task_of(scene)?;
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let mut written = write_run_logs(dir, scene, runs)?;
    written.push(write_summary(dir, task, runs)?);
    written.push(draw_error_figure(dir, task, runs)?);
    let desired = desired_path(task);
    if let TaskKind::Path { .. } = &task.kind {
        written.push(draw_path_figure(dir, scene, task, runs, &desired)?);
    }
    written.extend(draw_pictures(dir, scene, task, runs, &desired)?);
    Ok(written)
}

/// Turns an I/O error on `file` into a [`ReportError`] naming it.
fn io_error(file: &Path) -> impl Fn(std::io::Error) -> ReportError + use<> {
    let file = file.to_path_buf();
    move |source| ReportError::Io {
        file: file.clone(),
        source,
    }
}

/// Each run's control log and link poses.
fn write_run_logs(
    dir: &Path,
    scene: &Scene,
    runs: &[TaskRun],
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    let m = scene.features.count.get();
    for run in runs {
        let path = dir.join(format!("log_{}.csv", run_slug(run)));
        write_log(&path, run, &Layout::new(m, scene.gripper_kinds())).map_err(|e| {
            ReportError::Io {
                file: e.file,
                source: e.source,
            }
        })?;
        written.push(path);
        let path = dir.join(format!("links_{}.csv", run_slug(run)));
        write_link_poses(&path, run, scene.dlo.links.get()).map_err(|e| ReportError::Io {
            file: e.file,
            source: e.source,
        })?;
        written.push(path);
    }
    Ok(written)
}

/// `summary.json`: every run's summary.
fn write_summary(dir: &Path, task: &TaskSpec, runs: &[TaskRun]) -> Result<PathBuf, ReportError> {
    let summary = TaskSummary {
        task: &task.name,
        runs: runs.iter().map(|r| &r.summary).collect(),
    };
    let path = dir.join("summary.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&summary).expect("summary serialises"),
    )
    .map_err(io_error(&path))?;
    Ok(path)
}

/// The two runs' colours, online first.
const RUN_COLORS: [(u8, u8, u8); 2] = [colors::FIRST, colors::SECOND];

/// `error.png`: the task error of both runs (a panel per target of a sequence) and the model
/// error, on log axes.
fn draw_error_figure(
    dir: &Path,
    task: &TaskSpec,
    runs: &[TaskRun],
) -> Result<PathBuf, ReportError> {
    let path = dir.join("error.png");
    let tolerance = task.tolerance.get() as f64;
    let error_panel = |title: String, keep: &dyn Fn(&LogRow) -> bool, nail: Option<usize>| {
        task_error_panel(runs, tolerance, title, keep, nail)
    };
    let mut panels: Vec<Panel> = match &task.kind {
        TaskKind::Sequence { targets, .. } => (0..targets.len())
            .map(|k| {
                error_panel(
                    format!("target {} ({})", k + 1, targets[k].0),
                    &|row| row.target == k,
                    Some(k),
                )
            })
            .collect(),
        TaskKind::Shape { .. } => vec![error_panel(
            "largest distance of a shape feature from its desired position".into(),
            &|_| true,
            None,
        )],
        _ => vec![error_panel(
            "distance of the target point to its desired position".into(),
            &|_| true,
            None,
        )],
    };
    let columns = panels.len().min(3);
    panels.push(Panel {
        title: "model error ||e_w|| = ||J u - ydot|| of the target".into(),
        x_label: "t [s]".into(),
        y_label: "||e_w|| [m/s], log scale".into(),
        series: runs
            .iter()
            .zip(RUN_COLORS)
            .map(|(r, c)| {
                let pts = r.log.iter().map(|row| (row.t, row.model_error)).collect();
                Series::line(run_label(r), c, pts)
            })
            .collect(),
        log_y: true,
        ..Panel::default()
    });
    draw_grid(
        &path,
        &format!("{}: task and model error", task.name),
        &panels,
        columns,
        (620, 380),
    )?;
    Ok(path)
}

/// ||dy|| over time of both runs on a log axis, for the log rows `keep` selects, with the
/// tolerance as a line, the nails (`nail`: which of a run's nail times this panel shows) and a
/// run's blow-up marked.
fn task_error_panel(
    runs: &[TaskRun],
    tolerance: f64,
    title: String,
    keep: &dyn Fn(&LogRow) -> bool,
    nail: Option<usize>,
) -> Panel {
    let mut series = Vec::new();
    let (mut t0, mut t1) = (f64::MAX, f64::MIN);
    let (mut nails, mut blow_ups) = (Vec::new(), Vec::new());
    for (r, c) in runs.iter().zip(RUN_COLORS) {
        let pts: Vec<(f64, f64)> = r
            .log
            .iter()
            .filter(|row| keep(row))
            .map(|row| (row.t, row.dy.as_dvec3().length()))
            .collect();
        if let (Some(first), Some(last)) = (pts.first(), pts.last()) {
            t0 = t0.min(first.0);
            t1 = t1.max(last.0);
            if r.summary.blow_up.is_some() {
                blow_ups.push(*last);
            }
        }
        if let Some(t) = nail.and_then(|k| r.summary.nail_times_s.get(k)) {
            let at = pts
                .iter()
                .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()));
            nails.extend(at.copied());
        }
        series.push(Series::line(run_label(r), c, pts));
    }
    if t0 <= t1 {
        series.push(Series::line(
            &format!("tolerance {:.0} mm", tolerance * 1e3),
            colors::GREY,
            vec![(t0, tolerance), (t1, tolerance)],
        ));
    }
    if !nails.is_empty() {
        series.push(Series::line("nailed", colors::ORANGE, nails).with_mark(Mark::BigDots));
    }
    if !blow_ups.is_empty() {
        series.push(
            Series::line("blew up (run stopped)", colors::MEASURED, blow_ups)
                .with_mark(Mark::BigDots),
        );
    }
    Panel {
        title,
        x_label: "t [s]".into(),
        y_label: "||dy|| [m], log scale".into(),
        series,
        log_y: true,
        ..Panel::default()
    }
}

/// A path task's desired path, sampled once for `path.png` and the 3D pictures (empty for
/// other tasks).
fn desired_path(task: &TaskSpec) -> Vec<Vec3> {
    match &task.kind {
        TaskKind::Path { waypoints, .. } => {
            let end = waypoints.last().map_or(0.0, |w| w.0 as f64);
            (0..=200)
                .map(|k| path_goal(waypoints, end * k as f64 / 200.0).0)
                .collect()
        }
        _ => Vec::new(),
    }
}

/// `path.png`: the desired path and both runs' target point, in two projections.
fn draw_path_figure(
    dir: &Path,
    scene: &Scene,
    task: &TaskSpec,
    runs: &[TaskRun],
    desired_path: &[Vec3],
) -> Result<PathBuf, ReportError> {
    let path = dir.join("path.png");
    let panels = two_views(scene, |a, b| {
        let desired: Vec<(f64, f64)> = desired_path
            .iter()
            .map(|p| (p[a] as f64, p[b] as f64))
            .collect();
        let mut series = vec![Series::line("desired path", colors::MEASURED, desired)];
        for (r, c) in runs.iter().zip(RUN_COLORS) {
            let pts = r
                .log
                .iter()
                .map(|row| {
                    let y = row.dy + row.desired;
                    (y[a] as f64, y[b] as f64)
                })
                .collect();
            series.push(Series::line(&format!("actual, {}", run_label(r)), c, pts));
        }
        series
    });
    draw_grid(
        &path,
        &format!("{}: desired and actual path", task.name),
        &panels,
        2,
        (620, 560),
    )?;
    Ok(path)
}

/// The online run's snapshots (two projections and in perspective) and their overlay, and an
/// animation of each run.
fn draw_pictures(
    dir: &Path,
    scene: &Scene,
    task: &TaskSpec,
    runs: &[TaskRun],
    desired_path: &[Vec3],
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    for run in runs.iter().filter(|r| r.summary.online_update) {
        let moments: Vec<Moment> = run
            .snapshots
            .iter()
            .map(|snap| snapshot_moment(scene, snap))
            .collect();
        for (snap, moment) in run.snapshots.iter().zip(&moments) {
            let path = dir.join(format!("snapshot_t{:05.1}s.png", snap.t));
            draw_snapshot(&path, scene, snap, &task.name)?;
            written.push(path);
            let path = dir.join(format!("scene3d_t{:05.1}s.png", snap.t));
            render3d::draw_scene(&path, scene, &task.name, moment, desired_path)?;
            written.push(path);
        }
        let path = dir.join("sequence3d.png");
        render3d::draw_sequence(&path, scene, &task.name, &moments, desired_path)?;
        written.push(path);
    }
    for run in runs {
        let path = dir.join(format!("animation_{}.gif", run_slug(run)));
        let title = format!("{}, {}", task.name, run_label(run));
        let frames = animation_frames(scene, run);
        render3d::draw_animation(
            &path,
            scene,
            &title,
            &frames,
            desired_path,
            ANIMATION_FRAME_MS,
        )?;
        written.push(path);
    }
    Ok(written)
}

/// A snapshot as a 3D moment (the gripper holds the rope's far end).
fn snapshot_moment(scene: &Scene, snap: &Snapshot) -> Moment {
    let shape_goal = shape_goal(scene, &snap.features);
    Moment {
        t: snap.t,
        centre_line: snap.centre_line.clone(),
        features: snap.features.clone(),
        target: shape_goal
            .is_empty()
            .then(|| (snap.features[snap.target.0.index()], snap.target.1)),
        shape_goal,
        nails: snap.nails.clone(),
        gripper: scene.gripper.as_ref().and(snap.centre_line.last().copied()),
    }
}

/// Each target feature of a shape task with its desired position (empty for other tasks).
fn shape_goal(scene: &Scene, features: &[Vec3]) -> Vec<(Vec3, Vec3)> {
    match task_of(scene).map(|t| &t.kind) {
        Ok(TaskKind::Shape { targets }) => targets
            .iter()
            .map(|(f, p)| (features[f.index()], Vec3::from(*p)))
            .collect(),
        _ => Vec::new(),
    }
}

/// A run's log as animation frames, one every [`ANIMATION_FRAME_SECONDS`].
fn animation_frames(scene: &Scene, run: &TaskRun) -> Vec<Moment> {
    let link_length = scene.dlo.length.get() / scene.dlo.links.get() as f32;
    let period = 1.0 / scene.control_rate_hz.get();
    let every = ((ANIMATION_FRAME_SECONDS / period).round() as usize).max(1);
    // Where each nail went: the nailed target's feature in the first row after its time.
    let nailed_features: Vec<usize> = match task_of(scene).map(|t| &t.kind) {
        Ok(TaskKind::Sequence { targets, .. }) => targets.iter().map(|t| t.0.index()).collect(),
        _ => Vec::new(),
    };
    let nails: Vec<(f64, Vec3)> = run
        .summary
        .nail_times_s
        .iter()
        .zip(&nailed_features)
        .filter_map(|(&t, &f)| {
            let row = run.log.iter().find(|r| r.t >= t - 1e-9)?;
            let p = &row.features[3 * f..3 * f + 3];
            Some((t, Vec3::new(p[0], p[1], p[2])))
        })
        .collect();
    let last = run.log.len().saturating_sub(1);
    run.log
        .iter()
        .enumerate()
        .filter(|(k, _)| k % every == 0 || *k == last)
        .map(|(_, row)| {
            let centre_line = centre_line_from_poses(&row.link_poses, link_length);
            let features: Vec<Vec3> = row
                .features
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect();
            let shape_goal = shape_goal(scene, &features);
            Moment {
                t: row.t,
                gripper: scene.gripper.as_ref().and(centre_line.last().copied()),
                centre_line,
                features,
                target: shape_goal
                    .is_empty()
                    .then(|| (row.dy + row.desired, row.desired)),
                shape_goal,
                nails: nails
                    .iter()
                    .filter(|(t, _)| *t <= row.t + 1e-9)
                    .map(|n| n.1)
                    .collect(),
            }
        })
        .collect()
}

/// A circle of radius `r` about `c` in the projection onto axes (a, b), as 3D points.
fn circle(c: [f64; 3], r: f64, a: usize, b: usize) -> Vec<[f64; 3]> {
    (0..=48)
        .map(|k| {
            let phi = std::f64::consts::TAU * k as f64 / 48.0;
            let mut p = c;
            p[a] += r * phi.cos();
            p[b] += r * phi.sin();
            p
        })
        .collect()
}

/// The outline of the axis-aligned box `lo..hi` projected onto axes (a, b).
fn rectangle(lo: [f64; 3], hi: [f64; 3], a: usize, b: usize) -> Vec<[f64; 3]> {
    [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]
        .iter()
        .map(|&(i, j)| {
            let mut p = lo;
            p[a] = if i == 0 { lo[a] } else { hi[a] };
            p[b] = if j == 0 { lo[b] } else { hi[b] };
            p
        })
        .collect()
}

/// Outlines of every obstacle in the projection onto axes (a, b), each labelled with its kind.
/// A table is drawn over its full size in the top view and, in side views, as its slab over
/// `span` widened by a tenth (the horizontal extent of what else is drawn) when its size
/// would dwarf the rope.
fn obstacle_outlines(scene: &Scene, a: usize, b: usize, span: (f64, f64)) -> Vec<Series> {
    let f = |v: [f32; 3]| v.map(|x| x as f64);
    let mut out = Vec::new();
    for o in &scene.obstacles {
        let (kind, outlines): (&str, Vec<Vec<[f64; 3]>>) = match *o {
            Obstacle::Table {
                center,
                top,
                size,
                thickness,
                ..
            } => {
                let half = [size[0].get() as f64 / 2.0, size[1].get() as f64 / 2.0];
                let (c, top) = ([center[0] as f64, center[1] as f64], top as f64);
                let mut lo = [c[0] - half[0], c[1] - half[1], top - thickness.get() as f64];
                let mut hi = [c[0] + half[0], c[1] + half[1], top];
                if b == 2 {
                    let pad = 0.1 * (span.1 - span.0);
                    lo[a] = lo[a].max(span.0 - pad);
                    hi[a] = hi[a].min(span.1 + pad);
                }
                ("table", vec![rectangle(lo, hi, a, b)])
            }
            Obstacle::Cylinder {
                center,
                base,
                radius,
                height,
                ..
            } => {
                let (r, c) = (radius.get() as f64, [center[0] as f64, center[1] as f64]);
                let (z0, z1) = (base as f64, (base + height.get()) as f64);
                let outline = if b == 2 {
                    rectangle([c[0] - r, c[1] - r, z0], [c[0] + r, c[1] + r, z1], a, b)
                } else {
                    circle([c[0], c[1], z1], r, a, b)
                };
                ("cylinder", vec![outline])
            }
            Obstacle::Ball { center, radius, .. } => {
                ("ball", vec![circle(f(center), radius.get() as f64, a, b)])
            }
            Obstacle::Cuboid {
                center,
                half_extents,
                ..
            } => {
                let (c, h) = (f(center), half_extents.map(|h| h.get() as f64));
                let lo = [c[0] - h[0], c[1] - h[1], c[2] - h[2]];
                let hi = [c[0] + h[0], c[1] + h[1], c[2] + h[2]];
                ("box", vec![rectangle(lo, hi, a, b)])
            }
            Obstacle::Capsule {
                a: p, b: q, radius, ..
            } => {
                // The two end caps and the segment between them.
                let (p, q, r) = (f(p), f(q), radius.get() as f64);
                (
                    "capsule",
                    vec![circle(p, r, a, b), circle(q, r, a, b), vec![p, q]],
                )
            }
        };
        for (k, outline) in outlines.into_iter().enumerate() {
            out.push(Series::line(
                if k == 0 { kind } else { "" },
                colors::OBSTACLE,
                outline.iter().map(|p| (p[a], p[b])).collect(),
            ));
        }
    }
    out
}

/// A panel drawing space projected onto axes (a, b), with the scene's obstacles added.
fn projection_panel(
    scene: &Scene,
    title: &str,
    (a, b): (usize, usize),
    mut series: Vec<Series>,
) -> Panel {
    let span = horizontal_span(&series);
    series.extend(obstacle_outlines(scene, a, b, span));
    Panel {
        title: title.into(),
        x_label: ["x", "y", "z"][a].to_string() + " [m]",
        y_label: ["x", "y", "z"][b].to_string() + " [m]",
        series,
        equal_aspect: true,
        log_x: false,
        log_y: false,
    }
}

/// The top (x-y) and side (x-z) views of the scene, each with `series(a, b)` (the points
/// projected onto axes a, b) and the obstacles.
fn two_views(scene: &Scene, series: impl Fn(usize, usize) -> Vec<Series>) -> Vec<Panel> {
    [
        (0usize, 1usize, "top view (x-y)"),
        (0, 2, "side view (x-z)"),
    ]
    .iter()
    .map(|&(a, b, title)| projection_panel(scene, title, (a, b), series(a, b)))
    .collect()
}

fn horizontal_span(series: &[Series]) -> (f64, f64) {
    series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)))
}

fn draw_snapshot(path: &Path, scene: &Scene, snap: &Snapshot, name: &str) -> Result<(), PlotError> {
    let panels = two_views(scene, |a, b| {
        let pick = |p: &Vec3| (p[a] as f64, p[b] as f64);
        let mut series = vec![
            Series::line(
                "DLO",
                colors::GREY,
                snap.centre_line.iter().map(pick).collect(),
            ),
            Series::line(
                "features",
                colors::FIRST,
                snap.features.iter().map(pick).collect(),
            )
            .with_mark(Mark::Dots),
            Series::line(
                "target point",
                colors::MEASURED,
                vec![pick(&snap.features[snap.target.0.index()])],
            )
            .with_mark(Mark::BigDots),
            Series::line(
                "desired position",
                colors::SECOND,
                vec![pick(&snap.target.1)],
            )
            .with_mark(Mark::BigDots),
        ];
        if !snap.nails.is_empty() {
            series.push(
                Series::line("nails", (0, 0, 0), snap.nails.iter().map(pick).collect())
                    .with_mark(Mark::BigDots),
            );
        }
        series
    });
    draw_grid(
        path,
        &format!("{name}, t = {:.1} s", snap.t),
        &panels,
        2,
        (560, 520),
    )
}

/// Draws the rope's shapes at several times overlaid, with the gripper's path and the scene's
/// obstacles, in a top and a side view (scripted runs' `shape_sequence.png`). Earlier shapes
/// are paler.
///
/// # Errors
/// [`PlotError`] naming the file.
pub fn draw_shape_sequence(
    path: &Path,
    scene: &Scene,
    title: &str,
    shapes: &[(f64, Vec<Vec3>)],
    gripper: &[Vec3],
) -> Result<(), PlotError> {
    let panels = two_views(scene, |a, b| {
        let pick = |p: &Vec3| (p[a] as f64, p[b] as f64);
        let mut series: Vec<Series> = shapes
            .iter()
            .enumerate()
            .map(|(k, (t, line))| {
                // From pale to the rope's full colour.
                let w = (k + 1) as f64 / shapes.len() as f64;
                let shade = |c: u8| (255.0 - w * (255.0 - c as f64)) as u8;
                let (r, g, bl) = colors::FIRST;
                Series::line(
                    &format!("t = {t:.1} s"),
                    (shade(r), shade(g), shade(bl)),
                    line.iter().map(pick).collect(),
                )
            })
            .collect();
        if !gripper.is_empty() {
            series.push(Series::line(
                "gripper path",
                colors::ORANGE,
                gripper.iter().map(pick).collect(),
            ));
        }
        series
    });
    draw_grid(path, title, &panels, 2, (560, 520))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every obstacle kind is drawn, labelled, in the top and the side view.
    #[test]
    fn every_obstacle_kind_is_outlined_in_both_views() {
        let scene = Scene::from_ron_str(
            "obstacles.ron",
            "(obstacles: [
                Table(center: (0.2, 0.0), top: 0.0, size: (1.0, 1.0), thickness: 0.05, friction: 0.5),
                Cylinder(center: (0.2, -0.1), base: 0.0, radius: 0.03, height: 0.15, friction: 0.5),
                Ball(center: (0.3, 0.1, 0.1), radius: 0.02, friction: 0.5),
                Cuboid(center: (0.1, 0.1, 0.05), half_extents: (0.02, 0.03, 0.05), friction: 0.5),
                Capsule(a: (0.3, -0.2, 0.05), b: (0.4, -0.2, 0.05), radius: 0.01, friction: 0.5),
            ])",
        )
        .unwrap();
        for (a, b) in [(0, 1), (0, 2)] {
            let outlines = obstacle_outlines(&scene, a, b, (0.0, 0.5));
            let labels: Vec<&str> = outlines
                .iter()
                .map(|s| s.label.as_str())
                .filter(|l| !l.is_empty())
                .collect();
            assert_eq!(labels, ["table", "cylinder", "ball", "box", "capsule"]);
            assert!(outlines.iter().all(|s| s.points.len() >= 2
                && s.points.iter().all(|p| p.0.is_finite() && p.1.is_finite())));
        }
        // The ball's outline is its radius around its centre in the side view.
        let side = obstacle_outlines(&scene, 0, 2, (0.0, 0.5));
        let ball = side.iter().find(|s| s.label == "ball").unwrap();
        assert!(
            ball.points
                .iter()
                .all(|p| ((p.0 - 0.3).hypot(p.1 - 0.1) - 0.02).abs() < 1e-6)
        );
    }
}
