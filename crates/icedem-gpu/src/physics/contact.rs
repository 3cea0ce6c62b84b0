//! Host side of `contact.wgsl`: the contact parameters as the kernels read them.

use bytemuck::{Pod, Zeroable};
use icedem::physics::contact::ContactParams;

/// The WGSL source of the contact law.
pub const WGSL: &str = include_str!("contact.wgsl");

/// `ContactParams` of `contact.wgsl` (f32, 32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuContactParams {
    /// Normal stiffness Kn [N/m].
    pub kn: f32,
    /// Normal damping Cn [N·s/m].
    pub cn: f32,
    /// Tangential stiffness Ks [N/m].
    pub ks: f32,
    /// Tangential damping Cs [N·s/m].
    pub cs: f32,
    /// Friction coefficient μ [-].
    pub friction: f32,
    /// Rolling resistance μr·R* [m].
    pub rolling: f32,
    /// Reduced moment of inertia I* [kg·m²].
    pub rolling_inertia: f32,
    /// Padding to 16 bytes.
    pub pad: f32,
}
const _: () = assert!(std::mem::size_of::<GpuContactParams>() == 32);

impl From<&ContactParams> for GpuContactParams {
    fn from(p: &ContactParams) -> Self {
        GpuContactParams {
            kn: p.kn as f32,
            cn: p.cn as f32,
            ks: p.ks as f32,
            cs: p.cs as f32,
            friction: p.friction as f32,
            rolling: p.rolling as f32,
            rolling_inertia: p.rolling_inertia as f32,
            pad: 0.0,
        }
    }
}
