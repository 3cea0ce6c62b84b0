//! The stages of a step on the GPU, one file per stage with its WGSL beside it, the same
//! stems and vocabulary as the CPU's `icedem/src/engine/simulation/` (`neighbors`, `contacts`,
//! `bonds`, `integrate`, `structure`), plus the prefix sum they build lists with and the
//! structure's panel sums (`panels`).

pub mod neighbors;
pub mod panels;
pub mod scan;
pub mod structure;
