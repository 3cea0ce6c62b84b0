//! Rule pinned: a small floe in a regular wave heaves at the wave period (within 5 %) with
//! the wave amplitude (within 10 %); with no wave and no current a floe stays at rest
//! (SPEC §2.3).

mod common;

use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::scenario::Wave;

#[test]
fn small_floe_heaves_with_the_wave() {
    let mut s = common::free_sheet(1.0, 1.0, 0.2, 0.1);
    // A soft lattice: heave of a floe much smaller than the wave does not depend on E, and
    // the step is 10x longer.
    s.element.youngs_modulus = 1e7;
    let (length, height, depth) = (20.0, 0.4, 20.0);
    let omega = icedem::physics::wave::omega_from_length(length, height, depth, s.water.gravity);
    let period = 2.0 * std::f64::consts::PI / omega;
    s.water.wave = Some(Wave {
        length,
        height,
        depth,
        period,
        period_given: false,
        direction: 0.0,
    });
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    let n = sim.particle_count() as f64;
    let mut heave = Vec::new();
    let every = 20;
    let mut k = 0u64;
    sim.run((5.0 * period / model.dt) as u64, |sim, _| {
        k += 1;
        if k % every == 0 {
            heave.push((sim.time, sim.position.iter().map(|p| p.z).sum::<f64>() / n));
        }
    });
    // Analyse the last three periods (the wave ramps up over the first, see WaterLaw).
    let t0 = 2.0 * period;
    let tail: Vec<(f64, f64)> = heave.into_iter().filter(|(t, _)| *t >= t0).collect();
    let mean = tail.iter().map(|h| h.1).sum::<f64>() / tail.len() as f64;
    // Amplitude spectrum |Z(ω)| of the heave by direct Fourier sums over the window.
    let spectrum = |w: f64| {
        let (mut c, mut s) = (0.0, 0.0);
        for (t, z) in &tail {
            c += (z - mean) * (w * t).cos();
            s += (z - mean) * (w * t).sin();
        }
        2.0 * (c * c + s * s).sqrt() / tail.len() as f64
    };
    // Spectral peak over 0.5…2 × the wave frequency, on a 0.1 % grid.
    let (mut best_w, mut best_a) = (0.0, 0.0);
    for k in 0..=1500 {
        let w = omega * (0.5 + k as f64 * 0.001);
        let a = spectrum(w);
        if a > best_a {
            (best_w, best_a) = (w, a);
        }
    }
    let measured = 2.0 * std::f64::consts::PI / best_w;
    let amplitude = spectrum(omega);
    eprintln!("heave spectral peak period {measured:.4} s (wave {period:.4} s), amplitude at the wave frequency {amplitude:.4} m (wave {:.4} m)", 0.5 * height);
    assert!(
        (measured / period - 1.0).abs() < 0.05,
        "period {measured} vs {period}"
    );
    assert!(
        (amplitude / (0.5 * height) - 1.0).abs() < 0.10,
        "amplitude {amplitude}"
    );
}

#[test]
fn floe_in_still_water_stays_at_rest() {
    let s = common::free_sheet(1.0, 1.0, 0.2, 0.1);
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    let start = sim.position.clone();
    sim.run((1.0 / model.dt) as u64, |_, _| {});
    let max_move = sim
        .position
        .iter()
        .zip(&start)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    let max_speed = sim.velocity.iter().map(|v| v.length()).fold(0.0, f64::max);
    // The layers settle against each other by the bonds' elastic strain (~1e-6 m) only.
    assert!(max_move < 1e-4, "moved {max_move} m");
    assert!(max_speed < 1e-3, "speed {max_speed} m/s");
}
