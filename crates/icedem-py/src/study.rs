//! Design-load studies from Python (docs/python.md "Studies", docs/study.md): the study file
//! read and every point validated by the library (`icedem::study`, as `icedem study check`),
//! a study folder's table and report written by the library's collector (as `icedem study
//! collect`), and the points run by `icedem study run`.
//!
//! Why the runs go through the `icedem` binary: the study's local executor is the CLI's (a
//! pool of `icedem run` child processes of the binary itself, crates/icedem-cli/src/study.rs:
//! a point is what a Slurm task runs and what a user reruns by hand, and a point that aborts
//! takes no other with it). The package runs that same executor, as a child of its own
//! process group, instead of a second pool here: [`study_spawn`] forwards its output lines
//! to a callback and, on Ctrl-C (or the notebook's interrupt), sends it one SIGINT, so that
//! every point stops with a checkpoint, and raises `KeyboardInterrupt` once it has ended.

use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::{mpsc, Mutex};
use std::time::Duration;

use icedem::study::{self as st, StudyDiagnostic, StudyError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::{json, Value};

use crate::convert::json_to_py;
use crate::errors::{guarded, results_error, run_error, ScenarioError};

/// Lines of the executor's output kept for an error message.
const TAIL_LINES: usize = 40;

/// The `icedem.ScenarioError` of a study that cannot be read or does not validate: the
/// first problem's file, line, column, key, value, rule and point, and every problem in
/// `diagnostics`.
fn study_error(py: Python<'_>, e: &StudyError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let filled = (|| -> PyResult<()> {
        let v = err.value(py);
        let diags = PyList::empty(py);
        let list: &[StudyDiagnostic] = match e {
            StudyError::Invalid(d) => d,
            StudyError::Io { .. } => &[],
        };
        for d in list {
            let dict = PyDict::new(py);
            let g = &d.diagnostic;
            dict.set_item("file", &g.file)?;
            dict.set_item("line", g.line)?;
            dict.set_item("column", g.column)?;
            dict.set_item("key", &g.key_path)?;
            dict.set_item("value", &g.value)?;
            dict.set_item("rule", &g.rule)?;
            dict.set_item("unit", &g.unit)?;
            dict.set_item("point", &d.point)?;
            dict.set_item("message", d.to_string())?;
            diags.append(dict)?;
        }
        let first = list.first();
        let file = match e {
            StudyError::Io { path, .. } => Some(path.display().to_string()),
            _ => first.map(|d| d.diagnostic.file.clone()),
        };
        v.setattr("file", file)?;
        v.setattr("line", first.map(|d| d.diagnostic.line))?;
        v.setattr("column", first.map(|d| d.diagnostic.column))?;
        v.setattr("key", first.map(|d| d.diagnostic.key_path.clone()))?;
        v.setattr("value", first.and_then(|d| d.diagnostic.value.clone()))?;
        v.setattr("rule", first.map(|d| d.diagnostic.rule.clone()))?;
        v.setattr("unit", first.and_then(|d| d.diagnostic.unit.clone()))?;
        v.setattr("point", first.and_then(|d| d.point.clone()))?;
        v.setattr("diagnostics", diags)?;
        Ok(())
    })();
    match filled {
        Ok(()) => err,
        Err(set) => set,
    }
}

/// What [`study_load`] hands back before it becomes a dict.
enum Loaded {
    Study(Value),
    Invalid(StudyError),
    Build(String),
}

/// Reads and validates the study file `path`: the study and its points (each point's id,
/// values as TOML text, numbers where they are, and with `sizes` its particles and steps
/// from its built model, as `icedem study check` prints them).
fn load(path: &std::path::Path, sizes: bool) -> Loaded {
    let study = match st::load(path) {
        Ok(s) => s,
        Err(e) => return Loaded::Invalid(e),
    };
    let points = match st::points(&study) {
        Ok(p) => p,
        Err(e) => return Loaded::Invalid(e),
    };
    let mut out = Vec::with_capacity(points.len());
    for p in &points {
        let mut point = json!({
            "id": p.point.id,
            "values": p.point.values.iter().map(|(_, v)| st::value_text(v)).collect::<Vec<_>>(),
            "numbers": p.point.values.iter().map(|(_, v)| st::value_number(v)).collect::<Vec<_>>(),
        });
        if sizes {
            match icedem::assemble::build(&p.scenario) {
                Ok(m) => {
                    point["particles"] = json!(m.particles.len());
                    point["steps"] = json!(m.steps);
                }
                Err(e) => {
                    return Loaded::Build(format!(
                        "{}: point {} ({}): {e}",
                        path.display(),
                        p.point.id,
                        p.point.describe()
                    ))
                }
            }
        }
        out.push(point);
    }
    Loaded::Study(json!({
        "file": path.display().to_string(),
        "title": study.title,
        "design": study.design.kind(),
        "keys": study.design.keys(),
        "base": study.base.name,
        "exceedance_probability": study.exceedance_probability,
        "cr": study.cr,
        "points": out,
    }))
}

/// `icedem._icedem.study_load(path, sizes)`: the study file read and every point validated
/// (`icedem study check`), as a dict; `icedem.ScenarioError` with the file, line, key and
/// point of the first problem (and all of them in `diagnostics`) when it does not validate.
#[pyfunction]
#[pyo3(signature = (path, sizes = true))]
pub fn study_load(py: Python<'_>, path: PathBuf, sizes: bool) -> PyResult<Py<PyAny>> {
    let loaded = py.detach(move || guarded(|| Ok(load(&path, sizes))))?;
    match loaded {
        Loaded::Study(v) => json_to_py(py, &v),
        Loaded::Invalid(e) => Err(study_error(py, &e)),
        Loaded::Build(msg) => Err(ScenarioError::new_err(msg)),
    }
}

/// `icedem._icedem.study_collect(dir)`: writes the study folder's `study.csv` and
/// `report.md` with its plots (`icedem study collect`); returns `{table, csv, rows,
/// finished, failed, written}` (`csv` the table's text). `icedem.ResultsError` names the
/// file that cannot be read or written.
#[pyfunction]
pub fn study_collect(py: Python<'_>, dir: PathBuf) -> PyResult<Py<PyAny>> {
    let c = py
        .detach(move || guarded(|| Ok(st::collect::collect(&dir))))?
        .map_err(results_error)?;
    let v = json!({
        "table": c.table.display().to_string(),
        "csv": c.csv,
        "rows": c.rows,
        "finished": c.finished,
        "failed": c.failed,
        "written": c.written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    });
    json_to_py(py, &v)
}

/// `icedem._icedem.study_status(dir)`: each point of the study folder with its state from
/// its folder (`icedem study status`): `[{id, values, status, diagnosis}]`.
#[pyfunction]
pub fn study_status(py: Python<'_>, dir: PathBuf) -> PyResult<Py<PyAny>> {
    let points = py
        .detach(move || {
            guarded(|| {
                Ok(st::Manifest::read(&dir).map(|m| {
                    m.points
                        .iter()
                        .map(|p| {
                            let state = st::folder::point_state(&dir, &p.id);
                            json!({
                                "id": p.id,
                                "values": p.values,
                                "status": state.status.word(),
                                "diagnosis": state.diagnosis,
                            })
                        })
                        .collect::<Vec<_>>()
                }))
            })
        })?
        .map_err(results_error)?;
    json_to_py(py, &Value::Array(points))
}

/// Sends the executor SIGINT, on which it passes one SIGTERM to each running point.
fn interrupt(pid: u32) {
    // SAFETY: a plain kill(2) of our own child's pid.
    unsafe {
        libc::kill(pid as i32, libc::SIGINT);
    }
}

/// Forwards each line of `r` to `tx` until it ends.
fn forward(r: impl Read + Send + 'static, tx: mpsc::Sender<String>) {
    std::thread::spawn(move || {
        for line in BufReader::new(r).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
}

/// `icedem._icedem.study_spawn(program, args, progress)`: runs `program args…` (the
/// `icedem` binary's `study run`) as a child in its own process group with the GIL
/// released, hands each line it prints to `progress(line)`, and on Ctrl-C sends it one
/// SIGINT and waits for it to stop its points, then raises `KeyboardInterrupt`. Returns
/// (its exit status, the last lines it printed); -1 for a child ended by a signal.
#[pyfunction]
#[pyo3(signature = (program, args, progress = None))]
pub fn study_spawn(
    py: Python<'_>,
    program: PathBuf,
    args: Vec<String>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(i32, Vec<String>)> {
    let mut cmd = Command::new(&program);
    cmd.args(&args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // Its own process group: the terminal's Ctrl-C reaches Python only, which passes
        // one SIGINT on (two would stop the points at once, without checkpoints).
        cmd.process_group(0);
    }
    let mut child = cmd
        .spawn()
        .map_err(|e| run_error(format!("cannot start {}: {e}", program.display())))?;
    let (tx, rx) = mpsc::channel();
    // Behind a mutex so that the GIL-free closures below may borrow it.
    let rx = Mutex::new(rx);
    if let Some(out) = child.stdout.take() {
        forward(out, tx.clone());
    }
    if let Some(err) = child.stderr.take() {
        forward(err, tx);
    }
    let mut tail: Vec<String> = Vec::new();
    let mut pending: Option<PyErr> = None;
    let status = loop {
        // Up to 0.2 s of the child's lines without the GIL, then the callback and the
        // signal handlers with it.
        let (lines, exited) = py.detach(|| {
            let mut lines = Vec::new();
            if let Ok(rx) = rx.lock() {
                if let Ok(l) = rx.recv_timeout(Duration::from_millis(200)) {
                    lines.push(l);
                    lines.extend(rx.try_iter());
                }
            }
            (lines, child.try_wait())
        });
        if let Some(cb) = &progress {
            for l in &lines {
                if pending.is_some() {
                    break;
                }
                if let Err(e) = cb.call1(py, (l.as_str(),)) {
                    pending = Some(e);
                    interrupt(child.id());
                }
            }
        }
        tail.extend(lines);
        if tail.len() > TAIL_LINES {
            tail.drain(..tail.len() - TAIL_LINES);
        }
        match exited {
            Ok(Some(status)) => break status,
            Ok(None) => {}
            Err(e) => return Err(run_error(format!("waiting for {}: {e}", program.display()))),
        }
        if pending.is_none() {
            if let Err(e) = py.check_signals() {
                pending = Some(e);
                interrupt(child.id());
            }
        }
    };
    // The lines printed after the last look.
    let rest: Vec<String> = py.detach(|| {
        std::thread::sleep(Duration::from_millis(50));
        rx.lock()
            .map(|rx| rx.try_iter().collect())
            .unwrap_or_default()
    });
    if let (Some(cb), true) = (&progress, pending.is_none()) {
        for l in &rest {
            if let Err(e) = cb.call1(py, (l.as_str(),)) {
                pending = Some(e);
                break;
            }
        }
    }
    tail.extend(rest);
    if tail.len() > TAIL_LINES {
        tail.drain(..tail.len() - TAIL_LINES);
    }
    if let Some(e) = pending {
        return Err(e);
    }
    Ok((status.code().unwrap_or(-1), tail))
}
