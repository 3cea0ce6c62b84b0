//! Builders: turn a validated scenario into particles, bonds and structure meshes.

pub mod floes;
pub mod level_ice;
pub mod mesh;
pub mod structure;

use crate::engine::neighbors::pairs_within;
use crate::physics::bond::BondLaw;
use crate::physics::contact::{particle_stiffness, ContactParams};
use crate::physics::timestep::auto_time_step;
use crate::physics::water::{Buoyancy, WaterLaw};
use crate::scenario::Scenario;
use glam::DVec3;
use mesh::{MeshError, TriMesh};

/// Why a scenario could not be built into a model.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The scenario has no ice body.
    #[error("the scenario has no ice: give ice.level, ice.floes or ice.ridge")]
    NoIce,
    /// The structure mesh is invalid.
    #[error("structure mesh: {0}")]
    Mesh(#[from] MeshError),
    /// The structure's contact grid could not be built.
    #[error("structure grid: {0}")]
    Grid(#[from] crate::engine::mesh_grid::GridError),
    /// A fixed time step larger than the stable automatic one.
    #[error("run.time_step = {given} must not exceed the automatic step Tbc/{divisor} = {auto:.3e} [s]: a larger step is unstable")]
    TimeStepTooLarge {
        /// Given step [s].
        given: f64,
        /// Automatic step [s].
        auto: f64,
        /// Divisor of Tbc.
        divisor: f64,
    },
    /// The ice overlaps the structure at the start.
    #[error("{count} ice particles start inside or touching the structure (first at x = {x:.3}, y = {y:.3}, z = {z:.3} m): move ice.level.position away from the structure")]
    InitialOverlap {
        /// Number of overlapping particles.
        count: usize,
        /// First overlapping particle [m].
        x: f64,
        /// [m]
        y: f64,
        /// [m]
        z: f64,
    },
}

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
    /// Dashpot Cb = ζn·√(2·m·Kb) [N·s/m].
    pub damping: f64,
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
}

impl ContactLaw {
    /// Parameters of the contact between particles a and b.
    pub fn pair(&self, ra: f64, rb: f64, ma: f64, mb: f64) -> ContactParams {
        let (ka, kb) = (
            particle_stiffness(self.youngs_modulus, ra),
            particle_stiffness(self.youngs_modulus, rb),
        );
        ContactParams::pair(
            ka,
            kb,
            ma,
            mb,
            self.restitution,
            self.stiffness_ratio,
            self.friction,
        )
    }

    /// Parameters of a particle's contact with the structure.
    pub fn wall(&self, r: f64, m: f64) -> ContactParams {
        ContactParams::wall(
            particle_stiffness(self.youngs_modulus, r),
            m,
            self.structure_restitution,
            self.stiffness_ratio,
            self.structure_friction,
        )
    }
}

/// Everything the engine needs to start: particles, bonds, structure, laws and time step.
#[derive(Debug, Clone)]
pub struct Model {
    /// Particles in storage order; a particle's id is its index here.
    pub particles: Vec<ParticleInit>,
    /// Bonded pairs (a < b), sorted.
    pub bonds: Vec<[u32; 2]>,
    /// Far-edge boundary springs.
    pub anchors: Vec<Anchor>,
    /// The structure surface.
    pub mesh: TriMesh,
    /// Reference point for moments [m].
    pub structure_reference: DVec3,
    /// Contact law.
    pub contact: ContactLaw,
    /// Bond law of the ice.
    pub bond: BondLaw,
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
    /// Modelled ice thickness (layers × layer spacing) [m].
    pub modelled_thickness: f64,
    /// Layers in the sheet [-].
    pub layers: usize,
}

/// Builds the model of a scenario.
pub fn build(s: &Scenario) -> Result<Model, BuildError> {
    let Some(ice) = s.ice.level.as_ref() else {
        return Err(BuildError::NoIce);
    };
    let lattice = level_ice::lattice(ice, s.ice.density / s.water.density);
    let r = 0.5 * lattice.diameter;
    let mass = s.ice.density * lattice.cell_volume;
    let particles: Vec<ParticleInit> = lattice
        .positions
        .iter()
        .map(|&position| ParticleInit {
            position,
            velocity: ice.velocity,
            radius: r,
            mass,
            inertia: 0.4 * mass * r * r,
            volume: lattice.cell_volume,
            height: lattice.layer_spacing,
        })
        .collect();
    let positions: Vec<DVec3> = particles.iter().map(|p| p.position).collect();
    let radii: Vec<f64> = particles.iter().map(|p| p.radius).collect();
    // Touching neighbours are bonded: centre distance within 1e-6·d of rA + rB.
    let bonds = pairs_within(&positions, &radii, 1e-6 * lattice.diameter, |_, _| true);

    let e = &s.element;
    let contact = ContactLaw {
        youngs_modulus: e.youngs_modulus,
        stiffness_ratio: e.stiffness_ratio,
        friction: e.friction,
        restitution: e.restitution,
        structure_friction: s.structure.friction,
        structure_restitution: e.structure_restitution,
    };
    let k = particle_stiffness(e.youngs_modulus, r);
    let zeta = crate::physics::contact::damping_ratio(e.restitution);
    let kb = ice.kb_kn * k;
    let anchors = lattice
        .far_edge
        .iter()
        .map(|&i| Anchor {
            particle: i,
            origin: positions[i as usize],
            velocity: ice.velocity,
            stiffness: kb,
            damping: zeta * (2.0 * mass * kb).sqrt(),
        })
        .filter(|_| kb > 0.0)
        .collect();

    let mesh = structure::structure_mesh(&s.structure)?;
    check_initial_overlap(&mesh, &positions, r)?;

    // Stiffest spring on one particle: the contact/bond Kn (a bond of λ ≤ 1 is not stiffer
    // than the contact, see physics::bond) plus a boundary spring in parallel.
    let auto_dt = auto_time_step(k, kb, mass, e.restitution, s.run.time_step_divisor);
    let dt = match s.run.time_step {
        Some(given) if given > auto_dt * (1.0 + 1e-9) => {
            return Err(BuildError::TimeStepTooLarge {
                given,
                auto: auto_dt,
                divisor: s.run.time_step_divisor,
            })
        }
        Some(given) => given,
        None => auto_dt,
    };
    let steps = (s.run.duration / dt).ceil() as u64;
    Ok(Model {
        particles,
        bonds,
        anchors,
        mesh,
        structure_reference: s.structure.position,
        contact,
        bond: BondLaw {
            youngs_modulus: e.youngs_modulus,
            stiffness_ratio: e.stiffness_ratio,
            radius_multiplier: e.bond_radius_multiplier,
            tensile_strength: e.bond_tensile_strength,
            shear_strength: e.bond_shear_strength,
            damping_ratio: e.bond_damping_ratio,
        },
        water: WaterLaw {
            density: s.water.density,
            gravity: s.water.gravity,
            current: s.water.current,
            drag_coefficient: e.drag_coefficient,
            added_mass_coefficient: e.added_mass_coefficient,
            rotational_drag_coefficient: e.rotational_drag_coefficient,
            buoyancy: Buoyancy::Prism,
        },
        dt,
        auto_dt,
        steps,
        skin: s.run.skin * lattice.diameter,
        modelled_thickness: lattice.thickness,
        layers: lattice.layers,
    })
}

/// Rejects a model whose ice starts in contact with the structure: the first step would
/// fire those particles off with the full overlap force.
fn check_initial_overlap(mesh: &TriMesh, positions: &[DVec3], r: f64) -> Result<(), BuildError> {
    let grid = crate::engine::mesh_grid::MeshGrid::new(mesh, 4.0 * r, r)?;
    let mut out = Vec::new();
    let mut first = None;
    let mut count = 0;
    for p in positions {
        crate::engine::mesh_grid::sphere_mesh_contacts(mesh, &grid, *p, r, &mut out);
        if !out.is_empty() {
            count += 1;
            first.get_or_insert(*p);
        }
    }
    match first {
        Some(p) => Err(BuildError::InitialOverlap {
            count,
            x: p.x,
            y: p.y,
            z: p.z,
        }),
        None => Ok(()),
    }
}
