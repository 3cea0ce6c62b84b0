//! The state of a model on the device, in structure-of-arrays columns with the CPU engine's
//! names (`icedem/src/engine/simulation.rs`), each a storage buffer of 16-byte elements
//! where the CPU has a vector. Spare `w` lanes carry per-particle constants, so a particle
//! costs few buffers (a kernel may bind 16 at most on some devices).

use crate::device::{Gpu, GpuError};
use crate::kernel;
use crate::position;
use icedem::model::incidence::incidence_lists;
use icedem::model::Model;

/// Words of the status buffer shared by the stages (the `STATUS_*` constants of
/// `neighbors.wgsl` and `integrate.wgsl`).
pub mod status {
    /// 1 while the pair list must be rebuilt before the next contacts pass.
    pub const REBUILD: usize = 0;
    /// The largest squared move since the last build in the last step, f32 bits [m²].
    pub const MAX_MOVE2: usize = 1;
    /// 1 when a build found more pairs than the list holds.
    pub const OVERFLOW: usize = 2;
    /// Pairs in the list at the last build [-].
    pub const PAIRS: usize = 3;
    /// Builds so far [-].
    pub const REBUILDS: usize = 4;
    /// Bond breaks logged so far [-].
    pub const BREAKS: usize = 5;
    /// Steps taken (the clock) [-].
    pub const STEP: usize = 6;
    /// Words [-].
    pub const WORDS: usize = 16;
}

/// Low bits of a broken bond's code holding its failure code (`BREAK_MODE_BITS` of
/// `bonds.wgsl`) [-]: the codes 1–4 of the four modes need three, so a run may take at most
/// 2²⁹ steps.
pub const BREAK_MODE_BITS: u32 = 3;

/// Particle and bond columns on the device.
pub struct DeviceState {
    /// Particles [-].
    pub n: u32,
    /// Bonds [-].
    pub bonds: u32,
    /// Position cell L [m] (see [`crate::position`]).
    pub l: f64,
    /// Verlet skin [m].
    pub skin: f64,
    /// Position cells, `vec4<i32>` (w unused).
    pub cell: wgpu::Buffer,
    /// Offsets in the cell [m], `vec4<f32>`, w: radius [m].
    pub offset: wgpu::Buffer,
    /// Displacement since the last pair-list build [m], `vec4<f32>`.
    pub moved: wgpu::Buffer,
    /// Velocity at the current step [m/s], `vec4<f32>`, w: mass [kg].
    pub velocity: wgpu::Buffer,
    /// Half-step velocity v(t − Δt/2) [m/s], `vec4<f32>`, w: volume [m³].
    pub velocity_half: wgpu::Buffer,
    /// Angular velocity at the current step [rad/s], `vec4<f32>`, w: moment of inertia [kg·m²].
    pub omega: wgpu::Buffer,
    /// Half-step angular velocity [rad/s], `vec4<f32>`, w: prism height [m].
    pub omega_half: wgpu::Buffer,
    /// (material | flags << 8, anchor or u32::MAX) per particle, `vec2<u32>` (the material
    /// is a `u8`; the only flags set on the GPU, whose runs have no virtual-test supports,
    /// are REMOVED | FIXED of a particle crushed away at the structure,
    /// [`crate::physics::crushing`]).
    pub info: wgpu::Buffer,
    /// Remaining fraction of each particle's initial volume [-], `f32` (1 until crushed at
    /// the structure, 0 once removed; one element without the crushing contact).
    pub remaining: wgpu::Buffer,
    /// The two particles of each bond, `vec2<u32>`.
    pub bond_pair: wgpu::Buffer,
    /// Bond class of each bond (index into the classes), `u32`.
    pub bond_class: wgpu::Buffer,
    /// Bond state: (F̄s [N], F̄n [N]) and (M̄s [N·m], M̄n [N·m]), two `vec4<f32>` per bond.
    pub bond_state: wgpu::Buffer,
    /// Bond load slots (force on A, torque on A, torque on B), nine `f32` per bond.
    pub bond_load: wgpu::Buffer,

    /// Bond incidence: for particle i, entries `bond_inc_offsets[i]..[i + 1]` of `bond_inc`.
    pub bond_inc_offsets: wgpu::Buffer,
    /// bond << 1 | side per incidence entry, `u32`; side 1 when the particle is the bond's
    /// second (the other particle is then `bond_pair[bond][1 - side]`).
    pub bond_inc: wgpu::Buffer,
    /// 0 while a bond is intact, else the step it broke at << [`BREAK_MODE_BITS`] | its
    /// failure code (`physics::bond::failure_code`), `u32`.
    pub bond_broken: wgpu::Buffer,
    /// The status words ([`status`]).
    pub status: wgpu::Buffer,
}

impl DeviceState {
    /// Uploads `model`, whose bonds have the classes `bond_class` (see [`crate::engine`]).
    pub fn new(gpu: &Gpu, model: &Model, bond_class: &[u32]) -> Result<DeviceState, GpuError> {
        let p = &model.particles;
        let r_max = p.iter().map(|q| q.radius).fold(0.0, f64::max);
        let l = position::cell_size(2.0 * r_max);
        let (cells, offsets): (Vec<[i32; 4]>, Vec<[f32; 4]>) = p
            .iter()
            .map(|q| {
                let (c, mut o) = position::split(q.position, l);
                o[3] = q.radius as f32;
                (c, o)
            })
            .unzip();
        let (inc_offsets, inc) = incidence_lists(p.len(), &model.bonds);
        let v4 = |v: glam::DVec3, w: f64| [v.x as f32, v.y as f32, v.z as f32, w as f32];
        let anchor_of = {
            let mut a = vec![u32::MAX; p.len()];
            for (k, an) in model.anchors.iter().enumerate() {
                a[an.particle as usize] = k as u32;
            }
            a
        };
        let info: Vec<[u32; 2]> = p
            .iter()
            .zip(&anchor_of)
            .map(|(q, &a)| [q.material as u8 as u32, a])
            .collect();
        let velocity: Vec<[f32; 4]> = p.iter().map(|q| v4(q.velocity, q.mass)).collect();
        let velocity_half: Vec<[f32; 4]> = p.iter().map(|q| v4(q.velocity, q.volume)).collect();
        let omega: Vec<[f32; 4]> = p
            .iter()
            .map(|q| [0.0, 0.0, 0.0, q.inertia as f32])
            .collect();
        let omega_half: Vec<[f32; 4]> =
            p.iter().map(|q| [0.0, 0.0, 0.0, q.height as f32]).collect();
        let nb = model.bonds.len();
        let mut words = vec![0u32; status::WORDS];
        words[status::REBUILD] = 1;
        Ok(DeviceState {
            n: p.len() as u32,
            bonds: model.bonds.len() as u32,
            l,
            skin: model.skin,
            cell: kernel::storage(gpu, "cell", &cells)?,
            offset: kernel::storage(gpu, "offset", &offsets)?,
            moved: kernel::zeroed::<[f32; 4]>(gpu, "moved", p.len())?,
            velocity: kernel::storage(gpu, "velocity", &velocity)?,
            velocity_half: kernel::storage(gpu, "velocity_half", &velocity_half)?,
            omega: kernel::storage(gpu, "omega", &omega)?,
            omega_half: kernel::storage(gpu, "omega_half", &omega_half)?,
            info: kernel::storage(gpu, "info", &info)?,
            remaining: kernel::storage(
                gpu,
                "remaining",
                &vec![1.0f32; if model.crushing.is_some() { p.len() } else { 1 }],
            )?,
            bond_pair: kernel::storage(gpu, "bond_pair", &model.bonds)?,
            bond_class: kernel::storage(gpu, "bond_class", bond_class)?,
            // One GpuBondState's size at least: a model without bonds still binds one.
            bond_state: kernel::zeroed::<crate::physics::bond::GpuBondState>(
                gpu,
                "bond_state",
                nb,
            )?,
            bond_load: kernel::zeroed::<f32>(gpu, "bond_load", 9 * nb)?,

            bond_inc_offsets: kernel::storage(gpu, "bond_inc_offsets", &inc_offsets)?,
            bond_inc: kernel::storage(gpu, "bond_inc", &inc)?,
            bond_broken: kernel::zeroed::<u32>(gpu, "bond_broken", model.bonds.len())?,
            status: kernel::storage(gpu, "status", &words)?,
        })
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: the host's break-code layout is the bonds kernel's.
    use super::*;

    #[test]
    fn break_mode_bits_match_the_wgsl() {
        let wgsl = include_str!("stages/bonds.wgsl");
        assert!(wgsl.contains(&format!("const BREAK_MODE_BITS: u32 = {BREAK_MODE_BITS}u;")));
        // Room for every failure code.
        let modes = icedem::physics::bond::MODES as u32;
        assert!(
            crate::physics::bond::failure_code(
                icedem::physics::bond::FailureMode::ALL.last().copied()
            ) < 1 << BREAK_MODE_BITS
        );
        assert!(modes < 1 << BREAK_MODE_BITS);
    }
}
