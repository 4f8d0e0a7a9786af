//! Headless runs of a scripted scene: the gripper follows the scene's open-loop motion, and
//! every control step is logged.
//!
//! Owns the trajectory log format (CSV) and the run summary (JSON). Reads the world through its
//! public API only.

use super::render3d::{
    self, ANIMATION_FRAME_MS, ANIMATION_FRAME_SECONDS, Moment, centre_line_from_poses,
};
use super::report::draw_shape_sequence;
use super::task_log::link_poses_header;
use rapier_dlo::scene::{Count, Positive, Scene};
use rapier_dlo::sim::RunOptions;
use rapier_dlo::sim::{DloWorld, InvariantReading, Script, SimError};
use rapier3d::math::Vector;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An error of a headless run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The simulation failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// An output file could not be written.
    #[error("{file}: cannot write: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] super::plot::PlotError),
}

/// What a run measured, written as `summary.json`.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RunSummary {
    /// Simulated seconds after settling.
    pub sim_seconds: f64,
    /// Wall-clock seconds of the run (settling excluded).
    pub wall_seconds: f64,
    /// Simulated seconds per wall second.
    pub real_time_factor: f64,
    /// Physics steps.
    pub steps: u64,
    /// The worst value of each physical invariant seen at any control step (settling
    /// included).
    pub invariants: InvariantReading,
    /// Whether the simulation produced NaN or infinity (the run stops there).
    pub nan_detected: bool,
    /// The physics failure that stopped the run (non-finite state or a broken invariant).
    pub blow_up: Option<String>,
    /// Largest feature speed seen, m/s.
    pub max_feature_speed_m_s: f32,
}

/// One logged control step.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Gripper position.
    pub gripper: Vector,
    /// Gripper velocity applied over the last period.
    pub gripper_velocity: Vector,
    /// Feature positions.
    pub features: Vec<Vector>,
}

/// Runs the scene's script for `scene.duration` seconds, calling `on_sample` at every control
/// step (time 0 included). A blow-up or a broken invariant ends the run with `blow_up` set
/// (and `nan_detected` for a blow-up) rather than an error, so the summary still reports what
/// happened.
///
/// # Errors
/// [`SimError`] when the world cannot be built (an invalid scene, a blow-up or a broken
/// invariant while settling).
pub fn run_scripted(
    scene: &Scene,
    options: &RunOptions<'_>,
    mut on_sample: impl FnMut(&DloWorld),
) -> Result<RunSummary, SimError> {
    let mut world = DloWorld::with_setup(scene, options.setup)?;
    let start = world.gripper_position().unwrap_or(Vector::ZERO);
    let script = scene.motion.clone().map(|m| Script::new(m, start));
    let period = world.control_period();
    let controls = (scene.duration.get() / period).round() as u64;
    let mut summary = RunSummary::default();
    let clock = Instant::now();
    on_sample(&world);
    for _ in 0..controls {
        let r = world.gripper_position().unwrap_or(Vector::ZERO);
        let u = script
            .as_ref()
            .map_or(Vector::ZERO, |s| s.command(world.time() as f32, r, period));
        match world.step_command(&translating_command(&world, u)) {
            Ok(_) => {}
            Err(e) if e.is_physics_failure() => {
                summary.nan_detected = matches!(e, SimError::NonFinite { .. });
                summary.blow_up = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e),
        }
        let speed = world
            .feature_velocities()
            .iter()
            .map(|v| v.length())
            .fold(0.0, f32::max);
        summary.max_feature_speed_m_s = summary.max_feature_speed_m_s.max(speed);
        on_sample(&world);
    }
    summary.wall_seconds = clock.elapsed().as_secs_f64();
    summary.sim_seconds = world.time();
    summary.steps = world.steps();
    summary.invariants = world.invariants().run_maxima();
    summary.real_time_factor = summary.sim_seconds / summary.wall_seconds.max(1e-9);
    Ok(summary)
}

/// The command for `world` of a scripted motion, which moves the paper's translating gripper
/// at the linear velocity `u`: `u` itself, or nothing when the rope is not held. Any other
/// gripper gets [`SimError::CommandDimension`] from the step.
pub fn translating_command(world: &DloWorld, u: Vector) -> Vec<f32> {
    if world.grippers().is_empty() {
        Vec::new()
    } else {
        u.to_array().to_vec()
    }
}

/// The RMS distance between the feature points of two runs sampled at the same control
/// periods (flat `x, y, z` per feature, as [`DloWorld::flat_features`]), m; `None` when the
/// runs have different lengths (e.g. one stopped early).
///
/// ```
/// use rapier_dlo_experiments::scripted::feature_rms_distance;
/// let a = vec![vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0]];
/// let b = vec![vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.002]];
/// let rms = feature_rms_distance(&a, &b).unwrap();
/// assert!((rms - 0.002 / 2f64.sqrt()).abs() < 1e-9);
/// ```
pub fn feature_rms_distance(a: &[Vec<f32>], b: &[Vec<f32>]) -> Option<f64> {
    if a.len() != b.len() {
        return None;
    }
    let (mut sum, mut count) = (0.0f64, 0usize);
    for (x, y) in a.iter().zip(b) {
        for (p, q) in x.chunks_exact(3).zip(y.chunks_exact(3)) {
            sum += p
                .iter()
                .zip(q)
                .map(|(u, v)| ((u - v) as f64).powi(2))
                .sum::<f64>();
            count += 1;
        }
    }
    (count > 0).then(|| (sum / count as f64).sqrt())
}

/// The rope, its features and the gripper now, for the 3D figures.
fn moment(world: &DloWorld) -> Moment {
    let link_length = world.dlo().constants().link_length;
    Moment {
        t: world.time(),
        centre_line: centre_line_from_poses(&world.link_poses(), link_length),
        features: world.features().to_vec(),
        gripper: world.gripper_position(),
        other_rods: world.other_rods().centre_lines(&world.physics.bodies),
        ..Moment::default()
    }
}

/// Header of `trajectory.csv` for `m` features.
pub fn trajectory_header(m: usize) -> String {
    let mut h = String::from("t,r_x,r_y,r_z");
    for i in 1..=m {
        for a in ["x", "y", "z"] {
            h.push_str(&format!(",x{i}_{a}"));
        }
    }
    h
}

/// Runs a scripted scene and writes `dir/trajectory.csv`, `dir/links.csv` (every link's pose),
/// `dir/summary.json`, `dir/shape_sequence.png` (the rope at six times, the gripper's path and
/// the obstacles in a top and a side view), and in perspective `dir/sequence3d.png` (the same
/// six shapes overlaid), `dir/scene3d_end.png` (the last moment) and `dir/animation.gif` (the
/// whole run, a frame every half second).
///
/// # Errors
/// [`RunError::Sim`] as [`run_scripted`], [`RunError::Io`] naming a file that could not be
/// written.
pub fn run_to_dir(
    scene: &Scene,
    dir: &Path,
    options: &RunOptions<'_>,
) -> Result<RunSummary, RunError> {
    let io = |file: &Path| {
        let file = file.to_path_buf();
        move |source| RunError::Io {
            file: file.clone(),
            source,
        }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let csv_path = dir.join("trajectory.csv");
    let links_path = dir.join("links.csv");
    let create = |path: &Path| {
        std::fs::File::create(path)
            .map(std::io::BufWriter::new)
            .map_err(io(path))
    };
    let (mut csv, mut links_csv) = (create(&csv_path)?, create(&links_path)?);
    writeln!(csv, "{}", trajectory_header(scene.features.count.get())).map_err(io(&csv_path))?;
    writeln!(links_csv, "{}", link_poses_header(scene.dlo.links.get())).map_err(io(&links_path))?;
    let mut write_error = None;
    let (mut line, mut links_line) = (String::new(), String::new());
    // Six shapes over the run for the sequence figure, and the gripper's whole path.
    let period = scene.control_period();
    let periods = (scene.duration.get() / period).round() as u64;
    let every = (periods / 5).max(1);
    let frame_every = ((ANIMATION_FRAME_SECONDS / period).round() as u64).max(1);
    let (mut shapes, mut frames, mut gripper, mut sample) =
        (Vec::new(), Vec::new(), Vec::new(), 0u64);
    let summary = run_scripted(scene, options, |w| {
        let shape = sample.is_multiple_of(every) || sample == periods;
        let frame = sample.is_multiple_of(frame_every) || sample == periods;
        if shape || frame {
            let now = moment(w);
            if shape {
                shapes.push(now.clone());
            }
            if frame {
                frames.push(now);
            }
        }
        sample += 1;
        if let Some(g) = w.gripper_position() {
            gripper.push(glam::Vec3::new(g.x, g.y, g.z));
        }
        use std::fmt::Write as _;
        line.clear();
        let r = w.gripper_position().unwrap_or(Vector::ZERO);
        let _ = write!(line, "{:.4},{},{},{}", w.time(), r.x, r.y, r.z);
        for p in w.features() {
            let _ = write!(line, ",{},{},{}", p.x, p.y, p.z);
        }
        links_line.clear();
        let _ = write!(links_line, "{:.4}", w.time());
        for v in w.link_poses() {
            let _ = write!(links_line, ",{v}");
        }
        for (file, path, text) in [
            (&mut csv, &csv_path, &line),
            (&mut links_csv, &links_path, &links_line),
        ] {
            if let Err(e) = writeln!(file, "{text}")
                && write_error.is_none()
            {
                write_error = Some((path.clone(), e));
            }
        }
    })?;
    if let Some((path, e)) = write_error {
        return Err(io(&path)(e));
    }
    csv.flush().map_err(io(&csv_path))?;
    links_csv.flush().map_err(io(&links_path))?;
    let name = dir
        .file_name()
        .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into());
    let title = format!("{name}: the rope over the run");
    let lines: Vec<(f64, Vec<glam::Vec3>)> = shapes
        .iter()
        .map(|m| (m.t, m.centre_line.clone()))
        .collect();
    draw_shape_sequence(
        &dir.join("shape_sequence.png"),
        scene,
        &title,
        &lines,
        &gripper,
    )?;
    render3d::draw_sequence(&dir.join("sequence3d.png"), scene, &name, &shapes, &gripper)?;
    if let Some(last) = frames.last() {
        render3d::draw_scene(&dir.join("scene3d_end.png"), scene, &name, last, &gripper)?;
    }
    render3d::draw_animation(
        &dir.join("animation.gif"),
        scene,
        &name,
        &frames,
        &gripper,
        ANIMATION_FRAME_MS,
    )?;
    let json_path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    std::fs::write(&json_path, json).map_err(io(&json_path))?;
    Ok(summary)
}

/// `base` with its rope cut into `links` links, made thinner where a link would be shorter
/// than 2.5 rope radii (so that a link stays longer than the rope is thick); the speed benches'
/// ropes from 20 to 200 links.
///
/// # Panics
/// For `links == 0`.
pub fn with_links(base: &Scene, links: usize) -> Scene {
    let mut scene = base.clone();
    scene.dlo.links = Count::new(links).expect("at least one link");
    let fits = 0.4 * scene.dlo.length.get() / links as f32;
    if scene.dlo.radius.get() > fits {
        scene.dlo.radius = Positive::new(fits).expect("a positive radius");
    }
    scene
}
