//! # rapier-dlo
//!
//! Learn and control deformable linear objects (ropes, cables, sutures) in the Rapier physics
//! engine, after Yu et al., "Adaptive Control for Robotic Manipulation of Deformable Linear
//! Objects with Offline and Online Learning of Unknown Models".
//!
//! Data flows one way: [`scene`] (what to simulate) → [`dlo`] and [`world`] (the Rapier
//! simulation) → [`features`] (what the robot sees) → gripper command ([`gripper`], [`motion`]).
//! [`runner`] ties them together for headless runs that write trajectories.
//!
//! Offline learning: [`dataset`] collects open-loop data and owns the dataset files;
//! [`rbfn`] is the network and its model files; [`train`] and [`kmeans`] fit it.
#![warn(missing_docs)]

pub mod control;
pub mod dataset;
pub mod dlo;
pub mod eval;
pub mod features;
pub mod gripper;
pub mod kmeans;
pub mod motion;
pub mod plot;
pub mod plugin;
pub mod rbfn;
pub mod report;
pub mod rng;
pub mod runner;
pub mod scene;
pub mod tasks;
pub mod train;
pub mod world;

pub use dlo::{Dlo, DloError, NailId, RapierSets, RodConstants};
pub use scene::{Scene, SceneError};
pub use world::{DloWorld, SimError};
