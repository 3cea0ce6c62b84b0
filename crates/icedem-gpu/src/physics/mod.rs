//! The laws of `icedem::physics` in WGSL, one file per law with the same stem, and the host
//! structs the kernels read (f32, `#[repr(C)]`, `Pod`, size checked at compile time).

pub mod bond;
pub mod contact;
pub mod crushing;
pub mod integrate;
pub mod triangle;
pub mod water;
pub mod wave;
