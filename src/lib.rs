//! # rapier-dlo
//!
//! Learn and control deformable linear objects (ropes, cables, sutures) in the Rapier physics
//! engine, after Yu et al., "Adaptive Control for Robotic Manipulation of Deformable Linear
//! Objects with Offline and Online Learning of Unknown Models".
//!
//! ## Layers
//!
//! Data flows one way: scene → simulation → features → controller → gripper command.
//!
//! | layer | owns | may import |
//! |---|---|---|
//! | [`common`] | feature numbering, seeded RNG, progress reports, atomic writes | nothing |
//! | [`scene`] | the RON scene format, defaults, validation | `common` |
//! | [`sim`] | the Rapier rod, obstacles, features, command limits, the stepping core, a headless world | `common`, `scene`, Rapier |
//! | [`learn`] | the RBFN, its training and evaluation, data set and model files | `common`, `scene` |
//! | [`control`] | the [`control::Controller`] trait, observations, goals, the adaptive controller | `common`, `learn` |
//! | [`plugin`] | a DLO and a controller inside someone else's Rapier world | all of the above |
//! | [`experiments`] | data collection, model cache, the paper's tasks, scripted runs, reports | all of the above |
//!
//! `learn` and `control` never import Rapier; `sim` never imports `learn` or `control`; nothing
//! imports `experiments`. `tests/architecture.rs` checks these rules.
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
//!     world.step_control(Vector::new(0.0, 0.0, 0.02))?; // lift the gripper at 2 cm/s
//! }
//! let after = world.features()[9];
//! assert!((after.z - before.z - 0.02).abs() < 2e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Learning and control: [`experiments::collect::collect`] records open-loop data,
//! [`learn::train()`] fits the RBFN, [`control::AdaptiveController`] drives a feature with it,
//! inside a headless run ([`experiments::tasks::run_task`]) or your own Rapier app
//! ([`plugin::DloPlugin`]; the README's embedding example below is compiled as a test).
#![warn(missing_docs)]

pub mod common;
pub mod control;
pub mod experiments;
pub mod learn;
pub mod plugin;
pub mod scene;
pub mod sim;

pub use common::Feature;
pub use scene::{Scene, SceneError};

#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
