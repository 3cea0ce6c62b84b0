//! The model: what the assembly of a scenario gives and every engine consumes (DESIGN.md,
//! scenario → assemble → model → engines): particles, bonds, the structure's mesh and its
//! contact grid, the panels, the laws and the time step, with the memory accounting, the
//! neighbour search the builders and the engines share, and the contract every backend
//! fulfils ([`backend::Backend`], [`state::EngineState`]). Nothing here reads a scenario or
//! knows an engine.

pub mod backend;
pub mod incidence;
pub mod memory;
pub mod mesh;
pub mod mesh_grid;
pub mod neighbors;
pub mod panels;
pub mod state;

use crate::physics::bond::BondLaw;
use crate::physics::contact::{particle_stiffness, ContactParams};
use crate::physics::crushing::CrushingLaw;
use crate::physics::structure_dynamics::Oscillator;
use crate::physics::water::WaterLaw;
use glam::DVec3;
use mesh::TriMesh;
use panels::PanelLayout;

/// A particle as built: initial state and the properties the engine needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleInit {
    /// Centre [m].
    pub position: DVec3,
    /// Velocity [m/s].
    pub velocity: DVec3,
    /// Radius [m].
    pub radius: f64,
    /// Mass (of the represented volume of ice) [kg].
    pub mass: f64,
    /// Moment of inertia (solid sphere of that mass, 2/5·m·r²) [kg·m²].
    pub inertia: f64,
    /// Represented volume [m³].
    pub volume: f64,
    /// Height of the represented prism [m].
    pub height: f64,
    /// The ice body it belongs to (index into [`Model::bodies`]).
    pub body: u32,
    /// Its contact material.
    pub material: Material,
}

/// Contact material of a particle: which friction its contacts use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Material {
    /// Sheet ice (level ice, floes, a ridge's consolidated layer): friction μ.
    Ice = 0,
    /// Ridge rubble: friction tan φ between two rubble particles.
    Rubble = 1,
}

/// What kind of ice body a body is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyKind {
    /// A level ice sheet (with an embedded ridge's consolidated layer).
    Level,
    /// One floe of a field.
    Floe,
    /// A ridge's sail and keel rubble.
    Rubble,
    /// One piece of a brash field.
    Brash,
}

/// One ice body of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct IceBody {
    /// Name shown in previews and summaries.
    pub name: String,
    /// Kind.
    pub kind: BodyKind,
}

/// Bond materials: index into [`Model::bond_laws`].
pub mod bond_material {
    /// Level ice and floes.
    pub const ICE: u8 = 0;
    /// A ridge's consolidated layer.
    pub const CONSOLIDATED: u8 = 1;
    /// Ridge rubble (cohesive bonds).
    pub const RUBBLE: u8 = 2;
}

/// A horizontal spring tying a far-edge particle to an anchor moving at the drift velocity
/// (the Kb/Kn boundary of SPEC §1.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// The tied particle's index.
    pub particle: u32,
    /// Anchor position at t = 0 [m].
    pub origin: DVec3,
    /// Anchor velocity [m/s].
    pub velocity: DVec3,
    /// Spring stiffness Kb = (Kb/Kn)·Kn [N/m].
    pub stiffness: f64,
    /// Dashpot Cb = √(m·Kb) [N·s/m]: the impedance of the boundary, so that a wave reaching
    /// the far edge leaves the sheet instead of reflecting into it (a viscous absorbing
    /// boundary, Lysmer & Kuhlemeyer 1969; for Kb = Kn it is the lattice's impedance √(m·Kn)).
    pub damping: f64,
    /// Start-up time over which the anchor velocity grows linearly from 0 to `velocity` [s].
    pub ramp_time: f64,
}

impl Anchor {
    /// Anchor position at time `t` [s] [m]: origin + V·(t − T/2) after the ramp of T, and
    /// origin + V·t²/(2T) during it.
    pub fn position(&self, t: f64) -> DVec3 {
        let travel = if t < self.ramp_time {
            0.5 * t * t / self.ramp_time
        } else {
            t - 0.5 * self.ramp_time
        };
        self.origin + self.velocity * travel
    }

    /// Anchor velocity at time `t` [s] [m/s]: V·min(1, t/T).
    pub fn velocity_at(&self, t: f64) -> DVec3 {
        self.velocity * ramp_factor(t, self.ramp_time)
    }
}

/// Time [s] for a sheet that ramps up to `velocity` V [m/s] over `ramp_time` T [s] to travel
/// `distance` [m]: √(2·s·T/V) within the ramp, s/V + T/2 after it.
pub fn travel_time(distance: f64, velocity: f64, ramp_time: f64) -> f64 {
    if distance <= 0.5 * velocity * ramp_time {
        (2.0 * distance * ramp_time / velocity).sqrt()
    } else {
        distance / velocity + 0.5 * ramp_time
    }
}

/// The start-up factor min(1, t/T) of a drift that ramps up over `ramp_time` T [s] [-].
pub fn ramp_factor(t: f64, ramp_time: f64) -> f64 {
    if t < ramp_time {
        t / ramp_time
    } else {
        1.0
    }
}

/// Contact parameters that do not depend on the pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// Elastic modulus E [Pa] (per-particle stiffness k = E·π·r/2).
    pub youngs_modulus: f64,
    /// Ks/Kn [-].
    pub stiffness_ratio: f64,
    /// Particle–particle friction μ [-].
    pub friction: f64,
    /// Particle–particle restitution e [-].
    pub restitution: f64,
    /// Particle–structure friction [-].
    pub structure_friction: f64,
    /// Particle–structure restitution [-].
    pub structure_restitution: f64,
    /// Friction between two rubble particles, tan φ [-].
    pub rubble_friction: f64,
    /// Rolling resistance coefficient μr of particle–particle and particle–structure
    /// contacts [-].
    pub rolling_friction: f64,
}

impl ContactLaw {
    /// Parameters of the contact between particles a and b of materials `qa`, `qb`
    /// ([`Material`] as u8): rubble on rubble slides with tan φ, anything else with μ.
    pub fn pair(&self, ra: f64, rb: f64, ma: f64, mb: f64, qa: u8, qb: u8) -> ContactParams {
        let (ka, kb) = (
            particle_stiffness(self.youngs_modulus, ra),
            particle_stiffness(self.youngs_modulus, rb),
        );
        let rubble = Material::Rubble as u8;
        let friction = if qa == rubble && qb == rubble {
            self.rubble_friction
        } else {
            self.friction
        };
        ContactParams::pair(
            ka,
            kb,
            ma,
            mb,
            self.restitution,
            self.stiffness_ratio,
            friction,
        )
        // Solid spheres, I = 2/5·m·r², as the builder gives every particle.
        .with_rolling(
            self.rolling_friction,
            ra,
            rb,
            0.4 * ma * ra * ra,
            0.4 * mb * rb * rb,
        )
    }

    /// Parameters of a particle's contact with the structure, with the particles' rolling
    /// resistance μr against the structure too (R* = r, I* = 2/5·m·r²).
    pub fn wall(&self, r: f64, m: f64) -> ContactParams {
        ContactParams::wall(
            particle_stiffness(self.youngs_modulus, r),
            m,
            self.structure_restitution,
            self.stiffness_ratio,
            self.structure_friction,
        )
        .with_wall_rolling(self.rolling_friction, r, 0.4 * m * r * r)
    }
}

/// Everything the engine needs to start: particles, bonds, structure, laws and time step.
#[derive(Debug, Clone)]
pub struct Model {
    /// Particles in storage order; a particle's id is its index here.
    pub particles: Vec<ParticleInit>,
    /// The ice bodies (level sheet, floes, rubble).
    pub bodies: Vec<IceBody>,
    /// Bonded pairs (a < b), sorted.
    pub bonds: Vec<[u32; 2]>,
    /// Bond material of each bond (index into `bond_laws`, see [`bond_material`]).
    pub bond_material: Vec<u8>,
    /// Bond laws by material.
    pub bond_laws: Vec<BondLaw>,
    /// Far-edge boundary springs.
    pub anchors: Vec<Anchor>,
    /// The structure surface.
    pub mesh: TriMesh,
    /// The leg each mesh vertex belongs to (a composite's part: its panels stand on it).
    pub leg_of_vertex: Vec<u32>,
    /// Names of the parts whose loads are reported one by one (`ice_force_parts.csv`): a
    /// composite's parts, or one part, `structure`, for a single shape on any legs.
    pub part_names: Vec<String>,
    /// The part (index into `part_names`) each mesh vertex belongs to.
    pub part_of_vertex: Vec<u32>,
    /// How the structure moves.
    pub motion: StructureMotion,
    /// Local-force panels, if any.
    pub panels: Option<PanelLayout>,
    /// Reference point for moments [m].
    pub structure_reference: DVec3,
    /// Contact law.
    pub contact: ContactLaw,
    /// Water and gravity.
    pub water: WaterLaw,
    /// Time step Δt [s].
    pub dt: f64,
    /// Automatic time step (for the summary, even when Δt was fixed) [s].
    pub auto_dt: f64,
    /// Number of steps for the scenario's duration [-].
    pub steps: u64,
    /// Verlet skin [m].
    pub skin: f64,
    /// The crushing contact at the structure, if on.
    pub crushing: Option<Crushing>,
    /// Modelled level-ice thickness (layers × layer spacing) [m]; 0 without level ice.
    pub modelled_thickness: f64,
    /// Layers in the level sheet [-]; 0 without level ice.
    pub layers: usize,
    /// Particle diameter of the level sheet as built (adjusted to fill its thickness with
    /// whole layers, `assemble::packing::layer_fit`) [m]; 0 without level ice.
    pub level_diameter: f64,
}

/// The crushing contact of a model (SPEC §2.4b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crushing {
    /// Crushing pressure, pressure–area exponent and removal fraction.
    pub law: CrushingLaw,
    /// Ice thickness h of the nominal contact area A_nom = h × width [m].
    pub thickness: f64,
}

/// How the structure moves in the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum StructureMotion {
    /// Fixed.
    Fixed,
    /// On springs, driven by the ice load.
    Springs(Oscillator),
    /// At a constant velocity [m/s].
    Towed(DVec3),
}

/// The one part of a structure that is not a composite, in `ice_force_parts.csv` [-].
pub const SINGLE_PART_NAME: &str = "structure";

#[cfg(test)]
mod tests {
    // Rule: a ramped anchor moves as origin + V·t²/(2T) then origin + V·(t − T/2), and the
    // travel time inverts that motion.
    use super::*;

    fn anchor(ramp_time: f64) -> Anchor {
        Anchor {
            particle: 0,
            origin: DVec3::new(1.0, 2.0, 0.0),
            velocity: DVec3::new(2.0, 0.0, 0.0),
            stiffness: 1.0,
            damping: 1.0,
            ramp_time,
        }
    }

    #[test]
    fn ramped_anchor_accelerates_uniformly_then_drifts() {
        let a = anchor(0.5);
        assert_eq!(a.position(0.0), a.origin);
        assert_eq!(a.velocity_at(0.0), DVec3::ZERO);
        // Half-way through the ramp: v = V/2, travel V·t²/(2T).
        assert!((a.velocity_at(0.25).x - 1.0).abs() < 1e-15);
        assert!((a.position(0.25).x - (1.0 + 2.0 * 0.0625 / 1.0)).abs() < 1e-15);
        // Continuous at the end of the ramp, then V·(t − T/2).
        let eps = 1e-9;
        assert!((a.position(0.5 - eps) - a.position(0.5 + eps)).length() < 1e-8);
        assert!((a.position(2.0).x - (1.0 + 2.0 * 1.75)).abs() < 1e-12);
        assert_eq!(a.velocity_at(2.0), a.velocity);
        // No ramp: the plain drift.
        let b = anchor(0.0);
        assert_eq!(b.position(3.0), b.origin + 3.0 * b.velocity);
        assert_eq!(b.velocity_at(0.0), b.velocity);
    }

    #[test]
    fn travel_time_inverts_the_ramped_motion() {
        let a = anchor(0.5);
        for s in [0.01, 0.2, 0.5, 0.9, 3.0] {
            let t = travel_time(s, 2.0, 0.5);
            assert!(((a.position(t) - a.origin).x - s).abs() < 1e-12, "s = {s}");
        }
        assert!((travel_time(3.0, 2.0, 0.0) - 1.5).abs() < 1e-15);
    }
}
