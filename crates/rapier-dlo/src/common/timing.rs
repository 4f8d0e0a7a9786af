//! The one rule that ties the control rate to the physics step.

/// A control rate that is not a whole number of physics steps.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "the control period must be a whole number of physics steps: 1 / ({control_rate_hz} Hz x dt {dt} s) = {ratio} steps"
)]
pub struct ControlRateError {
    /// Physics step, s.
    pub dt: f32,
    /// Control rate, Hz.
    pub control_rate_hz: f32,
    /// Physics steps per control period it would take.
    pub ratio: f32,
}

/// Physics steps per control period for step `dt` and `control_rate_hz`; refused unless the
/// period is a whole number (at least one) of steps, within 0.1% of a step.
///
/// ```
/// use rapier_dlo::common::steps_per_control;
/// assert_eq!(steps_per_control(1.0 / 60.0, 10.0), Ok(6));
/// assert!(steps_per_control(1.0 / 60.0, 7.0).is_err());
/// ```
///
/// # Errors
/// [`ControlRateError`] with the ratio found.
pub fn steps_per_control(dt: f32, control_rate_hz: f32) -> Result<usize, ControlRateError> {
    let ratio = 1.0 / (control_rate_hz * dt);
    if ratio.is_finite() && ratio >= 0.999 && (ratio - ratio.round()).abs() <= 1e-3 {
        Ok(ratio.round() as usize)
    } else {
        Err(ControlRateError {
            dt,
            control_rate_hz,
            ratio,
        })
    }
}
