//! The scenario file: raw serde types, validation, schema and key reference.

pub mod model;
pub mod raw;

pub use model::*;
