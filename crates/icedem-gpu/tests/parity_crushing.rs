//! Rule pinned: the crushing contact at the structure (SPEC §2.4b) on the GPU follows the CPU
//! engine within stated tolerances:
//!
//! - `crushing.wgsl`'s patch area and shrink are the CPU's to f32 accuracy;
//! - a particle pressed into a wall at constant speed is held at pc·A of its own radius and
//!   overlap every step, at the CPU's force, and loses the CPU's volume;
//! - an unbonded column driven into a wall loses the same particles at the same steps (±1),
//!   with the CPU's crushed volume and mean force;
//! - a bonded sheet crushing against the level-cylinder template's cylinder gives the CPU's
//!   mean and peak load, breaks by mode and removed particles as statistics;
//! - a GPU checkpoint holding crushed and removed particles restores on the GPU (the same
//!   state back) and on the CPU, and both go on from it.

mod common;

use bytemuck::{Pod, Zeroable};
use common::*;
use glam::DVec3;
use icedem::assemble::build;
use icedem::engine::Simulation;
use icedem::model::Model;
use icedem::physics::crushing::{patch_area, shrink};
use icedem::scenario::{self, templates, Crushing};
use icedem_gpu::engine::GpuEngine;
use icedem_gpu::{kernel, position};
use rand::Rng;
use std::f64::consts::PI;

const D: f64 = 0.1;
const PC: f64 = icedem::validation::analytic::crushing::PC;

/// The column of `icedem validate`'s crushing case (`column_model`: spheres of d = 0.1 m
/// stacked on the flat top of a cylinder, no bonds, water or gravity, all moving down at
/// `speed` [m/s], the first `gap` [m] above it, pc = [`PC`], removal below `removal`), moved
/// 10 m back along x with its structure to stand on the origin, and without panels (neither
/// changes the physics; the structure stage on lavapipe runs some 30 times slower with the
/// column at x = 9.58 m, as with the denormal arithmetic of some roundings, and the
/// per-panel sums cost most of a step here). Returns the model and the wall point under it.
fn column(length: f64, removal: f64, gap: f64, speed: f64) -> (Model, DVec3) {
    let (mut model, centroid) =
        icedem::validation::analytic::crushing::column_model(length, removal, gap, speed, false)
            .expect("the column builds");
    model.panels = None;
    let back = DVec3::new(-10.0, 0.0, 0.0);
    let vertices = model.mesh.vertices.iter().map(|v| *v + back).collect();
    model.mesh =
        icedem::model::mesh::TriMesh::new(vertices, model.mesh.triangles.clone()).expect("mesh");
    model.structure_reference += back;
    for p in model.particles.iter_mut() {
        p.position += back;
    }
    (model, centroid + back)
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ShrinkCase {
    /// (r [m], overlap [m], remaining [-], lost [m³]).
    q: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ShrinkOut {
    /// (patch area [m²], radius [m], scale [-], remaining [-]).
    a: [f32; 4],
    /// (removed 0/1, 0, 0, 0).
    b: [u32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ShrinkGlobals {
    count: u32,
    removal_fraction: f32,
    pad: [u32; 2],
}

#[test]
fn patch_area_and_shrink_are_the_cpus_to_f32_accuracy() {
    let Some(gpu) = gpu() else {
        return;
    };
    let mut rng = rng(21);
    let fraction = 0.1;
    let mut cases = Vec::new();
    for k in 0..4000 {
        let r: f64 = rng.random_range(0.01..0.2);
        // Overlaps from touching to past the centre; losses from a step's 10⁻⁷ of the volume
        // to more than the sphere.
        let overlap = r * rng.random_range(-0.1..1.3);
        let remaining: f64 = rng.random_range(0.05..=1.0);
        let v = 4.0 / 3.0 * PI * r.powi(3);
        let lost = v * match k % 4 {
            0 => 10f64.powf(rng.random_range(-7.0..-2.0)),
            1 => rng.random_range(0.0..0.1),
            2 => rng.random_range(0.0..1.2),
            _ => 0.0,
        };
        cases.push((r as f32, overlap as f32, remaining as f32, lost as f32));
    }
    let inputs: Vec<ShrinkCase> = cases
        .iter()
        .map(|&(r, o, m, l)| ShrinkCase { q: [r, o, m, l] })
        .collect();
    let got: Vec<ShrinkOut> = run_kernel(
        &gpu,
        "crushing_points",
        include_str!("kernels/crushing_points.wgsl"),
        &inputs,
        &ShrinkGlobals {
            count: inputs.len() as u32,
            removal_fraction: fraction as f32,
            pad: [0; 2],
        },
    );
    let (mut worst_area, mut worst_radius, mut worst_scale) = (0.0f64, 0.0f64, 0.0f64);
    let mut split = 0;
    for (&(r, o, m, l), g) in cases.iter().zip(&got) {
        // The CPU on the f32 inputs.
        let (r, o, m, l) = (r as f64, o as f64, m as f64, l as f64);
        let a = patch_area(r, o);
        let s = shrink(r, m, l, fraction);
        let rel = |gpu: f32, cpu: f64, scale: f64| (gpu as f64 - cpu).abs() / scale;
        worst_area = worst_area.max(rel(g.a[0], a, (PI * r * r).max(1e-30)));
        // A removal decided within rounding of the fraction may differ.
        let near = (s.remaining - fraction).abs() < 1e-5 || s.scale < 1e-5;
        if (g.b[0] != 0) != s.removed {
            assert!(near, "removal differs at r {r}, remaining {m}, lost {l}");
            split += 1;
            continue;
        }
        if s.removed {
            continue;
        }
        worst_radius = worst_radius.max(rel(g.a[1], s.radius, r));
        worst_scale = worst_scale.max(rel(g.a[2], s.scale, 1.0));
        assert!(
            (g.a[3] as f64 - s.remaining).abs() <= 4.0 * ulp32(s.remaining) + 1e-7 * m,
            "remaining {} vs {}",
            g.a[3],
            s.remaining
        );
    }
    eprintln!(
        "patch area within {worst_area:.1e} of πR², radius within {worst_radius:.1e} of R, scale within {worst_scale:.1e}; {split} removals within rounding of the fraction"
    );
    // A few f32 roundings (2⁻²⁴ = 6·10⁻⁸ each); pow's error where x ≥ 10⁻² stays within 10⁻⁶.
    assert!(worst_area < 5e-7, "patch area {worst_area:e}");
    assert!(worst_radius < 1e-6, "radius {worst_radius:e}");
    assert!(worst_scale < 5e-7, "scale {worst_scale:e}");
}

#[test]
fn a_particle_pressed_at_constant_speed_is_held_at_pc_a_as_on_the_cpu() {
    let Some(gpu) = gpu() else {
        return;
    };
    let speed = 1.0;
    let (mut model, wall) = column(D, 0.01, 0.0, speed);
    assert_eq!(model.particles.len(), 1);
    // So heavy that the wall's force does not slow it: constant speed.
    model.particles[0].mass = 1e12;
    model.particles[0].inertia = 1e10;
    let r0 = model.particles[0].radius;
    let mut sim = Simulation::new(&model, 1).unwrap();
    let mut e = GpuEngine::new(gpu, &model).unwrap();
    let dt = sim.dt;
    // Press in to δ ≈ 0.1 R.
    let steps = (0.1 * r0 / (speed * dt)) as u64;
    let (mut own, mut cpu_dev) = (0.0f64, 0.0f64);
    // The volume the GPU's own states sweep, Σ A(R, δ)·δ̇·Δt (in f64).
    let mut swept = 0.0;
    let mut capped = 0;
    for _ in 0..steps {
        // The GPU's own radius, overlap and speed before the step.
        let cell = kernel::read::<[i32; 4]>(&e.gpu, &e.state.cell, 1).unwrap()[0];
        let offset = kernel::read::<[f32; 4]>(&e.gpu, &e.state.offset, 1).unwrap()[0];
        let v = e.read_vectors(&e.state.velocity).unwrap()[0];
        let (x, r) = (position::join(cell, offset, e.state.l), offset[3] as f64);
        let overlap = r - (x.z - wall.z);
        let p = sim.step_once();
        e.advance(1, |_, _| true).unwrap();
        let g = e.take_probes()[0];
        if g.crushing_contacts == 0 {
            assert!(overlap < 1e-6, "no held contact at δ = {overlap:e} m");
            continue;
        }
        capped += 1;
        let fg = -g.force.z;
        // Fn = pc·A of the GPU's radius and overlap: the held force carries all of it.
        let area = patch_area(r, overlap);
        own = own.max((fg - PC * area).abs() / (PC * area));
        swept += area * -v.z * dt;
        assert!((g.crushing_force - g.force).length() <= 1e-6 * g.force.length());
        // The CPU's force, the same step.
        let fc = -p.force.z;
        cpu_dev = cpu_dev.max((fg - fc).abs() / fc);
    }
    let (vg, vc) = (e.crushing().volume, sim.crushed_volume);
    let depth = |z: f64| r0 - (z - wall.z);
    let (dg, dc) = (depth(e.positions().unwrap()[0].z), depth(sim.position[0].z));
    eprintln!(
        "{capped} held steps of {steps}: GPU Fn within {own:.2e} of pc·A of its own R and δ, within {cpu_dev:.2e} of the CPU's; crushed {vg:.6e} m³, {:.2e} from what its own states sweep, {:.2e} from the CPU's {vc:.6e}; depth {dg:.6e} m ({:.2e} from the CPU's)",
        (vg - swept) / swept,
        (vg - vc) / vc,
        (dg - dc) / dc
    );
    assert!(capped > 500, "{capped} held steps");
    // Tolerances. The law holds on the GPU's own state to f32 rounding (measured on
    // lavapipe: 1.8·10⁻⁷; the overlap, a difference of offsets, is exact here), and the
    // crushed volume is what its states sweep, to f32 rounding (5·10⁻⁸).
    assert!(own < 1e-5, "GPU Fn vs pc·A of its own state: {own:e}");
    assert!(
        (vg - swept).abs() < 1e-6 * swept,
        "crushed {vg:e} vs swept {swept:e} m³"
    );
    // Against the CPU: the f32 offset rounds each step's v·Δt (5·10⁻⁶ m at an offset of
    // 0.05 m) alike, by up to 2⁻²⁹ m = 3.7·10⁻⁴ of it, so the GPU's particle runs up to that
    // fraction behind or ahead of the CPU's (measured on lavapipe: 1.6·10⁻⁴ behind), and its
    // δ, A, Fn and crushed volume with it.
    assert!(cpu_dev < 1e-3, "GPU Fn vs CPU: {cpu_dev:e}");
    assert!((vg - vc).abs() < 1e-3 * vc, "crushed {vg:e} vs {vc:e} m³");
    // The radius follows the crushed volume as on the CPU.
    let rg = e.crushed_particles().unwrap()[0].radius;
    assert!(
        (rg - sim.radius[0]).abs() < 1e-6 * r0,
        "radius {rg} vs {}",
        sim.radius[0]
    );
}

/// Steps at which each particle was removed, by particle (`None`: not removed).
type Removals = Vec<Option<u64>>;

#[test]
fn a_column_driven_into_a_wall_loses_the_cpus_particles_at_the_cpus_steps() {
    let Some(gpu) = gpu() else {
        return;
    };
    let removal = 0.1;
    let speed = 5.0;
    let (mut model, _) = column(6.0 * D, removal, 1e-4, speed);
    let n = model.particles.len();
    // The top particle drives the column at constant speed.
    model.particles[n - 1].mass = 1e12;
    model.particles[n - 1].inertia = 1e10;
    let r = model.particles[0].radius;
    let mut sim = Simulation::new(&model, 1).unwrap();
    let mut e = GpuEngine::new(gpu, &model).unwrap();
    // Four diameters: four particles crushed.
    let steps = (8.0 * r / (speed * sim.dt)) as u64;
    let mut cpu_removed: Removals = vec![None; n];
    let mut cpu_fz = 0.0;
    for k in 0..steps {
        cpu_fz += -sim.step_once().force.z;
        for (i, at) in cpu_removed.iter_mut().enumerate() {
            if at.is_none() && sim.is_removed(i) {
                *at = Some(k);
            }
        }
    }
    // The GPU in batches, one step at a time within a step of each CPU removal, so that its
    // removals are seen at their step.
    let near = |k: u64| {
        cpu_removed
            .iter()
            .flatten()
            .any(|&c| k + 1 >= c && k <= c + 1)
    };
    let mut gpu_removed: Removals = vec![None; n];
    let mut gpu_fz = 0.0;
    let mut k = 0;
    while k < steps {
        let mut run = 1;
        while k + run < steps && !near(k) && !near(k + run) && run < 64 {
            run += 1;
        }
        let before = e.crushing().removed;
        e.advance(run, |_, _| true).unwrap();
        k += run;
        gpu_fz += e.take_probes().iter().map(|p| -p.force.z).sum::<f64>();
        if e.crushing().removed > before {
            let flags = e.flags().unwrap();
            for (i, at) in gpu_removed.iter_mut().enumerate() {
                if at.is_none() && flags[i] & 4 != 0 {
                    // The last step of the run.
                    *at = Some(k - 1);
                }
            }
        }
    }
    let (mg, mc) = (gpu_fz / steps as f64, cpu_fz / steps as f64);
    let (vg, vc) = (e.crushing().volume, sim.crushed_volume);
    let (rvg, rvc) = (e.crushing().removed_volume, sim.removed_volume);
    eprintln!(
        "{steps} steps: removed at {gpu_removed:?} (CPU {cpu_removed:?}); crushed {vg:.6e} m³ (CPU {vc:.6e}), removed with {rvg:.6e} m³ (CPU {rvc:.6e}); mean Fz {mg:.2} N (CPU {mc:.2})"
    );
    assert!(sim.removed_particles >= 3, "the case must remove particles");
    assert_eq!(e.crushing().removed, sim.removed_particles);
    for (i, (g, c)) in gpu_removed.iter().zip(&cpu_removed).enumerate() {
        match (g, c) {
            (Some(g), Some(c)) => assert!(g.abs_diff(*c) <= 1, "particle {i} at {g} vs {c}"),
            (None, None) => {}
            _ => panic!("particle {i} removed at {g:?} vs {c:?}"),
        }
    }
    // Tolerances: the removals fall on the CPU's steps, so what differs is f32 rounding of
    // each step's crushed volume (10⁻⁶) and of the positions at each removal.
    assert!((vg - vc).abs() < 1e-3 * vc, "crushed {vg:e} vs {vc:e} m³");
    assert!(
        (rvg - rvc).abs() < 1e-3 * rvc,
        "removed {rvg:e} vs {rvc:e} m³"
    );
    assert!((mg - mc).abs() < 0.01 * mc, "mean Fz {mg} vs {mc} N");
    // Removed particles are held still with radius 0, out of every contact.
    let v = e.read_vectors(&e.state.velocity).unwrap();
    let crushed = e.crushed_particles().unwrap();
    for c in &crushed {
        if gpu_removed[c.particle as usize].is_some() {
            assert_eq!(c.radius, 0.0);
            assert_eq!(c.remaining, 0.0);
            assert_eq!(v[c.particle as usize], DVec3::ZERO);
        }
    }
}

/// The level-cylinder template's sheet cut to 1.5 m × 1.5 m in front of the cylinder,
/// drifting at `speed` [m/s] from the start and moved until it would overlap the cylinder,
/// then 5 mm back (icedem/tests/golden.rs's `case`), with the crushing contact at pc = 1 MPa
/// removing particles below `removal` of their volume.
fn sheet_case(speed: f64, removal: f64) -> Model {
    let t = templates::find("level-cylinder").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let mut s = scenario::parse(&text, "level-cylinder.toml").expect("template validates");
    s.element.crushing = Some(Crushing {
        pressure: Some(1e6),
        pressure_area_exponent: 0.0,
        removal_fraction: removal,
    });
    s.ice.level.as_mut().expect("level ice").velocity.x = speed;
    build(&touching(s)).expect("builds")
}

#[test]
fn a_bonded_sheet_crushing_on_the_cylinder_follows_the_cpu() {
    let Some(gpu) = gpu() else {
        return;
    };
    let m = sheet_case(SHEET_SPEED, SHEET_REMOVAL);
    let steps = SHEET_STEPS;
    let mut sim = Simulation::new(&m, 1).unwrap();
    let mut cpu_fx = Vec::new();
    let mut cpu_held = 0u64;
    sim.run(steps, |_, p| {
        cpu_fx.push(p.force.x);
        cpu_held += p.crushing_contacts as u64;
    });
    let mut e = GpuEngine::new(gpu, &m).unwrap();
    e.advance(steps, |_, _| true).unwrap();
    let probes = e.take_probes();
    let gpu_fx: Vec<f64> = probes.iter().map(|p| p.force.x).collect();
    let gpu_held: u64 = probes.iter().map(|p| p.crushing_contacts as u64).sum();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let peak = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (g, c) = (
        e.crushing(),
        icedem::model::backend::Backend::crushing(&sim),
    );
    eprintln!(
        "{} particles, {steps} steps: mean Fx {:.1} N (CPU {:.1}); peak {:.1} N (CPU {:.1}); broken {:?} (CPU {:?}); removed {} (CPU {}); crushed {:.4e} m³ (CPU {:.4e}); held contact-steps {gpu_held} (CPU {cpu_held})",
        m.particles.len(),
        mean(&gpu_fx),
        mean(&cpu_fx),
        peak(&gpu_fx),
        peak(&cpu_fx),
        e.broken_by_mode,
        sim.broken_by_mode,
        g.removed,
        c.removed,
        g.volume,
        c.volume,
    );
    // Tolerances: those of parity_level_cone (the loads as statistics of two realisations of
    // the same fracture), the breaks by mode and the removed particles within 15 % (+2 for
    // the small counts). Held at pc = 1 MPa the sheet does not break in bending here: its
    // bonds end only with the particles crushed away, and the two runs stay close (measured
    // on lavapipe: mean and peak Fx within 10⁻⁴, the same 4 removals and 12 breaks, the same
    // held contacts, the crushed volume within 10⁻⁴).
    let (gm, cm) = (mean(&gpu_fx), mean(&cpu_fx));
    assert!((gm - cm).abs() < 0.05 * cm.abs(), "mean Fx {gm} vs {cm}");
    let (gp, cp) = (peak(&gpu_fx), peak(&cpu_fx));
    assert!((gp - cp).abs() < 0.05 * cp, "peak Fx {gp} vs {cp}");
    let close = |a: u64, b: u64| a.abs_diff(b) as f64 <= 0.15 * b as f64 + 2.0;
    for (k, (a, b)) in e.broken_by_mode.iter().zip(&sim.broken_by_mode).enumerate() {
        assert!(close(*a, *b), "mode {k}: broken {a} vs {b}");
    }
    assert!(c.removed > 0, "the case must remove particles");
    assert!(
        sim.broken_by_mode[3] > 0,
        "removed particles break their bonds in mode crushing"
    );
    assert!(
        close(g.removed, c.removed),
        "removed {} vs {}",
        g.removed,
        c.removed
    );
    assert!(
        (g.volume - c.volume).abs() < 0.05 * c.volume,
        "crushed {:e} vs {:e} m³",
        g.volume,
        c.volume
    );
}

/// The sheet's drift [m/s], removal fraction [-] and steps [-]: fast enough, and a removal
/// early enough, that particles at the face are crushed away within the steps (the face
/// advances 6 cm, about a particle radius; with the default fraction 0.1 none is removed
/// before the wall reaches a centre).
const SHEET_SPEED: f64 = 2.0;
const SHEET_REMOVAL: f64 = 0.8;
const SHEET_STEPS: u64 = 8000;

#[test]
fn a_gpu_checkpoint_with_crushed_particles_restores_on_the_gpu_and_the_cpu() {
    let Some(gpu) = gpu() else {
        return;
    };
    let speed = 5.0;
    let (mut model, _) = column(6.0 * D, 0.1, 1e-4, speed);
    let n = model.particles.len();
    model.particles[n - 1].mass = 1e12;
    model.particles[n - 1].inertia = 1e10;
    let r = model.particles[0].radius;
    let mut e = GpuEngine::new(gpu, &model).unwrap();
    // Past the first removal, into the second particle's crushing.
    let dt = e.dt;
    let first = (2.5 * r / (speed * dt)) as u64;
    e.advance(first, |_, _| true).unwrap();
    let state = e.engine_state().unwrap();
    assert!(state.removed_particles >= 1, "a particle removed");
    assert!(
        state
            .crushed
            .iter()
            .any(|c| c.remaining > 0.0 && c.remaining < 1.0),
        "a particle crushed and kept"
    );
    assert!(state.flags.iter().any(|&f| f & 4 != 0));
    // Through the checkpoint's serialized form, as a run's resume reads it.
    let bytes = postcard::to_allocvec(&state).unwrap();
    let state: icedem::model::state::EngineState = postcard::from_bytes(&bytes).unwrap();

    // On a fresh GPU engine: the same state back.
    let mut f = GpuEngine::new(gpu_or_panic(), &model).unwrap();
    f.restore_state(&state).unwrap();
    let back = f.engine_state().unwrap();
    assert_eq!(back.crushed, state.crushed);
    assert_eq!(back.flags, state.flags);
    assert_eq!(back.position, state.position);
    assert_eq!(back.wall_slot, state.wall_slot);
    assert_eq!(
        (
            back.crushed_volume,
            back.removed_volume,
            back.removed_particles
        ),
        (
            state.crushed_volume,
            state.removed_volume,
            state.removed_particles
        )
    );
    assert_eq!(back.crushing_pressure, state.crushing_pressure);

    // On the CPU: the crushed particles, flags and totals are the checkpoint's.
    let mut sim = Simulation::new(&model, 1).unwrap();
    sim.restore_state(state.clone()).unwrap();
    assert_eq!(sim.crushed_particles(), state.crushed);
    for i in 0..n {
        assert_eq!(sim.is_removed(i), state.flags[i] & 4 != 0);
    }
    assert_eq!(sim.removed_particles, state.removed_particles);

    // Both go on: the next particle is crushed away as by the uninterrupted GPU run.
    let more = (2.0 * r / (speed * dt)) as u64;
    e.advance(more, |_, _| true).unwrap();
    f.advance(more, |_, _| true).unwrap();
    sim.run(more, |_, _| {});
    let (a, b) = (e.crushing(), f.crushing());
    eprintln!(
        "resumed at step {first} with {} removed: after {more} more, uninterrupted GPU {} removed, {:.6e} m³; resumed GPU {}, {:.6e} m³; resumed CPU {}, {:.6e} m³",
        state.removed_particles,
        a.removed,
        a.volume,
        b.removed,
        b.volume,
        sim.removed_particles,
        sim.crushed_volume
    );
    assert!(a.removed > state.removed_particles);
    assert_eq!(a.removed, b.removed);
    assert_eq!(a.removed, sim.removed_particles);
    assert!((a.volume - b.volume).abs() < 1e-4 * a.volume);
    assert!((a.volume - sim.crushed_volume).abs() < 1e-3 * a.volume);
}

fn gpu_or_panic() -> icedem_gpu::Gpu {
    gpu().expect("checked by the caller")
}

#[test]
fn rolling_resistance_against_the_structure_follows_the_cpu_on_a_slope() {
    // Rule pinned too: the structure contact's rolling resistance (ContactParams::
    // with_wall_rolling, R* = r) on the GPU: a sphere on a slope above its rolling angle rolls
    // as on the CPU, one below rests as on the CPU.
    use icedem::validation::analytic::rolling::{slope_model, MU_R};
    if gpu().is_none() {
        return;
    }
    for theta in [10.0, 20.0] {
        let (model, _, down) = slope_model(theta, MU_R).unwrap();
        let start = model.particles[0].position;
        let mut sim = Simulation::new(&model, 1).unwrap();
        let mut e = GpuEngine::new(gpu_or_panic(), &model).unwrap();
        let steps = 16_000;
        sim.run(steps, |_, _| {});
        e.advance(steps, |_, _| true).unwrap();
        let cpu = (sim.position[0] - start).dot(down);
        let state = e.engine_state().unwrap();
        let gpu_travel = (state.position[0] - start).dot(down);
        let w_cpu = sim.omega[0].length();
        let w_gpu = state.omega[0].length();
        if theta.to_radians().tan() > MU_R {
            assert!(cpu > 1e-4, "the CPU sphere rolls: {cpu:e} m");
            // f32 positions and springs: the start of the rolling (the tangential spring
            // loading) differs by a few 1e-6 m, within 1 % of the travel at 16,000 steps
            // (measured 0.15 %).
            assert!(
                (gpu_travel / cpu - 1.0).abs() < 1e-2,
                "{gpu_travel:e} m vs {cpu:e} m"
            );
            assert!(
                (w_gpu / w_cpu - 1.0).abs() < 1e-2,
                "{w_gpu} vs {w_cpu} rad/s"
            );
        } else {
            assert!(
                cpu.abs() < 1e-5 && gpu_travel.abs() < 1e-5,
                "{gpu_travel:e} vs {cpu:e} m"
            );
        }
    }
}
