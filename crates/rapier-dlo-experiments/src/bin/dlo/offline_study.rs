//! The paper's offline study: models trained on 5 and 60 minutes of open-loop data, compared
//! on a separate minute of test data against a constant-Jacobian floor.
//!
//! ```text
//! cargo run --release --bin dlo -- offline-study --out out/offline
//! ```
//! writes `metrics.json`, `offline_ydot.png`, `offline_rdot.png`, and the data sets and models
//! it made under `data/` and `models/`.

use anyhow::Context;

use rapier_dlo::collect::collect as collect_data;
use rapier_dlo::learn::eval::{ConstantJacobian, Metrics, Predictions, evaluate};
use rapier_dlo::learn::{Dataset, train};
use rapier_dlo::{Feature, Scene};
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::plot::{Panel, Series, colors, draw_grid};
use rapier_dlo_experiments::terminal;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Reproduce the offline modelling study.
#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "out/offline")]
    out: PathBuf,
    /// Scene with the DLO, the `collect` and the `training` settings.
    #[arg(long, default_value = "scenes/free_motion.ron")]
    scene: PathBuf,
    /// Minutes of the two training sets.
    #[arg(long, num_args = 2, default_values_t = [5.0, 60.0])]
    train_minutes: Vec<f64>,
    /// Minutes of the test set.
    #[arg(long, default_value_t = 1.0)]
    test_minutes: f64,
    /// Target feature, 1-based.
    #[arg(long, default_value_t = 5)]
    target: usize,
}

#[derive(Serialize)]
struct ModelMetrics {
    #[serde(flatten)]
    metrics: Metrics,
    train_samples: usize,
    train_seconds: f64,
    collect_seconds: f64,
}

#[derive(Serialize)]
struct Study {
    scene: String,
    target_feature: usize,
    test_samples: usize,
    models: BTreeMap<String, ModelMetrics>,
}

fn collect(
    scene: &Scene,
    minutes: f64,
    seed: u64,
    path: &Path,
    options: &RunOptions<'_>,
) -> anyhow::Result<(Dataset, f64)> {
    let mut scene = scene.clone();
    scene.collect.seed = seed;
    let clock = std::time::Instant::now();
    let data = collect_data(&scene, minutes, options)?;
    let seconds = clock.elapsed().as_secs_f64();
    data.save(path)?;
    println!(
        "collected {minutes} min (seed {seed}) in {seconds:.1} s -> {}",
        path.display()
    );
    terminal::ensure_no_dropped_episodes(&data)?;
    Ok((data, seconds))
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let reporter = terminal::Reporter::new();
    let options = reporter.options();
    let scene = Scene::load(&args.scene)?;
    anyhow::ensure!(
        (1..=scene.features.count.get()).contains(&args.target),
        "--target out of range"
    );
    let target = Feature::new(args.target).expect("checked above");
    let base_seed = scene.collect.seed;
    let (test, _) = collect(
        &scene,
        args.test_minutes,
        base_seed + 1000,
        &args.out.join("data/test.csv"),
        &options,
    )?;

    let mut study = Study {
        scene: args.scene.display().to_string(),
        target_feature: args.target,
        test_samples: test.len(),
        models: BTreeMap::new(),
    };
    let mut predictions: Vec<(String, Predictions)> = Vec::new();
    let mut largest: Option<Dataset> = None;
    for (k, &minutes) in args.train_minutes.iter().enumerate() {
        let name = format!("{minutes}min");
        let (data, collect_seconds) = collect(
            &scene,
            minutes,
            base_seed + 1 + k as u64,
            &args.out.join(format!("data/train_{name}.csv")),
            &options,
        )?;
        let (model, report) = train(&[&data], &scene.training, options.progress)?;
        model.save(&args.out.join(format!("models/{name}.ron")))?;
        let (metrics, pred) = evaluate(&model, &test, target)?;
        println!(
            "{name}: {} samples, trained in {:.1} s, test {}",
            report.samples,
            report.kmeans_seconds + report.train_seconds,
            serde_json::to_string(&metrics)?
        );
        study.models.insert(
            name.clone(),
            ModelMetrics {
                metrics,
                train_samples: report.samples,
                train_seconds: report.kmeans_seconds + report.train_seconds,
                collect_seconds,
            },
        );
        predictions.push((name, pred));
        if largest.as_ref().is_none_or(|l| l.len() < data.len()) {
            largest = Some(data);
        }
    }
    let floor_data = largest.context("no training set")?;
    let clock = std::time::Instant::now();
    let floor = ConstantJacobian::fit(&[&floor_data]);
    let (metrics, _) = evaluate(&floor, &test, target)?;
    println!(
        "constant Jacobian (least squares on the largest set): {}",
        serde_json::to_string(&metrics)?
    );
    study.models.insert(
        "constant_jacobian".into(),
        ModelMetrics {
            metrics,
            train_samples: floor_data.len(),
            train_seconds: clock.elapsed().as_secs_f64(),
            collect_seconds: 0.0,
        },
    );
    std::fs::create_dir_all(&args.out)?;
    std::fs::write(
        args.out.join("metrics.json"),
        serde_json::to_string_pretty(&study)?,
    )?;

    plot(&args.out, &test, target.index(), &predictions)?;
    println!(
        "wrote {}/metrics.json, offline_ydot.png, offline_rdot.png",
        args.out.display()
    );
    Ok(())
}

fn plot(
    out: &Path,
    test: &Dataset,
    target: usize,
    predictions: &[(String, Predictions)],
) -> anyhow::Result<()> {
    let time: Vec<f64> = (0..test.len())
        .map(|i| i as f64 * test.meta.sample_period as f64)
        .collect();
    let model_colors = [colors::FIRST, colors::SECOND, colors::ORANGE];
    for (file, what, measured) in [
        (
            "offline_ydot.png",
            "target velocity y_dot",
            test.xdot
                .chunks_exact(3 * test.meta.m)
                .map(|r| [r[3 * target], r[3 * target + 1], r[3 * target + 2]])
                .collect::<Vec<_>>(),
        ),
        (
            "offline_rdot.png",
            "gripper velocity r_dot",
            test.rdot
                .chunks_exact(3)
                .map(|r| [r[0], r[1], r[2]])
                .collect(),
        ),
    ] {
        let panels: Vec<Panel> = (0..3)
            .map(|axis| {
                let mut series = vec![Series::line(
                    "measured",
                    colors::MEASURED,
                    time.iter()
                        .zip(&measured)
                        .map(|(t, v)| (*t, v[axis] as f64))
                        .collect(),
                )];
                for ((name, pred), color) in predictions.iter().zip(model_colors) {
                    let values = if file == "offline_ydot.png" {
                        &pred.ydot
                    } else {
                        &pred.rdot
                    };
                    series.push(Series::line(
                        &format!("{name} model"),
                        color,
                        time.iter()
                            .zip(values)
                            .map(|(t, v)| (*t, v[axis] as f64))
                            .collect(),
                    ));
                }
                Panel {
                    title: format!("{what}, {}", ["x", "y", "z"][axis]),
                    x_label: "t [s]".into(),
                    y_label: "m/s".into(),
                    series,
                    equal_aspect: false,
                    log_x: false,
                    log_y: false,
                }
            })
            .collect();
        let title = format!(
            "Offline models on {:.0} s of test data, feature {}",
            test.seconds(),
            target + 1
        );
        draw_grid(&out.join(file), &title, &panels, 1, (1100, 260))?;
    }
    Ok(())
}
