//! RBFN training speed against the PyTorch reference in `benches/reference/rbfn_torch.py`:
//! same data (20k simulator samples), same initial parameters, model, loss, optimiser, batch
//! and thread count. Prints ms per epoch, the ratio, and both final losses.
//!
//! ```text
//! cargo bench --bench train_speed -- --python /path/to/venv/bin/python
//! ```
//! Without a Python that imports torch, only the Rust side is measured.

use rapier_dlo::Scene;
use rapier_dlo::collect::collect;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::learn::kmeans;
use rapier_dlo::learn::train::{TrainData, TrainReport, fit, kmeans_config, with_threads};
use rapier_dlo::learn::{Dataset, JacobianPrior, Rbfn};
use rapier_dlo::scene::Count;
use rapier_dlo_experiments::RunOptions;
use std::path::{Path, PathBuf};
use std::process::Command;

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1).cloned())
}

fn write_f32(path: &Path, values: &[f32]) {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(path, bytes).expect("write bench data");
}

fn main() {
    rapier_dlo_experiments::run_from_repository_root().expect("the repository root exists");
    let root = PathBuf::from(rapier_dlo_experiments::REPOSITORY_ROOT);
    let python = arg("--python")
        .or_else(|| std::env::var("RAPIER_DLO_PYTHON").ok())
        .unwrap_or("python3".into());
    let epochs: usize = arg("--epochs").map_or(10, |e| e.parse().expect("--epochs N"));
    let samples: usize = arg("--samples").map_or(20_000, |e| e.parse().expect("--samples N"));
    let seed: u64 = arg("--seed").map_or(0, |e| e.parse().expect("--seed N"));
    let scene = Scene::load(root.join("scenes/free_motion.ron")).expect("shipped scene");
    let cache = root.join(format!("target/bench-data/train{samples}.csv"));
    let data = Dataset::load(&cache).unwrap_or_else(|_| {
        eprintln!(
            "collecting {samples} samples for the bench (cached in {})",
            cache.display()
        );
        let minutes = samples as f64 * scene.collect.sample_rate_hz.get().recip() as f64 / 60.0;
        let d = collect(&scene, minutes, &RunOptions::default()).expect("collect");
        d.save(&cache).expect("cache bench data");
        d
    });
    let spec = &scene.training;
    let (nrm, train_data) =
        TrainData::prepare(&[&data], spec, &JacobianPrior::None).expect("training data");
    let mut rng = Rng::new(spec.seed);
    let (mu, sigma) = kmeans::init_neurons(
        &train_data.phi,
        train_data.d,
        &kmeans_config(spec),
        &mut rng,
    );
    let init = Rbfn::new(&data.meta.layout(), nrm, mu, sigma);

    let dir = root.join("target/bench-data/torch");
    std::fs::create_dir_all(&dir).expect("bench dir");
    let d = init.input_dim();
    let rows = train_data.len();
    write_f32(&dir.join("phi.f32"), &train_data.phi);
    write_f32(&dir.join("xdot.f32"), &train_data.xdot);
    write_f32(&dir.join("rdot.f32"), &train_data.rdot);
    write_f32(&dir.join("mu.f32"), &init.mu);
    write_f32(&dir.join("sigma.f32"), &init.sigma);
    write_f32(&dir.join("w.f32"), &init.w);
    let header = serde_json::json!({
        "m": init.m, "l": init.l, "n": init.n, "epochs": epochs, "batch": spec.batch.get(),
        "learning_rate": spec.learning_rate.get(), "beta": spec.beta.get(),
        "shapes": {
            "phi": [rows, d], "xdot": [rows, init.m * init.l], "rdot": [rows, init.n],
            "mu": [init.q, d], "sigma": [init.q], "w": [init.output_dim(), init.q],
        }
    });
    std::fs::write(dir.join("header.json"), header.to_string()).expect("header");

    println!(
        "{rows} samples, q = {}, {d} inputs, {} outputs, batch {}, {epochs} epochs",
        init.q,
        init.output_dim(),
        spec.batch.get()
    );
    println!(
        "{:>7} {:>14} {:>14} {:>9} {:>12} {:>12}",
        "threads", "rust ms/epoch", "torch ms/epoch", "speed-up", "rust loss", "torch loss"
    );
    for threads in [1usize, 2] {
        let mut model = init.clone();
        let mut report = TrainReport::default();
        let mut spec = spec.clone();
        spec.epochs = Count::new(epochs).expect("epochs >= 1");
        with_threads(Some(threads), || {
            fit(
                &mut model,
                &train_data,
                &spec,
                &mut Rng::new(seed),
                &(),
                &mut report,
            )
            .expect("fit");
        })
        .expect("thread pool");
        // Median epoch after the first, as the PyTorch script reports: robust to a noisy machine.
        let mut steady: Vec<f64> = report.epoch_seconds.iter().skip(1).copied().collect();
        steady.sort_by(f64::total_cmp);
        let rust_ms = steady
            .get(steady.len() / 2)
            .copied()
            .unwrap_or(report.train_seconds)
            * 1e3;
        let rust_loss = *report.epoch_loss.last().unwrap();
        let torch = Command::new(&python)
            .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/reference/rbfn_torch.py"))
            .arg(&dir)
            .args([
                "--threads",
                &threads.to_string(),
                "--seed",
                &seed.to_string(),
            ])
            .output();
        let parsed = torch
            .ok()
            .filter(|o| o.status.success())
            .and_then(|o| serde_json::from_slice::<serde_json::Value>(&o.stdout).ok());
        match parsed {
            Some(t) => {
                let torch_ms = t["ms_per_epoch"].as_f64().unwrap_or(f64::NAN);
                println!(
                    "{threads:>7} {rust_ms:>14.1} {torch_ms:>14.1} {:>8.2}x {rust_loss:>12.5} {:>12.5}",
                    torch_ms / rust_ms,
                    t["final_loss"].as_f64().unwrap_or(f64::NAN)
                );
            }
            None => println!(
                "{threads:>7} {rust_ms:>14.1} {:>14} {:>9} {rust_loss:>12.5} {:>12}",
                "n/a", "", "n/a"
            ),
        }
    }
}
