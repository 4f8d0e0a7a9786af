//! The control law every Jacobian-based controller here shares (eq. 11): whatever estimates the
//! Jacobian, the command is `u = J_hat^+ (y_dot_d - K_p dy)`.

use super::Goal;
use crate::learn::linalg::{pinv, truncated_pinv};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// The gains of eq. 11 and the paper's remark on singular configurations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoGains {
    /// Position gain K_p (the same on every axis), 1/s.
    pub kp: f64,
    /// Singular values below this fraction of the largest are dropped from `J_hat^+`.
    pub truncation: f64,
}

impl Default for ServoGains {
    /// The paper's task-1 gain, K_p = 0.2, and the authors' truncation, 0.01.
    fn default() -> Self {
        ServoGains {
            kp: 0.2,
            truncation: 0.01,
        }
    }
}

/// Eq. 11 with the estimate `j` of the target's Jacobian: writes
/// `u = J^+ (y_dot_d - K_p (y - y_d))` into `command`, locked axes left out of `J^+`. Writes
/// zeros if `j` is unusable (non-finite), never NaN.
pub fn servo_command(
    j: &Matrix3<f64>,
    y: Vector3<f64>,
    goal: &Goal,
    gains: ServoGains,
    locked: &[bool],
    command: &mut [f32],
) {
    let locked = [locked[0], locked[1], locked[2]];
    let pinv = masked_pinv(j, locked, gains.truncation);
    let desired = goal.position.as_dvec3();
    let desired_velocity = goal.velocity.as_dvec3();
    let dy = y - Vector3::new(desired.x, desired.y, desired.z);
    let v = Vector3::new(desired_velocity.x, desired_velocity.y, desired_velocity.z);
    let u = pinv * (v - gains.kp * dy);
    let finite = u.iter().all(|v| v.is_finite());
    for (out, v) in command.iter_mut().zip(u.iter()) {
        *out = if finite { *v as f32 } else { 0.0 };
    }
}

/// Eq. 11 for stacked targets: `u = J^+ (y_dot_d - K_p (y - y_d))` with `j` the `3 k x n`
/// stacked Jacobian and `y`, `y_d`, `y_dot_d` the stacked `3 k` target vectors. Locked command
/// components are left out of `J^+`. Writes zeros if `j` is unusable, never NaN.
pub fn servo_command_stacked(
    j: &DMatrix<f64>,
    dy: &DVector<f64>,
    desired_velocity: &DVector<f64>,
    gains: ServoGains,
    locked: &[bool],
    command: &mut [f32],
) {
    let inv = masked_pinv_any(j, locked, gains.truncation);
    let u = inv * (desired_velocity - gains.kp * dy);
    let finite = u.iter().all(|v| v.is_finite());
    for (out, v) in command.iter_mut().zip(u.iter()) {
        *out = if finite { *v as f32 } else { 0.0 };
    }
}

/// [`masked_pinv`] of a Jacobian of any shape (`rows x n`, `locked` of length n); a 3x3 one
/// takes exactly [`masked_pinv`]'s path.
pub fn masked_pinv_any(j: &DMatrix<f64>, locked: &[bool], rel_tol: f64) -> DMatrix<f64> {
    let mut free = j.clone();
    for (c, &lock) in locked.iter().enumerate() {
        if lock {
            free.column_mut(c).fill(0.0);
        }
    }
    if !free.iter().all(|v| v.is_finite()) {
        return DMatrix::zeros(j.ncols(), j.nrows());
    }
    let mut inv = pinv(&free, rel_tol);
    for (c, &lock) in locked.iter().enumerate() {
        if lock {
            inv.row_mut(c).fill(0.0);
        }
    }
    inv
}

/// A 3-vector from three `f32`s (feature positions and commands arrive as flat arrays).
pub(crate) fn v3(s: &[f32]) -> Vector3<f64> {
    Vector3::new(s[0] as f64, s[1] as f64, s[2] as f64)
}

/// `J^+` of the free columns of `j`, singular values below `rel_tol` of the largest dropped;
/// rows of locked axes are zero. Never NaN: an all-zero Jacobian gives a zero pseudo-inverse.
pub fn masked_pinv(j: &Matrix3<f64>, locked: [bool; 3], rel_tol: f64) -> Matrix3<f64> {
    let mut free = *j;
    for (c, &lock) in locked.iter().enumerate() {
        if lock {
            free.column_mut(c).fill(0.0);
        }
    }
    if !free.iter().all(|v| v.is_finite()) {
        return Matrix3::zeros();
    }
    let mut inv = truncated_pinv(&free, rel_tol);
    for (c, &lock) in locked.iter().enumerate() {
        if lock {
            inv.row_mut(c).fill(0.0);
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masked_pinv_of_singular_and_zero_jacobians_is_finite() {
        let rank_one = Matrix3::new(1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let inv = masked_pinv(&rank_one, [false; 3], 0.01);
        assert!(inv.iter().all(|v| v.is_finite()));
        assert!((rank_one * inv * rank_one - rank_one).norm() < 1e-9);
        assert_eq!(
            masked_pinv(&Matrix3::zeros(), [false; 3], 0.01),
            Matrix3::zeros()
        );
        let locked = masked_pinv(&Matrix3::identity(), [false, false, true], 0.01);
        assert_eq!(locked.row(2).norm(), 0.0);
        assert_eq!(locked[(0, 0)], 1.0);
    }
}
