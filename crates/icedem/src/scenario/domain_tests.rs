// Rule pinned: every position and extent key keeps the model inside the domain
// |x|, |y|, |z| ≤ DOMAIN_LIMIT (an error naming the key, the value and why), the limit itself
// is allowed, and a title longer than MAX_TITLE_CHARS is an error that does not echo it.

use super::test_support::{at, edit, errors, ok, template};
use super::validate::{DOMAIN_LIMIT, MAX_TITLE_CHARS};

const WHY: &str = "f64 resolves 1.5e-11 m at 1e5 m";

#[test]
fn positions_beyond_the_domain_are_errors_with_the_reason() {
    let src = template("level-cylinder");
    for x in ["1e308", "1e17", "1e12", "-100000.5"] {
        let d = errors(&edit(
            src,
            "position = [-6.7, -2.0]",
            &format!("position = [{x}, -2.0]"),
        ));
        let e = at(&d, "ice.level.position[0]");
        assert_eq!(e.value.as_deref(), Some(x));
        assert!(e.rule.starts_with("is outside the model's domain ("), "{e}");
        assert!(e.rule.contains(WHY), "{e}");
        assert!(e.rule.ends_with("it must lie within ±1e5"), "{e}");
        assert_eq!(e.unit.as_deref(), Some("m"));
    }
    let d = errors(&edit(
        src,
        "position = [0.0, 0.0, -1.5]",
        "position = [0.0, 0.0, 2e5]",
    ));
    assert!(at(&d, "structure.position[2]").rule.contains(WHY));
}

#[test]
fn extents_reaching_beyond_the_domain_are_errors_on_the_extent() {
    let src = template("level-cylinder");
    // Starts inside, its far edge 99,995 + 6 m lies outside.
    let d = errors(&edit(
        src,
        "position = [-6.7, -2.0]",
        "position = [99995.0, -2.0]",
    ));
    let e = at(&d, "ice.level.length");
    assert!(
        e.rule
            .starts_with("with ice.level.position[0] = 99995 reaches x = 1.00001e5, outside"),
        "{e}"
    );
    let d = errors(&edit(src, "height = 3.0", "height = 2e5"));
    assert!(at(&d, "structure.height")
        .rule
        .starts_with("with structure.position[2] = -1.5 reaches z = 1.999985e5"));
    let jacket = template("jacket");
    let d = errors(&edit(
        jacket,
        "legs = [[-1.5, -1.5], [1.5, -1.5], [-1.5, 1.5], [1.5, 1.5]]",
        "legs = [[-1.5, -1.5], [1.5, -1.5], [-1.5, 1.5], [1.5, 2e5]]",
    ));
    assert!(at(&d, "structure.legs[3][1]").rule.contains(WHY));
    let mesh = template("mesh");
    let d = errors(&edit(
        mesh,
        "translation = [0.0, 0.0, 0.0]",
        "translation = [0.0, -1e6, 0.0]",
    ));
    assert!(at(&d, "structure.translation[1]")
        .rule
        .starts_with("with structure.position[1] = 0 reaches y = -1e6"));
}

#[test]
fn the_domain_limit_itself_is_inside() {
    assert_eq!(DOMAIN_LIMIT, 1e5);
    let src = edit(
        template("level-cylinder"),
        "position = [-6.7, -2.0]",
        "position = [-100000.0, -2.0]",
    );
    let s = ok(&src);
    assert_eq!(s.ice.level.map(|l| l.position[0]), Some(-1e5));
}

#[test]
fn a_long_title_is_an_error_that_does_not_echo_it() {
    let src = template("level-cylinder");
    let line = src
        .lines()
        .find(|l| l.starts_with("title = "))
        .expect("a title line");
    let ok_title = "x".repeat(MAX_TITLE_CHARS);
    ok(&edit(src, line, &format!("title = \"{ok_title}\"")));
    let long = "é".repeat(MAX_TITLE_CHARS + 1);
    let d = errors(&edit(src, line, &format!("title = \"{long}\"")));
    let e = at(&d, "title");
    assert_eq!(e.value, None);
    assert_eq!(e.rule, "has 201 characters; it must have at most 200");
    assert!(!e.to_string().contains("éé"), "{e}");
}
