//! Read-only figures for diagnosing a blow-up: the kinetic energy, the fastest particle, and
//! the forces on one particle split by their origin.

use super::incidence::sum_slots;
use super::Simulation;
use crate::model::state::ForceBreakdown;
use crate::physics::contact::contact_force;
use glam::DVec3;

impl Simulation {
    /// Translational kinetic energy Σ ½·m·v² [J].
    pub fn kinetic_energy(&self) -> f64 {
        self.mass
            .iter()
            .zip(&self.velocity)
            .map(|(m, v)| 0.5 * m * v.length_squared())
            .sum()
    }

    /// Total particle mass [kg].
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// The first particle (lowest id) whose position, velocity or angular velocity is not
    /// finite.
    pub fn first_non_finite(&self) -> Option<usize> {
        (0..self.position.len()).find(|&i| {
            !(self.position[i].is_finite()
                && self.velocity[i].is_finite()
                && self.omega[i].is_finite())
        })
    }

    /// The fastest particle and its speed [m/s] (the first of equals).
    pub fn fastest(&self) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (i, v) in self.velocity.iter().enumerate() {
            let s = v.length();
            if best.is_none_or(|(_, b)| s > b) {
                best = Some((i, s));
            }
        }
        best
    }

    /// The forces on particle `i` from the loads of the last step, by origin.
    pub fn force_breakdown(&self, i: usize) -> ForceBreakdown {
        let mut out = ForceBreakdown::default();
        let mut t = DVec3::ZERO;
        sum_slots(&self.pair_inc, &self.pair_load, i, &mut out.contact, &mut t);
        sum_slots(&self.bond_inc, &self.bond_load, i, &mut out.bond, &mut t);
        let (x, v) = (self.position[i], self.velocity[i]);
        out.water = self.water_on(i, x, v, self.omega[i], self.time).force;
        let u_s = self.structure_displacement;
        let mut found = Vec::new();
        if self.position[i].is_finite() {
            crate::model::mesh_grid::sphere_mesh_contacts(
                &self.mesh,
                &self.grid,
                self.position[i] - u_s,
                self.radius[i],
                &mut found,
            );
        }
        let params = self.contact.wall(self.radius[i], self.mass[i]);
        for mc in &found {
            let arm = mc.point + u_s - self.position[i];
            let v_rel = self.velocity[i] + self.omega[i].cross(arm) - self.structure_velocity;
            let mut spring = DVec3::ZERO;
            out.structure +=
                contact_force(&params, -mc.normal, mc.overlap, v_rel, &mut spring, self.dt);
        }
        if let Some(fa) = self.anchor_force(i, x, v, self.time) {
            out.boundary = fa;
        }
        out
    }
}
