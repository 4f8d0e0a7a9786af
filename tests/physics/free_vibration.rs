//! The rod's dynamics: a released cantilever vibrates at the first bending frequency of an
//! Euler-Bernoulli beam, and the default step's numerical damping is what the README states.

use rapier_dlo_experiments::beam::{self, BeamSetting};

fn euler_bernoulli_first_hz() -> f64 {
    beam::euler_bernoulli_first_hz(beam::LENGTH, beam::MASS, beam::STIFF_BENDING)
}

/// The stiff rod released from a slight bend: its tip's height every 1 ms (or `dt`) for
/// `seconds`, with the given `multibody_solver`.
fn released_tip(
    dt: f64,
    substeps: usize,
    damping_time: f64,
    seconds: f64,
    solver: &'static str,
) -> Vec<(f64, f64)> {
    let setting = BeamSetting {
        dt,
        substeps,
        solver,
        ..BeamSetting::stiff()
    };
    setting.released_tip(damping_time, seconds).unwrap()
}

fn period_and_decay(tip: &[(f64, f64)]) -> (f64, f64) {
    beam::period_and_decay(tip).expect("the tip vibrates")
}

#[test]
fn first_bending_frequency_matches_euler_bernoulli_at_a_fine_step() {
    for solver in ["Dense", "Articulated"] {
        assert_euler_bernoulli_frequency(solver);
    }
}

fn assert_euler_bernoulli_frequency(solver: &'static str) {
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

fn assert_default_step_damping(solver: &'static str) {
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
