//! The CPU backend: structure-of-arrays state, neighbour search, deterministic force sums and
//! time integration.

pub mod backend;
pub mod memory;
pub mod mesh_grid;
pub mod neighbors;
pub mod panels;
pub mod simulation;
pub mod timing;

pub use simulation::{
    bond_classes, incidence_lists, BondBreak, EngineError, EngineState, EngineStateRef,
    ForceBreakdown, Simulation, SnapshotError, StageTimes, StepProbe,
};
