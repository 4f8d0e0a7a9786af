//! The Jacobian estimators robotics labs already use, as controllers to compare the paper's
//! against. Each estimates the local Jacobian `J` of its targets (`dy = J dr` for a small
//! gripper displacement `dr`) its own way and commands with the same law, eq. 11
//! ([`servo_command_stacked`]).
//!
//! - [`Broyden`]: rank-one secant updates, as in Navarro-Alarcon et al.'s adaptive deformation
//!   models. Model-free; needs an initial guess.
//! - [`WindowedLeastSquares`]: a weighted least-squares fit over the last steps, as in Lagneau
//!   et al.'s model-free visual servoing of wires. Model-free; a prior regularises it.
//! - [`DiminishingRigidity`]: Berenson's deformable manipulation without a model (each
//!   gripper's rigid motion at a feature, attenuated by `exp(-k d)` with `d` the feature's arc
//!   distance from the gripper). No learning.
//! - [`GivenJacobian`]: whatever Jacobian the caller supplies each step; with the true local
//!   Jacobian of the simulation it is the oracle no real robot has.
//!
//! Every one of them takes one target (a [`Goal`]) or several (a [`ShapeGoal`]) and any
//! grippers: the Jacobian is the stacked `3 k x n` one of the `k` targets over the `n` command
//! components (3 for the paper's gripper, 6 for a 6-DoF one, 12 for two). For the paper's
//! single target and translating gripper it is the 3 x 3 Jacobian, with the same arithmetic.
//!
//! The model-free estimators start from the diminishing-rigidity Jacobian of the targets, the
//! usual cheap prior; they forget everything when the targets change.

use super::servo::{ServoGains, servo_command_stacked};
use super::{ControlError, Controller, Goal, Observation, ShapeGoal};
use crate::common::{Feature, GripperKind};
use crate::learn::prior::turn_columns;
use nalgebra::{DMatrix, DVector};
use std::collections::VecDeque;

/// The targets of one step, stacked: their features, positions `y`, errors `y - y_d` and
/// desired velocities `y_dot_d` (`3 k` values each).
struct Targets {
    features: Vec<Feature>,
    y: DVector<f64>,
    error: DVector<f64>,
    desired_velocity: DVector<f64>,
}

impl Targets {
    /// The targets of `goal` (a point goal's one, a shape goal's several) in `obs`, after
    /// checking the observation and `command` against `m` features (`None`: as many as
    /// observed) and `n` command components.
    fn read(
        obs: &Observation<'_>,
        goal: GoalRef<'_>,
        m: Option<usize>,
        n: usize,
        command: &[f32],
    ) -> Result<Targets, ControlError> {
        let m = m.unwrap_or(obs.features.len() / 3);
        obs.check(m, n, command)?;
        let (features, desired, velocities): (Vec<Feature>, Vec<glam::Vec3>, Vec<glam::Vec3>) =
            match goal {
                GoalRef::Point(g) => (vec![g.feature], vec![g.position], vec![g.velocity]),
                GoalRef::Shape(s) => (
                    s.features.clone(),
                    s.positions.clone(),
                    vec![glam::Vec3::ZERO; s.features.len()],
                ),
            };
        if let Some(f) = features.iter().find(|f| f.index() >= m) {
            return Err(ControlError::NoSuchFeature {
                feature: *f,
                count: m,
            });
        }
        let k = features.len();
        let (mut y, mut error, mut desired_velocity) = (
            DVector::zeros(3 * k),
            DVector::zeros(3 * k),
            DVector::zeros(3 * k),
        );
        for (t, f) in features.iter().enumerate() {
            let (p, d, v) = (
                &obs.features[3 * f.index()..3 * f.index() + 3],
                desired[t].as_dvec3(),
                velocities[t].as_dvec3(),
            );
            for a in 0..3 {
                y[3 * t + a] = p[a] as f64;
                error[3 * t + a] = p[a] as f64 - d[a];
                desired_velocity[3 * t + a] = v[a];
            }
        }
        Ok(Targets {
            features,
            y,
            error,
            desired_velocity,
        })
    }
}

/// A goal of either kind, as the controllers' shared path takes it.
#[derive(Clone, Copy)]
enum GoalRef<'a> {
    Point(&'a Goal),
    Shape(&'a ShapeGoal),
}

/// The last control period's step: `(dr, dy)` of the grippers and the targets, if the targets
/// are the ones seen at the previous step.
#[derive(Clone, Debug, Default)]
struct LastStep {
    previous: Option<(Vec<Feature>, DVector<f64>)>,
}

impl LastStep {
    fn advance(
        &mut self,
        obs: &Observation<'_>,
        targets: &Targets,
    ) -> Option<(DVector<f64>, DVector<f64>)> {
        let step = match self.previous.take() {
            Some((features, y_prev)) if features == targets.features => {
                let dr = DVector::from_iterator(
                    obs.last_command.len(),
                    obs.last_command.iter().map(|u| *u as f64),
                );
                Some((dr * obs.period, &targets.y - y_prev))
            }
            _ => None,
        };
        self.previous = Some((targets.features.clone(), targets.y.clone()));
        step
    }
}

/// Berenson's diminishing rigidity: each gripper moves a feature as it moves the point it
/// holds (its translation, and for a 6-DoF gripper `omega x r` with `r` from the gripper to
/// the feature), attenuated by `exp(-k d)` with `d` the feature's arc distance from that
/// gripper along the DLO at rest. The rigidity `k` (1/m) is the one parameter. For the
/// paper's gripper a feature's Jacobian is `exp(-k d) I`.
///
/// The grippers hold the ends in command order: one gripper holds the far end; with two, the
/// first holds the near end (as [`crate::scene::Scene::grippers`] orders them).
#[derive(Clone, Debug)]
pub struct DiminishingRigidity {
    gains: ServoGains,
    rigidity: f64,
    grippers: Vec<GripperKind>,
    /// Arc distance of feature `i` from gripper `g`, at `i * grippers + g`, m.
    distances: Vec<f64>,
}

impl DiminishingRigidity {
    /// For features at arc lengths `arc_lengths` along a DLO of `length` held by `grippers`
    /// (in command order), with rigidity `rigidity` (1/m).
    pub fn new(
        gains: ServoGains,
        rigidity: f64,
        arc_lengths: &[f32],
        length: f32,
        grippers: &[GripperKind],
    ) -> Self {
        let two = grippers.len() == 2;
        let distances = arc_lengths
            .iter()
            .flat_map(|s| {
                (0..grippers.len()).map(move |g| {
                    if two && g == 0 {
                        *s as f64
                    } else {
                        (length - s) as f64
                    }
                })
            })
            .collect();
        DiminishingRigidity {
            gains,
            rigidity,
            grippers: grippers.to_vec(),
            distances,
        }
    }

    /// Features it knows.
    pub fn features(&self) -> usize {
        self.distances.len() / self.grippers.len().max(1)
    }

    /// Command components of its grippers.
    pub fn command_dim(&self) -> usize {
        crate::common::gripper_kinds::command_dim(&self.grippers)
    }

    /// The stacked `3 k x n` Jacobian of `targets` at the shape `features` (`3 m` values) and
    /// the gripper poses `poses` (read only for rotating grippers), or `None` if a target is
    /// beyond the feature count or an array is too short.
    pub fn jacobian(
        &self,
        targets: &[Feature],
        features: &[f32],
        poses: &[f32],
    ) -> Option<DMatrix<f64>> {
        let (g, n) = (self.grippers.len(), self.command_dim());
        let needs_poses = crate::common::gripper_kinds::pose_dim(&self.grippers);
        let rotating = self.grippers.contains(&GripperKind::SixDof);
        if rotating && (poses.len() < needs_poses || features.len() < 3 * self.features()) {
            return None;
        }
        let mut j = DMatrix::zeros(3 * targets.len(), n);
        for (t, f) in targets.iter().enumerate() {
            let i = f.index();
            if i >= self.features() {
                return None;
            }
            let (mut command_at, mut pose_at) = (0, 0);
            for (k, kind) in self.grippers.iter().enumerate() {
                let w = (-self.rigidity * self.distances[i * g + k]).exp();
                for a in 0..3 {
                    j[(3 * t + a, command_at + a)] = w;
                }
                if *kind == GripperKind::SixDof {
                    // omega x r for r from the gripper to the feature.
                    let r: [f64; 3] =
                        std::array::from_fn(|a| (features[3 * i + a] - poses[pose_at + a]) as f64);
                    for (b, column) in turn_columns(r).iter().enumerate() {
                        for (a, v) in column.iter().enumerate() {
                            j[(3 * t + a, command_at + 3 + b)] = w * v;
                        }
                    }
                }
                command_at += kind.command_dim();
                pose_at += kind.pose_dim();
            }
        }
        Some(j)
    }

    fn command_any(
        &mut self,
        obs: &Observation<'_>,
        goal: GoalRef<'_>,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let targets = Targets::read(
            obs,
            goal,
            Some(self.features()),
            self.command_dim(),
            command,
        )?;
        let j = self.prior_of(&targets, obs)?;
        servo(&j, &targets, self.gains, obs.locked, command);
        Ok(())
    }

    /// The Jacobian of the observed `targets`, as [`ControlError::Dimension`] if the poses do
    /// not fit the grippers.
    fn prior_of(
        &self,
        targets: &Targets,
        obs: &Observation<'_>,
    ) -> Result<DMatrix<f64>, ControlError> {
        self.jacobian(&targets.features, obs.features, obs.gripper_poses)
            .ok_or(ControlError::Dimension {
                what: "gripper poses",
                got: obs.gripper_poses.len(),
                expected: crate::common::gripper_kinds::pose_dim(&self.grippers),
            })
    }
}

/// Eq. 11 on the stacked targets.
fn servo(
    j: &DMatrix<f64>,
    targets: &Targets,
    gains: ServoGains,
    locked: &[bool],
    command: &mut [f32],
) {
    servo_command_stacked(
        j,
        &targets.error,
        &targets.desired_velocity,
        gains,
        locked,
        command,
    );
}

/// The [`Controller`] goal methods of an estimator with a `command_any` for both kinds.
macro_rules! both_goals {
    () => {
        fn command(
            &mut self,
            obs: &Observation<'_>,
            goal: &Goal,
            command: &mut [f32],
        ) -> Result<(), ControlError> {
            self.command_any(obs, GoalRef::Point(goal), command)
        }

        fn command_shape(
            &mut self,
            obs: &Observation<'_>,
            goal: &ShapeGoal,
            command: &mut [f32],
        ) -> Result<(), ControlError> {
            self.command_any(obs, GoalRef::Shape(goal), command)
        }
    };
}

impl Controller for DiminishingRigidity {
    both_goals!();

    fn name(&self) -> &str {
        "diminishing rigidity"
    }
}

/// A local Jacobian estimate learnt from the last gripper and target steps.
trait LocalFit {
    /// Starts over from `prior` (new targets).
    fn restart(&mut self, prior: DMatrix<f64>);
    /// Learns from one step: the grippers moved `dr`, the targets `dy`.
    fn observe(&mut self, dr: DVector<f64>, dy: DVector<f64>);
    /// The current estimate.
    fn estimate(&self) -> Option<DMatrix<f64>>;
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

    /// Learns from the last step (or restarts on new targets), then applies eq. 11.
    fn command(
        &mut self,
        fit: &mut dyn LocalFit,
        obs: &Observation<'_>,
        goal: GoalRef<'_>,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let targets = Targets::read(
            obs,
            goal,
            Some(self.prior.features()),
            self.prior.command_dim(),
            command,
        )?;
        match self.last.advance(obs, &targets) {
            Some((dr, dy)) => {
                if let Some(j) = fit.estimate() {
                    self.model_error = Some((&dy - j * &dr).norm() / obs.period);
                }
                fit.observe(dr, dy);
            }
            None => {
                fit.restart(self.prior.prior_of(&targets, obs)?);
                self.model_error = None;
            }
        }
        let j = fit.estimate().ok_or(ControlError::NoSuchFeature {
            feature: targets.features[0],
            count: self.prior.features(),
        })?;
        servo(&j, &targets, self.gains, obs.locked, command);
        Ok(())
    }
}

/// Broyden's rank-one update of the local Jacobian:
/// `J <- J + alpha (dy - J dr) dr^T / (dr^T dr)`, skipped when the grippers barely moved.
#[derive(Clone, Debug)]
pub struct Broyden {
    control: SecantLoop,
    fit: BroydenFit,
}

#[derive(Clone, Debug)]
struct BroydenFit {
    alpha: f64,
    min_step: f64,
    jacobian: Option<DMatrix<f64>>,
    updates: u64,
}

impl LocalFit for BroydenFit {
    fn restart(&mut self, prior: DMatrix<f64>) {
        self.jacobian = Some(prior);
    }

    fn observe(&mut self, dr: DVector<f64>, dy: DVector<f64>) {
        let Some(j) = self.jacobian.as_mut() else {
            return;
        };
        let norm2 = dr.norm_squared();
        if norm2.sqrt() < self.min_step {
            return;
        }
        *j += self.alpha * (dy - &*j * &dr) * dr.transpose() / norm2;
        self.updates += 1;
    }

    fn estimate(&self) -> Option<DMatrix<f64>> {
        self.jacobian.clone()
    }
}

impl Broyden {
    /// Updates with rate `alpha` in (0, 1], skipped for gripper steps shorter than `min_step`
    /// (the norm of the whole command times the period); starts from `prior`'s Jacobian of the
    /// targets.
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

    /// The current `3 k x n` estimate, once a goal has been seen.
    pub fn jacobian(&self) -> Option<&DMatrix<f64>> {
        self.fit.jacobian.as_ref()
    }

    /// Secant updates applied so far.
    pub fn updates(&self) -> u64 {
        self.fit.updates
    }

    fn command_any(
        &mut self,
        obs: &Observation<'_>,
        goal: GoalRef<'_>,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        self.control.command(&mut self.fit, obs, goal, command)
    }
}

impl Controller for Broyden {
    both_goals!();

    fn name(&self) -> &str {
        "Broyden"
    }

    fn model_error(&self) -> Option<f64> {
        self.control.model_error
    }
}

/// A sliding-window weighted least-squares Jacobian:
/// `J = argmin sum_k gamma^age_k |dy_k - J dr_k|^2 + rho |J - J_0|^2` over the last `window`
/// steps, `J_0` the prior. The ridge `rho` (m^2) keeps it defined until the window holds
/// motions along every command component.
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
    prior: Option<DMatrix<f64>>,
    steps: VecDeque<(DVector<f64>, DVector<f64>)>,
}

impl LocalFit for WindowFit {
    fn restart(&mut self, prior: DMatrix<f64>) {
        self.prior = Some(prior);
        self.steps.clear();
    }

    fn observe(&mut self, dr: DVector<f64>, dy: DVector<f64>) {
        if self.steps.len() == self.window {
            self.steps.pop_front();
        }
        self.steps.push_back((dr, dy));
    }

    /// `(sum w dy dr^T + rho J_0)(sum w dr dr^T + rho I)^-1`.
    fn estimate(&self) -> Option<DMatrix<f64>> {
        let prior = self.prior.as_ref()?;
        let n = prior.ncols();
        let (mut yr, mut rr) = (self.ridge * prior, self.ridge * DMatrix::identity(n, n));
        let mut weight = 1.0;
        for (dr, dy) in self.steps.iter().rev() {
            yr += weight * dy * dr.transpose();
            rr += weight * dr * dr.transpose();
            weight *= self.forgetting;
        }
        Some(
            rr.try_inverse()
                .map_or_else(|| prior.clone(), |inv| yr * inv),
        )
    }
}

impl WindowedLeastSquares {
    /// A fit over the last `window` steps with forgetting factor `forgetting` in (0, 1] and
    /// ridge `ridge` towards `prior`'s Jacobian of the targets.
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

    /// The `3 k x n` fit over the window, once a goal has been seen.
    pub fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.fit.estimate()
    }

    fn command_any(
        &mut self,
        obs: &Observation<'_>,
        goal: GoalRef<'_>,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        self.control.command(&mut self.fit, obs, goal, command)
    }
}

impl Controller for WindowedLeastSquares {
    both_goals!();

    fn name(&self) -> &str {
        "windowed least squares"
    }

    fn model_error(&self) -> Option<f64> {
        self.control.model_error
    }
}

/// A controller on a Jacobian the caller supplies before every step (with the simulation's
/// own finite-difference Jacobian: the oracle, an upper bound no real robot has). The
/// Jacobian is the stacked `3 k x n` one of the goal's `k` targets.
#[derive(Clone, Debug)]
pub struct GivenJacobian {
    gains: ServoGains,
    jacobian: Option<DMatrix<f64>>,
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

    /// The stacked Jacobian of the targets for the next step (`3 k x n`).
    pub fn set_jacobian(&mut self, jacobian: DMatrix<f64>) {
        self.jacobian = Some(jacobian);
    }

    fn command_any(
        &mut self,
        obs: &Observation<'_>,
        goal: GoalRef<'_>,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let targets = Targets::read(obs, goal, None, command.len(), command)?;
        match &self.jacobian {
            Some(j) if j.shape() != (targets.y.len(), command.len()) => {
                Err(ControlError::Dimension {
                    what: "given Jacobian (rows x columns)",
                    got: j.len(),
                    expected: targets.y.len() * command.len(),
                })
            }
            Some(j) => {
                servo(j, &targets, self.gains, obs.locked, command);
                Ok(())
            }
            None => {
                command.fill(0.0);
                Ok(())
            }
        }
    }
}

impl Controller for GivenJacobian {
    both_goals!();

    fn name(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::common::rng::Rng;

    /// Gripper and target displacements of one step.
    type Step = (DVector<f64>, DVector<f64>);

    /// A known constant `rows x cols` Jacobian, and random gripper steps through it.
    fn linear_system(rows: usize, cols: usize) -> (DMatrix<f64>, Vec<Step>) {
        let mut rng = Rng::new(3);
        let truth = DMatrix::from_fn(rows, cols, |r, c| {
            if r % cols == c {
                0.6
            } else {
                0.2 * rng.normal()
            }
        });
        let steps = (0..200)
            .map(|_| {
                let dr = DVector::from_fn(cols, |_, _| rng.normal() * 0.005);
                let dy = &truth * &dr;
                (dr, dy)
            })
            .collect();
        (truth, steps)
    }

    fn prior(grippers: &[GripperKind]) -> DiminishingRigidity {
        DiminishingRigidity::new(ServoGains::default(), 2.0, &[0.0, 0.25, 0.5], 0.5, grippers)
    }

    fn feature(n: usize) -> Feature {
        Feature::new(n).unwrap()
    }

    /// A straight rope along x with the far gripper at its end, and a near one at the origin.
    fn straight() -> ([f32; 9], Vec<f32>) {
        let features = [0.0, 0.0, 0.0, 0.25, 0.0, 0.0, 0.5, 0.0, 0.0];
        let pose = |x: f32| [x, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        (features, [pose(0.0), pose(0.5)].concat())
    }

    #[test]
    fn broyden_recovers_a_constant_jacobian_of_any_shape() {
        for (targets, grippers) in [
            (vec![feature(3)], vec![GripperKind::Translating]),
            (vec![feature(2), feature(3)], vec![GripperKind::SixDof; 2]),
        ] {
            let p = prior(&grippers);
            let (features, poses) = straight();
            let start_j = p.jacobian(&targets, &features, &poses).unwrap();
            let (truth, steps) = linear_system(start_j.nrows(), start_j.ncols());
            let mut b = Broyden::new(ServoGains::default(), 1.0, 1e-5, p);
            b.fit.restart(start_j);
            let start = (b.jacobian().unwrap() - &truth).norm();
            for (dr, dy) in steps {
                b.fit.observe(dr, dy);
            }
            let end = (b.jacobian().unwrap() - &truth).norm();
            assert!(end < 1e-3 * start, "{start} -> {end}");
            // Steps too short to be information are skipped.
            let updates = b.updates();
            let n = truth.ncols();
            b.fit.observe(
                DVector::from_element(n, 1e-7),
                DVector::zeros(truth.nrows()),
            );
            assert_eq!(b.updates(), updates);
        }
    }

    #[test]
    fn windowed_least_squares_recovers_a_constant_jacobian_of_any_shape() {
        for (rows, cols) in [(3, 3), (6, 12)] {
            let (truth, steps) = linear_system(rows, cols);
            let mut w = WindowedLeastSquares::new(
                ServoGains::default(),
                20,
                0.95,
                1e-8,
                prior(&[GripperKind::Translating]),
            );
            w.fit.restart(DMatrix::zeros(rows, cols));
            for (dr, dy) in steps {
                w.fit.observe(dr, dy);
            }
            let err = (w.jacobian().unwrap() - &truth).norm();
            assert!(err < 1e-3, "{rows}x{cols}: error {err}");
            assert_eq!(w.fit.steps.len(), 20);
        }
    }

    #[test]
    fn diminishing_rigidity_falls_off_towards_the_fixed_end() {
        let dr = prior(&[GripperKind::Translating]);
        let at = |n| dr.jacobian(&[feature(n)], &[], &[]).unwrap();
        assert_eq!(at(3), DMatrix::identity(3, 3));
        assert!(at(1)[(0, 0)] < at(2)[(0, 0)] && at(2)[(0, 0)] < 1.0);
        assert_eq!(at(2)[(0, 1)], 0.0);
        assert!(dr.jacobian(&[feature(4)], &[], &[]).is_none());
    }

    #[test]
    fn diminishing_rigidity_of_two_six_dof_grippers_moves_held_features_rigidly() {
        let dr = prior(&[GripperKind::SixDof; 2]);
        let (features, poses) = straight();
        let j = dr
            .jacobian(&[feature(1), feature(2), feature(3)], &features, &poses)
            .unwrap();
        assert_eq!(j.shape(), (9, 12));
        // The first feature is where the near gripper holds: its translation moves it fully,
        // the far gripper's by exp(-2 x 0.5).
        assert_eq!(j[(0, 0)], 1.0);
        assert!((j[(0, 6)] - (-1.0f64).exp()).abs() < 1e-12);
        // Turning the far gripper about z swings the near end (r = -0.5 x) along -y.
        let swing = j[(1, 11)];
        assert!((swing + 0.5 * (-1.0f64).exp()).abs() < 1e-6, "{swing}");
        // The middle feature is equally far from both.
        assert_eq!(j[(3, 0)], j[(3, 6)]);
        // Poses too short for two 6-DoF grippers are refused.
        assert!(dr.jacobian(&[feature(1)], &features, &poses[..7]).is_none());
    }

    #[test]
    fn a_given_jacobian_of_the_wrong_shape_is_refused() {
        let mut c = GivenJacobian::new(ServoGains::default(), "given");
        c.set_jacobian(DMatrix::identity(6, 3));
        let features = [0.0f32; 9];
        let zeros = [0.0f32; 3];
        let obs = Observation {
            time: 0.0,
            period: 0.1,
            features: &features,
            feature_velocities: &features,
            last_command: &zeros,
            gripper_poses: &zeros,
            locked: &[false; 3],
            gripper_wrenches: &[],
        };
        let goal = Goal::point(feature(2), glam::Vec3::X);
        let mut u = [0.0f32; 3];
        let e = c.command(&obs, &goal, &mut u).unwrap_err();
        assert!(e.to_string().contains("given Jacobian"), "{e}");
        c.set_jacobian(DMatrix::identity(3, 3));
        c.command(&obs, &goal, &mut u).unwrap();
        assert!((u[0] - 0.2).abs() < 1e-6, "{u:?}");
    }
}
