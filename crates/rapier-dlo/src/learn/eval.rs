//! Offline evaluation of Jacobian models on held-out data (the paper's offline study), for any
//! features and grippers: the network, and the priors of [`super::prior`] it has to beat.
//!
//! Reads a [`Dataset`] and anything that implements [`JacobianModel`]; writes nothing.

use super::dataset::Dataset;
use super::layout::Layout;
use super::linalg::{feature_jacobian, pinv};
pub use super::prior::{ConstantJacobian, DiminishingRigidity};
use super::rbfn::{ModelError, Rbfn};
use crate::common::Feature;
use nalgebra::DVector;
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

impl JacobianModel for ConstantJacobian {
    fn layout(&self) -> Layout {
        self.layout.clone()
    }
    fn jacobians(&self, features: &[f32], _poses: &[f32], out: &mut [f32]) {
        ConstantJacobian::jacobians(self, features, out)
    }
}

impl JacobianModel for DiminishingRigidity {
    fn layout(&self) -> Layout {
        self.layout.clone()
    }
    fn jacobians(&self, features: &[f32], poses: &[f32], out: &mut [f32]) {
        DiminishingRigidity::jacobians(self, features, poses, out)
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
