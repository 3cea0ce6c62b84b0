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
    Template {
        name: "jacket",
        description: "Level ice (0.25 m) drifting at 1 m/s onto a four-leg jacket with upward-downward cones, with local-force panels",
        source: include_str!("../../templates/jacket.toml"),
    },
    Template {
        name: "mesh",
        description: "Level ice (0.25 m) drifting at 1 m/s onto a structure imported from an STL mesh (a cylinder of radius 0.6 m)",
        source: include_str!("../../templates/mesh.toml"),
    },
    Template {
        name: "monopile-vibration",
        description: "Level ice (0.2 m) drifting at 0.5 m/s onto a compliant monopile on springs (1.6 Hz, 2 % damping), with panels",
        source: include_str!("../../templates/monopile-vibration.toml"),
    },
    Template {
        name: "jack-up",
        description: "Level ice (0.25 m) drifting at 1 m/s onto a jack-up: a hull mesh on three legs with upward-downward cones (a composite structure, loads per part)",
        source: include_str!("../../templates/jack-up.toml"),
    },
    Template {
        name: "brash-channel",
        description: "An upward cone towed at 1 m/s through a brash channel (80 % concentration, 0.6 m pieces, two pieces deep) at rest",
        source: include_str!("../../templates/brash-channel.toml"),
    },
    Template {
        name: "towed-cone",
        description: "An upward cone towed at 1 m/s through level ice (0.25 m) at rest",
        source: include_str!("../../templates/towed-cone.toml"),
    },
];

/// The folder holding the template files in the source tree; a relative mesh `file` in a
/// template is relative to it.
pub const TEMPLATES_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/templates");

impl Template {
    /// The template's text with every relative mesh path (a `file = "..."` line) taken from
    /// `templates_dir` and written absolute, so the text works wherever it is saved (what
    /// `icedem new` writes). Other lines are unchanged.
    pub fn with_absolute_paths(&self, templates_dir: &std::path::Path) -> String {
        let mut out = String::with_capacity(self.source.len());
        for line in self.source.split_inclusive('\n') {
            let rewritten = line
                .strip_prefix("file = ")
                .and_then(|rest| toml::from_str::<toml::Table>(&format!("f = {rest}")).ok())
                .and_then(|t| t.get("f").and_then(|v| v.as_str()).map(str::to_string))
                .filter(|f| std::path::Path::new(f).is_relative())
                .map(|f| {
                    let abs = templates_dir.join(f);
                    // A clean path where the file exists; an absolute one (keeping `..`) otherwise.
                    let abs = std::fs::canonicalize(&abs)
                        .or_else(|_| std::path::absolute(&abs))
                        .unwrap_or(abs);
                    let quoted = toml::Value::String(abs.to_string_lossy().into_owned());
                    let eol = if line.ends_with('\n') { "\n" } else { "" };
                    format!("file = {quoted}{eol}")
                });
            out.push_str(rewritten.as_deref().unwrap_or(line));
        }
        out
    }
}

/// The template called `name`, if there is one.
pub fn find(name: &str) -> Option<&'static Template> {
    TEMPLATES.iter().find(|t| t.name == name)
}

/// Shipped mesh the `mesh` template names, relative to [`TEMPLATES_DIR`].
#[cfg(test)]
pub(crate) const MESH_TEMPLATE_FILE: &str = "../meshes/cylinder_r0.6_h5.stl";

/// The folder tests take the templates' relative mesh paths from: [`TEMPLATES_DIR`] when the
/// shipped mesh is there; otherwise a temporary `templates` folder with a placeholder file at
/// the same relative path, so that only the file's existence is not tested (the file is read
/// when the model is built, not when the scenario is validated).
#[cfg(test)]
pub(crate) fn test_base() -> &'static std::path::Path {
    use std::path::{Path, PathBuf};
    use std::sync::OnceLock;
    static BASE: OnceLock<(Option<tempfile::TempDir>, PathBuf)> = OnceLock::new();
    let (_, base) = BASE.get_or_init(|| {
        if Path::new(TEMPLATES_DIR).join(MESH_TEMPLATE_FILE).is_file() {
            return (None, PathBuf::from(TEMPLATES_DIR));
        }
        let dir = tempfile::tempdir().expect("temporary folder");
        let base = dir.path().join("templates");
        let mesh = base.join(MESH_TEMPLATE_FILE);
        std::fs::create_dir_all(&base).expect("templates folder");
        if let Some(parent) = mesh.parent() {
            std::fs::create_dir_all(parent).expect("meshes folder");
        }
        std::fs::write(&mesh, "solid placeholder\nendsolid placeholder\n").expect("mesh");
        (Some(dir), base)
    });
    base
}

/// Parses template text the way a template file in its folder reads (see [`test_base`]).
#[cfg(test)]
pub(crate) fn parse_template(
    source: &str,
    name: &str,
) -> Result<super::Scenario, super::ScenarioError> {
    super::parse_in(source, name, test_base())
}
