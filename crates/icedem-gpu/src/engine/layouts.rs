//! The uniforms and records of the engine's own kernels (`contacts`, `bonds`, `integrate`,
//! `motion`), declared once for Rust and WGSL by [`gpu_struct!`](crate::gpu_struct); the
//! kernels see them in the library of [`crate::shader`] ([`crate::layout`]).

use crate::gpu_struct;
use crate::physics::bond::GpuBondConst;
use bytemuck::{Pod, Zeroable};

gpu_struct! {
    /// The structure's motion law on the device (`motion.wgsl`'s uniform).
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct MotionParams as "MotionParams" {
        /// `MOTION_*` of `motion.wgsl` [-].
        pub mode: u32,
        pub pad: u32,
        /// Time step Δt [s].
        pub dt: f32,
        /// Position cell L [m].
        pub l: f32,
        /// Towing velocity [m/s] (xyz).
        pub towed: [f32; 4],
        /// Spring stiffness (kx, ky, kz) [N/m], w: mass M [kg].
        pub stiffness: [f32; 4],
        /// Viscous damping (cx, cy, cz) [N·s/m].
        pub damping: [f32; 4],
        /// 1 where a direction is free (`Oscillator::free_directions`), else 0 [-].
        pub free: [f32; 4],
        /// The moment reference at rest: position cell.
        pub reference_cell: [i32; 4],
        /// The moment reference at rest: offset [m].
        pub reference_offset: [f32; 4],
    }
}

gpu_struct! {
    /// The structure's motion state on the device (`StructureState` in f32), xyz of each.
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct MotionState as "MotionState" {
        /// Displacement [m].
        pub displacement: [f32; 4],
        /// Velocity [m/s].
        pub velocity: [f32; 4],
        /// Half-step velocity [m/s].
        pub velocity_half: [f32; 4],
        /// Acceleration [m/s²].
        pub acceleration: [f32; 4],
    }
}

gpu_struct! {
    /// The particle–particle contact law (`contacts.wgsl`'s uniform).
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct ContactLawGpu as "ContactLaw" {
        /// Elastic modulus E [Pa].
        pub youngs_modulus: f32,
        /// Ks/Kn [-].
        pub stiffness_ratio: f32,
        /// Particle–particle friction μ [-].
        pub friction: f32,
        /// ζn of the particle–particle restitution, SPEC (6) [-].
        pub zeta: f32,
        /// Friction between two rubble particles, tan φ [-].
        pub rubble_friction: f32,
        /// Rolling resistance μr [-].
        pub rolling_friction: f32,
        /// Time step Δt [s].
        pub dt: f32,
        /// Position cell L [m].
        pub l: f32,
        /// Particles [-].
        pub n: u32,
        pub pad_a: u32,
        pub pad_b: u32,
        pub pad_c: u32,
    }
}

gpu_struct! {
    /// `bonds.wgsl`'s uniform.
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct BondsParams as "BondsParams" {
        /// Bonds [-].
        pub bonds: u32,
        /// Break log capacity [-].
        pub log_capacity: u32,
        /// Time step Δt [s].
        pub dt: f32,
        /// Position cell L [m].
        pub l: f32,
    }
}

gpu_struct! {
    /// A class of bonds alike: its law (`BOND_*` of `bond.wgsl`) and constants.
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct BondClassGpu as "BondClass" {
        pub law: u32,
        pub pad_a: u32,
        pub pad_b: u32,
        pub pad_c: u32,
        pub konst: GpuBondConst,
    }
}

gpu_struct! {
    /// `integrate.wgsl`'s uniform.
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct IntegrateParams as "IntegrateParams" {
        /// Particles [-].
        pub n: u32,
        /// Steps before this batch [-] (the water law's t0 is its time).
        pub base_step: u32,
        /// Time step Δt [s].
        pub dt: f32,
        /// Position cell L [m].
        pub l: f32,
        /// Cundall local damping α [-] (0 for dynamics).
        pub local_damping: f32,
        /// 1 with the crushing contact (crush_entry and remaining are bound in full) [-].
        pub crushing: u32,
        pub pad: [f32; 2],
    }
}

gpu_struct! {
    /// An anchor: origin as a position cell and an offset [m] (w: stiffness [N/m]), velocity
    /// [m/s] (w: damping [N·s/m]), ramp time [s] (x).
    #[derive(Clone, Copy, Pod, Zeroable)]
    pub(crate) struct AnchorGpu as "Anchor" {
        pub origin_cell: [i32; 4],
        pub origin_offset: [f32; 4],
        pub velocity: [f32; 4],
        pub ramp: [f32; 4],
    }
}

gpu_struct! {
    /// A break in the log: (bond, step, failure code, unused), the pair's midpoint as a
    /// position cell and an offset [m].
    #[derive(Clone, Copy, Pod, Zeroable, Debug)]
    pub(crate) struct BreakEntry as "BreakEntry" {
        pub what: [u32; 4],
        pub cell: [i32; 4],
        pub offset: [f32; 4],
    }
}
