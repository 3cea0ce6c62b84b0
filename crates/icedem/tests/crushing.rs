//! Rule pinned: the crushing contact at the structure (SPEC §2.4b) through the whole engine,
//! by the closed forms of `icedem validate`'s crushing case
//! ([`icedem::validation::analytic::crushing`]).
//!
//! - A particle pressed into a wall at constant speed feels Fn = pc·A(δ) at every held step,
//!   A = π(2Rδ − δ²) of its current radius and overlap; the wall's work equals pc × the
//!   crushed volume; the volume lost is the swept spherical cap less what its own shrinking
//!   takes off the overlap (2–3 % at d = 0.1 R).
//! - An unbonded column driven into a wall is crushed particle after particle, each until the
//!   wall reaches its centre (just under half its volume), at the mean force pc·πR²/3: the
//!   crushing energy per unit advance.
//! - A removed particle takes its bonds with it, in mode `crushing`.

use icedem::engine::Simulation;
use icedem::validation::analytic::crushing::{column, column_model, pressed};

#[test]
fn a_particle_pressed_at_constant_speed_is_held_at_pc_a_and_loses_the_swept_cap() {
    let p = pressed(0.1, 1).unwrap();
    assert!(p.capped_steps > 500, "{p:?}");
    assert!(p.force_error < 1e-9, "{p:?}");
    assert_eq!(p.miscounted, 0, "{p:?}");
    assert!((p.work - p.pc_volume).abs() <= 1e-9 * p.work, "{p:?}");
    assert!((p.lost - p.crushed).abs() <= 1e-9 * p.lost, "{p:?}");
    assert!(p.lost < p.cap && p.lost > 0.96 * p.cap, "{p:?}");
    assert!(p.remaining_error < 1e-12, "{p:?}");
}

#[test]
fn a_column_driven_into_a_wall_crushes_particle_after_particle_at_the_crushing_energy() {
    let c = column(1).unwrap();
    assert!(c.removed >= 3 && c.removed <= 4, "{c:?}");
    assert!(
        c.crushed_fraction > 0.40 && c.crushed_fraction < 0.5,
        "{c:?}"
    );
    assert!((c.work - c.pc_volume).abs() < 0.02 * c.work, "{c:?}");
    assert!((c.mean - c.expected).abs() < 0.15 * c.expected, "{c:?}");
    assert!(c.removed_at_rest, "{c:?}");
}

#[test]
fn the_same_bits_on_one_and_two_threads() {
    assert_eq!(column(1).unwrap(), column(2).unwrap());
}

#[test]
fn removed_particles_end_their_bonds_in_mode_crushing() {
    // Two bonded particles stacked on the wall, both heavy, the lower one crushed away: its
    // bond breaks as `crushing`.
    let (mut model, _) = column_model(0.2, 0.5, 0.0, 2.0, true).unwrap();
    assert_eq!(model.bonds.len(), 1, "a bonded pair");
    for p in model.particles.iter_mut() {
        p.mass = 1e12;
        p.inertia = 1e12;
    }
    let mut sim = Simulation::new(&model, 1).unwrap();
    let r = sim.radius[0];
    let steps = (1.2 * r / (2.0 * sim.dt)) as u64;
    for _ in 0..steps {
        sim.step_once();
    }
    assert!(sim.is_removed(0), "the lower particle is crushed away");
    let breaks = sim.take_breaks();
    assert_eq!(breaks.len(), 1);
    assert_eq!(breaks[0].mode.name(), "crushing");
    assert_eq!(sim.broken_by_mode[3], 1);
}
