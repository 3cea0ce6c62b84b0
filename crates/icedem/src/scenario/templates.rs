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

/// Study templates (docs/study.md), which `icedem new` writes with the scenario template
/// their `base` names beside them; not scenarios, so apart from [`TEMPLATES`].
pub const STUDY_TEMPLATES: &[Template] = &[
    Template {
        name: "study-cylinder-grid",
        description: "A 3 × 3 grid of level ice thickness h and cylinder radius over the level-cylinder scenario, short runs",
        source: include_str!("../../templates/study-cylinder-grid.toml"),
    },
    Template {
        name: "study-cone-mc",
        description: "A Monte Carlo sample of level ice thickness and drift speed over the level-cone scenario, with an exceedance curve",
        source: include_str!("../../templates/study-cone-mc.toml"),
    },
];

/// The study template called `name`, if there is one.
pub fn find_study(name: &str) -> Option<&'static Template> {
    STUDY_TEMPLATES.iter().find(|t| t.name == name)
}

/// The folder holding the template files in the source tree; a relative mesh `file` in a
/// template is relative to it.
pub const TEMPLATES_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/templates");

/// A mesh file shipped with IceDEM that a template names, kept in the binary so that
/// `icedem new` can write it beside a new scenario wherever the binary runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedMesh {
    /// The file's name, as the templates' `file = "../meshes/NAME"` lines end [-].
    pub name: &'static str,
    /// The file's bytes [-].
    pub bytes: &'static [u8],
}

/// Every mesh file a template names.
pub const MESHES: &[ShippedMesh] = &[
    ShippedMesh {
        name: "cylinder_r0.6_h5.stl",
        bytes: include_bytes!("../../meshes/cylinder_r0.6_h5.stl"),
    },
    ShippedMesh {
        name: "jackup_hull_5x5x1.txt",
        bytes: include_bytes!("../../meshes/jackup_hull_5x5x1.txt"),
    },
];

/// The folder, beside a scenario file that `icedem new` writes, holding the meshes it names.
pub const MESH_FOLDER: &str = "meshes";

/// A template made to stand on its own in any folder ([`Template::standalone`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Standalone {
    /// The scenario text, naming each mesh file relative to the scenario file's folder [-].
    pub text: String,
    /// Each mesh file the text names: its path relative to the scenario file's folder and
    /// the bytes to write there [-].
    pub files: Vec<(std::path::PathBuf, &'static [u8])>,
}

impl Template {
    /// The template's text with every relative mesh path (a `file = "..."` line) taken from
    /// `templates_dir` and written absolute, so the text works wherever it is saved while
    /// the templates folder stays where it is (the window's unsaved templates, the tests).
    /// Other lines are unchanged.
    pub fn with_absolute_paths(&self, templates_dir: &std::path::Path) -> String {
        rewrite_files(self.source, |f| {
            let abs = templates_dir.join(f);
            // A clean path where the file exists; an absolute one (keeping `..`) otherwise.
            let abs = std::fs::canonicalize(&abs)
                .or_else(|_| std::path::absolute(&abs))
                .unwrap_or(abs);
            Some(abs.to_string_lossy().into_owned())
        })
    }

    /// What `icedem new` writes: the text with each shipped mesh named as
    /// `meshes/NAME` (relative to the scenario file's folder, so the folder can be moved or
    /// copied whole), and those files' bytes. A mesh the binary does not ship (none today;
    /// a test holds every template to [`MESHES`]) is named absolute, as
    /// [`Template::with_absolute_paths`] does.
    pub fn standalone(&self) -> Standalone {
        let mut files = Vec::new();
        let text = rewrite_files(self.source, |f| {
            let name = std::path::Path::new(f).file_name()?.to_str()?;
            let Some(m) = MESHES.iter().find(|m| m.name == name) else {
                let abs = std::path::Path::new(TEMPLATES_DIR).join(f);
                return Some(abs.to_string_lossy().into_owned());
            };
            let rel = format!("{MESH_FOLDER}/{}", m.name);
            if !files.iter().any(|(p, _)| *p == std::path::Path::new(&rel)) {
                files.push((std::path::PathBuf::from(&rel), m.bytes));
            }
            Some(rel)
        });
        Standalone { text, files }
    }
}

/// `source` with each relative path of a `file = "..."` line replaced by what `to` makes
/// of it (`None`: the line as it was); other lines, comments included, unchanged.
fn rewrite_files(source: &str, mut to: impl FnMut(&str) -> Option<String>) -> String {
    let mut out = String::with_capacity(source.len());
    for line in source.split_inclusive('\n') {
        let rewritten = line
            .strip_prefix("file = ")
            .and_then(|rest| toml::from_str::<toml::Table>(&format!("f = {rest}")).ok())
            .and_then(|t| t.get("f").and_then(|v| v.as_str()).map(str::to_string))
            .filter(|f| std::path::Path::new(f).is_relative())
            .and_then(|f| to(&f))
            .map(|new| {
                let quoted = toml::Value::String(new);
                let eol = if line.ends_with('\n') { "\n" } else { "" };
                format!("file = {quoted}{eol}")
            });
        out.push_str(rewritten.as_deref().unwrap_or(line));
    }
    out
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

#[cfg(test)]
mod tests {
    // Rule: what `icedem new` writes names every mesh relative to the scenario file, ships
    // the mesh's bytes with it, and validates in any folder it is written to.
    use super::*;

    #[test]
    fn standalone_templates_name_their_meshes_beside_them() {
        let mut with_mesh = 0;
        for t in TEMPLATES {
            let s = t.standalone();
            // Only the `file = ` lines change.
            let changed: Vec<&str> = t
                .source
                .lines()
                .zip(s.text.lines())
                .filter(|(a, b)| a != b)
                .map(|(_, b)| b)
                .collect();
            assert_eq!(
                t.source.lines().count(),
                s.text.lines().count(),
                "{}",
                t.name
            );
            assert_eq!(changed.len(), s.files.len(), "{}: {changed:?}", t.name);
            for (line, (rel, _)) in changed.iter().zip(&s.files) {
                let rel = rel.to_str().unwrap();
                assert_eq!(*line, format!("file = \"{rel}\""), "{}", t.name);
                assert!(rel.starts_with("meshes/"), "{}: {rel}", t.name);
            }
            if s.files.is_empty() {
                assert_eq!(s.text, t.source, "{}", t.name);
                continue;
            }
            with_mesh += 1;
            // Written with its files into a fresh folder, it validates there: the relative
            // path is taken from the scenario's folder.
            let dir = tempfile::tempdir().unwrap();
            for (rel, bytes) in &s.files {
                let p = dir.path().join(rel);
                std::fs::create_dir_all(p.parent().unwrap()).unwrap();
                std::fs::write(&p, bytes).unwrap();
            }
            let file = dir.path().join(format!("{}.toml", t.name));
            std::fs::write(&file, &s.text).unwrap();
            if let Err(e) = super::super::load(&file) {
                panic!("{}: {e}", t.name);
            }
        }
        // The mesh and jack-up templates, at least.
        assert!(with_mesh >= 2, "{with_mesh}");
    }

    #[test]
    fn every_mesh_a_template_names_is_shipped() {
        for t in TEMPLATES {
            for line in t.source.lines().filter(|l| l.starts_with("file = ")) {
                assert!(
                    MESHES.iter().any(|m| line.contains(m.name)),
                    "{}: {line} names a mesh MESHES lacks",
                    t.name
                );
            }
        }
    }
}
