//! Every key of the scenario file, declared once: serde types that mirror the TOML one to one.
//!
//! Every optional key is an `Option` (absent from the file, and left out when written:
//! `skip_serializing_none`); [`super::validate`] turns these into the checked,
//! defaulted [`super::Scenario`] that the rest of the program takes. The doc comments here are
//! the single source of the key reference (`docs/scenario-reference.md`), of the JSON Schema
//! printed by `icedem schema` and of the editor's field hints: the first line names the
//! quantity with its unit in brackets, later lines give the rule; a number's default and range
//! are its `#[schemars(extend("default" = …), range(…))]` attribute, which validation reads
//! back (`Checker::number`) and the docs state.
//!
//! The tables of the ice, the water, the element parameters and the run are declared with
//! [`section!`](super::section): one entry per key gives the raw struct's field, the resolved
//! struct's field (re-exported by [`super::model`]), its reading and checking (`from_keys`)
//! and its writing back into the resolved file (`to_keys`). Their keys whose rules or defaults
//! depend on other keys are marked `code` there and checked in [`super::validate`]. The
//! structure's tables, a table per kind for `[structure]` and for `[[structure.parts]]`, are
//! declared once by [`structure_tables!`](super::section::structure_tables) (a kind's keys
//! once for the structure and its parts, the keys every structure has once for every kind);
//! their resolved form, one `Shape` per kind, is built in [`super::validate`] and written back
//! by [`super::to_raw`].

use glam::DVec3;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use serde_with::skip_serializing_none;

use super::section::{section, structure_tables, Checks, Key};

// The defaults and ranges other code uses too, named (the keys below declare them).
/// Default facets around a structure's circumference [-].
pub const DEFAULT_SEGMENTS: u32 = 48;
/// Default random seed of a run [-].
pub const DEFAULT_SEED: u64 = 1;
/// Default wall-clock time between checkpoints of a run [s]: ten minutes of work at most is
/// lost to a crash, at the cost of one state write (about 200 bytes per particle) each time.
pub const DEFAULT_CHECKPOINT_INTERVAL: f64 = 600.0;
/// Default remaining volume fraction below which a crushed particle is removed [-].
pub const DEFAULT_CRUSHING_REMOVAL_FRACTION: f64 = 0.1;
/// Default friction angle φb of the bonds' Mohr–Coulomb shear strength [deg] (SPEC 11a).
pub const DEFAULT_BOND_FRICTION_ANGLE_DEG: f64 = 30.0;
/// Range of the bonds' maximum tensile and shear strengths σb,max, τb,max [Pa].
pub const BOND_STRENGTH_MAX_RANGE: (f64, f64) = (1e3, 1e8);
/// Range of the bonds' maximum compressive strength σcb,max [Pa].
pub const BOND_COMPRESSIVE_STRENGTH_MAX_RANGE: (f64, f64) = (1e3, 1e9);

/// An IceDEM scenario: the ice, the water, the structure, the element (micro) parameters and
/// the run controls.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// Scenario format version [-]. This program reads version 1.
    pub version: u32,
    /// Free text shown in summaries and plot titles [-]. Default empty; at most 200
    /// characters.
    pub title: Option<String>,
    /// Sea ice: physical properties and strengths, and the ice body.
    pub ice: RawIce,
    /// Sea water, gravity and current. Defaults to still sea water of 1025 kg/m³.
    pub water: Option<RawWater>,
    /// The offshore structure the ice acts on.
    pub structure: RawStructure,
    /// Element (micro) parameters of the bonded particles. Every key has a default.
    pub element: Option<RawElement>,
    /// Run controls: duration, time step, output intervals, seed.
    pub run: RawRun,
}

section! {
    /// Sea-ice properties. Give either the physical properties (`temperature_c` and
    /// `salinity_ppt`) or the strengths (`flexural_strength`, optionally `compressive_strength`);
    /// the other set is derived and shown by `icedem check`.
    raw RawIce;
    /// Ice properties, given and derived (SPEC §1.1, §2.2), and the ice body.
    model Ice at "ice" {
        /// Ice density ρi [kg/m³].
        #[schemars(extend("default" = 900), range(min = 800, max = 1000))]
        density: f64,
        // Resolved, the temperature and the salinity are `None` when the strengths were
        // given, and the strengths are the given or the derived ones.
        /// Ice temperature T [°C]. Brine volume (SPEC 15) is valid for -22.9 ≤ T ≤ -0.5.
        code temperature_c: Option<f64> => Option<f64>,
        /// Ice salinity S [‰].
        #[schemars(range(min = 0, max = 40))]
        code salinity_ppt: Option<f64> => Option<f64>,
        /// Flexural strength σf [Pa]. Give instead of temperature and salinity; the brine volume is
        /// then derived by inverting Timco & O'Brien (1994).
        #[schemars(range(min = 0.05e6, max = crate::physics::ice_properties::FLEXURAL_STRENGTH_MAX))]
        code(to_raw) flexural_strength: Option<f64> => f64,
        /// Uniaxial compressive strength σc [Pa]. Only with `flexural_strength`; derived from the brine
        /// volume (Timco & Frederking 1990) when not given.
        #[schemars(extend("exclusiveMinimum" = 0))]
        code(to_raw) compressive_strength: Option<f64> => f64,
        /// Nominal strain rate for the compressive-strength relation [1/s].
        #[schemars(extend("default" = 1e-3), range(min = 1e-8, max = 1e-1))]
        strain_rate: f64,
        /// A level ice sheet. Give at least one of `level`, `floes`, `ridge` and `brash`; `floes`
        /// and `brash` stand alone (a field of floes or of brash is its own scenario), a `ridge`
        /// with `level` is embedded in the sheet.
        code level: Option<RawLevelIce> => Option<LevelIce>,
        /// A field of separate floes (polygon, circle or rectangle). Not with `level` or `ridge`.
        code floes: Option<RawFloes> => Option<FloeField>,
        /// A first-year ridge running along y: alone, or embedded in the `level` sheet.
        code ridge: Option<RawRidge> => Option<Ridge>,
        /// A field of brash ice: loose pieces (single particles or small bonded clusters) over a
        /// rectangle, possibly several pieces deep. Not with `level`, `floes` or `ridge`.
        code brash: Option<RawBrash> => Option<BrashField>,
        /// Brine volume νb as a fraction [-] (SPEC 15 gives it in ‰; this is ‰/1000).
        derived brine_volume: f64,
        /// Strength reduction factor β = exp(−4.29·√νb) [-] (SPEC 14).
        derived beta: f64,
        /// Which set the user gave.
        derived source: StrengthSource,
    }
}

/// Where the ice strength came from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum StrengthSource {
    /// Temperature and salinity were given; strengths derived. (The `Default` is only the
    /// placeholder `from_keys` leaves for validation to set.)
    #[default]
    PhysicalProperties,
    /// Strengths were given; brine volume derived by inverting Timco & O'Brien (1994).
    Strengths,
}

// The brash field's limits, named: validation and the builder use them too.
/// Default most particles across one brash piece [-].
pub const DEFAULT_MAX_PARTICLES_ACROSS: u32 = 3;
/// Largest allowed `max_particles_across` [-]: 4 × 4 = 16 particles is still "a small
/// cluster"; a larger piece is a floe (`[ice.floes]`).
pub const MAX_PARTICLES_ACROSS: u32 = 4;

section! {
    /// A brash ice field (SPEC §1.1): loose square pieces over a rectangle, each piece one
    /// particle or a small bonded cluster of n × n particles, n = min(max_particles_across,
    /// ⌈size/thickness⌉), bonded with the scenario's bond model. Piece size and thickness are
    /// drawn from normal distributions truncated to their limits (resampled, so no probability
    /// piles up at a limit). Pieces are placed without overlap until the surface concentration
    /// is met; where the layer is several pieces deep, pieces are stacked in columns under the
    /// surface pieces, and every column floats at its hydrostatic draft.
    raw RawBrash;
    /// A brash ice field (SPEC §1.1): loose square pieces over an L × W rectangle, one particle
    /// or a small bonded cluster each, possibly several pieces deep. Its size and thickness
    /// distributions: [`BrashField::size`], [`BrashField::thickness`].
    model BrashField at "ice.brash" {
        /// Length of the field along x [m]. Must be > 0 and > size_max.
        code length: f64 => f64,
        /// Width of the field along y [m]. Must be > 0 and > size_max.
        code width: f64 => f64,
        /// Corner of the field with the smallest x and y, [x, y] [m].
        code position: [f64; 2] => [f64; 2],
        /// Drift velocity of every piece, [vx, vy, vz] [m/s]. Default [0, 0, 0].
        velocity: DVec3,
        /// Surface concentration C: the area covered by ice seen from above over the field's
        /// area [-]. Must lie in 0 < C ≤ 0.9.
        code concentration: f64 => f64,
        /// Mean piece size [m]: the side of the square piece seen from above. Must be > 0 and
        /// lie in size_min..=size_max.
        code size_mean: f64 => f64,
        /// Variance of the piece size [m²]. Must be ≥ 0.
        code size_variance: f64 => f64,
        /// Smallest piece size [m]. Default size_mean − 3·√size_variance; must be > 0.
        code size_min: Option<f64> => f64,
        /// Largest piece size [m]. Default size_mean + 3·√size_variance; must be < min(length,
        /// width).
        code size_max: Option<f64> => f64,
        /// Mean piece thickness [m]. Must be > 0 and lie in thickness_min..=thickness_max.
        code thickness_mean: f64 => f64,
        /// Variance of the piece thickness [m²]. Must be ≥ 0.
        code thickness_variance: f64 => f64,
        /// Smallest piece thickness [m]. Default thickness_mean − 3·√thickness_variance; must
        /// be > 0.
        code thickness_min: Option<f64> => f64,
        /// Largest piece thickness [m]. Default thickness_mean + 3·√thickness_variance.
        code thickness_max: Option<f64> => f64,
        /// Thickness of the brash layer [m]: each column of the field holds
        /// max(1, round(layer_thickness/thickness_mean)) pieces stacked one under the other (a
        /// brash channel behind an icebreaker is several pieces deep). Default thickness_mean
        /// (one piece deep); must be > 0 and give at most 6 pieces per column (deeper, the top
        /// piece of a column would be lifted out of the water by the buoyancy of those under it).
        code layer_thickness: Option<f64> => f64,
        /// Most particles across one piece, n_max [-]: a piece is n × n particles with
        /// n = min(n_max, ⌈size/thickness⌉), so its particles are about as wide as it is thick
        /// (1: every piece a single particle).
        #[schemars(extend("default" = DEFAULT_MAX_PARTICLES_ACROSS), range(min = 1, max = MAX_PARTICLES_ACROSS))]
        max_particles_across: u32,
    }
}

/// Lattice packing of the particles in a level ice sheet.
#[skip_serializing_none]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Packing {
    /// Simple cubic lattice: 6 bonded neighbours per interior particle.
    #[default]
    Cubic,
    /// Hexagonal close packing (ABAB layers): 12 bonded neighbours per interior particle.
    Hexagonal,
    /// A seeded irregular dense packing: hexagonal close packing with every centre moved by a
    /// random offset of up to 0.1·d (seeded by `run.seed`), bonded between neighbours whose
    /// gap is at most 0.2·d; the bond directions are no longer a lattice's.
    Irregular,
    /// A seeded polydisperse random dense packing with no lattice directions (seeded by
    /// `run.seed`): radii uniform in [0.8, 1.2]·d/2, packed without overlaps into the sheet's
    /// box by collective rearrangement (packing fraction about 0.55 at h/d = 2, 0.60 at
    /// h/d = 8; the radii shrink by 1–2 % to fit), bonded between particles whose surfaces
    /// are at most 0.1·(rA + rB) apart (6–8 bonded neighbours per interior particle).
    Random,
}

impl Packing {
    /// The name used in the scenario file.
    pub fn name(self) -> &'static str {
        match self {
            Packing::Cubic => "cubic",
            Packing::Hexagonal => "hexagonal",
            Packing::Irregular => "irregular",
            Packing::Random => "random",
        }
    }
}

impl FailureModel {
    /// The name used in the scenario file.
    pub fn name(self) -> &'static str {
        match self {
            FailureModel::Seed => "seed",
            FailureModel::MohrCoulomb => "mohr-coulomb",
        }
    }
}

/// The failure criteria of the bonds (SPEC §2.2b).
#[skip_serializing_none]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum FailureModel {
    /// The seed program's bond, SPEC (10)–(11): tension and shear only.
    Seed,
    /// Tension (10), Mohr–Coulomb shear τb + tan φb·σn (11a) and a compressive limit σcb (11b).
    #[default]
    MohrCoulomb,
}

/// A choice key (`packing`, `failure`): its default is the type's `#[default]` variant (the
/// docs name it), noted as taken where the file leaves the key out.
macro_rules! choice_key {
    ($($t:ty),*) => {$(
        impl Key for $t {
            type Raw = $t;
            fn read(c: &mut impl Checks, path: &str, raw: Option<$t>) -> $t {
                raw.unwrap_or_else(|| {
                    let d = <$t>::default();
                    c.took_default(path, format!("\"{}\"", d.name()));
                    d
                })
            }
            fn write(&self) -> $t {
                *self
            }
        }
    )*};
}
choice_key!(Packing, FailureModel);

section! {
    /// A level ice sheet: a rectangular bonded plate floating at its hydrostatic draft.
    raw RawLevelIce;
    /// A level ice sheet (SPEC §1.1).
    model LevelIce at "ice.level" {
        /// Sheet length along x [m].
        #[schemars(extend("exclusiveMinimum" = 0))]
        code length: f64 => f64,
        /// Sheet width along y [m]. Must be > 0.
        code width: f64 => f64,
        /// Ice thickness h [m]. Must be > 0 and at least one particle diameter.
        code thickness: f64 => f64,
        /// Particle diameter d [m]. Must be > 0.
        code particle_diameter: f64 => f64,
        /// Packing: "cubic", "hexagonal", "irregular" or "random". Default "cubic".
        packing: Packing,
        /// Corner of the sheet with the smallest x and y, [x, y] [m]. The sheet is placed at its
        /// floating draft in z.
        code position: [f64; 2] => [f64; 2],
        /// Drift velocity V of the ice, [vx, vy, vz] [m/s]. Default [0, 0, 0].
        velocity: DVec3,
        /// Boundary stiffness ratio Kb/Kn [-]: 0 is a finite free sheet, 1 an infinite sheet whose far
        /// edges (all but the leading edge) are tied horizontally to anchors moving at V.
        #[schemars(extend("default" = 0), range(min = 0, max = 1))]
        kb_kn: f64,
        /// Start-up time [s]: the sheet starts at rest and its drift velocity (and that of its
        /// anchors) grows linearly to V over this time. A sheet that meets a structure at full
        /// speed sends an impact stress wave of about ρi·c·V through itself (c = √(E/ρi), 0.84 MPa
        /// at V = 1 m/s and the default E), which breaks bonds far from the structure; a ramp of
        /// many wave transit times L/c loads it gradually (0: no ramp).
        #[schemars(extend("default" = 0), range(min = 0))]
        ramp_time: f64,
    }
}

/// Shape of the floes of a field.
#[skip_serializing_none]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum FloeKind {
    /// Polygons of a seeded Voronoi tessellation of the area; floes are removed at random
    /// until the concentration is met.
    // `Default` only for the placeholder of the written table that `finish_keys` sets.
    #[default]
    Polygon,
    /// Circular floes of normally distributed diameter and thickness, placed at random
    /// without overlap until the concentration is met.
    Circle,
    /// Rectangular floes, randomly oriented, of normally distributed long side and thickness,
    /// placed at random without overlap until the concentration is met.
    Rectangle,
}

section! {
    /// A field of separate, unbonded floes over a rectangular area, each floe a bonded plate
    /// floating at its hydrostatic draft. `kind` selects the floe shape; the keys marked "polygon
    /// only", "circle and rectangle only" or "rectangle only" belong to those kinds, and a key of
    /// another kind is an error.
    raw RawFloes;
    /// A field of separate floes over an L × W area (SPEC §1.1).
    model FloeField at "ice.floes" {
        /// Floe shape: "polygon", "circle" or "rectangle".
        code kind: FloeKind,
        /// Length of the field's area along x [m].
        #[schemars(extend("exclusiveMinimum" = 0))]
        code length: f64 => f64,
        /// Width of the field's area along y [m]. Must be > 0.
        code width: f64 => f64,
        /// Corner of the area with the smallest x and y, [x, y] [m].
        code position: [f64; 2] => [f64; 2],
        /// Concentration C: floe area over the area of the field [-]. Must lie in 0 < C ≤ 1; for
        /// circle and rectangle floes C ≤ 0.7 (random placement without overlap cannot pack
        /// denser; use polygon floes for close pack).
        code concentration: f64 => f64,
        /// Particle diameter d [m]. Must be > 0; each floe adjusts it slightly so that whole
        /// layers fill its thickness.
        code particle_diameter: f64 => f64,
        /// Packing inside each floe: "cubic", "hexagonal", "irregular" or "random". Default
        /// "cubic".
        packing: Packing,
        /// Drift velocity of every floe, [vx, vy, vz] [m/s]. Default [0, 0, 0].
        velocity: DVec3,
        /// Average floe size [m]: the square root of the mean Voronoi cell area. Polygon only,
        /// required there; must be > particle_diameter and < min(length, width).
        code average_size: Option<f64>,
        /// Thickness of every floe [m]. Polygon only, required there; must be ≥ particle_diameter.
        code thickness: Option<f64>,
        /// Mean floe size [m]: the diameter (circle) or the long side (rectangle). Circle and
        /// rectangle only, required there; must be ≥ 2·particle_diameter and < min(length, width).
        code size_mean: Option<f64>,
        /// Variance of the floe size [m²]. Circle and rectangle only, required there; must be ≥ 0.
        /// Sizes are drawn from Normal(size_mean, size_variance) truncated at 2·particle_diameter.
        code size_variance: Option<f64>,
        /// Mean floe thickness [m]. Circle and rectangle only, required there; must be ≥
        /// particle_diameter.
        code thickness_mean: Option<f64>,
        /// Variance of the floe thickness [m²]. Circle and rectangle only, required there; must be
        /// ≥ 0. Thicknesses are drawn from Normal(thickness_mean, thickness_variance) truncated at
        /// one particle diameter.
        code thickness_variance: Option<f64>,
        /// Short side over long side of every floe [-]. Rectangle only.
        #[schemars(extend("default" = 0.5), range(min = 0.1, max = 1))]
        code aspect_ratio: Option<f64>,
        /// Floe shapes and sizes (the keys of the floes' `kind`).
        derived shapes: FloeShapes,
    }
}

/// A normal distribution as engineers quote it: mean and variance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normal {
    /// Mean [unit of the quantity].
    pub mean: f64,
    /// Variance [unit²].
    pub variance: f64,
}

/// How the floes of a field are shaped and sized (SPEC §1.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FloeShapes {
    /// Polygons of a seeded Voronoi tessellation of the area.
    Polygon {
        /// Average floe size: the square root of the mean cell area [m].
        average_size: f64,
        /// Thickness of every floe [m].
        thickness: f64,
    },
    /// Circular floes.
    Circle {
        /// Diameter distribution [m].
        diameter: Normal,
        /// Thickness distribution [m].
        thickness: Normal,
    },
    /// Rectangular floes, randomly oriented.
    Rectangle {
        /// Long-side length distribution [m].
        length: Normal,
        /// Short side / long side [-].
        aspect_ratio: f64,
        /// Thickness distribution [m].
        thickness: Normal,
    },
}

/// The placeholder `from_keys` leaves in [`FloeField::shapes`] for validation to set (never a
/// resolved value: validation sets the shapes of the floes' `kind` or refuses the field).
impl Default for FloeShapes {
    fn default() -> Self {
        FloeShapes::Polygon {
            average_size: f64::NAN,
            thickness: f64::NAN,
        }
    }
}

section! {
    /// A first-year ridge running along y, of trapezoidal cross-section: a rubble sail above the
    /// water line, a consolidated layer at the water line (bonded like level ice) and a rubble keel
    /// below it. The rubble is randomly packed at the given porosity and weakly bonded with the
    /// Mohr–Coulomb cohesion. With `[ice.level]` the ridge is embedded in the sheet.
    raw RawRidge;
    /// A first-year ridge (SPEC §1.1): a sail above, a consolidated layer at the waterline and a
    /// keel below, of trapezoidal cross-section, running along y.
    model Ridge at "ice.ridge" {
        /// Ridge length along its axis (y) [m]. Embedded, its y-range must lie inside the level
        /// sheet's.
        #[schemars(extend("exclusiveMinimum" = 0))]
        code length: f64 => f64,
        /// Position of the ridge, [x of the axis, smallest y] [m]. Embedded, the axis must lie
        /// inside the level sheet with the keel's top width inside it too.
        code position: [f64; 2] => [f64; 2],
        /// Sail height above the water line [m]. Must be ≥ 0 (0: no sail).
        code sail_height: f64 => f64,
        /// Consolidated-layer thickness [m]. Must be ≥ particle_diameter.
        code consolidated_thickness: f64 => f64,
        /// Keel depth below the water line [m]. Must be > consolidated_thickness. The keel runs
        /// from the bottom of the consolidated layer, at its floating draft ρi/ρw·hc below the
        /// water line, down to keel_depth; its top width, which the consolidated layer shares, is
        /// keel_bottom_width + 2·(keel_depth − ρi/ρw·consolidated_thickness)/tan(keel_angle).
        code keel_depth: f64 => f64,
        /// Keel bottom width [m]. Must be ≥ 0.
        code keel_bottom_width: f64 => f64,
        /// Particle diameter d [m]. Must be > 0; embedded, it must equal
        /// ice.level.particle_diameter.
        code particle_diameter: f64 => f64,
        /// Sail slope angle from the horizontal [deg]. The sail rises from the top of the consolidated
        /// layer and is clipped to the keel's top width.
        #[schemars(extend("default" = 25), range(min = 10, max = 60))]
        degrees sail_angle_deg => sail_angle,
        /// Keel slope angle from the horizontal [deg].
        #[schemars(extend("default" = 30), range(min = 10, max = 60))]
        degrees keel_angle_deg => keel_angle,
        /// Rubble cohesion c [Pa] (Mohr–Coulomb; the strength of the rubble bonds).
        #[schemars(extend("default" = 5e3), range(min = 0))]
        cohesion => rubble_cohesion: f64,
        /// Rubble friction angle φ [deg] (rubble contact friction tan φ).
        #[schemars(extend("default" = 35), range(min = 0, max = 60))]
        degrees friction_angle_deg => rubble_friction_angle,
        /// Rubble porosity [-].
        #[schemars(extend("default" = 0.3), range(min = 0.1, max = 0.6))]
        porosity => rubble_porosity: f64,
        /// Compressive strength of the consolidated layer [Pa]. Defaults to the ice's compressive
        /// strength (given or derived); must be > 0. Its bonds are the level-ice bonds scaled by
        /// this over the ice's compressive strength.
        code consolidated_compressive_strength: Option<f64> => f64,
        /// Drift velocity of a free ridge, [vx, vy, vz] [m/s]. Default [0, 0, 0]. Embedded, the
        /// ridge moves with the sheet: leave it out or give ice.level.velocity.
        code velocity: Option<[f64; 3]> => DVec3,
    }
}

section! {
    /// Sea water and gravity.
    #[derive(Default)]
    raw RawWater;
    /// Water and gravity (SPEC §2.3).
    model Water at "water" {
        /// Seawater density ρw [kg/m³].
        #[schemars(extend("default" = 1025), range(min = 990, max = 1100))]
        density: f64,
        /// Gravitational acceleration g [m/s²].
        #[schemars(extend("default" = 9.80665), range(min = 0, max = 20))]
        gravity: f64,
        /// Current velocity, uniform in depth, [ux, uy, uz] [m/s]. Default [0, 0, 0].
        current: DVec3,
        /// A regular wave (linear, finite depth, with the Stokes amplitude correction). Default:
        /// none.
        code wave: Option<RawWave> => Option<Wave>,
    }
}

section! {
    /// A regular wave. Give exactly one of `length` and `period`; the other is derived from
    /// ω² = g·k·tanh(k·d)·(1 + (k·H/2)²), k = 2π/λ, ω = 2π/T, and shown by `icedem check`.
    raw RawWave;
    /// A regular (linear, finite-depth) wave with the Stokes amplitude correction of SPEC §1.1.
    #[derive(Copy)]
    model Wave at "water.wave" {
        /// Wave height H, crest to trough [m]. Must be > 0, at most length/7 (steeper waves break)
        /// and below 0.78·depth (depth-limited breaking).
        code height: f64 => f64,
        /// Wave length λ [m]. Give this or `period`, not both.
        #[schemars(extend("exclusiveMinimum" = 0))]
        code(to_raw) length: Option<f64> => f64,
        /// Wave period T [s]. Give this or `length`, not both.
        #[schemars(extend("exclusiveMinimum" = 0))]
        code(to_raw) period: Option<f64> => f64,
        /// Water depth d [m].
        #[schemars(extend("default" = 20), extend("exclusiveMinimum" = 0))]
        depth: f64,
        /// Direction of propagation in the x–y plane, from +x towards +y [deg]. 0: towards +x.
        #[schemars(extend("default" = 0), range(min = -180, max = 180))]
        degrees direction_deg => direction,
        /// Whether the user gave the period (and λ was derived from it) [-].
        derived period_given: bool,
    }
}

/// Direction of a cone: which way it breaks the ice.
#[skip_serializing_none]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ConeDirection {
    /// Narrows upward; the ice rides up and fails downward in bending.
    Upward,
    /// Narrows downward; the ice is pushed down and fails upward in bending.
    Downward,
    /// Widest at the waterline: an upward cone above a downward cone (Bohai jacket legs).
    UpwardDownward,
}

impl ConeDirection {
    /// The name used in the scenario file (`upward-downward`), for messages.
    pub fn name(self) -> &'static str {
        match self {
            ConeDirection::Upward => "upward",
            ConeDirection::Downward => "downward",
            ConeDirection::UpwardDownward => "upward-downward",
        }
    }
}

structure_tables! {
    /// The structure: one shape repeated on each leg, or a composite of parts, fixed, on springs
    /// or towed. `kind` selects the shape; `legs` applies to the single shapes,
    /// `[structure.dynamics]` and `[structure.panels]` to every kind.
    structure RawStructure;
    /// One part of a composite structure (`[[structure.parts]]`): a cylinder or cone built on its
    /// `position` and then turned by `rotation_deg` about it, or a mesh placed as a mesh
    /// structure is. Every part moves with the structure.
    part RawPart;
    // The keys of a structure after its kind's own: `friction`, then (a single shape's only)
    // `legs`, then `motion`.
    friction {
        /// Particle–structure friction coefficient [-]. Defaults to element.structure_friction.
        #[schemars(range(min = 0, max = 2))]
        friction: Option<f64>,
    }
    legs {
        /// Horizontal offsets of identical legs from `position`, [[dx, dy], …] [m]. Default one
        /// leg at [0, 0]; at most 64, finite. Centres closer than the structure's widest
        /// diameter are an error (not checked for meshes).
        legs: Option<Vec<[f64; 2]>>,
    }
    motion {
        /// How the structure moves (the `structure.dynamics` table): absent, it is fixed in place.
        dynamics: Option<RawDynamics>,
        /// Local-force panels on each leg, or on each part of a composite (the
        /// `structure.panels` table). Default: none.
        panels: Option<RawPanels>,
    }
    // Every part's name, first.
    name {
        /// Name of the part in outputs and messages [-]: 1 to 40 characters, letters, digits,
        /// '-' and '_'; unique within the structure.
        name: String,
    }
    // A built part's turn about its position, after the position.
    turn {
        /// Rotations about x, then y, then z through `position`, [rx, ry, rz] [deg]. Default
        /// [0, 0, 0] (standing upright); finite.
        rotation_deg: Option<[f64; 3]>,
    }
    /// A vertical cylinder standing on its reference point.
    kind Cylinder turned
    /// A cylinder standing on its position (before the rotation).
    part_doc
    {
        /// Reference point: the centre of the cylinder's base, [x, y, z] [m]. Loads' moments
        /// are taken about it.
        structure_position
        /// The centre of the cylinder's base, [x, y, z] [m].
        part_position
        /// Cylinder radius R [m]. Must be > 0.
        radius: f64,
        /// Cylinder height H [m], upward from the base. Must be > 0.
        height: f64,
        /// Facets around the circumference [-].
        #[schemars(extend("default" = DEFAULT_SEGMENTS), range(min = 8, max = 1024))]
        segments: Option<u32>,
    }
    /// An ice-breaking cone on a cylindrical shaft.
    kind Cone turned
    /// An ice-breaking cone on a shaft, its geometry as for `[structure] kind = "cone"` with
    /// `position` the centre of the shaft at its lowest point (before the rotation).
    part_doc
    {
        /// Reference point: the centre of the shaft at its lowest point, [x, y, z] [m]. Loads'
        /// moments are taken about it. Its z must be at or below the cone's lowest point.
        structure_position
        /// The centre of the shaft at its lowest point, [x, y, z] [m]. Its z must be at or
        /// below the cone's lowest point.
        part_position
        /// "upward", "downward" or "upward-downward".
        direction: ConeDirection,
        /// Cone diameter at the still-water level z = 0 [m] (for upward-downward: the widest
        /// diameter, at the waterline). Must be > 0.
        waterline_diameter: f64,
        /// Cone angle α from the horizontal [deg].
        #[schemars(range(min = 10, max = 85))]
        angle_deg: f64,
        /// Height of the conical part [m] (of each part for upward-downward). Must be > 0.
        /// Geometry: an upward (downward) cone narrows upward (downward) to the shaft diameter
        /// and passes z = 0 at the waterline diameter, so its narrow end is at
        /// z = ±(waterline_diameter − shaft_diameter)/2·tan α and its wide end cone_height
        /// further away; cone_height must be at least that reach. An upward-downward cone is
        /// widest at z = 0 and spans −cone_height..cone_height; its narrow ends,
        /// waterline_diameter − 2·cone_height/tan α wide, must not be narrower than the shaft.
        cone_height: f64,
        /// Diameter of the shaft (neck) the cone sits on [m]. Must be > 0 and smaller than the
        /// waterline diameter. The shaft runs from `position` up to shaft_height above the
        /// cone's top.
        shaft_diameter: f64,
        /// Height of the shaft (neck) above the cone [m].
        #[schemars(extend("default" = 2), range(min = 0))]
        shaft_height: Option<f64>,
        /// Facets around the circumference [-].
        #[schemars(extend("default" = DEFAULT_SEGMENTS), range(min = 8, max = 1024))]
        segments: Option<u32>,
    }
    /// A triangle mesh read from a file: STL (ASCII or binary), Wavefront OBJ, or the plain-text
    /// node/triangle format (SPEC §5.3). The file's coordinates are scaled, then rotated, then
    /// translated, and placed relative to `position` (and each leg's offset).
    kind Mesh placed
    /// A triangle mesh from a file, placed as for `[structure] kind = "mesh"`: scaled, rotated,
    /// translated, relative to `position`.
    part_doc
    {
        /// Reference point [x, y, z] [m]: the mesh's own coordinates are placed relative to it
        /// (the file's origin lands here). Loads' moments are taken about it.
        structure_position
        /// The point the file's origin lands on, [x, y, z] [m].
        part_position
        /// Path of the mesh file [-], relative to the scenario file's folder (or absolute). Its
        /// extension must be .stl, .obj, .txt, .mesh or .dat (any case): .stl is STL, .obj is
        /// Wavefront OBJ, the others the plain-text format. The file must exist; it is read
        /// when the model is built.
        file: String,
        /// Uniform scale factor applied to the file's coordinates [-].
        #[schemars(extend("default" = 1), extend("exclusiveMinimum" = 0))]
        scale: Option<f64>,
        /// Rotations of the scaled mesh about x, then y, then z (right-handed, about the
        /// file's origin), [rx, ry, rz] [deg]. Default [0, 0, 0]; finite.
        rotation_deg: Option<[f64; 3]>,
        /// Translation applied after the rotation, relative to `position`, [tx, ty, tz] [m].
        /// Default [0, 0, 0]; finite.
        translation: Option<[f64; 3]>,
    }
    // The composite, a structure kind of its own: its keys, then `friction` and `motion`.
    composite {
        /// A composite structure (SPEC §1.2): several parts, the `[[structure.parts]]` tables,
        /// each a cylinder, a cone or a mesh with its own position and orientation, moving
        /// together as one rigid structure with one set of dynamics (the seed's jack-up: a hull
        /// mesh on cone-fitted legs). Loads are given per part (`ice_force_parts.csv`) and in
        /// total; panels are laid on every part, around its own vertical axis.
        Composite {
            /// Reference point [x, y, z] [m]: loads' moments are taken about it. The parts stand
            /// at their own (absolute) positions.
            position: [f64; 3],
            /// The parts [-]: 1 to 16 `[[structure.parts]]` tables, each with a `kind` of
            /// "cylinder", "cone" or "mesh" and that kind's keys.
            parts: Vec<RawPart>,
        }
    }
}

/// How the structure moves (SPEC §1.2). Give EITHER `mass` with `stiffness` (and optionally
/// `damping`): a rigid body on springs with three translational degrees of freedom,
/// M·ẍ + C·ẋ + K·x = F_ice in each direction, a direction of zero stiffness held fixed; OR
/// `velocity`: towed at a constant velocity. Not both.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawDynamics {
    /// Structure mass M [kg]. With `stiffness`; must be > 0.
    pub mass: Option<f64>,
    /// Spring stiffness, [kx, ky, kz] [N/m]. With `mass`; each ≥ 0 and at least one > 0 (a
    /// direction of zero stiffness stays fixed). Natural frequency fn = √(k/M)/2π.
    pub stiffness: Option<[f64; 3]>,
    /// Viscous damping, [cx, cy, cz] [N·s/m]. Only with `mass` and `stiffness`; default
    /// [0, 0, 0], each ≥ 0. The damping ratio is ζ = c/(2·√(k·M)).
    pub damping: Option<[f64; 3]>,
    /// Prescribed constant velocity of a towed structure, [vx, vy, vz] [m/s]. Not with
    /// `mass`, `stiffness` or `damping`; finite.
    pub velocity: Option<[f64; 3]>,
}

/// Local-force panels (SPEC §1.2) on each leg: `rows` rows of height `row_height` stacked up
/// from `bottom`, each row divided around the leg's vertical axis into round(360/angle_deg)
/// columns of central angle angle_deg, column 0 starting at +x and counting counter-clockwise
/// seen from above. Every contact force on the structure is credited to the panel holding its
/// contact point; pressure = panel normal force / panel area.
#[skip_serializing_none]
#[derive(Debug, Clone, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawPanels {
    /// Height of one row of panels [m]. Must be > 0.
    pub row_height: f64,
    /// Number of rows [-].
    #[schemars(range(min = 1, max = 200))]
    pub rows: u32,
    /// Elevation of the bottom of the lowest row [m]; finite.
    pub bottom: f64,
    /// Central angle of one panel [deg]. 360/angle_deg must be within 0.01 of an integer: the
    /// number of columns is round(360/angle_deg).
    #[schemars(range(min = 1, max = 360))]
    pub angle_deg: f64,
}

section! {
    /// Element (micro) parameters (SPEC §1.3).
    #[derive(Default)]
    raw RawElement;
    /// Element (micro) parameters (SPEC §1.3), with the bond strengths already reduced by β.
    model Element at "element" {
        /// Elastic modulus E between particles [Pa].
        #[schemars(extend("default" = 1e9), range(min = 1e6, max = 1e11))]
        youngs_modulus: f64,
        /// Ratio of tangential to normal stiffness Ks/Kn [-], for contacts and bonds.
        #[schemars(extend("default" = 0.5), range(min = 0.1, max = 1))]
        stiffness_ratio: f64,
        /// Particle–particle friction coefficient μ [-].
        #[schemars(extend("default" = 0.3), range(min = 0, max = 2))]
        friction: f64,
        /// Rolling resistance coefficient μr of particle–particle and particle–structure contacts [-]:
        /// a rolling torque of up to μr·R*·Fn, R* = rA·rB/(rA + rB) (R* = r against the structure),
        /// against the relative rolling, so that broken ice (angular, interlocking) does not roll away
        /// like bare spheres: a sphere rests on a slope of angle θ while tan θ ≤ μr.
        #[schemars(extend("default" = 0), range(min = 0, max = 1))]
        rolling_friction: f64,
        /// Particle–particle restitution coefficient e [-].
        #[schemars(extend("default" = 0.3), range(min = 0.01, max = 1))]
        restitution: f64,
        /// Particle–structure friction coefficient [-].
        #[schemars(extend("default" = 0.15), range(min = 0, max = 2))]
        structure_friction: f64,
        /// Particle–structure restitution coefficient [-].
        #[schemars(extend("default" = 0.3), range(min = 0.01, max = 1))]
        structure_restitution: f64,
        /// Drag coefficient Cd of a particle against the water [-].
        #[schemars(extend("default" = 1.0), range(min = 0, max = 5))]
        drag_coefficient: f64,
        /// Added-mass coefficient Cm [-].
        #[schemars(extend("default" = 0.5), range(min = 0, max = 2))]
        added_mass_coefficient: f64,
        /// Rotational water drag coefficient [-]: torque = -c·ρw·r⁵·|ω|·ω·(V_sub/V), so free pieces do
        /// not spin forever.
        #[schemars(extend("default" = 0.5), range(min = 0, max = 10))]
        rotational_drag_coefficient: f64,
        /// Maximum bond tensile strength σb,max [Pa] (SPEC 13: σb = β(νb)·σb,max).
        #[schemars(extend("default" = 1.2e6), range(min = BOND_STRENGTH_MAX_RANGE.0, max = BOND_STRENGTH_MAX_RANGE.1))]
        bond_tensile_strength_max: f64,
        /// Maximum bond shear strength τb,max [Pa] (τb = β(νb)·τb,max). Default 2·σb,max.
        #[schemars(range(min = BOND_STRENGTH_MAX_RANGE.0, max = BOND_STRENGTH_MAX_RANGE.1))]
        code bond_shear_strength_max: Option<f64> => f64,
        /// Bond failure criteria (SPEC §2.2b): "mohr-coulomb" (tension, Mohr–Coulomb shear and a
        /// compressive limit) or "seed" (tension and shear only, SPEC 10–11). Default
        /// "mohr-coulomb".
        failure: FailureModel,
        /// Friction angle φb of the bonds' Mohr–Coulomb shear strength [deg] (SPEC 11a: τb' = τb + tan
        /// φb·σn). Used by "mohr-coulomb" only.
        #[schemars(extend("default" = DEFAULT_BOND_FRICTION_ANGLE_DEG), range(min = 0, max = 60))]
        degrees bond_friction_angle_deg => bond_friction_angle,
        /// Maximum bond compressive strength σcb,max [Pa] (SPEC 11b; σcb = β(νb)·σcb,max). Default
        /// 10·σb,max. Used by "mohr-coulomb" only.
        #[schemars(range(
            min = BOND_COMPRESSIVE_STRENGTH_MAX_RANGE.0,
            max = BOND_COMPRESSIVE_STRENGTH_MAX_RANGE.1
        ))]
        code bond_compressive_strength_max: Option<f64> => f64,
        /// Bond radius multiplier λ [-]: bond disc radius R̄ = λ·min(rA, rB).
        #[schemars(extend("default" = 1), range(min = 0.1, max = 1))]
        bond_radius_multiplier: f64,
        /// Damping ratio of the bond springs [-] (viscous, acts on the relative velocity, not counted
        /// in the bond stresses). Defaults to ζn of the particle restitution (SPEC 6).
        #[schemars(range(min = 0, max = 1))]
        code bond_damping_ratio: Option<f64> => f64,
        /// Crushing at the ice–structure contact (SPEC §2.4b) [-]: true holds each contact's
        /// normal force at pc·A of its patch A = π(2Rδ − δ²) and crushes away the volume pressed
        /// into the wall; false keeps the elastic contact alone. Default true.
        code(to_raw) crushing: Option<bool> => Option<Crushing>,
        /// Crushing pressure pc of the ice at the structure [Pa] (with `pressure_area_exponent` ≠ 0, p0
        /// at a nominal contact area of 1 m²). Defaults to the ice's uniaxial compressive strength σc
        /// (`ice.compressive_strength`, or from T, S and ε̇). Typical values: 1–3 MPa for field process
        /// pressure over a few m² (ISO 19906 A.8.2.4.3 takes C_R = 1.8–2.8 MPa), 5–10 MPa for small
        /// laboratory contacts.
        #[schemars(range(min = 1e4, max = 1e8))]
        code crushing_pressure: Option<f64>,
        /// Exponent n of the process pressure–area law pc = p0·(A_nom/1 m²)^n, A_nom the ice
        /// thickness times the width in contact [-]; 0: pc constant. Sanderson (1988) and ISO 19906 A.8.2.4.3 give about −0.5 for process
        /// pressure–area curves (Masterson & Frederking 1993: −0.4 to −0.7); the CPU backend only.
        #[schemars(extend("default" = 0), range(min = -0.8, max = 0))]
        code pressure_area_exponent: Option<f64>,
        /// Fraction of its initial volume below which a crushed particle is removed, its bonds ending
        /// in mode `crushing` [-].
        #[schemars(extend("default" = DEFAULT_CRUSHING_REMOVAL_FRACTION), range(min = 0.01, max = 0.9))]
        code crushing_removal_fraction: Option<f64>,
        /// Bond tensile strength σb = β·σb,max [Pa] (SPEC 13).
        derived bond_tensile_strength: f64,
        /// Bond shear strength τb = β·τb,max [Pa].
        derived bond_shear_strength: f64,
        /// Bond compressive strength σcb = β·σcb,max [Pa] (SPEC 11b).
        derived bond_compressive_strength: f64,
    }
}

/// The crushing contact at the structure as the scenario gives it (SPEC §2.4b).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crushing {
    /// Crushing pressure pc, or p0 of the pressure–area law [Pa]; `None`: the ice's σc.
    pub pressure: Option<f64>,
    /// Exponent n of pc = p0·(A_nom/1 m²)^n [-].
    pub pressure_area_exponent: f64,
    /// Remaining volume fraction below which a crushed particle is removed [-].
    pub removal_fraction: f64,
}

impl Crushing {
    /// The crushing law for ice of compressive strength `sigma_c` [Pa].
    pub fn law(&self, sigma_c: f64) -> crate::physics::crushing::CrushingLaw {
        crate::physics::crushing::CrushingLaw {
            pressure: self.pressure.unwrap_or(sigma_c),
            exponent: self.pressure_area_exponent,
            removal_fraction: self.removal_fraction,
        }
    }
}

section! {
    /// Run controls.
    raw RawRun;
    /// Run controls.
    model Run at "run" {
        /// Simulated time [s]. Must be > 0 and ≤ 1e6; `icedem run --duration` overrides it.
        code duration: f64 => f64,
        /// Fixed time step Δt [s]. Default: Tbc / `time_step_divisor` over the stiffest, lightest
        /// pair (SPEC 7). Must be > 0 and not above the automatic step.
        code time_step: Option<f64> => Option<f64>,
        /// Divisor of the binary contact time Tbc for the automatic time step [-].
        #[schemars(extend("default" = 50), range(min = 10, max = 1000))]
        time_step_divisor: f64,
        /// Interval between rows of the time-history CSV files [s]; each row holds the mean over
        /// the interval. At least Δt and at most the duration.
        #[schemars(extend("default" = 0.01), extend("exclusiveMinimum" = 0))]
        output_interval: f64,
        /// Interval between animation frames (ANIMATION_3D.DAT, ParaView, frames.bin) [s]. 0 frames are
        /// written when it exceeds the duration, except the first.
        #[schemars(extend("default" = 0.1), extend("exclusiveMinimum" = 0))]
        frame_interval: f64,
        /// Wall-clock time between checkpoints of a run [s]: the whole state is saved to
        /// `checkpoint.bin` in the results folder, so `icedem run --resume DIR` continues a killed
        /// run from there (0: a checkpoint only when the run is stopped).
        #[schemars(extend("default" = DEFAULT_CHECKPOINT_INTERVAL), range(min = 0))]
        checkpoint_interval: f64,
        /// Verlet skin of the neighbour lists, as a fraction of the largest particle diameter [-].
        #[schemars(extend("default" = 0.2), range(min = 0.01, max = 1))]
        skin: f64,
        /// Random seed [-]. The same scenario and seed give the same results.
        #[schemars(extend("default" = DEFAULT_SEED))]
        code seed: Option<u64> => u64,
    }
}
