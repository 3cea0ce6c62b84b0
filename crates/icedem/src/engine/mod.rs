//! The CPU backend: structure-of-arrays state, neighbour search, deterministic force sums and
//! time integration.

pub mod mesh_grid;
