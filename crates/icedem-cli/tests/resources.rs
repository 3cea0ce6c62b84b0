//! Rule pinned: a scenario whose model the engine cannot index, or this process cannot hold
//! (the machine's free memory or `--max-memory`), is refused by `check`, `preview`, `run` and
//! `calibrate` before anything is built, with the figures, the file, the key and what to
//! change, and exit status 1 — never a panic, never an allocation until the process dies.

use std::path::{Path, PathBuf};
mod common;

use common::{icedem, text};

fn template(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../icedem/templates")
        .join(format!("{name}.toml"));
    std::fs::read_to_string(p).expect("template file")
}

/// The template with each `(line, replacement)` swapped in; every line must be there.
fn edited(name: &str, edits: &[(&str, &str)]) -> String {
    let mut src = template(name);
    for (from, to) in edits {
        assert!(src.contains(from), "{name} has no line `{from}`");
        src = src.replacen(from, to, 1);
    }
    src
}

/// Writes `src` to `file` in `dir` and runs `icedem ARGS`, expecting a clean refusal; returns
/// stdout + stderr.
fn refused(dir: &Path, file: &str, src: &str, args: &[&str]) -> String {
    std::fs::write(dir.join(file), src).unwrap();
    let o = icedem(args, dir);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}:\n{t}");
    assert!(!t.contains("panicked"), "{args:?}:\n{t}");
    t
}

/// The stderr line that starts with `error:`.
fn error_line(t: &str) -> &str {
    t.lines()
        .find(|l| l.starts_with("error:"))
        .unwrap_or_else(|| panic!("no error line in:\n{t}"))
}

const LEVEL_ADVICE: &str =
    "use a larger ice.level.particle_diameter or a smaller sheet (ice.level.length, width, thickness)";

#[test]
fn absurd_level_sheets_are_refused_by_check() {
    let dir = tempfile::tempdir().unwrap();
    // A sheet a billion metres long, wide or thick leaves the model's domain: the validator
    // refuses it with the key and its line (its message is pinned in tests/inputs.rs).
    for (from, to, key) in [
        ("length = 6.0", "length = 1e9", "ice.level.length = 1e9 "),
        ("width = 4.0", "width = 1e9", "ice.level.width = 1e9 "),
        (
            "thickness = 0.25",
            "thickness = 1e9",
            "ice.level.thickness = 1e9 ",
        ),
    ] {
        let src = edited("level-cylinder", &[(from, to)]);
        let t = refused(dir.path(), "big.toml", &src, &["check", "big.toml"]);
        assert!(error_line(&t).starts_with(&format!("error: {key}")), "{t}");
        assert!(t.contains("  --> big.toml:"), "{t}");
    }
    // Particles of 1e-300 m: refused by the count, the estimate printed first.
    let src = edited(
        "level-cylinder",
        &[("particle_diameter = 0.125", "particle_diameter = 1e-300")],
    );
    let t = refused(dir.path(), "big.toml", &src, &["check", "big.toml"]);
    assert_eq!(
        error_line(&t),
        format!("error: big.toml: ice.level.particle_diameter = 1e-300 [m] gives 2.4e60 particles and 7.2e60 bonds, more than the engine can index (4.3 G particles, 2.1 G bonds: u32 ids): {LEVEL_ADVICE}")
    );
    assert!(
        t.starts_with("big.toml: counted from the geometry before building: at most 2.4e60 particles, 7.2e60 bonds, "),
        "{t}"
    );
}

#[test]
fn a_kilometre_sheet_of_micrometre_particles_is_refused_by_check_and_preview() {
    let dir = tempfile::tempdir().unwrap();
    let src = edited(
        "level-cylinder",
        &[
            ("length = 6.0", "length = 1000.0"),
            ("width = 4.0", "width = 1000.0"),
            ("particle_diameter = 0.125", "particle_diameter = 1e-6"),
        ],
    );
    let expected = format!("error: km.toml: ice.level.particle_diameter = 0.000001 [m] gives 2.5e23 particles and 7.5e23 bonds, more than the engine can index (4.3 G particles, 2.1 G bonds: u32 ids): {LEVEL_ADVICE}");
    for args in [
        &["check", "km.toml"][..],
        &["preview", "km.toml", "-o", "km.png"][..],
    ] {
        let t = refused(dir.path(), "km.toml", &src, args);
        assert_eq!(error_line(&t), expected, "{args:?}");
    }
    assert!(!dir.path().join("km.png").exists());
}

#[test]
fn absurd_floe_fields_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let advice = "use a larger ice.floes.particle_diameter, thinner floes or a smaller field (ice.floes.length, width, concentration)";
    let cases: [(&str, &str, &str); 3] = [
        (
            "thickness_mean = 0.25",
            "thickness_mean = 1e9",
            "0.125 [m] gives 3.7e13 particles and 1.1e14 bonds",
        ),
        (
            "particle_diameter = 0.125",
            "particle_diameter = 1e-3",
            "0.001 [m] gives 14.8 G particles and 44.3 G bonds",
        ),
        // Once a "capacity overflow" panic in the single-column fill.
        (
            "particle_diameter = 0.125",
            "particle_diameter = 1e-30",
            "1e-30 [m] gives 5.8e60 particles and 1.7e61 bonds",
        ),
    ];
    for (from, to, figures) in cases {
        let src = edited("floes-circle", &[(from, to)]);
        let t = refused(dir.path(), "floes.toml", &src, &["check", "floes.toml"]);
        assert_eq!(
            error_line(&t),
            format!("error: floes.toml: ice.floes.particle_diameter = {figures}, more than the engine can index (4.3 G particles, 2.1 G bonds: u32 ids): {advice}"),
            "{to}"
        );
    }
}

#[test]
fn a_sane_large_sheet_is_estimated_first_and_refused_past_max_memory() {
    // 300 m × 300 m of 0.125 m particles in 2 layers: 11.5 M particles.
    let dir = tempfile::tempdir().unwrap();
    let src = edited(
        "level-cylinder",
        &[
            ("length = 6.0", "length = 300.0"),
            ("width = 4.0", "width = 300.0"),
        ],
    );
    // The byte figures follow the engine's layout (model::memory); the rest is pinned.
    // `run` refuses in the library's build (`icedem::assemble::build`), which knows no file name.
    let head = "ice.level.particle_diameter = 0.125 [m] gives 11.5 M particles and 34.6 M bonds, which need ";
    let tail = format!(" for the structure mesh), but --max-memory allows 2.0 GB: {LEVEL_ADVICE}, or set --max-memory");
    let pinned = |line: &str| {
        let body = line
            .strip_prefix("error: sheet.toml: ")
            .or_else(|| line.strip_prefix("error: "))
            .unwrap_or("");
        body.starts_with(head) && body.ends_with(&tail)
    };
    let t = refused(
        dir.path(),
        "sheet.toml",
        &src,
        &["check", "sheet.toml", "--max-memory", "2G"],
    );
    assert!(
        t.starts_with("sheet.toml: counted from the geometry before building: at most 11.5 M particles, 34.6 M bonds, "),
        "{t}"
    );
    assert!(
        t.lines()
            .next()
            .unwrap()
            .ends_with(" GB of memory (--max-memory allows 2.0 GB)"),
        "{t}"
    );
    assert!(pinned(error_line(&t)), "{t}");
    for args in [
        &[
            "preview",
            "sheet.toml",
            "-o",
            "sheet.png",
            "--max-memory",
            "2G",
        ][..],
        &[
            "run",
            "sheet.toml",
            "-o",
            "res",
            "--quiet",
            "--max-memory",
            "2G",
        ][..],
        &[
            "--max-memory",
            "2G",
            "run",
            "sheet.toml",
            "-o",
            "res",
            "--quiet",
        ][..],
    ] {
        let t = refused(dir.path(), "sheet.toml", &src, args);
        assert!(pinned(error_line(&t)), "{args:?}:\n{t}");
    }
    assert!(!dir.path().join("res").exists());
}

#[test]
fn a_bad_max_memory_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.toml"), template("level-cylinder")).unwrap();
    let o = icedem(&["check", "a.toml", "--max-memory", "8X"], dir.path());
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("`8X`: unknown unit `X` (use a number of bytes with k, M, G or T, e.g. 8G)"),
        "{t}"
    );
    // An exponent's sign belongs to the number (issue 22, item 9: once "unknown unit
    // `-320`"); the number is then below a byte.
    let o = icedem(&["check", "a.toml", "--max-memory", "1e-320"], dir.path());
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(
        t.contains("`1e-320` must be at least 1 byte and finite [bytes]"),
        "{t}"
    );
}

/// Writes `name` in `dir`: a binary STL whose header claims `count` triangles, as long as
/// they need (a sparse file: no disk is used, and its zeros would be degenerate facets), and
/// returns the mesh template pointing at it.
fn claimed_stl(dir: &Path, name: &str, count: u32) -> Option<String> {
    use std::io::Write;
    let mut f = std::fs::File::create(dir.join(name)).unwrap();
    let mut head = [0u8; 84];
    head[80..84].copy_from_slice(&count.to_le_bytes());
    f.write_all(&head).unwrap();
    // A file system without sparse files of this size: the case is skipped.
    f.set_len(84 + 50 * u64::from(count)).ok()?;
    Some(edited(
        "mesh",
        &[(
            "file = \"../meshes/cylinder_r0.6_h5.stl\"",
            &format!("file = \"{name}\""),
        )],
    ))
}

#[test]
fn a_large_mesh_is_counted_in_the_estimate_and_refused_before_it_is_read() {
    // Issue 22, item 3: 6,000,000 valid triangles (300 MB) once made `check` abort at 2.4 GB,
    // `--max-memory 1G` not helping: the estimate ("3.1 MB") left the mesh out. Its header
    // is counted now, and the file is not read (this one, of zeros, would be refused at its
    // first facet, as degenerate).
    use icedem::model::memory::{format_bytes, mesh_bytes, model_bytes};
    let dir = tempfile::tempdir().unwrap();
    let Some(src) = claimed_stl(dir.path(), "big.stl", 6_000_000) else {
        return;
    };
    // 3072 particles and 9216 bonds of ice, and the mesh's 6 M triangles with at most three
    // vertices each.
    let mesh = mesh_bytes(6e6, 18e6);
    let total = model_bytes(3072.0, 9216.0) + mesh;
    let error = format!("structure mesh: {} (binary STL, the count in its header) gives 6.0 M triangles, which need {} to hold and search ({} with the ice), but --max-memory allows 1.0 GB: use a mesh of fewer triangles, or set --max-memory", dir.path().join("big.stl").display(), format_bytes(mesh), format_bytes(total));
    let t0 = std::time::Instant::now();
    let t = refused(
        dir.path(),
        "m.toml",
        &src,
        &["check", "m.toml", "--max-memory", "1G"],
    );
    assert_eq!(
        t.lines().next().unwrap(),
        format!(
            "m.toml: counted from the geometry before building: at most 3072 particles, 9216 bonds, 6.0 M structure triangles, {} of memory (--max-memory allows 1.0 GB)",
            format_bytes(total)
        )
    );
    assert_eq!(error_line(&t), format!("error: m.toml: {error}"), "{t}");
    for args in [
        &[
            "run",
            "m.toml",
            "-o",
            "res",
            "--quiet",
            "--max-memory",
            "1G",
        ][..],
        &["preview", "m.toml", "-o", "m.png", "--max-memory", "1G"][..],
    ] {
        let t = refused(dir.path(), "m.toml", &src, args);
        assert_eq!(
            error_line(&t),
            format!("error: m.toml: {error}"),
            "{args:?}"
        );
    }
    assert!(!dir.path().join("res").exists());
    assert!(t0.elapsed().as_secs_f64() < 30.0, "{:?}", t0.elapsed());
}

#[test]
fn a_mesh_past_the_machines_memory_is_refused_without_a_limit() {
    // Without --max-memory the limit is the machine's free memory: a header claiming
    // 2³² − 1 triangles (a sparse file of 214 GB) is refused with a figure, never an abort.
    let dir = tempfile::tempdir().unwrap();
    let Some(src) = claimed_stl(dir.path(), "huge.stl", u32::MAX) else {
        return;
    };
    let t = refused(dir.path(), "m.toml", &src, &["check", "m.toml"]);
    let e = error_line(&t);
    assert!(
        e.starts_with(&format!("error: m.toml: structure mesh: {} (binary STL, the count in its header) gives 4.3 G triangles, which need ", dir.path().join("huge.stl").display())),
        "{t}"
    );
    assert!(
        e.ends_with(" free: use a mesh of fewer triangles, or set --max-memory")
            || e.ends_with(", the free memory is unknown here and the default limit is 16.0 GB: use a mesh of fewer triangles, or set --max-memory"),
        "{t}"
    );
}

#[test]
fn calibrate_refuses_a_huge_specimen() {
    let dir = tempfile::tempdir().unwrap();
    // h/d = 1e9 is a usage error now (the flag's range); the specimen's own count is the
    // library's guard for other callers (see calibrate::specimen).
    let o = icedem(
        &[
            "calibrate",
            "--thickness-ratio",
            "1e9",
            "--quiet",
            "-o",
            "cal",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("must lie in 1..=12 [-], got 1e9"), "{t}");
    // Past --max-memory: the figure and both ways out.
    let o = icedem(
        &[
            "calibrate",
            "--thickness-ratio",
            "12",
            "--bending-only",
            "--quiet",
            "-o",
            "cal",
            "--max-memory",
            "1M",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        error_line(&t).starts_with("error: the specimen of h/d = 12 ("),
        "{t}"
    );
    assert!(
        error_line(&t).ends_with(", but --max-memory allows 1.0 MB: use a smaller h/d (--thickness-ratio), or set --max-memory"),
        "{t}"
    );
}
