//! Rule pinned: a bonded cantilever's tip deflection under a small tip load matches
//! Euler–Bernoulli, δ = F·L³/(3·E·I), with the beam's emergent modulus E (measured on the same
//! beam in axial tension), within 10 %.

mod common;

use glam::DVec3;
use icedem::build::build;
use icedem::engine::Simulation;

const D: f64 = 0.1;
const NX: usize = 41;

/// A beam of NX × 2 × 2 particles along x, clamped at its first column, loaded at its last
/// column by `load` [N] (shared by its particles); returns the mean displacement of the
/// loaded column once static.
fn loaded_beam(load: DVec3) -> DVec3 {
    let mut s = common::free_sheet(NX as f64 * D, 2.0 * D, 2.0 * D, D);
    s.element.youngs_modulus = 1e8;
    let mut model = build(&s).unwrap();
    // No gravity, no water: the beam in vacuum.
    model.water.gravity = 0.0;
    model.water.density = 0.0;
    let mut sim = Simulation::new(&model, 2).unwrap();
    sim.set_local_damping(0.7);
    let x0 = sim
        .position
        .iter()
        .map(|p| p.x)
        .fold(f64::INFINITY, f64::min);
    let x1 = sim
        .position
        .iter()
        .map(|p| p.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let tip: Vec<usize> = (0..sim.particle_count())
        .filter(|&i| sim.position[i].x > x1 - 0.5 * D)
        .collect();
    for i in 0..sim.particle_count() {
        if sim.position[i].x < x0 + 0.5 * D {
            sim.set_fixed(i, true);
        }
    }
    for &i in &tip {
        sim.set_external_force(i, load / tip.len() as f64);
    }
    let start: Vec<DVec3> = tip.iter().map(|&i| sim.position[i]).collect();
    let mean_tip = |sim: &Simulation| {
        tip.iter()
            .zip(&start)
            .map(|(&i, p0)| sim.position[i] - *p0)
            .sum::<DVec3>()
            / tip.len() as f64
    };
    // Run until the tip stops moving (relative change below 1e-5 over 2000 steps).
    let mut last = DVec3::ZERO;
    for _ in 0..200 {
        sim.run(2000, |_, _| {});
        let now = mean_tip(&sim);
        if (now - last).length() < 1e-5 * now.length() {
            break;
        }
        last = now;
    }
    mean_tip(&sim)
}

#[test]
fn tip_deflection_matches_euler_bernoulli() {
    let (b, h, l) = (2.0 * D, 2.0 * D, (NX - 1) as f64 * D);
    let f = 10.0;
    // Emergent modulus from axial tension of the same beam: E = F·L/(A·δ).
    let axial = loaded_beam(DVec3::new(f, 0.0, 0.0)).x;
    let e = f * l / (b * h * axial);
    // Lattice estimate for λ = 1: E·πr²/(2r) per bond over a (2r)² cell → π/4·E.
    assert!(
        (e / (std::f64::consts::FRAC_PI_4 * 1e8) - 1.0).abs() < 0.05,
        "emergent E = {e}"
    );
    let bending = loaded_beam(DVec3::new(0.0, 0.0, -f)).z;
    let i = b * h * h * h / 12.0;
    let expected = -f * l * l * l / (3.0 * e * i);
    eprintln!("tip deflection {bending:.6e} m, Euler–Bernoulli {expected:.6e} m, E = {e:.4e} Pa");
    assert!(
        (bending / expected - 1.0).abs() < 0.10,
        "tip {bending}, expected {expected}"
    );
}
