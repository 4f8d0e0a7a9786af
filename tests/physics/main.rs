//! The rope as a physical object: beam theory, vibration, contact, self-collision, friction, nails, grippers, long ropes, determinism, blow-ups, and scenes refused or survived.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod bad_scenes;
mod blow_up;
mod cantilever;
mod contact;
mod determinism;
mod end_conditions;
mod extreme_scenes;
mod free_vibration;
mod friction;
mod grippers;
mod knot;
mod light_cable;
mod long_rope;
mod nail;
mod obstacle_shapes;
mod self_collision;
mod stability;
mod stretch;
mod taut_rope;
