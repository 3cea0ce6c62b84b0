//! Host side of `water.wgsl`: the water law as the kernels read it.
//!
//! `water.wgsl` needs `wave.wgsl` before it (the wave is optional: a flag, with a zeroed wave
//! when there is none). The time of the step is folded into the wave's phase in f64
//! ([`GpuWaterLaw::at`]); the kernels take the particle's position as an absolute f32 formed
//! from its cell and offset, which `water.wgsl` explains is enough for the wave phase and the
//! buoyancy.

use super::wave::GpuWaveKinematics;
use bytemuck::{Pod, Zeroable};
use icedem::physics::water::{Buoyancy, WaterLaw};

/// The WGSL source of the water law (needs [`super::wave::WGSL`] before it).
pub const WGSL: &str = include_str!("water.wgsl");

/// `BUOYANCY_PRISM` of `water.wgsl`: [`Buoyancy::Prism`].
pub const BUOYANCY_PRISM: u32 = 0;
/// `BUOYANCY_SPHERICAL_CAP` of `water.wgsl`: [`Buoyancy::SphericalCap`].
pub const BUOYANCY_SPHERICAL_CAP: u32 = 1;

/// `WaterLaw` of `water.wgsl` (f32, 96 bytes), its wave taken at a time t0.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuWaterLaw {
    /// Current velocity u [m/s] (x, y, z; w unused).
    pub current: [f32; 4],
    /// Seawater density ρw [kg/m³].
    pub density: f32,
    /// Gravitational acceleration g [m/s²].
    pub gravity: f32,
    /// Drag coefficient Cd [-].
    pub drag_coefficient: f32,
    /// Added-mass coefficient Cm [-].
    pub added_mass_coefficient: f32,
    /// Rotational drag coefficient [-].
    pub rotational_drag_coefficient: f32,
    /// Submerged-volume model: [`BUOYANCY_PRISM`] or [`BUOYANCY_SPHERICAL_CAP`].
    pub buoyancy: u32,
    /// 1 when the wave acts, 0 for still water.
    pub has_wave: u32,
    /// Time over which the wave grows to its full height T_ramp [s].
    pub wave_ramp: f32,
    /// The time t0 [s] the wave's phase is taken at; the kernels count time from it (the
    /// ramp reads t0 + t in f32).
    pub time: f32,
    /// Padding to 16 bytes.
    pub pad: [f32; 3],
    /// The wave at t0 (zeroed when `has_wave` is 0).
    pub wave: GpuWaveKinematics,
}
const _: () = assert!(std::mem::size_of::<GpuWaterLaw>() == 96);

impl GpuWaterLaw {
    /// The law as the kernels read it at time `t0` [s]: the wave's phase at t0 in f64, and a
    /// kernel's `t` the time since `t0` [s].
    pub fn at(law: &WaterLaw, t0: f64) -> Self {
        GpuWaterLaw {
            current: [
                law.current.x as f32,
                law.current.y as f32,
                law.current.z as f32,
                0.0,
            ],
            density: law.density as f32,
            gravity: law.gravity as f32,
            drag_coefficient: law.drag_coefficient as f32,
            added_mass_coefficient: law.added_mass_coefficient as f32,
            rotational_drag_coefficient: law.rotational_drag_coefficient as f32,
            buoyancy: match law.buoyancy {
                Buoyancy::Prism => BUOYANCY_PRISM,
                Buoyancy::SphericalCap => BUOYANCY_SPHERICAL_CAP,
            },
            has_wave: law.wave.is_some() as u32,
            wave_ramp: law.wave_ramp as f32,
            time: t0 as f32,
            pad: [0.0; 3],
            wave: law.wave.as_ref().map_or(GpuWaveKinematics::zeroed(), |w| {
                GpuWaveKinematics::at(w, t0)
            }),
        }
    }
}

impl From<&WaterLaw> for GpuWaterLaw {
    /// The law at t0 = 0 [s].
    fn from(law: &WaterLaw) -> Self {
        GpuWaterLaw::at(law, 0.0)
    }
}
