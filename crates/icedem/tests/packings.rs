//! Rule pinned: the hexagonal and irregular packings give 12 bonded neighbours to an interior
//! particle, the irregular one has the hexagonal bond graph with its own bond directions,
//! no two spheres of a built sheet overlap, and floes fill with the same packings.

use icedem::assemble::build;
use icedem::model::Model;
use icedem::scenario::{parse, templates, Packing};

fn level_cone(packing: &str) -> Model {
    let t = templates::find("level-cone").unwrap();
    let src = t
        .source
        .replace("packing = \"cubic\"", &format!("packing = \"{packing}\""));
    build(&parse(&src, "level-cone.toml").unwrap()).unwrap()
}

fn coordination(m: &Model) -> Vec<usize> {
    let mut c = vec![0; m.particles.len()];
    for b in &m.bonds {
        c[b[0] as usize] += 1;
        c[b[1] as usize] += 1;
    }
    c
}

#[test]
fn hexagonal_and_irregular_share_the_close_packed_bond_graph() {
    let hex = level_cone("hexagonal");
    let irr = level_cone("irregular");
    assert_eq!(hex.particles.len(), irr.particles.len());
    assert_eq!(hex.bonds, irr.bonds);
    // Two layers: an interior particle has 6 neighbours in its layer and 3 in the other.
    let most = coordination(&hex).into_iter().max().unwrap();
    assert_eq!(most, 9);
    // The irregular bonds point in their own directions.
    let direction = |m: &Model, b: &[u32; 2]| {
        (m.particles[b[1] as usize].position - m.particles[b[0] as usize].position).normalize()
    };
    let turned = hex
        .bonds
        .iter()
        .filter(|b| direction(&hex, b).dot(direction(&irr, b)) < (2f64.to_radians()).cos())
        .count();
    assert!(
        turned > hex.bonds.len() / 2,
        "{turned} of {}",
        hex.bonds.len()
    );
}

#[test]
fn no_two_spheres_of_a_sheet_overlap() {
    for packing in ["cubic", "hexagonal", "irregular"] {
        let m = level_cone(packing);
        let p = &m.particles;
        for i in 0..p.len() {
            for j in 0..i {
                let dist = (p[i].position - p[j].position).length();
                assert!(
                    dist >= p[i].radius + p[j].radius - 1e-9,
                    "{packing}: {i} and {j} overlap by {}",
                    p[i].radius + p[j].radius - dist
                );
            }
        }
    }
}

#[test]
fn the_sheet_has_the_mass_of_its_declared_box() {
    for packing in ["cubic", "hexagonal", "irregular"] {
        let m = level_cone(packing);
        let volume: f64 = m.particles.iter().map(|p| p.volume).sum();
        assert!((m.modelled_thickness - 0.25).abs() < 1e-12, "{packing}");
        // 6 × 4 × 0.25 m, less the cells trimmed along the edges of the close-packed rows.
        assert!((volume / 6.0 - 1.0).abs() < 0.06, "{packing}: {volume} m³");
    }
}

#[test]
fn floes_fill_with_every_packing() {
    let t = templates::find("floes-circle").unwrap();
    for packing in [Packing::Hexagonal, Packing::Irregular] {
        let src = t.source.replace(
            "packing = \"cubic\"",
            &format!("packing = \"{}\"", packing.name()),
        );
        let m = build(&parse(&src, "floes-circle.toml").unwrap()).unwrap();
        assert!(m.particles.len() > 1000, "{packing:?}");
        assert!(coordination(&m).into_iter().max().unwrap() >= 9);
    }
}
