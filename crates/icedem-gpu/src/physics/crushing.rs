//! Host side of `crushing.wgsl`: the crushing law as the `structure` stage reads it, and the
//! per-entry record of what a particle's structure contacts crushed in a step (SPEC §2.4b,
//! the twin of `icedem::physics::crushing`).
//!
//! The GPU runs the constant crushing pressure pc; a pressure–area law pc = p0·(A_nom)^n
//! follows the width in contact of each step's held contacts, a bounding box over all of
//! them, and stays on the CPU backend ([`GpuCrushingParams::of`] refuses it).

use bytemuck::{Pod, Zeroable};
use icedem::model::Crushing;

/// The WGSL source of the crushing law.
pub const WGSL: &str = include_str!("crushing.wgsl");

/// The particle flag of a particle crushed away (`REMOVED` of `crushing.wgsl`, the CPU's
/// `REMOVED`), in the flags byte of the `info` column.
pub const REMOVED: u8 = 4;
/// The particle flag of a particle held still (`FIXED` of `integrate.wgsl`).
pub const FIXED: u8 = 1;

/// `CrushingParams` of `crushing.wgsl` (16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuCrushingParams {
    /// 1 with the crushing contact, 0 without [-].
    pub on: u32,
    /// Crushing pressure pc [Pa].
    pub pressure: f32,
    /// Fraction of its initial volume below which a crushed particle is removed [-].
    pub removal_fraction: f32,
    /// Padding to 16 bytes.
    pub pad: u32,
}
const _: () = assert!(std::mem::size_of::<GpuCrushingParams>() == 16);

impl GpuCrushingParams {
    /// The parameters of a model's crushing contact (`None`: off, zeros); `Err` with the
    /// exponent when it is a pressure–area law, which the GPU does not compute.
    pub fn of(crushing: Option<&Crushing>) -> Result<GpuCrushingParams, f64> {
        match crushing {
            None => Ok(GpuCrushingParams::zeroed()),
            Some(k) if k.law.exponent != 0.0 => Err(k.law.exponent),
            Some(k) => Ok(GpuCrushingParams {
                on: 1,
                // pc of a constant law: CrushingLaw::pressure at any nominal area.
                pressure: k.law.pressure(1.0) as f32,
                removal_fraction: k.law.removal_fraction as f32,
                pad: 0,
            }),
        }
    }
}

/// `CrushEntry.contacts`: the entry changes its particle this step (`CRUSH_CHANGED`).
pub const CRUSH_CHANGED: u32 = 0x4000_0000;
/// `CrushEntry.contacts`: the particle is removed this step (`CRUSH_REMOVED`).
pub const CRUSH_REMOVED: u32 = 0x8000_0000;
/// `CrushEntry.contacts`: the count of contacts held at the crushing limit (`CRUSH_COUNT`).
pub const CRUSH_COUNT: u32 = 0xffff;

/// `CrushEntry` of `crushing.wgsl`: what one particle's structure contacts crushed in a step
/// (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuCrushEntry {
    /// Ice force on the structure carried by contacts held at pc·A [N].
    pub force: [f32; 3],
    /// Those contacts ([`CRUSH_COUNT`]) | [`CRUSH_CHANGED`] | [`CRUSH_REMOVED`].
    pub contacts: u32,
    /// Radius after the step [m] (when changed and not removed).
    pub radius: f32,
    /// Factor of mass and represented volume [-].
    pub scale: f32,
    /// Remaining fraction of the initial volume [-].
    pub remaining: f32,
    /// Sphere volume crushed away this step, min(ΔV, V) [m³].
    pub crushed: f32,
}
const _: () = assert!(std::mem::size_of::<GpuCrushEntry>() == 32);

#[cfg(test)]
mod tests {
    // Rule pinned: the host's flags and constants are those of crushing.wgsl and of the CPU
    // engine.
    use super::*;

    #[test]
    fn constants_match_the_wgsl() {
        for (name, value) in [
            ("CRUSH_CHANGED", format!("0x{CRUSH_CHANGED:08x}u")),
            ("CRUSH_REMOVED", format!("0x{CRUSH_REMOVED:08x}u")),
            ("CRUSH_COUNT", format!("0x{CRUSH_COUNT:x}u")),
            ("REMOVED", format!("{REMOVED}u")),
        ] {
            let line = format!("const {name}: u32 = {value};");
            assert!(WGSL.contains(&line), "crushing.wgsl lacks `{line}`");
        }
        assert!(crate::engine::INTEGRATE_WGSL.contains(&format!("const FIXED: u32 = {FIXED}u;")));
    }

    #[test]
    fn a_pressure_area_law_is_refused_and_a_constant_one_kept() {
        use icedem::physics::crushing::CrushingLaw;
        let law = CrushingLaw {
            pressure: 2e6,
            exponent: 0.0,
            removal_fraction: 0.1,
        };
        let k = Crushing {
            law,
            thickness: 0.5,
        };
        let p = GpuCrushingParams::of(Some(&k)).unwrap();
        assert_eq!((p.on, p.pressure, p.removal_fraction), (1, 2e6, 0.1));
        let k = Crushing {
            law: CrushingLaw {
                exponent: -0.4,
                ..law
            },
            ..k
        };
        assert_eq!(GpuCrushingParams::of(Some(&k)), Err(-0.4));
        assert_eq!(GpuCrushingParams::of(None).unwrap().on, 0);
    }
}
