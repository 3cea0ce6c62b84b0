//! A point's scenario: the base scenario's TOML with the study's fixed keys and the point's
//! values written in by their dotted paths (`toml_edit`, so the rest of the file, comments
//! included, stays as written), then parsed by the scenario parser itself. Its errors are
//! moved onto the study file: an error at a key the study sets or varies points at that key's
//! line in the study file and names the point.

use super::file::{Design, Study};
use super::{Key, Point, StudyDiagnostic, StudyError};
use crate::scenario::{self, Diagnostic, Scenario};
use toml_edit::{DocumentMut, Item, Value};

/// A point with its scenario.
#[derive(Debug, Clone)]
pub struct PointScenario {
    /// The point.
    pub point: Point,
    /// Its scenario, validated.
    pub scenario: Scenario,
}

/// The points of `study`, without scenarios.
pub fn point_list(study: &Study) -> Result<Vec<Point>, StudyError> {
    let rows: Vec<Vec<Value>> = match &study.design {
        Design::Grid { values, zip, .. } => {
            let lengths: Vec<usize> = values.iter().map(Vec::len).collect();
            super::grid::combinations(&lengths, *zip)
                .into_iter()
                .map(|idx| idx.iter().zip(values).map(|(&i, v)| v[i].clone()).collect())
                .collect()
        }
        Design::MonteCarlo {
            samples,
            seed,
            draws,
        } => {
            let dists: Vec<_> = draws.iter().map(|(_, d)| *d).collect();
            let rows = super::monte_carlo::sample(&dists, *samples, *seed).map_err(|k| {
                let key = &draws[k].0;
                StudyError::Invalid(vec![at_key(
                    study,
                    key,
                    None,
                    format!(
                        "holds almost none of its distribution between its bounds: {} draws in a row fell outside",
                        super::monte_carlo::MAX_TRIES
                    ),
                )])
            })?;
            rows.into_iter()
                .map(|r| r.into_iter().map(|x| Value::from(round6(x))).collect())
                .collect()
        }
    };
    let keys = study.design.keys();
    let width = rows.len().saturating_sub(1).to_string().len().max(4);
    Ok(rows
        .into_iter()
        .enumerate()
        .map(|(i, r)| Point {
            id: format!("{i:0width$}"),
            values: keys.iter().map(|k| k.to_string()).zip(r).collect(),
        })
        .collect())
}

/// `x` to six significant digits: the drawn values are written into the points' files and
/// the table, and read as typed.
fn round6(x: f64) -> f64 {
    format!("{x:.5e}").parse().unwrap_or(x)
}

/// Every point of `study` with its validated scenario; every problem of every point at once.
pub fn points(study: &Study) -> Result<Vec<PointScenario>, StudyError> {
    let list = point_list(study)?;
    let base = match study.base.text.parse::<DocumentMut>() {
        Ok(d) => d,
        Err(e) => {
            // The scenario parser says it best, with its location.
            return match scenario::parse_in(&study.base.text, &study.base.name, &study.base.dir) {
                Err(err) => Err(StudyError::Invalid(
                    err.diagnostics().iter().map(|d| plain(d.clone())).collect(),
                )),
                Ok(_) => Err(StudyError::Invalid(vec![plain(Diagnostic {
                    file: study.base.name.clone(),
                    line: 1,
                    column: 1,
                    key_path: String::new(),
                    value: None,
                    rule: format!("TOML syntax: {e}"),
                    unit: None,
                })])),
            };
        }
    };
    let mut out = Vec::new();
    let mut problems: Vec<StudyDiagnostic> = Vec::new();
    for point in list {
        match point_scenario(study, &base, &point) {
            Ok(s) => out.push(PointScenario { point, scenario: s }),
            Err(mut d) => problems.append(&mut d),
        }
    }
    if problems.is_empty() {
        return Ok(out);
    }
    Err(StudyError::Invalid(dedupe(problems, out.len())))
}

/// One point's scenario, or its problems.
fn point_scenario(
    study: &Study,
    base: &DocumentMut,
    point: &Point,
) -> Result<Scenario, Vec<StudyDiagnostic>> {
    let label = format!("{} ({})", point.id, point.describe());
    let mut doc = base.clone();
    let keys = point_keys(study);
    let mut errs = Vec::new();
    let values = study
        .set
        .iter()
        .map(|(k, v)| (k, v))
        .chain(point.values.iter().zip(&keys).map(|((_, v), k)| (*k, v)));
    for (key, value) in values {
        if let Err(rule) = set(&mut doc, &key.path, value) {
            errs.push(StudyDiagnostic {
                point: Some(label.clone()),
                ..at_key(study, key, Some(super::value_text(value)), rule)
            });
        }
    }
    if !errs.is_empty() {
        return Err(errs);
    }
    let text = doc.to_string();
    let name = format!("{} (point {})", study.base.name, point.id);
    scenario::parse_in(&text, &name, &study.base.dir).map_err(|e| {
        let all_keys: Vec<&Key> = study
            .set
            .iter()
            .map(|(k, _)| k)
            .chain(keys.iter().copied())
            .collect();
        e.diagnostics()
            .iter()
            .map(|d| relocate(study, &all_keys, d, &label))
            .collect()
    })
}

/// The design's keys, in order.
fn point_keys(study: &Study) -> Vec<&Key> {
    match &study.design {
        Design::Grid { keys, .. } => keys.iter().collect(),
        Design::MonteCarlo { draws, .. } => draws.iter().map(|(k, _)| k).collect(),
    }
}

/// A diagnostic of a point's scenario, moved onto the study file where it concerns a key the
/// study sets (a varied key, a fixed key, or a key of an inline `[base]`).
fn relocate(study: &Study, keys: &[&Key], d: &Diagnostic, label: &str) -> StudyDiagnostic {
    let under = |k: &str| {
        d.key_path == k
            || d.key_path.starts_with(&format!("{k}."))
            || d.key_path.starts_with(&format!("{k}["))
            || (!d.key_path.is_empty() && k.starts_with(&format!("{}[", d.key_path)))
    };
    let mut moved = d.clone();
    if let Some(k) = keys.iter().find(|k| under(&k.path)) {
        moved.file = study.file.display().to_string();
        moved.line = k.line;
        moved.column = k.column;
        // The study's key, or a key under it: say which.
        if moved.key_path != k.path {
            moved.rule = format!("{} (set by {})", moved.rule, k.path);
        }
    } else if study.base.inline {
        if let Some((line, column)) = inline_location(study, &d.key_path) {
            moved.file = study.file.display().to_string();
            moved.line = line;
            moved.column = column;
        }
    }
    StudyDiagnostic {
        point: Some(label.to_string()),
        diagnostic: moved,
    }
}

/// Where the study file's `[base]` table holds `key_path` (its deepest table or value).
fn inline_location(study: &Study, key_path: &str) -> Option<(usize, usize)> {
    let doc = toml_edit::Document::parse(study.source.as_str()).ok()?;
    let mut item = doc.get("base")?;
    let mut span = item.span();
    for part in key_path.split('.') {
        let part = part.split('[').next().unwrap_or(part);
        match item.as_table_like().and_then(|t| t.get(part)) {
            Some(next) => {
                item = next;
                span = item.span().or(span);
            }
            None => break,
        }
    }
    span.map(|s| super::locate(&study.source, s.start))
}

/// A diagnostic without a point.
fn plain(d: Diagnostic) -> StudyDiagnostic {
    StudyDiagnostic {
        point: None,
        diagnostic: d,
    }
}

/// A problem located at `key` in the study file.
pub(crate) fn at_key(
    study: &Study,
    key: &Key,
    value: Option<String>,
    rule: String,
) -> StudyDiagnostic {
    plain(Diagnostic {
        file: study.file.display().to_string(),
        line: key.line,
        column: key.column,
        key_path: key.path.clone(),
        value,
        rule,
        unit: None,
    })
}

/// The same problem of every point is said once, without a point (it is the base's or a
/// fixed key's); the same problem of some points is said for the first of them.
fn dedupe(problems: Vec<StudyDiagnostic>, valid_points: usize) -> Vec<StudyDiagnostic> {
    let mut out: Vec<(StudyDiagnostic, usize)> = Vec::new();
    for p in problems {
        match out.iter_mut().find(|(q, _)| q.diagnostic == p.diagnostic) {
            Some((_, n)) => *n += 1,
            None => out.push((p, 1)),
        }
    }
    let points = out.iter().map(|(_, n)| *n).max().unwrap_or(0) + valid_points;
    out.into_iter()
        .map(|(mut d, n)| {
            if n > 1 && n == points && valid_points == 0 {
                d.point = None;
            } else if n > 1 {
                if let Some(p) = &mut d.point {
                    p.push_str(&format!(" and {} more points", n - 1));
                }
            }
            d
        })
        .collect()
}

/// Writes `value` at dotted `path` of `doc`, making missing tables; an error says why not.
pub fn set(doc: &mut DocumentMut, path: &str, value: &Value) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("`{path}` is not a dotted key path (an empty part)"));
    }
    let (last, tables) = parts.split_last().ok_or("an empty key")?;
    let mut table: &mut dyn toml_edit::TableLike = doc.as_table_mut();
    for (i, part) in tables.iter().enumerate() {
        if table.get(part).is_none() {
            let mut t = toml_edit::Table::new();
            t.set_implicit(true);
            table.insert(part, Item::Table(t));
        }
        table = match table.get_mut(part).and_then(Item::as_table_like_mut) {
            Some(t) => t,
            None => {
                return Err(format!(
                    "cannot be set: {} is not a table in the base scenario",
                    parts[..=i].join(".")
                ))
            }
        };
    }
    let mut new = value.clone();
    // `velocity[0]`: one element of an array the base holds.
    if let Some((name, index)) = last.strip_suffix(']').and_then(|l| l.split_once('[')) {
        let index: usize = index
            .parse()
            .map_err(|_| format!("`{last}`: the index must be a whole number"))?;
        let Some(array) = table.get_mut(name).and_then(Item::as_array_mut) else {
            return Err(format!(
                "cannot be set: {} is not a list in the base scenario",
                path.trim_end_matches(&format!("[{index}]"))
            ));
        };
        let len = array.len();
        let Some(old) = array.get_mut(index) else {
            return Err(format!(
                "cannot be set: the list in the base scenario has {len} elements (indices 0..{})",
                len.saturating_sub(1)
            ));
        };
        *new.decor_mut() = old.decor().clone();
        *old = new;
        return Ok(());
    }
    match table.get_mut(last) {
        Some(Item::Value(old)) => {
            *new.decor_mut() = old.decor().clone();
            *old = new;
        }
        Some(Item::None) | None => {
            new.decor_mut().clear();
            table.insert(last, Item::Value(new));
        }
        Some(_) => {
            return Err(format!(
                "cannot be set to a value: {path} is a table in the base scenario"
            ))
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    // Rule: a dotted key replaces the base's value in place (keeping its comment) or adds it.
    use super::*;

    #[test]
    fn set_keeps_comments_and_adds_missing_keys() {
        let mut doc: DocumentMut = "[ice.level]\nthickness = 0.25 # h\n".parse().unwrap();
        set(&mut doc, "ice.level.thickness", &Value::from(0.4)).unwrap();
        set(&mut doc, "run.duration", &Value::from(0.5)).unwrap();
        let text = doc.to_string();
        assert!(text.contains("thickness = 0.4 # h"), "{text}");
        assert!(text.contains("[run]\nduration = 0.5"), "{text}");
        assert!(set(&mut doc, "ice.level.thickness.x", &Value::from(1.0)).is_err());
        assert!(set(&mut doc, "ice..x", &Value::from(1.0)).is_err());
        let mut doc: DocumentMut = "[ice.level]\nvelocity = [1.0, 0.0, 0.0]\n".parse().unwrap();
        set(&mut doc, "ice.level.velocity[0]", &Value::from(0.5)).unwrap();
        assert!(
            doc.to_string().contains("velocity = [0.5, 0.0, 0.0]"),
            "{doc}"
        );
        assert!(set(&mut doc, "ice.level.velocity[3]", &Value::from(0.5)).is_err());
    }
}
