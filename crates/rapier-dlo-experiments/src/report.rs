//! Task outputs: per-run CSV logs and link poses, `summary.json`, error and path plots,
//! snapshots of the scene drawn as top (x-y) and side (x-z) projections, and in perspective
//! (through [`super::render3d`]) the snapshots, their overlaid sequence and each run's
//! animation.
//!
//! Reads finished [`TaskRun`]s and the scene; writes files; changes nothing else.

use super::plot::{Mark, Panel, PlotError, Series, colors, draw_grid};
use super::render3d::{
    self, ANIMATION_FRAME_MS, ANIMATION_FRAME_SECONDS, Moment, ObstacleSurface,
    centre_line_from_poses,
};
use super::task_log::{write_link_poses, write_log};
use super::tasks::{LogRow, Snapshot, TaskError, TaskRun, TaskRunSummary, task_of};
use glam::Vec3;
use rapier_dlo::learn::Layout;
use rapier_dlo::scene::{Obstacle, Scene, TaskKind, TaskSpec};
use rapier_dlo::task::path_goal;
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
    let end = runs
        .iter()
        .filter_map(|r| r.log.last())
        .map(|row| row.t)
        .fold(0.0, f64::max);
    let panels = two_views(&path, scene, end, |a, b| {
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
    })?;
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
        // Snapshots keep the rope's own line only.
        other_rods: Vec::new(),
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
    let period = scene.control_period();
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
                // The trace keeps the rope's own line only.
                other_rods: Vec::new(),
            }
        })
        .collect()
}

/// Outlines of every obstacle at time `t` in the projection onto axes (a, b), each labelled
/// with its kind: the silhouette of its surface (edges between triangles facing towards and
/// away from the view, and open edges) joined into polylines. In side views a table is cut to
/// `span` widened by a tenth (the horizontal extent of what else is drawn), so that its size
/// does not dwarf the rope.
fn obstacle_outlines(
    surfaces: &[ObstacleSurface],
    a: usize,
    b: usize,
    span: (f64, f64),
    t: f64,
) -> Vec<Series> {
    let mut out = Vec::new();
    for s in surfaces {
        let o = s.obstacle;
        let mut vertices: Vec<[f64; 3]> = s
            .vertices_at(t)
            .iter()
            .map(|v| v.to_array().map(f64::from))
            .collect();
        if matches!(o, Obstacle::Table { .. }) && b == 2 {
            let pad = 0.1 * (span.1 - span.0);
            for v in &mut vertices {
                v[a] = v[a].clamp(span.0 - pad, span.1 + pad);
            }
        }
        for (k, outline) in silhouette(&vertices, &s.surface.triangles, a, b)
            .into_iter()
            .enumerate()
        {
            out.push(Series::line(
                if k == 0 { o.kind() } else { "" },
                colors::OBSTACLE,
                outline,
            ));
        }
    }
    out
}

/// The silhouette of a triangle mesh seen along the axis other than `a` and `b`, projected
/// onto (a, b) and joined into polylines.
fn silhouette(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    a: usize,
    b: usize,
) -> Vec<Vec<(f64, f64)>> {
    use std::collections::BTreeMap;
    let view = 3 - a - b;
    // Vertices at one place (within 1 µm) are one vertex: parry's surfaces repeat a corner for
    // each face that meets there.
    let mut place: BTreeMap<[i64; 3], u32> = BTreeMap::new();
    let same_place: Vec<u32> = vertices
        .iter()
        .enumerate()
        .map(|(i, v)| {
            *place
                .entry(v.map(|x| (x * 1e6).round() as i64))
                .or_insert(i as u32)
        })
        .collect();
    // The facing of each triangle along the view: +1, -1, or 0 when seen edge-on.
    let mut faces: BTreeMap<(u32, u32), Vec<i8>> = BTreeMap::new();
    for t in triangles {
        let t = t.map(|i| same_place[i as usize]);
        let [p, q, r] = t.map(|i| vertices[i as usize]);
        let (u, w) = (
            [0, 1, 2].map(|i| q[i] - p[i]),
            [0, 1, 2].map(|i| r[i] - p[i]),
        );
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let length = n.iter().map(|x| x * x).sum::<f64>().sqrt();
        // Coordinates come from f32: a face seen edge-on has a normal off by ~1e-7.
        let facing = if n[view].abs() <= 1e-5 * length {
            0
        } else {
            n[view].signum() as i8
        };
        for (i, j) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            faces.entry((i.min(j), i.max(j))).or_default().push(facing);
        }
    }
    // Edges on the silhouette, as projected points rounded to 1 µm so that edges drawn on top
    // of each other (a box's top and bottom seen from above) count once.
    let key = |i: u32| {
        let p = vertices[i as usize];
        ((p[a] * 1e6).round() as i64, (p[b] * 1e6).round() as i64)
    };
    let mut segments = std::collections::BTreeSet::new();
    for (&(i, j), facing) in &faces {
        let same = facing.len() > 1 && facing.iter().all(|&f| f != 0 && f == facing[0]);
        let (p, q) = (key(i), key(j));
        if !same && p != q {
            segments.insert((p.min(q), p.max(q)));
        }
    }
    // Joined greedily into chains.
    let mut next: BTreeMap<(i64, i64), Vec<(i64, i64)>> = BTreeMap::new();
    for &(p, q) in &segments {
        next.entry(p).or_default().push(q);
        next.entry(q).or_default().push(p);
    }
    let mut chains = Vec::new();
    while let Some((&start, _)) = next.iter().find(|(_, ends)| !ends.is_empty()) {
        let mut chain = vec![start];
        let mut at = start;
        while let Some(to) = next.get_mut(&at).and_then(Vec::pop) {
            if let Some(back) = next.get_mut(&to) {
                back.retain(|&p| p != at);
            }
            chain.push(to);
            at = to;
        }
        // A chain that turns back on itself is cut there: a thick line's join degenerates at
        // a reversal and the plotting library then drops the stroke.
        let mut line = vec![chain[0]];
        for w in chain.windows(3) {
            let (d0, d1) = (
                (w[1].0 - w[0].0, w[1].1 - w[0].1),
                (w[2].0 - w[1].0, w[2].1 - w[1].1),
            );
            let (dot, cross) = (
                (d0.0 * d1.0 + d0.1 * d1.1) as f64,
                (d0.0 * d1.1 - d0.1 * d1.0) as f64,
            );
            line.push(w[1]);
            if dot < 0.0 && cross.abs() < 0.2 * -dot {
                chains.push(std::mem::replace(&mut line, vec![w[1]]));
            }
        }
        line.push(*chain.last().expect("a chain has a start"));
        chains.push(line);
    }
    chains
        .into_iter()
        .filter(|line| line.len() >= 2)
        .map(|line| {
            line.into_iter()
                .map(|(x, y)| (x as f64 * 1e-6, y as f64 * 1e-6))
                .collect()
        })
        .collect()
}

/// A panel drawing space projected onto axes (a, b), with the scene's obstacles at time `t`
/// added.
fn projection_panel(
    surfaces: &[ObstacleSurface],
    title: &str,
    (a, b): (usize, usize),
    mut series: Vec<Series>,
    t: f64,
) -> Panel {
    let span = horizontal_span(&series);
    series.extend(obstacle_outlines(surfaces, a, b, span, t));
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

/// The top (x-y) and side (x-z) views of the scene for the figure `file`, each with
/// `series(a, b)` (the points projected onto axes a, b) and the obstacles where they are at
/// time `t`.
///
/// # Errors
/// [`PlotError`] naming `file` when an obstacle's mesh file is refused.
fn two_views(
    file: &Path,
    scene: &Scene,
    t: f64,
    series: impl Fn(usize, usize) -> Vec<Series>,
) -> Result<Vec<Panel>, PlotError> {
    // Each mesh file is read once for both views.
    let surfaces = ObstacleSurface::of(scene).map_err(|e| PlotError {
        file: file.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok([
        (0usize, 1usize, "top view (x-y)"),
        (0, 2, "side view (x-z)"),
    ]
    .iter()
    .map(|&(a, b, title)| projection_panel(&surfaces, title, (a, b), series(a, b), t))
    .collect())
}

fn horizontal_span(series: &[Series]) -> (f64, f64) {
    series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)))
}

fn draw_snapshot(path: &Path, scene: &Scene, snap: &Snapshot, name: &str) -> Result<(), PlotError> {
    let panels = two_views(path, scene, snap.t, |a, b| {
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
    })?;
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
    let end = shapes.last().map_or(0.0, |(t, _)| *t);
    let panels = two_views(path, scene, end, |a, b| {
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
    })?;
    draw_grid(path, title, &panels, 2, (560, 520))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every obstacle kind is drawn, labelled, in the top and the side view.
    #[test]
    fn every_obstacle_kind_is_outlined_in_both_views() {
        let scene = crate::test_scenes::every_obstacle_kind();
        for (a, b) in [(0, 1), (0, 2)] {
            let surfaces = ObstacleSurface::of(&scene).unwrap();
            let outlines = obstacle_outlines(&surfaces, a, b, (0.0, 0.5), 0.0);
            let labels: Vec<&str> = outlines
                .iter()
                .map(|s| s.label.as_str())
                .filter(|l| !l.is_empty())
                .collect();
            let kinds: Vec<&str> = scene.obstacles.iter().map(|o| o.kind()).collect();
            assert_eq!(labels, kinds);
            assert!(outlines.iter().all(|s| s.points.len() >= 2
                && s.points.iter().all(|p| p.0.is_finite() && p.1.is_finite())));
        }
    }

    /// Outlines are the shapes' silhouettes: a ball's is a circle of its radius, a box turned
    /// 45° about z shows its diagonal from above, and a moving box is drawn where it is.
    #[test]
    fn outlines_follow_the_pose_and_the_motion() {
        let scene = Scene::from_ron_str(
            "outlines.ron",
            "(obstacles: [
                Ball(center: (0.3, 0.0, 0.1), radius: 0.02, friction: 0.5),
                Cuboid(center: (0, 0, 0), half_extents: (0.1, 0.1, 0.1), friction: 0.5,
                       rotation: (axis: (0, 0, 1), degrees: 45),
                       motion: Waypoints([(2.0, (0.0, 0.5, 0.0))])),
            ])",
        )
        .unwrap();
        let extent = |t: f64, kind: &str, axis: fn(&(f64, f64)) -> f64| {
            let surfaces = ObstacleSurface::of(&scene).unwrap();
            let outlines = obstacle_outlines(&surfaces, 0, 1, (0.0, 0.5), t);
            let mut owner = "";
            let mut values = Vec::new();
            for s in &outlines {
                if !s.label.is_empty() {
                    owner = if s.label == kind { kind } else { "" };
                }
                if owner == kind {
                    values.extend(s.points.iter().map(axis));
                }
            }
            let lo = values.iter().copied().fold(f64::MAX, f64::min);
            let hi = values.iter().copied().fold(f64::MIN, f64::max);
            (lo, hi)
        };
        let (lo, hi) = extent(0.0, "ball", |p| p.0);
        assert!(
            (lo - 0.28).abs() < 1e-4 && (hi - 0.32).abs() < 1e-4,
            "{lo} {hi}"
        );
        let half_diagonal = 0.1 * std::f64::consts::SQRT_2;
        let (lo, hi) = extent(0.0, "box", |p| p.0);
        assert!((hi - half_diagonal).abs() < 1e-4 && (lo + half_diagonal).abs() < 1e-4);
        let (lo, hi) = extent(1.0, "box", |p| p.1);
        assert!(
            (lo + hi - 0.5).abs() < 1e-4,
            "centred at y = 0.25 halfway: {lo} {hi}"
        );
    }
}
