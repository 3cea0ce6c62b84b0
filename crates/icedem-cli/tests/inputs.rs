//! Rule pinned: inputs that cannot be right are errors with a clear message, before any work
//! — coordinates beyond the domain, ice inside the structure, non-finite standard results,
//! out-of-range flags, an unwritable output folder, an image format we cannot write, a
//! huge title, a mesh file of zeros, a mesh that is a FIFO or a device — an inside-out closed
//! mesh is turned outward with a note, each cause of an error is printed once, and `plot`
//! reports skipped rows and unfinished runs.

use std::fs;
use std::path::{Path, PathBuf};
mod common;

use common::{icedem, text};

fn template(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../icedem/templates")
        .join(format!("{name}.toml"));
    fs::read_to_string(p).expect("template file")
}

/// Writes `template` with `from` (once) replaced by `to` as `dir/name`.
fn scenario(dir: &Path, name: &str, template_name: &str, from: &str, to: &str) {
    let src = template(template_name);
    assert_eq!(src.matches(from).count(), 1, "{from}");
    fs::write(dir.join(name), src.replacen(from, to, 1)).unwrap();
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn coordinates_beyond_the_domain_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    scenario(
        d,
        "far.toml",
        "level-cylinder",
        "position = [-6.7, -2.0]",
        "position = [1e308, -2.0]",
    );
    let o = icedem(&["check", "far.toml"], d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(
        stderr(&o),
        "error: ice.level.position[0] = 1e308 is outside the model's domain (f64 resolves \
         1.5e-11 m at 1e5 m, fine for contact overlaps of 1e-5 m; far beyond, positions round \
         to steps as large as the particles and the ice lattice collapses): it must lie within \
         ±1e5 [m]\n  --> far.toml:40:13\n"
    );
}

#[test]
fn ice_inside_a_closed_structure_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    scenario(
        d,
        "in.toml",
        "level-cylinder",
        "radius = 0.5",
        "radius = 50.0",
    );
    let o = icedem(&["check", "in.toml"], d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert_eq!(
        stderr(&o),
        "error: 3072 ice particles start inside or touching the structure (3072 of them inside \
         its closed surface; first at x = -6.638, y = -1.938, z = -0.157 m): move the ice \
         (ice.*.position) or the structure (structure.position) so that they start apart\n"
    );
}

/// A box from (-0.5, -0.5, 0) to (0.5, 0.5, 5) in the plain format, every triangle wound
/// clockwise seen from outside (normals in).
fn inside_out_box() -> String {
    let v = [
        [-0.5, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
        [-0.5, -0.5, 5.0],
        [0.5, -0.5, 5.0],
        [0.5, 0.5, 5.0],
        [-0.5, 0.5, 5.0],
    ];
    // Outward (counter-clockwise) faces, then written with two nodes swapped.
    let t = [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ];
    let mut s = String::from("NODES 8\n");
    for (i, p) in v.iter().enumerate() {
        s.push_str(&format!("{} {} {} {}\n", i + 1, p[0], p[1], p[2]));
    }
    s.push_str("TRIANGLES 12\n");
    for (i, [a, b, c]) in t.iter().enumerate() {
        s.push_str(&format!("{} {} {} {}\n", i + 1, a + 1, c + 1, b + 1));
    }
    s
}

#[test]
fn an_inside_out_closed_mesh_is_turned_outward_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("box.txt"), inside_out_box()).unwrap();
    let src = template("mesh");
    let line = src
        .lines()
        .find(|l| l.starts_with("file = "))
        .expect("file line");
    fs::write(
        d.join("m.toml"),
        src.replacen(line, "file = \"box.txt\"", 1),
    )
    .unwrap();
    let o = icedem(&["check", "m.toml"], d);
    assert!(o.status.success(), "{}", text(&o));
    let box_path = d.join("box.txt");
    assert!(
        stderr(&o).contains(&format!(
            "note: {}: the normals pointed inward over the whole closed surface (enclosed \
             volume -5.000000e0 m³ < 0): every triangle was flipped so that they point out of \
             the structure\n",
            box_path.display()
        )),
        "{}",
        text(&o)
    );
    assert!(!stderr(&o).contains("warning"), "{}", text(&o));
}

#[test]
fn a_non_finite_standard_result_is_an_error_naming_the_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "standard",
        "ralston",
        "--h",
        "1e-308",
        "--d",
        "10",
        "--d-top",
        "4",
        "--sigma-f",
        "7e5",
        "--rho-i",
        "900",
        "--alpha-deg",
        "45",
        "--mu",
        "0.1",
        "--h-ride",
        "0.5",
    ];
    let o = icedem(&args, dir.path());
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let e = stderr(&o);
    assert!(e.starts_with("error: --h: 1e-308 gives term H_B ("), "{e}");
    assert!(e.contains("= NaN N, which is not finite"), "{e}");
    assert!(
        e.contains("(--h 1e-308 --d 10 --d-top 4 --sigma-f 7e5 "),
        "{e}"
    );
    assert!(!text(&o).contains("total"), "{}", text(&o));
    // Too large for any formula: refused as the command line is read.
    let o = icedem(
        &[
            "standard",
            "iso-crushing",
            "--h",
            "1e308",
            "--w",
            "10",
            "--cr",
            "2e6",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(stderr(&o).starts_with(
        "error: invalid value '1e308' for '--h <H>': must be a finite number of magnitude ≤ \
         1e15 (SI units), got 1e308"
    ));
    // A negative value reaches the library's rule instead of clap's "unexpected argument".
    let o = icedem(
        &[
            "standard",
            "iso-crushing",
            "--h",
            "-1",
            "--w",
            "10",
            "--cr",
            "2e6",
        ],
        dir.path(),
    );
    assert_eq!(
        stderr(&o),
        "error: --h: must be a positive number, got -1\n"
    );
}

#[test]
fn flags_out_of_range_are_refused_with_rule_unit_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("a.toml"), template("level-cylinder")).unwrap();
    for (args, message) in [
        (
            &["run", "a.toml", "-o", "r", "--duration", "-1"][..],
            "error: invalid value '-1' for '--duration <S>': must be > 0 [s], got -1",
        ),
        (
            &["run", "a.toml", "-o", "r", "--duration", "inf"][..],
            "error: invalid value 'inf' for '--duration <S>': must be > 0 [s], got inf",
        ),
        (
            &["check", "a.toml", "--threads", "5000"][..],
            "error: invalid value '5000' for '--threads <THREADS>': must lie in 0..=1024 (0: \
             all cores), got 5000",
        ),
        (
            &["bench", "--steps", "0"][..],
            "error: invalid value '0' for '--steps <STEPS>': must lie in 1..=1000000000, got 0",
        ),
        (
            &["bench", "--threads", "1,0"][..],
            "error: invalid value '0' for '--threads <THREADS>': must lie in 1..=1024, got 0",
        ),
        (
            &["calibrate", "--bond-strength", "1e308"][..],
            "error: invalid value '1e308' for '--bond-strength <BOND_STRENGTH>': must lie in \
             1000..=1e8 [Pa], got 1e308",
        ),
        (
            &["calibrate", "--realisations", "-2"][..],
            "error: invalid value '-2' for '--realisations <REALISATIONS>': must lie in \
             1..=100, got -2",
        ),
        (
            &["validate", "--threads", "-1"][..],
            "error: invalid value '-1' for '--threads <THREADS>': must lie in 0..=1024 (0: all \
             cores), got -1",
        ),
    ] {
        let o = icedem(args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(stderr(&o).starts_with(message), "{args:?}: {}", text(&o));
    }
    assert!(!d.join("r").exists(), "nothing ran");
}

#[test]
fn calibrate_refuses_an_unwritable_output_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("file"), "not a folder").unwrap();
    let started = std::time::Instant::now();
    let o = icedem(&["calibrate", "--quick", "-o", "file/cal"], d);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(
        stderr(&o).starts_with("error: --output file/cal: cannot create the folder: "),
        "{}",
        text(&o)
    );
    // Refused before the setup is printed or a specimen is built.
    assert!(o.stdout.is_empty(), "{}", text(&o));
    assert!(started.elapsed().as_secs() < 20, "{:?}", started.elapsed());
}

#[test]
fn preview_writes_the_format_of_its_extension() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("a.toml"), template("level-cylinder")).unwrap();
    for (name, magic) in [
        ("m.png", &b"\x89PNG"[..]),
        ("m.jpg", &b"\xff\xd8\xff"[..]),
        ("m.JPEG", &b"\xff\xd8\xff"[..]),
        ("m.bmp", &b"BM"[..]),
    ] {
        let o = icedem(&["preview", "a.toml", "-o", name], d);
        assert!(o.status.success(), "{name}: {}", text(&o));
        let bytes = fs::read(d.join(name)).unwrap();
        assert!(bytes.starts_with(magic), "{name}: {:?}", &bytes[..4]);
    }
    let o = icedem(&["preview", "a.toml", "-o", "m.gif"], d);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: plot m.gif: cannot write an image with the extension \"gif\": use .png, .jpg, \
         .jpeg or .bmp (the format follows the extension)\n"
    );
    assert!(!d.join("m.gif").exists());
}

#[test]
fn each_cause_of_an_error_is_printed_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = icedem(&["check", "missing.toml"], d);
    assert_eq!(
        stderr(&o),
        "error: cannot read scenario file missing.toml: No such file or directory (os error 2)\n"
    );
    fs::write(
        d.join("bad.txt"),
        "NODES 3\n1 0 0 0\n2 1 0 0\n3 0 1 0\nTRIANGLES 1\n1 1 2 x\n",
    )
    .unwrap();
    let src = template("mesh");
    let line = src
        .lines()
        .find(|l| l.starts_with("file = "))
        .expect("file line");
    fs::write(
        d.join("m.toml"),
        src.replacen(line, "file = \"bad.txt\"", 1),
    )
    .unwrap();
    let o = icedem(&["check", "m.toml"], d);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "error: structure mesh: {}:6: node id \"x\" is not an integer\n",
            d.join("bad.txt").display()
        )
    );
}

#[test]
fn a_huge_title_is_an_error_that_is_not_echoed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let src = template("level-cylinder");
    let line = src
        .lines()
        .find(|l| l.starts_with("title = "))
        .expect("title line");
    let title = format!("title = \"{}\"", "t".repeat(1_000_000));
    fs::write(d.join("t.toml"), src.replacen(line, &title, 1)).unwrap();
    let o = icedem(&["check", "t.toml"], d);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        "error: title has 1000000 characters; it must have at most 200\n  --> t.toml:11:9\n"
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn plot_skips_non_finite_rows_and_reads_an_unfinished_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut force = String::from("time_s,fx_N,fy_N,fz_N\n");
    let mut bonds = String::from("time_s,intact,broken,broken_tension,broken_shear\n");
    for i in 0..50 {
        let t = f64::from(i) * 0.01;
        // Rows on lines 12 and 22 hold NaN and inf.
        match i {
            10 => force.push_str(&format!("{t},NaN,0,0\n")),
            20 => force.push_str(&format!("{t},1,inf,0\n")),
            _ => force.push_str(&format!("{t},{},0,0\n", 1e3 * t)),
        }
        bonds.push_str(&format!("{t},100,{i},{i},0\n"));
    }
    fs::write(d.join("ice_force.csv"), &force).unwrap();
    // An interrupted run: bonds.csv still streams, its last line cut off.
    let cut = &bonds[..bonds.len() - 3];
    let tail = cut.len() - cut.rfind('\n').map_or(0, |i| i + 1);
    fs::write(d.join("bonds.csv.partial"), cut).unwrap();
    let o = icedem(&["plot", "."], d);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        stderr(&o),
        format!(
            "warning: ./ice_force.csv: skipped 2 rows holding NaN or inf (lines 12, 22)\n\
         warning: .: the run is unfinished (no bonds.csv): plotting ./bonds.csv.partial as far \
         as it goes\n\
         warning: ./bonds.csv.partial:51: skipped the unfinished last line ({tail} bytes without \
         a newline)\n"
        )
    );
    assert!(d.join("plots/broken_bonds.png").is_file());
}

#[test]
fn a_duration_of_years_of_computing_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    scenario(
        d,
        "long.toml",
        "level-cone",
        "duration = 3.0",
        "duration = 1e308",
    );
    let t = stderr(&icedem(&["check", "long.toml"], d));
    assert!(t.contains("run.duration = 1e308 must be ≤ 1e6"), "{t}");
    scenario(
        d,
        "ok.toml",
        "level-cone",
        "duration = 3.0",
        "duration = 3.0",
    );
    let o = icedem(&["run", "ok.toml", "-o", "r", "--duration", "1e300"], d);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--duration 1e300 must lie in 0..=1e6 [s]"),
        "{}",
        text(&o)
    );
}

/// The mesh template with its file line pointing at `file`, written as `dir/m.toml`.
fn mesh_scenario(dir: &Path, file: &str) {
    let src = template("mesh");
    let line = src
        .lines()
        .find(|l| l.starts_with("file = "))
        .expect("file line");
    fs::write(
        dir.join("m.toml"),
        src.replacen(line, &format!("file = \"{file}\""), 1),
    )
    .unwrap();
}

#[test]
fn a_mesh_file_of_zeros_is_refused_at_its_first_line_at_once() {
    // Issue 22, item 6: `truncate -s 100M x.obj` as the mesh once gave a 209,715,344-byte
    // error line after 5.7 s.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, format) in [("x.obj", "Wavefront OBJ"), ("x.txt", "plain-text mesh")] {
        // Sparse: no disk is used.
        fs::File::create(d.join(name))
            .and_then(|f| f.set_len(100 << 20))
            .unwrap();
        mesh_scenario(d, name);
        let t0 = std::time::Instant::now();
        let o = icedem(&["check", "m.toml"], d);
        let took = t0.elapsed().as_secs_f64();
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        assert_eq!(
            stderr(&o),
            format!(
                "error: structure mesh: {}:1: a NUL byte: this is not a text file, which a \
                 {format} is (a binary file, or the wrong file?)\n",
                d.join(name).display()
            )
        );
        assert!(took < 5.0, "{took} s");
    }
}

#[cfg(unix)]
#[test]
fn a_mesh_that_is_a_fifo_or_a_link_to_a_device_is_named_for_what_it_is() {
    // Issue 22, item 7: both were reported as "is a folder".
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.stl")).unwrap();
    let mut cases = vec![("zero.stl", "a character device")];
    let made = std::process::Command::new("mkfifo")
        .arg(d.join("pipe.obj"))
        .status();
    if made.is_ok_and(|s| s.success()) {
        cases.push(("pipe.obj", "a FIFO (named pipe)"));
    }
    fs::create_dir(d.join("folder.stl")).unwrap();
    cases.push(("folder.stl", "a folder"));
    for (name, kind) in cases {
        mesh_scenario(d, name);
        // A FIFO opened for reading would block until a writer comes.
        let o = icedem(&["check", "m.toml"], d);
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        let e = stderr(&o);
        assert!(
            e.starts_with(&format!(
                "error: structure.file = \"{name}\" must name a regular file: {} is {kind}, not \
                 a regular file\n  --> m.toml:",
                d.join(name).display()
            )),
            "{e}"
        );
    }
}
