//! The Jacobian estimators robotics labs already use, as controllers to compare the paper's
//! against. Each estimates the local Jacobian `J` of the target feature (`dy = J dr` for a
//! small gripper displacement `dr`) its own way and commands with the same law, eq. 11
//! ([`servo_command`]).
//!
//! - [`Broyden`]: rank-one secant updates, as in Navarro-Alarcon et al.'s adaptive deformation
//!   models. Model-free; needs an initial guess.
//! - [`WindowedLeastSquares`]: a weighted least-squares fit over the last steps, as in Lagneau
//!   et al.'s model-free visual servoing of wires. Model-free; a prior regularises it.
//! - [`DiminishingRigidity`]: Berenson's deformable manipulation without a model
//!   (`J_i = exp(-k d_i) I` for a feature at arc distance `d_i` from the gripper). No learning.
//! - [`GivenJacobian`]: whatever Jacobian the caller supplies each step; with the true local
//!   Jacobian of the simulation it is the oracle no real robot has.
//!
//! The model-free estimators start from the diminishing-rigidity Jacobian of the target, the
//! usual cheap prior; they forget everything when the target feature changes.

use super::servo::{ServoGains, servo_command, v3};
use super::{ControlError, Controller, Goal, Observation};
use crate::common::Feature;
use nalgebra::{Matrix3, Vector3};
use std::collections::VecDeque;

/// Reads the target's position and checks the observation for a 3-D translating gripper.
fn target(
    obs: &Observation<'_>,
    goal: &Goal,
    command: &[f32],
) -> Result<Vector3<f64>, ControlError> {
    let i = obs.target_index(goal, obs.features.len() / 3, 3, command)?;
    Ok(v3(&obs.features[3 * i..3 * i + 3]))
}

/// The last control period's step: `(dr, dy)` of the gripper and the target, if the target is
/// the one seen at the previous step.
#[derive(Clone, Debug, Default)]
struct LastStep {
    previous: Option<(Feature, Vector3<f64>)>,
}

impl LastStep {
    fn advance(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        y: Vector3<f64>,
    ) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let step = match self.previous {
            Some((f, y_prev)) if f == goal.feature => {
                Some((v3(obs.last_command) * obs.period, y - y_prev))
            }
            _ => None,
        };
        self.previous = Some((goal.feature, y));
        step
    }
}

/// Berenson's diminishing rigidity: feature `i`'s Jacobian is `exp(-k d_i) I`, `d_i` its arc
/// distance from the gripper along the DLO. The rigidity `k` (1/m) is the one parameter.
#[derive(Clone, Debug)]
pub struct DiminishingRigidity {
    gains: ServoGains,
    rigidity: f64,
    distances: Vec<f64>,
}

impl DiminishingRigidity {
    /// For features at arc lengths `arc_lengths` along a DLO of `length` held by the gripper at
    /// its far end, with rigidity `rigidity` (1/m).
    pub fn new(gains: ServoGains, rigidity: f64, arc_lengths: &[f32], length: f32) -> Self {
        DiminishingRigidity {
            gains,
            rigidity,
            distances: arc_lengths.iter().map(|s| (length - s) as f64).collect(),
        }
    }

    /// The Jacobian of `feature`, or `None` beyond the feature count.
    pub fn jacobian(&self, feature: Feature) -> Option<Matrix3<f64>> {
        let d = self.distances.get(feature.index())?;
        Some(Matrix3::identity() * (-self.rigidity * d).exp())
    }
}

impl Controller for DiminishingRigidity {
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let y = target(obs, goal, command)?;
        let j = self
            .jacobian(goal.feature)
            .ok_or(ControlError::NoSuchFeature {
                feature: goal.feature,
                count: self.distances.len(),
            })?;
        servo_command(&j, y, goal, self.gains, obs.locked, command);
        Ok(())
    }

    fn name(&self) -> &str {
        "diminishing rigidity"
    }
}

/// A local Jacobian estimate learnt from the last gripper and target steps.
trait LocalFit {
    /// Starts over from `prior` (a new target).
    fn restart(&mut self, prior: Option<Matrix3<f64>>);
    /// Learns from one step: the gripper moved `dr`, the target `dy`.
    fn observe(&mut self, dr: Vector3<f64>, dy: Vector3<f64>);
    /// The current estimate.
    fn estimate(&self) -> Option<Matrix3<f64>>;
}

/// What the model-free estimators share: the last step, the prior, the prediction error, and
/// the control law around any [`LocalFit`].
#[derive(Clone, Debug)]
struct SecantLoop {
    gains: ServoGains,
    prior: DiminishingRigidity,
    last: LastStep,
    model_error: Option<f64>,
}

impl SecantLoop {
    fn new(gains: ServoGains, prior: DiminishingRigidity) -> Self {
        SecantLoop {
            gains,
            prior,
            last: LastStep::default(),
            model_error: None,
        }
    }

    /// Learns from the last step (or restarts on a new target), then applies eq. 11.
    fn command(
        &mut self,
        fit: &mut dyn LocalFit,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let y = target(obs, goal, command)?;
        match self.last.advance(obs, goal, y) {
            Some((dr, dy)) => {
                if let Some(j) = fit.estimate() {
                    self.model_error = Some((dy - j * dr).norm() / obs.period);
                }
                fit.observe(dr, dy);
            }
            None => {
                fit.restart(self.prior.jacobian(goal.feature));
                self.model_error = None;
            }
        }
        let j = fit.estimate().ok_or(ControlError::NoSuchFeature {
            feature: goal.feature,
            count: obs.features.len() / 3,
        })?;
        servo_command(&j, y, goal, self.gains, obs.locked, command);
        Ok(())
    }
}

/// Broyden's rank-one update of the local Jacobian:
/// `J <- J + alpha (dy - J dr) dr^T / (dr^T dr)`, skipped when the gripper barely moved.
#[derive(Clone, Debug)]
pub struct Broyden {
    control: SecantLoop,
    fit: BroydenFit,
}

#[derive(Clone, Debug)]
struct BroydenFit {
    alpha: f64,
    min_step: f64,
    jacobian: Option<Matrix3<f64>>,
    updates: u64,
}

impl LocalFit for BroydenFit {
    fn restart(&mut self, prior: Option<Matrix3<f64>>) {
        self.jacobian = prior;
    }

    fn observe(&mut self, dr: Vector3<f64>, dy: Vector3<f64>) {
        let Some(j) = self.jacobian.as_mut() else {
            return;
        };
        let norm2 = dr.norm_squared();
        if norm2.sqrt() < self.min_step {
            return;
        }
        *j += self.alpha * (dy - *j * dr) * dr.transpose() / norm2;
        self.updates += 1;
    }

    fn estimate(&self) -> Option<Matrix3<f64>> {
        self.jacobian
    }
}

impl Broyden {
    /// Updates with rate `alpha` in (0, 1], skipped for gripper steps shorter than `min_step`
    /// (m); starts from `prior`'s Jacobian of the target.
    pub fn new(gains: ServoGains, alpha: f64, min_step: f64, prior: DiminishingRigidity) -> Self {
        Broyden {
            control: SecantLoop::new(gains, prior),
            fit: BroydenFit {
                alpha,
                min_step,
                jacobian: None,
                updates: 0,
            },
        }
    }

    /// The current estimate, once a goal has been seen.
    pub fn jacobian(&self) -> Option<&Matrix3<f64>> {
        self.fit.jacobian.as_ref()
    }

    /// Secant updates applied so far.
    pub fn updates(&self) -> u64 {
        self.fit.updates
    }
}

impl Controller for Broyden {
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        self.control.command(&mut self.fit, obs, goal, command)
    }

    fn model_error(&self) -> Option<f64> {
        self.control.model_error
    }

    fn name(&self) -> &str {
        "Broyden"
    }
}

/// A sliding-window weighted least-squares Jacobian:
/// `J = argmin sum_k gamma^age_k |dy_k - J dr_k|^2 + rho |J - J_0|^2` over the last `window`
/// steps, `J_0` the prior. The ridge `rho` (m^2) keeps it defined until the window holds
/// motions along every axis.
#[derive(Clone, Debug)]
pub struct WindowedLeastSquares {
    control: SecantLoop,
    fit: WindowFit,
}

#[derive(Clone, Debug)]
struct WindowFit {
    window: usize,
    forgetting: f64,
    ridge: f64,
    prior: Option<Matrix3<f64>>,
    steps: VecDeque<(Vector3<f64>, Vector3<f64>)>,
}

impl LocalFit for WindowFit {
    fn restart(&mut self, prior: Option<Matrix3<f64>>) {
        self.prior = prior;
        self.steps.clear();
    }

    fn observe(&mut self, dr: Vector3<f64>, dy: Vector3<f64>) {
        if self.steps.len() == self.window {
            self.steps.pop_front();
        }
        self.steps.push_back((dr, dy));
    }

    /// `(sum w dy dr^T + rho J_0)(sum w dr dr^T + rho I)^-1`.
    fn estimate(&self) -> Option<Matrix3<f64>> {
        let prior = self.prior?;
        let (mut yr, mut rr) = (self.ridge * prior, self.ridge * Matrix3::identity());
        let mut weight = 1.0;
        for (dr, dy) in self.steps.iter().rev() {
            yr += weight * dy * dr.transpose();
            rr += weight * dr * dr.transpose();
            weight *= self.forgetting;
        }
        Some(rr.try_inverse().map_or(prior, |inv| yr * inv))
    }
}

impl WindowedLeastSquares {
    /// A fit over the last `window` steps with forgetting factor `forgetting` in (0, 1] and
    /// ridge `ridge` towards `prior`'s Jacobian of the target.
    pub fn new(
        gains: ServoGains,
        window: usize,
        forgetting: f64,
        ridge: f64,
        prior: DiminishingRigidity,
    ) -> Self {
        WindowedLeastSquares {
            control: SecantLoop::new(gains, prior),
            fit: WindowFit {
                window: window.max(1),
                forgetting,
                ridge,
                prior: None,
                steps: VecDeque::with_capacity(window.max(1)),
            },
        }
    }

    /// The fit over the window, once a goal has been seen.
    pub fn jacobian(&self) -> Option<Matrix3<f64>> {
        self.fit.estimate()
    }
}

impl Controller for WindowedLeastSquares {
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        self.control.command(&mut self.fit, obs, goal, command)
    }

    fn model_error(&self) -> Option<f64> {
        self.control.model_error
    }

    fn name(&self) -> &str {
        "windowed least squares"
    }
}

/// A controller on a Jacobian the caller supplies before every step (with the simulation's
/// own finite-difference Jacobian: the oracle, an upper bound no real robot has).
#[derive(Clone, Debug)]
pub struct GivenJacobian {
    gains: ServoGains,
    jacobian: Option<Matrix3<f64>>,
    name: String,
}

impl GivenJacobian {
    /// With no Jacobian yet (commands are zero until [`GivenJacobian::set_jacobian`]).
    pub fn new(gains: ServoGains, name: &str) -> Self {
        GivenJacobian {
            gains,
            jacobian: None,
            name: name.into(),
        }
    }

    /// The Jacobian of the target for the next step.
    pub fn set_jacobian(&mut self, jacobian: Matrix3<f64>) {
        self.jacobian = Some(jacobian);
    }
}

impl Controller for GivenJacobian {
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let y = target(obs, goal, command)?;
        match &self.jacobian {
            Some(j) => servo_command(j, y, goal, self.gains, obs.locked, command),
            None => command.fill(0.0),
        }
        Ok(())
    }

    fn name(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::rng::Rng;

    /// Gripper and target displacements of one step.
    type Step = (Vector3<f64>, Vector3<f64>);

    /// A known constant Jacobian, and random gripper steps through it.
    fn linear_system() -> (Matrix3<f64>, Vec<Step>) {
        let truth = Matrix3::new(0.6, 0.1, -0.2, 0.05, 0.4, 0.1, -0.1, 0.2, 0.7);
        let mut rng = Rng::new(3);
        let steps = (0..200)
            .map(|_| {
                let dr = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 0.005;
                (dr, truth * dr)
            })
            .collect();
        (truth, steps)
    }

    fn prior() -> DiminishingRigidity {
        DiminishingRigidity::new(ServoGains::default(), 2.0, &[0.0, 0.25, 0.5], 0.5)
    }

    #[test]
    fn broyden_recovers_a_constant_jacobian() {
        let (truth, steps) = linear_system();
        let mut b = Broyden::new(ServoGains::default(), 1.0, 1e-5, prior());
        b.fit.restart(prior().jacobian(Feature::new(2).unwrap()));
        let start = (b.jacobian().unwrap() - truth).norm();
        for (dr, dy) in steps {
            b.fit.observe(dr, dy);
        }
        let end = (b.jacobian().unwrap() - truth).norm();
        assert!(end < 1e-3 * start, "{start} -> {end}");
        // Steps too short to be information are skipped.
        let updates = b.updates();
        b.fit
            .observe(Vector3::new(1e-6, 0.0, 0.0), Vector3::zeros());
        assert_eq!(b.updates(), updates);
    }

    #[test]
    fn windowed_least_squares_recovers_a_constant_jacobian() {
        let (truth, steps) = linear_system();
        let mut w = WindowedLeastSquares::new(ServoGains::default(), 20, 0.95, 1e-8, prior());
        w.fit.restart(prior().jacobian(Feature::new(2).unwrap()));
        for (dr, dy) in steps {
            w.fit.observe(dr, dy);
        }
        let err = (w.jacobian().unwrap() - truth).norm();
        assert!(err < 1e-3, "error {err}");
        assert_eq!(w.fit.steps.len(), 20);
    }

    #[test]
    fn diminishing_rigidity_falls_off_towards_the_fixed_end() {
        let dr = prior();
        let at = |n| dr.jacobian(Feature::new(n).unwrap()).unwrap()[(0, 0)];
        assert_eq!(at(3), 1.0);
        assert!(at(1) < at(2) && at(2) < at(3));
        assert!(dr.jacobian(Feature::new(4).unwrap()).is_none());
    }
}
