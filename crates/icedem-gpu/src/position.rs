//! Positions on the device: an integer cell and an f32 offset inside it (SPEC §2.5).
//!
//! An f32 coordinate 1 km from the origin has a resolution of 6·10⁻⁵ m, coarser than the
//! 10⁻⁵ m contact overlap the engine must resolve. So a position is stored as a cell index
//! (`vec4<i32>`, w unused) and an offset in [0, L) from the cell's corner (`vec4<f32>`, w
//! free for another column), with L a power of two no smaller than the largest particle
//! diameter. The separation of two particles is formed from the integer difference of their
//! cells (exact) plus the difference of their offsets (numbers below L), so its error is
//! about 6·10⁻⁸·L wherever the pair is: 7.5·10⁻⁹ m for 0.125 m particles. Moving a particle
//! adds to its offset and carries whole cells into the index; because L is a power of two
//! the carry `offset − k·L` is exact. Chrono DEM-Engine stores positions the same way (an
//! owner voxel plus a local offset); the idea is taken from there, the code is ours.

use glam::DVec3;

/// The offset cell L [m] for particles of largest diameter `diameter` [m]: the smallest
/// power of two ≥ the diameter.
pub fn cell_size(diameter: f64) -> f64 {
    if !(diameter.is_finite() && diameter > 0.0) {
        return 1.0;
    }
    2f64.powi(diameter.log2().ceil() as i32)
}

/// Splits a position [m] into its cell index and its offset [m] in cells of size `l` [m].
pub fn split(x: DVec3, l: f64) -> ([i32; 4], [f32; 4]) {
    let c = (x / l).floor();
    let o = x - c * l;
    (
        [c.x as i32, c.y as i32, c.z as i32, 0],
        [o.x as f32, o.y as f32, o.z as f32, 0.0],
    )
}

/// Joins a cell index and an offset [m] back into a position [m].
pub fn join(cell: [i32; 4], offset: [f32; 4], l: f64) -> DVec3 {
    DVec3::new(
        cell[0] as f64 * l + offset[0] as f64,
        cell[1] as f64 * l + offset[1] as f64,
        cell[2] as f64 * l + offset[2] as f64,
    )
}

#[cfg(test)]
mod tests {
    // Rule pinned: a position survives split and join to within the offset's f32 resolution,
    // anywhere in a 1 km domain.
    use super::*;

    #[test]
    fn cell_is_the_power_of_two_at_or_above_the_diameter() {
        assert_eq!(cell_size(0.125), 0.125);
        assert_eq!(cell_size(0.1), 0.125);
        assert_eq!(cell_size(0.3), 0.5);
        assert_eq!(cell_size(f64::NAN), 1.0);
    }

    #[test]
    fn split_join_round_trip_far_from_the_origin() {
        let l = cell_size(0.1);
        for x in [
            DVec3::new(0.0312, -0.77, 0.1),
            DVec3::new(999.987_654, -1000.0001, -0.2),
            DVec3::new(-512.5, 731.06, 3.0),
        ] {
            let (c, o) = split(x, l);
            assert!(o[..3].iter().all(|&v| (0.0..l as f32).contains(&v)));
            let back = join(c, o, l);
            assert!((back - x).abs().max_element() < 1e-8, "{x} -> {back}");
        }
    }
}
