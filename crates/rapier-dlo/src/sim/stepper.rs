//! The one stepping core: what happens to a DLO around every physics step, whoever owns the
//! pipeline.
//!
//! [`DloStepper`] owns a [`Dlo`], its [`FeatureTracker`] and [`CommandLimits`], and the control
//! clock (physics steps per control period, read from the world's integration parameters).
//! Before every physics step it re-centres the rod's springs; once per control period it checks
//! the physical invariants ([`InvariantMonitor`]), reads the features and applies a command
//! (limited) to the gripper. [`super::DloWorld`] (a headless world stepped at the control rate)
//! and [`crate::plugin::DloPlugin`] (a DLO inside someone else's world) are both thin loops
//! around it, so the two cannot drift apart.

use super::grippers::{self, ControlledGripper};
use super::{Dlo, FeatureTracker, InvariantMonitor, SimError, feature_arc_lengths};
use crate::common::steps_per_control;
use crate::scene::{FeatureSpec, InvariantSpec};
use rapier3d::prelude::{IntegrationParameters, MultibodyJointSet, RigidBodySet};

/// A DLO, its features, its controlled grippers and their limits, and its control clock.
#[derive(Clone, Debug)]
pub struct DloStepper {
    dlo: Dlo,
    tracker: FeatureTracker,
    grippers: Vec<ControlledGripper>,
    monitor: InvariantMonitor,
    steps_per_control: usize,
    dt: f32,
    /// Physics steps prepared since the clock was last reset.
    steps: i64,
    command: Vec<f32>,
}

impl DloStepper {
    /// A core for `dlo` with features laid out by `features`, commanded through `grippers`
    /// (each holding an end `dlo` holds; the paper's is [`ControlledGripper::paper`]), and
    /// `control_rate_hz` control periods per second of the world stepped with `params`.
    /// Invariants are checked against [`InvariantSpec::default`] until
    /// [`DloStepper::with_invariants`] says otherwise.
    ///
    /// # Errors
    /// [`SimError::ControlRate`] unless a control period is a whole number of `params.dt`;
    /// [`SimError::NotHeld`] for a gripper at an end `dlo` does not hold.
    pub fn new(
        dlo: Dlo,
        features: &FeatureSpec,
        grippers: Vec<ControlledGripper>,
        params: &IntegrationParameters,
        control_rate_hz: f32,
    ) -> Result<Self, SimError> {
        let steps_per_control = steps_per_control(params.dt, control_rate_hz)?;
        if let Some(g) = grippers.iter().find(|g| dlo.gripper_at(g.end).is_none()) {
            return Err(SimError::NotHeld { end: g.end });
        }
        let arc = feature_arc_lengths(features, dlo.constants().length);
        Ok(DloStepper {
            tracker: FeatureTracker::new(arc, features.smoothing.get()),
            dlo,
            command: vec![0.0; grippers::command_dim(&grippers)],
            grippers,
            monitor: InvariantMonitor::default(),
            steps_per_control,
            dt: params.dt,
            steps: 0,
        })
    }

    /// The same core checking the invariants against `tolerances`.
    pub fn with_invariants(mut self, tolerances: InvariantSpec) -> Self {
        self.monitor = InvariantMonitor::new(tolerances);
        self
    }

    /// Call before every physics step: re-centres the springs and counts the step. Returns the
    /// time (s since the clock's reset) when this step opens a control period, then the caller
    /// reads the features and sets the next command.
    pub fn prepare_step(&mut self, multibody_joints: &mut MultibodyJointSet) -> Option<f64> {
        self.dlo.prepare_step(multibody_joints);
        let opens = self.steps.rem_euclid(self.steps_per_control as i64) == 0;
        let time = self.time();
        self.steps += 1;
        opens.then_some(time)
    }

    /// Checks the invariants, then reads the feature positions and updates their velocities
    /// over one control period.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] when a DLO body was disabled by Rapier's non-finite quarantine
    /// or a feature position is not finite; [`SimError::Invariant`] when a joint or weld gap,
    /// the weld angle, a nail's drift or a link's speed is beyond its tolerance.
    pub fn read_features(&mut self, bodies: &RigidBodySet) -> Result<(), SimError> {
        self.check_invariants(bodies)?;
        let dlo = &self.dlo;
        let period = self.control_period();
        self.tracker
            .update(period, |s, out| dlo.points_at(bodies, s, out));
        if self.tracker.flat_positions().iter().any(|v| !v.is_finite()) {
            return Err(self.non_finite("feature position"));
        }
        Ok(())
    }

    /// Applies `command` (`n` values, see [`super::grippers`]) through each gripper's
    /// [`super::CommandLimits`] and returns what was applied; held until the next call.
    ///
    /// # Errors
    /// [`SimError::CommandDimension`] for a command of another length than the grippers'.
    pub fn apply_command(
        &mut self,
        bodies: &mut RigidBodySet,
        command: &[f32],
    ) -> Result<&[f32], SimError> {
        let n = grippers::command_dim(&self.grippers);
        if command.len() != n {
            return Err(SimError::CommandDimension {
                got: command.len(),
                expected: n,
            });
        }
        let horizon = self.control_period();
        grippers::apply(
            &self.grippers,
            &self.dlo,
            bodies,
            command,
            horizon,
            &mut self.command,
        );
        Ok(&self.command)
    }

    /// Appends the grippers' poses (see [`super::grippers`]) to `out`.
    pub fn gripper_poses(&self, bodies: &RigidBodySet, out: &mut Vec<f32>) {
        grippers::poses(&self.grippers, &self.dlo, bodies, out);
    }

    /// # Errors
    /// [`SimError::NonFinite`] when a body of the DLO went non-finite or was quarantined.
    pub fn check_health(&self, bodies: &RigidBodySet) -> Result<(), SimError> {
        if self.dlo.is_healthy(bodies) {
            Ok(())
        } else {
            Err(self.non_finite("DLO body state (quarantined by Rapier)"))
        }
    }

    /// Checks Rapier's quarantine, then measures the invariants against their tolerances.
    ///
    /// # Errors
    /// As [`DloStepper::read_features`], without the feature check.
    pub fn check_invariants(&mut self, bodies: &RigidBodySet) -> Result<(), SimError> {
        self.check_health(bodies)?;
        let (step, time) = (self.steps, self.time());
        self.monitor.check(&self.dlo, bodies, step, time)?;
        Ok(())
    }

    /// The invariant monitor: tolerances and the maxima seen.
    pub fn invariants(&self) -> &InvariantMonitor {
        &self.monitor
    }

    /// The invariant monitor, mutably (to take a window's maxima).
    pub fn invariants_mut(&mut self) -> &mut InvariantMonitor {
        &mut self.monitor
    }

    /// The error for a panic inside the engine during the step just prepared.
    pub(crate) fn engine_failure(&self, message: String) -> SimError {
        SimError::Engine {
            message,
            step: self.steps,
            time: self.time(),
        }
    }

    fn non_finite(&self, what: &'static str) -> SimError {
        SimError::NonFinite {
            what,
            step: self.steps,
            time: self.time(),
        }
    }

    /// Restarts the clock at `steps` physics steps (0 = time 0); negative while settling.
    pub fn reset_clock(&mut self, steps: i64) {
        self.steps = steps;
    }

    /// Physics steps counted since time 0.
    pub fn steps(&self) -> i64 {
        self.steps
    }

    /// Simulated time since time 0, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt as f64
    }

    /// The physics step, s (the world's `IntegrationParameters::dt`).
    pub fn dt(&self) -> f32 {
        self.dt
    }

    /// Physics steps per control period.
    pub fn steps_per_control(&self) -> usize {
        self.steps_per_control
    }

    /// The control period, s.
    pub fn control_period(&self) -> f32 {
        self.steps_per_control as f32 * self.dt
    }

    /// The command applied over the current control period (`n` values).
    pub fn command(&self) -> &[f32] {
        &self.command
    }

    /// The DLO.
    pub fn dlo(&self) -> &Dlo {
        &self.dlo
    }

    /// The DLO, mutably (to nail it).
    pub fn dlo_mut(&mut self) -> &mut Dlo {
        &mut self.dlo
    }

    /// The DLO, given back (e.g. to [`Dlo::remove`] it).
    pub fn into_dlo(self) -> Dlo {
        self.dlo
    }

    /// The features read at the last control step.
    pub fn features(&self) -> &FeatureTracker {
        &self.tracker
    }

    /// The controlled grippers, in command order.
    pub fn grippers(&self) -> &[ControlledGripper] {
        &self.grippers
    }

    /// The locked flags of all `n` command components.
    pub fn locked(&self) -> Vec<bool> {
        self.grippers.iter().flat_map(|g| g.locked()).collect()
    }
}
