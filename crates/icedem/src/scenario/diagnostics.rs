//! Located scenario errors: what went wrong, where (file:line:column), with the key path,
//! the value as written, the rule and the unit (DESIGN.md "Input and errors").

use std::collections::HashMap;
use std::fmt;
use std::ops::Range;
use std::path::PathBuf;

use thiserror::Error;

/// One problem in a scenario file, located at the offending value (or key).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// The file name as given to [`super::parse`] or [`super::load`].
    pub file: String,
    /// Line of the offending value, 1-based.
    pub line: usize,
    /// Column of the offending value in characters, 1-based.
    pub column: usize,
    /// Dotted key path, e.g. `ice.level.thickness`; empty for TOML syntax errors.
    pub key_path: String,
    /// The value as written in the file (or `<default> (default)`); `None` when there is none.
    pub value: Option<String>,
    /// The rule broken, phrased to follow the value: "must be > 0".
    pub rule: String,
    /// Unit of the key, from its doc comment (`m`, `Pa`, `-`); `None` when it has none.
    pub unit: Option<String>,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "error: ")?;
        if !self.key_path.is_empty() {
            write!(f, "{}", self.key_path)?;
            if let Some(v) = &self.value {
                write!(f, " = {v}")?;
            }
            write!(f, " ")?;
        }
        write!(f, "{}", self.rule)?;
        if let Some(u) = self.unit.as_deref().filter(|u| *u != "-") {
            write!(f, " [{u}]")?;
        }
        write!(f, "\n  --> {}:{}:{}", self.file, self.line, self.column)
    }
}

/// Why a scenario could not be loaded.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {}: {source}", path.display())]
    Io {
        /// The file asked for.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: std::io::Error,
    },
    /// The file was read but is not a valid scenario: every problem found, in file order.
    #[error("{}", DisplayAll(.0))]
    Invalid(Vec<Diagnostic>),
}

impl ScenarioError {
    /// The located problems (empty for [`ScenarioError::Io`]).
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            ScenarioError::Io { .. } => &[],
            ScenarioError::Invalid(d) => d,
        }
    }
}

struct DisplayAll<'a>(&'a [Diagnostic]);

impl fmt::Display for DisplayAll<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        if self.0.len() > 1 {
            if let Some(d) = self.0.first() {
                write!(f, "\n{} errors in {}", self.0.len(), d.file)?;
            }
        }
        Ok(())
    }
}

/// Byte offset → 1-based line and character column.
#[derive(Debug, Clone)]
pub(crate) struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    pub(crate) fn new(source: &str) -> Self {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { starts }
    }

    /// Line and column of byte `offset` in `source` (clamped to the source).
    pub(crate) fn locate(&self, source: &str, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(source.len());
        while !source.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset).max(1);
        let start = self.starts.get(line - 1).copied().unwrap_or(0).min(offset);
        let column = source.get(start..offset).map_or(0, |s| s.chars().count()) + 1;
        (line, column)
    }
}

/// Turns key paths into located diagnostics: knows the spans of every key and value in the
/// file, the units from the schema, and the defaults used.
pub(crate) struct Locator<'a> {
    pub(crate) file: &'a str,
    pub(crate) source: &'a str,
    pub(crate) lines: LineIndex,
    /// Key path → span of its value (tables: of their header).
    pub(crate) values: HashMap<String, Range<usize>>,
    /// Key path → span of the key itself.
    pub(crate) keys: HashMap<String, Range<usize>>,
    /// Key path → unit from its doc comment.
    pub(crate) units: HashMap<String, String>,
}

/// Longest value text shown in a diagnostic [characters].
const MAX_VALUE_CHARS: usize = 60;

impl<'a> Locator<'a> {
    pub(crate) fn new(file: &'a str, source: &'a str) -> Self {
        Locator {
            file,
            source,
            lines: LineIndex::new(source),
            values: HashMap::new(),
            keys: HashMap::new(),
            units: super::schema::units(),
        }
    }

    /// The unit of a key path; array items (`a.b[1]`) take their array's, and the keys of
    /// an array of tables (`structure.parts[0].radius`) their key's in every item.
    pub(crate) fn unit(&self, path: &str) -> Option<String> {
        let mut base = String::with_capacity(path.len());
        let mut depth = 0;
        for ch in path.chars() {
            match ch {
                '[' => depth += 1,
                ']' => depth -= 1,
                _ if depth == 0 => base.push(ch),
                _ => {}
            }
        }
        self.units.get(&base).cloned()
    }

    /// The value of `path` as written, shortened to one line.
    pub(crate) fn written(&self, path: &str) -> Option<String> {
        let span = self.values.get(path)?;
        let text = self.source.get(span.clone())?.trim();
        if text.starts_with('[') && !text.ends_with(']') {
            return None; // a table header, not a value
        }
        Some(shorten(text))
    }

    /// A diagnostic at byte `offset`.
    pub(crate) fn at_offset(
        &self,
        offset: usize,
        key_path: &str,
        value: Option<String>,
        rule: String,
    ) -> Diagnostic {
        let (line, column) = self.lines.locate(self.source, offset);
        Diagnostic {
            file: self.file.to_string(),
            line,
            column,
            key_path: key_path.to_string(),
            value,
            rule,
            unit: self.unit(key_path),
        }
    }

    /// A diagnostic at the value of `path`, or (when it is not in the file) at the nearest
    /// enclosing table that is, or at the top of the file.
    pub(crate) fn at_value(&self, path: &str, value: Option<String>, rule: String) -> Diagnostic {
        let mut p = path;
        let offset = loop {
            if let Some(span) = self.values.get(p) {
                break span.start;
            }
            match p.rfind(['.', '[']) {
                Some(i) => p = &p[..i],
                None => break 0,
            }
        };
        self.at_offset(offset, path, value, rule)
    }
}

/// One line of at most [`MAX_VALUE_CHARS`] characters.
pub(crate) fn shorten(text: &str) -> String {
    let one_line: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if one_line.chars().count() > MAX_VALUE_CHARS {
        let mut s: String = one_line.chars().take(MAX_VALUE_CHARS - 1).collect();
        s.push('…');
        s
    } else {
        one_line
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: diagnostics print "error: key = value rule [unit]" then " --> file:line:col",
    // lines and columns 1-based, columns in characters.
    use super::*;

    #[test]
    fn display_format() {
        let d = Diagnostic {
            file: "level_ice.toml".into(),
            line: 14,
            column: 13,
            key_path: "ice.level.thickness".into(),
            value: Some("-0.3".into()),
            rule: "must be > 0".into(),
            unit: Some("m".into()),
        };
        assert_eq!(
            d.to_string(),
            "error: ice.level.thickness = -0.3 must be > 0 [m]\n  --> level_ice.toml:14:13"
        );
        let two = ScenarioError::Invalid(vec![d.clone(), d]).to_string();
        assert_eq!(two.matches("error: ").count(), 2, "{two}");
    }

    #[test]
    fn line_index_is_one_based_in_characters() {
        let src = "a = 1\nbé = 2\n";
        let li = LineIndex::new(src);
        assert_eq!(li.locate(src, 0), (1, 1));
        assert_eq!(li.locate(src, 6), (2, 1));
        // "bé = " is 6 bytes but 5 characters: the value '2' is at column 6.
        assert_eq!(li.locate(src, src.find('2').unwrap()), (2, 6));
        assert_eq!(li.locate(src, 999), (3, 1));
    }
}
