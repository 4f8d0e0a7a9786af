//! The simulation's own local Jacobian of the features over the gripper command, by finite
//! differences of forked worlds: what a controller would know if it could probe the rope's
//! physics, which no real robot can. The benchmark's oracle controller and the Python world's
//! `oracle_jacobian` read it. Touches only a [`DloWorld`] (it forks, never steps the original).

use super::{DloWorld, SimError};
use crate::common::Feature;
use crate::common::gripper_kinds::is_angular;
use nalgebra::DMatrix;

/// The gripper speed of the finite differences, m/s: 1 mm per control period at 10 Hz.
pub const PROBE_SPEED: f32 = 0.01;
/// The gripper turn rate of the finite differences, rad/s: 0.01 rad per control period at
/// 10 Hz, which moves a feature 10 cm from the gripper by the linear probe's 1 mm.
pub const PROBE_TURN_RATE: f32 = 0.1;

/// The true local Jacobian of `targets`: the stacked `3 k x n` Jacobian of the `k` target
/// features over the world's `n` command components. Forks of the world are moved by
/// [`PROBE_SPEED`] (or [`PROBE_TURN_RATE`], for an angular component) along each component for
/// one control period, against a fork held still, which removes the rope's own drift.
///
/// # Errors
/// [`SimError`] if a fork blows up.
pub fn oracle_jacobian(world: &DloWorld, targets: &[Feature]) -> Result<DMatrix<f64>, SimError> {
    let period = world.control_period() as f64;
    let n = world.command().len();
    let moved = |u: &[f32]| -> Result<Vec<glam::Vec3>, SimError> {
        let mut fork = world.fork();
        fork.step_command(u)?;
        Ok(targets.iter().map(|f| fork.features()[f.index()]).collect())
    };
    let still = moved(&vec![0.0; n])?;
    let kinds: Vec<_> = world.grippers().iter().map(|g| g.kind).collect();
    let mut j = DMatrix::zeros(3 * targets.len(), n);
    for c in 0..n {
        let mut u = vec![0.0; n];
        u[c] = if is_angular(&kinds, c) {
            PROBE_TURN_RATE
        } else {
            PROBE_SPEED
        };
        for (t, (after, before)) in moved(&u)?.iter().zip(&still).enumerate() {
            let dy = (*after - *before).as_dvec3() / (u[c] as f64 * period);
            for (a, v) in dy.to_array().into_iter().enumerate() {
                j[(3 * t + a, c)] = v;
            }
        }
    }
    Ok(j)
}
