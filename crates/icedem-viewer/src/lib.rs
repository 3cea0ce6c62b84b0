//! The IceDEM window (DESIGN.md: one app, one renderer).
//!
//! The renderer, the results source and the headless pictures live in crate
//! `icedem-render` (so code outside the window draws without the GUI stack); this crate
//! puts eframe/egui around them:
//! - [`player`]: the window (`icedem view`), eframe/egui around the shared renderer;
//! - [`editor`]: the scenario editor (`icedem gui`);
//! - [`study`]: a study folder's list of runs;
//! - [`bench`]: frames per second and time to the first frame (`icedem bench --viewer`).

pub mod bench;
pub mod editor;
pub mod player;
pub mod study;
