//! The rope as a physical object, through the harness's scripted runs and beam theory: the
//! cantilever and its vibration, contact, self-collision, a knot, long ropes, determinism, and
//! extreme scenes survived.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod cantilever;
mod contact;
mod determinism;
mod extreme_scenes;
mod free_vibration;
mod knot;
mod long_rope;
mod self_collision;
mod stability;
