//! The controllers and the paper's tasks: the online update, singular Jacobians, tasks 2 and 3
//! and routing, the one task definition, the plugin in an app's world, the benchmark.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod benchmark;
mod embedding;
mod one_task_definition;
mod online_update;
mod singular_jacobian;
mod task_cylinder_path;
mod task_routing;
mod task_u_shape;
