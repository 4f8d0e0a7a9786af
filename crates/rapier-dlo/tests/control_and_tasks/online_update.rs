//! The online update (eq. 12) repairs a deliberately wrong offline model: after a run, the
//! updated Jacobian explains the run's measured motion of the target much better than the
//! model it started from, and the model error `||e_w||` seen by the controller falls.

use crate::common;

use nalgebra::Vector3;
use rapier_dlo::Feature;
use rapier_dlo::control::AdaptiveController;
use rapier_dlo::experiments::tasks::{TaskRun, adaptive_params, run_task};
use rapier_dlo::sim::RunOptions;

/// Relative RMS error of `y_dot = J(phi) u` over a run's log, with `J` from `jacobian`.
fn relative_error(
    run: &TaskRun,
    target: Feature,
    mut jacobian: impl FnMut(&[f32], &[f32]) -> nalgebra::DMatrix<f64>,
) -> f64 {
    let (mut err, mut norm) = (0.0, 0.0);
    for pair in run.log.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let i = target.index();
        let y = |f: &[f32]| Vector3::new(f[3 * i] as f64, f[3 * i + 1] as f64, f[3 * i + 2] as f64);
        let measured = (y(&b.features) - y(&a.features)) / (b.t - a.t);
        if measured.norm() < 1e-3 {
            continue; // at rest: nothing to learn from
        }
        let u = a.linear_command().as_dvec3();
        let predicted = jacobian(&b.features, &b.grippers)
            * nalgebra::DVector::from_column_slice(&[u.x, u.y, u.z]);
        err +=
            (predicted - nalgebra::DVector::from_column_slice(measured.as_slice())).norm_squared();
        norm += measured.norm_squared();
    }
    (err / norm).sqrt()
}

#[test]
fn online_update_repairs_a_perturbed_model() {
    let (scene, mut model) = common::task_with_model("task1_fixed_target.ron", 3.0, 30.0);
    // Every Jacobian the model gives is 40% of what it learned.
    model.w.iter_mut().for_each(|w| *w *= 0.4);
    let target = Feature::new(5).unwrap();
    let mut updated =
        AdaptiveController::new(model.clone(), adaptive_params(&scene, true).unwrap());
    let run = run_task(&scene, &mut updated, true, &RunOptions::default()).unwrap();
    assert!(!run.summary.nan_detected);
    assert!(
        updated.updates() > 10,
        "only {} updates ran",
        updated.updates()
    );

    let mut initial =
        AdaptiveController::new(model.clone(), adaptive_params(&scene, false).unwrap());
    let before = relative_error(&run, target, |phi, poses| {
        initial.estimate(phi, poses, target)
    });
    let after = relative_error(&run, target, |phi, poses| {
        updated.estimate(phi, poses, target)
    });
    println!(
        "relative velocity error on the run: perturbed model {before:.3}, after online update {after:.3}"
    );
    assert!(
        after < 0.75 * before,
        "the update did not repair the model: {before:.3} -> {after:.3}"
    );

    // The error the controller saw while the target moved falls during the run.
    let moving: Vec<f64> = run
        .log
        .iter()
        .filter(|r| r.t > 0.0 && r.t <= 6.0)
        .map(|r| r.model_error / (r.linear_command().length() as f64 + 1e-9))
        .collect();
    let third = moving.len() / 3;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (early, late) = (mean(&moving[..third]), mean(&moving[2 * third..]));
    println!("||e_w|| per unit command: first 2 s {early:.3}, 4-6 s {late:.3}");
    assert!(
        late < early,
        "e_w per unit command did not fall: {early} -> {late}"
    );
}
