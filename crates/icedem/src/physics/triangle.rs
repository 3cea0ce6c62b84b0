//! Sphere–triangle geometry (SPEC §2.4): the closest point of a triangle to a point, and which
//! feature (face, edge or vertex) it lies on.

use glam::DVec3;

/// The feature of a triangle that holds a closest point, in the triangle's local numbering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Feature {
    /// The interior of the face.
    Face,
    /// Local edge: 0 = v0v1, 1 = v1v2, 2 = v2v0 (the point is strictly between its ends).
    Edge(u8),
    /// Local vertex 0, 1 or 2.
    Vertex(u8),
}

/// The point of triangle `abc` closest to `p` [m], and the feature it lies on.
///
/// Voronoi-region classification after Ericson, *Real-Time Collision Detection* (2005),
/// §5.1.5: vertex regions are tested first, then edge regions, else the projection lies
/// inside the face. Ties on region boundaries go to the lower-dimensional feature, so
/// `Edge` means strictly between the ends and `Face` strictly inside. A vertex result is the
/// vertex itself, bit for bit. Meant for non-degenerate triangles (meshes reject zero-area
/// ones); a degenerate one still gets a point on one of its sides.
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Feature::Edge(1));
    }
    let sum = va + vb + vc;
    let has_area = sum > 0.0;
    if !has_area {
        // Only a degenerate triangle gets here; fall back to the nearest of its sides.
        return nearest_side(p, [a, b, c]);
    }
    let v = vb / sum;
    let w = vc / sum;
    (a + ab * v + ac * w, Feature::Face)
}

/// Closest point on the three sides of a (degenerate) triangle.
fn nearest_side(p: DVec3, v: [DVec3; 3]) -> (DVec3, Feature) {
    let mut best = (v[0], Feature::Vertex(0));
    let mut best_d = f64::INFINITY;
    for k in 0..3 {
        let (s, e) = (v[k], v[(k + 1) % 3]);
        let se = e - s;
        let len2 = se.length_squared();
        let t = if len2 > 0.0 {
            ((p - s).dot(se) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (q, f) = if t <= 0.0 {
            (s, Feature::Vertex(k as u8))
        } else if t >= 1.0 {
            (e, Feature::Vertex(((k + 1) % 3) as u8))
        } else {
            (s + t * se, Feature::Edge(k as u8))
        };
        let d = p.distance_squared(q);
        if d < best_d {
            best_d = d;
            best = (q, f);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    // Rule: the returned point is the triangle's closest point to p (no sample of the triangle
    // is closer) and its feature tag agrees with where that point lies.
    use super::*;
    use proptest::prelude::*;

    fn vec3() -> impl Strategy<Value = DVec3> {
        (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64).prop_map(|(x, y, z)| DVec3::new(x, y, z))
    }

    /// Barycentric coordinates of q (assumed in the plane of abc).
    fn barycentric(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> [f64; 3] {
        let n = (b - a).cross(c - a);
        let nn = n.length_squared();
        [
            (b - q).cross(c - q).dot(n) / nn,
            (c - q).cross(a - q).dot(n) / nn,
            (a - q).cross(b - q).dot(n) / nn,
        ]
    }

    fn segment_distance(p: DVec3, s: DVec3, e: DVec3) -> f64 {
        let se = e - s;
        let t = ((p - s).dot(se) / se.length_squared()).clamp(0.0, 1.0);
        p.distance(s + t * se)
    }

    proptest! {
        #[test]
        fn closest_point_beats_every_sample(a in vec3(), b in vec3(), c in vec3(), p in (vec3(), vec3()).prop_map(|(u, v)| 2.0 * u + 0.1 * v)) {
            let n = (b - a).cross(c - a);
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            // Skip slivers, whose tolerances would say nothing.
            prop_assume!(n.length() > 1e-2 * longest * longest);
            let scale = longest.max(p.length());
            let tol = 1e-9 * scale;
            let (q, f) = closest_point_on_triangle(p, a, b, c);
            let dq = p.distance(q);

            // On the triangle: in its plane with non-negative barycentrics.
            prop_assert!((q - a).dot(n / n.length()).abs() <= tol);
            let bary = barycentric(q, a, b, c);
            prop_assert!(bary.iter().all(|&l| l >= -1e-9), "bary {:?}", bary);

            // No sample of the triangle (a barycentric grid, which includes the sides and corners) is closer.
            let m = 60;
            for i in 0..=m {
                for j in 0..=(m - i) {
                    let (u, v) = (i as f64 / m as f64, j as f64 / m as f64);
                    let s = a + u * (b - a) + v * (c - a);
                    prop_assert!(dq <= p.distance(s) + tol, "sample {s} closer than {q}");
                }
            }
            // Nor is any exact point of the sides.
            for (s, e) in [(a, b), (b, c), (c, a)] {
                prop_assert!(dq <= segment_distance(p, s, e) + tol);
            }

            let corners = [a, b, c];
            match f {
                Feature::Vertex(k) => prop_assert_eq!(q, corners[k as usize]),
                Feature::Edge(k) => {
                    let (s, e) = (corners[k as usize], corners[(k as usize + 1) % 3]);
                    prop_assert!(segment_distance(q, s, e) <= tol);
                    prop_assert!(q != s && q != e);
                    // p − q is perpendicular to the edge: q is its closest point on that line.
                    prop_assert!((p - q).dot((e - s).normalize()).abs() <= tol);
                    // The barycentric of the opposite vertex vanishes on that edge.
                    prop_assert!(bary[(k as usize + 2) % 3].abs() <= 1e-9);
                }
                Feature::Face => {
                    prop_assert!(bary.iter().all(|&l| l > 0.0), "face point not strictly inside: {:?}", bary);
                    // p − q is along the normal: q is p's projection.
                    prop_assert!((p - q).cross(n / n.length()).length() <= tol);
                }
            }
        }
    }

    #[test]
    fn each_region_of_a_unit_triangle() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        let cases = [
            (
                DVec3::new(0.2, 0.2, 3.0),
                DVec3::new(0.2, 0.2, 0.0),
                Feature::Face,
            ),
            (DVec3::new(-1.0, -1.0, 1.0), a, Feature::Vertex(0)),
            (DVec3::new(2.0, -0.5, 0.0), b, Feature::Vertex(1)),
            (DVec3::new(-0.5, 2.0, -1.0), c, Feature::Vertex(2)),
            (
                DVec3::new(0.5, -1.0, 0.0),
                DVec3::new(0.5, 0.0, 0.0),
                Feature::Edge(0),
            ),
            (
                DVec3::new(1.0, 1.0, 0.5),
                DVec3::new(0.5, 0.5, 0.0),
                Feature::Edge(1),
            ),
            (
                DVec3::new(-2.0, 0.25, 0.0),
                DVec3::new(0.0, 0.25, 0.0),
                Feature::Edge(2),
            ),
        ];
        for (p, q, f) in cases {
            let (got, feature) = closest_point_on_triangle(p, a, b, c);
            assert_eq!(feature, f, "p = {p}");
            assert!(got.distance(q) < 1e-15, "p = {p}: {got} vs {q}");
        }
    }

    #[test]
    fn degenerate_triangle_still_gets_a_side_point() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, 2.0 * DVec3::X);
        let (q, _) = closest_point_on_triangle(DVec3::new(1.5, 1.0, 0.0), a, b, c);
        assert!(q.distance(DVec3::new(1.5, 0.0, 0.0)) < 1e-15);
    }
}
