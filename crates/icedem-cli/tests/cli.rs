//! Rule pinned: the `icedem` binary's user-facing contract — templates check and run, bad
//! scenarios get every error with its line and key path and exit 1, results do not depend on
//! the thread count, and the results folder holds the promised files.

use std::path::PathBuf;
mod common;

use common::{icedem, text};

fn template(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../icedem/templates")
        .join(format!("{name}.toml"));
    std::fs::read_to_string(p).expect("template file")
}

/// Every template `icedem new` offers.
const TEMPLATES: [&str; 9] = [
    "level-cone",
    "level-cylinder",
    "floes-polygon",
    "floes-circle",
    "floes-rectangle",
    "ridge",
    "floes-waves",
    "brash-channel",
    "jack-up",
];

#[test]
fn every_template_checks_previews_and_runs_a_few_steps() {
    let dir = tempfile::tempdir().unwrap();
    for name in TEMPLATES {
        let file = format!("{name}.toml");
        let o = icedem(&["new", name, "-o", &file], dir.path());
        assert!(o.status.success(), "{}", text(&o));
        let o = icedem(&["check", &file], dir.path());
        assert!(o.status.success(), "{}", text(&o));
        let t = text(&o);
        for key in [
            "particles",
            "bonds",
            "Δt",
            "steps",
            "memory",
            "checkpoint",
            "estimated wall time",
            "brine volume",
        ] {
            assert!(t.contains(key), "check output lacks {key}:\n{t}");
        }
        let out = format!("res-{name}");
        let o = icedem(
            &["run", &file, "-o", &out, "--duration", "0.001", "--quiet"],
            dir.path(),
        );
        assert!(o.status.success(), "{}", text(&o));
        let res = dir.path().join(&out);
        for f in [
            "ice_force.csv",
            "ice_force_parts.csv",
            "bonds.csv",
            "bond_breaks.csv",
            "summary.json",
            "ANIMATION_3D.DAT",
            "particles.pvd",
            "structure.vtp",
            "scenario.resolved.toml",
            "plots/ice_force.png",
            "plots/broken_bonds.png",
        ] {
            assert!(res.join(f).is_file(), "{name}: missing {f}");
        }
        let csv = std::fs::read_to_string(res.join("ice_force.csv")).unwrap();
        assert_eq!(
            csv.lines().next(),
            Some("time_s,fx_N,fy_N,fz_N,mx_Nm,my_Nm,mz_Nm")
        );
        // One fx, fy, fz triple per part: the composite's parts by name, else the one
        // structure; the parts' loads add up to the total of ice_force.csv.
        let parts = std::fs::read_to_string(res.join("ice_force_parts.csv")).unwrap();
        let header = parts.lines().next().unwrap_or_default();
        if name == "jack-up" {
            let names = ["leg1", "leg2", "leg3", "hull"];
            let want: Vec<String> = std::iter::once("time_s".to_string())
                .chain(
                    names
                        .iter()
                        .flat_map(|n| ["fx_N", "fy_N", "fz_N"].map(|c| format!("{n}_{c}"))),
                )
                .collect();
            assert_eq!(header, want.join(","));
            assert!(res.join("plots/ice_force_parts.png").is_file());
            assert!(t.contains("composite structure of 4 parts"), "{t}");
            assert!(t.contains("leg1 and hull intersect"), "{t}");
        } else {
            assert_eq!(
                header,
                "time_s,structure_fx_N,structure_fy_N,structure_fz_N"
            );
            assert!(!res.join("plots/ice_force_parts.png").exists());
        }
        let total: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let by_part: Vec<f64> = parts
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        for axis in 0..3 {
            let sum: f64 = by_part[1 + axis..].iter().step_by(3).sum();
            let want = total[1 + axis];
            assert!(
                (sum - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{name}: parts {sum} vs total {want}"
            );
        }
        let bonds = std::fs::read_to_string(res.join("bonds.csv")).unwrap();
        assert_eq!(
            bonds.lines().next(),
            Some("time_s,intact,broken,broken_tension,broken_shear,broken_compression,broken_crushing")
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(res.join("summary.json")).unwrap())
                .unwrap();
        for key in [
            "particles",
            "bonds",
            "dt_s",
            "steps",
            "wall_time_s",
            "particle_steps_per_s",
            "threads",
            "peak_fx_N",
            "mean_fx_N",
            "broken_bonds",
        ] {
            assert!(summary.get(key).is_some(), "summary lacks {key}");
        }
        assert!(
            summary["particles"].as_u64().unwrap() > 500,
            "{name}: {summary}"
        );
        // The resolved scenario is itself a valid scenario.
        let o = icedem(
            &["check", &format!("{out}/scenario.resolved.toml")],
            dir.path(),
        );
        assert!(o.status.success(), "{}", text(&o));
        // No streamed file was left half-written.
        assert!(std::fs::read_dir(&res).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".partial")));
    }
}

/// A small sheet a few cm from the cone, so the run has contacts and (likely) breaks.
fn contact_scenario() -> String {
    template("level-cone")
        .replace("length = 6.0", "length = 1.5")
        .replace("width = 4.0", "width = 1.5")
        .replace("position = [-6.88, -2.0]", "position = [-2.40, -0.75]")
        .replace("output_interval = 0.005", "output_interval = 0.001")
}

#[test]
fn one_and_two_threads_write_identical_histories() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), contact_scenario()).unwrap();
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let out = format!("t{threads}");
        let o = icedem(
            &[
                "run",
                "s.toml",
                "-o",
                &out,
                "--threads",
                threads,
                "--duration",
                "0.08",
                "--quiet",
            ],
            dir.path(),
        );
        assert!(o.status.success(), "{}", text(&o));
        let read = |f: &str| std::fs::read(dir.path().join(&out).join(f)).unwrap();
        files.push((read("ice_force.csv"), read("bonds.csv")));
    }
    // The ice did touch the cone: some non-zero force rows.
    let csv = String::from_utf8(files[0].0.clone()).unwrap();
    let loaded = csv
        .lines()
        .skip(1)
        .filter(|l| {
            l.split(',')
                .nth(1)
                .is_some_and(|fx| fx.parse::<f64>().unwrap() != 0.0)
        })
        .count();
    assert!(loaded > 5, "the ice never reached the cone:\n{csv}");
    assert!(
        files[0].0 == files[1].0,
        "ice_force.csv differs between 1 and 2 threads"
    );
    assert!(
        files[0].1 == files[1].1,
        "bonds.csv differs between 1 and 2 threads"
    );
}

#[test]
fn the_run_line_counts_in_the_singular_and_peaks_keep_their_sign() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), contact_scenario()).unwrap();
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            "r",
            "--threads",
            "1",
            "--duration",
            "0.06",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let out = text(&o);
    assert!(out.contains(" on CPU, 1 thread: "), "{out}");
    assert!(!out.contains("1 threads"), "{out}");
    // Each peak in summary.json is the ice_force.csv row of largest magnitude, with its sign.
    let res = dir.path().join("r");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(res.join("summary.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(res.join("ice_force.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    for (column, key) in [(1, "peak_fx_N"), (2, "peak_fy_N"), (3, "peak_fz_N")] {
        let want = rows
            .iter()
            .map(|r| r[column])
            .fold(0.0, |m: f64, v| if v.abs() > m.abs() { v } else { m });
        assert_ne!(want, 0.0, "{key}: the ice never loaded the cone");
        if key == "peak_fz_N" {
            // The ice rides up the cone: the load is downward, its peak negative.
            assert!(want < 0.0, "{want}");
        }
        // serde_json's default parser may be 1 ulp off the shortest digits written.
        let got = summary[key].as_f64().unwrap();
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{key}: {got} in summary.json, {want} in ice_force.csv"
        );
    }
    assert!(summary.get("peak_abs_fy_N").is_none(), "{summary}");
}

#[test]
fn three_mistakes_are_reported_together_with_lines_and_key_paths() {
    let dir = tempfile::tempdir().unwrap();
    let src = template("level-cone")
        .replace("thickness = 0.25", "thickness = -0.3")
        .replace("restitution = 0.3", "restitution = 1.5")
        .replace("packing = \"cubic\"", "packing = \"cubik\"");
    let line_of = |needle: &str| src.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    std::fs::write(dir.path().join("bad.toml"), &src).unwrap();
    let o = icedem(&["check", "bad.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let t = text(&o);
    for (path, needle) in [
        ("ice.level.thickness", "thickness = -0.3"),
        ("element.restitution", "restitution = 1.5"),
        ("ice.level.packing", "packing = \"cubik\""),
    ] {
        assert!(t.contains(path), "no {path} in:\n{t}");
        assert!(
            t.contains(&format!("bad.toml:{}:", line_of(needle))),
            "no line {} for {path} in:\n{t}",
            line_of(needle)
        );
    }
}

#[test]
fn an_unknown_key_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let src = template("level-cylinder").replace("radius = 0.5", "radiuss = 0.5");
    std::fs::write(dir.path().join("bad.toml"), &src).unwrap();
    let o = icedem(&["check", "bad.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let t = text(&o);
    assert!(t.contains("radiuss"), "{t}");
}

#[test]
fn broken_files_fail_cleanly_without_panicking() {
    let dir = tempfile::tempdir().unwrap();
    let src = template("level-cone");
    let cases = [
        src[..src.len() / 2].to_string(),
        "not toml at all [[[".into(),
        String::new(),
        "\u{0}\u{1}binary".into(),
    ];
    for (k, c) in cases.iter().enumerate() {
        let f = format!("c{k}.toml");
        std::fs::write(dir.path().join(&f), c).unwrap();
        for cmd in ["check", "run"] {
            let args: Vec<&str> = if cmd == "run" {
                vec![cmd, &f, "-o", "out", "--quiet"]
            } else {
                vec![cmd, &f]
            };
            let o = icedem(&args, dir.path());
            assert_eq!(o.status.code(), Some(1), "case {k} {cmd}: {}", text(&o));
            assert!(
                !text(&o).contains("panicked"),
                "case {k} {cmd}: {}",
                text(&o)
            );
        }
    }
    let o = icedem(&["check", "missing.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("missing.toml"));
    let o = icedem(&["plot", "nowhere"], dir.path());
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn new_refuses_unknown_templates_and_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    let o = icedem(&["new", "nope", "-o", "x.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("level-cone"));
    assert!(icedem(&["new", "level-cone", "-o", "x.toml"], dir.path())
        .status
        .success());
    assert_eq!(
        icedem(&["new", "level-cone", "-o", "x.toml"], dir.path())
            .status
            .code(),
        Some(1)
    );
}

#[test]
fn schema_is_json() {
    let dir = tempfile::tempdir().unwrap();
    let o = icedem(&["schema"], dir.path());
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.to_string().contains("particle_diameter"));
}

#[test]
fn mesh_files_get_warnings_and_located_errors() {
    let dir = tempfile::tempdir().unwrap();
    let stl = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../icedem/meshes/cylinder_r0.6_h5.stl"),
    )
    .unwrap();
    // Drop the first facet (7 lines after `solid`): the surface is open.
    let lines: Vec<&str> = stl.lines().collect();
    let open: Vec<&str> = lines[..1].iter().chain(&lines[8..]).copied().collect();
    std::fs::write(dir.path().join("open.stl"), open.join("\n") + "\n").unwrap();
    // A misspelt keyword on line 5.
    let mut broken: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    broken[4] = broken[4].replace("vertex", "vertx");
    std::fs::write(dir.path().join("broken.stl"), broken.join("\n") + "\n").unwrap();
    let scenario = |file: &str| {
        template("mesh")
            .lines()
            .map(|l| {
                if l.trim_start().starts_with("file =") {
                    format!("file = \"{file}\"")
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    std::fs::write(dir.path().join("open.toml"), scenario("open.stl")).unwrap();
    std::fs::write(dir.path().join("broken.toml"), scenario("broken.stl")).unwrap();
    let o = icedem(&["check", "open.toml"], dir.path());
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("warning:") && text(&o).contains("open"),
        "{}",
        text(&o)
    );
    let o = icedem(&["check", "broken.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("broken.stl:5"), "{}", text(&o));
}

#[test]
fn standard_prints_terms_and_totals() {
    let dir = tempfile::tempdir().unwrap();
    // ISO 19906 crushing, h = 0.5 m, w = 10 m, C_R = 2.8 MPa: n = −0.5 + 0.5/5 = −0.4,
    // p_G = 2.8e6·0.5^−0.4·20^−0.16 = 2.2877 MPa, F = p_G·h·w = 11.44 MN.
    let o = icedem(
        &[
            "standard",
            "iso-crushing",
            "--h",
            "0.5",
            "--w",
            "10",
            "--cr",
            "2.8e6",
            "--json",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let total = v["total_N"].as_f64().unwrap();
    assert!((total / 11.438662e6 - 1.0).abs() < 1e-6, "{total}");
    assert!((v["terms"]["n"].as_f64().unwrap() + 0.4).abs() < 1e-12);
    let o = icedem(
        &[
            "standard",
            "korzhavin",
            "--h=-1",
            "--d",
            "8",
            "--sigma-c",
            "2.5e6",
            "--m",
            "0.9",
            "--k",
            "0.5",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o).contains("--h"), "{}", text(&o));
}

#[test]
fn check_states_the_crushing_law_and_warns_when_pc_exceeds_the_lattice() {
    // SPEC §2.4b: the edge crushes only where the sheet is stronger in compression than pc;
    // `check` measures the lattice's σc and says when pc is above it, with both figures.
    let dir = tempfile::tempdir().unwrap();
    // On by default.
    let s = template("level-cylinder");
    std::fs::write(dir.path().join("on.toml"), &s).unwrap();
    let o = icedem(&["check", "on.toml"], dir.path());
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("crushing at the structure (SPEC §2.4b): pc = 5.523 MPa (the ice's σc)"),
        "{t}"
    );
    assert!(
        t.contains("warning: the crushing pressure pc = 5.523 MPa exceeds the lattice's σc"),
        "{t}"
    );
    // Below the lattice's σc (about 2 MPa for the template's cubic sheet): no warning.
    let low = s.replace("[element]", "[element]\ncrushing_pressure = 1e6");
    std::fs::write(dir.path().join("low.toml"), low).unwrap();
    let o = icedem(&["check", "low.toml"], dir.path());
    let t = text(&o);
    assert!(
        o.status.success() && t.contains("pc = 1.000 MPa (given)"),
        "{t}"
    );
    assert!(!t.contains("warning: the crushing pressure"), "{t}");
    // Turned off: said so.
    let off = template("level-cylinder").replace("[element]", "[element]\ncrushing = false");
    std::fs::write(dir.path().join("off.toml"), off).unwrap();
    let t = text(&icedem(&["check", "off.toml"], dir.path()));
    assert!(t.contains("crushing at the structure: off"), "{t}");
}

#[test]
fn new_writes_meshes_beside_the_file_and_the_folder_moves_whole() {
    // Issue 23: `new` wrote the hull's path absolute; now it writes the mesh into meshes/
    // beside the scenario, names it relative, and check, preview and run take it from the
    // scenario's folder, whatever the working directory.
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    let o = icedem(&["new", "jack-up", "-o", "elsewhere/x.toml"], r);
    assert!(o.status.success(), "{}", text(&o));
    let mesh = r.join("elsewhere/meshes/jackup_hull_5x5x1.txt");
    assert!(mesh.is_file(), "{}", text(&o));
    let toml = std::fs::read_to_string(r.join("elsewhere/x.toml")).unwrap();
    assert!(
        toml.contains("file = \"meshes/jackup_hull_5x5x1.txt\""),
        "{toml}"
    );
    // Moved elsewhere and read from another folder.
    std::fs::create_dir_all(r.join("moved")).unwrap();
    std::fs::rename(r.join("elsewhere"), r.join("moved/deeper")).unwrap();
    std::fs::create_dir(r.join("other")).unwrap();
    let cwd = r.join("other");
    let file = "../moved/deeper/x.toml";
    let o = icedem(&["check", file], &cwd);
    assert!(o.status.success(), "{}", text(&o));
    let o = icedem(&["preview", file, "-o", "p.png"], &cwd);
    assert!(o.status.success(), "{}", text(&o));
    let o = icedem(
        &["run", file, "-o", "res", "--duration", "0.001", "--quiet"],
        &cwd,
    );
    assert!(o.status.success(), "{}", text(&o));
    // The structure's cones in words, not as a Rust name.
    let t = text(&icedem(&["check", file], &cwd));
    assert!(!t.contains("UpwardDownward"), "{t}");

    // A second scenario into the same folder shares the identical mesh; a different file of
    // that name is refused (nothing written) unless --force.
    let d = r.join("moved/deeper");
    let o = icedem(&["new", "jack-up", "-o", "y.toml"], &d);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::write(d.join("meshes/jackup_hull_5x5x1.txt"), "mine\n").unwrap();
    let o = icedem(&["new", "jack-up", "-o", "z.toml"], &d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("--force"), "{}", text(&o));
    assert!(!d.join("z.toml").exists());
    let o = icedem(&["new", "jack-up", "-o", "z.toml", "--force"], &d);
    assert!(o.status.success(), "{}", text(&o));
    assert_ne!(
        std::fs::read(d.join("meshes/jackup_hull_5x5x1.txt")).unwrap(),
        b"mine\n"
    );
}

/// The time `check` prints for the first contact of ice and structure [s].
fn first_contact(check_output: &str) -> f64 {
    let line = check_output
        .lines()
        .find(|l| l.contains("first contact of ice and structure at t = "))
        .unwrap_or_else(|| panic!("no first-contact line:\n{check_output}"));
    let after = line.split("at t = ").nth(1).unwrap();
    after.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn the_cone_templates_start_the_ice_close_to_the_cone_and_check_takes_duration() {
    let dir = tempfile::tempdir().unwrap();
    // The level sheet within 0.05 s; the brash field's edge just clear of the cone for any
    // seed's layout, its first piece (seed 1) within 0.4 s.
    for (name, within) in [("level-cone", 0.05), ("brash-channel", 0.4)] {
        let file = format!("{name}.toml");
        std::fs::write(dir.path().join(&file), template(name)).unwrap();
        let o = icedem(&["check", &file, "--duration", "0.05"], dir.path());
        assert!(o.status.success(), "{}", text(&o));
        let t = text(&o);
        let at = first_contact(&t);
        assert!(
            at > 0.0 && at < within,
            "{name}: first contact at {at} s\n{t}"
        );
        // --duration sets the steps (and so the wall time) that check reports.
        assert!(
            t.lines()
                .any(|l| l.starts_with("  steps ") && l.ends_with(" for 0.05 s")),
            "{t}"
        );
        // The geometric counts are called bounds, the built model's counts follow.
        assert!(t.contains("at most "), "{t}");
        // The wall time is an estimate with its spread.
        assert!(
            t.lines()
                .any(|l| l.starts_with("  estimated wall time ") && l.contains(" % on ")),
            "{t}"
        );
    }
    // The same range rule as run's.
    let o = icedem(
        &["check", "level-cone.toml", "--duration", "-1"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("must be > 0 [s], got -1"), "{}", text(&o));
    let o = icedem(
        &["check", "level-cone.toml", "--duration", "1e300"],
        dir.path(),
    );
    assert!(!o.status.success());
    assert!(text(&o).contains("--duration 1e300 must lie in 0..=1e6 [s]"));
}

#[test]
fn check_says_when_the_ice_never_meets_the_structure() {
    let dir = tempfile::tempdir().unwrap();
    // The level-cone sheet drifting away from the cone. (Ice touching the structure at the
    // start is refused before check gets here; the library's unit test covers t = 0.)
    let src =
        template("level-cone").replace("velocity = [1.0, 0.0, 0.0]", "velocity = [-1.0, 0.0, 0.0]");
    assert!(src.contains("[-1.0, 0.0, 0.0]"));
    std::fs::write(dir.path().join("s.toml"), src).unwrap();
    let o = icedem(&["check", "s.toml", "--duration", "0.001"], dir.path());
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("  first contact: none (the ice does not drift onto the structure)\n"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_run_of_0_05_s_of_the_level_cone_template_loads_the_cone() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), template("level-cone")).unwrap();
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            "r",
            "--duration",
            "0.05",
            "--progress",
            "plain",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(dir.path().join("r/ice_force.csv")).unwrap();
    let loaded = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(1).and_then(|f| f.parse::<f64>().ok()) != Some(0.0))
        .count();
    assert!(loaded > 0, "no load in 0.05 s:\n{csv}");
}

#[test]
fn progress_takes_bar_plain_or_none_and_refuses_others() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), template("level-cone")).unwrap();
    // Without a terminal, none prints nothing on stderr for a run shorter than a line's
    // interval, and the summary still comes.
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            "r",
            "--duration",
            "0.0005",
            "--progress",
            "none",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(String::from_utf8_lossy(&o.stderr), "");
    assert!(String::from_utf8_lossy(&o.stdout).contains("results in r"));
    let o = icedem(
        &["run", "s.toml", "-o", "r2", "--progress", "loud"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("bar, plain, none"), "{}", text(&o));
}
