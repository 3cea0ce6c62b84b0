// Rule pinned: `[ice.brash]` is read into its validated type with every default filled in
// (limits at mean ∓ 3σ, one piece deep), every broken rule of it is reported at once at its
// line with its key path and unit, it stands alone, and its resolved TOML reads back to the
// same scenario.

use super::test_support::{at, edit, errors, line_of, ok, template};
use super::*;

fn brash() -> &'static str {
    template("brash-channel")
}

#[test]
fn the_template_reads_with_its_values() {
    let s = ok(brash());
    let b = s.ice.brash.as_ref().expect("a brash field");
    assert!(s.ice.level.is_none() && s.ice.floes.is_none() && s.ice.ridge.is_none());
    assert_eq!((b.length, b.width, b.concentration), (12.0, 5.0, 0.8));
    assert_eq!(b.position, [-13.15, -2.5]);
    assert_eq!(
        b.size(),
        Bounded {
            mean: 0.6,
            variance: 0.01,
            min: 0.35,
            max: 0.9
        }
    );
    assert_eq!((b.thickness().min, b.thickness().max), (0.2, 0.4));
    assert_eq!((b.layer_thickness, b.max_particles_across), (0.6, 3));
}

#[test]
fn defaults_are_three_standard_deviations_and_one_piece_deep() {
    let mut src = brash().to_string();
    for line in [
        "size_min = 0.35\n",
        "size_max = 0.9\n",
        "thickness_min = 0.2\n",
        "thickness_max = 0.4\n",
        "layer_thickness = 0.6\n",
        "max_particles_across = 3\n",
    ] {
        src = edit(&src, line, "");
    }
    let s = ok(&src);
    let b = s.ice.brash.as_ref().unwrap();
    // σ = √0.01 = 0.1 m: 0.6 ∓ 0.3; σ = √0.0025 = 0.05 m: 0.3 ∓ 0.15.
    assert!((b.size().min - 0.3).abs() < 1e-12 && (b.size().max - 0.9).abs() < 1e-12);
    assert!((b.thickness().min - 0.15).abs() < 1e-12);
    assert!((b.thickness().max - 0.45).abs() < 1e-12);
    assert_eq!(b.layer_thickness, 0.3);
    assert_eq!(b.max_particles_across, 3);
    let back = parse(&resolved_toml(&s), "resolved.toml").unwrap();
    assert_eq!(back, s);
}

#[test]
fn every_broken_rule_is_reported_at_its_line() {
    let src = edit(brash(), "concentration = 0.8", "concentration = 0.95");
    let src = edit(&src, "layer_thickness = 0.6", "layer_thickness = 3.0");
    let src = edit(&src, "max_particles_across = 3", "max_particles_across = 9");
    let src = edit(&src, "length = 12.0", "length = 0.8");
    let d = errors(&src);
    let c = at(&d, "ice.brash.concentration");
    assert_eq!(c.line, line_of(&src, "concentration = 0.95"));
    assert!(c.rule.contains("0 < C ≤ 0.9"), "{c}");
    assert_eq!(c.unit.as_deref(), Some("-"));
    let l = at(&d, "ice.brash.layer_thickness");
    assert!(l.rule.contains("gives 10 pieces per column"), "{l}");
    assert!(at(&d, "ice.brash.max_particles_across")
        .rule
        .contains("1..=4"));
    let s = at(&d, "ice.brash.size_max");
    assert!(
        s.rule
            .contains("min(ice.brash.length, ice.brash.width) = 0.8"),
        "{s}"
    );
    assert_eq!(
        s.to_string().lines().nth(1).map(str::trim),
        Some(format!("--> t.toml:{}:12", line_of(&src, "size_max")).as_str())
    );
}

#[test]
fn a_default_limit_below_zero_is_named() {
    let src = edit(brash(), "size_min = 0.35\n", "");
    let src = edit(&src, "size_variance = 0.01", "size_variance = 0.09");
    let d = errors(&src);
    let m = at(&d, "ice.brash.size_min");
    // 0.6 − 3·0.3 = −0.3, shown as the default.
    let shown = m.value.as_deref().unwrap_or_default();
    let number: f64 = shown.trim_end_matches(" (default)").parse().unwrap();
    assert!(
        shown.ends_with("(default)") && (number + 0.3).abs() < 1e-12,
        "{m}"
    );
    assert!(
        m.rule.contains("size_mean − 3·√size_variance: give it"),
        "{m}"
    );
    // A given limit below zero.
    let d = errors(&edit(
        brash(),
        "thickness_min = 0.2",
        "thickness_min = -0.1",
    ));
    let t = at(&d, "ice.brash.thickness_min");
    assert!(t.rule.starts_with("must be > 0"), "{t}");
    assert_eq!(t.value.as_deref(), Some("-0.1"));
    let d = errors(&edit(brash(), "size_min = 0.35", "size_min = 0.7"));
    let m = at(&d, "ice.brash.size_min");
    assert!(
        m.rule.contains("must be ≤ ice.brash.size_mean = 0.6"),
        "{m}"
    );
    assert_eq!(m.unit.as_deref(), Some("m"));
}

#[test]
fn brash_stands_alone() {
    let level = "[ice.level]\nlength = 2.0\nwidth = 2.0\nthickness = 0.2\nparticle_diameter = 0.1\nposition = [-20.0, -1.0]\n\n[ice.brash]";
    let d = errors(&edit(brash(), "[ice.brash]", level));
    assert!(at(&d, "ice.brash")
        .rule
        .contains("cannot be combined with [ice.level]"));
}
