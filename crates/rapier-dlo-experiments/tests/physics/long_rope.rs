//! Long ropes keep the accuracy of the 20-link one: at 50 and 100 links the features follow
//! the shipped free motion within 1 mm RMS of one dense multibody at a four times finer step,
//! with either solver, and the gripper weld holds under 1 mm; at 200 links the articulated
//! solver converges the same way.

use crate::common;

use rapier_dlo::Scene;
use rapier_dlo::scene::{Count, MultibodySolver, NonNegative, Positive};
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::scripted::{feature_rms_distance, run_scripted};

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

fn articulated(mut scene: Scene) -> Scene {
    scene.physics.multibody_solver = MultibodySolver::Articulated;
    scene
}

fn assert_follows(name: &str, (run, weld_gap): (Vec<Vec<f32>>, f32), reference: &[Vec<f32>]) {
    let rms = feature_rms_distance(&run, reference).expect("both runs sample the same periods");
    println!(
        "{name}: {:.3} mm RMS from the converged run, weld gap {:.3} mm",
        1e3 * rms,
        1e3 * weld_gap
    );
    assert!(rms < 1e-3, "{name}: {:.3} mm RMS", 1e3 * rms);
    assert!(weld_gap < 1e-3, "{name}: weld gap {weld_gap} m");
}

/// Both solvers at the default step follow one dense multibody at a four times finer step.
#[test]
fn long_ropes_follow_the_converged_motion() {
    for links in [50, 100] {
        let (fine, _) = run(&free_motion(links, 3.0, 240.0));
        let dense = run(&free_motion(links, 3.0, 60.0));
        assert_follows(&format!("{links} links, dense"), dense, &fine);
        let fast = run(&articulated(free_motion(links, 3.0, 60.0)));
        assert_follows(&format!("{links} links, articulated"), fast, &fine);
    }
}

/// At 200 links (where a converged dense run takes minutes) the articulated solver's default
/// step follows its own four times finer one.
#[test]
fn a_200_link_rope_converges_with_the_articulated_solver() {
    let (fine, _) = run(&articulated(free_motion(200, 3.0, 240.0)));
    let default = run(&articulated(free_motion(200, 3.0, 60.0)));
    assert_follows("200 links, articulated", default, &fine);
}
