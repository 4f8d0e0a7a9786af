//! The `dlo` command line as a user runs it: collect, train and evaluate chained through their
//! files, and a bad input refused with the file named and a non-zero exit.

use crate::common;
use std::path::Path;
use std::process::{Command, Output};

fn dlo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dlo"))
        .args(args)
        .current_dir(rapier_dlo_experiments::REPOSITORY_ROOT)
        .output()
        .expect("the dlo binary runs")
}

fn succeeds(args: &[&str]) -> String {
    let out = dlo(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "dlo {}: {}\n{stdout}",
        args.join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn collect_train_and_evaluate_chain_through_their_files() {
    let dir = std::env::temp_dir().join(format!("rapier-dlo-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let scene = common::scene_path("free_motion.ron");
    let scene = scene.to_str().unwrap();
    for (file, seed) in [("train.csv", "1"), ("test.csv", "2")] {
        let said = succeeds(&[
            "collect",
            scene,
            "--minutes",
            "0.5",
            "--seed",
            seed,
            "--out",
            &path(file),
        ]);
        assert!(said.starts_with("wrote 300 samples"), "{said}");
        assert!(Path::new(&format!("{}.meta.ron", path(file))).exists());
    }
    let said = succeeds(&[
        "train",
        &path("train.csv"),
        "--scene",
        scene,
        "--epochs",
        "3",
        "--out",
        &path("model.ron"),
    ]);
    assert!(said.contains("3 epochs"), "{said}");
    let said = succeeds(&[
        "evaluate",
        &path("model.ron"),
        &path("test.csv"),
        "--target",
        "5",
        "--train",
        &path("train.csv"),
    ]);
    let lines: Vec<&str> = said.lines().collect();
    assert!(lines[0].starts_with("model: {"), "{said}");
    assert!(
        lines[1].starts_with("constant Jacobian fitted on the training data: {"),
        "{said}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_missing_scene_is_refused_with_its_path() {
    let out = dlo(&["collect", "scenes/no_such_scene.ron", "--out", "unused.csv"]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("no_such_scene.ron"), "{stderr}");
    assert!(
        !Path::new(rapier_dlo_experiments::REPOSITORY_ROOT)
            .join("unused.csv")
            .exists()
    );
}

#[test]
fn every_subcommand_documents_itself() {
    for command in [
        "collect",
        "train",
        "evaluate",
        "offline-study",
        "generalisation",
        "benchmark",
        "task-draws",
        "perturbed-model",
        "update-law-study",
        "soak",
    ] {
        let help = succeeds(&["help", command]);
        assert!(help.contains(&format!("Usage: dlo {command}")), "{help}");
    }
}
