//! What a backend's state is, and what one step reports: the contract between the engines
//! and the run (checkpoints restore an [`EngineState`] into either backend; the run records
//! [`BondBreak`]s and sums [`StepProbe`]s), with the bond classes both backends upload.

use crate::physics::bond::{BondConst, BondState, FailureMode, MODES};
use crate::physics::structure_dynamics::StructureState;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use super::Model;

/// Structure contacts whose tangential history a particle keeps [-]: the engine state holds
/// this many slots per particle. A sphere touches a face, or at a crease or corner two or
/// three features; a contact past the slots still acts but starts its tangential spring
/// afresh each step (counted as a wall-slot overflow).
pub const WALL_SLOTS: usize = 4;

/// The mutable state of a simulation; field names are those of the CPU engine's `Simulation`. Its fields
/// are in the order of [`EngineStateRef`], which serializes to the same bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EngineState {
    /// Particle centres [m].
    pub position: Vec<DVec3>,
    /// Velocities v(t) [m/s].
    pub velocity: Vec<DVec3>,
    /// Half-step velocities v(t − Δt/2) [m/s].
    pub velocity_half: Vec<DVec3>,
    /// Angular velocities ω(t) [rad/s].
    pub omega: Vec<DVec3>,
    /// Half-step angular velocities ω(t − Δt/2) [rad/s].
    pub omega_half: Vec<DVec3>,
    /// Broken bonds per particle [-].
    pub broken_bonds: Vec<u32>,
    /// Per-particle flags (fixed, loaded).
    pub flags: Vec<u8>,
    /// External forces by particle [N].
    pub external: Vec<(u32, DVec3)>,
    /// Cundall local damping α [-].
    pub local_damping: f64,
    /// Structure-contact history slots: mesh feature per slot.
    pub wall_slot: Vec<u32>,
    /// Tangential spring per slot [m].
    pub wall_spring: Vec<DVec3>,
    /// Contacts that found no free slot [-].
    pub wall_slot_overflows: u64,
    /// Bond loads in the bond frame.
    pub bond_state: Vec<BondState>,
    /// Bond still intact, per bond.
    pub bond_intact: Vec<bool>,
    /// Contact candidate pairs, sorted.
    pub pairs: Vec<[u32; 2]>,
    /// Tangential spring per candidate pair [m].
    pub pair_spring: Vec<DVec3>,
    /// Positions at the last pair-list build [m].
    pub reference: Vec<DVec3>,
    /// The pair list is to be rebuilt before the next step.
    pub rebuild: bool,
    /// Structure displacement [m].
    pub structure_displacement: DVec3,
    /// Structure velocity [m/s].
    pub structure_velocity: DVec3,
    /// Structure state of the springs model.
    pub structure_state: StructureState,
    /// Time step Δt [s] (checked, not restored: it comes from the scenario).
    pub dt: f64,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken [-].
    pub step: u64,
    /// Breaks by mode [-].
    pub broken_by_mode: [u64; MODES],
    /// Breaks not yet taken.
    pub breaks: Vec<BondBreak>,
    /// The particles crushed at the structure, ascending (SPEC §2.4b).
    pub crushed: Vec<CrushedParticle>,
    /// Crushing pressure of the coming step [Pa] (infinite without crushing).
    pub crushing_pressure: f64,
    /// Sphere volume crushed away so far [m³].
    pub crushed_volume: f64,
    /// Sphere volume removed particles took with them [m³].
    pub removed_volume: f64,
    /// Particles removed by crushing so far [-].
    pub removed_particles: u64,
}

/// A particle that lost volume to crushing: what crushing changed of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrushedParticle {
    /// Particle id [-].
    pub particle: u32,
    /// Radius [m] (0 once removed).
    pub radius: f64,
    /// Mass [kg].
    pub mass: f64,
    /// Moment of inertia [kg·m²].
    pub inertia: f64,
    /// Represented volume [m³].
    pub volume: f64,
    /// Remaining fraction of its initial volume [-].
    pub remaining: f64,
}

/// Why a state does not fit a simulation.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("the checkpoint does not fit this model: {0}")]
pub struct SnapshotError(String);

impl SnapshotError {
    /// A state that does not fit, and why (another backend's restore).
    pub fn new(why: impl Into<String>) -> Self {
        SnapshotError(why.into())
    }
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
    /// Ice force on the structure carried by contacts held at the crushing limit [N].
    pub crushing_force: DVec3,
    /// Contacts held at the crushing limit [-].
    pub crushing_contacts: u32,
}

/// The forces on one particle in the last step, by origin [N].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ForceBreakdown {
    /// Particle–particle contacts [N].
    pub contact: DVec3,
    /// Bonds [N].
    pub bond: DVec3,
    /// Gravity, buoyancy, drag and waves [N].
    pub water: DVec3,
    /// Structure contacts (normal and tangential, tangential history not counted) [N].
    pub structure: DVec3,
    /// Far-edge boundary spring [N].
    pub boundary: DVec3,
}

impl ForceBreakdown {
    /// The origins with their names, in a fixed order.
    pub fn named(&self) -> [(&'static str, DVec3); 5] {
        [
            ("contact", self.contact),
            ("bond", self.bond),
            ("water", self.water),
            ("structure", self.structure),
            ("boundary", self.boundary),
        ]
    }
}

/// The bond classes of a model: for each bond its class, and for each class the bond law
/// (index into `model.bond_laws`) and the constants. One class per distinct (material, pair
/// of particle radii, masses and inertias): monodisperse ice has one per material, so the
/// hot loop does no square roots. The GPU backend uploads the same classes.
pub fn bond_classes(model: &Model) -> (Vec<u32>, Vec<(u8, BondConst)>) {
    let p = &model.particles;
    let mut classes: HashMap<[u64; 7], u32> = HashMap::new();
    let mut bond_consts: Vec<(u8, BondConst)> = Vec::new();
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
                bond_consts.push((
                    material,
                    BondConst::new(
                        &model.bond_laws[material as usize],
                        pa.radius,
                        pb.radius,
                        pa.mass,
                        pb.mass,
                        pa.inertia,
                        pb.inertia,
                    ),
                ));
                (bond_consts.len() - 1) as u32
            })
        })
        .collect();
    (bond_class, bond_consts)
}
