//! Stage `structure` on the GPU (`structure.wgsl`, whose header explains how the CPU's
//! sort-and-dedupe of raw contacts becomes a decision each candidate triangle takes alone):
//! sphere–mesh contacts with [`WALL_SLOTS`] history slots, their load on the particles, and
//! each particle's share of the load on the structure (minus its load, with the moment that
//! follows), summed in a fixed order (chunks of [`CHUNK`] entries, then the chunks) without
//! float atomics.
//!
//! Only the particles that may touch the structure before the next build hold an entry
//! (history slots, a load, panel entries): a compact list in particle order, built on the
//! device with the pair list and when the structure has moved half the skin
//! ([`StructureStage::record_build`]; `structure.wgsl`'s header gives the margin and why it
//! loses no contact). A particle away from the structure costs 8 bytes (its entry and the
//! build's flag) instead of 96, and no work in the stage. The list starts at twice the
//! particles near the structure and grows as the pair list does: a build that overflows it
//! makes the step wait, and the engine enlarges it and takes the step again (the same bits
//! as a list large enough from the start: `parity_level_cone`). The twin of
//! `icedem/src/engine/mesh_grid.rs` and `icedem/src/engine/simulation/structure.rs`, with the
//! panel of each contact (`icedem/src/engine/panels.rs`, "Panels" below; the per-panel sums
//! are [`crate::stages::panels`]). The structure's pose (displacement and velocity) is a
//! storage buffer ([`StructureStage::pose`]): the engine's `motion` stage moves it after
//! every step, on the device; tests set it with [`StructureStage::set_pose`].
//!
//! With the crushing contact ([`StructureStage::set_crushing`], SPEC §2.4b) the stage holds
//! each contact's normal force at pc·A of its patch, and decides what each entry's particle
//! becomes (its radius, mass and volume factor, remaining fraction, or its removal) into a
//! [`GpuCrushEntry`] per entry ([`StructureStage::crush_entry`], 32 bytes), which the
//! engine's `integrate` applies after the particle's advance; the chunk sums add the step's
//! held force and contacts, the crushed and removed volumes and the removed particles
//! ([`GpuStructurePart`]).
//!
//! # Precision
//!
//! Every vector of the query is formed relative to the sphere centre c = x − u_s. The
//! centre is moved into the mesh's frame in position cells (x's cell and offset minus u_s's,
//! [`GpuPose`]), and each vertex, stored as a position cell and an f32 offset
//! ([`GpuVertex`]), is taken relative to c by `position.wgsl`'s `relative` (the exact integer
//! difference of the cells plus the difference of two offsets below L). A vector of length D
//! then carries one f32 rounding, 2⁻²⁴·D, wherever the structure is and however far it has
//! been towed. The vectors the query combines are as long as the triangle is large (its
//! closest point is built from a corner up to one triangle away), so the overlap, the contact
//! point and the normal are in error by a few times 2⁻²⁴·(triangle size): at most
//! 8·2⁻²⁴·D = 4.8·10⁻⁷ m for the level cone, whose longest triangle side D is 1 m (the bound
//! the parity test holds it to), 5 % of the 10⁻⁵ m overlap the engine must resolve and
//! 5·10⁻⁵ of a 10 mm one. Vertices in f32 relative to one reference for the whole mesh would
//! add 2⁻²⁴·(mesh size) on top (as much again for a lone cone, ten times more for a 30 m
//! jacket), hence the cells, at 32 bytes per vertex. A face contact's point is taken as the
//! centre's projection on the face (−s·n from the centre), not as the CPU's corner plus
//! barycentric sides, whose f32 error grows with the triangle's aspect ratio (25 for the
//! cone's shaft facets) and showed as a torque error.
//!
//! The same round-off tilts the direction to the centre by ~2⁻²⁴·(triangle size)/(r − δ):
//! typically 10⁻⁶, at most ~8·10⁻⁶ for the level cone and 0.0625 m spheres. The CPU's
//! local-closest-point tolerance (a 10⁻⁹ cosine) is below that, so the GPU's
//! `LOCAL_MIN_TOL` is 10⁻⁵, and ties on flat (coplanar) edges keep their contact. Contacts
//! whose decision lies within that band, or within f32 round-off of a region boundary or of
//! touching, may be decided differently than on the CPU; the parity test leaves them out.
//!
//! # Panels
//!
//! Built with a [`PanelLayout`] ([`StructurePanels`]), the stage credits each contact's
//! force on the structure −fc to `panel_of(leg_of_feature(feature), point)` as the CPU does
//! (point in the mesh's frame), or to [`GpuPanelParams::uncovered`] (= the panel count)
//! outside every panel, into [`PANEL_SLOTS`] (panel, summed force) entries per structure-contact entry
//! ([`StructureStage::panel_entry`], [`GpuPanelEntry`]), in the order its contacts first
//! reach a panel. A contact whose panel finds no entry (a third distinct panel) is credited
//! nowhere and counted in the high half of its [`GpuStructureLoad`]'s `overflows`, so the
//! step's total (`count[2]` of the [`GpuStructurePart`]) in
//! [`StructureStage::total`] (and the engine's force log) carries the step's panel overflows.
//! Without panels a flag in the uniform skips all of it.
//!
//! The row and the column are decided on planes formed like every other vector here: the
//! point's height above a row bottom is the exact difference of their cells plus the
//! offsets plus the contact point's offset from the centre (at most r), and its horizontal
//! offset from the leg's axis likewise, so a decision is off only for points within f32
//! round-off (~2⁻²⁴ of those distances, plus the contact point's own error above) of a
//! boundary, wherever the structure is. A guess (the division by h, or atan2, whose WGSL
//! precision is loose) is settled against the boundaries themselves: the row bottoms
//! `row_bottom(k)` (the CPU's settling) and the boundary directions (cos k·w, sin k·w),
//! both from f64, in [`StructureStage::panel_place`]. A point within rounding of a leg's
//! axis is in column 0 as on the CPU.

use crate::device::{Gpu, GpuError};
use crate::gpu_struct;
use crate::kernel::{self, Kernel};
use crate::physics::crushing::{GpuCrushEntry, GpuCrushingParams};
use crate::position;
use crate::stages::scan::{Scan, ScanKernels};
use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use icedem::model::mesh::TriMesh;
use icedem::model::mesh_grid::MeshGrid;
use icedem::model::panels::PanelLayout;
use icedem::model::ContactLaw;
use icedem::physics::contact::damping_ratio;

/// The WGSL source of the stage (the kernels' own text: the position scheme, the laws and the
/// shared structs are composed in, `crate::shader`).
pub const WGSL: &str = include_str!("structure.wgsl");

/// Structure contacts whose tangential history a particle keeps [-] (the CPU's
/// `WALL_SLOTS`, `simulation/structure.rs`; kept equal by the parity test).
pub const WALL_SLOTS: usize = 4;
/// An empty history slot (the CPU's `NO_FEATURE`).
pub const NO_FEATURE: u32 = u32::MAX;
/// Particles per partial sum of the structure load [-] (the CPU's `CHUNK`, `simulation.rs`).
pub const CHUNK: usize = 2048;
/// (panel, force) entries a particle keeps per step [-]: a sphere's contacts fall in one
/// panel, or two across a boundary; a third distinct panel is an overflow.
pub const PANEL_SLOTS: usize = 2;
/// An empty panel entry.
pub const NO_PANEL: u32 = u32::MAX;

gpu_struct! {
    /// `MeshTriangle` of `structure.wgsl` (48 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuTriangle as "MeshTriangle" {
        /// Vertex ids, counter-clockwise seen from outside (w unused).
        pub v: [u32; 4],
        /// Edge ids of the sides v0v1, v1v2, v2v0 (w unused).
        pub e: [u32; 4],
        /// Unit outward normal [-] (w unused).
        pub normal: [f32; 4],
    }
}
const _: () = assert!(std::mem::size_of::<GpuTriangle>() == 48);

gpu_struct! {
    /// `MeshVertex` of `structure.wgsl`: a vertex as a position cell and an offset [m] (32 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuVertex as "MeshVertex" {
        /// Position cell (w unused).
        pub cell: [i32; 4],
        /// Offset in the cell [m] (w unused).
        pub offset: [f32; 4],
    }
}
const _: () = assert!(std::mem::size_of::<GpuVertex>() == 32);

gpu_struct! {
    /// `MeshHeader` of `structure.wgsl`: the grid and where its lists lie in the index buffer
    /// (96 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuMeshHeader as "MeshHeader" {
        /// Corner of grid cell (0, 0, 0): position cell.
        pub origin_cell: [i32; 4],
        /// Corner of grid cell (0, 0, 0): offset [m].
        pub origin_offset: [f32; 4],
        /// Grid cells along x, y, z [-] (w unused).
        pub dims: [u32; 4],
        /// Edge length of a grid cell [m].
        pub cell_size: f32,
        /// Triangles T [-].
        pub triangles: u32,
        /// Edges E [-].
        pub edges: u32,
        /// Vertices V [-].
        pub vertices: u32,
        /// Start of `cell_start` (cells + 1 entries) in the index [-].
        pub cell_start_at: u32,
        /// Start of `cell_items` [-].
        pub cell_items_at: u32,
        /// Start of `edge_tri_start` (E + 1 entries) [-].
        pub edge_tri_start_at: u32,
        /// Start of `edge_tris` [-].
        pub edge_tris_at: u32,
        /// Start of `vertex_edge_start` (V + 1 entries) [-].
        pub vertex_edge_start_at: u32,
        /// Start of `vertex_edges` [-].
        pub vertex_edges_at: u32,
        /// Padding to 16 bytes.
        pub pad: [u32; 2],
    }
}
const _: () = assert!(std::mem::size_of::<GpuMeshHeader>() == 96);

gpu_struct! {
    /// `StructurePose` of `structure.wgsl`: the structure's pose over a step (80 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuPose as "StructurePose" {
        /// Displacement u_s: position cell (w unused).
        pub displacement_cell: [i32; 4],
        /// Displacement u_s: offset [m] (w unused).
        pub displacement_offset: [f32; 4],
        /// Velocity v_s [m/s] (w unused).
        pub velocity: [f32; 4],
        /// Moment reference at rest: position cell (w unused).
        pub reference_cell: [i32; 4],
        /// Moment reference at rest: offset [m] (w unused).
        pub reference_offset: [f32; 4],
    }
}
const _: () = assert!(std::mem::size_of::<GpuPose>() == 80);

impl GpuPose {
    /// The pose of a structure displaced by `displacement` [m], moving at `velocity` [m/s],
    /// whose moments are taken about `reference` [m] at rest (the model's
    /// `structure_reference`; it moves with the structure), in position cells of `l` [m].
    pub fn new(displacement: DVec3, velocity: DVec3, reference: DVec3, l: f64) -> GpuPose {
        let (displacement_cell, displacement_offset) = position::split(displacement, l);
        let (reference_cell, reference_offset) = position::split(reference, l);
        GpuPose {
            displacement_cell,
            displacement_offset,
            velocity: [velocity.x as f32, velocity.y as f32, velocity.z as f32, 0.0],
            reference_cell,
            reference_offset,
        }
    }
}

gpu_struct! {
    /// `WallLaw` of `structure.wgsl`: the particle–structure part of a [`ContactLaw`]
    /// (16 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuWallLaw as "WallLaw" {
        /// Elastic modulus E [Pa].
        pub youngs_modulus: f32,
        /// ζn of the particle–structure restitution, SPEC (6) [-].
        pub zeta: f32,
        /// Ks/Kn [-].
        pub stiffness_ratio: f32,
        /// Particle–structure friction μ [-].
        pub friction: f32,
    }
}
const _: () = assert!(std::mem::size_of::<GpuWallLaw>() == 16);

impl From<&ContactLaw> for GpuWallLaw {
    fn from(c: &ContactLaw) -> Self {
        GpuWallLaw {
            youngs_modulus: c.youngs_modulus as f32,
            zeta: damping_ratio(c.structure_restitution) as f32,
            stiffness_ratio: c.stiffness_ratio as f32,
            friction: c.structure_friction as f32,
        }
    }
}

gpu_struct! {
    /// `PanelParams` of `structure.wgsl`: the panel layout, and where its tables lie in
    /// [`StructureStage::panel_place`] (32 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuPanelParams as "PanelParams" {
        /// Panels P [-] (all legs); the uncovered force is credited to id P.
        pub count: u32,
        /// Legs [-]: their axes are entries 0..legs of the table.
        pub legs: u32,
        /// Rows per leg [-]: the row bottoms `row_bottom(0..=rows + 1)` follow the axes.
        pub rows: u32,
        /// Columns per leg [-]: the boundary directions of angles 0, w, …, columns·w follow.
        pub columns: u32,
        /// Height of one row h [m].
        pub row_height: f32,
        /// Central angle of one column w [rad].
        pub angle: f32,
        /// 1 when the stage credits contacts to panels, 0 without panels [-].
        pub on: u32,
        /// Padding to 16 bytes.
        pub pad: u32,
    }
}
const _: () = assert!(std::mem::size_of::<GpuPanelParams>() == 32);

impl GpuPanelParams {
    /// The id the force outside every panel is credited to (the panel count) [-].
    pub fn uncovered(&self) -> u32 {
        self.count
    }
}

gpu_struct! {
    /// `StructureParams` of `structure.wgsl`, the stage's uniform (192 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuStructureParams as "StructureParams" {
        /// The mesh and its grid.
        pub mesh: GpuMeshHeader,
        /// The contact law.
        pub law: GpuWallLaw,
        /// Time step Δt [s].
        pub dt: f32,
        /// Position cell L [m].
        pub l: f32,
        /// Particles [-].
        pub n: u32,
        /// Entries the list holds at most [-].
        pub capacity: u32,
        /// The panels (`on` = 0 without).
        pub panels: GpuPanelParams,
        /// Verlet skin [m].
        pub skin: f32,
        /// Dispatches of an entry build [-].
        pub dispatches: u32,
        /// Rolling resistance μr of the particles against the structure [-]
        /// (`ContactLaw::wall`'s, 0: none).
        pub rolling_friction: f32,
        /// Padding to 16 bytes.
        pub pad: u32,
        /// The crushing law (`on` = 0 without).
        pub crushing: GpuCrushingParams,
    }
}
const _: () = assert!(std::mem::size_of::<GpuStructureParams>() == 192);

gpu_struct! {
    /// `PanelEntry` of `structure.wgsl`: force on the structure [N] credited to `panel` by one
    /// particle this step (16 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuPanelEntry as "PanelEntry" {
        /// Force on the structure [N].
        pub force: [f32; 3],
        /// Panel id, [`GpuPanelParams::uncovered`] outside every panel, [`NO_PANEL`]: empty.
        pub panel: u32,
    }
}
const _: () = assert!(std::mem::size_of::<GpuPanelEntry>() == 16);

gpu_struct! {
    /// `PanelPlace` of `structure.wgsl`: an axis or a row bottom as a position cell and an
    /// offset [m], or a boundary direction [-] in `offset[0..2]` (32 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuPanelPlace as "PanelPlace" {
        /// Position cell (w unused).
        pub cell: [i32; 4],
        /// Offset in the cell [m], or the direction (cos, sin) [-] (z, w unused).
        pub offset: [f32; 4],
    }
}
const _: () = assert!(std::mem::size_of::<GpuPanelPlace>() == 32);

/// The panels of a structure for [`StructureStage::new`]: the layout and the leg of each
/// mesh vertex (the model's `leg_of_vertex`; a vertex past its end is on leg 0, as on the
/// CPU).
#[derive(Clone, Copy)]
pub struct StructurePanels<'a> {
    /// The layout (the model's `panels`).
    pub layout: &'a PanelLayout,
    /// The leg of each mesh vertex (the model's `leg_of_vertex`).
    pub leg_of_vertex: &'a [u32],
}

/// The parameters of `layout` and its tables in cells of `l` [m] (the contents of
/// [`StructureStage::panel_place`], see [`GpuPanelParams`]).
pub fn panel_tables(layout: &PanelLayout, l: f64) -> (GpuPanelParams, Vec<GpuPanelPlace>) {
    let place = |p: DVec3| {
        let (cell, offset) = position::split(p, l);
        GpuPanelPlace { cell, offset }
    };
    let (rows, columns) = (layout.rows(), layout.columns());
    let mut table: Vec<GpuPanelPlace> = layout
        .axes()
        .iter()
        .map(|a| place(DVec3::new(a.x, a.y, 0.0)))
        .collect();
    table.extend((0..rows + 2).map(|k| place(DVec3::new(0.0, 0.0, layout.row_bottom(k)))));
    table.extend((0..=columns).map(|k| {
        // The last boundary is the first (2π is column 0's start).
        let theta = (k % columns) as f64 * layout.column_angle();
        GpuPanelPlace {
            cell: [0; 4],
            offset: [theta.cos() as f32, theta.sin() as f32, 0.0, 0.0],
        }
    }));
    let params = GpuPanelParams {
        count: layout.count() as u32,
        legs: layout.legs() as u32,
        rows: rows as u32,
        columns: columns as u32,
        row_height: layout.row_height() as f32,
        angle: layout.column_angle() as f32,
        on: 1,
        pad: 0,
    };
    (params, table)
}

gpu_struct! {
    /// `StructureLoad` of `structure.wgsl`: the structure's load on one particle and its
    /// contacts (32 bytes). The particle's share of the load on the structure is minus this
    /// (`sum_structure_chunks`), so it is not stored.
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuStructureLoad as "StructureLoad" {
        /// Force [N].
        pub force: [f32; 3],
        /// Structure contacts [-].
        pub contacts: u32,
        /// Torque [N·m].
        pub torque: [f32; 3],
        /// Contacts that found no history slot (low 16 bits) and no panel entry (high 16 bits),
        /// each at most 0xffff [-].
        pub overflows: u32,
    }
}
const _: () = assert!(std::mem::size_of::<GpuStructureLoad>() == 32);

gpu_struct! {
    /// `StructurePart` of `structure.wgsl`: one chunk's (or the whole step's) share of the load
    /// on the structure, and what crushing removed in the step (80 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuStructurePart as "StructurePart" {
        /// Ice force on the structure [N] (w unused).
        pub force: [f32; 4],
        /// Its moment about the reference point [N·m] (w unused).
        pub moment: [f32; 4],
        /// (contacts, contacts that found no history slot, contacts that found no panel entry,
        /// contacts held at the crushing limit) [-].
        pub count: [u32; 4],
        /// Ice force carried by the contacts held at the crushing limit [N] (xyz); w: sphere
        /// volume crushed away [m³].
        pub crushing: [f32; 4],
        /// Sphere volume the particles removed took with them [m³].
        pub removed_volume: f32,
        /// Particles removed [-].
        pub removed: u32,
        /// Padding to 16 bytes.
        pub pad: [u32; 2],
    }
}
const _: () = assert!(std::mem::size_of::<GpuStructurePart>() == 80);

/// A [`TriMesh`] and its [`MeshGrid`] on the device, in the mesh's own frame.
pub struct GpuMesh {
    /// [`GpuTriangle`] per triangle.
    pub triangles: wgpu::Buffer,
    /// `(lo, hi, 0, 0)` vertex ids per edge, `vec4<u32>`.
    pub edges: wgpu::Buffer,
    /// [`GpuVertex`] per vertex.
    pub vertices: wgpu::Buffer,
    /// The grid's and the adjacency's CSR lists, one `u32` buffer ([`GpuMeshHeader`] says
    /// where each starts).
    pub index: wgpu::Buffer,
    /// The header the kernels read from the uniform.
    pub header: GpuMeshHeader,
}

impl GpuMesh {
    /// Uploads `mesh` and `grid` (built for that mesh, e.g. as `Simulation::new` builds it)
    /// with positions in cells of `l` [m] (the particles' [`position::cell_size`]).
    ///
    /// # Panics
    ///
    /// If `grid` was built for a mesh of other sizes, or the lists exceed 2³² entries.
    pub fn new(gpu: &Gpu, mesh: &TriMesh, grid: &MeshGrid, l: f64) -> Result<GpuMesh, GpuError> {
        let a = grid.arrays();
        let (nt, ne, nv) = (mesh.triangles.len(), mesh.edges.len(), mesh.vertices.len());
        assert!(
            a.edge_tri_start.len() == ne + 1
                && a.vertex_edge_start.len() == nv + 1
                && a.edge_tris.len() == 3 * nt,
            "the mesh grid was built for another mesh"
        );
        let triangles: Vec<GpuTriangle> = (0..nt)
            .map(|t| {
                let [v0, v1, v2] = mesh.triangles[t];
                let [e0, e1, e2] = mesh.triangle_edges[t];
                let n = mesh.normals[t];
                GpuTriangle {
                    v: [v0, v1, v2, 0],
                    e: [e0, e1, e2, 0],
                    normal: [n.x as f32, n.y as f32, n.z as f32, 0.0],
                }
            })
            .collect();
        let edges: Vec<[u32; 4]> = mesh.edges.iter().map(|&[lo, hi]| [lo, hi, 0, 0]).collect();
        let vertices: Vec<GpuVertex> = mesh
            .vertices
            .iter()
            .map(|&p| {
                let (cell, offset) = position::split(p, l);
                GpuVertex { cell, offset }
            })
            .collect();
        let lists = [
            a.cell_start,
            a.cell_items,
            a.edge_tri_start,
            a.edge_tris,
            a.vertex_edge_start,
            a.vertex_edges,
        ];
        let mut at = [0u32; 6];
        let mut index = Vec::with_capacity(lists.iter().map(|s| s.len()).sum());
        for (k, list) in lists.iter().enumerate() {
            at[k] = u32::try_from(index.len()).expect("mesh lists past 2³² entries");
            index.extend_from_slice(list);
        }
        u32::try_from(index.len()).expect("mesh lists past 2³² entries");
        let (origin_cell, origin_offset) = position::split(a.origin, l);
        let header = GpuMeshHeader {
            origin_cell,
            origin_offset,
            dims: [a.dims[0] as u32, a.dims[1] as u32, a.dims[2] as u32, 0],
            cell_size: grid.cell_size() as f32,
            triangles: nt as u32,
            edges: ne as u32,
            vertices: nv as u32,
            cell_start_at: at[0],
            cell_items_at: at[1],
            edge_tri_start_at: at[2],
            edge_tris_at: at[3],
            vertex_edge_start_at: at[4],
            vertex_edges_at: at[5],
            pad: [0; 2],
        };
        Ok(GpuMesh {
            triangles: kernel::storage(gpu, "mesh triangles", &triangles)?,
            edges: kernel::storage(gpu, "mesh edges", &edges)?,
            vertices: kernel::storage(gpu, "mesh vertices", &vertices)?,
            index: kernel::storage(gpu, "mesh index", &index)?,
            header,
        })
    }
}

/// The panel parameters, their tables in cells of `l` [m] and the leg of each of the mesh's
/// `vertices`, as the stage binds them; without panels, one empty element each (a binding
/// holds at least one, 32 bytes for a place) and `on` = 0.
fn panel_inputs(
    panels: Option<StructurePanels<'_>>,
    vertices: u32,
    l: f64,
) -> (GpuPanelParams, Vec<GpuPanelPlace>, Vec<u32>) {
    match panels {
        Some(p) => {
            let (params, table) = panel_tables(p.layout, l);
            let legs: Vec<u32> = (0..vertices as usize)
                .map(|v| p.leg_of_vertex.get(v).copied().unwrap_or(0))
                .collect();
            (params, table, legs)
        }
        None => (
            GpuPanelParams::zeroed(),
            vec![GpuPanelPlace::zeroed()],
            vec![0],
        ),
    }
}

/// The entry of each of the `n` particles (n + 1 words) and the entries in use when the
/// stage starts: with [`Entries::All`], entry i for particle i (their particles written
/// into the pool's `entry_particle`); with [`Entries::Room`], none.
fn initial_entries(gpu: &Gpu, pool: &Pool, n: u32, entries: Entries) -> (Vec<u32>, u32) {
    match entries {
        Entries::All => {
            let ids: Vec<u32> = (0..n).collect();
            gpu.queue
                .write_buffer(&pool.entry_particle, 0, bytemuck::cast_slice(&ids));
            let mut entry = ids;
            entry.push(n);
            (entry, n)
        }
        Entries::Room(_) => (vec![NO_ENTRY; n as usize + 1], 0),
    }
}

/// The particle columns the stage reads (those of [`crate::state::DeviceState`]).
#[derive(Clone, Copy)]
pub struct ParticleColumns<'a> {
    /// Position cells, `vec4<i32>`.
    pub cell: &'a wgpu::Buffer,
    /// Offsets [m], `vec4<f32>`, w: radius [m].
    pub offset: &'a wgpu::Buffer,
    /// Velocities v(t) [m/s], `vec4<f32>`, w: mass [kg].
    pub velocity: &'a wgpu::Buffer,
    /// Angular velocities ω(t) [rad/s], `vec4<f32>`.
    pub omega: &'a wgpu::Buffer,
    /// The engine's status words (`state::status`): the stage waits while word
    /// `status::OVERFLOW` is set.
    pub status: &'a wgpu::Buffer,
}

gpu_struct! {
    /// `WallMeta` of `structure.wgsl`: the entry list's bookkeeping (64 bytes).
    #[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
    pub struct GpuWallMeta as "WallMeta" {
        /// 1 while a step builds the list [-].
        pub building: u32,
        /// Entries in use [-].
        pub count: u32,
        /// Entries in use before the step's build [-].
        pub old_count: u32,
        /// 1: build at the next step whatever has moved [-].
        pub force: u32,
        /// Pair-list builds at the last entry build [-].
        pub seen_rebuilds: u32,
        /// Entries the last build wanted, when they did not fit [-].
        pub needed: u32,
        /// Padding.
        pub pad: [u32; 2],
        /// The structure's displacement at the last build: position cell.
        pub build_cell: [i32; 4],
        /// The structure's displacement at the last build: offset [m].
        pub build_offset: [f32; 4],
    }
}
const _: () = assert!(std::mem::size_of::<GpuWallMeta>() == 64);

/// A particle without an entry (`NO_ENTRY` of `structure.wgsl`).
pub const NO_ENTRY: u32 = u32::MAX;

/// Which particles hold entries (history slots and a load) when the stage starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entries {
    /// Every particle, entry i for particle i, and no build ever runs (tests that drive the
    /// stage alone with [`StructureStage::run`]).
    All,
    /// None yet, with room for this many: the engine's builds fill them
    /// ([`StructureStage::record_build`]).
    Room(u32),
}

/// The entry list's buffers, sized by its capacity.
struct Pool {
    capacity: u32,
    entry_particle: wgpu::Buffer,
    wall_slot: wgpu::Buffer,
    wall_spring: wgpu::Buffer,
    load: wgpu::Buffer,
    old_particle: wgpu::Buffer,
    old_slot: wgpu::Buffer,
    old_spring: wgpu::Buffer,
    chunk: wgpu::Buffer,
    panel_entry: wgpu::Buffer,
    crush: wgpu::Buffer,
}

impl Pool {
    fn new(gpu: &Gpu, capacity: u32, panels: bool, crushing: bool) -> Result<Pool, GpuError> {
        let c = capacity as usize;
        Ok(Pool {
            capacity,
            entry_particle: kernel::zeroed::<u32>(gpu, "entry_particle", c)?,
            wall_slot: kernel::storage(gpu, "wall_slot", &vec![[NO_FEATURE; WALL_SLOTS]; c])?,
            wall_spring: kernel::zeroed::<[f32; 3]>(gpu, "wall_spring", c * WALL_SLOTS)?,
            load: kernel::zeroed::<GpuStructureLoad>(gpu, "structure_load", c)?,
            old_particle: kernel::zeroed::<u32>(gpu, "old_particle", c)?,
            old_slot: kernel::zeroed::<[u32; 4]>(gpu, "old_slot", c)?,
            old_spring: kernel::zeroed::<[f32; 3]>(gpu, "old_spring", c * WALL_SLOTS)?,
            chunk: kernel::zeroed::<GpuStructurePart>(gpu, "structure_chunk", c.div_ceil(CHUNK))?,
            panel_entry: kernel::zeroed::<GpuPanelEntry>(
                gpu,
                "structure_panel",
                if panels { c * PANEL_SLOTS } else { 0 },
            )?,
            crush: kernel::zeroed::<GpuCrushEntry>(
                gpu,
                "crush_entry",
                if crushing { c } else { 0 },
            )?,
        })
    }
}

/// The stage's kernels, compiled once (an enlarged list binds them again).
struct StructureKernels {
    contacts: Kernel,
    chunks: Kernel,
    sum: Kernel,
    decide: Kernel,
    save: Kernel,
    flag: Kernel,
    assign: Kernel,
    scan: ScanKernels,
}

/// The bind groups of the kernels (in the order of [`StructureKernels`]).
struct StructureGroups {
    contacts: wgpu::BindGroup,
    chunks: wgpu::BindGroup,
    sum: wgpu::BindGroup,
    decide: wgpu::BindGroup,
    save: wgpu::BindGroup,
    flag: wgpu::BindGroup,
    assign: wgpu::BindGroup,
}

/// One dispatch of an entry build: a kernel (save, flag, assign), or a pass of the scan.
#[derive(Clone, Copy)]
enum BuildStep {
    Save,
    Flag,
    Scan((usize, bool, u32)),
    Assign,
}

/// The stage: the mesh, the entry list (history slots, loads) and the sums.
pub struct StructureStage {
    /// The mesh on the device.
    pub mesh: GpuMesh,
    /// The uniform ([`GpuStructureParams`]).
    pub params_buffer: wgpu::Buffer,
    /// The uniform's contents as last written.
    pub params: GpuStructureParams,
    /// The list's bookkeeping ([`GpuWallMeta`]).
    pub meta: wgpu::Buffer,
    /// The entry of each particle ([`NO_ENTRY`]: none), `u32`, n + 1 words.
    pub wall_entry: wgpu::Buffer,
    wall_keep: wgpu::Buffer,
    pool: Pool,
    /// [`GpuStructurePart`]: the load on the structure this step.
    pub total: wgpu::Buffer,
    /// [`GpuPose`]: the structure's pose over the coming step.
    pub pose: wgpu::Buffer,
    /// [`GpuPanelPlace`] tables of the panel layout ([`GpuPanelParams`]).
    pub panel_place: wgpu::Buffer,
    /// The leg of each mesh vertex, `u32`.
    pub leg_of_vertex: wgpu::Buffer,
    columns: [wgpu::Buffer; 6],
    kernels: StructureKernels,
    groups: StructureGroups,
    scan: Scan,
    plan: Vec<BuildStep>,
    full_args: wgpu::Buffer,
    build_args: wgpu::Buffer,
}

impl StructureStage {
    /// The stage for `n` particles in `columns` (positions in cells of `l` [m], Verlet skin
    /// `skin` [m]) against `mesh`, with the particle–structure part of `law`, time step `dt`
    /// [s], the pose `pose`, `entries` to start with and, if given, `panels` (each contact
    /// credited to its panel, module docs); the history slots start empty.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Gpu,
        mesh: GpuMesh,
        columns: ParticleColumns<'_>,
        n: u32,
        law: &ContactLaw,
        (dt, l, skin): (f64, f64, f64),
        pose: GpuPose,
        entries: Entries,
        panels: Option<StructurePanels<'_>>,
    ) -> Result<StructureStage, GpuError> {
        let (panel_params, table, legs) = panel_inputs(panels, mesh.header.vertices, l);
        let capacity = match entries {
            Entries::All => n,
            Entries::Room(c) => c,
        }
        .max(1);
        let pool = Pool::new(gpu, capacity, panel_params.on != 0, false)?;
        let nu = n as usize;
        let (entry, count) = initial_entries(gpu, &pool, n, entries);
        let wall_entry = kernel::storage(gpu, "wall_entry", &entry)?;
        let wall_keep = kernel::zeroed::<u32>(gpu, "wall_keep", nu)?;
        let meta = kernel::storage(
            gpu,
            "wall meta",
            &[GpuWallMeta {
                count,
                force: (entries != Entries::All) as u32,
                ..GpuWallMeta::zeroed()
            }],
        )?;
        let scan_kernels = ScanKernels::new(gpu);
        let scan = Scan::new(gpu, &scan_kernels, &wall_keep, &wall_entry, n, &meta)?;
        let mut plan = vec![BuildStep::Save, BuildStep::Flag];
        plan.extend(scan.dispatches().into_iter().map(BuildStep::Scan));
        plan.push(BuildStep::Assign);
        let params = GpuStructureParams {
            mesh: mesh.header,
            law: law.into(),
            dt: dt as f32,
            l: l as f32,
            n,
            capacity,
            panels: panel_params,
            skin: skin as f32,
            dispatches: plan.len() as u32,
            rolling_friction: law.rolling_friction as f32,
            pad: 0,
            crushing: GpuCrushingParams::zeroed(),
        };
        let params_buffer = kernel::uniform(gpu, "structure params", &params);
        let full_args = kernel::storage(gpu, "wall build sizes", &full_args(&plan, n, capacity))?;
        let build_args = kernel::indirect_args(gpu, "wall build args", plan.len());
        let pose = kernel::storage(gpu, "structure pose", &[pose])?;
        let total = kernel::zeroed::<GpuStructurePart>(gpu, "structure_total", 1)?;
        let panel_place = kernel::storage(gpu, "panel_place", &table)?;
        let leg_of_vertex = kernel::storage(gpu, "leg_of_vertex", &legs)?;
        let k = |entry: &str| Kernel::auto(gpu, "structure", WGSL, entry);
        let kernels = StructureKernels {
            contacts: k("compute_structure"),
            chunks: k("sum_structure_chunks"),
            sum: k("sum_structure_total"),
            decide: k("decide_wall"),
            save: k("save_wall"),
            flag: k("flag_wall"),
            assign: k("assign_wall"),
            scan: scan_kernels,
        };
        let columns = [
            columns.cell.clone(),
            columns.offset.clone(),
            columns.velocity.clone(),
            columns.omega.clone(),
            columns.status.clone(),
            // The remaining volumes, until set_crushing binds the engine's.
            kernel::zeroed::<f32>(gpu, "remaining", 0)?,
        ];
        let mut stage = StructureStage {
            mesh,
            params_buffer,
            params,
            meta,
            wall_entry,
            wall_keep,
            pool,
            total,
            pose,
            panel_place,
            leg_of_vertex,
            columns,
            groups: empty_groups(gpu),
            kernels,
            scan,
            plan,
            full_args,
            build_args,
        };
        stage.groups = stage.bind(gpu);
        Ok(stage)
    }

    fn bind(&self, gpu: &Gpu) -> StructureGroups {
        let [cell, offset, velocity, omega, status, remaining] = &self.columns;
        let (m, p, k) = (&self.mesh, &self.pool, &self.kernels);
        let buffers: [(u32, &wgpu::Buffer); 31] = [
            (0, &self.params_buffer),
            (1, &m.triangles),
            (2, &m.edges),
            (3, &m.vertices),
            (4, &m.index),
            (5, cell),
            (6, offset),
            (7, velocity),
            (8, omega),
            (9, &p.wall_slot),
            (10, &p.wall_spring),
            (11, &p.load),
            (13, &p.chunk),
            (14, &self.total),
            (15, status),
            (16, &self.pose),
            (17, &self.panel_place),
            (18, &self.leg_of_vertex),
            (19, &p.panel_entry),
            (20, status),
            (21, &self.meta),
            (22, &self.wall_entry),
            (23, &self.wall_keep),
            (24, &p.entry_particle),
            (25, &p.old_particle),
            (26, &p.old_slot),
            (27, &p.old_spring),
            (28, &self.full_args),
            (29, &self.build_args),
            (30, remaining),
            (31, &p.crush),
        ];
        let group = |kernel: &Kernel, uses: &[u32]| kernel.bind_used(gpu, &buffers, uses);
        StructureGroups {
            contacts: group(
                &k.contacts,
                &[
                    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 15, 16, 17, 18, 19, 21, 24, 30, 31,
                ],
            ),
            chunks: group(&k.chunks, &[0, 5, 6, 11, 13, 16, 24, 31]),
            sum: group(&k.sum, &[0, 13, 14]),
            decide: group(&k.decide, &[0, 16, 20, 21, 28, 29]),
            save: group(&k.save, &[9, 10, 21, 24, 25, 26, 27]),
            flag: group(&k.flag, &[0, 5, 6, 16, 21, 22, 23, 26]),
            assign: group(&k.assign, &[0, 9, 10, 20, 21, 22, 23, 24, 25, 26, 27]),
        }
    }

    /// Entries the list holds at most [-].
    pub fn capacity(&self) -> u32 {
        self.pool.capacity
    }

    /// [`GpuStructureLoad`] per entry: the structure's load on its particle this step.
    pub fn load(&self) -> &wgpu::Buffer {
        &self.pool.load
    }

    /// The [`WALL_SLOTS`] features of each entry's history, `vec4<u32>` ([`NO_FEATURE`]:
    /// empty).
    pub fn wall_slot(&self) -> &wgpu::Buffer {
        &self.pool.wall_slot
    }

    /// The tangential spring of each slot [m], three `f32`, [`WALL_SLOTS`] per entry.
    pub fn wall_spring(&self) -> &wgpu::Buffer {
        &self.pool.wall_spring
    }

    /// The particle of each entry, `u32`, ascending.
    pub fn entry_particle(&self) -> &wgpu::Buffer {
        &self.pool.entry_particle
    }

    /// [`PANEL_SLOTS`] [`GpuPanelEntry`] per entry, written for entries with contacts when
    /// the stage has panels (see [`crate::stages::panels`]); 16 bytes without.
    pub fn panel_entry(&self) -> &wgpu::Buffer {
        &self.pool.panel_entry
    }

    /// [`GpuCrushEntry`] per entry: what its particle's contacts crushed this step, written
    /// for every entry in use with the crushing contact (one element's size without).
    pub fn crush_entry(&self) -> &wgpu::Buffer {
        &self.pool.crush
    }

    /// Turns the crushing contact on with `law` (SPEC §2.4b), the particles' remaining
    /// volume fractions in `remaining` (`f32` per particle, which the engine's `integrate`
    /// writes): the caps act and the crush entries are written from the next step.
    pub fn set_crushing(
        &mut self,
        gpu: &Gpu,
        law: GpuCrushingParams,
        remaining: &wgpu::Buffer,
    ) -> Result<(), GpuError> {
        self.params.crushing = law;
        self.columns[5] = remaining.clone();
        self.pool.crush = kernel::zeroed::<GpuCrushEntry>(
            gpu,
            "crush_entry",
            if law.on != 0 {
                self.pool.capacity as usize
            } else {
                0
            },
        )?;
        gpu.queue
            .write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
        self.groups = self.bind(gpu);
        Ok(())
    }

    /// The buffers of the stage, for the engine's memory count.
    pub fn buffers(&self) -> Vec<&wgpu::Buffer> {
        let p = &self.pool;
        let m = &self.mesh;
        vec![
            &self.meta,
            &self.wall_entry,
            &self.wall_keep,
            &p.entry_particle,
            &p.wall_slot,
            &p.wall_spring,
            &p.load,
            &p.old_particle,
            &p.old_slot,
            &p.old_spring,
            &p.chunk,
            &p.panel_entry,
            &p.crush,
            &self.total,
            &self.pose,
            &self.panel_place,
            &self.leg_of_vertex,
            &m.triangles,
            &m.edges,
            &m.vertices,
            &m.index,
        ]
    }

    /// Puts entries on the list: `particles` (ascending) with their slots and springs (one
    /// entry each), the others none; the next step builds the list again from them. The
    /// list is enlarged first when they do not fit (returns whether it was).
    pub fn set_entries(
        &mut self,
        gpu: &Gpu,
        particles: &[u32],
        slots: &[[u32; 4]],
        springs: &[[f32; 3]],
    ) -> Result<bool, GpuError> {
        let k = particles.len() as u32;
        let grow = k > self.pool.capacity;
        if grow {
            self.resize(gpu, k.saturating_mul(2))?;
        }
        let n = self.params.n as usize;
        let mut entry = vec![NO_ENTRY; n + 1];
        for (e, &i) in particles.iter().enumerate() {
            entry[i as usize] = e as u32;
        }
        entry[n] = k;
        let q = &gpu.queue;
        q.write_buffer(&self.wall_entry, 0, bytemuck::cast_slice(&entry));
        if k > 0 {
            q.write_buffer(
                &self.pool.entry_particle,
                0,
                bytemuck::cast_slice(particles),
            );
            q.write_buffer(&self.pool.wall_slot, 0, bytemuck::cast_slice(slots));
            q.write_buffer(&self.pool.wall_spring, 0, bytemuck::cast_slice(springs));
        }
        let meta = GpuWallMeta {
            count: k,
            force: 1,
            ..GpuWallMeta::zeroed()
        };
        q.write_buffer(&self.meta, 0, bytemuck::bytes_of(&meta));
        Ok(grow)
    }

    /// The entries in use: each one's particle, slots and springs (checkpoints, the host's
    /// enlargement).
    #[allow(clippy::type_complexity)]
    pub fn entries(&self, gpu: &Gpu) -> Result<(Vec<u32>, Vec<[u32; 4]>, Vec<[f32; 3]>), GpuError> {
        let meta = kernel::read::<GpuWallMeta>(gpu, &self.meta, 1)?[0];
        let k = meta.count.min(self.pool.capacity) as usize;
        Ok((
            kernel::read::<u32>(gpu, &self.pool.entry_particle, k)?,
            kernel::read::<[u32; 4]>(gpu, &self.pool.wall_slot, k)?,
            kernel::read::<[f32; 3]>(gpu, &self.pool.wall_spring, WALL_SLOTS * k)?,
        ))
    }

    /// Entries in use [-].
    pub fn entries_in_use(&self, gpu: &Gpu) -> Result<u32, GpuError> {
        Ok(kernel::read::<GpuWallMeta>(gpu, &self.meta, 1)?[0].count)
    }

    /// The entries a build that overflowed the list wanted, else `None`.
    pub fn overflowed(&self, gpu: &Gpu) -> Result<Option<u32>, GpuError> {
        let meta = kernel::read::<GpuWallMeta>(gpu, &self.meta, 1)?[0];
        Ok((meta.needed > self.pool.capacity).then_some(meta.needed))
    }

    /// After a build that overflowed: a list of room for twice the entries it wanted,
    /// holding the list saved at the start of that build, built again at the next step.
    pub fn enlarge(&mut self, gpu: &Gpu, needed: u32) -> Result<(), GpuError> {
        let meta = kernel::read::<GpuWallMeta>(gpu, &self.meta, 1)?[0];
        let k = meta.old_count as usize;
        let particles = kernel::read::<u32>(gpu, &self.pool.old_particle, k)?;
        let slots = kernel::read::<[u32; 4]>(gpu, &self.pool.old_slot, k)?;
        let springs = kernel::read::<[f32; 3]>(gpu, &self.pool.old_spring, WALL_SLOTS * k)?;
        let capacity = needed
            .saturating_mul(2)
            .max(self.pool.capacity.saturating_mul(2));
        self.resize(gpu, capacity)?;
        self.set_entries(gpu, &particles, &slots, &springs)?;
        Ok(())
    }

    /// New, empty list buffers of `capacity` entries, bound to the kernels.
    fn resize(&mut self, gpu: &Gpu, capacity: u32) -> Result<(), GpuError> {
        self.pool = Pool::new(
            gpu,
            capacity,
            self.params.panels.on != 0,
            self.params.crushing.on != 0,
        )?;
        self.params.capacity = capacity;
        gpu.queue
            .write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
        let full = full_args(&self.plan, self.params.n, capacity);
        gpu.queue
            .write_buffer(&self.full_args, 0, bytemuck::cast_slice(&full));
        self.groups = self.bind(gpu);
        Ok(())
    }

    /// Sets the structure's pose for the coming step.
    pub fn set_pose(&mut self, gpu: &Gpu, pose: GpuPose) {
        gpu.queue
            .write_buffer(&self.pose, 0, bytemuck::bytes_of(&pose));
    }

    /// Records the entry list's build, for the start of a step after the pair list's: the
    /// decision, then the build's dispatches with the counts it wrote (none without a build).
    pub fn record_build(&self, pass: &mut wgpu::ComputePass<'_>) {
        let (k, g) = (&self.kernels, &self.groups);
        k.decide.dispatch_one(pass, &g.decide);
        for (at, step) in self.plan.iter().enumerate() {
            let offset = 12 * at as u64;
            let args = &self.build_args;
            match *step {
                BuildStep::Save => k.save.dispatch_indirect(pass, &g.save, args, offset),
                BuildStep::Flag => k.flag.dispatch_indirect(pass, &g.flag, args, offset),
                BuildStep::Scan(d) => self.scan.record_indirect(&k.scan, pass, d, args, offset),
                BuildStep::Assign => k.assign.dispatch_indirect(pass, &g.assign, args, offset),
            }
        }
    }

    /// Records the stage: the contacts of every entry, then the sums.
    pub fn record(&self, pass: &mut wgpu::ComputePass<'_>) {
        let c = self.pool.capacity;
        let (k, g) = (&self.kernels, &self.groups);
        k.contacts.dispatch(pass, &g.contacts, c);
        k.chunks.dispatch(pass, &g.chunks, c.div_ceil(CHUNK as u32));
        k.sum.dispatch_one(pass, &g.sum);
    }

    /// Runs the stage now (tests, one-off passes).
    pub fn run(&self, gpu: &Gpu) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("structure"),
                timestamp_writes: None,
            });
            self.record(&mut pass);
        }
        gpu.queue.submit([encoder.finish()]);
    }
}

/// Particles at `positions` [m] whose centre lies within 2·`skin` [m] of `grid`'s box, the
/// structure at rest: those the first entry build keeps (`near_structure` of
/// `structure.wgsl`, in f64), to size the list.
pub fn near_structure_count(
    grid: &MeshGrid,
    positions: impl Iterator<Item = DVec3>,
    skin: f64,
) -> usize {
    let a = grid.arrays();
    let m = DVec3::splat(2.0 * skin);
    let lo = a.origin - m;
    let size = DVec3::new(a.dims[0] as f64, a.dims[1] as f64, a.dims[2] as f64) * grid.cell_size();
    let hi = a.origin + size + m;
    positions
        .filter(|x| x.cmpge(lo).all() && x.cmplt(hi).all())
        .count()
}

/// The workgroup grids of an entry build's dispatches for `n` particles and `capacity`
/// entries.
fn full_args(plan: &[BuildStep], n: u32, capacity: u32) -> Vec<[u32; 4]> {
    let groups = |items: u32| items.div_ceil(kernel::WORKGROUP);
    plan.iter()
        .map(|step| {
            let g = match *step {
                BuildStep::Save => groups(capacity),
                BuildStep::Flag | BuildStep::Assign => groups(n),
                BuildStep::Scan(d) => d.2,
            };
            let (x, y) = kernel::groups_grid(g);
            [x, y, 1, 0]
        })
        .collect()
}

/// Placeholder groups for the moment between making the stage and binding it.
fn empty_groups(gpu: &Gpu) -> StructureGroups {
    let layout = gpu
        .device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[],
        });
    let g = || {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &layout,
            entries: &[],
        })
    };
    StructureGroups {
        contacts: g(),
        chunks: g(),
        sum: g(),
        decide: g(),
        save: g(),
        flag: g(),
        assign: g(),
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: the host's constants are the WGSL's.
    use super::*;

    #[test]
    fn constants_match_the_wgsl() {
        assert!(WGSL.contains(&format!("const WALL_SLOTS: u32 = {WALL_SLOTS}u;")));
        assert!(WGSL.contains("const NO_FEATURE: u32 = 0xffffffffu;"));
        assert!(WGSL.contains(&format!("const STRUCTURE_CHUNK: u32 = {CHUNK}u;")));
        assert!(WGSL.contains(&format!("const PANEL_SLOTS: u32 = {PANEL_SLOTS}u;")));
        assert!(WGSL.contains("const NO_PANEL: u32 = 0xffffffffu;"));
    }
}
