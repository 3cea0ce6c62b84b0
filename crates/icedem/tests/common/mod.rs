//! Scenarios built in code for the engine tests (the TOML path has its own tests).
#![allow(unused_imports)]

pub use icedem::scenario::presets::{free_sheet, sheet_against_cone};
