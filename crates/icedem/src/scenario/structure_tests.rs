// Rule pinned: imported meshes, several legs, structure dynamics (springs or towed) and
// local-force panels are read into their validated types with every default filled in, every
// broken rule of theirs is reported at once at its line with its key path, and their resolved
// TOML reads back to the same scenario.

use std::f64::consts::PI;
use std::path::Path;

use glam::DVec3;

use super::templates::{find, parse_template, test_base, MESH_TEMPLATE_FILE, TEMPLATES_DIR};
use super::test_support::{at, edit, errors, line_of, ok, template};
use super::*;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn new_templates_give_the_structures_they_describe() {
    // Jacket: four upward-downward cones at [±1.5, ±1.5], fixed, with 4 × 12 panels.
    let j = ok(template("jacket"));
    let legs: Vec<[f64; 3]> = j.structure.legs.iter().map(|l| l.to_array()).collect();
    assert_eq!(
        legs,
        [
            [-1.5, -1.5, 0.0],
            [1.5, -1.5, 0.0],
            [-1.5, 1.5, 0.0],
            [1.5, 1.5, 0.0]
        ]
    );
    match j.structure.shape {
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            cone_height,
            shaft_diameter,
            ..
        } => {
            assert_eq!(direction, ConeDirection::UpwardDownward);
            assert_eq!(
                (waterline_diameter, cone_height, shaft_diameter),
                (1.2, 0.5, 0.5)
            );
            assert!(close(angle, PI / 3.0));
        }
        ref other => panic!("not a cone: {other:?}"),
    }
    assert_eq!(j.structure.dynamics, Dynamics::Fixed);
    let p = j.structure.panels.clone().unwrap();
    assert_eq!((p.row_height, p.rows, p.bottom), (0.25, 4, -0.5));
    assert!(close(p.angle, PI / 6.0));
    assert_eq!((2.0 * PI / p.angle).round(), 12.0);
    // Level ice 8 m wide × 6 m long; its leading edge 0.25 m from the front legs' cones
    // (centres at x = −1.5, widest radius 0.6).
    let l = j.ice.level.as_ref().unwrap();
    assert_eq!((l.width, l.length, l.thickness), (8.0, 6.0, 0.25));
    let gap = (-1.5 - 0.6) - (l.position[0] + l.length);
    assert!((0.2..=0.3).contains(&gap), "gap {gap}");
    assert_eq!((l.velocity, l.kb_kn), (DVec3::X, 1.0));

    // Mesh: the shipped cylinder, untransformed, base at z = −2.5.
    let m = ok(template("mesh"));
    assert_eq!(m.structure.position, DVec3::new(0.0, 0.0, -2.5));
    match &m.structure.shape {
        Shape::Mesh {
            path,
            scale,
            rotation,
            translation,
        } => {
            assert_eq!(*path, test_base().join(MESH_TEMPLATE_FILE));
            assert!(path.ends_with("meshes/cylinder_r0.6_h5.stl"), "{path:?}");
            assert_eq!(
                (*scale, *rotation, *translation),
                (1.0, DVec3::ZERO, DVec3::ZERO)
            );
        }
        other => panic!("not a mesh: {other:?}"),
    }
    assert_eq!(m.structure.legs, [DVec3::ZERO]);
    assert!(m.structure.panels.is_some());
    let l = m.ice.level.as_ref().unwrap();
    let gap = -0.6 - (l.position[0] + l.length);
    assert!((0.2..=0.3).contains(&gap), "gap {gap}");

    // Monopile: radius 0.5 m on springs, ζ = c/(2·√(k·M)) = 8000/(2·√(2e6·2e4)) = 0.02.
    let v = ok(template("monopile-vibration"));
    assert_eq!(
        v.structure.shape,
        Shape::Cylinder {
            radius: 0.5,
            height: 4.0
        }
    );
    assert_eq!(v.structure.position, DVec3::new(0.0, 0.0, -2.0));
    match v.structure.dynamics {
        Dynamics::Springs {
            mass,
            stiffness,
            damping,
        } => {
            assert_eq!(mass, 2e4);
            assert_eq!(stiffness, DVec3::new(2e6, 2e6, 0.0));
            let zeta = damping.x / (2.0 * (stiffness.x * mass).sqrt());
            assert!(close(zeta, 0.02), "ζ = {zeta}");
            assert_eq!(damping.z, 0.0);
            // fn = √(k/M)/2π = 10/2π = 1.5915 Hz.
            let f = (stiffness.x / mass).sqrt() / (2.0 * PI);
            assert!((f - 1.5915).abs() < 1e-4, "{f}");
        }
        ref other => panic!("not on springs: {other:?}"),
    }
    let p = v.structure.panels.clone().unwrap();
    assert_eq!((p.row_height, p.rows, p.bottom), (0.1, 6, -0.3));
    let l = v.ice.level.as_ref().unwrap();
    assert_eq!((l.thickness, l.velocity.x), (0.2, 0.5));
    let gap = -0.5 - (l.position[0] + l.length);
    assert!((0.2..=0.3).contains(&gap), "gap {gap}");

    // Towed cone: the level-cone geometry moving at −1 m/s through ice at rest.
    let t = ok(template("towed-cone"));
    assert_eq!(
        t.structure.dynamics,
        Dynamics::Towed {
            velocity: DVec3::new(-1.0, 0.0, 0.0)
        }
    );
    let c = ok(template("level-cone"));
    assert_eq!(t.structure.shape, c.structure.shape);
    let l = t.ice.level.as_ref().unwrap();
    assert_eq!((l.velocity, l.kb_kn), (DVec3::ZERO, 1.0));
    // Widest radius of the cone: 0.75 + (1.5 − 0.7794)/tan 60° = 1.1660 m.
    let reach = 0.45 * 3f64.sqrt();
    let widest = 0.75 + (1.5 - reach) / 3f64.sqrt();
    let gap = -widest - (l.position[0] + l.length);
    assert!((0.2..=0.3).contains(&gap), "gap {gap}");
}

#[test]
fn mesh_template_loads_from_its_folder_and_new_makes_its_path_absolute() {
    let shipped = Path::new(TEMPLATES_DIR).join(MESH_TEMPLATE_FILE);
    let t = find("mesh").unwrap();
    assert!(t
        .source
        .contains(&format!("file = \"{MESH_TEMPLATE_FILE}\"")));
    // What `icedem new` writes: the same text with the mesh path absolute.
    let text = t.with_absolute_paths(Path::new(TEMPLATES_DIR));
    let line = text
        .lines()
        .find(|l| l.starts_with("file = "))
        .expect("file line");
    let written: toml::Table = toml::from_str(line).unwrap();
    let abs = Path::new(written["file"].as_str().unwrap());
    assert!(abs.is_absolute(), "{line}");
    assert!(abs.ends_with("meshes/cylinder_r0.6_h5.stl"), "{line}");
    assert_eq!(text.lines().count(), t.source.lines().count());
    // Templates without a mesh come back unchanged.
    let cone = find("level-cone").unwrap();
    assert_eq!(cone.with_absolute_paths(Path::new("/x")), cone.source);
    if !shipped.is_file() {
        eprintln!(
            "skipped: {} is not there yet; only its existence goes untested",
            shipped.display()
        );
        return;
    }
    let s = load(&Path::new(TEMPLATES_DIR).join("mesh.toml")).unwrap_or_else(|e| panic!("{e}"));
    match s.structure.shape {
        Shape::Mesh { path, .. } => assert!(path.is_file(), "{path:?}"),
        other => panic!("not a mesh: {other:?}"),
    }
    // Written elsewhere with the absolute path, the new file reads from any folder.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("my.toml");
    std::fs::write(&p, &text).unwrap();
    load(&p).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn mesh_file_is_taken_from_the_scenario_folder_and_must_exist() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("case");
    std::fs::create_dir_all(sub.join("geo")).unwrap();
    std::fs::write(sub.join("geo/leg.obj"), "v 0 0 0\n").unwrap();
    let src = edit(
        template("mesh"),
        &format!("file = \"{MESH_TEMPLATE_FILE}\""),
        "file = \"geo/leg.obj\"",
    );
    let p = sub.join("s.toml");
    std::fs::write(&p, &src).unwrap();
    let s = load(&p).unwrap_or_else(|e| panic!("{e}"));
    let Shape::Mesh { path, .. } = &s.structure.shape else {
        panic!("not a mesh")
    };
    assert!(
        path.is_absolute() && path.ends_with("case/geo/leg.obj"),
        "{path:?}"
    );
    assert!(path.is_file());
    // The resolved TOML names the file the model holds, and reads back from anywhere.
    let text = resolved_toml(&s);
    assert_eq!(parse(&text, "r.toml").unwrap(), s);

    // `parse` takes the path from the current folder, keeps it as written, and says so.
    let d = match parse(&src.replace("geo/leg.obj", "no/such/leg.obj"), "t.toml") {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.diagnostics().to_vec(),
    };
    assert_eq!(d.len(), 1, "{d:#?}");
    let f = at(&d, "structure.file");
    assert_eq!(f.value.as_deref(), Some("\"no/such/leg.obj\""));
    assert!(f.rule.contains("no/such/leg.obj"), "{}", f.rule);
    assert!(f.rule.contains("current folder"), "{}", f.rule);
    assert_eq!(f.line, line_of(&src, "file ="));
    // `load` names the path it looked for, in the scenario's folder.
    std::fs::write(&p, src.replace("geo/leg.obj", "geo/gone.stl")).unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(e.contains("structure.file = \"geo/gone.stl\""), "{e}");
    assert!(
        e.contains(&sub.join("geo/gone.stl").display().to_string()),
        "{e}"
    );
    // A folder is not a mesh file.
    std::fs::create_dir_all(sub.join("geo/dir.stl")).unwrap();
    std::fs::write(&p, src.replace("geo/leg.obj", "geo/dir.stl")).unwrap();
    let e = load(&p).unwrap_err().to_string();
    assert!(e.contains("is a folder"), "{e}");
    // Upper-case extensions are fine.
    std::fs::write(sub.join("geo/LEG.STL"), "solid x\nendsolid x\n").unwrap();
    std::fs::write(&p, src.replace("geo/leg.obj", "geo/LEG.STL")).unwrap();
    load(&p).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn mesh_rules_all_reported_with_lines() {
    let src = template("mesh");
    let src = edit(
        src,
        &format!("file = \"{MESH_TEMPLATE_FILE}\""),
        "file = \"leg.step\"",
    );
    let src = edit(&src, "scale = 1.0", "scale = 0.0");
    let src = edit(
        &src,
        "rotation_deg = [0.0, 0.0, 0.0]",
        "rotation_deg = [0.0, nan, 0.0]",
    );
    let src = edit(
        &src,
        "translation = [0.0, 0.0, 0.0]",
        "translation = [inf, 0.0, 0.0]",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 4, "{d:#?}");
    let f = at(&d, "structure.file");
    assert_eq!(f.line, line_of(&src, "file ="));
    assert!(
        f.rule.contains(".stl, .obj, .txt, .mesh or .dat"),
        "{}",
        f.rule
    );
    assert!(f.rule.contains("found .step"), "{}", f.rule);
    let s = at(&d, "structure.scale");
    assert_eq!(
        (s.line, s.rule.as_str()),
        (line_of(&src, "scale ="), "must be > 0")
    );
    assert_eq!(s.unit.as_deref(), Some("-"));
    let r = at(&d, "structure.rotation_deg[1]");
    assert_eq!(r.line, line_of(&src, "rotation_deg ="));
    assert_eq!(r.column, "rotation_deg = [0.0, ".len() + 1);
    assert_eq!(r.unit.as_deref(), Some("deg"));
    let t = at(&d, "structure.translation[0]");
    assert_eq!(t.line, line_of(&src, "translation ="));
    // A file without an extension, and mesh keys on another kind (structural errors).
    let d = errors(&edit(
        template("mesh"),
        &format!("file = \"{MESH_TEMPLATE_FILE}\""),
        "file = \"leg\"",
    ));
    assert!(at(&d, "structure.file").rule.contains("found none"));
    let d = errors(&edit(
        template("level-cylinder"),
        "radius = 0.5",
        "radius = 0.5\nscale = 2.0",
    ));
    assert!(at(&d, "structure.scale").rule.contains("not a known key"));
    let d = errors(&template("level-cone").replace("kind = \"cone\"", "kind = \"pyramid\""));
    assert!(d[0].rule.contains("\"mesh\""), "{d:#?}");
    // Defaults: scale 1, no rotation or translation, no legs, fixed.
    let bare = template("mesh")
        .replace("scale = 1.0\n", "")
        .replace("rotation_deg = [0.0, 0.0, 0.0]\n", "")
        .replace("translation = [0.0, 0.0, 0.0]\n", "")
        .replace("legs = [[0.0, 0.0]]\n", "");
    let b = ok(&bare);
    assert_eq!(b.structure, ok(template("mesh")).structure);
}

#[test]
fn leg_rules() {
    // Too close: legs 0 and 1 are 0.5 m apart, below the widest diameter of 1.2 m.
    let src = edit(
        template("jacket"),
        "[[-1.5, -1.5], [1.5, -1.5],",
        "[[-1.5, -1.5], [-1.0, -1.5],",
    );
    let d = errors(&src);
    assert_eq!(d.len(), 1, "{d:#?}");
    let c = at(&d, "structure.legs[1]");
    assert_eq!(c.line, line_of(&src, "legs ="));
    assert_eq!(c.column, "legs = [[-1.5, -1.5], ".len() + 1);
    assert!(c.rule.contains("structure.legs[0]"), "{}", c.rule);
    assert!(c.rule.contains("legs 0 and 1"), "{}", c.rule);
    assert!(c.rule.contains("1.2 m"), "{}", c.rule);
    assert_eq!(c.unit.as_deref(), Some("m"));
    // Exactly one diameter apart is allowed; so are legs of a mesh on top of each other.
    ok(&edit(
        template("jacket"),
        "[[-1.5, -1.5], [1.5, -1.5],",
        "[[-1.5, -1.5], [-0.3, -1.5],",
    ));
    ok(&edit(
        template("mesh"),
        "legs = [[0.0, 0.0]]",
        "legs = [[0.0, 0.0], [0.5, 0.0]]",
    ));
    // The widest diameter of a single upward cone is its wide end, 2·1.1660 = 2.332 m.
    let cone = edit(
        template("level-cone"),
        "segments = 48",
        "segments = 48\nlegs = [[0.0, 0.0], [0.0, 2.3]]",
    );
    let d = errors(&cone);
    assert!(at(&d, "structure.legs[1]").rule.contains("2.332"), "{d:#?}");
    // Empty, too many, not finite.
    let d = errors(&edit(
        template("jacket"),
        "legs = [[-1.5, -1.5], [1.5, -1.5], [-1.5, 1.5], [1.5, 1.5]]",
        "legs = []",
    ));
    assert!(at(&d, "structure.legs").rule.contains("at least one leg"));
    let many: Vec<String> = (0..65).map(|i| format!("[{}.0, 0.0]", 3 * i)).collect();
    let d = errors(&edit(
        template("jacket"),
        "legs = [[-1.5, -1.5], [1.5, -1.5], [-1.5, 1.5], [1.5, 1.5]]",
        &format!("legs = [{}]", many.join(", ")),
    ));
    assert!(at(&d, "structure.legs")
        .rule
        .contains("at most 64 legs (found 65)"));
    let d = errors(&edit(
        template("jacket"),
        "[-1.5, 1.5], [1.5, 1.5]]",
        "[-1.5, nan], [1.5, 1.5]]",
    ));
    assert_eq!(d.len(), 1, "{d:#?}");
    assert!(at(&d, "structure.legs[2][1]").rule.contains("finite"));
    // A leg of one number is a structural error, located at it.
    let d = errors(&edit(template("jacket"), "[1.5, 1.5]]", "[1.5]]"));
    assert!(at(&d, "structure.legs[3]")
        .rule
        .contains("must have 2 items"));
}

#[test]
fn dynamics_rules_all_reported_with_lines() {
    let src = template("monopile-vibration");
    let src = edit(src, "mass = 2e4", "mass = -2e4");
    let src = edit(
        &src,
        "stiffness = [2e6, 2e6, 0.0]",
        "stiffness = [2e6, -2e6, 0.0]",
    );
    let src = edit(
        &src,
        "damping = [8000.0, 8000.0, 0.0]",
        "damping = [8000.0, 8000.0, -1.0]",
    );
    let src = edit(&src, "radius = 0.5", "radius = -0.5");
    let d = errors(&src);
    assert_eq!(d.len(), 4, "{d:#?}");
    let m = at(&d, "structure.dynamics.mass");
    assert_eq!((m.line, m.column), (line_of(&src, "mass ="), 8));
    assert_eq!(m.unit.as_deref(), Some("kg"));
    assert!(
        m.to_string()
            .starts_with("error: structure.dynamics.mass = -2e4 must be > 0 [kg]"),
        "{m}"
    );
    let k = at(&d, "structure.dynamics.stiffness[1]");
    assert_eq!(k.line, line_of(&src, "stiffness ="));
    assert_eq!(k.column, "stiffness = [2e6, ".len() + 1);
    assert_eq!(k.unit.as_deref(), Some("N/m"));
    let c = at(&d, "structure.dynamics.damping[2]");
    assert_eq!(c.line, line_of(&src, "damping ="));
    assert_eq!(c.unit.as_deref(), Some("N·s/m"));
    at(&d, "structure.radius");

    // Both sets: an error at the velocity naming the spring keys.
    let both = edit(
        template("monopile-vibration"),
        "mass = 2e4",
        "mass = 2e4\nvelocity = [1.0, 0.0, 0.0]",
    );
    let d = errors(&both);
    assert_eq!(d.len(), 1, "{d:#?}");
    let v = at(&d, "structure.dynamics.velocity");
    assert_eq!(v.line, line_of(&both, "velocity = [1.0, 0.0, 0.0]"));
    assert!(v.rule.contains("structure.dynamics.mass"), "{}", v.rule);
    assert!(v.rule.contains("not both"), "{}", v.rule);
    let towed_damped = edit(
        template("towed-cone"),
        "velocity = [-1.0, 0.0, 0.0]",
        "velocity = [-1.0, 0.0, 0.0]\ndamping = [1.0, 1.0, 1.0]",
    );
    assert!(at(&errors(&towed_damped), "structure.dynamics.velocity")
        .rule
        .contains("structure.dynamics.damping"));

    // Springs need mass and stiffness; all-zero stiffness is not a spring.
    let no_mass = edit(template("monopile-vibration"), "mass = 2e4\n", "");
    let d = errors(&no_mass);
    let m = at(&d, "structure.dynamics.mass");
    assert!(m.rule.contains("missing"), "{}", m.rule);
    assert_eq!(m.line, line_of(&no_mass, "[structure.dynamics]"));
    let no_k = edit(
        template("monopile-vibration"),
        "stiffness = [2e6, 2e6, 0.0]\n",
        "",
    );
    assert!(at(&errors(&no_k), "structure.dynamics.stiffness")
        .rule
        .contains("missing"));
    let zero = edit(
        template("monopile-vibration"),
        "stiffness = [2e6, 2e6, 0.0]",
        "stiffness = [0.0, 0.0, 0.0]",
    );
    assert!(at(&errors(&zero), "structure.dynamics.stiffness")
        .rule
        .contains("at least one component > 0"));
    // An empty table, and a typo in it.
    let empty = edit(template("towed-cone"), "velocity = [-1.0, 0.0, 0.0]\n", "");
    let d = errors(&empty);
    let e = at(&d, "structure.dynamics");
    assert!(e.rule.contains("`mass` and `stiffness`"), "{}", e.rule);
    assert_eq!(e.line, line_of(&empty, "[structure.dynamics]"));
    let typo = edit(template("monopile-vibration"), "mass = 2e4", "mas = 2e4");
    let d = errors(&typo);
    assert!(at(&d, "structure.dynamics.mas")
        .rule
        .contains("did you mean `structure.dynamics.mass`"));
    // Damping defaults to zero; a stiffness-free direction is held fixed.
    let undamped = edit(
        template("monopile-vibration"),
        "damping = [8000.0, 8000.0, 0.0]\n",
        "",
    );
    match ok(&undamped).structure.dynamics {
        Dynamics::Springs { damping, .. } => assert_eq!(damping, DVec3::ZERO),
        other => panic!("{other:?}"),
    }
}

#[test]
fn panel_rules_all_reported_with_lines() {
    let src = template("jacket");
    let src = edit(src, "row_height = 0.25", "row_height = 0.0");
    let src = edit(&src, "rows = 4", "rows = 0");
    let src = edit(&src, "bottom = -0.5", "bottom = inf");
    let src = edit(&src, "angle_deg = 30.0", "angle_deg = 50.0");
    let d = errors(&src);
    assert_eq!(d.len(), 4, "{d:#?}");
    for (key, prefix) in [
        ("structure.panels.row_height", "row_height ="),
        ("structure.panels.rows", "rows ="),
        ("structure.panels.bottom", "bottom ="),
    ] {
        assert_eq!(at(&d, key).line, line_of(&src, prefix), "{key}");
    }
    assert_eq!(at(&d, "structure.panels.rows").rule, "must lie in 1..=200");
    // 360/50 = 7.2 columns: the rule offers 45 (8 columns) and 51.429 (7).
    let a = at(&d, "structure.panels.angle_deg");
    assert_eq!(a.line, line_of(&src, "angle_deg = 50.0"));
    assert_eq!(a.unit.as_deref(), Some("deg"));
    assert!(
        a.rule.contains("7.2") && a.rule.contains("45") && a.rule.contains("51.429"),
        "{}",
        a.rule
    );
    for (from, to, key) in [
        ("rows = 4", "rows = 201", "structure.panels.rows"),
        (
            "angle_deg = 30.0",
            "angle_deg = 0.5",
            "structure.panels.angle_deg",
        ),
        (
            "angle_deg = 30.0",
            "angle_deg = 361.0",
            "structure.panels.angle_deg",
        ),
        ("rows = 4", "rows = -1", "structure.panels.rows"),
        ("rows = 4\n", "", "structure.panels.rows"),
    ] {
        let d = errors(&edit(template("jacket"), from, to));
        at(&d, key);
    }
    // 360/51.43 = 6.9998: within 0.01 of 7 columns; one panel all round is fine too.
    for angle in ["51.43", "360.0", "1.0"] {
        let s = ok(&edit(
            template("jacket"),
            "angle_deg = 30.0",
            &format!("angle_deg = {angle}"),
        ));
        let p = s.structure.panels.unwrap();
        let n = 2.0 * PI / p.angle;
        assert!((n - n.round()).abs() <= 0.01, "{angle}");
    }
}

/// A hand-written scenario with every structure key: a mesh on three legs, on springs, with
/// panels.
const EVERY_KEY: &str = r#"version = 1
title = "every structure key"
[ice]
temperature_c = -8
salinity_ppt = 4
[ice.level]
length = 3
width = 2
thickness = 0.2
particle_diameter = 0.1
position = [-5, -1]
velocity = [0.7, 0.1, 0]
kb_kn = 0.5
[structure]
kind = "mesh"
position = [1, 2, -3]
file = "../meshes/cylinder_r0.6_h5.stl"
scale = 0.001
rotation_deg = [90, 37.3, -12.5]
translation = [0.1, -0.2, 0.3]
friction = 0.2
legs = [[0, 0], [4, 0], [2, 3.4641016151377544]]
[structure.dynamics]
mass = 1.5e5
stiffness = [3e7, 0, 4.5e7]
damping = [1e4, 0, 2.5e4]
[structure.panels]
row_height = 0.05
rows = 200
bottom = -1.25
angle_deg = 7.2
[run]
duration = 0.5
"#;

#[test]
fn resolved_toml_round_trips_every_structure_key() {
    let towed = EVERY_KEY.replace(
        "mass = 1.5e5\nstiffness = [3e7, 0, 4.5e7]\ndamping = [1e4, 0, 2.5e4]",
        "velocity = [-0.5, 0.25, 0]",
    );
    let cylinder_legs = edit(
        template("monopile-vibration"),
        "segments = 48",
        "segments = 48\nlegs = [[0, 0], [0, -1.0], [1.5, 7.25]]",
    );
    let mut cases: Vec<String> = ["jacket", "mesh", "monopile-vibration", "towed-cone"]
        .iter()
        .map(|n| template(n).to_string())
        .collect();
    cases.extend([EVERY_KEY.to_string(), towed, cylinder_legs]);
    for src in &cases {
        let s = ok(src);
        let text = resolved_toml(&s);
        let back = parse(&text, "resolved.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(s, back, "{text}");
        assert!(text.contains("legs = "), "{text}");
        if s.structure.dynamics != Dynamics::Fixed {
            assert!(text.contains("[structure.dynamics]"), "{text}");
        }
        if s.structure.panels.is_some() {
            assert!(text.contains("[structure.panels]"), "{text}");
        }
        if let Shape::Mesh { path, .. } = &s.structure.shape {
            assert!(text.contains(&path.display().to_string()), "{text}");
            for k in ["scale = ", "rotation_deg = ", "translation = "] {
                assert!(text.contains(k), "{k} missing from\n{text}");
            }
        }
    }
    let s = ok(EVERY_KEY);
    let st = &s.structure;
    assert_eq!(st.position, DVec3::new(1.0, 2.0, -3.0));
    assert_eq!(st.friction, 0.2);
    assert_eq!(st.legs.len(), 3);
    assert_eq!(st.legs[2], DVec3::new(2.0, 3.4641016151377544, 0.0));
    match &st.shape {
        Shape::Mesh {
            scale,
            rotation,
            translation,
            ..
        } => {
            assert_eq!(*scale, 0.001);
            assert!(close(rotation.x, PI / 2.0) && close(rotation.y, 37.3f64.to_radians()));
            assert_eq!(*translation, DVec3::new(0.1, -0.2, 0.3));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        st.dynamics,
        Dynamics::Springs {
            mass: 1.5e5,
            stiffness: DVec3::new(3e7, 0.0, 4.5e7),
            damping: DVec3::new(1e4, 0.0, 2.5e4)
        }
    );
    let p = st.panels.clone().unwrap();
    assert_eq!((p.row_height, p.rows, p.bottom), (0.05, 200, -1.25));
    assert_eq!((2.0 * PI / p.angle).round(), 50.0);
}

#[test]
fn structure_units_come_from_the_doc_comments() {
    let loc = super::diagnostics::Locator::new("u.toml", "");
    for (k, unit) in [
        ("structure.legs", "m"),
        ("structure.legs[3][1]", "m"),
        ("structure.file", "-"),
        ("structure.scale", "-"),
        ("structure.rotation_deg", "deg"),
        ("structure.translation", "m"),
        ("structure.dynamics.mass", "kg"),
        ("structure.dynamics.stiffness", "N/m"),
        ("structure.dynamics.damping", "N·s/m"),
        ("structure.dynamics.velocity", "m/s"),
        ("structure.panels.row_height", "m"),
        ("structure.panels.rows", "-"),
        ("structure.panels.bottom", "m"),
        ("structure.panels.angle_deg", "deg"),
    ] {
        assert_eq!(loc.unit(k).as_deref(), Some(unit), "{k}");
    }
    // Tables have no unit (a `[...]` in their doc must not read as one).
    assert_eq!(loc.unit("structure.dynamics"), None);
    assert_eq!(loc.unit("structure.panels"), None);
    let r = key_reference();
    for needle in [
        "## `[structure] kind = \"mesh\"`",
        "## `[structure.dynamics]`",
        "## `[structure.panels]`",
        "| `file` | string | yes |",
        "| `legs` |",
        "round(360/angle_deg)",
    ] {
        assert!(r.contains(needle), "{needle} missing from the reference");
    }
}

proptest::proptest! {
    #[test]
    fn arbitrary_numbers_in_structure_keys_never_panic(
        x in proptest::num::f64::ANY,
        case in 0usize..10,
    ) {
        let cases = [
            ("jacket", "[1.5, -1.5]"),
            ("jacket", "row_height = 0.25"),
            ("jacket", "angle_deg = 30.0"),
            ("jacket", "bottom = -0.5"),
            ("monopile-vibration", "mass = 2e4"),
            ("monopile-vibration", "[2e6, 2e6, 0.0]"),
            ("monopile-vibration", "[8000.0, 8000.0, 0.0]"),
            ("towed-cone", "[-1.0, 0.0, 0.0]"),
            ("mesh", "scale = 1.0"),
            ("mesh", "rotation_deg = [0.0, 0.0, 0.0]"),
        ];
        let (name, k) = cases[case];
        let text = format!("{x:?}").replace("NaN", "nan");
        let to = if let Some((key, _)) = k.split_once(" = ") {
            if k.contains('[') {
                format!("{key} = [{text}, 0.0, 0.0]")
            } else {
                format!("{key} = {text}")
            }
        } else if k.matches(',').count() == 1 {
            format!("[{text}, -1.5]")
        } else {
            format!("[{text}, 1.0, 0.0]")
        };
        let src = template(name).replacen(k, &to, 1);
        if let Ok(s) = parse_template(&src, "p.toml") {
            let back = parse(&resolved_toml(&s), "r.toml");
            proptest::prop_assert_eq!(back.ok(), Some(s));
        }
    }
}
