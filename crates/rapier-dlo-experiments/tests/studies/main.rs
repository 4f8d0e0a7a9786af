//! The paper's studies with their reports: task 1 both ways and its figures, the dual-arm shape,
//! training across ropes.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod generalisation;
mod task_dual_arm_shape;
mod task_fixed_target;
