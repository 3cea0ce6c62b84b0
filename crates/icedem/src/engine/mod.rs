//! The CPU backend: structure-of-arrays state, neighbour search, deterministic force sums and
//! time integration. It consumes a [`crate::model::Model`] and fulfils the backend contract
//! of [`crate::model::backend`].

pub mod backend;
pub mod simulation;
pub mod timing;

pub use simulation::{EngineError, EngineStateRef, Simulation, StageTimes};
