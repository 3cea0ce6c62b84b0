//! The scenario file: raw serde types, validation, schema and key reference.
//!
//! Each key is declared once, in [`raw`] (doc, unit, type, default and range); the tables of
//! plain keys with [`section::section!`], which gives their resolved structs and conversions
//! too. The schema ([`json_schema`]), the reference ([`key_reference`]), the editor's hints
//! ([`key_doc`]) and validation's defaults and ranges are all read from that declaration.
//!
//! [`parse`] reads a scenario in three stages, collecting every error of a stage before it
//! stops: TOML syntax (all recoverable syntax errors), structure (the spanned TOML tree is
//! walked against the JSON Schema of [`raw::RawScenario`]: unknown keys, missing keys, wrong
//! types, invalid enum values), then semantics ([`validate`]: every range and cross-field
//! rule of the doc comments in [`raw`]). Unknown keys, and bad values of optional keys, do not
//! stop the semantic stage: they are dropped and the rest of the file is still checked.

mod diagnostics;
pub mod model;
pub mod presets;
pub mod raw;
mod reference;
mod resolve;
pub(crate) mod schema;
mod schema_check;
pub mod section;
pub mod templates;
pub mod validate;

pub use diagnostics::{Diagnostic, ScenarioError};
// The one way a message cuts a quoted value ("…"), for the mesh importers too.
pub(crate) use diagnostics::shorten;
pub use model::*;
pub use reference::{key_doc, key_reference, KeyDoc, KeyKind};
pub use resolve::{resolved_toml, to_raw};
pub use schema::{json_schema, table_keys};

use std::path::Path;

use diagnostics::Locator;

/// Reads and validates the scenario file at `path`.
///
/// A relative mesh file (`structure.file`) is taken from the scenario file's folder, made
/// absolute, so the model (and its resolved TOML) names it wherever the program runs.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    // A FIFO or /dev/zero would block or read forever: only a regular file is read.
    let source = crate::files::check_regular_unnamed(path)
        .and_then(|_| std::fs::read_to_string(path))
        .map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let dir = std::env::current_dir().map_or_else(|_| dir.to_path_buf(), |cwd| cwd.join(dir));
    parse_in(&source, &path.display().to_string(), &dir)
}

/// Parses and validates scenario text; `file_name` is used in the diagnostics. A relative
/// mesh file (`structure.file`) is taken from the current folder and kept as written.
pub fn parse(source: &str, file_name: &str) -> Result<Scenario, ScenarioError> {
    parse_in(source, file_name, Path::new(""))
}

/// [`parse`], taking a relative mesh file from `base` (a scenario edited in a window, whose
/// file lives in `base`).
pub fn parse_in(source: &str, file_name: &str, base: &Path) -> Result<Scenario, ScenarioError> {
    let mut loc = Locator::new(file_name, source);

    // Stage 1: TOML syntax, every recoverable error.
    let (doc, syntax) = toml::de::DeTable::parse_recoverable(source);
    if !syntax.is_empty() {
        let mut diags: Vec<Diagnostic> = syntax
            .iter()
            .map(|e| {
                let offset = e.span().map_or(0, |s| s.start);
                loc.at_offset(
                    offset,
                    "",
                    None,
                    format!("TOML syntax: {}", e.message().trim()),
                )
            })
            .collect();
        sort(&mut diags);
        return Err(ScenarioError::Invalid(diags));
    }

    // Stage 2: structure, against the schema.
    let structural = schema_check::check(doc.get_ref(), schema::schema_value(), &mut loc);
    let mut diags = structural.diagnostics;
    if !structural.recoverable {
        sort(&mut diags);
        return Err(ScenarioError::Invalid(diags));
    }

    // Stage 3: deserialize (unknown keys dropped) and validate.
    let raw = toml::from_str::<toml::Table>(source).and_then(|mut table| {
        for path in &structural.prune {
            remove(&mut table, path);
        }
        toml::Value::Table(table).try_into::<raw::RawScenario>()
    });
    match raw {
        Ok(raw) => match validate::validate(&raw, &loc, base) {
            Ok(s) if diags.is_empty() => return Ok(s),
            Ok(_) => {}
            Err(more) => diags.extend(more),
        },
        // Dropping keys can leave a file serde rejects; its problems are already reported.
        Err(_) if !diags.is_empty() => {}
        // The schema walk should have caught this; report serde's message all the same.
        Err(e) => {
            let offset = e.span().map_or(0, |s| s.start);
            diags.push(loc.at_offset(offset, "", None, e.message().trim().to_string()));
        }
    }
    if diags.is_empty() {
        // Unreachable in practice: every rejection comes with a diagnostic.
        diags.push(loc.at_offset(0, "", None, "is not a valid scenario".to_string()));
    }
    sort(&mut diags);
    Err(ScenarioError::Invalid(diags))
}

fn sort(diags: &mut [Diagnostic]) {
    diags.sort_by(|a, b| (a.line, a.column, &a.key_path).cmp(&(b.line, b.column, &b.key_path)));
}

/// Removes the key at `path` (segments from the root) from `table`.
fn remove(table: &mut toml::Table, path: &[String]) {
    match path {
        [] => {}
        [last] => {
            table.remove(last);
        }
        [first, rest @ ..] => {
            if let Some(toml::Value::Table(t)) = table.get_mut(first) {
                remove(t, rest);
            }
        }
    }
}

#[cfg(test)]
mod brash_tests;
#[cfg(test)]
mod domain_tests;
#[cfg(test)]
mod fuzz_tests;
#[cfg(test)]
mod ice_body_tests;
#[cfg(test)]
mod structure_tests;
#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;
