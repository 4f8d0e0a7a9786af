//! Long ropes keep the accuracy of the 20-link one: at 50 and 100 links the features follow
//! the shipped free motion within 1 mm RMS of a run at a four times finer step, and the
//! gripper weld holds under 1 mm.

mod common;

use rapier_dlo::Scene;
use rapier_dlo::experiments::RunOptions;
use rapier_dlo::experiments::scripted::{feature_rms_distance, run_scripted};
use rapier_dlo::scene::{Count, NonNegative, Positive};

/// The shipped free motion with `links` links (thinner, so a link stays longer than the rope
/// is thick), one second of settling and `seconds` of motion, at `steps_per_second`.
fn free_motion(links: usize, seconds: f32, steps_per_second: f32) -> Scene {
    let mut scene = common::shipped_scene("free_motion.ron");
    scene.dlo.links = Count::new(links).unwrap();
    scene.dlo.radius =
        Positive::new((0.4 * scene.dlo.length.get() / links as f32).min(0.005)).unwrap();
    scene.settle_seconds = NonNegative::new(1.0).unwrap();
    scene.duration = NonNegative::new(seconds).unwrap();
    scene.physics.dt = Positive::new(1.0 / steps_per_second).unwrap();
    scene
}

/// Feature positions at every control period, and the largest weld gap.
fn run(scene: &Scene) -> (Vec<Vec<f32>>, f32) {
    let mut features = Vec::new();
    let summary = run_scripted(scene, &RunOptions::default(), |w| {
        features.push(w.flat_features().to_vec())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(summary.blow_up.is_none(), "{:?}", summary.blow_up);
    (features, summary.invariants.weld_gap_m)
}

#[test]
fn every_rope_a_scene_accepts_is_one_multibody_by_default() {
    use rapier_dlo::scene::{DEFAULT_MULTIBODY_LINKS, bounds::MAX_LINKS, multibody_pieces};
    assert_eq!(DEFAULT_MULTIBODY_LINKS, MAX_LINKS);
    assert_eq!(multibody_pieces(MAX_LINKS, DEFAULT_MULTIBODY_LINKS), 1);
}

#[test]
fn long_ropes_follow_the_converged_motion() {
    for links in [50, 100] {
        let (default, weld_gap) = run(&free_motion(links, 3.0, 60.0));
        let (fine, _) = run(&free_motion(links, 3.0, 240.0));
        let rms = feature_rms_distance(&default, &fine).expect("both runs sample the same periods");
        println!(
            "{links} links: {:.3} mm RMS from dt 1/240 s, weld gap {:.3} mm",
            1e3 * rms,
            1e3 * weld_gap
        );
        assert!(rms < 1e-3, "{links} links: {:.3} mm RMS", 1e3 * rms);
        assert!(weld_gap < 1e-3, "{links} links: weld gap {weld_gap} m");
    }
}
