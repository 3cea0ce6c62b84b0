//! The validated scenario: every value checked, every default filled in, SI units, no
//! `Option`s and no strings the physics has to interpret. Built by [`super::validate`].
//!
//! The resolved structs of the tables declared once in [`super::raw`] (`Water`, `Wave`,
//! `Element`, `Run`, `LevelIce`, `Ridge`: one `section!` gives each with its raw struct) are
//! re-exported here; the others are declared below.

// The tables whose keys are plain values are declared once, raw and resolved together, in
// `raw.rs` (`section!`): their resolved structs are these.
pub use super::raw::{
    ConeDirection, Crushing, Element, FailureModel, LevelIce, Packing, Ridge, Run, Water, Wave,
};
use glam::DVec3;

/// A checked, defaulted scenario: what the builders and the engine take.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Free-text title [-].
    pub title: String,
    /// Ice properties (given and derived) and the ice body.
    pub ice: Ice,
    /// Water and gravity.
    pub water: Water,
    /// The structure.
    pub structure: Structure,
    /// Element (micro) parameters.
    pub element: Element,
    /// Run controls.
    pub run: Run,
}

/// Where the ice strength came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrengthSource {
    /// Temperature and salinity were given; strengths derived.
    PhysicalProperties,
    /// Strengths were given; brine volume derived by inverting Timco & O'Brien (1994).
    Strengths,
}

/// Ice properties, given and derived (SPEC §1.1, §2.2).
#[derive(Debug, Clone, PartialEq)]
pub struct Ice {
    /// Ice density ρi [kg/m³].
    pub density: f64,
    /// Ice temperature T [°C]; `None` when the strengths were given instead.
    pub temperature_c: Option<f64>,
    /// Ice salinity S [‰]; `None` when the strengths were given instead.
    pub salinity_ppt: Option<f64>,
    /// Brine volume νb as a fraction [-] (SPEC 15 gives it in ‰; this is ‰/1000).
    pub brine_volume: f64,
    /// Strength reduction factor β = exp(−4.29·√νb) [-] (SPEC 14).
    pub beta: f64,
    /// Flexural strength σf [Pa] (given, or Timco & O'Brien 1994).
    pub flexural_strength: f64,
    /// Uniaxial compressive strength σc [Pa] (given, or Timco & Frederking 1990).
    pub compressive_strength: f64,
    /// Strain rate used in the compressive-strength relation [1/s].
    pub strain_rate: f64,
    /// Which set the user gave.
    pub source: StrengthSource,
    /// A level ice sheet, if any.
    pub level: Option<LevelIce>,
    /// A field of floes, if any.
    pub floes: Option<FloeField>,
    /// A first-year ridge, if any (embedded in the level ice when both are given).
    pub ridge: Option<Ridge>,
    /// A brash ice field, if any.
    pub brash: Option<BrashField>,
}

/// A normal distribution truncated to its limits: draws outside [min, max] are drawn again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounded {
    /// Mean of the normal [unit of the quantity].
    pub mean: f64,
    /// Variance of the normal [unit²].
    pub variance: f64,
    /// Smallest value drawn [unit of the quantity].
    pub min: f64,
    /// Largest value drawn [unit of the quantity].
    pub max: f64,
}

/// A brash ice field (SPEC §1.1): loose square pieces over an L × W rectangle, one particle
/// or a small bonded cluster each, possibly several pieces deep.
#[derive(Debug, Clone, PartialEq)]
pub struct BrashField {
    /// Field length along x [m].
    pub length: f64,
    /// Field width along y [m].
    pub width: f64,
    /// Corner of the field with the smallest x and y [m].
    pub position: [f64; 2],
    /// Drift velocity of every piece [m/s].
    pub velocity: DVec3,
    /// Target surface concentration: covered area / field area [-].
    pub concentration: f64,
    /// Piece size (side of the square seen from above) [m].
    pub size: Bounded,
    /// Piece thickness [m].
    pub thickness: Bounded,
    /// Target thickness of the brash layer [m].
    pub layer_thickness: f64,
    /// Most particles across one piece [-].
    pub max_particles_across: u32,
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

/// A field of separate floes over an L × W area (SPEC §1.1).
#[derive(Debug, Clone, PartialEq)]
pub struct FloeField {
    /// Area length along x [m].
    pub length: f64,
    /// Area width along y [m].
    pub width: f64,
    /// Corner of the area with the smallest x and y [m].
    pub position: [f64; 2],
    /// Target concentration: floe area / field area [-].
    pub concentration: f64,
    /// Floe shapes and sizes.
    pub shapes: FloeShapes,
    /// Particle diameter [m] (each floe adjusts it slightly so its layers fill its thickness).
    pub particle_diameter: f64,
    /// Lattice packing inside each floe.
    pub packing: Packing,
    /// Drift velocity of every floe [m/s].
    pub velocity: DVec3,
}

/// Shape of a structure.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Vertical cylinder standing on the reference point.
    Cylinder {
        /// Radius R [m].
        radius: f64,
        /// Height H [m].
        height: f64,
    },
    /// Ice-breaking cone on a shaft.
    Cone {
        /// Breaking direction.
        direction: ConeDirection,
        /// Diameter at z = 0 [m] (widest diameter for upward-downward).
        waterline_diameter: f64,
        /// Cone angle from the horizontal α [rad].
        angle: f64,
        /// Height of each conical part [m].
        cone_height: f64,
        /// Shaft (neck) diameter [m].
        shaft_diameter: f64,
        /// Shaft (neck) height above the cone [m].
        shaft_height: f64,
    },
    /// A triangle mesh from a file (STL ASCII or binary, Wavefront OBJ, or the plain-text
    /// node/triangle format of SPEC §5.3), placed by scale, then rotation, then translation.
    Mesh {
        /// The mesh file, resolved against the scenario file's folder.
        path: std::path::PathBuf,
        /// Uniform scale factor applied to the file's coordinates [-].
        scale: f64,
        /// Rotations about x, then y, then z (right-handed) [rad].
        rotation: DVec3,
        /// Translation applied last, relative to the leg's position [m].
        translation: DVec3,
    },
    /// Several parts moving together as one rigid structure (SPEC §1.2); `legs` is then one
    /// leg at the reference point.
    Composite {
        /// The parts, in the order of the file.
        parts: Vec<Part>,
    },
}

/// Default rotation of a composite's cylinder or cone part, [rx, ry, rz] [deg]: upright.
pub const DEFAULT_PART_ROTATION: [f64; 3] = [0.0; 3];

/// One part of a composite structure: a shape built on its position, then turned about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Name in outputs and messages [-].
    pub name: String,
    /// Where the shape stands (a cylinder's base centre, a cone's lowest shaft point, a
    /// mesh's origin) [m].
    pub position: DVec3,
    /// Rotations about x, then y, then z through `position` [rad] (zero for a mesh, whose
    /// own rotation is in its shape).
    pub rotation: DVec3,
    /// The shape (not a composite).
    pub shape: Shape,
    /// Facets around the circumference of a built shape [-].
    pub segments: u32,
}

/// How the structure moves (SPEC §1.2).
#[derive(Debug, Clone, PartialEq)]
pub enum Dynamics {
    /// Fixed in place.
    Fixed,
    /// A rigid body on springs: M·ẍ + C·ẋ + K·x = F_ice per direction. A direction with zero
    /// stiffness stays fixed.
    Springs {
        /// Structure mass M [kg].
        mass: f64,
        /// Stiffness (kx, ky, kz) [N/m].
        stiffness: DVec3,
        /// Damping (cx, cy, cz) [N·s/m].
        damping: DVec3,
    },
    /// Moving at a prescribed constant velocity (a towed structure) [m/s].
    Towed {
        /// Velocity [m/s].
        velocity: DVec3,
    },
}

/// Local-force panels (SPEC §1.2): the grid the model lays on every leg.
pub use crate::model::panels::PanelGrid as Panels;

/// The structure (SPEC §1.2): one shape repeated on each leg.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// Reference point: loads' moments are about it, and the legs stand at offsets from it [m].
    pub position: DVec3,
    /// Shape and dimensions of each leg.
    pub shape: Shape,
    /// Facets around the circumference [-] (built shapes).
    pub segments: u32,
    /// Particle–structure friction coefficient [-].
    pub friction: f64,
    /// Horizontal offsets of the legs from `position`, [dx, dy, 0] [m]; one leg at [0, 0, 0]
    /// unless several are given.
    pub legs: Vec<DVec3>,
    /// How the structure moves.
    pub dynamics: Dynamics,
    /// Local-force panels, if any.
    pub panels: Option<Panels>,
}
