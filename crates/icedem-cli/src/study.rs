//! `icedem study`: check, run, follow and collect a design-load study (docs/study.md).
//!
//! The local executor runs each point as a child process, `icedem run` of the point's
//! scenario (this same binary, `std::env::current_exe()`), N at a time with M threads each,
//! rather than as threads of this process. Why: a point is then exactly what a Slurm task
//! runs and what a user reruns by hand (one code path, one log per point); a point that
//! aborts, exhausts memory or is killed takes no other point with it; and each run keeps its
//! own signal handling: on Ctrl-C this process sends each child one SIGTERM (the children
//! run in their own process groups, so the terminal's SIGINT does not reach them twice,
//! which `icedem run` would take as "stop at once"), and each stops after its step with a
//! checkpoint, as `icedem run` does. The cost is a process start and a model build per
//! point (docs/performance.md measures it).

use crate::flags;
use anyhow::{bail, Context, Result};
use icedem::engine::timing::human;
use icedem::study::folder::{self, Manifest, PointEntry, PointStatus};
use icedem::study::slurm::{self, SlurmOptions};
use icedem::study::{self as st, PointScenario, Study, StudyError};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The study's errors have been printed (located, one per problem); exit with status 1.
#[derive(Debug)]
pub struct Reported;

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the study is invalid")
    }
}

impl std::error::Error for Reported {}

/// What `icedem study` was asked.
#[derive(clap::Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    command: StudyCommand,
}

#[derive(clap::Subcommand)]
enum StudyCommand {
    /// Validate every point of a study file and print the points, the total particle-steps
    /// and the estimated wall time for the executor.
    Check(CheckArgs),
    /// Run a study into DIR (each point an ordinary results folder DIR/runs/<id>/), on this
    /// machine or as a Slurm job array; `--resume DIR` continues a stopped study.
    Run(RunArgs),
    /// Where each point of a study folder stands (and its Slurm array's tasks).
    Status {
        /// Study folder written by `icedem study run`.
        dir: PathBuf,
    },
    /// Gather a study folder's points into DIR/study.csv and DIR/report.md with plots.
    Collect {
        /// Study folder written by `icedem study run`.
        dir: PathBuf,
    },
}

/// Where the points run.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Executor {
    /// Child processes on this machine, `--jobs` at a time.
    Local,
    /// A Slurm job array (sbatch), one task per point.
    Slurm,
}

/// How the points are spread over this machine or the cluster.
#[derive(clap::Args, Clone)]
struct ExecArgs {
    /// Where the points run.
    #[arg(long, value_enum, default_value = "local")]
    executor: Executor,
    /// Points run at once on this machine (default: the cores / --threads-per-job).
    #[arg(long, value_parser = flags::bench_threads)]
    jobs: Option<usize>,
    /// Worker threads of each point's run (default: the cores / --jobs, at least 1).
    #[arg(long, value_parser = flags::bench_threads)]
    threads_per_job: Option<usize>,
    /// Slurm: the partition (default: the cluster's).
    #[arg(long)]
    partition: Option<String>,
    /// Slurm: the time limit of each task (`30`, `2:00:00`, `1-00:00:00`).
    #[arg(long)]
    time: Option<String>,
    /// Slurm: CPUs of each task, also its run's threads (default: --threads-per-job, or 1).
    #[arg(long, value_parser = flags::bench_threads)]
    cpus_per_task: Option<usize>,
}

impl ExecArgs {
    /// (jobs, threads per job) within this machine's cores.
    fn budget(&self) -> (usize, usize) {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        match (self.jobs, self.threads_per_job) {
            (Some(n), Some(m)) => (n, m),
            (Some(n), None) => (n, (cores / n).max(1)),
            (None, Some(m)) => ((cores / m).max(1), m),
            (None, None) => (cores, 1),
        }
    }

    fn cpus(&self) -> usize {
        self.cpus_per_task.or(self.threads_per_job).unwrap_or(1)
    }
}

#[derive(clap::Args)]
struct CheckArgs {
    /// Study file (TOML).
    file: PathBuf,
    #[command(flatten)]
    exec: ExecArgs,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Study file (TOML); not with --resume.
    file: Option<PathBuf>,
    /// Study folder to write (refused if it exists and is not empty).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Continue the study in this folder: finished and failed points are not rerun, stopped
    /// ones resume from their checkpoints, the others start.
    #[arg(long, value_name = "DIR")]
    resume: Option<PathBuf>,
    #[command(flatten)]
    exec: ExecArgs,
    /// Slurm: write DIR/study.sbatch only, without submitting it.
    #[arg(long)]
    dry_run: bool,
    /// No progress lines.
    #[arg(short, long)]
    quiet: bool,
}

/// Runs `icedem study`.
pub fn command(args: StudyArgs) -> Result<()> {
    match args.command {
        StudyCommand::Check(a) => check(&a),
        StudyCommand::Run(a) => run(&a),
        StudyCommand::Status { dir } => status(&dir),
        StudyCommand::Collect { dir } => collect(&dir, false).map(|_| ()),
    }
}

/// The study and its points, or the located problems printed and [`Reported`].
fn load(file: &Path) -> Result<(Study, Vec<PointScenario>)> {
    let invalid = |e: StudyError| -> anyhow::Error {
        match e {
            StudyError::Invalid(_) => {
                eprintln!("{e}");
                Reported.into()
            }
            other => other.into(),
        }
    };
    let study = st::load(file).map_err(invalid)?;
    let points = st::points(&study).map_err(invalid)?;
    Ok((study, points))
}

/// One point's model size: particles and steps.
struct Size {
    particles: usize,
    steps: u64,
}

fn size(p: &PointScenario, file: &Path) -> Result<(Size, icedem::model::Model)> {
    let model = icedem::assemble::build(&p.scenario).with_context(|| {
        format!(
            "{}: point {} ({})",
            file.display(),
            p.point.id,
            p.point.describe()
        )
    })?;
    Ok((
        Size {
            particles: model.particles.len(),
            steps: model.steps,
        },
        model,
    ))
}

fn check(args: &CheckArgs) -> Result<()> {
    let (study, points) = load(&args.file)?;
    let keys = study.design.keys();
    println!(
        "{}: a {} of {} over {} (base {})",
        args.file.display(),
        if study.design.kind() == "grid" {
            "grid"
        } else {
            "Monte Carlo sample"
        },
        icedem::output::counted(points.len() as u64, "point", "points"),
        keys.join(", "),
        study.base.name
    );
    let mut sizes = Vec::new();
    let mut largest: Option<(u128, icedem::model::Model)> = None;
    for p in &points {
        let (s, model) = size(p, &args.file)?;
        let work = s.particles as u128 * s.steps as u128;
        if largest.as_ref().is_none_or(|(w, _)| work > *w) {
            largest = Some((work, model));
        }
        sizes.push(s);
    }
    print!("{}", points_table(&points, &sizes));
    let total: f64 = sizes
        .iter()
        .map(|s| s.particles as f64 * s.steps as f64)
        .sum();
    println!("total: {} points, {total:.3e} particle-steps", points.len());
    let (jobs, threads) = args.exec.budget();
    let threads = if args.exec.executor == Executor::Slurm {
        args.exec.cpus()
    } else {
        threads
    };
    let Some((_, model)) = largest else {
        return Ok(());
    };
    let mut sim = icedem::engine::backend::cpu(&model, threads)?;
    let timing = icedem::engine::timing::time_steps(sim.as_mut());
    // Each point's time from its particle-steps at the timed rate of the largest point.
    let per_ps = timing.per_step_s / timing.particles.max(1) as f64;
    let times: Vec<f64> = sizes
        .iter()
        .map(|s| per_ps * s.particles as f64 * s.steps as f64)
        .collect();
    let rate = format!(
        "{:.2e} particle-steps/s per point on {threads} thread(s), {} of the largest point",
        1.0 / per_ps,
        timing.method()
    );
    match args.exec.executor {
        Executor::Local => println!(
            "estimated wall time, local, {jobs} at a time × {threads} thread(s): {} ± {:.0} % ({rate}; without each point's start, model build and plots)",
            human(makespan(&times, jobs)),
            100.0 * timing.spread
        ),
        Executor::Slurm => println!(
            "estimated wall time, slurm, --cpus-per-task {threads}: {} per task at most, all {} tasks at once; {:.2} CPU-hours in all ({rate})",
            human(times.iter().copied().fold(0.0, f64::max)),
            times.len(),
            times.iter().sum::<f64>() * threads as f64 / 3600.0
        ),
    }
    Ok(())
}

/// The points as `study check` prints them: a line per point (its id, values, particles,
/// steps and particle-steps) under a header, each column as wide as its widest cell, the
/// numbers right-aligned.
fn points_table(points: &[PointScenario], sizes: &[Size]) -> String {
    let header = ["point", "values", "particles", "steps", "particle-steps"];
    let rows: Vec<[String; 5]> = points
        .iter()
        .zip(sizes)
        .map(|(p, s)| {
            [
                p.point.id.clone(),
                p.point.describe(),
                s.particles.to_string(),
                s.steps.to_string(),
                format!("{:.3e}", s.particles as f64 * s.steps as f64),
            ]
        })
        .collect();
    let mut width = header.map(|h| h.chars().count());
    for r in &rows {
        for (w, cell) in width.iter_mut().zip(r) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: [&str; 5]| {
        let [id, values, particles, steps, work] = cells;
        let [w0, w1, w2, w3, w4] = width;
        format!("  {id:<w0$}  {values:<w1$}  {particles:>w2$}  {steps:>w3$}  {work:>w4$}\n")
    };
    let mut out = line(header);
    for r in &rows {
        out.push_str(&line([
            r[0].as_str(),
            r[1].as_str(),
            r[2].as_str(),
            r[3].as_str(),
            r[4].as_str(),
        ]));
    }
    out
}

/// Wall time of `times` run `jobs` at a time, longest first, each on the first free slot.
fn makespan(times: &[f64], jobs: usize) -> f64 {
    let mut t: Vec<f64> = times.to_vec();
    t.sort_by(|a, b| b.total_cmp(a));
    let mut lanes = vec![0.0f64; jobs.max(1)];
    for x in t {
        if let Some(l) = lanes.iter_mut().min_by(|a, b| a.total_cmp(b)) {
            *l += x;
        }
    }
    lanes.into_iter().fold(0.0, f64::max)
}

fn run(args: &RunArgs) -> Result<()> {
    let dir = match (&args.file, &args.output, &args.resume) {
        (Some(file), Some(out), None) => prepare(file, out, args.exec.executor)?,
        (None, None, Some(dir)) => {
            Manifest::read(dir).map_err(anyhow::Error::msg)?;
            dir.clone()
        }
        (_, _, Some(_)) => {
            bail!("--resume DIR continues the study in DIR; it takes no study file or -o")
        }
        (None, _, None) => {
            bail!("give the study file: icedem study run FILE -o DIR (or --resume DIR)")
        }
        (Some(_), None, None) => bail!("give the study folder: icedem study run FILE -o DIR"),
    };
    let dir = std::path::absolute(&dir).unwrap_or(dir);
    match args.exec.executor {
        Executor::Local => run_local(&dir, &args.exec, args.quiet),
        Executor::Slurm => submit(&dir, &args.exec, args.dry_run),
    }
}

/// Validates the study, then writes the folder: the points' scenarios and the manifest.
fn prepare(file: &Path, out: &Path, executor: Executor) -> Result<PathBuf> {
    let (study, points) = load(file)?;
    if std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_some()) {
        bail!(
            "{} exists and is not empty: choose another folder, or continue its study with icedem study run --resume {}",
            out.display(),
            out.display()
        );
    }
    for sub in [folder::POINTS, folder::RUNS, folder::LOGS] {
        let d = out.join(sub);
        std::fs::create_dir_all(&d).with_context(|| format!("creating {}", d.display()))?;
    }
    let mut entries = Vec::new();
    for p in &points {
        let text = format!(
            "# Point {} of study {}: {}\n{}",
            p.point.id,
            file.display(),
            p.point.describe(),
            icedem::scenario::resolved_toml(&p.scenario)
        );
        let (size, _) = size(p, file)?;
        let path = folder::scenario_path(out, &p.point.id);
        icedem::output::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
        entries.push(PointEntry {
            id: p.point.id.clone(),
            values: p
                .point
                .values
                .iter()
                .map(|(_, v)| st::value_text(v))
                .collect(),
            particles: size.particles,
            steps: size.steps,
        });
    }
    let manifest = Manifest {
        version: 1,
        study_file: std::path::absolute(file)
            .unwrap_or(file.to_path_buf())
            .display()
            .to_string(),
        title: study.title.clone(),
        design: study.design.kind().to_string(),
        keys: study.design.keys().iter().map(|k| k.to_string()).collect(),
        exceedance_probability: study.exceedance_probability,
        cr: study.cr,
        executor: if executor == Executor::Slurm {
            "slurm"
        } else {
            "local"
        }
        .into(),
        slurm_job: None,
        points: entries,
    };
    manifest.write(out).map_err(anyhow::Error::msg)?;
    println!(
        "{}: {} checked; their scenarios in {}",
        file.display(),
        icedem::output::counted(points.len() as u64, "point", "points"),
        out.join(folder::POINTS).display()
    );
    Ok(out.to_path_buf())
}

/// A point's run in progress.
struct Running {
    id: String,
    child: Child,
    started: Instant,
}

/// The command line of one point's run: a fresh run, or a resume where a checkpoint is.
fn point_command(dir: &Path, id: &str, threads: usize) -> Result<Command> {
    let exe = std::env::current_exe().context("finding the icedem binary")?;
    let run = folder::run_dir(dir, id);
    let mut cmd = Command::new(exe);
    if run.join(icedem::run::checkpoint::FILE_NAME).is_file() {
        cmd.arg("run").arg("--resume").arg(&run);
    } else {
        cmd.arg("run")
            .arg(folder::scenario_path(dir, id))
            .arg("-o")
            .arg(&run)
            .arg("--overwrite");
    }
    cmd.args(["--threads", &threads.to_string(), "--progress", "plain"]);
    let limit = icedem::model::memory::limit();
    if limit.source == icedem::model::memory::LimitSource::Flag {
        cmd.arg("--max-memory")
            .arg(format!("{}", limit.bytes as u64));
    }
    let log = folder::log_path(dir, id);
    let out = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&log)
        .with_context(|| format!("opening {}", log.display()))?;
    cmd.stdin(Stdio::null())
        .stdout(out.try_clone()?)
        .stderr(out);
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // Its own process group: the terminal's Ctrl-C reaches this process only, which
        // passes one SIGTERM on.
        cmd.process_group(0);
    }
    Ok(cmd)
}

/// The points still to run: neither finished nor failed.
fn to_run(dir: &Path, manifest: &Manifest) -> (Vec<String>, usize, usize) {
    let mut ids = Vec::new();
    let (mut finished, mut failed) = (0, 0);
    for p in &manifest.points {
        match folder::point_state(dir, &p.id).status {
            PointStatus::Finished => finished += 1,
            PointStatus::Failed => failed += 1,
            _ => ids.push(p.id.clone()),
        }
    }
    (ids, finished, failed)
}

/// Counters of a local run.
struct Tally {
    total: usize,
    finished: usize,
    failed: usize,
    stopped: usize,
    this_session: Vec<f64>,
    start: Instant,
}

impl Tally {
    fn line(&self, running: usize, queued: usize, jobs: usize, what: &str) -> String {
        let done = self.finished + self.failed;
        let eta = if self.this_session.is_empty() {
            "unknown".to_string()
        } else {
            let mean = self.this_session.iter().sum::<f64>() / self.this_session.len() as f64;
            human(mean * (queued as f64 + 0.5 * running as f64) / jobs.max(1) as f64)
        };
        format!(
            "study: {done} of {} done ({} failed), {running} running, {} elapsed, eta {eta}: {what}",
            self.total,
            self.failed,
            human(self.start.elapsed().as_secs_f64())
        )
    }
}

/// A flag set by SIGINT and SIGTERM.
fn stop_flag() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, flag.clone())?;
    }
    Ok(flag)
}

fn run_local(dir: &Path, exec: &ExecArgs, quiet: bool) -> Result<()> {
    let manifest = Manifest::read(dir).map_err(anyhow::Error::msg)?;
    let (jobs, threads) = exec.budget();
    let (mut queue, finished, failed) = to_run(dir, &manifest);
    queue.reverse();
    let stop = stop_flag()?;
    let mut tally = Tally {
        total: manifest.points.len(),
        finished,
        failed,
        stopped: 0,
        this_session: Vec::new(),
        start: Instant::now(),
    };
    if !quiet {
        eprintln!(
            "study: {} to run of {}, {jobs} at a time × {threads} thread(s); logs in {}",
            queue.len(),
            tally.total,
            dir.join(folder::LOGS).display()
        );
    }
    let mut running: Vec<Running> = Vec::new();
    let mut signalled = false;
    loop {
        let stopping = stop.load(Ordering::Relaxed);
        if stopping && !signalled {
            signalled = true;
            for r in &running {
                // SAFETY: a plain kill(2) of our own child's pid.
                unsafe {
                    libc::kill(r.child.id() as i32, libc::SIGTERM);
                }
            }
            eprintln!(
                "study: stopping {} running point(s) with checkpoints…",
                running.len()
            );
        }
        while !stopping && running.len() < jobs {
            let Some(id) = queue.pop() else { break };
            let _ = std::fs::remove_file(folder::error_path(dir, &id));
            let child = point_command(dir, &id, threads)?
                .spawn()
                .with_context(|| format!("starting point {id}"))?;
            running.push(Running {
                id,
                child,
                started: Instant::now(),
            });
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
        let mut i = 0;
        while i < running.len() {
            match running[i].child.try_wait()? {
                None => i += 1,
                Some(exit) => {
                    let r = running.swap_remove(i);
                    let what = ended(dir, &r, exit.code(), &mut tally);
                    if !quiet {
                        eprintln!("{}", tally.line(running.len(), queue.len(), jobs, &what));
                    }
                }
            }
        }
    }
    finish(dir, &tally, queue.len())
}

/// Records how a point's run ended; returns it in words.
fn ended(dir: &Path, r: &Running, code: Option<i32>, tally: &mut Tally) -> String {
    let wall = r.started.elapsed().as_secs_f64();
    let state = folder::point_state(dir, &r.id);
    match (code, state.status) {
        (Some(0), PointStatus::Finished) => {
            tally.finished += 1;
            tally.this_session.push(wall);
            let peak = state
                .summary
                .as_ref()
                .and_then(|s| s.get("peak_fx_N")?.as_f64())
                .map_or(String::new(), |p| format!(", peak Fx {:.2} kN", p / 1e3));
            format!("point {} finished in {wall:.1} s{peak}", r.id)
        }
        (Some(c), _) if c == crate::run::STOPPED_EXIT as i32 => {
            tally.stopped += 1;
            format!("point {} stopped with a checkpoint", r.id)
        }
        (c, status) => {
            tally.failed += 1;
            tally.this_session.push(wall);
            let diagnosis = match (status, state.diagnosis) {
                (PointStatus::Failed, Some(d)) => d,
                _ => {
                    let log =
                        std::fs::read_to_string(folder::log_path(dir, &r.id)).unwrap_or_default();
                    let d = format!(
                        "icedem run exited with {}:\n{}",
                        c.map_or("a signal".to_string(), |c| format!("status {c}")),
                        folder::diagnosis_from_log(&log)
                    );
                    let _ = std::fs::write(folder::error_path(dir, &r.id), &d);
                    d
                }
            };
            format!(
                "point {} FAILED: {}",
                r.id,
                diagnosis.lines().next().unwrap_or("")
            )
        }
    }
}

/// The end of a local run: collect, or say how to continue.
fn finish(dir: &Path, tally: &Tally, queued: usize) -> Result<()> {
    let wall = tally.start.elapsed().as_secs_f64();
    if tally.stopped > 0 || queued > 0 {
        eprintln!(
            "study stopped after {}: {} finished, {} failed, {} stopped, {queued} not started; continue with: icedem study run --resume {}",
            human(wall),
            tally.finished,
            tally.failed,
            tally.stopped,
            dir.display()
        );
        return Err(crate::run::Stopped.into());
    }
    eprintln!(
        "study: {} finished, {} failed in {wall:.1} s of wall time",
        tally.finished, tally.failed
    );
    let failed = collect(dir, true)?;
    if failed > 0 {
        bail!(
            "{} of {} failed (their diagnoses are in {} and the report)",
            icedem::output::counted(failed as u64, "point", "points"),
            tally.total,
            dir.join(folder::TABLE).display()
        );
    }
    Ok(())
}

fn submit(dir: &Path, exec: &ExecArgs, dry_run: bool) -> Result<()> {
    let mut manifest = Manifest::read(dir).map_err(anyhow::Error::msg)?;
    let exe = std::env::current_exe().context("finding the icedem binary")?;
    let ids: Vec<String> = manifest.points.iter().map(|p| p.id.clone()).collect();
    let opts = SlurmOptions {
        partition: exec.partition.clone(),
        time: exec.time.clone(),
        cpus_per_task: exec.cpus(),
        job_name: if manifest.title.is_empty() {
            "icedem-study".into()
        } else {
            manifest.title.clone()
        },
    };
    let script = slurm::script(dir, &exe, &ids, &opts);
    let path = dir.join(folder::SBATCH);
    icedem::output::write_atomic(&path, script.as_bytes())
        .with_context(|| format!("writing {}", path.display()))?;
    println!("wrote {} ({} array tasks)", path.display(), ids.len());
    if dry_run {
        println!("submit it with: sbatch {}", path.display());
        return Ok(());
    }
    let out = Command::new("sbatch")
        .arg("--parsable")
        .arg(&path)
        .output()
        .map_err(|e| anyhow::anyhow!("cannot run sbatch ({e}): is this a Slurm login node? --dry-run writes the script only"))?;
    if !out.status.success() {
        bail!(
            "sbatch refused {}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let job = slurm::job_id(&stdout)
        .with_context(|| format!("sbatch answered `{}`, not a job id", stdout.trim()))?;
    manifest.executor = "slurm".into();
    manifest.slurm_job = Some(job.clone());
    manifest.write(dir).map_err(anyhow::Error::msg)?;
    println!(
        "submitted job array {job} ({} tasks); follow it with: icedem study status {}; then: icedem study collect {}",
        ids.len(),
        dir.display(),
        dir.display()
    );
    Ok(())
}

/// The states of a Slurm array's tasks by index: squeue's for those queued or running,
/// sacct's for the others where accounting is kept.
fn slurm_states(job: &str) -> Vec<(usize, String)> {
    let run = |cmd: &str, args: &[&str]| -> String {
        Command::new(cmd)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
            .unwrap_or_default()
    };
    let mut states = slurm::task_states(&run("squeue", &["-h", "-r", "-j", job, "-o", "%K %T"]));
    for (i, s) in slurm::task_states(&run(
        "sacct",
        &["-n", "-P", "-X", "-j", job, "-o", "JobID,State"],
    )) {
        if !states.iter().any(|(j, _)| *j == i) {
            states.push((i, s));
        }
    }
    states
}

fn status(dir: &Path) -> Result<()> {
    let manifest = Manifest::read(dir).map_err(anyhow::Error::msg)?;
    let slurm = manifest
        .slurm_job
        .as_deref()
        .map(slurm_states)
        .unwrap_or_default();
    let mut counts = std::collections::BTreeMap::new();
    for (i, p) in manifest.points.iter().enumerate() {
        let state = folder::point_state(dir, &p.id);
        let mut line = format!("{}  {:<10}", p.id, state.status.word());
        if let Some((_, s)) = slurm.iter().find(|(j, _)| *j == i) {
            line.push_str(&format!(" slurm {s:<10}"));
        }
        let values: Vec<String> = manifest
            .keys
            .iter()
            .zip(&p.values)
            .map(|(k, v)| format!("{k} = {v}"))
            .collect();
        line.push_str(&format!(" {}", values.join(", ")));
        if let Some(sm) = &state.summary {
            if state.status == PointStatus::Finished {
                let g = |k: &str| sm.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
                line.push_str(&format!(
                    "  peak Fx {:.2} kN, {:.1} s",
                    g("peak_fx_N") / 1e3,
                    g("wall_time_s")
                ));
            }
        }
        if let Some(d) = &state.diagnosis {
            line.push_str(&format!("  ({})", d.lines().next().unwrap_or("")));
        }
        println!("{line}");
        *counts.entry(state.status.word()).or_insert(0) += 1;
    }
    let words: Vec<String> = counts.iter().map(|(w, n)| format!("{n} {w}")).collect();
    let job = manifest.slurm_job.as_ref().map_or(String::new(), |j| {
        format!(
            "; slurm job {j}: {} task(s) queued or running",
            slurm
                .iter()
                .filter(|(_, s)| s == "PENDING" || s == "RUNNING")
                .count()
        )
    });
    println!(
        "{} points: {}{job}",
        manifest.points.len(),
        words.join(", ")
    );
    Ok(())
}

/// Writes the table and the report ([`st::collect::collect`]); returns the number of failed
/// points.
fn collect(dir: &Path, quiet_list: bool) -> Result<usize> {
    let c = st::collect::collect(dir).map_err(anyhow::Error::msg)?;
    println!(
        "wrote {} ({} rows: {} finished, {} failed, {} not done)",
        c.table.display(),
        c.rows,
        c.finished,
        c.failed,
        c.rows - c.finished - c.failed
    );
    for p in c
        .written
        .iter()
        .take(if quiet_list { 1 } else { c.written.len() })
    {
        println!("wrote {}", p.display());
    }
    Ok(c.failed)
}

/// `icedem new` of a study template: the study file, and beside it the base scenario it
/// names (the scenario template of that name, with its meshes) unless the same is there.
pub fn new_template(
    t: &icedem::scenario::templates::Template,
    output: &Path,
    force: bool,
) -> Result<()> {
    let dir = output
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let base = t
        .source
        .lines()
        .find_map(|l| l.strip_prefix("base = \"")?.strip_suffix('"'))
        .context("the study template names no base")?;
    let scenario = icedem::scenario::templates::find(base.trim_end_matches(".toml"))
        .with_context(|| format!("the study template's base {base} is no scenario template"))?;
    let standalone = scenario.standalone();
    let mut files: Vec<(PathBuf, Vec<u8>)> = vec![(dir.join(base), standalone.text.into_bytes())];
    files.extend(
        standalone
            .files
            .iter()
            .map(|(p, b)| (dir.join(p), b.to_vec())),
    );
    files.push((output.to_path_buf(), t.source.as_bytes().to_vec()));
    for (path, bytes) in &files {
        match std::fs::read(path) {
            Ok(old) if old == *bytes => {}
            Ok(_) if !force => bail!("{} exists; pass --force to overwrite it", path.display()),
            _ => {}
        }
    }
    for (path, bytes) in &files {
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
        }
        icedem::output::write_atomic(path, bytes)
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    println!(
        "{} ({}): edit it, then `icedem study check {}`",
        output.display(),
        t.description,
        output.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    // Rule: the local estimate schedules the longest points first on the first free slot,
    // as the pool runs them (not the best packing: 3+3 | 2+2+2 would take 6).
    use super::*;

    #[test]
    fn makespan_of_a_pool() {
        // 3 | 3, then each 2 on the lane free first: 3+2+2 | 3+2.
        assert_eq!(makespan(&[3.0, 3.0, 2.0, 2.0, 2.0], 2), 7.0);
        // 4 | 3, 4 | 3+2, 4+1 | 5.
        assert_eq!(makespan(&[1.0, 2.0, 3.0, 4.0], 2), 5.0);
        assert_eq!(makespan(&[1.0, 1.0], 4), 1.0);
        assert_eq!(makespan(&[], 2), 0.0);
    }
}
