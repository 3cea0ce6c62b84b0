//! Rule pinned: the crushing contact at the structure (SPEC §2.4b) through the whole engine.
//!
//! - A particle pressed into a wall at constant speed feels Fn = pc·A(δ) once capped, with
//!   A = π(2Rδ − δ²) of its current radius and overlap; it loses the spherical cap it is
//!   pushed through (to within its own shrinking), and the work the wall does equals pc times
//!   the crushed volume (the energy dissipated by crushing).
//! - An unbonded column of particles driven into a wall crushes particle after particle; each
//!   is crushed until the wall reaches its centre (about half its volume, less what its
//!   shrinking takes off the overlap) and then removed, so the mean force is the crushing
//!   energy per unit advance: pc·ΔV/(2R) per particle, ≈ pc·V0/(4R) = pc·πR²/3.
//! - Off, the contact is the elastic one (the golden digests pin its bits).

use glam::DVec3;
use icedem::build::{build, Model};
use icedem::engine::Simulation;
use icedem::physics::crushing::patch_area;
use icedem::scenario::presets::free_sheet;
use icedem::scenario::{Crushing, Scenario, Shape};
use std::f64::consts::PI;

const D: f64 = 0.1;
const PC: f64 = 2e6;

/// A cylinder of radius 1 m whose flat top face is at z = 0 under the particles; the sheet
/// `n` particles long along z is turned into a column standing on it.
fn scenario(length: f64, removal: f64) -> Scenario {
    let mut s = free_sheet(length, D, D, D);
    s.structure.shape = Shape::Cylinder {
        radius: 1.0,
        height: 0.5,
    };
    s.structure.position = DVec3::new(10.0, 0.0, -0.5);
    s.element.crushing = Some(Crushing {
        pressure: Some(PC),
        pressure_area_exponent: 0.0,
        removal_fraction: removal,
    });
    s
}

/// The built model without bonds, water or gravity, its particles stacked as a column on the
/// centroid of the cylinder's largest top triangle, the first `gap` [m] above it, all moving
/// down at `speed` [m/s].
fn column(s: &Scenario, gap: f64, speed: f64) -> (Model, DVec3) {
    let mut model = build(s).expect("builds");
    model.bonds.clear();
    model.bond_material.clear();
    model.water.gravity = 0.0;
    model.water.density = 0.0;
    let mesh = &model.mesh;
    let top = (0..mesh.triangles.len())
        .filter(|&t| mesh.normals[t].z > 0.999)
        .max_by(|&a, &b| mesh.triangle_area(a).total_cmp(&mesh.triangle_area(b)))
        .expect("a top face");
    let [a, b, c] = mesh.triangle_vertices(top);
    let centroid = (a + b + c) / 3.0;
    let mut z = centroid.z + gap;
    for p in model.particles.iter_mut() {
        z += p.radius;
        p.position = DVec3::new(centroid.x, centroid.y, z);
        p.velocity = DVec3::new(0.0, 0.0, -speed);
        z += p.radius;
    }
    (model, centroid)
}

#[test]
fn a_particle_pressed_at_constant_speed_is_held_at_pc_a_and_loses_the_swept_cap() {
    let s = scenario(D, 0.01);
    let speed = 1.0;
    let (mut model, wall) = column(&s, 0.0, speed);
    assert_eq!(model.particles.len(), 1);
    // So heavy that the wall's force does not slow it: constant speed.
    model.particles[0].mass = 1e12;
    model.particles[0].inertia = 1e10;
    let r0 = model.particles[0].radius;
    let mut sim = Simulation::new(&model, 1).unwrap();
    let dt = sim.dt;
    // Press in to δ ≈ 0.1 R.
    let steps = (0.1 * r0 / (speed * dt)) as u64;
    let mut work = 0.0;
    let mut capped = 0;
    for _ in 0..steps {
        // The overlap and patch the coming step sees.
        let r = sim.radius[0];
        let overlap = r - (sim.position[0].z - wall.z);
        let v = -sim.velocity[0].z;
        let p = sim.step_once();
        if overlap > 0.0 {
            // SPEC §2.4b: Fn = min(kn·δ + cn·δ̇, pc·A); the elastic term is far above the
            // cap here (kn·δ/A = E/4 ≫ pc), so Fn = pc·A of the current radius and overlap.
            let a = patch_area(r, overlap);
            // The ice pushes the structure down (−z).
            assert!(
                (-p.force.z - PC * a).abs() <= 1e-9 * PC * a,
                "Fn = {} N, pc·A = {} N at δ = {overlap:e} m",
                -p.force.z,
                PC * a
            );
            assert_eq!(p.crushing_contacts, 1);
            assert!((p.crushing_force - p.force).length() <= 1e-12 * p.force.length());
            capped += 1;
            work += -p.force.z * v * dt;
        }
    }
    assert!(capped > 500, "{capped} capped steps");
    // The energy dissipated is pc times the crushed volume, step by step.
    assert!(
        (work - PC * sim.crushed_volume).abs() <= 1e-9 * work,
        "work {work} J, pc·ΔV {} J",
        PC * sim.crushed_volume
    );
    // The volume lost is the sphere's, and the cap swept to the indentation depth d (the
    // spherical cap π·d²(3R − d)/3 of the initial sphere) within the 2–3 % the shrinking
    // radius takes off the overlap at d = 0.1 R.
    let r = sim.radius[0];
    let lost = 4.0 / 3.0 * PI * (r0.powi(3) - r.powi(3));
    assert!((lost - sim.crushed_volume).abs() <= 1e-9 * lost);
    let d = r0 - (sim.position[0].z - wall.z);
    let cap = PI * d * d * (3.0 * r0 - d) / 3.0;
    assert!(
        lost < cap && lost > 0.96 * cap,
        "lost {lost:e} m³, cap {cap:e} m³ at d = {d:e} m"
    );
    // Mass and represented volume follow the sphere volume.
    let scale = (r / r0).powi(3);
    assert!((sim.remaining_volume()[0] - scale).abs() < 1e-12);
}

#[test]
fn a_column_driven_into_a_wall_crushes_particle_after_particle_at_the_crushing_energy() {
    let removal = 0.1;
    let s = scenario(6.0 * D, removal);
    let speed = 5.0;
    let (mut model, _) = column(&s, 1e-4, speed);
    let n = model.particles.len();
    assert_eq!(n, 6);
    // The top particle drives the column at constant speed.
    model.particles[n - 1].mass = 1e12;
    model.particles[n - 1].inertia = 1e10;
    let r = model.particles[0].radius;
    let mut sim = Simulation::new(&model, 1).unwrap();
    let dt = sim.dt;
    // Advance 4 diameters: four particles crushed.
    let advance = 8.0 * r;
    let steps = (advance / (speed * dt)) as u64;
    let (mut impulse, mut work) = (0.0, 0.0);
    for _ in 0..steps {
        // The wall works on the lowest particle left, the one touching it.
        let front = (0..n).find(|&i| !sim.is_removed(i)).unwrap();
        let v = -sim.velocity[front].z;
        let p = sim.step_once();
        impulse += -p.force.z * dt;
        work += -p.force.z * v * dt;
    }
    let mean = impulse / (steps as f64 * dt);
    let v0 = 4.0 / 3.0 * PI * r.powi(3);
    assert!(
        sim.removed_particles >= 3 && sim.removed_particles <= 4,
        "{} removed, {:e} m³ crushed, mean {mean:e} N, positions {:?}",
        sim.removed_particles,
        sim.crushed_volume,
        sim.position
    );
    // Each removed particle was crushed by force until the wall reached its centre: the
    // spherical cap of depth R(t), just under half its volume (its shrinking takes a little
    // off the overlap). The rest left with it, without work.
    let by_force = sim.crushed_volume;
    let per_particle = by_force / sim.removed_particles as f64;
    assert!(
        per_particle > 0.40 * v0 && per_particle < 0.5 * v0,
        "{per_particle:e} m³ crushed by force per particle of {v0:e} m³"
    );
    // The work done on the wall is pc times the volume crushed by force.
    assert!(
        (work - PC * by_force).abs() < 0.02 * work,
        "work {work:.4e} J, pc·ΔV {:.4e} J",
        PC * by_force
    );
    // The mean force is the crushing energy per unit advance: within 15 % of
    // pc·(V0/2)/(2R) = pc·πR²/3 (the window cuts the last particle somewhere in its cycle).
    let expected = PC * PI * r * r / 3.0;
    assert!(
        (mean - expected).abs() < 0.15 * expected,
        "mean {mean:.4e} N, pc·πR²/3 = {expected:.4e} N"
    );
    // Removed particles broke no bonds (there are none) and are out of every contact: they
    // are held still with radius 0.
    for i in 0..n {
        if sim.is_removed(i) {
            assert_eq!(sim.radius[i], 0.0);
            assert_eq!(sim.velocity[i], DVec3::ZERO);
        }
    }
}

#[test]
fn removed_particles_end_their_bonds_in_mode_crushing() {
    // Two bonded particles, the lower one crushed away: its bond breaks as `crushing`.
    let removal = 0.5;
    let s = scenario(2.0 * D, removal);
    let mut model = build(&s).expect("builds");
    assert_eq!(model.bonds.len(), 1, "a bonded pair");
    let bonds = model.bonds.clone();
    let material = model.bond_material.clone();
    let (mut m2, _) = column(&s, 0.0, 2.0);
    m2.bonds = bonds;
    m2.bond_material = material;
    model = m2;
    for p in model.particles.iter_mut() {
        p.mass = 1e12;
        p.inertia = 1e10;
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
