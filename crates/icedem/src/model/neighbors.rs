//! Neighbour search: a uniform cell list over the particles, and the list of pairs whose
//! spheres are within a skin of touching (SPEC §7: linear in the particle count).
//!
//! The result is sorted by (i, j) with i < j and does not depend on the thread count: each
//! fixed chunk of particles yields its pairs in order, and the chunks are concatenated in
//! order.

use glam::DVec3;
use rayon::prelude::*;

/// Particles per parallel work item; fixed so the output order is thread-count independent.
const CHUNK: usize = 1024;

/// A dense uniform grid of cells, each listing the particles whose centre it holds.
pub struct CellGrid {
    origin: DVec3,
    inv_cell: f64,
    dims: [usize; 3],
    /// `start[c]..start[c + 1]` indexes `particles` for cell c.
    start: Vec<u32>,
    particles: Vec<u32>,
}

impl CellGrid {
    /// Bins `positions` [m] into cells of at least `cell_size` [m]. The cell is enlarged when
    /// the particles are spread so thinly that the grid would exceed 8 cells per particle, so
    /// memory stays linear in the particle count whatever the scatter.
    pub fn new(positions: &[DVec3], cell_size: f64) -> Self {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for p in positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        if positions.is_empty() {
            lo = DVec3::ZERO;
            hi = DVec3::ZERO;
        }
        let extent = (hi - lo).max(DVec3::splat(0.0));
        let max_cells = (8 * positions.len()).max(64) as f64;
        let mut cell = cell_size.max(1e-12);
        let dims = loop {
            let d = [
                (extent.x / cell).floor() as usize + 1,
                (extent.y / cell).floor() as usize + 1,
                (extent.z / cell).floor() as usize + 1,
            ];
            if (d[0] as f64) * (d[1] as f64) * (d[2] as f64) <= max_cells {
                break d;
            }
            cell *= 1.5;
        };
        let inv_cell = 1.0 / cell;
        let n_cells = dims[0] * dims[1] * dims[2];
        let cell_of: Vec<u32> = positions
            .iter()
            .map(|p| Self::index(lo, inv_cell, dims, *p) as u32)
            .collect();
        // Counting sort by cell: particles of a cell stay in ascending index order.
        let mut start = vec![0u32; n_cells + 1];
        for &c in &cell_of {
            start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut particles = vec![0u32; positions.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            particles[fill[c as usize] as usize] = i as u32;
            fill[c as usize] += 1;
        }
        CellGrid {
            origin: lo,
            inv_cell,
            dims,
            start,
            particles,
        }
    }

    fn coords(origin: DVec3, inv_cell: f64, dims: [usize; 3], p: DVec3) -> [usize; 3] {
        let q = (p - origin) * inv_cell;
        let c = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
        [c(q.x, dims[0]), c(q.y, dims[1]), c(q.z, dims[2])]
    }

    fn index(origin: DVec3, inv_cell: f64, dims: [usize; 3], p: DVec3) -> usize {
        let [x, y, z] = Self::coords(origin, inv_cell, dims, p);
        (z * dims[1] + y) * dims[0] + x
    }

    /// Calls `f` with every particle in the 27 cells around `p`.
    pub fn for_each_near(&self, p: DVec3, mut f: impl FnMut(u32)) {
        let [cx, cy, cz] = Self::coords(self.origin, self.inv_cell, self.dims, p);
        for z in cz.saturating_sub(1)..=(cz + 1).min(self.dims[2] - 1) {
            for y in cy.saturating_sub(1)..=(cy + 1).min(self.dims[1] - 1) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(self.dims[0] - 1));
                let (s, e) = (
                    self.start[row + x0] as usize,
                    self.start[row + x1 + 1] as usize,
                );
                for &j in &self.particles[s..e] {
                    f(j);
                }
            }
        }
    }
}

/// All pairs (i < j) whose spheres are closer than touching plus `extra` [m]:
/// |xi − xj| < ri + rj + extra, for which `keep(i, j)` holds. Sorted by (i, j).
pub fn pairs_within(
    positions: &[DVec3],
    radii: &[f64],
    extra: f64,
    keep: impl Fn(u32, u32) -> bool + Sync,
) -> Vec<[u32; 2]> {
    let r_max = radii.iter().cloned().fold(0.0, f64::max);
    let grid = CellGrid::new(positions, 2.0 * r_max + extra);
    let chunks: Vec<Vec<[u32; 2]>> = (0..positions.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut out = Vec::new();
            let mut near = Vec::new();
            for i in c * CHUNK..((c + 1) * CHUNK).min(positions.len()) {
                let (pi, ri) = (positions[i], radii[i]);
                near.clear();
                grid.for_each_near(pi, |j| {
                    let j_us = j as usize;
                    if j_us > i {
                        let cut = ri + radii[j_us] + extra;
                        if (positions[j_us] - pi).length_squared() < cut * cut {
                            near.push(j);
                        }
                    }
                });
                near.sort_unstable();
                for &j in &near {
                    if keep(i as u32, j) {
                        out.push([i as u32, j]);
                    }
                }
            }
            out
        })
        .collect();
    chunks.concat()
}

#[cfg(test)]
mod tests {
    // Rule pinned: the cell-list pair search finds exactly the pairs a brute-force O(N²) loop
    // finds, in sorted order.
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn matches_brute_force() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let n = 3000;
        let positions: Vec<DVec3> = (0..n)
            .map(|_| {
                DVec3::new(
                    rng.random::<f64>() * 3.0,
                    rng.random::<f64>() * 2.0,
                    rng.random::<f64>() * 0.3,
                )
            })
            .collect();
        let radii: Vec<f64> = (0..n).map(|_| 0.02 + 0.02 * rng.random::<f64>()).collect();
        let got = pairs_within(&positions, &radii, 0.01, |_, _| true);
        let mut want = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let cut = radii[i] + radii[j] + 0.01;
                if (positions[i] - positions[j]).length_squared() < cut * cut {
                    want.push([i as u32, j as u32]);
                }
            }
        }
        assert!(!want.is_empty());
        assert_eq!(got, want);
    }

    #[test]
    fn scattered_particles_keep_the_grid_small() {
        let positions = vec![DVec3::ZERO, DVec3::new(1e6, 1e6, 1e6)];
        let g = CellGrid::new(&positions, 0.1);
        assert!(g.start.len() <= 65 + 1);
        assert!(pairs_within(&positions, &[0.05, 0.05], 0.0, |_, _| true).is_empty());
    }
}
