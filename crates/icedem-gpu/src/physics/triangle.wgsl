// Sphere–triangle geometry: the GPU twin of icedem/src/physics/triangle.rs (SPEC §2.4), the
// same names, in f32. A parity test (tests/parity_structure.rs) holds the two together.

// The feature holding a closest point, as a u32: the triangle numbered as a one-face mesh in
// the order of TriMesh's global feature ids (faces, then edges, then vertices), so face 0,
// local edge k (0 = v0v1, 1 = v1v2, 2 = v2v0) 1 + k, local vertex k 4 + k (triangle.rs's
// feature_code). structure.wgsl turns a code into the mesh's global id.
const FEATURE_FACE: u32 = 0u;
const FEATURE_EDGE: u32 = 1u;
const FEATURE_VERTEX: u32 = 4u;

// A closest point [m] and the code of its feature.
struct ClosestPoint {
    point: vec3<f32>,
    feature: u32,
}

// The point of triangle abc closest to p [m], and its feature (closest_point_on_triangle):
// Ericson's Voronoi regions, vertices first, then edges, else the face; ties go to the
// lower-dimensional feature; a vertex result is the vertex itself, bit for bit.
fn closest_point_on_triangle(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> ClosestPoint {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ClosestPoint(a, FEATURE_VERTEX + 0u);
    }
    let bp = p - b;
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return ClosestPoint(b, FEATURE_VERTEX + 1u);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return ClosestPoint(a + v * ab, FEATURE_EDGE + 0u);
    }
    let cp = p - c;
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return ClosestPoint(c, FEATURE_VERTEX + 2u);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return ClosestPoint(a + w * ac, FEATURE_EDGE + 2u);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ClosestPoint(b + w * (c - b), FEATURE_EDGE + 1u);
    }
    let sum = va + vb + vc;
    let has_area = sum > 0.0;
    if !has_area {
        // Only a degenerate triangle gets here; fall back to the nearest of its sides.
        return nearest_side(p, a, b, c);
    }
    let v = vb / sum;
    let w = vc / sum;
    return ClosestPoint(a + ab * v + ac * w, FEATURE_FACE);
}

// Closest point on the three sides of a (degenerate) triangle (nearest_side).
fn nearest_side(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> ClosestPoint {
    var v = array<vec3<f32>, 3>(a, b, c);
    var best = ClosestPoint(a, FEATURE_VERTEX + 0u);
    // The largest f32, for the CPU's f64::INFINITY: a non-finite distance never wins.
    var best_d = 3.4028235e38;
    for (var k = 0u; k < 3u; k = k + 1u) {
        let s = v[k];
        let e = v[(k + 1u) % 3u];
        let se = e - s;
        let len2 = dot(se, se);
        var t = 0.0;
        if len2 > 0.0 {
            t = clamp(dot(p - s, se) / len2, 0.0, 1.0);
        }
        var q = ClosestPoint(s + t * se, FEATURE_EDGE + k);
        if t <= 0.0 {
            q = ClosestPoint(s, FEATURE_VERTEX + k);
        } else if t >= 1.0 {
            q = ClosestPoint(e, FEATURE_VERTEX + (k + 1u) % 3u);
        }
        let pq = p - q.point;
        let d = dot(pq, pq);
        if d < best_d {
            best_d = d;
            best = q;
        }
    }
    return best;
}
