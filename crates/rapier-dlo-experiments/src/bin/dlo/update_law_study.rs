//! Why the update's `lambda` changes how fast task 1 converges: for each law and lambda, task 1
//! on the nominal rope with the 5-minute model, and how much motion the adapted Jacobian
//! predicts for the command actually applied, against the simulation's own finite-difference
//! Jacobian (`|J_hat u| / |J u|`; below 1 the controller thinks it moves less than it does,
//! so it commands more). A run the physics stops is reported at the end and the study exits
//! non-zero, as the task runs do.
//!
//! ```text
//! cargo run --release --bin dlo -- update-law-study
//! ```

use anyhow::Context;
use nalgebra::DVector;
use rapier_dlo::Scene;
use rapier_dlo::control::{AdaptiveController, Controller, Goal, UpdateLaw};
use rapier_dlo::scene::TaskKind;
use rapier_dlo::sim::DloWorld;
use rapier_dlo::sim::oracle_jacobian;
use rapier_dlo_experiments::terminal;
use rapier_dlo_experiments::{model_cache, tasks};
use rapier3d::math::Vector;
use std::path::PathBuf;

/// Task 1 with each update law and lambda, against the simulation's Jacobian.
#[derive(clap::Args)]
pub struct Args {
    /// The task scene (RON); a fixed-target task.
    #[arg(long, default_value = "scenes/task1_fixed_target.ron")]
    scene: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let scene = Scene::load(&args.scene)?;
    let model = model_cache::ensure_model(&scene, &options)
        .with_context(|| format!("the model of {}", args.scene.display()))?;
    let TaskKind::FixedTarget { feature, position } = tasks::task_of(&scene)?.kind.clone() else {
        anyhow::bail!("task 1 is a fixed-target task");
    };
    let goal = Goal::point(feature, Vector::from(position));
    println!(
        "{:<20} {:>8} {:>14} {:>16} {:>22} {:>22}",
        "law",
        "lambda",
        "time to 5 mm",
        "max command m/s",
        "|J_hat u|/|J u| 0-5 s",
        "|J_hat u|/|J u| 5-10 s"
    );
    let cases = [
        (
            "offline model only",
            UpdateLaw::EnergyNormalised,
            f64::NAN,
            false,
        ),
        ("energy-normalised", UpdateLaw::EnergyNormalised, 0.01, true),
        ("energy-normalised", UpdateLaw::EnergyNormalised, 1.0, true),
        ("energy-normalised", UpdateLaw::EnergyNormalised, 10.0, true),
        (
            "energy-normalised",
            UpdateLaw::EnergyNormalised,
            100.0,
            true,
        ),
        ("raw SI", UpdateLaw::Raw, 10.0, true),
        ("network units", UpdateLaw::NetworkUnits, 10.0, true),
    ];
    let mut stops = Vec::new();
    for (label, law, lambda, online) in cases {
        let mut params = tasks::adaptive_params(&scene, online)?;
        params.update_law = law;
        if online {
            params.lambda = lambda;
        }
        let mut controller = AdaptiveController::new(model.clone(), params);
        let mut world = DloWorld::new(&scene)?;
        let (mut reached, mut max_u) = (None, 0.0f32);
        let (mut early, mut late) = (Vec::new(), Vec::new());
        let mut last = Vector::ZERO;
        let mut u = [0.0f32; 3];
        // A run the physics stops (a weld pulled open, a blow-up) ends there and is reported,
        // as in the task runs: the other laws still run.
        let mut stopped = None;
        while world.time() < 40.0 {
            let t = world.time();
            let error = (world.features()[feature.index()] - goal.position).length();
            if error < 5e-3 && reached.is_none() {
                reached = Some(t);
            }
            let true_j = oracle_jacobian(&world, &[feature])?;
            let last_command = last.to_array();
            let obs = world.observation(t, &last_command);
            controller.command(&obs, &goal, &mut u)?;
            let estimate = controller.estimate(world.flat_features(), obs.gripper_poses, feature);
            match world.step_command(&u) {
                Ok(applied) => last = Vector::from_slice(applied),
                Err(error) => {
                    stopped = Some(format!("{label}, lambda {lambda}: {error}"));
                    break;
                }
            }
            max_u = max_u.max(last.length());
            let applied = DVector::from_vec(vec![last.x as f64, last.y as f64, last.z as f64]);
            if applied.norm() > 1e-4 {
                let ratio = (&estimate * &applied).norm() / (&true_j * &applied).norm();
                if t < 5.0 {
                    early.push(ratio);
                } else if t < 10.0 {
                    late.push(ratio);
                }
            }
        }
        let median = |mut v: Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
        };
        println!(
            "{label:<20} {:>8} {:>14} {max_u:>16.3} {:>22.2} {:>22.2}",
            if online {
                format!("{lambda}")
            } else {
                "-".into()
            },
            reached.map_or("never".into(), |t| format!("{t:.1} s")),
            median(early),
            median(late)
        );
        stops.push(stopped);
    }
    Ok(terminal::ensure_no_failed_runs(
        stops.iter().map(Option::as_deref),
    )?)
}
