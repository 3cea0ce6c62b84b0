//! The CPU backend: one [`Simulation`] holds the state of a model in structure-of-arrays
//! form and advances it step by step.
//!
//! This file holds the state (the structure-of-arrays columns) and the order of the stages;
//! each stage is a file of its own in `simulation/`, the CPU twin of a GPU kernel:
//!
//! 1. `contacts.rs` — `neighbors`: rebuild the candidate pair list when a particle has moved
//!    half the skin since the last build, or a bond broke (its pair becomes a contact); and
//!    pass 1a: every candidate pair evaluates its contact law once into the pair's slot.
//! 2. `bonds.rs` — pass 1b: every intact bond advances and writes its load into its slot.
//! 3. `integrate.rs` — pass 2: every particle sums its slots (`incidence.rs`) in a fixed
//!    order, adds `water.rs` (gravity, buoyancy, drag, added mass, waves), `structure.rs`
//!    (sphere–mesh contacts with fixed-capacity history slots, panels) and `boundary.rs`
//!    (far-edge anchors, external loads), and advances; then the structure moves
//!    (`structure.rs`). The structure load is the sum over fixed chunks of particles, added
//!    in chunk order.
//!
//! `snapshot.rs` saves and restores the state for checkpoints; `diagnose.rs` reads it for
//! the blow-up diagnosis. The stage names are the `bench` columns too.
//!
//! No atomics and no order that depends on scheduling, so any thread count gives the same
//! bits (DESIGN.md "Deterministic forces without atomics").

use crate::model::mesh::TriMesh;
use crate::model::mesh_grid::MeshGrid;
use crate::model::panels::PanelLayout;
use crate::model::{Anchor, ContactLaw, Crushing, Model, StructureMotion};
use crate::physics::bond::{BondConst, BondLaw, BondState, MODES};
use crate::physics::contact::{Body, PairLoad};
use crate::physics::structure_dynamics::StructureState;
use crate::physics::water::WaterLaw;
use glam::DVec3;
use std::time::{Duration, Instant};

mod bonds;
mod boundary;
mod contacts;
mod diagnose;
mod incidence;
mod integrate;
mod snapshot;
mod structure;
mod water;

use crate::model::incidence::Incidence;
use crate::model::state::{bond_classes, BondBreak, StepProbe};
pub use snapshot::EngineStateRef;
use structure::NO_FEATURE;
pub(crate) use structure::WALL_SLOTS;

/// Particles (or pairs) per parallel work item. Fixed, so reductions over chunks are added in
/// the same order whatever the thread count.
const CHUNK: usize = 2048;

/// Flag: the particle does not move.
const FIXED: u8 = 1;
/// Flag: the particle carries an external force.
const LOADED: u8 = 2;
/// Flag: the particle was crushed away at the structure (SPEC §2.4b): it is held still with
/// radius 0, takes part in no contact, and its bonds break in mode `crushing`.
const REMOVED: u8 = 4;

/// Bond constants shared by the bonds of one material between one pair of particle kinds.
#[derive(Debug, Clone, Copy)]
struct BondClass {
    /// Index into the bond laws.
    law: u8,
    konst: BondConst,
}

/// Why a simulation could not start.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The thread pool could not be created.
    #[error("thread pool: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// The structure's contact grid could not be built.
    #[error("structure grid: {0}")]
    Grid(#[from] crate::model::mesh_grid::GridError),
}

/// Time spent per stage, for `bench`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Neighbour list rebuilds.
    pub neighbors: Duration,
    /// Pass 1a: particle contacts.
    pub contacts: Duration,
    /// Pass 1b: bonds.
    pub bonds: Duration,
    /// Pass 2: sums, water, structure, boundary, integration.
    pub integrate: Duration,
}

/// State of a running simulation (the CPU backend).
pub struct Simulation {
    // Particles (structure of arrays; slot = id in this version, no re-sorting).
    /// Particle centres [m].
    pub position: Vec<DVec3>,
    /// Velocities at the current step [m/s].
    pub velocity: Vec<DVec3>,
    velocity_half: Vec<DVec3>,
    /// Angular velocities at the current step [rad/s].
    pub omega: Vec<DVec3>,
    omega_half: Vec<DVec3>,
    /// Radii [m].
    pub radius: Vec<f64>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    volume: Vec<f64>,
    height: Vec<f64>,
    /// Contact material per particle (see [`crate::model::Material`]).
    material: Vec<u8>,
    /// Ice body per particle [-].
    pub body: Vec<u32>,
    /// Broken bonds per particle [-].
    pub broken_bonds: Vec<u32>,
    anchor_of: Vec<u32>,
    anchors: Vec<Anchor>,
    /// Per-particle flags: [`FIXED`] holds a particle still, [`LOADED`] marks an entry in
    /// `external`.
    flags: Vec<u8>,
    /// External forces [N], sorted by particle (virtual tests: tip loads, platens).
    external: Vec<(u32, DVec3)>,
    /// Cundall local damping coefficient α [-] (0 for dynamics; ~0.7 for static tests).
    local_damping: f64,
    /// Structure-contact history: [`WALL_SLOTS`] slots per particle, each the mesh feature
    /// in contact ([`NO_FEATURE`] when empty) and its tangential spring [m].
    wall_slot: Vec<u32>,
    wall_spring: Vec<DVec3>,
    /// Structure contacts that found no free history slot, over the run [-].
    wall_slot_overflows: u64,
    /// The crushing contact (SPEC §2.4b), if on.
    crushing: Option<Crushing>,
    /// Crushing pressure pc for the coming step [Pa] (constant unless a pressure–area law
    /// makes it follow the width in contact of the last step); infinite without crushing.
    crushing_pressure: f64,
    /// Smallest width of the nominal contact area A_nom = h × width: one particle diameter [m].
    crushing_min_width: f64,
    /// Remaining fraction of each particle's initial volume [-] (1 until crushed).
    remaining: Vec<f64>,
    /// Sphere volume the wall crushed away so far [m³] (its work is pc times this).
    pub crushed_volume: f64,
    /// Sphere volume removed particles still had when they left [m³].
    pub removed_volume: f64,
    /// Particles removed by crushing so far [-].
    pub removed_particles: u64,

    // Bonds.
    bond_pair: Vec<[u32; 2]>,
    bond_state: Vec<BondState>,
    bond_intact: Vec<bool>,
    bond_class: Vec<u32>,
    bond_consts: Vec<BondClass>,
    bond_load: Vec<PairLoad>,
    bond_inc: Incidence,
    intact_bonds: usize,

    // Contacts.
    pairs: Vec<[u32; 2]>,
    pair_spring: Vec<DVec3>,
    pair_load: Vec<PairLoad>,
    pair_inc: Incidence,
    reference: Vec<DVec3>,
    rebuild: bool,
    skin: f64,

    // Structure.
    motion: StructureMotion,
    /// Structure displacement from its built position [m].
    pub structure_displacement: DVec3,
    /// Structure velocity [m/s].
    pub structure_velocity: DVec3,
    /// Structure state (displacement, velocity, acceleration) for the springs model.
    pub structure_state: StructureState,
    panels: Option<PanelLayout>,
    /// Force on each panel in the last step [N].
    pub panel_forces: Vec<DVec3>,
    /// Force on the structure outside every panel in the last step [N].
    pub uncovered_force: DVec3,
    leg_of_vertex: Vec<u32>,
    part_of_vertex: Vec<u32>,
    part_names: Vec<String>,
    /// Ice force on each part of the structure in the last step [N] (they add up to the
    /// step's force).
    pub part_forces: Vec<DVec3>,
    mesh: TriMesh,
    grid: MeshGrid,
    structure_reference: DVec3,

    // Laws.
    contact: ContactLaw,
    bond_laws: Vec<BondLaw>,
    water: WaterLaw,
    /// Time step Δt [s].
    pub dt: f64,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken [-].
    pub step: u64,
    /// Breaks so far by mode, indexed by [`FailureMode::index`] (tension, shear, compression) [-].
    pub broken_by_mode: [u64; MODES],
    /// Breaks not yet taken by [`Simulation::take_breaks`].
    breaks: Vec<BondBreak>,
    /// Wall time per stage.
    pub stage_times: StageTimes,
    pool: std::sync::Arc<rayon::ThreadPool>,
}

impl Simulation {
    /// Loads a model into a simulation that runs on `threads` threads (0: all cores).
    pub fn new(model: &Model, threads: usize) -> Result<Self, EngineError> {
        let pool = std::sync::Arc::new(
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()?,
        );
        let n = model.particles.len();
        let p = &model.particles;
        let mut anchor_of = vec![u32::MAX; n];
        for (a, anchor) in model.anchors.iter().enumerate() {
            anchor_of[anchor.particle as usize] = a as u32;
        }
        let (bond_class, bond_consts) = bond_classes(model);
        let bond_consts = bond_consts
            .into_iter()
            .map(|(law, konst)| BondClass { law, konst })
            .collect();
        let r_max = p.iter().map(|q| q.radius).fold(0.0, f64::max);
        let grid = MeshGrid::new(&model.mesh, 4.0 * r_max, r_max)?;
        Ok(Simulation {
            position: p.iter().map(|q| q.position).collect(),
            velocity: p.iter().map(|q| q.velocity).collect(),
            velocity_half: p.iter().map(|q| q.velocity).collect(),
            omega: vec![DVec3::ZERO; n],
            omega_half: vec![DVec3::ZERO; n],
            radius: p.iter().map(|q| q.radius).collect(),
            mass: p.iter().map(|q| q.mass).collect(),
            inertia: p.iter().map(|q| q.inertia).collect(),
            volume: p.iter().map(|q| q.volume).collect(),
            height: p.iter().map(|q| q.height).collect(),
            material: p.iter().map(|q| q.material as u8).collect(),
            body: p.iter().map(|q| q.body).collect(),
            broken_bonds: vec![0; n],
            anchor_of,
            anchors: model.anchors.clone(),
            flags: vec![0; n],
            external: Vec::new(),
            local_damping: 0.0,
            wall_slot: vec![NO_FEATURE; n * WALL_SLOTS],
            wall_spring: vec![DVec3::ZERO; n * WALL_SLOTS],
            wall_slot_overflows: 0,
            crushing: model.crushing,
            crushing_pressure: model
                .crushing
                .map_or(f64::INFINITY, |k| k.law.pressure(k.thickness * 2.0 * r_max)),
            crushing_min_width: 2.0 * r_max,
            remaining: vec![1.0; n],
            crushed_volume: 0.0,
            removed_volume: 0.0,
            removed_particles: 0,
            bond_pair: model.bonds.clone(),
            bond_state: vec![BondState::default(); model.bonds.len()],
            bond_intact: vec![true; model.bonds.len()],
            bond_class,
            bond_consts,
            bond_load: vec![PairLoad::default(); model.bonds.len()],
            bond_inc: Incidence::new(n, &model.bonds),
            intact_bonds: model.bonds.len(),
            pairs: Vec::new(),
            pair_spring: Vec::new(),
            pair_load: Vec::new(),
            pair_inc: Incidence::new(n, &[]),
            reference: p.iter().map(|q| q.position).collect(),
            rebuild: true,
            skin: model.skin,
            motion: model.motion.clone(),
            structure_displacement: DVec3::ZERO,
            structure_velocity: match &model.motion {
                StructureMotion::Towed(v) => *v,
                _ => DVec3::ZERO,
            },
            structure_state: StructureState::default(),
            panel_forces: vec![DVec3::ZERO; model.panels.as_ref().map_or(0, |p| p.count())],
            panels: model.panels.clone(),
            uncovered_force: DVec3::ZERO,
            leg_of_vertex: model.leg_of_vertex.clone(),
            part_of_vertex: model.part_of_vertex.clone(),
            part_names: model.part_names.clone(),
            part_forces: vec![DVec3::ZERO; model.part_names.len().max(1)],
            mesh: model.mesh.clone(),
            grid,
            structure_reference: model.structure_reference,
            contact: model.contact,
            bond_laws: model.bond_laws.clone(),
            water: model.water,
            dt: model.dt,
            time: 0.0,
            step: 0,
            broken_by_mode: [0; MODES],
            breaks: Vec::new(),
            stage_times: StageTimes::default(),
            pool,
        })
    }

    /// Holds particle `i` still (velocity zero, position kept) or releases it.
    pub fn set_fixed(&mut self, i: usize, fixed: bool) {
        if fixed {
            self.flags[i] |= FIXED;
            self.velocity[i] = DVec3::ZERO;
            self.velocity_half[i] = DVec3::ZERO;
            self.omega[i] = DVec3::ZERO;
            self.omega_half[i] = DVec3::ZERO;
        } else {
            self.flags[i] &= !FIXED;
        }
    }

    /// Applies a constant external force `force` [N] to particle `i` (replacing any earlier one).
    pub fn set_external_force(&mut self, i: usize, force: DVec3) {
        match self.external.binary_search_by_key(&(i as u32), |e| e.0) {
            Ok(k) => self.external[k].1 = force,
            Err(k) => self.external.insert(k, (i as u32, force)),
        }
        self.flags[i] |= LOADED;
    }

    /// Sets Cundall's local damping α [-]: each force component is reduced by α·|F| against
    /// the velocity. A numerical device for static equilibria (virtual tests); 0 for dynamics.
    pub fn set_local_damping(&mut self, alpha: f64) {
        self.local_damping = alpha;
    }

    /// Number of particles [-].
    pub fn particle_count(&self) -> usize {
        self.position.len()
    }

    /// Number of bonds at the start [-].
    pub fn bond_count(&self) -> usize {
        self.bond_pair.len()
    }

    /// Bonds broken so far, all modes [-].
    pub fn broken_total(&self) -> u64 {
        self.broken_by_mode.iter().sum()
    }

    /// Number of intact bonds [-].
    pub fn intact_bonds(&self) -> usize {
        self.intact_bonds
    }

    /// The particle pairs `[a, b]` (a < b) of the bonds still intact, in bond order: read-only,
    /// for finding the pieces the ice broke into (connected components of intact bonds).
    pub fn intact_bond_pairs(&self) -> impl Iterator<Item = [u32; 2]> + '_ {
        self.bond_pair
            .iter()
            .zip(&self.bond_intact)
            .filter(|(_, &intact)| intact)
            .map(|(pair, _)| *pair)
    }

    /// The structure mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    /// Bond failures since the last call, in the order they happened (bond order within a
    /// step).
    pub fn take_breaks(&mut self) -> Vec<BondBreak> {
        std::mem::take(&mut self.breaks)
    }

    /// Memory held by the state [bytes], by the per-particle, per-bond and per-pair figures
    /// of [`crate::model::memory`] (the same ones the estimate before the build uses). The
    /// pair count is the list's length, not its capacity: its growth depends on the history,
    /// and a resumed run reports the same figure as an uninterrupted one.
    pub fn memory_bytes(&self) -> usize {
        use crate::model::memory::{
            ENGINE_BYTES_PER_BOND, ENGINE_BYTES_PER_PAIR, ENGINE_BYTES_PER_PARTICLE,
        };
        self.position.len() * ENGINE_BYTES_PER_PARTICLE
            + self.bond_pair.len() * ENGINE_BYTES_PER_BOND
            + self.pairs.len() * ENGINE_BYTES_PER_PAIR
    }

    /// Structure contacts that found no free history slot so far [-] (0 in every case
    /// measured: a sphere meets at most a few mesh features at once).
    pub fn wall_slot_overflows(&self) -> u64 {
        self.wall_slot_overflows
    }

    /// Advances `n` steps and calls `probe` after each one.
    pub fn run(&mut self, n: u64, mut probe: impl FnMut(&Simulation, &StepProbe) + Send) {
        let pool = self.pool.clone();
        pool.install(|| {
            for _ in 0..n {
                let p = self.step_inner();
                probe(self, &p);
            }
        });
    }

    /// Advances up to `n` steps, calling `probe` after each one, and stops early when `probe`
    /// returns `false`. Returns the steps taken [-].
    pub fn run_while(
        &mut self,
        n: u64,
        mut probe: impl FnMut(&Simulation, &StepProbe) -> bool + Send,
    ) -> u64 {
        let pool = self.pool.clone();
        pool.install(|| {
            for k in 0..n {
                let p = self.step_inner();
                if !probe(self, &p) {
                    return k + 1;
                }
            }
            n
        })
    }

    /// Whether particle `i` was crushed away at the structure (SPEC §2.4b).
    pub fn is_removed(&self, i: usize) -> bool {
        self.flags[i] & REMOVED != 0
    }

    /// Remaining fraction of each particle's initial volume [-] (1 until crushed, 0 once
    /// removed).
    pub fn remaining_volume(&self) -> &[f64] {
        &self.remaining
    }

    /// Crushing pressure pc of the coming step [Pa]; `None` without the crushing contact.
    pub fn crushing_pressure(&self) -> Option<f64> {
        self.crushing.map(|_| self.crushing_pressure)
    }

    /// Threads this simulation runs on [-].
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Advances one step and returns what it measured.
    pub fn step_once(&mut self) -> StepProbe {
        let pool = self.pool.clone();
        pool.install(|| self.step_inner())
    }

    fn step_inner(&mut self) -> StepProbe {
        let t0 = Instant::now();
        if self.rebuild {
            self.rebuild_pairs();
        }
        let t1 = Instant::now();
        self.compute_contacts();
        let t2 = Instant::now();
        let breaks = self.compute_bonds();
        let t3 = Instant::now();
        let probe = self.integrate(breaks);
        let t4 = Instant::now();
        self.stage_times.neighbors += t1 - t0;
        self.stage_times.contacts += t2 - t1;
        self.stage_times.bonds += t3 - t2;
        self.stage_times.integrate += t4 - t3;
        probe
    }

    /// Names of the structure's parts (one, `structure`, unless it is a composite).
    pub fn part_names(&self) -> &[String] {
        &self.part_names
    }

    /// The panel layout, if the structure has panels.
    pub fn panels(&self) -> Option<&PanelLayout> {
        self.panels.as_ref()
    }

    fn body(&self, i: usize) -> Body {
        Body {
            x: self.position[i],
            v: self.velocity[i],
            w: self.omega[i],
            r: self.radius[i],
        }
    }

    /// A particle with its half-step velocities v(t − Δt/2), ω(t − Δt/2): the bond increments
    /// ΔF̄ = −k̄·A·v·Δt then equal −k̄·A·(x(t) − x(t − Δt)), the central-difference update.
    fn body_half(&self, i: usize) -> Body {
        Body {
            x: self.position[i],
            v: self.velocity_half[i],
            w: self.omega_half[i],
            r: self.radius[i],
        }
    }
}
