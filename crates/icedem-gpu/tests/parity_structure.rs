//! Rule pinned: `structure.wgsl` finds the sphere–mesh contacts of the CPU's structure stage
//! on a real model's mesh and grid (the level-cone template, the grid as `Simulation::new`
//! builds it) and gives each particle the CPU's structure force and torque, history slots
//! (features, in the same order) and tangential springs, and the structure the CPU's share
//! of each particle, to f32 accuracy, at the first step and over 100 steps of history the
//! GPU carries itself; the same 1 km away with the structure towed there; a sphere with 48
//! contacts keeps the 4 lowest features and counts 44 overflows as the engine does (which
//! pins WALL_SLOTS); the slots keep the lowest features whatever order the contacts come in;
//! and `triangle.wgsl` gives `closest_point_on_triangle`'s points and features.
//!
//! The CPU stage (`Simulation::structure_contacts`) is private: `cpu_structure` below finds
//! the contacts with the public `sphere_mesh_contacts` and takes their loads from the
//! engine's own pure `physics::wall_contact::wall_contacts` with `ContactLaw::wall`, summed
//! as `simulation/structure.rs` sums them, and is pinned to the real engine: the test
//! steps a `Simulation` of its particles (towed cone, their own dynamics), feeds each step's
//! state to the mirror and the GPU, and checks the mirror's summed reactions, contact count
//! and slot overflows against the engine's every step.
//!
//! Tolerances (derived from f32 rounding, `structure.rs` "Precision"): every vector the GPU
//! query combines is at most one triangle size D long and rounded once per operation, so the
//! contact point and overlap are good to εx = 8·2⁻²⁴·D (a handful of roundings, 4.8·10⁻⁷ m
//! for this cone's longest side D = 1.0 m); the force to (Kn + Ks)·εx (normal spring, and the tangential
//! spring through its slip value) plus 10⁻⁵ of the contacts' Σ|F| (the f32 arithmetic of the
//! law); the spring to εx + 10⁻⁵·|s|; a torque or moment to lever × force tolerance + Σ|F|·εx
//! (the lever's own error). The GPU's sums of the shares to 2·2⁻²⁴·n·Σ|share| (n f32
//! additions). A particle whose CPU contact set changes when its centre moves by 2·10⁻⁶ m
//! along any axis (within round-off of a region boundary or of touching, or within the
//! local-minimum test's f32 tolerance band: 2·10⁻⁶ m tilts the direction by ≥ 1.7·10⁻⁵ along
//! some axis) may be decided differently in f32: it is left out from that step until its
//! history is empty on both sides again, and the test requires that few contacts are.

mod common;

use bytemuck::{Pod, Zeroable};
use common::*;
use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::model::mesh::{MeshFeature, TriMesh};
use icedem::model::mesh_grid::{sphere_mesh_contacts, MeshContact, MeshGrid};
use icedem::model::{ContactLaw, Model, ParticleInit, StructureMotion};
use icedem::physics::triangle::{closest_point_on_triangle, Feature};
use icedem::physics::wall_contact::{wall_contacts, WallHistory, WallPose, WallSphere};
use icedem::scenario::{parse, templates};
use icedem_gpu::kernel::{self, Access, Kernel};
use icedem_gpu::physics::triangle::feature_code;
use icedem_gpu::position;
use icedem_gpu::stages::structure::{
    Entries, GpuMesh, GpuPose, GpuStructureLoad, GpuStructurePart, ParticleColumns, StructureStage,
    NO_FEATURE, WALL_SLOTS,
};
use rand::Rng;

/// Radius of the test particles: the level-cone sheet's [m].
const R: f64 = 0.0625;
/// f32 unit round-off, 2⁻²⁴ [-].
const U: f64 = 1.0 / 16_777_216.0;

// ---------------------------------------------------------------------------------------
// triangle.wgsl

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct TriCase {
    p: [f32; 4],
    a: [f32; 4],
    b: [f32; 4],
    c: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct TriOut {
    point: [f32; 4],
    feature: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct TriGlobals {
    count: u32,
    pad: [u32; 3],
}

/// `v` rounded to f32 and back, so the CPU sees the GPU's inputs.
fn f32ed(v: DVec3) -> DVec3 {
    dv(v4(v, 0.0))
}

#[test]
fn triangle_kernel_matches_the_cpu_closest_point() {
    let Some(gpu) = gpu() else { return };
    let mut r = rng(3);
    let (o, x, y) = (DVec3::ZERO, DVec3::X, DVec3::Y);
    // Each region of a unit triangle (triangle.rs's unit test) and a degenerate triangle.
    let mut cases: Vec<[DVec3; 4]> = [
        DVec3::new(0.2, 0.2, 3.0),
        DVec3::new(-1.0, -1.0, 1.0),
        DVec3::new(2.0, -0.5, 0.0),
        DVec3::new(-0.5, 2.0, -1.0),
        DVec3::new(0.5, -1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.5),
        DVec3::new(-2.0, 0.25, 0.0),
    ]
    .map(|p| [p, o, x, y])
    .to_vec();
    cases.push([DVec3::new(1.5, 1.0, 0.0), o, x, 2.0 * x]);
    cases.push([DVec3::new(-0.5, 1.0, 0.0), o, x, 2.0 * x]);
    cases.push([DVec3::new(2.5, -1.0, 0.0), o, x, 2.0 * x]);
    while cases.len() < 8192 {
        let [a, b, c] = [vec(&mut r, 1.0), vec(&mut r, 1.0), vec(&mut r, 1.0)].map(f32ed);
        let n = (b - a).cross(c - a);
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        // Slivers are left out, as in triangle.rs's property test.
        if n.length() > 1e-2 * longest * longest {
            // Half over the triangle (barycentrics in −0.3..1.3), half anywhere near it.
            let p = if r.random_bool(0.5) {
                let (u, v) = (r.random_range(-0.3..1.3), r.random_range(-0.3..1.3));
                a + u * (b - a) + v * (c - a) + r.random_range(-1.0..1.0) * n.normalize()
            } else {
                vec(&mut r, 2.0)
            };
            cases.push([f32ed(p), a, b, c]);
        }
    }
    let input: Vec<TriCase> = cases
        .iter()
        .map(|[p, a, b, c]| TriCase {
            p: v4(*p, 0.0),
            a: v4(*a, 0.0),
            b: v4(*b, 0.0),
            c: v4(*c, 0.0),
        })
        .collect();
    let k = Kernel::new(
        &gpu,
        "triangle_points",
        include_str!("kernels/triangle_points.wgsl"),
        "main",
        &[Access::Read, Access::ReadWrite, Access::Uniform],
    );
    let inb = kernel::storage(&gpu, "cases", &input).unwrap();
    let outb = kernel::zeroed::<TriOut>(&gpu, "outs", input.len()).unwrap();
    let u = kernel::uniform(
        &gpu,
        "globals",
        &TriGlobals {
            count: input.len() as u32,
            pad: [0; 3],
        },
    );
    k.run(&gpu, &k.bind(&gpu, &[&inb, &outb, &u]), input.len() as u32);
    let outs = kernel::read::<TriOut>(&gpu, &outb, input.len()).unwrap();

    // Tolerance: the point is a corner plus two sides scaled by barycentric ratios, numbers
    // up to S (the largest coordinate, ≤ 3.5); the ratios are quotients of products of
    // dot products whose relative f32 error grows with the triangle's condition
    // κ = longest²/|ab × ac| (≥ 1.15, ≤ 100 by the sliver bound), so 16·2⁻²⁴·S·κ. A point
    // within 10⁻⁵·S of a region boundary may land on the other side in f32; for those only
    // the point is checked.
    let (mut checked, mut by_kind) = (0, [0usize; 3]);
    let mut worst = 0.0f64;
    for ([p, a, b, c], out) in cases.iter().zip(&outs) {
        let (q, f) = closest_point_on_triangle(*p, *a, *b, *c);
        let s = [p, a, b, c]
            .iter()
            .map(|v| v.abs().max_element())
            .fold(1.0, f64::max);
        let longest = (*b - *a)
            .length()
            .max((*c - *b).length())
            .max((*a - *c).length());
        let area2 = (*b - *a).cross(*c - *a).length();
        let kappa = if area2 > 0.0 {
            longest * longest / area2
        } else {
            1.0
        };
        let tol = 16.0 * U * s * kappa;
        let err = (dv(out.point) - q).length();
        worst = worst.max(err / tol);
        assert!(err < tol, "{p} on {a} {b} {c}: GPU {:?} CPU {q}", out.point);
        let eps = 1e-5 * s;
        let tie = [
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            -DVec3::X,
            -DVec3::Y,
            -DVec3::Z,
        ]
        .iter()
        .any(|d| closest_point_on_triangle(*p + eps * *d, *a, *b, *c).1 != f);
        if tie {
            continue;
        }
        checked += 1;
        by_kind[match f {
            Feature::Face => 0,
            Feature::Edge(_) => 1,
            Feature::Vertex(_) => 2,
        }] += 1;
        assert_eq!(out.feature[0], feature_code(f), "{p} on {a} {b} {c}");
    }
    eprintln!("triangle: {checked} checked, face/edge/vertex {by_kind:?}, worst point error {worst:.2} of tolerance");
    assert!(
        checked > 8000 && by_kind.iter().all(|&k| k > 500),
        "{by_kind:?}"
    );
}

// ---------------------------------------------------------------------------------------
// The history slots

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Sequence {
    features: [u32; 8],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Kept {
    slots: [u32; 4],
    springs: [[f32; 4]; 4],
    count: [u32; 4],
}

#[test]
fn slots_keep_the_lowest_features_whatever_order_the_contacts_come_in() {
    // The CPU files its contacts sorted by feature, the first WALL_SLOTS into the slots; the
    // GPU's come in triangle order (an edge's id exceeds every face's), so keep_in_slots
    // must give the same slots from any order, displacing a higher feature for a lower one.
    let Some(gpu) = gpu() else { return };
    let mut r = rng(5);
    let sequences: Vec<Sequence> = (0..4096)
        .map(|_| {
            let len = r.random_range(0..=8);
            let mut pool: Vec<u32> = (0..20).collect();
            let mut features = [NO_FEATURE; 8];
            for f in features.iter_mut().take(len) {
                *f = pool.swap_remove(r.random_range(0..pool.len()));
            }
            Sequence { features }
        })
        .collect();
    let k = Kernel::auto(
        &gpu,
        "wall_slots",
        &format!(
            "{}\n{}",
            icedem_gpu::stages::structure::WGSL,
            include_str!("kernels/wall_slots.wgsl")
        ),
        "main",
    );
    let inb = kernel::storage(&gpu, "sequences", &sequences).unwrap();
    let outb = kernel::zeroed::<Kept>(&gpu, "kept", sequences.len()).unwrap();
    k.run(
        &gpu,
        &k.bind_at(&gpu, &[(20, &inb), (21, &outb)]),
        sequences.len() as u32,
    );
    let kept = kernel::read::<Kept>(&gpu, &outb, sequences.len()).unwrap();
    let mut displaced = 0;
    for (q, out) in sequences.iter().zip(&kept) {
        let mut sorted: Vec<u32> = q
            .features
            .iter()
            .copied()
            .filter(|&f| f != NO_FEATURE)
            .collect();
        let len = sorted.len();
        // A contact displaced another when a lower one arrives after the slots filled.
        displaced +=
            (4..len).any(|k| q.features[k] < *q.features[..k].iter().max().unwrap()) as usize;
        sorted.sort_unstable();
        let mut slots = [NO_FEATURE; WALL_SLOTS];
        slots[..len.min(WALL_SLOTS)].copy_from_slice(&sorted[..len.min(WALL_SLOTS)]);
        assert_eq!(out.slots, slots, "{:?}", q.features);
        assert_eq!(
            out.count[..2],
            [
                len.saturating_sub(WALL_SLOTS) as u32,
                len.min(WALL_SLOTS) as u32
            ]
        );
        for (s, f) in out.springs.iter().zip(slots) {
            let want = if f == NO_FEATURE {
                [0.0; 4]
            } else {
                [f as f32, 2.0 * f as f32, 0.0, 0.0]
            };
            assert_eq!(*s, want, "{:?}", q.features);
        }
    }
    assert!(displaced > 500, "{displaced} sequences displaced a slot");
}

// ---------------------------------------------------------------------------------------
// The CPU stage, mirrored

/// What one particle's structure contacts give (Simulation::structure_contacts's outputs).
#[derive(Debug, Clone, Copy, Default)]
struct CpuOut {
    /// Force on the particle [N].
    f: DVec3,
    /// Torque on the particle [N·m].
    t: DVec3,
    /// Ice force on the structure [N].
    force: DVec3,
    /// Its moment about the reference point [N·m].
    moment: DVec3,
    /// Contacts, and those that found no slot [-].
    contacts: u32,
    overflows: u32,
    /// Σ|contact force| [N], the scale of the tolerances.
    abs_force: f64,
}

/// The structure's pose over a step (simulation/structure.rs's StructurePose).
#[derive(Clone, Copy)]
struct Pose {
    displacement: DVec3,
    velocity: DVec3,
    /// The moment reference, displaced with the structure [m].
    reference: DVec3,
}

/// `Simulation::structure_contacts` (private) without panels: the contacts found as the
/// engine finds them, their loads from the engine's own `wall_contacts`, summed as the
/// engine sums them.
#[allow(clippy::too_many_arguments)]
fn cpu_structure(
    mesh: &TriMesh,
    grid: &MeshGrid,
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
        |_, load| {
            let fc = load.force;
            out.f += fc;
            out.t += load.torque;
            out.force -= fc;
            out.moment += (load.point - pose.reference).cross(-fc);
            if let Some(roll) = load.roll {
                out.t += roll;
                out.moment -= roll;
            }
            out.contacts += 1;
            out.abs_force += fc.length();
        },
    );
    out.overflows += history.overflows as u32;
    *slots = history.slots;
    *springs = history.springs;
    out
}

// ---------------------------------------------------------------------------------------
// The model and its particles

fn level_cone() -> Model {
    let t = templates::find("level-cone").expect("shipped template");
    // The elastic contact, which the test's mirror of the stage computes (the crushing
    // contact's parity is parity_crushing.rs).
    let mut s = parse(t.source, "level-cone").expect("template parses");
    s.element.crushing = None;
    build(&s).expect("template builds")
}

/// `n` seeded particles of the sheet's kind near the cone's surface (shifted by `shift`
/// [m]): centres one radius, give or take −2..5 mm, out from a point of a face, an edge or a
/// vertex (a tenth at the apexes of the caps), along the face normal, or the mean of the
/// normals around the edge or vertex, tilted by up to ~30° (~17° at edges and vertices);
/// none touching another or deeper than 6 mm in the cone; moving up to ~1.5 m/s, mostly
/// towards it.
fn particles(
    model: &Model,
    grid: &MeshGrid,
    seed: u64,
    n: usize,
    shift: DVec3,
) -> Vec<ParticleInit> {
    let mesh = &model.mesh;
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
    let valence = |v: u32| mesh.edges.iter().filter(|e| e.contains(&v)).count();
    let apexes: Vec<u32> = (0..mesh.vertices.len() as u32)
        .filter(|&v| valence(v) > 12)
        .collect();
    assert!(!apexes.is_empty(), "the cone's caps have no apex");
    let mut r = rng(seed);
    let mut out: Vec<ParticleInit> = Vec::with_capacity(n);
    let mut found = Vec::new();
    while out.len() < n {
        let t = r.random_range(0..mesh.triangles.len());
        let corners = mesh.triangle_vertices(t);
        let (q, dir) = match r.random_range(0..10) {
            0 => {
                let v = apexes[r.random_range(0..apexes.len())] as usize;
                (
                    mesh.vertices[v],
                    vertex_normal[v].normalize() + vec(&mut r, 0.3),
                )
            }
            1..=3 => {
                let (a, b) = (r.random_range(0.05..0.9), r.random_range(0.05..0.9));
                let (a, b) = if a + b > 0.95 {
                    (1.0 - a, 1.0 - b)
                } else {
                    (a, b)
                };
                let q = corners[0] + a * (corners[1] - corners[0]) + b * (corners[2] - corners[0]);
                (q, mesh.normals[t] + vec(&mut r, 0.6))
            }
            4..=6 => {
                let k = r.random_range(0..3);
                let s = r.random_range(0.05..0.95);
                let q = corners[k] + s * (corners[(k + 1) % 3] - corners[k]);
                let e = mesh.triangle_edges[t][k] as usize;
                (q, edge_normal[e].normalize() + vec(&mut r, 0.3))
            }
            _ => {
                let v = mesh.triangles[t][r.random_range(0..3)] as usize;
                (
                    mesh.vertices[v],
                    vertex_normal[v].normalize() + vec(&mut r, 0.3),
                )
            }
        };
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
// The stage on the GPU, stepped beside the engine

/// The particle columns on the device.
struct Columns {
    cell: wgpu::Buffer,
    offset: wgpu::Buffer,
    velocity: wgpu::Buffer,
    omega: wgpu::Buffer,
}

/// What the engine feeds the stage each step.
struct Frame<'a> {
    x: &'a [DVec3],
    v: &'a [DVec3],
    w: &'a [DVec3],
    r: &'a [f64],
    m: &'a [f64],
}

/// The columns' contents for `frame`, positions in cells of `l` [m].
struct HostColumns {
    cell: Vec<[i32; 4]>,
    offset: Vec<[f32; 4]>,
    velocity: Vec<[f32; 4]>,
    omega: Vec<[f32; 4]>,
}

fn columns(frame: &Frame, l: f64) -> HostColumns {
    let (cell, offset) = frame
        .x
        .iter()
        .zip(frame.r)
        .map(|(&x, &r)| {
            let (c, mut o) = position::split(x, l);
            o[3] = r as f32;
            (c, o)
        })
        .unzip();
    HostColumns {
        cell,
        offset,
        velocity: frame
            .v
            .iter()
            .zip(frame.m)
            .map(|(&v, &m)| v4(v, m as f32))
            .collect(),
        omega: frame.w.iter().map(|&w| v4(w, 0.0)).collect(),
    }
}

/// Largest error seen, as a fraction of its tolerance, per quantity.
#[derive(Default, Debug)]
struct Worst {
    force: f64,
    torque: f64,
    spring: f64,
    reaction: f64,
    moment: f64,
}

/// What a run beside the engine saw.
#[derive(Default, Debug)]
struct Stats {
    /// Worst error / tolerance at the first step and at the last.
    first: Worst,
    last: Worst,
    /// Particle-steps with contacts compared, and left out as near ties (or after one, until
    /// the particle's history is empty on both sides again) [-].
    compared: usize,
    left_out: usize,
    /// Slot features compared, face / edge / vertex, over all steps [-].
    kinds: [usize; 3],
    /// Springs compared that were carried over from the step before [-].
    carried: usize,
    /// Particle-steps compared with several contacts [-].
    multi: usize,
    /// Contacts that found no history slot, over all steps [-].
    overflows: u64,
}

/// The level cone's model with `particles` for its ice, no bonds and no anchors, the cone
/// towed.
fn model_of(particles: Vec<ParticleInit>) -> Model {
    let mut m = level_cone();
    m.particles = particles;
    m.bonds.clear();
    m.bond_material.clear();
    m.anchors.clear();
    m.motion = StructureMotion::Towed(DVec3::new(0.4, -0.25, 0.05));
    m
}

/// Steps a Simulation of `model` (its cone displaced by `shift` [m] at the start) for
/// `steps` steps; each step the mirror and the GPU stage get the engine's state and are
/// compared.
fn run_beside_the_engine(model: &Model, steps: usize, shift: DVec3) -> Option<Stats> {
    let gpu = gpu()?;
    let n = model.particles.len();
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

    // Tolerances (module docs).
    let d_max = mesh
        .edges
        .iter()
        .map(|&[a, b]| mesh.vertices[a as usize].distance(mesh.vertices[b as usize]))
        .fold(0.0, f64::max);
    let eps_x = 8.0 * U * d_max;
    let lever = {
        let (lo, hi) = mesh.bounds();
        (hi - lo).length() + r_max
    };

    // The GPU side.
    let frame = Frame {
        x: &sim.position,
        v: &sim.velocity,
        w: &sim.omega,
        r: &radius,
        m: &mass,
    };
    let h = columns(&frame, l);
    let cols = Columns {
        cell: kernel::storage(&gpu, "cell", &h.cell).unwrap(),
        offset: kernel::storage(&gpu, "offset", &h.offset).unwrap(),
        velocity: kernel::storage(&gpu, "velocity", &h.velocity).unwrap(),
        omega: kernel::storage(&gpu, "omega", &h.omega).unwrap(),
    };
    let gpu_mesh = GpuMesh::new(&gpu, &mesh, &grid, l).unwrap();
    // The engine's status words, all clear (the stage runs).
    let status = kernel::zeroed::<u32>(&gpu, "status", 16).unwrap();
    let reference = model.structure_reference;
    let mut stage = StructureStage::new(
        &gpu,
        gpu_mesh,
        ParticleColumns {
            cell: &cols.cell,
            offset: &cols.offset,
            velocity: &cols.velocity,
            omega: &cols.omega,
            status: &status,
        },
        n as u32,
        &law,
        (dt, l, model.skin),
        GpuPose::new(shift, sim.structure_velocity, reference, l),
        Entries::All,
        None,
    )
    .unwrap();

    let mut slots = vec![[NO_FEATURE; WALL_SLOTS]; n];
    let mut springs = vec![[DVec3::ZERO; WALL_SLOTS]; n];
    let mut tainted = vec![false; n];
    let mut found = Vec::new();
    let mut stats = Stats::default();
    for step in 0..steps {
        let pose = Pose {
            displacement: sim.structure_displacement,
            velocity: sim.structure_velocity,
            reference: reference + sim.structure_displacement,
        };
        // The mirror on the engine's state, and which particles are near a tie.
        let old_slots = slots.clone();
        let cpu: Vec<CpuOut> = (0..n)
            .map(|i| {
                let c = sim.position[i] - pose.displacement;
                if near_tie(&mesh, &grid, c, radius[i], &mut found) {
                    tainted[i] = true;
                }
                cpu_structure(
                    &mesh,
                    &grid,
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
        let frame = Frame {
            x: &sim.position,
            v: &sim.velocity,
            w: &sim.omega,
            r: &radius,
            m: &mass,
        };
        let h = columns(&frame, l);
        gpu.queue
            .write_buffer(&cols.cell, 0, bytemuck::cast_slice(&h.cell));
        gpu.queue
            .write_buffer(&cols.offset, 0, bytemuck::cast_slice(&h.offset));
        gpu.queue
            .write_buffer(&cols.velocity, 0, bytemuck::cast_slice(&h.velocity));
        gpu.queue
            .write_buffer(&cols.omega, 0, bytemuck::cast_slice(&h.omega));
        stage.set_pose(
            &gpu,
            GpuPose::new(pose.displacement, pose.velocity, reference, l),
        );
        stage.run(&gpu);
        let loads = kernel::read::<GpuStructureLoad>(&gpu, stage.load(), n).unwrap();
        let g_slots = kernel::read::<[u32; 4]>(&gpu, stage.wall_slot(), n).unwrap();
        let g_springs =
            kernel::read::<[f32; 3]>(&gpu, stage.wall_spring(), n * WALL_SLOTS).unwrap();
        let total = kernel::read::<GpuStructurePart>(&gpu, &stage.total, 1).unwrap()[0];

        // The engine's step: the mirror's sums are its StepProbe, its overflows the
        // engine's (which pins WALL_SLOTS where slots overflow).
        let probe = sim.step_once();
        let (mut force, mut moment, mut contacts, mut abs) = (DVec3::ZERO, DVec3::ZERO, 0, 0.0);
        for c in &cpu {
            force += c.force;
            moment += c.moment;
            contacts += c.contacts;
            abs += c.abs_force;
            stats.overflows += c.overflows as u64;
        }
        assert_eq!(
            probe.structure_contacts, contacts,
            "step {step}: mirror vs engine"
        );
        assert_eq!(
            sim.wall_slot_overflows(),
            stats.overflows,
            "step {step}: overflows"
        );
        assert!(
            (probe.force - force).length() <= 1e-9 * abs
                && (probe.moment - moment).length() <= 1e-9 * abs * lever,
            "step {step}: engine {} {}, mirror {force} {moment}",
            probe.force,
            probe.moment
        );

        // A particle's share of the load on the structure, as sum_structure_chunks forms it
        // from its load (Newton's third law): −f, and −(c − ref) × f − t about the reference
        // (in f64 here, from the GPU's f32 load). Against the mirror's per-contact sums
        // Σ (p_k − ref) × (−f_k) below, this pins that identity too.
        let shares: Vec<(DVec3, DVec3)> = loads
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let from_reference = sim.position[i] - pose.displacement - reference;
                let f = dv3(g.force);
                (-f, -from_reference.cross(f) - dv3(g.torque))
            })
            .collect();

        // GPU against the mirror, particle by particle.
        let mut worst = Worst::default();
        for i in 0..n {
            let (c, g, share) = (&cpu[i], &loads[i], &shares[i]);
            if tainted[i] {
                stats.left_out += (c.contacts > 0) as usize;
                // Both histories empty: the two sides agree again from the next step on.
                tainted[i] = slots[i] != [NO_FEATURE; WALL_SLOTS] || g_slots[i] != slots[i];
                continue;
            }
            stats.compared += (c.contacts > 0) as usize;
            assert_eq!(
                g_slots[i], slots[i],
                "step {step}, particle {i}: slots GPU {:?} CPU {:?}",
                g_slots[i], slots[i]
            );
            assert_eq!(
                [g.contacts, g.overflows & 0xffff],
                [c.contacts, c.overflows],
                "step {step}, particle {i}: contacts"
            );
            let p = law.wall(radius[i], mass[i]);
            let tol_f = (p.kn + p.ks) * eps_x + 1e-5 * c.abs_force;
            let tol_t = radius[i] * tol_f + c.abs_force * eps_x;
            let tol_m = lever * tol_f + c.abs_force * (eps_x + 8.0 * U * lever);
            for (what, gpu_v, cpu_v, tol, w) in [
                ("force", dv3(g.force), c.f, tol_f, &mut worst.force),
                ("torque", dv3(g.torque), c.t, tol_t, &mut worst.torque),
                ("reaction", share.0, c.force, tol_f, &mut worst.reaction),
                ("moment", share.1, c.moment, tol_m, &mut worst.moment),
            ] {
                let err = (gpu_v - cpu_v).length();
                *w = w.max(err / tol);
                assert!(
                    err <= tol,
                    "step {step}, particle {i}: {what} GPU {gpu_v} CPU {cpu_v} \
                     (error {err:.3e}, tolerance {tol:.3e})"
                );
            }
            for k in 0..WALL_SLOTS {
                let (gs, cs) = (dv3(g_springs[WALL_SLOTS * i + k]), springs[i][k]);
                let tol = eps_x + 1e-5 * cs.length();
                let err = (gs - cs).length();
                worst.spring = worst.spring.max(err / tol);
                assert!(
                    err <= tol,
                    "step {step}, particle {i}, slot {k}: spring GPU {gs} CPU {cs}"
                );
                if slots[i][k] != NO_FEATURE && old_slots[i].contains(&slots[i][k]) {
                    stats.carried += 1;
                }
            }
            if c.contacts > 1 {
                stats.multi += 1;
            }
            for &f in slots[i].iter().filter(|&&f| f != NO_FEATURE) {
                stats.kinds[match mesh.feature(f) {
                    Some(MeshFeature::Face(_)) => 0,
                    Some(MeshFeature::Edge(_)) => 1,
                    _ => 2,
                }] += 1;
            }
        }
        // The GPU's sums of its shares (f32, chunks then total) against the same shares
        // formed and summed in f64: n additions of numbers up to Σ|share| each, and for the
        // moment the f32 rounding of each share's −(c − ref) × f − t: f and t are sums of
        // contact forces that may cancel (a sphere pressed from all sides), so their
        // rounding is that of Σ|f_k|, and the share's 6 ulp of (|c − ref| + r)·Σ|f_k|.
        let (mut gf, mut gm, mut gc) = (DVec3::ZERO, DVec3::ZERO, 0u32);
        let (mut abs_f, mut abs_m, mut formed) = (0.0, 0.0, 0.0);
        for (i, (g, share)) in loads.iter().zip(&shares).enumerate() {
            gf += share.0;
            gm += share.1;
            gc += g.contacts;
            abs_f += share.0.length();
            abs_m += share.1.length();
            let from_reference = sim.position[i] - pose.displacement - reference;
            formed += (from_reference.length() + radius[i]) * cpu[i].abs_force;
        }
        assert_eq!(total.count[0], gc, "step {step}: total contacts");
        let tol_f = 2.0 * U * n as f64 * abs_f;
        let tol_m = 2.0 * U * n as f64 * abs_m + 6.0 * U * formed;
        assert!(
            (dv(total.force) - gf).length() <= tol_f,
            "step {step}: total force GPU {:?}, its shares {gf}",
            total.force
        );
        assert!(
            (dv(total.moment) - gm).length() <= tol_m,
            "step {step}: total moment GPU {:?}, its shares {gm} (tolerance {tol_m:.3e})",
            total.moment
        );
        if step == 0 {
            stats.first = worst;
        } else {
            stats.last = worst;
        }
    }
    eprintln!("shift {shift}: {n} particles, {steps} steps, D = {d_max:.3} m, εx = {eps_x:.2e} m: {stats:?}");
    Some(stats)
}

/// The run must exercise every feature kind, carried history and creases (several
/// contacts), and leave few contacts out as near ties.
fn assert_coverage(s: &Stats, kinds: [usize; 3], carried: usize, multi: usize) {
    assert!(s.left_out * 20 < s.compared, "{s:?}");
    assert!((0..3).all(|k| s.kinds[k] > kinds[k]), "{s:?}");
    assert!(s.carried > carried && s.multi > multi, "{s:?}");
}

#[test]
fn structure_stage_matches_the_cpu_on_the_level_cone() {
    let model = level_cone();
    let grid = MeshGrid::new(&model.mesh, 4.0 * R, R).expect("grid");
    let model = model_of(particles(&model, &grid, 21, 600, DVec3::ZERO));
    if let Some(s) = run_beside_the_engine(&model, 100, DVec3::ZERO) {
        assert_coverage(&s, [5000, 1000, 100], 10_000, 100);
    }
}

#[test]
fn same_contacts_one_kilometre_away_with_the_cone_towed_there() {
    let shift = DVec3::new(1000.0371, -999.9817, 0.0);
    let model = level_cone();
    let grid = MeshGrid::new(&model.mesh, 4.0 * R, R).expect("grid");
    let model = model_of(particles(&model, &grid, 22, 300, shift));
    if let Some(s) = run_beside_the_engine(&model, 30, shift) {
        assert_coverage(&s, [1000, 300, 30], 2000, 30);
    }
}

#[test]
fn a_sphere_through_the_shaft_overflows_its_slots_as_on_the_cpu() {
    // A 0.305 m sphere on the axis of the shaft above the cone (radius 0.3 m, 1 m tall, 48 facets, apothem 0.2994 m) is
    // within one radius of every facet from inside: 48 face contacts, the 4 lowest ids in
    // the slots and 44 overflows per step (the engine's count pins WALL_SLOTS). At 30 % of
    // the shaft's height its projections lie inside the lower triangle of each quad, clear
    // of the diagonals.
    let model = level_cone();
    let shaft: Vec<f64> = model
        .mesh
        .vertices
        .iter()
        .filter(|v| (v.x.hypot(v.y) - 0.3).abs() < 1e-9 && v.z > 0.0)
        .map(|v| v.z)
        .collect();
    let (lo, hi) = shaft
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    assert!(hi - lo > 0.9, "the template's shaft changed: {lo}..{hi}");
    let proto = model.particles[0];
    let (r, k) = (0.305, 0.305 / R);
    let big = ParticleInit {
        position: DVec3::new(0.004, -0.003, lo + 0.3 * (hi - lo)),
        velocity: DVec3::new(0.3, 0.1, -0.2),
        radius: r,
        mass: proto.mass * k.powi(3),
        inertia: proto.inertia * k.powi(5),
        volume: proto.volume * k.powi(3),
        ..proto
    };
    let model = model_of(vec![big]);
    if let Some(s) = run_beside_the_engine(&model, 3, DVec3::ZERO) {
        assert_eq!(s.compared, 3, "{s:?}");
        assert_eq!(s.overflows, 3 * 44, "{s:?}");
    }
}
