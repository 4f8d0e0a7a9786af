//! Data sets and models: collection and its failures, the RBFN trained on simulator data, file
//! layouts, provenance, reproducibility.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod collection_failures;
mod data_layouts;
mod offline_model;
mod provenance;
mod reproducibility;
