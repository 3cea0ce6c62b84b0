//! Rule pinned: the GPU backend from the command line. `check` prints the GPU's estimate
//! beside the CPU's (or one line saying why the GPU is not available, never a failure);
//! `run --backend gpu` without a usable GPU fails with an error naming `--backend cpu` and
//! leaves no results claiming to be complete; a GPU run finishes with a summary naming the
//! GPU, and a towed cone with panels writes the CPU run's files; `bench --backend gpu`
//! measures particle-steps/s. On the GL backend (an adapter without texture view formats and
//! with 16 storage buffers per stage) `render`, `video`, `view`, `run`, `bench` and `check`
//! work or fail with the "no usable GPU adapter" error, never a panic; probing the GPU
//! without `XDG_RUNTIME_DIR` prints nothing about it.
//!
//! The tests that step on the GPU return early, with a note on stderr, where no GPU adapter
//! opens (on this machine: lavapipe, with `WGPU_BACKEND=vulkan`), unless `ICEDEM_REQUIRE_GPU`
//! is set (CI sets it), where they fail instead.

use std::fs;
use std::path::Path;
mod common;

use common::{icedem, text};

/// Whether the GPU tests must run (CI).
fn gpu_required() -> bool {
    std::env::var_os("ICEDEM_REQUIRE_GPU").is_some()
}

/// Whether a GPU adapter opens here, as the binary opens one (same environment); with
/// `ICEDEM_REQUIRE_GPU` a missing one fails the test.
fn gpu_available(test: &str) -> bool {
    match icedem_gpu::Gpu::open() {
        Ok(_) => true,
        Err(e) => {
            assert!(
                !gpu_required(),
                "ICEDEM_REQUIRE_GPU is set but no GPU adapter opens: {e}"
            );
            eprintln!("note: {test} skipped: no GPU adapter ({e})");
            false
        }
    }
}

/// Writes the template `name` as `dir/name.toml`; returns the file name.
fn new_template(dir: &Path, name: &str) -> String {
    let file = format!("{name}.toml");
    let o = icedem(&["new", name, "-o", &file], dir);
    assert!(o.status.success(), "{}", text(&o));
    file
}

fn summary(dir: &Path) -> serde_json::Value {
    let s = fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    serde_json::from_str(&s).expect("summary.json is JSON")
}

#[test]
fn check_prints_the_cpu_and_the_gpu_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = new_template(d, "level-cylinder");
    let o = icedem(&["check", &file], d);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let lines: Vec<&str> = out.lines().collect();
    let cpu = lines
        .iter()
        .position(|l| l.starts_with("  estimated wall time ") && l.contains(" thread"))
        .unwrap_or_else(|| panic!("no CPU estimate:\n{out}"));
    assert!(
        lines[cpu].ends_with(" warm-up steps, ± their standard deviation)"),
        "{}",
        lines[cpu]
    );
    // The GPU's line comes right after the CPU's.
    let gpu = lines.get(cpu + 1).copied().unwrap_or_default();
    if gpu.starts_with("  GPU: estimated wall time ") {
        assert!(
            gpu.contains(" warm-up steps, after 2 steps that compile the kernels)"),
            "{gpu}"
        );
        let mem = lines.get(cpu + 2).copied().unwrap_or_default();
        assert!(
            mem.starts_with("  GPU: device memory ")
                && mem.ends_with(" bytes per particle, bonds included)"),
            "{mem}"
        );
        let per_particle: f64 = mem
            .rsplit_once('(')
            .and_then(|(_, r)| r.split(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no bytes per particle in {mem}"));
        assert!(per_particle > 0.0, "{mem}");
        if gpu.contains("llvmpipe") {
            assert!(
                gpu.ends_with(" (a software driver: a hardware GPU is many times faster)"),
                "{gpu}"
            );
        }
    } else {
        assert!(
            !gpu_required(),
            "ICEDEM_REQUIRE_GPU is set but the GPU estimate was not measured:\n{out}"
        );
        // The level-cylinder model is one the GPU backend models: only the device can be
        // missing.
        assert!(
            gpu.starts_with("  GPU: not available (") && gpu.ends_with(')'),
            "no GPU estimate line after the CPU's:\n{out}"
        );
        eprintln!("note: the GPU estimate was not measured here: {gpu}");
    }
    assert!(!out.contains("panicked"), "{}", text(&o));
}

/// Without a usable Vulkan driver (the loader pointed at no driver), `run --backend gpu`
/// fails with an error naming `--backend cpu`, and leaves nothing that claims to be a run.
#[test]
fn without_a_gpu_run_fails_naming_the_cpu_backend() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = new_template(d, "level-cylinder");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(["run", &file, "-o", "res", "--backend", "gpu", "--quiet"])
        .current_dir(d)
        .env("VK_ICD_FILENAMES", d.join("no-such-driver.json"))
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("the icedem binary runs");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains("--backend cpu"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    let res = d.join("res");
    if res.join("summary.json").exists() {
        assert_ne!(summary(&res)["status"], "finished");
    }
    assert!(!res.join("ice_force.csv").exists());
}

/// The towed cone (towed, with panels) on the GPU writes the files of the CPU run, with the
/// same columns, and the structure's displacement of the CPU run (towing is v·t).
#[test]
fn a_towed_cone_with_panels_on_the_gpu_writes_the_cpu_files() {
    if !gpu_available("a_towed_cone_with_panels_on_the_gpu_writes_the_cpu_files") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = new_template(d, "towed-cone");
    for backend in ["cpu", "gpu"] {
        let o = icedem(
            &[
                "run",
                &file,
                "-o",
                backend,
                "--backend",
                backend,
                "--duration",
                "0.002",
                "--quiet",
            ],
            d,
        );
        assert!(o.status.success(), "{backend}: {}", text(&o));
    }
    let files = |b: &str| {
        let mut v: Vec<String> = fs::read_dir(d.join(b))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    assert_eq!(files("cpu"), files("gpu"));
    for csv in ["panels.csv", "structure.csv"] {
        let head = |b: &str| {
            fs::read_to_string(d.join(b).join(csv))
                .unwrap()
                .lines()
                .next()
                .unwrap_or_default()
                .to_string()
        };
        assert_eq!(head("cpu"), head("gpu"), "{csv}");
    }
    let last_ux = |b: &str| -> f64 {
        let t = fs::read_to_string(d.join(b).join("structure.csv")).unwrap();
        let last = t.lines().last().unwrap_or_default().to_string();
        last.split(',')
            .nth(1)
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let (c, g) = (last_ux("cpu"), last_ux("gpu"));
    assert!(c != 0.0 && (c - g).abs() < 1e-6, "ux: CPU {c} m, GPU {g} m");
}

#[test]
fn a_short_gpu_run_finishes_and_names_the_gpu() {
    if !gpu_available("a_short_gpu_run_finishes_and_names_the_gpu") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = new_template(d, "level-cylinder");
    let o = icedem(
        &[
            "run",
            &file,
            "-o",
            "res",
            "--backend",
            "gpu",
            "--duration",
            "0.002",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    let s = summary(&d.join("res"));
    assert_eq!(s["status"], "finished", "{s}");
    let device = s["device"].as_str().unwrap_or_default();
    assert!(device.starts_with("GPU:"), "{s}");
    assert!(s["steps"].as_u64().unwrap_or(0) > 0, "{s}");
}

#[test]
fn gpu_bench_measures_particle_steps_per_second() {
    if !gpu_available("gpu_bench_measures_particle_steps_per_second") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let o = icedem(
        &[
            "bench",
            "--backend",
            "gpu",
            "--steps",
            "5",
            "--particles",
            "1e4",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(out.contains("\ndevice: GPU: "), "{out}");
    let lines: Vec<&str> = out.lines().collect();
    let header = lines
        .iter()
        .position(|l| l.contains("particle-steps/s"))
        .unwrap_or_else(|| panic!("no particle-steps/s column:\n{out}"));
    let col = lines[header]
        .split_whitespace()
        .position(|c| c == "particle-steps/s")
        .unwrap();
    let row = lines.get(header + 1).copied().unwrap_or_default();
    let rate: f64 = row
        .split_whitespace()
        .nth(col)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no rate in {row:?}:\n{out}"));
    assert!(rate.is_finite() && rate > 0.0, "{row}");
    // The device's bytes per particle, and their split by part, which adds up to them (each
    // part rounded to a byte).
    let bytes_col = lines[header]
        .split_whitespace()
        .position(|c| c == "bytes/part")
        .unwrap();
    let bytes: f64 = row
        .split_whitespace()
        .nth(bytes_col)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no bytes/part in {row:?}:\n{out}"));
    let split = lines
        .iter()
        .find_map(|l| l.trim().strip_prefix("bytes/part on the device: "))
        .unwrap_or_else(|| panic!("no split of the device memory:\n{out}"));
    let parts: Vec<(&str, f64)> = split
        .split(", ")
        .map(|p| {
            let (what, b) = p.rsplit_once(' ').unwrap();
            (what, b.parse().unwrap())
        })
        .collect();
    let names: Vec<&str> = parts.iter().map(|p| p.0).collect();
    assert_eq!(
        names,
        ["particles", "bonds", "structure", "pairs", "other"],
        "{split}"
    );
    let sum: f64 = parts.iter().map(|p| p.1).sum();
    assert!(
        (sum - bytes).abs() <= parts.len() as f64,
        "parts {sum} vs {bytes}: {split}"
    );
    // The particle columns alone: 7 vec4 and the two-word info.
    assert!(parts[0].1 >= 120.0 && bytes > parts[0].1, "{split}");
    // The traffic's lower bound: at least the integration's read and write of the seven
    // vec4 columns, 224 B per particle-step.
    let traffic: f64 = lines
        .iter()
        .find_map(|l| l.trim().strip_prefix("device traffic: at least "))
        .and_then(|t| t.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no device traffic:\n{out}"));
    assert!(traffic >= 224.0 && traffic.is_finite(), "{traffic}");
}

// Issue 22, items 4 and 10: on an adapter that lacks what a command needs (the GL backend:
// no texture view formats, 16 storage buffers per stage) every GPU command either works or
// fails with the "no usable GPU adapter" error, never wgpu's panic; and probing the GPU
// prints nothing of its own on stderr (Mesa's Vulkan device-select layer used to print
// "error: XDG_RUNTIME_DIR is invalid or not set in the environment." twice).

/// Runs `icedem ARGS` in `dir` with `env` set (`Some`) or removed (`None`), stdin closed,
/// killed after `limit_s` seconds: `None` when it had to be killed.
fn icedem_env(
    args: &[&str],
    dir: &Path,
    env: &[(&str, Option<&str>)],
    limit_s: u64,
) -> Option<std::process::Output> {
    use std::process::{Command, Stdio};
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_icedem"));
    cmd.args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for (k, v) in env {
        match v {
            Some(v) => cmd.env(k, v),
            None => cmd.env_remove(k),
        };
    }
    let child = cmd.spawn().expect("the icedem binary runs");
    wait_within(child, limit_s)
}

/// Waits up to `limit_s` seconds for `child`; kills it (by its own id) past that.
fn wait_within(mut child: std::process::Child, limit_s: u64) -> Option<std::process::Output> {
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_secs(limit_s) {
        if child.try_wait().expect("wait for icedem").is_some() {
            return Some(child.wait_with_output().expect("icedem's output"));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// A short CPU run of the cylinder template into `dir/out`; returns the scenario's file.
fn results(dir: &Path) -> String {
    let file = new_template(dir, "level-cylinder");
    let o = icedem(
        &["run", &file, "-o", "out", "--duration", "0.002", "--quiet"],
        dir,
    );
    assert!(o.status.success(), "{}", text(&o));
    file
}

/// The GL backend, and the rest of the environment the GPU tests run in.
const GL: &[(&str, Option<&str>)] = &[("WGPU_BACKEND", Some("gl"))];

/// `o` did not panic and either succeeded with `done` in its output or failed (exit 1) with
/// the one error for an unusable adapter; returns whether it succeeded.
fn works_or_names_the_driver(o: &std::process::Output, what: &str, done: &str) -> bool {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_ne!(o.status.code(), Some(101), "{what} panicked:\n{}", text(o));
    assert!(!err.contains("panicked"), "{what}:\n{}", text(o));
    if o.status.success() {
        assert!(text(o).contains(done), "{what}:\n{}", text(o));
        true
    } else {
        assert_eq!(o.status.code(), Some(1), "{what}:\n{}", text(o));
        assert!(
            err.starts_with("error: no usable GPU adapter") && err.contains("mesa-vulkan-drivers"),
            "{what}:\n{}",
            text(o)
        );
        eprintln!("note: {what} on GL: {}", err.trim());
        false
    }
}

#[test]
fn on_the_gl_backend_render_and_video_draw_or_name_the_driver() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results(d);
    let args = ["render", "out", "-o", "p.png", "--size", "200x150"];
    let o = icedem_env(&args, d, GL, 300).expect("render on GL hung");
    if works_or_names_the_driver(&o, "render", "wrote p.png") {
        let img = image::open(d.join("p.png")).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (200, 150));
        let drawn = img
            .pixels()
            .filter(|p| p.0.iter().any(|&c| c < 200))
            .count();
        assert!(drawn > 300, "{drawn} drawn pixels on GL");
    }
    let args = ["video", "out", "-o", "v.mp4", "--png", "--size", "200x150"];
    let o = icedem_env(&args, d, GL, 300).expect("video on GL hung");
    if works_or_names_the_driver(&o, "video --png", "wrote numbered PNG frames into v_frames") {
        assert!(d.join("v_frames/frame_00000.png").is_file());
    }
}

#[test]
fn on_the_gl_backend_the_gpu_engine_runs_or_names_what_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = results(d);
    let run = [
        "run",
        &file,
        "-o",
        "g",
        "--backend",
        "gpu",
        "--duration",
        "0.002",
        "--quiet",
    ];
    let o = icedem_env(&run, d, GL, 300).expect("run --backend gpu on GL hung");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_ne!(o.status.code(), Some(101), "{}", text(&o));
    assert!(!err.contains("panicked"), "{}", text(&o));
    if !o.status.success() {
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        assert!(
            err.starts_with("error: no usable GPU adapter")
                && err.contains("mesa-vulkan-drivers")
                && err.contains("--backend cpu"),
            "{err}"
        );
    }
    let bench = [
        "bench",
        "--backend",
        "gpu",
        "--steps",
        "5",
        "--particles",
        "1e4",
    ];
    let o = icedem_env(&bench, d, GL, 300).expect("bench --backend gpu on GL hung");
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_ne!(o.status.code(), Some(101), "{}", text(&o));
    assert!(!err.contains("panicked"), "{}", text(&o));
    if !o.status.success() {
        assert!(err.contains("no usable GPU adapter"), "{err}");
    }
    // `check` still checks, and its GPU line says why there is no estimate.
    let o = icedem_env(&["check", &file], d, GL, 300).expect("check on GL hung");
    assert!(o.status.success(), "{}", text(&o));
    assert!(!text(&o).contains("panicked"), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let gpu = out
        .lines()
        .find(|l| l.starts_with("  GPU: "))
        .unwrap_or_else(|| panic!("no GPU line:\n{out}"));
    assert!(
        gpu.starts_with("  GPU: estimated wall time ")
            || gpu.starts_with("  GPU: not available (no usable GPU adapter"),
        "{gpu}"
    );
}

/// `icedem view` on the GL backend in a virtual X server: the window opens and stays open
/// (killed after 15 s), or the command fails with the clear error; it never panics.
#[test]
fn on_the_gl_backend_the_window_opens_or_names_the_driver() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    results(d);
    let display = format!(":{}", 100 + std::process::id() % 800);
    let xvfb = Command::new("Xvfb")
        .args([
            display.as_str(),
            "-screen",
            "0",
            "1600x1000x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut xvfb) = xvfb else {
        eprintln!("note: skipped: no Xvfb");
        return;
    };
    let socket = format!("/tmp/.X11-unix/X{}", &display[1..]);
    let start = std::time::Instant::now();
    while !Path::new(&socket).exists() && start.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let child = Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(["view", "out"])
        .current_dir(d)
        .env("DISPLAY", &display)
        .env("WGPU_BACKEND", "gl")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the icedem binary runs");
    let pid = child.id();
    let o = wait_within(child, 15);
    let _ = xvfb.kill();
    let _ = xvfb.wait();
    let Some(o) = o else {
        eprintln!("note: the window (pid {pid}) stayed open on GL for 15 s");
        return;
    };
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_ne!(o.status.code(), Some(101), "{}", text(&o));
    assert!(!err.contains("panicked"), "{}", text(&o));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(err.starts_with("error: "), "{err}");
    eprintln!("note: view on GL: {}", err.trim());
}

/// With `XDG_RUNTIME_DIR` removed (as on a machine without a login session), `check`
/// (which probes the GPU for its estimate) and `render` print no line about it, on the
/// default backends and on Vulkan alone.
#[test]
fn probing_the_gpu_prints_nothing_about_xdg_runtime_dir() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = results(d);
    for backend in [None, Some("vulkan")] {
        let env = [("XDG_RUNTIME_DIR", None), ("WGPU_BACKEND", backend)];
        let o = icedem_env(&["check", &file], d, &env, 300).expect("check hung");
        assert!(o.status.success(), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(
            !err.contains("XDG_RUNTIME_DIR"),
            "check, WGPU_BACKEND {backend:?}:\n{err}"
        );
        let args = ["render", "out", "-o", "p.png", "--size", "200x150"];
        let o = icedem_env(&args, d, &env, 300).expect("render hung");
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(
            !err.contains("XDG_RUNTIME_DIR"),
            "render, WGPU_BACKEND {backend:?}:\n{err}"
        );
        assert!(
            o.status.success() || err.starts_with("error: no usable GPU adapter"),
            "{}",
            text(&o)
        );
    }
}
