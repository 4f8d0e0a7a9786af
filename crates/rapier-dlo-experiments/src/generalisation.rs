//! Training across ropes, and how well a model carries over to ropes it never saw, near its
//! training range and far outside it.
//!
//! Collects one data set per training rope variant: lengths and bending stiffnesses around a
//! base scene's rope. It trains every candidate model on all of them together: an input
//! representation and a physics prior ([`rapier_dlo::learn::prior`]). Beside the candidates it
//! fits the two physics baselines on the same data: the constant Jacobian and the
//! diminishing-rigidity Jacobian. Each model is scored on held-out data from ropes of held-out
//! lengths and stiffnesses. All of this is repeated for several seeds, each with its own
//! collection and training seed, so every figure has a 95% interval over the models. The
//! candidate carried to the summary is chosen on validation ropes, which are not the test
//! ropes. Drives [`rapier_dlo::collect`] and [`rapier_dlo::learn`] only.

use super::intervals::Interval;
use rapier_dlo::collect::{CollectError, collect};
use rapier_dlo::common::Feature;
use rapier_dlo::learn::eval::{ConstantJacobian, DiminishingRigidity, JacobianModel, evaluate};
use rapier_dlo::learn::rbfn::ModelError;
use rapier_dlo::learn::train::{TrainError, train};
use rapier_dlo::learn::{Dataset, InputRepresentation};
use rapier_dlo::scene::{Count, PriorKind, RopeChange, RopeChangeError, Scene};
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
        source: RopeChangeError,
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

/// Where a held-out rope lies relative to the training ropes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Region {
    /// Between the training lengths and stiffnesses.
    Inside,
    /// Just beyond the training range.
    Beyond,
    /// Far outside it: several times shorter, longer, softer or stiffer.
    Far,
}

/// A rope the models never trained on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HeldOutRope {
    /// Length, m.
    pub length_m: f32,
    /// Factor on the base rope's bending and twisting stiffness.
    pub stiffness_factor: f32,
    /// Where it lies.
    pub region: Region,
}

impl HeldOutRope {
    const fn new(length_m: f32, stiffness_factor: f32, region: Region) -> Self {
        HeldOutRope {
            length_m,
            stiffness_factor,
            region,
        }
    }

    fn name(&self) -> String {
        name(self.length_m, self.stiffness_factor)
    }
}

/// A model the study trains: what the network sees and what it predicts on top of.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// The input representation.
    pub input: InputRepresentation,
    /// The prior whose residual the network learns.
    pub prior: PriorKind,
    /// The neurons' width factor (`training.width_scale`); `None` keeps the scene's.
    pub width_scale: Option<f32>,
}

impl Candidate {
    /// A short name for tables: `relative + constant prior`.
    pub fn name(&self) -> String {
        let input = match self.input {
            InputRepresentation::WorldPositions => "world positions",
            InputRepresentation::Relative => "relative",
        };
        let name = match self.prior {
            PriorKind::None => input.to_string(),
            PriorKind::Constant => format!("{input} + constant prior"),
            PriorKind::DiminishingRigidity => format!("{input} + diminishing-rigidity prior"),
        };
        match self.width_scale {
            Some(w) => format!("{name}, widths x{w}"),
            None => name,
        }
    }
}

/// The constant-Jacobian baseline's name in the report.
pub const CONSTANT: &str = "constant Jacobian";
/// The diminishing-rigidity baseline's name in the report.
pub const DIMINISHING_RIGIDITY: &str = "diminishing rigidity";
/// The constant Jacobian with angular columns per unit rope length, reported beside the
/// baselines for rotating grippers (not one of the two the verdict compares with).
pub const CONSTANT_PER_LENGTH: &str = "constant Jacobian, angular per length";
/// The constant Jacobian with saturating angular columns
/// ([`rapier_dlo::learn::prior::AngularScale::Saturating`]), also beside the baselines for
/// rotating grippers: the prior of the candidates with a constant prior there.
pub const CONSTANT_SATURATING: &str = "constant Jacobian, angular saturating";

/// Which ropes the study trains, validates and tests on, which models it compares, and how
/// much of everything.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeneralisationSpec {
    /// Rope lengths trained on, m.
    pub train_lengths: Vec<f32>,
    /// Factors on the base rope's bending and twisting stiffness trained on.
    pub train_stiffness: Vec<f32>,
    /// Ropes the candidate for the summary is chosen on.
    pub validation: Vec<HeldOutRope>,
    /// Ropes every model is scored on.
    pub test: Vec<HeldOutRope>,
    /// The models trained.
    pub candidates: Vec<Candidate>,
    /// Independent repetitions: seed `s` collects with `collect.seed + 100 s + rope` and trains
    /// with `training.seed + s`. The held-out data are the same for every seed.
    pub seeds: usize,
    /// Simulated minutes of training data per rope.
    pub minutes_per_rope: f64,
    /// Simulated minutes of held-out data per rope.
    pub test_minutes: f64,
    /// Neurons of every network.
    pub neurons: usize,
    /// Training epochs of every network.
    pub epochs: usize,
}

impl Default for GeneralisationSpec {
    /// Lengths 0.3 to 0.7 m and stiffness x0.3 to x3. The test ropes are 0.5 m and x0.55
    /// (inside), 0.85 m (beyond), and 0.15 m, 1.4 m, x0.1 and x10 (far). Validation uses
    /// 0.2 m, 1.0 m, x0.15 and x6. Five seeds.
    fn default() -> Self {
        use Region::*;
        GeneralisationSpec {
            train_lengths: vec![0.3, 0.4, 0.6, 0.7],
            train_stiffness: vec![0.3, 1.0, 3.0],
            validation: vec![
                HeldOutRope::new(0.2, 1.0, Far),
                HeldOutRope::new(1.0, 1.0, Far),
                HeldOutRope::new(0.5, 0.15, Far),
                HeldOutRope::new(0.5, 6.0, Far),
            ],
            test: vec![
                HeldOutRope::new(0.5, 1.0, Inside),
                HeldOutRope::new(0.4, 0.55, Inside),
                HeldOutRope::new(0.85, 1.0, Beyond),
                HeldOutRope::new(0.15, 1.0, Far),
                HeldOutRope::new(1.4, 1.0, Far),
                HeldOutRope::new(0.5, 0.1, Far),
                HeldOutRope::new(0.5, 10.0, Far),
            ],
            candidates: [
                (InputRepresentation::WorldPositions, PriorKind::None, None),
                (InputRepresentation::Relative, PriorKind::None, None),
                (
                    InputRepresentation::WorldPositions,
                    PriorKind::Constant,
                    None,
                ),
                (InputRepresentation::Relative, PriorKind::Constant, None),
                (
                    InputRepresentation::Relative,
                    PriorKind::DiminishingRigidity,
                    None,
                ),
                // Narrower neurons than the default x14.1: the residual fades sooner away
                // from the training shapes.
                (
                    InputRepresentation::WorldPositions,
                    PriorKind::Constant,
                    Some(3.5),
                ),
                (
                    InputRepresentation::Relative,
                    PriorKind::Constant,
                    Some(3.5),
                ),
            ]
            .map(|(input, prior, width_scale)| Candidate {
                input,
                prior,
                width_scale,
            })
            .to_vec(),
            seeds: 5,
            minutes_per_rope: 2.0,
            test_minutes: 2.0,
            neurons: 256,
            epochs: 100,
        }
    }
}

impl GeneralisationSpec {
    /// The spec with `length` as its short far test rope, and its short validation rope midway
    /// between that and the shortest training rope. Some grippers cannot hold a very short rope
    /// without breaking an invariant.
    pub fn with_short_far_rope(mut self, length: f32) -> Self {
        let shortest_training = self.train_lengths.iter().copied().fold(f32::MAX, f32::min);
        let short = |ropes: &mut Vec<HeldOutRope>, to: f32| {
            let far = ropes
                .iter_mut()
                .filter(|r| r.region == Region::Far && r.stiffness_factor == 1.0);
            if let Some(r) = far.min_by(|a, b| a.length_m.total_cmp(&b.length_m)) {
                r.length_m = to;
            }
        };
        short(&mut self.test, length);
        short(&mut self.validation, 0.5 * (length + shortest_training));
        self
    }

    /// A small version: two lengths (0.3, 0.7 m) by two stiffnesses (x0.3, x3), a minute of
    /// data each, 64 neurons, 30 epochs, two seeds; a minute instead of tens.
    pub fn quick() -> Self {
        GeneralisationSpec {
            train_lengths: vec![0.3, 0.7],
            train_stiffness: vec![0.3, 3.0],
            minutes_per_rope: 1.0,
            test_minutes: 1.0,
            neurons: 64,
            epochs: 30,
            seeds: 2,
            ..GeneralisationSpec::default()
        }
    }
}

/// Every model's relative RMS error of the predicted feature velocities (all features) on one
/// held-out rope, over the seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RopeScores {
    /// The rope.
    pub rope: HeldOutRope,
    /// Held-out samples.
    pub samples: usize,
    /// `(model, error over the seeds)`: the candidates in the spec's order, then
    /// [`CONSTANT`], [`DIMINISHING_RIGIDITY`] and, for rotating grippers,
    /// [`CONSTANT_PER_LENGTH`].
    pub models: Vec<(String, Interval)>,
}

impl RopeScores {
    /// The errors of the model named `name`.
    pub fn of(&self, name: &str) -> Option<&Interval> {
        self.models.iter().find(|(n, _)| n == name).map(|(_, i)| i)
    }
}

/// The chosen candidate against the baselines and today's models, per region.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// The region (the errors are means over its test ropes, per seed).
    pub region: Region,
    /// The chosen candidate's error.
    pub chosen: Interval,
    /// The better (lower mean) of the two baselines, and its error.
    pub better_baseline: (String, Interval),
    /// Paired per seed: `1 - chosen / better baseline` (0.2 is the 20% lower error asked for).
    pub reduction: Interval,
    /// Paired per seed: `chosen / today's` where today's is the better per seed of the world-
    /// position and relative networks without a prior (1.1 is 10% worse).
    pub against_today: Interval,
}

/// What the study measured (written as `metrics.json` by the example).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GeneralisationReport {
    /// The settings.
    pub spec: GeneralisationSpec,
    /// The base scene's grippers, e.g. `[Translating]`.
    pub grippers: String,
    /// Whether the networks scale angular columns by the rope-length proxy (on for rotating
    /// grippers).
    pub angular_by_length: bool,
    /// Ropes trained on: (length m, stiffness factor).
    pub training_ropes: Vec<(f32, f32)>,
    /// Training samples per seed, all ropes together.
    pub training_samples: usize,
    /// The diminishing-rigidity baseline's fitted rigidity per seed, 1/m.
    pub rigidity_per_m: Vec<f32>,
    /// Errors on the validation ropes.
    pub validation: Vec<RopeScores>,
    /// The candidate with the lowest mean error over the validation ropes.
    pub chosen: String,
    /// Errors on the test ropes.
    pub test: Vec<RopeScores>,
    /// The chosen candidate's standing in each region that has test ropes.
    pub verdicts: Vec<Verdict>,
}

fn rope(base: &Scene, length: f32, stiffness: f32) -> Result<Scene, GeneralisationError> {
    // A short rope of the base's radius gets fewer links, each at least 1.25 diameters long
    // (a link must be longer than its diameter).
    let mut base = base.clone();
    let diameter = 2.0 * base.dlo.radius.get();
    let fit = (length / (1.25 * diameter)).floor() as usize;
    if fit < base.dlo.links.get() {
        base.dlo.links =
            Count::new(fit.max(2)).map_err(|e| GeneralisationError::Settings(e.to_string()))?;
    }
    let base = &base;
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

/// The models of one seed, named as in the report.
type Models = Vec<(String, Box<dyn JacobianModel>)>;

/// Collects seed `s`'s training data and fits every model on it.
fn models_of_seed(
    base: &Scene,
    spec: &GeneralisationSpec,
    s: usize,
    angular_by_length: bool,
    options: &RunOptions<'_>,
) -> Result<(Models, usize, f32), GeneralisationError> {
    let mut sets = Vec::new();
    for &length in &spec.train_lengths {
        for &stiffness in &spec.train_stiffness {
            let seed = base
                .collect
                .seed
                .wrapping_add(100 * s as u64 + sets.len() as u64);
            let minutes = spec.minutes_per_rope;
            sets.push(data(base, (length, stiffness), minutes, seed, options)?);
        }
    }
    let refs: Vec<&Dataset> = sets.iter().collect();
    let mut training = base.training.clone();
    training.mix_ropes = true;
    training.angular_by_length = angular_by_length;
    training.seed = base.training.seed.wrapping_add(s as u64);
    let count = |v: usize| Count::new(v).map_err(|e| GeneralisationError::Settings(e.to_string()));
    training.neurons = count(spec.neurons)?;
    training.epochs = count(spec.epochs)?;
    let mut models: Models = Vec::new();
    for candidate in &spec.candidates {
        let mut spec = rapier_dlo::scene::TrainSpec {
            input: candidate.input,
            prior: candidate.prior,
            ..training.clone()
        };
        if let Some(w) = candidate.width_scale {
            spec.width_scale = rapier_dlo::scene::Positive::new(w)
                .map_err(|e| GeneralisationError::Settings(e.to_string()))?;
        }
        let (model, _) = train(&refs, &spec, options.progress)?;
        models.push((candidate.name(), Box::new(model)));
    }
    let rigidity = DiminishingRigidity::fit(&refs);
    let k = rigidity.rigidity;
    models.push((CONSTANT.into(), Box::new(ConstantJacobian::fit(&refs))));
    models.push((DIMINISHING_RIGIDITY.into(), Box::new(rigidity)));
    if angular_by_length {
        let per_length = ConstantJacobian::fit_per_length(&refs);
        models.push((CONSTANT_PER_LENGTH.into(), Box::new(per_length)));
        let saturating = ConstantJacobian::fit_saturating(&refs);
        models.push((CONSTANT_SATURATING.into(), Box::new(saturating)));
    }
    let samples = refs.iter().map(|s| s.len()).sum();
    Ok((models, samples, k))
}

/// Runs the study on ropes varied from `base`'s. Every figure is over all features; `target`
/// is only the target feature [`evaluate`] is asked for and must exist.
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
    if spec.seeds == 0 || spec.candidates.is_empty() || spec.validation.is_empty() {
        return Err(GeneralisationError::Settings(
            "at least one seed, one candidate and one validation rope are needed".into(),
        ));
    }
    let kinds = base.gripper_kinds();
    // Angular columns per unit rope length, as for the external dual-arm data set.
    let angular_by_length = rapier_dlo::common::gripper_kinds::rotating(&kinds) > 0;
    // Held-out data come from seeds no training rope used, the same for every seed.
    let held_out = |ropes: &[HeldOutRope], first_seed: u64| {
        ropes
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let seed = base.collect.seed.wrapping_add(first_seed + k as u64);
                let rope = (r.length_m, r.stiffness_factor);
                data(base, rope, spec.test_minutes, seed, options)
            })
            .collect::<Result<Vec<_>, _>>()
    };
    let validation_data = held_out(&spec.validation, 2_000)?;
    let test_data = held_out(&spec.test, 1_000)?;
    // errors[set][rope][model][seed]
    let mut errors = [
        vec![Vec::<Vec<f64>>::new(); spec.validation.len()],
        vec![Vec::<Vec<f64>>::new(); spec.test.len()],
    ];
    let mut names = Vec::new();
    let (mut training_samples, mut rigidity_per_m) = (0, Vec::new());
    for s in 0..spec.seeds {
        let (models, samples, k) = models_of_seed(base, spec, s, angular_by_length, options)?;
        training_samples = samples;
        rigidity_per_m.push(k);
        names = models.iter().map(|(n, _)| n.clone()).collect();
        for (per_rope, sets) in errors.iter_mut().zip([&validation_data, &test_data]) {
            for (rope, set) in per_rope.iter_mut().zip(sets.iter()) {
                rope.resize(models.len(), Vec::new());
                for (per_seed, (_, model)) in rope.iter_mut().zip(&models) {
                    per_seed.push(evaluate(model.as_ref(), set, target)?.0.ydot_rel_rms_all);
                }
            }
        }
    }
    let scores = |ropes: &[HeldOutRope], sets: &[Dataset], errors: &[Vec<Vec<f64>>]| {
        ropes
            .iter()
            .zip(sets)
            .zip(errors)
            .map(|((rope, set), per_model)| RopeScores {
                rope: *rope,
                samples: set.len(),
                models: names
                    .iter()
                    .zip(per_model)
                    .map(|(n, e)| (n.clone(), Interval::of(e)))
                    .collect(),
            })
            .collect::<Vec<_>>()
    };
    let [validation_errors, test_errors] = &errors;
    let validation = scores(&spec.validation, &validation_data, validation_errors);
    let test = scores(&spec.test, &test_data, test_errors);
    let candidates = spec.candidates.len();
    let chosen = (0..candidates)
        .min_by(|a, b| {
            let mean = |m: usize| validation.iter().map(|r| r.models[m].1.mean).sum::<f64>();
            mean(*a).total_cmp(&mean(*b))
        })
        .unwrap_or(0);
    let today: Vec<usize> = spec
        .candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.prior == PriorKind::None)
        .map(|(k, _)| k)
        .collect();
    let verdicts = [Region::Inside, Region::Beyond, Region::Far]
        .into_iter()
        .filter_map(|region| {
            let ropes: Vec<usize> = (0..spec.test.len())
                .filter(|r| spec.test[*r].region == region)
                .collect();
            if ropes.is_empty() {
                return None;
            }
            // Per seed, the model's mean error over the region's ropes.
            let per_seed = |m: usize| -> Vec<f64> {
                (0..spec.seeds)
                    .map(|s| {
                        ropes.iter().map(|r| test_errors[*r][m][s]).sum::<f64>()
                            / ropes.len() as f64
                    })
                    .collect()
            };
            let chosen_errors = per_seed(chosen);
            let baselines = [candidates, candidates + 1].map(per_seed);
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
            let b = if mean(&baselines[0]) <= mean(&baselines[1]) {
                0
            } else {
                1
            };
            let paired = |other: &[f64], f: fn(f64, f64) -> f64| {
                let v: Vec<f64> = chosen_errors
                    .iter()
                    .zip(other)
                    .map(|(c, o)| f(*c, *o))
                    .collect();
                Interval::of(&v)
            };
            let today_per_seed: Vec<Vec<f64>> = today.iter().map(|m| per_seed(*m)).collect();
            let today_errors: Vec<f64> = (0..spec.seeds)
                .map(|s| {
                    today_per_seed
                        .iter()
                        .map(|e| e[s])
                        .fold(f64::INFINITY, f64::min)
                })
                .collect();
            Some(Verdict {
                region,
                chosen: Interval::of(&chosen_errors),
                better_baseline: (names[candidates + b].clone(), Interval::of(&baselines[b])),
                reduction: paired(&baselines[b], |c, o| 1.0 - c / o),
                against_today: paired(&today_errors, |c, t| c / t),
            })
        })
        .collect();
    Ok(GeneralisationReport {
        spec: spec.clone(),
        grippers: format!("{kinds:?}"),
        angular_by_length,
        training_ropes: spec
            .train_lengths
            .iter()
            .flat_map(|l| spec.train_stiffness.iter().map(move |s| (*l, *s)))
            .collect(),
        training_samples,
        rigidity_per_m,
        validation,
        chosen: names[chosen].clone(),
        test,
        verdicts,
    })
}

impl GeneralisationReport {
    /// The report as Markdown tables: the test ropes, the validation ropes, and the verdicts.
    pub fn markdown(&self) -> String {
        let percent = |i: &Interval| {
            format!(
                "{:.1}% [{:.1}, {:.1}]",
                100.0 * i.mean,
                100.0 * i.low,
                100.0 * i.high
            )
        };
        let mut out = String::new();
        let table = |out: &mut String, ropes: &[RopeScores]| {
            let Some(first) = ropes.first() else { return };
            out.push_str("| rope | ");
            let names: Vec<&str> = first.models.iter().map(|(n, _)| n.as_str()).collect();
            out.push_str(&names.join(" | "));
            out.push_str(" |\n|---|");
            out.push_str(&"---|".repeat(names.len()));
            out.push('\n');
            for r in ropes {
                let cells: Vec<String> = r.models.iter().map(|(_, i)| percent(i)).collect();
                out.push_str(&format!(
                    "| {} ({:?}) | {} |\n",
                    r.rope.name(),
                    r.rope.region,
                    cells.join(" | ")
                ));
            }
        };
        out.push_str(&format!(
            "Grippers {}; {} training ropes, {} samples per seed, {} seeds. Relative RMS error of \
             the predicted feature velocities, all features: mean over seeds [95% interval].\n\n",
            self.grippers,
            self.training_ropes.len(),
            self.training_samples,
            self.spec.seeds
        ));
        out.push_str("Test ropes:\n\n");
        table(&mut out, &self.test);
        out.push_str("\nValidation ropes (the choice of model):\n\n");
        table(&mut out, &self.validation);
        out.push_str(&format!(
            "\nChosen on the validation ropes: {}.\n\n| region | chosen | better baseline | \
             error reduction against it | against today's best network |\n|---|---|---|---|---|\n",
            self.chosen
        ));
        for v in &self.verdicts {
            out.push_str(&format!(
                "| {:?} | {} | {} {} | {} | x{:.2} [{:.2}, {:.2}] |\n",
                v.region,
                percent(&v.chosen),
                v.better_baseline.0,
                percent(&v.better_baseline.1),
                percent(&v.reduction),
                v.against_today.mean,
                v.against_today.low,
                v.against_today.high
            ));
        }
        out
    }
}
