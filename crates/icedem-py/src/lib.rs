//! `icedem._icedem`: the Rust half of the Python package `icedem` (DESIGN.md: "Python is a
//! face of the library, not of the binary"). It calls the same library functions as the CLI:
//! scenarios ([`scenario`]), runs and resumes ([`run`]), result files ([`results`]),
//! pictures of them through the headless renderer ([`render`]) and the closed-form
//! design-standard loads ([`standards`]). The pure-Python layer
//! (`python/icedem/__init__.py`) turns tables into pandas DataFrames and draws the progress
//! bar.
//!
//! Design-load studies ([`study`]) are read, validated and collected by the library too; their
//! points run through the CLI's executor, a pool of `icedem run` processes (DESIGN.md "A study
//! is many ordinary runs"), so `icedem.study_run` needs the `icedem` binary: the one place the
//! package starts it.
//!
//! Every error becomes a Python exception of [`errors`]; a panic inside the library is caught
//! ([`guarded`]) and raised as `icedem.IcedemError`, never a crash of the interpreter.

use pyo3::prelude::*;

mod check;
mod convert;
mod errors;
mod render;
mod results;
mod run;
mod scenario;
mod standards;
mod study;

pub use errors::guarded;

/// The extension module.
#[pymodule]
fn _icedem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("IcedemError", py.get_type::<errors::IcedemError>())?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("RunError", py.get_type::<errors::RunError>())?;
    m.add("ResultsError", py.get_type::<errors::ResultsError>())?;
    m.add("StandardError", py.get_type::<errors::StandardError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<scenario::Scenario>()?;
    m.add_function(wrap_pyfunction!(scenario::templates, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::resume, m)?)?;
    m.add_class::<results::FrameStore>()?;
    m.add_function(wrap_pyfunction!(results::read_csv, m)?)?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(standards::iso_crushing, m)?)?;
    m.add_function(wrap_pyfunction!(standards::korzhavin, m)?)?;
    m.add_function(wrap_pyfunction!(standards::croasdale, m)?)?;
    m.add_function(wrap_pyfunction!(standards::ralston, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_load, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_collect, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_status, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_spawn, m)?)?;
    Ok(())
}
