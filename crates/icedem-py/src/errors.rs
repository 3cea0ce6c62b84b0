//! The Python exceptions: one per kind of failure the CLI reports, each carrying the fields a
//! program needs (a scenario error's file, line, key and rule), and the panic guard.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _icedem,
    IcedemError,
    PyException,
    "Any error of IceDEM; the others derive from it."
);
create_exception!(
    _icedem,
    ScenarioError,
    IcedemError,
    "A scenario or study file that cannot be read or does not validate: `file`, `line`, `column`, `key`, `value`, `rule`, `unit` and (a study's) `point` of the first problem, `diagnostics` a list of dicts of all of them."
);
create_exception!(
    _icedem,
    RunError,
    IcedemError,
    "A run that could not start, go on or be resumed; the message is the diagnosis."
);
create_exception!(
    _icedem,
    ResultsError,
    IcedemError,
    "A result file that cannot be read (named in the message, with the line or byte offset)."
);
create_exception!(
    _icedem,
    StandardError,
    IcedemError,
    "An input a design-standard method cannot use; `argument` names it."
);

/// The `icedem.ScenarioError` of a library error.
pub fn scenario_error(py: Python<'_>, e: &icedem::scenario::ScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    if let Err(set) = fill_scenario_error(py, &err, e) {
        return set;
    }
    err
}

fn fill_scenario_error(
    py: Python<'_>,
    err: &PyErr,
    e: &icedem::scenario::ScenarioError,
) -> PyResult<()> {
    let v = err.value(py);
    let diags = PyList::empty(py);
    for d in e.diagnostics() {
        let dict = PyDict::new(py);
        dict.set_item("file", &d.file)?;
        dict.set_item("line", d.line)?;
        dict.set_item("column", d.column)?;
        dict.set_item("key", &d.key_path)?;
        dict.set_item("value", &d.value)?;
        dict.set_item("rule", &d.rule)?;
        dict.set_item("unit", &d.unit)?;
        dict.set_item("message", d.to_string())?;
        diags.append(dict)?;
    }
    let first = e.diagnostics().first();
    let file = match e {
        icedem::scenario::ScenarioError::Io { path, .. } => Some(path.display().to_string()),
        _ => first.map(|d| d.file.clone()),
    };
    v.setattr("file", file)?;
    v.setattr("line", first.map(|d| d.line))?;
    v.setattr("column", first.map(|d| d.column))?;
    v.setattr("key", first.map(|d| d.key_path.clone()))?;
    v.setattr("value", first.and_then(|d| d.value.clone()))?;
    v.setattr("rule", first.map(|d| d.rule.clone()))?;
    v.setattr("unit", first.and_then(|d| d.unit.clone()))?;
    // A study's errors name their point (study.rs); a scenario's have none.
    v.setattr("point", None::<String>)?;
    v.setattr("diagnostics", diags)?;
    Ok(())
}

/// The `icedem.RunError` of any error with a message (the library's `RunError`, a build
/// error, a folder refused).
pub fn run_error(e: impl std::fmt::Display) -> PyErr {
    RunError::new_err(e.to_string())
}

/// The `icedem.ResultsError` of an output reader's error.
pub fn results_error(e: impl std::fmt::Display) -> PyErr {
    ResultsError::new_err(e.to_string())
}

/// Runs `f`, turning a panic inside the library into `icedem.IcedemError` (pyo3 would raise
/// its `PanicException`, a `BaseException` that `except Exception` does not catch).
pub fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(IcedemError::new_err(panic_message(payload.as_ref()))),
    }
}

/// What a caught panic says.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    format!("internal error in IceDEM (please report it): {what}")
}

/// `duration` [s] must be finite, > 0 and ≤ 1e6 (as `icedem run --duration`).
pub fn check_duration(d: f64) -> PyResult<()> {
    if d.is_finite() && d > 0.0 && d <= 1e6 {
        Ok(())
    } else {
        Err(run_error(format!(
            "duration = {d} must be > 0 and ≤ 1e6 [s]"
        )))
    }
}
