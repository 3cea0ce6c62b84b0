//! Triangle meshes of structures: validated vertices and triangles, the edge topology and the
//! global feature numbering (faces, then edges, then vertices) that structure contacts use.

use crate::model::memory::{format_bytes, format_count, Limit};
use glam::DVec3;
use thiserror::Error;

/// Why a mesh (or a structure that builds one) was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeshError {
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// A triangle refers to a vertex that does not exist (indices count from 0).
    #[error("triangle {triangle} refers to node {index}, but there are only {vertex_count} nodes")]
    IndexOutOfRange {
        /// Triangle number (position in the triangle list, from 0).
        triangle: usize,
        /// The offending vertex index.
        index: u32,
        /// How many vertices the mesh has.
        vertex_count: usize,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("node {node} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFiniteVertex {
        /// Node number (position in the vertex list, from 0).
        node: usize,
        /// x [m].
        x: f64,
        /// y [m].
        y: f64,
        /// z [m].
        z: f64,
    },
    /// A triangle has (numerically) zero area: repeated or collinear nodes.
    #[error("triangle {triangle} is degenerate (zero area: repeated or collinear nodes)")]
    DegenerateTriangle {
        /// Triangle number (position in the triangle list, from 0).
        triangle: usize,
    },
    /// Faces + edges + vertices do not fit the 32-bit feature ids contacts use.
    #[error("the mesh has too many features ({count}) for 32-bit feature ids")]
    TooManyFeatures {
        /// Faces + edges + vertices.
        count: usize,
    },
    /// A surface-of-revolution profile or a structure's dimensions are inconsistent.
    #[error("invalid structure geometry: {0}")]
    InvalidGeometry(String),
    /// A mesh file could not be imported: the importer's message, naming file and line.
    #[error("{0}")]
    Import(String),
    /// The structure's mesh would need more memory than this process may use, counted
    /// before it is read ([`crate::assemble::Estimate::check`]).
    #[error("{source_text} gives {} triangles, which need {} to hold and search ({} with the ice), but {limit}: use a mesh of fewer triangles, or set --max-memory", format_count(*triangles), format_bytes(*bytes), format_bytes(*total))]
    TooLarge {
        /// Where the triangles come from: the mesh file and how they were counted.
        source_text: String,
        /// Triangles of the structure [-].
        triangles: f64,
        /// Memory of the mesh, its engine copy and its contact grid [bytes].
        bytes: f64,
        /// Memory of the whole model, ice included [bytes].
        total: f64,
        /// The memory this process may use.
        limit: Limit,
    },
}

/// What a global feature id refers to (see [`TriMesh::feature`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFeature {
    /// Face (triangle) index.
    Face(u32),
    /// Edge index into [`TriMesh::edges`].
    Edge(u32),
    /// Vertex index into [`TriMesh::vertices`].
    Vertex(u32),
}

/// A validated triangle mesh with its edge topology.
///
/// Triangles are wound counter-clockwise seen from outside, so `(v1 − v0) × (v2 − v0)` points
/// out of the body. Feature ids, shared by every contact on this mesh: faces `0..T`, edges
/// `T..T+E`, vertices `T+E..T+E+V`.
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Node positions [m].
    pub vertices: Vec<DVec3>,
    /// Vertex indices of each triangle, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Unit outward face normal of each triangle [-].
    pub normals: Vec<DVec3>,
    /// Unique edges as `(lo, hi)` vertex indices, `lo < hi`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Edge indices of each triangle's sides `(v0v1, v1v2, v2v0)`.
    pub triangle_edges: Vec<[u32; 3]>,
}

/// Point-in-solid test for a closed mesh: the parity of the crossings of a vertical ray
/// (+z) with the triangles, so it holds for either winding. Triangles are binned by their
/// footprint in a uniform x–y grid, so one query costs the triangles of one cell, not all.
///
/// A ray through an edge or a vertex would count a crossing twice or not at all; such a
/// query is repeated from points shifted by 1e-9 of the mesh's size (far below any particle
/// radius), which miss the edges.
pub struct InsideTest<'m> {
    mesh: &'m TriMesh,
    lo: DVec3,
    hi: DVec3,
    /// Side of a grid cell [m].
    cell: f64,
    nx: usize,
    ny: usize,
    /// Triangles of cell `i` are `items[start[i]..start[i + 1]]`.
    start: Vec<usize>,
    items: Vec<u32>,
    /// Diagonal of the bounding box [m].
    size: f64,
}

/// Most grid cells along one side of [`InsideTest`]'s grid [-]: 1024² cells bound its memory.
const INSIDE_GRID_MAX: usize = 1024;
/// Relative tolerance below which a ray counts as passing through an edge [-].
const INSIDE_TOLERANCE: f64 = 1e-12;
/// Shifted retries of an ambiguous [`InsideTest`] query [-].
const INSIDE_RETRIES: u32 = 6;

fn cross2(a: DVec3, b: DVec3) -> f64 {
    a.x * b.y - a.y * b.x
}

impl<'m> InsideTest<'m> {
    /// Bins the triangles of `mesh`, which should be watertight (otherwise it has no inside
    /// and the answers mean nothing).
    pub fn new(mesh: &'m TriMesh) -> InsideTest<'m> {
        let (lo, hi) = mesh.bounds();
        let size = (hi - lo).length().max(f64::MIN_POSITIVE);
        let side = (mesh.triangles.len() as f64).sqrt().ceil() as usize;
        let n = side.clamp(1, INSIDE_GRID_MAX);
        let cell = ((hi.x - lo.x).max(hi.y - lo.y) / n as f64).max(size * 1e-12);
        let nx = (((hi.x - lo.x) / cell).floor() as usize + 1).min(INSIDE_GRID_MAX);
        let ny = (((hi.y - lo.y) / cell).floor() as usize + 1).min(INSIDE_GRID_MAX);
        let index =
            |v: f64, o: f64, n: usize| (((v - o) / cell).floor().max(0.0) as usize).min(n - 1);
        // The cells a triangle's footprint covers, computed in both passes rather than kept
        // (32 bytes a triangle on a mesh of millions).
        let span = |t: usize| {
            let [a, b, c] = mesh.triangle_vertices(t);
            let (tl, th) = (a.min(b).min(c), a.max(b).max(c));
            (
                index(tl.x, lo.x, nx),
                index(th.x, lo.x, nx),
                index(tl.y, lo.y, ny),
                index(th.y, lo.y, ny),
            )
        };
        let mut start = vec![0usize; nx * ny + 1];
        for t in 0..mesh.triangles.len() {
            let (i0, i1, j0, j1) = span(t);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    start[j * nx + i + 1] += 1;
                }
            }
        }
        for k in 0..nx * ny {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[nx * ny]];
        for t in 0..mesh.triangles.len() {
            let (i0, i1, j0, j1) = span(t);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let k = j * nx + i;
                    items[fill[k]] = t as u32;
                    fill[k] += 1;
                }
            }
        }
        InsideTest {
            mesh,
            lo,
            hi,
            cell,
            nx,
            ny,
            start,
            items,
            size,
        }
    }

    /// True when `p` [m] lies inside the closed surface.
    pub fn contains(&self, p: DVec3) -> bool {
        if !(p.cmpge(self.lo).all() && p.cmple(self.hi).all()) {
            return false;
        }
        for k in 0..=INSIDE_RETRIES {
            let q = if k == 0 {
                p
            } else {
                // An irrational turn per retry: no two shifts line up with the same edge.
                let angle = 0.7 + 2.1 * f64::from(k);
                let d = self.size * 1e-9 * f64::from(k);
                p + DVec3::new(d * angle.cos(), d * angle.sin(), 0.0)
            };
            if let Some(odd) = self.crossings_odd(q) {
                return odd;
            }
        }
        // Every ray grazed an edge: p lies on the surface, which the contact test reports.
        false
    }

    /// Whether the ray from `q` upward crosses the surface an odd number of times; `None`
    /// when it passes through an edge or a vertex (ambiguous).
    fn crossings_odd(&self, q: DVec3) -> Option<bool> {
        let i = (((q.x - self.lo.x) / self.cell).floor().max(0.0) as usize).min(self.nx - 1);
        let j = (((q.y - self.lo.y) / self.cell).floor().max(0.0) as usize).min(self.ny - 1);
        let k = j * self.nx + i;
        let eps = INSIDE_TOLERANCE * self.size * self.size;
        let mut odd = false;
        for &t in &self.items[self.start[k]..self.start[k + 1]] {
            let [a, b, c] = self.mesh.triangle_vertices(t as usize);
            let twice_area = cross2(b - a, c - a);
            // A vertical triangle has no footprint: a vertical ray cannot cross it.
            if twice_area.abs() <= eps {
                continue;
            }
            let (ea, eb, ec) = (
                cross2(c - b, q - b),
                cross2(a - c, q - c),
                cross2(b - a, q - a),
            );
            let outside = [ea, eb, ec].iter().any(|&e| e * twice_area.signum() < -eps);
            if outside {
                continue;
            }
            if [ea, eb, ec].iter().any(|&e| e.abs() <= eps) {
                return None;
            }
            // Barycentric height of the triangle above q.
            let z = (ea * a.z + eb * b.z + ec * c.z) / twice_area;
            if z > q.z {
                odd = !odd;
            }
        }
        Some(odd)
    }
}

/// Relative area below which a triangle counts as degenerate: |cross| ≤ this × (longest side)²,
/// i.e. its smallest angle is below ~1e-12 rad, where the face normal is no longer meaningful.
const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

/// The unit normal `(b − a) × (c − a)` normalised of the triangle `a b c` [-], or `None`
/// when the triangle is degenerate (see [`DEGENERATE_RELATIVE_AREA`]): the one test
/// [`TriMesh::new`] and the importers share.
pub fn unit_normal(a: DVec3, b: DVec3, c: DVec3) -> Option<DVec3> {
    let cross = (b - a).cross(c - a);
    let longest2 = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let len = cross.length();
    // Written so a NaN area also counts as degenerate.
    let has_area = len > DEGENERATE_RELATIVE_AREA * longest2;
    has_area.then(|| cross / len)
}

impl TriMesh {
    /// Validates the vertices and triangles and builds normals and edges.
    ///
    /// Errors: no triangles, an index out of range (naming the triangle), a NaN/inf vertex
    /// (naming the node), a zero-area triangle (naming it), or more features than `u32` holds.
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Result<TriMesh, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        for (node, v) in vertices.iter().enumerate() {
            if !v.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    node,
                    x: v.x,
                    y: v.y,
                    z: v.z,
                });
            }
        }
        let mut normals = Vec::with_capacity(triangles.len());
        for (triangle, tri) in triangles.iter().enumerate() {
            for &index in tri {
                if index as usize >= vertices.len() {
                    return Err(MeshError::IndexOutOfRange {
                        triangle,
                        index,
                        vertex_count: vertices.len(),
                    });
                }
            }
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let normal = unit_normal(a, b, c).ok_or(MeshError::DegenerateTriangle { triangle })?;
            normals.push(normal);
        }

        // Unique edges by sorting (lo, hi, slot) keys: deterministic and O(T log T).
        let mut keys: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (p, q) = (tri[k], tri[(k + 1) % 3]);
                keys.push((p.min(q), p.max(q), (3 * t + k) as u32));
            }
        }
        keys.sort_unstable();
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut triangle_edges = vec![[0u32; 3]; triangles.len()];
        for &(lo, hi, slot) in &keys {
            if edges.last() != Some(&[lo, hi]) {
                edges.push([lo, hi]);
            }
            let e = (edges.len() - 1) as u32;
            triangle_edges[slot as usize / 3][slot as usize % 3] = e;
        }

        let count = triangles.len() + edges.len() + vertices.len();
        if count > u32::MAX as usize {
            return Err(MeshError::TooManyFeatures { count });
        }
        Ok(TriMesh {
            vertices,
            triangles,
            normals,
            edges,
            triangle_edges,
        })
    }

    /// The same surface wound the other way: each triangle's second and third nodes
    /// swapped, so every normal is negated; the edges stay. In place, so a mesh of millions
    /// of triangles is not held twice; gives what [`TriMesh::new`] gives for the swapped
    /// triangles, bit for bit.
    pub fn flipped(mut self) -> TriMesh {
        for (tri, te) in self.triangles.iter_mut().zip(&mut self.triangle_edges) {
            // [a, b, c] → [a, c, b]: the sides (ac, cb, ba) are the old (v2v0, v1v2, v0v1).
            tri.swap(1, 2);
            te.swap(0, 2);
        }
        for n in &mut self.normals {
            *n = -*n;
        }
        self
    }

    /// The mesh with every vertex moved to `place(v)` (a placement: scale, rotation,
    /// translation), its triangles and edges kept. In place, so a large mesh is not held
    /// twice; validated as [`TriMesh::new`] validates the moved vertices.
    ///
    /// Errors: a vertex placed at NaN or infinity, or a triangle placed to zero area.
    pub fn placed(mut self, place: impl Fn(DVec3) -> DVec3) -> Result<TriMesh, MeshError> {
        for (node, v) in self.vertices.iter_mut().enumerate() {
            *v = place(*v);
            if !v.is_finite() {
                return Err(MeshError::NonFiniteVertex {
                    node,
                    x: v.x,
                    y: v.y,
                    z: v.z,
                });
            }
        }
        for (triangle, (tri, n)) in self.triangles.iter().zip(&mut self.normals).enumerate() {
            let [a, b, c] = tri.map(|i| self.vertices[i as usize]);
            *n = unit_normal(a, b, c).ok_or(MeshError::DegenerateTriangle { triangle })?;
        }
        Ok(self)
    }

    /// True when every edge is shared by exactly two triangles (a closed surface).
    pub fn is_watertight(&self) -> bool {
        let mut uses = vec![0u32; self.edges.len()];
        for te in &self.triangle_edges {
            for &e in te {
                uses[e as usize] += 1;
            }
        }
        uses.iter().all(|&n| n == 2)
    }

    /// True when every edge shared by two triangles is traversed in opposite directions by
    /// them, i.e. the windings (and so the normals) agree across the surface.
    pub fn is_consistently_oriented(&self) -> bool {
        // +1 for a lo→hi traversal, −1 for hi→lo; consistent pairs cancel.
        let mut balance = vec![0i32; self.edges.len()];
        for (tri, te) in self.triangles.iter().zip(&self.triangle_edges) {
            for k in 0..3 {
                let forward = tri[k] < tri[(k + 1) % 3];
                balance[te[k] as usize] += if forward { 1 } else { -1 };
            }
        }
        self.is_watertight() && balance.iter().all(|&b| b == 0)
    }

    /// Enclosed volume [m³], signed: positive when the normals point outward (divergence
    /// theorem, V = Σ a·(b×c)/6). Meaningful for watertight meshes.
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| self.vertices[i as usize]);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Total surface area [m²].
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .enumerate()
            .map(|(t, _)| self.triangle_area(t))
            .sum()
    }

    /// Area of triangle `t` [m²].
    pub fn triangle_area(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangle_vertices(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// The three corner positions of triangle `t` [m].
    pub fn triangle_vertices(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// Axis-aligned bounding box `(min, max)` of all vertices [m].
    pub fn bounds(&self) -> (DVec3, DVec3) {
        self.vertices.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        )
    }

    /// Number of global features: triangles + edges + vertices.
    pub fn feature_count(&self) -> usize {
        self.triangles.len() + self.edges.len() + self.vertices.len()
    }

    /// Global feature id of face (triangle) `t`.
    pub fn face_feature(&self, t: u32) -> u32 {
        t
    }

    /// Global feature id of edge `e`.
    pub fn edge_feature(&self, e: u32) -> u32 {
        self.triangles.len() as u32 + e
    }

    /// Global feature id of vertex `v`.
    pub fn vertex_feature(&self, v: u32) -> u32 {
        (self.triangles.len() + self.edges.len()) as u32 + v
    }

    /// What global feature `id` refers to, or `None` past [`Self::feature_count`].
    pub fn feature(&self, id: u32) -> Option<MeshFeature> {
        let (t, e, v) = (self.triangles.len(), self.edges.len(), self.vertices.len());
        let i = id as usize;
        if i < t {
            Some(MeshFeature::Face(id))
        } else if i < t + e {
            Some(MeshFeature::Edge((i - t) as u32))
        } else if i < t + e + v {
            Some(MeshFeature::Vertex((i - t - e) as u32))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    // Rule: a mesh is validated (errors name the triangle or node), its edges are unique and
    // shared, and volume/area/bounds match the closed forms of a unit right tetrahedron.
    use super::*;

    fn tetra() -> TriMesh {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        // Counter-clockwise seen from outside.
        let t = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        TriMesh::new(v, t).expect("valid tetrahedron")
    }

    /// Whether `p` lies inside the regular `n`-gon prism of circumradius `r` from z = 0 to
    /// `h` that `revolve` builds (a vertex at angle 0), or `None` within `tol` of its surface.
    fn in_prism(p: DVec3, r: f64, h: f64, n: u32, tol: f64) -> Option<bool> {
        let apothem = r * (std::f64::consts::PI / f64::from(n)).cos();
        let mut margin = f64::INFINITY;
        for k in 0..n {
            // Outward normal of side k, between the vertices at angles k·2π/n and (k+1)·2π/n.
            let a = (f64::from(k) + 0.5) * std::f64::consts::TAU / f64::from(n);
            margin = margin.min(apothem - (p.x * a.cos() + p.y * a.sin()));
        }
        margin = margin.min(p.z).min(h - p.z);
        (margin.abs() > tol).then_some(margin > 0.0)
    }

    #[test]
    fn inside_test_matches_the_prism_on_a_lattice_through_its_vertices() {
        // A lattice aligned with the cap's centre and rim vertices sends many rays through
        // edges and vertices: the shifted retries must still classify every point.
        let (r, h, n) = (2.0, 4.0, 16);
        let m = crate::assemble::structure::revolve(&[(r, 0.0), (r, h)], n, DVec3::ZERO)
            .expect("prism");
        let flipped = TriMesh::new(
            m.vertices.clone(),
            m.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
        )
        .expect("flipped prism");
        let (test, test_flipped) = (InsideTest::new(&m), InsideTest::new(&flipped));
        let (mut inside, mut checked) = (0, 0);
        for i in -12..=12 {
            for j in -12..=12 {
                for k in -4..=20 {
                    let p = DVec3::new(f64::from(i), f64::from(j), f64::from(k)) * 0.25;
                    let Some(want) = in_prism(p, r, h, n, 1e-6) else {
                        continue;
                    };
                    checked += 1;
                    inside += usize::from(want);
                    assert_eq!(test.contains(p), want, "{p}");
                    assert_eq!(test_flipped.contains(p), want, "flipped, {p}");
                }
            }
        }
        assert!(inside > 1000 && checked > 10000, "{inside} of {checked}");
        // The axis itself: every ray from it meets the cap's centre vertex.
        assert!(test.contains(DVec3::new(0.0, 0.0, 1.0)));
        assert!(!test.contains(DVec3::new(0.0, 0.0, 4.5)));
    }

    #[test]
    fn tetrahedron_volume_area_topology() {
        let m = tetra();
        assert!((m.volume() - 1.0 / 6.0).abs() < 1e-15);
        let area = 3.0 * 0.5 + 0.5 * 3f64.sqrt();
        assert!((m.area() - area).abs() < 1e-14);
        assert_eq!(m.edges.len(), 6);
        assert!(m.is_watertight());
        assert!(m.is_consistently_oriented());
        assert_eq!(m.feature_count(), 4 + 6 + 4);
        assert_eq!(m.bounds(), (DVec3::ZERO, DVec3::ONE));
        // Normals are unit and point away from the centroid.
        let centroid = DVec3::splat(0.25);
        for (t, n) in m.normals.iter().enumerate() {
            assert!((n.length() - 1.0).abs() < 1e-15);
            let [a, _, _] = m.triangle_vertices(t);
            assert!(n.dot(a - centroid) > 0.0, "normal {t} points inward");
        }
        // Edges are (lo, hi), unique, and the triangle_edges map names the right ones.
        for w in m.edges.windows(2) {
            assert!(w[0] < w[1]);
        }
        for (tri, te) in m.triangles.iter().zip(&m.triangle_edges) {
            for k in 0..3 {
                let (p, q) = (tri[k], tri[(k + 1) % 3]);
                assert_eq!(m.edges[te[k] as usize], [p.min(q), p.max(q)]);
            }
        }
    }

    #[test]
    fn feature_numbering_is_faces_edges_vertices() {
        let m = tetra();
        assert_eq!(m.feature(3), Some(MeshFeature::Face(3)));
        assert_eq!(m.feature(4), Some(MeshFeature::Edge(0)));
        assert_eq!(m.edge_feature(5), 9);
        assert_eq!(m.feature(10), Some(MeshFeature::Vertex(0)));
        assert_eq!(m.vertex_feature(3), 13);
        assert_eq!(m.feature(14), None);
    }

    #[test]
    fn reversed_winding_gives_negative_volume() {
        let m = tetra();
        let flipped: Vec<[u32; 3]> = m.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let f = TriMesh::new(m.vertices.clone(), flipped).expect("valid");
        assert!((f.volume() + 1.0 / 6.0).abs() < 1e-15);
        // Flipping in place gives the same mesh, bit for bit.
        assert_eq!(m.flipped(), f);
    }

    #[test]
    fn placing_in_place_matches_a_new_mesh_of_the_moved_vertices() {
        let m = tetra();
        let place = |v: DVec3| DVec3::new(-v.y, v.x, v.z) * 3.0 + DVec3::new(1.0, 2.0, 3.0);
        let moved = m.vertices.iter().map(|&v| place(v)).collect();
        let want = TriMesh::new(moved, m.triangles.clone()).expect("valid");
        assert_eq!(m.clone().placed(place), Ok(want));
        assert!(matches!(
            m.clone().placed(|v| v * 1e308 * 10.0),
            Err(MeshError::NonFiniteVertex { .. })
        ));
        assert!(matches!(
            m.placed(|v| DVec3::new(v.x, 0.0, 0.0)),
            Err(MeshError::DegenerateTriangle { triangle: 0 })
        ));
    }

    #[test]
    fn open_mesh_is_not_watertight() {
        let m =
            TriMesh::new(vec![DVec3::ZERO, DVec3::X, DVec3::Y], vec![[0, 1, 2]]).expect("valid");
        assert!(!m.is_watertight());
        assert_eq!(m.edges.len(), 3);
    }

    #[test]
    fn errors_name_the_triangle_or_node() {
        let v = vec![DVec3::ZERO, DVec3::X, DVec3::Y];
        let e = TriMesh::new(v.clone(), vec![[0, 1, 2], [0, 1, 3]]).unwrap_err();
        assert_eq!(
            e,
            MeshError::IndexOutOfRange {
                triangle: 1,
                index: 3,
                vertex_count: 3
            }
        );
        assert!(e.to_string().contains("triangle 1"));

        let mut bad = v.clone();
        bad[2].z = f64::NAN;
        let e = TriMesh::new(bad, vec![[0, 1, 2]]).unwrap_err();
        assert!(matches!(e, MeshError::NonFiniteVertex { node: 2, .. }));
        assert!(e.to_string().contains("node 2"));

        let mut inf = v.clone();
        inf[0].x = f64::INFINITY;
        assert!(matches!(
            TriMesh::new(inf, vec![[0, 1, 2]]),
            Err(MeshError::NonFiniteVertex { node: 0, .. })
        ));

        let collinear = vec![DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let e = TriMesh::new(collinear, vec![[0, 1, 2]]).unwrap_err();
        assert_eq!(e, MeshError::DegenerateTriangle { triangle: 0 });
        let e = TriMesh::new(v.clone(), vec![[0, 1, 2], [1, 1, 2]]).unwrap_err();
        assert_eq!(e, MeshError::DegenerateTriangle { triangle: 1 });
        assert!(e.to_string().contains("triangle 1"));

        assert_eq!(TriMesh::new(v, vec![]).unwrap_err(), MeshError::Empty);
    }
}
