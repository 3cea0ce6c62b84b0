//! Crushing at the ice–structure interface (SPEC §2.4b).
//!
//! Ice pressed against a structure fails by crushing in a zone 0.15–0.2 h deep, finer than
//! any affordable particle, so the zone is modelled in the contact law instead of resolved:
//!
//! - the contact patch of a sphere of radius R pressed into a plane with overlap δ is the
//!   circle the plane cuts from it, A = π·(2Rδ − δ²), at most πR² ([`patch_area`]);
//! - the normal force is elastic until the patch pressure reaches the crushing pressure pc,
//!   then held there: Fn = min(Kn·δ + Cn·δ̇, pc·A) ([`crate::physics::contact::contact_force`]
//!   with the cap of [`CrushingLaw::normal_cap`]); friction stays Coulomb with μ·Fn;
//! - crushed ice leaves: while a contact is at its limit the particle loses the volume it is
//!   pushed into the wall, ΔV = A·max(δ̇, 0)·Δt ([`crushed_volume`]); its radius, mass and
//!   inertia follow ([`shrink`]), and below [`CrushingLaw::removal_fraction`] of its initial
//!   volume it is removed, its bonds ending in mode `crushing`.
//!
//! The work the wall does on a capped contact, pc·A·δ̇ per unit time, is exactly pc times the
//! crushed volume rate: the energy dissipated by crushing is pc·ΔV.
//!
//! pc is the ice's uniaxial compressive strength σc by default, or a process pressure–area
//! law pc = p0·(A_nom / 1 m²)^n over the nominal contact area A_nom = h × the width in
//! contact ([`CrushingLaw::pressure`]).

use std::f64::consts::PI;

/// Contact patch A = π·(2Rδ − δ²) of a sphere of radius `r` [m] with overlap `overlap` [m]
/// against a plane [m²]: 0 apart, πR² once the plane reaches the centre.
pub fn patch_area(r: f64, overlap: f64) -> f64 {
    if overlap <= 0.0 {
        return 0.0;
    }
    let d = overlap.min(r);
    PI * (2.0 * r * d - d * d)
}

/// Volume the wall crushes from a capped contact in one step, ΔV = A·max(δ̇, 0)·Δt [m³], for
/// a patch `area` [m²], an overlap rate `overlap_rate` [m/s] (> 0 while pressing in) and a
/// step `dt` [s].
pub fn crushed_volume(area: f64, overlap_rate: f64, dt: f64) -> f64 {
    area * overlap_rate.max(0.0) * dt
}

/// The crushing law of a model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrushingLaw {
    /// Crushing pressure p0 at a nominal area of 1 m² [Pa]; with `exponent` 0, pc itself.
    pub pressure: f64,
    /// Exponent n of the pressure–area law pc = p0·(A_nom/1 m²)^n [-] (0: constant pc).
    pub exponent: f64,
    /// Fraction of its initial volume below which a crushed particle is removed [-].
    pub removal_fraction: f64,
}

/// Nominal areas below this are taken as this in the pressure–area law [m²]: a contact that
/// has only just begun has a width near zero, and p0·A^n with n < 0 would be unbounded there.
pub const MIN_NOMINAL_AREA: f64 = 1e-4;

impl CrushingLaw {
    /// The crushing pressure pc [Pa] at a nominal contact area `nominal_area` [m²] (the ice
    /// thickness times the width in contact): p0·(A_nom/1 m²)^n, with A_nom at least
    /// [`MIN_NOMINAL_AREA`].
    pub fn pressure(&self, nominal_area: f64) -> f64 {
        if self.exponent == 0.0 {
            self.pressure
        } else {
            self.pressure * nominal_area.max(MIN_NOMINAL_AREA).powf(self.exponent)
        }
    }

    /// The largest normal force of a contact of patch `area` [m²] at crushing pressure
    /// `pc` [Pa]: pc·A [N].
    pub fn normal_cap(pc: f64, area: f64) -> f64 {
        pc * area
    }
}

/// A particle after losing `lost` [m³] of its sphere volume.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shrunk {
    /// New radius R = (3V/4π)^⅓ [m].
    pub radius: f64,
    /// Factor the mass, the represented volume and the buoyancy follow, V_new/V_old [-].
    pub scale: f64,
    /// Remaining fraction of the initial volume [-].
    pub remaining: f64,
    /// Whether the particle fell below the removal fraction and leaves the model.
    pub removed: bool,
}

/// The particle of radius `r` [m] holding `remaining` [-] of its initial volume after it lost
/// `lost` [m³] to crushing: its new radius, the factor its mass and volume follow, and
/// whether it is removed (below `removal_fraction` [-] of its initial volume). The initial
/// volume is V/remaining, so no initial radius needs to be kept.
pub fn shrink(r: f64, remaining: f64, lost: f64, removal_fraction: f64) -> Shrunk {
    let v = 4.0 / 3.0 * PI * r * r * r;
    let v_new = (v - lost).max(0.0);
    let scale = if v > 0.0 { v_new / v } else { 0.0 };
    let left = remaining * scale;
    Shrunk {
        radius: (3.0 * v_new / (4.0 * PI)).cbrt(),
        scale,
        remaining: left,
        removed: left < removal_fraction || v_new <= 0.0,
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: SPEC §2.4b. The patch is the plane's cut of the sphere, the swept volume
    // integrates to the spherical cap, shrinking keeps the volume balance and removes below
    // the stated fraction.
    use super::*;

    #[test]
    fn patch_area_is_the_circle_cut_from_the_sphere() {
        let r = 0.1;
        assert_eq!(patch_area(r, 0.0), 0.0);
        assert_eq!(patch_area(r, -1e-3), 0.0);
        // Cut at depth δ: circle of radius a with a² = R² − (R − δ)² = 2Rδ − δ².
        let d = 0.02;
        let a2 = r * r - (r - d) * (r - d);
        assert!((patch_area(r, d) - PI * a2).abs() < 1e-15);
        // At and past the centre the largest circle, πR².
        assert!((patch_area(r, r) - PI * r * r).abs() < 1e-15);
        assert!((patch_area(r, 1.5 * r) - PI * r * r).abs() < 1e-15);
    }

    #[test]
    fn swept_volume_integrates_to_the_spherical_cap() {
        // Pressing in at constant rate from 0 to δ sweeps ∫A dδ = πδ²(3R − δ)/3, the cap.
        let (r, rate, dt) = (0.05, 0.5, 1e-6);
        let steps = 40_000; // δ = 0.02 m
        let mut v = 0.0;
        for k in 0..steps {
            let d = (k as f64 + 0.5) * rate * dt;
            v += crushed_volume(patch_area(r, d), rate, dt);
        }
        let d = steps as f64 * rate * dt;
        let cap = PI * d * d * (3.0 * r - d) / 3.0;
        assert!((v - cap).abs() < 1e-9 * cap, "{v} vs {cap}");
        // Nothing is crushed while the particle backs off.
        assert_eq!(crushed_volume(0.01, -1.0, 1e-6), 0.0);
    }

    #[test]
    fn pressure_area_law() {
        let constant = CrushingLaw {
            pressure: 2e6,
            exponent: 0.0,
            removal_fraction: 0.1,
        };
        assert_eq!(constant.pressure(0.0), 2e6);
        assert_eq!(constant.pressure(5.0), 2e6);
        let process = CrushingLaw {
            exponent: -0.5,
            ..constant
        };
        // pc = p0·A^n: 4 m² halves it, 1 m² gives p0.
        assert!((process.pressure(1.0) - 2e6).abs() < 1e-9);
        assert!((process.pressure(4.0) - 1e6).abs() < 1e-9);
        // Bounded at vanishing contact.
        assert!((process.pressure(0.0) - 2e6 * MIN_NOMINAL_AREA.powf(-0.5)).abs() < 1e-6);
        assert_eq!(CrushingLaw::normal_cap(2e6, 0.01), 2e4);
    }

    #[test]
    fn shrinking_keeps_the_volume_balance_and_removes_below_the_fraction() {
        let r: f64 = 0.1;
        let v = 4.0 / 3.0 * PI * r.powi(3);
        let s = shrink(r, 1.0, 0.5 * v, 0.1);
        assert!((4.0 / 3.0 * PI * s.radius.powi(3) - 0.5 * v).abs() < 1e-15);
        assert!((s.scale - 0.5).abs() < 1e-12 && (s.remaining - 0.5).abs() < 1e-12);
        assert!(!s.removed);
        // A particle at half its volume losing 85 % of what it has keeps 7.5 %: removed.
        let s2 = shrink(s.radius, s.remaining, 0.85 * 0.5 * v, 0.1);
        assert!((s2.remaining - 0.075).abs() < 1e-12);
        assert!(s2.removed);
        // Losing more than it has: removed, nothing negative.
        let s3 = shrink(r, 1.0, 2.0 * v, 0.0);
        assert!(s3.removed && s3.radius == 0.0 && s3.scale == 0.0);
    }
}
