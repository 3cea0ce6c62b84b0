//! Parallel bond (SPEC §2.2, seed §2.3.1b–c, eqs. 8–11): an elastic disc of radius
//! R̄ = λ·min(rA, rB) glued between two particles that carries tension/compression, shear,
//! bending and twist, integrated incrementally from the relative velocities, and breaks for
//! good when its peak stress reaches the bond strength.
//!
//! Failure criteria ([`BondFailure`], SPEC §2.2 and §2.2b, `[element] failure`):
//! - `Seed`: SPEC (10) tension σmax ≥ σb and (11) shear τmax ≥ τb, nothing else. Compression
//!   never breaks a bond (the seed program's model).
//! - `MohrCoulomb`: SPEC (10) tension as above; (11a) Mohr–Coulomb shear
//!   τmax ≥ τb + tan φb·max(0, σn) with σn = F̄n/A the mean compressive stress on the disc
//!   (compression strengthens the bond in shear, as friction does in a crack); (11b) a
//!   compressive limit σmin = F̄n/A + |M̄s|·R̄/I ≥ σcb, the peak compressive stress on the
//!   disc, which breaks the bond in mode `Compression` (local crushing).
//!
//! When several criteria are met in one step, the mode is the one with the largest ratio of
//! stress to strength. The criteria are pure functions of the bond state
//! ([`failure_check`]) so that the GPU backend can mirror them.
//!
//! Stiffness per unit disc area: k̄n = E/(rA + rB) [Pa/m] (normal) and k̄s = (Ks/Kn)·k̄n
//! (shear). The disc's axial stiffness k̄n·A is then E·A/L with L the centre distance, and for
//! λ = 1 between equal spheres it equals the contact stiffness Kn of [`super::contact`].
//!
//! Sign convention (SPEC 10): the normal force F̄n is positive in compression, so a bond in
//! tension has F̄n < 0 and σmax = −F̄n/A + |M̄s|·R̄/I is positive.
//!
//! Damping: a viscous term of damping ratio ζb acts on the relative velocities so that a
//! bonded sheet does not ring forever; it is part of the force on the particles but not of
//! the elastic bond load that the failure criterion reads (a fast but small motion should not
//! break ice through its dashpot).

use super::contact::{Body, PairLoad};
use glam::DVec3;
use std::f64::consts::PI;

/// Material of the bonds of one ice body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondLaw {
    /// Elastic modulus E [Pa].
    pub youngs_modulus: f64,
    /// k̄s/k̄n [-].
    pub stiffness_ratio: f64,
    /// Bond radius multiplier λ [-].
    pub radius_multiplier: f64,
    /// Tensile strength σb [Pa].
    pub tensile_strength: f64,
    /// Shear strength τb [Pa].
    pub shear_strength: f64,
    /// Damping ratio ζb of the bond springs [-].
    pub damping_ratio: f64,
    /// Which failure criteria apply.
    pub failure: BondFailure,
}

/// The failure criteria of a bond (SPEC §2.2b). Plain data, so a GPU kernel can take it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BondFailure {
    /// SPEC (10)–(11) only: tension and shear, compression never breaks a bond.
    Seed,
    /// SPEC (10), (11a), (11b): tension, Mohr–Coulomb shear and a compressive limit.
    MohrCoulomb {
        /// tan φb, the friction coefficient of the bond's shear strength [-].
        friction: f64,
        /// Compressive strength σcb of the disc [Pa].
        compressive_strength: f64,
    },
}

/// Accumulated elastic load carried by an intact bond, in the current bond frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BondState {
    /// Normal force F̄n [N], positive in compression.
    pub normal_force: f64,
    /// Shear force F̄s on particle B [N] (perpendicular to the bond axis).
    pub shear_force: DVec3,
    /// Twisting moment M̄n on particle B [N·m] (about the bond axis).
    pub twist_moment: f64,
    /// Bending moment M̄s on particle B [N·m] (perpendicular to the bond axis).
    pub bending_moment: DVec3,
}

/// How a bond failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum FailureMode {
    /// σmax ≥ σb, SPEC (10).
    Tension,
    /// τmax ≥ τb, SPEC (11), or the Mohr–Coulomb limit of SPEC (11a).
    Shear,
    /// σmin ≥ σcb, SPEC (11b).
    Compression,
    /// One of its particles was crushed away at the structure, SPEC §2.4b.
    Crushing,
}

/// Failure modes, the length of the per-mode counters [-].
pub const MODES: usize = 4;

impl FailureMode {
    /// Every mode, in the order of the per-mode counters (`broken_by_mode`).
    pub const ALL: [FailureMode; MODES] = [
        FailureMode::Tension,
        FailureMode::Shear,
        FailureMode::Compression,
        FailureMode::Crushing,
    ];

    /// Index of the mode in the per-mode counters.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name written in `bond_breaks.csv` and used in column names (`broken_<name>`).
    pub fn name(self) -> &'static str {
        match self {
            FailureMode::Tension => "tension",
            FailureMode::Shear => "shear",
            FailureMode::Compression => "compression",
            FailureMode::Crushing => "crushing",
        }
    }
}

/// Geometry of a bond disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondDisc {
    /// Disc radius R̄ [m].
    pub radius: f64,
    /// Area A = π·R̄² [m²].
    pub area: f64,
    /// Second moment of area I = π·R̄⁴/4 [m⁴].
    pub inertia: f64,
    /// Polar moment J = π·R̄⁴/2 [m⁴].
    pub polar: f64,
}

impl BondDisc {
    /// The disc between spheres of radii `ra`, `rb` [m]: R̄ = λ·min(rA, rB).
    pub fn new(radius_multiplier: f64, ra: f64, rb: f64) -> Self {
        let r = radius_multiplier * ra.min(rb);
        let r2 = r * r;
        BondDisc {
            radius: r,
            area: PI * r2,
            inertia: 0.25 * PI * r2 * r2,
            polar: 0.5 * PI * r2 * r2,
        }
    }
}

/// Peak stresses of a bond: (σmax, τmax) [Pa], SPEC (10) and (11).
pub fn peak_stresses(disc: &BondDisc, s: &BondState) -> (f64, f64) {
    // SPEC (10): σmax = −F̄n/A + |M̄s|·R̄/I
    let sigma =
        -s.normal_force / disc.area + s.bending_moment.length() * disc.radius / disc.inertia;
    // SPEC (11): τmax = |F̄s|/A + |M̄n|·R̄/J
    let tau = s.shear_force.length() / disc.area + s.twist_moment.abs() * disc.radius / disc.polar;
    (sigma, tau)
}

/// Peak compressive stress of a bond σmin [Pa], SPEC (11b): the mean compressive stress plus
/// the bending stress, positive in compression.
pub fn peak_compressive_stress(disc: &BondDisc, s: &BondState) -> f64 {
    // SPEC (11b): σmin = F̄n/A + |M̄s|·R̄/I
    s.normal_force / disc.area + s.bending_moment.length() * disc.radius / disc.inertia
}

/// The failure mode of a bond in state `s`, or `None` while it holds: the criterion with the
/// largest stress/strength ratio among those reached (ratio ≥ 1).
#[inline]
pub fn failure_check(law: &BondLaw, disc: &BondDisc, s: &BondState) -> Option<FailureMode> {
    let (sigma, tau) = peak_stresses(disc, s);
    // SPEC (10)
    let tension = sigma / law.tensile_strength;
    let (shear, compression) = match law.failure {
        // SPEC (11)
        BondFailure::Seed => (tau / law.shear_strength, 0.0),
        BondFailure::MohrCoulomb {
            friction,
            compressive_strength,
        } => {
            // SPEC (11a): τb' = τb + tan φb·max(0, σn), σn = F̄n/A
            let sigma_n = (s.normal_force / disc.area).max(0.0);
            let shear = tau / (law.shear_strength + friction * sigma_n);
            // SPEC (11b): σmin ≥ σcb
            let compression = peak_compressive_stress(disc, s) / compressive_strength;
            (shear, compression)
        }
    };
    let worst = tension.max(shear).max(compression);
    if worst.is_nan() || worst < 1.0 {
        // NaN stresses never break a bond here; the engine's stability check reports them.
        return None;
    }
    Some(if worst == tension {
        FailureMode::Tension
    } else if worst == shear {
        FailureMode::Shear
    } else {
        FailureMode::Compression
    })
}

/// Normal stiffness of the disc k̄n·A [N/m] between spheres of radii `ra`, `rb` [m].
pub fn axial_stiffness(law: &BondLaw, ra: f64, rb: f64) -> f64 {
    law.youngs_modulus / (ra + rb) * BondDisc::new(law.radius_multiplier, ra, rb).area
}

/// Per-bond constants that depend only on the two particles' sizes and masses: the disc,
/// the stiffnesses per unit area and the four damping coefficients. Monodisperse ice has one
/// of these for all its bonds, so the hot loop does no square roots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondConst {
    /// The disc geometry.
    pub disc: BondDisc,
    /// Normal stiffness per unit area k̄n = E/(rA + rB) [Pa/m].
    pub kn: f64,
    /// Shear stiffness per unit area k̄s [Pa/m].
    pub ks: f64,
    /// Normal damping [N·s/m].
    pub cn: f64,
    /// Shear damping [N·s/m].
    pub cs: f64,
    /// Twist damping [N·m·s].
    pub ct: f64,
    /// Bending damping [N·m·s].
    pub cb: f64,
}

impl BondConst {
    /// Constants of a bond between particles of radii `ra`, `rb` [m], masses `ma`, `mb` [kg]
    /// and moments of inertia `ia`, `ib` [kg·m²].
    pub fn new(law: &BondLaw, ra: f64, rb: f64, ma: f64, mb: f64, ia: f64, ib: f64) -> Self {
        let disc = BondDisc::new(law.radius_multiplier, ra, rb);
        let kn = law.youngs_modulus / (ra + rb);
        let ks = law.stiffness_ratio * kn;
        let m = ma * mb / (ma + mb);
        let i = ia * ib / (ia + ib);
        // Viscous damping of ratio ζ on each of the four springs: c = 2ζ·√(m_red·k).
        let z2 = 2.0 * law.damping_ratio;
        BondConst {
            disc,
            kn,
            ks,
            cn: z2 * (m * kn * disc.area).sqrt(),
            cs: z2 * (m * ks * disc.area).sqrt(),
            ct: z2 * (i * ks * disc.polar).sqrt(),
            cb: z2 * (i * kn * disc.inertia).sqrt(),
        }
    }
}

/// Advances a bond by one step and returns its load on both particles, or the failure mode
/// if the elastic load reaches the strength (the bond then carries nothing from this step
/// on). `a`, `b` are the particles at the start of the step; increments use their relative
/// velocities over `dt` [s].
#[inline]
pub fn update_bond(
    law: &BondLaw,
    k: &BondConst,
    state: &mut BondState,
    a: &Body,
    b: &Body,
    dt: f64,
) -> Result<PairLoad, FailureMode> {
    let d = b.x - a.x;
    let dist = d.length();
    let n = if dist > 0.0 { d / dist } else { DVec3::Z };
    let disc = &k.disc;

    // Contact point on the axis, splitting the gap in proportion to the radii.
    let la = dist * a.r / (a.r + b.r);
    let lb = dist - la;
    // Velocity of B's material point at the disc relative to A's.
    let v_rel = (b.v + b.w.cross(-lb * n)) - (a.v + a.w.cross(la * n));
    let vn = v_rel.dot(n); // > 0 while separating
    let vt = v_rel - vn * n;
    let w_rel = b.w - a.w;
    let wn = w_rel.dot(n);
    let wt = w_rel - wn * n;

    // Keep the stored shear and bending vectors in the plane of the disc as it turns.
    let rotate = |v: DVec3| {
        let len = v.length();
        let p = v - v.dot(n) * n;
        let pl = p.length();
        if pl > 0.0 {
            p * (len / pl)
        } else {
            p
        }
    };
    state.shear_force = rotate(state.shear_force);
    state.bending_moment = rotate(state.bending_moment);

    // Incremental elastic update (seed §2.3.1b): ΔF̄n = −k̄n·A·Δun, ΔF̄s = −k̄s·A·Δus,
    // ΔM̄n = −k̄s·J·Δθn, ΔM̄s = −k̄n·I·Δθs (loads on B).
    state.normal_force -= k.kn * disc.area * vn * dt;
    state.shear_force -= k.ks * disc.area * vt * dt;
    state.twist_moment -= k.ks * disc.polar * wn * dt;
    state.bending_moment -= k.kn * disc.inertia * wt * dt;

    if let Some(mode) = failure_check(law, disc, state) {
        return Err(mode);
    }

    // Load on B: F̄n pushes B away from A along +n when positive (compression).
    let force_b = state.normal_force * n + state.shear_force - k.cn * vn * n - k.cs * vt;
    let moment_b = state.twist_moment * n + state.bending_moment - k.ct * wn * n - k.cb * wt;
    let torque_b = moment_b + (-lb * n).cross(force_b);
    let torque_a = -moment_b + (la * n).cross(-force_b);
    Ok(PairLoad {
        force_a: -force_b,
        torque_a,
        torque_b,
    })
}

#[cfg(test)]
mod tests {
    // Rule pinned: a parallel bond is linear elastic until it breaks exactly at σb (tension,
    // bending per SPEC 10) or τb (shear, twist per SPEC 11), and records which mode broke it.
    use super::*;

    const R: f64 = 0.05;

    fn law() -> BondLaw {
        BondLaw {
            youngs_modulus: 1e9,
            stiffness_ratio: 0.5,
            radius_multiplier: 1.0,
            tensile_strength: 0.6e6,
            shear_strength: 1.2e6,
            damping_ratio: 0.0,
            failure: BondFailure::Seed,
        }
    }

    fn mohr_coulomb(friction: f64, compressive_strength: f64) -> BondLaw {
        BondLaw {
            failure: BondFailure::MohrCoulomb {
                friction,
                compressive_strength,
            },
            ..law()
        }
    }

    fn pair(vb: DVec3, wb: DVec3) -> (Body, Body) {
        let a = Body {
            x: DVec3::ZERO,
            v: DVec3::ZERO,
            w: DVec3::ZERO,
            r: R,
        };
        let b = Body {
            x: DVec3::new(2.0 * R, 0.0, 0.0),
            v: vb,
            w: wb,
            r: R,
        };
        (a, b)
    }

    /// Drives particle B at a constant velocity/spin relative to a fixed A until the bond
    /// breaks; returns the largest elastic stresses seen before the break and the mode.
    fn drive(vb: DVec3, wb: DVec3) -> (f64, f64, BondState, FailureMode) {
        drive_with(&law(), BondState::default(), vb, wb)
    }

    /// As [`drive`] with a given law and initial state.
    fn drive_with(
        law: &BondLaw,
        initial: BondState,
        vb: DVec3,
        wb: DVec3,
    ) -> (f64, f64, BondState, FailureMode) {
        let law = *law;
        let k = BondConst::new(&law, R, R, 1.0, 1.0, 1.0, 1.0);
        let disc = BondDisc::new(1.0, R, R);
        let (a, b) = pair(vb, wb);
        let mut s = initial;
        let dt = 1e-7;
        let (mut smax, mut tmax) = (0.0f64, 0.0f64);
        let mut last = s;
        for _ in 0..10_000_000 {
            match update_bond(&law, &k, &mut s, &a, &b, dt) {
                Ok(_) => {
                    let (sg, t) = peak_stresses(&disc, &s);
                    smax = smax.max(sg);
                    tmax = tmax.max(t);
                    last = s;
                }
                // Small motions: the geometry stays fixed, the increments come from velocities.
                Err(mode) => return (smax, tmax, last, mode),
            }
        }
        panic!("bond never broke");
    }

    #[test]
    fn breaks_at_tensile_strength_in_pure_tension() {
        let (sigma, _, s, mode) = drive(DVec3::new(1e-3, 0.0, 0.0), DVec3::ZERO);
        assert_eq!(mode, FailureMode::Tension);
        assert!((sigma - 0.6e6).abs() / 0.6e6 < 0.01, "σ at break {sigma}");
        // The load was pure tension.
        assert!(s.normal_force < 0.0 && s.shear_force.length() == 0.0);
    }

    #[test]
    fn breaks_at_shear_strength_in_pure_shear() {
        let (_, tau, s, mode) = drive(DVec3::new(0.0, 1e-3, 0.0), DVec3::ZERO);
        assert_eq!(mode, FailureMode::Shear);
        assert!((tau - 1.2e6).abs() / 1.2e6 < 0.01, "τ at break {tau}");
        assert_eq!(s.normal_force, 0.0);
    }

    #[test]
    fn breaks_at_shear_strength_in_pure_twist() {
        let (_, tau, s, mode) = drive(DVec3::ZERO, DVec3::new(1e-1, 0.0, 0.0));
        assert_eq!(mode, FailureMode::Shear);
        assert!((tau - 1.2e6).abs() / 1.2e6 < 0.01, "τ at break {tau}");
        // SPEC (11) for pure twist: τ = |M̄n|·R̄/J.
        let disc = BondDisc::new(1.0, R, R);
        assert!((s.twist_moment.abs() * R / disc.polar - tau).abs() < 1e-6 * tau);
    }

    #[test]
    fn bending_breaks_in_tension_per_spec_10() {
        let (sigma, _, s, mode) = drive(DVec3::ZERO, DVec3::new(0.0, 1e-1, 0.0));
        assert_eq!(mode, FailureMode::Tension);
        let disc = BondDisc::new(1.0, R, R);
        // Pure bending: σmax = |M̄s|·R̄/I reaches σb.
        let from_moment = s.bending_moment.length() * R / disc.inertia;
        assert!((from_moment - sigma).abs() < 1e-6 * sigma);
        assert!((sigma - 0.6e6).abs() / 0.6e6 < 0.01, "σ at break {sigma}");
    }

    #[test]
    fn compression_does_not_break_a_bond() {
        let law = law();
        let k = BondConst::new(&law, R, R, 1.0, 1.0, 1.0, 1.0);
        let (a, b) = pair(DVec3::new(-1.0, 0.0, 0.0), DVec3::ZERO);
        let mut s = BondState::default();
        for _ in 0..10_000 {
            assert!(update_bond(&law, &k, &mut s, &a, &b, 1e-6).is_ok());
        }
        assert!(s.normal_force > 0.0);
    }

    #[test]
    fn mohr_coulomb_breaks_in_compression_at_its_compressive_strength() {
        let law = mohr_coulomb(0.5, 3e6);
        let (_, _, s, mode) = drive_with(
            &law,
            BondState::default(),
            DVec3::new(-1e-3, 0.0, 0.0),
            DVec3::ZERO,
        );
        assert_eq!(mode, FailureMode::Compression);
        let disc = BondDisc::new(1.0, R, R);
        let sigma_min = peak_compressive_stress(&disc, &s);
        // SPEC (11b) in pure compression: σmin = F̄n/A reaches σcb.
        assert!(
            (sigma_min - 3e6).abs() / 3e6 < 0.01,
            "σmin at break {sigma_min}"
        );
        assert!((s.normal_force / disc.area - sigma_min).abs() < 1e-6 * sigma_min);
    }

    #[test]
    fn mohr_coulomb_shear_strength_grows_with_compression() {
        let disc = BondDisc::new(1.0, R, R);
        for sigma_n in [0.0, 0.5e6, 1.0e6, 2.0e6] {
            let law = mohr_coulomb(0.5, 3e6);
            let pre = BondState {
                normal_force: sigma_n * disc.area,
                ..BondState::default()
            };
            let (_, tau, _, mode) = drive_with(&law, pre, DVec3::new(0.0, 1e-3, 0.0), DVec3::ZERO);
            assert_eq!(mode, FailureMode::Shear);
            // SPEC (11a): τb' = τb + tan φb·σn.
            let expected = 1.2e6 + 0.5 * sigma_n;
            assert!(
                (tau - expected).abs() / expected < 0.01,
                "σn {sigma_n}: τ {tau}"
            );
        }
    }

    #[test]
    fn mohr_coulomb_gives_no_shear_bonus_in_tension() {
        let disc = BondDisc::new(1.0, R, R);
        let law = mohr_coulomb(0.8, 3e6);
        // A tensile pre-load of half σb: the shear strength stays τb.
        let pre = BondState {
            normal_force: -0.3e6 * disc.area,
            ..BondState::default()
        };
        let (_, tau, _, mode) = drive_with(&law, pre, DVec3::new(0.0, 1e-3, 0.0), DVec3::ZERO);
        assert_eq!(mode, FailureMode::Shear);
        assert!((tau - 1.2e6).abs() / 1.2e6 < 0.01, "τ {tau}");
    }

    #[test]
    fn mohr_coulomb_bending_breaks_in_tension_first_when_sigma_b_is_lower() {
        // Pure bending loads one edge in tension and the other in compression equally:
        // σb = 0.6 MPa < σcb = 3 MPa, so tension wins.
        let law = mohr_coulomb(0.5, 3e6);
        let (sigma, _, _, mode) = drive_with(
            &law,
            BondState::default(),
            DVec3::ZERO,
            DVec3::new(0.0, 1e-1, 0.0),
        );
        assert_eq!(mode, FailureMode::Tension);
        assert!((sigma - 0.6e6).abs() / 0.6e6 < 0.01);
        // With σcb below σb, the compressed edge fails first.
        let weak = BondLaw {
            tensile_strength: 5e6,
            ..mohr_coulomb(0.5, 1e6)
        };
        let (_, _, s, mode) = drive_with(
            &weak,
            BondState::default(),
            DVec3::ZERO,
            DVec3::new(0.0, 1e-1, 0.0),
        );
        assert_eq!(mode, FailureMode::Compression);
        let disc = BondDisc::new(1.0, R, R);
        assert!((peak_compressive_stress(&disc, &s) - 1e6).abs() / 1e6 < 0.01);
    }

    #[test]
    fn failure_check_names_the_largest_ratio_and_ignores_nan() {
        let disc = BondDisc::new(1.0, R, R);
        let law = mohr_coulomb(0.0, 3e6);
        let s = BondState {
            normal_force: -0.61e6 * disc.area,
            shear_force: DVec3::new(0.0, 1.3e6 * disc.area, 0.0),
            ..BondState::default()
        };
        // Tension 0.61/0.6 = 1.017, shear 1.3/1.2 = 1.083: shear.
        assert_eq!(failure_check(&law, &disc, &s), Some(FailureMode::Shear));
        let nan = BondState {
            normal_force: f64::NAN,
            ..BondState::default()
        };
        assert_eq!(failure_check(&law, &disc, &nan), None);
        assert_eq!(failure_check(&law, &disc, &BondState::default()), None);
    }

    #[test]
    fn axial_stiffness_equals_e_a_over_l() {
        let law = law();
        let k = BondConst::new(&law, R, R, 1.0, 1.0, 1.0, 1.0);
        let (a, b) = pair(DVec3::new(1e-3, 0.0, 0.0), DVec3::ZERO);
        let mut s = BondState::default();
        let load = update_bond(&law, &k, &mut s, &a, &b, 1e-3).unwrap();
        // Stretch of 1e-6 m: F = E·πR²/(2R)·δ pulls A towards B (+x).
        let expected = 1e9 * PI * R * R / (2.0 * R) * 1e-6;
        assert!((load.force_a.x - expected).abs() < 1e-9 * expected);
        assert!((axial_stiffness(&law, R, R) * 1e-6 - expected).abs() < 1e-9 * expected);
    }

    #[test]
    fn loads_balance_forces_and_angular_momentum() {
        let law = BondLaw {
            damping_ratio: 0.3,
            ..law()
        };
        let a = Body {
            x: DVec3::new(0.1, 0.2, 0.3),
            v: DVec3::new(0.1, -0.2, 0.05),
            w: DVec3::new(1.0, 2.0, -1.0),
            r: R,
        };
        let b = Body {
            x: a.x + DVec3::new(0.06, 0.07, 0.02),
            v: DVec3::ZERO,
            w: DVec3::new(-3.0, 0.5, 0.0),
            r: 0.9 * R,
        };
        let mut s = BondState {
            normal_force: 10.0,
            shear_force: DVec3::new(0.0, 3.0, -1.0),
            twist_moment: 0.1,
            bending_moment: DVec3::new(0.2, 0.0, 0.1),
        };
        let k = BondConst::new(&law, a.r, b.r, 0.3, 0.4, 1e-3, 2e-3);
        let l = update_bond(&law, &k, &mut s, &a, &b, 1e-4).unwrap();
        let total = a.x.cross(l.force_a) + b.x.cross(-l.force_a) + l.torque_a + l.torque_b;
        assert!(
            total.length() < 1e-9 * (1.0 + l.force_a.length()),
            "{total}"
        );
    }
}
