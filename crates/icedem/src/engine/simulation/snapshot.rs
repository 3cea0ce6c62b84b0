//! The whole mutable state of a [`Simulation`], for checkpoints (DESIGN.md "Checkpoints").
//!
//! A simulation is rebuilt from its scenario (the build is deterministic), then
//! [`Simulation::restore_state`] puts back everything that stepping changes: positions,
//! full- and half-step velocities, bond states and flags, contact pairs with their tangential
//! springs and wall histories, the Verlet reference, the structure state, the step count and
//! the time. Loads in the pair and bond slots are not saved: every step recomputes them
//! before they are summed. Restored, the next step gives the same bits as it would have
//! without the interruption.

use super::{Incidence, Simulation, WALL_SLOTS};
use crate::model::state::{BondBreak, CrushedParticle, EngineState, SnapshotError};
use crate::physics::bond::{BondState, MODES};
use crate::physics::contact::PairLoad;
use crate::physics::structure_dynamics::StructureState;
use glam::DVec3;
use serde::Serialize;

/// [`EngineState`] borrowed from a running simulation: the same serialized form, without a
/// copy of the state (a checkpoint of 10⁷ particles would otherwise need gigabytes more).
#[derive(Debug, Serialize)]
pub struct EngineStateRef<'a> {
    position: &'a [DVec3],
    velocity: &'a [DVec3],
    velocity_half: &'a [DVec3],
    omega: &'a [DVec3],
    omega_half: &'a [DVec3],
    broken_bonds: &'a [u32],
    flags: &'a [u8],
    external: &'a [(u32, DVec3)],
    local_damping: f64,
    wall_slot: &'a [u32],
    wall_spring: &'a [DVec3],
    wall_slot_overflows: u64,
    bond_state: &'a [BondState],
    bond_intact: &'a [bool],
    pairs: &'a [[u32; 2]],
    pair_spring: &'a [DVec3],
    reference: &'a [DVec3],
    rebuild: bool,
    structure_displacement: DVec3,
    structure_velocity: DVec3,
    structure_state: StructureState,
    dt: f64,
    time: f64,
    step: u64,
    broken_by_mode: [u64; MODES],
    breaks: &'a [BondBreak],
    crushed: Vec<CrushedParticle>,
    crushing_pressure: f64,
    crushed_volume: f64,
    removed_volume: f64,
    removed_particles: u64,
}

impl Simulation {
    /// Everything stepping changes, borrowed (what a checkpoint writes).
    pub fn state_ref(&self) -> EngineStateRef<'_> {
        EngineStateRef {
            position: &self.position,
            velocity: &self.velocity,
            velocity_half: &self.velocity_half,
            omega: &self.omega,
            omega_half: &self.omega_half,
            broken_bonds: &self.broken_bonds,
            flags: &self.flags,
            external: &self.external,
            local_damping: self.local_damping,
            wall_slot: &self.wall_slot,
            wall_spring: &self.wall_spring,
            wall_slot_overflows: self.wall_slot_overflows,
            bond_state: &self.bond_state,
            bond_intact: &self.bond_intact,
            pairs: &self.pairs,
            pair_spring: &self.pair_spring,
            reference: &self.reference,
            rebuild: self.rebuild,
            structure_displacement: self.structure_displacement,
            structure_velocity: self.structure_velocity,
            structure_state: self.structure_state,
            dt: self.dt,
            time: self.time,
            step: self.step,
            broken_by_mode: self.broken_by_mode,
            breaks: &self.breaks,
            crushed: self.crushed_particles(),
            crushing_pressure: self.crushing_pressure,
            crushed_volume: self.crushed_volume,
            removed_volume: self.removed_volume,
            removed_particles: self.removed_particles,
        }
    }

    /// The particles crushing changed, ascending.
    pub fn crushed_particles(&self) -> Vec<CrushedParticle> {
        (0..self.remaining.len())
            .filter(|&i| self.remaining[i] < 1.0)
            .map(|i| CrushedParticle {
                particle: i as u32,
                radius: self.radius[i],
                mass: self.mass[i],
                inertia: self.inertia[i],
                volume: self.volume[i],
                remaining: self.remaining[i],
            })
            .collect()
    }

    /// Puts a saved state back into a simulation of the same model; refuses a state of
    /// another size, time step or with indices past the model.
    pub fn restore_state(&mut self, s: EngineState) -> Result<(), SnapshotError> {
        let n = self.position.len();
        let nb = self.bond_pair.len();
        let per_particle = [
            ("positions", s.position.len()),
            ("velocities", s.velocity.len()),
            ("half-step velocities", s.velocity_half.len()),
            ("angular velocities", s.omega.len()),
            ("half-step angular velocities", s.omega_half.len()),
            ("broken-bond counts", s.broken_bonds.len()),
            ("flags", s.flags.len()),
            ("reference positions", s.reference.len()),
        ];
        for (what, len) in per_particle {
            if len != n {
                return Err(SnapshotError::new(format!(
                    "{len} {what} for a model of {n} particles"
                )));
            }
        }
        if s.wall_slot.len() != n * WALL_SLOTS || s.wall_spring.len() != n * WALL_SLOTS {
            return Err(SnapshotError::new(format!(
                "{} structure-contact slots for a model of {n} particles",
                s.wall_slot.len()
            )));
        }
        if s.bond_state.len() != nb || s.bond_intact.len() != nb {
            return Err(SnapshotError::new(format!(
                "{} bond states for a model of {nb} bonds",
                s.bond_state.len()
            )));
        }
        if s.pairs.len() != s.pair_spring.len() {
            return Err(SnapshotError::new("pair list and springs differ in length"));
        }
        if s.dt.to_bits() != self.dt.to_bits() {
            return Err(SnapshotError::new(format!(
                "time step {} s, the model's is {} s",
                s.dt, self.dt
            )));
        }
        let in_range = |i: u32| (i as usize) < n;
        if !s
            .pairs
            .iter()
            .all(|p| in_range(p[0]) && in_range(p[1]) && p[0] < p[1])
            || !s.external.iter().all(|e| in_range(e.0))
            || !s
                .breaks
                .iter()
                .all(|b| b.particles.iter().all(|&i| in_range(i)))
            || !s.crushed.iter().all(|c| in_range(c.particle))
        {
            return Err(SnapshotError::new("a particle index past the model"));
        }
        let intact = s.bond_intact.iter().filter(|&&b| b).count();
        self.intact_bonds = intact;
        self.pair_inc = Incidence::new(n, &s.pairs);
        self.pair_load = vec![PairLoad::default(); s.pairs.len()];
        self.bond_load = vec![PairLoad::default(); nb];
        self.position = s.position;
        self.velocity = s.velocity;
        self.velocity_half = s.velocity_half;
        self.omega = s.omega;
        self.omega_half = s.omega_half;
        self.broken_bonds = s.broken_bonds;
        self.flags = s.flags;
        self.external = s.external;
        self.local_damping = s.local_damping;
        self.wall_slot = s.wall_slot;
        self.wall_spring = s.wall_spring;
        self.wall_slot_overflows = s.wall_slot_overflows;
        self.bond_state = s.bond_state;
        self.bond_intact = s.bond_intact;
        self.pairs = s.pairs;
        self.pair_spring = s.pair_spring;
        self.reference = s.reference;
        self.rebuild = s.rebuild;
        self.structure_displacement = s.structure_displacement;
        self.structure_velocity = s.structure_velocity;
        self.structure_state = s.structure_state;
        self.time = s.time;
        self.step = s.step;
        self.broken_by_mode = s.broken_by_mode;
        self.breaks = s.breaks;
        for c in &s.crushed {
            let i = c.particle as usize;
            self.radius[i] = c.radius;
            self.mass[i] = c.mass;
            self.inertia[i] = c.inertia;
            self.volume[i] = c.volume;
            self.remaining[i] = c.remaining;
        }
        self.crushing_pressure = s.crushing_pressure;
        self.crushed_volume = s.crushed_volume;
        self.removed_volume = s.removed_volume;
        self.removed_particles = s.removed_particles;
        Ok(())
    }
}
