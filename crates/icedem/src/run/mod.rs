//! A whole run: build the model, step it through the [driver](driver) with its output
//! [sinks](sinks), and write the results folder; stop cleanly, checkpoint, resume.
//!
//! Files (README "Results"): `scenario.resolved.toml`, `ice_force.csv`, `bonds.csv`,
//! `bond_breaks.csv`, `ANIMATION_3D.DAT`, `particles.pvd` + `frames/particles_NNNNNN.vtp`,
//! `frames.bin` + `frames.idx` ([binary frames](crate::output::frame_store)), `structure.vtp`,
//! `checkpoint.bin` while the run is unfinished, and last `summary.json`.
//! Streamed files grow as `<name>.partial`, flushed at every output row, and get their final
//! name when the run completes; whole files are written atomically; so an interrupted run
//! never leaves a half-written file under a final name. `summary.json` says whether the run
//! `finished`, `stopped` (resumable) or `failed` (with the diagnosis).

pub mod checkpoint;
mod codec;
pub mod derived;
pub mod driver;
pub mod folder;
pub mod frame_store;
pub mod guard;
pub mod lock;
pub mod sink;
pub mod sinks;
pub mod statistics;
pub mod summary;

pub use driver::{CheckpointParts, Control, Driver, Ending, Progress, Rig, Schedule, Snapshot};
pub use sink::{Row, Sink};
pub use sinks::{BONDS_COLUMNS, ICE_FORCE_COLUMNS, STRUCTURE_COLUMNS};
pub use summary::{RunStatus, Summary};

use crate::assemble::{build, BuildError};
use crate::engine::backend;
use crate::engine::EngineError;
use crate::model::backend::Backend;
use crate::model::state::SnapshotError;
use crate::model::{Model, StructureMotion};
use crate::output::{write_atomic, write_mesh_vtp};
use crate::scenario::{resolved_toml, Scenario};
use checkpoint::CheckpointError;
pub use lock::FolderLock;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The model could not be built.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// The engine could not start.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// A result file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("{0}")]
    Plot(String),
    /// The simulation blew up; the diagnosis names the particle, the force and what to change.
    #[error("{0}")]
    Unstable(String),
    /// The backend could not start or could not go on (no usable GPU, a device error).
    #[error("{0}")]
    Backend(String),
    /// The results folder holds another run.
    #[error("{} holds the results of another run ({found}); choose another folder, or add --overwrite to remove them first{}", dir.display(), if *resumable { ", or continue that run with `icedem run --resume <folder>`" } else { "" })]
    FolderInUse {
        /// The folder.
        dir: PathBuf,
        /// The run files found, comma-separated.
        found: String,
        /// The folder holds a checkpoint of an unfinished run.
        resumable: bool,
    },
    /// The disk filled up while a file was written.
    #[error("{}: no space left on device (needed about {}, {} free); {}", path.display(), crate::model::memory::format_bytes(*needed as f64), free.map_or_else(|| "unknown".to_string(), |f| crate::model::memory::format_bytes(f as f64)), if *kept { "the previous checkpoint is kept: free some space, then continue with `icedem run --resume <folder>`" } else { "there is no earlier checkpoint to resume from: free some space and start the run again" })]
    NoSpace {
        /// The file.
        path: PathBuf,
        /// Bytes it needed [bytes].
        needed: u64,
        /// Bytes free on its file system [bytes], where known.
        free: Option<u64>,
        /// Whether a previous (complete) file of that name is still there.
        kept: bool,
    },
    /// Another process writes the results folder.
    #[error("{} is in use by {holder}; wait for it to end, or choose another folder", dir.display())]
    FolderLocked {
        /// The folder.
        dir: PathBuf,
        /// Who holds it ("process N (since …)").
        holder: String,
    },
    /// The results folder is not empty and holds no run of ours.
    #[error("{} holds {count} entries and no IceDEM run ({names}); name a new folder for the results (e.g. {}), or add --overwrite to write them beside these (none of them is removed)", dir.display(), dir.join("results").display())]
    FolderNotEmpty {
        /// The folder.
        dir: PathBuf,
        /// Its entries.
        count: usize,
        /// Some of them.
        names: String,
    },
    /// Overwriting would remove files no run of ours wrote.
    #[error("{} holds a run and {count} files in its subfolders that its manifest does not list ({names}); nothing was removed: move them out, or choose another folder", dir.display())]
    FolderHoldsOthers {
        /// The folder.
        dir: PathBuf,
        /// Unlisted files.
        count: usize,
        /// Some of them.
        names: String,
    },
    /// The results path is not a folder.
    #[error("{} is {kind}, not a folder", dir.display())]
    NotAFolder {
        /// The path.
        dir: PathBuf,
        /// What it is.
        kind: &'static str,
    },
    /// A checkpoint could not be encoded or a part of it decoded.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    /// The checkpoint file cannot be used.
    #[error(transparent)]
    CheckpointFile(#[from] CheckpointError),
    /// The checkpoint's state does not fit the model.
    #[error(transparent)]
    Snapshot(#[from] SnapshotError),
    /// The run cannot be resumed.
    #[error("cannot resume: {0}")]
    Resume(String),
}

/// Options of a run beyond the scenario.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Overrides `run.duration` [s].
    pub duration: Option<f64>,
    /// Remove another run's files from the results folder first (else such a folder is
    /// refused).
    pub overwrite: bool,
    /// Set (by a signal handler) to stop the run after the current step, with a checkpoint.
    pub stop: Option<Arc<AtomicBool>>,
    /// The backend to run on; `None`: the CPU backend.
    pub backend: Option<crate::model::backend::BackendMaker>,
}

/// The backend `opts` asks for, loaded with `model`.
fn make_backend(model: &Model, opts: &RunOptions) -> Result<Box<dyn Backend>, RunError> {
    match opts.backend {
        None => Ok(backend::cpu(model, opts.threads)?),
        Some(make) => make(model, opts.threads).map_err(RunError::Backend),
    }
}

/// Builds the model of a scenario with the run's duration override applied.
/// The [`RunError::Io`] of an I/O error on `path`.
pub(crate) fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

pub fn prepare(scenario: &Scenario, opts: &RunOptions) -> Result<(Scenario, Model), RunError> {
    let mut s = scenario.clone();
    if let Some(d) = opts.duration {
        s.run.duration = d;
        // Keep the resolved scenario valid (output_interval ≤ duration): a short trial run
        // then writes one row at its end.
        s.run.output_interval = s.run.output_interval.min(d);
    }
    let model = build(&s)?;
    Ok((s, model))
}

/// The sinks of a run of `model` into `dir`; `saved` holds their checkpoint states when the
/// run resumes; `run_id` is the run's id (the hash of its resolved scenario text).
fn make_sinks(
    dir: &Path,
    model: &Model,
    sim: &dyn Backend,
    saved: Option<&[(String, Vec<u8>)]>,
    run_id: u64,
) -> Result<Vec<Box<dyn Sink>>, RunError> {
    let get = |name: &str| -> Result<Option<&[u8]>, RunError> {
        match saved {
            None => Ok(None),
            Some(list) => list
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, b)| Some(b.as_slice()))
                .ok_or_else(|| {
                    RunError::Resume(format!("the checkpoint lacks the state of {name}"))
                }),
        }
    };
    let mut sinks = vec![
        statistics::Statistics::sink(get("statistics")?)?,
        sinks::Forces::sink(dir, get("ice_force")?)?,
        sinks::PartForces::sink(dir, sim.part_names(), get("ice_force_parts")?)?,
        sinks::Bonds::sink(dir, get("bonds")?)?,
        sinks::Breaks::sink(dir, get("bond_breaks")?)?,
    ];
    if model.crushing.is_some() {
        sinks.push(sinks::Crushing::sink(dir, get("crushing")?)?);
    }
    // A moving structure gets its motion history; panels their pressure history.
    if !matches!(model.motion, StructureMotion::Fixed) {
        sinks.push(sinks::Structure::sink(dir, get("structure")?)?);
    }
    if sim.panels().is_some() {
        if let Some(p) = sinks::Panels::sink(dir, sim, get("panels")?)? {
            sinks.push(p);
        }
    }
    sinks.push(sinks::Frames::sink(dir, sim, get("frames")?)?);
    sinks.push(frame_store::FrameStoreSink::sink(
        dir,
        sim,
        get("frame_store")?,
        run_id,
    )?);
    if let Some(list) = saved {
        if let Some((extra, _)) = list
            .iter()
            .find(|(n, _)| !sinks.iter().any(|s| s.name() == n))
        {
            return Err(RunError::Resume(format!(
                "the checkpoint holds a state of {extra}, an output this model does not have"
            )));
        }
    }
    Ok(sinks)
}

/// Locks `dir` for a new run ([`lock::FolderLock`]): refuses, before anything is written, a
/// path that is not a folder and a non-empty folder that holds no run of ours (unless
/// `overwrite`); creates the folder.
pub fn lock_new(dir: &Path, overwrite: bool) -> Result<FolderLock, RunError> {
    folder::check_new(dir, overwrite)?;
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    FolderLock::acquire(dir)
}

/// Locks the folder of a run to resume (it must exist and be a folder).
pub fn lock_existing(dir: &Path) -> Result<FolderLock, RunError> {
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => FolderLock::acquire(dir),
        Ok(m) => Err(RunError::NotAFolder {
            dir: dir.to_path_buf(),
            kind: crate::files::kind_of(&m).unwrap_or("a file"),
        }),
        Err(e) => Err(io_err(dir)(e)),
    }
}

/// Runs a scenario and writes its results into `out_dir` (created if missing), holding the
/// folder's lock throughout. A folder holding another run's files is refused unless
/// `opts.overwrite`.
///
/// Returns the summary of a finished run, or of a stopped one (`status` stopped, with a
/// checkpoint to resume from); an unstable run writes its summary with the diagnosis and
/// returns [`RunError::Unstable`].
pub fn run(
    scenario: &Scenario,
    out_dir: &Path,
    opts: &RunOptions,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let (s, model) = prepare(scenario, opts)?;
    let lock = lock_new(out_dir, opts.overwrite)?;
    run_prepared(&lock, &s, model, opts, progress)
}

/// [`run`] into the folder `lock` holds (from [`lock_new`]); the caller keeps the lock for
/// what it writes after the run (`icedem run`'s plots).
pub fn run_locked(
    lock: &FolderLock,
    scenario: &Scenario,
    opts: &RunOptions,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let (s, model) = prepare(scenario, opts)?;
    run_prepared(lock, &s, model, opts, progress)
}

fn run_prepared(
    lock: &FolderLock,
    s: &Scenario,
    model: Model,
    opts: &RunOptions,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let out_dir = lock.dir();
    folder::claim(out_dir, opts.overwrite)?;
    let resolved = out_dir.join(folder::RESOLVED);
    write_atomic(&resolved, resolved_toml(s).as_bytes()).map_err(io_err(&resolved))?;
    let sim = make_backend(&model, opts)?;
    let mesh = sim.mesh();
    let vtp = out_dir.join(folder::STRUCTURE_VTP);
    write_mesh_vtp(&vtp, &mesh.vertices, &mesh.triangles).map_err(io_err(&vtp))?;
    let id = crate::output::frame_store::run_id(&resolved_toml(s));
    let sinks = make_sinks(out_dir, &model, sim.as_ref(), None, id)?;
    let schedule = Schedule::new(&model, s.run.output_interval, s.run.frame_interval);
    let mut driver = Driver::new(sim, schedule, sinks);
    driver.start()?;
    drive(driver, s, &model, out_dir, opts, progress)
}

/// The 1-based number of the first line where `a` and `b` differ (one being a prefix of the
/// other: the line after the shorter).
fn first_difference(a: &str, b: &str) -> usize {
    a.lines()
        .zip(b.lines())
        .position(|(x, y)| x != y)
        .map_or_else(|| a.lines().count().min(b.lines().count()) + 1, |k| k + 1)
}

/// Continues the stopped or killed run in `out_dir` from its checkpoint, holding the
/// folder's lock throughout. With `given`, the scenario must be the one the run started with
/// (after the same duration override).
pub fn resume(
    out_dir: &Path,
    given: Option<&Scenario>,
    opts: &RunOptions,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let lock = lock_existing(out_dir)?;
    resume_locked(&lock, given, opts, progress)
}

/// [`resume`] of the run in the folder `lock` holds (from [`lock_existing`]).
pub fn resume_locked(
    lock: &FolderLock,
    given: Option<&Scenario>,
    opts: &RunOptions,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let out_dir = lock.dir();
    if folder::finished(out_dir) {
        return Err(RunError::Resume(format!(
            "the run in {} finished; there is nothing to resume",
            out_dir.display()
        )));
    }
    let path = out_dir.join(checkpoint::FILE_NAME);
    match crate::files::check_regular(&path) {
        Ok(_) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(RunError::Resume(format!(
                "{} holds no {} (a run writes one every run.checkpoint_interval of wall time and when it is stopped)",
                out_dir.display(),
                checkpoint::FILE_NAME
            )));
        }
        Err(e) => return Err(RunError::Resume(e.to_string())),
    }
    // A kill during a checkpoint write leaves its staging file; the checkpoint before it is
    // the one to use.
    let _ = std::fs::remove_file(crate::output::atomic::tmp_path(&path));
    let c = checkpoint::read(&path)?;
    let s = crate::scenario::parse(&c.scenario, "checkpoint.bin (its scenario)").map_err(|e| {
        RunError::Resume(format!("the checkpoint's scenario does not validate: {e}"))
    })?;
    if let Some(given) = given {
        let mut g = given.clone();
        if let Some(d) = opts.duration {
            g.run.duration = d;
            g.run.output_interval = g.run.output_interval.min(d);
        }
        let text = resolved_toml(&g);
        if text != c.scenario {
            let line = first_difference(&text, &c.scenario);
            return Err(RunError::Resume(format!(
                "the scenario differs from the one the run started with (resolved, first difference at line {line}); resume without a scenario file, or start a new run"
            )));
        }
    }
    restore_resolved(out_dir, &c.scenario)?;
    let model = build(&s)?;
    let mut sim = make_backend(&model, opts)?;
    sim.restore_state(c.snapshot.engine)?;
    // The id of the text the run started with, as its frame store's header holds it.
    let id = crate::output::frame_store::run_id(&c.scenario);
    let sinks = make_sinks(out_dir, &model, sim.as_ref(), Some(&c.snapshot.sinks), id)?;
    // The stopped run's summary describes a state that is about to change.
    let summary_path = out_dir.join(folder::SUMMARY);
    match std::fs::remove_file(&summary_path) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io_err(&summary_path)(e)),
    }
    let schedule = Schedule::new(&model, s.run.output_interval, s.run.frame_interval);
    let driver = Driver::resumed(sim, schedule, sinks, c.snapshot.driver);
    drive(driver, &s, &model, out_dir, opts, progress)
}

/// Makes the folder's `scenario.resolved.toml` the run's again before a resume (issue 22,
/// item 5): a missing one is written from the checkpoint (which holds the scenario the run
/// was built from); one edited since the run started is refused, since the run goes on with
/// the checkpoint's scenario whatever the file says.
fn restore_resolved(dir: &Path, scenario: &str) -> Result<(), RunError> {
    let path = dir.join(folder::RESOLVED);
    match crate::files::read_regular(&path) {
        Ok(bytes) if bytes == scenario.as_bytes() => Ok(()),
        Ok(bytes) => {
            let line = first_difference(&String::from_utf8_lossy(&bytes), scenario);
            Err(RunError::Resume(format!(
                "{} differs from the scenario the run started with (first difference at line {line}), which its checkpoint holds and the run would go on with; restore the file, or delete it to have it written again from the checkpoint",
                path.display()
            )))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            write_atomic(&path, scenario.as_bytes()).map_err(io_err(&path))
        }
        Err(e) => Err(RunError::Resume(e.to_string())),
    }
}

/// The loop of a run, fresh or resumed, and its ending: files finished and summary written.
fn drive(
    mut driver: Driver,
    s: &Scenario,
    model: &Model,
    dir: &Path,
    opts: &RunOptions,
    progress: impl FnMut(&Progress),
) -> Result<Summary, RunError> {
    let scenario_text = resolved_toml(s);
    let ckpt = dir.join(checkpoint::FILE_NAME);
    let mut write_ckpt = |parts: &mut CheckpointParts| -> Result<(), RunError> {
        checkpoint::write(&ckpt, &scenario_text, parts)
    };
    let mut control = Control {
        stop: opts.stop.as_deref(),
        checkpoint_every: (s.run.checkpoint_interval > 0.0)
            .then(|| Duration::from_secs_f64(s.run.checkpoint_interval)),
        checkpoint: Some(&mut write_ckpt),
        rig: None,
    };
    let ending = driver.advance(&mut control, progress);
    let summary_path = dir.join(folder::SUMMARY);
    let write_summary = |summary: &Summary| -> Result<(), RunError> {
        let json = serde_json::to_string_pretty(summary).unwrap_or_default();
        write_atomic(&summary_path, json.as_bytes()).map_err(io_err(&summary_path))
    };
    match ending {
        Err(e) => {
            // Best effort: the folder says the run failed and why; the error itself matters
            // more than a second one writing the summary.
            let mut summary = summarize(&driver, s, model, RunStatus::Failed);
            summary.diagnosis = Some(e.to_string());
            let _ = write_summary(&summary);
            Err(e)
        }
        Ok(Ending::Failed(diagnosis)) => {
            let mut summary = summarize(&driver, s, model, RunStatus::Failed);
            summary.diagnosis = Some(diagnosis.clone());
            write_summary(&summary)?;
            Err(RunError::Unstable(diagnosis))
        }
        Ok(Ending::Stopped) => {
            let mut summary = summarize(&driver, s, model, RunStatus::Stopped);
            summary.resume = Some(format!("icedem run --resume {}", dir.display()));
            write_summary(&summary)?;
            Ok(summary)
        }
        Ok(Ending::Finished) => {
            let summary = summarize(&driver, s, model, RunStatus::Finished);
            driver.finish()?;
            write_summary(&summary)?;
            match std::fs::remove_file(&ckpt) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(io_err(&ckpt)(e)),
            }
            Ok(summary)
        }
    }
}

/// The summary of the run as it stands.
fn summarize(driver: &Driver, s: &Scenario, model: &Model, status: RunStatus) -> Summary {
    let sim = driver.backend();
    let n = sim.particle_count();
    let memory = sim.memory_bytes();
    let wall = driver.wall_s();
    let run = driver.run_sums();
    let mut summary = Summary {
        status,
        title: s.title.clone(),
        particles: n,
        bonds: sim.bond_count(),
        dt_s: model.dt,
        auto_dt_s: model.auto_dt,
        steps: sim.step(),
        duration_s: sim.time(),
        wall_time_s: wall,
        particle_steps_per_s: sim.step() as f64 * n as f64 / wall.max(1e-9),
        threads: sim.threads(),
        device: sim.device(),
        peak_fx_instant_N: run.peak_fx.unwrap_or(f64::NEG_INFINITY),
        mean_fx_N: run.sum_fx / run.steps.max(1) as f64,
        mean_fz_N: run.sum_fz / run.steps.max(1) as f64,
        memory_bytes: memory,
        bytes_per_particle: memory as f64 / n.max(1) as f64,
        modelled_thickness_m: model.modelled_thickness,
        mean_crushing_fx_N: model
            .crushing
            .map(|_| run.sum_crushing_fx / run.steps.max(1) as f64),
        ..Summary::default()
    };
    driver.report(&mut summary);
    summary
}
