//! Training across ropes, and how well a model carries over to ropes it never saw.
//!
//! Collects one data set per rope variant (lengths and bending stiffnesses around a base
//! scene's rope), trains one model per input representation on all of them together, and
//! scores each, beside a constant Jacobian fitted on the same training data, on held-out data
//! from a rope of a held-out length and one of a held-out stiffness. Drives
//! [`rapier_dlo::collect`] and [`rapier_dlo::learn`] only.

use super::benchmark::{BenchmarkError, RopeChange};
use rapier_dlo::collect::{CollectError, collect};
use rapier_dlo::common::Feature;
use rapier_dlo::learn::eval::{ConstantJacobian, evaluate};
use rapier_dlo::learn::rbfn::ModelError;
use rapier_dlo::learn::train::{TrainError, train};
use rapier_dlo::learn::{Dataset, InputRepresentation};
use rapier_dlo::scene::{Count, Scene};
use rapier_dlo::sim::RunOptions;
use serde::Serialize;

/// An error of the generalisation study.
#[derive(Debug, thiserror::Error)]
pub enum GeneralisationError {
    /// A rope variant is invalid.
    #[error("rope variant {name}: {source}")]
    Variant {
        /// The variant.
        name: String,
        /// Why.
        source: BenchmarkError,
    },
    /// Collecting a rope's data failed.
    #[error("collecting on rope {name}: {source}")]
    Collect {
        /// The rope.
        name: String,
        /// Why.
        source: CollectError,
    },
    /// Training failed.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// Scoring a model failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A setting is out of range.
    #[error("{0}")]
    Settings(String),
}

/// Which ropes the study trains on and tests on, and how much of everything.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeneralisationSpec {
    /// Rope lengths trained on, m.
    pub train_lengths: Vec<f32>,
    /// Factors on the base rope's bending and twisting stiffness trained on.
    pub train_stiffness: Vec<f32>,
    /// The held-out length, m (at stiffness factor 1).
    pub held_out_length: f32,
    /// The held-out stiffness factor, and the training length it is tested at, m.
    pub held_out_stiffness: (f32, f32),
    /// A length outside the training range, m (at stiffness factor 1): extrapolation.
    pub extrapolated_length: f32,
    /// Simulated minutes of training data per rope.
    pub minutes_per_rope: f64,
    /// Simulated minutes of test data per held-out rope.
    pub test_minutes: f64,
    /// Neurons of both models.
    pub neurons: usize,
    /// Training epochs of both models.
    pub epochs: usize,
}

impl Default for GeneralisationSpec {
    /// Lengths 0.3 to 0.7 m and a 10x stiffness range; held out: 0.5 m, x0.55 at 0.4 m, and
    /// 0.85 m beyond the range.
    fn default() -> Self {
        GeneralisationSpec {
            train_lengths: vec![0.3, 0.4, 0.6, 0.7],
            train_stiffness: vec![0.3, 1.0, 3.0],
            held_out_length: 0.5,
            held_out_stiffness: (0.55, 0.4),
            extrapolated_length: 0.85,
            minutes_per_rope: 2.0,
            test_minutes: 2.0,
            neurons: 256,
            epochs: 100,
        }
    }
}

impl GeneralisationSpec {
    /// A small version: two lengths (0.3, 0.7 m) by two stiffnesses (x0.3, x3), a minute of
    /// data each, 64 neurons, 30 epochs; seconds instead of tens of seconds.
    pub fn quick() -> Self {
        GeneralisationSpec {
            train_lengths: vec![0.3, 0.7],
            train_stiffness: vec![0.3, 3.0],
            minutes_per_rope: 1.0,
            test_minutes: 1.0,
            neurons: 64,
            epochs: 30,
            ..GeneralisationSpec::default()
        }
    }
}

/// Relative RMS errors of the predicted feature velocities (all features) on one held-out rope.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HeldOutScores {
    /// The held-out rope: length m and stiffness factor.
    pub length_m: f32,
    /// Stiffness factor on the base rope's.
    pub stiffness_factor: f32,
    /// The model on world-frame positions (the paper's input).
    pub world_positions: f64,
    /// The model on relative unit vectors.
    pub relative: f64,
    /// A constant Jacobian fitted on the training data.
    pub constant_jacobian: f64,
    /// The same three errors for the target feature (`target`) alone.
    pub target: [f64; 3],
    /// Held-out samples.
    pub samples: usize,
}

/// What the study measured (written as `metrics.json` by the example).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeneralisationReport {
    /// The settings.
    pub spec: GeneralisationSpec,
    /// Ropes trained on: (length m, stiffness factor).
    pub training_ropes: Vec<(f32, f32)>,
    /// Training samples, all ropes together.
    pub training_samples: usize,
    /// The held-out length.
    pub held_out_length: HeldOutScores,
    /// The held-out stiffness.
    pub held_out_stiffness: HeldOutScores,
    /// The length outside the training range.
    pub extrapolated_length: HeldOutScores,
}

fn rope(base: &Scene, length: f32, stiffness: f32) -> Result<Scene, GeneralisationError> {
    // The same material: linear density kept, so the mass scales with the length.
    let change = RopeChange {
        stiffness,
        length: Some(length),
        mass: length / base.dlo.length.get(),
        damping: 1.0,
    };
    change
        .scene(base)
        .map_err(|source| GeneralisationError::Variant {
            name: name(length, stiffness),
            source,
        })
}

fn name(length: f32, stiffness: f32) -> String {
    format!("{length} m, stiffness x{stiffness}")
}

/// `minutes` of data on the rope of `length` and `stiffness`, collected with `seed`.
fn data(
    base: &Scene,
    (length, stiffness): (f32, f32),
    minutes: f64,
    seed: u64,
    options: &RunOptions<'_>,
) -> Result<Dataset, GeneralisationError> {
    let mut scene = rope(base, length, stiffness)?;
    scene.collect.seed = seed;
    collect(&scene, minutes, options).map_err(|source| GeneralisationError::Collect {
        name: name(length, stiffness),
        source,
    })
}

/// Runs the study on ropes varied from `base`'s; `target` is the feature the target metrics
/// are of.
///
/// # Errors
/// [`GeneralisationError`] naming the rope or step that failed.
pub fn run(
    base: &Scene,
    spec: &GeneralisationSpec,
    target: Feature,
    options: &RunOptions<'_>,
) -> Result<GeneralisationReport, GeneralisationError> {
    if spec.train_lengths.is_empty() || spec.train_stiffness.is_empty() {
        return Err(GeneralisationError::Settings(
            "at least one training length and stiffness are needed".into(),
        ));
    }
    let mut ropes = Vec::new();
    let mut sets = Vec::new();
    for &length in &spec.train_lengths {
        for &stiffness in &spec.train_stiffness {
            let seed = base.collect.seed.wrapping_add(ropes.len() as u64);
            sets.push(data(
                base,
                (length, stiffness),
                spec.minutes_per_rope,
                seed,
                options,
            )?);
            ropes.push((length, stiffness));
        }
    }
    let refs: Vec<&Dataset> = sets.iter().collect();
    let mut training = base.training.clone();
    training.mix_ropes = true;
    training.neurons =
        Count::new(spec.neurons).map_err(|e| GeneralisationError::Settings(e.to_string()))?;
    training.epochs =
        Count::new(spec.epochs).map_err(|e| GeneralisationError::Settings(e.to_string()))?;
    let models = [
        InputRepresentation::WorldPositions,
        InputRepresentation::Relative,
    ]
    .map(|input| {
        let spec = rapier_dlo::scene::TrainSpec {
            input,
            ..training.clone()
        };
        train(&refs, &spec, options.progress).map(|(model, _)| model)
    });
    let [world, relative] = models;
    let (world, relative) = (world?, relative?);
    let constant = ConstantJacobian::fit(&refs);
    // Held-out data come from seeds no training rope used.
    let test_seed = base.collect.seed.wrapping_add(1_000);
    let score = |length: f32, stiffness: f32| -> Result<HeldOutScores, GeneralisationError> {
        let test = data(
            base,
            (length, stiffness),
            spec.test_minutes,
            test_seed,
            options,
        )?;
        let (w, _) = evaluate(&world, &test, target)?;
        let (r, _) = evaluate(&relative, &test, target)?;
        let (c, _) = evaluate(&constant, &test, target)?;
        Ok(HeldOutScores {
            length_m: length,
            stiffness_factor: stiffness,
            world_positions: w.ydot_rel_rms_all,
            relative: r.ydot_rel_rms_all,
            constant_jacobian: c.ydot_rel_rms_all,
            target: [
                w.ydot_rel_rms_target,
                r.ydot_rel_rms_target,
                c.ydot_rel_rms_target,
            ],
            samples: test.len(),
        })
    };
    let held_out_length = score(spec.held_out_length, 1.0)?;
    let (factor, at) = spec.held_out_stiffness;
    let held_out_stiffness = score(at, factor)?;
    let extrapolated_length = score(spec.extrapolated_length, 1.0)?;
    Ok(GeneralisationReport {
        spec: spec.clone(),
        training_ropes: ropes,
        training_samples: refs.iter().map(|s| s.len()).sum(),
        held_out_length,
        held_out_stiffness,
        extrapolated_length,
    })
}
