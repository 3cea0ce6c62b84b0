//! Parallel bond (SPEC §2.2, seed §2.3.1b–c, eqs. 8–11): an elastic disc of radius
//! R̄ = λ·min(rA, rB) glued between two particles that carries tension/compression, shear,
//! bending and twist, integrated incrementally from the relative velocities, and breaks for
//! good when its peak tensile or shear stress reaches the bond strength.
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
}

/// Accumulated elastic load carried by an intact bond, in the current bond frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FailureMode {
    /// σmax ≥ σb, SPEC (10).
    Tension,
    /// τmax ≥ τb, SPEC (11).
    Shear,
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

    let (sigma, tau) = peak_stresses(disc, state);
    let tension_ratio = sigma / law.tensile_strength;
    let shear_ratio = tau / law.shear_strength;
    if tension_ratio >= 1.0 || shear_ratio >= 1.0 {
        return Err(if tension_ratio >= shear_ratio {
            FailureMode::Tension
        } else {
            FailureMode::Shear
        });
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
        let law = law();
        let k = BondConst::new(&law, R, R, 1.0, 1.0, 1.0, 1.0);
        let disc = BondDisc::new(1.0, R, R);
        let (a, b) = pair(vb, wb);
        let mut s = BondState::default();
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
