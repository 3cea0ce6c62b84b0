//! Rigid loading bodies of the virtual tests as frictionless penalty contacts: cylinders with
//! their axis along y (the bending supports and indenter) and planes normal to x (the
//! compression platens).
//!
//! The penalty law is the particle–structure law of [`crate::physics::contact`] without
//! friction: normal stiffness k = E·π·r/2 (the particle's own, so a particle pressed on a
//! rigid body is as stiff as on a neighbour) and the dashpot of the structure restitution
//! with the wall pair mass 2m (SPEC 5–6). The force is clamped at zero so that a support never
//! pulls the specimen back (no glue). The engine applies it as an external force
//! ([`crate::engine::Simulation::set_external_force`]) evaluated at the start of each step.

use glam::DVec3;

use crate::physics::contact::{damping_ratio, normal_damping, pair_mass, particle_stiffness};

/// Normal penalty law of a rigid body against one particle size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penalty {
    /// Normal stiffness k = E·π·r/2 [N/m].
    pub stiffness: f64,
    /// Normal damping Cn = ζn·√(2·M·k), M = 2m [N·s/m].
    pub damping: f64,
}

impl Penalty {
    /// The law for particles of radius `r` [m] and mass `m` [kg], modulus `youngs_modulus`
    /// [Pa] and particle–structure restitution `restitution` [-].
    pub fn new(youngs_modulus: f64, r: f64, m: f64, restitution: f64) -> Self {
        let k = particle_stiffness(youngs_modulus, r);
        Penalty {
            stiffness: k,
            damping: normal_damping(damping_ratio(restitution), pair_mass(m, f64::INFINITY), k),
        }
    }

    /// Force on the particle [N] for an overlap `overlap` [m] along the unit normal `n`
    /// (pointing from the rigid body to the particle), the particle's velocity relative to the
    /// body being `v_rel` [m/s]. Zero when not touching; never attractive.
    pub fn force(&self, n: DVec3, overlap: f64, v_rel: DVec3) -> DVec3 {
        if overlap <= 0.0 {
            return DVec3::ZERO;
        }
        // Overlap grows while the particle moves against the normal.
        let rate = -v_rel.dot(n);
        let f = (self.stiffness * overlap + self.damping * rate).max(0.0);
        f * n
    }
}

/// A rigid cylinder with its axis along y through (x, ·, z) = `axis` [m], radius `radius`
/// [m], moving at `velocity` [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// A point on the axis (its y is ignored) [m].
    pub axis: DVec3,
    /// Radius [m].
    pub radius: f64,
    /// Velocity [m/s].
    pub velocity: DVec3,
}

impl Cylinder {
    /// Force of the cylinder on a particle at `x` [m] of radius `r` [m], velocity `v` [m/s].
    pub fn force(&self, law: &Penalty, x: DVec3, r: f64, v: DVec3) -> DVec3 {
        let mut d = x - self.axis;
        d.y = 0.0;
        let dist = d.length();
        if dist == 0.0 {
            return DVec3::ZERO;
        }
        law.force(d / dist, self.radius + r - dist, v - self.velocity)
    }

    /// Moves the cylinder by its velocity over `dt` [s].
    pub fn advance(&mut self, dt: f64) {
        self.axis += self.velocity * dt;
    }
}

/// A rigid plane x = `x` [m] whose solid side is towards −`normal.x`, moving at `velocity`
/// along x [m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneX {
    /// Position of the plane along x [m].
    pub x: f64,
    /// +1: the particles are on the +x side (the solid is below x); −1: the opposite.
    pub side: f64,
    /// Velocity along x [m/s].
    pub velocity: f64,
}

impl PlaneX {
    /// Force of the plane on a particle at `x` [m] of radius `r` [m], velocity `v` [m/s].
    pub fn force(&self, law: &Penalty, x: DVec3, r: f64, v: DVec3) -> DVec3 {
        let n = DVec3::new(self.side, 0.0, 0.0);
        let gap = self.side * (x.x - self.x);
        law.force(n, r - gap, v - DVec3::new(self.velocity, 0.0, 0.0))
    }

    /// Moves the plane by its velocity over `dt` [s].
    pub fn advance(&mut self, dt: f64) {
        self.x += self.velocity * dt;
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: a penalty contact pushes along the normal with k·overlap at rest, is zero
    // when apart, never pulls, and the cylinder and plane find the right overlap.
    use super::*;

    #[test]
    fn penalty_pushes_only_when_touching() {
        let law = Penalty::new(1e9, 0.05, 1.0, 0.3);
        let n = DVec3::Z;
        assert_eq!(law.force(n, -1e-4, DVec3::ZERO), DVec3::ZERO);
        let f = law.force(n, 1e-4, DVec3::ZERO);
        assert!((f.z - law.stiffness * 1e-4).abs() < 1e-9 * f.z);
        // Separating fast: the dashpot would pull, the clamp keeps it at zero.
        assert_eq!(law.force(n, 1e-6, DVec3::new(0.0, 0.0, 100.0)), DVec3::ZERO);
    }

    #[test]
    fn cylinder_and_plane_overlaps() {
        let law = Penalty::new(1e9, 0.05, 1.0, 1.0);
        let c = Cylinder {
            axis: DVec3::new(0.0, 7.0, 0.0),
            radius: 0.1,
            velocity: DVec3::ZERO,
        };
        // Particle of radius 0.05 centred 0.149 above the axis: overlap 1 mm, pushed up.
        let f = c.force(&law, DVec3::new(0.0, -3.0, 0.149), 0.05, DVec3::ZERO);
        assert!((f.z - law.stiffness * 1e-3).abs() < 1e-6 * f.z && f.x.abs() < 1e-9);
        let p = PlaneX {
            x: 1.0,
            side: -1.0,
            velocity: 0.0,
        };
        // Solid at x > 1, particle at 0.952 with r = 0.05: overlap 2 mm, pushed towards −x.
        let f = p.force(&law, DVec3::new(0.952, 0.0, 0.0), 0.05, DVec3::ZERO);
        assert!((f.x + law.stiffness * 2e-3).abs() < 1e-6 * law.stiffness * 2e-3);
    }
}
