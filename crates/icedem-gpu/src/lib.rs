//! The GPU backend of IceDEM (SPEC §2.5): the engine's laws and stages as WGSL compute
//! kernels on wgpu, each beside the CPU function it mirrors.
//!
//! - [`device`]: finding a usable GPU, with errors that name what is missing and the fallback.
//! - [`kernel`]: compute pipelines over storage buffers, 2D dispatch grids, read-back.
//! - [`position`]: positions as an integer cell and an f32 offset, so that a 10⁻⁵ m overlap is
//!   resolved anywhere in a 1 km domain.
//! - [`physics`]: the laws of `icedem::physics` (`contact.wgsl` beside `contact.rs`, …).
//! - [`layout`]: the structs shared with the kernels, declared once for Rust and WGSL.
//! - [`shader`]: the WGSL library every kernel is built against, in one place.
//!
//! Status: the laws and their parity tests against the CPU (`tests/parity_*.rs`, run on
//! lavapipe in CI). The stepping pipeline (neighbour search, two-pass sums, integration) and
//! the `Backend` implementation come next; until then the CLI offers no GPU backend.

pub mod backend;
pub mod device;
pub mod engine;
pub mod kernel;
pub mod layout;
pub mod physics;
pub mod position;
pub mod shader;
pub mod stages;
pub mod state;

pub use device::{Gpu, GpuError};

/// The WGSL source of the position scheme.
pub const POSITION_WGSL: &str = include_str!("position.wgsl");
