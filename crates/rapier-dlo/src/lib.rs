//! # rapier-dlo
//!
//! Learn and control deformable linear objects (ropes, cables, sutures) in the Rapier physics
//! engine, after Yu et al., "Adaptive Control for Robotic Manipulation of Deformable Linear
//! Objects with Offline and Online Learning of Unknown Models".
//!
//! This crate is what an app embeds: the scene format, the rope in the app's own Rapier sets,
//! data collection, the RBFN and its training, the controllers and a plugin that steps them
//! with the app's world. The paper's experiments as code (task runs, the model cache, the
//! benchmark) are the `experiments` layer behind the cargo feature `experiments`, off by
//! default; the studies, reports, plots and the `dlo` command line are a separate crate of the
//! same workspace (`rapier-dlo-experiments`), so an app compiles none of that.
//!
//! ## Layers
//!
//! Data flows one way: scene → simulation → features → controller → gripper command.
//!
//! | layer | owns | may import |
//! |---|---|---|
//! | [`common`] | feature numbering, seeded RNG, progress reports, atomic writes, the [`Observation`](common::Observation) a controller sees | nothing |
//! | [`scene`] | the RON scene format, defaults, validation | `common` |
//! | [`sim`] | the Rapier rod, obstacles, features, command limits, the stepping core (it builds the controller's observation), a headless world | `common`, `scene`, Rapier |
//! | [`learn`] | the RBFN, its training and evaluation, data set and model files | `common`, `scene` |
//! | [`control`] | the [`control::Controller`] trait, goals, the adaptive controller | `common`, `scene`, `learn` |
//! | [`task`] | a task's goal, verdict and record: the one definition of success | `common`, `scene`, `control` |
//! | [`collect`] | open-loop data collection in simulation | `common`, `scene`, `sim`, `learn` |
//! | [`episode`] | a task scene's episode: world, task runtime, reward (the environments' core) | `common`, `scene`, `sim`, `control`, `task` |
//! | [`plugin`] | a DLO and a controller inside someone else's Rapier world | all of the above |
//! | [`render`] | pictures of a scene in memory (an environment's `rgb_array` frame) | `common`, `scene`, `sim`'s obstacle shapes |
//! | `experiments` (feature) | task runs, the model cache, the benchmark, its statistics | all of the above |
//!
//! `learn`, `control` and `task` never import Rapier; `sim` never imports `learn` or `control`.
//! Nothing imports `experiments`; the experiment harness is another crate, so nothing here can
//! import it.
//!
//! ## Rapier
//!
//! The crate builds on the published `rapier3d` 0.36. The articulated-body multibody solver
//! ([`scene::MultibodySolver::Articulated`], cost linear in the links) needs the patched
//! rapier3d of this repository's `vendor/rapier3d` and the cargo feature `articulated-solver`;
//! without them a scene asking for it is refused with [`sim::DloError::SolverUnavailable`],
//! which says what to add. A scene that does not choose ([`scene::MultibodySolver::Auto`], the
//! default) runs the articulated solver where the build has it and the dense one otherwise.
//!
//! ## Quick start
//!
//! A scene file describes a rod and its world; [`sim::DloWorld`] simulates it headless at the
//! control rate, and feature positions come out of every control step:
//!
//! ```
//! use rapier_dlo::{Feature, Scene, sim::DloWorld};
//! use rapier3d::math::Vector;
//!
//! let scene = Scene::from_ron_str("inline.ron", "(dlo: (links: 12), settle_seconds: 0.5)")?;
//! let mut world = DloWorld::new(&scene)?;
//! let before = world.features()[Feature::new(10).unwrap().index()];
//! for _ in 0..10 {
//!     world.step_command(&[0.0, 0.0, 0.02])?; // lift the gripper at 2 cm/s
//! }
//! let after = world.features()[9];
//! assert!((after.z - before.z - 0.02).abs() < 2e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Learning and control: [`collect::collect`] records open-loop data, [`learn::train()`] fits
//! the RBFN, [`control::AdaptiveController`] drives a feature with it, with its parameters from
//! a scene ([`control::AdaptiveParams::from_spec`]), inside your own Rapier app
//! ([`plugin::DloPlugin`]).
#![warn(missing_docs)]

pub mod collect;
pub mod common;
pub mod control;
pub mod episode;
#[cfg(feature = "experiments")]
pub mod experiments;
pub mod learn;
pub mod plugin;
pub mod render;
pub mod scene;
pub mod sim;
pub mod task;

pub use common::Feature;
pub use scene::{Scene, SceneError};
