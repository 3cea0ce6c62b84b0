//! Rule pinned: the structure stage credits each contact's force on the structure to the
//! panel `PanelLayout::panel_of` gives its point (or to the uncovered id), in at most
//! `PANEL_SLOTS` entries per particle, and the panels stage sums those entries per panel in
//! a fixed order: on the towed-cone template (4 rows × 12 columns), every panel's force and
//! the uncovered force match the CPU engine's (`Simulation::panel_forces`,
//! `uncovered_force`) to f32 accuracy, step after step with the history the GPU carries
//! itself; the same with the cone built 1 km from the origin and towed 2.6 m further; and
//! the sums are the same on a second run.
//!
//! The CPU's panel crediting is private (`Simulation::structure_contacts`): `cpu_structure`
//! below mirrors it with the public `sphere_mesh_contacts`, the engine's own pure
//! `physics::wall_contact::wall_contacts` with `ContactLaw::wall`, `PanelLayout::panel_of`
//! and the model's `leg_of_vertex`, as `simulation/structure.rs` does (and as `parity_structure.rs` mirrors the rest),
//! and is pinned to the engine: every step the mirror's panel sums and uncovered force equal
//! the `Simulation`'s to 10⁻⁹ of Σ|F|.
//!
//! Tolerances (from f32 rounding, `structure.rs` "Precision" and "Panels"): a contact force
//! is good to (Kn + Ks)·εx + 10⁻⁵·Σ|F| with εx = 8·2⁻²⁴·D (D the longest mesh edge), as in
//! `parity_structure.rs`; a particle's entry for a panel to that times the contacts credited
//! to it. A panel sum of m entries to 2·2⁻²⁴·m·Σ|entry| against the same entries added in
//! f64 (the stage's own rounding), and against the CPU to that plus the entries' tolerances.
//!
//! Boundaries: the GPU decides a contact's row and column on planes formed to ~10⁻⁷ m, so a
//! contact point within that of a panel boundary may be credited to the neighbour. Each
//! CPU contact is probed: its candidate panels are `panel_of` at its point and at the point
//! moved by [`BOUNDARY_PROBE`] along ±x, ±y, ±z. A particle's GPU entries must equal the
//! CPU's for some choice of each contact's panel among its candidates (all choices are
//! tried, at most 256), and the panel sums are compared with the CPU's under the choices
//! the GPU made, so a boundary contact moves between its two panels only, never elsewhere.
//! On this cone a quarter of the meridian edges are column boundaries (48 facets, 30°
//! columns), so every edge contact there is such a case. Particles whose CPU contact set
//! is a near tie (`parity_structure.rs`'s probe: it changes when the centre moves 2·10⁻⁶ m)
//! or that reach more than `PANEL_SLOTS` panels are not compared one by one; their CPU and
//! GPU shares are added to the tolerance of the panels they touch, and few may be.

mod common;

use common::*;
use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::model::mesh::TriMesh;
use icedem::model::mesh_grid::{sphere_mesh_contacts, MeshContact, MeshGrid};
use icedem::model::panels::PanelLayout;
use icedem::model::{ContactLaw, Model, ParticleInit, StructureMotion};
use icedem::physics::wall_contact::{wall_contacts, WallHistory, WallPose, WallSphere};
use icedem::scenario::Panels;
use icedem::scenario::{parse, templates};
use icedem_gpu::kernel::{self, Kernel};
use icedem_gpu::position;
use icedem_gpu::stages::panels::PanelStage;
use icedem_gpu::stages::structure::{
    panel_tables, Entries, GpuMesh, GpuPanelEntry, GpuPose, GpuStructureLoad, GpuStructureParams,
    GpuStructurePart, ParticleColumns, StructurePanels, StructureStage, NO_FEATURE, NO_PANEL,
    PANEL_SLOTS, WALL_SLOTS,
};
use rand::Rng;
use std::collections::BTreeMap;

/// Radius of the test particles: the towed-cone sheet's [m].
const R: f64 = 0.0625;
/// f32 unit round-off, 2⁻²⁴ [-].
const U: f64 = 1.0 / 16_777_216.0;
/// How far a contact point is moved to probe whether it lies at a panel boundary [m]: ten
/// times the GPU's error in deciding it.
const BOUNDARY_PROBE: f64 = 2e-6;
/// Most choices of boundary contacts' panels tried for one particle [-].
const MAX_CHOICES: usize = 256;

// ---------------------------------------------------------------------------------------
// panel_of alone

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct PanelPoint {
    cell: [i32; 4],
    offset: [f32; 4],
    q: [f32; 4],
}

#[test]
fn panel_of_matches_the_cpu_on_four_legs_a_kilometre_away() {
    // Four legs 5 m apart about (1000.0371, −999.9817), 7 rows of 0.3 m from −1.05 m, 50°
    // asked for (7 columns of 51.4°, so no boundary at a right angle): random points within
    // 2 m of a leg's axis and 1.5 m of the rows, a fifth of them exactly on a row bottom or
    // a column boundary, some on an axis, and a leg number past the last; each the centre of
    // a sphere (cell and offset) plus the point relative to it, as the stage sees them.
    let Some(gpu) = gpu() else { return };
    let far = DVec3::new(1000.0371, -999.9817, 0.0);
    let axes: Vec<DVec3> = [(-2.5, -2.5), (2.5, -2.5), (-2.5, 2.5), (2.5, 2.5)]
        .iter()
        .map(|&(x, y)| far + DVec3::new(x, y, 0.0))
        .collect();
    let mesh = TriMesh::new(vec![far, far + DVec3::X, far + DVec3::Y], vec![[0, 1, 2]]).unwrap();
    let p = Panels {
        row_height: 0.3,
        rows: 7,
        bottom: -1.05,
        angle: 50f64.to_radians(),
    };
    let layout = PanelLayout::new(&p, &axes, &mesh, &[]);
    assert_eq!((layout.columns(), layout.count()), (7, 4 * 7 * 7));
    let l = position::cell_size(2.0 * R);
    let mut r = rng(41);
    let mut points = Vec::new();
    let mut cpu = Vec::new();
    while points.len() < 20_000 {
        let leg = r.random_range(0..=4usize);
        let axis = axes[leg.min(3)];
        let theta = match r.random_range(0..10) {
            0 => r.random_range(0..7) as f64 * layout.column_angle(),
            _ => r.random_range(0.0..std::f64::consts::TAU),
        };
        let rho = match r.random_range(0..50) {
            0 => 0.0,
            _ => r.random_range(0.0..2.0),
        };
        let z = match r.random_range(0..10) {
            0 => layout.row_bottom(r.random_range(0..=7)),
            _ => r.random_range(-2.5..1.6),
        };
        let point = axis + DVec3::new(rho * theta.cos(), rho * theta.sin(), z);
        // A centre up to one radius off, in cells and offsets; q the rest, in f32.
        let (cell, offset) = position::split(point + vec(&mut r, R), l);
        let q = v4(point - position::join(cell, offset, l), 0.0);
        // What the GPU is given, exactly, in f64.
        let given = position::join(cell, offset, l) + dv(q);
        points.push(PanelPoint {
            cell: [cell[0], cell[1], cell[2], leg as i32],
            offset,
            q,
        });
        cpu.push(candidates(
            &layout,
            &Share {
                point: given,
                leg: leg as u32,
                force: DVec3::ZERO,
            },
        ));
    }
    let (params, table) = panel_tables(&layout, l);
    let uniform = GpuStructureParams {
        l: l as f32,
        panels: params,
        ..bytemuck::Zeroable::zeroed()
    };
    let k = Kernel::auto(
        &gpu,
        "panel_points",
        &format!(
            "{}\n{}",
            icedem_gpu::stages::structure::WGSL,
            include_str!("kernels/panel_points.wgsl")
        ),
        "main",
    );
    let ub = kernel::uniform(&gpu, "params", &uniform);
    let tb = kernel::storage(&gpu, "panel_place", &table).unwrap();
    let inb = kernel::storage(&gpu, "points", &points).unwrap();
    let outb = kernel::zeroed::<u32>(&gpu, "panels", points.len()).unwrap();
    k.run(
        &gpu,
        &k.bind_at(&gpu, &[(0, &ub), (17, &tb), (20, &inb), (21, &outb)]),
        points.len() as u32,
    );
    let got = kernel::read::<u32>(&gpu, &outb, points.len()).unwrap();
    let (mut exact, mut boundary, mut other_side, mut uncovered) = (0, 0, 0, 0);
    for (k, (g, c)) in got.iter().zip(&cpu).enumerate() {
        assert!(
            c.contains(g),
            "point {k} ({:?}): GPU {g}, CPU {c:?}",
            points[k]
        );
        exact += (c.len() == 1) as usize;
        boundary += (c.len() > 1) as usize;
        other_side += (*g != c[0]) as usize;
        uncovered += (c[0] == layout.count() as u32) as usize;
    }
    eprintln!(
        "panel_of: {exact} away from boundaries, {boundary} at one ({other_side} credited \
         to the neighbour), {uncovered} uncovered"
    );
    assert!(exact > 15_000 && boundary > 1000 && uncovered > 3000);
}

// ---------------------------------------------------------------------------------------
// The model and its particles

/// Height of the concave crease where the towed cone meets its shaft [m] (the template's
/// waterline 0 plus (1.5 − 0.6)/2·tan 60°).
const CREASE: f64 = 0.779_422_863_405_994_5;

/// The towed-cone template, its structure and sheet moved by `far` (x, y) [m], with its own
/// panels or, given (rows, bottom [m]), that many rows from that bottom.
fn towed_cone(far: [f64; 2], rows: Option<(u32, f64)>) -> Model {
    let t = templates::find("towed-cone").expect("shipped template");
    let lines = [
        "position = [0.0, 0.0, -1.6]",
        "position = [-7.45, -2.0]",
        "\nrows = 4\n",
        "\nbottom = -0.5\n",
    ];
    assert!(
        lines.iter().all(|l| t.source.matches(l).count() == 1),
        "the template's positions or panels changed"
    );
    let mut source = t
        .source
        .replace(
            lines[0],
            &format!("position = [{:?}, {:?}, -1.6]", far[0], far[1]),
        )
        .replace(
            lines[1],
            &format!("position = [{:?}, {:?}]", -7.45 + far[0], -2.0 + far[1]),
        );
    if let Some((rows, bottom)) = rows {
        source = source
            .replace(lines[2], &format!("\nrows = {rows}\n"))
            .replace(lines[3], &format!("\nbottom = {bottom:?}\n"));
    }
    // The elastic contact, which the test's mirror of the stage computes (the crushing
    // contact's parity is parity_crushing.rs).
    let mut s = parse(&source, "towed-cone").expect("template parses");
    s.element.crushing = None;
    build(&s).expect("template builds")
}

/// Six rows of the template's 0.25 m with a boundary at the crease: a sphere in it touches
/// the cone in the row below and the shaft in the row above.
fn crease_rows() -> (u32, f64) {
    (6, CREASE - 5.0 * 0.25)
}

/// The model with `particles` for its ice, no bonds and no anchors, the cone towed.
fn model_of(mut m: Model, particles: Vec<ParticleInit>) -> Model {
    m.particles = particles;
    m.bonds.clear();
    m.bond_material.clear();
    m.anchors.clear();
    m.motion = StructureMotion::Towed(DVec3::new(-1.0, 0.3, 0.05));
    m
}

/// `n` seeded particles of the sheet's kind near the cone's surface (shifted by `shift`
/// [m]), most by the panels (on triangles reaching into the rows, horizontal ones aside,
/// and points within a radius of the rows): centres one radius, give or take −2..5 mm, out from a point of a face, an edge or
/// a vertex, of a face at a row boundary's height, of a meridian edge on a column boundary,
/// or of a concave edge (the crease), along the face normal or the mean normal around the
/// edge or vertex, tilted; none touching another or deeper than 6 mm in the cone; moving up
/// to ~1.5 m/s.
fn particles(
    model: &Model,
    grid: &MeshGrid,
    seed: u64,
    n: usize,
    shift: DVec3,
) -> Vec<ParticleInit> {
    let mesh = &model.mesh;
    let layout = model.panels.as_ref().expect("the template has panels");
    let axis = layout.axes()[0];
    let proto = model.particles[0];
    assert_eq!(proto.radius, R, "the template's particles changed");
    let mut vertex_normal = vec![DVec3::ZERO; mesh.vertices.len()];
    let mut edge_normal = vec![DVec3::ZERO; mesh.edges.len()];
    for t in 0..mesh.triangles.len() {
        for k in 0..3 {
            vertex_normal[mesh.triangles[t][k] as usize] += mesh.normals[t];
            edge_normal[mesh.triangle_edges[t][k] as usize] += mesh.normals[t];
        }
    }
    // Meridian edges on column boundaries: both ends at a multiple of the column angle.
    let on_boundary = |v: u32| {
        let d = mesh.vertices[v as usize].truncate() - axis;
        let k = d.y.atan2(d.x) / layout.column_angle();
        d.length() > 0.1 && (k - k.round()).abs() < 1e-9
    };
    let meridians: Vec<usize> = (0..mesh.edges.len())
        .filter(|&e| {
            let [a, b] = mesh.edges[e];
            on_boundary(a) && on_boundary(b)
        })
        .collect();
    assert!(meridians.len() >= 12, "{} meridians", meridians.len());
    let bottoms: Vec<f64> = (0..=layout.rows()).map(|k| layout.row_bottom(k)).collect();
    let (z_lo, z_hi) = (bottoms[0], bottoms[layout.rows()]);
    let zone = |t: usize| {
        let c = mesh.triangle_vertices(t);
        let (lo, hi) = (
            c[0].z.min(c[1].z).min(c[2].z),
            c[0].z.max(c[1].z).max(c[2].z),
        );
        hi > z_lo && lo < z_hi && mesh.normals[t].z.abs() < 0.99
    };
    // Concave edges in the rows: the far corner of one triangle lies outside the other's
    // plane.
    let mut edge_tris = vec![Vec::new(); mesh.edges.len()];
    for t in 0..mesh.triangles.len() {
        for &e in &mesh.triangle_edges[t] {
            edge_tris[e as usize].push(t);
        }
    }
    let concave: Vec<usize> = (0..mesh.edges.len())
        .filter(|&e| {
            let [a, b] = mesh.edges[e];
            let z = mesh.vertices[a as usize].z;
            let (t1, t2) = match edge_tris[e][..] {
                [t1, t2] => (t1, t2),
                _ => return false,
            };
            let far = mesh.triangles[t2]
                .into_iter()
                .find(|&v| v != a && v != b)
                .expect("a triangle has a third corner");
            let out =
                (mesh.vertices[far as usize] - mesh.vertices[a as usize]).dot(mesh.normals[t1]);
            out > 1e-6 && z > z_lo && z < z_hi
        })
        .collect();
    let mut r = rng(seed);
    let mut out: Vec<ParticleInit> = Vec::with_capacity(n);
    let mut found = Vec::new();
    while out.len() < n {
        let t = r.random_range(0..mesh.triangles.len());
        if !zone(t) && r.random_bool(0.9) {
            continue;
        }
        let corners = mesh.triangle_vertices(t);
        let normal = mesh.normals[t];
        let inside = |r: &mut rand_pcg::Pcg64| {
            let (a, b) = (r.random_range(0.05..0.9), r.random_range(0.05..0.9));
            let (a, b) = if a + b > 0.95 {
                (1.0 - a, 1.0 - b)
            } else {
                (a, b)
            };
            corners[0] + a * (corners[1] - corners[0]) + b * (corners[2] - corners[0])
        };
        let (q, dir) = match r.random_range(0..12) {
            0..=2 => (inside(&mut r), normal + vec(&mut r, 0.6)),
            3 | 4 => {
                let k = r.random_range(0..3);
                let s = r.random_range(0.05..0.95);
                let q = corners[k] + s * (corners[(k + 1) % 3] - corners[k]);
                let e = mesh.triangle_edges[t][k] as usize;
                (q, edge_normal[e].normalize() + vec(&mut r, 0.3))
            }
            5 => {
                let v = mesh.triangles[t][r.random_range(0..3)] as usize;
                (
                    mesh.vertices[v],
                    vertex_normal[v].normalize() + vec(&mut r, 0.3),
                )
            }
            6 | 7 => {
                // Up the facet's plane to a row boundary's height.
                let up = (DVec3::Z - normal * normal.z).normalize();
                if up.z < 0.1 {
                    continue;
                }
                let q = inside(&mut r);
                let b = bottoms[r.random_range(0..bottoms.len())];
                (q + up * ((b - q.z) / up.z), normal + vec(&mut r, 0.2))
            }
            10 | 11 => {
                if concave.is_empty() {
                    continue;
                }
                let e = concave[r.random_range(0..concave.len())];
                let [a, b] = mesh.edges[e].map(|v| mesh.vertices[v as usize]);
                let q = a + r.random_range(0.0..1.0) * (b - a);
                (q, edge_normal[e].normalize() + vec(&mut r, 0.3))
            }
            _ => {
                let e = meridians[r.random_range(0..meridians.len())];
                let [a, b] = mesh.edges[e].map(|v| mesh.vertices[v as usize]);
                let q = a + r.random_range(0.05..0.95) * (b - a);
                (q, edge_normal[e].normalize() + vec(&mut r, 0.3))
            }
        };
        // Mostly by the rows.
        if !(z_lo - R..z_hi + R).contains(&q.z) && r.random_bool(0.8) {
            continue;
        }
        let dir = dir.normalize();
        let x = q + dir * (R - r.random_range(-0.002..0.005));
        sphere_mesh_contacts(mesh, grid, x, R, &mut found);
        if found.iter().any(|c| c.overlap > 0.006)
            || out
                .iter()
                .any(|p| (p.position - shift).distance(x) < 2.0 * R + 1e-3)
        {
            continue;
        }
        out.push(ParticleInit {
            position: x + shift,
            velocity: -dir * r.random_range(0.0..1.0) + vec(&mut r, 0.5),
            ..proto
        });
    }
    out
}

// ---------------------------------------------------------------------------------------
// The CPU stage, mirrored

/// One CPU contact's share: its point in the mesh's frame [m], its leg, the force on the
/// structure −fc [N].
#[derive(Debug, Clone, Copy)]
struct Share {
    point: DVec3,
    leg: u32,
    force: DVec3,
}

/// What one particle's structure contacts give the structure.
#[derive(Debug, Default)]
struct CpuOut {
    shares: Vec<Share>,
    /// Σ|contact force| [N].
    abs_force: f64,
}

/// The structure's pose over a step.
#[derive(Clone, Copy)]
struct Pose {
    displacement: DVec3,
    velocity: DVec3,
}

/// `Simulation::leg_of_feature` (private).
fn leg_of_feature(mesh: &TriMesh, leg_of_vertex: &[u32], feature: u32) -> u32 {
    let (t, e) = (mesh.triangles.len() as u32, mesh.edges.len() as u32);
    let vertex = if feature < t {
        mesh.triangles[feature as usize][0]
    } else if feature < t + e {
        mesh.edges[(feature - t) as usize][0]
    } else {
        feature - t - e
    };
    leg_of_vertex.get(vertex as usize).copied().unwrap_or(0)
}

/// `Simulation::structure_contacts` (private), keeping each contact's share and its panel
/// point (the crediting itself is [`credit`]): the contacts found as the engine finds them,
/// their loads from the engine's own `wall_contacts`.
#[allow(clippy::too_many_arguments)]
fn cpu_structure(
    mesh: &TriMesh,
    grid: &MeshGrid,
    leg_of_vertex: &[u32],
    law: &ContactLaw,
    dt: f64,
    (x, v, w, r, m): (DVec3, DVec3, DVec3, f64, f64),
    pose: &Pose,
    slots: &mut [u32; WALL_SLOTS],
    springs: &mut [DVec3; WALL_SLOTS],
    found: &mut Vec<MeshContact>,
) -> CpuOut {
    let mut out = CpuOut::default();
    let u_s = pose.displacement;
    sphere_mesh_contacts(mesh, grid, x - u_s, r, found);
    if found.is_empty() && slots[0] == NO_FEATURE {
        return out;
    }
    let history: WallHistory<WALL_SLOTS> = wall_contacts(
        &law.wall(r, m),
        WallSphere { x, v, w, radius: r },
        WallPose {
            displacement: u_s,
            velocity: pose.velocity,
        },
        found.iter().map(wall_touch),
        None,
        dt,
        (&slots[..], &springs[..]),
        |touch, load| {
            out.abs_force += load.force.length();
            // Credited to layout.panel_of(leg_of_feature(feature), touch.point).
            out.shares.push(Share {
                point: touch.point,
                leg: leg_of_feature(mesh, leg_of_vertex, touch.feature),
                force: -load.force,
            });
        },
    );
    *slots = history.slots;
    *springs = history.springs;
    out
}

/// The panel id a share is credited to: `panel_of`, or the uncovered id (the panel count).
fn credit(layout: &PanelLayout, leg: u32, point: DVec3) -> u32 {
    layout.panel_of(leg, point).unwrap_or(layout.count() as u32)
}

/// The panels a share may be credited to: at its point, and moved by [`BOUNDARY_PROBE`]
/// along any of x, y, z or several (a corner of four panels), the first the CPU's own;
/// within that of its leg's axis, every column of those rows (the angle is round-off
/// there).
fn candidates(layout: &PanelLayout, s: &Share) -> Vec<u32> {
    let mut c = vec![credit(layout, s.leg, s.point)];
    for k in 0..27 {
        let d = DVec3::new((k % 3) as f64, (k / 3 % 3) as f64, (k / 9) as f64) - DVec3::ONE;
        let p = credit(layout, s.leg, s.point + BOUNDARY_PROBE * d);
        if !c.contains(&p) {
            c.push(p);
        }
    }
    let on_axis = layout
        .axes()
        .get(s.leg as usize)
        .is_some_and(|a| (s.point.truncate() - *a).length() < BOUNDARY_PROBE);
    if on_axis {
        let columns = layout.columns() as u32;
        for p in c.clone() {
            if p < layout.count() as u32 {
                let row_start = p - p % columns;
                c.extend((row_start..row_start + columns).filter(|q| *q != p));
            }
        }
        let mut seen = Vec::new();
        c.retain(|p| {
            let new = !seen.contains(p);
            seen.push(*p);
            new
        });
    }
    c
}

/// Per panel id: (summed force [N], shares) of `shares` credited by `choice` [-].
fn by_panel(shares: &[Share], choice: &[u32]) -> BTreeMap<u32, (DVec3, usize)> {
    let mut m = BTreeMap::new();
    for (s, &p) in shares.iter().zip(choice) {
        let e = m.entry(p).or_insert((DVec3::ZERO, 0));
        e.0 += s.force;
        e.1 += 1;
    }
    m
}

/// The GPU entries of one particle, per panel id.
fn gpu_by_panel(entries: &[GpuPanelEntry]) -> BTreeMap<u32, DVec3> {
    entries
        .iter()
        .filter(|e| e.panel != NO_PANEL)
        .map(|e| {
            let f = e.force;
            (e.panel, DVec3::new(f[0] as f64, f[1] as f64, f[2] as f64))
        })
        .collect()
}

/// The choice of each share's panel among `cands` under which the CPU's shares give the
/// GPU's entries to `tol` per contact, if one does (the CPU's own first).
fn matching_choice(
    shares: &[Share],
    cands: &[Vec<u32>],
    gpu: &BTreeMap<u32, DVec3>,
    tol: f64,
) -> Option<Vec<u32>> {
    let total: usize = cands.iter().map(|c| c.len()).product();
    (0..total).find_map(|mut k| {
        let choice: Vec<u32> = cands
            .iter()
            .map(|c| {
                let p = c[k % c.len()];
                k /= c.len();
                p
            })
            .collect();
        let cpu = by_panel(shares, &choice);
        let same = cpu.len() == gpu.len()
            && cpu.iter().all(|(p, (f, m))| {
                gpu.get(p)
                    .is_some_and(|g| (*g - *f).length() <= *m as f64 * tol)
            });
        same.then_some(choice)
    })
}

// ---------------------------------------------------------------------------------------
// The stages on the GPU, stepped beside the engine

/// What a run beside the engine saw.
#[derive(Default, Debug)]
struct Stats {
    /// Particle-steps with contacts compared one by one, and left out [-].
    compared: usize,
    left_out: usize,
    /// Of those compared: with entries in two panels [-].
    two_panels: usize,
    /// Contacts at a panel boundary (several candidates), and those the GPU credited to
    /// another candidate than the CPU [-].
    boundary: usize,
    other_side: usize,
    /// Panel ids that got a force in some step [-].
    panels_loaded: usize,
    /// Contacts credited to the uncovered id [-].
    uncovered: usize,
    /// Largest error / tolerance: a particle's entries, the panel sums against the GPU's
    /// own entries and against the CPU.
    worst_entry: f64,
    worst_sum: f64,
    worst_cpu: f64,
    /// Panel overflows the GPU counted [-].
    overflows: u32,
    /// Particle-steps compared with more panels than entries [-].
    overflow_checked: usize,
}

/// The panel sums of every step, as read back (for the rerun comparison).
type SumLog = Vec<Vec<[f32; 4]>>;

/// Steps a Simulation of `model` (its cone displaced by `shift` [m] at the start) for
/// `steps` steps; each step the mirror and the GPU stages get the engine's state and are
/// compared.
fn run_beside_the_engine(model: &Model, steps: usize, shift: DVec3) -> Option<(Stats, SumLog)> {
    let gpu = gpu()?;
    let n = model.particles.len();
    let layout = model.panels.as_ref().expect("panels");
    let p_count = layout.count();
    let uncovered = p_count as u32;
    let r_max = model.particles.iter().map(|q| q.radius).fold(0.0, f64::max);
    // The grid as Simulation::new builds it.
    let grid = MeshGrid::new(&model.mesh, 4.0 * r_max, r_max).expect("grid");
    let mut sim = Simulation::new(model, 1).expect("simulation");
    sim.structure_displacement = shift;
    let mesh = sim.mesh().clone();
    let (law, dt) = (model.contact, model.dt);
    let radius: Vec<f64> = model.particles.iter().map(|p| p.radius).collect();
    let mass: Vec<f64> = model.particles.iter().map(|p| p.mass).collect();
    let l = position::cell_size(2.0 * r_max);
    let d_max = mesh
        .edges
        .iter()
        .map(|&[a, b]| mesh.vertices[a as usize].distance(mesh.vertices[b as usize]))
        .fold(0.0, f64::max);
    let eps_x = 8.0 * U * d_max;

    // The GPU side.
    let zero4 = vec![[0f32; 4]; n];
    let cell = kernel::zeroed::<[i32; 4]>(&gpu, "cell", n).unwrap();
    let offset = kernel::zeroed::<[f32; 4]>(&gpu, "offset", n).unwrap();
    let velocity = kernel::zeroed::<[f32; 4]>(&gpu, "velocity", n).unwrap();
    let omega = kernel::storage(&gpu, "omega", &zero4).unwrap();
    let status = kernel::zeroed::<u32>(&gpu, "status", 16).unwrap();
    let reference = model.structure_reference;
    let mut stage = StructureStage::new(
        &gpu,
        GpuMesh::new(&gpu, &mesh, &grid, l).unwrap(),
        ParticleColumns {
            cell: &cell,
            offset: &offset,
            velocity: &velocity,
            omega: &omega,
            status: &status,
        },
        n as u32,
        &law,
        (dt, l, model.skin),
        GpuPose::new(shift, sim.structure_velocity, reference, l),
        Entries::All,
        Some(StructurePanels {
            layout,
            leg_of_vertex: &model.leg_of_vertex,
        }),
    )
    .unwrap();
    assert_eq!(stage.params.panels.uncovered(), uncovered);
    let panels = PanelStage::new(&gpu, &stage, &status, 1)
        .unwrap()
        .expect("the stage has panels");
    assert_eq!(panels.panels() as usize, p_count);

    let mut slots = vec![[NO_FEATURE; WALL_SLOTS]; n];
    let mut springs = vec![[DVec3::ZERO; WALL_SLOTS]; n];
    let mut tainted = vec![false; n];
    let mut loaded = vec![false; p_count + 1];
    let mut found = Vec::new();
    let mut stats = Stats::default();
    let mut log = SumLog::new();
    for step in 0..steps {
        let pose = Pose {
            displacement: sim.structure_displacement,
            velocity: sim.structure_velocity,
        };
        // The mirror on the engine's state.
        let cpu: Vec<CpuOut> = (0..n)
            .map(|i| {
                let c = sim.position[i] - pose.displacement;
                if near_tie(&mesh, &grid, c, radius[i], &mut found) {
                    tainted[i] = true;
                }
                cpu_structure(
                    &mesh,
                    &grid,
                    &model.leg_of_vertex,
                    &law,
                    dt,
                    (
                        sim.position[i],
                        sim.velocity[i],
                        sim.omega[i],
                        radius[i],
                        mass[i],
                    ),
                    &pose,
                    &mut slots[i],
                    &mut springs[i],
                    &mut found,
                )
            })
            .collect();

        // The GPU on the same state.
        let (cells, offsets): (Vec<[i32; 4]>, Vec<[f32; 4]>) = sim
            .position
            .iter()
            .zip(&radius)
            .map(|(&x, &r)| {
                let (c, mut o) = position::split(x, l);
                o[3] = r as f32;
                (c, o)
            })
            .unzip();
        let velocities: Vec<[f32; 4]> = sim
            .velocity
            .iter()
            .zip(&mass)
            .map(|(&v, &m)| v4(v, m as f32))
            .collect();
        let omegas: Vec<[f32; 4]> = sim.omega.iter().map(|&w| v4(w, 0.0)).collect();
        gpu.queue
            .write_buffer(&cell, 0, bytemuck::cast_slice(&cells));
        gpu.queue
            .write_buffer(&offset, 0, bytemuck::cast_slice(&offsets));
        gpu.queue
            .write_buffer(&velocity, 0, bytemuck::cast_slice(&velocities));
        gpu.queue
            .write_buffer(&omega, 0, bytemuck::cast_slice(&omegas));
        stage.set_pose(
            &gpu,
            GpuPose::new(pose.displacement, pose.velocity, reference, l),
        );
        stage.run(&gpu);
        panels.run(&gpu);
        let loads = kernel::read::<GpuStructureLoad>(&gpu, stage.load(), n).unwrap();
        let entries =
            kernel::read::<GpuPanelEntry>(&gpu, stage.panel_entry(), PANEL_SLOTS * n).unwrap();
        let sums = kernel::read::<[f32; 4]>(&gpu, &panels.force, p_count + 1).unwrap();
        let total = kernel::read::<GpuStructurePart>(&gpu, &stage.total, 1).unwrap()[0];
        let g_slots = kernel::read::<[u32; 4]>(&gpu, stage.wall_slot(), n).unwrap();
        let read = panels.read(&gpu).unwrap();
        assert_eq!(read.panels.len(), p_count);
        assert_eq!(read.uncovered, dv(sums[p_count]));

        // The engine's step: the mirror's panel sums (the CPU's own crediting) are its
        // panel_forces and uncovered_force.
        sim.step_once();
        let mut cpu_sums = vec![DVec3::ZERO; p_count + 1];
        let mut abs = 0.0;
        for c in &cpu {
            abs += c.abs_force;
            for s in &c.shares {
                cpu_sums[credit(layout, s.leg, s.point) as usize] += s.force;
            }
        }
        assert_eq!(sim.panel_forces.len(), p_count);
        for (j, f) in sim
            .panel_forces
            .iter()
            .chain([&sim.uncovered_force])
            .enumerate()
        {
            assert!(
                (*f - cpu_sums[j]).length() <= 1e-9 * abs.max(1.0),
                "step {step}, panel {j}: engine {f}, mirror {}",
                cpu_sums[j]
            );
        }

        // GPU entries against the mirror, particle by particle; the reference sums under
        // the GPU's choices at boundaries, and the tolerance of each sum.
        let mut reference_sums = vec![DVec3::ZERO; p_count + 1];
        let mut tol_cpu = vec![0.0f64; p_count + 1];
        for i in 0..n {
            let (c, g) = (&cpu[i], &loads[i]);
            let gpu_map = if g.contacts > 0 {
                gpu_by_panel(&entries[PANEL_SLOTS * i..PANEL_SLOTS * (i + 1)])
            } else {
                BTreeMap::new()
            };
            stats.overflows += g.overflows >> 16;
            let p = law.wall(radius[i], mass[i]);
            let tol_f = (p.kn + p.ks) * eps_x + 1e-5 * c.abs_force;
            let cands: Vec<Vec<u32>> = c.shares.iter().map(|s| candidates(layout, s)).collect();
            let own: Vec<u32> = cands.iter().map(|k| k[0]).collect();
            let choices: usize = cands.iter().map(|k| k.len()).product();
            // Not compared one by one: the CPU's and the GPU's shares may each be in any
            // panel they touch.
            let mut leave_out = |stats: &mut Stats| {
                stats.left_out += (!c.shares.is_empty()) as usize;
                for (s, &j) in c.shares.iter().zip(&own) {
                    reference_sums[j as usize] += s.force;
                    tol_cpu[j as usize] += s.force.length();
                }
                for (&j, f) in &gpu_map {
                    tol_cpu[j as usize] += f.length() + tol_f;
                }
            };
            if tainted[i] {
                leave_out(&mut stats);
                // Both histories empty: the two sides agree again from the next step on.
                tainted[i] = slots[i] != [NO_FEATURE; WALL_SLOTS] || g_slots[i] != slots[i];
                continue;
            }
            assert_eq!(
                g.contacts as usize,
                c.shares.len(),
                "step {step}, particle {i}: contacts"
            );
            if c.shares.is_empty() {
                continue;
            }
            let own_map = by_panel(&c.shares, &own);
            if own_map.len() > PANEL_SLOTS && choices == 1 {
                // More panels than entries, none at a boundary: the GPU keeps PANEL_SLOTS of
                // the CPU's panels (the first its contacts reach, in its own order) and
                // counts the contacts of the others as overflows, credited nowhere.
                assert_eq!(gpu_map.len(), PANEL_SLOTS, "step {step}, particle {i}");
                let mut dropped = 0;
                for (j, (f, m)) in &own_map {
                    match gpu_map.get(j) {
                        Some(g) => {
                            let tol = *m as f64 * tol_f;
                            let err = (*g - *f).length();
                            assert!(
                                err <= tol,
                                "step {step}, particle {i}, panel {j}: GPU {g}, CPU {f}"
                            );
                            stats.worst_entry = stats.worst_entry.max(err / tol);
                            reference_sums[*j as usize] += *f;
                            tol_cpu[*j as usize] += tol;
                        }
                        None => dropped += *m as u32,
                    }
                }
                assert_eq!(
                    (g.overflows >> 16),
                    dropped,
                    "step {step}, particle {i}: overflows"
                );
                stats.compared += 1;
                stats.overflow_checked += 1;
                continue;
            }
            if choices > MAX_CHOICES || own_map.len() > PANEL_SLOTS {
                leave_out(&mut stats);
                continue;
            }
            let Some(choice) = matching_choice(&c.shares, &cands, &gpu_map, tol_f) else {
                panic!(
                    "step {step}, particle {i}: GPU entries {gpu_map:?}, CPU shares {:?} \
                     with candidates {cands:?} (tolerance {tol_f:.3e} N per contact)",
                    c.shares
                );
            };
            assert_eq!(
                (g.overflows >> 16),
                0,
                "step {step}, particle {i}: overflow"
            );
            stats.compared += 1;
            stats.two_panels += (gpu_map.len() == 2) as usize;
            for (k, s) in cands.iter().enumerate() {
                stats.boundary += (s.len() > 1) as usize;
                stats.other_side += (choice[k] != s[0]) as usize;
            }
            for (j, (f, m)) in by_panel(&c.shares, &choice) {
                let err = (gpu_map[&j] - f).length();
                stats.worst_entry = stats.worst_entry.max(err / (m as f64 * tol_f));
                reference_sums[j as usize] += f;
                tol_cpu[j as usize] += m as f64 * tol_f;
            }
            stats.uncovered += choice.iter().filter(|&&j| j == uncovered).count();
        }

        // The stage's sums against the GPU's own entries added in f64, and against the CPU.
        let mut own = vec![(DVec3::ZERO, 0usize, 0.0f64); p_count + 1];
        for (i, g) in loads.iter().enumerate() {
            if g.contacts == 0 {
                continue;
            }
            for (&j, f) in &gpu_by_panel(&entries[PANEL_SLOTS * i..PANEL_SLOTS * (i + 1)]) {
                let o = &mut own[j as usize];
                o.0 += *f;
                o.1 += 1;
                o.2 += f.length();
            }
        }
        let mut all = DVec3::ZERO;
        for j in 0..=p_count {
            let g = dv(sums[j]);
            all += g;
            let (f, m, a) = own[j];
            let tol = 2.0 * U * m as f64 * a;
            let err = (g - f).length();
            stats.worst_sum = stats.worst_sum.max(if tol > 0.0 { err / tol } else { 0.0 });
            assert!(
                err <= tol,
                "step {step}, panel {j}: sum GPU {g}, its entries {f} ({m} entries)"
            );
            let tol = tol + tol_cpu[j];
            let err = (g - reference_sums[j]).length();
            stats.worst_cpu = stats.worst_cpu.max(if tol > 0.0 { err / tol } else { 0.0 });
            assert!(
                err <= tol,
                "step {step}, panel {j}: GPU {g}, CPU {} (CPU's own crediting {}), \
                 error {err:.3e} N, tolerance {tol:.3e} N",
                reference_sums[j],
                cpu_sums[j]
            );
            loaded[j] |= m > 0;
        }
        // With no overflow every contact's share is in exactly one panel sum: they add up to
        // the structure's total (two sets of f32 sums of the same shares).
        if total.count[2] == 0 {
            let shares: f64 = own.iter().map(|o| o.2).sum();
            let tol = 2.0 * U * (2 * n + p_count + 1) as f64 * shares;
            assert!(
                (all - dv(total.force)).length() <= tol,
                "step {step}: panels add to {all}, the total is {:?}",
                total.force
            );
        }
        log.push(sums);
    }
    stats.panels_loaded = loaded.iter().filter(|&&b| b).count();
    eprintln!(
        "shift {shift}: {n} particles, {steps} steps, {} panels, εx = {eps_x:.2e} m: {stats:?}",
        p_count
    );
    Some((stats, log))
}

/// The run must load most panels and the uncovered id, compare many boundary contacts (and
/// `two` particles in two panels), and leave few out.
fn assert_coverage(s: &Stats, panels: usize, two: usize, boundary: usize) {
    assert!(s.left_out * 20 < s.compared, "{s:?}");
    assert!(s.panels_loaded >= panels && s.uncovered > 0, "{s:?}");
    assert!(s.two_panels >= two && s.boundary > boundary, "{s:?}");
}

#[test]
fn panel_forces_match_the_cpu_on_the_towed_cone() {
    let model = towed_cone([0.0, 0.0], None);
    let layout = model.panels.as_ref().expect("the template has panels");
    assert_eq!(
        (layout.rows(), layout.columns()),
        (4, 12),
        "template changed"
    );
    let grid = MeshGrid::new(&model.mesh, 4.0 * R, R).expect("grid");
    let model = model_of(
        model.clone(),
        particles(&model, &grid, 31, 600, DVec3::ZERO),
    );
    let Some((s, first)) = run_beside_the_engine(&model, 40, DVec3::ZERO) else {
        return;
    };
    // The template's rows hold no concave edge: a sphere has one contact, in one panel.
    assert_coverage(&s, 45, 0, 100);
    assert!(
        s.other_side > 0,
        "no boundary contact went the other way: {s:?}"
    );
    // A second run gives the same bits (fixed-order sums).
    let (_, second) = run_beside_the_engine(&model, 3, DVec3::ZERO).expect("gpu");
    assert_eq!(first[..3], second[..], "the sums differ between runs");
}

#[test]
fn two_panels_at_the_crease_one_kilometre_away_with_the_cone_towed_further() {
    let far = [1000.0371, -999.9817];
    let shift = DVec3::new(2.3, -1.1, 0.0);
    let model = towed_cone(far, Some(crease_rows()));
    let layout = model.panels.as_ref().expect("panels");
    let axis = layout.axes()[0];
    assert!((axis.x - far[0]).abs() < 1e-12 && (axis.y - far[1]).abs() < 1e-12);
    assert!((layout.row_bottom(5) - CREASE).abs() < 1e-12);
    assert!(
        model
            .mesh
            .vertices
            .iter()
            .any(|v| (v.z - CREASE).abs() < 1e-9),
        "the template's crease moved"
    );
    let grid = MeshGrid::new(&model.mesh, 4.0 * R, R).expect("grid");
    let model = model_of(model.clone(), particles(&model, &grid, 32, 400, shift));
    if let Some((s, _)) = run_beside_the_engine(&model, 20, shift) {
        assert_coverage(&s, 60, 100, 50);
    }
}

#[test]
fn a_sphere_through_the_shaft_overflows_its_panel_entries() {
    // A 0.305 m sphere on the axis of the shaft (radius 0.3 m, 48 facets, apothem 0.2994 m)
    // is within one radius of every facet from inside (parity_structure.rs): 48 face
    // contacts, at 20 % of the shaft's height inside the crease layout's top row, 4 in each
    // of the 12 columns. The GPU keeps 2 panels and counts the other 40 contacts as
    // overflows, whatever order they come in (which pins PANEL_SLOTS).
    let model = towed_cone([0.0, 0.0], Some(crease_rows()));
    let proto = model.particles[0];
    let (r, k) = (0.305, 0.305 / R);
    let big = ParticleInit {
        position: DVec3::new(0.004, -0.003, CREASE + 0.2),
        velocity: DVec3::new(0.3, 0.1, -0.2),
        radius: r,
        mass: proto.mass * k.powi(3),
        inertia: proto.inertia * k.powi(5),
        volume: proto.volume * k.powi(3),
        ..proto
    };
    let model = model_of(model, vec![big]);
    if let Some((s, _)) = run_beside_the_engine(&model, 3, DVec3::ZERO) {
        assert_eq!((s.compared, s.overflow_checked), (3, 3), "{s:?}");
        assert_eq!(s.overflows, 3 * 40, "{s:?}");
    }
}
