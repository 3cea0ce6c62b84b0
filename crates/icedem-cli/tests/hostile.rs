//! The hostile-input harness (issue 22): damaged results folders, files that are not files,
//! values no run can write, concurrent processes in one folder and flags at their extremes,
//! each run through the built binary and sorted into an outcome:
//!
//! | outcome | what it means |
//! |---|---|
//! | clear error | exit 1 (2 for a flag refused by the argument parser), a line of stderr starting `error: ` (after any warnings), no line longer than [`LONGEST_LINE`] |
//! | accepted | exit 0 where that is right (a case says whether it may be) |
//! | panic | exit 101 or "panicked" on stderr |
//! | abort | killed by a signal (SIGABRT from a failed allocation, SIGSEGV) |
//! | hang | still running after [`PATIENCE`] (killed) |
//! | garbage | exit 0 on input that must be refused, an unclear error, or an error line past [`LONGEST_LINE`] |
//! | data lost | a file the case marked as the user's changed or vanished |
//!
//! The last five must stay at zero. The default campaign takes a minute or two in a debug
//! build; `HOSTILE_VERBOSE=1` prints every case's outcome and first stderr line
//! (`cargo test --test hostile -- --nocapture`).
//!
//! Classes: concurrency (two processes in one folder, a resume racing an overwrite), folder
//! contents (the user's files among ours, a foreign folder, a path that is a file), file types
//! (a FIFO, a folder, a link to `/dev/zero`, an empty file in the place of every file a reader
//! opens: the mesh, frames.bin, frames.idx, ANIMATION_3D.DAT, ice_force.csv, summary.json,
//! checkpoint.bin, scenario.resolved.toml, the scenario itself), value sanity (NaN, negative
//! and decreasing values in ANIMATION_3D.DAT, another run's frame store, a NaN in a CSV) and
//! flags (non-finite and denormal numbers), and random damage (cuts, flipped bits, garbage
//! lines) to every file `plot` and `render` read.

use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
mod common;

use common::{icedem, small_cone, text};

/// A case still running after this is a hang.
const PATIENCE: Duration = Duration::from_secs(40);
/// An error line longer than this is garbage (a quoted file, not a message) [bytes].
const LONGEST_LINE: usize = 2000;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Outcome {
    ClearError,
    Accepted,
    Panic,
    Abort,
    Hang,
    Garbage,
    DataLost,
}

/// What a case may end in besides a clear error.
#[derive(Debug, Clone, Copy, PartialEq)]
enum May {
    /// Only a clear error is right (the input cannot be used).
    Refuse,
    /// A clear error or success are both right (a warning suffices).
    Either,
    /// Success is the right answer.
    Succeed,
}

struct Case {
    class: &'static str,
    name: String,
    args: Vec<String>,
    may: May,
    /// Files (relative to the case folder) that must be unchanged afterwards.
    precious: Vec<String>,
}

struct Tally {
    counts: BTreeMap<(&'static str, Outcome), usize>,
    bad: Vec<String>,
    verbose: bool,
}

impl Tally {
    fn add(&mut self, case: &Case, outcome: Outcome, detail: &str) {
        *self.counts.entry((case.class, outcome)).or_default() += 1;
        let line = format!(
            "{:<12} {:<58} {:?}: {}",
            case.class,
            case.name,
            outcome,
            detail.lines().next().unwrap_or("")
        );
        if outcome >= Outcome::Panic || (outcome == Outcome::Accepted && case.may == May::Refuse) {
            self.bad.push(format!("{line}\n{detail}"));
        }
        if self.verbose {
            eprintln!("{line}");
        }
    }
}

/// Runs the binary in `dir` with `args`, killing it after [`PATIENCE`].
fn run_bounded(dir: &Path, args: &[String]) -> (Option<i32>, Option<i32>, String, bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(args)
        .current_dir(dir)
        .env_remove("XDG_RUNTIME_DIR")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut err = child.stderr.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break Some(s);
        }
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stderr = String::from_utf8_lossy(&reader.join().unwrap_or_default()).into_owned();
    match status {
        None => (None, None, stderr, true),
        Some(s) => {
            #[cfg(unix)]
            let signal = std::os::unix::process::ExitStatusExt::signal(&s);
            #[cfg(not(unix))]
            let signal = None;
            (s.code(), signal, stderr, false)
        }
    }
}

/// The bytes of every precious file (None: absent).
fn snapshot(dir: &Path, precious: &[String]) -> Vec<Option<Vec<u8>>> {
    precious
        .iter()
        .map(|p| std::fs::read(dir.join(p)).ok())
        .collect()
}

fn classify(case: &Case, dir: &Path, tally: &mut Tally) {
    let before = snapshot(dir, &case.precious);
    let (code, signal, stderr, hung) = run_bounded(dir, &case.args);
    let after = snapshot(dir, &case.precious);
    let longest = stderr.lines().map(str::len).max().unwrap_or(0);
    let short = |s: &str| s.chars().take(400).collect::<String>();
    let outcome = if before != after {
        Outcome::DataLost
    } else if hung {
        Outcome::Hang
    } else if code == Some(101) || stderr.contains("panicked") {
        Outcome::Panic
    } else if signal.is_some() {
        Outcome::Abort
    } else if longest > LONGEST_LINE {
        Outcome::Garbage
    } else if code == Some(0) {
        if case.may == May::Refuse || stderr.contains("NaN") {
            Outcome::Garbage
        } else {
            Outcome::Accepted
        }
    } else if matches!(code, Some(1) | Some(2))
        && stderr.lines().any(|l| l.starts_with("error: "))
        && case.may != May::Succeed
    {
        // 2: clap's usage errors (a flag's value refused before anything runs).
        Outcome::ClearError
    } else {
        Outcome::Garbage
    };
    tally.add(
        case,
        outcome,
        &format!("exit {code:?} signal {signal:?}: {}", short(&stderr)),
    );
}

/// A finished run of the small cone (0.02 s, three frames) in `dir/name`.
fn base_run(dir: &Path, name: &str, duration: &str) {
    let o = icedem(
        &[
            "run",
            "s.toml",
            "-o",
            name,
            "--duration",
            duration,
            "-q",
            "--threads",
            "1",
        ],
        dir,
    );
    assert!(o.status.success(), "{}", text(&o));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// A mesh case: its name, file name, length [bytes], binary STL count, extra flags.
type BigMesh = (
    &'static str,
    &'static str,
    u64,
    Option<u32>,
    &'static [&'static str],
);

/// Starts `run s.toml -o OUT` in `dir` and waits (at most [`PATIENCE`]) until `OUT/file`
/// exists: the run is under way.
fn run_until(dir: &Path, out: &str, file: &str) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(["run", "s.toml", "-o", out, "-q", "--threads", "1"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !dir.join(out).join(file).exists() && start.elapsed() < PATIENCE {
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// A change to a file's text.
type Edit = Box<dyn Fn(&str) -> String>;

/// What may stand in the place of a file.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Fifo,
    Folder,
    DevZero,
    Empty,
}

fn plant(path: &Path, kind: Kind) {
    let _ = std::fs::remove_file(path);
    let _ = std::fs::remove_dir_all(path);
    match kind {
        Kind::Fifo => {
            let ok = Command::new("mkfifo")
                .arg(path)
                .status()
                .is_ok_and(|s| s.success());
            assert!(ok, "mkfifo {}", path.display());
        }
        Kind::Folder => std::fs::create_dir_all(path).unwrap(),
        Kind::DevZero => {
            #[cfg(unix)]
            std::os::unix::fs::symlink("/dev/zero", path).unwrap();
        }
        Kind::Empty => std::fs::write(path, "").unwrap(),
    }
}

/// Rewrites `ANIMATION_3D.DAT` of `dir` with `edit` applied to its text.
fn edit_dat(dir: &Path, edit: impl Fn(&str) -> String) {
    let p = dir.join("ANIMATION_3D.DAT");
    let t = std::fs::read_to_string(&p).unwrap();
    let new = edit(&t);
    assert_ne!(new, t, "the edit changed nothing");
    std::fs::write(&p, new).unwrap();
}

#[test]
fn hostile_inputs_end_in_clear_errors_or_right_answers() {
    let root = tempfile::tempdir().unwrap();
    let r = root.path();
    std::fs::write(r.join("s.toml"), small_cone()).unwrap();
    base_run(r, "base", "0.02");
    base_run(r, "other", "0.01");
    let gpu = icedem_render::headless::device().is_ok();
    let mut tally = Tally {
        counts: BTreeMap::new(),
        bad: Vec::new(),
        verbose: std::env::var_os("HOSTILE_VERBOSE").is_some(),
    };
    let mut n = 0usize;
    let mut fresh = |name: &str| -> PathBuf {
        n += 1;
        let d = r.join(format!("case{n:03}"));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(r.join("s.toml"), d.join("s.toml")).unwrap();
        let _ = name;
        d
    };

    // File types in the place of every file a reader opens.
    let kinds = [Kind::Fifo, Kind::Folder, Kind::DevZero, Kind::Empty];
    let readers: Vec<(&str, Vec<&str>, bool)> = vec![
        // (file in the results folder F, command, needs a GPU)
        ("frames.bin", vec!["render", "F", "-o", "p.png"], true),
        ("frames.idx", vec!["render", "F", "-o", "p.png"], true),
        (
            "ANIMATION_3D.DAT",
            vec!["render", "F/ANIMATION_3D.DAT", "-o", "p.png"],
            true,
        ),
        ("ice_force.csv", vec!["plot", "F"], false),
        ("summary.json", vec!["plot", "F"], false),
        ("bonds.csv", vec!["plot", "F"], false),
    ];
    for (file, cmd, needs_gpu) in &readers {
        if *needs_gpu && !gpu {
            continue;
        }
        for kind in kinds {
            let d = fresh(file);
            copy_dir(&r.join("base"), &d.join("F"));
            plant(&d.join("F").join(file), kind);
            let may = if *file == "summary.json" || *file == "bonds.csv" {
                May::Either
            } else {
                May::Refuse
            };
            let case = Case {
                class: "file types",
                name: format!("{} as {kind:?}: {}", file, cmd.join(" ")),
                args: strings(cmd),
                may,
                precious: vec!["s.toml".into()],
            };
            classify(&case, &d, &mut tally);
        }
    }
    // The mesh and the scenario itself.
    for kind in kinds {
        let d = fresh("mesh");
        plant(&d.join("m.stl"), kind);
        let template = Path::new(env!("CARGO_MANIFEST_DIR")).join("../icedem/templates/mesh.toml");
        let t = std::fs::read_to_string(template).unwrap();
        let t = t.replacen(
            "file = \"../meshes/cylinder_r0.6_h5.stl\"",
            "file = \"m.stl\"",
            1,
        );
        assert!(t.contains("file = \"m.stl\""));
        std::fs::write(d.join("mesh.toml"), t).unwrap();
        classify(
            &Case {
                class: "file types",
                name: format!("mesh as {kind:?}: check"),
                args: strings(&["check", "mesh.toml"]),
                may: May::Refuse,
                precious: vec![],
            },
            &d,
            &mut tally,
        );
        let d = fresh("scenario");
        plant(&d.join("x.toml"), kind);
        classify(
            &Case {
                class: "file types",
                name: format!("scenario as {kind:?}: check"),
                args: strings(&["check", "x.toml"]),
                may: May::Refuse,
                precious: vec![],
            },
            &d,
            &mut tally,
        );
    }
    // Mesh files too large to read, or not text: sparse files, so no disk is used.
    let big: [BigMesh; 3] = [
        (
            "100 MB of NUL bytes as an OBJ",
            "m.obj",
            100 << 20,
            None,
            &[],
        ),
        (
            "100 MB of NUL bytes as an ASCII-named STL",
            "m.stl",
            100 << 20,
            None,
            &[],
        ),
        (
            "a binary STL of 6,000,000 triangles (300 MB), --max-memory 1G",
            "m.stl",
            84 + 50 * 6_000_000,
            Some(6_000_000),
            &["--max-memory", "1G"],
        ),
    ];
    for (name, file, len, count, extra) in big {
        let d = fresh("big mesh");
        let path = d.join(file);
        let f = std::fs::File::create(&path).unwrap();
        f.set_len(len).unwrap();
        if let Some(n) = count {
            use std::io::{Seek, SeekFrom, Write};
            let mut f = f;
            f.seek(SeekFrom::Start(80)).unwrap();
            f.write_all(&n.to_le_bytes()).unwrap();
        }
        let template = Path::new(env!("CARGO_MANIFEST_DIR")).join("../icedem/templates/mesh.toml");
        let t = std::fs::read_to_string(template).unwrap().replacen(
            "file = \"../meshes/cylinder_r0.6_h5.stl\"",
            &format!("file = \"{file}\""),
            1,
        );
        std::fs::write(d.join("mesh.toml"), t).unwrap();
        let mut args = strings(&["check", "mesh.toml"]);
        args.extend(extra.iter().map(|a| a.to_string()));
        classify(
            &Case {
                class: "file types",
                name: format!("{name}: check"),
                args,
                may: May::Refuse,
                precious: vec![],
            },
            &d,
            &mut tally,
        );
    }

    // The checkpoint of a stopped run, and the folder given to --resume, render and plot.
    for kind in kinds {
        let d = fresh("checkpoint");
        copy_dir(&r.join("base"), &d.join("F"));
        std::fs::write(d.join("F/summary.json"), "{\"status\": \"stopped\"}").unwrap();
        plant(&d.join("F/checkpoint.bin"), kind);
        classify(
            &Case {
                class: "file types",
                name: format!("checkpoint.bin as {kind:?}: run --resume"),
                args: strings(&["run", "--resume", "F", "-q"]),
                may: May::Refuse,
                precious: vec!["F/ice_force.csv".into(), "F/scenario.resolved.toml".into()],
            },
            &d,
            &mut tally,
        );
        let d = fresh("folder arg");
        plant(&d.join("F"), kind);
        let mut cmds = vec![vec!["run", "--resume", "F", "-q"], vec!["plot", "F"]];
        if gpu {
            cmds.push(vec!["render", "F", "-o", "p.png"]);
        }
        for cmd in cmds {
            classify(
                &Case {
                    class: "file types",
                    name: format!("results folder as {kind:?}: {}", cmd[0]),
                    args: strings(&cmd),
                    may: May::Refuse,
                    precious: vec![],
                },
                &d,
                &mut tally,
            );
        }
    }
    // A plain file where a results folder is expected.
    if gpu {
        let d = fresh("afile");
        std::fs::write(d.join("afile"), "hello").unwrap();
        classify(
            &Case {
                class: "file types",
                name: "a plain file: render".into(),
                args: strings(&["render", "afile", "-o", "p.png"]),
                may: May::Refuse,
                precious: vec!["afile".into()],
            },
            &d,
            &mut tally,
        );
    }

    // Folder contents: the user's files among ours, foreign folders, a file as the folder.
    let user_files = [
        "notes.txt",
        "plots/my.png",
        "frames/mine.txt",
        "frames/deep/x.txt",
    ];
    for (k, planted) in user_files.iter().enumerate() {
        let d = fresh("contents");
        copy_dir(&r.join("base"), &d.join("U"));
        let p = d.join("U").join(planted);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, "mine").unwrap();
        classify(
            &Case {
                class: "folder",
                name: format!("--overwrite with the user's {planted}"),
                args: strings(&[
                    "run",
                    "s.toml",
                    "-o",
                    "U",
                    "--duration",
                    "0.004",
                    "-q",
                    "--overwrite",
                ]),
                // notes.txt at the top is left beside the new run; a file in our subfolders
                // is refused.
                may: if k == 0 { May::Succeed } else { May::Refuse },
                precious: vec![format!("U/{planted}")],
            },
            &d,
            &mut tally,
        );
    }
    {
        // A link in our subfolder to a file of the user's: neither may be removed.
        let d = fresh("link");
        copy_dir(&r.join("base"), &d.join("U"));
        std::fs::write(d.join("precious.txt"), "mine").unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(d.join("precious.txt"), d.join("U/plots/link.png")).unwrap();
        classify(
            &Case {
                class: "folder",
                name: "--overwrite with a link to the user's file in plots/".into(),
                args: strings(&[
                    "run",
                    "s.toml",
                    "-o",
                    "U",
                    "--duration",
                    "0.004",
                    "-q",
                    "--overwrite",
                ]),
                may: May::Refuse,
                precious: vec!["precious.txt".into()],
            },
            &d,
            &mut tally,
        );
    }
    for (name, overwrite, may) in [
        ("a foreign folder", false, May::Refuse),
        ("a foreign folder, --overwrite", true, May::Succeed),
    ] {
        let d = fresh("foreign");
        std::fs::create_dir_all(d.join("home/etc")).unwrap();
        std::fs::write(d.join("home/bashrc"), "x").unwrap();
        let mut args = strings(&["run", "s.toml", "-o", "home", "--duration", "0.004", "-q"]);
        if overwrite {
            args.push("--overwrite".into());
        }
        classify(
            &Case {
                class: "folder",
                name: name.into(),
                args,
                may,
                precious: vec!["home/bashrc".into()],
            },
            &d,
            &mut tally,
        );
    }
    for (name, kind) in [("-o a file", Kind::Empty), ("-o a FIFO", Kind::Fifo)] {
        let d = fresh("not a folder");
        plant(&d.join("out"), kind);
        classify(
            &Case {
                class: "folder",
                name: name.into(),
                args: strings(&["run", "s.toml", "-o", "out", "--duration", "0.004", "-q"]),
                may: May::Refuse,
                precious: if matches!(kind, Kind::Empty) {
                    vec!["out".into()]
                } else {
                    vec![]
                },
            },
            &d,
            &mut tally,
        );
    }
    {
        // A resumed folder whose resolved scenario was edited, and one where it was removed.
        for (name, edit, may) in [
            (
                "resume with scenario.resolved.toml edited",
                true,
                May::Refuse,
            ),
            (
                "resume with scenario.resolved.toml deleted",
                false,
                May::Succeed,
            ),
        ] {
            let d = fresh("resume");
            let mut child = run_until(&d, "R", "checkpoint.bin");
            let _ = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status();
            if child.wait().unwrap().code() != Some(130) {
                continue; // finished first: nothing to resume
            }
            let p = d.join("R/scenario.resolved.toml");
            if edit {
                let t = std::fs::read_to_string(&p).unwrap();
                std::fs::write(&p, t.replacen("thickness = 0.25", "thickness = 0.5", 1)).unwrap();
            } else {
                std::fs::remove_file(&p).unwrap();
            }
            classify(
                &Case {
                    class: "folder",
                    name: name.into(),
                    args: strings(&["run", "--resume", "R", "-q"]),
                    may,
                    precious: vec![],
                },
                &d,
                &mut tally,
            );
            if !edit && !p.is_file() {
                tally.add(
                    &Case {
                        class: "folder",
                        name: name.into(),
                        args: vec![],
                        may,
                        precious: vec![],
                    },
                    Outcome::Garbage,
                    "the resumed run has no scenario.resolved.toml",
                );
            }
        }
    }

    // Value sanity of the readers.
    if gpu {
        let dat_edits: Vec<(&str, Edit)> = vec![
            (
                "ZONE T=\"nan\"",
                Box::new(|t: &str| {
                    let k = t.find("ZONE T=\"").unwrap() + 8;
                    let end = k + t[k..].find('"').unwrap();
                    format!("{}nan{}", &t[..k], &t[end..])
                }),
            ),
            (
                "a NaN coordinate",
                Box::new(|t: &str| nth_data_field(t, 1, "NaN")),
            ),
            (
                "diameter -5",
                Box::new(|t: &str| nth_data_field(t, 4, "-5")),
            ),
            (
                "zone times that decrease",
                Box::new(|t: &str| {
                    // The last zone's time set below the first's.
                    let k = t.rfind("ZONE T=\"").unwrap() + 8;
                    let end = k + t[k..].find('"').unwrap();
                    format!("{}-1{}", &t[..k], &t[end..])
                }),
            ),
        ];
        for (name, edit) in dat_edits {
            let d = fresh("dat");
            copy_dir(&r.join("base"), &d.join("F"));
            edit_dat(&d.join("F"), edit);
            classify(
                &Case {
                    class: "values",
                    name: format!("ANIMATION_3D.DAT with {name}: render"),
                    args: strings(&["render", "F/ANIMATION_3D.DAT", "-o", "p.png"]),
                    may: May::Refuse,
                    precious: vec![],
                },
                &d,
                &mut tally,
            );
        }
        // Another run's frame store in this folder.
        let d = fresh("swap");
        copy_dir(&r.join("base"), &d.join("F"));
        for f in ["frames.bin", "frames.idx"] {
            std::fs::copy(r.join("other").join(f), d.join("F").join(f)).unwrap();
        }
        classify(
            &Case {
                class: "values",
                name: "another run's frames.bin and frames.idx: render".into(),
                args: strings(&["render", "F", "-o", "p.png"]),
                may: May::Refuse,
                precious: vec![],
            },
            &d,
            &mut tally,
        );
    }
    {
        let d = fresh("csv");
        copy_dir(&r.join("base"), &d.join("F"));
        let p = d.join("F/ice_force.csv");
        let t = std::fs::read_to_string(&p).unwrap();
        let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
        lines[2] = lines[2].replacen(',', ",NaN,", 1);
        std::fs::write(&p, lines.join("\n") + "\n").unwrap();
        classify(
            &Case {
                class: "values",
                name: "ice_force.csv with a NaN (and a column too many): plot".into(),
                args: strings(&["plot", "F"]),
                may: May::Either,
                precious: vec![],
            },
            &d,
            &mut tally,
        );
    }

    // Random damage to every file a reader opens: cut short, bytes flipped, a line of
    // garbage appended. Files with a CRC must be refused when flipped; the others may read
    // (a flipped digit is still a number) but must never panic, hang or print NaN.
    // HOSTILE_CASES sets the mutations per file (default 3), HOSTILE_SEED the seed.
    let per_file: usize = std::env::var("HOSTILE_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let seed: u64 = std::env::var("HOSTILE_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(22);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut targets: Vec<(&str, Vec<&str>, bool)> = vec![
        ("ice_force.csv", vec!["plot", "F"], false),
        ("bonds.csv", vec!["plot", "F"], false),
        ("bond_breaks.csv", vec!["plot", "F"], false),
        ("crushing.csv", vec!["plot", "F"], false),
        ("summary.json", vec!["plot", "F"], false),
    ];
    if gpu {
        targets.push((
            "frames.bin",
            vec!["render", "F", "-o", "p.png", "--time", "0.02"],
            true,
        ));
        targets.push((
            "frames.idx",
            vec!["render", "F", "-o", "p.png", "--time", "0.02"],
            false,
        ));
        targets.push((
            "ANIMATION_3D.DAT",
            vec![
                "render",
                "F/ANIMATION_3D.DAT",
                "-o",
                "p.png",
                "--time",
                "0.02",
            ],
            false,
        ));
    }
    for (file, cmd, crc) in &targets {
        let original = std::fs::read(r.join("base").join(file)).unwrap();
        for k in 0..per_file {
            let mut bytes = original.clone();
            let how = match k % 3 {
                0 => {
                    let at = rng.random_range(0..bytes.len().max(1));
                    bytes.truncate(at);
                    format!("cut at byte {at}")
                }
                1 => {
                    let flips = rng.random_range(1..=8);
                    for _ in 0..flips {
                        let i = rng.random_range(0..bytes.len().max(1));
                        if let Some(b) = bytes.get_mut(i) {
                            *b ^= 1 << rng.random_range(0..8);
                        }
                    }
                    format!("{flips} bits flipped")
                }
                _ => {
                    bytes.extend_from_slice(b"\xff\xfe garbage,NaN,-inf,1e999\n");
                    "a garbage line appended".to_string()
                }
            };
            let d = fresh("mutation");
            copy_dir(&r.join("base"), &d.join("F"));
            std::fs::write(d.join("F").join(file), &bytes).unwrap();
            let may = if *crc && k % 3 == 1 {
                May::Refuse
            } else {
                May::Either
            };
            classify(
                &Case {
                    class: "mutations",
                    name: format!("{file}, {how}: {}", cmd[0]),
                    args: strings(cmd),
                    may,
                    precious: vec!["s.toml".into()],
                },
                &d,
                &mut tally,
            );
        }
    }

    // Flags at their extremes.
    let mut flag_cases: Vec<Vec<&str>> = vec![
        vec!["check", "s.toml", "--max-memory", "1e-320"],
        vec!["check", "s.toml", "--max-memory", "nan"],
        vec!["check", "s.toml", "--max-memory", "1e309G"],
        vec!["run", "s.toml", "-o", "o", "--duration", "nan"],
        vec!["run", "s.toml", "-o", "o", "--duration", "1e-320"],
        vec![
            "run",
            "s.toml",
            "-o",
            "o",
            "--threads",
            "99999999999999999999",
        ],
    ];
    if gpu {
        for v in ["nan", "inf", "-inf", "1e309", "-1"] {
            flag_cases.push(vec!["render", "base", "-o", "p.png", "--time", v]);
        }
        flag_cases.push(vec!["render", "base", "-o", "p.png", "--zoom", "nan"]);
        flag_cases.push(vec!["video", "base", "-o", "v.mp4", "--fps", "inf"]);
    }
    for args in flag_cases {
        let d = r.to_path_buf();
        classify(
            &Case {
                class: "flags",
                name: args.join(" "),
                args: strings(&args),
                // `check --max-memory 1e-320` may refuse the model or the flag: an error
                // either way; `--time -1` may mean the first frame.
                // `--duration 1e-320` runs one step (the shortest run there is).
                may: if args.contains(&"-1") || args.contains(&"1e-320") && args[0] == "run" {
                    May::Either
                } else {
                    May::Refuse
                },
                precious: vec!["base/ice_force.csv".into()],
            },
            &d,
            &mut tally,
        );
    }

    // Concurrency: two processes in one folder.
    for (name, second) in [
        (
            "a fresh run while another runs",
            vec!["run", "s.toml", "-o", "D", "-q"],
        ),
        (
            "--overwrite while another runs",
            vec![
                "run",
                "s.toml",
                "-o",
                "D",
                "--duration",
                "0.003",
                "--overwrite",
                "-q",
            ],
        ),
        (
            "--resume while the run runs",
            vec!["run", "--resume", "D", "-q"],
        ),
    ] {
        let d = fresh("concurrency");
        let mut a = run_until(&d, "D", "ice_force.csv.partial");
        let case = Case {
            class: "concurrency",
            name: name.into(),
            args: strings(&second),
            may: May::Refuse,
            precious: vec![],
        };
        let still_running = a.try_wait().unwrap().is_none();
        if still_running {
            classify(&case, &d, &mut tally);
        }
        let ok = a.wait().unwrap().success();
        // The first run must have finished undisturbed, its folder its own.
        let summary = std::fs::read_to_string(d.join("D/summary.json")).unwrap_or_default();
        let csv = std::fs::read_to_string(d.join("D/ice_force.csv")).unwrap_or_default();
        let last = csv
            .lines()
            .last()
            .and_then(|l| l.split(',').next())
            .and_then(|t| t.parse::<f64>().ok());
        let whole = ok
            && summary.contains("\"finished\"")
            && last.is_some_and(|t| (t - 0.12).abs() < 1e-4)
            && !d.join("D/checkpoint.bin").exists();
        if !whole {
            tally.add(
                &case,
                Outcome::DataLost,
                &format!("the first run's folder: exit ok {ok}, last row {last:?}, {summary}"),
            );
        }
    }

    // The table.
    let outcomes = [
        Outcome::ClearError,
        Outcome::Accepted,
        Outcome::Panic,
        Outcome::Abort,
        Outcome::Hang,
        Outcome::Garbage,
        Outcome::DataLost,
    ];
    let classes: Vec<&str> = {
        let mut c: Vec<&str> = tally.counts.keys().map(|(c, _)| *c).collect();
        c.dedup();
        c
    };
    eprintln!("class        tried  clear error  accepted  panic  abort  hang  garbage  data lost");
    let mut total = [0usize; 7];
    for c in &classes {
        let row: Vec<usize> = outcomes
            .iter()
            .map(|o| tally.counts.get(&(*c, *o)).copied().unwrap_or(0))
            .collect();
        for (t, v) in total.iter_mut().zip(&row) {
            *t += v;
        }
        eprintln!(
            "{c:<12} {:>5}  {:>11}  {:>8}  {:>5}  {:>5}  {:>4}  {:>7}  {:>9}",
            row.iter().sum::<usize>(),
            row[0],
            row[1],
            row[2],
            row[3],
            row[4],
            row[5],
            row[6]
        );
    }
    eprintln!(
        "{:<12} {:>5}  {:>11}  {:>8}  {:>5}  {:>5}  {:>4}  {:>7}  {:>9}",
        "all",
        total.iter().sum::<usize>(),
        total[0],
        total[1],
        total[2],
        total[3],
        total[4],
        total[5],
        total[6]
    );
    if !gpu {
        eprintln!("note: no GPU adapter: the render cases were left out");
    }
    assert!(
        tally.bad.is_empty(),
        "{} findings:\n{}",
        tally.bad.len(),
        tally.bad.join("\n\n")
    );
}

/// The DAT text with field `k` of the first data line after the first zone set to `value`.
fn nth_data_field(t: &str, k: usize, value: &str) -> String {
    let zone = t.find("ZONE T=").unwrap();
    let mut out = String::with_capacity(t.len());
    out.push_str(&t[..zone]);
    let mut done = false;
    let mut in_data = false;
    for line in t[zone..].split_inclusive('\n') {
        let first = line.split_whitespace().next().unwrap_or("");
        let numeric = first.parse::<f64>().is_ok();
        if !done && in_data && numeric {
            let mut fields: Vec<&str> = line.split_whitespace().collect();
            if fields.len() > k {
                fields[k] = value;
                out.push_str(&fields.join(" "));
                out.push('\n');
                done = true;
                continue;
            }
        }
        if line.starts_with("ZONE") {
            in_data = true;
        }
        out.push_str(line);
    }
    out
}
