//! Rule pinned: every structure kind of this version (cylinder, and the upward, downward and
//! upward–downward cones) builds, runs a contact phase without blowing up, and is loaded by
//! the ice in the drift direction; hexagonal packing bonds 12 neighbours per interior particle.

mod common;

use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::scenario::{ConeDirection, Packing, Shape};

fn run_against(shape: Shape, packing: Packing) -> (DVec3, usize) {
    let mut s = common::sheet_against_cone(1.0, 1.0, 0.2, 0.1, 1.0);
    s.structure.shape = shape;
    s.ice.level.as_mut().unwrap().packing = packing;
    // Leading edge 2 cm from the waterline radius 0.6.
    s.ice.level.as_mut().unwrap().position = [-0.62 - 0.2 - 1.0, -0.5];
    let model = build(&s).unwrap();
    let mut sim = Simulation::new(&model, 2).unwrap();
    let mut impulse = DVec3::ZERO;
    sim.run((0.3 / model.dt) as u64, |_, p| {
        impulse += p.force * model.dt
    });
    assert!(sim.position.iter().all(|p| p.is_finite()));
    (impulse, model.bonds.len())
}

#[test]
fn every_structure_kind_takes_load_in_the_drift_direction() {
    let cone = |direction| Shape::Cone {
        direction,
        waterline_diameter: 1.2,
        angle: 60f64.to_radians(),
        cone_height: 0.9,
        shaft_diameter: 0.4,
        shaft_height: 0.5,
    };
    for shape in [
        Shape::Cylinder {
            radius: 0.6,
            height: 3.0,
        },
        cone(ConeDirection::Upward),
        cone(ConeDirection::Downward),
        cone(ConeDirection::UpwardDownward),
    ] {
        let (impulse, _) = run_against(shape.clone(), Packing::Cubic);
        assert!(impulse.x > 10.0, "{shape:?}: impulse {impulse}");
        assert!(
            impulse.y.abs() < 0.2 * impulse.x,
            "{shape:?}: impulse {impulse}"
        );
    }
}

#[test]
fn hexagonal_sheet_bonds_twelve_neighbours_inside() {
    let s = common::free_sheet(2.0, 2.0, 0.33, 0.1);
    let mut s = s;
    s.ice.level.as_mut().unwrap().packing = Packing::Hexagonal;
    let model = build(&s).unwrap();
    let n = model.particles.len();
    let mut degree = vec![0usize; n];
    for b in &model.bonds {
        degree[b[0] as usize] += 1;
        degree[b[1] as usize] += 1;
    }
    // 4 layers; interior particles of the middle layers have 6 + 3 + 3 bonded neighbours.
    assert_eq!(*degree.iter().max().unwrap(), 12);
    assert!(
        model.bonds.len() as f64 > 4.5 * n as f64,
        "{} bonds for {n} particles",
        model.bonds.len()
    );
}
