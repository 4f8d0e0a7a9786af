//! Data sets and models: collection, the RBFN trained on known fields and on simulator data, file layouts, provenance, reproducibility, training across ropes.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod collection_failures;
mod data_layouts;
mod generalisation;
mod offline_model;
mod provenance;
mod reproducibility;
