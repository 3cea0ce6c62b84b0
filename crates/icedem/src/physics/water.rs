//! Gravity and water forces on one particle (SPEC §2.3): buoyancy of the submerged part,
//! quadratic drag against the current, added mass and a small rotational drag.
//!
//! Each particle stands for the piece of ice it represents: a level-ice particle on a lattice
//! represents its lattice cell (volume `V` = cell volume, mass ρi·V), not only its sphere,
//! so that a sheet has the mass of solid ice of its thickness. Buoyancy follows the same
//! idea: the represented volume is a vertical prism of height `hp` (the layer spacing) around
//! the centre, and the submerged volume is V·(immersed height / hp). A sheet of any number of
//! layers then floats at exactly its hydrostatic draft ρi/ρw·h (SPEC §2.3). The alternative
//! the spec names — the spherical cap of each sphere, scaled to the represented volume — is
//! [`Buoyancy::SphericalCap`]: it is exact for a single free sphere but puts a two-layer sheet
//! 5 % too high (a one-layer sheet 11 %) because a cap's volume is not linear in depth; the
//! test `spherical_cap_misses_the_draft_of_a_thin_sheet` shows it.

use super::wave::WaveKinematics;
use glam::DVec3;
use std::f64::consts::PI;

/// How the submerged volume of a particle is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buoyancy {
    /// Submerged fraction of a vertical prism of the particle's layer height (default).
    Prism,
    /// Submerged fraction of the sphere (spherical cap).
    SphericalCap,
}

/// Water and gravity parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaterLaw {
    /// Seawater density ρw [kg/m³].
    pub density: f64,
    /// Gravitational acceleration g [m/s²].
    pub gravity: f64,
    /// Current velocity u [m/s].
    pub current: DVec3,
    /// Drag coefficient Cd [-].
    pub drag_coefficient: f64,
    /// Added-mass coefficient Cm [-].
    pub added_mass_coefficient: f64,
    /// Rotational drag coefficient [-].
    pub rotational_drag_coefficient: f64,
    /// Submerged-volume model.
    pub buoyancy: Buoyancy,
    /// A regular wave, if any: it moves the surface (buoyancy) and the water (drag, inertia).
    pub wave: Option<WaveKinematics>,
    /// Time over which the wave grows from still water to its full height [s]: ice that
    /// starts at rest on a flat surface would otherwise be dropped into a wave trough or crest
    /// at t = 0 and ring at its heave period. One wave period by default.
    pub wave_ramp: f64,
}

/// Smooth start-up factor of a wave: ½·(1 − cos(π·t/T_ramp)) for t < T_ramp, then 1 [-].
pub fn ramp(t: f64, duration: f64) -> f64 {
    if t >= duration || duration <= 0.0 {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * t / duration).cos())
    }
}

/// The water surface η(x, y, t) [m] of a wave that starts up over `ramp_time` [s]: the
/// ramped elevation the buoyancy of [`WaterLaw::load`] reaches to, and the surface a viewer
/// draws.
pub fn surface(wave: &WaveKinematics, ramp_time: f64, x: f64, y: f64, t: f64) -> f64 {
    ramp(t, ramp_time) * wave.elevation(x, y, t)
}

/// A particle as the water sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floater {
    /// Centre [m] (still water at z = 0).
    pub position: DVec3,
    /// Sphere radius r [m].
    pub radius: f64,
    /// Represented volume V [m³].
    pub volume: f64,
    /// Height of the represented prism hp [m].
    pub height: f64,
    /// Mass m [kg].
    pub mass: f64,
}

/// Submerged fraction of a sphere of radius `r` [m] whose centre is at height `z` [m] below
/// a water level at 0: the spherical cap π·s²(3r − s)/3 over 4πr³/3 [-].
pub fn sphere_submerged_fraction(z: f64, r: f64) -> f64 {
    let s = (r - z).clamp(0.0, 2.0 * r);
    s * s * (3.0 * r - s) / (4.0 * r * r * r)
}

/// Submerged fraction of a vertical prism of height `h` [m] centred at `z` [m] [-].
pub fn prism_submerged_fraction(z: f64, h: f64) -> f64 {
    ((0.5 * h - z) / h).clamp(0.0, 1.0)
}

/// Water and gravity on one particle: the force [N], the torque [N·m] and the added mass
/// [kg] to add to the particle's mass in the translational update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaterLoad {
    /// Gravity + buoyancy + drag [N].
    pub force: DVec3,
    /// Rotational drag [N·m].
    pub torque: DVec3,
    /// Added mass Cm·ρw·V_sub [kg].
    pub added_mass: f64,
}

impl WaterLaw {
    /// Submerged fraction of a particle under a water surface at height `level` [m] [-].
    pub fn submerged_fraction(&self, p: &Floater, level: f64) -> f64 {
        let z = p.position.z - level;
        match self.buoyancy {
            Buoyancy::Prism => prism_submerged_fraction(z, p.height),
            Buoyancy::SphericalCap => sphere_submerged_fraction(z, p.radius),
        }
    }

    /// Gravity and water forces at time `t` [s] on a particle moving at `v` [m/s] and
    /// spinning at `w` [rad/s].
    ///
    /// In a wave: buoyancy is hydrostatic up to the local surface η(x, y, t), which carries
    /// the vertical Froude–Krylov force of a long wave; drag acts on the velocity relative to
    /// current + orbital velocity; the inertia force is ρw·V_sub·(a_h + Cm·a) with a the
    /// orbital acceleration and a_h its horizontal part (the horizontal Froude–Krylov force
    /// plus the added mass; the vertical Froude–Krylov part is already in the buoyancy).
    pub fn load(&self, p: &Floater, v: DVec3, w: DVec3, t: f64) -> WaterLoad {
        let (level, u_wave, a_wave) = match &self.wave {
            Some(wave) => {
                let x = p.position;
                let f = ramp(t, self.wave_ramp);
                (
                    surface(wave, self.wave_ramp, x.x, x.y, t),
                    f * wave.velocity(x, t),
                    f * wave.acceleration(x, t),
                )
            }
            None => (0.0, DVec3::ZERO, DVec3::ZERO),
        };
        let f = self.submerged_fraction(p, level);
        let v_sub = f * p.volume;
        let gravity = DVec3::new(0.0, 0.0, -p.mass * self.gravity);
        let buoyancy = DVec3::new(0.0, 0.0, self.density * self.gravity * v_sub);
        let a_h = DVec3::new(a_wave.x, a_wave.y, 0.0);
        let inertia = self.density * v_sub * (a_h + self.added_mass_coefficient * a_wave);
        // Drag ½·ρw·Cd·A_sub·|u − v|·(u − v), A_sub = π·r²·(submerged fraction).
        let rel = self.current + u_wave - v;
        let area = PI * p.radius * p.radius * f;
        let drag = 0.5 * self.density * self.drag_coefficient * area * rel.length() * rel;
        // Rotational drag −c·ρw·r⁵·|ω|·ω·f: a tumbling sphere's viscous-pressure torque scale.
        let r5 = p.radius.powi(5);
        let torque = -self.rotational_drag_coefficient * self.density * r5 * f * w.length() * w;
        WaterLoad {
            force: gravity + buoyancy + drag + inertia,
            torque,
            added_mass: self.added_mass_coefficient * self.density * v_sub,
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: buoyancy is Archimedes on the submerged volume, drag is quadratic in the
    // relative velocity, and a sheet of prism particles floats at ρi/ρw·h for any layer count.
    use super::*;

    fn law(b: Buoyancy) -> WaterLaw {
        WaterLaw {
            density: 1025.0,
            gravity: 9.81,
            current: DVec3::ZERO,
            drag_coefficient: 1.0,
            added_mass_coefficient: 0.5,
            rotational_drag_coefficient: 0.5,
            buoyancy: b,
            wave: None,
            wave_ramp: 0.0,
        }
    }

    #[test]
    fn spherical_cap_fractions() {
        assert_eq!(sphere_submerged_fraction(1.0, 0.5), 0.0);
        assert_eq!(sphere_submerged_fraction(-1.0, 0.5), 1.0);
        assert!((sphere_submerged_fraction(0.0, 0.5) - 0.5).abs() < 1e-15);
        // Cap of depth r/2: π(r/2)²(3r − r/2)/3 / (4πr³/3) = 5/32.
        assert!((sphere_submerged_fraction(0.25, 0.5) - 5.0 / 32.0).abs() < 1e-15);
    }

    #[test]
    fn fully_submerged_buoyancy_is_archimedes() {
        let w = law(Buoyancy::Prism);
        let p = Floater {
            position: DVec3::new(0.0, 0.0, -1.0),
            radius: 0.05,
            volume: 1e-3,
            height: 0.1,
            mass: 0.9,
        };
        let l = w.load(&p, DVec3::ZERO, DVec3::ZERO, 0.0);
        assert!((l.force.z - (1025.0 * 9.81 * 1e-3 - 0.9 * 9.81)).abs() < 1e-12);
        assert!((l.added_mass - 0.5 * 1025.0 * 1e-3).abs() < 1e-12);
    }

    #[test]
    fn drag_is_quadratic_and_opposes_motion() {
        let w = law(Buoyancy::Prism);
        let p = Floater {
            position: DVec3::new(0.0, 0.0, -1.0),
            radius: 0.05,
            volume: 1e-3,
            height: 0.1,
            mass: 1.025,
        };
        let f1 = w
            .load(&p, DVec3::new(1.0, 0.0, 0.0), DVec3::ZERO, 0.0)
            .force;
        let f2 = w
            .load(&p, DVec3::new(2.0, 0.0, 0.0), DVec3::ZERO, 0.0)
            .force;
        assert!(f1.x < 0.0);
        assert!((f2.x / f1.x - 4.0).abs() < 1e-12);
        assert!((f1.x + 0.5 * 1025.0 * PI * 0.0025).abs() < 1e-9);
    }

    /// Equilibrium draft of a sheet of `layers` layers of cubic cells of size d, found by
    /// bisection on the net vertical force.
    fn sheet_draft(b: Buoyancy, layers: usize) -> f64 {
        let (d, rho_i) = (0.1, 900.0);
        let w = law(b);
        let net = |draft: f64| {
            (0..layers)
                .map(|k| {
                    let p = Floater {
                        position: DVec3::new(0.0, 0.0, -draft + (k as f64 + 0.5) * d),
                        radius: 0.5 * d,
                        volume: d * d * d,
                        height: d,
                        mass: rho_i * d * d * d,
                    };
                    w.load(&p, DVec3::ZERO, DVec3::ZERO, 0.0).force.z
                })
                .sum::<f64>()
        };
        let (mut lo, mut hi) = (0.0, layers as f64 * d);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if net(mid) > 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn prism_sheet_floats_at_hydrostatic_draft_for_any_layer_count() {
        for layers in 1..=5 {
            let h = layers as f64 * 0.1;
            let draft = sheet_draft(Buoyancy::Prism, layers);
            assert!(
                (draft - 900.0 / 1025.0 * h).abs() < 1e-9,
                "{layers} layers: {draft}"
            );
        }
    }

    #[test]
    fn spherical_cap_misses_the_draft_of_a_thin_sheet() {
        let h = 0.2;
        let draft = sheet_draft(Buoyancy::SphericalCap, 2);
        let err = (draft - 900.0 / 1025.0 * h).abs() / (900.0 / 1025.0 * h);
        assert!(
            err > 0.03,
            "the spherical cap is off by {err} for two layers"
        );
    }
}
