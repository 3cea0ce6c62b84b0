//! Rule pinned: a bonded cantilever's tip deflection under a small tip load matches
//! Euler–Bernoulli, δ = F·L³/(3·E·I), with the beam's emergent modulus E (measured on the same
//! beam in axial tension), within 10 %.

use glam::DVec3;
use icedem::validation::analytic::cantilever::{loaded_beam, Beam};

const D: f64 = 0.1;
const NX: usize = 41;

/// A beam of NX × 2 × 2 particles along x (E = 1e8 Pa), clamped at its first column, loaded
/// at its last column by `load` [N]; the mean displacement of the loaded column once static.
fn tip(load: DVec3) -> DVec3 {
    let beam = Beam {
        columns: NX,
        cross: 2,
        diameter: D,
        youngs_modulus: 1e8,
    };
    loaded_beam(&beam, load, 2).unwrap().tip
}

#[test]
fn tip_deflection_matches_euler_bernoulli() {
    let (b, h, l) = (2.0 * D, 2.0 * D, (NX - 1) as f64 * D);
    let f = 10.0;
    // Emergent modulus from axial tension of the same beam: E = F·L/(A·δ).
    let axial = tip(DVec3::new(f, 0.0, 0.0)).x;
    let e = f * l / (b * h * axial);
    // Lattice estimate for λ = 1: E·πr²/(2r) per bond over a (2r)² cell → π/4·E.
    assert!(
        (e / (std::f64::consts::FRAC_PI_4 * 1e8) - 1.0).abs() < 0.05,
        "emergent E = {e}"
    );
    let bending = tip(DVec3::new(0.0, 0.0, -f)).z;
    let i = b * h * h * h / 12.0;
    let expected = -f * l * l * l / (3.0 * e * i);
    eprintln!("tip deflection {bending:.6e} m, Euler–Bernoulli {expected:.6e} m, E = {e:.4e} Pa");
    assert!(
        (bending / expected - 1.0).abs() < 0.10,
        "tip {bending}, expected {expected}"
    );
}
