//! Rule: a study submitted with `--executor slurm` runs on a real Slurm (a job array, one
//! task per point, each an `icedem run`), `study status` follows it and `study collect`
//! gathers it; never a mock of sbatch. Skips, saying why, without a Slurm cluster, unless
//! ICEDEM_REQUIRE_SLURM=1 (which .ci/run sets after .ci/slurm.sh brought one up).

mod common;

use common::{icedem, text};
use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

/// Why Slurm cannot be used here, if it cannot.
fn no_slurm() -> Option<String> {
    let answers = |cmd: &str, args: &[&str]| {
        Command::new(cmd)
            .args(args)
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if !answers("sbatch", &["--version"]) {
        return Some("sbatch is not on PATH".into());
    }
    if !answers("sinfo", &["-h"]) {
        return Some("sinfo gets no answer from a Slurm controller".into());
    }
    None
}

#[test]
fn a_two_point_study_runs_as_a_slurm_job_array_and_collects() {
    if let Some(why) = no_slurm() {
        if std::env::var("ICEDEM_REQUIRE_SLURM").is_ok_and(|v| v == "1") {
            panic!("ICEDEM_REQUIRE_SLURM=1 but {why} (run `. .ci/slurm.sh` first)");
        }
        eprintln!("skipped: {why} (`. .ci/slurm.sh` starts a one-node Slurm; ICEDEM_REQUIRE_SLURM=1 makes this a failure)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let base =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../icedem/templates/level-cylinder.toml");
    std::fs::copy(base, dir.path().join("base.toml")).unwrap();
    std::fs::write(
        dir.path().join("study.toml"),
        "title = \"slurm test\"\nbase = \"base.toml\"\n[set]\n\"ice.level.length\" = 0.75\n\"ice.level.width\" = 1.0\n\
         \"ice.level.position\" = [-1.4, -0.5]\n\"run.duration\" = 0.01\n\"run.output_interval\" = 0.001\n\"run.frame_interval\" = 0.01\n\
         [grid]\n\"structure.radius\" = [0.2, 0.3]\n",
    )
    .unwrap();
    let o = icedem(
        &[
            "study",
            "run",
            "study.toml",
            "-o",
            "out",
            "--executor",
            "slurm",
            "--cpus-per-task",
            "1",
            "--time",
            "10:00",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("submitted job array "), "{t}");
    let start = Instant::now();
    let status = loop {
        let s = text(&icedem(&["study", "status", "out"], dir.path()));
        if s.contains("2 points: 2 finished") || s.contains("failed") {
            break s;
        }
        if start.elapsed() > Duration::from_secs(180) {
            let logs: Vec<String> = std::fs::read_dir(dir.path().join("out/logs"))
                .map(|d| {
                    d.flatten()
                        .map(|e| {
                            format!(
                                "--- {}\n{}",
                                e.path().display(),
                                std::fs::read_to_string(e.path()).unwrap_or_default()
                            )
                        })
                        .collect()
                })
                .unwrap_or_default();
            let q = Command::new("squeue")
                .output()
                .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
                .unwrap_or_default();
            panic!(
                "the array did not finish in 180 s:\n{s}\nsqueue:\n{q}\n{}",
                logs.join("\n")
            );
        }
        std::thread::sleep(Duration::from_millis(500));
    };
    assert!(status.contains("2 points: 2 finished"), "{status}");
    let o = icedem(&["study", "collect", "out"], dir.path());
    assert!(o.status.success(), "{}", text(&o));
    let csv = std::fs::read_to_string(dir.path().join("out/study.csv")).unwrap();
    assert_eq!(
        csv.lines().filter(|l| l.contains(",finished,")).count(),
        2,
        "{csv}"
    );
    let log = std::fs::read_to_string(dir.path().join("out/logs/0001.log")).unwrap();
    assert!(log.contains("point 0001: task "), "{log}");
}
