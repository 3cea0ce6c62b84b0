//! `icedem.Scenario`: a scenario file's text, edited key by key with toml_edit (comments and
//! order kept) and validated after every edit by the library's parser, so a bad value raises
//! the same located error as `icedem check` reports for the file.

use std::path::{Path, PathBuf};

use icedem::scenario::{self as sc, KeyKind};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use toml_edit::{DocumentMut, Item};

use crate::convert::{item_to_py, json_to_py, py_to_toml};
use crate::errors::{guarded, scenario_error, ScenarioError as PyScenarioError};

/// A validated scenario: its TOML text (as written, comments and order kept) and the checked
/// model of it that runs take.
#[pyclass(module = "icedem._icedem")]
#[derive(Clone)]
pub struct Scenario {
    /// The TOML text.
    text: String,
    /// The name diagnostics give the file (its path, or `<template NAME>`).
    name: String,
    /// The folder a relative mesh path is taken from.
    base: PathBuf,
    /// Mesh files a template names relative to `base`, written beside the file by `save`.
    meshes: Vec<(PathBuf, &'static [u8])>,
    /// The validated scenario.
    inner: sc::Scenario,
}

impl Scenario {
    /// The validated scenario.
    pub fn inner(&self) -> &sc::Scenario {
        &self.inner
    }

    /// The file name diagnostics give.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn document(&self) -> PyResult<DocumentMut> {
        self.text
            .parse::<DocumentMut>()
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Replaces the text after validating it; the scenario is unchanged when it is invalid.
    fn replace_text(&mut self, py: Python<'_>, text: String) -> PyResult<()> {
        let inner =
            sc::parse_in(&text, &self.name, &self.base).map_err(|e| scenario_error(py, &e))?;
        self.text = text;
        self.inner = inner;
        Ok(())
    }

    /// Whether the key at `path` takes a real number (or a vector of them).
    fn takes_reals(&self, path: &str, doc: &DocumentMut) -> bool {
        let kind = doc
            .get("structure")
            .and_then(|s| s.get("kind"))
            .and_then(|k| k.as_str())
            .map(str::to_string);
        let kinds: Vec<(&str, &str)> = kind.iter().map(|k| ("structure", k.as_str())).collect();
        matches!(
            sc::key_doc(path, &kinds).map(|d| d.kind),
            Some(KeyKind::Number | KeyKind::Vector(_))
        )
    }
}

/// The segments of a dotted key; a key with an empty segment is refused.
fn segments(key: &str) -> PyResult<Vec<&str>> {
    let segs: Vec<&str> = key.split('.').collect();
    if segs.iter().any(|s| s.is_empty()) {
        return Err(PyKeyError::new_err(format!(
            "{key:?}: a scenario key is a dotted path such as \"ice.level.thickness\""
        )));
    }
    Ok(segs)
}

/// The item at `segs` under `item` (a number indexes an array or array of tables).
fn lookup<'a>(item: &'a Item, segs: &[&str]) -> Option<&'a Item> {
    let mut at = item;
    for s in segs {
        at = match s.parse::<usize>() {
            Ok(i) if at.is_array() || at.is_array_of_tables() => at.get(i)?,
            _ => at.get(*s)?,
        };
    }
    Some(at)
}

/// The item at `segs`, its tables created where missing (a number indexes an existing array).
fn lookup_mut<'a>(item: &'a mut Item, segs: &[&str], key: &str) -> PyResult<&'a mut Item> {
    let mut at = item;
    for s in segs {
        at = match s.parse::<usize>() {
            Ok(i) if at.is_array() || at.is_array_of_tables() => at
                .get_mut(i)
                .ok_or_else(|| PyKeyError::new_err(format!("{key}: no element {i}")))?,
            _ => {
                if at.is_none() {
                    *at = Item::Table(toml_edit::Table::new());
                }
                if !(at.is_table() || at.is_inline_table()) {
                    return Err(PyKeyError::new_err(format!(
                        "{key}: {s} is inside a value that is not a table"
                    )));
                }
                &mut at[*s]
            }
        };
    }
    Ok(at)
}

/// The name a template's diagnostics give.
fn template_name(name: &str) -> String {
    format!("<template {name}>")
}

/// Where a template's shipped meshes are written for this process.
fn template_base() -> PathBuf {
    std::env::temp_dir().join(format!("icedem-templates-{}", std::process::id()))
}

#[pymethods]
impl Scenario {
    /// Reads and validates the scenario file at `path`; a relative mesh path is taken from the
    /// file's folder.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        guarded(|| {
            let inner = sc::load(&path).map_err(|e| scenario_error(py, &e))?;
            let text = std::fs::read_to_string(&path).map_err(|e| {
                scenario_error(
                    py,
                    &sc::ScenarioError::Io {
                        path: path.clone(),
                        source: e,
                    },
                )
            })?;
            let dir = path.parent().unwrap_or(Path::new(""));
            let base = std::env::current_dir().map_or_else(|_| dir.to_path_buf(), |c| c.join(dir));
            Ok(Scenario {
                text,
                name: path.display().to_string(),
                base,
                meshes: Vec::new(),
                inner,
            })
        })
    }

    /// Validates scenario text; `name` is the file name its errors give, `base` the folder a
    /// relative mesh path is taken from (default: the current folder).
    #[staticmethod]
    #[pyo3(signature = (text, name = "<text>".to_string(), base = None))]
    fn from_text(
        py: Python<'_>,
        text: String,
        name: String,
        base: Option<PathBuf>,
    ) -> PyResult<Self> {
        guarded(|| {
            let base = match base {
                Some(b) => b,
                None => std::env::current_dir().unwrap_or_default(),
            };
            let inner = sc::parse_in(&text, &name, &base).map_err(|e| scenario_error(py, &e))?;
            Ok(Scenario {
                text,
                name,
                base,
                meshes: Vec::new(),
                inner,
            })
        })
    }

    /// The commented template `name` (`icedem new --list` lists them; so does
    /// `icedem.templates()`).
    #[staticmethod]
    fn template(py: Python<'_>, name: &str) -> PyResult<Self> {
        guarded(|| {
            let Some(t) = sc::templates::find(name) else {
                let names: Vec<&str> = sc::templates::TEMPLATES.iter().map(|t| t.name).collect();
                return Err(PyScenarioError::new_err(format!(
                    "no template called {name:?}; the templates are {}",
                    names.join(", ")
                )));
            };
            let standalone = t.standalone();
            let base = if standalone.files.is_empty() {
                std::env::current_dir().unwrap_or_default()
            } else {
                let base = template_base();
                for (rel, bytes) in &standalone.files {
                    let p = base.join(rel);
                    if let Some(dir) = p.parent() {
                        std::fs::create_dir_all(dir).map_err(crate::errors::run_error)?;
                    }
                    std::fs::write(&p, bytes).map_err(crate::errors::run_error)?;
                }
                base
            };
            let name = template_name(t.name);
            let inner =
                sc::parse_in(&standalone.text, &name, &base).map_err(|e| scenario_error(py, &e))?;
            Ok(Scenario {
                text: standalone.text,
                name,
                base,
                meshes: standalone.files,
                inner,
            })
        })
    }

    /// The TOML text, comments and order as written.
    #[getter]
    fn text(&self) -> &str {
        &self.text
    }

    /// The file name errors give (the path, or `<template NAME>`).
    #[getter(name)]
    fn py_name(&self) -> &str {
        &self.name
    }

    /// The title.
    #[getter]
    fn title(&self) -> &str {
        &self.inner.title
    }

    /// The scenario with every default filled in, as `scenario.resolved.toml` of a run.
    fn resolved(&self) -> String {
        sc::resolved_toml(&self.inner)
    }

    /// The value of the dotted key (`"ice.level.thickness"`) as written, or its default where
    /// the file leaves it out. `KeyError` for a key the scenario does not have.
    fn __getitem__(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let segs = segments(key)?;
        let doc = self.document()?;
        if let Some(item) = lookup(doc.as_item(), &segs) {
            return item_to_py(py, item);
        }
        let resolved = self.resolved().parse::<DocumentMut>().ok();
        match resolved.as_ref().and_then(|d| lookup(d.as_item(), &segs)) {
            Some(item) => item_to_py(py, item),
            None => Err(PyKeyError::new_err(key.to_string())),
        }
    }

    /// Sets the dotted key in the text (the line's comment kept) and validates the scenario:
    /// a value out of range raises `ScenarioError` located at it, and leaves the scenario as
    /// it was.
    fn __setitem__(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        guarded(|| {
            let segs = segments(key)?;
            let mut doc = self.document()?;
            let mut new = py_to_toml(value, self.takes_reals(key, &doc))?;
            let (last, parents) = segs
                .split_last()
                .ok_or_else(|| PyKeyError::new_err(key.to_string()))?;
            let parent = lookup_mut(doc.as_item_mut(), parents, key)?;
            let slot = lookup_mut(parent, &[last], key)?;
            if let Some(old) = slot.as_value() {
                *new.decor_mut() = old.decor().clone();
            }
            *slot = Item::Value(new);
            self.replace_text(py, doc.to_string())
        })
    }

    /// Removes the dotted key from the text (it then takes its default), validating again.
    fn __delitem__(&mut self, py: Python<'_>, key: &str) -> PyResult<()> {
        guarded(|| {
            let segs = segments(key)?;
            let mut doc = self.document()?;
            let (last, parents) = segs
                .split_last()
                .ok_or_else(|| PyKeyError::new_err(key.to_string()))?;
            let removed = match lookup_mut(doc.as_item_mut(), parents, key)? {
                Item::Table(t) => t.remove(last).is_some(),
                Item::Value(toml_edit::Value::InlineTable(t)) => t.remove(last).is_some(),
                _ => false,
            };
            if !removed {
                return Err(PyKeyError::new_err(key.to_string()));
            }
            self.replace_text(py, doc.to_string())
        })
    }

    fn __contains__(&self, key: &str) -> PyResult<bool> {
        let segs = segments(key)?;
        let doc = self.document()?;
        Ok(lookup(doc.as_item(), &segs).is_some())
    }

    /// What the file format says of a key: `{"description", "unit", "kind", "required"}`.
    fn describe(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyAny>> {
        let doc = self.document()?;
        let kind = doc
            .get("structure")
            .and_then(|s| s.get("kind"))
            .and_then(|k| k.as_str())
            .map(str::to_string);
        let kinds: Vec<(&str, &str)> = kind.iter().map(|k| ("structure", k.as_str())).collect();
        let d = sc::key_doc(key, &kinds).ok_or_else(|| {
            PyKeyError::new_err(format!("{key}: the scenario format has no such key"))
        })?;
        let dict = PyDict::new(py);
        dict.set_item("description", d.description)?;
        dict.set_item("unit", d.unit)?;
        let kind = match &d.kind {
            KeyKind::Number => "number".to_string(),
            KeyKind::Integer => "integer".to_string(),
            KeyKind::Text => "text".to_string(),
            KeyKind::Bool => "bool".to_string(),
            KeyKind::Choice(c) => {
                let choices = PyList::new(py, c.iter().map(|(k, _)| k.clone()))?;
                dict.set_item("choices", choices)?;
                "choice".to_string()
            }
            KeyKind::Vector(n) => format!("vector of {n}"),
            KeyKind::Other => "other".to_string(),
        };
        dict.set_item("kind", kind)?;
        dict.set_item("required", d.required)?;
        Ok(dict.into_any().unbind())
    }

    /// Writes the text (comments and order kept) to `path`, with the mesh files a template
    /// names beside it; the scenario then names that file in its errors.
    fn save(&mut self, path: PathBuf) -> PyResult<()> {
        guarded(|| {
            let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
            for (rel, bytes) in &self.meshes {
                let p = dir.join(rel);
                if let Some(d) = p.parent() {
                    std::fs::create_dir_all(d).map_err(crate::errors::run_error)?;
                }
                std::fs::write(&p, bytes)
                    .map_err(|e| crate::errors::run_error(format!("{}: {e}", p.display())))?;
            }
            std::fs::write(&path, &self.text)
                .map_err(|e| crate::errors::run_error(format!("{}: {e}", path.display())))?;
            self.name = path.display().to_string();
            self.base = std::env::current_dir().map_or_else(|_| dir.clone(), |c| c.join(&dir));
            Ok(())
        })
    }

    /// The derived quantities `icedem check` prints, as a dict (SI units, named by suffix).
    /// `timing` times a few steps for the wall-time estimate (about a second); `duration`
    /// overrides `run.duration` as `icedem check --duration` does.
    #[pyo3(signature = (threads = 0, duration = None, timing = true))]
    fn check(
        &self,
        py: Python<'_>,
        threads: usize,
        duration: Option<f64>,
        timing: bool,
    ) -> PyResult<Py<PyAny>> {
        let mut s = self.inner.clone();
        if let Some(d) = duration {
            crate::errors::check_duration(d)?;
            s.run.duration = d;
        }
        let name = self.name.clone();
        let value = py
            .detach(move || guarded(|| Ok(crate::check::derived(&name, &s, threads, timing))))?
            .map_err(PyScenarioError::new_err)?;
        json_to_py(py, &value)
    }

    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __repr__(&self) -> String {
        format!("<icedem.Scenario {} {:?}>", self.name, self.inner.title)
    }
}

/// `[(name, description)]` of every template.
#[pyfunction]
pub fn templates() -> Vec<(&'static str, &'static str)> {
    sc::templates::TEMPLATES
        .iter()
        .map(|t| (t.name, t.description))
        .collect()
}
