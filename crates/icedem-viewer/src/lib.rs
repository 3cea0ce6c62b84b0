//! The IceDEM window and its renderer (DESIGN.md: one app, one renderer).
//!
//! Data flows one way, results → picture:
//! - [`source`]: a results folder (binary frame store, structure mesh, time histories, bond
//!   breaks) or an `ANIMATION_3D.DAT` file, read one frame at a time;
//! - [`scene`]: a frame turned into what is drawn (spheres and colours, markers, structure,
//!   water) in a fixed frame of reference;
//! - [`render`]: the wgpu pipelines that draw it into an offscreen target, with
//!   [`camera`] and [`colour`] maps;
//! - [`headless`]: pictures and videos without a window (`icedem render`, `icedem video`);
//! - [`player`]: the window (`icedem view`), eframe/egui around the same renderer;
//! - [`bench`]: frames per second and time to the first frame (`icedem bench --viewer`).

pub mod bench;
pub mod camera;
pub mod colour;
pub mod editor;
pub mod headless;
pub mod player;
pub mod render;
pub mod scene;
pub mod source;
pub mod study;
