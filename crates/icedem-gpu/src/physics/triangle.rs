//! Host side of `triangle.wgsl`: the u32 codes its `closest_point_on_triangle` gives the
//! features of `icedem::physics::triangle`.
//!
//! A triangle is numbered as a one-face mesh, in the order of `TriMesh`'s global feature ids
//! (faces `0..T`, then edges, then vertices): face 0, local edge k 1 + k, local vertex k
//! 4 + k. `structure.wgsl` maps a code to the mesh's global id the way `sphere_mesh_contacts`
//! does (face → t, edge k → T + `triangle_edges[t][k]`, vertex k → T + E +
//! `triangles[t][k]`).

use icedem::physics::triangle::Feature;

/// The WGSL source of the sphere–triangle geometry.
pub const WGSL: &str = include_str!("triangle.wgsl");

/// Code of the face (`FEATURE_FACE` of `triangle.wgsl`).
pub const FEATURE_FACE: u32 = 0;
/// Code of local edge 0 (`FEATURE_EDGE`); edge k is this + k.
pub const FEATURE_EDGE: u32 = 1;
/// Code of local vertex 0 (`FEATURE_VERTEX`); vertex k is this + k.
pub const FEATURE_VERTEX: u32 = 4;

/// The code of `f`.
pub fn feature_code(f: Feature) -> u32 {
    match f {
        Feature::Face => FEATURE_FACE,
        Feature::Edge(k) => FEATURE_EDGE + k as u32,
        Feature::Vertex(k) => FEATURE_VERTEX + k as u32,
    }
}

/// The feature of `code`, or `None` past the last (6).
pub fn feature_of_code(code: u32) -> Option<Feature> {
    match code {
        FEATURE_FACE => Some(Feature::Face),
        1..=3 => Some(Feature::Edge((code - FEATURE_EDGE) as u8)),
        4..=6 => Some(Feature::Vertex((code - FEATURE_VERTEX) as u8)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: every feature has one code and decodes back; the WGSL constants are the
    // host's.
    use super::*;

    #[test]
    fn codes_round_trip_in_mesh_order() {
        let all = [
            Feature::Face,
            Feature::Edge(0),
            Feature::Edge(1),
            Feature::Edge(2),
            Feature::Vertex(0),
            Feature::Vertex(1),
            Feature::Vertex(2),
        ];
        for (i, f) in all.into_iter().enumerate() {
            assert_eq!(feature_code(f), i as u32);
            assert_eq!(feature_of_code(i as u32), Some(f));
        }
        assert_eq!(feature_of_code(7), None);
        for (name, v) in [
            ("FEATURE_FACE", FEATURE_FACE),
            ("FEATURE_EDGE", FEATURE_EDGE),
            ("FEATURE_VERTEX", FEATURE_VERTEX),
        ] {
            assert!(
                WGSL.contains(&format!("const {name}: u32 = {v}u;")),
                "{name} differs in triangle.wgsl"
            );
        }
    }
}
