//! One benchmark run: a controller, a rope, a goal, from the settled shape until the goal is
//! held or the time limit passes.

use super::variants::{Camera, ControllerKind, Variant};
use super::{BenchmarkError, Goalpost, RunRecord};
use crate::common::GripperKind;
use crate::common::rng::Rng;
use crate::control::{
    AdaptiveController, AdaptiveParams, Broyden, ControlError, Controller, DiminishingRigidity,
    GivenJacobian, Observation, ServoGains, UpdateLaw, WindowedLeastSquares,
};
use crate::learn::rbfn::Rbfn;
use crate::scene::Scene;
use crate::sim::{DloWorld, oracle_jacobian};
use crate::task::{GiveUp, TaskEnd, TaskRuntime};
use std::time::Instant;

/// A fixed-target run is lost, and stops, once the target is this much further from its goal
/// than at the start (m): no controller here recovers from that within the time limit.
const LOST_BY_M: f64 = 0.1;
/// A fixed-target run is lost, and stops, after the controller has commanded nothing for this
/// long away from the goal (s): a quasi-static rope does not move by itself.
const STALLED_S: f64 = 2.0;
/// Berenson's rigidity for the diminishing-rigidity model and the estimators' prior, 1/m.
pub const RIGIDITY_PER_M: f64 = 4.0;

/// A controller of the benchmark, by kind, so its state (updates, local Jacobians) stays
/// readable. The oracle's Jacobian comes from the simulation ([`oracle_jacobian`]), so it is
/// kept apart from the controllers that see only observations.
pub enum BenchmarkController {
    /// The adaptive RBFN kinds and the offline RBFN.
    Adaptive(Box<AdaptiveController>),
    /// Broyden rank-one updates.
    Broyden(Broyden),
    /// Sliding-window least squares.
    LeastSquares(WindowedLeastSquares),
    /// Berenson's diminishing rigidity.
    DiminishingRigidity(DiminishingRigidity),
    /// The finite-difference oracle: its Jacobian is set from outside each refresh.
    Oracle(GivenJacobian),
}

impl BenchmarkController {
    /// The benchmark's controller `kind` for a rope whose features sit at `arc_lengths` along
    /// its `length`, held by `grippers` (in command order), with the servo `gains`; `model` is
    /// the offline RBFN of the kinds that use one.
    ///
    /// # Errors
    /// [`BenchmarkError::NoModel`] for a kind that needs a model when `model` is `None`.
    pub fn new(
        kind: ControllerKind,
        model: Option<&Rbfn>,
        gains: ServoGains,
        arc_lengths: &[f32],
        length: f32,
        grippers: &[GripperKind],
    ) -> Result<BenchmarkController, BenchmarkError> {
        let adaptive = |update_law, online_update| {
            let params = AdaptiveParams {
                kp: gains.kp,
                truncation: gains.truncation,
                online_update,
                update_law,
                ..AdaptiveParams::default()
            };
            let model = model.ok_or(BenchmarkError::NoModel(kind.name()))?;
            Ok(BenchmarkController::Adaptive(Box::new(
                AdaptiveController::new(model.clone(), params),
            )))
        };
        let prior = DiminishingRigidity::new(gains, RIGIDITY_PER_M, arc_lengths, length, grippers);
        match kind {
            ControllerKind::Adaptive => adaptive(UpdateLaw::EnergyNormalised, true),
            ControllerKind::AdaptiveNetworkUnits => adaptive(UpdateLaw::NetworkUnits, true),
            ControllerKind::AdaptiveRaw => adaptive(UpdateLaw::Raw, true),
            ControllerKind::OfflineRbfn => adaptive(UpdateLaw::EnergyNormalised, false),
            ControllerKind::AdaptiveRelative
            | ControllerKind::AdaptiveRelativePrior
            | ControllerKind::AdaptiveWorldPrior => adaptive(UpdateLaw::EnergyNormalised, true),
            ControllerKind::OfflineRelativePrior | ControllerKind::OfflineWorldPrior => {
                adaptive(UpdateLaw::EnergyNormalised, false)
            }
            ControllerKind::Broyden => Ok(BenchmarkController::Broyden(Broyden::new(
                gains, 0.5, 1e-4, prior,
            ))),
            ControllerKind::LeastSquares => Ok(BenchmarkController::LeastSquares(
                WindowedLeastSquares::new(gains, 20, 0.95, 1e-6, prior),
            )),
            ControllerKind::DiminishingRigidity => {
                Ok(BenchmarkController::DiminishingRigidity(prior))
            }
            ControllerKind::Oracle => Ok(BenchmarkController::Oracle(GivenJacobian::new(
                gains,
                "oracle (finite differences)",
            ))),
        }
    }

    /// The controller, to step.
    pub fn controller_mut(&mut self) -> &mut dyn Controller {
        match self {
            BenchmarkController::Adaptive(c) => c.as_mut(),
            BenchmarkController::Broyden(c) => c,
            BenchmarkController::LeastSquares(c) => c,
            BenchmarkController::DiminishingRigidity(c) => c,
            BenchmarkController::Oracle(c) => c,
        }
    }

    /// The controller, to read.
    pub fn controller(&self) -> &dyn Controller {
        match self {
            BenchmarkController::Adaptive(c) => c.as_ref(),
            BenchmarkController::Broyden(c) => c,
            BenchmarkController::LeastSquares(c) => c,
            BenchmarkController::DiminishingRigidity(c) => c,
            BenchmarkController::Oracle(c) => c,
        }
    }
}

/// What the controller sees: exact features, or a camera's noisy and late ones.
struct Eyes {
    camera: Option<(Camera, Rng)>,
    /// Measured shapes, newest last (camera only).
    history: Vec<Vec<f32>>,
    seen: Vec<f32>,
    seen_before: Option<Vec<f32>>,
    velocity: Vec<f32>,
}

impl Eyes {
    fn new(camera: Option<Camera>, seed: u64) -> Eyes {
        Eyes {
            camera: camera.map(|c| (c, Rng::new(seed))),
            history: Vec::new(),
            seen: Vec::new(),
            seen_before: None,
            velocity: Vec::new(),
        }
    }

    /// Looks at the world; returns the positions and velocities the controller gets.
    fn look<'a>(&'a mut self, world: &'a DloWorld) -> (&'a [f32], &'a [f32]) {
        let Some((camera, rng)) = self.camera.as_mut() else {
            return (world.flat_features(), world.flat_feature_velocities());
        };
        let measured: Vec<f32> = world
            .flat_features()
            .iter()
            .map(|p| p + camera.noise_m * rng.normal() as f32)
            .collect();
        self.history.push(measured);
        let lag = camera.latency_steps.min(self.history.len() - 1);
        let seen = self.history[self.history.len() - 1 - lag].clone();
        self.history
            .drain(..self.history.len().saturating_sub(camera.latency_steps + 1));
        let period = world.control_period();
        self.velocity = match &self.seen_before {
            Some(before) => seen
                .iter()
                .zip(before)
                .map(|(a, b)| (a - b) / period)
                .collect(),
            None => vec![0.0; seen.len()],
        };
        self.seen_before = Some(seen.clone());
        self.seen = seen;
        (&self.seen, &self.velocity)
    }
}

/// One run of the benchmark: its number in the plan, the controller, its goal and its seed
/// (the camera noise's).
#[derive(Clone, Copy)]
pub struct RunPlan<'a> {
    /// The run's number in the whole plan (over every shard).
    pub index: usize,
    /// The controller.
    pub kind: ControllerKind,
    /// Where it must take the rope.
    pub goal: &'a Goalpost,
    /// The seed of the run's randomness.
    pub seed: u64,
}

/// What every run of a benchmark shares: when it gives up, when it has succeeded, and how
/// often the oracle re-measures its Jacobian.
#[derive(Clone, Copy)]
pub struct RunLimits {
    /// Simulated seconds before a point or shape run gives up.
    pub time_limit_s: f64,
    /// Distance to the goal that counts as reached, m.
    pub tolerance_m: f64,
    /// Control steps between the oracle's finite-difference Jacobians.
    pub oracle_refresh: usize,
}

/// Runs `plan.kind` on the rope of `scene` (the rope of `variant`) towards `plan.goal` from the
/// settled shape.
///
/// # Errors
/// [`BenchmarkError::Sim`] when the world cannot be built, [`BenchmarkError::Control`] when
/// the controller refuses a step. A blow-up during the run ends it and is recorded.
pub fn run_one(
    plan: RunPlan<'_>,
    limits: &RunLimits,
    variant: &Variant,
    scene: &Scene,
    model: Option<&Rbfn>,
) -> Result<RunRecord, BenchmarkError> {
    Ok(run_one_traced(plan, limits, variant, scene, model)?.0)
}

/// [`run_one`], with the run's task runtime: its verdict and per-step record.
///
/// # Errors
/// As [`run_one`].
pub fn run_one_traced(
    plan: RunPlan<'_>,
    limits: &RunLimits,
    variant: &Variant,
    scene: &Scene,
    model: Option<&Rbfn>,
) -> Result<(RunRecord, TaskRuntime), BenchmarkError> {
    let RunPlan {
        index,
        kind,
        goal: goalpost,
        seed,
    } = plan;
    let RunLimits {
        time_limit_s,
        tolerance_m,
        oracle_refresh,
    } = *limits;
    let mut world = DloWorld::new(scene)?;
    let period = world.control_period() as f64;
    let gains = ServoGains {
        kp: goalpost.kp(),
        truncation: 0.01,
    };
    let length = world.dlo().constants().length;
    let mut driver = BenchmarkController::new(
        kind,
        model,
        gains,
        world.feature_arc_lengths(),
        length,
        &scene.gripper_kinds(),
    )?;
    let mut eyes = Eyes::new(variant.camera, seed);
    let feature = variant.feature;
    let length = world.dlo().constants().length;
    let duration = match goalpost {
        Goalpost::Point(_) | Goalpost::Shape(_) => time_limit_s,
        Goalpost::Path(p) => p.last().map_or(0.0, |w| w.0 as f64) + 2.0,
    };
    let control_steps = (duration / period).round() as usize;
    // Point-like goals end at the verdict, and are given up when lost; a path's run goes on
    // to its duration for the tracking error, its verdict kept from when it was reached.
    let reaches = !matches!(goalpost, Goalpost::Path(_));
    let mut task = TaskRuntime::new(goalpost.task_kind(feature), tolerance_m, control_steps)
        .map_err(|e| BenchmarkError::Task {
            run: index,
            source: e,
        })?;
    if reaches {
        task = task.with_give_up(GiveUp {
            lost_by_m: LOST_BY_M,
            stalled_s: STALLED_S,
        });
    }
    // The features the oracle measures the Jacobian of.
    let oracle_targets = match goalpost {
        Goalpost::Shape(_) => task.targets().iter().map(|t| t.0).collect(),
        _ => vec![feature],
    };
    let mut record = RunRecord {
        index,
        controller: kind.name().into(),
        variant: variant.name.into(),
        task: goalpost.task().into(),
        target: goalpost.id(),
        ..RunRecord::default()
    };
    let mut nailed = false;
    let (mut model_sq, mut model_n, mut track_sq, mut steps) = (0.0, 0usize, 0.0, 0usize);
    let mut controller_seconds = 0.0;
    let n = world.command().len();
    let mut last_command = vec![0.0f32; n];
    let mut command = vec![0.0f32; n];
    loop {
        let t = world.time();
        task.observe(t, world.features(), &last_command, Vec::new);
        let error = task.error();
        record.final_error_m = error;
        if !reaches {
            track_sq += error * error;
        }
        let over = match task.end() {
            None => false,
            Some(TaskEnd::Succeeded) => reaches,
            Some(_) => true,
        };
        if over || steps >= control_steps {
            break;
        }
        if let Some(at) = variant.nail_midpoint_at_s
            && !nailed
            && t >= at - 1e-9
        {
            world.nail_at(0.5 * length)?;
            nailed = true;
        }
        if let BenchmarkController::Oracle(c) = &mut driver
            && steps.is_multiple_of(oracle_refresh.max(1))
        {
            match oracle_jacobian(&world, &oracle_targets) {
                Ok(j) => c.set_jacobian(j),
                Err(e) if e.is_physics_failure() => {
                    let reason = format!("oracle probe: {e}");
                    task.fail(t, reason.clone());
                    record.blow_up = Some(reason);
                    break;
                }
                Err(e) => return Err(e.into()),
            }
        }
        let objective = task.objective().expect("observed above").clone();
        // The camera's features in place of the simulation's exact ones.
        let (features, feature_velocities) = eyes.look(&world);
        let obs = Observation {
            features,
            feature_velocities,
            ..world.observation(t, &last_command)
        };
        let clock = Instant::now();
        driver
            .controller_mut()
            .pursue(&obs, &objective, &mut command)
            .map_err(|e: ControlError| BenchmarkError::Control {
                run: index,
                source: e,
            })?;
        controller_seconds += clock.elapsed().as_secs_f64();
        if let Some(e) = driver.controller().model_error() {
            model_sq += e * e;
            model_n += 1;
        }
        steps += 1;
        match world.step_command(&command) {
            Ok(applied) => last_command.copy_from_slice(applied),
            Err(e) if e.is_physics_failure() => {
                task.fail(world.time(), e.to_string());
                record.blow_up = Some(e.to_string());
                break;
            }
            Err(e) => return Err(e.into()),
        };
    }
    record.success = task.succeeded();
    record.lost = matches!(task.end(), Some(TaskEnd::Lost | TaskEnd::Stalled));
    // A path starts where the feature is: "time to goal" means nothing there.
    record.time_to_goal_s = if reaches { task.first_within() } else { None };
    record.sim_seconds = world.time();
    record.stalled_s = world.time_at_limit().into_iter().fold(0.0, f64::max);
    record.ended_stalled = world.stalled_in_period();
    record.steps = steps;
    record.step_us = controller_seconds * 1e6 / steps.max(1) as f64;
    record.rms_model_error = (model_n > 0).then(|| (model_sq / model_n as f64).sqrt());
    if let Goalpost::Path(_) = goalpost {
        record.rms_tracking_error_m = Some((track_sq / (steps + 1) as f64).sqrt());
    }
    Ok((record, task))
}
