//! Rule pinned: a level-ice floe released at rest settles to its hydrostatic draft ρi/ρw·h
//! within 2 % (SPEC §2.3).

use icedem::validation::analytic::draft::floating_draft;

#[test]
fn floe_released_at_the_surface_settles_to_its_draft() {
    // The validation case: a 1 × 1 m floe of 0.3 m, d = 0.1 m, released with its bottom at
    // the waterline, averaged over the last 4 s of 12 s.
    let run = floating_draft(1.0, 1.0, 0.3, 0.1, 2).unwrap();
    let expected = 900.0 / 1025.0 * 0.3;
    assert!((run.expected - expected).abs() < 1e-12, "{}", run.expected);
    assert!(
        run.lift > 0.9 * expected,
        "started at its draft already: {}",
        run.lift
    );
    let draft = run.draft;
    eprintln!("draft {draft:.5} m, expected {expected:.5} m");
    assert!(
        (draft - expected).abs() / expected < 0.02,
        "draft {draft} m, expected {expected} m"
    );
}
