//! A live view of a scene on the Rapier testbed, the Rapier ecosystem's own viewer (cargo
//! feature `viewer`; about 400 more crates and ten minutes to build on two cores).
//!
//! ```text
//! cargo run --release --features viewer --example view -- scenes/task2_cylinder_path.ron
//! cargo run --release --features viewer --example view -- scenes/free_motion.ron --replay out/free_motion
//! cargo run --release --features viewer --example view -- scenes/task1_fixed_target.ron \
//!     --frames 10 --screenshot out/view.png
//! ```
//!
//! A task scene runs its controller live (the task's cached model, made on first use as by
//! `run_scene`); a scripted scene runs its gripper motion; `--replay DIR` plays a finished run
//! back from its link poses (`links.csv`, or a task's `links_online.csv`, `--offline` for
//! `links_offline.csv`). The rope's capsules and the obstacles are the testbed's own
//! colliders; drawn over them: the features (blue points), the target feature and its desired
//! point (red; every target and its point for a shape), the desired path, the nails (black),
//! the grippers and the clamp (axes). One control period per frame. Keys are the testbed's:
//! T pauses and resumes, S steps one period, R restarts; the panel shows the task and model
//! errors and switches the online update.

use anyhow::Context;
use clap::Parser;
use kiss3d::color::Color;
use kiss3d::glamx::Vec3 as ViewVec3;
use rapier_dlo::control::AdaptiveController;
use rapier_dlo::scene::{HeldEnd, TaskKind};
use rapier_dlo::sim::{DloWorld, Script};
use rapier_dlo::{Feature, Scene};
use rapier_dlo_experiments::model_cache;
use rapier_dlo_experiments::scripted::translating_command;
use rapier_dlo_experiments::tasks::{TaskRunner, adaptive_params};
use rapier_dlo_experiments::terminal;
use rapier_testbed3d::{ExampleEntry, TestbedViewer, egui};
use rapier3d::math::{Pose, Rotation, Vector};
use std::path::{Path, PathBuf};

/// Watch a rapier-dlo scene live on the Rapier testbed.
#[derive(Parser)]
struct Args {
    /// The scene file (RON).
    scene: PathBuf,
    /// Replay the finished run in this output directory instead of simulating.
    #[arg(long)]
    replay: Option<PathBuf>,
    /// Tasks: start with the online update off (and replay `links_offline.csv`).
    #[arg(long)]
    offline: bool,
    /// Render this many frames, save `--screenshot` and exit.
    #[arg(long, requires = "screenshot")]
    frames: Option<usize>,
    /// Where `--frames` saves the last frame (PNG).
    #[arg(long, requires = "frames")]
    screenshot: Option<PathBuf>,
}

const ROPE: Color = Color::new(0.12, 0.47, 0.71, 1.0);
const OBSTACLE: Color = Color::new(0.55, 0.34, 0.29, 1.0);
const FEATURE: Color = Color::new(0.05, 0.2, 0.6, 1.0);
const TARGET: Color = Color::new(0.84, 0.15, 0.16, 1.0);
const PATH: Color = Color::new(1.0, 0.5, 0.05, 1.0);
const NAIL: Color = Color::new(0.0, 0.0, 0.0, 1.0);

/// What moves the rope each period.
enum Driver {
    Task {
        runner: Box<TaskRunner>,
        controller: Box<AdaptiveController>,
        running: bool,
    },
    Script(Option<Script>),
    Replay {
        poses: Vec<Vec<f32>>,
        next: usize,
    },
}

/// One run: the world and what drives it.
struct Run {
    world: DloWorld,
    driver: Driver,
    status: String,
}

impl Run {
    fn new(scene: &Scene, args: &Args, reporter: &terminal::Reporter) -> anyhow::Result<Run> {
        let world = DloWorld::new(scene)?;
        let driver = if let Some(dir) = &args.replay {
            Driver::Replay {
                poses: read_link_poses(&replay_file(dir, scene, args.offline))?,
                next: 0,
            }
        } else if scene.task.is_some() {
            // The first use of a task collects and trains its model: say so on stderr.
            let options = reporter.options();
            let model = model_cache::ensure_model(scene, &options)?;
            let online = !args.offline;
            let controller = AdaptiveController::new(model, adaptive_params(scene, online)?);
            let runner = TaskRunner::new(scene, &world, &controller, online)?;
            Driver::Task {
                runner: Box::new(runner),
                controller: Box::new(controller),
                running: true,
            }
        } else {
            let start = world.gripper_position();
            Driver::Script(
                scene
                    .motion
                    .clone()
                    .zip(start)
                    .map(|(m, r)| Script::new(m, r)),
            )
        };
        Ok(Run {
            world,
            driver,
            status: "running".into(),
        })
    }

    /// Advances one control period.
    fn step(&mut self) -> anyhow::Result<()> {
        let world = &mut self.world;
        match &mut self.driver {
            Driver::Task {
                runner,
                controller,
                running,
            } => {
                if *running {
                    *running = runner.step(world, controller.as_mut())?;
                    if !*running {
                        self.status = match &runner.summary().blow_up {
                            Some(failure) => format!("stopped: {failure}"),
                            None => "finished".into(),
                        };
                    }
                }
            }
            Driver::Script(script) => {
                let command = match (script, world.gripper_position()) {
                    (Some(script), Some(r)) => {
                        script.command(world.time() as f32, r, world.control_period())
                    }
                    _ => Vector::ZERO,
                };
                if let Err(e) = world.step_command(&translating_command(world, command)) {
                    self.status = format!("stopped: {e}");
                }
            }
            Driver::Replay { poses, next } => {
                if let Some(row) = poses.get(*next) {
                    let links = world.dlo().links().to_vec();
                    for (link, pose) in links.iter().zip(row[1..].chunks(7)) {
                        let position = Pose::from_parts(
                            Vector::new(pose[0], pose[1], pose[2]),
                            Rotation::from_xyzw(pose[3], pose[4], pose[5], pose[6]),
                        );
                        world.physics.bodies[*link].set_position(position, false);
                    }
                    *next += 1;
                } else {
                    self.status = "end of the replay".into();
                }
            }
        }
        Ok(())
    }

    fn time(&self) -> f64 {
        match &self.driver {
            Driver::Replay { poses, next } => poses
                .get(next.saturating_sub(1))
                .map_or(0.0, |r| r[0] as f64),
            _ => self.world.time(),
        }
    }
}

/// The link-pose CSV a replay reads in `dir`.
fn replay_file(dir: &Path, scene: &Scene, offline: bool) -> PathBuf {
    match (scene.task.is_some(), offline) {
        (false, _) => dir.join("links.csv"),
        (true, false) => dir.join("links_online.csv"),
        (true, true) => dir.join("links_offline.csv"),
    }
}

fn read_link_poses(path: &Path) -> anyhow::Result<Vec<Vec<f32>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .skip(1)
        .enumerate()
        .map(|(i, line)| {
            line.split(',')
                .map(|v| v.trim().parse::<f32>())
                .collect::<Result<Vec<_>, _>>()
                .with_context(|| format!("{}: line {}", path.display(), i + 2))
        })
        .collect()
}

fn v(p: Vector) -> ViewVec3 {
    ViewVec3::new(p.x, p.y, p.z)
}

fn draw_axes(viewer: &mut TestbedViewer, at: Vector, size: f32) {
    let window = viewer.window_mut();
    for (axis, color) in [
        (Vector::X, Color::new(0.9, 0.1, 0.1, 1.0)),
        (Vector::Y, Color::new(0.1, 0.7, 0.1, 1.0)),
        (Vector::Z, Color::new(0.1, 0.1, 0.9, 1.0)),
    ] {
        window.draw_line(v(at), v(at + axis * size), color, 3.0, false);
    }
}

/// The features, target, path, nails, gripper and clamp over the testbed's colliders.
fn draw_overlays(viewer: &mut TestbedViewer, scene: &Scene, run: &Run) {
    let world = &run.world;
    let size = 0.06 * scene.dlo.length.get();
    // The clamp, or the gripper holding the near end where it has moved to.
    let near = world
        .dlo()
        .gripper_pose(&world.physics.bodies, HeldEnd::Near)
        .map_or(Vector::from(scene.dlo.fixed_end), |p| p.translation);
    draw_axes(viewer, near, size);
    if let Some(gripper) = world.gripper_position() {
        draw_axes(viewer, gripper, size);
    }
    // Points on the rope's surface, not inside its capsules, so they show from above.
    let lift = 1.2 * scene.dlo.radius.get() * Vector::Z;
    let window = viewer.window_mut();
    for f in world.features() {
        window.draw_point(v(*f + lift), FEATURE, 8.0);
    }
    if let Some(task) = &scene.task
        && let TaskKind::Path { waypoints, .. } = &task.kind
    {
        for pair in waypoints.windows(2) {
            let (a, b) = (Vector::from(pair[0].1), Vector::from(pair[1].1));
            window.draw_line(v(a), v(b), PATH, 2.0, false);
        }
    }
    if let Driver::Task { runner, .. } = &run.driver {
        // A shape task's every target, else the active one.
        let goals: Vec<(Feature, Vector)> = match scene.task.as_ref().map(|t| &t.kind) {
            Some(TaskKind::Shape { targets }) => targets
                .iter()
                .map(|(f, p)| (*f, Vector::from(*p)))
                .collect(),
            _ => vec![runner.goal()],
        };
        for (feature, desired) in goals {
            window.draw_point(v(world.features()[feature.index()] + lift), TARGET, 12.0);
            window.draw_point(v(desired), TARGET, 16.0);
            window.draw_line(
                v(world.features()[feature.index()]),
                v(desired),
                TARGET,
                1.5,
                false,
            );
        }
        for nail in runner.nail_points() {
            window.draw_point(v(nail), NAIL, 14.0);
        }
    }
}

/// The panel: time, errors, the online-update switch.
fn draw_panel(viewer: &mut TestbedViewer, run: &mut Run) {
    let t = run.time();
    let status = run.status.clone();
    let world = &run.world;
    let mut lines = vec![format!("t = {t:.1} s  ({status})")];
    let mut online = None;
    if let Driver::Task {
        runner, controller, ..
    } = &mut run.driver
    {
        let (feature, desired) = runner.goal();
        let error = (world.features()[feature.index()] - desired).length();
        lines.push(format!("task error: {:.2} mm ({feature})", 1e3 * error));
        if let Some(row) = runner.log().last() {
            lines.push(format!(
                "model error ||e_w||: {:.2} mm/s",
                1e3 * row.model_error
            ));
        }
        online = Some(controller);
    }
    lines.push(format!(
        "weld gap {:.3} mm, links {}",
        1e3 * world.gripper_gap(),
        world.dlo().links().len()
    ));
    viewer.window_mut().draw_ui(|ctx| {
        egui::Window::new("rapier-dlo").show(ctx, |ui| {
            for line in &lines {
                ui.label(line);
            }
            if let Some(controller) = online {
                let mut on = controller.params().online_update;
                if ui.checkbox(&mut on, "online update (eq. 12)").changed() {
                    controller.set_online_update(on);
                }
            }
            ui.label("T: pause/resume  S: one period  R: restart");
        });
    });
}

async fn run(args: Args) -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let scene = Scene::load(&args.scene)?;
    let name: &'static str = Box::leak(
        args.scene
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned())
            .into_boxed_str(),
    );
    let mut viewer = TestbedViewer::new(vec![ExampleEntry::new("rapier-dlo", name)]).await;
    let mut frames = 0;
    loop {
        // Forgets the last run's render nodes (a restart keeps the camera).
        viewer.clear_scene();
        let mut run = Run::new(&scene, &args, &reporter)
            .with_context(|| format!("{}", args.scene.display()))?;
        // The testbed draws the DLO world's own Rapier world; the run steps it.
        viewer.set_world(&mut run.world.physics);
        let links: Vec<_> = run.world.dlo().links().to_vec();
        for (handle, collider) in run.world.physics.colliders.iter() {
            let on_rope = collider.parent().is_some_and(|b| links.contains(&b));
            viewer.set_initial_collider_color(handle, if on_rope { ROPE } else { OBSTACLE });
        }
        let length = scene.dlo.length.get();
        let at = Vector::from(scene.dlo.fixed_end) + 0.45 * length * Vector::X;
        viewer.set_up_axis(ViewVec3::Z);
        viewer.look_at(v(at + length * Vector::new(0.3, -1.6, 0.9)), v(at));
        loop {
            let open = viewer.render_frame(&mut run.world.physics).await;
            if !open {
                break;
            }
            frames += 1;
            if let (Some(limit), Some(path)) = (args.frames, &args.screenshot)
                && frames >= limit
            {
                viewer
                    .window()
                    .snap_image()
                    .save(path)
                    .with_context(|| format!("writing {}", path.display()))?;
                println!("wrote {} after {frames} frames", path.display());
                return Ok(());
            }
            if viewer.simulating() {
                run.step()?;
            }
            draw_overlays(&mut viewer, &scene, &run);
            draw_panel(&mut viewer, &mut run);
        }
        if viewer.quitting() {
            return Ok(());
        }
    }
}

#[kiss3d::main]
async fn main() {
    if let Err(e) = run(Args::parse()).await {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
