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
];

/// The template called `name`, if there is one.
pub fn find(name: &str) -> Option<&'static Template> {
    TEMPLATES.iter().find(|t| t.name == name)
}
