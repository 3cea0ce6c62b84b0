//! A level ice sheet as a bonded lattice of spheres (SPEC §1.1): cubic or hexagonal close
//! packing, placed at its floating draft, with the far-edge boundary springs of Kb/Kn.

use crate::scenario::{LevelIce, Packing};
use glam::DVec3;

/// The particles of one level ice sheet before they join a model.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// Particle centres [m].
    pub positions: Vec<DVec3>,
    /// Particle diameter [m] (all equal).
    pub diameter: f64,
    /// Volume each particle represents (its lattice cell) [m³].
    pub cell_volume: f64,
    /// Height of the represented prism (the layer spacing) [m].
    pub layer_spacing: f64,
    /// Number of layers [-].
    pub layers: usize,
    /// Modelled thickness = layers × layer spacing [m]: what mass and buoyancy see.
    pub thickness: f64,
    /// Indices of the particles tied to boundary anchors (far edges), ascending.
    pub far_edge: Vec<u32>,
}

/// Lays out a level ice sheet whose bottom sits at z = −`draft_ratio`·(modelled thickness)
/// (its hydrostatic draft when `draft_ratio` = ρi/ρw).
pub fn lattice(ice: &LevelIce, draft_ratio: f64) -> Lattice {
    let d = ice.particle_diameter;
    let (x0, y0) = (ice.position[0], ice.position[1]);
    let count = |extent: f64, spacing: f64| ((extent / spacing).round() as usize).max(1);
    let mut positions = Vec::new();
    let (cell_volume, layer_spacing, layers, nx, ny, row_spacing);
    match ice.packing {
        Packing::Cubic => {
            layer_spacing = d;
            row_spacing = d;
            cell_volume = d * d * d;
            nx = count(ice.length, d);
            ny = count(ice.width, d);
            layers = count(ice.thickness, d);
        }
        Packing::Hexagonal => {
            // Triangular layers of spacing d, stacked ABAB at d·√(2/3): every particle
            // touches 6 in its layer and 3 in each neighbouring layer.
            layer_spacing = d * (2.0f64 / 3.0).sqrt();
            row_spacing = d * 3f64.sqrt() / 2.0;
            cell_volume = d * d * d / 2f64.sqrt();
            nx = count(ice.length, d);
            ny = count(ice.width, row_spacing);
            layers = count(ice.thickness, layer_spacing);
        }
    }
    let thickness = layers as f64 * layer_spacing;
    let z_bottom = -draft_ratio * thickness;
    for k in 0..layers {
        for j in 0..ny {
            for i in 0..nx {
                let (mut x, mut y) = (
                    x0 + (i as f64 + 0.5) * d,
                    y0 + 0.5 * d + j as f64 * row_spacing,
                );
                if ice.packing == Packing::Hexagonal {
                    if j % 2 == 1 {
                        x += 0.5 * d;
                    }
                    if k % 2 == 1 {
                        // Layer B sits over the centroids of layer A's triangles.
                        x += 0.5 * d;
                        y += d / (2.0 * 3f64.sqrt());
                    }
                }
                let z = z_bottom + (k as f64 + 0.5) * layer_spacing;
                positions.push(DVec3::new(x, y, z));
            }
        }
    }
    let far_edge = far_edge(&positions, ice.velocity, d);
    Lattice {
        positions,
        diameter: d,
        cell_volume,
        layer_spacing,
        layers,
        thickness,
        far_edge,
    }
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
        }
    }

    #[test]
    fn cubic_sheet_has_expected_counts_and_draft() {
        let l = lattice(&ice(Packing::Cubic), 0.9);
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
        let l = lattice(&ice(Packing::Cubic), 0.9);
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
        let l = lattice(&ice(Packing::Hexagonal), 0.9);
        let p0 = l.positions[0];
        let mut touching = 0;
        for p in &l.positions[1..] {
            let dist = (*p - p0).length();
            assert!(dist > 0.1 - 1e-9, "overlap at {dist}");
            if dist < 0.1 + 1e-9 {
                touching += 1;
            }
        }
        // A corner particle of layer A touches 2 in its layer and 1 above (at least).
        assert!(touching >= 3, "{touching}");
        assert!((l.cell_volume - 1e-3 / 2f64.sqrt()).abs() < 1e-15);
    }
}
