//! Linear spring–dashpot contact with Coulomb friction (SPEC §2.1, seed §2.3.1a, eqs. 1–7).
//!
//! The normal force is a linear spring plus a viscous dashpot on the overlap rate; the
//! tangential force is a history spring capped by Coulomb friction. The same law serves
//! particle–particle and particle–structure contacts: only the stiffness and the effective
//! mass differ (see [`ContactParams::wall`]).
//!
//! Per-particle stiffness: k = E·π·r/2, the axial stiffness E·A/L of a cylinder of the
//! sphere's cross-section A = π·r² and length L = 2·r. Two equal spheres then touch with
//! Kn = k (SPEC 4), which equals the normal stiffness of a parallel bond of radius r between
//! them ([`super::bond`]): a contact and an intact bond of λ = 1 are equally stiff in
//! compression, so breaking a bond does not change the sheet's compressive stiffness, and Kn
//! scales with r as the emergent modulus of a lattice requires (stiffness ∝ E·size).

use glam::DVec3;
use std::f64::consts::PI;

/// Per-particle normal stiffness k = E·π·r/2 [N/m] (module docs explain the choice).
pub fn particle_stiffness(youngs_modulus: f64, radius: f64) -> f64 {
    0.5 * PI * youngs_modulus * radius
}

/// Effective normal stiffness of a pair, SPEC (4): Kn = 2·kA·kB/(kA + kB) [N/m].
pub fn pair_stiffness(ka: f64, kb: f64) -> f64 {
    2.0 * ka * kb / (ka + kb)
}

/// Effective mass of a pair, M = 2·mA·mB/(mA + mB) [kg] (SPEC 5); the particle mass when
/// both are equal, twice the particle mass against a rigid wall (mB → ∞).
pub fn pair_mass(ma: f64, mb: f64) -> f64 {
    if mb.is_infinite() {
        2.0 * ma
    } else if ma.is_infinite() {
        2.0 * mb
    } else {
        2.0 * ma * mb / (ma + mb)
    }
}

/// Dimensionless normal damping ζn = −ln e / √(π² + ln² e) [-], SPEC (6).
pub fn damping_ratio(restitution: f64) -> f64 {
    if restitution >= 1.0 {
        return 0.0;
    }
    let l = restitution.ln();
    -l / (PI * PI + l * l).sqrt()
}

/// Normal damping coefficient Cn = ζn·√(2·M·Kn) [N·s/m], SPEC (5).
pub fn normal_damping(zeta: f64, pair_mass: f64, kn: f64) -> f64 {
    zeta * (2.0 * pair_mass * kn).sqrt()
}

/// Binary contact time Tbc = π / √((2·Kn/M)(1 − ζn²)) [s], SPEC (7).
pub fn contact_time(kn: f64, pair_mass: f64, zeta: f64) -> f64 {
    PI / ((2.0 * kn / pair_mass) * (1.0 - zeta * zeta)).sqrt()
}

/// Parameters of one contact: stiffnesses, damping and friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Normal stiffness Kn [N/m].
    pub kn: f64,
    /// Normal damping Cn [N·s/m].
    pub cn: f64,
    /// Tangential stiffness Ks [N/m] (Ks = 0.5·Kn by default).
    pub ks: f64,
    /// Tangential damping Cs [N·s/m] (0 by default, as in the seed).
    pub cs: f64,
    /// Coulomb friction coefficient μ [-].
    pub friction: f64,
    /// Rolling resistance arm μr·R* [m]: the largest rolling torque per unit normal force
    /// (0: none).
    pub rolling: f64,
    /// Reduced moment of inertia of the pair I* = IA·IB/(IA + IB) [kg·m²], for the step limit
    /// of the rolling torque.
    pub rolling_inertia: f64,
}

impl ContactParams {
    /// Contact between two particles of stiffness `ka`, `kb` [N/m] and mass `ma`, `mb` [kg].
    pub fn pair(
        ka: f64,
        kb: f64,
        ma: f64,
        mb: f64,
        restitution: f64,
        stiffness_ratio: f64,
        friction: f64,
    ) -> Self {
        let kn = pair_stiffness(ka, kb);
        let cn = normal_damping(damping_ratio(restitution), pair_mass(ma, mb), kn);
        ContactParams {
            kn,
            cn,
            ks: stiffness_ratio * kn,
            cs: 0.0,
            friction,
            rolling: 0.0,
            rolling_inertia: 0.0,
        }
    }

    /// The same contact with rolling resistance of coefficient `mu_r` [-] between spheres of
    /// radii `ra`, `rb` [m] and moments of inertia `ia`, `ib` [kg·m²] (see [`rolling_torque`]).
    pub fn with_rolling(self, mu_r: f64, ra: f64, rb: f64, ia: f64, ib: f64) -> Self {
        // Contact parameters are made per candidate pair every step: skip the divisions when
        // there is no rolling resistance (the default).
        if mu_r == 0.0 {
            return self;
        }
        ContactParams {
            rolling: mu_r * ra * rb / (ra + rb),
            rolling_inertia: ia * ib / (ia + ib),
            ..self
        }
    }

    /// The same particle–structure contact with rolling resistance of coefficient `mu_r` [-]
    /// for a sphere of radius `r` [m] and moment of inertia `i` [kg·m²] on the structure: the
    /// wall's radius and inertia are infinite, so R* = r and I* = i (see [`rolling_torque`]).
    pub fn with_wall_rolling(self, mu_r: f64, r: f64, i: f64) -> Self {
        if mu_r == 0.0 {
            return self;
        }
        ContactParams {
            rolling: mu_r * r,
            rolling_inertia: i,
            ..self
        }
    }

    /// Contact of a particle (stiffness `k` [N/m], mass `m` [kg]) with a rigid structure:
    /// the structure counts as a particle of the same stiffness (so Kn = k by SPEC 4) and of
    /// infinite mass (so M = 2·m and a head-on impact returns the structure restitution).
    pub fn wall(k: f64, m: f64, restitution: f64, stiffness_ratio: f64, friction: f64) -> Self {
        Self::pair(
            k,
            k,
            m,
            f64::INFINITY,
            restitution,
            stiffness_ratio,
            friction,
        )
    }
}

/// Force on body A of a contact [N], given the unit normal `n` from A to B, the overlap
/// `overlap` [m] (> 0 when touching), the velocity of A's contact point relative to B's
/// `v_rel` [m/s], and the tangential spring `spring` [m] (updated in place; the history of
/// the tangential displacement). Body B receives the opposite force.
///
/// SPEC (1): Fn = Kn·xn + Cn·ẋn (repulsive magnitude, ẋn = rate of overlap growth; the
/// dashpot may pull at the end of a contact, which is what makes the restitution exact);
/// SPEC (2): Fs* = −Ks·xs − Cs·ẋs; SPEC (3): |Fs| ≤ μ·max(Fn, 0), with the spring reset to
/// the slip value when the cap acts so that it does not store more than friction allows.
pub fn contact_force(
    p: &ContactParams,
    n: DVec3,
    overlap: f64,
    v_rel: DVec3,
    spring: &mut DVec3,
    dt: f64,
) -> DVec3 {
    contact_force_capped(p, n, overlap, v_rel, spring, dt, f64::INFINITY).0
}

/// [`contact_force`] with the normal force held at most `cap` [N] (SPEC §2.4b: the crushing
/// limit pc·A of [`super::crushing`]): Fn = min(Kn·xn + Cn·ẋn, cap), friction capped by
/// μ·Fn of the held force. Returns the force on A and whether the cap acted.
pub fn contact_force_capped(
    p: &ContactParams,
    n: DVec3,
    overlap: f64,
    v_rel: DVec3,
    spring: &mut DVec3,
    dt: f64,
    cap: f64,
) -> (DVec3, bool) {
    let vn = v_rel.dot(n); // > 0 while approaching
    let elastic = p.kn * overlap + p.cn * vn;
    let capped = elastic > cap;
    let fn_mag = if capped { cap } else { elastic };
    let vt = v_rel - vn * n;
    // Rotate the stored spring into the current tangent plane, keeping its length, so that it
    // follows the contact frame as the pair rolls (SPEC §2.1: "rotated with the contact plane").
    let old_len = spring.length();
    let mut s = *spring - spring.dot(n) * n;
    let new_len = s.length();
    if new_len > 0.0 {
        s *= old_len / new_len;
    }
    s += vt * dt;
    let mut fs = -p.ks * s - p.cs * vt;
    let slip = p.friction * fn_mag.max(0.0);
    let fs_len = fs.length();
    if fs_len > slip {
        fs *= if fs_len > 0.0 { slip / fs_len } else { 0.0 };
        s = if p.ks > 0.0 {
            -(fs + p.cs * vt) / p.ks
        } else {
            DVec3::ZERO
        };
    }
    *spring = s;
    (-fn_mag * n + fs, capped)
}

/// Rolling resistance torque on body A [N·m] (constant directional torque, model A of Ai,
/// Chen, Rotter & Ooi 2011, "Assessment of rolling resistance models in discrete element
/// simulations", Powder Technol. 206): Mr = −μr·R*·Fn·ω̂r with R* = rA·rB/(rA + rB), Fn the
/// normal force and ωr = ωA − ωB less its component about the normal (twist is not rolling).
/// Its size is capped at I*·|ωr|/Δt so that within one step it can stop the relative rolling
/// but not reverse it (the torque of the plain model flips sign every step at rest). Body B
/// receives the opposite torque. Broken ice is angular and interlocks; bare spheres roll past
/// each other with almost no resistance, which lets crushed ice flow away too easily.
pub fn rolling_torque(
    p: &ContactParams,
    n: DVec3,
    normal_force: f64,
    w_rel: DVec3,
    dt: f64,
) -> DVec3 {
    if p.rolling <= 0.0 || normal_force <= 0.0 {
        return DVec3::ZERO;
    }
    let wr = w_rel - w_rel.dot(n) * n;
    let speed = wr.length();
    if speed == 0.0 {
        return DVec3::ZERO;
    }
    let size = (p.rolling * normal_force).min(p.rolling_inertia * speed / dt);
    -size / speed * wr
}

/// Load of a particle pair on both bodies: force on A (B gets the opposite) and torques on A
/// and on B about their centres.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairLoad {
    /// Force on particle A [N]; particle B receives −force_a.
    pub force_a: DVec3,
    /// Torque on particle A [N·m].
    pub torque_a: DVec3,
    /// Torque on particle B [N·m].
    pub torque_b: DVec3,
}

/// State of one sphere for a pair computation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// Centre position [m].
    pub x: DVec3,
    /// Velocity [m/s].
    pub v: DVec3,
    /// Angular velocity [rad/s].
    pub w: DVec3,
    /// Radius [m].
    pub r: f64,
}

/// Sphere–sphere contact load, or `None` when the spheres do not overlap. `spring` is the
/// pair's tangential history [m].
pub fn sphere_contact(
    p: &ContactParams,
    a: &Body,
    b: &Body,
    spring: &mut DVec3,
    dt: f64,
) -> Option<PairLoad> {
    let d = b.x - a.x;
    let dist = d.length();
    let overlap = a.r + b.r - dist;
    if overlap <= 0.0 || dist <= 0.0 {
        return None;
    }
    let n = d / dist;
    // Lever arms from each centre to the contact point, in the middle of the overlap.
    let la = a.r - 0.5 * overlap;
    let lb = b.r - 0.5 * overlap;
    let va = a.v + a.w.cross(la * n);
    let vb = b.v + b.w.cross(-lb * n);
    let f = contact_force(p, n, overlap, va - vb, spring, dt);
    // f = −Fn·n + Fs with n from A to B.
    let roll = rolling_torque(p, n, -f.dot(n), a.w - b.w, dt);
    Some(PairLoad {
        force_a: f,
        torque_a: (la * n).cross(f) + roll,
        torque_b: (-lb * n).cross(-f) - roll,
    })
}

#[cfg(test)]
mod tests {
    // Rule pinned: the contact law is SPEC (1)–(7): zero load apart, action = reaction, the
    // restitution of a head-on impact equals e, friction is capped by μ·Fn.
    use super::*;
    use crate::physics::integrate::advance;

    fn body(x: f64, v: f64) -> Body {
        Body {
            x: DVec3::new(x, 0.0, 0.0),
            v: DVec3::new(v, 0.0, 0.0),
            w: DVec3::ZERO,
            r: 0.05,
        }
    }

    #[test]
    fn damping_ratio_matches_closed_form() {
        // e = exp(−π ζ / √(1 − ζ²)) inverted by hand for e = 0.5: ζ = 0.2154.
        assert!((damping_ratio(0.5) - 0.215_454).abs() < 1e-5);
        assert_eq!(damping_ratio(1.0), 0.0);
    }

    #[test]
    fn no_load_when_apart_and_zero_at_touch() {
        let p = ContactParams::pair(1e7, 1e7, 0.5, 0.5, 0.5, 0.5, 0.3);
        let mut s = DVec3::ZERO;
        assert!(sphere_contact(&p, &body(0.0, 0.0), &body(0.1001, 0.0), &mut s, 1e-6).is_none());
        let l = sphere_contact(&p, &body(0.0, 0.0), &body(0.1 - 1e-12, 0.0), &mut s, 1e-6).unwrap();
        assert!(l.force_a.length() < 1e7 * 2e-12);
    }

    #[test]
    fn action_equals_reaction_including_torque_balance() {
        let p = ContactParams::pair(1e7, 2e7, 0.5, 0.9, 0.4, 0.5, 0.3);
        let a = Body {
            x: DVec3::ZERO,
            v: DVec3::new(0.1, 0.2, 0.0),
            w: DVec3::new(1.0, -2.0, 3.0),
            r: 0.05,
        };
        let b = Body {
            x: DVec3::new(0.06, 0.05, 0.01),
            v: DVec3::ZERO,
            w: DVec3::new(0.0, 4.0, 0.0),
            r: 0.04,
        };
        let mut s = DVec3::new(1e-5, 0.0, 0.0);
        let l = sphere_contact(&p, &a, &b, &mut s, 1e-5).unwrap();
        // Angular momentum about the origin is conserved: xA×FA + xB×FB + τA + τB = 0.
        let total = a.x.cross(l.force_a) + b.x.cross(-l.force_a) + l.torque_a + l.torque_b;
        assert!(
            total.length() < 1e-9 * l.force_a.length().max(1.0),
            "{total}"
        );
    }

    /// Integrates a head-on impact of two equal spheres with the engine's scheme
    /// ([`crate::physics::integrate::advance`]) and returns the rebound/impact speed ratio.
    fn head_on_restitution(e: f64) -> f64 {
        let (m, r, k) = (0.5, 0.05, particle_stiffness(1e9, 0.05));
        let p = ContactParams::pair(k, k, m, m, e, 0.5, 0.3);
        let dt = contact_time(p.kn, pair_mass(m, m), damping_ratio(e)) / 50.0;
        let (mut a, mut b) = (body(0.0, 1.0), body(2.0 * r + 1e-4, -1.0));
        let (mut ha, mut hb) = (a.v, b.v);
        let mut s = DVec3::ZERO;
        for _ in 0..100_000 {
            let f = sphere_contact(&p, &a, &b, &mut s, dt).map_or(DVec3::ZERO, |l| l.force_a);
            advance(&mut a.x, &mut ha, &mut a.v, f / m, dt);
            advance(&mut b.x, &mut hb, &mut b.v, -f / m, dt);
            if b.x.x - a.x.x > 2.0 * r + 1e-3 && b.v.x > 0.0 {
                break;
            }
        }
        (b.v.x - a.v.x) / 2.0
    }

    #[test]
    fn head_on_impact_returns_restitution_within_one_percent() {
        for e in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let got = head_on_restitution(e);
            assert!((got - e).abs() / e < 0.01, "e = {e}: rebound ratio {got}");
        }
    }

    #[test]
    fn wall_impact_returns_restitution() {
        // A sphere against a rigid wall: the wall contact law with M = 2m.
        let (m, k, e) = (0.5, particle_stiffness(1e9, 0.05), 0.4);
        let p = ContactParams::wall(k, m, e, 0.5, 0.0);
        let dt = contact_time(p.kn, pair_mass(m, f64::INFINITY), damping_ratio(e)) / 50.0;
        // Overlap = x > 0 once the sphere reaches the wall at x = 0.
        let (mut x, mut vh, mut v) = (DVec3::new(-1e-5, 0.0, 0.0), DVec3::X, DVec3::X);
        let mut s = DVec3::ZERO;
        while v.x > 0.0 || x.x > 0.0 {
            let f = if x.x > 0.0 {
                contact_force(&p, DVec3::X, x.x, v, &mut s, dt)
            } else {
                DVec3::ZERO
            };
            advance(&mut x, &mut vh, &mut v, f / m, dt);
        }
        // In free flight the half-step velocity is the exact rebound speed.
        assert!(((-vh.x) - e).abs() / e < 0.01, "rebound {}", -vh.x);
    }

    #[test]
    fn friction_is_capped_by_coulomb() {
        let p = ContactParams::pair(1e7, 1e7, 0.5, 0.5, 0.5, 0.5, 0.3);
        let mut s = DVec3::ZERO;
        // Steady sliding: tangential speed 1 m/s for many steps.
        let mut f = DVec3::ZERO;
        for _ in 0..1000 {
            f = contact_force(&p, DVec3::X, 1e-3, DVec3::new(0.0, 1.0, 0.0), &mut s, 1e-5);
        }
        let fnorm = -f.x;
        assert!((f.y.abs() - 0.3 * fnorm).abs() < 1e-9 * fnorm);
        assert!(f.y < 0.0, "friction opposes sliding");
    }

    #[test]
    fn tangential_spring_rotates_with_the_contact_plane() {
        let p = ContactParams {
            kn: 1e7,
            cn: 0.0,
            ks: 5e6,
            cs: 0.0,
            friction: 10.0,
            rolling: 0.0,
            rolling_inertia: 0.0,
        };
        let mut s = DVec3::new(0.0, 1e-4, 0.0);
        // The normal turns from x to y: the spring is projected into the new plane with its
        // length kept.
        let n = DVec3::new(1.0, 1.0, 0.0).normalize();
        let f = contact_force(&p, n, 1e-3, DVec3::ZERO, &mut s, 1e-5);
        assert!(s.dot(n).abs() < 1e-15);
        assert!((s.length() - 1e-4).abs() < 1e-15);
        assert!((f.dot(n) + 1e4).abs() < 1e-6);
    }

    mod properties {
        // Rule pinned: on random pair geometries the contact load is finite, continuous in the
        // overlap, and a dissipative impact never returns more energy than it received.
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn finite_and_balanced(
                dx in -0.2f64..0.2, dy in -0.2f64..0.2, dz in -0.2f64..0.2,
                ra in 0.01f64..0.1, rb in 0.01f64..0.1,
                vx in -5.0f64..5.0, wz in -50.0f64..50.0,
                e in 0.05f64..1.0, mu in 0.0f64..1.0,
            ) {
                let p = ContactParams::pair(1e7, 3e7, 0.5, 0.7, e, 0.5, mu);
                let a = Body { x: DVec3::ZERO, v: DVec3::new(vx, 0.0, 0.0), w: DVec3::new(0.0, 0.0, wz), r: ra };
                let b = Body { x: DVec3::new(dx, dy, dz), v: DVec3::ZERO, w: DVec3::ZERO, r: rb };
                let mut s = DVec3::ZERO;
                if let Some(l) = sphere_contact(&p, &a, &b, &mut s, 1e-6) {
                    prop_assert!(l.force_a.is_finite() && l.torque_a.is_finite() && l.torque_b.is_finite());
                    let total = b.x.cross(-l.force_a) + l.torque_a + l.torque_b;
                    prop_assert!(total.length() <= 1e-9 * (1.0 + l.force_a.length()));
                }
            }

            #[test]
            fn continuous_in_the_overlap(overlap in 1e-6f64..1e-3, e in 0.05f64..1.0) {
                let p = ContactParams::pair(1e7, 1e7, 0.5, 0.5, e, 0.5, 0.3);
                let f = |d: f64| {
                    let mut spring = DVec3::ZERO;
                    contact_force(&p, DVec3::X, d, DVec3::ZERO, &mut spring, 1e-6).x
                };
                prop_assert!((f(overlap + 1e-9) - f(overlap)).abs() <= 1e7 * 1.01e-9);
            }

            #[test]
            fn impacts_never_gain_energy(e in 0.05f64..1.0, speed in 0.01f64..5.0) {
                let (m, k) = (0.5, particle_stiffness(1e9, 0.05));
                let p = ContactParams::pair(k, k, m, m, e, 0.5, 0.3);
                let dt = contact_time(p.kn, m, damping_ratio(e)) / 50.0;
                let (mut a, mut b) = (body(0.0, speed), body(0.1 + 1e-5, -speed));
                let (mut ha, mut hb) = (a.v, b.v);
                let mut s = DVec3::ZERO;
                for _ in 0..10_000 {
                    let f = sphere_contact(&p, &a, &b, &mut s, dt).map_or(DVec3::ZERO, |l| l.force_a);
                    advance(&mut a.x, &mut ha, &mut a.v, f / m, dt);
                    advance(&mut b.x, &mut hb, &mut b.v, -f / m, dt);
                    if b.x.x - a.x.x > 0.1 + 1e-4 && hb.x > 0.0 { break; }
                }
                // Kinetic energy after ≤ before (0.1 % for the integration error at e = 1).
                prop_assert!(ha.length_squared() + hb.length_squared() <= 2.0 * speed * speed * 1.001);
            }
        }
    }

    #[test]
    fn rolling_torque_opposes_rolling_and_is_capped() {
        let base = ContactParams::pair(1e7, 1e7, 0.5, 0.5, 0.5, 0.5, 0.3);
        assert_eq!(base.rolling, 0.0);
        let r = 0.05;
        let i = 0.4 * 0.5 * r * r;
        let p = base.with_rolling(0.2, r, r, i, i);
        assert!((p.rolling - 0.2 * 0.025).abs() < 1e-15);
        let n = DVec3::X;
        // Rolling about z: the torque on A points along −z with μr·R*·Fn.
        let m = rolling_torque(&p, n, 100.0, DVec3::new(0.0, 0.0, 5.0), 1e-6);
        assert!((m - DVec3::new(0.0, 0.0, -0.2 * 0.025 * 100.0)).length() < 1e-12);
        // Twist about the normal is not rolling.
        assert_eq!(
            rolling_torque(&p, n, 100.0, DVec3::new(3.0, 0.0, 0.0), 1e-6),
            DVec3::ZERO
        );
        // No torque without compression or without the coefficient.
        assert_eq!(rolling_torque(&p, n, -1.0, DVec3::Z, 1e-6), DVec3::ZERO);
        assert_eq!(rolling_torque(&base, n, 100.0, DVec3::Z, 1e-6), DVec3::ZERO);
        // A slow roll over a long step: the torque only stops it, I*·|ωr|/Δt.
        let slow = rolling_torque(&p, n, 1e6, DVec3::new(0.0, 1e-3, 0.0), 1e-2);
        assert!((slow.y + 0.5 * i * 1e-3 / 1e-2).abs() < 1e-15);
    }

    #[test]
    fn rolling_resistance_keeps_angular_momentum_and_stops_a_rolling_pair() {
        let r = 0.05;
        let m = 0.5;
        let i = 0.4 * m * r * r;
        let p = ContactParams::pair(1e7, 1e7, m, m, 0.5, 0.5, 0.0).with_rolling(0.3, r, r, i, i);
        let mut a = body(0.0, 0.0);
        let mut b = body(0.0999, 0.0);
        a.w = DVec3::new(0.0, 0.0, 20.0);
        b.w = DVec3::new(0.0, 0.0, -20.0);
        let mut s = DVec3::ZERO;
        let l = sphere_contact(&p, &a, &b, &mut s, 1e-6).unwrap();
        let total = a.x.cross(l.force_a) + b.x.cross(-l.force_a) + l.torque_a + l.torque_b;
        assert!(total.length() < 1e-9, "{total}");
        assert!(l.torque_a.z < 0.0 && l.torque_b.z > 0.0);
        // Spin both down under a constant normal load: the relative roll stops, never reverses.
        let dt = 1e-5;
        for _ in 0..20_000 {
            let roll = rolling_torque(&p, DVec3::X, 50.0, a.w - b.w, dt);
            a.w += roll / i * dt;
            b.w -= roll / i * dt;
            assert!((a.w - b.w).z >= -1e-12);
        }
        assert!((a.w - b.w).length() < 1e-9, "{}", (a.w - b.w).length());
    }
}
