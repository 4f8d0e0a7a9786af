//! The rod's dynamics: a released cantilever vibrates at the first bending frequency of an
//! Euler-Bernoulli beam, and the default step's numerical damping is what the README states.

use crate::common;

use rapier_dlo::sim::DloWorld;

const LENGTH: f64 = 0.5;
const MASS: f64 = 0.047;
const BENDING: f64 = 0.29;

/// First bending frequency of a clamped-free Euler-Bernoulli beam, Hz:
/// `(1.8751^2 / 2 pi) sqrt(EI / (rho A L^4))`.
fn euler_bernoulli_first_hz() -> f64 {
    let beta = 1.875_104_07_f64;
    beta * beta / (2.0 * std::f64::consts::PI) * (BENDING / (MASS / LENGTH * LENGTH.powi(4))).sqrt()
}

/// Releases a weightless cantilever from a slight uniform bend and records its tip's
/// deflection at every control step of 1 ms for `seconds`, with the given `multibody_solver`.
fn released_tip(
    dt: f64,
    substeps: usize,
    damping_time: f64,
    seconds: f64,
    solver: &str,
) -> Vec<(f64, f64)> {
    let rate = (1.0 / dt).round().min(1000.0);
    let scene = common::inline_scene(&format!(
        "(
            physics: (dt: {dt}, substeps: {substeps}, gravity: (0, 0, 0),
                      multibody_solver: {solver}),
            dlo: (links: 20, length: {LENGTH}, radius: 0.005, mass: Total({MASS}),
                  stiffness: Rigidities(bending: {BENDING}, twisting: {BENDING}),
                  damping_time: {damping_time}, fixed_end: (0, 0, 1), direction: (1, 0, 0),
                  shape: Arc(bend_deg: 10.0, bulge: (0, 0, -1))),
            gripper: None,
            control_rate_hz: {rate},
            settle_seconds: 0,
        )"
    ));
    let mut world = DloWorld::new(&scene).unwrap();
    let mut tip = Vec::new();
    while world.time() < seconds {
        tip.push((world.time(), world.features().last().unwrap().z as f64));
        world.step_command(&[]).unwrap(); // no gripper: nothing to command
    }
    // About the mean: the straight rod the springs rest at leaves the clamp at the arc's angle.
    let mean = tip.iter().map(|(_, z)| z).sum::<f64>() / tip.len() as f64;
    tip.iter().map(|&(t, z)| (t, z - mean)).collect()
}

/// Mean period from the upward zero crossings (linearly interpolated), and the ratio of
/// successive negative peaks.
fn period_and_decay(tip: &[(f64, f64)]) -> (f64, f64) {
    let crossings: Vec<f64> = tip
        .windows(2)
        .filter(|w| w[0].1 < 0.0 && w[1].1 >= 0.0)
        .map(|w| w[0].0 + (w[1].0 - w[0].0) * -w[0].1 / (w[1].1 - w[0].1))
        .collect();
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let mut peaks = Vec::new();
    for pair in crossings.windows(2) {
        // The deepest point in the period before each upward crossing.
        let trough = tip
            .iter()
            .filter(|(t, _)| *t > pair[0] - period && *t < pair[0])
            .fold(0.0f64, |a, (_, z)| a.min(*z));
        peaks.push(trough);
    }
    let decay = (peaks[peaks.len() - 1] / peaks[0]).powf(1.0 / (peaks.len() - 1) as f64);
    (period, decay)
}

#[test]
fn first_bending_frequency_matches_euler_bernoulli_at_a_fine_step() {
    for solver in ["Dense", "Articulated"] {
        assert_euler_bernoulli_frequency(solver);
    }
}

fn assert_euler_bernoulli_frequency(solver: &str) {
    let (period, decay) = period_and_decay(&released_tip(0.00025, 1, 0.0, 4.0, solver));
    let (simulated, reference) = (1.0 / period, euler_bernoulli_first_hz());
    let err = (simulated - reference).abs() / reference;
    println!(
        "{solver}, dt 1/4000: {simulated:.4} Hz, Euler-Bernoulli {reference:.4} Hz, amplitude kept per cycle {decay:.3}"
    );
    assert!(
        err < 0.02,
        "{simulated:.4} Hz vs {reference:.4} Hz ({:.1}%)",
        100.0 * err
    );
    // No physical damping here: what is lost per cycle is the integrator's.
    assert!(decay > 0.95, "amplitude kept per cycle {decay:.3}");
}

/// The implicit step damps a vibration by a ratio `zeta ~ omega dt / 2` per substep: at the
/// default dt 1/60 s with one substep a stiff rod keeps only about 30% of its amplitude per
/// cycle and vibrates ~7% slow. Substeps or a smaller dt restore the dynamics.
#[test]
fn the_default_step_damps_vibration_as_documented() {
    for solver in ["Dense", "Articulated"] {
        assert_default_step_damping(solver);
    }
}

fn assert_default_step_damping(solver: &str) {
    let reference = euler_bernoulli_first_hz();
    let run =
        |dt: f64, substeps: usize| period_and_decay(&released_tip(dt, substeps, 0.0, 4.0, solver));
    let (period, decay) = run(1.0 / 60.0, 1);
    // omega dt / 2 with omega = 2 pi / period.
    let zeta = std::f64::consts::PI / period / 60.0;
    let expected = (-2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    println!(
        "{solver}, dt 1/60: {:.3} Hz ({:+.1}%), amplitude kept per cycle {decay:.3} (omega dt / 2 predicts {expected:.3})",
        1.0 / period,
        100.0 * (1.0 / period / reference - 1.0)
    );
    assert!(
        (decay - expected).abs() < 0.05,
        "{decay:.3} vs {expected:.3}"
    );
    assert!(1.0 / period < 0.95 * reference && 1.0 / period > 0.85 * reference);
    let (period4, decay4) = run(1.0 / 60.0, 4);
    let (period_ms, decay_ms) = run(0.001, 1);
    println!(
        "{solver}, dt 1/60 x 4 substeps: {:.3} Hz, kept {decay4:.3}; dt 1 ms: {:.3} Hz, kept {decay_ms:.3}",
        1.0 / period4,
        1.0 / period_ms
    );
    assert!(decay4 > 0.7 && (1.0 / period4 / reference - 1.0).abs() < 0.03);
    assert!(decay_ms > 0.9 && (1.0 / period_ms / reference - 1.0).abs() < 0.01);
}
