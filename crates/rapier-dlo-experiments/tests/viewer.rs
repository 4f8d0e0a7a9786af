//! The live viewer draws a task scene: its screenshot shows the rope and the obstacle in their
//! colours, not a blank frame.
//!
//! Needs the `viewer` feature, a display (CI uses Xvfb with the software Vulkan driver) and the
//! example built first:
//!
//! ```text
//! cargo build --release --features viewer --example view
//! xvfb-run -a -s "-screen 0 1280x720x24" cargo test --release --features viewer --test viewer
//! ```
#![cfg(feature = "viewer")]

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// `target/<profile>/examples/view`, beside this test's `deps` directory.
fn viewer_binary() -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps");
    profile_dir.join("examples").join("view")
}

#[test]
fn the_viewer_draws_the_rope_and_the_obstacle() {
    let binary = viewer_binary();
    assert!(
        binary.exists(),
        "{} is missing: build it first with `cargo build --release --features viewer --example view`",
        binary.display()
    );
    let root = Path::new(rapier_dlo_experiments::REPOSITORY_ROOT);
    let dir = std::env::temp_dir().join(format!("rapier-dlo-viewer-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("view.png");
    // The testbed keeps its UI state in the working directory: use a clean one.
    let output = Command::new(&binary)
        .current_dir(&dir)
        .arg(root.join("scenes/task2_cylinder_path.ron"))
        .args(["--frames", "12", "--screenshot"])
        .arg(&shot)
        .output()
        .expect("the viewer starts");
    assert!(
        output.status.success(),
        "the viewer failed:\n{}\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let (width, height, pixels) = common::read_png_rgb(&shot);
    assert!(width >= 640 && height >= 360, "{width}x{height}");
    let distinct: std::collections::HashSet<[u8; 3]> = pixels.iter().copied().collect();
    assert!(
        distinct.len() > 100,
        "a blank frame: {} colours",
        distinct.len()
    );
    // The rope is blue (hue ~205 degrees), the cylinder brown (hue ~10 degrees), both lit.
    let rope = common::pixels_of_hue(&pixels, 190.0, 225.0);
    let obstacle = common::pixels_of_hue(&pixels, 0.0, 25.0);
    println!(
        "{width}x{height}, {} colours, rope {rope} px, obstacle {obstacle} px",
        distinct.len()
    );
    assert!(rope > 200, "the rope is not drawn ({rope} blue pixels)");
    assert!(
        obstacle > 200,
        "the cylinder is not drawn ({obstacle} brown pixels)"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
