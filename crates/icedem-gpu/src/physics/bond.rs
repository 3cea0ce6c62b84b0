//! Host side of `bond.wgsl`: the bond law, the per-bond constants and the bond state as the
//! kernels read them, and the failure codes the kernels write.
//!
//! Layouts follow WGSL's alignment rules: every struct here holds only f32 and u32 except
//! [`GpuBondState`], whose two vec3<f32> (16-byte aligned) are each followed by an f32 that
//! fills the rest of their 16-byte slot, so that no struct has hidden padding. Offsets are
//! checked at compile time.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use icedem::physics::bond::{BondConst, BondDisc, BondFailure, BondLaw, BondState, FailureMode};
use std::mem::{offset_of, size_of};

/// The WGSL source of the bond law (needs `contact.wgsl` before it, for `PairLoad`).
pub const WGSL: &str = include_str!("bond.wgsl");

/// `BondLaw.failure` of [`BondFailure::Seed`] (`BOND_SEED`).
pub const SEED: u32 = 0;
/// `BondLaw.failure` of [`BondFailure::MohrCoulomb`] (`BOND_MOHR_COULOMB`).
pub const MOHR_COULOMB: u32 = 1;
/// The failure code of a bond that holds (`BOND_HOLDS`); a broken bond's code is
/// [`FailureMode::index`] + 1.
pub const HOLDS: u32 = 0;

/// The failure code the kernels write for `mode`.
pub fn failure_code(mode: Option<FailureMode>) -> u32 {
    mode.map_or(HOLDS, |m| m.index() as u32 + 1)
}

/// The failure mode of a kernel's failure `code` (`None`: holds, or a code out of range).
pub fn failure_mode(code: u32) -> Option<FailureMode> {
    FailureMode::ALL
        .get((code as usize).checked_sub(1)?)
        .copied()
}

/// `BondLaw` of `bond.wgsl` (f32, 48 bytes): the failure variant as a tag with its two
/// parameters beside it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBondLaw {
    /// Elastic modulus E [Pa].
    pub youngs_modulus: f32,
    /// k̄s/k̄n [-].
    pub stiffness_ratio: f32,
    /// Bond radius multiplier λ [-].
    pub radius_multiplier: f32,
    /// Tensile strength σb [Pa].
    pub tensile_strength: f32,
    /// Shear strength τb [Pa].
    pub shear_strength: f32,
    /// Damping ratio ζb [-].
    pub damping_ratio: f32,
    /// Which failure criteria apply: [`SEED`] or [`MOHR_COULOMB`].
    pub failure: u32,
    /// tan φb [-] (Mohr–Coulomb; 0 for Seed).
    pub friction: f32,
    /// Compressive strength σcb [Pa] (Mohr–Coulomb; 0 for Seed).
    pub compressive_strength: f32,
    /// Padding to 16 bytes.
    pub pad: [f32; 3],
}
const _: () = assert!(size_of::<GpuBondLaw>() == 48);
const _: () = assert!(offset_of!(GpuBondLaw, failure) == 24);
const _: () = assert!(offset_of!(GpuBondLaw, compressive_strength) == 32);

impl From<&BondLaw> for GpuBondLaw {
    fn from(l: &BondLaw) -> Self {
        let (failure, friction, compressive_strength) = match l.failure {
            BondFailure::Seed => (SEED, 0.0, 0.0),
            BondFailure::MohrCoulomb {
                friction,
                compressive_strength,
            } => (MOHR_COULOMB, friction as f32, compressive_strength as f32),
        };
        GpuBondLaw {
            youngs_modulus: l.youngs_modulus as f32,
            stiffness_ratio: l.stiffness_ratio as f32,
            radius_multiplier: l.radius_multiplier as f32,
            tensile_strength: l.tensile_strength as f32,
            shear_strength: l.shear_strength as f32,
            damping_ratio: l.damping_ratio as f32,
            failure,
            friction,
            compressive_strength,
            pad: [0.0; 3],
        }
    }
}

/// `BondDisc` of `bond.wgsl` (f32, 16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBondDisc {
    /// Disc radius R̄ [m].
    pub radius: f32,
    /// Area A = π·R̄² [m²].
    pub area: f32,
    /// Second moment of area I = π·R̄⁴/4 [m⁴].
    pub inertia: f32,
    /// Polar moment J = π·R̄⁴/2 [m⁴].
    pub polar: f32,
}
const _: () = assert!(size_of::<GpuBondDisc>() == 16);

impl From<&BondDisc> for GpuBondDisc {
    fn from(d: &BondDisc) -> Self {
        GpuBondDisc {
            radius: d.radius as f32,
            area: d.area as f32,
            inertia: d.inertia as f32,
            polar: d.polar as f32,
        }
    }
}

/// `BondConst` of `bond.wgsl` (f32, 48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuBondConst {
    /// The disc geometry.
    pub disc: GpuBondDisc,
    /// Normal stiffness per unit area k̄n = E/(rA + rB) [Pa/m].
    pub kn: f32,
    /// Shear stiffness per unit area k̄s [Pa/m].
    pub ks: f32,
    /// Normal damping [N·s/m].
    pub cn: f32,
    /// Shear damping [N·s/m].
    pub cs: f32,
    /// Twist damping [N·m·s].
    pub ct: f32,
    /// Bending damping [N·m·s].
    pub cb: f32,
    /// Padding to 16 bytes.
    pub pad: [f32; 2],
}
const _: () = assert!(size_of::<GpuBondConst>() == 48);
const _: () = assert!(offset_of!(GpuBondConst, kn) == 16);
const _: () = assert!(offset_of!(GpuBondConst, cb) == 36);

impl From<&BondConst> for GpuBondConst {
    fn from(k: &BondConst) -> Self {
        GpuBondConst {
            disc: (&k.disc).into(),
            kn: k.kn as f32,
            ks: k.ks as f32,
            cn: k.cn as f32,
            cs: k.cs as f32,
            ct: k.ct as f32,
            cb: k.cb as f32,
            pad: [0.0; 2],
        }
    }
}

/// `BondState` of `bond.wgsl` (f32, 32 bytes): each vec3 (16-byte aligned in WGSL) is
/// followed by the f32 that fills its slot, so the bytes are those of two vec4.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct GpuBondState {
    /// Shear force F̄s on particle B [N] (perpendicular to the bond axis).
    pub shear_force: [f32; 3],
    /// Normal force F̄n [N], positive in compression.
    pub normal_force: f32,
    /// Bending moment M̄s on particle B [N·m] (perpendicular to the bond axis).
    pub bending_moment: [f32; 3],
    /// Twisting moment M̄n on particle B [N·m] (about the bond axis).
    pub twist_moment: f32,
}
const _: () = assert!(size_of::<GpuBondState>() == 32);
const _: () = assert!(offset_of!(GpuBondState, normal_force) == 12);
const _: () = assert!(offset_of!(GpuBondState, bending_moment) == 16);
const _: () = assert!(offset_of!(GpuBondState, twist_moment) == 28);

impl From<&BondState> for GpuBondState {
    fn from(s: &BondState) -> Self {
        let v = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
        GpuBondState {
            shear_force: v(s.shear_force),
            normal_force: s.normal_force as f32,
            bending_moment: v(s.bending_moment),
            twist_moment: s.twist_moment as f32,
        }
    }
}

impl From<&GpuBondState> for BondState {
    fn from(s: &GpuBondState) -> Self {
        let v = |v: [f32; 3]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
        BondState {
            normal_force: s.normal_force as f64,
            shear_force: v(s.shear_force),
            twist_moment: s.twist_moment as f64,
            bending_moment: v(s.bending_moment),
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: the host's tags and failure codes are those of bond.wgsl, and a failure
    // code is FailureMode::index() + 1.
    use super::*;

    #[test]
    fn tags_and_codes_match_the_wgsl() {
        for (name, value) in [
            ("BOND_SEED", SEED),
            ("BOND_MOHR_COULOMB", MOHR_COULOMB),
            ("BOND_HOLDS", HOLDS),
            ("BOND_TENSION", failure_code(Some(FailureMode::Tension))),
            ("BOND_SHEAR", failure_code(Some(FailureMode::Shear))),
            (
                "BOND_COMPRESSION",
                failure_code(Some(FailureMode::Compression)),
            ),
            ("BOND_CRUSHING", failure_code(Some(FailureMode::Crushing))),
        ] {
            let line = format!("const {name}: u32 = {value}u;");
            assert!(WGSL.contains(&line), "bond.wgsl lacks `{line}`");
        }
    }

    #[test]
    fn failure_codes_round_trip() {
        assert_eq!(failure_mode(failure_code(None)), None);
        for m in FailureMode::ALL {
            assert_eq!(failure_code(Some(m)), m.index() as u32 + 1);
            assert_eq!(failure_mode(failure_code(Some(m))), Some(m));
        }
        assert_eq!(failure_mode(5), None);
    }
}
