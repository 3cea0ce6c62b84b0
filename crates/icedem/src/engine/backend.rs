//! The CPU engine behind the backend interface ([`crate::model::backend::Backend`]): the
//! reference implementation every other backend is compared with.

use super::simulation::{EngineError, Simulation};
use crate::model::backend::{add_step, Backend, CrushingTotals, RowSums, RunSums};
use crate::model::mesh::TriMesh;
use crate::model::panels::PanelLayout;
use crate::model::state::{BondBreak, EngineState, ForceBreakdown, SnapshotError};
use crate::model::Model;
use crate::physics::bond::MODES;
use glam::DVec3;

/// The CPU backend of `model` on `threads` threads (0: all cores).
pub fn cpu(model: &Model, threads: usize) -> Result<Box<dyn Backend>, EngineError> {
    Ok(Box::new(Simulation::new(model, threads)?))
}

impl Backend for Simulation {
    fn name(&self) -> &'static str {
        "cpu"
    }
    fn threads(&self) -> usize {
        Simulation::threads(self)
    }
    fn advance(
        &mut self,
        n: u64,
        row: &mut RowSums,
        run: &mut RunSums,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> u64 {
        self.run_while(n, |sim, p| {
            add_step(row, run, p, &sim.panel_forces, &sim.part_forces);
            !stop()
        })
    }
    fn stage_times(&self) -> Vec<(&'static str, std::time::Duration)> {
        let t = &self.stage_times;
        vec![
            ("neighbors", t.neighbors),
            ("contacts", t.contacts),
            ("bonds", t.bonds),
            ("integrate", t.integrate),
        ]
    }
    fn particle_count(&self) -> usize {
        Simulation::particle_count(self)
    }
    fn bond_count(&self) -> usize {
        Simulation::bond_count(self)
    }
    fn intact_bonds(&self) -> usize {
        Simulation::intact_bonds(self)
    }
    fn intact_bond_pairs(&self) -> Vec<[u32; 2]> {
        Simulation::intact_bond_pairs(self).collect()
    }
    fn broken_by_mode(&self) -> [u64; MODES] {
        self.broken_by_mode
    }
    fn crushing(&self) -> CrushingTotals {
        CrushingTotals {
            volume: self.crushed_volume,
            removed_volume: self.removed_volume,
            removed: self.removed_particles,
        }
    }
    fn take_breaks(&mut self) -> Vec<BondBreak> {
        Simulation::take_breaks(self)
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn step(&self) -> u64 {
        self.step
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn positions(&self) -> &[DVec3] {
        &self.position
    }
    fn velocities(&self) -> &[DVec3] {
        &self.velocity
    }
    fn angular_velocities(&self) -> &[DVec3] {
        &self.omega
    }
    fn radii(&self) -> &[f64] {
        &self.radius
    }
    fn broken_bonds(&self) -> &[u32] {
        &self.broken_bonds
    }
    fn bodies(&self) -> &[u32] {
        &self.body
    }
    fn mesh(&self) -> &TriMesh {
        Simulation::mesh(self)
    }
    fn panels(&self) -> Option<&PanelLayout> {
        Simulation::panels(self)
    }
    fn part_names(&self) -> &[String] {
        Simulation::part_names(self)
    }
    fn structure_displacement(&self) -> DVec3 {
        self.structure_displacement
    }
    fn structure_velocity(&self) -> DVec3 {
        self.structure_velocity
    }
    fn structure_acceleration(&self) -> DVec3 {
        self.structure_state.acceleration
    }
    fn memory_bytes(&self) -> usize {
        Simulation::memory_bytes(self)
    }
    fn kinetic_energy(&self) -> f64 {
        Simulation::kinetic_energy(self)
    }
    fn total_mass(&self) -> f64 {
        Simulation::total_mass(self)
    }
    fn fastest(&self) -> Option<(usize, f64)> {
        Simulation::fastest(self)
    }
    fn first_non_finite(&self) -> Option<usize> {
        Simulation::first_non_finite(self)
    }
    fn force_breakdown(&self, i: usize) -> Option<ForceBreakdown> {
        Some(Simulation::force_breakdown(self, i))
    }
    fn set_external_force(&mut self, i: usize, force: DVec3) {
        Simulation::set_external_force(self, i, force)
    }
    fn set_local_damping(&mut self, alpha: f64) {
        Simulation::set_local_damping(self, alpha)
    }
    fn write_state(&mut self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        postcard::to_io(&self.state_ref(), w)
            .map(|_| ())
            .map_err(|e| std::io::Error::other(format!("encoding the engine state: {e}")))
    }
    fn restore_state(&mut self, s: EngineState) -> Result<(), SnapshotError> {
        Simulation::restore_state(self, s)
    }
}
