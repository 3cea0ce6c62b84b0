// Helpers shared by the scenario tests: templates by name, line numbers in a source, the
// diagnostics of a broken file, and single edits of a template.

use super::templates::{find, parse_template};
use super::{Diagnostic, Scenario};

/// The text of template `name`.
pub(super) fn template(name: &str) -> &'static str {
    find(name)
        .unwrap_or_else(|| panic!("no template {name}"))
        .source
}

/// 1-based line of the first line of `src` that starts with `prefix` (after indentation).
pub(super) fn line_of(src: &str, prefix: &str) -> usize {
    src.lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting with {prefix:?}"))
        + 1
}

/// The diagnostics of `src`, which must not parse (mesh paths resolve as for templates).
pub(super) fn errors(src: &str) -> Vec<Diagnostic> {
    match parse_template(src, "t.toml") {
        Ok(_) => panic!("expected errors in\n{src}"),
        Err(e) => e.diagnostics().to_vec(),
    }
}

/// The scenario of `src`, which must parse.
pub(super) fn ok(src: &str) -> Scenario {
    parse_template(src, "t.toml").unwrap_or_else(|e| panic!("{e}\n{src}"))
}

/// The diagnostic at `key`, or a panic listing them all.
pub(super) fn at<'d>(d: &'d [Diagnostic], key: &str) -> &'d Diagnostic {
    d.iter()
        .find(|x| x.key_path == key)
        .unwrap_or_else(|| panic!("no error at {key}: {d:#?}"))
}

/// Replaces `from` (which must occur exactly once) by `to`.
pub(super) fn edit(src: &str, from: &str, to: &str) -> String {
    assert_eq!(src.matches(from).count(), 1, "{from:?} must occur once");
    src.replacen(from, to, 1)
}
