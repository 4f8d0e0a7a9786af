//! Offline evaluation of Jacobian models on held-out data (the paper's offline study), and the
//! constant-Jacobian floor every learned model has to beat.
//!
//! Reads a [`Dataset`] and anything that implements [`JacobianModel`]; writes nothing.

use super::dataset::Dataset;
use super::linalg::{jacobian_matrix, truncated_pinv};
use super::rbfn::Rbfn;
use crate::common::Feature;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// Anything that gives the Jacobians of all features for a shape, in the layout of
/// [`Rbfn::jacobians`] (`out[i*l*n + c*l + j] = J^{x_i}_{j c}`).
pub trait JacobianModel {
    /// Features m.
    fn features(&self) -> usize;
    /// Writes all `m` Jacobians (`m * 9` values for l = n = 3) for the shape `phi`.
    fn jacobians(&self, phi: &[f32], out: &mut [f32]);
}

impl JacobianModel for Rbfn {
    fn features(&self) -> usize {
        self.m
    }
    fn jacobians(&self, phi: &[f32], out: &mut [f32]) {
        Rbfn::jacobians(self, phi, out)
    }
}

/// One Jacobian per feature, the same for every shape: the least-squares fit of
/// `xdot_i = J_i rdot` over a data set.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantJacobian {
    /// `m * 9` values in the [`JacobianModel`] layout.
    pub values: Vec<f32>,
}

impl ConstantJacobian {
    /// Fits `J_i = (sum xdot_i rdot^T)(sum rdot rdot^T)^-1` for every feature.
    pub fn fit(sets: &[&Dataset]) -> ConstantJacobian {
        let m = sets.first().map_or(0, |s| s.meta.m);
        let mut rr = Matrix3::<f64>::zeros();
        let mut xr = vec![Matrix3::<f64>::zeros(); m];
        for s in sets {
            for t in 0..s.len() {
                let r = v3(s.command(t));
                rr += r * r.transpose();
                let xdot = s.shape_velocity(t);
                for (i, acc) in xr.iter_mut().enumerate() {
                    *acc += v3(&xdot[3 * i..3 * i + 3]) * r.transpose();
                }
            }
        }
        let inv = rr.try_inverse().unwrap_or_else(Matrix3::zeros);
        let mut values = vec![0.0; m * 9];
        for (i, acc) in xr.iter().enumerate() {
            let j = acc * inv;
            for c in 0..3 {
                for r in 0..3 {
                    values[i * 9 + c * 3 + r] = j[(r, c)] as f32;
                }
            }
        }
        ConstantJacobian { values }
    }
}

impl JacobianModel for ConstantJacobian {
    fn features(&self) -> usize {
        self.values.len() / 9
    }
    fn jacobians(&self, _phi: &[f32], out: &mut [f32]) {
        out.copy_from_slice(&self.values);
    }
}

fn v3(s: &[f32]) -> Vector3<f64> {
    Vector3::new(s[0] as f64, s[1] as f64, s[2] as f64)
}

/// Errors of a model on a data set.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Metrics {
    /// Relative RMS error of `y_dot_hat = J_hat r_dot` against the measured target velocity.
    pub ydot_rel_rms_target: f64,
    /// The same over all features.
    pub ydot_rel_rms_all: f64,
    /// Relative RMS error of `r_dot_hat = J_hat^+ y_dot` against the commanded velocity.
    pub rdot_rel_rms_target: f64,
    /// Samples evaluated.
    pub samples: usize,
}

/// Per-sample predictions for plotting.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Predictions {
    /// Predicted target velocity per sample.
    pub ydot: Vec<[f32; 3]>,
    /// Predicted gripper velocity per sample.
    pub rdot: Vec<[f32; 3]>,
}

/// Evaluates `model` on `data` with feature `target` as the target point.
pub fn evaluate(
    model: &dyn JacobianModel,
    data: &Dataset,
    target: Feature,
) -> (Metrics, Predictions) {
    let target = target.index();
    let m = data.meta.m;
    let mut jac = vec![0.0; m * 9];
    let (mut err_t, mut ref_t, mut err_a, mut ref_a, mut err_r, mut ref_r) =
        (0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut pred = Predictions::default();
    for t in 0..data.len() {
        model.jacobians(data.shape(t), &mut jac);
        let r = v3(data.command(t));
        let xdot = data.shape_velocity(t);
        for i in 0..m {
            let measured = v3(&xdot[3 * i..3 * i + 3]);
            let j = jacobian_matrix(&jac, i);
            let predicted = j * r;
            let (e, n) = (
                (predicted - measured).norm_squared(),
                measured.norm_squared(),
            );
            err_a += e;
            ref_a += n;
            if i == target {
                err_t += e;
                ref_t += n;
                let r_hat = truncated_pinv(&j, 0.01) * measured;
                err_r += (r_hat - r).norm_squared();
                ref_r += r.norm_squared();
                pred.ydot
                    .push([predicted.x as f32, predicted.y as f32, predicted.z as f32]);
                pred.rdot
                    .push([r_hat.x as f32, r_hat.y as f32, r_hat.z as f32]);
            }
        }
    }
    let rel = |e: f64, r: f64| (e / r.max(1e-30)).sqrt();
    let metrics = Metrics {
        ydot_rel_rms_target: rel(err_t, ref_t),
        ydot_rel_rms_all: rel(err_a, ref_a),
        rdot_rel_rms_target: rel(err_r, ref_r),
        samples: data.len(),
    };
    (metrics, pred)
}
