//! Host side of `integrate.wgsl`: the leapfrog step on cell + offset positions and the
//! Cundall local damping. The scheme has no parameters of its own beyond the step Δt [s], the
//! cell size L [m] ([`crate::position::cell_size`]) and the damping α [-], which the stage's
//! kernel passes with its other globals; `integrate.wgsl` needs [`crate::POSITION_WGSL`]
//! before it (its `carry`).

/// The WGSL source of the integration scheme (needs [`crate::POSITION_WGSL`] before it).
pub const WGSL: &str = include_str!("integrate.wgsl");
