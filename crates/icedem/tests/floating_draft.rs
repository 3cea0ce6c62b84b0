//! Rule pinned: a level-ice floe released at rest settles to its hydrostatic draft ρi/ρw·h
//! within 2 % (SPEC §2.3).

mod common;

use icedem::build::build;
use icedem::engine::Simulation;

#[test]
fn floe_released_at_the_surface_settles_to_its_draft() {
    let mut s = common::free_sheet(1.0, 1.0, 0.3, 0.1);
    // A soft lattice: the draft does not depend on E (self-weight compresses it by ~1e-4 m),
    // and the step is 20x longer.
    s.element.youngs_modulus = 2e6;
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    // Release it with its bottom at the waterline.
    let lift = -sim
        .position
        .iter()
        .map(|p| p.z - 0.05)
        .fold(f64::INFINITY, f64::min);
    for p in sim.position.iter_mut() {
        p.z += lift;
    }
    let expected = 900.0 / 1025.0 * 0.3;
    assert!(
        lift > 0.9 * expected,
        "started at its draft already: {lift}"
    );
    // Heave has a period of about 2π√(ρi·h/(ρw·g)) ≈ 1 s and only drag damps it (no wave
    // radiation): average the bottom elevation over the last 4 s, about four periods.
    let steps = (12.0 / model.dt) as u64;
    let tail = (4.0 / model.dt) as u64;
    let (mut sum, mut count) = (0.0, 0u64);
    let mut k = 0u64;
    sim.run(steps, |sim, _| {
        k += 1;
        if k > steps - tail {
            let bottom = sim
                .position
                .iter()
                .map(|p| p.z - 0.05)
                .fold(f64::INFINITY, f64::min);
            sum += bottom;
            count += 1;
        }
    });
    let draft = -sum / count as f64;
    eprintln!("draft {draft:.5} m, expected {expected:.5} m");
    assert!(
        (draft - expected).abs() / expected < 0.02,
        "draft {draft} m, expected {expected} m"
    );
}
