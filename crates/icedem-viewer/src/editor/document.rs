//! A scenario file being edited: its TOML as a `toml_edit` document, so the user's comments,
//! blank lines, key order and number spellings survive every edit and every save; and its
//! check by the same parser and validator as `icedem check`
//! ([`icedem::scenario::parse_in`]).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use icedem::scenario::{templates, Diagnostic, Scenario, ScenarioError};
use toml_edit::{DocumentMut, Item, Table, Value};

/// A scenario document.
#[derive(Debug, Clone)]
pub struct Document {
    doc: DocumentMut,
    /// The file it was read from or saved to last, if any.
    pub path: Option<PathBuf>,
    /// Edits not saved yet.
    pub modified: bool,
}

/// What the validator says of a document.
#[derive(Debug, Clone, Default)]
pub struct Check {
    /// The scenario, when the document is valid.
    pub scenario: Option<Scenario>,
    /// Each problem's text by key path (`ice.level.thickness`); `""` for problems of no
    /// one key (TOML syntax, a file that cannot be read).
    pub by_key: HashMap<String, Vec<String>>,
    /// Every problem as `icedem check` prints it, in file order.
    pub all: Vec<String>,
}

impl Check {
    /// The problems of `key` and of the keys under it, as sentences.
    pub fn of(&self, key: &str) -> Vec<&str> {
        let mut out = Vec::new();
        for (k, v) in &self.by_key {
            if k == key || k.strip_prefix(key).is_some_and(|r| r.starts_with('.')) {
                out.extend(v.iter().map(String::as_str));
            }
        }
        out.sort_unstable();
        out
    }
}

/// The sentence shown beside a field: the value, the rule and the unit, without the key.
fn sentence(d: &Diagnostic) -> String {
    let mut s = String::new();
    if let Some(v) = &d.value {
        s.push_str(v);
        s.push(' ');
    }
    s.push_str(&d.rule);
    if let Some(u) = d.unit.as_deref().filter(|u| *u != "-") {
        s.push_str(&format!(" [{u}]"));
    }
    s
}

impl Document {
    /// Reads TOML text; a syntax error is refused with its message.
    pub fn parse(text: &str, path: Option<PathBuf>) -> Result<Document, String> {
        let doc = text
            .parse::<DocumentMut>()
            .map_err(|e| format!("TOML syntax: {e}"))?;
        Ok(Document {
            doc,
            path,
            modified: false,
        })
    }

    /// Reads a scenario file.
    pub fn open(path: &Path) -> Result<Document, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Document::parse(&text, Some(path.to_path_buf()))
            .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// A new document from the template `name`, as `icedem new` writes it (a mesh file named
    /// by its absolute path), not saved anywhere yet.
    pub fn template(name: &str) -> Option<Document> {
        let t = templates::find(name)?;
        let text = t.with_absolute_paths(Path::new(templates::TEMPLATES_DIR));
        Document::parse(&text, None).ok()
    }

    /// The TOML text.
    pub fn text(&self) -> String {
        self.doc.to_string()
    }

    /// Writes the TOML to `path` (atomically: an interrupted save leaves the old file) and
    /// makes it the document's file.
    pub fn save(&mut self, path: &Path) -> Result<(), String> {
        icedem::output::write_atomic(path, self.text().as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        self.path = Some(path.to_path_buf());
        self.modified = false;
        Ok(())
    }

    /// The folder relative mesh files are taken from: the file's, else the current one.
    fn base(&self) -> PathBuf {
        let dir = self
            .path
            .as_deref()
            .and_then(Path::parent)
            .unwrap_or(Path::new(""));
        std::env::current_dir().map_or_else(|_| dir.to_path_buf(), |cwd| cwd.join(dir))
    }

    /// Checks the document as `icedem check` checks its file.
    pub fn check(&self) -> Check {
        let name = self
            .path
            .as_ref()
            .map_or("(unsaved scenario)".into(), |p| p.display().to_string());
        match icedem::scenario::parse_in(&self.text(), &name, &self.base()) {
            Ok(s) => Check {
                scenario: Some(s),
                ..Check::default()
            },
            Err(e) => {
                let mut c = Check::default();
                if let ScenarioError::Io { .. } = e {
                    c.all.push(e.to_string());
                    c.by_key
                        .entry(String::new())
                        .or_default()
                        .push(e.to_string());
                }
                for d in e.diagnostics() {
                    c.all.push(d.to_string());
                    c.by_key
                        .entry(d.key_path.clone())
                        .or_default()
                        .push(sentence(d));
                }
                c
            }
        }
    }

    /// The table at the key path of `segs`, if present; a segment `name[i]` is the `i`-th
    /// table of an array of tables (as the validator names it: `structure.parts[0]`).
    fn table_at(&self, segs: &[&str]) -> Option<&dyn toml_edit::TableLike> {
        let mut t: &dyn toml_edit::TableLike = self.doc.as_table();
        for seg in segs {
            let (name, index) = split_index(seg);
            let item = t.get(name)?;
            t = match (index, item) {
                (None, item) => item.as_table_like()?,
                (Some(i), Item::ArrayOfTables(a)) => a.get(i)?,
                (Some(i), Item::Value(Value::Array(a))) => a.get(i)?.as_inline_table()?,
                _ => return None,
            };
        }
        Some(t)
    }

    /// The item at a dotted key path (`ice.level.thickness`, `structure.parts[0].radius`),
    /// if present.
    pub fn get(&self, key: &str) -> Option<&Item> {
        let segs: Vec<&str> = key.split('.').collect();
        let (last, parents) = segs.split_last()?;
        let (name, index) = split_index(last);
        if index.is_some() {
            // One table of an array is no `Item`; its keys are.
            return None;
        }
        self.table_at(parents)?.get(name)
    }

    /// How many tables the array of tables `key` holds (`structure.parts`).
    pub fn tables_len(&self, key: &str) -> usize {
        match self.get(key) {
            Some(Item::ArrayOfTables(a)) => a.len(),
            Some(Item::Value(Value::Array(a))) => a.len(),
            _ => 0,
        }
    }

    /// Appends `table` to the array of tables `key`, made where missing.
    pub fn push_table(&mut self, key: &str, mut table: Table) {
        let Some((t, last)) = self.parent_mut(key) else {
            return;
        };
        table.set_implicit(false);
        match t.get_mut(&last) {
            Some(Item::ArrayOfTables(a)) => a.push(table),
            Some(Item::Value(Value::Array(a))) => a.push(table.into_inline_table()),
            _ => {
                let mut a = toml_edit::ArrayOfTables::new();
                a.push(table);
                t.insert(&last, Item::ArrayOfTables(a));
            }
        }
        self.modified = true;
    }

    /// Removes the `i`-th table of the array of tables `key`.
    pub fn remove_table(&mut self, key: &str, i: usize) {
        let Some((t, last)) = self.parent_mut(key) else {
            return;
        };
        let removed = match t.get_mut(&last) {
            Some(Item::ArrayOfTables(a)) if i < a.len() => {
                a.remove(i);
                true
            }
            Some(Item::Value(Value::Array(a))) if i < a.len() => {
                a.remove(i);
                true
            }
            _ => false,
        };
        self.modified |= removed;
    }

    /// Whether the document has `key` (a value or a table).
    pub fn has(&self, key: &str) -> bool {
        self.get(key).is_some_and(|i| !i.is_none())
    }

    /// The value at `key` as TOML text (`0.25`, `"cone"`, `[1.0, 0.0, 0.0]`), as written.
    pub fn value_text(&self, key: &str) -> Option<String> {
        let v = self.get(key)?.as_value()?;
        Some(v.to_string().trim().to_string())
    }

    /// A number at `key` (a float or an integer).
    pub fn number(&self, key: &str) -> Option<f64> {
        let v = self.get(key)?.as_value()?;
        v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
    }

    /// A string at `key`.
    pub fn string(&self, key: &str) -> Option<String> {
        Some(self.get(key)?.as_value()?.as_str()?.to_string())
    }

    /// The table holding `key`, created (as a `[section]`) where missing; a segment
    /// `name[i]` must name a table of an array that is there.
    fn parent_mut(&mut self, key: &str) -> Option<(&mut dyn toml_edit::TableLike, String)> {
        let mut segs: Vec<&str> = key.split('.').collect();
        let last = segs.pop()?.to_string();
        let mut t: &mut dyn toml_edit::TableLike = self.doc.as_table_mut();
        for seg in segs {
            let (name, index) = split_index(seg);
            if index.is_none() && !t.contains_key(name) {
                let mut new = Table::new();
                new.set_implicit(true);
                t.insert(name, Item::Table(new));
            }
            let item = t.get_mut(name)?;
            t = match (index, item) {
                (None, item) => item.as_table_like_mut()?,
                (Some(i), Item::ArrayOfTables(a)) => a.get_mut(i)?,
                (Some(i), Item::Value(Value::Array(a))) => a.get_mut(i)?.as_inline_table_mut()?,
                _ => return None,
            };
        }
        Some((t, last))
    }

    /// Sets `key` to the TOML value `text` (`0.3`, `2e9`, `"cone"`, `[1, 0, 0]`), keeping the
    /// comment and spacing of the value it replaces. A text that is no TOML value is refused
    /// with the reason.
    pub fn set_text(&mut self, key: &str, text: &str) -> Result<(), String> {
        let mut value: Value = text
            .trim()
            .parse()
            .map_err(|_| format!("`{}` is not a value", text.trim()))?;
        let (t, last) = self
            .parent_mut(key)
            .ok_or_else(|| format!("{key} is not a key of a table"))?;
        match t.get_mut(&last) {
            Some(Item::Value(old)) => {
                *value.decor_mut() = old.decor().clone();
                *old = value;
            }
            _ => {
                t.insert(&last, Item::Value(value));
            }
        }
        self.modified = true;
        Ok(())
    }

    /// Removes `key` (a value or a whole table); nothing happens where it is absent.
    pub fn remove(&mut self, key: &str) {
        if let Some((t, last)) = self.parent_mut(key) {
            if t.remove(&last).is_some() {
                self.modified = true;
            }
        }
    }

    /// Puts the table `key` of `from` into this document in place of its own, comments and
    /// all (a template's `[ice.floes]` when the user switches from level ice to floes).
    pub fn copy_table(&mut self, key: &str, from: &Document) {
        let Some(item) = from.get(key).cloned() else {
            return;
        };
        if let Some((t, last)) = self.parent_mut(key) {
            t.insert(&last, item);
            self.modified = true;
        }
    }
}

/// A key path's segment as its name and, for `name[i]`, the index of a table in an array.
fn split_index(seg: &str) -> (&str, Option<usize>) {
    seg.strip_suffix(']')
        .and_then(|s| s.split_once('['))
        .and_then(|(name, i)| Some((name, Some(i.parse().ok()?))))
        .unwrap_or((seg, None))
}

#[cfg(test)]
mod tests {
    // Rule: edits keep the rest of the file as written, and a saved template is the template.
    use super::*;

    #[test]
    fn every_template_saves_unchanged_and_checks() {
        let dir = tempfile::tempdir().unwrap();
        for t in templates::TEMPLATES {
            let mut d = Document::template(t.name).unwrap();
            let path = dir.path().join(format!("{}.toml", t.name));
            d.save(&path).unwrap();
            let written = t.with_absolute_paths(Path::new(templates::TEMPLATES_DIR));
            assert_eq!(
                std::fs::read_to_string(&path).unwrap(),
                written,
                "{}",
                t.name
            );
            // Opened again and saved unchanged: the same text.
            let mut again = Document::open(&path).unwrap();
            again.save(&path).unwrap();
            assert_eq!(
                std::fs::read_to_string(&path).unwrap(),
                written,
                "{}",
                t.name
            );
            assert!(
                d.check().scenario.is_some(),
                "{}: {:?}",
                t.name,
                d.check().all
            );
        }
    }

    #[test]
    fn an_edit_keeps_comments_and_spelling_and_is_checked() {
        let mut d = Document::template("level-cone").unwrap();
        let before = d.text();
        let old = d.value_text("ice.level.thickness").unwrap();
        d.set_text("ice.level.thickness", "-0.5").unwrap();
        let after = d.text();
        // Only the value changed: every other line, the comments included, is as it was.
        let changed: Vec<(&str, &str)> = before
            .lines()
            .zip(after.lines())
            .filter(|(a, b)| a != b)
            .collect();
        assert_eq!(changed.len(), 1, "{changed:?}");
        assert!(changed[0].0.contains(&old) && changed[0].1.contains("-0.5"));
        let c = d.check();
        assert!(c.scenario.is_none());
        let e = c.of("ice.level.thickness");
        assert!(e.iter().any(|m| m.contains("must be > 0")), "{e:?}");
        // A spelling of the user's is kept.
        d.set_text("element.youngs_modulus", "2e9").unwrap();
        assert_eq!(d.value_text("element.youngs_modulus").unwrap(), "2e9");
        assert_eq!(d.number("element.youngs_modulus"), Some(2e9));
        assert!(d.set_text("ice.level.thickness", "0.3 m").is_err());
    }

    #[test]
    fn the_parts_of_a_composite_are_keys_like_any() {
        let mut d = Document::template("jack-up").unwrap();
        let n = d.tables_len("structure.parts");
        assert_eq!(n, 4);
        assert_eq!(d.string("structure.parts[3].name").as_deref(), Some("hull"));
        d.set_text("structure.parts[0].waterline_diameter", "1.4")
            .unwrap();
        assert_eq!(
            d.value_text("structure.parts[0].waterline_diameter")
                .as_deref(),
            Some("1.4")
        );
        // The comment above the key stays.
        assert!(d.text().contains(
            "# Widest diameter, at the still-water level z = 0 [m].\nwaterline_diameter = 1.4\n"
        ));
        d.set_text("structure.parts[1].waterline_diameter", "-1")
            .unwrap();
        let c = d.check();
        let e = c.of("structure.parts[1]");
        assert!(e.iter().any(|m| m.contains("must be > 0")), "{:?}", c.all);
        d.set_text("structure.parts[1].waterline_diameter", "1.2")
            .unwrap();
        d.remove_table("structure.parts", 2);
        let mut t = Table::new();
        t.insert("kind", toml_edit::value("cylinder"));
        t.insert("name", toml_edit::value("pile"));
        t.insert("position", Item::Value("[1.5, 0.0, -2.0]".parse().unwrap()));
        t.insert("radius", toml_edit::value(0.3));
        t.insert("height", toml_edit::value(4.0));
        d.push_table("structure.parts", t);
        assert_eq!(d.tables_len("structure.parts"), 4);
        let c = d.check();
        assert!(c.scenario.is_some(), "{:?}\n{}", c.all, d.text());
        let names: Vec<String> = match &c.scenario.unwrap().structure.shape {
            icedem::scenario::Shape::Composite { parts } => {
                parts.iter().map(|p| p.name.clone()).collect()
            }
            _ => panic!("not a composite"),
        };
        assert_eq!(names, ["leg1", "leg2", "hull", "pile"]);
    }

    #[test]
    fn tables_are_swapped_whole() {
        let mut d = Document::template("level-cone").unwrap();
        let floes = Document::template("floes-circle").unwrap();
        d.remove("ice.level");
        d.copy_table("ice.floes", &floes);
        assert!(!d.has("ice.level") && d.has("ice.floes"));
        assert_eq!(d.string("ice.floes.kind").as_deref(), Some("circle"));
        let c = d.check();
        assert!(c.scenario.is_some(), "{:?}", c.all);
    }
}
