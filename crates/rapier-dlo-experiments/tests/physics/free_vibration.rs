//! The rod's dynamics: a released cantilever vibrates at the first bending frequency of an
//! Euler-Bernoulli beam, the default step's numerical damping is what the docs state, and
//! second-order springs keep the vibration the default loses.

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

/// `SecondOrder` springs keep the vibration the backward-Euler step loses: at dt 1/60 the
/// stiff rod keeps 30% of its amplitude per cycle with `BackwardEuler` and vibrates 8% slow
/// (the test above); with `SecondOrder` it keeps it (to the resolution of the measure, which
/// reads troughs of a signal with its higher modes on it) and is 2% slow, as the scheme's
/// `(ω h)² / 8` predicts.
#[test]
fn second_order_springs_keep_a_free_vibration_at_the_scenes_steps() {
    let reference = euler_bernoulli_first_hz();
    for solver in ["Dense", "Articulated"] {
        for (dt, slowest) in [(1.0 / 60.0, 0.97), (1.0 / 240.0, 0.997)] {
            let setting = BeamSetting {
                dt,
                solver,
                springs: "SecondOrder",
                ..BeamSetting::stiff()
            };
            let tip = setting.released_tip(0.0, 4.0).unwrap();
            let (period, decay) = period_and_decay(&tip);
            let ratio = 1.0 / period / reference;
            println!(
                "{solver}, SecondOrder, dt 1/{:.0}: {:.4} Hz ({:+.2}%), amplitude kept per cycle {decay:.4}",
                1.0 / dt,
                1.0 / period,
                100.0 * (ratio - 1.0)
            );
            assert!((0.98..1.02).contains(&decay), "kept {decay:.4} per cycle");
            assert!(
                ratio > slowest && ratio < 1.0,
                "{:.4} Hz vs {reference:.4} Hz",
                1.0 / period
            );
        }
    }
}

/// With several substeps the memory term is shared between them: still no loss.
#[test]
fn second_order_springs_keep_a_free_vibration_with_substeps() {
    let setting = BeamSetting {
        substeps: 4,
        springs: "SecondOrder",
        ..BeamSetting::stiff()
    };
    let (period, decay) = period_and_decay(&setting.released_tip(0.0, 4.0).unwrap());
    let ratio = 1.0 / period / euler_bernoulli_first_hz();
    println!("SecondOrder, dt 1/60 x 4 substeps: {ratio:.4} of Euler-Bernoulli, kept {decay:.4}");
    assert!((0.98..1.02).contains(&decay), "kept {decay:.4} per cycle");
    assert!(ratio > 0.995 && ratio < 1.0, "{ratio:.4}");
}

/// Kelvin-Voigt damping stays physical under `SecondOrder`: the rod loses per cycle what a
/// damping ratio `zeta = omega tau / 2` takes, `exp(-2 pi zeta / sqrt(1 - zeta^2))`, where
/// `BackwardEuler` adds its own loss on top.
#[test]
fn second_order_springs_leave_kelvin_voigt_damping_as_the_material_says() {
    let tau = 0.002;
    let setting = BeamSetting {
        dt: 1.0 / 240.0,
        springs: "SecondOrder",
        ..BeamSetting::stiff()
    };
    let (period, decay) = period_and_decay(&setting.released_tip(tau, 4.0).unwrap());
    let zeta = std::f64::consts::PI / period * tau;
    let expected = (-2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    println!(
        "SecondOrder, damping time {tau} s: kept {decay:.4} per cycle, zeta predicts {expected:.4}"
    );
    assert!(
        (decay - expected).abs() < 0.02,
        "{decay:.4} vs {expected:.4}"
    );
}
