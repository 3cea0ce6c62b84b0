//! IceDEM: discrete element simulation of sea ice loading and breaking against offshore
//! structures.
//!
//! The data flow, one folder per stage; each uses only those before it (`tests/layers.rs`):
//!
//! ```text
//! scenario.toml ──parse──▶ scenario::raw ──validate──▶ scenario::Scenario ──assemble──▶ model::Model
//! model::Model ──▶ model::backend::Backend (CPU: engine::Simulation; GPU: icedem-gpu) ──step…──▶ sums, fields ──▶ run sinks ──▶ output (CSV, JSON, DAT, VTK, PNG)
//! ```
//!
//! - [`physics`]: the laws (contact, parallel bond, water, sphere–triangle, ice properties),
//!   pure functions with their unit tests.
//! - [`scenario`]: the TOML file, its schema, validation with located errors.
//! - [`model`]: what the engines consume (particles, bonds, structure mesh and its contact
//!   grid, panels, laws, time step), memory accounting, the neighbour search, and the backend
//!   contract (the `Backend` trait, the engine state, the step records). It reads no
//!   scenario and knows no engine.
//! - [`assemble`]: a scenario's model: lattices and packings, floes, ridges, brash, structure
//!   meshes.
//! - [`engine`]: the CPU backend: structure-of-arrays state, one file per stage of a step,
//!   cell lists, two-pass deterministic force sums, integration.
//! - [`files`]: what kind of file a path names, checked before any reader opens it.
//! - [`output`]: result files and plots.
//! - [`run`]: a whole run, from a scenario to a results folder: the one run driver with its
//!   output sinks (also stepping `validate`'s DEM cases and `calibrate`'s virtual tests),
//!   checkpoints and resume, clean stops, the blow-up guard.
//! - [`standards`]: closed-form design-standard loads (ISO 19906, Korzhavin, Croasdale, Ralston).
//! - [`calibrate`]: virtual strength tests (three-point bending, uniaxial compression).
//! - [`validation`]: the `icedem validate` suite and its report.

#![allow(rustdoc::broken_intra_doc_links)] // unit brackets like `[m]` in docs are not links

pub mod assemble;
pub mod calibrate;
pub mod engine;
pub mod files;
pub mod model;
pub mod output;
pub mod physics;
pub mod run;
pub mod scenario;
pub mod standards;
pub mod study;
pub mod validation;
