//! The `random` packing (SPEC §1.1): a seeded polydisperse random dense packing of spheres
//! in a box, with no lattice directions, so that cracks follow the loads, not rows of
//! particles.
//!
//! Method: collective rearrangement (Jodrey & Tory 1985; the overlap-removal form of
//! Clarke & Wiley 1987). N radii are drawn uniform in [`RADIUS_BAND`]·d/2 and N centres
//! uniform in the box, N chosen so that the spheres would fill [`nominal_fraction`] of it.
//! Each iteration sweeps the spheres in index order (Gauss–Seidel: serial, so the result is
//! the same on any machine); a sphere moves by the sum of its overlaps with its neighbours,
//! along the lines of centres, and is put back inside the box. The iterations stop when the
//! largest overlap is below [`TOLERANCE`] of rA + rB. The nominal fraction is above what the
//! rearrangement can reach, so after [`RELAX_ITERATIONS`] the radii shrink by
//! [`SHRINK_PER_ITERATION`] per iteration until the overlaps are gone (a slow compression
//! against the jamming point, as in Jodrey & Tory's shrinking outer diameter): the slower the
//! shrink, the denser the result. At the end each radius is cut to its share of the closest
//! pair, so no two spheres overlap at all.
//!
//! Measured (seed 1, 6 × 4 m, d = 0.125 m, and 3 × 3 × 1 m): packing fraction 0.55 at h/d = 2
//! and 0.60 at h/d = 8 (the walls of a thin sheet leave a looser layer along them), the
//! radii shrunk by 1.9 % and 0.7 %, in 390 and 270 iterations (about 0.4 µs per sphere and
//! iteration: 10⁵ spheres in about 15 s on one core).
//!
//! Why collective rearrangement rather than gravitational deposition or Potyondy & Cundall's
//! radius expansion: both need a dynamic run per sheet and give a packing with a preferred
//! (vertical) direction of the contacts or a thickness known only after the run; the
//! rearrangement is isotropic in the plane (random start, pushes along the lines of
//! centres), geometric only (no masses, no time step), and bounded by its box, so the top
//! and bottom of the sheet are at the declared thickness. Why not random sequential addition:
//! it jams at a fraction of about 0.38, far below a dense packing.
//!
//! The mass and buoyancy of the spheres ([`prisms`]) make the sheet weigh ρi·V and float at
//! ρi/ρw·h: the represented volumes are the sphere volumes scaled to the box's, and the
//! buoyancy prism of a sphere is centred on it, as tall as the sheet's bottom or top is far
//! (times a factor η that puts the hydrostatic equilibrium at the draft exactly).

use glam::DVec3;
use rand::{Rng, SeedableRng};

use crate::model::neighbors::CellGrid;

/// Radii of the random packing: uniform in this band times d/2 [-].
pub const RADIUS_BAND: (f64, f64) = (0.8, 1.2);
/// Largest gap between the surfaces of two bonded particles of the random packing, as a
/// fraction of rA + rB [-].
pub const RANDOM_GAP: f64 = 0.1;
/// Largest overlap left by the rearrangement, as a fraction of rA + rB [-]: the radii are
/// then cut by at most this much.
pub const TOLERANCE: f64 = 1e-4;
/// Iterations of the rearrangement at the drawn radii [-].
pub const RELAX_ITERATIONS: usize = 200;
/// Relative shrink of the radii per iteration after [`RELAX_ITERATIONS`] [-].
pub const SHRINK_PER_ITERATION: f64 = 1e-4;
/// Iterations at most, shrink included [-]: by then the radii have shrunk by 1 − (1 −
/// 1e-4)^2800 ≈ 24 %, which any box holds.
pub const MAX_ITERATIONS: usize = 3000;

/// Fraction of a box of thickness h the spheres of diameter d are drawn to fill [-]:
/// 0.62·(1 − 0.12·d/h), a few per cent above what the rearrangement reaches (bulk 0.60; the
/// walls of a thin box leave a looser layer along them, about 0.12·d/h of its volume), so
/// that the final shrink is small (1–2 %) and the spheres end up jammed against each other.
pub fn nominal_fraction(thickness: f64, d: f64) -> f64 {
    0.62 * (1.0 - 0.12 * d / thickness).max(0.0)
}

/// Mean volume of a sphere of the band for diameter `d` [m³]: (π/6)·d³·E[u³], u uniform in
/// [`RADIUS_BAND`], E[u³] = (b⁴ − a⁴)/(4(b − a)).
pub fn mean_sphere_volume(d: f64) -> f64 {
    let (a, b) = RADIUS_BAND;
    std::f64::consts::PI / 6.0 * d * d * d * (b.powi(4) - a.powi(4)) / (4.0 * (b - a))
}

/// Spheres the random packing puts in a box `extent` [m] for diameter `d` [m] [-]: the
/// nominal fraction of its volume over the mean sphere volume, at least one. In f64, so an
/// absurd box gives a huge figure (or infinity), never an overflow.
pub fn count(extent: DVec3, d: f64) -> f64 {
    let n = (nominal_fraction(extent.z, d) * extent.x * extent.y * extent.z
        / mean_sphere_volume(d))
    .round();
    if n >= 1.0 {
        n
    } else {
        1.0
    }
}

/// A random packing in a box.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomPacking {
    /// Sphere centres [m].
    pub positions: Vec<DVec3>,
    /// Sphere radii [m]: within [`RADIUS_BAND`]·`scale`·d/2 (to [`TOLERANCE`]).
    pub radii: Vec<f64>,
    /// Factor the radii shrank by to fit [-]: 1 where the nominal fraction fitted.
    pub scale: f64,
}

/// Packs [`count`] spheres of diameters in [`RADIUS_BAND`]·`d` [m] into the box `lo`..`hi`
/// [m] by the rearrangement of the module doc, seeded by `seed`. Every sphere lies inside the
/// box; a box thinner than a sphere gets its spheres' centres on its mid-plane.
pub fn pack(lo: DVec3, hi: DVec3, d: f64, seed: u64) -> RandomPacking {
    let extent = hi - lo;
    let n = count(extent, d) as usize;
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let (a, b) = RADIUS_BAND;
    let drawn: Vec<f64> = (0..n).map(|_| 0.5 * d * rng.random_range(a..=b)).collect();
    let mut positions: Vec<DVec3> = (0..n)
        .map(|_| {
            DVec3::new(
                lo.x + rng.random::<f64>() * extent.x,
                lo.y + rng.random::<f64>() * extent.y,
                lo.z + rng.random::<f64>() * extent.z,
            )
        })
        .collect();
    let mut scale = 1.0;
    let inside = |p: DVec3, r: f64| {
        let clamp = |v: f64, lo: f64, hi: f64| {
            if hi - lo < 2.0 * r {
                0.5 * (lo + hi)
            } else {
                v.clamp(lo + r, hi - r)
            }
        };
        DVec3::new(
            clamp(p.x, lo.x, hi.x),
            clamp(p.y, lo.y, hi.y),
            clamp(p.z, lo.z, hi.z),
        )
    };
    for p in positions.iter_mut().zip(&drawn) {
        *p.0 = inside(*p.0, *p.1);
    }
    let r_max = drawn.iter().cloned().fold(0.0, f64::max);
    let mut radii = drawn.clone();
    for iteration in 0..MAX_ITERATIONS {
        // Cells a fifth wider than the largest pair: a pair whose spheres came within reach
        // during the sweep is found by the next one.
        let grid = CellGrid::new(&positions, 2.4 * r_max * scale);
        let mut worst = 0.0f64;
        for i in 0..n {
            let (p, r) = (positions[i], radii[i]);
            let mut push = DVec3::ZERO;
            grid.for_each_near(p, |j| {
                let j = j as usize;
                if j == i {
                    return;
                }
                let touch = r + radii[j];
                let gap = p - positions[j];
                let dist2 = gap.length_squared();
                if dist2 < touch * touch {
                    let dist = dist2.sqrt();
                    // Coincident centres part along a direction fixed by the pair.
                    let normal = if dist > 0.0 {
                        gap / dist
                    } else {
                        coincident_direction(i.min(j), i.max(j)) * (i.cmp(&j) as i8 as f64)
                    };
                    push += (touch - dist) * normal;
                    worst = worst.max((touch - dist) / touch);
                }
            });
            positions[i] = inside(p + push, r);
        }
        if worst < TOLERANCE {
            break;
        }
        if iteration + 1 >= RELAX_ITERATIONS {
            scale *= 1.0 - SHRINK_PER_ITERATION;
            for (r, d) in radii.iter_mut().zip(&drawn) {
                *r = d * scale;
            }
        }
    }
    // Cut each radius to its share of the closest pair: no overlap at all.
    let cut = radii.clone();
    for [i, j] in crate::model::neighbors::pairs_within(&positions, &cut, 0.0, |_, _| true) {
        let (i, j) = (i as usize, j as usize);
        let f = (positions[j] - positions[i]).length() / (cut[i] + cut[j]);
        radii[i] = radii[i].min(cut[i] * f);
        radii[j] = radii[j].min(cut[j] * f);
    }
    RandomPacking {
        positions,
        radii,
        scale,
    }
}

/// A direction for a pair of coincident centres: fixed by the pair's indices, so the
/// rearrangement stays deterministic.
fn coincident_direction(i: usize, j: usize) -> DVec3 {
    let t = (i.wrapping_mul(31).wrapping_add(j) % 360) as f64 * std::f64::consts::PI / 180.0;
    DVec3::new(t.cos(), t.sin(), 0.0)
}

/// The represented volumes [m³] and buoyancy prism heights [m] of the spheres of a random
/// sheet whose bottom is at `z_bottom` [m], `thickness` h [m] thick, standing for `volume`
/// [m³] of ice, that floats with `draft_ratio` = ρi/ρw.
///
/// Volumes: the sphere volumes scaled so that they sum to `volume` (mass ρi × volume, so the
/// sheet has the mass of its ice). Prisms: centred on the sphere (the engine's prism
/// buoyancy, [`crate::physics::water::prism_submerged_fraction`]), of height 2η·min(u, h − u)
/// with u the height of the centre above the bottom, the tallest prism inside the sheet for
/// η = 1. A lattice's prisms tile the thickness (one per layer); a random packing's do not,
/// so η is chosen (by bisection) for the rigid sheet's buoyancy Σ ρw·Vi·fi(z_bottom + ρi/ρw·h)
/// to equal its weight ρi·Σ Vi: the sheet then floats at ρi/ρw·h. The submerged fraction
/// falls with η for a sphere below that waterline and rises for one above it, so the balance
/// is monotone in η: its excess is 1 − ρi/ρw − (the volume above the waterline) at η → 0 and
/// ½ − ρi/ρw at η → ∞. Where it does not change sign (a draft ratio under ½), η = 1.
pub fn prisms(
    positions: &[DVec3],
    radii: &[f64],
    z_bottom: f64,
    thickness: f64,
    volume: f64,
    draft_ratio: f64,
) -> (Vec<f64>, Vec<f64>) {
    let spheres: f64 = radii.iter().map(|r| r * r * r).sum();
    let volumes: Vec<f64> = radii.iter().map(|r| volume * r * r * r / spheres).collect();
    let half: Vec<f64> = positions
        .iter()
        .zip(radii)
        .map(|(p, r)| {
            let u = p.z - z_bottom;
            u.min(thickness - u).max(*r)
        })
        .collect();
    let waterline = z_bottom + draft_ratio * thickness;
    let excess = |eta: f64| -> f64 {
        positions
            .iter()
            .zip(&half)
            .zip(&volumes)
            .map(|((p, m), v)| {
                let h = 2.0 * eta * m;
                v * (crate::physics::water::prism_submerged_fraction(p.z - waterline, h)
                    - draft_ratio)
            })
            .sum()
    };
    let mut eta = 1.0;
    let (mut lo, mut hi) = (1e-6, 1.0);
    while excess(hi) > 0.0 && hi < 1e6 {
        hi *= 2.0;
    }
    if excess(lo) > 0.0 && excess(hi) <= 0.0 {
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if excess(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        eta = 0.5 * (lo + hi);
    }
    let heights = half.iter().map(|m| 2.0 * eta * m).collect();
    (volumes, heights)
}

#[cfg(test)]
mod tests {
    // Rule pinned: the packing is seeded, fills its box without overlaps to the stated
    // fraction, and its prisms put the rigid sheet's equilibrium at ρi/ρw·h.
    use super::*;

    fn sheet(seed: u64) -> RandomPacking {
        pack(DVec3::ZERO, DVec3::new(1.0, 0.8, 0.3), 0.1, seed)
    }

    #[test]
    fn count_is_the_nominal_fraction() {
        let e = DVec3::new(1.0, 0.8, 0.3);
        let n = count(e, 0.1);
        let phi = n * mean_sphere_volume(0.1) / (e.x * e.y * e.z);
        assert!((phi - nominal_fraction(0.3, 0.1)).abs() < 0.01, "{phi}");
        assert_eq!(sheet(1).positions.len(), n as usize);
        assert_eq!(count(DVec3::splat(1e-9), 0.1), 1.0);
    }

    #[test]
    fn packing_is_seeded_inside_its_box_and_without_overlap() {
        let (a, b, c) = (sheet(5), sheet(5), sheet(6));
        assert_eq!(a, b);
        assert_ne!(a.positions, c.positions);
        for (i, (p, r)) in a.positions.iter().zip(&a.radii).enumerate() {
            assert!(p.x - r >= -1e-12 && p.x + r <= 1.0 + 1e-12);
            assert!(p.z - r >= -1e-12 && p.z + r <= 0.3 + 1e-12);
            for j in 0..i {
                let dist = (a.positions[j] - *p).length();
                assert!(dist >= r + a.radii[j] - 1e-12, "{i} {j}");
            }
        }
    }

    #[test]
    fn prisms_put_the_equilibrium_at_the_draft() {
        let p = sheet(1);
        let ratio = 900.0 / 1025.0;
        let (volumes, heights) = prisms(&p.positions, &p.radii, 0.0, 0.3, 0.24, ratio);
        assert!((volumes.iter().sum::<f64>() - 0.24).abs() < 1e-12);
        let buoyant: f64 = p
            .positions
            .iter()
            .zip(&heights)
            .zip(&volumes)
            .map(|((q, h), v)| {
                v * crate::physics::water::prism_submerged_fraction(q.z - ratio * 0.3, *h)
            })
            .sum();
        assert!((buoyant / (ratio * 0.24) - 1.0).abs() < 1e-9, "{buoyant}");
    }
}
