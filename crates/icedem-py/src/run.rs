//! `icedem.run` and `icedem.resume`: the library's run and resume (as `icedem run` calls
//! them, crates/icedem-cli/src/run.rs) with the GIL released while stepping. Between chunks
//! of steps (the driver's progress reports, every 0.2 s of wall time) the GIL is taken back
//! briefly to run Python's signal handlers and the progress callback: Ctrl-C (or an error of
//! the callback) sets the run's stop flag, so the run ends after its step with a checkpoint,
//! `summary.json` saying `stopped`, and `KeyboardInterrupt` is raised once it has.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use icedem::run::{
    lock_existing, lock_new, resume_locked, run_locked, Progress, RunOptions, RunStatus, Summary,
};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;

use crate::convert::json_to_py;
use crate::errors::{check_duration, panic_message, run_error, IcedemError};
use crate::scenario::Scenario;

/// The most worker threads a run takes (as `icedem run --threads`).
const MAX_THREADS: usize = 1024;

/// The run options of the arguments.
fn options(
    threads: Option<usize>,
    backend: &str,
    duration: Option<f64>,
    overwrite: bool,
    stop: Arc<AtomicBool>,
) -> PyResult<RunOptions> {
    let threads = threads.unwrap_or(0);
    if threads > MAX_THREADS {
        return Err(run_error(format!(
            "threads = {threads}: at most {MAX_THREADS}"
        )));
    }
    if backend != "cpu" {
        return Err(run_error(format!(
            "backend = {backend:?}: the Python package steps on the CPU engine (\"cpu\"); for the GPU, run `icedem run --backend gpu`"
        )));
    }
    if let Some(d) = duration {
        check_duration(d)?;
    }
    Ok(RunOptions {
        threads,
        duration,
        overwrite,
        stop: Some(stop),
        backend: None,
    })
}

/// What the stepping thread hands back: the summary and the plots' warnings, or a message.
type Outcome = Result<(Summary, Vec<String>), String>;

/// Takes the GIL back for a moment at a progress report: Python's signal handlers (Ctrl-C
/// raises `KeyboardInterrupt` there), then the callback. Either failing stops the run.
fn report(
    p: &Progress,
    callback: Option<&Py<PyAny>>,
    stop: &AtomicBool,
    pending: &mut Option<PyErr>,
) {
    if pending.is_some() {
        return;
    }
    Python::attach(|py| {
        let result = py.check_signals().and_then(|()| match callback {
            Some(cb) => cb
                .call1(
                    py,
                    (p.step, p.steps, p.time, p.elapsed_s, p.particle_steps_per_s),
                )
                .map(drop),
            None => Ok(()),
        });
        if let Err(e) = result {
            *pending = Some(e);
            stop.store(true, Ordering::Relaxed);
        }
    });
}

/// Runs `work` with the GIL released and panics caught, reporting progress to `callback`;
/// then turns its outcome into `(summary, warnings)` or the exception to raise.
fn drive(
    py: Python<'_>,
    callback: Option<Py<PyAny>>,
    stop: Arc<AtomicBool>,
    dir: &Path,
    work: impl FnOnce(&mut dyn FnMut(&Progress)) -> Outcome + Send,
) -> PyResult<Py<PyAny>> {
    let mut pending: Option<PyErr> = None;
    let outcome = py.detach(|| {
        let mut cb = |p: &Progress| report(p, callback.as_ref(), &stop, &mut pending);
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&mut cb)))
    });
    let (summary, warnings) = match outcome {
        Err(panic) => return Err(IcedemError::new_err(panic_message(panic.as_ref()))),
        Ok(Err(message)) => return Err(pending.unwrap_or_else(|| run_error(message))),
        Ok(Ok(done)) => done,
    };
    if let Some(e) = pending {
        if summary.status == RunStatus::Stopped && e.is_instance_of::<PyKeyboardInterrupt>(py) {
            return Err(PyKeyboardInterrupt::new_err(format!(
                "stopped at t = {:.4} s (step {}): checkpoint written; continue with icedem.resume({:?})",
                summary.duration_s,
                summary.steps,
                dir.display().to_string()
            )));
        }
        return Err(e);
    }
    let json = serde_json::to_value(&summary).map_err(run_error)?;
    Ok((json_to_py(py, &json)?, warnings)
        .into_pyobject(py)?
        .into_any()
        .unbind())
}

/// The plots `icedem run` draws of a finished run (their warnings), while the folder is
/// still locked.
fn plots(dir: &Path, summary: &Summary, draw: bool) -> Result<Vec<String>, String> {
    if !draw || summary.status != RunStatus::Finished {
        return Ok(Vec::new());
    }
    icedem::output::plot_results_noting(dir)
        .map(|p| p.warnings)
        .map_err(|e| e.to_string())
}

/// Runs `scenario` into `out_dir`; returns `(summary, warnings)`. `progress(step, steps,
/// time, elapsed_s, particle_steps_per_s)` is called every 0.2 s of wall time.
#[pyfunction]
#[pyo3(signature = (scenario, out_dir, threads = None, backend = "cpu", duration = None, overwrite = false, progress = None, plots = true))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: PyRef<'_, Scenario>,
    out_dir: PathBuf,
    threads: Option<usize>,
    backend: &str,
    duration: Option<f64>,
    overwrite: bool,
    progress: Option<Py<PyAny>>,
    plots: bool,
) -> PyResult<Py<PyAny>> {
    let stop = Arc::new(AtomicBool::new(false));
    let opts = options(threads, backend, duration, overwrite, stop.clone())?;
    let s = scenario.inner().clone();
    let name = scenario.name().to_string();
    drop(scenario);
    let dir = out_dir.clone();
    drive(py, progress, stop, &dir, move |cb| {
        // The model's size against the memory limit before anything is built (`icedem run`
        // does the same); the error names the file.
        let estimate = icedem::assemble::estimate(&s).map_err(|e| format!("{name}: {e}"))?;
        estimate
            .check(icedem::model::memory::limit())
            .map_err(|e| format!("{name}: {e}"))?;
        let lock = lock_new(&out_dir, opts.overwrite).map_err(|e| e.to_string())?;
        let summary = run_locked(&lock, &s, &opts, cb).map_err(|e| e.to_string())?;
        let warnings = self::plots(lock.dir(), &summary, plots)?;
        Ok((summary, warnings))
    })
}

/// Continues the stopped or killed run in `out_dir` from its checkpoint; returns
/// `(summary, warnings)` as [`run`].
#[pyfunction]
#[pyo3(signature = (out_dir, threads = None, backend = "cpu", progress = None, plots = true))]
pub fn resume(
    py: Python<'_>,
    out_dir: PathBuf,
    threads: Option<usize>,
    backend: &str,
    progress: Option<Py<PyAny>>,
    plots: bool,
) -> PyResult<Py<PyAny>> {
    let stop = Arc::new(AtomicBool::new(false));
    let opts = options(threads, backend, None, false, stop.clone())?;
    let dir = out_dir.clone();
    drive(py, progress, stop, &dir, move |cb| {
        let lock = lock_existing(&out_dir).map_err(|e| e.to_string())?;
        let summary = resume_locked(&lock, None, &opts, cb).map_err(|e| e.to_string())?;
        let warnings = self::plots(lock.dir(), &summary, plots)?;
        Ok((summary, warnings))
    })
}
