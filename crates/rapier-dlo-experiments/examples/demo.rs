//! The newcomer's tour, no arguments: collect a small data set, train the RBFN, run task 1
//! (5th feature to a point) with and without the online update, print the summary and where
//! the plots are.
//!
//! ```text
//! cargo run --release --example demo
//! ```
//! Everything goes to `out/demo/`.

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::learn::train;
use rapier_dlo_experiments::terminal;
use rapier_dlo_experiments::{report, tasks};
use std::path::Path;

fn main() -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let out = Path::new("out/demo");
    let mut scene = Scene::load("scenes/task1_fixed_target.ron")?;
    let minutes = 3.0;
    println!("1/3 collecting {minutes} simulated minutes of random open-loop gripper motion");
    let clock = std::time::Instant::now();
    let data = collect(&scene, minutes, &options)?;
    data.save(&out.join("data.csv"))?;
    terminal::ensure_no_dropped_episodes(&data)?;
    println!(
        "    {} samples in {:.1} s -> {}",
        data.len(),
        clock.elapsed().as_secs_f64(),
        out.join("data.csv").display()
    );

    println!(
        "2/3 training the RBFN ({} neurons, {} epochs)",
        scene.training.neurons, scene.training.epochs
    );
    let (model, report) = train(&[&data], &scene.training, options.progress)?;
    let model_path = out.join("model.ron");
    model.save(&model_path)?;
    println!(
        "    final loss {:.4} after {:.1} s -> {}",
        report.epoch_loss.last().copied().unwrap_or(f64::NAN),
        report.kmeans_seconds + report.train_seconds,
        model_path.display()
    );

    println!("3/3 task 1 with and without the online update");
    if let Some(task) = scene.task.as_mut() {
        task.model = model_path.display().to_string();
    }
    let runs = tasks::run_both(&scene, &model, &options)?;
    let files = report::write_task_outputs(out, &scene, &runs)?;
    println!();
    println!(
        "{:<32} {:>14} {:>14} {:>14}",
        "run", "time to goal", "final error", "max command"
    );
    for run in &runs {
        let s = &run.summary;
        println!(
            "{:<32} {:>12} s {:>11.2} mm {:>10.3} m/s",
            s.controller,
            s.time_to_goal_s
                .map_or("never".into(), |t| format!("{t:.1}")),
            s.final_error_m * 1e3,
            s.max_command_m_s
        );
    }
    println!("\nplots and logs:");
    for f in files {
        println!("  {}", f.display());
    }
    Ok(terminal::ensure_no_failed_runs(
        runs.iter().map(|r| r.summary.blow_up.as_deref()),
    )?)
}
