//! The ropes and conditions the benchmark deploys a model on, and the controllers it compares.

use super::BenchmarkError;
use crate::common::Feature;
use crate::scene::{InputRepresentation, PriorKind, RopeChange, Scene};

/// What a camera gives a real robot instead of exact feature positions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Standard deviation of the Gaussian noise on every coordinate, m.
    pub noise_m: f32,
    /// Control periods between a measurement and the controller seeing it.
    pub latency_steps: usize,
}

/// One condition of the benchmark: a rope (changed or not), the offline model deployed on it,
/// and what happens during the run.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Name in outputs and on the command line.
    pub name: &'static str,
    /// The rope.
    pub rope: RopeChange,
    /// Minutes of data the offline model was trained on (always on the nominal rope).
    pub model_minutes: f64,
    /// Nail the rope's midpoint this many seconds into each run (the model changes mid-task,
    /// as in task 3).
    pub nail_midpoint_at_s: Option<f64>,
    /// Camera noise and latency, if the controller sees the features through one.
    pub camera: Option<Camera>,
    /// The target feature (the paper's task 1: the 5th; beyond the nail when there is one).
    pub feature: Feature,
}

const FIFTH: Feature = Feature::from_index(4);

impl Variant {
    const fn rope(name: &'static str, rope: RopeChange) -> Variant {
        Variant {
            name,
            rope,
            model_minutes: 5.0,
            nail_midpoint_at_s: None,
            camera: None,
            feature: FIFTH,
        }
    }

    /// Every variant of the full benchmark, the nominal rope first.
    pub fn all() -> Vec<Variant> {
        let n = RopeChange::NONE;
        vec![
            Variant::rope("nominal", n),
            Variant::rope(
                "stiffness x0.25",
                RopeChange {
                    stiffness: 0.25,
                    ..n
                },
            ),
            Variant::rope(
                "stiffness x4",
                RopeChange {
                    stiffness: 4.0,
                    ..n
                },
            ),
            Variant::rope(
                "length 0.4 m",
                RopeChange {
                    length: Some(0.4),
                    ..n
                },
            ),
            Variant::rope(
                "length 0.6 m",
                RopeChange {
                    length: Some(0.6),
                    ..n
                },
            ),
            Variant::rope("mass x2", RopeChange { mass: 2.0, ..n }),
            Variant::rope("damping x5", RopeChange { damping: 5.0, ..n }),
            Variant {
                nail_midpoint_at_s: Some(1.0),
                feature: Feature::from_index(7),
                ..Variant::rope("midpoint nailed", n)
            },
            Variant {
                model_minutes: 0.5,
                ..Variant::rope("model 0.5 min", n)
            },
            Variant {
                model_minutes: 1.0,
                ..Variant::rope("model 1 min", n)
            },
            Variant {
                camera: Some(Camera {
                    noise_m: 0.001,
                    latency_steps: 1,
                }),
                ..Variant::rope("camera 1 mm + 1 step late", n)
            },
        ]
    }

    /// Ropes of half and twice the nominal length, selected by name only (not in
    /// [`Variant::all`], so the default runs stay as they were): far from the one rope the
    /// benchmark's models learn on.
    pub fn far_lengths() -> Vec<Variant> {
        [("length 0.25 m", 0.25), ("length 1 m", 1.0)]
            .map(|(name, length)| {
                Variant::rope(
                    name,
                    RopeChange {
                        length: Some(length),
                        ..RopeChange::NONE
                    },
                )
            })
            .to_vec()
    }

    /// Whether only the offline model differs from the nominal rope's conditions.
    pub fn differs_only_in_model(&self) -> bool {
        self.rope.is_none()
            && self.nail_midpoint_at_s.is_none()
            && self.camera.is_none()
            && self.feature == FIFTH
            && self.model_minutes != 5.0
    }

    /// The variant named `name`.
    ///
    /// # Errors
    /// [`BenchmarkError::UnknownVariant`] listing the known names.
    pub fn named(name: &str) -> Result<Variant, BenchmarkError> {
        let known = || Variant::all().into_iter().chain(Variant::far_lengths());
        known()
            .find(|v| v.name == name)
            .ok_or_else(|| BenchmarkError::UnknownVariant {
                name: name.into(),
                known: known().map(|v| v.name.to_string()).collect(),
            })
    }

    /// The base scene with this variant's rope. The result is validated.
    ///
    /// # Errors
    /// [`BenchmarkError::Rope`] if the changed rope is invalid.
    pub fn scene(&self, base: &Scene) -> Result<Scene, BenchmarkError> {
        Ok(self.rope.scene(base)?)
    }
}

/// The controllers the benchmark compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControllerKind {
    /// The paper's adaptive RBFN, eq. 12 in SI units normalised by `1 + theta^T theta`.
    Adaptive,
    /// The paper's adaptive RBFN, eq. 12 in the network's normalised units.
    AdaptiveNetworkUnits,
    /// The paper's adaptive RBFN, eq. 12 literally in SI units.
    AdaptiveRaw,
    /// The offline RBFN alone (no online update).
    OfflineRbfn,
    /// The paper's adaptive RBFN (as [`ControllerKind::Adaptive`]) on a model whose input is
    /// the relative unit vectors between features instead of their world positions.
    AdaptiveRelative,
    /// The paper's adaptive RBFN (as [`ControllerKind::Adaptive`]) on a relative-input model
    /// that learns the residual of a constant Jacobian ([`PriorKind::Constant`]): the model
    /// the generalisation study chose for ropes far from the training one.
    AdaptiveRelativePrior,
    /// The same model as [`ControllerKind::AdaptiveRelativePrior`], offline (no update).
    OfflineRelativePrior,
    /// The paper's adaptive RBFN on a world-position model on a constant prior.
    AdaptiveWorldPrior,
    /// The same model as [`ControllerKind::AdaptiveWorldPrior`], offline (no update).
    OfflineWorldPrior,
    /// Broyden rank-one updates of the local Jacobian.
    Broyden,
    /// Sliding-window weighted least squares.
    LeastSquares,
    /// Berenson's diminishing rigidity.
    DiminishingRigidity,
    /// The true local Jacobian by finite differences of the simulation.
    Oracle,
}

impl ControllerKind {
    /// Every controller, in output order.
    pub const ALL: [ControllerKind; 13] = [
        ControllerKind::Adaptive,
        ControllerKind::AdaptiveNetworkUnits,
        ControllerKind::AdaptiveRaw,
        ControllerKind::OfflineRbfn,
        ControllerKind::AdaptiveRelative,
        ControllerKind::AdaptiveRelativePrior,
        ControllerKind::OfflineRelativePrior,
        ControllerKind::AdaptiveWorldPrior,
        ControllerKind::OfflineWorldPrior,
        ControllerKind::Broyden,
        ControllerKind::LeastSquares,
        ControllerKind::DiminishingRigidity,
        ControllerKind::Oracle,
    ];

    /// The name in outputs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Adaptive => "adaptive",
            ControllerKind::AdaptiveNetworkUnits => "adaptive-network-units",
            ControllerKind::AdaptiveRaw => "adaptive-raw-si",
            ControllerKind::OfflineRbfn => "offline-rbfn",
            ControllerKind::AdaptiveRelative => "adaptive-relative-input",
            ControllerKind::AdaptiveRelativePrior => "adaptive-relative-prior",
            ControllerKind::OfflineRelativePrior => "offline-relative-prior",
            ControllerKind::AdaptiveWorldPrior => "adaptive-world-prior",
            ControllerKind::OfflineWorldPrior => "offline-world-prior",
            ControllerKind::Broyden => "broyden",
            ControllerKind::LeastSquares => "least-squares",
            ControllerKind::DiminishingRigidity => "diminishing-rigidity",
            ControllerKind::Oracle => "oracle",
        }
    }

    /// The controller named `name`.
    ///
    /// # Errors
    /// [`BenchmarkError::UnknownController`] listing the known names.
    pub fn named(name: &str) -> Result<ControllerKind, BenchmarkError> {
        ControllerKind::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| BenchmarkError::UnknownController {
                name: name.into(),
                known: ControllerKind::ALL
                    .iter()
                    .map(|c| c.name().to_string())
                    .collect(),
            })
    }

    /// Whether it uses the offline model (and so depends on a variant's `model_minutes`).
    pub fn uses_model(self) -> bool {
        matches!(
            self,
            ControllerKind::Adaptive
                | ControllerKind::AdaptiveNetworkUnits
                | ControllerKind::AdaptiveRaw
                | ControllerKind::OfflineRbfn
                | ControllerKind::AdaptiveRelative
                | ControllerKind::AdaptiveRelativePrior
                | ControllerKind::OfflineRelativePrior
                | ControllerKind::AdaptiveWorldPrior
                | ControllerKind::OfflineWorldPrior
        )
    }

    /// Whether it is run by default ([`super::BenchmarkSpec::full`]): all but the four on a
    /// prior model, which are selected by name so that the default runs stay as they were.
    pub fn by_default(self) -> bool {
        self.model().1 == PriorKind::None
    }

    /// Every adaptive controller with the controller of the same model offline: the pairs
    /// the summary compares run for run.
    pub fn offline_pairs() -> [(ControllerKind, ControllerKind); 3] {
        [
            (ControllerKind::Adaptive, ControllerKind::OfflineRbfn),
            (
                ControllerKind::AdaptiveRelativePrior,
                ControllerKind::OfflineRelativePrior,
            ),
            (
                ControllerKind::AdaptiveWorldPrior,
                ControllerKind::OfflineWorldPrior,
            ),
        ]
    }

    /// The input representation and prior of the model it uses.
    pub fn model(self) -> (InputRepresentation, PriorKind) {
        match self {
            ControllerKind::AdaptiveRelative => (InputRepresentation::Relative, PriorKind::None),
            ControllerKind::AdaptiveRelativePrior | ControllerKind::OfflineRelativePrior => {
                (InputRepresentation::Relative, PriorKind::Constant)
            }
            ControllerKind::AdaptiveWorldPrior | ControllerKind::OfflineWorldPrior => {
                (InputRepresentation::WorldPositions, PriorKind::Constant)
            }
            _ => (InputRepresentation::WorldPositions, PriorKind::None),
        }
    }
}
