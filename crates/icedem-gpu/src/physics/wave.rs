//! Host side of `wave.wgsl`: a regular wave as the kernels read it.
//!
//! The dispersion relation is solved here, on the host, in f64 (`WaveKinematics::try_new`);
//! the kernels only evaluate the surface and the orbital kinematics. The time of the step is
//! folded into the phase in f64 ([`GpuWaveKinematics::at`]), so the kernels see times since
//! that step (0 within it) and ω·t never loses digits in f32 however long the run.

use bytemuck::{Pod, Zeroable};
use icedem::physics::wave::WaveKinematics;
use std::f64::consts::TAU;

/// The WGSL source of the wave kinematics.
pub const WGSL: &str = include_str!("wave.wgsl");

/// `WaveKinematics` of `wave.wgsl` (f32, 32 bytes), its phase taken at a time t0.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuWaveKinematics {
    /// Amplitude a = H/2 [m].
    pub amplitude: f32,
    /// Wave number k = 2π/λ [1/m].
    pub k: f32,
    /// Angular frequency ω [rad/s] (Stokes-corrected dispersion, solved on the host).
    pub omega: f32,
    /// Water depth d [m].
    pub depth: f32,
    /// Direction of propagation d̂ (x, y) [-]: a horizontal unit vector.
    pub direction: [f32; 2],
    /// Phase φ0 = (φ − ω·t0) mod 2π [rad] at x = 0 and the time t0 the kernels count from.
    pub phase: f32,
    /// Padding to 16 bytes.
    pub pad: f32,
}
const _: () = assert!(std::mem::size_of::<GpuWaveKinematics>() == 32);

impl GpuWaveKinematics {
    /// The wave as the kernels read it at time `t0` [s]: its time enters the phase
    /// (φ − ω·t0) mod 2π, computed in f64, and a kernel's `t` is the time since `t0` [s].
    pub fn at(wave: &WaveKinematics, t0: f64) -> Self {
        GpuWaveKinematics {
            amplitude: wave.amplitude as f32,
            k: wave.k as f32,
            omega: wave.omega as f32,
            depth: wave.depth as f32,
            direction: [wave.direction.x as f32, wave.direction.y as f32],
            phase: (wave.phase - wave.omega * t0).rem_euclid(TAU) as f32,
            pad: 0.0,
        }
    }
}

impl From<&WaveKinematics> for GpuWaveKinematics {
    /// The wave at t0 = 0 [s].
    fn from(wave: &WaveKinematics) -> Self {
        GpuWaveKinematics::at(wave, 0.0)
    }
}
