//! Rule pinned: the force credited to the panels plus the force outside every panel equals
//! the global ice force at every step (relative error < 1e-9); an imported STL of a cylinder
//! and the same cylinder built in give identical contact forces; a towed structure moves at
//! its velocity and a compliant one responds to the ice.

mod common;

use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::scenario::{Dynamics, Panels, Shape};
use std::path::PathBuf;

#[test]
fn panels_plus_uncovered_equal_the_global_force() {
    let mut s = common::sheet_against_cone(1.0, 1.0, 0.2, 0.1, 1.0);
    s.ice.level.as_mut().unwrap().position = [-0.62 - 0.02 - 1.0, -0.5];
    s.structure.shape = Shape::Cylinder {
        radius: 0.6,
        height: 3.0,
    };
    s.structure.legs = vec![DVec3::ZERO, DVec3::new(0.0, 3.0, 0.0)];
    // Rows cover only part of the ice's reach, so some force is outside every panel.
    s.structure.panels = Some(Panels {
        row_height: 0.05,
        rows: 3,
        bottom: -0.1,
        angle: 30f64.to_radians(),
    });
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    assert_eq!(sim.panels().unwrap().count(), 2 * 3 * 12);
    let (mut loaded, mut covered) = (0, 0);
    sim.run((0.15 / model.dt) as u64, |sim, p| {
        let panels: DVec3 = sim.panel_forces.iter().copied().sum();
        let total = panels + sim.uncovered_force;
        assert!(
            (total - p.force).length() <= 1e-9 * p.force.length().max(1e-30),
            "{total} vs {}",
            p.force
        );
        if p.force.length() > 0.0 {
            loaded += 1;
        }
        if panels.length() > 0.0 && sim.uncovered_force.length() > 0.0 {
            covered += 1;
        }
    });
    assert!(
        loaded > 100 && covered > 10,
        "loaded steps {loaded}, steps with both panel and uncovered force {covered}"
    );
}

/// One particle driven against a cylinder of radius 0.6 m (built or imported); the force on
/// the structure at every step.
fn single_particle_forces(shape: Shape) -> Vec<DVec3> {
    let mut s = common::free_sheet(0.1, 0.1, 0.1, 0.1);
    s.structure.position = DVec3::new(0.0, 0.0, -2.5);
    s.structure.shape = shape;
    s.structure.segments = 48;
    let lvl = s.ice.level.as_mut().unwrap();
    lvl.position = [-0.6 - 0.101, 0.13 - 0.05];
    lvl.velocity = DVec3::new(0.5, 0.0, 0.0);
    let model = build(&s).unwrap();
    assert_eq!(model.particles.len(), 1);
    let mut sim = Simulation::new(&model, 1).unwrap();
    let mut out = Vec::new();
    sim.run(40_000, |_, p| out.push(p.force));
    out
}

#[test]
fn imported_stl_cylinder_equals_the_built_one() {
    let stl = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("meshes/cylinder_r0.6_h5.stl");
    let built = single_particle_forces(Shape::Cylinder {
        radius: 0.6,
        height: 5.0,
    });
    let imported = single_particle_forces(Shape::Mesh {
        path: stl,
        scale: 1.0,
        rotation: DVec3::ZERO,
        translation: DVec3::ZERO,
    });
    let touching = built.iter().filter(|f| f.length() > 0.0).count();
    assert!(
        touching > 50,
        "the particle never touched the cylinder ({touching} steps)"
    );
    assert!(
        built == imported,
        "contact forces differ between the built and the imported cylinder"
    );
}

#[test]
fn towed_structure_moves_and_compliant_structure_responds() {
    let mut s = common::sheet_against_cone(1.0, 1.0, 0.2, 0.1, 0.0);
    s.ice.level.as_mut().unwrap().position = [-0.62 - 0.02 - 1.0, -0.5];
    s.structure.shape = Shape::Cylinder {
        radius: 0.6,
        height: 3.0,
    };
    s.structure.dynamics = Dynamics::Towed {
        velocity: DVec3::new(-1.0, 0.0, 0.0),
    };
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    let n = (0.1 / model.dt) as u64;
    let mut impulse = DVec3::ZERO;
    sim.run(n, |_, p| impulse += p.force * model.dt);
    assert!((sim.structure_displacement.x + 1.0 * n as f64 * model.dt).abs() < 1e-9);
    assert!(
        impulse.x > 1.0,
        "the towed cylinder met no ice: impulse {impulse}"
    );

    s.ice.level.as_mut().unwrap().velocity = DVec3::new(1.0, 0.0, 0.0);
    s.structure.dynamics = Dynamics::Springs {
        mass: 500.0,
        stiffness: DVec3::new(1e6, 1e6, 0.0),
        damping: DVec3::new(1e3, 1e3, 0.0),
    };
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    sim.run(n, |_, _| {});
    // Pushed downstream by the ice; no stiffness in z keeps z fixed.
    assert!(
        sim.structure_displacement.x > 1e-6,
        "{}",
        sim.structure_displacement
    );
    assert_eq!(sim.structure_displacement.z, 0.0);
}
