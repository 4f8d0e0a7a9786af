//! What runs and studies write, and what every input file gives: the output files of scripted
//! runs, task 1 both ways and the dual-arm shape with their reports, training across ropes, the
//! benchmark's figures, the command line's data-to-model pipeline, and the fuzzed scenes, data
//! sets and models.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod benchmark_figures;
#[cfg(feature = "cli")]
mod cli;
mod fuzz;
mod generalisation;
mod outputs;
mod task_dual_arm_shape;
mod task_fixed_target;
