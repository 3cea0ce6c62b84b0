//! Rule: `icedem study` validates every point with located errors naming the point and the
//! key, runs the points as ordinary results folders N at a time, records a failed point and
//! goes on, stops every point cleanly on Ctrl-C and resumes, and collects one table and a
//! report with plots.

mod common;

use common::{icedem, text};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The level-cylinder template, the base of these studies.
fn base_text() -> String {
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../icedem/templates/level-cylinder.toml");
    std::fs::read_to_string(p).unwrap()
}

/// A small sheet (its front at x = -0.65 m) clear of a cylinder of radius 0.5 m (the base's) or less, `duration` of simulated
/// time: the fixed keys of the studies below.
fn set(duration: f64) -> String {
    format!(
        "[set]\n\"ice.level.length\" = 0.75\n\"ice.level.width\" = 1.0\n\"ice.level.position\" = [-1.4, -0.5]\n\
         \"run.duration\" = {duration}\n\"run.output_interval\" = 0.001\n\"run.frame_interval\" = {duration}\n"
    )
}

/// A folder with `base.toml` and `study.toml` (`body` after the base line).
fn study(body: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), base_text()).unwrap();
    let file = dir.path().join("study.toml");
    std::fs::write(
        &file,
        format!("version = 1\ntitle = \"test\"\nbase = \"base.toml\"\n{body}"),
    )
    .unwrap();
    (dir, file)
}

fn grid(duration: f64, grid: &str) -> String {
    format!("{}[grid]\n{grid}", set(duration))
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn check_prints_points_particle_steps_and_the_estimate() {
    let (dir, _) = study(&grid(
        0.01,
        "\"ice.level.thickness\" = [0.25, 0.375]\n\"structure.radius\" = [0.2, 0.3]\n",
    ));
    let o = icedem(&["study", "check", "study.toml", "--jobs", "2"], dir.path());
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("a grid of 4 points over ice.level.thickness, structure.radius"),
        "{t}"
    );
    assert!(
        t.contains("0003   ice.level.thickness = 0.375, structure.radius = 0.3"),
        "{t}"
    );
    assert!(
        t.contains("total: 4 points,") && t.contains("particle-steps"),
        "{t}"
    );
    assert!(t.contains("estimated wall time, local, 2 at a time"), "{t}");
    let o = icedem(
        &[
            "study",
            "check",
            "study.toml",
            "--executor",
            "slurm",
            "--cpus-per-task",
            "1",
        ],
        dir.path(),
    );
    assert!(
        text(&o).contains("estimated wall time, slurm"),
        "{}",
        text(&o)
    );
}

#[test]
fn bad_points_and_keys_get_located_errors_naming_the_point() {
    let (dir, _) = study(&format!(
        "{}\"ice.level.velocity\" = [0.5, 0.0, 0.0]\n[grid]\n\"ice.level.thickness\" = [0.25, -0.1]\n\"structure.radiuss\" = [0.3]\n",
        set(0.01)
    ));
    let o = icedem(&["study", "check", "study.toml"], dir.path());
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    // The point's value, at its line in the study file, naming the point.
    assert!(
        t.contains("error: point 0001 (ice.level.thickness = -0.1, structure.radiuss = 0.3): ice.level.thickness = -0.1 must be > 0 [m]\n  --> "),
        "{t}"
    );
    assert!(t.contains("study.toml:13:25"), "{t}");
    // A misspelt key: said once for every point, at its line.
    assert!(
        t.contains("structure.radiuss") && t.contains("study.toml:14:23"),
        "{t}"
    );
    assert!(!t.contains("panicked"), "{t}");

    // The study file's own mistakes, all at once.
    let (dir, _) = study(
        "[grid]\nzip = true\n\"ice.level.thickness\" = [0.2, 0.3]\n\"structure.radius\" = [0.3]\n[monte_carlo]\nsamples = 0\n",
    );
    let t = text(&icedem(&["study", "check", "study.toml"], dir.path()));
    assert!(
        t.contains("cannot be combined with [grid]") && t.contains("study.toml:8:1"),
        "{t}"
    );
    let (dir, _) = study(
        "oops = 1\n[monte_carlo]\nsamples = 3\n\"ice.level.thickness\" = { distribution = \"gauss\", mean = 0.3 }\n\"structure.radius\" = { distribution = \"normal\", mean = 0.3, std = -1 }\n",
    );
    let t = text(&icedem(&["study", "check", "study.toml"], dir.path()));
    assert!(
        t.contains("error: oops = 1 is not a study key") && t.contains("study.toml:4:8"),
        "{t}"
    );
    assert!(t.contains("monte_carlo.ice.level.thickness.distribution = \"gauss\" must be one of normal, lognormal"), "{t}");
    assert!(
        t.contains("monte_carlo.structure.radius.std = -1 must be > 0"),
        "{t}"
    );
    let (dir, _) = study("[grid]\n\"ice.level.thickness\" = [0.2]\n");
    std::fs::remove_file(dir.path().join("base.toml")).unwrap();
    let t = text(&icedem(&["study", "check", "study.toml"], dir.path()));
    assert!(
        t.contains("error: base = \"base.toml\" cannot be read") && t.contains("study.toml:3:8"),
        "{t}"
    );
}

#[test]
fn a_grid_runs_as_results_folders_records_a_failure_and_collects() {
    // Paired lists: three points.
    let (dir, _) = study(&grid(0.01, "zip = true\n\"ice.level.thickness\" = [0.25, 0.25, 0.375]\n\"run.time_step_divisor\" = [50.0, 50.0, 60.0]\n\"structure.radius\" = [0.2, 0.3, 0.25]\n"));
    let o = icedem(
        &[
            "study",
            "run",
            "study.toml",
            "-o",
            "out",
            "--jobs",
            "2",
            "--threads-per-job",
            "1",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("study: 3 to run of 3, 2 at a time × 1 thread(s)"),
        "{t}"
    );
    assert!(t.contains("study: 3 of 3 done (0 failed)"), "{t}");
    let out = dir.path().join("out");
    for id in ["0000", "0001", "0002"] {
        let s = read(&out.join("runs").join(id).join("summary.json"));
        assert!(s.contains("\"status\": \"finished\""), "{s}");
        assert!(out.join("points").join(format!("{id}.toml")).is_file());
    }
    let csv = read(&out.join("study.csv"));
    let mut lines = csv.lines();
    let head = lines.next().unwrap();
    assert!(head.starts_with("id,ice.level.thickness,run.time_step_divisor,structure.radius,status,diagnosis,particles,steps,"), "{head}");
    assert!(
        head.contains("peak_fx_N,mean_fx_N,std_fx_N,peak_fy_N,peak_fz_N"),
        "{head}"
    );
    assert!(
        head.contains("iso_N,korzhavin_N,croasdale_N,ralston_N,peak_over_iso,mean_over_iso"),
        "{head}"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3, "{csv}");
    assert!(
        rows[0].starts_with("0000,0.25,50.0,0.2,finished,,"),
        "{csv}"
    );
    let report = read(&out.join("report.md"));
    assert!(
        report.contains(
            "![Ice load against ice.level.thickness](plots/load_vs_ice_level_thickness.png)"
        ),
        "{report}"
    );
    assert!(out.join("plots/load_vs_structure_radius.png").is_file());

    // Nothing is rerun on resume.
    let o = icedem(&["study", "run", "--resume", "out"], dir.path());
    assert!(text(&o).contains("study: 0 to run of 3"), "{}", text(&o));
    let o = icedem(&["study", "status", "out"], dir.path());
    assert!(text(&o).contains("3 points: 3 finished"), "{}", text(&o));
}

#[test]
fn a_failing_point_is_recorded_with_its_diagnosis_and_the_study_goes_on() {
    // Every point is validated before anything runs, so a point that fails is one whose run
    // fails: here its scenario is broken by hand after the study folder was written (as a
    // user editing points/<id>.toml would), and the study is then run with --resume.
    let (dir, _) = study(&grid(0.01, "\"ice.level.thickness\" = [0.2, 0.25]\n"));
    let o = icedem(
        &[
            "study",
            "run",
            "study.toml",
            "-o",
            "out",
            "--executor",
            "slurm",
            "--dry-run",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", text(&o));
    let point = dir.path().join("out/points/0001.toml");
    let broken = format!("{}\nbroken = [\n", read(&point));
    std::fs::write(&point, broken).unwrap();
    let o = icedem(
        &[
            "study",
            "run",
            "--resume",
            "out",
            "--jobs",
            "1",
            "--threads-per-job",
            "1",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert_eq!(o.status.code(), Some(1), "{t}");
    assert!(t.contains("point 0001 FAILED"), "{t}");
    assert!(t.contains("1 point of 2 failed"), "{t}");
    let csv = read(&dir.path().join("out/study.csv"));
    let failed = csv.lines().find(|l| l.starts_with("0001,")).unwrap();
    assert!(failed.contains(",failed,") && failed.len() > 20, "{csv}");
    assert!(
        csv.contains("TOML syntax"),
        "the diagnosis is the run's error: {csv}"
    );
    assert!(
        csv.lines()
            .any(|l| l.starts_with("0000,") && l.contains(",finished,")),
        "{csv}"
    );
    assert!(read(&dir.path().join("out/report.md")).contains("## Failed points"));
}

#[test]
fn ctrl_c_stops_every_point_with_a_checkpoint_and_resume_finishes_them() {
    let (dir, _) = study(&grid(0.5, "\"structure.radius\" = [0.2, 0.3]\n"));
    let child = Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args([
            "study",
            "run",
            "study.toml",
            "-o",
            "out",
            "--jobs",
            "2",
            "--threads-per-job",
            "1",
        ])
        .current_dir(dir.path())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until both points have stepped a little (their logs say "t = ").
    let start = Instant::now();
    let logs = [
        dir.path().join("out/logs/0000.log"),
        dir.path().join("out/logs/0001.log"),
    ];
    while !logs.iter().all(|l| l.is_file()) && start.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(1500));
    // SAFETY: kill(2) of the child we started.
    unsafe {
        libc_kill(child.id() as i32, 2);
    }
    let out = child.wait_with_output().unwrap();
    let t = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(130), "{t}");
    assert!(
        t.contains("continue with: icedem study run --resume"),
        "{t}"
    );
    for id in ["0000", "0001"] {
        let s = read(&dir.path().join("out/runs").join(id).join("summary.json"));
        assert!(s.contains("\"status\": \"stopped\""), "{id}: {s}");
    }
    let o = icedem(
        &[
            "study",
            "run",
            "--resume",
            "out",
            "--jobs",
            "2",
            "--threads-per-job",
            "1",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("study: 2 to run of 2"), "{t}");
    for id in ["0000", "0001"] {
        let log = read(&dir.path().join("out/logs").join(format!("{id}.log")));
        assert!(log.contains("resuming from t = "), "{id}: {log}");
        let s = read(&dir.path().join("out/runs").join(id).join("summary.json"));
        assert!(s.contains("\"status\": \"finished\""), "{id}: {s}");
    }
}

extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

#[test]
fn monte_carlo_points_are_drawn_reproducibly_within_bounds_and_the_templates_check() {
    let body = format!(
        "{}[monte_carlo]\nsamples = 5\nseed = 3\n\"ice.level.thickness\" = {{ distribution = \"truncated-normal\", mean = 0.25, std = 0.05, min = 0.2, max = 0.3 }}\n\"ice.level.velocity[0]\" = {{ distribution = \"weibull\", scale = 0.5, shape = 2, location = 0.2 }}\n",
        set(0.01)
    );
    let (dir, _) = study(&body);
    let a = text(&icedem(
        &["study", "check", "study.toml", "--jobs", "1"],
        dir.path(),
    ));
    let b = text(&icedem(
        &["study", "check", "study.toml", "--jobs", "1"],
        dir.path(),
    ));
    assert!(a.contains("a Monte Carlo sample of 5 points"), "{a}");
    let points = |t: &str| {
        t.lines()
            .filter(|l| l.contains("ice.level.thickness = "))
            .map(|l| l.split_whitespace().take(4).collect::<Vec<_>>().join(" "))
            .collect::<Vec<_>>()
    };
    assert_eq!(points(&a).len(), 5, "{a}");
    assert_eq!(points(&a), points(&b));
    for l in points(&a) {
        let h: f64 = l
            .split("thickness = ")
            .nth(1)
            .unwrap()
            .trim_end_matches(',')
            .parse()
            .unwrap();
        assert!((0.2..=0.3).contains(&h), "{l}");
    }
    // The templates: `icedem new` writes the study with its base, and every point checks.
    for name in ["study-cylinder-grid", "study-cone-mc"] {
        let d = tempfile::tempdir().unwrap();
        let o = icedem(&["new", name, "-o", "s/study.toml"], d.path());
        assert!(o.status.success(), "{}", text(&o));
        let o = icedem(&["study", "check", "s/study.toml", "--jobs", "2"], d.path());
        let t = text(&o);
        assert!(o.status.success(), "{name}: {t}");
        assert!(
            t.contains(if name == "study-cone-mc" {
                "of 20 points"
            } else {
                "a grid of 9 points"
            }),
            "{t}"
        );
        assert_aligned(&t);
    }
}

/// The points table of `study check` (the lines between the first and `total:`): every line
/// as long, each header's column starting where its cells start (left-aligned: the id and
/// values) or ending where they end (right-aligned: the numbers).
fn assert_aligned(t: &str) {
    let lines: Vec<&str> = t
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("point "))
        .take_while(|l| !l.starts_with("total:"))
        .collect();
    assert!(lines.len() > 2, "no points table in:\n{t}");
    let chars = |l: &str| l.chars().collect::<Vec<char>>();
    let header = chars(lines[0]);
    let at = |name: &str| {
        let h: String = header.iter().collect();
        h.find(name).map(|b| h[..b].chars().count()).unwrap()
    };
    let values = at("values");
    let particles_end = at("particles") + "particles".len();
    let work_end = header.len();
    for l in &lines[1..] {
        let c = chars(l);
        assert_eq!(c.len(), header.len(), "ragged line {l:?} in:\n{t}");
        assert!(
            c[values - 1] == ' ' && c[values] != ' ',
            "values of {l:?} not under the header in:\n{t}"
        );
        assert!(
            c[particles_end - 1].is_ascii_digit() && c[particles_end] == ' ',
            "particles of {l:?} not under the header in:\n{t}"
        );
        assert!(c[work_end - 1].is_ascii_digit(), "{l:?}");
    }
}

#[test]
fn the_study_file_has_a_schema() {
    let dir = tempfile::tempdir().unwrap();
    let o = icedem(&["schema", "--study"], dir.path());
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(t.contains("\"title\": \"IceDEM study file\""), "{t}");
    for key in [
        "\"monte_carlo\"",
        "\"exceedance_probability\"",
        "\"truncated-normal\"",
        "\"RawScenario\"",
    ] {
        assert!(t.contains(key), "{key} missing");
    }
    let help = text(&icedem(&["schema", "--help"], dir.path()));
    assert!(help.contains("--study"), "{help}");
}

#[test]
fn slurm_dry_run_writes_a_job_array_script() {
    let (dir, _) = study(&grid(0.01, "\"structure.radius\" = [0.2, 0.3]\n"));
    let o = icedem(
        &[
            "study",
            "run",
            "study.toml",
            "-o",
            "out",
            "--executor",
            "slurm",
            "--dry-run",
            "--partition",
            "short",
            "--time",
            "5:00",
            "--cpus-per-task",
            "2",
        ],
        dir.path(),
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let s = read(&dir.path().join("out/study.sbatch"));
    assert!(
        s.contains("#SBATCH --array=0-1\n#SBATCH --cpus-per-task=2\n"),
        "{s}"
    );
    assert!(
        s.contains("#SBATCH --partition=short\n#SBATCH --time=5:00\n"),
        "{s}"
    );
    assert!(s.contains("ids=(0000 0001)"), "{s}");
    assert!(!dir.path().join("out/runs/0000").exists());
    // A study folder is not overwritten.
    let o = icedem(&["study", "run", "study.toml", "-o", "out"], dir.path());
    assert!(text(&o).contains("exists and is not empty"), "{}", text(&o));
}
