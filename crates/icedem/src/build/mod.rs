//! Builders: turn a validated scenario into particles, bonds and structure meshes.

pub mod level_ice;
pub mod mesh;
pub mod structure;
