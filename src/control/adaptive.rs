//! The paper's adaptive controller with online learning (eqs. 11-12).
//!
//! The command `u = J_hat^+ (y_dot_d - K_p dy)` (eq. 11) from the RBFN's Jacobian of the target
//! feature, and the online weight update `d/dt w_ij = r_dot_i L theta (dy_j + lambda e_wj)`
//! (eq. 12), discretised per control step. It reads observations and a model; it never touches
//! Rapier.

use super::servo::{ServoGains, servo_command, v3};
use super::{ControlError, Controller, Goal, Observation};
use crate::common::Feature;
use crate::learn::linalg::dot4;
use crate::learn::rbfn::{Rbfn, neuron_exp};
use nalgebra::{Matrix3, Vector3};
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

/// The units and scaling of the online update law (eq. 12). `L` and `lambda` mean different
/// things in each: the law adds `dy` (a length) to `lambda e_w` (a velocity), so their
/// relative weight depends on the units the law is written in.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
pub enum UpdateLaw {
    /// SI units, the step divided by `1 + theta^T theta` (a normalised adaptive law). The raw
    /// law moves `J_hat` by `theta^T theta` (15-79 for the default 256 wide neurons) times the
    /// weight step; this keeps the step bounded whatever the network's width.
    #[default]
    EnergyNormalised,
    /// Eq. 12 literally, in SI units (m, m/s, s).
    Raw,
    /// Eq. 12 in the network's own normalised units, where the paper trained and adapted:
    /// `r_dot` divided by the RMS command, `dy` by the shape scale and `e_w` by the RMS
    /// feature speed of the training data; the weight step is then mapped back to SI.
    NetworkUnits,
}

impl Default for AdaptiveParams {
    fn default() -> Self {
        AdaptiveParams {
            kp: 0.2,
            l_gain: 20.0,
            lambda: 10.0,
            online_update: true,
            truncation: 0.01,
            max_feature_speed: 0.3,
            update_law: UpdateLaw::EnergyNormalised,
        }
    }
}

/// The paper's adaptive controller with online learning.
#[derive(Clone, Debug)]
pub struct AdaptiveController {
    model: Rbfn,
    params: AdaptiveParams,
    /// Output weights in physical units (`vec J = weights theta`), updated online.
    weights: Vec<f64>,
    scratch: Vec<f32>,
    theta: Vec<f32>,
    /// Activations in f64, for the weight products.
    theta64: Vec<f64>,
    /// Centres transposed (`(m l) x q`) and their squared norms: the activation loop then runs
    /// over neurons innermost, which vectorises.
    mu_t: Vec<f32>,
    mu_norm2: Vec<f32>,
    inv_sigma2: Vec<f32>,
    last_model_error: Option<f64>,
    updates: u64,
}

impl AdaptiveController {
    /// A controller starting from an offline model. The model itself is not changed.
    pub fn new(model: Rbfn, params: AdaptiveParams) -> Self {
        let scale = model.jacobian_scale() as f64;
        let weights = model.w.iter().map(|w| *w as f64 * scale).collect();
        let (d, q) = (model.input_dim(), model.q);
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
            weights,
            scratch: vec![0.0; d],
            theta: vec![0.0; q],
            theta64: vec![0.0; q],
            mu_t,
            mu_norm2,
            inv_sigma2,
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

    /// The current estimate of feature `i`'s Jacobian for the activations in `self.theta`.
    fn jacobian(&self, i: usize) -> Matrix3<f64> {
        let q = self.model.q;
        let mut j = Matrix3::zeros();
        for c in 0..3 {
            for r in 0..3 {
                let row = &self.weights[(i * 9 + c * 3 + r) * q..(i * 9 + c * 3 + r + 1) * q];
                j[(r, c)] = dot4(row, &self.theta64);
            }
        }
        j
    }

    /// Activations `theta(phi)` (eq. 4) into `self.theta`, as [`Rbfn::activations`] but with
    /// the distances expanded as `|phi|^2 + |mu|^2 - 2 phi . mu` over transposed centres.
    fn activate(&mut self, features: &[f32]) {
        self.model.normalise_shape(features, &mut self.scratch);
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

    /// Estimated Jacobian of `feature` at the shape `features` (3 m values).
    pub fn estimate(&mut self, features: &[f32], feature: Feature) -> Matrix3<f64> {
        self.activate(features);
        self.jacobian(feature.index())
    }

    /// Eq. 12, one step of length `dt`: `w_cj += dt r_dot_c L theta (dy_j + lambda e_wj)`.
    fn update(
        &mut self,
        feature: usize,
        r_dot: &Vector3<f64>,
        dy: &Vector3<f64>,
        e_w: &Vector3<f64>,
        dt: f64,
    ) {
        let q = self.model.q;
        let (l_gain, lambda) = (self.params.l_gain, self.params.lambda);
        // (command scale, dy scale, e_w scale, weight-step scale) of the law's units.
        let (r_unit, dy_unit, ew_unit, out_scale) = match self.params.update_law {
            UpdateLaw::Raw => (1.0, 1.0, 1.0, 1.0),
            UpdateLaw::EnergyNormalised => (
                1.0,
                1.0,
                1.0,
                1.0 / (1.0 + dot4(&self.theta64, &self.theta64)),
            ),
            UpdateLaw::NetworkUnits => {
                let nrm = &self.model.normalisation;
                (
                    nrm.rdot_scale as f64,
                    nrm.phi_scale as f64,
                    nrm.xdot_scale as f64,
                    self.model.jacobian_scale() as f64,
                )
            }
        };
        for c in 0..3 {
            for j in 0..3 {
                let gain = out_scale
                    * dt
                    * (r_dot[c] / r_unit)
                    * l_gain
                    * (dy[j] / dy_unit + lambda * e_w[j] / ew_unit);
                if gain == 0.0 {
                    continue;
                }
                let row = &mut self.weights
                    [(feature * 9 + c * 3 + j) * q..(feature * 9 + c * 3 + j + 1) * q];
                for (w, t) in row.iter_mut().zip(&self.theta64) {
                    *w += gain * t;
                }
            }
        }
        self.updates += 1;
    }
}

impl Controller for AdaptiveController {
    fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: &Goal,
        command: &mut [f32],
    ) -> Result<(), ControlError> {
        let i = obs.target_index(goal, self.model.m, self.model.n, command)?;
        let y = v3(&obs.features[3 * i..3 * i + 3]);
        let y_dot = v3(&obs.feature_velocities[3 * i..3 * i + 3]);
        let r_dot = v3(obs.last_command);
        let dy = y - v3(&goal.position.to_array());
        self.activate(obs.features);
        let mut j = self.jacobian(i);
        let e_w = y_dot - j * r_dot; // eq. 8
        self.last_model_error = Some(e_w.norm());
        let fastest = obs
            .feature_velocities
            .chunks_exact(3)
            .map(|v| v3(v).norm())
            .fold(0.0, f64::max);
        let plausible = fastest.is_finite() && fastest < self.params.max_feature_speed;
        if self.params.online_update && plausible && r_dot.norm() > 0.0 {
            self.update(i, &r_dot, &dy, &e_w, obs.period);
            j = self.jacobian(i);
        }
        let gains = ServoGains {
            kp: self.params.kp,
            truncation: self.params.truncation,
        };
        servo_command(&j, y, goal, gains, obs.locked, command); // eq. 11
        Ok(())
    }

    fn model_error(&self) -> Option<f64> {
        self.last_model_error
    }

    fn name(&self) -> String {
        if self.params.online_update {
            "adaptive (online update)".into()
        } else {
            "adaptive (offline model only)".into()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_activations_match_the_model() {
        let mut rng = crate::common::rng::Rng::new(4);
        let (m, q) = (4, 37);
        let nrm = crate::learn::rbfn::Normalisation {
            phi_mean: vec![0.1; 3 * m],
            phi_scale: 0.5,
            xdot_scale: 1.0,
            rdot_scale: 1.0,
        };
        let mu = (0..q * 3 * m).map(|_| rng.normal() as f32).collect();
        let sigma = (0..q).map(|_| 2.0 + rng.uniform() as f32).collect();
        let model = Rbfn::new(m, 3, 3, nrm, mu, sigma);
        let phi: Vec<f32> = (0..3 * m).map(|_| rng.normal() as f32).collect();
        let (mut scratch, mut theta) = (vec![0.0; 3 * m], vec![0.0; q]);
        model.activations(&phi, &mut scratch, &mut theta);
        let mut c = AdaptiveController::new(model, AdaptiveParams::default());
        c.activate(&phi);
        for (a, b) in c.theta.iter().zip(&theta) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }
}
