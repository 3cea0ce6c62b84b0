//! The validated scenario: every value checked, every default filled in, SI units, no
//! `Option`s and no strings the physics has to interpret. Built by [`super::validate`].
//!
//! The resolved structs of the tables declared once in [`super::raw`] (`Ice`, `LevelIce`,
//! `FloeField`, `Ridge`, `BrashField`, `Water`, `Wave`, `Element`, `Run`: one `section!` gives
//! each with its raw struct) are re-exported here; the structure's, whose file form is a
//! table per kind, are declared below.

// The tables declared once, raw and resolved together, in `raw.rs` (`section!`): their
// resolved structs and the types they hold.
pub use super::raw::{
    BrashField, ConeDirection, Crushing, Element, FailureModel, FloeField, FloeShapes, Ice,
    LevelIce, Normal, Packing, Ridge, Run, StrengthSource, Water, Wave,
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

impl BrashField {
    /// The distribution of the pieces' size (side of the square seen from above) [m].
    pub fn size(&self) -> Bounded {
        Bounded {
            mean: self.size_mean,
            variance: self.size_variance,
            min: self.size_min,
            max: self.size_max,
        }
    }

    /// The distribution of the pieces' thickness [m].
    pub fn thickness(&self) -> Bounded {
        Bounded {
            mean: self.thickness_mean,
            variance: self.thickness_variance,
            min: self.thickness_min,
            max: self.thickness_max,
        }
    }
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
