//! Rule pinned: `bond.wgsl` advances a parallel bond as `icedem::physics::bond` does, to f32
//! accuracy, on seeded random bonds of the ice template under both failure laws (the updated
//! state, the load, the failure mode, and the constants of `bond_const`); a bond loaded
//! exactly to a threshold breaks on the GPU in that threshold's mode, ties going to tension,
//! then shear, then compression, and holds one f32 step below it; a NaN stress never breaks a
//! bond, as on the CPU.

mod common;

use bytemuck::{Pod, Zeroable};
use common::*;
use glam::DVec3;
use icedem::physics::bond::{
    failure_check, peak_compressive_stress, peak_stresses, update_bond, BondConst, BondDisc,
    BondFailure, BondLaw, BondState, FailureMode,
};
use icedem::physics::contact::{particle_stiffness, Body};
use icedem::physics::timestep::auto_time_step;
use icedem::scenario::presets;
use icedem_gpu::kernel::{self, Access, Kernel};
use icedem_gpu::physics::bond::{
    failure_mode, GpuBondConst, GpuBondDisc, GpuBondLaw, GpuBondState, HOLDS,
};
use icedem_gpu::position;
use rand::Rng;
use std::f64::consts::PI;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Bond {
    cell_a: [i32; 4],
    offset_a: [f32; 4],
    cell_b: [i32; 4],
    offset_b: [f32; 4],
    va: [f32; 4],
    vb: [f32; 4],
    wa: [f32; 4],
    wb: [f32; 4],
    konst: GpuBondConst,
    state: GpuBondState,
}
const _: () = assert!(std::mem::size_of::<Bond>() == 208);

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Out {
    force_a: [f32; 4],
    torque_a: [f32; 4],
    torque_b: [f32; 4],
    mode: [u32; 4],
    state: GpuBondState,
    konst: GpuBondConst,
}
const _: () = assert!(std::mem::size_of::<Out>() == 144);

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    law: GpuBondLaw,
    dt: f32,
    l: f32,
    count: u32,
    pad: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Check {
    law: GpuBondLaw,
    disc: GpuBondDisc,
    state: GpuBondState,
}
const _: () = assert!(std::mem::size_of::<Check>() == 96);

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Checked {
    stresses: [f32; 4],
    mode: [u32; 4],
}

/// Ice density of the template's particles ρ [kg/m³].
const DENSITY: f64 = 910.0;
/// The template's particle radius [m] (d = 0.125 m).
const RADIUS: f64 = 0.0625;

/// Mass [kg] and moment of inertia [kg·m²] of an ice sphere of radius `r` [m].
fn mass_inertia(r: f64) -> (f64, f64) {
    let m = DENSITY * 4.0 / 3.0 * PI * r * r * r;
    (m, 0.4 * m * r * r)
}

/// The ice template's bond law (E = 1 GPa, k̄s/k̄n = 0.5, λ = 1, σb, τb, ζb, tan φb and σcb
/// of the presets), with the seed or the Mohr–Coulomb failure criteria.
fn law(mohr_coulomb: bool) -> BondLaw {
    let e = presets::sheet_against_cone(2.0, 2.0, 0.25, 2.0 * RADIUS, 0.1).element;
    BondLaw {
        youngs_modulus: e.youngs_modulus,
        stiffness_ratio: e.stiffness_ratio,
        radius_multiplier: e.bond_radius_multiplier,
        tensile_strength: e.bond_tensile_strength,
        shear_strength: e.bond_shear_strength,
        damping_ratio: e.bond_damping_ratio,
        failure: if mohr_coulomb {
            BondFailure::MohrCoulomb {
                friction: e.bond_friction_angle.tan(),
                compressive_strength: e.bond_compressive_strength,
            }
        } else {
            BondFailure::Seed
        },
    }
}

/// σcb [Pa] of the template's Mohr–Coulomb law (also the scale of compressive states).
fn compressive_strength() -> f64 {
    match law(true).failure {
        BondFailure::MohrCoulomb {
            compressive_strength,
            ..
        } => compressive_strength,
        BondFailure::Seed => unreachable!(),
    }
}

/// The engine's default step for the template: Δt = Tbc/50 (SPEC 7).
fn time_step() -> f64 {
    let e = presets::sheet_against_cone(2.0, 2.0, 0.25, 2.0 * RADIUS, 0.1).element;
    let (m, _) = mass_inertia(RADIUS);
    auto_time_step(
        particle_stiffness(e.youngs_modulus, RADIUS),
        0.0,
        m,
        e.restitution,
        50.0,
    )
}

/// One bonded pair as the CPU law sees it (f64): the bodies, masses, inertias, constants and
/// the state at the start of the step.
struct Case {
    a: Body,
    b: Body,
    ma: f64,
    mb: f64,
    ia: f64,
    ib: f64,
    k: BondConst,
    state: BondState,
}

/// A unit vector perpendicular to `n`, tilted out of the plane by up to `tilt` [-] (a stored
/// vector from the previous step's plane).
fn tangent(r: &mut rand_pcg::Pcg64, n: DVec3, tilt: f64) -> DVec3 {
    let t = loop {
        let u = unit(r);
        let t = u - u.dot(n) * n;
        if t.length() > 0.1 {
            break t.normalize();
        }
    };
    (t + r.random_range(-tilt..=tilt) * n).normalize()
}

/// Seeded bonds around `centre` [m]: radii within 10 % of the template's, centre distances
/// within 2·10⁻⁴ m of touching, velocities up to 1 m/s and spins up to 40 rad/s per
/// component (one step changes the state by up to a fifth of its strength), and states from
/// zero to beyond every strength: F̄n from −1.2·σb·A (tension) to 1.2·σcb·A (compression),
/// |F̄s| ≤ 0.9·τb·A, |M̄n| ≤ 0.5·τb·J/R̄, |M̄s| ≤ 0.8·σb·I/R̄.
fn cases(law: &BondLaw, seed: u64, centre: DVec3, n: usize) -> Vec<Case> {
    let sigma_c = compressive_strength();
    let mut r = rng(seed);
    (0..n)
        .map(|i| {
            let ra = RADIUS * r.random_range(0.9..1.1);
            let rb = RADIUS * r.random_range(0.9..1.1);
            let (ma, ia) = mass_inertia(ra);
            let (mb, ib) = mass_inertia(rb);
            let k = BondConst::new(law, ra, rb, ma, mb, ia, ib);
            let disc = k.disc;
            let n = unit(&mut r);
            let dist = ra + rb + r.random_range(-2e-4..2e-4);
            let xa = centre + vec(&mut r, 0.3);
            let a = Body {
                x: xa,
                v: vec(&mut r, 1.0),
                w: vec(&mut r, 40.0),
                r: ra,
            };
            let b = Body {
                x: xa + n * dist,
                v: vec(&mut r, 1.0),
                w: vec(&mut r, 40.0),
                r: rb,
            };
            let u: f64 = r.random_range(-1.2..1.2);
            let shear = r.random_range(0.0..0.9) * law.shear_strength * disc.area;
            let twist = r.random_range(-0.5..0.5) * law.shear_strength * disc.polar / disc.radius;
            let bending =
                r.random_range(0.0..0.8) * law.tensile_strength * disc.inertia / disc.radius;
            let state = if i % 16 == 0 {
                // A new bond.
                BondState::default()
            } else {
                BondState {
                    normal_force: u
                        * disc.area
                        * if u < 0.0 {
                            law.tensile_strength
                        } else {
                            sigma_c
                        },
                    shear_force: shear * tangent(&mut r, n, 0.05),
                    twist_moment: twist,
                    bending_moment: bending * tangent(&mut r, n, 0.05),
                }
            };
            Case {
                a,
                b,
                ma,
                mb,
                ia,
                ib,
                k,
                state,
            }
        })
        .collect()
}

/// Runs the cases on the GPU: per bond the load, the state after the step, the failure code
/// and the GPU's own constants.
fn run_gpu(gpu: &icedem_gpu::Gpu, law: &BondLaw, dt: f64, cases: &[Case]) -> Vec<Out> {
    let l = position::cell_size(2.0 * 1.1 * RADIUS);
    let bonds: Vec<Bond> = cases
        .iter()
        .map(|c| {
            let (cell_a, mut offset_a) = position::split(c.a.x, l);
            let (cell_b, mut offset_b) = position::split(c.b.x, l);
            offset_a[3] = c.a.r as f32;
            offset_b[3] = c.b.r as f32;
            Bond {
                cell_a,
                offset_a,
                cell_b,
                offset_b,
                va: v4(c.a.v, c.ma as f32),
                vb: v4(c.b.v, c.mb as f32),
                wa: v4(c.a.w, c.ia as f32),
                wb: v4(c.b.w, c.ib as f32),
                konst: (&c.k).into(),
                state: (&c.state).into(),
            }
        })
        .collect();
    let globals = Globals {
        law: law.into(),
        dt: dt as f32,
        l: l as f32,
        count: bonds.len() as u32,
        pad: 0,
    };
    let k = Kernel::new(
        gpu,
        "bond_pairs",
        include_str!("kernels/bond_pairs.wgsl"),
        "main",
        &[Access::Read, Access::ReadWrite, Access::Uniform],
    );
    let input = kernel::storage(gpu, "bonds", &bonds).unwrap();
    let output = kernel::zeroed::<Out>(gpu, "outs", bonds.len()).unwrap();
    let u = kernel::uniform(gpu, "globals", &globals);
    let group = k.bind(gpu, &[&input, &output, &u]);
    k.run(gpu, &group, bonds.len() as u32);
    kernel::read::<Out>(gpu, &output, bonds.len()).unwrap()
}

/// Runs `failure_check` and the peak stresses on the GPU.
fn run_checks(gpu: &icedem_gpu::Gpu, checks: &[Check]) -> Vec<Checked> {
    let k = Kernel::new(
        gpu,
        "bond_checks",
        include_str!("kernels/bond_pairs.wgsl"),
        "check",
        &[Access::Read, Access::ReadWrite],
    );
    let input = kernel::storage(gpu, "checks", checks).unwrap();
    let output = kernel::zeroed::<Checked>(gpu, "checked", checks.len()).unwrap();
    let group = k.bind(gpu, &[&input, &output]);
    k.run(gpu, &group, checks.len() as u32);
    kernel::read::<Checked>(gpu, &output, checks.len()).unwrap()
}

/// The CPU's three stress/strength ratios (tension, shear, compression) [-] of
/// `failure_check`, for leaving out the cases that f32 cannot decide.
fn ratios(law: &BondLaw, disc: &BondDisc, s: &BondState) -> [f64; 3] {
    let (sigma, tau) = peak_stresses(disc, s);
    match law.failure {
        BondFailure::Seed => [sigma / law.tensile_strength, tau / law.shear_strength, 0.0],
        BondFailure::MohrCoulomb {
            friction,
            compressive_strength,
        } => [
            sigma / law.tensile_strength,
            tau / (law.shear_strength + friction * (s.normal_force / disc.area).max(0.0)),
            peak_compressive_stress(disc, s) / compressive_strength,
        ],
    }
}

/// Bonds per outcome: [holds, tension, shear, compression], and those left out.
#[derive(Debug, Default)]
struct Counts {
    modes: [usize; 4],
    left_out: usize,
}

/// Tolerances, as fractions of each case's scale. The scale of a force is F = A·max(σb, τb,
/// σcb), the largest elastic force a bond holds [N], plus the dashpots' cn·|v|, cs·|v| with
/// |v| the bound |vA| + |vB| + (|ωA| + |ωB|)·(rA + rB) of the relative velocity [m/s]; that
/// of a moment is F·R̄ plus ct·|ω|, cb·|ω|, and for a torque also (rA + rB)·(the force's
/// scale). Every output is a sum of a few terms no larger than its scale, each reached from
/// the f32 inputs (rounded from f64: u = 2⁻²⁴ = 6·10⁻⁸ each) through at most ~20 operations
/// of at most 2.5 ULP (WGSL's division and length; 0.5 ULP for the rest): at most
/// 50·u = 3·10⁻⁶ of the scale. The direction n comes from a separation with an error of
/// 6·10⁻⁸·L = 1.5·10⁻⁸ m (position.rs), 10⁻⁷ rad, which turns the stored vectors by 10⁻⁷ of
/// their length: 4·10⁻⁶ in all. (Lavapipe, with correctly rounded division, gives 2·u.)
const TOL: f64 = 4e-6;
/// Relative tolerance of each constant of `bond_const`: a chain of at most 8 operations
/// (≤ 2.5 ULP each, the division) and one square root, which halves the error under it:
/// ≤ 20·u + 2.5 ULP ≈ 1.4·10⁻⁶, and the f64 → f32 rounding of the inputs.
const TOL_CONST: f64 = 2e-6;
/// Cases whose worst CPU ratio is within this of 1, or whose two largest ratios (≥ 1) are
/// within this of each other, may break differently in f32 and are left out: a ratio's f32
/// error is its stress's error over the strength, at most ~3·10⁻⁶·(1.2·σcb/σb = 12), so
/// 4·10⁻⁵ of a ratio; 10⁻⁴ gives a margin of two and a half.
const MARGIN: f64 = 1e-4;

/// Checks the GPU against the CPU law, bond by bond; returns the outcomes and the largest
/// errors (state, load, constants) as fractions of their scales.
fn compare(law: &BondLaw, dt: f64, cases: &[Case], outs: &[Out]) -> (Counts, [f64; 3]) {
    let strongest = law
        .tensile_strength
        .max(law.shear_strength)
        .max(compressive_strength());
    let mut counts = Counts::default();
    let mut worst = [0.0f64; 3];
    for (i, (c, o)) in cases.iter().zip(outs).enumerate() {
        // The GPU's constants.
        let g = &o.konst;
        for (gpu_v, cpu_v, what) in [
            (g.disc.radius, c.k.disc.radius, "radius"),
            (g.disc.area, c.k.disc.area, "area"),
            (g.disc.inertia, c.k.disc.inertia, "inertia"),
            (g.disc.polar, c.k.disc.polar, "polar"),
            (g.kn, c.k.kn, "kn"),
            (g.ks, c.k.ks, "ks"),
            (g.cn, c.k.cn, "cn"),
            (g.cs, c.k.cs, "cs"),
            (g.ct, c.k.ct, "ct"),
            (g.cb, c.k.cb, "cb"),
        ] {
            let err = (gpu_v as f64 - cpu_v).abs() / cpu_v.abs();
            worst[2] = worst[2].max(err);
            assert!(err < TOL_CONST, "bond {i} {what}: GPU {gpu_v} CPU {cpu_v}");
        }

        let mut state = c.state;
        let cpu = update_bond(law, &c.k, &mut state, &c.a, &c.b, dt);
        let disc = &c.k.disc;
        let f_scale = disc.area * strongest;
        let m_scale = f_scale * disc.radius;
        let v =
            c.a.v.length() + c.b.v.length() + (c.a.w.length() + c.b.w.length()) * (c.a.r + c.b.r);
        let w = c.a.w.length() + c.b.w.length();
        let scale_f = f_scale + (c.k.cn + c.k.cs) * v;
        let scale_t = m_scale + (c.k.ct + c.k.cb) * w + (c.a.r + c.b.r) * scale_f;

        // The state is advanced before the failure check, so it is compared in every case.
        let gs = BondState::from(&o.state);
        for (gpu_v, cpu_v, scale, what) in [
            (
                DVec3::splat(gs.normal_force),
                DVec3::splat(state.normal_force),
                f_scale,
                "normal force",
            ),
            (gs.shear_force, state.shear_force, f_scale, "shear force"),
            (
                DVec3::splat(gs.twist_moment),
                DVec3::splat(state.twist_moment),
                m_scale,
                "twist moment",
            ),
            (
                gs.bending_moment,
                state.bending_moment,
                m_scale,
                "bending moment",
            ),
        ] {
            let err = (gpu_v - cpu_v).abs().max_element() / scale;
            worst[0] = worst[0].max(err);
            assert!(
                err < TOL,
                "bond {i} {what}: GPU {gpu_v} CPU {cpu_v} (error {err:.2e} of scale)"
            );
        }

        // Left out: cases f32 cannot decide.
        let mut r = ratios(law, disc, &state);
        r.sort_by(|x, y| y.total_cmp(x));
        if (r[0] - 1.0).abs() < MARGIN || (r[1] >= 1.0 - MARGIN && r[0] - r[1] < MARGIN) {
            counts.left_out += 1;
            continue;
        }
        let gpu_mode = o.mode[0];
        assert!(gpu_mode <= 3, "bond {i}: failure code {gpu_mode}");
        assert_eq!(
            failure_mode(gpu_mode),
            cpu.err(),
            "bond {i}: ratios {r:?}, GPU state {gs:?}"
        );
        counts.modes[gpu_mode as usize] += 1;
        if let Ok(load) = cpu {
            for (gpu_v, cpu_v, scale, what) in [
                (dv(o.force_a), load.force_a, scale_f, "force"),
                (dv(o.torque_a), load.torque_a, scale_t, "torque A"),
                (dv(o.torque_b), load.torque_b, scale_t, "torque B"),
            ] {
                let err = (gpu_v - cpu_v).length() / scale;
                worst[1] = worst[1].max(err);
                assert!(
                    err < TOL,
                    "bond {i} {what}: GPU {gpu_v} CPU {cpu_v} (error {err:.2e} of scale)"
                );
            }
        }
    }
    (counts, worst)
}

#[test]
fn bond_kernel_matches_the_cpu_law() {
    let Some(gpu) = gpu() else { return };
    let dt = time_step();
    for mohr_coulomb in [false, true] {
        let law = law(mohr_coulomb);
        // Mohr–Coulomb 1 km out: the separation comes from the cell scheme, as in the engine.
        let centre = if mohr_coulomb {
            DVec3::new(1000.0, -1000.0, 0.0)
        } else {
            DVec3::ZERO
        };
        let cases = cases(&law, 21 + mohr_coulomb as u64, centre, 4096);
        let outs = run_gpu(&gpu, &law, dt, &cases);
        let (counts, worst) = compare(&law, dt, &cases, &outs);
        let [holds, tension, shear, compression] = counts.modes;
        eprintln!(
            "{}: {holds} hold, {tension} tension, {shear} shear, {compression} compression, \
             {} left out; largest errors: state {:.1e}, load {:.1e}, constants {:.1e}",
            if mohr_coulomb { "mohr-coulomb" } else { "seed" },
            counts.left_out,
            worst[0],
            worst[1],
            worst[2],
        );
        // The seeded set exercises the intact branch and every failure mode of the law.
        assert!(holds > 100 && tension > 100 && shear > 100, "{counts:?}");
        if mohr_coulomb {
            assert!(compression > 100, "{counts:?}");
        } else {
            assert_eq!(compression, 0, "the seed law never breaks in compression");
        }
        assert!(counts.left_out < 20, "{counts:?}");
    }
}

/// Which strength a threshold case sets from the GPU's stress.
#[derive(Clone, Copy, Debug)]
enum Target {
    /// σb = σmax.
    Tension,
    /// τb = τmax (with σn = 0 or tan φb = 0, so that τb' = τb exactly).
    Shear,
    /// σcb = σmin.
    Compression,
}

/// A threshold case: what it is, the law, the state [N, N·m], the strengths set to the
/// GPU's stresses, the mode when loaded exactly, the mode when the first of those strengths
/// is one f32 step higher.
type Threshold = (
    &'static str,
    GpuBondLaw,
    GpuBondState,
    &'static [Target],
    Option<FailureMode>,
    Option<FailureMode>,
);

/// A strength no stress of these cases comes near [Pa].
const UNREACHED: f32 = 1e30;

#[test]
fn bonds_loaded_exactly_to_a_threshold_break_in_its_mode() {
    // "Exactly" is in the GPU's own arithmetic: its stresses of each state are read back
    // first and the strengths set to them, because WGSL's division (2.5 ULP) makes the last
    // bit of a stress the device's. The template's disc, equal spheres.
    let Some(gpu) = gpu() else { return };
    let (m, i) = mass_inertia(RADIUS);
    let konst = BondConst::new(&law(true), RADIUS, RADIUS, m, m, i, i);
    let disc = GpuBondDisc::from(&konst.disc);
    let seed = GpuBondLaw::from(&law(false));
    let mc = GpuBondLaw::from(&law(true));
    let mc_no_friction = GpuBondLaw {
        friction: 0.0,
        ..mc
    };
    let state = |normal: f32, shear: [f32; 3], twist: f32, bending: [f32; 3]| GpuBondState {
        shear_force: shear,
        normal_force: normal,
        bending_moment: bending,
        twist_moment: twist,
    };
    let none = [0.0; 3];
    use FailureMode::*;
    use Target as T;
    let table: Vec<Threshold> = vec![
        (
            "pull, seed",
            seed,
            state(-5000.0, none, 0.0, none),
            &[T::Tension],
            Some(Tension),
            None,
        ),
        (
            "pull",
            mc,
            state(-5000.0, none, 0.0, none),
            &[T::Tension],
            Some(Tension),
            None,
        ),
        (
            "bend, seed",
            seed,
            state(0.0, none, 0.0, [50.0, -20.0, 7.0]),
            &[T::Tension],
            Some(Tension),
            None,
        ),
        (
            "shear, seed",
            seed,
            state(0.0, [0.0, 3000.0, 1000.0], 0.0, none),
            &[T::Shear],
            Some(Shear),
            None,
        ),
        (
            "shear",
            mc,
            state(0.0, [0.0, 3000.0, 1000.0], 0.0, none),
            &[T::Shear],
            Some(Shear),
            None,
        ),
        (
            "twist, seed",
            seed,
            state(0.0, none, -200.0, none),
            &[T::Shear],
            Some(Shear),
            None,
        ),
        (
            "twist",
            mc,
            state(0.0, none, 200.0, none),
            &[T::Shear],
            Some(Shear),
            None,
        ),
        // In tension σn = max(0, F̄n/A) = 0: no Mohr–Coulomb bonus.
        (
            "shear under tension",
            mc,
            state(-1000.0, [2000.0, 0.0, 0.0], 0.0, none),
            &[T::Shear],
            Some(Shear),
            None,
        ),
        (
            "push",
            mc,
            state(40000.0, none, 0.0, none),
            &[T::Compression],
            Some(Compression),
            None,
        ),
        (
            "push and bend",
            mc,
            state(30000.0, none, 0.0, [0.0, 80.0, 10.0]),
            &[T::Compression],
            Some(Compression),
            None,
        ),
        // The seed law never breaks in compression.
        (
            "push, seed",
            seed,
            state(40000.0, none, 0.0, none),
            &[T::Compression],
            None,
            None,
        ),
        // Ties: tension before shear before compression.
        (
            "pull and shear",
            mc,
            state(-5000.0, [0.0, 3000.0, 0.0], 0.0, none),
            &[T::Tension, T::Shear],
            Some(Tension),
            Some(Shear),
        ),
        (
            "pull and shear, seed",
            seed,
            state(-5000.0, [0.0, 3000.0, 0.0], 0.0, none),
            &[T::Tension, T::Shear],
            Some(Tension),
            Some(Shear),
        ),
        (
            "push and shear",
            mc_no_friction,
            state(40000.0, [3000.0, 0.0, 0.0], 0.0, none),
            &[T::Shear, T::Compression],
            Some(Shear),
            Some(Compression),
        ),
        // Pure bending: σmax = σmin = |M̄s|·R̄/I.
        (
            "bend",
            mc,
            state(0.0, none, 0.0, [50.0, -20.0, 7.0]),
            &[T::Tension, T::Compression],
            Some(Tension),
            Some(Compression),
        ),
        (
            "bend and twist",
            mc,
            state(0.0, none, 150.0, [50.0, -20.0, 7.0]),
            &[T::Tension, T::Shear, T::Compression],
            Some(Tension),
            Some(Shear),
        ),
    ];
    // The stresses, as the GPU computes them, with every strength out of reach.
    let far = |l: GpuBondLaw| GpuBondLaw {
        tensile_strength: UNREACHED,
        shear_strength: UNREACHED,
        compressive_strength: UNREACHED,
        ..l
    };
    let probe: Vec<Check> = table
        .iter()
        .map(|&(_, law, state, ..)| Check {
            law: far(law),
            disc,
            state,
        })
        .collect();
    let stresses = run_checks(&gpu, &probe);
    for (p, (what, ..)) in stresses.iter().zip(&table) {
        assert_eq!(
            p.mode[0], HOLDS,
            "{what}: broke with every strength out of reach"
        );
    }
    for bump in [false, true] {
        let checks: Vec<Check> = table
            .iter()
            .zip(&stresses)
            .map(|(&(_, law, state, targets, ..), p)| {
                let mut law = far(law);
                let [sigma, tau, sigma_min, _] = p.stresses;
                for (j, t) in targets.iter().enumerate() {
                    let (strength, stress) = match t {
                        T::Tension => (&mut law.tensile_strength, sigma),
                        T::Shear => (&mut law.shear_strength, tau),
                        T::Compression => (&mut law.compressive_strength, sigma_min),
                    };
                    assert!(stress > 0.0);
                    // One f32 step up (the stresses are positive).
                    *strength = if bump && j == 0 {
                        f32::from_bits(stress.to_bits() + 1)
                    } else {
                        stress
                    };
                }
                Check { law, disc, state }
            })
            .collect();
        let got = run_checks(&gpu, &checks);
        for (g, &(what, _, _, targets, exact, bumped)) in got.iter().zip(&table) {
            let expected = if bump { bumped } else { exact };
            assert_eq!(
                failure_mode(g.mode[0]),
                expected,
                "{what} ({targets:?}{}): stresses {:?}",
                if bump {
                    ", first one f32 step higher"
                } else {
                    ""
                },
                g.stresses
            );
        }
    }
}

#[test]
fn nan_stresses_never_break_a_bond_but_do_not_stop_others() {
    let Some(gpu) = gpu() else { return };
    let (m, i) = mass_inertia(RADIUS);
    let nan = f32::NAN;
    let mut checks = Vec::new();
    let mut expected = Vec::new();
    for mohr_coulomb in [false, true] {
        let law = law(mohr_coulomb);
        let konst = BondConst::new(&law, RADIUS, RADIUS, m, m, i, i);
        let disc = konst.disc;
        let a = disc.area as f32;
        let sb = law.tensile_strength as f32;
        let tb = law.shear_strength as f32;
        let cb = compressive_strength() as f32;
        for state in [
            // Everything NaN: holds.
            GpuBondState {
                shear_force: [nan; 3],
                normal_force: nan,
                bending_moment: [nan; 3],
                twist_moment: nan,
            },
            // σmax and σmin NaN, τmax twice τb: shear (σn = max(NaN, 0) = 0).
            GpuBondState {
                shear_force: [0.0, 2.0 * tb * a, 0.0],
                normal_force: nan,
                ..Default::default()
            },
            // τmax NaN, pulled to twice σb: tension.
            GpuBondState {
                shear_force: [nan, 0.0, 0.0],
                normal_force: -2.0 * sb * a,
                ..Default::default()
            },
            // σmax and σmin NaN, nothing else: holds.
            GpuBondState {
                bending_moment: [0.0, nan, 0.0],
                ..Default::default()
            },
            // τmax NaN, pushed to twice σcb: compression under Mohr–Coulomb, holds under seed.
            GpuBondState {
                normal_force: 2.0 * cb * a,
                twist_moment: nan,
                ..Default::default()
            },
        ] {
            let cpu = failure_check(&law, &disc, &BondState::from(&state));
            checks.push(Check {
                law: (&law).into(),
                disc: (&disc).into(),
                state,
            });
            expected.push(cpu);
        }
    }
    let got = run_checks(&gpu, &checks);
    for (j, (g, e)) in got.iter().zip(&expected).enumerate() {
        assert_eq!(
            failure_mode(g.mode[0]),
            *e,
            "case {j}: stresses {:?}",
            g.stresses
        );
    }
    // The set holds both outcomes: NaN never breaks, a finite criterion still does.
    assert!(expected.contains(&None) && expected.iter().filter(|e| e.is_some()).count() >= 4);
}
