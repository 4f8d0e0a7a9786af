//! The one stepping core: what happens to a DLO around every physics step, whoever owns the
//! pipeline.
//!
//! [`DloStepper`] owns a [`Dlo`], its [`FeatureTracker`] and [`CommandLimits`], and the control
//! clock (physics steps per control period, read from the world's integration parameters).
//! Before every physics step it re-centres the rod's springs, reads the wrench each gripper's
//! weld transmitted and holds each gripper to its force and torque limits ([`super::stall`]);
//! once per control period it checks the physical invariants ([`InvariantMonitor`]), reads the
//! features and the grippers' achieved motion, and applies a command (limited) to the grippers. [`super::DloWorld`] (a headless world stepped at the control rate)
//! and [`crate::plugin::DloPlugin`] (a DLO inside someone else's world) are both thin loops
//! around it, so the two cannot drift apart.

use super::grippers::{self, ControlledGripper, GripperLoad};
use super::{Dlo, FeatureTracker, InvariantMonitor, SimError, feature_arc_lengths, substep_length};
use crate::common::{GripperKind, Observation, steps_per_control};
use crate::scene::{FeatureSpec, InvariantSpec};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::{ImpulseJointSet, IntegrationParameters, MultibodyJointSet, RigidBodySet};

/// A DLO, its features, its controlled grippers and their limits, and its control clock.
#[derive(Clone, Debug)]
pub struct DloStepper {
    dlo: Dlo,
    tracker: FeatureTracker,
    grippers: Vec<ControlledGripper>,
    monitor: InvariantMonitor,
    /// A grasp slipping past these (m, rad) stalls its gripper: half the invariants' weld
    /// gap and angle.
    slip_limits: (f32, f32),
    steps_per_control: usize,
    dt: f32,
    /// The pipeline's parameters: the rod's springs are set for its substeps, and a weld's
    /// impulse is per substep.
    params: IntegrationParameters,
    /// Physics steps prepared since the clock was last reset.
    steps: i64,
    command: Vec<f32>,
    /// Each gripper's load in the last physics step.
    loads: Vec<GripperLoad>,
    /// Each gripper's physics steps stalled since time 0.
    steps_at_limit: Vec<u64>,
    /// Each gripper's force and torque stalls ([`super::stall`]).
    stalls: Vec<Stalls>,
    /// The grippers' poses at the start of the control period, and the motion they made in
    /// the last one (`n` values, as the command).
    period_start: Vec<Pose>,
    achieved: Vec<f32>,
    /// Whether a gripper stalled since the command was last applied.
    stalled_in_period: bool,
    /// What an [`Observation`] reads besides the features, as of the last
    /// [`DloStepper::read_features`]: the grippers' poses and wrenches, and the locked flags.
    seen_poses: Vec<f32>,
    seen_wrenches: Vec<f32>,
    locked: Vec<bool>,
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
        let n = grippers::command_dim(&grippers);
        Ok(DloStepper {
            tracker: FeatureTracker::new(arc, features.smoothing.get()),
            dlo,
            command: vec![0.0; n],
            loads: vec![GripperLoad::default(); grippers.len()],
            steps_at_limit: vec![0; grippers.len()],
            stalls: vec![Stalls::default(); grippers.len()],
            period_start: Vec::new(),
            achieved: vec![0.0; n],
            stalled_in_period: false,
            seen_poses: Vec::new(),
            seen_wrenches: Vec::new(),
            locked: grippers.iter().flat_map(|g| g.locked()).collect(),
            grippers,
            monitor: InvariantMonitor::default(),
            slip_limits: slip_limits(&InvariantSpec::default()),
            steps_per_control,
            dt: params.dt,
            params: *params,
            steps: 0,
        })
    }

    /// Sets the rod's springs for `params` from the next step on, when the caller changed the
    /// world's step after building this core (a run that refines its step, as the physics
    /// tests do); the control clock keeps the `dt` it was built with.
    pub(crate) fn follow_integration_parameters(&mut self, params: &IntegrationParameters) {
        self.params = *params;
    }

    /// The same core checking the invariants against `tolerances`.
    pub fn with_invariants(mut self, tolerances: InvariantSpec) -> Self {
        self.slip_limits = slip_limits(&tolerances);
        self.monitor = InvariantMonitor::new(tolerances);
        self
    }

    /// Call before every physics step: re-centres the springs, reads the load each gripper's
    /// weld transmitted in the last step (from `impulse_joints`) and holds the grippers to
    /// their force limits, and counts the step. Returns the time (s since the clock's reset)
    /// when this step opens a control period, then the caller reads the features and sets the
    /// next command.
    pub fn prepare_step(
        &mut self,
        bodies: &mut RigidBodySet,
        impulse_joints: &ImpulseJointSet,
        multibody_joints: &mut MultibodyJointSet,
    ) -> Option<f64> {
        self.dlo.prepare_step(multibody_joints, &self.params);
        for (load, g) in self.loads.iter_mut().zip(&self.grippers) {
            let (force, torque) = self
                .dlo
                .gripper_wrench(bodies, impulse_joints, g.end, substep_length(&self.params))
                .unwrap_or_default();
            *load = GripperLoad {
                force,
                torque,
                stalled: false,
            };
        }
        self.drive_grippers(bodies);
        if self.steps >= 0 {
            for (count, load) in self.steps_at_limit.iter_mut().zip(&self.loads) {
                *count += u64::from(load.stalled);
            }
        }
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
        self.measure_achieved(bodies);
        if self.tracker.flat_positions().iter().any(|v| !v.is_finite()) {
            return Err(self.non_finite("feature position"));
        }
        let mut poses = std::mem::take(&mut self.seen_poses);
        poses.clear();
        self.gripper_poses(bodies, &mut poses);
        self.seen_poses = poses;
        let mut wrenches = std::mem::take(&mut self.seen_wrenches);
        wrenches.clear();
        self.wrenches(&mut wrenches);
        self.seen_wrenches = wrenches;
        Ok(())
    }

    /// What a controller sees now: the features, their velocities, the grippers' poses and
    /// wrenches as of the last [`DloStepper::read_features`], the locked axes, and
    /// `last_command` (the command applied over the last period, as the loop keeps it). The
    /// one place a loop gets its controller's view of the simulation.
    pub fn observation<'a>(&'a self, time: f64, last_command: &'a [f32]) -> Observation<'a> {
        Observation {
            time,
            period: self.control_period() as f64,
            features: self.tracker.flat_positions(),
            feature_velocities: self.tracker.flat_velocities(),
            last_command,
            gripper_poses: &self.seen_poses,
            locked: &self.locked,
            gripper_wrenches: &self.seen_wrenches,
        }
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
        grippers::limit(
            &self.grippers,
            &self.dlo,
            bodies,
            &self.loads,
            command,
            horizon,
            &mut self.command,
        );
        self.stalled_in_period = false;
        self.drive_grippers(bodies);
        Ok(&self.command)
    }

    /// Sets each gripper's velocity: the command, stalled ([`super::stall`]) at the
    /// gripper's force and torque limits under the last step's loads, and dropped where its
    /// grasp slips past half the weld's tolerances ([`super::slip_stall`]).
    fn drive_grippers(&mut self, bodies: &mut RigidBodySet) {
        let c = *self.dlo.constants();
        let dt = self.dt;
        // How much the load changes per unit of speed in one step, against `stiffness`.
        let per_speed = |stiffness: f32| stiffness * (dt + c.damping_time);
        let (slip_gap, slip_angle) = self.slip_limits;
        // A grasp slips past the slip limits and has slipped until both its offsets are back
        // under half of them (without the band it would chatter: slip, pull, slip). One
        // slipping grasp stops every gripper on the rope: with two, the other one's motion is
        // what loads it.
        for (g, stall) in self.grippers.iter().zip(&mut self.stalls) {
            let (offset, turn) = self.dlo.grip_offset(bodies, g.end).unwrap_or_default();
            let turns = g.kind == GripperKind::SixDof;
            let beyond = |fraction: f32| {
                offset.length() >= fraction * slip_gap
                    || (turns && turn.length() >= fraction * slip_angle)
            };
            stall.slip = beyond(1.0) || (stall.slip && beyond(SLIP_RELEASE));
        }
        let any_slip = self.stalls.iter().any(|s| s.slip);
        let mut at = 0;
        let gripper_state = self.grippers.iter().zip(&mut self.loads);
        for ((g, load), stall) in gripper_state.zip(&mut self.stalls) {
            let span = self.dlo.free_span(g.end);
            let (offset, turn) = self.dlo.grip_offset(bodies, g.end).unwrap_or_default();
            let u = &self.command[at..at + g.kind.command_dim()];
            let mut linear = Vector::new(u[0], u[1], u[2]);
            if let Some(limit) = g.limits.max_force {
                let rate = c
                    .axial_rigidity
                    .map_or(0.0, |ea| 0.5 / per_speed(ea / span));
                let fastest = g.limits.speed_limit.unwrap_or(DEFAULT_YIELD_SPEED);
                (linear, stall.force) =
                    super::stall(linear, load.force, limit, rate, fastest, stall.force);
            }
            let turns = g.kind == GripperKind::SixDof;
            let mut angular = Vector::ZERO;
            if turns {
                angular = Vector::new(u[3], u[4], u[5]);
                if let Some(limit) = g.limits.max_torque {
                    let stiffness = c.bending_rigidity.max(c.twisting_rigidity) / span;
                    let rate = 0.5 / per_speed(stiffness);
                    let fastest = g.limits.angular_speed_limit.unwrap_or(DEFAULT_YIELD_TURN);
                    (angular, stall.torque) =
                        super::stall(angular, load.torque, limit, rate, fastest, stall.torque);
                }
            }
            // Stopped by a slip, the gripper drops its command and follows both its offsets
            // back to the release band: the rope's pull and the turn it holds load the one weld.
            if any_slip {
                linear =
                    super::slip_stall(offset, SLIP_RELEASE * slip_gap, dt).unwrap_or(Vector::ZERO);
                if turns {
                    angular = super::slip_stall(turn, SLIP_RELEASE * slip_angle, dt)
                        .unwrap_or(Vector::ZERO);
                }
            }
            load.stalled = stall.force.is_some() || stall.torque.is_some() || any_slip;
            self.stalled_in_period |= load.stalled;
            // Stalled, the gripper still never moves faster than its speed limits (yielding
            // adds to the command). Not stalled, the command is already within them: untouched.
            if load.stalled {
                (linear, angular) = g.limits.limit_speeds(linear, angular);
            }
            self.dlo.set_gripper_twist(bodies, g.end, linear, angular);
            at += g.kind.command_dim();
        }
    }

    /// The grippers' motion over the control period just ended, from their poses.
    fn measure_achieved(&mut self, bodies: &RigidBodySet) {
        let period = self.control_period();
        let poses = self
            .grippers
            .iter()
            .map(|g| self.dlo.gripper_pose(bodies, g.end).unwrap_or_default());
        let first = self.period_start.is_empty();
        let mut at = 0;
        for (i, (g, now)) in self.grippers.iter().zip(poses).enumerate() {
            if first {
                self.period_start.push(now);
                at += g.kind.command_dim();
                continue;
            }
            let start = self.period_start[i];
            let linear = (now.translation - start.translation) / period;
            self.achieved[at..at + 3].copy_from_slice(&linear.to_array());
            if g.kind == GripperKind::SixDof {
                let turn = (now.rotation * start.rotation.inverse()).normalize();
                let angular = turn.to_scaled_axis() / period;
                self.achieved[at + 3..at + 6].copy_from_slice(&angular.to_array());
            }
            self.period_start[i] = now;
            at += g.kind.command_dim();
        }
    }

    /// Each gripper's load in the last physics step, in command order: the wrench its weld
    /// transmitted to the rope (the rope's tension where it is held, and its torque there),
    /// and whether it stalled.
    pub fn loads(&self) -> &[GripperLoad] {
        &self.loads
    }

    /// Appends the grippers' wrenches to `out`: six values per gripper in command order, the
    /// force on the rope (N) then the torque (N m), world axes.
    pub fn wrenches(&self, out: &mut Vec<f32>) {
        for load in &self.loads {
            out.extend(load.force.to_array());
            out.extend(load.torque.to_array());
        }
    }

    /// Seconds each gripper, in command order, spent stalled (at its force or torque limit,
    /// or with its grasp slipping) since time 0.
    pub fn time_at_limit(&self) -> Vec<f64> {
        self.steps_at_limit
            .iter()
            .map(|&steps| steps as f64 * self.dt as f64)
            .collect()
    }

    /// The grippers' motion over the last control period (`n` values, as the command): what
    /// the command achieved, less than it where a gripper stalled or a weld gave.
    pub fn achieved(&self) -> &[f32] {
        &self.achieved
    }

    /// Whether a gripper stalled in a physics step since the last command was applied.
    pub fn stalled_in_period(&self) -> bool {
        self.stalled_in_period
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
    pub fn locked(&self) -> &[bool] {
        &self.locked
    }
}

/// How fast a stalled gripper without a speed limit may yield, m/s and rad/s.
const DEFAULT_YIELD_SPEED: f32 = 0.1;
const DEFAULT_YIELD_TURN: f32 = 0.5;

/// One gripper's force and torque stalls (the speed each allows along its load while
/// stalled), and whether its grasp is slipping.
#[derive(Clone, Copy, Debug, Default)]
struct Stalls {
    force: Option<f32>,
    torque: Option<f32>,
    slip: bool,
}

/// The fraction of the slip limits a slipping grasp must be back under before its gripper
/// follows commands again.
const SLIP_RELEASE: f32 = 0.5;

/// The slip at which a gripper stalls: half the weld gap (m) and angle (rad) the invariants
/// allow, leaving the other half for a weld that truly gives way.
fn slip_limits(tolerances: &InvariantSpec) -> (f32, f32) {
    (
        0.5 * tolerances.weld_gap.get(),
        0.5 * tolerances.weld_angle_deg.get().to_radians(),
    )
}
