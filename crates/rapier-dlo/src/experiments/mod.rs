//! The paper's experiments as code (cargo feature `experiments`): a task scene's scripted run
//! ([`tasks`]), the cached offline model a run deploys ([`model_cache`]), the unknown-rope
//! benchmark with its shards and summaries ([`benchmark`]), and the statistics they report
//! ([`intervals`]).
//!
//! This layer sits on top of every other: it may import all of them, and none imports it. It
//! writes data (logs, runs, summaries); figures and the command line are the experiment
//! harness's (`rapier-dlo-experiments`), so the Python package builds these runs without a
//! plotting library. An app that embeds the rope leaves the feature off and compiles none of
//! it.

pub mod benchmark;
pub mod intervals;
pub mod model_cache;
pub mod tasks;
