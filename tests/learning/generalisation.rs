//! Trained across ropes, the model on relative unit vectors carries over to a rope length it
//! never saw better than a constant Jacobian fitted on the same data.

use rapier_dlo::Feature;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::generalisation::{GeneralisationSpec, run};

use crate::common;

#[test]
fn the_relative_model_beats_a_constant_jacobian_on_a_held_out_length() {
    let base = common::shipped_scene("free_motion.ron");
    // The example's `--quick` study: four ropes, a minute of data each.
    let spec = GeneralisationSpec::quick();
    let target = Feature::new(5).unwrap();
    let report = run(&base, &spec, target, &RunOptions::default()).unwrap();
    println!("{}", serde_json::to_string(&report).unwrap());
    assert_eq!(report.training_ropes.len(), 4);
    let held = &report.held_out_length;
    assert_eq!((held.length_m, held.stiffness_factor), (0.5, 1.0));
    assert!(held.samples > 500);
    assert!(
        held.relative < held.constant_jacobian,
        "relative {} against constant {}",
        held.relative,
        held.constant_jacobian
    );
    for s in [&report.held_out_length, &report.held_out_stiffness] {
        for e in [s.world_positions, s.relative, s.constant_jacobian] {
            assert!(e.is_finite() && e > 0.0, "{s:?}");
        }
    }
}
