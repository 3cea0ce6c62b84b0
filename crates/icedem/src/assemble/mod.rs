//! The assembly: turns a validated scenario into a [`Model`] (particles, bonds, structure
//! meshes, laws and time step) for the engines.

pub mod brash;
mod draws;
pub mod first_contact;
pub mod floes;
pub mod level_ice;
#[cfg(test)]
mod mesh_fuzz;
pub mod mesh_io;
pub mod packing;
pub mod ridge;
pub mod structure;

use crate::model::memory::{self, format_bytes, format_count};
use crate::model::mesh::{MeshError, TriMesh};
use crate::model::neighbors::pairs_within;
use crate::model::panels::PanelLayout;
use crate::model::{
    bond_material, ramp_factor, Anchor, BodyKind, ContactLaw, Crushing, IceBody, Material, Model,
    ParticleInit, StructureMotion, SINGLE_PART_NAME,
};
use crate::physics::bond::{BondFailure, BondLaw};
use crate::physics::contact::particle_stiffness;
use crate::physics::structure_dynamics::Oscillator;
use crate::physics::timestep::auto_time_step;
use crate::physics::water::{Buoyancy, WaterLaw};
use crate::physics::wave::WaveKinematics;
use crate::scenario::Dynamics;
use crate::scenario::{LevelIce, Packing, Ridge, Scenario};
use glam::DVec3;

/// Why a scenario could not be built into a model.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The scenario has no ice body.
    #[error("the scenario has no ice: give ice.level, ice.floes, ice.ridge or ice.brash")]
    NoIce,
    // The wrapped errors are part of the message and not also a `source()` (no `#[from]`),
    // so a printed error chain says each cause once.
    /// The structure mesh is invalid.
    #[error("structure mesh: {0}")]
    Mesh(MeshError),
    /// The structure's contact grid could not be built.
    #[error("structure grid: {0}")]
    Grid(crate::model::mesh_grid::GridError),
    /// The floe field cannot be generated.
    #[error("ice.floes: {0}")]
    Floes(floes::FloeError),
    /// The ridge cannot be laid out.
    #[error("ice.ridge: {0}")]
    Ridge(ridge::RidgeError),
    /// The brash field cannot be generated.
    #[error("ice.brash: {0}")]
    Brash(brash::BrashError),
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
    /// The model would hold more particles or bonds than the engine can index.
    #[error("{part} gives {} particles and {} bonds, more than the engine can index ({} particles, {} bonds: u32 ids): use {}", format_count(estimate.particles), format_count(estimate.bonds), format_count(memory::MAX_PARTICLES), format_count(memory::MAX_BONDS), estimate.largest.advice)]
    TooManyParticles {
        /// The count.
        estimate: Estimate,
        /// The ice body's key and particle diameter, as `ice.level.particle_diameter = 0.1 [m]`.
        part: String,
    },
    /// The model would need more memory than this process may use.
    #[error("{part} gives {} particles and {} bonds, which need {} ({:.0} bytes per particle with its bonds, {} for the structure mesh), but {limit}: use {}, or set --max-memory", format_count(estimate.particles), format_count(estimate.bonds), format_bytes(estimate.bytes), (estimate.bytes - estimate.mesh_bytes()) / estimate.particles.max(1.0), format_bytes(estimate.mesh_bytes()), estimate.largest.advice)]
    TooMuchMemory {
        /// The count and its memory.
        estimate: Estimate,
        /// The ice body's key and particle diameter, as `ice.level.particle_diameter = 0.1 [m]`.
        part: String,
        /// The memory this process may use.
        limit: memory::Limit,
    },
    /// An ice body so far from the origin that its coordinates cannot resolve its particles.
    #[error("{key}.position = [{}, {}] [m] lies too far from the origin for particles of {} m: the ice must lie within {} particle diameters ({} m) of it, or coordinates cannot tell neighbouring particles apart; move the ice and the structure nearer the origin", memory::format_value(position[0]), memory::format_value(position[1]), memory::format_value(*diameter), memory::format_value(MAX_REACH_IN_DIAMETERS), memory::format_value(MAX_REACH_IN_DIAMETERS * diameter))]
    TooFarOut {
        /// The ice body's key (`ice.level`, `ice.floes`, `ice.ridge`).
        key: &'static str,
        /// Its position [m].
        position: [f64; 2],
        /// Its particle diameter [m].
        diameter: f64,
    },
    /// The structure's surface, as placed, reaches beyond the model's domain.
    #[error("the structure as placed spans x = {lo_x:e}..{hi_x:e}, y = {lo_y:e}..{hi_y:e}, z = {lo_z:e}..{hi_z:e} m, beyond ±{limit:e} [m]: {reason}; reduce structure.scale or move structure.position / structure.translation")]
    OutsideDomain {
        /// Lowest corner of the structure's bounding box [m].
        lo_x: f64,
        /// [m]
        lo_y: f64,
        /// [m]
        lo_z: f64,
        /// Highest corner [m].
        hi_x: f64,
        /// [m]
        hi_y: f64,
        /// [m]
        hi_z: f64,
        /// The domain's half-width [m].
        limit: f64,
        /// Why the domain is limited.
        reason: String,
    },
    /// The ice overlaps the structure at the start.
    #[error("{count} ice particles start inside or touching the structure ({inside} of them inside its closed surface; first at x = {x:.3}, y = {y:.3}, z = {z:.3} m): move the ice (ice.*.position) or the structure (structure.position) so that they start apart")]
    InitialOverlap {
        /// Number of particles inside or touching the structure.
        count: usize,
        /// How many of them lie wholly inside the closed surface (0 for an open mesh).
        inside: usize,
        /// First overlapping particle [m].
        x: f64,
        /// [m]
        y: f64,
        /// [m]
        z: f64,
    },
}

impl From<MeshError> for BuildError {
    fn from(e: MeshError) -> Self {
        BuildError::Mesh(e)
    }
}

impl From<crate::model::mesh_grid::GridError> for BuildError {
    fn from(e: crate::model::mesh_grid::GridError) -> Self {
        BuildError::Grid(e)
    }
}

impl From<floes::FloeError> for BuildError {
    fn from(e: floes::FloeError) -> Self {
        BuildError::Floes(e)
    }
}

impl From<brash::BrashError> for BuildError {
    fn from(e: brash::BrashError) -> Self {
        BuildError::Brash(e)
    }
}

impl From<ridge::RidgeError> for BuildError {
    fn from(e: ridge::RidgeError) -> Self {
        BuildError::Ridge(e)
    }
}

/// Particles and bonds being assembled from the ice bodies.
#[derive(Default)]
struct Assembly {
    particles: Vec<ParticleInit>,
    bodies: Vec<IceBody>,
    bonds: Vec<[u32; 2]>,
    bond_material: Vec<u8>,
}

impl Assembly {
    /// Adds a body. `class[i]` is particle i's bond class (a [`bond_material`] value); two
    /// particles are bonded when their centre distance is within (rA + rB)·(1 + gap) with
    /// gap = `sheet_gap` (the packing's [`packing::bond_gap`]) between sheet particles of one
    /// class and [`RUBBLE_GAP`] otherwise, and the bond takes the larger class (rubble ties are weaker than
    /// consolidated ice, which may differ from level ice).
    fn add_body(
        &mut self,
        body: IceBody,
        particles: Vec<ParticleInit>,
        class: &[u8],
        sheet_gap: f64,
    ) {
        let id = self.bodies.len() as u32;
        self.bodies.push(body);
        let first = self.particles.len() as u32;
        let positions: Vec<DVec3> = particles.iter().map(|p| p.position).collect();
        let radii: Vec<f64> = particles.iter().map(|p| p.radius).collect();
        let r_max = radii.iter().cloned().fold(0.0, f64::max);
        // Within one lattice, neighbours touch exactly; across lattices (rubble, or level ice
        // against a consolidated layer of another thickness, whose layer planes are offset
        // vertically by up to d/2) they are a little apart.
        let gap = |a: usize, b: usize| {
            if class[a] == class[b] && class[a] != bond_material::RUBBLE {
                sheet_gap
            } else {
                RUBBLE_GAP
            }
        };
        let reach = 2.0 * r_max * RUBBLE_GAP.max(sheet_gap);
        for [a, b] in pairs_within(&positions, &radii, reach, |a, b| {
            let (a, b) = (a as usize, b as usize);
            (positions[b] - positions[a]).length() <= (radii[a] + radii[b]) * (1.0 + gap(a, b))
        }) {
            self.bond_material
                .push(class[a as usize].max(class[b as usize]));
            self.bonds.push([first + a, first + b]);
        }
        self.particles.extend(
            particles
                .into_iter()
                .map(|p| ParticleInit { body: id, ..p }),
        );
    }
}

/// Rubble sits on a jittered lattice with gaps (radius 0.45·d, jitter ≤ 0.05·d): face
/// neighbours are within (rA + rB)·1.25, diagonal ones (√2·d) are not.
const RUBBLE_GAP: f64 = 0.25;

/// A particle of sheet ice representing a lattice cell.
fn ice_particle(
    position: DVec3,
    velocity: DVec3,
    diameter: f64,
    cell_volume: f64,
    layer_spacing: f64,
    density: f64,
) -> ParticleInit {
    let r = 0.5 * diameter;
    let mass = density * cell_volume;
    ParticleInit {
        position,
        velocity,
        radius: r,
        mass,
        inertia: 0.4 * mass * r * r,
        volume: cell_volume,
        height: layer_spacing,
        body: 0,
        material: Material::Ice,
    }
}

/// The ridge moved by less than half a particle diameter so that its lattice columns line up
/// with the level sheet's (see [`ridge::is_aligned_with`]): the consolidated layer then meets
/// the sheet face to face, one diameter apart.
fn aligned_ridge(r: &Ridge, ice: &LevelIce) -> Ridge {
    let d = ice.particle_diameter;
    let (x0, y0) = (ice.position[0], ice.position[1]);
    let mut r = r.clone();
    r.position[0] = x0 + (((r.position[0] - x0) / d - 0.5).round() + 0.5) * d;
    r.position[1] = y0 + ((r.position[1] - y0) / d).round() * d;
    r
}

/// The particles of a ridge layout and their bond classes: the consolidated layer is sheet
/// ice (class CONSOLIDATED), sail and keel are rubble.
fn ridge_particles(
    rp: &ridge::RidgeParticles,
    velocity: DVec3,
    density: f64,
) -> (Vec<ParticleInit>, Vec<u8>) {
    let mut particles = Vec::with_capacity(rp.positions.len());
    let mut class = Vec::with_capacity(rp.positions.len());
    for k in 0..rp.positions.len() {
        let rubble = rp.parts[k] != ridge::RidgePart::Consolidated;
        let mut p = ice_particle(
            rp.positions[k],
            velocity,
            2.0 * rp.radii[k],
            rp.cell_volume[k],
            rp.layer_spacing,
            density,
        );
        if rubble {
            p.material = Material::Rubble;
        }
        particles.push(p);
        class.push(if rubble {
            bond_material::RUBBLE
        } else {
            bond_material::CONSOLIDATED
        });
    }
    (particles, class)
}

/// The failure criteria of the scenario's model (SPEC §2.2b) with friction angle `phi` [rad]
/// and the compressive strength σcb scaled by `scale` [-].
pub fn bond_failure(e: &crate::scenario::Element, phi: f64, scale: f64) -> BondFailure {
    match e.failure {
        crate::scenario::FailureModel::Seed => BondFailure::Seed,
        crate::scenario::FailureModel::MohrCoulomb => BondFailure::MohrCoulomb {
            friction: phi.tan(),
            compressive_strength: e.bond_compressive_strength * scale,
        },
    }
}

/// What a scenario's model will hold, counted from its geometry before anything is
/// allocated ([`estimate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Particles, an upper bound within a lattice row or so per layer [-].
    pub particles: f64,
    /// Bonds, an upper bound (every particle with the bonds of one inside its lattice) [-].
    pub bonds: f64,
    /// Memory of the model and its engine state, [`memory::model_bytes`], with the structure
    /// mesh's, [`memory::mesh_bytes`] [bytes].
    pub bytes: f64,
    /// The ice body with the most particles: what to change when the model is too large.
    pub largest: EstimatePart,
    /// The structure's mesh, counted before it is read ([`structure::mesh_count`]); boxed,
    /// so the errors that carry an estimate stay small.
    pub mesh: Box<structure::MeshCount>,
}

/// One ice body of an [`Estimate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatePart {
    /// Its scenario key (`ice.level`, `ice.floes`, `ice.ridge`).
    pub key: &'static str,
    /// Its particles [-].
    pub particles: f64,
    /// Its particle diameter as given [m].
    pub particle_diameter: f64,
    /// What to change for fewer particles, in words naming the keys.
    pub advice: &'static str,
}

impl Estimate {
    /// The body's key and diameter for a message: `ice.level.particle_diameter = 0.1 [m]`.
    fn part(&self) -> String {
        format!(
            "{}.particle_diameter = {} [m]",
            self.largest.key,
            memory::format_value(self.largest.particle_diameter)
        )
    }

    /// Memory of the structure mesh, its engine copy and contact grid [bytes].
    pub fn mesh_bytes(&self) -> f64 {
        memory::mesh_bytes(self.mesh.triangles, self.mesh.vertices)
    }

    /// Refuses a model the engine cannot index, or one that needs more memory than `limit`
    /// (naming the mesh when it takes the larger share).
    pub fn check(&self, limit: memory::Limit) -> Result<(), BuildError> {
        // `at_most` is false for NaN, so a NaN count is refused too.
        if !(at_most(self.particles, memory::MAX_PARTICLES)
            && at_most(self.bonds, memory::MAX_BONDS))
        {
            return Err(BuildError::TooManyParticles {
                part: self.part(),
                estimate: self.clone(),
            });
        }
        if !at_most(self.bytes, limit.bytes) {
            if self.mesh_bytes() > self.bytes - self.mesh_bytes() {
                return Err(BuildError::Mesh(MeshError::TooLarge {
                    source_text: self.mesh.source.clone(),
                    triangles: self.mesh.triangles,
                    bytes: self.mesh_bytes(),
                    total: self.bytes,
                    limit,
                }));
            }
            return Err(BuildError::TooMuchMemory {
                part: self.part(),
                estimate: self.clone(),
                limit,
            });
        }
        Ok(())
    }
}

/// `value` ≤ `max`, false when either is NaN: a limit check that refuses NaN.
pub fn at_most(value: f64, max: f64) -> bool {
    value <= max
}

/// Farthest an ice body may reach from the origin, in its particle diameters [-]: f64
/// coordinates there resolve 1e7·d·2⁻⁵² ≈ 2e-9·d, still well below the smallest contact
/// overlaps that matter (1e-6·d). Beyond about 4.5e15·d neighbouring lattice sites round to
/// one point and every particle bonds to every other.
pub const MAX_REACH_IN_DIAMETERS: f64 = 1e7;

/// Refuses an ice body at `position` [m] reaching `extent` [m] beyond it whose coordinates
/// cannot resolve particles of `diameter` [m].
fn within_reach(
    key: &'static str,
    position: [f64; 2],
    extent: f64,
    diameter: f64,
) -> Result<(), BuildError> {
    let reach = position[0].abs().max(position[1].abs()) + extent;
    if !at_most(reach, MAX_REACH_IN_DIAMETERS * diameter) {
        return Err(BuildError::TooFarOut {
            key,
            position,
            diameter,
        });
    }
    Ok(())
}

/// The generated ice bodies [`plan`] hands to the builder.
#[derive(Default)]
struct Fields {
    floes: Option<Vec<floes::Floe>>,
    brash: Option<Vec<brash::Piece>>,
}

/// The particles of each ice body of a scenario, counted from the geometry (the floe field
/// and the brash field are generated: they are small, at most [`floes::MAX_FLOES`] outlines
/// and [`brash::MAX_PIECES`] pieces), and the floes and pieces themselves for the builder.
fn plan(s: &Scenario) -> Result<(Estimate, Fields), BuildError> {
    let draft_ratio = s.ice.density / s.water.density;
    let mut parts: Vec<(EstimatePart, f64)> = Vec::new();
    // (key, position [m], extent [m], diameter [m]) of each body, for `within_reach`.
    let mut reach = Vec::new();
    if let Some(ice) = &s.ice.level {
        reach.push((
            "ice.level",
            ice.position,
            ice.length.max(ice.width),
            ice.particle_diameter,
        ));
        let n = level_ice::count(ice);
        parts.push((
            EstimatePart {
                key: "ice.level",
                particles: n,
                particle_diameter: ice.particle_diameter,
                advice: "a larger ice.level.particle_diameter or a smaller sheet (ice.level.length, width, thickness)",
            },
            packing::bonds_per_particle(ice.packing),
        ));
    }
    if let Some(r) = &s.ice.ridge {
        // Embedded in level ice, the ridge replaces part of the sheet: counting both bounds it.
        let r = match &s.ice.level {
            Some(ice) => aligned_ridge(r, ice),
            None => r.clone(),
        };
        reach.push(("ice.ridge", r.position, r.length, r.particle_diameter));
        let n = ridge::count(&r, draft_ratio)?;
        parts.push((
            EstimatePart {
                key: "ice.ridge",
                particles: n,
                particle_diameter: r.particle_diameter,
                advice: "a larger ice.ridge.particle_diameter or a smaller ridge (ice.ridge.length, keel_depth, sail_height)",
            },
            // The consolidated layer is cubic, rubble bonds its face neighbours only.
            packing::bonds_per_particle(Packing::Cubic),
        ));
    }
    let mut field = Fields::default();
    if let Some(b) = &s.ice.brash {
        reach.push((
            "ice.brash",
            b.position,
            b.length.max(b.width),
            b.size_min / f64::from(b.max_particles_across),
        ));
        let pieces = brash::generate(b, draft_ratio, s.run.seed)?;
        let smallest = pieces
            .iter()
            .map(brash::Piece::particle_diameter)
            .fold(f64::INFINITY, f64::min);
        parts.push((
            EstimatePart {
                key: "ice.brash",
                particles: brash::count(&pieces),
                particle_diameter: smallest,
                advice: "larger pieces (ice.brash.size_mean), a smaller ice.brash.max_particles_across or a smaller field (ice.brash.length, width, concentration, layer_thickness)",
            },
            // A cluster is a square grid bonded to its face neighbours.
            packing::bonds_per_particle(Packing::Cubic),
        ));
        field.brash = Some(pieces);
    }
    if let Some(f) = &s.ice.floes {
        reach.push((
            "ice.floes",
            f.position,
            f.length.max(f.width),
            f.particle_diameter,
        ));
        let generated = floes::generate(f, s.run.seed)?;
        let n = generated
            .iter()
            .map(|floe| floes::count(floe, f.particle_diameter, f.packing))
            .sum();
        parts.push((
            EstimatePart {
                key: "ice.floes",
                particles: n,
                particle_diameter: f.particle_diameter,
                advice: "a larger ice.floes.particle_diameter, thinner floes or a smaller field (ice.floes.length, width, concentration)",
            },
            packing::bonds_per_particle(f.packing),
        ));
        field.floes = Some(generated);
    }
    let Some(largest) = parts
        .iter()
        .map(|(p, _)| *p)
        .max_by(|a, b| a.particles.total_cmp(&b.particles))
    else {
        return Err(BuildError::NoIce);
    };
    let particles: f64 = parts.iter().map(|(p, _)| p.particles).sum();
    let bonds: f64 = parts.iter().map(|(p, per)| p.particles * per).sum();
    // A body too large to count is refused by its count ([`Estimate::check`]), the more
    // useful message: a sheet 1e9 m long is too far out too, but the fix is fewer particles.
    if at_most(particles, memory::MAX_PARTICLES) {
        for (key, position, extent, diameter) in reach {
            within_reach(key, position, extent, diameter)?;
        }
    }
    let mesh = structure::mesh_count(&s.structure)?;
    Ok((
        Estimate {
            particles,
            bonds,
            bytes: memory::model_bytes(particles, bonds)
                + memory::mesh_bytes(mesh.triangles, mesh.vertices),
            largest,
            mesh: Box::new(mesh),
        },
        field,
    ))
}

/// The regular wave of a scenario, if any, and its start-up ramp [s] (one period): what the
/// engine's water runs (also what the viewer draws as the surface).
pub fn wave(s: &Scenario) -> Option<(WaveKinematics, f64)> {
    s.water.wave.map(|w| {
        (
            WaveKinematics::new(w.length, w.height, w.depth, w.direction, s.water.gravity),
            w.period,
        )
    })
}

/// Counts the particles and bonds of a scenario's model and the memory they need, from the
/// geometry, before anything is allocated. [`build`] refuses a model beyond
/// [`Estimate::check`] with [`memory::limit`].
pub fn estimate(s: &Scenario) -> Result<Estimate, BuildError> {
    Ok(plan(s)?.0)
}

/// Builds the model of a scenario, after [`estimate`] has shown that it fits the engine's
/// indices and this process's [`memory::limit`].
pub fn build(s: &Scenario) -> Result<Model, BuildError> {
    let (estimate, field) = plan(s)?;
    estimate.check(memory::limit())?;
    assemble(s, field)
}

/// Builds the model of a scenario whose size [`plan`] has checked; `fields` are the floe and
/// brash fields it generated.
fn assemble(s: &Scenario, fields: Fields) -> Result<Model, BuildError> {
    let e = &s.element;
    let draft_ratio = s.ice.density / s.water.density;
    let mut asm = Assembly::default();
    let mut sheet = Sheet::default();
    if let Some(ice) = &s.ice.level {
        sheet = add_level_ice(&mut asm, s, ice, draft_ratio)?;
    } else if let Some(r) = &s.ice.ridge {
        let rp = ridge::layout(r, draft_ratio, s.run.seed)?;
        let (particles, class) = ridge_particles(&rp, r.velocity, s.ice.density);
        asm.add_body(
            IceBody {
                name: "ridge".into(),
                kind: BodyKind::Rubble,
            },
            particles,
            &class,
            packing::LATTICE_GAP,
        );
    }
    if let (Some(b), Some(pieces)) = (&s.ice.brash, &fields.brash) {
        add_brash(&mut asm, b, pieces, s.ice.density);
    }
    if let (Some(f), Some(field)) = (&s.ice.floes, &fields.floes) {
        add_floes(&mut asm, s, f, field, draft_ratio);
    }
    if asm.particles.is_empty() {
        return Err(BuildError::NoIce);
    }
    let contact = contact_law(s);
    let bond_laws = bond_laws(s);
    let placed = place_structure(s)?;
    check_initial_overlap(&placed.mesh, &asm.particles)?;
    let r_max = asm.particles.iter().map(|p| p.radius).fold(0.0, f64::max);
    let (dt, auto_dt) = time_step(s, &asm.particles, &sheet.anchors)?;
    let steps = (s.run.duration / dt).ceil() as u64;
    let Assembly {
        particles,
        bodies,
        bonds,
        bond_material,
    } = asm;
    let Sheet {
        anchors,
        modelled_thickness,
        layers,
        level_diameter,
    } = sheet;
    Ok(Model {
        particles,
        bodies,
        bonds,
        bond_material,
        bond_laws: bond_laws.to_vec(),
        anchors,
        mesh: placed.mesh,
        leg_of_vertex: placed.leg_of_vertex,
        part_names: placed.part_names,
        part_of_vertex: placed.part_of_vertex,
        motion: structure_motion(&s.structure.dynamics),
        panels: placed.panels,
        structure_reference: s.structure.position,
        contact,
        water: water_law(s),
        dt,
        auto_dt,
        steps,
        skin: s.run.skin * 2.0 * r_max,
        crushing: e.crushing.map(|k| Crushing {
            law: k.law(s.ice.compressive_strength),
            // A_nom = h × width: the level sheet's modelled thickness, or for floes, rubble
            // and brash alone the largest particle diameter.
            thickness: if modelled_thickness > 0.0 {
                modelled_thickness
            } else {
                2.0 * r_max
            },
        }),
        modelled_thickness,
        layers,
        level_diameter,
    })
}

/// What the level sheet leaves to the model beside its particles: the boundary springs of its
/// far edge and its lattice's figures (all zero, no anchors, without a level sheet).
#[derive(Default)]
struct Sheet {
    anchors: Vec<Anchor>,
    /// Modelled thickness of the lattice [m].
    modelled_thickness: f64,
    /// Particle layers through the thickness [-].
    layers: usize,
    /// Lattice particle diameter [m].
    level_diameter: f64,
}

/// Adds the level sheet (with an embedded ridge in place of the sheet where its consolidated
/// layer lies) as one body, and returns its far-edge anchors and lattice figures.
fn add_level_ice(
    asm: &mut Assembly,
    s: &Scenario,
    ice: &LevelIce,
    draft_ratio: f64,
) -> Result<Sheet, BuildError> {
    // The far edges are those away from the structure: the leading edge faces the drift of
    // the ice relative to the structure (a towed structure moves into ice at rest).
    let relative = match &s.structure.dynamics {
        Dynamics::Towed { velocity } => ice.velocity - *velocity,
        _ => ice.velocity,
    };
    let lattice = level_ice::lattice(
        &LevelIce {
            velocity: relative,
            ..ice.clone()
        },
        draft_ratio,
        s.run.seed,
    );
    let velocity = ice.velocity * ramp_factor(0.0, ice.ramp_time);
    let mut particles: Vec<ParticleInit> = (0..lattice.positions.len())
        .map(|i| {
            ice_particle(
                lattice.positions[i],
                velocity,
                2.0 * lattice.radii[i],
                lattice.volumes[i],
                lattice.heights[i],
                s.ice.density,
            )
        })
        .collect();
    let mut class = vec![bond_material::ICE; particles.len()];
    // Level-ice index of each kept particle (an embedded ridge replaces the sheet where
    // its consolidated layer is).
    let mut kept: Vec<u32> = (0..particles.len() as u32).collect();
    let mut name = "level ice".to_string();
    if let Some(r) = &s.ice.ridge {
        let r = &aligned_ridge(r, ice);
        let rp = ridge::layout(r, draft_ratio, s.run.seed)?;
        let half = 0.5 * rp.consolidated_width;
        let (y0, y1) = (r.position[1], r.position[1] + r.length);
        let inside = |p: &DVec3| (p.x - r.position[0]).abs() < half && p.y > y0 && p.y < y1;
        kept.retain(|&i| !inside(&particles[i as usize].position));
        particles = kept.iter().map(|&i| particles[i as usize]).collect();
        class = vec![bond_material::ICE; particles.len()];
        let (ridge_particles, ridge_class) = ridge_particles(&rp, velocity, s.ice.density);
        particles.extend(ridge_particles);
        class.extend(ridge_class);
        name = "level ice with ridge".into();
    }
    let k = particle_stiffness(s.element.youngs_modulus, 0.5 * lattice.diameter);
    let kb = ice.kb_kn * k;
    let anchors = if kb > 0.0 {
        let mass = particles.first().map_or(0.0, |p| p.mass);
        far_edge_anchors(&lattice, &kept, ice, kb, mass)
    } else {
        Vec::new()
    };
    asm.add_body(
        IceBody {
            name,
            kind: BodyKind::Level,
        },
        particles,
        &class,
        packing::bond_gap(ice.packing),
    );
    Ok(Sheet {
        anchors,
        modelled_thickness: lattice.thickness,
        layers: lattice.layers,
        level_diameter: lattice.diameter,
    })
}

/// The boundary springs of stiffness `kb` [N/m] on the lattice's far-edge particles that
/// `kept` (the lattice index of each particle left after an embedded ridge) still holds,
/// critically damped for particles of `mass` [kg], numbered as the kept particles are.
fn far_edge_anchors(
    lattice: &level_ice::Lattice,
    kept: &[u32],
    ice: &LevelIce,
    kb: f64,
    mass: f64,
) -> Vec<Anchor> {
    let mut new_index = vec![u32::MAX; lattice.positions.len()];
    for (new, &old) in kept.iter().enumerate() {
        new_index[old as usize] = new as u32;
    }
    lattice
        .far_edge
        .iter()
        .filter(|&&i| new_index[i as usize] != u32::MAX)
        .map(|&i| Anchor {
            particle: new_index[i as usize],
            origin: lattice.positions[i as usize],
            velocity: ice.velocity,
            stiffness: kb,
            damping: (mass * kb).sqrt(),
            ramp_time: ice.ramp_time,
        })
        .collect()
}

/// Adds each brash piece as a body of its own: a square grid of one particle layer.
fn add_brash(
    asm: &mut Assembly,
    b: &crate::scenario::BrashField,
    pieces: &[brash::Piece],
    density: f64,
) {
    for (k, piece) in pieces.iter().enumerate() {
        let d = piece.particle_diameter();
        let particles: Vec<ParticleInit> = brash::piece_particles(piece)
            .into_iter()
            .map(|p| {
                ice_particle(
                    p,
                    b.velocity,
                    d,
                    d * d * piece.thickness,
                    piece.thickness,
                    density,
                )
            })
            .collect();
        let class = vec![bond_material::ICE; particles.len()];
        asm.add_body(
            IceBody {
                name: format!("brash piece {}", k + 1),
                kind: BodyKind::Brash,
            },
            particles,
            &class,
            packing::bond_gap(Packing::Cubic),
        );
    }
}

/// Adds each floe of the generated field as a body of its own, filled with the floes'
/// packing.
fn add_floes(
    asm: &mut Assembly,
    s: &Scenario,
    f: &crate::scenario::FloeField,
    field: &[floes::Floe],
    draft_ratio: f64,
) {
    for (k, floe) in field.iter().enumerate() {
        // Each floe its own stream of the run's seed (the irregular packing's offsets).
        let seed = s
            .run
            .seed
            .wrapping_add((k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let fp = floes::fill(floe, f.particle_diameter, f.packing, draft_ratio, seed);
        let particles: Vec<ParticleInit> = (0..fp.positions.len())
            .map(|i| {
                ice_particle(
                    fp.positions[i],
                    f.velocity,
                    2.0 * fp.radii[i],
                    fp.volumes[i],
                    fp.heights[i],
                    s.ice.density,
                )
            })
            .collect();
        let class = vec![bond_material::ICE; particles.len()];
        asm.add_body(
            IceBody {
                name: format!("floe {}", k + 1),
                kind: BodyKind::Floe,
            },
            particles,
            &class,
            packing::bond_gap(f.packing),
        );
    }
}

/// The contact law of the scenario's elements (rubble with the ridge's friction angle).
fn contact_law(s: &Scenario) -> ContactLaw {
    let e = &s.element;
    ContactLaw {
        youngs_modulus: e.youngs_modulus,
        stiffness_ratio: e.stiffness_ratio,
        friction: e.friction,
        restitution: e.restitution,
        structure_friction: s.structure.friction,
        structure_restitution: e.structure_restitution,
        rubble_friction: s
            .ice
            .ridge
            .as_ref()
            .map_or(e.friction, |r| r.rubble_friction_angle.tan()),
        rolling_friction: e.rolling_friction,
    }
}

/// The bond laws of the three bond classes, indexed by [`bond_material`]: ice, consolidated
/// ice and rubble (the last two the ice's without a ridge).
fn bond_laws(s: &Scenario) -> [BondLaw; 3] {
    let e = &s.element;
    let ice_bond = BondLaw {
        youngs_modulus: e.youngs_modulus,
        stiffness_ratio: e.stiffness_ratio,
        radius_multiplier: e.bond_radius_multiplier,
        tensile_strength: e.bond_tensile_strength,
        shear_strength: e.bond_shear_strength,
        damping_ratio: e.bond_damping_ratio,
        failure: bond_failure(e, e.bond_friction_angle, 1.0),
    };
    let Some(r) = &s.ice.ridge else {
        return [ice_bond, ice_bond, ice_bond];
    };
    // The consolidated layer is level ice of another strength: bonds scaled by the
    // ratio of compressive strengths. Rubble bonds carry the Mohr–Coulomb cohesion c
    // in tension and shear; with the "mohr-coulomb" failure model their shear
    // strength grows with compression by the rubble's tan φ (SPEC 11a), and they
    // crush no later than the sheet ice does.
    let scale = r.consolidated_compressive_strength / s.ice.compressive_strength;
    [
        ice_bond,
        BondLaw {
            tensile_strength: ice_bond.tensile_strength * scale,
            shear_strength: ice_bond.shear_strength * scale,
            failure: bond_failure(e, e.bond_friction_angle, scale),
            ..ice_bond
        },
        BondLaw {
            tensile_strength: r.rubble_cohesion.max(1e-9),
            shear_strength: r.rubble_cohesion.max(1e-9),
            failure: bond_failure(e, r.rubble_friction_angle, 1.0),
            ..ice_bond
        },
    ]
}

/// The structure as the model holds it: its placed surface, the leg and part of each vertex,
/// the part names and the panel layout.
struct PlacedStructure {
    mesh: TriMesh,
    leg_of_vertex: Vec<u32>,
    part_names: Vec<String>,
    part_of_vertex: Vec<u32>,
    panels: Option<PanelLayout>,
}

/// Builds the structure's mesh, refuses one outside the domain, and lays out its parts and
/// panels.
fn place_structure(s: &Scenario) -> Result<PlacedStructure, BuildError> {
    let (mesh, leg_of_vertex) = structure::structure_mesh_with_legs(&s.structure)?;
    check_domain(&mesh)?;
    let (part_names, part_of_vertex) = match &s.structure.shape {
        crate::scenario::Shape::Composite { parts } => (
            parts.iter().map(|p| p.name.clone()).collect(),
            leg_of_vertex.clone(),
        ),
        _ => (
            vec![SINGLE_PART_NAME.to_string()],
            vec![0; mesh.vertices.len()],
        ),
    };
    let panels = s.structure.panels.as_ref().map(|p| {
        // Panels stand around each leg's vertical axis, or each part's.
        let axes: Vec<DVec3> = match &s.structure.shape {
            crate::scenario::Shape::Composite { parts } => {
                parts.iter().map(|p| p.position).collect()
            }
            _ => s
                .structure
                .legs
                .iter()
                .map(|o| s.structure.position + *o)
                .collect(),
        };
        let leg_of_triangle: Vec<u32> = mesh
            .triangles
            .iter()
            .map(|t| leg_of_vertex[t[0] as usize])
            .collect();
        PanelLayout::new(p, &axes, &mesh, &leg_of_triangle)
    });
    Ok(PlacedStructure {
        mesh,
        leg_of_vertex,
        part_names,
        part_of_vertex,
        panels,
    })
}

/// The structure's motion as the engine runs it.
fn structure_motion(dynamics: &Dynamics) -> StructureMotion {
    match dynamics {
        Dynamics::Fixed => StructureMotion::Fixed,
        Dynamics::Springs {
            mass,
            stiffness,
            damping,
        } => StructureMotion::Springs(Oscillator {
            mass: *mass,
            stiffness: *stiffness,
            damping: *damping,
        }),
        Dynamics::Towed { velocity } => StructureMotion::Towed(*velocity),
    }
}

/// The time step and the automatic one [s]; a given step larger than the automatic one is
/// refused.
fn time_step(
    s: &Scenario,
    particles: &[ParticleInit],
    anchors: &[Anchor],
) -> Result<(f64, f64), BuildError> {
    let e = &s.element;
    // Stiffest spring on one particle over the lightest: the contact/bond Kn (a bond of
    // λ ≤ 1 is not stiffer than the contact, see physics::bond) plus a boundary spring.
    let r_max = particles.iter().map(|p| p.radius).fold(0.0, f64::max);
    let m_min = particles
        .iter()
        .map(|p| p.mass)
        .fold(f64::INFINITY, f64::min);
    let k_max = particle_stiffness(e.youngs_modulus, r_max);
    let kb_max = anchors
        .iter()
        .map(|a: &Anchor| a.stiffness)
        .fold(0.0, f64::max);
    let auto_dt = auto_time_step(k_max, kb_max, m_min, e.restitution, s.run.time_step_divisor);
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
    Ok((dt, auto_dt))
}

/// The water of the scenario: its density, current, drag and wave.
fn water_law(s: &Scenario) -> WaterLaw {
    let e = &s.element;
    WaterLaw {
        density: s.water.density,
        gravity: s.water.gravity,
        current: s.water.current,
        drag_coefficient: e.drag_coefficient,
        added_mass_coefficient: e.added_mass_coefficient,
        rotational_drag_coefficient: e.rotational_drag_coefficient,
        buoyancy: Buoyancy::Prism,
        wave: wave(s).map(|(w, _)| w),
        wave_ramp: wave(s).map_or(0.0, |(_, ramp)| ramp),
    }
}

/// Rejects a structure whose placed surface leaves the domain of
/// [`crate::scenario::validate::DOMAIN_LIMIT`] (a mesh file's own coordinates are only known
/// here, after scaling, rotation and translation).
fn check_domain(mesh: &TriMesh) -> Result<(), BuildError> {
    use crate::scenario::validate::{domain_reason, DOMAIN_LIMIT};
    let (lo, hi) = mesh.bounds();
    if lo.abs().max_element() <= DOMAIN_LIMIT && hi.abs().max_element() <= DOMAIN_LIMIT {
        return Ok(());
    }
    Err(BuildError::OutsideDomain {
        lo_x: lo.x,
        lo_y: lo.y,
        lo_z: lo.z,
        hi_x: hi.x,
        hi_y: hi.y,
        hi_z: hi.z,
        limit: DOMAIN_LIMIT,
        reason: domain_reason(),
    })
}

/// Rejects a model whose ice starts in contact with the structure or inside it: the first
/// step would fire touching particles off with the full overlap force, and particles wholly
/// inside a closed structure touch no triangle, so they would ride along inside it and the
/// load would read zero. The inside test needs a closed surface; an open mesh has no
/// inside, and only the touching test applies.
fn check_initial_overlap(mesh: &TriMesh, particles: &[ParticleInit]) -> Result<(), BuildError> {
    let r_max = particles.iter().map(|p| p.radius).fold(0.0, f64::max);
    let grid = crate::model::mesh_grid::MeshGrid::new(mesh, 4.0 * r_max, r_max)?;
    let solid = mesh
        .is_watertight()
        .then(|| crate::model::mesh::InsideTest::new(mesh));
    let mut out = Vec::new();
    let mut first = None;
    let (mut count, mut inside) = (0, 0);
    for p in particles {
        crate::model::mesh_grid::sphere_mesh_contacts(mesh, &grid, p.position, p.radius, &mut out);
        let within = solid.as_ref().is_some_and(|t| t.contains(p.position));
        if !out.is_empty() || within {
            count += 1;
            inside += usize::from(within && out.is_empty());
            first.get_or_insert(p.position);
        }
    }
    match first {
        Some(p) => Err(BuildError::InitialOverlap {
            count,
            inside,
            x: p.x,
            y: p.y,
            z: p.z,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: a start-up ramp moves the anchors as ∫V·min(1, t/T) dt, continuous in
    // position and velocity, and the travel time inverts that motion; ice that starts inside
    // a closed structure (touching no triangle) is refused like ice that touches it; a
    // structure placed beyond the domain is refused.
    use super::*;
    use crate::scenario::templates::{find, parse_template};

    fn built(template: &str, from: &str, to: &str) -> Result<Model, BuildError> {
        let src = find(template).expect("template").source;
        assert_eq!(src.matches(from).count(), 1, "{from}");
        let s = parse_template(&src.replacen(from, to, 1), "t.toml").expect("valid scenario");
        build(&s)
    }

    #[test]
    fn ice_wholly_inside_a_closed_structure_is_an_error() {
        // A cylinder of radius 50 m around the whole 6 m × 4 m sheet: no particle touches a
        // triangle, every one is inside.
        let model = built("level-cylinder", "radius = 0.5", "radius = 0.6").expect("builds");
        let n = model.particles.len();
        match built("level-cylinder", "radius = 0.5", "radius = 50.0") {
            Err(BuildError::InitialOverlap { count, inside, .. }) => {
                assert_eq!((count, inside), (n, n));
            }
            other => panic!("{:?}", other.map(|m| m.particles.len())),
        }
        // The shipped STL cylinder scaled ×100 (R = 60 m, 500 m tall) swallows the sheet too.
        match built("mesh", "scale = 1.0", "scale = 100.0") {
            Err(e @ BuildError::InitialOverlap { .. }) => {
                let t = e.to_string();
                assert!(t.contains("of them inside its closed surface"), "{t}");
                assert!(
                    t.contains("move the ice (ice.*.position) or the structure"),
                    "{t}"
                );
            }
            other => panic!("{:?}", other.map(|m| m.particles.len())),
        }
    }

    #[test]
    fn a_structure_placed_beyond_the_domain_is_an_error() {
        match built("mesh", "scale = 1.0", "scale = 1e5") {
            Err(e @ BuildError::OutsideDomain { .. }) => {
                let t = e.to_string();
                assert!(
                    t.contains("z = -2.5e0..4.999975e5 m, beyond ±1e5 [m]"),
                    "{t}"
                );
                assert!(t.contains("reduce structure.scale"), "{t}");
            }
            other => panic!("{:?}", other.map(|m| m.particles.len())),
        }
    }

    /// A template's text with its packing replaced (every `packing = "cubic"` line).
    fn template(name: &str, packing: &str) -> Scenario {
        let t = crate::scenario::templates::find(name).unwrap();
        let src = t
            .source
            .replace("packing = \"cubic\"", &format!("packing = \"{packing}\""));
        crate::scenario::templates::parse_template(&src, name).unwrap()
    }

    #[test]
    fn the_estimate_bounds_the_built_model_and_its_engine() {
        // Rule pinned: the estimate made before building is an upper bound on what is built
        // and on the memory the model and its engine state hold after a few steps (contacts
        // included), and not more than about twice that, so its refusals are honest.
        use crate::model::memory::{MODEL_BYTES_PER_BOND, MODEL_BYTES_PER_PARTICLE};
        for (name, packing) in [
            ("level-cylinder", "cubic"),
            ("level-cone", "hexagonal"),
            ("level-cone", "irregular"),
            ("floes-circle", "cubic"),
            ("floes-polygon", "hexagonal"),
            ("ridge", "cubic"),
        ] {
            let s = template(name, packing);
            let est = estimate(&s).unwrap();
            let m = build(&s).unwrap();
            let mut sim = crate::engine::Simulation::new(&m, 1).unwrap();
            sim.run(5, |_, _| {});
            let measured = sim.memory_bytes()
                + m.particles.len() * MODEL_BYTES_PER_PARTICLE
                + m.bonds.len() * MODEL_BYTES_PER_BOND;
            let what = format!(
                "{name} {packing}: {est:?}, built {} particles, {} bonds, {measured} bytes",
                m.particles.len(),
                m.bonds.len()
            );
            assert!(est.particles >= m.particles.len() as f64, "{what}");
            // Floes of the templates are 16 particles across: the edge term of
            // `floes::count` is a fifth of it.
            assert!(est.particles <= 1.3 * m.particles.len() as f64, "{what}");
            assert!(est.bonds >= m.bonds.len() as f64, "{what}");
            assert!(est.bytes >= measured as f64, "{what}");
            assert!(est.bytes <= 2.0 * measured as f64, "{what}");
        }
    }

    #[test]
    fn a_model_past_the_limits_is_refused_before_it_is_built() {
        // Rule pinned: past the engine's u32 indices or the memory limit the estimate refuses
        // with the figures and the key to change.
        use crate::model::memory::{Limit, LimitSource};
        let mut s = template("level-cylinder", "cubic");
        let level = s.ice.level.as_mut().unwrap();
        level.length = 300.0;
        level.width = 300.0;
        let est = estimate(&s).unwrap();
        // 2400 × 2400 columns of 2 layers.
        assert_eq!(est.particles, 2400.0 * 2400.0 * 2.0);
        let small = Limit {
            bytes: 1e9,
            source: LimitSource::Flag,
        };
        let e = est.check(small).unwrap_err().to_string();
        assert!(
            e.starts_with("ice.level.particle_diameter = 0.125 [m] gives 11.5 M particles and 34.6 M bonds, which need "),
            "{e}"
        );
        assert!(e.ends_with("but --max-memory allows 1.0 GB: use a larger ice.level.particle_diameter or a smaller sheet (ice.level.length, width, thickness), or set --max-memory"), "{e}");
        let ample = Limit {
            bytes: 1e15,
            source: LimitSource::Available,
        };
        assert!(est.check(ample).is_ok());
        // Beyond u32 ids: refused whatever the memory.
        s.ice.level.as_mut().unwrap().length = 1e9;
        let e = estimate(&s).unwrap().check(ample).unwrap_err().to_string();
        assert!(e.contains("more than the engine can index"), "{e}");
        assert!(build(&s).is_err());
    }

    #[test]
    fn a_ramped_sheet_starts_at_rest() {
        let t = crate::scenario::templates::find("level-cylinder").unwrap();
        let s = crate::scenario::parse(t.source, "level-cylinder.toml").unwrap();
        let level = s.ice.level.as_ref().unwrap();
        assert!(level.ramp_time > 0.0);
        let m = build(&s).unwrap();
        assert!(m.particles.iter().all(|p| p.velocity == DVec3::ZERO));
        assert!(!m.anchors.is_empty());
        // The anchors absorb: their dashpot is the impedance √(m·Kb).
        let a = &m.anchors[0];
        let mass = m.particles[a.particle as usize].mass;
        assert!((a.damping - (mass * a.stiffness).sqrt()).abs() < 1e-9 * a.damping);
        assert_eq!(a.ramp_time, level.ramp_time);
    }
}
