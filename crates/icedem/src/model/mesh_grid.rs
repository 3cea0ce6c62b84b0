//! Structure contact search (SPEC §2.4): a uniform grid that lists the triangles near each
//! point of space, and the per-particle sphere–mesh contact query with its de-duplication
//! rules, so a sphere touching a shared edge or vertex is counted once.
//!
//! The grid and the query work in the mesh's own frame: a moving structure is handled by
//! moving the sphere centre into that frame, not by rebuilding the grid.

use crate::model::mesh::{MeshFeature, TriMesh};
use crate::physics::triangle::{closest_point_on_triangle, Feature};
use glam::DVec3;
use thiserror::Error;

// The grid's size limits are memory accounting's (the estimate counts them).
use super::memory::{GRID_MAX_CELLS as MAX_CELLS, GRID_MAX_ENTRIES as MAX_ENTRIES};

/// Why a grid could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GridError {
    /// The cell size is not a positive finite length.
    #[error("mesh grid cell size = {0} must be a positive finite length [m]")]
    InvalidCellSize(f64),
    /// The margin is negative or not finite.
    #[error("mesh grid margin = {0} must be finite and ≥ 0 [m]")]
    InvalidMargin(f64),
}

/// A uniform dense grid over a mesh's bounds, each cell listing the triangles whose bounding
/// box, expanded by the margin, overlaps it. Also holds the edge and vertex adjacency the
/// contact query's de-duplication needs.
#[derive(Debug, Clone)]
pub struct MeshGrid {
    /// Corner of cell (0, 0, 0) [m].
    origin: DVec3,
    /// Edge length of a cell [m] (may exceed the one asked for, see [`MAX_CELLS`]).
    cell_size: f64,
    /// Cells along x, y, z.
    dims: [usize; 3],
    /// The triangle-box expansion [m].
    margin: f64,
    /// CSR offsets into `cell_items`, one per cell plus one.
    cell_start: Vec<u32>,
    /// Triangle ids, ascending within each cell.
    cell_items: Vec<u32>,
    /// CSR offsets into `edge_tris`, one per edge plus one.
    edge_tri_start: Vec<u32>,
    /// Triangles of each edge.
    edge_tris: Vec<u32>,
    /// CSR offsets into `vertex_edges`, one per vertex plus one.
    vertex_edge_start: Vec<u32>,
    /// Edges at each vertex.
    vertex_edges: Vec<u32>,
    /// Triangle, edge and vertex counts of the mesh it was built for.
    counts: [usize; 3],
}

/// Cosine tolerance of the local-closest-point test: a contact direction this close to
/// perpendicular to a neighbouring face or edge still counts as a local minimum, so ties on
/// flat (coplanar) edges keep their contact instead of losing it to round-off.
const LOCAL_MIN_TOL: f64 = 1e-9;

impl MeshGrid {
    /// Builds the grid for `mesh` with cells of `cell_size` [m], listing each triangle in every
    /// cell its bounding box expanded by `margin` [m] overlaps.
    ///
    /// `margin` must be at least the largest particle radius: then every triangle within one
    /// radius of a point is listed in that point's cell. The cell size is enlarged when the
    /// grid would exceed [`MAX_CELLS`] cells or [`MAX_ENTRIES`] entries.
    pub fn new(mesh: &TriMesh, cell_size: f64, margin: f64) -> Result<MeshGrid, GridError> {
        if !(cell_size.is_finite() && cell_size > 0.0) {
            return Err(GridError::InvalidCellSize(cell_size));
        }
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(GridError::InvalidMargin(margin));
        }
        let (lo, hi) = mesh.bounds();
        // A hair of extra margin so round-off in the box arithmetic cannot drop a triangle
        // that is exactly one margin away.
        let margin = margin + 1e-9 * (hi - lo).max_element().max(margin);
        let origin = lo - DVec3::splat(margin);
        let extent = (hi - lo) + DVec3::splat(2.0 * margin);

        let boxes = GrownBoxes { mesh, margin };
        let (size, dims, entries) = fit_cell_size(&boxes, origin, extent, cell_size);
        let (cell_start, cell_items) = list_cells(&boxes, origin, size, dims, entries);
        // Edge → triangles and vertex → edges, for the local-closest-point test.
        let (edge_tri_start, edge_tris) = csr_incidence(
            mesh.edges.len(),
            mesh.triangle_edges.iter().map(|te| te.as_slice()),
        );
        let (vertex_edge_start, vertex_edges) = csr_incidence(
            mesh.vertices.len(),
            mesh.edges.iter().map(|ed| ed.as_slice()),
        );

        Ok(MeshGrid {
            origin,
            cell_size: size,
            dims,
            margin,
            cell_start,
            cell_items,
            edge_tri_start,
            edge_tris,
            vertex_edge_start,
            vertex_edges,
            counts: [mesh.triangles.len(), mesh.edges.len(), mesh.vertices.len()],
        })
    }

    /// Triangles listed in the cell holding `p` (ascending ids); empty outside the grid or for
    /// a non-finite point.
    pub fn candidates(&self, p: DVec3) -> &[u32] {
        if !p.is_finite() {
            return &[];
        }
        let rel = (p - self.origin) / self.cell_size;
        let mut idx = [0usize; 3];
        for k in 0..3 {
            let r = rel[k].floor();
            if r < 0.0 || r >= self.dims[k] as f64 {
                return &[];
            }
            idx[k] = r as usize;
        }
        let cell = idx[0] + self.dims[0] * (idx[1] + self.dims[1] * idx[2]);
        &self.cell_items[self.cell_start[cell] as usize..self.cell_start[cell + 1] as usize]
    }

    /// Edge length of a cell as built [m] (at least the one asked for).
    pub fn cell_size(&self) -> f64 {
        self.cell_size
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// The triangle-box expansion actually used [m] (the requested margin plus round-off slack).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The grid's arrays, read-only, for a backend that keeps its own copy (the GPU backend
    /// uploads them as they are, so both search the same cells).
    pub fn arrays(&self) -> MeshGridArrays<'_> {
        MeshGridArrays {
            origin: self.origin,
            dims: self.dims,
            cell_start: &self.cell_start,
            cell_items: &self.cell_items,
            edge_tri_start: &self.edge_tri_start,
            edge_tris: &self.edge_tris,
            vertex_edge_start: &self.vertex_edge_start,
            vertex_edges: &self.vertex_edges,
        }
    }

    fn matches(&self, mesh: &TriMesh) -> bool {
        self.counts == [mesh.triangles.len(), mesh.edges.len(), mesh.vertices.len()]
    }
}

/// The arrays of a [`MeshGrid`], borrowed ([`MeshGrid::arrays`]). Cell (x, y, z) is number
/// x + dims[0]·(y + dims[1]·z); each list is CSR: entries `start[k]..start[k + 1]`.
#[derive(Debug, Clone, Copy)]
pub struct MeshGridArrays<'a> {
    /// Corner of cell (0, 0, 0) [m].
    pub origin: DVec3,
    /// Cells along x, y, z.
    pub dims: [usize; 3],
    /// Offsets into `cell_items`, one per cell plus one.
    pub cell_start: &'a [u32],
    /// Triangle ids, ascending within each cell.
    pub cell_items: &'a [u32],
    /// Offsets into `edge_tris`, one per edge plus one.
    pub edge_tri_start: &'a [u32],
    /// Triangles of each edge.
    pub edge_tris: &'a [u32],
    /// Offsets into `vertex_edges`, one per vertex plus one.
    pub vertex_edge_start: &'a [u32],
    /// Edges at each vertex.
    pub vertex_edges: &'a [u32],
}

/// Each triangle's box grown by the margin, computed where it is needed rather than kept
/// (48 bytes a triangle on a mesh of millions).
struct GrownBoxes<'a> {
    mesh: &'a TriMesh,
    /// The expansion [m].
    margin: f64,
}

impl GrownBoxes<'_> {
    /// Triangles on the mesh.
    fn len(&self) -> usize {
        self.mesh.triangles.len()
    }

    /// Lower and upper corners of triangle `t`'s box grown by the margin [m].
    fn of(&self, t: usize) -> (DVec3, DVec3) {
        let [a, b, c] = self.mesh.triangle_vertices(t);
        (
            a.min(b).min(c) - DVec3::splat(self.margin),
            a.max(b).max(c) + DVec3::splat(self.margin),
        )
    }

    /// First and last cell (per axis) that triangle `t`'s grown box overlaps.
    fn cell_span(
        &self,
        t: usize,
        origin: DVec3,
        size: f64,
        dims: [usize; 3],
    ) -> ([usize; 3], [usize; 3]) {
        let (bl, bh) = self.of(t);
        (
            cell_index(origin, size, dims, bl),
            cell_index(origin, size, dims, bh),
        )
    }
}

/// The cell size [m] actually used, from the `cell_size` asked for, enlarged until the grid
/// over `extent` [m] has at most [`MAX_CELLS`] cells and [`MAX_ENTRIES`] triangle entries;
/// returns it with the grid's dimensions and its entry count.
fn fit_cell_size(
    boxes: &GrownBoxes<'_>,
    origin: DVec3,
    extent: DVec3,
    cell_size: f64,
) -> (f64, [usize; 3], usize) {
    let mut size = cell_size;
    loop {
        // Counted in f64 so an absurdly fine request cannot overflow the product.
        let cells_f: f64 = (0..3).map(|k| (extent[k] / size).floor() + 1.0).product();
        if cells_f > MAX_CELLS as f64 {
            // Coarsen by the cube root of the excess, plus a little so the loop ends.
            size *= (cells_f / MAX_CELLS as f64).cbrt() * 1.01;
            continue;
        }
        let dims = grid_dims(extent, size);
        let cells = dims[0] * dims[1] * dims[2];
        let entries: usize = (0..boxes.len())
            .map(|t| {
                let (i0, i1) = boxes.cell_span(t, origin, size, dims);
                (0..3).map(|k| i1[k] - i0[k] + 1).product::<usize>()
            })
            .sum();
        if entries > MAX_ENTRIES && cells > 1 {
            size *= 1.26;
            continue;
        }
        return (size, dims, entries);
    }
}

/// The cells' triangle lists in CSR form (offsets, one per cell plus one, and the
/// `entries` triangle ids, ascending within each cell): a counting pass, then a filling one.
fn list_cells(
    boxes: &GrownBoxes<'_>,
    origin: DVec3,
    size: f64,
    dims: [usize; 3],
    entries: usize,
) -> (Vec<u32>, Vec<u32>) {
    let cells = dims[0] * dims[1] * dims[2];
    let mut cell_start = vec![0u32; cells + 1];
    let mut cell_items = vec![0u32; entries];
    for pass in 0..2 {
        let mut fill = cell_start.clone();
        for t in 0..boxes.len() {
            let (i0, i1) = boxes.cell_span(t, origin, size, dims);
            for z in i0[2]..=i1[2] {
                for y in i0[1]..=i1[1] {
                    for x in i0[0]..=i1[0] {
                        let cell = x + dims[0] * (y + dims[1] * z);
                        if pass == 0 {
                            cell_start[cell + 1] += 1;
                        } else {
                            cell_items[fill[cell] as usize] = t as u32;
                            fill[cell] += 1;
                        }
                    }
                }
            }
        }
        if pass == 0 {
            for i in 0..cells {
                cell_start[i + 1] += cell_start[i];
            }
        }
    }
    (cell_start, cell_items)
}

/// Inverts an owner → targets relation (each owner, in order, lists target ids below
/// `targets`) into CSR form: offsets, one per target plus one, and the owners of each target
/// in ascending order.
fn csr_incidence<'a>(
    targets: usize,
    owners: impl Iterator<Item = &'a [u32]> + Clone,
) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; targets + 1];
    for list in owners.clone() {
        for &e in list {
            start[e as usize + 1] += 1;
        }
    }
    for i in 0..targets {
        start[i + 1] += start[i];
    }
    let mut items = vec![0u32; start[targets] as usize];
    let mut fill = start.clone();
    for (owner, list) in owners.enumerate() {
        for &e in list {
            items[fill[e as usize] as usize] = owner as u32;
            fill[e as usize] += 1;
        }
    }
    (start, items)
}

/// Cells along each axis for a grid of `extent` with cells of `size`.
fn grid_dims(extent: DVec3, size: f64) -> [usize; 3] {
    [0, 1, 2].map(|k| ((extent[k] / size).floor() as usize) + 1)
}

/// Cell of point `p`, clamped into the grid.
fn cell_index(origin: DVec3, size: f64, dims: [usize; 3], p: DVec3) -> [usize; 3] {
    let rel = (p - origin) / size;
    [0, 1, 2].map(|k| (rel[k].floor().max(0.0) as usize).min(dims[k] - 1))
}

/// One sphere–structure contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// Global feature id on the mesh (faces, then edges, then vertices; see [`TriMesh`]).
    pub feature: u32,
    /// Contact point on the mesh [m].
    pub point: DVec3,
    /// Unit normal from the mesh towards the sphere centre [-].
    pub normal: DVec3,
    /// Overlap [m], > 0.
    pub overlap: f64,
}

/// The contacts of a sphere (`center` [m], `radius` [m]) with `mesh`, into `out` (cleared
/// first), sorted by feature id. Allocates nothing once `out` has grown to its working size.
///
/// Rules, per candidate triangle from `grid` (whose margin must be ≥ `radius`):
/// - **Face region** (the centre projects inside the triangle): signed distance s along the
///   outward face normal; counted if −radius < s < radius, with overlap = radius − s and the
///   face normal. A centre slightly through a face is still pushed out, while triangles on
///   the far side of a thin part (s ≤ −radius) do not grab it.
/// - **Edge or vertex region**: unsigned distance d from the closest point; counted if
///   d < radius, with normal (centre − point)/d; skipped when d ≈ 0 (no direction). The point
///   is computed from the edge's (lo, hi) vertices, so both triangles of an edge give the same
///   bits.
///
/// Then de-duplication, so a sphere touching a shared edge or vertex is counted once:
/// 1. one contact per global feature id;
/// 2. an edge contact is dropped if the edge belongs to a triangle with a face contact;
/// 3. a vertex contact is dropped if the vertex belongs to a triangle with a face contact or
///    to an edge with a (kept) edge contact;
/// 4. an edge or vertex contact is kept only if its point is a local closest point of the
///    surface: the direction to the centre must not lean (beyond a 1e-9 cosine) into any
///    adjacent triangle (edges) or along any adjacent edge (vertices). Without this rule the
///    diagonal of a flat quad facet reports a second contact next to a real edge contact.
pub fn sphere_mesh_contacts(
    mesh: &TriMesh,
    grid: &MeshGrid,
    center: DVec3,
    radius: f64,
    out: &mut Vec<MeshContact>,
) {
    out.clear();
    let valid = radius > 0.0 && radius.is_finite() && center.is_finite() && grid.matches(mesh);
    if !valid {
        return;
    }
    for &t in grid.candidates(center) {
        triangle_contact(mesh, t, center, radius, out);
    }
    dedupe(mesh, grid, out);
}

/// The raw (pre-de-duplication) contact of one triangle, if any.
fn triangle_contact(
    mesh: &TriMesh,
    t: u32,
    center: DVec3,
    radius: f64,
    out: &mut Vec<MeshContact>,
) {
    let tu = t as usize;
    let [a, b, c] = mesh.triangle_vertices(tu);
    let (q, feature) = closest_point_on_triangle(center, a, b, c);
    let (id, q) = match feature {
        Feature::Face => {
            let n = mesh.normals[tu];
            let s = (center - a).dot(n);
            if s > -radius && s < radius {
                out.push(MeshContact {
                    feature: mesh.face_feature(t),
                    point: q,
                    normal: n,
                    overlap: radius - s,
                });
            }
            return;
        }
        Feature::Edge(k) => {
            let e = mesh.triangle_edges[tu][k as usize];
            let [lo, hi] = mesh.edges[e as usize].map(|i| mesh.vertices[i as usize]);
            let s = hi - lo;
            let f = ((center - lo).dot(s) / s.length_squared()).clamp(0.0, 1.0);
            (mesh.edge_feature(e), lo + f * s)
        }
        Feature::Vertex(k) => {
            let v = mesh.triangles[tu][k as usize];
            (mesh.vertex_feature(v), mesh.vertices[v as usize])
        }
    };
    let d = center.distance(q);
    // Below this the direction (centre − point)/d is round-off.
    if d < radius && d > 1e-12 * radius {
        out.push(MeshContact {
            feature: id,
            point: q,
            normal: (center - q) / d,
            overlap: radius - d,
        });
    }
}

/// Applies the de-duplication rules of [`sphere_mesh_contacts`] to raw contacts, in place.
fn dedupe(mesh: &TriMesh, grid: &MeshGrid, out: &mut Vec<MeshContact>) {
    // Both triangles of an edge (or all of a vertex) produce identical contacts, so which
    // duplicate survives does not matter and an unstable (allocation-free) sort is enough.
    out.sort_unstable_by_key(|c| c.feature);
    out.dedup_by_key(|c| c.feature);
    let nt = mesh.triangles.len() as u32;
    let nf = out.partition_point(|c| c.feature < nt);
    let mut kept_edges = 0;
    let mut w = nf;
    for i in nf..out.len() {
        let c = out[i];
        let (faces, rest) = out.split_at(nf);
        let keep = match mesh.feature(c.feature) {
            Some(MeshFeature::Edge(e)) => {
                !faces
                    .iter()
                    .any(|f| mesh.triangle_edges[f.feature as usize].contains(&e))
                    && edge_is_local_min(mesh, grid, e, c.normal)
            }
            Some(MeshFeature::Vertex(v)) => {
                let edges = &rest[..kept_edges];
                !faces
                    .iter()
                    .any(|f| mesh.triangles[f.feature as usize].contains(&v))
                    && !edges.iter().any(|ec| match mesh.feature(ec.feature) {
                        Some(MeshFeature::Edge(e)) => mesh.edges[e as usize].contains(&v),
                        _ => false,
                    })
                    && vertex_is_local_min(mesh, grid, v, c.normal)
            }
            _ => false,
        };
        if keep {
            if matches!(mesh.feature(c.feature), Some(MeshFeature::Edge(_))) {
                kept_edges += 1;
            }
            out[w] = c;
            w += 1;
        }
    }
    out.truncate(w);
}

/// Whether the closest point on edge `e` is a local minimum of the distance over the surface:
/// the direction `n` to the centre leans into none of the edge's triangles.
fn edge_is_local_min(mesh: &TriMesh, grid: &MeshGrid, e: u32, n: DVec3) -> bool {
    let [i, j] = mesh.edges[e as usize];
    let (lo, hi) = (mesh.vertices[i as usize], mesh.vertices[j as usize]);
    let s = (hi - lo).normalize();
    let range =
        grid.edge_tri_start[e as usize] as usize..grid.edge_tri_start[e as usize + 1] as usize;
    grid.edge_tris[range].iter().all(|&t| {
        let tri = mesh.triangles[t as usize];
        let Some(&third) = tri.iter().find(|&&v| v != i && v != j) else {
            return true;
        };
        let to_third = mesh.vertices[third as usize] - lo;
        // In-plane direction perpendicular to the edge, pointing into the triangle.
        let inward = (to_third - s * to_third.dot(s)).normalize();
        n.dot(inward) <= LOCAL_MIN_TOL
    })
}

/// Whether vertex `v` is a local minimum of the distance over the surface: the direction `n`
/// to the centre leans along none of its edges.
fn vertex_is_local_min(mesh: &TriMesh, grid: &MeshGrid, v: u32, n: DVec3) -> bool {
    let p = mesh.vertices[v as usize];
    let range = grid.vertex_edge_start[v as usize] as usize
        ..grid.vertex_edge_start[v as usize + 1] as usize;
    grid.vertex_edges[range].iter().all(|&e| {
        let [i, j] = mesh.edges[e as usize];
        let other = if i == v { j } else { i };
        n.dot((mesh.vertices[other as usize] - p).normalize()) <= LOCAL_MIN_TOL
    })
}

#[cfg(test)]
mod tests {
    // Rule: each sphere–structure touch is reported once, on the right feature, with the
    // analytic overlap and normal, and the grid never misses a triangle within the margin.
    use super::*;
    use crate::assemble::structure::{revolve, structure_mesh};
    use crate::scenario::model::{ConeDirection, Shape, Structure};
    use proptest::prelude::*;
    use std::f64::consts::PI;

    /// Octagonal prism, R = 1, H = 10, one band of quads (tall diagonals).
    fn prism() -> TriMesh {
        revolve(&[(1.0, 0.0), (1.0, 10.0)], 8, DVec3::ZERO).expect("valid prism")
    }

    fn cone_mesh() -> TriMesh {
        let s = Structure {
            position: DVec3::new(0.5, -0.5, -6.0),
            shape: Shape::Cone {
                direction: ConeDirection::UpwardDownward,
                waterline_diameter: 6.0,
                angle: PI / 4.0,
                cone_height: 1.0,
                shaft_diameter: 2.0,
                shaft_height: 1.5,
            },
            segments: 12,
            friction: 0.1,
            legs: vec![DVec3::ZERO],
            dynamics: crate::scenario::Dynamics::Fixed,
            panels: None,
        };
        structure_mesh(&s).expect("valid cone")
    }

    #[test]
    fn a_fine_mesh_lists_each_triangle_in_a_few_cells() {
        // The memory estimate's figure (model::memory::GRID_ENTRIES_PER_TRIANGLE): with
        // cells of four particle radii, the box of a triangle no wider than a particle spans
        // at most two cells each way.
        let (radius, points, segments) = (0.6, 100, 200);
        let profile: Vec<(f64, f64)> = (0..=points)
            .map(|i| {
                let a = PI * f64::from(i) / f64::from(points);
                let r = if i == 0 || i == points {
                    0.0
                } else {
                    radius * a.sin()
                };
                (r, -radius * a.cos())
            })
            .collect();
        let m = revolve(&profile, segments, DVec3::ZERO).expect("sphere");
        let r = 0.0625;
        let widest = (0..m.triangles.len())
            .map(|t| {
                let [a, b, c] = m.triangle_vertices(t);
                (a.max(b).max(c) - a.min(b).min(c)).max_element()
            })
            .fold(0.0, f64::max);
        assert!(widest <= 2.0 * r, "{widest}");
        let g = MeshGrid::new(&m, 4.0 * r, r).expect("grid");
        let per = g.arrays().cell_items.len() as f64 / m.triangles.len() as f64;
        assert!(
            (1.0..=crate::model::memory::GRID_ENTRIES_PER_TRIANGLE).contains(&per),
            "{per}"
        );
        assert!(per < 4.0, "{per}");
    }

    fn brute(mesh: &TriMesh, grid: &MeshGrid, center: DVec3, radius: f64) -> Vec<MeshContact> {
        let mut out = Vec::new();
        for t in 0..mesh.triangles.len() as u32 {
            triangle_contact(mesh, t, center, radius, &mut out);
        }
        dedupe(mesh, grid, &mut out);
        out
    }

    fn contacts(mesh: &TriMesh, grid: &MeshGrid, center: DVec3, radius: f64) -> Vec<MeshContact> {
        let mut out = vec![MeshContact {
            feature: 99,
            point: DVec3::ZERO,
            normal: DVec3::X,
            overlap: 1.0,
        }];
        sphere_mesh_contacts(mesh, grid, center, radius, &mut out);
        out
    }

    fn edge_id(mesh: &TriMesh, a: u32, b: u32) -> u32 {
        let e = mesh
            .edges
            .iter()
            .position(|&e| e == [a.min(b), a.max(b)])
            .expect("edge exists");
        mesh.edge_feature(e as u32)
    }

    #[test]
    fn sphere_on_a_flat_side_gets_one_face_contact() {
        let m = prism();
        let g = MeshGrid::new(&m, 0.5, 0.5).expect("grid");
        let phi = PI / 8.0; // mid-angle of the facet between vertices 0 and 1
        let apothem = (PI / 8.0).cos();
        let (r, delta) = (0.3, 0.05);
        let dir = DVec3::new(phi.cos(), phi.sin(), 0.0);
        // z = 2.5 is below the facet diagonal at mid-width (z = 5): inside triangle (0, 1, 9).
        let c = (apothem + r - delta) * dir + DVec3::new(0.0, 0.0, 2.5);
        let out = contacts(&m, &g, c, r);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(
            m.feature(out[0].feature),
            Some(MeshFeature::Face(_))
        ));
        assert_eq!(m.triangles[out[0].feature as usize], [0, 1, 9]);
        assert!((out[0].overlap - delta).abs() < 1e-12);
        assert!((out[0].normal - dir).length() < 1e-12);
        assert!((out[0].point - (apothem * dir + DVec3::new(0.0, 0.0, 2.5))).length() < 1e-12);
    }

    #[test]
    fn sphere_on_a_vertical_edge_gets_one_edge_contact_along_the_bisector() {
        let m = prism();
        let g = MeshGrid::new(&m, 0.5, 0.5).expect("grid");
        // Centre 0.45 out from the edge at angle 0 (vertices 0 and 8); the tall diagonal of the
        // neighbouring facet is within 0.5 too, so only rule 4 keeps this to one contact.
        let c = DVec3::new(1.45, 0.0, 1.0);
        let mut raw = Vec::new();
        for t in 0..m.triangles.len() as u32 {
            triangle_contact(&m, t, c, 0.5, &mut raw);
        }
        assert!(
            raw.iter().any(|k| k.feature == edge_id(&m, 0, 9)),
            "diagonal should be in reach: {raw:?}"
        );
        let out = contacts(&m, &g, c, 0.5);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].feature, edge_id(&m, 0, 8));
        assert!((out[0].overlap - 0.05).abs() < 1e-12);
        // The bisector of the two facet normals at ±22.5° is +x.
        let (n1, n2) = (
            DVec3::new((PI / 8.0).cos(), (PI / 8.0).sin(), 0.0),
            DVec3::new((PI / 8.0).cos(), -(PI / 8.0).sin(), 0.0),
        );
        assert!((out[0].normal - (n1 + n2).normalize()).length() < 1e-12);
        assert_eq!(out[0].point, DVec3::new(1.0, 0.0, 1.0));
    }

    #[test]
    fn sphere_on_a_cap_rim_gets_one_contact() {
        let m = prism();
        let g = MeshGrid::new(&m, 0.5, 0.5).expect("grid");
        let r = 0.3;
        // Over the middle of the rim edge between top vertices 8 and 9.
        let (v8, v9) = (m.vertices[8], m.vertices[9]);
        let mid = 0.5 * (v8 + v9);
        let out_dir = DVec3::new((PI / 8.0).cos(), (PI / 8.0).sin(), 0.0);
        let c = mid + 0.1 * out_dir + 0.1 * DVec3::Z;
        let out = contacts(&m, &g, c, r);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].feature, edge_id(&m, 8, 9));
        assert!((out[0].overlap - (r - 0.02f64.sqrt())).abs() < 1e-12);
        assert!((out[0].normal - (out_dir + DVec3::Z).normalize()).length() < 1e-12);

        // Diagonally out from a rim vertex: one vertex contact.
        let c = DVec3::new(1.1, 0.0, 10.1);
        let out = contacts(&m, &g, c, r);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].feature, m.vertex_feature(8));
        assert!((out[0].overlap - (r - 0.02f64.sqrt())).abs() < 1e-12);

        // Above the cap just inside the rim: one face contact, normal up.
        let c = DVec3::new(0.8, 0.05, 10.2);
        let out = contacts(&m, &g, c, r);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(
            m.feature(out[0].feature),
            Some(MeshFeature::Face(_))
        ));
        assert_eq!(out[0].normal, DVec3::Z);
        assert!((out[0].overlap - 0.1).abs() < 1e-12);
    }

    #[test]
    fn far_and_invalid_spheres_get_nothing() {
        let m = prism();
        let g = MeshGrid::new(&m, 0.5, 0.5).expect("grid");
        assert!(contacts(&m, &g, DVec3::new(50.0, 0.0, 5.0), 0.5).is_empty());
        assert!(contacts(&m, &g, DVec3::new(1.6, 0.0, 5.0), 0.5).is_empty());
        assert!(contacts(&m, &g, DVec3::new(f64::NAN, 0.0, 5.0), 0.5).is_empty());
        assert!(g.candidates(DVec3::new(50.0, 0.0, 5.0)).is_empty());
        assert!(g.candidates(DVec3::splat(f64::NAN)).is_empty());
        // A grid built for another mesh is refused rather than indexed out of bounds.
        let other = MeshGrid::new(&cone_mesh(), 0.5, 0.5).expect("grid");
        assert!(contacts(&m, &other, DVec3::new(1.45, 0.0, 1.0), 0.5).is_empty());
    }

    #[test]
    fn grid_inputs_are_checked_and_cells_capped() {
        let m = prism();
        assert_eq!(
            MeshGrid::new(&m, 0.0, 0.5).unwrap_err(),
            GridError::InvalidCellSize(0.0)
        );
        assert!(MeshGrid::new(&m, f64::NAN, 0.5).is_err());
        assert_eq!(
            MeshGrid::new(&m, 1.0, -0.5).unwrap_err(),
            GridError::InvalidMargin(-0.5)
        );
        let g = MeshGrid::new(&m, 1e-6, 0.5).expect("coarsened grid");
        assert!(g.cell_count() <= MAX_CELLS);
        assert!(g.cell_size() > 1e-6);
        // Still finds the edge contact after coarsening.
        assert_eq!(contacts(&m, &g, DVec3::new(1.45, 0.0, 1.0), 0.5).len(), 1);
    }

    fn point_in(lo: f64, hi: f64) -> impl Strategy<Value = DVec3> {
        (lo..hi, lo..hi, lo..hi).prop_map(|(x, y, z)| DVec3::new(x, y, z))
    }

    /// Points around a vertical axis through `axis` (radius ρ, height z), to sample near a
    /// surface of revolution rather than in empty space.
    fn around(
        axis: DVec3,
        rho: std::ops::Range<f64>,
        z: std::ops::Range<f64>,
    ) -> impl Strategy<Value = DVec3> {
        (0.0..2.0 * PI, rho, z)
            .prop_map(move |(t, r, z)| DVec3::new(axis.x + r * t.cos(), axis.y + r * t.sin(), z))
    }

    proptest! {
        #[test]
        fn grid_lists_every_triangle_within_the_margin(p in point_in(-6.0, 6.0)) {
            let m = cone_mesh();
            let g = MeshGrid::new(&m, 0.7, 0.4).expect("grid");
            let cand = g.candidates(p);
            for t in 0..m.triangles.len() {
                let [a, b, c] = m.triangle_vertices(t);
                let (q, _) = closest_point_on_triangle(p, a, b, c);
                if p.distance(q) <= 0.4 {
                    prop_assert!(cand.contains(&(t as u32)), "triangle {} missing at {}", t, p);
                }
            }
        }

        #[test]
        fn grid_query_equals_brute_force_and_never_repeats(p in around(DVec3::new(0.5, -0.5, 0.0), 0.0..4.0, -6.7..3.5), r in 0.05..0.6f64) {
            let m = cone_mesh();
            let g = MeshGrid::new(&m, 0.5, 0.6).expect("grid");
            let out = contacts(&m, &g, p, r);
            prop_assert_eq!(&out, &brute(&m, &g, p, r));
            for w in out.windows(2) {
                prop_assert!(w[0].feature < w[1].feature);
            }
            for c in &out {
                prop_assert!(c.overlap > 0.0 && (c.normal.length() - 1.0).abs() < 1e-12);
            }
        }

        #[test]
        fn convex_body_gets_one_contact_with_the_exact_overlap(p in around(DVec3::new(5.0, 5.0, 0.0), 2.4..3.6, -0.6..10.6), r in 0.05..0.5f64) {
            // A 16-gon prism, R = 3, H = 10, centred at (5, 5): convex and thicker than any sphere.
            let m = revolve(&[(3.0, 0.0), (3.0, 4.0), (3.0, 10.0)], 16, DVec3::new(5.0, 5.0, 0.0)).expect("prism");
            let g = MeshGrid::new(&m, 0.8, 0.5).expect("grid");
            let inside = (0..m.triangles.len()).all(|t| (p - m.vertices[m.triangles[t][0] as usize]).dot(m.normals[t]) <= 0.0);
            // Inside points are outside this rule's scope; skipped rather than rejected, since
            // about a third of the samples fall inside.
            if inside {
                return Ok(());
            }
            let dist = (0..m.triangles.len())
                .map(|t| { let [a, b, c] = m.triangle_vertices(t); p.distance(closest_point_on_triangle(p, a, b, c).0) })
                .fold(f64::INFINITY, f64::min);
            let out = contacts(&m, &g, p, r);
            if dist < r - 1e-9 {
                prop_assert_eq!(out.len(), 1, "{:?}", out);
                prop_assert!((out[0].overlap - (r - dist)).abs() < 1e-9);
                prop_assert!((out[0].point + out[0].normal * (r - out[0].overlap) - p).length() < 1e-9);
            } else if dist > r + 1e-9 {
                prop_assert!(out.is_empty());
            }
        }
    }
}
