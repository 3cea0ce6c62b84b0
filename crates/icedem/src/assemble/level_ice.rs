//! A level ice sheet as a bonded packing of spheres (SPEC §1.1, §2.2b): cubic, hexagonal close,
//! irregular or random packing ([`super::packing`]), placed at its floating draft, with the
//! far-edge boundary springs of Kb/Kn.

use super::packing::{cell_volume, hexagonal_offset, irregular, layer_fit, random, row_ratio};
use crate::scenario::{LevelIce, Packing};
use glam::DVec3;

/// The particles of one level ice sheet before they join a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// Particle centres [m].
    pub positions: Vec<DVec3>,
    /// Particle radii [m]: d'/2, for the irregular packing half the distance to the nearest
    /// neighbour ([`super::packing::nearest_neighbour_radii`]), for the random packing within
    /// [`random::RADIUS_BAND`]·d'/2.
    pub radii: Vec<f64>,
    /// Particle diameter d' [m] (all equal in a lattice): the scenario's, adjusted so that
    /// whole layers make up the thickness; for the random packing the scenario's times the
    /// factor its radii shrank by to fit ([`random::RandomPacking::scale`]).
    pub diameter: f64,
    /// Volume each particle represents [m³]: its lattice cell, or for the random packing its
    /// sphere's share of the box ([`random::prisms`]). Mass = ρi × volume.
    pub volumes: Vec<f64>,
    /// Height of each particle's buoyancy prism [m]: the layer spacing, or for the random
    /// packing [`random::prisms`]'.
    pub heights: Vec<f64>,
    /// Layer spacing [m]: h / layers (for the random packing, of its nominal layers).
    pub layer_spacing: f64,
    /// Number of layers [-] (for the random packing, nominal: round(h/d), at least 1).
    pub layers: usize,
    /// Modelled thickness = layers × layer spacing = the scenario's thickness [m]: what mass
    /// and buoyancy see.
    pub thickness: f64,
    /// Indices of the particles tied to boundary anchors (far edges), ascending.
    pub far_edge: Vec<u32>,
}

/// Lays out a level ice sheet whose bottom sits at z = −`draft_ratio`·h (its hydrostatic
/// draft when `draft_ratio` = ρi/ρw).
///
/// The sheet fills its declared box: whole layers make up the thickness h exactly (the
/// diameter is adjusted by [`layer_fit`], as for floes), and every sphere lies inside
/// length × width. Cubic rows hold round(length/d') particles (exact when length/d' is whole);
/// hexagonal rows hold the particles whose spheres fit between the sheet's ends, so rows
/// shifted by d'/2 hold one fewer where the length is a whole number of diameters. The
/// irregular packing is the hexagonal one perturbed by [`irregular`] with `seed`; the random
/// packing fills the box length × width × h by [`random::pack`] with `seed`.
///
/// Nothing here bounds the size: the caller counts the particles first with [`count`] (the
/// builder does, see [`crate::assemble::estimate`]).
pub fn lattice(ice: &LevelIce, draft_ratio: f64, seed: u64) -> Lattice {
    let fit = layer_fit(ice.thickness, ice.particle_diameter, ice.packing);
    let d = fit.diameter;
    let (x0, y0) = (ice.position[0], ice.position[1]);
    let layer_spacing = fit.layer_spacing;
    let layers = fit.layers;
    let thickness = ice.thickness;
    let z_bottom = -draft_ratio * thickness;
    let mut positions = Vec::new();
    match ice.packing {
        Packing::Random => return random_sheet(ice, z_bottom, draft_ratio, fit, seed),
        Packing::Cubic => {
            let count = |extent: f64| ((extent / d).round() as usize).max(1);
            let (nx, ny) = (count(ice.length), count(ice.width));
            for k in 0..layers {
                for j in 0..ny {
                    for i in 0..nx {
                        positions.push(DVec3::new(
                            x0 + (i as f64 + 0.5) * d,
                            y0 + (j as f64 + 0.5) * d,
                            z_bottom + (k as f64 + 0.5) * layer_spacing,
                        ));
                    }
                }
            }
        }
        Packing::Hexagonal | Packing::Irregular => {
            let row = d * row_ratio(ice.packing);
            // Centres stay within d'/2 of the box (to rounding).
            let eps = 1e-9 * d;
            let (x_max, y_max) = (
                x0 + ice.length - 0.5 * d + eps,
                y0 + ice.width - 0.5 * d + eps,
            );
            for k in 0..layers {
                let z = z_bottom + (k as f64 + 0.5) * layer_spacing;
                let mut j = 0i64;
                loop {
                    let (u, v) = hexagonal_offset(j, k);
                    let y = y0 + 0.5 * d + j as f64 * row + v * d;
                    if y > y_max {
                        break;
                    }
                    let mut i = 0;
                    loop {
                        let x = x0 + (0.5 + u + i as f64) * d;
                        if x > x_max {
                            break;
                        }
                        positions.push(DVec3::new(x, y, z));
                        i += 1;
                    }
                    j += 1;
                }
            }
            if positions.is_empty() {
                // A sheet narrower than one particle: one column at its centre.
                positions = (0..layers)
                    .map(|k| {
                        DVec3::new(
                            x0 + 0.5 * ice.length,
                            y0 + 0.5 * ice.width,
                            z_bottom + (k as f64 + 0.5) * layer_spacing,
                        )
                    })
                    .collect();
            }
        }
    }
    let far_edge = far_edge(&positions, ice.velocity, d);
    let radii = if ice.packing == Packing::Irregular {
        irregular(&mut positions, d, seed)
    } else {
        vec![0.5 * d; positions.len()]
    };
    Lattice {
        volumes: vec![cell_volume(ice.packing, d); positions.len()],
        heights: vec![layer_spacing; positions.len()],
        positions,
        radii,
        diameter: d,
        layer_spacing,
        layers,
        thickness,
        far_edge,
    }
}

/// The random packing of a level sheet: [`random::pack`] in its box, the prisms of
/// [`random::prisms`] for the mass of length × width × h and the draft `draft_ratio`·h.
fn random_sheet(
    ice: &LevelIce,
    z_bottom: f64,
    draft_ratio: f64,
    fit: super::packing::LayerFit,
    seed: u64,
) -> Lattice {
    let d = ice.particle_diameter;
    let lo = DVec3::new(ice.position[0], ice.position[1], z_bottom);
    let extent = DVec3::new(ice.length, ice.width, ice.thickness);
    let p = random::pack(lo, lo + extent, d, seed);
    let (volumes, heights) = random::prisms(
        &p.positions,
        &p.radii,
        z_bottom,
        ice.thickness,
        extent.x * extent.y * extent.z,
        draft_ratio,
    );
    let diameter = p.scale * d;
    Lattice {
        far_edge: far_edge(&p.positions, ice.velocity, diameter),
        positions: p.positions,
        radii: p.radii,
        diameter,
        volumes,
        heights,
        layer_spacing: fit.layer_spacing,
        layers: fit.layers,
        thickness: ice.thickness,
    }
}

/// Particles [`lattice`] lays out for `ice` [-], counted from the geometry without laying
/// them out: exact for the cubic and random packings, at most one row per layer and one
/// particle per row above it for the hexagonal and irregular ones. In f64, so an absurd sheet
/// gives a huge figure (or infinity), never an overflow.
pub fn count(ice: &LevelIce) -> f64 {
    let fit = layer_fit(ice.thickness, ice.particle_diameter, ice.packing);
    let d = fit.diameter;
    let layers = fit.layers as f64;
    let per_layer = match ice.packing {
        Packing::Random => {
            let extent = DVec3::new(ice.length, ice.width, ice.thickness);
            return random::count(extent, ice.particle_diameter);
        }
        Packing::Cubic => {
            let count = |extent: f64| (extent / d).round().max(1.0);
            count(ice.length) * count(ice.width)
        }
        Packing::Hexagonal | Packing::Irregular => {
            // The loops of `lattice` keep centres up to d'/2 (+ rounding) inside the box; the
            // unshifted rows and layers are the longest.
            let eps = 1e-9;
            let fits = |extent: f64, pitch: f64| {
                let n = ((extent - d) / pitch + eps).floor() + 1.0;
                if n >= 1.0 {
                    n
                } else {
                    0.0
                }
            };
            let n = fits(ice.width, d * row_ratio(ice.packing)) * fits(ice.length, d);
            // A sheet narrower than one particle gets one column.
            if n >= 1.0 {
                n
            } else {
                1.0
            }
        }
    };
    per_layer * layers
}

/// The particles on the sheet's far edges: all edges but the leading one (the edge whose
/// outward normal points most along the drift velocity). With no drift, all four.
fn far_edge(positions: &[DVec3], velocity: DVec3, d: f64) -> Vec<u32> {
    if positions.is_empty() {
        return Vec::new();
    }
    let (mut lo, mut hi) = (positions[0], positions[0]);
    for p in positions {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    // Outward normals of the edges −x, +x, −y, +y.
    let normals = [DVec3::NEG_X, DVec3::X, DVec3::NEG_Y, DVec3::Y];
    let horizontal = DVec3::new(velocity.x, velocity.y, 0.0);
    let leading = if horizontal.length() > 0.0 {
        let mut best = 0;
        for (e, n) in normals.iter().enumerate() {
            if n.dot(horizontal) > normals[best].dot(horizontal) {
                best = e;
            }
        }
        Some(best)
    } else {
        None
    };
    let tol = 0.6 * d;
    let on_edge = |p: &DVec3, e: usize| match e {
        0 => p.x - lo.x < tol,
        1 => hi.x - p.x < tol,
        2 => p.y - lo.y < tol,
        _ => hi.y - p.y < tol,
    };
    positions
        .iter()
        .enumerate()
        .filter(|(_, p)| (0..4).any(|e| Some(e) != leading && on_edge(p, e)))
        .map(|(i, _)| i as u32)
        .collect()
}

#[cfg(test)]
mod tests {
    // Rule pinned: a level sheet has the requested extent and layer count, floats with its
    // bottom at the given draft, and ties every edge but the leading one to anchors.
    use super::*;

    fn ice(packing: Packing) -> LevelIce {
        LevelIce {
            length: 2.0,
            width: 1.0,
            thickness: 0.3,
            particle_diameter: 0.1,
            packing,
            position: [-3.0, -0.5],
            velocity: DVec3::new(1.0, 0.0, 0.0),
            kb_kn: 1.0,
            ramp_time: 0.0,
        }
    }

    #[test]
    fn cubic_sheet_has_expected_counts_and_draft() {
        let l = lattice(&ice(Packing::Cubic), 0.9, 1);
        assert_eq!(l.positions.len(), 20 * 10 * 3);
        assert_eq!(l.layers, 3);
        let zmin = l
            .positions
            .iter()
            .map(|p| p.z)
            .fold(f64::INFINITY, f64::min);
        assert!((zmin - 0.05 - (-0.9 * 0.3)).abs() < 1e-12);
        let xmin = l
            .positions
            .iter()
            .map(|p| p.x)
            .fold(f64::INFINITY, f64::min);
        assert!((xmin - (-2.95)).abs() < 1e-12);
    }

    #[test]
    fn far_edges_exclude_the_leading_edge() {
        let l = lattice(&ice(Packing::Cubic), 0.9, 1);
        // Drift +x: leading edge is +x; tied: −x column and both y rows.
        let xmax = l
            .positions
            .iter()
            .map(|p| p.x)
            .fold(f64::NEG_INFINITY, f64::max);
        for &i in &l.far_edge {
            let p = l.positions[i as usize];
            assert!(p.x < -2.9 || p.y < -0.4 || p.y > 0.4);
        }
        assert!(l
            .far_edge
            .iter()
            .all(|&i| l.positions[i as usize].x < xmax - 1e-9
                || l.positions[i as usize].y.abs() > 0.4));
        // Per layer: 10 (−x) + 2·19 (sides, minus shared corners) = 48.
        assert_eq!(l.far_edge.len(), 3 * (10 + 2 * 19));
    }

    #[test]
    fn hexagonal_neighbours_are_one_diameter_apart() {
        let l = lattice(&ice(Packing::Hexagonal), 0.9, 1);
        let d = l.diameter;
        let p0 = l.positions[0];
        let mut touching = 0;
        for p in &l.positions[1..] {
            let dist = (*p - p0).length();
            assert!(dist > d - 1e-9, "overlap at {dist}");
            if dist < d + 1e-9 {
                touching += 1;
            }
        }
        // A corner particle of layer A touches 2 in its layer and 1 above (at least).
        assert!(touching >= 3, "{touching}");
        assert!((l.volumes[0] - d * d * d / 2f64.sqrt()).abs() < 1e-15);
    }

    /// Extent of the spheres: (min, max) per axis.
    fn span(l: &Lattice) -> (DVec3, DVec3) {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for (p, r) in l.positions.iter().zip(&l.radii) {
            lo = lo.min(*p - DVec3::splat(*r));
            hi = hi.max(*p + DVec3::splat(*r));
        }
        (lo, hi)
    }

    #[test]
    fn every_packing_fills_its_declared_box() {
        // The level-cone sheet (6 × 4 m, h = 0.25 m, d = 0.125 m) in each packing.
        for packing in [Packing::Cubic, Packing::Hexagonal, Packing::Irregular] {
            let sheet = LevelIce {
                length: 6.0,
                width: 4.0,
                thickness: 0.25,
                particle_diameter: 0.125,
                position: [-7.2, -2.0],
                packing,
                ..ice(packing)
            };
            let l = lattice(&sheet, 0.9, 1);
            let d = l.diameter;
            let (lo, hi) = span(&l);
            let jitter = if packing == Packing::Irregular {
                crate::assemble::packing::IRREGULAR_JITTER * d
            } else {
                1e-9
            };
            // Inside the box (to the jitter), and missing at most one diameter at the ends.
            assert!(
                lo.x >= -7.2 - jitter && hi.x <= -1.2 + jitter,
                "{packing:?} x {lo} {hi}"
            );
            assert!(
                lo.y >= -2.0 - jitter && hi.y <= 2.0 + jitter,
                "{packing:?} y {lo} {hi}"
            );
            assert!(
                hi.x - lo.x > 6.0 - d && hi.y - lo.y > 4.0 - d,
                "{packing:?} {lo} {hi}"
            );
            // Whole layers make up h exactly: mass and buoyancy see 0.25 m.
            assert!((l.thickness - 0.25).abs() < 1e-12);
            assert!((l.layers as f64 * l.layer_spacing - 0.25).abs() < 1e-12);
            // The represented volume is the box's to within the cells trimmed at the edges.
            let volume: f64 = l.volumes.iter().sum();
            assert!(
                (volume / (6.0 * 4.0 * 0.25) - 1.0).abs() < 0.06,
                "{packing:?}: volume {volume}"
            );
        }
    }

    #[test]
    fn count_matches_the_lattice_without_building_it() {
        for packing in [Packing::Cubic, Packing::Hexagonal, Packing::Irregular] {
            for (length, width, h, d) in [
                (2.0, 1.0, 0.3, 0.1),
                (6.0, 4.0, 0.25, 0.125),
                (5.3, 2.71, 0.4, 0.13),
                (0.05, 0.05, 0.2, 0.1),
            ] {
                let sheet = LevelIce {
                    length,
                    width,
                    thickness: h,
                    particle_diameter: d,
                    ..ice(packing)
                };
                let built = lattice(&sheet, 0.9, 1).positions.len() as f64;
                let counted = count(&sheet);
                // Exact for cubic, at most one row and one particle per row high otherwise.
                assert!(
                    counted >= built,
                    "{packing:?} {length}×{width}: {counted} < {built}"
                );
                let slack = if packing == Packing::Cubic { 0.0 } else { 0.08 };
                assert!(
                    counted <= built * (1.0 + slack),
                    "{packing:?} {length}×{width}: {counted} ≫ {built}"
                );
            }
        }
        // Absurd sheets count to huge figures without building anything.
        let huge = LevelIce {
            length: 1e9,
            particle_diameter: 1e-300,
            ..ice(Packing::Hexagonal)
        };
        assert!(count(&huge) > 1e30);
    }

    #[test]
    fn irregular_sheet_is_seeded_and_not_a_lattice() {
        let a = lattice(&ice(Packing::Irregular), 0.9, 1);
        let b = lattice(&ice(Packing::Irregular), 0.9, 1);
        let c = lattice(&ice(Packing::Irregular), 0.9, 2);
        let h = lattice(&ice(Packing::Hexagonal), 0.9, 1);
        assert_eq!(a, b);
        assert_ne!(a.positions, c.positions);
        assert_eq!(a.positions.len(), h.positions.len());
        assert!(a.radii.iter().any(|&r| r < 0.5 * a.diameter - 1e-6));
        assert_eq!(a.far_edge, h.far_edge);
    }
}
