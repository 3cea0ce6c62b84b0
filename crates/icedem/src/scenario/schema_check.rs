//! Structural check of a parsed TOML tree against the JSON Schema of [`super::raw`]: unknown
//! keys, missing keys, wrong types, invalid enum values, array lengths, integer ranges. Every
//! problem is collected with its span; the spans of all keys and values are recorded in the
//! [`Locator`] for the semantic stage.
//!
//! Walking the spanned tree (instead of reading serde's first error) is what lets a bad file
//! get every structural error at once, each located.

use serde_json::Value;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use super::diagnostics::{Diagnostic, Locator};

/// Result of the structural check.
pub(crate) struct Structural {
    /// Every structural problem.
    pub(crate) diagnostics: Vec<Diagnostic>,
    /// True when every problem is an unknown key or sits under an optional key: dropping
    /// those keys (see `prune`) leaves a file the semantic stage can still check.
    pub(crate) recoverable: bool,
    /// Keys to drop before deserializing, as path segments from the root.
    pub(crate) prune: Vec<Vec<String>>,
}

struct Walker<'l, 'a> {
    root: &'l Value,
    loc: &'l mut Locator<'a>,
    diags: Vec<Diagnostic>,
    /// Errors not (yet) under an optional key.
    blocking: usize,
    prune: Vec<Vec<String>>,
}

/// Checks `table` (the document root, `span` its span) against `schema` (the root schema with
/// its `$defs`), recording spans in `loc`.
pub(crate) fn check(table: &DeTable<'_>, schema: &Value, loc: &mut Locator<'_>) -> Structural {
    let mut w = Walker {
        root: schema,
        loc,
        diags: Vec::new(),
        blocking: 0,
        prune: Vec::new(),
    };
    w.table(table, 0, schema, &[]);
    Structural {
        recoverable: w.blocking == 0,
        diagnostics: w.diags,
        prune: w.prune,
    }
}

fn join(segments: &[String]) -> String {
    let mut s = String::new();
    for seg in segments {
        if seg.starts_with('[') {
            s.push_str(seg);
        } else {
            if !s.is_empty() {
                s.push('.');
            }
            s.push_str(seg);
        }
    }
    s
}

fn type_name(v: &DeValue<'_>) -> &'static str {
    match v {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a date-time",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}

/// Allowed string values of an enum schema, if it is one.
fn enum_values(schema: &Value) -> Option<Vec<String>> {
    if let Some(e) = schema.get("enum").and_then(Value::as_array) {
        return Some(
            e.iter()
                .filter_map(|v| v.as_str().map(str::to_string))
                .collect(),
        );
    }
    let branches = schema
        .get("oneOf")
        .or_else(|| schema.get("anyOf"))?
        .as_array()?;
    let mut out = Vec::new();
    for b in branches {
        out.push(b.get("const")?.as_str()?.to_string());
    }
    Some(out)
}

/// Levenshtein distance, for "did you mean".
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The closest known key, when it is close enough to be a typo.
pub(crate) fn suggest<'k>(key: &str, known: impl Iterator<Item = &'k str>) -> Option<&'k str> {
    known
        .map(|k| (distance(key, k), k))
        .filter(|(d, k)| *d <= 2.max(k.chars().count() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

impl<'l, 'a> Walker<'l, 'a> {
    /// Follows `$ref` and drops the `null` branch of optional values.
    fn resolve<'s>(&self, schema: &'s Value) -> &'s Value
    where
        'l: 's,
    {
        super::schema::resolve_in(self.root, schema)
    }

    fn error(&mut self, offset: usize, path: &[String], value: Option<String>, rule: String) {
        self.blocking += 1;
        let d = self.loc.at_offset(offset, &join(path), value, rule);
        self.diags.push(d);
    }

    fn written(&self, span: std::ops::Range<usize>) -> Option<String> {
        self.loc.source.get(span).map(super::diagnostics::shorten)
    }

    fn value(&mut self, v: &Spanned<DeValue<'_>>, schema: &Value, path: &[String]) {
        let schema = self.resolve(schema);
        let span = v.span();
        self.loc.values.insert(join(path), span.clone());

        if let Some(allowed) = enum_values(schema) {
            match v.get_ref() {
                DeValue::String(s) if allowed.iter().any(|a| a == s.as_ref()) => {}
                other => {
                    let list: Vec<String> = allowed.iter().map(|a| format!("\"{a}\"")).collect();
                    let found = match other {
                        DeValue::String(_) => String::new(),
                        o => format!(" (found {})", type_name(o)),
                    };
                    let rule = format!("must be one of {}{found}", list.join(", "));
                    self.error(span.start, path, self.written(span.clone()), rule);
                }
            }
            return;
        }
        if let Some(branches) = schema.get("oneOf").and_then(Value::as_array) {
            self.tagged(v, branches, path);
            return;
        }
        let types: Vec<&str> = match schema.get("type") {
            Some(Value::String(t)) => vec![t.as_str()],
            Some(Value::Array(ts)) => ts
                .iter()
                .filter_map(Value::as_str)
                .filter(|t| *t != "null")
                .collect(),
            _ => return, // unconstrained
        };
        let ty = types.first().copied().unwrap_or("");
        let wrong = |w: &mut Self, what: &str| {
            let rule = format!("must be {what} (found {})", type_name(v.get_ref()));
            w.error(span.start, path, w.written(span.clone()), rule);
        };
        match (ty, v.get_ref()) {
            ("object", DeValue::Table(t)) => self.table(t, span.start, schema, path),
            ("object", _) => wrong(self, "a table"),
            ("array", DeValue::Array(items)) => {
                let min = schema.get("minItems").and_then(Value::as_u64);
                let max = schema.get("maxItems").and_then(Value::as_u64);
                let n = items.len() as u64;
                if let (Some(lo), Some(hi)) = (min, max) {
                    if n < lo || n > hi {
                        let rule = if lo == hi {
                            format!("must have {lo} items (found {n})")
                        } else {
                            format!("must have {lo} to {hi} items (found {n})")
                        };
                        self.error(span.start, path, self.written(span.clone()), rule);
                    }
                }
                let item_schema = schema.get("items").cloned().unwrap_or(Value::Null);
                for (i, item) in items.iter().enumerate() {
                    let mut p = path.to_vec();
                    p.push(format!("[{i}]"));
                    self.value(item, &item_schema, &p);
                }
            }
            ("array", _) => wrong(self, "an array"),
            ("number", DeValue::Float(f)) => {
                let text = f.as_str().replace('_', "");
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() || text.contains("inf") || text.contains("nan") => {}
                    _ => {
                        let rule = "is out of the range of a 64-bit float".to_string();
                        self.error(span.start, path, self.written(span.clone()), rule);
                    }
                }
            }
            ("number", DeValue::Integer(i)) => self.integer(i, span, path, None),
            ("number", _) => wrong(self, "a number"),
            ("integer", DeValue::Integer(i)) => self.integer(i, span, path, Some(schema)),
            ("integer", _) => wrong(self, "an integer"),
            ("string", DeValue::String(_)) => {}
            ("string", _) => wrong(self, "a string"),
            ("boolean", DeValue::Boolean(_)) => {}
            ("boolean", _) => wrong(self, "true or false"),
            _ => {}
        }
    }

    fn integer(
        &mut self,
        i: &toml::de::DeInteger<'_>,
        span: std::ops::Range<usize>,
        path: &[String],
        schema: Option<&Value>,
    ) {
        let digits = i.as_str().replace('_', "");
        let parsed = i64::from_str_radix(&digits, i.radix()).ok();
        let Some(n) = parsed else {
            let rule = "is out of the range of a 64-bit integer".to_string();
            self.error(span.start, path, self.written(span.clone()), rule);
            return;
        };
        let Some(schema) = schema else { return };
        // The type's own bounds (what the value must fit to be read at all); a range the key
        // declares is validation's to check, with the other rules of its table.
        let format = schema.get("format").and_then(Value::as_str);
        let min = format.filter(|f| f.starts_with("uint")).map(|_| 0);
        let max = match format {
            Some("uint32") => Some(i64::from(u32::MAX)),
            Some("int32") => Some(i64::from(i32::MAX)),
            Some("uint16") => Some(i64::from(u16::MAX)),
            Some("uint8") => Some(i64::from(u8::MAX)),
            _ => None,
        };
        if let Some(lo) = min.filter(|lo| n < *lo) {
            self.error(
                span.start,
                path,
                self.written(span.clone()),
                format!("must be ≥ {lo}"),
            );
        } else if let Some(hi) = max.filter(|hi| n > *hi) {
            self.error(
                span.start,
                path,
                self.written(span.clone()),
                format!("must be ≤ {hi}"),
            );
        }
    }

    /// An internally tagged enum (`kind = "..."` selects the branch).
    fn tagged(&mut self, v: &Spanned<DeValue<'_>>, branches: &[Value], path: &[String]) {
        let span = v.span();
        let DeValue::Table(t) = v.get_ref() else {
            let rule = format!("must be a table (found {})", type_name(v.get_ref()));
            self.error(span.start, path, self.written(span.clone()), rule);
            return;
        };
        let tag_of = |b: &Value| {
            b.get("properties")?
                .get("kind")?
                .get("const")?
                .as_str()
                .map(str::to_string)
        };
        let tags: Vec<String> = branches.iter().filter_map(tag_of).collect();
        let list = tags
            .iter()
            .map(|t| format!("\"{t}\""))
            .collect::<Vec<_>>()
            .join(", ");
        let mut kind_path = path.to_vec();
        kind_path.push("kind".to_string());
        let kind = t.iter().find(|(k, _)| k.get_ref() == "kind");
        let Some((kkey, kval)) = kind else {
            let rule = format!("is missing: `kind` selects the shape, one of {list}");
            self.error(span.start, &kind_path, None, rule);
            return;
        };
        self.loc.keys.insert(join(&kind_path), kkey.span());
        self.loc.values.insert(join(&kind_path), kval.span());
        let chosen = match kval.get_ref() {
            DeValue::String(s) => branches
                .iter()
                .find(|b| tag_of(b).as_deref() == Some(s.as_ref())),
            _ => None,
        };
        match chosen {
            Some(b) => self.table(t, span.start, b, path),
            None => {
                let rule = format!("must be one of {list}");
                let ks = kval.span();
                self.error(ks.start, &kind_path, self.written(ks.clone()), rule);
            }
        }
    }

    fn table(&mut self, t: &DeTable<'_>, offset: usize, schema: &Value, path: &[String]) {
        let props = schema.get("properties").and_then(Value::as_object);
        let closed = schema.get("additionalProperties") == Some(&Value::Bool(false));
        for (k, v) in t.iter() {
            let mut p = path.to_vec();
            p.push(k.get_ref().to_string());
            self.loc.keys.insert(join(&p), k.span());
            match props.and_then(|ps| ps.get(k.get_ref().as_ref())) {
                Some(s) => {
                    let before = self.blocking;
                    self.value(v, s, &p);
                    let optional = !schema
                        .get("required")
                        .and_then(Value::as_array)
                        .is_some_and(|r| {
                            r.iter().any(|x| x.as_str() == Some(k.get_ref().as_ref()))
                        });
                    if self.blocking > before && optional {
                        // An optional key with errors: drop it and let the rest be checked.
                        self.blocking = before;
                        self.prune.push(p);
                    }
                }
                None if closed => {
                    let known = props.map(|ps| ps.keys().map(String::as_str).collect::<Vec<_>>());
                    let hint = known
                        .as_ref()
                        .and_then(|ks| suggest(k.get_ref(), ks.iter().copied()))
                        .map(|s| {
                            let mut sp = path.to_vec();
                            sp.push(s.to_string());
                            format!("; did you mean `{}`?", join(&sp))
                        })
                        .unwrap_or_default();
                    let d = self.loc.at_offset(
                        k.span().start,
                        &join(&p),
                        None,
                        format!("is not a known key{hint}"),
                    );
                    self.diags.push(d);
                    self.prune.push(p);
                }
                None => {}
            }
        }
        if let Some(req) = schema.get("required").and_then(Value::as_array) {
            for r in req.iter().filter_map(Value::as_str) {
                if !t.iter().any(|(k, _)| k.get_ref() == r) {
                    let mut p = path.to_vec();
                    p.push(r.to_string());
                    let rule = if path.is_empty() {
                        "is missing (required)".to_string()
                    } else {
                        format!("is missing (required in [{}])", join(path))
                    };
                    self.error(offset, &p, None, rule);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: "did you mean" suggests only keys within a small edit distance.
    use super::*;

    #[test]
    fn suggestions() {
        let known = ["radius", "height", "position"];
        assert_eq!(suggest("radiuss", known.iter().copied()), Some("radius"));
        assert_eq!(suggest("hieght", known.iter().copied()), Some("height"));
        assert_eq!(suggest("colour", known.iter().copied()), None);
        assert_eq!(distance("kitten", "sitting"), 3);
    }
}
