//! Rule pinned: `water.wgsl` (with `wave.wgsl`) computes the water load of
//! `icedem::physics::water` — force, torque, added mass and submerged fraction — to f32
//! accuracy on seeded random ice particles in still water and in a wave (while it grows and
//! after), with both buoyancy models, at the origin and 1 km away; `wave.wgsl`'s elevation,
//! velocity and acceleration match `icedem::physics::wave` in deep, intermediate and shallow
//! water; `ramp` and the two submerged fractions match on scalar inputs.
//!
//! Tolerances: every case gets a bound on its f32 error, built up from half an ulp per
//! rounding (`phase_bound`, `WaveBound`, `load_bound`), and the test allows twice that bound.
//! The bounds assume sin, cos and exp good to a few ulp of f32, as on lavapipe and the usual
//! hardware within [−π, π] (where wave.wgsl reduces θ); WGSL itself promises only 2⁻¹¹
//! absolute for sin and cos, which would be 2.4·10⁻⁴ m of elevation for a 1 m high wave.

mod common;

use bytemuck::{Pod, Zeroable};
use common::*;
use glam::DVec3;
use icedem::physics::water::{
    prism_submerged_fraction, ramp, sphere_submerged_fraction, Buoyancy, Floater, WaterLaw,
};
use icedem::physics::wave::WaveKinematics;
use icedem_gpu::physics::water::GpuWaterLaw;
use icedem_gpu::physics::wave::GpuWaveKinematics;
use icedem_gpu::position;
use rand::Rng;
use std::f64::consts::PI;

/// Unit roundoff of f32, 2⁻²⁴ [-]: one rounding's relative error, at most.
const EPS: f64 = f32::EPSILON as f64 / 2.0;
/// The ice template: particle diameter d [m] (one lattice cell, one layer).
const D: f64 = 0.125;
/// Ice density ρi [kg/m³].
const RHO_ICE: f64 = 910.0;
/// Gravity g [m/s²].
const G: f64 = 9.81;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Particle {
    cell: [i32; 4],
    offset: [f32; 4],
    v: [f32; 4],
    w: [f32; 4],
    props: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LoadOut {
    force: [f32; 4],
    torque: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct WaterGlobals {
    law: GpuWaterLaw,
    l: f32,
    t: f32,
    count: u32,
    pad: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Point {
    cell: [i32; 4],
    offset: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct WaveOut {
    elevation: [f32; 4],
    velocity: [f32; 4],
    acceleration: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct WaveGlobals {
    wave: GpuWaveKinematics,
    l: f32,
    t: f32,
    count: u32,
    pad: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct ScalarGlobals {
    duration: f32,
    count: u32,
    pad: [u32; 2],
}

/// The offset cell L [m] of the ice template.
fn cell() -> f64 {
    position::cell_size(D)
}

/// The law of water.rs's tests with a current of (0.3, −0.2, 0) m/s and, if given, a wave
/// that grows over one period.
fn law(buoyancy: Buoyancy, wave: Option<WaveKinematics>) -> WaterLaw {
    WaterLaw {
        density: 1025.0,
        gravity: G,
        current: DVec3::new(0.3, -0.2, 0.0),
        drag_coefficient: 1.0,
        added_mass_coefficient: 0.5,
        rotational_drag_coefficient: 0.5,
        buoyancy,
        wave,
        wave_ramp: wave.map_or(0.0, |w| w.period()),
    }
}

/// λ = 50 m, H = 1 m, d = 20 m, towards 30° (wave.rs's example).
fn example_wave() -> WaveKinematics {
    WaveKinematics::try_new(50.0, 1.0, 20.0, 30f64.to_radians(), G).unwrap()
}

/// Bound on the f32 error of the wave phase θ [rad] at (x, y) [m]: x and y are formed in f32
/// (half an ulp each, moved by k); d̂·x, k·(d̂·x), −ω·t + φ0 and the reduction to [−π, π]
/// are ~8 roundings of numbers no larger than k·(|x| + |y|) + 2π; sin and cos add a few ulp
/// of 1.
fn phase_bound(wave: &WaveKinematics, x: f64, y: f64) -> f64 {
    let big = wave.k * (x.abs() + y.abs()) + 2.0 * PI;
    0.5 * wave.k * (ulp32(x) + ulp32(y)) + 8.0 * EPS * big + 8.0 * EPS
}

/// Error bounds of the wave seen at a point, for a ramp factor `ramp_factor` [-].
struct WaveBound {
    /// Height of the point [m]: formed in f32 from cell·L + offset.
    z: f64,
    /// Elevation η [m]: a·(phase error) plus the rounding of a·cos θ.
    eta: f64,
    /// Velocity [m/s]: the largest speed U = a·ω·coth(kd) times the relative error (phase,
    /// k·(error of z′), ~20 roundings and exp's few ulp: 32·EPS).
    u: f64,
    /// Vertical velocity [m/s], checked on its own: its largest value a·ω (coth(kd) times
    /// smaller than U in shallow water) times the same relative error, with the slope
    /// k·coth(kd) ≥ 1/d of the sinh ratio in place of k.
    w: f64,
    /// Acceleration [m/s²]: the same relative error of its largest value U·ω·(1 + 2ka).
    a: f64,
}

fn wave_bound(wave: &WaveKinematics, p: DVec3, ramp_factor: f64) -> WaveBound {
    let z = 0.5 * (ulp32(p.z) + ulp32(cell()));
    let theta = phase_bound(wave, p.x, p.y);
    let eta = ramp_factor * wave.amplitude * (theta + 4.0 * EPS);
    let speed = wave.amplitude * wave.omega / (wave.k * wave.depth).tanh();
    let accel = speed * wave.omega * (1.0 + 2.0 * wave.k * wave.amplitude);
    let coth = 1.0 / (wave.k * wave.depth).tanh();
    let rel = theta + wave.k * (z + eta) + 32.0 * EPS;
    let rel_w = theta + wave.k * coth * (z + eta) + 32.0 * EPS;
    WaveBound {
        z,
        eta,
        u: ramp_factor * speed * rel,
        w: ramp_factor * wave.amplitude * wave.omega * rel_w,
        a: ramp_factor * accel * rel,
    }
}

/// The acceleration jumps at the surface, where the stretching stops (wave.rs); a point
/// this close to it [m] may fall on the other side in f32 and is not compared there.
fn surface_guard(b: &WaveBound) -> f64 {
    10.0 * (b.z + b.eta) + 1e-7
}

/// One particle as the CPU law sees it (f64).
struct Case {
    floater: Floater,
    v: DVec3,
    w: DVec3,
}

/// Seeded ice-template particles around `centre` [m] (±20 m horizontally), centred from
/// 0.15 m below to 0.15 m above the local surface at time `time` [s] (fully out, fully in
/// and in between), moving at up to 2 m/s and spinning at up to 20 rad/s.
fn cases(seed: u64, centre: DVec3, law: &WaterLaw, time: f64, n: usize) -> Vec<Case> {
    let mut r = rng(seed);
    let volume = D * D * D;
    (0..n)
        .map(|_| {
            let x = centre
                + DVec3::new(
                    r.random_range(-20.0..20.0),
                    r.random_range(-20.0..20.0),
                    0.0,
                );
            let level = law.wave.map_or(0.0, |w| {
                ramp(time, law.wave_ramp) * w.elevation(x.x, x.y, time)
            });
            Case {
                floater: Floater {
                    position: DVec3::new(x.x, x.y, level + r.random_range(-0.15..0.15)),
                    radius: 0.5 * D,
                    volume,
                    height: D,
                    mass: RHO_ICE * volume,
                },
                v: vec(&mut r, 2.0),
                w: vec(&mut r, 20.0),
            }
        })
        .collect()
}

/// Runs the cases on the GPU with the law taken at `t0` [s], evaluated at `t` [s] after it.
fn run_water(
    gpu: &icedem_gpu::Gpu,
    law: &WaterLaw,
    t0: f64,
    t: f64,
    cases: &[Case],
) -> Vec<LoadOut> {
    let l = cell();
    let particles: Vec<Particle> = cases
        .iter()
        .map(|c| {
            let (cell, offset) = position::split(c.floater.position, l);
            let f = &c.floater;
            Particle {
                cell,
                offset,
                v: v4(c.v, 0.0),
                w: v4(c.w, 0.0),
                props: [
                    f.radius as f32,
                    f.volume as f32,
                    f.height as f32,
                    f.mass as f32,
                ],
            }
        })
        .collect();
    let globals = WaterGlobals {
        law: GpuWaterLaw::at(law, t0),
        l: l as f32,
        t: t as f32,
        count: particles.len() as u32,
        pad: 0,
    };
    run_kernel(
        gpu,
        "water_particles",
        include_str!("kernels/water_particles.wgsl"),
        &particles,
        &globals,
    )
}

/// What a comparison covered, and the largest error seen as a fraction of its tolerance.
#[derive(Debug, Default)]
struct Seen {
    compared: usize,
    partly_submerged: usize,
    skipped: usize,
    worst: f64,
}

/// Checks the GPU loads against the CPU law at time t0 + t [s].
fn compare_water(law: &WaterLaw, time: f64, cases: &[Case], outs: &[LoadOut]) -> Seen {
    let mut seen = Seen::default();
    let f_ramp = ramp(time, law.wave_ramp);
    for (c, o) in cases.iter().zip(outs) {
        let p = &c.floater;
        let x = p.position;
        let cpu = law.load(p, c.v, c.w, time);
        let (level, u_wave, a_wave, b) = match &law.wave {
            Some(w) => (
                f_ramp * w.elevation(x.x, x.y, time),
                f_ramp * w.velocity(x, time),
                f_ramp * w.acceleration(x, time),
                wave_bound(w, x, f_ramp),
            ),
            None => (
                0.0,
                DVec3::ZERO,
                DVec3::ZERO,
                WaveBound {
                    z: 0.5 * (ulp32(x.z) + ulp32(cell())),
                    eta: 0.0,
                    u: 0.0,
                    w: 0.0,
                    a: 0.0,
                },
            ),
        };
        if law.wave.is_some() && (x.z - level).abs() < surface_guard(&b) {
            seen.skipped += 1;
            continue;
        }
        let fraction = law.submerged_fraction(p, level);
        // The submerged fraction moves with the height above the surface at most at the
        // slope 1/hp (prism) or 3/(4r) (cap, at its equator) [1/m].
        let slope = match law.buoyancy {
            Buoyancy::Prism => 1.0 / p.height,
            Buoyancy::SphericalCap => 3.0 / (4.0 * p.radius),
        };
        let df = slope * (b.z + b.eta) + 8.0 * EPS;
        // The terms at full submersion: buoyancy [N], drag [N], inertia [N], weight [N].
        let rho = law.density;
        let rel = law.current + u_wave - c.v;
        let drag_area = PI * p.radius * p.radius;
        let buoyancy = rho * law.gravity * p.volume;
        let drag = 0.5 * rho * law.drag_coefficient * drag_area * rel.length_squared();
        let a_h = DVec3::new(a_wave.x, a_wave.y, 0.0);
        let inertia =
            rho * p.volume * (a_h.length() + law.added_mass_coefficient * a_wave.length());
        let weight = p.mass * law.gravity;
        // Each term's error: its fraction's, its wave input's (drag ∝ |rel|², so 2·|rel|·du),
        // and ~16 roundings of the sum.
        let tol_force = 2.0
            * ((buoyancy + drag + inertia) * df
                + rho * law.drag_coefficient * drag_area * 2.0 * rel.length() * b.u
                + rho * p.volume * (1.0 + law.added_mass_coefficient) * b.a
                + (weight + buoyancy + drag + inertia) * 16.0 * EPS);
        let spin = law.rotational_drag_coefficient * rho * p.radius.powi(5) * c.w.length_squared();
        let tol_torque = 2.0 * spin * (df + 16.0 * EPS);
        let added = law.added_mass_coefficient * rho * p.volume;
        let tol_added = 2.0 * added * (df + 8.0 * EPS);
        let tol_fraction = 2.0 * df;
        for (what, err, tol) in [
            ("force", (dv(o.force) - cpu.force).length(), tol_force),
            ("torque", (dv(o.torque) - cpu.torque).length(), tol_torque),
            (
                "added mass",
                (o.force[3] as f64 - cpu.added_mass).abs(),
                tol_added,
            ),
            (
                "fraction",
                (o.torque[3] as f64 - fraction).abs(),
                tol_fraction,
            ),
        ] {
            assert!(
                err <= tol,
                "{what} at {x}: error {err:.3e} > tolerance {tol:.3e} \
                 (GPU force {:?}, CPU {})",
                o.force,
                cpu.force
            );
            seen.worst = seen.worst.max(err / tol);
        }
        seen.compared += 1;
        if fraction > 0.0 && fraction < 1.0 {
            seen.partly_submerged += 1;
        }
    }
    seen
}

/// Runs and checks one configuration; the seeded set must straddle the surface.
fn check_water(gpu: &icedem_gpu::Gpu, law: &WaterLaw, centre: DVec3, t0: f64, t: f64, seed: u64) {
    let n = 2048;
    let cases = cases(seed, centre, law, t0 + t, n);
    let outs = run_water(gpu, law, t0, t, &cases);
    let seen = compare_water(law, t0 + t, &cases, &outs);
    eprintln!(
        "{:?} wave {} at {centre}, t = {t0} + {t} s: {seen:?}",
        law.buoyancy,
        law.wave.is_some()
    );
    assert!(
        seen.compared > n * 9 / 10 && seen.partly_submerged > n / 4,
        "{seen:?}"
    );
}

/// 1 km out, off the cell grid.
fn far() -> DVec3 {
    DVec3::new(1000.0371, -999.9807, 0.0)
}

#[test]
fn water_kernel_matches_the_cpu_law_in_still_water() {
    let Some(gpu) = gpu() else { return };
    for (i, buoyancy) in [Buoyancy::Prism, Buoyancy::SphericalCap]
        .into_iter()
        .enumerate()
    {
        let law = law(buoyancy, None);
        check_water(&gpu, &law, DVec3::ZERO, 3.0, 0.0, 20 + i as u64);
        check_water(&gpu, &law, far(), 3.0, 0.0, 22 + i as u64);
    }
}

#[test]
fn water_kernel_matches_the_cpu_law_in_a_wave() {
    let Some(gpu) = gpu() else { return };
    let wave = example_wave();
    let period = wave.period();
    let mut seed = 30;
    for buoyancy in [Buoyancy::Prism, Buoyancy::SphericalCap] {
        let law = law(buoyancy, Some(wave));
        // While the wave grows (ramp 0.4 of the way), and long after, evaluated at t0 and
        // 13 ms into the step.
        for (t0, t) in [(0.4 * period, 0.0), (1234.567, 0.0), (1234.567, 0.013)] {
            for centre in [DVec3::ZERO, far()] {
                check_water(&gpu, &law, centre, t0, t, seed);
                seed += 1;
            }
        }
    }
}

#[test]
fn wave_kernel_matches_the_cpu_kinematics() {
    let Some(gpu) = gpu() else { return };
    let l = cell();
    // (wave, lowest and highest height of the points relative to the local surface [m]).
    let waves = [
        (example_wave(), -22.0, 1.5),
        (
            WaveKinematics::try_new(12.0, 1.5, 2.0, -1.0, G).unwrap(),
            -2.5,
            1.0,
        ),
        // Deep water, kd = 1000 (cosh and sinh would overflow).
        (
            WaveKinematics::try_new(2.0 * PI, 0.2, 1000.0, 0.3, G).unwrap(),
            -6.0,
            0.5,
        ),
        // Shallow water, kd = 6·10⁻⁴: 1 − e^{−2kd} in plain f32 would be 2·10⁻⁵ off (exp_m1).
        (
            WaveKinematics::try_new(5000.0, 0.1, 0.5, 2.0, G).unwrap(),
            -0.7,
            0.3,
        ),
    ];
    let (t0, t) = (1234.567, 0.013);
    let time = t0 + t;
    for (i, (wave, z_lo, z_hi)) in waves.iter().enumerate() {
        for centre in [DVec3::ZERO, far()] {
            let mut r = rng(40 + i as u64);
            let points: Vec<DVec3> = (0..2048)
                .map(|_| {
                    let x = centre
                        + DVec3::new(
                            r.random_range(-30.0..30.0),
                            r.random_range(-30.0..30.0),
                            0.0,
                        );
                    let eta = wave.elevation(x.x, x.y, time);
                    DVec3::new(x.x, x.y, eta + r.random_range(*z_lo..*z_hi))
                })
                .collect();
            let input: Vec<Point> = points
                .iter()
                .map(|&p| {
                    let (cell, offset) = position::split(p, l);
                    Point { cell, offset }
                })
                .collect();
            let globals = WaveGlobals {
                wave: GpuWaveKinematics::at(wave, t0),
                l: l as f32,
                t: t as f32,
                count: input.len() as u32,
                pad: 0,
            };
            let outs: Vec<WaveOut> = run_kernel(
                &gpu,
                "wave_points",
                include_str!("kernels/wave_points.wgsl"),
                &input,
                &globals,
            );
            let (mut worst, mut skipped, mut worst_eta) = (0.0f64, 0, 0.0f64);
            for (&p, o) in points.iter().zip(&outs) {
                let b = wave_bound(wave, p, 1.0);
                let eta = wave.elevation(p.x, p.y, time);
                let u = wave.velocity(p, time);
                let a = wave.acceleration(p, time);
                worst_eta = worst_eta.max((o.elevation[0] as f64 - eta).abs());
                let mut checks = vec![
                    (
                        "elevation",
                        (o.elevation[0] as f64 - eta).abs(),
                        2.0 * b.eta,
                    ),
                    ("velocity", (dv(o.velocity) - u).length(), 2.0 * b.u),
                    (
                        "vertical velocity",
                        (o.velocity[2] as f64 - u.z).abs(),
                        2.0 * b.w,
                    ),
                ];
                if (p.z - eta).abs() < surface_guard(&b) {
                    skipped += 1;
                } else {
                    checks.push(("acceleration", (dv(o.acceleration) - a).length(), 2.0 * b.a));
                }
                for (what, err, tol) in checks {
                    assert!(
                        err <= tol,
                        "wave {i} {what} at {p}: error {err:.3e} > tolerance {tol:.3e}"
                    );
                    worst = worst.max(err / tol);
                }
            }
            eprintln!(
                "wave {i} at {centre}: worst error {worst:.3} of tolerance, elevation \
                 {worst_eta:.2e} m, {skipped} at the surface"
            );
            assert!(skipped < 20, "{skipped} points at the surface");
        }
    }
}

#[test]
fn ramp_and_submerged_fractions_match_on_scalars() {
    let Some(gpu) = gpu() else { return };
    let duration = 5.0f32;
    let mut r = rng(50);
    let mut inputs: Vec<[f32; 4]> = (0..4096)
        .map(|_| {
            [
                r.random_range(-0.15..0.15),
                r.random_range(0.03..0.1),
                r.random_range(0.05..0.3),
                r.random_range(-1.0..12.0),
            ]
        })
        .collect();
    // The ends of the ramp and of both fractions, exactly.
    inputs.push([0.0625, 0.0625, 0.125, 0.0]);
    inputs.push([-0.0625, 0.0625, 0.125, 5.0]);
    inputs.push([0.125, 0.0625, 0.25, 2.5]);
    let globals = ScalarGlobals {
        duration,
        count: inputs.len() as u32,
        pad: [0; 2],
    };
    let outs: Vec<[f32; 4]> = run_kernel(
        &gpu,
        "water_scalars",
        include_str!("kernels/water_scalars.wgsl"),
        &inputs,
        &globals,
    );
    let mut worst = 0.0f64;
    for (q, o) in inputs.iter().zip(&outs) {
        let [z, radius, h, t] = q.map(|v| v as f64);
        // The CPU on the same f32 inputs: only the kernel's roundings count. r − z and
        // 0.5·h − z lose half an ulp of their inputs, moved by the slopes 3/(4r) and 1/h;
        // the rest is a few roundings of numbers ≤ 1 (ramp: and cos's few ulp).
        for (what, gpu_v, cpu_v, tol) in [
            (
                "sphere",
                o[0],
                sphere_submerged_fraction(z, radius),
                2.0 * (3.0 / (4.0 * radius) * ulp32(2.0 * radius) + 8.0 * EPS),
            ),
            (
                "prism",
                o[1],
                prism_submerged_fraction(z, h),
                2.0 * (ulp32(h + z.abs()) / h + 4.0 * EPS),
            ),
            ("ramp", o[2], ramp(t, duration as f64), 2.0 * 16.0 * EPS),
        ] {
            let err = (gpu_v as f64 - cpu_v).abs();
            assert!(
                err <= tol,
                "{what}({q:?}): GPU {gpu_v} CPU {cpu_v}, error {err:.3e} > {tol:.3e}"
            );
            worst = worst.max(err / tol);
        }
    }
    eprintln!("scalars: worst error {worst:.3} of tolerance");
}
