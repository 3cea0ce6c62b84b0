//! Rule pinned: a run stopped by SIGINT or killed by SIGKILL at any point — also during a
//! checkpoint write — and continued with `icedem run --resume DIR` leaves exactly the bytes
//! of an uninterrupted run (every CSV, frame and the DAT; summary.json but its wall-time
//! fields and the thread count, which the resumed session may choose anew); a folder holding another run is refused; a checkpoint of another scenario or a
//! damaged one is refused with the reason.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;
mod common;

use common::{icedem, text};

fn scenario() -> String {
    common::small_cone()
}

/// The towed-cone template cut the same way: a moving structure with panels, in contact
/// within the first steps (structure.csv, panels.csv and the panel plots resume too).
fn towed() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../icedem/templates/towed-cone.toml");
    std::fs::read_to_string(p)
        .unwrap()
        .replace("length = 6.0", "length = 1.5")
        .replace("width = 4.0", "width = 1.5")
        .replace("position = [-7.45, -2.0]", "position = [-2.40, -0.75]")
        .replace("output_interval = 0.005", "output_interval = 0.002")
        .replace("frame_interval = 0.1", "frame_interval = 0.01")
        .replace(
            "duration = 3.0",
            "duration = 0.12\ncheckpoint_interval = 1e-6",
        )
}

/// The jack-up template cut the same way: a composite of four parts, the sheet 5 cm from the
/// two upstream legs (ice_force_parts.csv and its plot resume too).
fn jack_up() -> String {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../icedem");
    std::fs::read_to_string(dir.join("templates/jack-up.toml"))
        .unwrap()
        .replace(
            "file = \"../meshes/",
            &format!("file = \"{}/meshes/", dir.display()),
        )
        .replace("length = 5.0", "length = 1.5")
        .replace("width = 6.0", "width = 4.0")
        .replace("position = [-7.12, -3.0]", "position = [-3.65, -2.0]")
        .replace("output_interval = 0.005", "output_interval = 0.002")
        .replace("frame_interval = 0.1", "frame_interval = 0.01")
        .replace(
            "duration = 2.0",
            "duration = 0.12\ncheckpoint_interval = 1e-6",
        )
}

/// Every file of a results folder (relative path → bytes), summary.json without its
/// wall-time lines.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
            let mut bytes = std::fs::read(&p).unwrap();
            if rel == "summary.json" {
                let t = String::from_utf8(bytes).unwrap();
                bytes = t
                    .lines()
                    .filter(|l| {
                        ![
                            "wall_time_s",
                            "particle_steps_per_s",
                            "\"threads\"",
                            "\"device\"",
                        ]
                        .iter()
                        .any(|k| l.contains(k))
                    })
                    .collect::<Vec<_>>()
                    .join("\n")
                    .into_bytes();
            }
            out.push((rel, bytes));
        }
    }
    out.sort();
    out
}

/// Asserts that two folders' contents are equal, naming the first file that differs.
fn same(got: &[(String, Vec<u8>)], reference: &[(String, Vec<u8>)], what: &str) {
    let names = |c: &[(String, Vec<u8>)]| c.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(got), names(reference), "{what}: other files");
    for ((n, a), (_, b)) in got.iter().zip(reference) {
        assert!(a == b, "{what}: {n} differs from the uninterrupted run");
    }
}

fn spawn_run(dir: &Path, out: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(["run", "s.toml", "-o", out, "--quiet", "--threads", "2"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &std::process::Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} failed");
}

/// Continues a stopped or killed run in `out` to its end and returns the step it resumed
/// from (`None`: it had finished before the signal, or was killed before its first
/// checkpoint and was run again from the start).
fn finish(dir: &Path, out: &str) -> Option<u64> {
    let summary = std::fs::read_to_string(dir.join(out).join("summary.json")).unwrap_or_default();
    if summary.contains("\"finished\"") {
        return None;
    }
    if !dir.join(out).join("checkpoint.bin").is_file() {
        let o = icedem(&["run", "s.toml", "-o", out, "--quiet", "--overwrite"], dir);
        assert!(o.status.success(), "{}", text(&o));
        return None;
    }
    let o = icedem(&["run", "--resume", out, "--threads", "1"], dir);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let step = t.split("(step ").nth(1)?.split(' ').next()?;
    step.parse().ok()
}

#[test]
fn stopped_or_killed_runs_resume_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), scenario()).unwrap();
    let o = icedem(&["run", "s.toml", "-o", "ref", "--quiet"], d);
    assert!(o.status.success(), "{}", text(&o));
    let reference = contents(&d.join("ref"));
    assert!(reference
        .iter()
        .any(|(n, _)| n == "frames/particles_000004.vtp"));
    assert!(
        !d.join("ref/checkpoint.bin").exists(),
        "a finished run keeps no checkpoint"
    );

    // SIGINT: a clean stop with a checkpoint and a summary that says so.
    let mut child = spawn_run(d, "int");
    std::thread::sleep(Duration::from_millis(1500));
    signal(&child, "-INT");
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    if status.code() == Some(130) {
        assert!(
            err.contains("continue with: icedem run --resume int"),
            "{err}"
        );
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("int/summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["status"], "stopped");
        assert!(d.join("int/ice_force.csv.partial").is_file());
        // Complete up to its last line: every row has all seven columns.
        let partial = std::fs::read_to_string(d.join("int/ice_force.csv.partial")).unwrap();
        assert!(partial.ends_with('\n') && partial.lines().all(|l| l.split(',').count() == 7));
    } else {
        assert!(status.success(), "exit {status}: {err}");
    }
    let from = finish(d, "int");
    eprintln!("SIGINT after 1500 ms: resumed from step {from:?}");
    same(&contents(&d.join("int")), &reference, "int");
    let bytes: usize = reference.iter().map(|(_, b)| b.len()).sum();
    eprintln!(
        "compared {} files, {bytes} bytes, per resumed run",
        reference.len()
    );

    // SIGKILL at several points; a torn staging file as a kill during a write leaves it.
    for (k, ms) in [600u64, 1600, 2800].into_iter().enumerate() {
        let out = format!("kill{k}");
        let mut child = spawn_run(d, &out);
        std::thread::sleep(Duration::from_millis(ms));
        signal(&child, "-KILL");
        let _ = child.wait();
        let tmp = d.join(&out).join("checkpoint.bin.tmp");
        let in_write = tmp.exists();
        if !tmp.exists() && d.join(&out).join("checkpoint.bin").exists() {
            std::fs::write(&tmp, b"ICEDEMCK torn").unwrap();
        }
        let from = finish(d, &out);
        eprintln!(
            "SIGKILL after {ms} ms (inside a checkpoint write: {in_write}): resumed from step {from:?}"
        );
        same(&contents(&d.join(&out)), &reference, &out);
    }
}

#[test]
fn a_run_with_crushing_resumes_to_the_same_bytes() {
    // The level-cylinder template cut the same way, the sheet at full speed from the start
    // 1 cm from the cylinder, crushing (SPEC §2.4b) at a low pc, so that particles shrink
    // and are removed within the run: the shrunk radii, the removed particles and
    // crushing.csv come back from the checkpoint.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../icedem/templates/level-cylinder.toml");
    let s = std::fs::read_to_string(p)
        .unwrap()
        .replace("length = 6.0", "length = 1.5")
        .replace("width = 4.0", "width = 1.5")
        .replace("position = [-6.7, -2.0]", "position = [-2.01, -0.75]")
        .replace("ramp_time = 0.2", "ramp_time = 0.0")
        .replace("output_interval = 0.005", "output_interval = 0.002")
        .replace("frame_interval = 0.1", "frame_interval = 0.01")
        .replace(
            "duration = 2.0",
            "duration = 0.12\ncheckpoint_interval = 1e-6",
        )
        .replace("[element]", "[element]\ncrushing_pressure = 1e5");
    std::fs::write(d.join("s.toml"), s).unwrap();
    let o = icedem(&["run", "s.toml", "-o", "ref", "--quiet"], d);
    assert!(o.status.success(), "{}", text(&o));
    let reference = contents(&d.join("ref"));
    assert!(reference.iter().any(|(n, _)| n == "crushing.csv"));
    let summary = std::fs::read_to_string(d.join("ref/summary.json")).unwrap();
    let removed = summary
        .split("\"removed_particles\": ")
        .nth(1)
        .and_then(|t| t.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|t| t.parse::<u64>().ok())
        .expect("removed_particles in the summary");
    assert!(removed > 0, "no particle crushed away: {summary}");
    // A removed particle leaves the DAT frames: the last frame holds fewer particles.
    let dat = std::fs::read_to_string(d.join("ref/ANIMATION_3D.DAT")).unwrap();
    let counts: Vec<u64> = dat
        .lines()
        .filter_map(|l| l.split(" N=").nth(1))
        .filter_map(|t| t.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok())
        .collect();
    assert!(counts.len() > 2, "frames: {counts:?}");
    assert_eq!(
        counts[0] - counts[counts.len() - 1],
        removed,
        "frame sizes {counts:?}"
    );
    for (k, (sig, ms)) in [("-INT", 1200u64), ("-KILL", 1800)].into_iter().enumerate() {
        let out = format!("c{k}");
        let mut child = spawn_run(d, &out);
        std::thread::sleep(Duration::from_millis(ms));
        signal(&child, sig);
        let _ = child.wait();
        let from = finish(d, &out);
        eprintln!("crushing, {sig} after {ms} ms: resumed from step {from:?}");
        same(&contents(&d.join(&out)), &reference, &out);
    }
}

#[test]
fn a_towed_structure_with_panels_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), towed()).unwrap();
    let o = icedem(&["run", "s.toml", "-o", "ref", "--quiet"], d);
    assert!(o.status.success(), "{}", text(&o));
    let reference = contents(&d.join("ref"));
    for f in [
        "structure.csv",
        "panels.csv",
        "plots/panel_peak_pressure.png",
    ] {
        assert!(
            reference.iter().any(|(n, _)| n == f),
            "the reference lacks {f}"
        );
    }
    let summary = std::fs::read_to_string(d.join("ref/summary.json")).unwrap();
    assert!(
        !summary.contains("\"broken_bonds\": 0,"),
        "no contact: {summary}"
    );
    for (k, (sig, ms)) in [("-INT", 1200u64), ("-KILL", 1800)].into_iter().enumerate() {
        let out = format!("t{k}");
        let mut child = spawn_run(d, &out);
        std::thread::sleep(Duration::from_millis(ms));
        signal(&child, sig);
        let _ = child.wait();
        let from = finish(d, &out);
        eprintln!("towed cone, {sig} after {ms} ms: resumed from step {from:?}");
        same(&contents(&d.join(&out)), &reference, &out);
    }
}

#[test]
fn a_composite_structure_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), jack_up()).unwrap();
    let o = icedem(&["run", "s.toml", "-o", "ref", "--quiet"], d);
    assert!(o.status.success(), "{}", text(&o));
    let reference = contents(&d.join("ref"));
    for f in ["ice_force_parts.csv", "plots/ice_force_parts.png"] {
        assert!(
            reference.iter().any(|(n, _)| n == f),
            "the reference lacks {f}"
        );
    }
    let parts = std::fs::read_to_string(d.join("ref/ice_force_parts.csv")).unwrap();
    // Rows where leg1 and leg2 both carry load (their fx columns): the sheet meets both
    // upstream legs at about 0.064 s.
    let both = parts
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .filter(|r| r[1] > 0.0 && r[4] > 0.0)
        .count();
    assert!(both > 0, "no contact on both legs: {parts}");
    for (k, (sig, ms)) in [("-INT", 1200u64), ("-KILL", 1800)].into_iter().enumerate() {
        let out = format!("t{k}");
        let mut child = spawn_run(d, &out);
        std::thread::sleep(Duration::from_millis(ms));
        signal(&child, sig);
        let _ = child.wait();
        let from = finish(d, &out);
        eprintln!("jack-up, {sig} after {ms} ms: resumed from step {from:?}");
        same(&contents(&d.join(&out)), &reference, &out);
    }
}

#[test]
fn a_folder_holds_one_run_and_resume_refuses_what_is_not_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), scenario()).unwrap();
    let args = ["run", "s.toml", "-o", "r", "--quiet", "--duration", "0.004"];
    assert!(icedem(&args, d).status.success());
    let o = icedem(&args, d);
    assert!(!o.status.success());
    let t = text(&o);
    assert!(
        t.contains("r holds the results of another run") && t.contains("--overwrite"),
        "{t}"
    );
    // An old run's extra files go with --overwrite (a longer run's last frame: in its
    // manifest).
    std::fs::write(d.join("r/panels.csv"), "stale").unwrap();
    std::fs::write(d.join("r/frames/particles_000099.vtp"), "stale").unwrap();
    let mut m = std::fs::read_to_string(d.join("r/manifest.txt")).unwrap();
    assert!(m.contains("frames/particles_000000.vtp\n"), "{m}");
    m.push_str("frames/particles_000099.vtp\n");
    std::fs::write(d.join("r/manifest.txt"), m).unwrap();
    let o = icedem(&[&args[..], &["--overwrite"]].concat(), d);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!d.join("r/panels.csv").exists() && !d.join("r/frames/particles_000099.vtp").exists());
    // A finished run is not resumed.
    let t = text(&icedem(&["run", "--resume", "r"], d));
    assert!(t.contains("finished; there is nothing to resume"), "{t}");

    // A stopped run (SIGTERM stops as SIGINT does) refuses another scenario and a damaged
    // checkpoint.
    let mut child = spawn_run(d, "s");
    std::thread::sleep(Duration::from_millis(1200));
    signal(&child, "-TERM");
    if child.wait().unwrap().code() != Some(130) {
        return; // finished before the signal: nothing left to test here
    }
    std::fs::write(
        d.join("other.toml"),
        scenario().replace("duration = 0.12", "duration = 0.13"),
    )
    .unwrap();
    let t = text(&icedem(&["run", "other.toml", "--resume", "s"], d));
    assert!(
        t.contains("the scenario differs from the one the run started with"),
        "{t}"
    );
    let ckpt = d.join("s/checkpoint.bin");
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let good = bytes.clone();
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    std::fs::write(&ckpt, &bytes).unwrap();
    let t = text(&icedem(&["run", "--resume", "s"], d));
    assert!(
        t.contains("checksum mismatch") && t.contains("damaged"),
        "{t}"
    );
    std::fs::write(&ckpt, &good[..good.len() / 2]).unwrap();
    let t = text(&icedem(&["run", "--resume", "s"], d));
    assert!(t.contains("truncated"), "{t}");
    // A streamed file cut after the checkpoint is refused.
    std::fs::write(&ckpt, &good).unwrap();
    std::fs::write(d.join("s/bonds.csv.partial"), "time_s\n").unwrap();
    let t = text(&icedem(&["run", "--resume", "s"], d));
    assert!(
        t.contains("bonds.csv.partial") && t.contains("cut after the checkpoint"),
        "{t}"
    );
}
