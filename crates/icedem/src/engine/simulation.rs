//! The CPU backend: one [`Simulation`] holds the state of a model in structure-of-arrays
//! form and advances it step by step.
//!
//! One step (the stage names are the `bench` columns too):
//! 1. `neighbors` — rebuild the contact pair list when a particle has moved half the skin
//!    since the last build, or a bond broke (its pair becomes a contact).
//! 2. `contacts` — pass 1a: every candidate pair evaluates its contact law once and writes
//!    its load into the pair's slot.
//! 3. `bonds` — pass 1b: every intact bond advances and writes its load into its slot.
//! 4. `integrate` — pass 2: every particle sums its pair and bond slots in a fixed order,
//!    adds `water` (gravity, buoyancy, drag, added mass), `structure` contacts and boundary
//!    springs, and advances. The structure load is the sum over fixed chunks of particles,
//!    added in chunk order.
//!
//! No atomics and no order that depends on scheduling, so any thread count gives the same
//! bits (DESIGN.md "Deterministic forces without atomics").

use super::mesh_grid::{sphere_mesh_contacts, MeshContact, MeshGrid};
use super::neighbors::pairs_within;
use super::panels::PanelLayout;
use crate::build::mesh::TriMesh;
use crate::build::{Anchor, ContactLaw, Model, StructureMotion};
use crate::physics::bond::{update_bond, BondConst, BondLaw, BondState, FailureMode};
use crate::physics::contact::{contact_force, sphere_contact, Body, PairLoad};
use crate::physics::integrate::advance;
use crate::physics::structure_dynamics::StructureState;
use crate::physics::water::{Floater, WaterLaw};
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;
use std::time::{Duration, Instant};

mod diagnose;
mod snapshot;
pub use diagnose::ForceBreakdown;
pub use snapshot::{EngineState, EngineStateRef, SnapshotError};

/// Particles (or pairs) per parallel work item. Fixed, so reductions over chunks are added in
/// the same order whatever the thread count.
const CHUNK: usize = 2048;

/// Flag: the particle does not move.
const FIXED: u8 = 1;
/// Flag: the particle carries an external force.
const LOADED: u8 = 2;

/// Incidence lists: for particle i, `entries[offsets[i]..offsets[i+1]]` are the slots of its
/// pairs, each `slot << 1 | (1 if i is the pair's second particle)`, ascending.
#[derive(Debug, Clone, Default)]
struct Incidence {
    offsets: Vec<u32>,
    entries: Vec<u32>,
}

impl Incidence {
    fn new(n: usize, pairs: &[[u32; 2]]) -> Self {
        let mut offsets = vec![0u32; n + 1];
        for p in pairs {
            offsets[p[0] as usize + 1] += 1;
            offsets[p[1] as usize + 1] += 1;
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut entries = vec![0u32; 2 * pairs.len()];
        for (s, p) in pairs.iter().enumerate() {
            for (side, &i) in p.iter().enumerate() {
                entries[fill[i as usize] as usize] = (s as u32) << 1 | side as u32;
                fill[i as usize] += 1;
            }
        }
        Incidence { offsets, entries }
    }

    #[inline]
    fn of(&self, i: usize) -> &[u32] {
        &self.entries[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    fn bytes(&self) -> usize {
        4 * (self.offsets.capacity() + self.entries.capacity())
    }
}

/// Adds the loads of particle i's slots to its force and torque, in slot order.
#[inline]
fn sum_slots(inc: &Incidence, loads: &[PairLoad], i: usize, f: &mut DVec3, t: &mut DVec3) {
    for &e in inc.of(i) {
        let l = &loads[(e >> 1) as usize];
        if e & 1 == 0 {
            *f += l.force_a;
            *t += l.torque_a;
        } else {
            *f -= l.force_a;
            *t += l.torque_b;
        }
    }
}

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
    Grid(#[from] super::mesh_grid::GridError),
}

/// A bond failure, as recorded in `bond_breaks.csv` and the summary.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BondBreak {
    /// Time of the break [s].
    pub time: f64,
    /// Midpoint of the two particles [m].
    pub position: DVec3,
    /// The failure mode.
    pub mode: FailureMode,
    /// The two particles' ids.
    pub particles: [u32; 2],
}

/// What one step measured.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepProbe {
    /// Ice force on the structure [N] (= −Σ contact forces on the particles).
    pub force: DVec3,
    /// Its moment about the structure reference point [N·m].
    pub moment: DVec3,
    /// Particle–structure contacts [-].
    pub structure_contacts: u32,
    /// Bonds that broke this step [-].
    pub breaks: u32,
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
    /// Contact material per particle (see [`crate::build::Material`]).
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
    wall_history: Vec<Vec<(u32, DVec3)>>,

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
    pub broken_by_mode: [u64; 3],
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
        // One set of bond constants per distinct (material, pair of particle kinds).
        let mut classes: HashMap<[u64; 7], u32> = HashMap::new();
        let mut bond_consts = Vec::new();
        let bond_class = model
            .bonds
            .iter()
            .zip(&model.bond_material)
            .map(|(&[a, b], &material)| {
                let (pa, pb) = (&p[a as usize], &p[b as usize]);
                let mut key = [0u64; 7];
                key[..6].copy_from_slice(
                    &[
                        pa.radius, pb.radius, pa.mass, pb.mass, pa.inertia, pb.inertia,
                    ]
                    .map(f64::to_bits),
                );
                key[6] = material as u64;
                *classes.entry(key).or_insert_with(|| {
                    bond_consts.push(BondClass {
                        law: material,
                        konst: BondConst::new(
                            &model.bond_laws[material as usize],
                            pa.radius,
                            pb.radius,
                            pa.mass,
                            pb.mass,
                            pa.inertia,
                            pb.inertia,
                        ),
                    });
                    (bond_consts.len() - 1) as u32
                })
            })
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
            wall_history: vec![Vec::new(); n],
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
            mesh: model.mesh.clone(),
            grid,
            structure_reference: model.structure_reference,
            contact: model.contact,
            bond_laws: model.bond_laws.clone(),
            water: model.water,
            dt: model.dt,
            time: 0.0,
            step: 0,
            broken_by_mode: [0; 3],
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

    /// Memory held by the state [bytes].
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let n = self.position.capacity();
        // position, velocity, velocity_half, omega, omega_half, reference; radius, mass,
        // inertia, volume, height; broken_bonds, anchor_of; the wall-history list header.
        let per_particle = 6 * size_of::<DVec3>()
            + 5 * size_of::<f64>()
            + 2 * size_of::<u32>()
            + size_of::<Vec<(u32, DVec3)>>();
        let wall: usize = self
            .wall_history
            .iter()
            .map(|h| h.len() * size_of::<(u32, DVec3)>())
            .sum();
        let b = self.bond_pair.capacity();
        let per_bond =
            size_of::<[u32; 2]>() + size_of::<BondState>() + 1 + 2 + size_of::<PairLoad>();
        // Lengths, not capacities, where they depend on the history of growth: a resumed run
        // reports the same figure as an uninterrupted one.
        let c = self.pairs.len();
        let per_pair = size_of::<[u32; 2]>() + size_of::<DVec3>() + size_of::<PairLoad>();
        n * per_particle
            + wall
            + b * per_bond
            + c * per_pair
            + self.bond_inc.bytes()
            + self.pair_inc.bytes()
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

    /// The leg a mesh feature (face, edge or vertex id) belongs to.
    fn leg_of_feature(&self, feature: u32) -> u32 {
        let (t, e) = (
            self.mesh.triangles.len() as u32,
            self.mesh.edges.len() as u32,
        );
        let vertex = if feature < t {
            self.mesh.triangles[feature as usize][0]
        } else if feature < t + e {
            self.mesh.edges[(feature - t) as usize][0]
        } else {
            feature - t - e
        };
        self.leg_of_vertex
            .get(vertex as usize)
            .copied()
            .unwrap_or(0)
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

    fn rebuild_pairs(&mut self) {
        let bond_inc = &self.bond_inc;
        let bond_pair = &self.bond_pair;
        let bond_intact = &self.bond_intact;
        // Pairs held by an intact bond interact through the bond only (SPEC §2.2: contact
        // takes over after the bond breaks).
        let new_pairs = pairs_within(&self.position, &self.radius, self.skin, |i, j| {
            !bond_inc.of(i as usize).iter().any(|&e| {
                let b = (e >> 1) as usize;
                bond_intact[b] && bond_pair[b][0] == i && bond_pair[b][1] == j
            })
        });
        // Carry each surviving pair's tangential spring over (both lists are sorted).
        let mut springs = vec![DVec3::ZERO; new_pairs.len()];
        let mut k = 0;
        for (s, p) in new_pairs.iter().enumerate() {
            while k < self.pairs.len() && self.pairs[k] < *p {
                k += 1;
            }
            if k < self.pairs.len() && self.pairs[k] == *p {
                springs[s] = self.pair_spring[k];
            }
        }
        self.pair_inc = Incidence::new(self.position.len(), &new_pairs);
        self.pair_load = vec![PairLoad::default(); new_pairs.len()];
        self.pairs = new_pairs;
        self.pair_spring = springs;
        self.reference.copy_from_slice(&self.position);
        self.rebuild = false;
    }

    fn compute_contacts(&mut self) {
        let (dt, law) = (self.dt, self.contact);
        let mut loads = std::mem::take(&mut self.pair_load);
        let mut springs = std::mem::take(&mut self.pair_spring);
        let this = &*self;
        loads
            .par_iter_mut()
            .zip(springs.par_iter_mut())
            .enumerate()
            .with_min_len(CHUNK)
            .for_each(|(s, (load, spring))| {
                let [a, b] = this.pairs[s];
                let (a, b) = (a as usize, b as usize);
                // Most candidate pairs are within the skin but not touching: skip the contact
                // parameters (a logarithm and square roots) for them.
                let reach = this.radius[a] + this.radius[b];
                if (this.position[b] - this.position[a]).length_squared() >= reach * reach {
                    *load = PairLoad::default();
                    *spring = DVec3::ZERO;
                    return;
                }
                let params = law.pair(
                    this.radius[a],
                    this.radius[b],
                    this.mass[a],
                    this.mass[b],
                    this.material[a],
                    this.material[b],
                );
                match sphere_contact(&params, &this.body(a), &this.body(b), spring, dt) {
                    Some(l) => *load = l,
                    None => {
                        *load = PairLoad::default();
                        *spring = DVec3::ZERO;
                    }
                }
            });
        self.pair_load = loads;
        self.pair_spring = springs;
    }

    /// Pass 1b. Returns the bonds that broke this step, ascending.
    fn compute_bonds(&mut self) -> Vec<(u32, FailureMode)> {
        let dt = self.dt;
        let mut loads = std::mem::take(&mut self.bond_load);
        let mut states = std::mem::take(&mut self.bond_state);
        let this = &*self;
        let broken: Vec<Vec<(u32, FailureMode)>> = loads
            .par_chunks_mut(CHUNK)
            .zip(states.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (loads, states))| {
                let mut broken = Vec::new();
                for (k, (load, state)) in loads.iter_mut().zip(states.iter_mut()).enumerate() {
                    let b = c * CHUNK + k;
                    if !this.bond_intact[b] {
                        continue;
                    }
                    let [i, j] = this.bond_pair[b];
                    let class = &this.bond_consts[this.bond_class[b] as usize];
                    match update_bond(
                        &this.bond_laws[class.law as usize],
                        &class.konst,
                        state,
                        &this.body_half(i as usize),
                        &this.body_half(j as usize),
                        dt,
                    ) {
                        Ok(l) => *load = l,
                        Err(mode) => {
                            *load = PairLoad::default();
                            broken.push((b as u32, mode));
                        }
                    }
                }
                broken
            })
            .collect();
        self.bond_load = loads;
        self.bond_state = states;
        let broken = broken.concat();
        for &(b, mode) in &broken {
            let [i, j] = self.bond_pair[b as usize];
            self.bond_intact[b as usize] = false;
            self.intact_bonds -= 1;
            self.broken_bonds[i as usize] += 1;
            self.broken_bonds[j as usize] += 1;
            self.broken_by_mode[mode.index()] += 1;
            self.breaks.push(BondBreak {
                time: self.time,
                position: 0.5 * (self.position[i as usize] + self.position[j as usize]),
                mode,
                particles: [i, j],
            });
        }
        if !broken.is_empty() {
            self.rebuild = true;
        }
        broken
    }

    /// Pass 2: per-particle sums, water, structure, boundary springs and integration.
    fn integrate(&mut self, broken: Vec<(u32, FailureMode)>) -> StepProbe {
        let (dt, time) = (self.dt, self.time);
        let n = self.position.len();
        let mut position = std::mem::take(&mut self.position);
        let mut velocity = std::mem::take(&mut self.velocity);
        let mut velocity_half = std::mem::take(&mut self.velocity_half);
        let mut omega = std::mem::take(&mut self.omega);
        let mut omega_half = std::mem::take(&mut self.omega_half);
        let mut history = std::mem::take(&mut self.wall_history);
        let this = &*self;
        struct ChunkSum {
            force: DVec3,
            moment: DVec3,
            contacts: u32,
            max_move2: f64,
            /// Force on each panel [N] (empty without panels).
            panels: Vec<DVec3>,
            /// Force on the structure outside every panel [N].
            uncovered: DVec3,
        }
        // The structure's displacement and velocity over this step; contacts are found in the
        // mesh's own frame (the mesh only translates).
        let (u_s, v_s) = (self.structure_displacement, self.structure_velocity);
        let reference = self.structure_reference + u_s;
        let n_panels = self.panels.as_ref().map_or(0, |p| p.count());
        let sums: Vec<ChunkSum> = position
            .par_chunks_mut(CHUNK)
            .zip(velocity.par_chunks_mut(CHUNK))
            .zip(velocity_half.par_chunks_mut(CHUNK))
            .zip(omega.par_chunks_mut(CHUNK))
            .zip(omega_half.par_chunks_mut(CHUNK))
            .zip(history.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (((((x, v), vh), w), wh), hist))| {
                let mut sum = ChunkSum {
                    panels: vec![DVec3::ZERO; n_panels],
                    uncovered: DVec3::ZERO,
                    force: DVec3::ZERO,
                    moment: DVec3::ZERO,
                    contacts: 0,
                    max_move2: 0.0,
                };
                let mut found: Vec<MeshContact> = Vec::new();
                // The next step's wall history is built here and swapped in, so a particle in
                // contact reuses buffers instead of allocating each step.
                let mut next: Vec<(u32, DVec3)> = Vec::new();
                for k in 0..x.len() {
                    let i = c * CHUNK + k;
                    let (mut f, mut t) = (DVec3::ZERO, DVec3::ZERO);
                    sum_slots(&this.pair_inc, &this.pair_load, i, &mut f, &mut t);
                    sum_slots(&this.bond_inc, &this.bond_load, i, &mut f, &mut t);
                    let r = this.radius[i];
                    let m = this.mass[i];

                    // Water and gravity.
                    let floater = Floater {
                        position: x[k],
                        radius: r,
                        volume: this.volume[i],
                        height: this.height[i],
                        mass: m,
                    };
                    let wl = this.water.load(&floater, v[k], w[k], time);
                    f += wl.force;
                    t += wl.torque;

                    // Structure contacts, each with its tangential history kept by feature.
                    sphere_mesh_contacts(&this.mesh, &this.grid, x[k] - u_s, r, &mut found);
                    if !found.is_empty() || !hist[k].is_empty() {
                        let params = this.contact.wall(r, m);
                        next.clear();
                        for mc in &found {
                            let mut spring = hist[k]
                                .iter()
                                .find(|h| h.0 == mc.feature)
                                .map_or(DVec3::ZERO, |h| h.1);
                            let point = mc.point + u_s;
                            let arm = point - x[k];
                            let v_rel = v[k] + w[k].cross(arm) - v_s;
                            let fc = contact_force(
                                &params,
                                -mc.normal,
                                mc.overlap,
                                v_rel,
                                &mut spring,
                                dt,
                            );
                            f += fc;
                            t += arm.cross(fc);
                            sum.force -= fc;
                            sum.moment += (point - reference).cross(-fc);
                            sum.contacts += 1;
                            // Credit the contact to the panel holding its contact point.
                            match &this.panels {
                                Some(layout) => {
                                    let leg = this.leg_of_feature(mc.feature);
                                    match layout.panel_of(leg, mc.point) {
                                        Some(p) => sum.panels[p as usize] -= fc,
                                        None => sum.uncovered -= fc,
                                    }
                                }
                                None => sum.uncovered -= fc,
                            }
                            next.push((mc.feature, spring));
                        }
                        std::mem::swap(&mut hist[k], &mut next);
                    }

                    // Far-edge boundary spring (horizontal only: the far field floats freely).
                    let a = this.anchor_of[i];
                    if a != u32::MAX {
                        let an = &this.anchors[a as usize];
                        let mut d = x[k] - an.position(time);
                        let mut dv = v[k] - an.velocity_at(time);
                        d.z = 0.0;
                        dv.z = 0.0;
                        f += -an.stiffness * d - an.damping * dv;
                    }

                    let flags = this.flags[i];
                    if flags & LOADED != 0 {
                        if let Ok(e) = this.external.binary_search_by_key(&(i as u32), |e| e.0) {
                            f += this.external[e].1;
                        }
                    }
                    if flags & FIXED != 0 {
                        sum.max_move2 = sum
                            .max_move2
                            .max((x[k] - this.reference[i]).length_squared());
                        continue;
                    }
                    if this.local_damping > 0.0 {
                        let damp = |f: DVec3, v: DVec3| {
                            f - this.local_damping
                                * f.abs()
                                * DVec3::select(v.cmpne(DVec3::ZERO), v.signum(), DVec3::ZERO)
                        };
                        f = damp(f, vh[k]);
                        t = damp(t, wh[k]);
                    }
                    advance(
                        &mut x[k],
                        &mut vh[k],
                        &mut v[k],
                        f / (m + wl.added_mass),
                        dt,
                    );
                    let mut zero = DVec3::ZERO;
                    advance(&mut zero, &mut wh[k], &mut w[k], t / this.inertia[i], dt);
                    sum.max_move2 = sum
                        .max_move2
                        .max((x[k] - this.reference[i]).length_squared());
                }
                sum
            })
            .collect();
        debug_assert_eq!(n, position.len());
        self.position = position;
        self.velocity = velocity;
        self.velocity_half = velocity_half;
        self.omega = omega;
        self.omega_half = omega_half;
        self.wall_history = history;
        let mut probe = StepProbe {
            breaks: broken.len() as u32,
            ..StepProbe::default()
        };
        let mut max_move2 = 0.0f64;
        self.panel_forces.iter_mut().for_each(|f| *f = DVec3::ZERO);
        self.uncovered_force = DVec3::ZERO;
        for s in &sums {
            probe.force += s.force;
            probe.moment += s.moment;
            probe.structure_contacts += s.contacts;
            max_move2 = max_move2.max(s.max_move2);
            for (total, f) in self.panel_forces.iter_mut().zip(&s.panels) {
                *total += *f;
            }
            self.uncovered_force += s.uncovered;
        }
        // The structure answers the ice load of this step.
        match &self.motion {
            StructureMotion::Fixed => {}
            StructureMotion::Springs(osc) => {
                osc.step(&mut self.structure_state, probe.force, dt);
                self.structure_displacement = self.structure_state.displacement;
                self.structure_velocity = self.structure_state.velocity;
            }
            StructureMotion::Towed(v) => {
                self.structure_displacement += *v * dt;
                self.structure_velocity = *v;
                self.structure_state.displacement = self.structure_displacement;
                self.structure_state.velocity = *v;
            }
        }
        if max_move2 > 0.25 * self.skin * self.skin {
            self.rebuild = true;
        }
        self.time += dt;
        self.step += 1;
        probe
    }
}
