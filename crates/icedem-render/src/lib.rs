//! The IceDEM renderer without a window (DESIGN.md: one renderer, shared by the window,
//! the headless commands and the Python package). It is its own crate so that code outside
//! the window (`icedem render`, `icedem video`, `icedem preview`, Python's
//! `Results.render`) draws without building or linking the GUI stack (egui, eframe, the
//! platform's file dialogs).
//!
//! Data flows one way, results → picture:
//! - [`source`]: a results folder (binary frame store, structure mesh, time histories, bond
//!   breaks) or an `ANIMATION_3D.DAT` file, read one frame at a time;
//! - [`scene`]: a frame turned into what is drawn (spheres and colours, markers, structure,
//!   water) in a fixed frame of reference;
//! - [`render`]: the wgpu pipelines that draw it into an offscreen target, with
//!   [`camera`] and [`colour`] maps;
//! - [`headless`]: pictures and videos without a window (`icedem render`, `icedem video`);
//! - [`options`]: the options of a picture as a user gives them (flags, keywords);
//! - [`preview`]: the two views of `icedem preview` (top and side), drawn for
//!   `icedem::output::preview`, which keeps its software path for machines without a GPU.

pub mod camera;
pub mod colour;
pub mod headless;
pub mod options;
pub mod preview;
pub mod render;
pub mod scene;
pub mod source;
