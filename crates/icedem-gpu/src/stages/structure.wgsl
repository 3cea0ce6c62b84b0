// Stage `structure`: sphere–mesh contacts (SPEC §2.4) with their tangential history in
// WALL_SLOTS fixed slots, and the reactions on the structure; the GPU twin of
// icedem/src/engine/mesh_grid.rs (the triangles listed per grid cell, sphere_mesh_contacts
// and its de-duplication rules) and icedem/src/engine/simulation/structure.rs
// (structure_contacts, the structure's pose, the sums, the panel of each contact:
// icedem/src/engine/panels.rs's PanelLayout::panel_of), the same names, in f32. Needs
// position.wgsl, contact.wgsl, triangle.wgsl and crushing.wgsl before it (structure.rs's
// `source`).
//
// The mesh is found in its own frame, which only translates: the sphere centre c = x − u_s
// is formed in position cells and offsets, and every vector of the query is relative to c
// (a vertex, stored as a cell and an offset, minus c by position.wgsl's relative()), so its
// error is 2⁻²⁴ of its length wherever the structure is (structure.rs, "Precision").
//
// The CPU collects the raw contact of every candidate triangle, sorts them by feature and
// then applies its rules. A thread has no room for a list of unknown length (a sphere on
// the apex of a 48-triangle cap fan sees dozens of raw contacts), so here each candidate
// triangle decides alone whether its contact survives, from the triangles around its
// feature (the edge's, or those of the vertex's edges):
// 1. one contact per feature: an edge or vertex contact is emitted by the lowest-id triangle
//    of the feature whose closest point lies on it (all give the same point: it comes from
//    the edge's (lo, hi) or the vertex);
// 2. an edge contact is dropped if a triangle of the edge has a face contact;
// 3. a vertex contact is dropped if a triangle at the vertex has a face contact, or an edge
//    at the vertex has a kept edge contact (one that has a raw contact and passes 2 and 4);
// 4. an edge or vertex contact is kept only if its point is a local closest point of the
//    surface (edge_is_local_min, vertex_is_local_min).
// A triangle with a raw contact is within one radius of c and the grid's margin is at least
// the radius, so it is listed in c's cell: the triangles consulted are those the CPU sees.
// The contacts come in triangle order, not feature order; the slots keep the WALL_SLOTS
// lowest feature ids in ascending order, which are the CPU's first WALL_SLOTS of its sorted
// list, and the others count as overflows as there.
//
// Entries: only the particles that may touch the structure before the next build hold
// history slots and a load, in a compact list of entries in particle order (entry_particle;
// wall_entry maps a particle to its entry or NO_ENTRY). The list is built again when the pair
// list is (status word REBUILDS moved on) or when the structure has moved skin/2 since the
// last build, and keeps every particle whose centre c (in the mesh frame) lies within 2·skin
// of the grid's box, or whose history is not empty. Between builds a particle moves less
// than skin (less than skin/2 since the last pair build, which was at most skin/2 before
// this build) and the structure less than skin/2, so c moves less than 1.5·skin: a particle
// left out stays outside the box, where it has no contact (the grid's margin holds every
// triangle within a radius of the points inside it), exactly as if it had been in. The
// build (decide_wall, save_wall, flag_wall, a scan, assign_wall) runs right after the pair
// list's, before any force; one that needs more entries than the list holds sets the
// engine's overflow word, so every stage waits, and the host enlarges the list from the
// saved copy (engine.rs) and the step is taken again.
//
// Panels (when sp.panels.on is 1): each contact's force on the structure is credited to the
// panel holding its point (panel_of, the CPU's PanelLayout::panel_of with the boundaries
// settled on cell-and-offset planes, structure.rs "Panels"), or to UNCOVERED = the panel
// count. A particle keeps PANEL_SLOTS (panel, summed force) entries, in the order its
// contacts first reach a panel; a contact whose panel finds no entry is counted in its
// StructurePart's count.z and credited nowhere. panels.wgsl sums the entries per panel.
//
// Crushing (when sp.crushing.on is 1, SPEC §2.4b): each contact's normal force is held at
// pc·A of its patch (contact_force_capped); a held contact crushes the volume A·max(δ̇, 0)·Δt
// and, when it reaches the centre, removes the particle. The stage decides for each entry
// what its particle becomes (shrink; its history slots are emptied when it is removed, as
// crush_particle empties them) into crush_entry, and `integrate` applies it after the
// particle's own advance, as the CPU applies apply_crushing after its integration loop; the
// chunk sums add the step's held force, held contacts, crushed and removed volumes and
// removed particles in entry order (the CPU's particle order).

// Structure contacts whose tangential history a particle keeps [-] (structure.rs).
const WALL_SLOTS: u32 = 4u;
// An empty history slot.
const NO_FEATURE: u32 = 0xffffffffu;
// A particle without an entry.
const NO_ENTRY: u32 = 0xffffffffu;
// The engine's status words (state.rs).
const STATUS_OVERFLOW: u32 = 2u;
const STATUS_REBUILDS: u32 = 4u;
// Cosine tolerance of the local-closest-point test [-]. The CPU's 1e-9 is below f32
// round-off: the direction to the centre is in error by ~2⁻²⁴·(triangle size)/(r − δ),
// typically 10⁻⁶ (at most ~8·10⁻⁶) for the level cone's triangles and 0.0625 m spheres, so
// a tie on a flat (coplanar) edge would lose its contact to round-off (structure.rs,
// "Precision").
const LOCAL_MIN_TOL: f32 = 1e-5;
// Particles per partial sum, the CPU's CHUNK (simulation.rs), so the sums group alike [-].
const STRUCTURE_CHUNK: u32 = 2048u;
const STRUCTURE_PI: f32 = 3.14159265358979;
// (panel, force) entries a particle keeps [-] (structure.rs).
const PANEL_SLOTS: u32 = 2u;
// An empty panel entry.
const NO_PANEL: u32 = 0xffffffffu;
// 2π in f32 [rad] (rounds up, as 2π does in f64 in the CPU's angle_of).
const PANEL_TAU: f32 = 6.28318530717959;

// MeshTriangle, MeshVertex, MeshHeader, StructurePose, WallLaw, PanelParams, StructureParams, WallMeta, StructureLoad, StructurePart, PanelEntry, PanelPlace: declared once in Rust (layout.rs), put before every kernel by shader.rs.

// One sphere–structure contact (MeshContact), its point relative to the sphere centre [m].
struct MeshContact {
    feature: u32,
    point: vec3<f32>,
    normal: vec3<f32>,
    overlap: f32,
}

// A position as a cell and an offset [m].
struct Place {
    cell: vec3<i32>,
    offset: vec3<f32>,
}

@group(0) @binding(0) var<uniform> sp: StructureParams;
@group(0) @binding(1) var<storage, read> mesh_triangles: array<MeshTriangle>;
// (lo, hi, 0, 0) vertex ids of each edge, lo < hi.
@group(0) @binding(2) var<storage, read> mesh_edges: array<vec4<u32>>;
@group(0) @binding(3) var<storage, read> mesh_vertices: array<MeshVertex>;
// The grid's and the adjacency's CSR lists (MeshHeader says where each starts).
@group(0) @binding(4) var<storage, read> mesh_index: array<u32>;
@group(0) @binding(5) var<storage, read> cell: array<vec4<i32>>;
// w: radius [m].
@group(0) @binding(6) var<storage, read> offset: array<vec4<f32>>;
// w: mass [kg].
@group(0) @binding(7) var<storage, read> velocity: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read> omega: array<vec4<f32>>;
// The WALL_SLOTS features of each particle's history (NO_FEATURE: empty).
@group(0) @binding(9) var<storage, read_write> wall_slot: array<vec4<u32>>;
// The tangential spring of each slot [m], three floats per slot, WALL_SLOTS per entry
// (12 floats: 16 bytes fewer than a vec4 per slot).
@group(0) @binding(10) var<storage, read_write> wall_spring: array<f32>;
@group(0) @binding(11) var<storage, read_write> structure_load: array<StructureLoad>;
// Sums over chunks of STRUCTURE_CHUNK particles, then over the chunks.
@group(0) @binding(13) var<storage, read_write> structure_chunk: array<StructurePart>;
@group(0) @binding(14) var<storage, read_write> structure_total: array<StructurePart>;
// The engine's status words (state.rs); word 2 is set while the pair list is being enlarged,
// and the step waits, its history slots unchanged.
@group(0) @binding(15) var<storage, read> engine_status: array<u32>;
// The structure's pose over the coming step (motion.wgsl moves it after each step).
@group(0) @binding(16) var<storage, read> structure_pose: array<StructurePose>;
// The panel tables (PanelParams says what lies where).
@group(0) @binding(17) var<storage, read> panel_place: array<PanelPlace>;
// The leg of each mesh vertex (the model's leg_of_vertex, 0 past its end).
@group(0) @binding(18) var<storage, read> leg_of_vertex: array<u32>;
// PANEL_SLOTS entries per entry, written when its particle has contacts (panels.wgsl reads
// them).
@group(0) @binding(19) var<storage, read_write> structure_panel: array<PanelEntry>;
// The status words again, for the entry build (which writes the overflow word).
@group(0) @binding(20) var<storage, read_write> engine_status_rw: array<atomic<u32>>;
@group(0) @binding(21) var<storage, read_write> wall_meta: WallMeta;
// The entry of each particle (NO_ENTRY: none), n + 1 words (the build's scan leaves its
// total in the last).
@group(0) @binding(22) var<storage, read_write> wall_entry: array<u32>;
// 1 for each particle the build keeps [-].
@group(0) @binding(23) var<storage, read_write> wall_keep: array<u32>;
// The particle of each entry, ascending.
@group(0) @binding(24) var<storage, read_write> entry_particle: array<u32>;
// The list before this step's build: particles, slots, springs.
@group(0) @binding(25) var<storage, read_write> old_particle: array<u32>;
@group(0) @binding(26) var<storage, read_write> old_slot: array<vec4<u32>>;
@group(0) @binding(27) var<storage, read_write> old_spring: array<f32>;
// The build's workgroup counts, and where decide_wall writes them (or zeros).
@group(0) @binding(28) var<storage, read> wall_full_args: array<vec4<u32>>;
@group(0) @binding(29) var<storage, read_write> wall_build_args: array<u32>;
// Remaining fraction of each particle's initial volume [-] (integrate writes it; one element
// without crushing).
@group(0) @binding(30) var<storage, read> remaining: array<f32>;
// What each entry's contacts crushed this step (one element without crushing).
@group(0) @binding(31) var<storage, read_write> crush_entry: array<CrushEntry>;

// Vertex v relative to the centre c [m].
fn vertex_from(c: Place, v: u32) -> vec3<f32> {
    let q = mesh_vertices[v];
    return relative(c.cell, c.offset, q.cell.xyz, q.offset.xyz, sp.l);
}

// Vertex b relative to vertex a [m].
fn vertex_sep(a: u32, b: u32) -> vec3<f32> {
    let qa = mesh_vertices[a];
    let qb = mesh_vertices[b];
    return relative(qa.cell.xyz, qa.offset.xyz, qb.cell.xyz, qb.offset.xyz, sp.l);
}

// The particle centre x [m] in the mesh's frame, x − u_s, as a cell and an offset.
fn mesh_frame(cell_x: vec3<i32>, offset_x: vec3<f32>) -> Place {
    var c = cell_x - structure_pose[0].displacement_cell.xyz;
    var o = offset_x - structure_pose[0].displacement_offset.xyz;
    carry(&c, &o, sp.l);
    return Place(c, o);
}

// The grid cell holding c (MeshGrid::candidates), or NO_FEATURE outside the grid.
fn grid_cell_of(c: Place) -> u32 {
    let rel = relative(sp.mesh.origin_cell.xyz, sp.mesh.origin_offset.xyz, c.cell, c.offset, sp.l) / sp.mesh.cell_size;
    let r = floor(rel);
    // Written so that a NaN is outside.
    if !(all(r >= vec3<f32>(0.0)) && all(r < vec3<f32>(sp.mesh.dims.xyz))) {
        return NO_FEATURE;
    }
    let idx = vec3<u32>(r);
    return idx.x + sp.mesh.dims.x * (idx.y + sp.mesh.dims.y * idx.z);
}

// The closest point of triangle t to the centre c, relative to c [m], and its feature code.
fn triangle_closest(c: Place, t: u32) -> ClosestPoint {
    let tri = mesh_triangles[t];
    return closest_point_on_triangle(vec3<f32>(0.0), vertex_from(c, tri.v.x), vertex_from(c, tri.v.y), vertex_from(c, tri.v.z));
}

// Signed distance of the centre c along triangle t's outward normal, s = (c − a)·n [m].
fn face_distance(c: Place, t: u32) -> f32 {
    let tri = mesh_triangles[t];
    return dot(-vertex_from(c, tri.v.x), tri.normal.xyz);
}

// Whether an edge or vertex point at distance d [m] is in contact with a sphere of radius r
// [m]; below 1e-12·r the direction to the centre is round-off.
fn in_reach(d: f32, r: f32) -> bool {
    return d < r && d > 1e-12 * r;
}

// The closest point of edge e to the centre c, relative to c [m], from the edge's (lo, hi)
// vertices, so every triangle of the edge gives the same bits.
fn edge_point(c: Place, e: u32) -> vec3<f32> {
    let ed = mesh_edges[e];
    let lo = vertex_from(c, ed.x);
    let s = vertex_sep(ed.x, ed.y);
    let f = clamp(dot(-lo, s) / dot(s, s), 0.0, 1.0);
    return lo + f * s;
}

// What the triangles of edge e say: whether one has a face contact with the sphere (c, r);
// the lowest id whose closest point lies on e; the lowest whose closest point is vertex v
// (NO_FEATURE: none).
struct AroundEdge {
    face: bool,
    on_edge: u32,
    on_vertex: u32,
}

fn around_edge(c: Place, r: f32, e: u32, v: u32) -> AroundEdge {
    var out = AroundEdge(false, NO_FEATURE, NO_FEATURE);
    let at = sp.mesh.edge_tri_start_at + e;
    for (var k = mesh_index[at]; k < mesh_index[at + 1u]; k = k + 1u) {
        let t = mesh_index[sp.mesh.edge_tris_at + k];
        let tri = mesh_triangles[t];
        let cp = triangle_closest(c, t);
        if cp.feature == FEATURE_FACE {
            let s = face_distance(c, t);
            if s > -r && s < r {
                out.face = true;
            }
        } else if cp.feature < FEATURE_VERTEX {
            if tri.e[cp.feature - FEATURE_EDGE] == e {
                out.on_edge = min(out.on_edge, t);
            }
        } else if tri.v[cp.feature - FEATURE_VERTEX] == v {
            out.on_vertex = min(out.on_vertex, t);
        }
    }
    return out;
}

// Whether the closest point on edge e is a local minimum of the distance over the surface:
// the direction n to the centre leans into none of the edge's triangles
// (edge_is_local_min).
fn edge_is_local_min(e: u32, n: vec3<f32>) -> bool {
    let ed = mesh_edges[e];
    let i = ed.x;
    let j = ed.y;
    let s = normalize(vertex_sep(i, j));
    let at = sp.mesh.edge_tri_start_at + e;
    for (var k = mesh_index[at]; k < mesh_index[at + 1u]; k = k + 1u) {
        let tri = mesh_triangles[mesh_index[sp.mesh.edge_tris_at + k]];
        var third = NO_FEATURE;
        if tri.v.x != i && tri.v.x != j {
            third = tri.v.x;
        } else if tri.v.y != i && tri.v.y != j {
            third = tri.v.y;
        } else if tri.v.z != i && tri.v.z != j {
            third = tri.v.z;
        }
        if third == NO_FEATURE {
            continue;
        }
        let to_third = vertex_sep(i, third);
        // In-plane direction perpendicular to the edge, pointing into the triangle.
        let inward = normalize(to_third - s * dot(to_third, s));
        if dot(n, inward) > LOCAL_MIN_TOL {
            return false;
        }
    }
    return true;
}

// Whether vertex v is a local minimum of the distance over the surface: the direction n to
// the centre leans along none of its edges (vertex_is_local_min).
fn vertex_is_local_min(v: u32, n: vec3<f32>) -> bool {
    let at = sp.mesh.vertex_edge_start_at + v;
    for (var k = mesh_index[at]; k < mesh_index[at + 1u]; k = k + 1u) {
        let ed = mesh_edges[mesh_index[sp.mesh.vertex_edges_at + k]];
        let other = select(ed.x, ed.y, ed.x == v);
        if dot(n, normalize(vertex_sep(v, other))) > LOCAL_MIN_TOL {
            return false;
        }
    }
    return true;
}

// Whether edge e has a contact that the rules keep (a raw contact, rules 2 and 4).
fn edge_kept(c: Place, r: f32, e: u32) -> bool {
    let a = around_edge(c, r, e, NO_FEATURE);
    if a.face || a.on_edge == NO_FEATURE {
        return false;
    }
    let q = edge_point(c, e);
    let d = length(q);
    return in_reach(d, r) && edge_is_local_min(e, -q / d);
}

// The contact of candidate triangle t with the sphere (c, r), if it is the one that emits a
// contact the rules keep (triangle_contact, then dedupe as in the header).
fn triangle_contact(c: Place, r: f32, t: u32, out: ptr<function, MeshContact>) -> bool {
    let tri = mesh_triangles[t];
    let cp = triangle_closest(c, t);
    if cp.feature == FEATURE_FACE {
        let s = face_distance(c, t);
        if s > -r && s < r {
            // The point is the centre's projection on the face, −s·n from it: the CPU's
            // a + v·ab + w·ac, whose f32 error grows with the triangle's aspect ratio (the
            // level cone's shaft facets are 25 times taller than wide), a lever error of the
            // torque.
            *out = MeshContact(t, -s * tri.normal.xyz, tri.normal.xyz, r - s);
            return true;
        }
        return false;
    }
    if cp.feature < FEATURE_VERTEX {
        let e = tri.e[cp.feature - FEATURE_EDGE];
        let q = edge_point(c, e);
        let d = length(q);
        if !in_reach(d, r) {
            return false;
        }
        let a = around_edge(c, r, e, NO_FEATURE);
        let n = -q / d;
        if a.on_edge != t || a.face || !edge_is_local_min(e, n) {
            return false;
        }
        *out = MeshContact(sp.mesh.triangles + e, q, n, r - d);
        return true;
    }
    let v = tri.v[cp.feature - FEATURE_VERTEX];
    let q = vertex_from(c, v);
    let d = length(q);
    if !in_reach(d, r) {
        return false;
    }
    // Every triangle at v lies on two of v's edges.
    let at = sp.mesh.vertex_edge_start_at + v;
    let first = mesh_index[at];
    let end = mesh_index[at + 1u];
    var emitter = NO_FEATURE;
    for (var k = first; k < end; k = k + 1u) {
        let a = around_edge(c, r, mesh_index[sp.mesh.vertex_edges_at + k], v);
        if a.face {
            return false;
        }
        emitter = min(emitter, a.on_vertex);
    }
    if emitter != t {
        return false;
    }
    for (var k = first; k < end; k = k + 1u) {
        if edge_kept(c, r, mesh_index[sp.mesh.vertex_edges_at + k]) {
            return false;
        }
    }
    let n = -q / d;
    if !vertex_is_local_min(v, n) {
        return false;
    }
    *out = MeshContact(sp.mesh.triangles + sp.mesh.edges + v, q, n, r - d);
    return true;
}

// Files a contact (its feature and tangential spring [m]) into the next step's slots, of
// which `used` are filled: they keep the WALL_SLOTS lowest features in ascending order, the
// CPU's first WALL_SLOTS of its sorted contacts. Returns whether a contact, this one or the
// one it displaced, found no slot.
fn keep_in_slots(slots: ptr<function, array<u32, 4>>, springs: ptr<function, array<vec3<f32>, 4>>, used: ptr<function, u32>, feature: u32, spring: vec3<f32>) -> bool {
    var pos = *used;
    var overflow = false;
    if *used < WALL_SLOTS {
        *used = *used + 1u;
    } else {
        overflow = true;
        if feature > (*slots)[WALL_SLOTS - 1u] {
            return true;
        }
        pos = WALL_SLOTS - 1u;
    }
    while pos > 0u && (*slots)[pos - 1u] > feature {
        (*slots)[pos] = (*slots)[pos - 1u];
        (*springs)[pos] = (*springs)[pos - 1u];
        pos = pos - 1u;
    }
    (*slots)[pos] = feature;
    (*springs)[pos] = spring;
    return overflow;
}

// The leg a mesh feature (face, edge or vertex id) belongs to (Simulation::leg_of_feature):
// the leg of the face's first vertex, of the edge's lower vertex, or of the vertex.
fn leg_of_feature(feature: u32) -> u32 {
    let t = sp.mesh.triangles;
    let e = sp.mesh.edges;
    var v: u32;
    if feature < t {
        v = mesh_triangles[feature].v.x;
    } else if feature < t + e {
        v = mesh_edges[feature - t].x;
    } else {
        v = feature - t - e;
    }
    return leg_of_vertex[v];
}

// Height of the point c + q (q relative to the centre c [m]) above row boundary k, the k-th
// row bottom [m]: the exact difference of the cells, then the offsets.
fn above_row_bottom(k: u32, c: Place, qz: f32) -> f32 {
    let b = panel_place[sp.panels.legs + k];
    return f32(c.cell.z - b.cell.z) * sp.l + (c.offset.z - b.offset.z) + qz;
}

// Whether the horizontal direction d [m] from the axis lies at or past the column boundary k
// (angle k·w), i.e. left of that ray or on it (valid for columns ≥ 2, w ≤ π).
fn past_boundary(k: u32, d: vec2<f32>) -> bool {
    let b = panel_place[sp.panels.legs + sp.panels.rows + 2u + k].offset.xy;
    return b.x * d.y - b.y * d.x >= 0.0;
}

// The panel of leg `leg` holding the contact point c + q (q relative to the centre c, in the
// mesh's frame) [m], or UNCOVERED (PanelLayout::panel_of). The row comes from z as there, a
// guess from the division settled with the row bottoms themselves; the column from the
// angle about the leg's axis, a guess from atan2 (whose precision WGSL leaves loose) settled
// with the boundary directions, so a decision is as good as the point: 2⁻²⁴ of the
// distances to the planes, which are formed in cells and offsets (the axis may lie 1 km
// from the origin).
fn panel_of(leg: u32, c: Place, q: vec3<f32>) -> u32 {
    let pp = sp.panels;
    if leg >= pp.legs || pp.rows == 0u {
        return pp.count;
    }
    let guess = floor(above_row_bottom(0u, c, q.z) / pp.row_height);
    // Written so that a NaN is outside.
    if !(guess >= -1.0 && guess <= f32(pp.rows)) {
        return pp.count;
    }
    var row = i32(guess);
    if row >= 0 && above_row_bottom(u32(row), c, q.z) < 0.0 {
        row = row - 1;
    }
    if row < 0 {
        if above_row_bottom(0u, c, q.z) >= 0.0 {
            row = 0;
        } else {
            return pp.count;
        }
    }
    if above_row_bottom(u32(row) + 1u, c, q.z) >= 0.0 {
        row = row + 1;
    }
    if u32(row) >= pp.rows {
        return pp.count;
    }
    var column = 0u;
    if pp.columns > 1u {
        let axis = panel_place[leg];
        let from_axis = relative(axis.cell.xyz, axis.offset.xyz, c.cell, c.offset, sp.l).xy;
        let d = from_axis + q.xy;
        // A point on the axis, to the rounding of d (a few roundings of 2⁻²⁴ = 5.96e-8 of
        // its terms), is in column 0 as on the CPU.
        let scale = 8.0 * 5.96e-8 * (length(from_axis) + length(q.xy));
        if dot(d, d) > scale * scale {
            var theta = atan2(d.y, d.x);
            if theta < 0.0 {
                theta = theta + PANEL_TAU;
            }
            column = min(u32(max(floor(theta / pp.angle), 0.0)), pp.columns - 1u);
            if !past_boundary(column, d) {
                column = select(column - 1u, pp.columns - 1u, column == 0u);
            } else if past_boundary(column + 1u, d) {
                column = select(column + 1u, 0u, column + 1u == pp.columns);
            }
        }
    }
    return (leg * pp.rows + u32(row)) * pp.columns + column;
}

// Credits the force on the structure f [N] of a contact in panel p to a particle's entries
// (the first with p, else the first empty one); false when none is left (an overflow).
fn credit_panel(ids: ptr<function, array<u32, 2>>, forces: ptr<function, array<vec3<f32>, 2>>, p: u32, f: vec3<f32>) -> bool {
    for (var s = 0u; s < PANEL_SLOTS; s = s + 1u) {
        if (*ids)[s] == p {
            (*forces)[s] = (*forces)[s] + f;
            return true;
        }
        if (*ids)[s] == NO_PANEL {
            (*ids)[s] = p;
            (*forces)[s] = f;
            return true;
        }
    }
    return false;
}

// Contact parameters of a particle of radius r [m] and mass m [kg] with the structure
// (ContactLaw::wall, ContactParams::wall): k = E·π·r/2, SPEC (4) Kn = 2·k·k/(k + k), SPEC (5)
// M = 2·m against infinite mass, Cn = ζn·√(2·M·Kn); rolling resistance μr·r.
fn wall_params(r: f32, m: f32) -> ContactParams {
    let k = 0.5 * STRUCTURE_PI * sp.law.youngs_modulus * r;
    let kn = 2.0 * k * k / (k + k);
    var p: ContactParams;
    p.kn = kn;
    p.cn = sp.law.zeta * sqrt(2.0 * (2.0 * m) * kn);
    p.ks = sp.law.stiffness_ratio * kn;
    p.cs = 0.0;
    p.friction = sp.law.friction;
    // ContactParams::with_wall_rolling: R* = r, I* = 2/5·m·r² against the immovable wall.
    p.rolling = sp.rolling_friction * r;
    p.rolling_inertia = 0.4 * m * r * r;
    p.pad = 0.0;
    return p;
}

// The structure contacts of entry e's particle at cell_x + offset_x [m], radius r [m], mass
// m [kg], velocity v [m/s], angular velocity w [rad/s] and remaining fraction `left` [-]
// (Simulation::structure_contacts): returns their force and torque on the particle with the
// counts, updates the particle's WALL_SLOTS history slots (wall_slot, wall_spring) for the
// next step, with panels writes its panel entries to structure_panel (a contact that found
// no panel entry counts as a panel overflow) and, with crushing, fills `crush` with what
// its held contacts crushed (the CPU's `lost` and `through`, then crush_particle's choice).
fn structure_contacts(e: u32, cell_x: vec3<i32>, offset_x: vec3<f32>, r: f32, m: f32, v: vec3<f32>, w: vec3<f32>, left: f32, crush: ptr<function, CrushEntry>) -> StructureLoad {
    var f = vec3<f32>(0.0);
    var t = vec3<f32>(0.0);
    // Contacts, slot overflows, panel overflows [-].
    var count = vec3<u32>(0u);
    let c = mesh_frame(cell_x, offset_x);
    let grid_cell = select(NO_FEATURE, grid_cell_of(c), r > 0.0);
    let slots = wall_slot[e];
    if grid_cell == NO_FEATURE && slots.x == NO_FEATURE {
        return StructureLoad(vec3<f32>(0.0), 0u, vec3<f32>(0.0), 0u);
    }
    var springs: array<vec3<f32>, 4>;
    for (var k = 0u; k < WALL_SLOTS; k = k + 1u) {
        let at = 3u * (WALL_SLOTS * e + k);
        springs[k] = vec3<f32>(wall_spring[at], wall_spring[at + 1u], wall_spring[at + 2u]);
    }
    var next_slots = array<u32, 4>(NO_FEATURE, NO_FEATURE, NO_FEATURE, NO_FEATURE);
    var next_springs = array<vec3<f32>, 4>(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    var used = 0u;
    var panel_ids = array<u32, 2>(NO_PANEL, NO_PANEL);
    var panel_forces = array<vec3<f32>, 2>(vec3<f32>(0.0), vec3<f32>(0.0));
    // Volume crushed by the held contacts [m³], and whether one reached the centre.
    var lost = 0.0;
    var through = false;
    if grid_cell != NO_FEATURE {
        let params = wall_params(r, m);
        let at = sp.mesh.cell_start_at + grid_cell;
        for (var k = mesh_index[at]; k < mesh_index[at + 1u]; k = k + 1u) {
            var mc: MeshContact;
            if !triangle_contact(c, r, mesh_index[sp.mesh.cell_items_at + k], &mc) {
                continue;
            }
            var spring = vec3<f32>(0.0);
            for (var s = 0u; s < WALL_SLOTS; s = s + 1u) {
                if slots[s] == mc.feature {
                    spring = springs[s];
                    break;
                }
            }
            // Contact point − centre [m].
            let arm = mc.point;
            let v_rel = v + cross(w, arm) - structure_pose[0].velocity.xyz;
            // SPEC §2.4b: the normal force is held at pc·A of the contact patch, and a held
            // contact crushes away the volume pressed into the wall. Without crushing there is
            // no cap (the bits of contact_force).
            var cap = CONTACT_NO_CAP;
            var area = 0.0;
            if sp.crushing.on != 0u {
                area = patch_area(r, mc.overlap);
                cap = sp.crushing.pressure * area;
            }
            let held = contact_force_capped(params, -mc.normal, mc.overlap, v_rel, &spring, sp.dt, cap);
            let fc = held.force;
            if held.capped {
                lost = lost + crushed_volume(area, dot(v_rel, -mc.normal), sp.dt);
                through = through || mc.overlap >= r;
                (*crush).force = (*crush).force - fc;
                (*crush).contacts = (*crush).contacts + 1u;
            }
            f = f + fc;
            t = t + cross(arm, fc);
            // Rolling resistance against the structure, which does not rotate (its reaction
            // on the structure comes out of −t in the chunk sums).
            if params.rolling > 0.0 {
                t = t + rolling_torque(params, -mc.normal, dot(fc, mc.normal), w, sp.dt);
            }
            count.x = count.x + 1u;
            if keep_in_slots(&next_slots, &next_springs, &used, mc.feature, spring) {
                count.y = count.y + 1u;
            }
            if sp.panels.on != 0u {
                let p = panel_of(leg_of_feature(mc.feature), c, mc.point);
                if !credit_panel(&panel_ids, &panel_forces, p, -fc) {
                    count.z = count.z + 1u;
                }
            }
        }
    }
    if sp.panels.on != 0u {
        for (var s = 0u; s < PANEL_SLOTS; s = s + 1u) {
            structure_panel[PANEL_SLOTS * e + s] = PanelEntry(panel_forces[s], panel_ids[s]);
        }
    }
    // Simulation::crush_particle's choice: shrunk, or removed with its history emptied.
    if lost > 0.0 || through {
        let s = shrink(r, left, lost, sp.crushing.removal_fraction);
        (*crush).contacts = min((*crush).contacts, CRUSH_COUNT) | CRUSH_CHANGED;
        (*crush).crushed = min(lost, sphere_volume(r));
        if s.removed || through {
            (*crush).contacts = (*crush).contacts | CRUSH_REMOVED;
            (*crush).remaining = 0.0;
            next_slots = array<u32, 4>(NO_FEATURE, NO_FEATURE, NO_FEATURE, NO_FEATURE);
            next_springs = array<vec3<f32>, 4>(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
        } else {
            (*crush).radius = s.radius;
            (*crush).scale = s.scale;
            (*crush).remaining = s.remaining;
        }
    }
    if used > 0u || slots.x != NO_FEATURE {
        wall_slot[e] = vec4<u32>(next_slots[0], next_slots[1], next_slots[2], next_slots[3]);
        for (var k = 0u; k < WALL_SLOTS; k = k + 1u) {
            let at = 3u * (WALL_SLOTS * e + k);
            wall_spring[at] = next_springs[k].x;
            wall_spring[at + 1u] = next_springs[k].y;
            wall_spring[at + 2u] = next_springs[k].z;
        }
    }
    let overflows = min(count.y, 0xffffu) | (min(count.z, 0xffffu) << 16u);
    return StructureLoad(f, count.x, t, overflows);
}

// The stage as its own pass: one item per entry, its particle's structure load to
// structure_load (zero past the entries in use, and no panel entries there).
@compute @workgroup_size(WORKGROUP)
fn compute_structure(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let e = item(gid, groups);
    if e >= sp.capacity || engine_status[STATUS_OVERFLOW] != 0u {
        return;
    }
    var crush = CrushEntry(vec3<f32>(0.0), 0u, 0.0, 1.0, 1.0, 0.0);
    if e >= wall_meta.count {
        structure_load[e] = StructureLoad(vec3<f32>(0.0), 0u, vec3<f32>(0.0), 0u);
        if sp.crushing.on != 0u {
            crush_entry[e] = crush;
        }
        if sp.panels.on != 0u {
            for (var s = 0u; s < PANEL_SLOTS; s = s + 1u) {
                structure_panel[PANEL_SLOTS * e + s] = PanelEntry(vec3<f32>(0.0), NO_PANEL);
            }
        }
        return;
    }
    let i = entry_particle[e];
    let o = offset[i];
    let vi = velocity[i];
    var left = 1.0;
    if sp.crushing.on != 0u {
        left = remaining[i];
    }
    structure_load[e] = structure_contacts(e, cell[i].xyz, o.xyz, o.w, vi.w, vi.xyz, omega[i].xyz, left, &crush);
    if sp.crushing.on != 0u {
        crush_entry[e] = crush;
    }
}

// Start of a step, after the pair list's build: whether the entry list is built this step
// (the pair list was, the structure has moved skin/2 since the last build, or the host
// asks), and the build's workgroup counts (zeros: no build work is launched).
@compute @workgroup_size(1)
fn decide_wall() {
    var build = false;
    if atomicLoad(&engine_status_rw[STATUS_OVERFLOW]) == 0u {
        let rebuilds = atomicLoad(&engine_status_rw[STATUS_REBUILDS]);
        let u = structure_pose[0];
        let d = relative(wall_meta.build_cell.xyz, wall_meta.build_offset.xyz, u.displacement_cell.xyz, u.displacement_offset.xyz, sp.l);
        let half = 0.5 * sp.skin;
        build = wall_meta.force != 0u || rebuilds != wall_meta.seen_rebuilds || !(dot(d, d) < half * half);
        if build {
            wall_meta.force = 0u;
            wall_meta.seen_rebuilds = rebuilds;
            wall_meta.build_cell = u.displacement_cell;
            wall_meta.build_offset = u.displacement_offset;
            wall_meta.old_count = wall_meta.count;
        }
    }
    wall_meta.building = select(0u, 1u, build);
    for (var k = 0u; k < sp.dispatches; k = k + 1u) {
        let a = select(vec4<u32>(0u), wall_full_args[k], build);
        wall_build_args[3u * k] = a.x;
        wall_build_args[3u * k + 1u] = a.y;
        wall_build_args[3u * k + 2u] = a.z;
    }
}

// The list as it was, one item per entry in use (assign_wall carries the history over from
// it, and the host enlarges the list from it).
@compute @workgroup_size(WORKGROUP)
fn save_wall(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let e = item(gid, groups);
    if e >= wall_meta.old_count || wall_meta.building == 0u {
        return;
    }
    old_particle[e] = entry_particle[e];
    old_slot[e] = wall_slot[e];
    for (var k = 0u; k < 3u * WALL_SLOTS; k = k + 1u) {
        old_spring[3u * WALL_SLOTS * e + k] = wall_spring[3u * WALL_SLOTS * e + k];
    }
}

// Whether particle i's centre, in the mesh frame, lies within 2·skin of the grid's box
// (module header: the margin the moves between builds need). NaN is outside.
fn near_structure(i: u32) -> bool {
    let o = offset[i];
    if !(o.w > 0.0) {
        return false;
    }
    let c = mesh_frame(cell[i].xyz, o.xyz);
    let rel = relative(sp.mesh.origin_cell.xyz, sp.mesh.origin_offset.xyz, c.cell, c.offset, sp.l);
    let size = vec3<f32>(sp.mesh.dims.xyz) * sp.mesh.cell_size;
    let m = vec3<f32>(2.0 * sp.skin);
    return all(rel >= -m) && all(rel < size + m);
}

// One item per particle: 1 if the build keeps it (near the structure, or with history).
@compute @workgroup_size(WORKGROUP)
fn flag_wall(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= sp.n || wall_meta.building == 0u {
        return;
    }
    let e = wall_entry[i];
    let history = e < wall_meta.old_count && old_slot[e].x != NO_FEATURE;
    wall_keep[i] = select(0u, 1u, history || near_structure(i));
}

// One item per particle, after the scan of wall_keep into wall_entry: each kept particle
// takes its entry with its history from the saved list (found by bisection: both lists
// are in particle order), the others none. A list too short for them sets the overflow
// word and changes nothing (the host enlarges it).
@compute @workgroup_size(WORKGROUP)
fn assign_wall(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = item(gid, groups);
    if i >= sp.n || wall_meta.building == 0u {
        return;
    }
    let total = wall_entry[sp.n];
    if total > sp.capacity {
        if i == 0u {
            wall_meta.needed = total;
            atomicStore(&engine_status_rw[STATUS_OVERFLOW], 1u);
        }
        return;
    }
    if i == 0u {
        wall_meta.count = total;
    }
    if wall_keep[i] == 0u {
        wall_entry[i] = NO_ENTRY;
        return;
    }
    let e = wall_entry[i];
    entry_particle[e] = i;
    var lo = 0u;
    var hi = wall_meta.old_count;
    while lo < hi {
        let mid = (lo + hi) / 2u;
        if old_particle[mid] < i {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    let found = lo < wall_meta.old_count && old_particle[lo] == i;
    wall_slot[e] = select(vec4<u32>(NO_FEATURE), old_slot[lo], found);
    for (var k = 0u; k < 3u * WALL_SLOTS; k = k + 1u) {
        wall_spring[3u * WALL_SLOTS * e + k] = select(0.0, old_spring[3u * WALL_SLOTS * lo + k], found);
    }
}

// The particles' shares summed per chunk of STRUCTURE_CHUNK entries in entry (= particle)
// order, one item per chunk. A particle's share is minus its structure load: the
// force −f [N] and, about the reference point, the moment
// Σ (p_k − ref) × (−f_k) = −(c − ref) × f − t [N·m] of its contacts at points p_k, with
// Σ f_k = f and Σ (p_k − c) × f_k = t (structure_contacts), c the centre in the mesh frame.
// With crushing, the entries' crush records too: a removed particle takes
// V − min(ΔV, V) = max(V − ΔV, 0) with it (crush_particle).
@compute @workgroup_size(WORKGROUP)
fn sum_structure_chunks(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let chunk = item(gid, groups);
    let start = chunk * STRUCTURE_CHUNK;
    if start >= sp.capacity {
        return;
    }
    let end = min(start + STRUCTURE_CHUNK, sp.capacity);
    var sum = StructurePart(vec4<f32>(0.0), vec4<f32>(0.0), vec4<u32>(0u), vec4<f32>(0.0), 0.0, 0u, vec2<u32>(0u));
    for (var e = start; e < end; e = e + 1u) {
        let p = structure_load[e];
        if p.contacts == 0u {
            continue;
        }
        let i = entry_particle[e];
        let c = mesh_frame(cell[i].xyz, offset[i].xyz);
        // Centre − moment reference [m] (both in the mesh frame).
        let from_reference = relative(structure_pose[0].reference_cell.xyz, structure_pose[0].reference_offset.xyz, c.cell, c.offset, sp.l);
        sum.force = sum.force - vec4<f32>(p.force, 0.0);
        sum.moment = sum.moment - vec4<f32>(cross(from_reference, p.force) + p.torque, 0.0);
        sum.count = sum.count + vec4<u32>(p.contacts, p.overflows & 0xffffu, p.overflows >> 16u, 0u);
        if sp.crushing.on != 0u {
            let k = crush_entry[e];
            sum.count.w = sum.count.w + (k.contacts & CRUSH_COUNT);
            sum.crushing = sum.crushing + vec4<f32>(k.force, k.crushed);
            if (k.contacts & CRUSH_REMOVED) != 0u {
                sum.removed_volume = sum.removed_volume + max(sphere_volume(offset[i].w) - k.crushed, 0.0);
                sum.removed = sum.removed + 1u;
            }
        }
    }
    structure_chunk[chunk] = sum;
}

// The chunk sums added in chunk order: the ice load on the structure this step
// (StepProbe's force, moment, structure_contacts, crushing_force, crushing_contacts; this
// step's overflows; what crushing removed this step).
@compute @workgroup_size(1)
fn sum_structure_total() {
    let chunks = (sp.capacity + STRUCTURE_CHUNK - 1u) / STRUCTURE_CHUNK;
    var sum = StructurePart(vec4<f32>(0.0), vec4<f32>(0.0), vec4<u32>(0u), vec4<f32>(0.0), 0.0, 0u, vec2<u32>(0u));
    for (var k = 0u; k < chunks; k = k + 1u) {
        let p = structure_chunk[k];
        sum.force = sum.force + p.force;
        sum.moment = sum.moment + p.moment;
        sum.count = sum.count + p.count;
        sum.crushing = sum.crushing + p.crushing;
        sum.removed_volume = sum.removed_volume + p.removed_volume;
        sum.removed = sum.removed + p.removed;
    }
    structure_total[0] = sum;
}
