//! Physical laws as pure functions of plain data, each with its unit tests (SPEC §2).

pub mod bond;
pub mod contact;
pub mod crushing;
pub mod ice_properties;
pub mod integrate;
pub mod structure_dynamics;
pub mod timestep;
pub mod triangle;
pub mod wall_contact;
pub mod water;
pub mod wave;
