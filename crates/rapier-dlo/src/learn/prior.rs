//! Physics priors for the Jacobians of all features: the baselines every learned model has to
//! beat, and what a network can learn the residual of.
//!
//! - [`ConstantJacobian`]: one Jacobian per feature for every shape, the least-squares fit of
//!   `xdot_i = J_i rdot` over the training data.
//! - [`DiminishingRigidity`]: Berenson's model for any grippers. Feature `i` moves with gripper
//!   `g` as a rigid body would, attenuated by `exp(-k d_ig)`, where `d_ig` is the arc distance
//!   between them along the DLO. The rigidity `k` is fitted on the training data.
//! - [`JacobianPrior`]: the one a model file stores. With a prior, the network predicts
//!   `J = J_prior + W theta` (eq. 3 plus the prior). Far from the training shapes every neuron
//!   fades to zero, so the prediction becomes the prior's instead of zero.
//!
//! Reads [`Dataset`]s and flat observation arrays; writes nothing. It does not know the
//! network: [`super::rbfn`] adds the prior to its output, and [`mod@super::train`] subtracts it from
//! the training targets.

use super::dataset::Dataset;
use super::input::feature_polyline_length;
use super::layout::{FEATURE_DIM, GripperKind, Layout};
use super::linalg::pinv;
use crate::scene::PriorKind;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// One Jacobian per feature, the same for every shape: the least-squares fit of
/// `xdot_i = J_i rdot` over a data set.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstantJacobian {
    /// The features and grippers.
    pub layout: Layout,
    /// `3 m n` values in the layout of [`super::rbfn::Rbfn::jacobians`].
    pub values: Vec<f32>,
    /// How the angular columns scale with the rope-length proxy of each observation.
    pub angular_scale: AngularScale,
}

/// How a prior's angular Jacobian columns scale with the rope-length proxy `L` of an
/// observation ([`feature_polyline_length`]): the stored columns are multiplied by
/// [`AngularScale::factor`].
///
/// A gripper's turn moves a feature in proportion to its distance from the gripper, so a stiff
/// rope's angular columns grow with `L`. A long rope that sags is moved near the gripper only:
/// its columns stop growing. The saturating form `L / (1 + L / L_c)` covers both, with `L_c`
/// fitted on the training ropes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum AngularScale {
    /// Not scaled: the columns as fitted.
    #[default]
    None,
    /// Per unit rope length: times `L`.
    Length,
    /// Times `L / (1 + L / length_m)`.
    Saturating {
        /// The length `L_c` beyond which a longer rope's columns stop growing, m.
        length_m: f32,
    },
}

impl AngularScale {
    /// The factor on the angular columns for a rope-length proxy `length`.
    pub fn factor(self, length: f32) -> f32 {
        match self {
            AngularScale::None => 1.0,
            AngularScale::Length => length,
            AngularScale::Saturating { length_m } => length / (1.0 + length / length_m),
        }
    }
}

/// Saturation lengths `L_c` tried by [`ConstantJacobian::fit_saturating`], m: a log grid.
const SATURATION_GRID: (f64, f64, usize) = (0.03, 30.0, 31);

impl ConstantJacobian {
    /// Fits `J_i = (sum xdot_i rdot^T)(sum rdot rdot^T)^+` for every feature. It uses a
    /// pseudo-inverse, so a command component that never moves (e.g. a locked axis) gets a zero
    /// column. The sets must share one layout ([`Dataset::check_compatible`]); the first one's
    /// is used.
    pub fn fit(sets: &[&Dataset]) -> ConstantJacobian {
        ConstantJacobian::fit_scaled(sets, AngularScale::None)
    }

    /// As [`ConstantJacobian::fit`], with the angular columns per unit rope length: the fit of
    /// `xdot_i = J_i (v, L w)` for the rope-length proxy `L` of each sample.
    pub fn fit_per_length(sets: &[&Dataset]) -> ConstantJacobian {
        ConstantJacobian::fit_scaled(sets, AngularScale::Length)
    }

    /// As [`ConstantJacobian::fit`], with saturating angular columns
    /// ([`AngularScale::Saturating`]). The saturation length is the one of a log grid from
    /// 3 cm to 30 m whose fit leaves the smallest squared error on the sets. Without rotating
    /// grippers it is [`ConstantJacobian::fit`].
    pub fn fit_saturating(sets: &[&Dataset]) -> ConstantJacobian {
        let rotating = sets
            .first()
            .is_some_and(|s| s.meta.layout().rotating_grippers() > 0);
        if !rotating {
            return ConstantJacobian::fit(sets);
        }
        let (low, high, steps) = SATURATION_GRID;
        (0..steps)
            .map(|i| {
                let length_m = low * (high / low).powf(i as f64 / (steps - 1) as f64);
                let fit = ConstantJacobian::fit_scaled(
                    sets,
                    AngularScale::Saturating {
                        length_m: length_m as f32,
                    },
                );
                (fit.squared_error(sets), fit)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, fit)| fit)
            .expect("the grid has points")
    }

    /// The squared error of the predicted feature velocities over every sample of `sets`.
    fn squared_error(&self, sets: &[&Dataset]) -> f64 {
        let n = self.layout.n();
        let mut j = vec![0.0; self.values.len()];
        let mut sum = 0.0;
        for s in sets {
            for t in 0..s.len() {
                self.jacobians(s.shape(t), &mut j);
                let (u, xdot) = (s.command(t), s.shape_velocity(t));
                for (k, x) in xdot.iter().enumerate() {
                    let (i, r) = (k / 3, k % 3);
                    let p: f32 = (0..n).map(|c| j[i * 3 * n + c * 3 + r] * u[c]).sum();
                    sum += ((x - p) as f64).powi(2);
                }
            }
        }
        sum
    }

    fn fit_scaled(sets: &[&Dataset], angular_scale: AngularScale) -> ConstantJacobian {
        let layout = sets
            .first()
            .map_or_else(|| Layout::paper(0), |s| s.meta.layout());
        let (m, n) = (layout.m, layout.n());
        let mut rr = DMatrix::<f64>::zeros(n, n);
        let mut xr = vec![DMatrix::<f64>::zeros(FEATURE_DIM, n); m];
        for s in sets {
            for t in 0..s.len() {
                let scale = command_scales(&layout, angular_scale, s.shape(t));
                let r = DVector::from_iterator(
                    n,
                    s.command(t)
                        .iter()
                        .zip(&scale)
                        .map(|(v, f)| (*v * *f) as f64),
                );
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
        ConstantJacobian {
            layout,
            values,
            angular_scale,
        }
    }

    /// Writes the Jacobians of all features for an observation with feature positions
    /// `features` into `out`.
    pub fn jacobians(&self, features: &[f32], out: &mut [f32]) {
        out.fill(0.0);
        add_constant(
            &self.layout,
            &self.values,
            self.angular_scale,
            features,
            out,
        );
    }
}

/// Per command component: the angular scale's factor for `features` on angular components,
/// 1 on linear ones.
fn command_scales(layout: &Layout, scale: AngularScale, features: &[f32]) -> Vec<f32> {
    let factor = match scale {
        AngularScale::None => 1.0,
        _ => scale.factor(feature_polyline_length(features)),
    };
    (0..layout.n())
        .map(|c| if layout.is_angular(c) { factor } else { 1.0 })
        .collect()
}

/// Adds the constant Jacobians `values`, their angular columns scaled for `features`, to `out`.
fn add_constant(
    layout: &Layout,
    values: &[f32],
    scale: AngularScale,
    features: &[f32],
    out: &mut [f32],
) {
    let factors = command_scales(layout, scale, features);
    let n = layout.n();
    for (k, (o, v)) in out.iter_mut().zip(values).enumerate() {
        *o += v * factors[(k / 3) % n];
    }
}

/// Berenson's diminishing rigidity for any grippers (a sample's pose gives their positions).
/// Feature `i` follows gripper `g`'s rigid motion, `v_g + w_g x (x_i - p_g)`, scaled by
/// `exp(-k d_ig)`.
///
/// `d_ig` is measured along the polyline through the features. The polyline runs from the
/// feature nearest the gripper's end, plus that feature's distance to the gripper. The
/// grippers hold the ends in command order: one gripper holds the far end (the last feature's),
/// and with two grippers the first holds the near end. This matches
/// [`crate::scene::Scene::grippers`].
///
/// ```
/// use rapier_dlo::learn::prior::DiminishingRigidity;
/// use rapier_dlo::learn::Layout;
/// // Three features 0.1 m apart, the gripper at the last one.
/// let dr = DiminishingRigidity { layout: Layout::paper(3), rigidity: 10.0 };
/// let features = [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.2, 0.0, 0.0];
/// let mut j = vec![0.0; 27];
/// dr.jacobians(&features, &[0.2, 0.0, 0.0], &mut j);
/// assert!((j[18] - 1.0).abs() < 1e-6); // the held feature moves with the gripper
/// assert!((j[9] - (-1.0f32).exp()).abs() < 1e-6); // 0.1 m away: exp(-10 x 0.1)
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct DiminishingRigidity {
    /// The features and grippers.
    pub layout: Layout,
    /// The rigidity `k`, 1/m.
    pub rigidity: f32,
}

/// Rigidities tried by [`DiminishingRigidity::fit`] before it refines the best one, 1/m.
const RIGIDITY_GRID: (f64, f64, usize) = (0.05, 200.0, 48);

impl DiminishingRigidity {
    /// Writes the Jacobians of all features (`3 m n` values, layout of
    /// [`super::rbfn::Rbfn::jacobians`]) into `out`.
    pub fn jacobians(&self, features: &[f32], poses: &[f32], out: &mut [f32]) {
        out.fill(0.0);
        add_rigid_motions(
            &self.layout,
            features,
            poses,
            |_, _, d| (-(self.rigidity as f64) * d).exp(),
            out,
        );
    }

    /// The rigidity that best predicts the sets' feature velocities (least squares over every
    /// feature and sample), searched on a log grid from 0.05 to 200 1/m and refined by golden
    /// section. No sets, or sets without motion, give the grid's first value.
    pub fn fit(sets: &[&Dataset]) -> DiminishingRigidity {
        let layout = sets
            .first()
            .map_or_else(|| Layout::paper(0), |s| s.meta.layout());
        // Per sample, feature and gripper: the arc distance and the gripper's rigid motion at
        // the feature. The squared error for any k follows from these without re-encoding.
        let mut terms: Vec<(f64, [f64; 3])> = Vec::new();
        let mut measured: Vec<[f64; 3]> = Vec::new();
        let g = layout.grippers.len();
        for s in sets {
            for t in 0..s.len() {
                let start = terms.len();
                terms.resize(start + layout.m * g, (0.0, [0.0; 3]));
                let block = &mut terms[start..];
                rigid_motions(&layout, s.shape(t), s.poses(t), s.command(t), block);
                let xdot = s.shape_velocity(t);
                measured.extend(
                    xdot.chunks_exact(3)
                        .map(|v| [v[0] as f64, v[1] as f64, v[2] as f64]),
                );
            }
        }
        let error = |k: f64| -> f64 {
            let mut sum = 0.0;
            for (x, block) in measured.iter().zip(terms.chunks_exact(g.max(1))) {
                let mut p = [0.0; 3];
                for (d, a) in block {
                    let w = (-k * d).exp();
                    p.iter_mut().zip(a).for_each(|(p, a)| *p += w * a);
                }
                sum += (0..3).map(|j| (x[j] - p[j]).powi(2)).sum::<f64>();
            }
            sum
        };
        let (low, high, steps) = RIGIDITY_GRID;
        let grid: Vec<f64> = (0..steps)
            .map(|i| low * (high / low).powf(i as f64 / (steps - 1) as f64))
            .collect();
        let errors: Vec<f64> = grid.iter().map(|k| error(*k)).collect();
        let best = (0..steps)
            .min_by(|a, b| errors[*a].total_cmp(&errors[*b]))
            .unwrap_or(0);
        // Golden section on log k between the best grid point's neighbours.
        let (mut a, mut b) = (
            grid[best.saturating_sub(1)].ln(),
            grid[(best + 1).min(steps - 1)].ln(),
        );
        let ratio = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..30 {
            let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
            if error(c.exp()) < error(d.exp()) {
                b = d;
            } else {
                a = c;
            }
        }
        let refined = ((a + b) / 2.0).exp();
        let rigidity = if error(refined) <= errors[best] {
            refined
        } else {
            grid[best]
        };
        DiminishingRigidity {
            layout,
            rigidity: rigidity as f32,
        }
    }
}

/// For every feature `i` and gripper `g` (in that order, `g` fastest): the arc distance
/// `d_ig` and gripper `g`'s rigid motion at feature `i` for the command `command`.
fn rigid_motions(
    layout: &Layout,
    features: &[f32],
    poses: &[f32],
    command: &[f32],
    out: &mut [(f64, [f64; 3])],
) {
    let g = layout.grippers.len();
    let n = layout.n();
    let mut columns = vec![0.0f32; layout.m * 3 * n];
    let mut distances = vec![0.0f64; layout.m * g];
    add_rigid_motions(
        layout,
        features,
        poses,
        |i, k, d| {
            distances[i * g + k] = d;
            1.0
        },
        &mut columns,
    );
    // The columns of one gripper only touch its own command components, so each gripper's
    // motion is the product of the unweighted columns with its part of the command.
    let mut offset = 0;
    for (k, kind) in layout.grippers.iter().enumerate() {
        let dim = kind.command_dim();
        for i in 0..layout.m {
            let mut a = [0.0f64; 3];
            for c in offset..offset + dim {
                for (j, a) in a.iter_mut().enumerate() {
                    *a += columns[i * 3 * n + c * 3 + j] as f64 * command[c] as f64;
                }
            }
            out[i * g + k] = (distances[i * g + k], a);
        }
        offset += dim;
    }
}

/// The Jacobian columns of a turn about a point for a point at `r` from it: column `b` is
/// `e_b x r` (the velocity of the point for a unit angular velocity about axis `b`).
pub(crate) fn turn_columns<T: Copy + Default + std::ops::Neg<Output = T>>(
    r: [T; 3],
) -> [[T; 3]; 3] {
    let zero = T::default();
    [
        [zero, -r[2], r[1]],
        [r[2], zero, -r[0]],
        [-r[1], r[0], zero],
    ]
}

/// Adds `weight(i, g, d_ig)` times gripper `g`'s rigid-motion columns at feature `i` into the
/// Jacobians `out`, for every feature and gripper.
fn add_rigid_motions(
    layout: &Layout,
    features: &[f32],
    poses: &[f32],
    mut weight: impl FnMut(usize, usize, f64) -> f64,
    out: &mut [f32],
) {
    let (m, n) = (layout.m, layout.n());
    if m == 0 {
        return;
    }
    let point = |i: usize| -> [f64; 3] {
        let p = &features[3 * i..3 * i + 3];
        [p[0] as f64, p[1] as f64, p[2] as f64]
    };
    let dist = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    // Arc length of each feature from the first, along the polyline.
    let mut arc = vec![0.0f64; m];
    for i in 1..m {
        arc[i] = arc[i - 1] + dist(point(i - 1), point(i));
    }
    let grippers = layout.grippers.len();
    let (mut command_at, mut pose_at) = (0, 0);
    for (k, kind) in layout.grippers.iter().enumerate() {
        let p = &poses[pose_at..pose_at + 3];
        let p = [p[0] as f64, p[1] as f64, p[2] as f64];
        let holds_near_end = grippers == 2 && k == 0;
        for i in 0..m {
            let d = if holds_near_end {
                arc[i] + dist(p, point(0))
            } else {
                arc[m - 1] - arc[i] + dist(p, point(m - 1))
            };
            let w = weight(i, k, d) as f32;
            let jac = &mut out[i * 3 * n..(i + 1) * 3 * n];
            for a in 0..3 {
                jac[(command_at + a) * 3 + a] += w;
            }
            if *kind == GripperKind::SixDof {
                // w x r for r = x_i - p: column b is e_b x r.
                let x = point(i);
                let r = [x[0] - p[0], x[1] - p[1], x[2] - p[2]].map(|v| v as f32);
                for (b, column) in turn_columns(r).iter().enumerate() {
                    let c = command_at + 3 + b;
                    for (j, v) in column.iter().enumerate() {
                        jac[c * 3 + j] += w * v;
                    }
                }
            }
        }
        command_at += kind.command_dim();
        pose_at += kind.pose_dim();
    }
}

/// The prior a model's Jacobians are predicted on top of, as stored in its file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum JacobianPrior {
    /// None: the network alone (the paper's, and every model file before priors).
    #[default]
    None,
    /// A [`ConstantJacobian`]: `3 m n` values in physical units.
    Constant {
        /// The Jacobians, layout of [`super::rbfn::Rbfn::jacobians`].
        values: Vec<f32>,
        /// How the angular columns scale with the rope-length proxy.
        #[serde(default)]
        angular_scale: AngularScale,
    },
    /// [`DiminishingRigidity`] with this rigidity, 1/m.
    DiminishingRigidity {
        /// The rigidity `k`, 1/m.
        rigidity: f32,
    },
}

impl JacobianPrior {
    /// Fits the prior of `kind` on the training sets; a constant prior's angular columns scale
    /// with the rope length when `angular_by_length` (as the network's then do), saturating
    /// ([`ConstantJacobian::fit_saturating`]).
    pub fn fit(kind: PriorKind, angular_by_length: bool, sets: &[&Dataset]) -> JacobianPrior {
        match kind {
            PriorKind::None => JacobianPrior::None,
            PriorKind::Constant => {
                let fit = if angular_by_length {
                    ConstantJacobian::fit_saturating(sets)
                } else {
                    ConstantJacobian::fit(sets)
                };
                JacobianPrior::Constant {
                    values: fit.values,
                    angular_scale: fit.angular_scale,
                }
            }
            PriorKind::DiminishingRigidity => JacobianPrior::DiminishingRigidity {
                rigidity: DiminishingRigidity::fit(sets).rigidity,
            },
        }
    }

    /// Which kind of prior this is.
    pub fn kind(&self) -> PriorKind {
        match self {
            JacobianPrior::None => PriorKind::None,
            JacobianPrior::Constant { .. } => PriorKind::Constant,
            JacobianPrior::DiminishingRigidity { .. } => PriorKind::DiminishingRigidity,
        }
    }

    /// Whether there is no prior.
    pub fn is_none(&self) -> bool {
        *self == JacobianPrior::None
    }

    /// Adds the prior's Jacobians of all features to `out` (`3 m n` values, the layout of
    /// [`super::rbfn::Rbfn::jacobians`]), for the feature positions `features` and the gripper
    /// poses `poses`.
    pub fn add_to(&self, layout: &Layout, features: &[f32], poses: &[f32], out: &mut [f32]) {
        match self {
            JacobianPrior::None => {}
            JacobianPrior::Constant {
                values,
                angular_scale,
            } => add_constant(layout, values, *angular_scale, features, out),
            JacobianPrior::DiminishingRigidity { rigidity } => {
                let k = *rigidity as f64;
                add_rigid_motions(layout, features, poses, |_, _, d| (-k * d).exp(), out);
            }
        }
    }

    /// What is wrong with the prior for a model of `layout`, if anything (a model file's
    /// check).
    pub fn problem(&self, layout: &Layout) -> Option<String> {
        match self {
            JacobianPrior::None => None,
            JacobianPrior::Constant {
                values,
                angular_scale,
            } => {
                let expected = layout.m * FEATURE_DIM * layout.n();
                if values.len() != expected {
                    Some(format!(
                        "`prior` Constant has {} values, expected 3 m n = {expected}",
                        values.len()
                    ))
                } else if values.iter().any(|v| !v.is_finite()) {
                    Some("`prior` Constant has a non-finite value".into())
                } else if let AngularScale::Saturating { length_m } = angular_scale
                    && !(length_m.is_finite() && *length_m > 0.0)
                {
                    Some(format!(
                        "`prior` Constant angular_scale length_m = {length_m}: must be positive"
                    ))
                } else {
                    None
                }
            }
            JacobianPrior::DiminishingRigidity { rigidity } => {
                if !(rigidity.is_finite() && *rigidity >= 0.0) {
                    Some(format!(
                        "`prior` DiminishingRigidity rigidity = {rigidity}: must be finite and >= 0"
                    ))
                } else if layout.grippers.len() > 2 {
                    Some("`prior` DiminishingRigidity: at most two grippers hold a rope".into())
                } else {
                    None
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::dataset::DatasetMeta;

    /// A set whose features follow `truth`'s Jacobians exactly for random commands.
    fn data_of(layout: &Layout, rows: usize, truth: &DiminishingRigidity) -> Dataset {
        let mut rng = crate::common::rng::Rng::new(7);
        let (m, n) = (layout.m, layout.n());
        let mut set = Dataset::empty(DatasetMeta::external(layout, 0.1, "test"));
        let mut jac = vec![0.0; 3 * m * n];
        for _ in 0..rows {
            // A bent rope from the origin, the grippers at its ends.
            let bend = rng.range(-0.5, 0.5) as f32;
            let features: Vec<f32> = (0..m)
                .flat_map(|i| {
                    let s = 0.1 * i as f32;
                    [s, bend * s * s, 0.0]
                })
                .collect();
            let mut poses = Vec::new();
            for (k, kind) in layout.grippers.iter().enumerate() {
                let at = if layout.grippers.len() == 2 && k == 0 {
                    0
                } else {
                    m - 1
                };
                poses.extend_from_slice(&features[3 * at..3 * at + 3]);
                if *kind == GripperKind::SixDof {
                    poses.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]);
                }
            }
            let command: Vec<f32> = (0..n).map(|_| rng.range(-0.1, 0.1) as f32).collect();
            truth.jacobians(&features, &poses, &mut jac);
            let xdot: Vec<f32> = (0..m)
                .flat_map(|i| {
                    let mut v = [0.0f32; 3];
                    for (c, u) in command.iter().enumerate() {
                        for (j, v) in v.iter_mut().enumerate() {
                            *v += jac[i * 3 * n + c * 3 + j] * u;
                        }
                    }
                    v
                })
                .collect();
            set.t.push(0.0);
            set.episode.push(0);
            set.r.extend_from_slice(&poses);
            set.rdot.extend_from_slice(&command);
            set.x.extend_from_slice(&features);
            set.xdot.extend_from_slice(&xdot);
        }
        set
    }

    #[test]
    fn the_fit_recovers_the_rigidity_of_its_data() {
        for grippers in [
            vec![GripperKind::Translating],
            vec![GripperKind::SixDof, GripperKind::SixDof],
        ] {
            let layout = Layout::new(6, grippers);
            let truth = DiminishingRigidity {
                layout: layout.clone(),
                rigidity: 7.5,
            };
            let set = data_of(&layout, 200, &truth);
            let fitted = DiminishingRigidity::fit(&[&set]);
            assert!(
                (fitted.rigidity - 7.5).abs() < 1e-3,
                "{:?}: {}",
                layout.grippers,
                fitted.rigidity
            );
        }
    }

    #[test]
    fn a_rotating_gripper_moves_its_feature_as_a_rigid_body() {
        let layout = Layout::new(2, vec![GripperKind::SixDof]);
        let prior = JacobianPrior::DiminishingRigidity { rigidity: 0.0 };
        // The far feature 0.1 m along x from the gripper; a turn about z moves it along y.
        let features = [0.0, 0.0, 0.0, 0.1, 0.0, 0.0];
        let poses = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let mut j = vec![0.0; 2 * 3 * 6];
        prior.add_to(&layout, &features, &poses, &mut j);
        let column_wz_of_feature_2 = &j[18 + 5 * 3..18 + 6 * 3];
        assert_eq!(column_wz_of_feature_2, &[0.0, 0.1, 0.0]);
        assert_eq!(prior.problem(&layout), None);
        let bad = JacobianPrior::Constant {
            values: vec![0.0; 3],
            angular_scale: AngularScale::None,
        };
        assert!(bad.problem(&layout).unwrap().contains("36"));
    }

    #[test]
    fn the_saturating_fit_finds_the_length_where_angular_columns_stop_growing() {
        let layout = Layout::new(2, vec![GripperKind::SixDof]);
        let mut rng = crate::common::rng::Rng::new(3);
        let mut set = Dataset::empty(DatasetMeta::external(&layout, 0.1, "test"));
        for _ in 0..400 {
            let length = rng.range(0.2, 1.5) as f32;
            let u: Vec<f32> = (0..6).map(|_| rng.range(-0.1, 0.1) as f32).collect();
            // The far feature follows the gripper's translation, and its turn by a lever
            // that saturates at 0.4 m; the near feature is clamped.
            let lever = length / (1.0 + length / 0.4);
            set.t.push(0.0);
            set.episode.push(0);
            set.r.extend([length, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
            set.rdot.extend_from_slice(&u);
            set.x.extend([0.0, 0.0, 0.0, length, 0.0, 0.0]);
            set.xdot.extend([0.0, 0.0, 0.0]);
            set.xdot
                .extend([u[0], u[1] + lever * u[5], u[2] - lever * u[4]]);
        }
        let fit = ConstantJacobian::fit_saturating(&[&set]);
        let AngularScale::Saturating { length_m } = fit.angular_scale else {
            panic!("{:?}", fit.angular_scale);
        };
        assert!((0.4 / 1.3..0.4 * 1.3).contains(&length_m), "{length_m}");
        let plain = ConstantJacobian::fit(&[&set]);
        assert!(fit.squared_error(&[&set]) < 0.05 * plain.squared_error(&[&set]));
    }
}
