//! Rule pinned: `icedem render` and `icedem video` draw a results folder of `icedem run`
//! without a window (`--color-by crushed-fraction` on its fixed 0..1 bar), and bad paths or
//! options fail with an error naming them (a video's own range per frame is asked for and
//! contradicts a fixed range); `view` of a missing folder fails before any window
//! opens.
//!
//! The drawing tests return early, with a note, where no GPU adapter opens, unless
//! `ICEDEM_REQUIRE_GPU` is set (CI sets it), where they fail instead.

use std::path::Path;
mod common;

use common::{icedem, text};

fn adapter() -> bool {
    match icedem_render::headless::device() {
        Ok(_) => true,
        Err(e) => {
            assert!(
                std::env::var_os("ICEDEM_REQUIRE_GPU").is_none(),
                "ICEDEM_REQUIRE_GPU is set but: {e}"
            );
            eprintln!("note: skipped: {e}");
            false
        }
    }
}

/// A short run of the cylinder template into `dir/out`.
fn results(dir: &Path) {
    let o = icedem(&["new", "level-cylinder", "-o", "s.toml"], dir);
    assert!(o.status.success(), "{}", text(&o));
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            "out",
            "--duration",
            "0.002",
            "--quiet",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn render_and_video_draw_a_results_folder() {
    if !adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results(d);
    let o = icedem(
        &[
            "render",
            "out",
            "-o",
            "pic.jpg",
            "--size",
            "400x300",
            "--camera",
            "top",
            "--color-by",
            "height",
        ],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("wrote pic.jpg (frame at t = 0 s)"),
        "{}",
        text(&o)
    );
    let img = image::open(d.join("pic.jpg")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (400, 300));
    // Ice and structure cover part of the white background.
    let drawn = img
        .pixels()
        .filter(|p| p.0.iter().any(|&c| c < 200))
        .count();
    assert!(drawn > 2000, "{drawn} drawn pixels");

    let o = icedem(
        &[
            "video", "out", "-o", "run.mp4", "--png", "--size", "200x150",
        ],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("wrote numbered PNG frames into run_frames"),
        "{}",
        text(&o)
    );
    assert!(d.join("run_frames/frame_00000.png").is_file());
}

#[test]
fn render_colours_by_crushed_fraction_on_a_fixed_bar() {
    if !adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results(d);
    // At t = 0 nothing is crushed yet: every particle is at the bottom of the 0..1 bar (a
    // frame's own range, one value widened by ±0.5, would put them mid-bar instead).
    let o = icedem(
        &[
            "render",
            "out",
            "-o",
            "crushed.png",
            "--time",
            "0",
            "--size",
            "400x300",
            "--camera",
            "top",
            "--ortho",
            "--flat",
            "--no-water",
            "--no-color-bar",
            "--map",
            "rainbow",
            "--color-by",
            "crushed-fraction",
        ],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    let img = image::open(d.join("crushed.png")).unwrap().to_rgb8();
    let count = |c: [u8; 3]| {
        img.pixels()
            .filter(|p| p.0.iter().zip(c).all(|(a, b)| a.abs_diff(b) <= 2))
            .count()
    };
    // Rainbow: blue at 0, green mid-bar.
    let (bottom, mid) = (count([0, 0, 255]), count([0, 255, 0]));
    assert!(
        bottom > 2000 && mid == 0,
        "{bottom} blue, {mid} green pixels"
    );
}

#[test]
fn bad_paths_and_options_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = icedem(&["render", "missing", "-o", "pic.png"], d);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("missing: no such file or folder"),
        "{}",
        text(&o)
    );
    let o = icedem(&["view", "missing"], d);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("missing: no such file or folder"),
        "{}",
        text(&o)
    );
    let o = icedem(&["render", ".", "-o", "pic.png", "--color-by", "colour"], d);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("unknown colouring `colour`") && text(&o).contains("crushed-fraction"),
        "{}",
        text(&o)
    );
    let o = icedem(&["render", ".", "-o", "pic.png", "--size", "10x10"], d);
    assert!(text(&o).contains("16..=8192"), "{}", text(&o));
    let o = icedem(&["render", ".", "-o", "pic.png", "--range", "3,1"], d);
    assert!(text(&o).contains("MIN must be below MAX"), "{}", text(&o));
    // A video has one range over its frames; its own range per frame is asked for, and
    // contradicts a fixed one.
    let o = icedem(&["video", "--help"], d);
    assert!(
        text(&o).contains("--range-per-frame") && text(&o).contains("one range over all"),
        "{}",
        text(&o)
    );
    let o = icedem(
        &[
            "video",
            ".",
            "-o",
            "v.mp4",
            "--range",
            "0,1",
            "--range-per-frame",
        ],
        d,
    );
    assert!(!o.status.success());
    assert!(text(&o).contains("cannot be used with"), "{}", text(&o));
    let o = icedem(&["render", ".", "-o", "pic.png"], d);
    assert!(!o.status.success());
    assert!(text(&o).contains("no frames.bin here"), "{}", text(&o));
    if adapter() {
        results(d);
        let o = icedem(&["render", "out", "-o", "pic.tiff"], d);
        assert!(!o.status.success());
        assert!(
            text(&o).contains(".png, .jpg, .jpeg or .bmp"),
            "{}",
            text(&o)
        );
        assert!(!d.join("pic.tiff").exists());
    }
}

// Issue 22, items 7, 8 and 9: result readers refuse what is not a regular file before opening
// it, refuse impossible values and another run's frame store, and the float flags of
// `render` and `video` refuse non-finite values.

/// Runs `icedem ARGS` in `dir` as a child process, killed after 20 s: `None` when it had to
/// be killed (it hung), so a reader that blocks fails the test instead of hanging it.
fn icedem_within_20_s(args: &[&str], dir: &Path) -> Option<std::process::Output> {
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the icedem binary runs");
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_secs(20) {
        if child.try_wait().expect("wait for icedem").is_some() {
            return Some(child.wait_with_output().expect("icedem's output"));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// Replaces `path` by a FIFO; `false` (the test skips) where `mkfifo` is missing.
fn make_fifo(path: &Path) -> bool {
    let _ = std::fs::remove_file(path);
    let made = std::process::Command::new("mkfifo").arg(path).status();
    if made.is_ok_and(|s| s.success()) {
        true
    } else {
        eprintln!("note: skipped: mkfifo failed");
        false
    }
}

#[test]
fn a_fifo_among_the_results_is_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results(d);
    let idx = d.join("out/frames.idx");
    if !make_fifo(&idx) {
        return;
    }
    let o = icedem_within_20_s(&["render", "out", "-o", "p.png"], d)
        .expect("render hung on a FIFO frames.idx");
    assert!(!o.status.success());
    assert!(
        text(&o).contains("frames.idx is a FIFO (named pipe), not a regular file"),
        "{}",
        text(&o)
    );
    let o = icedem_within_20_s(&["render", "out/frames.idx", "-o", "p.png"], d)
        .expect("render hung on a FIFO given as the path");
    assert!(
        text(&o).contains("out/frames.idx is a FIFO (named pipe), not a regular file"),
        "{}",
        text(&o)
    );
    // A FIFO as frames.bin is named for what it is (not "no frames.bin here").
    std::fs::remove_file(&idx).unwrap();
    if !make_fifo(&d.join("out/frames.bin")) {
        return;
    }
    let o = icedem_within_20_s(&["render", "out", "-o", "p.png"], d)
        .expect("render hung on a FIFO frames.bin");
    assert!(
        text(&o).contains("frames.bin is a FIFO (named pipe), not a regular file"),
        "{}",
        text(&o)
    );
    // A FIFO as a time history of `plot`.
    if !make_fifo(&d.join("out/bonds.csv")) {
        return;
    }
    let o = icedem_within_20_s(&["plot", "out"], d).expect("plot hung on a FIFO bonds.csv");
    assert!(!o.status.success());
    assert!(
        text(&o).contains("bonds.csv is a FIFO (named pipe), not a regular file"),
        "{}",
        text(&o)
    );
}

#[test]
fn a_plain_file_is_told_what_render_expects() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("afile"), "x").unwrap();
    let o = icedem(&["render", "afile", "-o", "p.png"], d);
    assert!(!o.status.success());
    assert!(
        text(&o).contains(
            "afile: expected a results folder of `icedem run`, an ANIMATION_3D.DAT file or a frames.bin file"
        ),
        "{}",
        text(&o)
    );
}

/// A results folder `dir/name` of the cylinder template with a sheet `width` m wide (4 m:
/// 3,072 particles; 5 m: 3,840), run for 0.002 s with a frame every 0.001 s (3 frames).
fn results_of_width(dir: &Path, name: &str, width: &str) {
    let o = icedem(&["new", "level-cylinder", "-o", "w.toml", "--force"], dir);
    assert!(o.status.success(), "{}", text(&o));
    let s = std::fs::read_to_string(dir.join("w.toml"))
        .unwrap()
        .replace("width = 4.0", &format!("width = {width}"))
        .replace("frame_interval = 0.1", "frame_interval = 0.001");
    std::fs::write(dir.join("w.toml"), s).unwrap();
    let o = icedem(
        &[
            "run",
            "w.toml",
            "-o",
            name,
            "--duration",
            "0.002",
            "--quiet",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", text(&o));
}

/// Rewrites the lines of `dir/out/ANIMATION_3D.DAT` with `edit`.
fn edit_dat(dir: &Path, edit: impl FnOnce(&mut Vec<String>)) {
    let path = dir.join("out/ANIMATION_3D.DAT");
    let mut lines: Vec<String> = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    edit(&mut lines);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn impossible_values_in_animation_3d_dat_are_refused_with_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results_of_width(d, "out", "4.0");
    let dat = d.join("out/ANIMATION_3D.DAT");
    let original = std::fs::read_to_string(&dat).unwrap();
    let zones: Vec<usize> = original
        .lines()
        .enumerate()
        .filter(|(_, l)| l.starts_with("ZONE"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(zones.len(), 3, "frames at 0, 0.001 and 0.002 s");
    let render = || {
        let o = icedem(&["render", "out/ANIMATION_3D.DAT", "-o", "p.png"], d);
        assert!(!o.status.success(), "{}", text(&o));
        text(&o)
    };
    let (z0, z1) = (zones[0], zones[1]);
    let n0 = original.lines().nth(z0).unwrap().to_string();
    // ZONE T="nan".
    edit_dat(d, |l| l[z0] = n0.replacen("T=\"0\"", "T=\"nan\"", 1));
    let t = render();
    assert!(
        t.contains(&format!("ANIMATION_3D.DAT:{}: ZONE T", z0 + 1)) && t.contains("finite"),
        "{t}"
    );
    // Zone times that decrease.
    std::fs::write(&dat, &original).unwrap();
    edit_dat(d, |l| {
        let n = l[z1].split(" N=").nth(1).unwrap().to_string();
        l[z1] = format!("ZONE T=\"-1\" N={n}");
    });
    let t = render();
    assert!(
        t.contains(&format!("ANIMATION_3D.DAT:{}:", z1 + 1)) && t.contains("after"),
        "{t}"
    );
    // A NaN coordinate and a diameter of −5 in the first particle row.
    for (field, value, needle) in [(1, "NaN", "x"), (4, "-5", "diameter")] {
        std::fs::write(&dat, &original).unwrap();
        edit_dat(d, |l| {
            let mut f: Vec<String> = l[z0 + 1].split(' ').map(String::from).collect();
            f[field] = value.into();
            l[z0 + 1] = f.join(" ");
        });
        let t = render();
        assert!(
            t.contains(&format!("ANIMATION_3D.DAT:{}: {needle}", z0 + 2)),
            "{t}"
        );
    }
}

#[test]
fn another_runs_frame_store_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results_of_width(d, "out", "4.0");
    results_of_width(d, "other", "5.0");
    for f in ["frames.bin", "frames.idx"] {
        std::fs::copy(d.join("other").join(f), d.join("out").join(f)).unwrap();
    }
    let o = icedem(&["render", "out", "-o", "p.png"], d);
    assert!(!o.status.success());
    assert!(
        text(&o).contains("frames.bin: belongs to another run (run id "),
        "{}",
        text(&o)
    );
}

#[test]
fn non_finite_float_flags_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for v in ["nan", "inf", "1e309", "-inf"] {
        let o = icedem(&["render", ".", "-o", "p.png", "--time", v], d);
        assert!(!o.status.success());
        assert!(
            text(&o).contains(&format!("invalid value '{v}' for '--time <TIME>'"))
                && text(&o).contains("finite"),
            "{}",
            text(&o)
        );
        for flag in ["--from", "--to"] {
            let o = icedem(&["video", ".", "-o", "v.mp4", flag, v], d);
            assert!(
                text(&o).contains(&format!(
                    "invalid value '{v}' for '{flag} <{}>'",
                    flag[2..].to_uppercase()
                )) && text(&o).contains("finite"),
                "{}",
                text(&o)
            );
        }
    }
    let o = icedem(&["render", ".", "-o", "p.png", "--zoom", "nan"], d);
    assert!(text(&o).contains("must be > 0"), "{}", text(&o));
}

/// Rewrites the frame store of `dir/out` with `edit` applied to each frame (numbered), as a
/// writer would write it: checksums and index recomputed, the run id kept.
fn edit_store(dir: &Path, edit: impl Fn(usize, &mut icedem::output::frame_store::Frame)) {
    use icedem::output::frame_store::{FrameRef, FrameStore, FrameStoreWriter};
    let out = dir.join("out");
    let mut store = FrameStore::open_in(&out).unwrap();
    let frames: Vec<_> = (0..store.frame_count())
        .map(|k| {
            let mut f = store.read_frame(k).unwrap();
            edit(k, &mut f);
            f
        })
        .collect();
    let (n, id) = (store.particle_count() as usize, store.run_id().unwrap());
    drop(store);
    let mut w = FrameStoreWriter::create_for_run(&out.join("frames.bin"), n, id).unwrap();
    let v = |a: &[[f32; 3]]| -> Vec<glam::DVec3> {
        a.iter()
            .map(|c| glam::DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64))
            .collect()
    };
    for f in &frames {
        let positions: Vec<glam::DVec3> = (0..n).map(|i| f.position(i)).collect();
        let diameters: Vec<f64> = f.diameters.iter().map(|&d| d as f64).collect();
        w.write_frame(&FrameRef {
            time: f.time,
            step: f.step,
            structure_displacement: f.structure_displacement,
            positions: &positions,
            velocities: &v(&f.velocities),
            angular_velocities: &v(&f.angular_velocities),
            diameters: &diameters,
            bodies: &f.bodies,
            broken_bonds: &f.broken_bonds,
        })
        .unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn impossible_values_in_frames_bin_are_refused_naming_frame_and_particle() {
    if !adapter() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results_of_width(d, "out", "4.0");
    let clean = std::fs::read(d.join("out/frames.bin")).unwrap();
    edit_store(d, |_, f| f.positions[7][0] = f32::NAN);
    let o = icedem(&["render", "out", "-o", "p.png", "--time", "0"], d);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("frames.bin: frame 0 (byte offset")
            && text(&o).contains("particle 7: position"),
        "{}",
        text(&o)
    );
    std::fs::write(d.join("out/frames.bin"), clean).unwrap();
    // The last frame, which `render` draws by default.
    edit_store(d, |k, f| {
        if k == 2 {
            f.diameters[3] = -5.0;
        }
    });
    let o = icedem(&["render", "out", "-o", "p.png"], d);
    assert!(!o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("frame 2 (byte offset") && text(&o).contains("particle 3: diameter -5"),
        "{}",
        text(&o)
    );
}

// Issue 24: `preview` drawn by the headless renderer where an adapter exists, by the software
// rasteriser where none does; both write the same layout, one note line on stderr says which.

/// The pixels of an ice particle of the cylinder template's one body (Tableau blue, lit or
/// not, its rim included), not the still water line's blue.
fn ice_pixels(img: &image::RgbImage) -> Vec<bool> {
    img.pixels()
        .map(|p| {
            let [r, g, b] = p.0;
            (r, g, b) != (0, 50, 230) && b > 90 && i32::from(b) > i32::from(r) + 50 && g > 30
        })
        .collect()
}

fn preview(d: &Path, out: &str, env: &[(&str, &str)]) -> (image::RgbImage, String) {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_icedem"));
    cmd.args(["preview", "s.toml", "-o", out]).current_dir(d);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().expect("the icedem binary runs");
    assert!(o.status.success(), "{}", text(&o));
    let img = image::open(d.join(out)).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1600, 1000));
    (img, String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn preview_is_drawn_by_the_renderer_where_an_adapter_exists() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let o = icedem(&["new", "level-cylinder", "-o", "s.toml"], d);
    assert!(o.status.success(), "{}", text(&o));
    // The Vulkan loader pointed at no driver: no adapter at all, the software path.
    let none = d.join("no-such-driver.json");
    let no_gpu = [
        ("VK_ICD_FILENAMES", none.to_str().unwrap()),
        ("WGPU_BACKEND", "vulkan"),
    ];
    let (soft, err) = preview(d, "soft.png", &no_gpu);
    assert_eq!(
        err,
        "note: preview drawn by the software rasteriser (no usable GPU adapter)\n"
    );
    let soft_ice = ice_pixels(&soft);
    let n_soft = soft_ice.iter().filter(|&&b| b).count();
    assert!(
        n_soft > 100_000,
        "{n_soft} ice pixels in the software preview"
    );
    if !adapter() {
        return;
    }
    let (gpu, err) = preview(d, "gpu.png", &[]);
    assert!(
        err.starts_with("note: preview drawn by the GPU renderer (") && err.lines().count() == 1,
        "{err}"
    );
    // The same particles in the same places: the ice of the two pictures overlaps almost
    // wholly (the renderer shades the spheres' edges darker than the software rim).
    let gpu_ice = ice_pixels(&gpu);
    let both = gpu_ice
        .iter()
        .zip(&soft_ice)
        .filter(|(a, b)| **a && **b)
        .count();
    let either = gpu_ice
        .iter()
        .zip(&soft_ice)
        .filter(|(a, b)| **a || **b)
        .count();
    let iou = both as f64 / either as f64;
    eprintln!(
        "preview ice pixels: software {n_soft}, renderer {}, overlap {iou:.3}",
        gpu_ice.iter().filter(|&&b| b).count()
    );
    assert!(
        iou > 0.8,
        "the renderer's ice overlaps the software's by {iou:.3} only"
    );
    // The text and frames are the preview's own in both: the title rows are equal.
    let title = |img: &image::RgbImage| img.as_raw()[..1600 * 3 * 40].to_vec();
    assert_eq!(title(&gpu), title(&soft));
    // The structure (grey) is drawn: the cylinder at x = 0 in both views.
    let grey = |img: &image::RgbImage| {
        img.pixels()
            .filter(|p| {
                let [r, g, b] = p.0;
                r > 80 && r < 200 && r.abs_diff(g) < 12 && b.abs_diff(g) < 20
            })
            .count()
    };
    assert!(grey(&gpu) > 20_000, "{} grey pixels", grey(&gpu));
}
