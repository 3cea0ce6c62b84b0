//! Rule pinned: `integrate.wgsl`'s `advance` on cell + offset positions follows the f64 CPU
//! `icedem::physics::integrate::advance` for 1,000 steps of constant acceleration 1 km from
//! the origin, across cell boundaries both ways, to a bound derived from f32 rounding; the
//! offset stays in [0, L) after every step, also when a tiny backward step would round it up
//! to L; and `local_damping` is the engine's Cundall damping to f32 rounding, exactly f where
//! a velocity component is zero.

mod common;

use bytemuck::{Pod, Zeroable};
use common::*;
use glam::DVec3;
use icedem::physics::integrate::advance;
use icedem_gpu::position;
use rand::Rng;

/// Unit roundoff of f32, 2⁻²⁴ [-].
const EPS: f64 = f32::EPSILON as f64 / 2.0;
/// The ice template's particle diameter [m]; its offset cell L = 0.125 m.
const D: f64 = 0.125;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Particle {
    cell: [i32; 4],
    offset: [f32; 4],
    v_half: [f32; 4],
    v: [f32; 4],
    a: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Out {
    cell: [i32; 4],
    offset: [f32; 4],
    v_half: [f32; 4],
    v: [f32; 4],
    range: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    dt: f32,
    l: f32,
    steps: u32,
    count: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct DampCase {
    f: [f32; 4],
    v: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct DampGlobals {
    count: u32,
    pad: [u32; 3],
}

/// A particle at `x` [m] with half-step velocity `v_half` [m/s] under acceleration `a`
/// [m/s²]; velocities and acceleration already rounded to f32, which both sides then share.
#[derive(Clone, Copy)]
struct Start {
    x: DVec3,
    v_half: DVec3,
    a: DVec3,
}

fn f32_round(v: DVec3) -> DVec3 {
    dv(v4(v, 0.0))
}

/// Runs `steps` steps of `dt` [s] on the GPU.
fn run_gpu(gpu: &icedem_gpu::Gpu, starts: &[Start], dt: f32, steps: u32) -> Vec<Out> {
    let l = position::cell_size(D);
    let particles: Vec<Particle> = starts
        .iter()
        .map(|s| {
            let (cell, offset) = position::split(s.x, l);
            Particle {
                cell,
                offset,
                v_half: v4(s.v_half, 0.0),
                v: v4(s.v_half, 0.0),
                a: v4(s.a, 0.0),
            }
        })
        .collect();
    let globals = Globals {
        dt,
        l: l as f32,
        steps,
        count: particles.len() as u32,
    };
    run_kernel(
        gpu,
        "integrate_steps",
        include_str!("kernels/integrate_steps.wgsl"),
        &particles,
        &globals,
    )
}

/// The CPU run in f64: final position, half-step and full-step velocity, and the largest
/// |v| per component on the way.
fn run_cpu(s: &Start, dt: f64, steps: u32) -> (DVec3, DVec3, DVec3, DVec3) {
    let (mut x, mut v_half, mut v) = (s.x, s.v_half, s.v_half);
    let mut v_max = s.v_half.abs();
    for _ in 0..steps {
        advance(&mut x, &mut v_half, &mut v, s.a, dt);
        v_max = v_max.max(v_half.abs()).max(v.abs());
    }
    (x, v_half, v, v_max)
}

/// Bounds on the f32 error after n steps of Δt = dt [s], per component, for speeds up to
/// `v_max` [m/s] and acceleration `a` [m/s²]: each step rounds a·Δt (half an ulp of a·Δt)
/// and v + a·Δt (half an ulp of v), and the velocity errors add up: n·(ulp(v) + ulp(a·Δt))/2
/// for v(t+Δt/2), one more rounding for the full-step v. The position adds the velocity's
/// error every step, Σₖ k·(…)/2·Δt = n(n+1)/4·(ulp(v) + ulp(a·Δt))·Δt, and per step the
/// rounding of v·Δt and of the offset sum (< 2L: one ulp of L), plus half an ulp of L from
/// the split at the start.
fn bounds(v_max: f64, a: f64, dt: f64, n: f64) -> (f64, f64, f64) {
    let l = position::cell_size(D);
    let per_step = ulp32(v_max) + ulp32(a * dt);
    let v_half = n * per_step / 2.0;
    let v = v_half + per_step;
    let x = n * (n + 1.0) / 4.0 * per_step * dt
        + n * (ulp32(v_max * dt) / 2.0 + ulp32(l))
        + ulp32(l) / 2.0;
    (x, v_half, v)
}

#[test]
fn advance_follows_the_cpu_across_cells_one_kilometre_out() {
    let Some(gpu) = gpu() else { return };
    let l = position::cell_size(D);
    // Δt = 10⁻⁴ s (about 20 times the template's Tbc/50, so 1,000 steps cross cells),
    // speeds up to 4 m/s and accelerations up to 60 m/s²: many components turn round and
    // cross cell boundaries both ways; y < 0 gives negative cell indices.
    let dt = 1e-4f32;
    let steps = 1000;
    let centre = DVec3::new(1000.0, -1000.0, 0.0);
    let mut r = rng(60);
    let starts: Vec<Start> = (0..512)
        .map(|_| Start {
            x: centre + vec(&mut r, 0.5),
            v_half: f32_round(vec(&mut r, 4.0)),
            a: f32_round(vec(&mut r, 60.0)),
        })
        .collect();
    let outs = run_gpu(&gpu, &starts, dt, steps);
    let (n, dt64) = (steps as f64, dt as f64);
    let (mut crossed, mut worst, mut worst_x, mut plain_worst) = (0.0, 0.0f64, 0.0f64, 0.0f64);
    for (s, o) in starts.iter().zip(&outs) {
        let (x, v_half, v, v_max) = run_cpu(s, dt64, steps);
        // The offset stays in [0, L) after every step.
        assert!(
            o.range[0] >= 0.0 && o.range[1] < l as f32,
            "offsets in [{}, {}], L = {l}",
            o.range[0],
            o.range[1]
        );
        crossed += o.range[2];
        let x_gpu = position::join(o.cell, o.offset, l);
        for k in 0..3 {
            // Twice the bound: the constant a·Δt rounds the same way step after step while v
            // stays in one binade, so the error reaches the bound itself (it does, to 0.999).
            let (tol_x, tol_vh, tol_v) = bounds(v_max[k], s.a[k].abs(), dt64, n);
            for (what, gpu_v, cpu_v, tol) in [
                ("position", x_gpu[k], x[k], tol_x),
                ("half-step velocity", o.v_half[k] as f64, v_half[k], tol_vh),
                ("velocity", o.v[k] as f64, v[k], tol_v),
            ] {
                let err = (gpu_v - cpu_v).abs();
                let tol = 2.0 * tol;
                assert!(
                    err <= tol,
                    "{what}[{k}]: GPU {gpu_v} CPU {cpu_v}, error {err:.3e} > {tol:.3e}"
                );
                worst = worst.max(err / tol);
            }
            worst_x = worst_x.max((x_gpu[k] - x[k]).abs());
        }
        // The same steps on plain f32 absolute positions, for contrast.
        let mut xp = [s.x.x as f32, s.x.y as f32, s.x.z as f32];
        let mut vp = [s.v_half.x as f32, s.v_half.y as f32, s.v_half.z as f32];
        let ap = [s.a.x as f32, s.a.y as f32, s.a.z as f32];
        for _ in 0..steps {
            for k in 0..3 {
                vp[k] += ap[k] * dt;
                xp[k] += vp[k] * dt;
            }
        }
        for k in 0..3 {
            plain_worst = plain_worst.max((xp[k] as f64 - x[k]).abs());
        }
    }
    eprintln!(
        "{crossed} cell crossings; worst error {worst:.3} of tolerance, position {worst_x:.2e} m; \
         plain f32 positions: {plain_worst:.2e} m"
    );
    assert!(crossed > 1000.0, "only {crossed} cell crossings");
    assert!(plain_worst > 100.0 * worst_x, "plain f32 {plain_worst} m");
}

#[test]
fn a_tiny_backward_step_keeps_the_offset_below_l() {
    let Some(gpu) = gpu() else { return };
    let l = position::cell_size(D);
    let dt = 1e-4f32;
    // x and y: an offset of 10⁻¹⁰ m moved back by 2·10⁻¹⁰ m; offset − ε + L rounds to L. z: an
    // offset one ulp below L moved forward by 5·10⁻⁹ m, which rounds to L.
    let ulp = ulp32(l / 2.0);
    let corner = DVec3::new(1000.0, -1000.0, 0.0);
    let starts = [Start {
        x: corner + DVec3::new(1e-10, 1e-10, l - ulp),
        v_half: DVec3::new(-2e-6, -2e-6, 5e-5),
        a: DVec3::ZERO,
    }];
    let particles: Vec<Particle> = starts
        .iter()
        .map(|s| {
            let (cell, _) = position::split(corner, l);
            Particle {
                cell,
                offset: [1e-10, 1e-10, (l - ulp) as f32, 0.0],
                v_half: v4(s.v_half, 0.0),
                v: v4(s.v_half, 0.0),
                a: [0.0; 4],
            }
        })
        .collect();
    let globals = Globals {
        dt,
        l: l as f32,
        steps: 1,
        count: 1,
    };
    let outs: Vec<Out> = run_kernel(
        &gpu,
        "integrate_steps",
        include_str!("kernels/integrate_steps.wgsl"),
        &particles,
        &globals,
    );
    let o = &outs[0];
    let (x, _, _, _) = run_cpu(&starts[0], dt as f64, 1);
    for k in 0..3 {
        assert!(
            (0.0..l as f32).contains(&o.offset[k]),
            "offset[{k}] = {} not in [0, {l})",
            o.offset[k]
        );
    }
    // The position is right to the offset's rounding.
    let err = (position::join(o.cell, o.offset, l) - x)
        .abs()
        .max_element();
    assert!(err <= ulp32(l), "error {err:.3e}");
}

#[test]
fn local_damping_is_the_engines_cundall_damping() {
    let Some(gpu) = gpu() else { return };
    let mut r = rng(70);
    let cases: Vec<DampCase> = (0..4096)
        .map(|_| {
            let f = vec(&mut r, 1000.0);
            let mut v = vec(&mut r, 2.0);
            // A quarter of the velocity components are zero (some −0), where sign(v) = 0.
            for k in 0..3 {
                if r.random_bool(0.25) {
                    v[k] = if r.random_bool(0.5) { 0.0 } else { -0.0 };
                }
            }
            let alpha = r.random_range(0.0..0.9);
            DampCase {
                f: v4(f, alpha as f32),
                v: v4(v, 0.0),
            }
        })
        .collect();
    let globals = DampGlobals {
        count: cases.len() as u32,
        pad: [0; 3],
    };
    let outs: Vec<[f32; 4]> = run_kernel(
        &gpu,
        "local_damping",
        include_str!("kernels/local_damping.wgsl"),
        &cases,
        &globals,
    );
    let mut zeros = 0;
    for (c, o) in cases.iter().zip(&outs) {
        // The engine's `damp` closure (engine/simulation/integrate.rs) on the same f32
        // inputs, in f64.
        let (f, v, alpha) = (dv(c.f), dv(c.v), c.f[3] as f64);
        let cpu =
            f - alpha * f.abs() * DVec3::select(v.cmpne(DVec3::ZERO), v.signum(), DVec3::ZERO);
        for k in 0..3 {
            if v[k] == 0.0 {
                // α·|f|·0 = 0 and f − 0 = f: no rounding at all.
                assert_eq!(o[k], c.f[k], "damped where v = 0");
                zeros += 1;
            } else {
                // Two roundings, α·|f| and the difference, of numbers ≤ (1 + α)·|f|.
                let tol = 2.0 * 2.0 * EPS * (1.0 + alpha) * f[k].abs();
                let err = (o[k] as f64 - cpu[k]).abs();
                assert!(err <= tol, "GPU {} CPU {}, error {err:.3e}", o[k], cpu[k]);
            }
        }
    }
    assert!(zeros > 2000, "{zeros} zero components");
}
