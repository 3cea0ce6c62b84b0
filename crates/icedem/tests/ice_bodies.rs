//! Rule pinned: an embedded ridge is one bonded body with the level ice (the consolidated
//! layer is tied to the sheet, the rubble to the layer by cohesive bonds), and a floe field is
//! one bonded body per floe with no bond between floes.

use icedem::assemble::build;
use icedem::model::{bond_material, BodyKind};
use icedem::scenario::{parse, templates};

fn model(name: &str) -> icedem::model::Model {
    let t = templates::find(name).unwrap();
    build(&parse(t.source, name).unwrap()).unwrap()
}

/// Union–find root.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

#[test]
fn embedded_ridge_is_tied_to_the_sheet() {
    let m = model("ridge");
    let n = m.particles.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for b in &m.bonds {
        let (ra, rb) = (
            root(&mut parent, b[0] as usize),
            root(&mut parent, b[1] as usize),
        );
        parent[ra] = rb;
    }
    let mut size = vec![0usize; n];
    for i in 0..n {
        let r = root(&mut parent, i);
        size[r] += 1;
    }
    let largest = *size.iter().max().unwrap();
    // Every particle but a few rubble particles left without a face neighbour by the random
    // thinning belongs to one bonded body.
    assert!(
        largest as f64 > 0.99 * n as f64,
        "largest bonded cluster {largest} of {n}"
    );
    let count = |mat: u8| m.bond_material.iter().filter(|&&x| x == mat).count();
    assert!(
        count(bond_material::ICE) > 0
            && count(bond_material::CONSOLIDATED) > 0
            && count(bond_material::RUBBLE) > 0
    );
    // Rubble bonds carry the cohesion.
    assert_eq!(
        m.bond_laws[bond_material::RUBBLE as usize].tensile_strength,
        5e3
    );
}

#[test]
fn floes_are_separate_bodies() {
    let m = model("floes-polygon");
    assert!(m.bodies.len() > 5);
    assert!(m.bodies.iter().all(|b| b.kind == BodyKind::Floe));
    for b in &m.bonds {
        assert_eq!(
            m.particles[b[0] as usize].body, m.particles[b[1] as usize].body,
            "a bond joins two floes"
        );
    }
}
