//! Stage `structure` on the GPU (`structure.wgsl`, whose header explains how the CPU's
//! sort-and-dedupe of raw contacts becomes a decision each candidate triangle takes alone):
//! sphere–mesh contacts with [`WALL_SLOTS`] history slots per particle, their load on the
//! particles, and each particle's share of the load on the structure, summed in a fixed
//! order (chunks of [`CHUNK`] particles, then the chunks) without float atomics. The twin of
//! `icedem/src/engine/mesh_grid.rs` and `icedem/src/engine/simulation/structure.rs`, with the
//! panel of each contact (`icedem/src/engine/panels.rs`, "Panels" below; the per-panel sums
//! are [`crate::stages::panels`]). The structure's pose (displacement and velocity) is a
//! storage buffer ([`StructureStage::pose`]): the engine's `motion` stage moves it after
//! every step, on the device; tests set it with [`StructureStage::set_pose`].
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
//! outside every panel, into [`PANEL_SLOTS`] (panel, summed force) entries per particle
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
use crate::kernel::{self, Kernel};
use crate::position;
use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use icedem::build::mesh::TriMesh;
use icedem::build::ContactLaw;
use icedem::engine::mesh_grid::MeshGrid;
use icedem::engine::panels::PanelLayout;
use icedem::physics::contact::damping_ratio;

/// The WGSL source of the stage (after position.wgsl, contact.wgsl and triangle.wgsl:
/// [`source`]).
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

/// The full source of the stage's kernels: the position scheme, the contact law, the
/// triangle geometry and the stage.
pub fn source() -> String {
    [
        crate::POSITION_WGSL,
        crate::physics::contact::WGSL,
        crate::physics::triangle::WGSL,
        WGSL,
    ]
    .join("\n")
}

/// `MeshTriangle` of `structure.wgsl` (48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    /// Vertex ids, counter-clockwise seen from outside (w unused).
    pub v: [u32; 4],
    /// Edge ids of the sides v0v1, v1v2, v2v0 (w unused).
    pub e: [u32; 4],
    /// Unit outward normal [-] (w unused).
    pub normal: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuTriangle>() == 48);

/// `MeshVertex` of `structure.wgsl`: a vertex as a position cell and an offset [m] (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuVertex {
    /// Position cell (w unused).
    pub cell: [i32; 4],
    /// Offset in the cell [m] (w unused).
    pub offset: [f32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuVertex>() == 32);

/// `MeshHeader` of `structure.wgsl`: the grid and where its lists lie in the index buffer
/// (96 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuMeshHeader {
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
const _: () = assert!(std::mem::size_of::<GpuMeshHeader>() == 96);

/// `StructurePose` of `structure.wgsl`: the structure's pose over a step (80 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuPose {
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

/// `WallLaw` of `structure.wgsl`: the particle–structure part of a [`ContactLaw`]
/// (16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuWallLaw {
    /// Elastic modulus E [Pa].
    pub youngs_modulus: f32,
    /// ζn of the particle–structure restitution, SPEC (6) [-].
    pub zeta: f32,
    /// Ks/Kn [-].
    pub stiffness_ratio: f32,
    /// Particle–structure friction μ [-].
    pub friction: f32,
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

/// `PanelParams` of `structure.wgsl`: the panel layout, and where its tables lie in
/// [`StructureStage::panel_place`] (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuPanelParams {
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
const _: () = assert!(std::mem::size_of::<GpuPanelParams>() == 32);

impl GpuPanelParams {
    /// The id the force outside every panel is credited to (the panel count) [-].
    pub fn uncovered(&self) -> u32 {
        self.count
    }
}

/// `StructureParams` of `structure.wgsl`, the stage's uniform (160 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuStructureParams {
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
    /// Padding to 16 bytes.
    pub pad: u32,
    /// The panels (`on` = 0 without).
    pub panels: GpuPanelParams,
}
const _: () = assert!(std::mem::size_of::<GpuStructureParams>() == 160);

/// `PanelEntry` of `structure.wgsl`: force on the structure [N] credited to `panel` by one
/// particle this step (16 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuPanelEntry {
    /// Force on the structure [N].
    pub force: [f32; 3],
    /// Panel id, [`GpuPanelParams::uncovered`] outside every panel, [`NO_PANEL`]: empty.
    pub panel: u32,
}
const _: () = assert!(std::mem::size_of::<GpuPanelEntry>() == 16);

/// `PanelPlace` of `structure.wgsl`: an axis or a row bottom as a position cell and an
/// offset [m], or a boundary direction [-] in `offset[0..2]` (32 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuPanelPlace {
    /// Position cell (w unused).
    pub cell: [i32; 4],
    /// Offset in the cell [m], or the direction (cos, sin) [-] (z, w unused).
    pub offset: [f32; 4],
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

/// `StructureLoad` of `structure.wgsl`: the structure's load on one particle and its
/// contacts (32 bytes). The particle's share of the load on the structure is minus this
/// (`sum_structure_chunks`), so it is not stored.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuStructureLoad {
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
const _: () = assert!(std::mem::size_of::<GpuStructureLoad>() == 32);

/// `StructurePart` of `structure.wgsl`: one particle's (or chunk's, or the whole step's)
/// share of the load on the structure (48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GpuStructurePart {
    /// Ice force on the structure [N] (w unused).
    pub force: [f32; 4],
    /// Its moment about the reference point [N·m] (w unused).
    pub moment: [f32; 4],
    /// (contacts, contacts that found no history slot, 0, 0) [-].
    pub count: [u32; 4],
}
const _: () = assert!(std::mem::size_of::<GpuStructurePart>() == 48);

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

/// The stage: the mesh, the history slots, the per-particle outputs and the sums.
pub struct StructureStage {
    /// The mesh on the device.
    pub mesh: GpuMesh,
    /// The uniform ([`GpuStructureParams`]).
    pub params_buffer: wgpu::Buffer,
    /// The uniform's contents as last written.
    pub params: GpuStructureParams,
    /// The [`WALL_SLOTS`] features of each particle's history, `vec4<u32>` ([`NO_FEATURE`]:
    /// empty).
    pub wall_slot: wgpu::Buffer,
    /// The tangential spring of each slot [m], three `f32`, [`WALL_SLOTS`] per particle.
    pub wall_spring: wgpu::Buffer,
    /// [`GpuStructureLoad`] per particle: the structure's load on it this step.
    pub load: wgpu::Buffer,
    /// [`GpuStructurePart`] per chunk of [`CHUNK`] particles.
    pub chunk: wgpu::Buffer,
    /// [`GpuStructurePart`]: the load on the structure this step.
    pub total: wgpu::Buffer,
    /// [`GpuPose`]: the structure's pose over the coming step.
    pub pose: wgpu::Buffer,
    /// [`PANEL_SLOTS`] [`GpuPanelEntry`] per particle, written for particles with contacts
    /// when the stage has panels (see [`crate::stages::panels`]); 16 bytes without.
    pub panel_entry: wgpu::Buffer,
    /// [`GpuPanelPlace`] tables of the panel layout ([`GpuPanelParams`]).
    pub panel_place: wgpu::Buffer,
    /// The leg of each mesh vertex, `u32`.
    pub leg_of_vertex: wgpu::Buffer,
    contacts: (Kernel, wgpu::BindGroup),
    chunks: (Kernel, wgpu::BindGroup),
    sum: (Kernel, wgpu::BindGroup),
}

impl StructureStage {
    /// The stage for `n` particles in `columns` (positions in cells of `l` [m]) against
    /// `mesh`, with the particle–structure part of `law`, time step `dt` [s], the pose
    /// `pose` and, if given, `panels` (each contact credited to its panel, module docs); the
    /// history slots start empty.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        gpu: &Gpu,
        mesh: GpuMesh,
        columns: ParticleColumns<'_>,
        n: u32,
        law: &ContactLaw,
        dt: f64,
        l: f64,
        pose: GpuPose,
        panels: Option<StructurePanels<'_>>,
    ) -> Result<StructureStage, GpuError> {
        let (panel_params, table, legs) = match panels {
            Some(p) => {
                let (params, table) = panel_tables(p.layout, l);
                let legs: Vec<u32> = (0..mesh.header.vertices as usize)
                    .map(|v| p.leg_of_vertex.get(v).copied().unwrap_or(0))
                    .collect();
                (params, table, legs)
            }
            // One element each: a binding holds at least one (32 bytes for a place).
            None => (
                GpuPanelParams::zeroed(),
                vec![GpuPanelPlace::zeroed()],
                vec![0],
            ),
        };
        let params = GpuStructureParams {
            mesh: mesh.header,
            law: law.into(),
            dt: dt as f32,
            l: l as f32,
            n,
            pad: 0,
            panels: panel_params,
        };
        let n = n as usize;
        let slots = vec![[NO_FEATURE; WALL_SLOTS]; n];
        let chunks = n.div_ceil(CHUNK);
        let params_buffer = kernel::uniform(gpu, "structure params", &params);
        let pose = kernel::storage(gpu, "structure pose", &[pose])?;
        let wall_slot = kernel::storage(gpu, "wall_slot", &slots)?;
        let wall_spring = kernel::zeroed::<[f32; 3]>(gpu, "wall_spring", n * WALL_SLOTS)?;
        let load = kernel::zeroed::<GpuStructureLoad>(gpu, "structure_load", n)?;
        let chunk = kernel::zeroed::<GpuStructurePart>(gpu, "structure_chunk", chunks)?;
        let total = kernel::zeroed::<GpuStructurePart>(gpu, "structure_total", 1)?;
        let entries = if panel_params.on != 0 {
            n * PANEL_SLOTS
        } else {
            0
        };
        let panel_entry = kernel::zeroed::<GpuPanelEntry>(gpu, "structure_panel", entries)?;
        let panel_place = kernel::storage(gpu, "panel_place", &table)?;
        let leg_of_vertex = kernel::storage(gpu, "leg_of_vertex", &legs)?;
        let src = source();
        let k = Kernel::auto(gpu, "structure", &src, "compute_structure");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params_buffer),
                (1, &mesh.triangles),
                (2, &mesh.edges),
                (3, &mesh.vertices),
                (4, &mesh.index),
                (5, columns.cell),
                (6, columns.offset),
                (7, columns.velocity),
                (8, columns.omega),
                (9, &wall_slot),
                (10, &wall_spring),
                (11, &load),
                (15, columns.status),
                (16, &pose),
                (17, &panel_place),
                (18, &leg_of_vertex),
                (19, &panel_entry),
            ],
        );
        let contacts = (k, g);
        let k = Kernel::auto(gpu, "structure", &src, "sum_structure_chunks");
        let g = k.bind_at(
            gpu,
            &[
                (0, &params_buffer),
                (5, columns.cell),
                (6, columns.offset),
                (11, &load),
                (13, &chunk),
                (16, &pose),
            ],
        );
        let chunks = (k, g);
        let k = Kernel::auto(gpu, "structure", &src, "sum_structure_total");
        let g = k.bind_at(gpu, &[(0, &params_buffer), (13, &chunk), (14, &total)]);
        let sum = (k, g);
        Ok(StructureStage {
            mesh,
            params_buffer,
            params,
            wall_slot,
            wall_spring,
            load,
            chunk,
            total,
            pose,
            panel_entry,
            panel_place,
            leg_of_vertex,
            contacts,
            chunks,
            sum,
        })
    }

    /// Sets the structure's pose for the coming step.
    pub fn set_pose(&mut self, gpu: &Gpu, pose: GpuPose) {
        gpu.queue
            .write_buffer(&self.pose, 0, bytemuck::bytes_of(&pose));
    }

    /// Records the stage: the contacts of every particle, then the sums.
    pub fn record(&self, pass: &mut wgpu::ComputePass<'_>) {
        let n = self.params.n;
        self.contacts.0.dispatch(pass, &self.contacts.1, n);
        self.chunks
            .0
            .dispatch(pass, &self.chunks.1, n.div_ceil(CHUNK as u32));
        self.sum.0.dispatch_one(pass, &self.sum.1);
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
