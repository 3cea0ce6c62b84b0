//! The study file (TOML): the base scenario, the fixed keys, the design (a grid or a Monte
//! Carlo sample) and the report's settings, read with every problem located at its line.
//!
//! ```toml
//! title = "Cylinder: thickness × diameter"
//! base = "level-cylinder.toml"          # or a [base] table holding the scenario itself
//! [set]                                 # fixed keys, on every point
//! "run.duration" = 0.5
//! [grid]                                # the full factorial of the lists (zip = true: paired)
//! "ice.level.thickness" = [0.2, 0.3, 0.4]
//! "structure.radius" = [0.25, 0.4, 0.5]
//! [report]
//! exceedance_probability = 0.01
//! ```

use super::design::{key, Errors};
pub use super::design::{Design, MAX_POINTS};
use super::schema;
pub use super::schema::{DEFAULT_CR, DEFAULT_EXCEEDANCE, VERSION};
use super::{Key, StudyError};
use std::path::{Path, PathBuf};
use toml_edit::{Table, Value};

/// A study, read and checked; its points come from [`super::points`].
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file as given.
    pub file: PathBuf,
    /// The study file's text.
    pub source: String,
    /// Free text for the report's title.
    pub title: String,
    /// The scenario every point starts from.
    pub base: Base,
    /// Keys set on every point, with their values.
    pub set: Vec<(Key, Value)>,
    /// How the points vary.
    pub design: Design,
    /// Exceedance probability of the load the report states (Monte Carlo) [-].
    pub exceedance_probability: f64,
    /// ISO 19906 ice strength coefficient C_R for the table's crushing load [Pa].
    pub cr: f64,
}

/// The scenario every point starts from.
#[derive(Debug, Clone)]
pub struct Base {
    /// Its TOML text.
    pub text: String,
    /// The name its diagnostics carry (its file, or `study.toml [base]`).
    pub name: String,
    /// The folder its relative mesh paths are taken from (absolute).
    pub dir: PathBuf,
    /// Whether it is the study file's own `[base]` table (its keys are then located in the
    /// study file under `base.`).
    pub inline: bool,
}

/// Reads and checks the study file at `path`.
pub fn load(path: &Path) -> Result<Study, StudyError> {
    let source = crate::files::check_regular_unnamed(path)
        .and_then(|_| std::fs::read_to_string(path))
        .map_err(|source| StudyError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let dir = std::env::current_dir().map_or_else(|_| dir.to_path_buf(), |cwd| cwd.join(dir));
    parse(&source, path, &dir)
}

/// Parses study text; `file` names it in diagnostics, `dir` is the folder a relative `base`
/// is taken from.
pub fn parse(source: &str, file: &Path, dir: &Path) -> Result<Study, StudyError> {
    let name = file.display().to_string();
    let mut errs = Errors::new(&name, source);
    let doc = match toml_edit::Document::parse(source) {
        Ok(d) => d,
        Err(e) => {
            errs.at(
                e.span(),
                "",
                None,
                format!("TOML syntax: {}", e.message().trim()),
            );
            return Err(StudyError::Invalid(errs.list));
        }
    };
    let root = doc.as_table();
    let known = schema::keys("");
    for (k, item) in root.iter() {
        if !known.contains(&k) {
            errs.item(
                item,
                k,
                format!("is not a study key (expected one of {})", known.join(", ")),
            );
        }
    }
    if let Some(v) = root.get("version") {
        if v.as_integer() != Some(VERSION) {
            errs.item(
                v,
                "version",
                format!("must be {VERSION}: this program reads study files of version {VERSION}"),
            );
        }
    }
    let title = match root.get("title") {
        None => String::new(),
        Some(t) => t.as_str().map(str::to_string).unwrap_or_else(|| {
            errs.item(t, "title", "must be a string");
            String::new()
        }),
    };
    let base = base(root, &name, dir, &mut errs);
    let set = root.get("set").map_or_else(Vec::new, |item| {
        let mut set = Vec::new();
        match item.as_table_like() {
            Some(t) => {
                for (k, v) in t.iter() {
                    match v.as_value() {
                        Some(val) => set.push((key(source, k, v), val.clone())),
                        None => errs.item(v, &format!("set.{k}"), "must be a value"),
                    }
                }
            }
            None => errs.item(
                item,
                "set",
                "must be a table of dotted keys and their values",
            ),
        }
        set
    });
    let design = design(root, &mut errs);
    let (exceedance_probability, cr) = report_settings(root, &mut errs);
    match (base, design, errs.list.is_empty()) {
        (Some(base), Some(design), true) => Ok(Study {
            file: file.to_path_buf(),
            source: source.to_string(),
            title,
            base,
            set,
            design,
            exceedance_probability,
            cr,
        }),
        _ => Err(StudyError::Invalid(errs.list)),
    }
}

/// The `base` key: a scenario file (relative to the study file) or a `[base]` table.
fn base(root: &Table, name: &str, dir: &Path, errs: &mut Errors) -> Option<Base> {
    let Some(item) = root.get("base") else {
        errs.at(
            Some(0..0),
            "base",
            None,
            "is missing: give the scenario the points start from, base = \"scenario.toml\" (or a [base] table holding it)",
        );
        return None;
    };
    if let Some(path) = item.as_str() {
        let full = dir.join(path);
        let text =
            crate::files::check_regular_unnamed(&full).and_then(|_| std::fs::read_to_string(&full));
        return match text {
            Ok(text) => Some(Base {
                text,
                name: path.to_string(),
                dir: full
                    .parent()
                    .map_or_else(|| dir.to_path_buf(), Path::to_path_buf),
                inline: false,
            }),
            Err(e) => {
                errs.item(
                    item,
                    "base",
                    format!("cannot be read ({}): {e}", full.display()),
                );
                None
            }
        };
    }
    match item.as_table() {
        Some(t) => {
            let mut t = t.clone();
            t.set_implicit(true);
            t.decor_mut().clear();
            Some(Base {
                text: toml_edit::DocumentMut::from(t).to_string(),
                name: format!("{name} [base]"),
                dir: dir.to_path_buf(),
                inline: true,
            })
        }
        None => {
            errs.item(
                item,
                "base",
                "must be a scenario file's path (a string) or a [base] table holding the scenario",
            );
            None
        }
    }
}

/// The `[grid]` or `[monte_carlo]` table: exactly one of them.
fn design(root: &Table, errs: &mut Errors) -> Option<Design> {
    match (root.get("grid"), root.get("monte_carlo")) {
        (Some(g), None) => super::grid::read(g, errs),
        (None, Some(m)) => super::monte_carlo::read(m, errs),
        (Some(_), Some(m)) => {
            errs.item(
                m,
                "monte_carlo",
                "cannot be combined with [grid]: a study is either a grid or a Monte Carlo sample",
            );
            None
        }
        (None, None) => {
            errs.at(
                Some(0..0),
                "",
                None,
                "the study has no design: add a [grid] table of lists or a [monte_carlo] table of distributions",
            );
            None
        }
    }
}

/// `[report] exceedance_probability` and `[standards] cr`, their defaults and ranges those
/// the schema declares ([`schema`]).
fn report_settings(root: &Table, errs: &mut Errors) -> (f64, f64) {
    let p = number_setting(root, "report", "exceedance_probability", errs);
    let cr = number_setting(root, "standards", "cr", errs);
    (p.unwrap_or(DEFAULT_EXCEEDANCE), cr.unwrap_or(DEFAULT_CR))
}

/// The number `key` of the table `table` (whose other keys are reported as unknown): its
/// value, or `None` where it is absent or breaks its range (reported at its line).
fn number_setting(root: &Table, table: &str, key: &str, errs: &mut Errors) -> Option<f64> {
    let item = root.get(table)?;
    let Some(t) = item.as_table_like() else {
        errs.item(item, table, "must be a table");
        return None;
    };
    let known = schema::keys(table);
    for (k, v) in t.iter() {
        if !known.contains(&k) {
            errs.item(
                v,
                &format!("{table}.{k}"),
                format!("is not a key of [{table}] (expected {})", known.join(", ")),
            );
        }
    }
    let v = t.get(key)?;
    let rule = schema::number_rule(table, key);
    let unit = schema::unit(table, key).map_or(String::new(), |u| format!(" [{u}]"));
    match super::design::number(v) {
        Some(x) if x.is_finite() && rule.broken_by(x).is_none() => Some(x),
        Some(x) if x.is_finite() => {
            let broken = rule.broken_by(x).unwrap_or_default();
            errs.item(v, &format!("{table}.{key}"), format!("{broken}{unit}"));
            None
        }
        _ => {
            // "must be > 0" → "must be a number > 0".
            let range =
                rule.range_text()
                    .map_or(String::new(), |r| match r.strip_prefix("must be ") {
                        Some(r) => format!(" {r}"),
                        None => format!(" that {r}"),
                    });
            let rule = format!("must be a number{range}{unit}");
            errs.item(v, &format!("{table}.{key}"), rule);
            None
        }
    }
}
