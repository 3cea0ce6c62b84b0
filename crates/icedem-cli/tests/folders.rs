//! Rule pinned (issue 22, items 1, 2, 5): one process at a time writes a results folder, and
//! the second is told who holds it; a lock left by a killed run does not block its resume;
//! `--overwrite` removes only what a run wrote and refuses a folder where the user's files
//! sit among ours; a non-empty folder holding no run is refused; a resume rewrites a deleted
//! `scenario.resolved.toml` and refuses an edited one.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
mod common;

use common::{icedem, small_cone, text};

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits (at most 60 s) until `path` exists.
fn wait_for(path: &Path) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        if path.exists() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// Every file under `dir` (relative, sorted).
fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_second_process_is_refused_while_a_run_holds_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), small_cone()).unwrap();
    let mut a = spawn(d, &["run", "s.toml", "-o", "D", "-q", "--threads", "1"]);
    assert!(
        wait_for(&d.join("D/ice_force.csv.partial")),
        "the run started"
    );
    let holder = format!("D is in use by process {} (since ", a.id());
    for args in [
        &[
            "run",
            "s.toml",
            "-o",
            "D",
            "--duration",
            "0.003",
            "--overwrite",
            "-q",
        ][..],
        &["run", "s.toml", "-o", "D", "-q"][..],
        &["run", "--resume", "D", "-q"][..],
    ] {
        let o = icedem(args, d);
        let t = text(&o);
        if a.try_wait().unwrap().is_some() {
            break; // the run ended before this try: nothing held any more
        }
        assert_eq!(o.status.code(), Some(1), "{args:?}: {t}");
        assert!(
            t.contains(&holder) && t.contains(" s ago)"),
            "{args:?}: {t}"
        );
    }
    let status = a.wait().unwrap();
    assert!(status.success(), "the holder was not disturbed");
    // The folder is the holder's run, whole: its summary's rows are its CSV's.
    let summary = std::fs::read_to_string(d.join("D/summary.json")).unwrap();
    assert!(summary.contains("\"finished\""), "{summary}");
    let csv = std::fs::read_to_string(d.join("D/ice_force.csv")).unwrap();
    let last: f64 = csv
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!(
        (last - 0.12).abs() < 1e-4,
        "the run's own 0.12 s, not 0.003: {last}"
    );
    assert!(!d.join("D/run.lock").exists(), "the lock goes with the run");
    assert!(!d.join("D/checkpoint.bin").exists());
}

#[test]
fn a_killed_runs_lock_does_not_block_its_resume() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), small_cone()).unwrap();
    let mut a = spawn(d, &["run", "s.toml", "-o", "K", "-q", "--threads", "1"]);
    assert!(wait_for(&d.join("K/checkpoint.bin")), "a first checkpoint");
    let _ = Command::new("kill")
        .args(["-KILL", &a.id().to_string()])
        .status();
    let _ = a.wait();
    if std::fs::read_to_string(d.join("K/summary.json")).is_ok_and(|s| s.contains("finished")) {
        return; // finished before the kill
    }
    assert!(d.join("K/run.lock").exists(), "SIGKILL leaves the file");
    let o = icedem(&["run", "--resume", "K", "-q"], d);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!d.join("K/run.lock").exists());
}

#[test]
fn overwrite_removes_only_the_runs_files_and_a_foreign_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), small_cone()).unwrap();
    // The folder U: the user's files beside a one-line ice_force.csv and summary.json.
    let u = d.join("U");
    std::fs::create_dir_all(u.join("plots")).unwrap();
    std::fs::create_dir_all(u.join("frames")).unwrap();
    for (f, t) in [
        ("notes.txt", "mine"),
        ("plots/my.png", "mine"),
        ("frames/mine.txt", "mine"),
        ("ice_force.csv", "time_s,fx_N\n"),
        ("summary.json", "{}"),
    ] {
        std::fs::write(u.join(f), t).unwrap();
    }
    let before = files(&u);
    let args = ["run", "s.toml", "-o", "U", "--duration", "0.004", "-q"];
    let o = icedem(&[&args[..], &["--overwrite"]].concat(), d);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("frames/mine.txt, plots/my.png") && t.contains("nothing was removed"),
        "{t}"
    );
    assert_eq!(files(&u), before, "nothing touched");
    // Moved out, the overwrite goes ahead and keeps notes.txt.
    std::fs::remove_file(u.join("plots/my.png")).unwrap();
    std::fs::remove_file(u.join("frames/mine.txt")).unwrap();
    let o = icedem(&[&args[..], &["--overwrite"]].concat(), d);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(u.join("notes.txt")).unwrap(),
        "mine"
    );
    // A second overwrite removes every file of the first (all in its manifest).
    std::fs::write(u.join("plots/later.png"), "mine").unwrap();
    let o = icedem(&[&args[..], &["--overwrite"]].concat(), d);
    assert!(text(&o).contains("plots/later.png"), "{}", text(&o));
    std::fs::remove_file(u.join("plots/later.png")).unwrap();
    let o = icedem(&[&args[..], &["--overwrite"]].concat(), d);
    assert!(o.status.success(), "{}", text(&o));

    // `-o /`: a folder of other things is refused, and nothing is written into it.
    let home = d.join("home");
    std::fs::create_dir_all(home.join("etc")).unwrap();
    std::fs::write(home.join("bashrc"), "x").unwrap();
    let before = files(&home);
    let o = icedem(
        &["run", "s.toml", "-o", "home", "--duration", "0.004", "-q"],
        d,
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("holds 2 entries and no IceDEM run (bashrc, etc)") && t.contains("--overwrite"),
        "{t}"
    );
    assert_eq!(files(&home), before);
    assert_eq!(std::fs::read_dir(&home).unwrap().count(), 2);
    // A new subfolder of it is fine; --overwrite writes beside the user's files.
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            "home/run1",
            "--duration",
            "0.004",
            "-q",
        ],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            "home",
            "--duration",
            "0.004",
            "-q",
            "--overwrite",
        ],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(home.join("bashrc").is_file() && home.join("etc").is_dir());
    assert!(home.join("run1/summary.json").is_file());
}

#[test]
fn resume_rewrites_a_deleted_resolved_scenario_and_refuses_an_edited_one() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), small_cone()).unwrap();
    let mut a = spawn(d, &["run", "s.toml", "-o", "R", "-q", "--threads", "1"]);
    assert!(wait_for(&d.join("R/checkpoint.bin")));
    std::thread::sleep(Duration::from_millis(300));
    let _ = Command::new("kill")
        .args(["-INT", &a.id().to_string()])
        .status();
    if a.wait().unwrap().code() != Some(130) {
        return; // finished before the signal
    }
    let resolved = d.join("R/scenario.resolved.toml");
    let original = std::fs::read_to_string(&resolved).unwrap();
    assert!(
        original.contains("thickness = 0.25"),
        "the template's thickness"
    );
    std::fs::write(
        &resolved,
        original.replace("thickness = 0.25", "thickness = 0.5"),
    )
    .unwrap();
    let o = icedem(&["run", "--resume", "R", "-q"], d);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(
        t.contains("scenario.resolved.toml differs from the scenario the run started with (first difference at line"),
        "{t}"
    );
    std::fs::remove_file(&resolved).unwrap();
    let o = icedem(&["run", "--resume", "R", "-q"], d);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(&resolved).unwrap(), original);
}

#[test]
fn a_checkpoint_that_is_not_a_file_is_named_for_what_it_is() {
    // Before: "F holds no checkpoint.bin" for a folder and a FIFO alike.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("s.toml"), small_cone()).unwrap();
    let o = icedem(
        &["run", "s.toml", "-o", "F", "--duration", "0.004", "-q"],
        d,
    );
    assert!(o.status.success(), "{}", text(&o));
    std::fs::write(d.join("F/summary.json"), "{\"status\": \"stopped\"}").unwrap();
    std::fs::create_dir(d.join("F/checkpoint.bin")).unwrap();
    let t = text(&icedem(&["run", "--resume", "F", "-q"], d));
    assert!(
        t.contains("F/checkpoint.bin is a folder, not a regular file"),
        "{t}"
    );
    std::fs::remove_dir(d.join("F/checkpoint.bin")).unwrap();
    let made = Command::new("mkfifo")
        .arg(d.join("F/checkpoint.bin"))
        .status()
        .is_ok_and(|s| s.success());
    if made {
        let t = text(&icedem(&["run", "--resume", "F", "-q"], d));
        assert!(
            t.contains("F/checkpoint.bin is a FIFO (named pipe), not a regular file"),
            "{t}"
        );
    }
    std::fs::remove_file(d.join("F/checkpoint.bin")).unwrap();
    let t = text(&icedem(&["run", "--resume", "F", "-q"], d));
    assert!(t.contains("F holds no checkpoint.bin"), "{t}");
    // `--resume` of a file, not a folder.
    let t = text(&icedem(&["run", "--resume", "s.toml", "-q"], d));
    assert!(t.contains("s.toml is a file, not a folder"), "{t}");
}
