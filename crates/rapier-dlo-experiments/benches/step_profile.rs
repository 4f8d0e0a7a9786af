//! Where one physics step's time goes, stage by stage.
//!
//! The free-motion scene (its 3D gripper path) at 20, 100 and 200 links, each with
//! `physics.self_collision` off and on, on the default articulated solver. Every physics step
//! is timed whole, and Rapier's counters (its `profiler` feature, with the multibody stages of
//! the vendored patch) split it into: rapier-dlo's own work around Rapier's step (joint springs,
//! gripper command, end loads, feature reading, health checks), propagating user changes,
//! broad phase, narrow phase, islands, the solver (constraint assembly, which includes each
//! constraint row's `M⁻¹ Jᵀ` solve, and the constraint iterations with the position update),
//! and, wherever in the step they run, the multibody stages: forward kinematics, body
//! Jacobians, mass factorisation and free accelerations. Beside each step's time it prints an
//! estimate of the floating-point work an `O(n)` articulated step needs without its contacts
//! (`flop_estimate`) and the contact points Rapier handed to the solver.
//!
//! The control rate is set to the physics rate so that every step is read whole (the shipped
//! scenes read features at 10 Hz, every sixth step: their share of rapier-dlo's own work is
//! smaller). The timers themselves cost time (two clock reads per stage per multibody), so the
//! totals here are a little above `sim_speed`'s, which is the bench for speed claims; this one
//! is for shares.
//!
//! `cargo bench --bench step_profile --features profiler` (about 30 s; `-- --quick` for 20
//! links only). `--json FILE` writes the rows.

use rapier_dlo::Scene;
use rapier_dlo::scene::{NonNegative, Positive};
use rapier_dlo::sim::DloWorld;
use rapier_dlo::sim::Script;
use rapier_dlo_experiments::scripted::{translating_command, with_links};
use rapier3d::counters::Counters;
use rapier3d::math::Vector;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// One stage's share of a step.
#[derive(Clone, Debug, Serialize)]
struct Stage {
    name: &'static str,
    /// Nesting: 0 for a part of the step, 1 for a part of the stage above it.
    depth: usize,
    us_per_step: f64,
}

/// One profiled rope.
#[derive(Clone, Debug, Serialize)]
struct Profile {
    links: usize,
    self_collision: bool,
    ndofs: usize,
    steps: usize,
    us_per_step: f64,
    /// The estimate of [`flop_estimate`] for the step's joint rows (contacts left out).
    flops_per_step: f64,
    constraint_rows: f64,
    /// Contact points handed to the solver per step (Rapier's count, speculative ones included).
    contacts: f64,
    stages: Vec<Stage>,
}

/// Seconds per stage, summed over the measured steps.
#[derive(Default)]
struct Totals {
    step: f64,
    rapier: f64,
    user_changes: f64,
    broad_phase: f64,
    narrow_phase: f64,
    islands: f64,
    body_update: f64,
    solver: f64,
    assembly: f64,
    resolution: f64,
    ccd: f64,
    forward_kinematics: f64,
    jacobians: f64,
    factorization: f64,
    free_acceleration: f64,
    constraint_rows: f64,
    contacts: f64,
}

impl Totals {
    fn add(&mut self, step: f64, c: &Counters, joint_rows: usize) {
        let s = |t: &rapier3d::counters::Timer| t.time().as_secs_f64();
        self.step += step;
        self.rapier += s(&c.step_time);
        self.user_changes += s(&c.stages.user_changes);
        self.broad_phase += s(&c.cd.broad_phase_time) + s(&c.cd.final_broad_phase_time);
        self.narrow_phase += s(&c.cd.narrow_phase_time);
        self.islands +=
            s(&c.stages.island_construction_time) + s(&c.stages.island_constraints_collection_time);
        self.body_update += s(&c.stages.update_time);
        self.solver += s(&c.stages.solver_time);
        self.assembly += s(&c.solver.velocity_assembly_time);
        self.resolution += s(&c.solver.velocity_resolution_time);
        self.ccd += s(&c.stages.ccd_time);
        self.forward_kinematics += s(&c.multibody.forward_kinematics_time);
        self.jacobians += s(&c.multibody.jacobians_time);
        self.factorization += s(&c.multibody.mass_factorization_time);
        self.free_acceleration += s(&c.multibody.free_acceleration_time);
        self.constraint_rows += joint_rows as f64;
        self.contacts += c.solver.ncontacts as f64;
    }
}

/// Floating-point operations an `O(n)` articulated step needs, counted from the recursion's
/// 6×6 algebra for spherical joints (a multiply-add is two):
/// - factorisation, per link: `U = Iᴬ S` (108 multiply-adds), `D = Sᵀ U` (54), `U D⁻¹` (54),
///   `Iᴬ − U D⁻¹ Uᵀ` (108) and the transport `Xᵀ Iᴬ X` as two dense 6×6 products (432);
/// - one solve `A x = b`, per link: about 100 multiply-adds (both passes), once for the free
///   accelerations and once per constraint row;
/// - forward kinematics, per link: one pose composition and two centre-of-mass shifts (~75);
/// - each constraint iteration, per row: a dot product and an update over all DoFs (`2 ndofs`
///   multiply-adds).
///
/// Contacts are left out: each adds a solve and its iterations as a row does, but how many
/// rows a contact point makes (and whether a speculative one is iterated) is the solver's.
fn flop_estimate(links: usize, ndofs: usize, rows: f64, iterations: usize) -> f64 {
    let n = links as f64;
    let factorization = n * 756.0;
    let solves = n * 100.0 * (1.0 + rows);
    let kinematics = n * 75.0;
    let iterations = iterations as f64 * rows * 2.0 * ndofs as f64;
    2.0 * (factorization + solves + kinematics + iterations)
}

/// The free-motion scene with `links` links (`with_links`, as `sim_speed` makes it), read every
/// physics step.
fn scene(base: &Scene, links: usize, self_collision: bool) -> Scene {
    let mut scene = with_links(base, links);
    scene.physics.self_collision = self_collision;
    scene.control_rate_hz = Positive::new(1.0 / scene.physics.dt.get()).expect("a rate");
    scene.settle_seconds = NonNegative::new(0.5).expect("a settling time");
    scene
}

fn profile(scene: &Scene, steps: usize) -> anyhow::Result<Profile> {
    let mut world = DloWorld::new(scene)?;
    let start = world.gripper_position().unwrap_or(Vector::ZERO);
    let script = scene.motion.clone().map(|m| Script::new(m, start));
    let period = world.control_period();
    world.physics.physics_pipeline.counters.enable();
    let warm_up = steps / 10;
    let mut totals = Totals::default();
    for step in 0..warm_up + steps {
        let r = world.gripper_position().unwrap_or(Vector::ZERO);
        let u = script
            .as_ref()
            .map_or(Vector::ZERO, |s| s.command(world.time() as f32, r, period));
        let command = translating_command(&world, u);
        let clock = Instant::now();
        world.step_command(&command)?;
        let wall = clock.elapsed().as_secs_f64();
        if step >= warm_up {
            // A joint's locked axes are its rows (the grippers' welds, nails); the rope's
            // contact-free joints between near links lock none.
            let joint_rows = world
                .physics
                .impulse_joints
                .iter()
                .map(|(_, joint)| joint.data.locked_axes.bits().count_ones() as usize)
                .sum();
            totals.add(wall, &world.physics.physics_pipeline.counters, joint_rows);
        }
    }
    let per_step = |seconds: f64| 1e6 * seconds / steps as f64;
    let multibody_stages = totals.forward_kinematics
        + totals.jacobians
        + totals.factorization
        + totals.free_acceleration;
    let stage = |name, depth, seconds| Stage {
        name,
        depth,
        us_per_step: per_step(seconds),
    };
    let stages = vec![
        stage(
            "rapier-dlo around Rapier's step",
            0,
            totals.step - totals.rapier,
        ),
        stage(
            "user changes (with forward kinematics)",
            0,
            totals.rapier
                - totals.broad_phase
                - totals.narrow_phase
                - totals.islands
                - totals.body_update
                - totals.solver
                - totals.ccd,
        ),
        stage("broad phase", 0, totals.broad_phase),
        stage("narrow phase", 0, totals.narrow_phase),
        stage("islands", 0, totals.islands),
        stage("body update", 0, totals.body_update),
        stage("solver", 0, totals.solver),
        stage("assembly (with each row's M⁻¹Jᵀ solve)", 1, totals.assembly),
        stage("iterations and position update", 1, totals.resolution),
        stage("CCD", 0, totals.ccd),
        stage("multibody stages, wherever they run", 0, multibody_stages),
        stage("forward kinematics (poses)", 1, totals.forward_kinematics),
        stage("body Jacobians", 1, totals.jacobians),
        stage("mass factorisation", 1, totals.factorization),
        stage("free accelerations", 1, totals.free_acceleration),
    ];
    let ndofs = world
        .physics
        .multibody_joints
        .multibodies()
        .map(|mb| mb.ndofs())
        .sum();
    let rows = totals.constraint_rows / steps as f64;
    let iterations = world.integration_parameters().num_internal_pgs_iterations;
    Ok(Profile {
        links: scene.dlo.links.get(),
        self_collision: scene.physics.self_collision,
        ndofs,
        steps,
        us_per_step: per_step(totals.step),
        flops_per_step: flop_estimate(scene.dlo.links.get(), ndofs, rows, iterations),
        constraint_rows: rows,
        contacts: totals.contacts / steps as f64,
        stages,
    })
}

fn print(profile: &Profile) {
    println!(
        "\n{} links, self-collision {}: {:.1} µs per step ({} steps, {} DoFs, {:.0} joint rows, \
         {:.1} contacts); without its contacts an O(n) step needs about {:.0} kflop, {:.1} µs at \
         10 Gflop/s",
        profile.links,
        if profile.self_collision { "on" } else { "off" },
        profile.us_per_step,
        profile.steps,
        profile.ndofs,
        profile.constraint_rows,
        profile.contacts,
        profile.flops_per_step / 1e3,
        profile.flops_per_step / 1e4,
    );
    for stage in &profile.stages {
        println!(
            "  {:indent$}{:<44} {:>9.1} µs {:>5.1}%",
            "",
            stage.name,
            stage.us_per_step,
            100.0 * stage.us_per_step / profile.us_per_step,
            indent = 2 * stage.depth,
        );
    }
}

fn main() -> anyhow::Result<()> {
    rapier_dlo_experiments::run_from_repository_root().expect("the repository root exists");
    if !cfg!(feature = "profiler") {
        // Without the feature Rapier's timers read zero: say so rather than print a profile of
        // nothing (and let a plain `cargo bench` go on to the other benches).
        eprintln!(
            "step_profile: skipped; Rapier's stage timers need \
             `cargo bench --bench step_profile --features profiler`"
        );
        return Ok(());
    }
    let mut quick = false;
    let mut json: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => quick = true,
            "--json" => json = args.next().map(PathBuf::from),
            // `cargo bench` passes `--bench`.
            _ => {}
        }
    }
    let base = Scene::load("scenes/free_motion.ron")?;
    let sizes: &[(usize, usize)] = if quick {
        &[(20, 600)]
    } else {
        &[(20, 1200), (100, 300), (200, 120)]
    };
    let mut profiles = Vec::new();
    for &(links, steps) in sizes {
        for self_collision in [false, true] {
            let profile = profile(&scene(&base, links, self_collision), steps)?;
            print(&profile);
            profiles.push(profile);
        }
    }
    if let Some(path) = json {
        std::fs::write(&path, serde_json::to_string_pretty(&profiles)?)?;
        println!("\nwrote {}", path.display());
    }
    Ok(())
}
