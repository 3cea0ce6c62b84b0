//! Commented scenario templates that `icedem new` writes and users edit.

/// A scenario template.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Template {
    /// Name given to `icedem new` [-].
    pub name: &'static str,
    /// One-line description [-].
    pub description: &'static str,
    /// The commented TOML text [-].
    pub source: &'static str,
}

/// Every template, in the order `icedem new --list` shows them.
pub const TEMPLATES: &[Template] = &[
    Template {
        name: "level-cone",
        description: "Level ice (0.25 m, Bohai-like) drifting at 1 m/s onto an upward ice-breaking cone",
        source: include_str!("../../templates/level-cone.toml"),
    },
    Template {
        name: "level-cylinder",
        description: "Level ice (0.25 m, Bohai-like) drifting at 1 m/s onto a vertical cylinder of radius 0.5 m",
        source: include_str!("../../templates/level-cylinder.toml"),
    },
    Template {
        name: "floes-polygon",
        description: "Polygonal (Voronoi) floes, 16 m × 8 m at 60 % concentration, drifting at 1 m/s onto an upward cone",
        source: include_str!("../../templates/floes-polygon.toml"),
    },
    Template {
        name: "floes-circle",
        description: "Circular floes of random size (2 m mean) at 45 % concentration drifting at 1 m/s onto an upward cone",
        source: include_str!("../../templates/floes-circle.toml"),
    },
    Template {
        name: "floes-rectangle",
        description: "Rectangular floes of random size (2.5 m mean, aspect 0.6) at 45 % concentration drifting at 1 m/s onto an upward cone",
        source: include_str!("../../templates/floes-rectangle.toml"),
    },
    Template {
        name: "ridge",
        description: "A first-year ridge (keel 2.2 m) embedded in 0.25 m level ice drifting at 0.5 m/s onto a vertical cylinder",
        source: include_str!("../../templates/ridge.toml"),
    },
    Template {
        name: "floes-waves",
        description: "Circular floes at 30 % concentration in a 20 m, 0.4 m regular wave, drifting towards an upward cone",
        source: include_str!("../../templates/floes-waves.toml"),
    },
];

/// The template called `name`, if there is one.
pub fn find(name: &str) -> Option<&'static Template> {
    TEMPLATES.iter().find(|t| t.name == name)
}
