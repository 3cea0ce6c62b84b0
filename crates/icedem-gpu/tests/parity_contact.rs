//! Rule pinned: `contact.wgsl` computes the contact load of `icedem::physics::contact` to f32
//! accuracy on seeded random pair geometries, including sliding (friction cap) and rolling
//! resistance, and gives the same force for the same contact at the origin and 1 km away.

mod common;

use bytemuck::{Pod, Zeroable};
use common::*;
use glam::DVec3;
use icedem::physics::contact::{sphere_contact, Body, ContactParams};
use icedem_gpu::kernel::{self, Access, Kernel};
use icedem_gpu::physics::contact::GpuContactParams;
use icedem_gpu::position;
use rand::Rng;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Pair {
    cell_a: [i32; 4],
    offset_a: [f32; 4],
    cell_b: [i32; 4],
    offset_b: [f32; 4],
    va: [f32; 4],
    vb: [f32; 4],
    wa: [f32; 4],
    wb: [f32; 4],
    spring: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Out {
    force_a: [f32; 4],
    torque_a: [f32; 4],
    torque_b: [f32; 4],
    spring: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    params: GpuContactParams,
    dt: f32,
    l: f32,
    count: u32,
    pad: u32,
}

/// One pair as the CPU law sees it (f64) and its spring.
struct Case {
    a: Body,
    b: Body,
    spring: DVec3,
}

/// The ice template's particles: d = 0.125 m, E = 1 GPa, ρ = 910 kg/m³.
fn params(rolling: bool) -> (ContactParams, f64) {
    let r = 0.0625;
    let m = 910.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let k = icedem::physics::contact::particle_stiffness(1e9, r);
    let p = ContactParams::pair(k, k, m, m, 0.3, 0.5, 0.5);
    let inertia = 0.4 * m * r * r;
    let p = if rolling {
        p.with_rolling(0.3, r, r, inertia, inertia)
    } else {
        p
    };
    // Tbc/50, the engine's default step.
    let dt = icedem::physics::contact::contact_time(p.kn, m, 0.35) / 50.0;
    (p, dt)
}

/// Seeded pairs around `centre` [m]: overlaps from −0.5 % to 2 % of d (some apart),
/// velocities up to 2 m/s, spins up to 20 rad/s, springs up to 10⁻⁴ m (some past the cap).
fn cases(seed: u64, centre: DVec3, n: usize) -> Vec<Case> {
    let mut r = rng(seed);
    (0..n)
        .map(|_| {
            let ra = r.random_range(0.05..0.07);
            let rb = r.random_range(0.05..0.07);
            let overlap = r.random_range(-0.0006..0.0025);
            let n = unit(&mut r);
            let xa = centre + vec(&mut r, 0.3);
            Case {
                a: Body {
                    x: xa,
                    v: vec(&mut r, 2.0),
                    w: vec(&mut r, 20.0),
                    r: ra,
                },
                b: Body {
                    x: xa + n * (ra + rb - overlap),
                    v: vec(&mut r, 2.0),
                    w: vec(&mut r, 20.0),
                    r: rb,
                },
                spring: vec(&mut r, 1e-4),
            }
        })
        .collect()
}

/// Runs the cases on the GPU: per pair the force, torques, spring and whether it touched.
fn run_gpu(gpu: &icedem_gpu::Gpu, p: &ContactParams, dt: f64, cases: &[Case]) -> Vec<Out> {
    let l = position::cell_size(0.14);
    let pairs: Vec<Pair> = cases
        .iter()
        .map(|c| {
            let (cell_a, mut offset_a) = position::split(c.a.x, l);
            let (cell_b, mut offset_b) = position::split(c.b.x, l);
            offset_a[3] = c.a.r as f32;
            offset_b[3] = c.b.r as f32;
            Pair {
                cell_a,
                offset_a,
                cell_b,
                offset_b,
                va: v4(c.a.v, 0.0),
                vb: v4(c.b.v, 0.0),
                wa: v4(c.a.w, 0.0),
                wb: v4(c.b.w, 0.0),
                spring: v4(c.spring, 0.0),
            }
        })
        .collect();
    let globals = Globals {
        params: p.into(),
        dt: dt as f32,
        l: l as f32,
        count: pairs.len() as u32,
        pad: 0,
    };
    let k = Kernel::new(
        gpu,
        "contact_pairs",
        include_str!("kernels/contact_pairs.wgsl"),
        "main",
        &[Access::Read, Access::ReadWrite, Access::Uniform],
    );
    let input = kernel::storage(gpu, "pairs", &pairs).unwrap();
    let output = kernel::zeroed::<Out>(gpu, "outs", pairs.len()).unwrap();
    let u = kernel::uniform(gpu, "globals", &globals);
    let group = k.bind(gpu, &[&input, &output, &u]);
    k.run(gpu, &group, pairs.len() as u32);
    kernel::read::<Out>(gpu, &output, pairs.len()).unwrap()
}

/// Checks the GPU loads against the CPU law; returns how many pairs touched and slid.
fn compare(p: &ContactParams, dt: f64, cases: &[Case], outs: &[Out]) -> (usize, usize) {
    // Tolerances: the overlap is formed as rA + rB − |d| from numbers ~0.12 m, so its f32
    // error is ~10⁻⁸ m, 5·10⁻⁶ of the largest overlap (2.5 mm); the force is checked against
    // the scale of the case, Kn·2.5 mm, to 10⁻⁴ of it; the spring to 10⁻⁷ m (the overlap's
    // error passes into it where the friction cap acts). Pairs within 10⁻⁷ m of touching may
    // differ in whether they touch and are left out.
    let scale_f = p.kn * 0.0025;
    let scale_t = scale_f * 0.07;
    let (mut touched, mut slid) = (0, 0);
    for (c, o) in cases.iter().zip(outs) {
        let mut spring = c.spring;
        let cpu = sphere_contact(p, &c.a, &c.b, &mut spring, dt);
        let gap = (c.b.x - c.a.x).length() - c.a.r - c.b.r;
        if gap.abs() < 1e-7 {
            continue;
        }
        match cpu {
            None => assert_eq!(o.force_a[3], 0.0, "GPU touched where the CPU did not"),
            Some(load) => {
                assert_eq!(o.force_a[3], 1.0, "GPU missed a contact, gap {gap}");
                touched += 1;
                let fs = load.force_a
                    - load.force_a.dot((c.b.x - c.a.x).normalize()) * (c.b.x - c.a.x).normalize();
                let fn_ = -load.force_a.dot((c.b.x - c.a.x).normalize());
                if fs.length() >= 0.999 * p.friction * fn_.max(0.0) {
                    slid += 1;
                }
                for (gpu_v, cpu_v, scale, what) in [
                    (dv(o.force_a), load.force_a, scale_f, "force"),
                    (dv(o.torque_a), load.torque_a, scale_t, "torque A"),
                    (dv(o.torque_b), load.torque_b, scale_t, "torque B"),
                    (dv(o.spring), spring, 1e-3, "spring"),
                ] {
                    let err = (gpu_v - cpu_v).length() / scale;
                    assert!(
                        err < 1e-4,
                        "{what}: GPU {gpu_v} CPU {cpu_v} (error {err:.2e} of scale)"
                    );
                }
            }
        }
    }
    (touched, slid)
}

#[test]
fn contact_kernel_matches_the_cpu_law() {
    let Some(gpu) = gpu() else { return };
    for rolling in [false, true] {
        let (p, dt) = params(rolling);
        let cases = cases(7 + rolling as u64, DVec3::ZERO, 4096);
        let outs = run_gpu(&gpu, &p, dt, &cases);
        let (touched, slid) = compare(&p, dt, &cases, &outs);
        // The seeded set must exercise both branches of the friction cap.
        assert!(
            touched > 3000 && slid > 100 && touched - slid > 100,
            "{touched} touched, {slid} slid"
        );
    }
}

#[test]
fn same_contact_at_the_origin_and_one_kilometre_away_gives_the_same_force() {
    let Some(gpu) = gpu() else { return };
    let (p, dt) = params(false);
    // Overlaps of 10⁻⁵ m (SPEC §2.5): the smallest a contact must resolve.
    let near: Vec<Case> = cases(11, DVec3::ZERO, 512)
        .into_iter()
        .map(|mut c| {
            let n = (c.b.x - c.a.x).normalize();
            c.b.x = c.a.x + n * (c.a.r + c.b.r - 1e-5);
            c
        })
        .collect();
    let far_shift = DVec3::new(1000.0, -1000.0, 0.0) + DVec3::new(0.0371, 0.0193, 0.0);
    let far: Vec<Case> = near
        .iter()
        .map(|c| Case {
            a: Body {
                x: c.a.x + far_shift,
                ..c.a
            },
            b: Body {
                x: c.b.x + far_shift,
                ..c.b
            },
            spring: c.spring,
        })
        .collect();
    let a = run_gpu(&gpu, &p, dt, &near);
    let b = run_gpu(&gpu, &p, dt, &far);
    for ((x, y), c) in a.iter().zip(&b).zip(&near) {
        assert_eq!(x.force_a[3], 1.0);
        assert_eq!(y.force_a[3], 1.0);
        let mut spring = c.spring;
        let cpu = sphere_contact(&p, &c.a, &c.b, &mut spring, dt).unwrap();
        // The spring force of a 10⁻⁵ m overlap is Kn·10⁻⁵; both runs are within 1 % of that
        // of the CPU's normal force (spring and dashpot), and of each other. (Plain f32
        // coordinates 1 km out have a resolution of 6·10⁻⁵ m, six times the overlap.)
        let n = (c.b.x - c.a.x).normalize();
        let f_cpu = -cpu.force_a.dot(n);
        let f_near = -dv(x.force_a).dot(n);
        let f_far = -dv(y.force_a).dot(n);
        let scale = p.kn * 1e-5;
        assert!(
            ((f_near - f_cpu) / scale).abs() < 0.01,
            "near {f_near} CPU {f_cpu}"
        );
        assert!(
            ((f_far - f_near) / scale).abs() < 0.01,
            "far {f_far} near {f_near}"
        );
    }
}
