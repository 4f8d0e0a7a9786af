//! Cost of one control step of the adaptive controller (eq. 11, and eq. 12 when the update is
//! on) with the paper's network size: m = 10 features, q = 256 neurons.
//!
//! `cargo bench --bench control_step`

use glam::Vec3;
use rapier_dlo::Feature;
use rapier_dlo::common::rng::Rng;
use rapier_dlo::control::{AdaptiveController, AdaptiveParams, Controller, Goal, Observation};
use rapier_dlo::learn::{Normalisation, Rbfn};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    rapier_dlo_experiments::run_from_repository_root().expect("the repository root exists");
    let (m, q, d) = (10, 256, 30);
    let mut rng = Rng::new(1);
    let nrm = Normalisation {
        phi_mean: vec![0.0; d],
        phi_scale: 0.05,
        phi_scale_orientation: 1.0,
        xdot_scale: 0.02,
        rdot_scale: 0.03,
        rdot_scale_angular: 1.0,
    };
    let mu = (0..q * d).map(|_| rng.normal() as f32).collect();
    let sigma = (0..q).map(|_| 5.0 + rng.uniform() as f32).collect();
    let mut model = Rbfn::new(&rapier_dlo::learn::Layout::paper(m), nrm, mu, sigma);
    model
        .w
        .iter_mut()
        .for_each(|w| *w = 0.1 * rng.normal() as f32);
    let features: Vec<f32> = (0..d).map(|_| 0.05 * rng.normal() as f32).collect();
    let velocities: Vec<f32> = (0..d).map(|_| 0.01 * rng.normal() as f32).collect();
    let goal = Goal::point(Feature::new(5).unwrap(), Vec3::new(0.1, 0.0, 0.2));
    let mut command = [0.0f32; 3];
    println!("{:<28} {:>12}", "adaptive controller", "us / step");
    for online_update in [false, true] {
        let params = AdaptiveParams {
            online_update,
            ..AdaptiveParams::default()
        };
        let mut controller = AdaptiveController::new(model.clone(), params);
        let steps = 20_000;
        let mut best = f64::MAX;
        for _ in 0..5 {
            let clock = Instant::now();
            for k in 0..steps {
                let obs = Observation {
                    time: k as f64 * 0.1,
                    period: 0.1,
                    features: black_box(&features),
                    feature_velocities: black_box(&velocities),
                    last_command: &[0.01, 0.0, -0.01],
                    gripper_poses: &[0.0; 3],
                    locked: &[false; 3],
                    gripper_wrenches: &[],
                };
                controller
                    .command(&obs, &goal, &mut command)
                    .expect("command");
                black_box(&command);
            }
            best = best.min(clock.elapsed().as_secs_f64() * 1e6 / steps as f64);
        }
        let label = if online_update {
            "with online update"
        } else {
            "offline model only"
        };
        println!("{label:<28} {best:>12.2}");
    }
}
