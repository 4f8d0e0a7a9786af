//! Offline evaluation of Jacobian models on held-out data (the paper's offline study), and the
//! constant-Jacobian floor every learned model has to beat, for any features and grippers.
//!
//! Reads a [`Dataset`] and anything that implements [`JacobianModel`]; writes nothing.

use super::dataset::Dataset;
use super::layout::{FEATURE_DIM, Layout};
use super::linalg::{feature_jacobian, pinv};
use super::rbfn::{ModelError, Rbfn};
use crate::common::Feature;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Anything that gives the Jacobians of all features for an observation, in the layout of
/// [`Rbfn::jacobians`] (`out[i*l*n + c*l + j] = J^{x_i}_{j c}`).
pub trait JacobianModel {
    /// The features and grippers the model is for.
    fn layout(&self) -> Layout;
    /// Writes all `m` Jacobians (`3 m n` values) for the feature positions `features` and
    /// gripper poses `poses`.
    fn jacobians(&self, features: &[f32], poses: &[f32], out: &mut [f32]);
}

impl JacobianModel for Rbfn {
    fn layout(&self) -> Layout {
        Rbfn::layout(self)
    }
    fn jacobians(&self, features: &[f32], poses: &[f32], out: &mut [f32]) {
        Rbfn::jacobians(self, features, poses, out)
    }
}

/// One Jacobian per feature, the same for every shape: the least-squares fit of
/// `xdot_i = J_i rdot` over a data set.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantJacobian {
    /// The features and grippers.
    pub layout: Layout,
    /// `3 m n` values in the [`JacobianModel`] layout.
    pub values: Vec<f32>,
}

impl ConstantJacobian {
    /// Fits `J_i = (sum xdot_i rdot^T)(sum rdot rdot^T)^+` for every feature (a pseudo-inverse,
    /// so commands that never move along some component, e.g. a locked axis, give zero columns).
    /// The sets must share one layout ([`Dataset::check_compatible`]); the first one's is used.
    pub fn fit(sets: &[&Dataset]) -> ConstantJacobian {
        let layout = sets
            .first()
            .map_or_else(|| Layout::paper(0), |s| s.meta.layout());
        let (m, n) = (layout.m, layout.n());
        let mut rr = DMatrix::<f64>::zeros(n, n);
        let mut xr = vec![DMatrix::<f64>::zeros(FEATURE_DIM, n); m];
        for s in sets {
            for t in 0..s.len() {
                let r = DVector::from_iterator(n, s.command(t).iter().map(|v| *v as f64));
                rr += &r * r.transpose();
                let xdot = s.shape_velocity(t);
                for (i, acc) in xr.iter_mut().enumerate() {
                    let x =
                        DVector::from_iterator(3, xdot[3 * i..3 * i + 3].iter().map(|v| *v as f64));
                    *acc += x * r.transpose();
                }
            }
        }
        let inv = pinv(&rr, 1e-9);
        let mut values = vec![0.0; m * 3 * n];
        for (i, acc) in xr.iter().enumerate() {
            let j = acc * &inv;
            for c in 0..n {
                for r in 0..3 {
                    values[i * 3 * n + c * 3 + r] = j[(r, c)] as f32;
                }
            }
        }
        ConstantJacobian { layout, values }
    }
}

impl JacobianModel for ConstantJacobian {
    fn layout(&self) -> Layout {
        self.layout.clone()
    }
    fn jacobians(&self, _features: &[f32], _poses: &[f32], out: &mut [f32]) {
        out.copy_from_slice(&self.values);
    }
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
    /// Predicted target velocity per sample (3 values).
    pub ydot: Vec<Vec<f32>>,
    /// Gripper command per sample recovered from the measured target velocity (n values).
    pub rdot: Vec<Vec<f32>>,
}

/// Evaluates `model` on `data` with feature `target` as the target point.
///
/// With more command components than a feature has coordinates (n > 3), `J^+ y_dot` recovers
/// only the part of the command the target sees: `rdot_rel_rms_target` is then an upper bound
/// on what any model can reach, and `ydot_rel_rms_*` are the metrics to compare.
///
/// # Errors
/// [`ModelError::Dimension`] or [`ModelError::Grippers`] when the model's features or grippers
/// differ from the data's, [`ModelError::Dimension`] for a target beyond the features.
pub fn evaluate(
    model: &dyn JacobianModel,
    data: &Dataset,
    target: Feature,
) -> Result<(Metrics, Predictions), ModelError> {
    let layout = data.meta.layout();
    let model_layout = model.layout();
    let context = "the data set";
    if model_layout.m != layout.m || model_layout.n() != layout.n() {
        let (name, model, expected) = if model_layout.m != layout.m {
            ("m", model_layout.m, layout.m)
        } else {
            ("n", model_layout.n(), layout.n())
        };
        return Err(ModelError::Dimension {
            name,
            model,
            expected,
            context: context.into(),
        });
    }
    if model_layout.grippers != layout.grippers {
        return Err(ModelError::Grippers {
            model: model_layout.grippers,
            expected: layout.grippers,
            context: context.into(),
        });
    }
    let target = target.index();
    if target >= layout.m {
        return Err(ModelError::Dimension {
            name: "target feature",
            model: target + 1,
            expected: layout.m,
            context: "the data set's features".into(),
        });
    }
    let (m, n) = (layout.m, layout.n());
    let mut jac = vec![0.0; m * 3 * n];
    let (mut err_t, mut ref_t, mut err_a, mut ref_a, mut err_r, mut ref_r) =
        (0.0f64, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut pred = Predictions::default();
    for t in 0..data.len() {
        model.jacobians(data.shape(t), data.poses(t), &mut jac);
        let r = DVector::from_iterator(n, data.command(t).iter().map(|v| *v as f64));
        let xdot = data.shape_velocity(t);
        for i in 0..m {
            let measured =
                DVector::from_iterator(3, xdot[3 * i..3 * i + 3].iter().map(|v| *v as f64));
            let j = feature_jacobian(&jac, i, n);
            let predicted = &j * &r;
            let (e, norm) = (
                (&predicted - &measured).norm_squared(),
                measured.norm_squared(),
            );
            err_a += e;
            ref_a += norm;
            if i == target {
                err_t += e;
                ref_t += norm;
                let r_hat = pinv(&j, 0.01) * &measured;
                err_r += (&r_hat - &r).norm_squared();
                ref_r += r.norm_squared();
                pred.ydot
                    .push(predicted.iter().map(|v| *v as f32).collect());
                pred.rdot.push(r_hat.iter().map(|v| *v as f32).collect());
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
    Ok((metrics, pred))
}
