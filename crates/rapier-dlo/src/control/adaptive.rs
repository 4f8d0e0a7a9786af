//! The paper's adaptive controller with online learning (eqs. 11-12).
//!
//! The command `u = J_hat^+ (y_dot_d - K_p dy)` (eq. 11) from the RBFN's Jacobian of the target
//! feature, and the online weight update `d/dt w_ij = r_dot_i L theta (dy_j + lambda e_wj)`
//! (eq. 12), discretised per control step. It reads observations and a model; it never touches
//! Rapier.

use super::servo::{ServoGains, servo_command, servo_command_stacked, v3};
use super::{ControlError, Controller, Goal, Observation, ShapeGoal};
use crate::common::Feature;
pub use crate::common::UpdateLaw;
use crate::common::adaptive_defaults as defaults;
use crate::common::gripper_kinds;
use crate::learn::Layout;
use crate::learn::input::feature_polyline_length;
use crate::learn::linalg::dot4;
use crate::learn::rbfn::{Rbfn, neuron_exp};
use crate::scene::ControllerSpec;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Parameters of the adaptive controller (the paper's K_p, L_i, lambda and its remarks).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct AdaptiveParams {
    /// Position gain K_p (the same on every axis).
    pub kp: f64,
    /// Update gain L_i (a diagonal matrix with this value).
    pub l_gain: f64,
    /// Weight of the model error in the update, lambda.
    pub lambda: f64,
    /// Whether the online update (eq. 12) runs.
    pub online_update: bool,
    /// Singular values below this fraction of the largest are dropped from `J_hat^+`.
    pub truncation: f64,
    /// The update is skipped when a measured feature speed reaches this (m/s): such speeds
    /// are simulator glitches, not information about the model.
    pub max_feature_speed: f64,
    /// In which units eq. 12 runs (see [`UpdateLaw`]).
    pub update_law: UpdateLaw,
}

impl AdaptiveParams {
    /// The parameters of a scene's `task.controller` section, with the online update on or
    /// off: what an app needs to run a task's controller without the experiment harness.
    ///
    /// ```
    /// use rapier_dlo::control::AdaptiveParams;
    /// let scene = rapier_dlo::Scene::from_ron_str("task.ron", r#"(task: (
    ///     name: "reach",
    ///     kind: FixedTarget(feature: 5, position: (0.2, 0.0, 0.2)),
    ///     model: "model.ron",
    ///     controller: (kp: 0.2, l_gain: 20.0, lambda: 10.0),
    ///     duration: 40.0,
    /// ))"#)?;
    /// let task = scene.task.as_ref().expect("task 1 has a task section");
    /// let params = AdaptiveParams::from_spec(&task.controller, true);
    /// assert_eq!((params.kp as f32, params.l_gain, params.lambda), (0.2, 20.0, 10.0));
    /// # Ok::<(), rapier_dlo::SceneError>(())
    /// ```
    pub fn from_spec(spec: &ControllerSpec, online_update: bool) -> AdaptiveParams {
        AdaptiveParams {
            kp: decimal(spec.kp.get()),
            l_gain: decimal(spec.l_gain.get()),
            lambda: decimal(spec.lambda.get()),
            online_update,
            truncation: decimal(spec.truncation.get()),
            max_feature_speed: decimal(spec.max_feature_speed.get()),
            update_law: spec.update_law,
        }
    }
}

/// A scene's number as the decimal it was written as: `0.2` stored as an `f32` widens to the
/// `f64` 0.2, not to 0.20000000298. So a scene's gains and the defaults, or a benchmark's
/// `f64` gains, are the same numbers.
fn decimal(x: f32) -> f64 {
    // `f32`'s `Display` is the shortest decimal that reads back as `x`, so this never fails.
    x.to_string().parse().unwrap_or(x as f64)
}

impl Default for AdaptiveParams {
    fn default() -> Self {
        AdaptiveParams {
            kp: defaults::KP,
            l_gain: defaults::L_GAIN,
            lambda: defaults::LAMBDA,
            online_update: true,
            truncation: defaults::TRUNCATION,
            max_feature_speed: defaults::MAX_FEATURE_SPEED,
            update_law: UpdateLaw::default(),
        }
    }
}

/// The paper's adaptive controller with online learning, for any grippers the model was
/// trained for, and for one target feature ([`Goal`]) or several at once ([`ShapeGoal`]:
/// their Jacobians stacked, each feature's rows updated by its own error).
#[derive(Clone, Debug)]
pub struct AdaptiveController {
    model: Rbfn,
    params: AdaptiveParams,
    /// The model's features and grippers.
    layout: Layout,
    /// Which command components are angular velocities.
    angular: Vec<bool>,
    /// Output weights (`vec J = weights theta`), updated online: in physical units, except
    /// that angular columns of a model with `angular_by_length` are per unit rope length.
    weights: Vec<f64>,
    /// The network input of the current observation.
    phi: Vec<f32>,
    scratch: Vec<f32>,
    theta: Vec<f32>,
    /// Activations in f64, for the weight products.
    theta64: Vec<f64>,
    /// Centres transposed (`d x q`) and their squared norms: the activation loop then runs
    /// over neurons innermost, which vectorises.
    mu_t: Vec<f32>,
    mu_norm2: Vec<f32>,
    inv_sigma2: Vec<f32>,
    /// The rope-length proxy of the current observation (1 unless `angular_by_length`).
    length: f64,
    /// The model's prior Jacobians of the current observation, `3 m n` in the stored weights'
    /// units (empty without a prior). The online update changes the network's weights only.
    prior: Vec<f64>,
    prior_f32: Vec<f32>,
    last_model_error: Option<f64>,
    updates: u64,
}

/// One target of a goal: the feature's index, its desired position and velocity.
struct Target {
    index: usize,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
}

impl AdaptiveController {
    /// A controller starting from an offline model. The model itself is not changed.
    pub fn new(model: Rbfn, params: AdaptiveParams) -> Self {
        let layout = model.layout();
        let n = model.n;
        let angular: Vec<bool> = (0..n).map(|c| layout.is_angular(c)).collect();
        let column_scale: Vec<f64> = (0..n).map(|c| model.column_scale(c, 1.0) as f64).collect();
        let (d, q) = (model.input_dim(), model.q);
        let weights = model
            .w
            .chunks_exact(q)
            .enumerate()
            .flat_map(|(row, w)| {
                let scale = column_scale[(row / 3) % n];
                w.iter().map(move |w| *w as f64 * scale)
            })
            .collect();
        let mut mu_t = vec![0.0; d * q];
        for k in 0..q {
            for a in 0..d {
                mu_t[a * q + k] = model.mu[k * d + a];
            }
        }
        let mu_norm2 = model
            .mu
            .chunks_exact(d)
            .map(|c| c.iter().map(|v| v * v).sum())
            .collect();
        let inv_sigma2 = model.sigma.iter().map(|s| 1.0 / (s * s)).collect();
        AdaptiveController {
            model,
            params,
            layout,
            angular,
            weights,
            phi: vec![0.0; d],
            scratch: vec![0.0; d],
            theta: vec![0.0; q],
            theta64: vec![0.0; q],
            mu_t,
            mu_norm2,
            inv_sigma2,
            length: 1.0,
            prior: Vec::new(),
            prior_f32: Vec::new(),
            last_model_error: None,
            updates: 0,
        }
    }

    /// The parameters.
    pub fn params(&self) -> &AdaptiveParams {
        &self.params
    }

    /// Switches the online update (eq. 12) on or off from the next step; the weights learnt so
    /// far are kept.
    pub fn set_online_update(&mut self, on: bool) {
        self.params.online_update = on;
    }

    /// How many online updates were applied.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// The factor from the stored weights' column `c` to physical units.
    fn column_factor(&self, c: usize) -> f64 {
        if self.angular[c] && self.model.angular_by_length {
            self.length
        } else {
            1.0
        }
    }

    /// Feature `i`'s `3 x n` Jacobian for the activations in `self.theta`, in the stored
    /// weights' units (see [`AdaptiveController::column_factor`]).
    fn stored_jacobian(&self, i: usize) -> DMatrix<f64> {
        let (q, n) = (self.model.q, self.model.n);
        DMatrix::from_fn(3, n, |r, c| {
            let at = i * 3 * n + c * 3 + r;
            dot4(&self.weights[at * q..(at + 1) * q], &self.theta64) + self.prior_at(at)
        })
    }

    /// Entry `at` of the prior Jacobians (eq. 3 layout), stored units; 0 without a prior.
    fn prior_at(&self, at: usize) -> f64 {
        self.prior.get(at).copied().unwrap_or(0.0)
    }

    /// Feature `i`'s Jacobian in physical units.
    fn jacobian(&self, i: usize) -> DMatrix<f64> {
        let mut j = self.stored_jacobian(i);
        for c in 0..self.model.n {
            let f = self.column_factor(c);
            if f != 1.0 {
                j.column_mut(c).scale_mut(f);
            }
        }
        j
    }

    /// Activations `theta(phi)` (eq. 4) into `self.theta`, as [`Rbfn::activations`] but with
    /// the distances expanded as `|phi|^2 + |mu|^2 - 2 phi . mu` over transposed centres.
    fn activate(&mut self, features: &[f32], poses: &[f32]) {
        self.model
            .input
            .encode(&self.layout, features, poses, &mut self.phi);
        self.model.normalise_input(&self.phi, &mut self.scratch);
        if self.model.angular_by_length {
            self.length = feature_polyline_length(features) as f64;
        }
        if !self.model.prior.is_none() {
            self.prior_f32.resize(self.model.output_dim(), 0.0);
            self.prior_f32.fill(0.0);
            self.model
                .prior
                .add_to(&self.layout, features, poses, &mut self.prior_f32);
            let n = self.model.n;
            let mut prior = std::mem::take(&mut self.prior);
            prior.resize(self.prior_f32.len(), 0.0);
            for (k, (p, v)) in prior.iter_mut().zip(&self.prior_f32).enumerate() {
                *p = *v as f64 / self.column_factor((k / 3) % n);
            }
            self.prior = prior;
        }
        let q = self.model.q;
        let phi2: f32 = self.scratch.iter().map(|v| v * v).sum();
        self.theta.fill(0.0);
        for (a, &p) in self.scratch.iter().enumerate() {
            for (acc, m) in self.theta.iter_mut().zip(&self.mu_t[a * q..(a + 1) * q]) {
                *acc += p * m;
            }
        }
        let terms = self
            .theta
            .iter_mut()
            .zip(&mut self.theta64)
            .zip(&self.mu_norm2)
            .zip(&self.inv_sigma2);
        for (((t, t64), m2), inv) in terms {
            let dist = (phi2 + m2 - 2.0 * *t).max(0.0);
            *t = neuron_exp(-dist * inv);
            *t64 = *t as f64;
        }
    }

    /// Estimated `3 x n` Jacobian of `feature` for the feature positions `features` (3 m
    /// values) and gripper poses `poses`.
    pub fn estimate(&mut self, features: &[f32], poses: &[f32], feature: Feature) -> DMatrix<f64> {
        self.activate(features, poses);
        self.jacobian(feature.index())
    }

    /// Eq. 12, one step of length `dt`: `w_cj += dt r_dot_c L theta (dy_j + lambda e_wj)`,
    /// `r_dot` and `e_w` in the stored weights' units.
    fn update(&mut self, feature: usize, r_dot: &[f64], dy: &Vector3<f64>, e_w: &[f64], dt: f64) {
        let (q, n) = (self.model.q, self.model.n);
        let (l_gain, lambda) = (self.params.l_gain, self.params.lambda);
        let nrm = &self.model.normalisation;
        let energy = 1.0 / (1.0 + dot4(&self.theta64, &self.theta64));
        for (c, &r_c) in r_dot.iter().enumerate() {
            // (command scale, dy scale, e_w scale, weight-step scale) of the law's units.
            let (r_unit, dy_unit, ew_unit, out_scale) = match self.params.update_law {
                UpdateLaw::Raw => (1.0, 1.0, 1.0, 1.0),
                UpdateLaw::EnergyNormalised => (1.0, 1.0, 1.0, energy),
                UpdateLaw::NetworkUnits => {
                    let r_unit = if self.angular[c] {
                        nrm.rdot_scale_angular
                    } else {
                        nrm.rdot_scale
                    };
                    (
                        r_unit as f64,
                        nrm.phi_scale as f64,
                        nrm.xdot_scale as f64,
                        self.model.column_scale(c, 1.0) as f64,
                    )
                }
            };
            for j in 0..3 {
                let gain = out_scale
                    * dt
                    * (r_c / r_unit)
                    * l_gain
                    * (dy[j] / dy_unit + lambda * e_w[j] / ew_unit);
                if gain == 0.0 {
                    continue;
                }
                let row = (feature * 3 * n + c * 3 + j) * q;
                for (w, t) in self.weights[row..row + q].iter_mut().zip(&self.theta64) {
                    *w += gain * t;
                }
            }
        }
        self.updates += 1;
    }

    /// Feature `i`'s 3x3 Jacobian for one translating gripper (the paper's), without
    /// allocating.
    fn jacobian3(&self, i: usize) -> Matrix3<f64> {
        let q = self.model.q;
        Matrix3::from_fn(|r, c| {
            let at = i * 9 + c * 3 + r;
            dot4(&self.weights[at * q..(at + 1) * q], &self.theta64) + self.prior_at(at)
        })
    }

    /// Eq. 11 and 12 for one target of the paper's translating gripper, on static 3x3
    /// matrices: the same arithmetic as [`AdaptiveController::command_targets`], with no
    /// allocation in the step.
    fn command_paper(&mut self, obs: &Observation<'_>, t: &Target, command: &mut [f32]) {
        let i = t.index;
        let y = v3(&obs.features[3 * i..3 * i + 3]);
        let y_dot = v3(&obs.feature_velocities[3 * i..3 * i + 3]);
        let r_dot = v3(obs.last_command);
        let mut j = self.jacobian3(i);
        let e_w = y_dot - j * r_dot; // eq. 8
        self.last_model_error = Some(e_w.norm());
        if self.update_allowed(obs, r_dot.norm()) {
            self.update(
                i,
                r_dot.as_slice(),
                &(y - t.position),
                e_w.as_slice(),
                obs.period,
            );
            j = self.jacobian3(i);
        }
        let gains = ServoGains {
            kp: self.params.kp,
            truncation: self.params.truncation,
        };
        let goal = Goal {
            feature: Feature::from_index(i),
            position: glam::DVec3::from_array(t.position.into()).as_vec3(),
            velocity: glam::DVec3::from_array(t.velocity.into()).as_vec3(),
        };
        servo_command(&j, y, &goal, gains, obs.locked, command); // eq. 11
    }

    /// Whether eq. 12 runs this step: switched on, a command was applied, and no feature moves
    /// implausibly fast (a simulator glitch, not information about the model).
    fn update_allowed(&self, obs: &Observation<'_>, command_norm: f64) -> bool {
        let fastest = obs
            .feature_velocities
            .chunks_exact(3)
            .map(|v| v3(v).norm())
            .fold(0.0, f64::max);
        let plausible = fastest.is_finite() && fastest < self.params.max_feature_speed;
        self.params.online_update && plausible && command_norm > 0.0
    }

    /// Eq. 11 and 12 for the stacked targets.
    fn command_targets(
        &mut self,
        obs: &Observation<'_>,
        targets: &[Target],
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let n = self.model.n;
        let pose_dim = self.layout.pose_dim();
        if obs.gripper_poses.len() != pose_dim {
            return Err(ControlError::Dimension {
                what: "gripper poses",
                got: obs.gripper_poses.len(),
                expected: pose_dim,
            });
        }
        self.activate(obs.features, obs.gripper_poses);
        if let [target] = targets
            && gripper_kinds::is_papers(&self.model.grippers)
        {
            self.command_paper(obs, target, command);
            return Ok(());
        }
        // The command in the stored weights' units.
        let r_dot = DVector::from_fn(n, |c, _| obs.last_command[c] as f64 * self.column_factor(c));
        let update = self.update_allowed(obs, r_dot.norm());
        let mut error2 = 0.0;
        for t in targets {
            let i = t.index;
            let y = v3(&obs.features[3 * i..3 * i + 3]);
            let y_dot = v3(&obs.feature_velocities[3 * i..3 * i + 3]);
            let y_dot = DVector::from_column_slice(y_dot.as_slice());
            let e_w = y_dot - self.stored_jacobian(i) * &r_dot; // eq. 8
            error2 += e_w.norm_squared();
            if update {
                self.update(
                    i,
                    r_dot.as_slice(),
                    &(y - t.position),
                    e_w.as_slice(),
                    obs.period,
                );
            }
        }
        self.last_model_error = Some(error2.sqrt());
        let k = targets.len();
        let mut j = DMatrix::zeros(3 * k, n);
        let mut dy = DVector::zeros(3 * k);
        let mut desired_velocity = DVector::zeros(3 * k);
        for (row, t) in targets.iter().enumerate() {
            let i = t.index;
            j.rows_mut(3 * row, 3).copy_from(&self.jacobian(i));
            let y = v3(&obs.features[3 * i..3 * i + 3]);
            dy.rows_mut(3 * row, 3).copy_from(&(y - t.position));
            desired_velocity.rows_mut(3 * row, 3).copy_from(&t.velocity);
        }
        let gains = ServoGains {
            kp: self.params.kp,
            truncation: self.params.truncation,
        };
        servo_command_stacked(&j, &dy, &desired_velocity, gains, obs.locked, command); // eq. 11
        Ok(())
    }
}

impl Controller for AdaptiveController {
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let index = obs.target_index(goal, self.model.m, self.model.n, command)?;
        let target = Target {
            index,
            position: v3(&goal.position.to_array()),
            velocity: v3(&goal.velocity.to_array()),
        };
        self.command_targets(obs, &[target], command)
    }

    fn command_shape(
        &mut self,
        obs: &Observation<'_>,
        goal: &ShapeGoal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        obs.check(self.model.m, self.model.n, command)?;
        let targets = goal
            .features
            .iter()
            .zip(&goal.positions)
            .map(|(f, p)| {
                if f.index() >= self.model.m {
                    return Err(ControlError::NoSuchFeature {
                        feature: *f,
                        count: self.model.m,
                    });
                }
                Ok(Target {
                    index: f.index(),
                    position: v3(&p.to_array()),
                    velocity: Vector3::zeros(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        self.command_targets(obs, &targets, command)
    }

    fn model_error(&self) -> Option<f64> {
        self.last_model_error
    }

    fn name(&self) -> &str {
        if self.params.online_update {
            "adaptive (online update)"
        } else {
            "adaptive (offline model only)"
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_default_scene_section_gives_the_default_parameters_exactly() {
        let from_scene = AdaptiveParams::from_spec(&ControllerSpec::default(), true);
        assert_eq!(from_scene, AdaptiveParams::default());
        let spec = ControllerSpec {
            kp: crate::scene::Positive::lit(0.7),
            ..ControllerSpec::default()
        };
        assert_eq!(AdaptiveParams::from_spec(&spec, false).kp, 0.7);
    }

    #[test]
    fn fast_activations_match_the_model() {
        let mut rng = crate::common::rng::Rng::new(4);
        let (m, q) = (4, 37);
        let nrm = crate::learn::rbfn::Normalisation {
            phi_mean: vec![0.1; 3 * m],
            phi_scale: 0.5,
            phi_scale_orientation: 1.0,
            xdot_scale: 1.0,
            rdot_scale: 1.0,
            rdot_scale_angular: 1.0,
        };
        let mu = (0..q * 3 * m).map(|_| rng.normal() as f32).collect();
        let sigma = (0..q).map(|_| 2.0 + rng.uniform() as f32).collect();
        let model = Rbfn::new(&crate::learn::Layout::paper(m), nrm, mu, sigma);
        let phi: Vec<f32> = (0..3 * m).map(|_| rng.normal() as f32).collect();
        let (mut scratch, mut theta) = (vec![0.0; 3 * m], vec![0.0; q]);
        model.activations(&phi, &mut scratch, &mut theta);
        let mut c = AdaptiveController::new(model, AdaptiveParams::default());
        c.activate(&phi, &[0.0; 3]);
        for (a, b) in c.theta.iter().zip(&theta) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    #[test]
    fn the_controller_predicts_what_a_model_with_a_prior_predicts() {
        use crate::learn::{GripperKind, JacobianPrior, Layout};
        let mut rng = crate::common::rng::Rng::new(5);
        let (m, q) = (5, 11);
        let layout = Layout::new(m, vec![GripperKind::SixDof; 2]);
        let d = 3 * m + 12;
        let nrm = crate::learn::rbfn::Normalisation {
            phi_mean: vec![0.0; d],
            phi_scale: 0.3,
            phi_scale_orientation: 1.0,
            xdot_scale: 0.02,
            rdot_scale: 0.03,
            rdot_scale_angular: 0.2,
        };
        let mu = (0..q * d).map(|_| rng.normal() as f32).collect();
        let sigma = (0..q).map(|_| 3.0 + rng.uniform() as f32).collect();
        let mut model = Rbfn::with_input(
            &layout,
            crate::learn::InputRepresentation::WorldPositions,
            true,
            nrm,
            mu,
            sigma,
        );
        model.w.iter_mut().for_each(|w| *w = rng.normal() as f32);
        model.prior = JacobianPrior::DiminishingRigidity { rigidity: 4.0 };
        let features: Vec<f32> = (0..m)
            .flat_map(|i| [0.1 * i as f32, 0.02 * rng.normal() as f32, 0.3])
            .collect();
        let mut poses = features[..3].to_vec();
        poses.extend([0.0, 0.0, 0.0, 1.0]);
        poses.extend_from_slice(&features[3 * m - 3..]);
        poses.extend([0.0, 0.0, 0.0, 1.0]);
        let mut expected = vec![0.0; model.output_dim()];
        model.jacobians(&features, &poses, &mut expected);
        let mut c = AdaptiveController::new(model, AdaptiveParams::default());
        for i in 0..m {
            let j = c.estimate(&features, &poses, Feature::from_index(i));
            for col in 0..12 {
                for r in 0..3 {
                    let e = expected[i * 36 + col * 3 + r] as f64;
                    assert!(
                        (j[(r, col)] - e).abs() < 1e-4 * (1.0 + e.abs()),
                        "{i} {col} {r}"
                    );
                }
            }
        }
    }
}
