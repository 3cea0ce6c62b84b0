//! The state of a model on the device, in structure-of-arrays columns with the CPU engine's
//! names (`icedem/src/engine/simulation.rs`), each a storage buffer of 16-byte elements
//! where the CPU has a vector. Spare `w` lanes carry per-particle constants, so a particle
//! costs few buffers (a kernel may bind 16 at most on some devices).

use crate::device::{Gpu, GpuError};
use crate::kernel;
use crate::position;
use icedem::build::Model;
use icedem::engine::incidence_lists;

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
    /// Words [-].
    pub const WORDS: usize = 16;
}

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
    /// Bond incidence: for particle i, entries `bond_inc_offsets[i]..[i + 1]` of `bond_inc`.
    pub bond_inc_offsets: wgpu::Buffer,
    /// (other particle, bond) per incidence entry, `vec2<u32>`.
    pub bond_inc: wgpu::Buffer,
    /// 1 while a bond is intact, `u32`.
    pub bond_intact: wgpu::Buffer,
    /// The status words ([`status`]).
    pub status: wgpu::Buffer,
}

impl DeviceState {
    /// Uploads `model`.
    pub fn new(gpu: &Gpu, model: &Model) -> Result<DeviceState, GpuError> {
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
        let bond_inc: Vec<[u32; 2]> = inc
            .iter()
            .map(|&e| {
                let b = (e >> 1) as usize;
                let side = (e & 1) as usize;
                [model.bonds[b][1 - side], b as u32]
            })
            .collect();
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
            bond_inc_offsets: kernel::storage(gpu, "bond_inc_offsets", &inc_offsets)?,
            bond_inc: kernel::storage(gpu, "bond_inc", &bond_inc)?,
            bond_intact: kernel::storage(gpu, "bond_intact", &vec![1u32; model.bonds.len()])?,
            status: kernel::storage(gpu, "status", &words)?,
        })
    }
}
