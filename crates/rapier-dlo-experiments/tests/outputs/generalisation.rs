//! Trained across ropes, a relative-input network that learns the residual of a constant
//! Jacobian carries over to ropes far outside its training range: there it is well ahead of
//! the constant and diminishing-rigidity Jacobians, where a network alone on world positions
//! falls far behind them.

use rapier_dlo::Feature;
use rapier_dlo_experiments::RunOptions;
use rapier_dlo_experiments::generalisation::{
    CONSTANT, DIMINISHING_RIGIDITY, GeneralisationSpec, Region, run,
};

use crate::common;

#[test]
fn a_network_on_a_constant_prior_carries_over_to_ropes_far_from_its_training() {
    let base = common::shipped_scene("free_motion.ron");
    // The example's `--quick` study: four ropes, a minute of data each, two seeds.
    let spec = GeneralisationSpec::quick();
    let target = Feature::new(5).unwrap();
    let report = run(&base, &spec, target, &RunOptions::default()).unwrap();
    println!("{}", report.markdown());
    assert_eq!(report.training_ropes.len(), 4);
    assert_eq!(report.test.len(), 7);
    for rope in report.test.iter().chain(&report.validation) {
        assert!(rope.samples > 500, "{rope:?}");
        for (name, e) in &rope.models {
            assert_eq!(e.draws.len(), 2, "{name}");
            assert!(e.mean.is_finite() && e.mean > 0.0, "{name}: {e:?}");
            assert!(e.low <= e.mean && e.mean <= e.high, "{name}: {e:?}");
        }
    }
    // Chosen on the validation ropes, not the test ones.
    assert!(
        report.chosen.contains("constant prior"),
        "{}",
        report.chosen
    );
    let verdict = |region| report.verdicts.iter().find(|v| v.region == region).unwrap();
    let far = verdict(Region::Far);
    assert!(
        [CONSTANT, DIMINISHING_RIGIDITY].contains(&far.better_baseline.0.as_str()),
        "{far:?}"
    );
    assert!(
        far.reduction.low > 0.2,
        "far from the training ropes: {far:?}"
    );
    // Inside the training range it stays within 10% of the networks without a prior.
    let inside = verdict(Region::Inside);
    assert!(inside.against_today.high < 1.1, "inside: {inside:?}");
    // The failure the prior removes: on a rope of twice the longest training length, the
    // network alone on world positions is worse than the constant Jacobian.
    let long = report.test.iter().find(|r| r.rope.length_m == 1.4).unwrap();
    let world = long.of("world positions").unwrap();
    assert!(world.low > long.of(CONSTANT).unwrap().high, "{long:?}");
}
