//! The radial-basis-function network that maps the DLO's shape to the Jacobians of all its
//! features (eqs. 3-7), and its model files.
//!
//! `vec(J^{x_i}(phi)) = W_i theta(phi)` with Gaussian neurons
//! `theta_k(phi) = exp(-||phi - mu_k||^2 / sigma_k^2)` (eq. 4). One network outputs all `m`
//! Jacobians at once: output row `i*l*n + c*l + j` is entry `(j, c)` of `J^{x_i}`, i.e. `vec`
//! stacks columns (eq. 3). The network works on normalised data; the normalisation is part of
//! the model, and [`Rbfn::jacobians`] takes and returns physical units. A model may add a
//! physics prior to its output ([`Rbfn::prior`], [`super::prior`]): `J = J_prior + W theta`,
//! which far from the training shapes, where every neuron fades, is the prior's Jacobian.
//!
//! This module owns inference and the file format; training lives in [`mod@super::train`].

use super::input::{InputRepresentation, feature_polyline_length};
use super::layout::{GripperKind, Layout};
use super::prior::JacobianPrior;
use crate::common::fs::{WriteError, write_atomically};
use crate::common::gripper_kinds;
use crate::scene::Provenance;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The largest `m`, `n` or `q` a model file may declare (`l` is at most 3).
pub const MAX_DIM: usize = 4_096;

/// Version of the model file format.
pub const MODEL_FORMAT_VERSION: u32 = 1;

/// An error of a model file or of using a model.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The model file.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file is not a valid model.
    #[error("{file}: {message}")]
    Format {
        /// The model file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The model was trained on another rope or feature layout than it is used with.
    #[error(
        "the model was trained on data that differs in {difference} from {context}; \
         pass the override (e.g. `--allow-mismatch`) to use it anyway"
    )]
    Provenance {
        /// What differs.
        difference: String,
        /// What it is used with.
        context: String,
    },
    /// The model was trained for different dimensions than it is used with.
    #[error("model dimension {name} is {model}, but {context} has {expected}")]
    Dimension {
        /// Which dimension (`m`, `l`, `n`, ...).
        name: &'static str,
        /// The model's value.
        model: usize,
        /// The value it is used with.
        expected: usize,
        /// What it is used with.
        context: String,
    },
    /// The model was trained for other grippers (same `n`, other kinds) than it is used with.
    #[error("the model was trained for grippers {model:?}, but {context} has {expected:?}")]
    Grippers {
        /// The model's grippers.
        model: Vec<GripperKind>,
        /// Those it is used with.
        expected: Vec<GripperKind>,
        /// What it is used with.
        context: String,
    },
    /// An encoded input does not have the length of the model's representation.
    #[error(
        "an input of {got} values was given to a model on {representation:?} inputs, which take {expected}"
    )]
    Input {
        /// The model's representation.
        representation: InputRepresentation,
        /// Values the representation has.
        expected: usize,
        /// Values given.
        got: usize,
    },
}

/// `exp(x)` for `x <= 0` (the only range a Gaussian neuron needs), written so that loops over
/// slices vectorise: Cody-Waite range reduction `x = k ln2 + r` and a degree-6 polynomial,
/// within 2 ulp of `f32::exp` on `[-87, 0]`, and 0 below. Training and inference both use it,
/// so a saved model predicts exactly what it was trained to.
#[inline(always)]
pub fn neuron_exp(x: f32) -> f32 {
    // Adding and removing 1.5 * 2^23 rounds to the nearest integer without a call to `roundf`
    // (baseline x86-64 has no vector rounding instruction).
    const ROUND: f32 = 12_582_912.0;
    let x = x.clamp(-87.0, 0.0);
    let t = x * std::f32::consts::LOG2_E + ROUND;
    let k = t - ROUND;
    // The integer k also sits in t's low mantissa bits: 2^k without a float-to-int cast.
    let two_k = f32::from_bits(t.to_bits().wrapping_sub(ROUND.to_bits()).wrapping_add(127) << 23);
    let r = x - k * 0.693_359_4 - k * -2.121_944_4e-4;
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (0.166_666_67
                    + r * (0.041_666_668 + r * (0.008_333_334 + r * 0.001_388_889)))));
    p * two_k
}

/// Scales that map physical data to the network's normalised inputs and outputs, one per
/// group of components: shape and orientation inputs, linear and angular commands.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Normalisation {
    /// Mean input, one value per input component.
    pub phi_mean: Vec<f32>,
    /// One scale for all shape components (keeps distances isotropic): m for world positions,
    /// none for unit vectors.
    pub phi_scale: f32,
    /// One scale for all gripper-orientation components (1 without rotating grippers).
    #[serde(default = "one")]
    pub phi_scale_orientation: f32,
    /// RMS feature speed component, m/s.
    pub xdot_scale: f32,
    /// RMS linear command component, m/s.
    pub rdot_scale: f32,
    /// RMS angular command component, rad/s (times the rope-length proxy when the model
    /// scales angular columns by it; 1 without rotating grippers).
    #[serde(default = "one")]
    pub rdot_scale_angular: f32,
}

fn one() -> f32 {
    1.0
}

fn paper_grippers() -> Vec<GripperKind> {
    vec![GripperKind::Translating]
}

#[cfg(test)]
mod tests {
    use super::neuron_exp;

    #[test]
    fn neuron_exp_matches_std_exp() {
        let mut worst: f32 = 0.0;
        for i in 0..=86_900 {
            let x = -(i as f32) * 1e-3;
            let (a, b) = (neuron_exp(x), x.exp());
            worst = worst.max((a - b).abs() / b);
        }
        assert!(worst < 3e-7, "relative error {worst}");
        assert_eq!(neuron_exp(-200.0), neuron_exp(-87.0));
        assert_eq!(neuron_exp(0.0), 1.0);
    }
}

/// The RBFN and everything needed to use it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Rbfn {
    /// [`MODEL_FORMAT_VERSION`].
    pub format_version: u32,
    /// Number of features m.
    pub m: usize,
    /// Feature dimension l.
    pub l: usize,
    /// Command dimension n.
    pub n: usize,
    /// Hidden neurons q.
    pub q: usize,
    /// The grippers of the command, in order (their command dimensions sum to `n`).
    #[serde(default = "paper_grippers")]
    pub grippers: Vec<GripperKind>,
    /// What the network's input is made of.
    #[serde(default)]
    pub input: InputRepresentation,
    /// Whether the network predicts angular Jacobian columns divided by the rope-length proxy
    /// ([`feature_polyline_length`]), so they carry over to ropes of other lengths.
    #[serde(default)]
    pub angular_by_length: bool,
    /// Input and output scales.
    pub normalisation: Normalisation,
    /// Centres, `q x d` row-major (`d` the input dimension), in normalised input units.
    pub mu: Vec<f32>,
    /// Widths, `q`.
    pub sigma: Vec<f32>,
    /// Output weights, `(m l n) x q` row-major, in normalised units.
    pub w: Vec<f32>,
    /// The prior the network's output is added to (none in files written before priors, and
    /// then not written, so such files stay byte for byte the same).
    #[serde(default, skip_serializing_if = "JacobianPrior::is_none")]
    pub prior: JacobianPrior,
    /// The ropes and feature layouts of the training data (several when trained with
    /// `mix_ropes`; empty when unknown, e.g. a model saved before provenance was recorded).
    #[serde(default)]
    pub provenance: Vec<Provenance>,
}

impl Rbfn {
    /// A network on world-position inputs with the given centres and widths and zero weights.
    pub fn new(
        layout: &Layout,
        normalisation: Normalisation,
        mu: Vec<f32>,
        sigma: Vec<f32>,
    ) -> Self {
        Rbfn::with_input(
            layout,
            InputRepresentation::WorldPositions,
            false,
            normalisation,
            mu,
            sigma,
        )
    }

    /// A network on `input`, with the given centres and widths and zero weights.
    pub fn with_input(
        layout: &Layout,
        input: InputRepresentation,
        angular_by_length: bool,
        normalisation: Normalisation,
        mu: Vec<f32>,
        sigma: Vec<f32>,
    ) -> Self {
        let q = sigma.len();
        let (m, l, n) = (layout.m, super::layout::FEATURE_DIM, layout.n());
        assert_eq!(mu.len(), q * input.dim(layout), "centres must be q x d");
        Rbfn {
            format_version: MODEL_FORMAT_VERSION,
            m,
            l,
            n,
            q,
            grippers: layout.grippers.clone(),
            input,
            angular_by_length,
            normalisation,
            mu,
            sigma,
            w: vec![0.0; m * l * n * q],
            prior: JacobianPrior::None,
            provenance: Vec::new(),
        }
    }

    /// The features and grippers the model is for.
    pub fn layout(&self) -> Layout {
        Layout::new(self.m, self.grippers.clone())
    }

    /// Input dimension `d`: `m l` shape values and 6 per rotating gripper.
    pub fn input_dim(&self) -> usize {
        self.m * self.l + 6 * gripper_kinds::rotating(&self.grippers)
    }

    /// The network input `phi` of an observation (physical units, before normalisation):
    /// `features` holds the `3 m` feature positions, `poses` the grippers' pose components.
    pub fn encode(&self, features: &[f32], poses: &[f32], out: &mut [f32]) {
        self.input.encode(&self.layout(), features, poses, out);
    }

    /// Output dimension `m l n`.
    pub fn output_dim(&self) -> usize {
        self.m * self.l * self.n
    }

    /// Factor from the network's normalised Jacobian to physical units (linear columns).
    pub fn jacobian_scale(&self) -> f32 {
        self.normalisation.xdot_scale / self.normalisation.rdot_scale
    }

    /// Factor from the network's normalised Jacobian column `c` to physical units, for a
    /// shape whose rope-length proxy is `length` (only read by angular columns of a model
    /// with [`Rbfn::angular_by_length`]).
    pub fn column_scale(&self, c: usize, length: f32) -> f32 {
        if !gripper_kinds::is_angular(&self.grippers, c) {
            return self.jacobian_scale();
        }
        let scale = self.normalisation.xdot_scale / self.normalisation.rdot_scale_angular;
        if self.angular_by_length {
            scale * length
        } else {
            scale
        }
    }

    /// Normalises an input `phi` (see [`Rbfn::encode`]) into `out`, each group by its scale.
    pub fn normalise_input(&self, phi: &[f32], out: &mut [f32]) {
        let nrm = &self.normalisation;
        let shape = self.m * self.l;
        for (a, ((o, &p), &mean)) in out.iter_mut().zip(phi).zip(&nrm.phi_mean).enumerate() {
            let scale = if a < shape {
                nrm.phi_scale
            } else {
                nrm.phi_scale_orientation
            };
            *o = (p - mean) / scale;
        }
    }

    /// Checks that an encoded input has the length of the model's representation.
    ///
    /// # Errors
    /// [`ModelError::Input`].
    pub fn check_input(&self, phi: &[f32]) -> Result<(), ModelError> {
        if phi.len() != self.input_dim() {
            return Err(ModelError::Input {
                representation: self.input,
                expected: self.input_dim(),
                got: phi.len(),
            });
        }
        Ok(())
    }

    /// Activations `theta(phi)` (eq. 4) of an input `phi` (see [`Rbfn::encode`]), written into
    /// `theta` (length q). `scratch` must hold `d` values. Allocates nothing.
    pub fn activations(&self, phi: &[f32], scratch: &mut [f32], theta: &mut [f32]) {
        self.normalise_input(phi, scratch);
        let d = self.input_dim();
        for (k, t) in theta.iter_mut().enumerate() {
            let mu = &self.mu[k * d..(k + 1) * d];
            let dist2: f32 = scratch.iter().zip(mu).map(|(a, b)| (a - b) * (a - b)).sum();
            *t = neuron_exp(-dist2 / (self.sigma[k] * self.sigma[k]));
        }
    }

    /// All `m` Jacobians in physical units from activations: `out[i*l*n + c*l + j]` is
    /// `J^{x_i}_{j c}` (eq. 3 layout), the network's output plus its [`Rbfn::prior`].
    /// `features` (the `3 m` positions) and `poses` (the grippers' pose components) are read
    /// by the prior and, for a model with [`Rbfn::angular_by_length`], the rope-length proxy.
    pub fn jacobians_from_activations(
        &self,
        theta: &[f32],
        features: &[f32],
        poses: &[f32],
        out: &mut [f32],
    ) {
        let length = if self.angular_by_length {
            feature_polyline_length(features)
        } else {
            0.0
        };
        let scales: Vec<f32> = (0..self.n).map(|c| self.column_scale(c, length)).collect();
        for (k, (o, row)) in out.iter_mut().zip(self.w.chunks_exact(self.q)).enumerate() {
            let scale = scales[(k / self.l) % self.n];
            *o = scale * row.iter().zip(theta).map(|(w, t)| w * t).sum::<f32>();
        }
        self.prior.add_to(&self.layout(), features, poses, out);
    }

    /// All `m` Jacobians of an observation: `features` the `3 m` positions, `poses` the
    /// grippers' pose components (see [`Rbfn::jacobians_from_activations`]).
    pub fn jacobians(&self, features: &[f32], poses: &[f32], out: &mut [f32]) {
        let mut phi = vec![0.0; self.input_dim()];
        let mut scratch = vec![0.0; self.input_dim()];
        let mut theta = vec![0.0; self.q];
        self.encode(features, poses, &mut phi);
        self.activations(&phi, &mut scratch, &mut theta);
        self.jacobians_from_activations(&theta, features, poses, out);
    }

    /// Checks the model's features and grippers against what it is used with.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] for another `m` or `n`, [`ModelError::Grippers`] for other
    /// grippers with the same `n`.
    pub fn check_layout(&self, layout: &Layout, context: &str) -> Result<(), ModelError> {
        self.check_dimensions(layout.m, self.l, layout.n(), context)?;
        if self.grippers != layout.grippers {
            return Err(ModelError::Grippers {
                model: self.grippers.clone(),
                expected: layout.grippers.clone(),
                context: context.to_string(),
            });
        }
        Ok(())
    }

    /// Checks the model's dimensions against what it is used with.
    ///
    /// # Errors
    /// [`ModelError::Dimension`] naming the first dimension that differs.
    pub fn check_dimensions(
        &self,
        m: usize,
        l: usize,
        n: usize,
        context: &str,
    ) -> Result<(), ModelError> {
        for (name, model, expected) in [("m", self.m, m), ("l", self.l, l), ("n", self.n, n)] {
            if model != expected {
                return Err(ModelError::Dimension {
                    name,
                    model,
                    expected,
                    context: context.to_string(),
                });
            }
        }
        Ok(())
    }

    /// Checks that the model was trained on the rope and features of `expected` (one of its
    /// sources, for a model trained on several). A model of unknown provenance passes with a
    /// warning in the log: it cannot be checked.
    ///
    /// # Errors
    /// [`ModelError::Provenance`] saying what differs from `context`.
    pub fn check_provenance(&self, expected: &Provenance, context: &str) -> Result<(), ModelError> {
        if self.provenance.is_empty() {
            log::warn!("the model has no provenance record: cannot check it fits {context}");
            return Ok(());
        }
        if self.provenance.contains(expected) {
            return Ok(());
        }
        let difference = self
            .provenance
            .iter()
            .filter_map(|p| p.difference(expected))
            .min_by_key(String::len)
            .unwrap_or_default();
        Err(ModelError::Provenance {
            difference,
            context: context.to_string(),
        })
    }

    /// Writes the model atomically (temporary file, then rename).
    ///
    /// # Errors
    /// [`ModelError::Io`] naming the file.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        let text = ron::ser::to_string(self).expect("model serialises");
        write_atomically(path, text.as_bytes())
            .map_err(|WriteError { file, source }| ModelError::Io { file, source })
    }

    /// Writes the model as JSON, atomically, for tools without a RON parser (the same fields;
    /// the README shows the prediction in a few lines of numpy). Only RON files are read back.
    ///
    /// # Errors
    /// [`ModelError::Io`] naming the file.
    pub fn save_json(&self, path: &Path) -> Result<(), ModelError> {
        let text = serde_json::to_string(self).expect("model serialises");
        write_atomically(path, text.as_bytes())
            .map_err(|WriteError { file, source }| ModelError::Io { file, source })
    }

    /// Reads a model and checks that it is complete and consistent.
    ///
    /// # Errors
    /// [`ModelError::Io`], or [`ModelError::Format`] naming the array or value that is wrong.
    pub fn load(path: &Path) -> Result<Rbfn, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        let format = |message: String| ModelError::Format {
            file: path.to_path_buf(),
            message,
        };
        let model: Rbfn = ron::from_str(&text).map_err(|e| format(e.to_string()))?;
        if model.format_version != MODEL_FORMAT_VERSION {
            return Err(format(format!(
                "format version {} is not supported (expected {MODEL_FORMAT_VERSION})",
                model.format_version
            )));
        }
        for (name, value, max) in [
            ("m", model.m, MAX_DIM),
            ("l", model.l, 3),
            ("n", model.n, MAX_DIM),
            ("q", model.q, MAX_DIM),
        ] {
            if value == 0 || value > max {
                return Err(format(format!("`{name}` = {value}: must be 1 to {max}")));
            }
        }
        if model.l != super::layout::FEATURE_DIM {
            return Err(format(format!(
                "`l` = {}: features are points in space (l = 3)",
                model.l
            )));
        }
        let layout = model.layout();
        if layout.n() != model.n {
            return Err(format(format!(
                "`grippers` {:?} command {} components, but `n` = {}",
                model.grippers,
                layout.n(),
                model.n
            )));
        }
        if model.m < model.input.min_features() {
            return Err(format(format!(
                "`input` {:?} needs at least {} features, the model has m = {}",
                model.input,
                model.input.min_features(),
                model.m
            )));
        }
        // Bounded above, so these products cannot overflow.
        let d = model.input_dim();
        for (name, len, expected) in [
            ("mu", model.mu.len(), model.q * d),
            ("sigma", model.sigma.len(), model.q),
            ("w", model.w.len(), model.output_dim() * model.q),
            (
                "normalisation.phi_mean",
                model.normalisation.phi_mean.len(),
                d,
            ),
        ] {
            if len != expected {
                return Err(format(format!(
                    "`{name}` has {len} values, expected {expected} for m = {}, l = {}, n = {}, q = {}",
                    model.m, model.l, model.n, model.q
                )));
            }
        }
        if let Some(message) = model.prior.problem(&layout) {
            return Err(format(message));
        }
        let nrm = &model.normalisation;
        let finite = model
            .mu
            .iter()
            .chain(&model.sigma)
            .chain(&model.w)
            .chain(&nrm.phi_mean)
            .chain([
                &nrm.phi_scale,
                &nrm.phi_scale_orientation,
                &nrm.xdot_scale,
                &nrm.rdot_scale,
                &nrm.rdot_scale_angular,
            ])
            .all(|v| v.is_finite());
        if !finite {
            return Err(format("non-finite parameter".into()));
        }
        if [
            nrm.phi_scale,
            nrm.phi_scale_orientation,
            nrm.xdot_scale,
            nrm.rdot_scale,
            nrm.rdot_scale_angular,
        ]
        .iter()
        .any(|s| *s <= 0.0)
        {
            return Err(format("normalisation scales must be positive".into()));
        }
        // Jacobians are weights times theta (at most 1 each, q of them) times this scale: both
        // must stay finite, or a loaded model predicts infinities.
        let scale = model
            .jacobian_scale()
            .max(nrm.xdot_scale / nrm.rdot_scale_angular);
        let largest = model.w.iter().fold(0.0f32, |a, w| a.max(w.abs()));
        if !(scale.is_normal() && (largest * scale * model.q as f32).is_finite()) {
            return Err(format(format!(
                "normalisation.xdot_scale / rdot_scale = {scale}: with weights up to {largest} \
                 the Jacobians would not be finite"
            )));
        }
        if let Some((k, s)) =
            model.sigma.iter().enumerate().find(|(_, s)| {
                !(**s > 0.0 && (*s * *s).is_normal() && (1.0 / (*s * *s)).is_finite())
            })
        {
            return Err(format(format!(
                "`sigma[{k}]` = {s}: a neuron width must be positive, with a finite, non-zero square"
            )));
        }
        Ok(model)
    }
}
