//! Trained on data from a known smooth Jacobian field, the RBFN recovers the field (a unit test
//! of the learning layer, which never touches the simulation).

use crate::common::rng::Rng;
use crate::learn::{Dataset, DatasetMeta, Layout, Rbfn};
use crate::scene::{Count, TrainSpec};

const M: usize = 3;

/// Shapes of 3 features driven by two latent parameters (a, b) in [-1, 1]^2.
fn shape(a: f32, b: f32) -> Vec<f32> {
    (0..M)
        .flat_map(|i| {
            let s = (i + 1) as f32 / M as f32;
            [s * (0.3 + 0.05 * a), 0.1 * s * b, 0.05 * s * s * (a * b)]
        })
        .collect()
}

/// The true Jacobian of feature i, smooth in (a, b), column-major (eq. 3 layout).
fn true_jacobian(a: f32, b: f32, i: usize) -> [f32; 9] {
    let s = (i + 1) as f32 / M as f32;
    let (c, d) = ((1.5 * a).cos(), (1.2 * b).sin());
    [
        s * (0.8 + 0.2 * c),
        0.3 * d * s,
        0.1 * s,
        -0.2 * d,
        s * (0.7 + 0.2 * b),
        0.15 * a * s,
        0.05,
        0.1 * c,
        s * (0.5 + 0.3 * a * b),
    ]
}

fn synthetic(rows: usize, seed: u64) -> (Dataset, Vec<(f32, f32)>) {
    let mut rng = Rng::new(seed);
    let mut data = Dataset::empty(DatasetMeta::external(
        &Layout::paper(M),
        0.1,
        "a known Jacobian field",
    ));
    let mut latents = Vec::new();
    for k in 0..rows {
        let (a, b) = (rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32);
        let rdot = [0, 1, 2].map(|_| (0.03 * rng.normal()) as f32);
        data.t.push(k as f32 * 0.1);
        data.episode.push(0);
        data.r.extend([0.0; 3]);
        data.rdot.extend(rdot);
        data.x.extend(shape(a, b));
        for i in 0..M {
            let j = true_jacobian(a, b, i);
            for row in 0..3 {
                data.xdot
                    .push((0..3).map(|c| j[c * 3 + row] * rdot[c]).sum());
            }
        }
        latents.push((a, b));
    }
    (data, latents)
}

#[test]
fn rbfn_recovers_a_known_jacobian_field() {
    let (train, _) = synthetic(6000, 1);
    let (_, held_out) = synthetic(400, 2);
    let spec = TrainSpec {
        neurons: Count::new(64).unwrap(),
        epochs: Count::new(150).unwrap(),
        threads: Some(Count::new(2).unwrap()),
        ..TrainSpec::default()
    };
    let (model, report): (Rbfn, _) = crate::learn::train(&[&train], &spec, &()).unwrap();
    assert!(
        report.epoch_loss.last().unwrap() < &(report.epoch_loss[0] * 0.2),
        "{:?}",
        report.epoch_loss
    );
    let (mut err, mut norm) = (0.0f64, 0.0f64);
    let mut out = vec![0.0; M * 9];
    for &(a, b) in &held_out {
        model.jacobians(&shape(a, b), &[0.0; 3], &mut out);
        for i in 0..M {
            let truth = true_jacobian(a, b, i);
            for k in 0..9 {
                err += ((out[i * 9 + k] - truth[k]) as f64).powi(2);
                norm += (truth[k] as f64).powi(2);
            }
        }
    }
    let relative = (err / norm).sqrt();
    println!("relative Frobenius error of the recovered Jacobians: {relative:.4}");
    assert!(
        relative < 0.05,
        "recovered Jacobians are {:.1}% off",
        relative * 100.0
    );
}
