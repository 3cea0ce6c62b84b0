//! Rule pinned: a level-ice sheet crushing and breaking against the level-cone template's cone
//! gives, on the GPU, the CPU's ice force history and broken bonds within stated tolerances;
//! run twice on the GPU it gives the same bits.

mod common;

use common::*;
use glam::DVec3;
use icedem::engine::Simulation;
use icedem::model::Model;
use icedem_gpu::engine::GpuEngine;

use common::level_cone_case as case;

struct History {
    fx: Vec<f64>,
    broken: [u64; icedem::physics::bond::MODES],
    positions: Vec<DVec3>,
}

fn on_gpu(m: &Model, steps: u64) -> History {
    let gpu = gpu().expect("checked by the caller");
    let mut e = GpuEngine::new(gpu, m).unwrap();
    e.advance(steps, |_, _| true).unwrap();
    History {
        fx: e.take_probes().iter().map(|p| p.force.x).collect(),
        broken: e.broken_by_mode,
        positions: e.positions().unwrap(),
    }
}

fn on_cpu(m: &Model, steps: u64) -> History {
    let mut sim = Simulation::new(m, 1).unwrap();
    let mut fx = Vec::new();
    sim.run(steps, |_, p| fx.push(p.force.x));
    History {
        fx,
        broken: sim.broken_by_mode,
        positions: sim.position.clone(),
    }
}

#[test]
fn level_cone_on_the_gpu_follows_the_cpu() {
    if gpu().is_none() {
        return;
    }
    let m = case();
    let steps = 6000;
    let cpu = on_cpu(&m, steps);
    let gpu = on_gpu(&m, steps);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let peak = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let first = |v: &[f64]| v.iter().position(|&f| f > 0.0);
    let dx = gpu
        .positions
        .iter()
        .zip(&cpu.positions)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    eprintln!(
        "{} particles, {steps} steps of {:.2e} s: first contact at step {:?} (CPU {:?}); mean Fx {:.1} N (CPU {:.1}); peak {:.1} N (CPU {:.1}); broken {:?} (CPU {:?}); max |Δx| {:.2e} m",
        m.particles.len(),
        m.dt,
        first(&gpu.fx),
        first(&cpu.fx),
        mean(&gpu.fx),
        mean(&cpu.fx),
        peak(&gpu.fx),
        peak(&cpu.fx),
        gpu.broken,
        cpu.broken,
        dx
    );
    // Tolerances. f32 positions meet the cone within a step of the f64 ones; after the first
    // breaks the two runs are different realisations of the same fracture (a bond at its
    // threshold breaks in one and not the other), so the loads and breaks are compared as
    // statistics. Measured on lavapipe (288 particles, 6,000 steps): first contact at step
    // 1,924 (CPU 1,925), mean Fx +0.05 %, peak +0.03 %, 176 bonds broken (CPU 184). The bounds
    // are several times those.
    let (fg, fc) = (first(&gpu.fx).unwrap(), first(&cpu.fx).unwrap());
    assert!(fg.abs_diff(fc) <= 2, "first contact at step {fg} vs {fc}");
    let (gm, cm) = (mean(&gpu.fx), mean(&cpu.fx));
    assert!((gm - cm).abs() < 0.05 * cm.abs(), "mean Fx {gm} vs {cm}");
    let (gp, cp) = (peak(&gpu.fx), peak(&cpu.fx));
    assert!((gp - cp).abs() < 0.05 * cp, "peak Fx {gp} vs {cp}");
    let (bg, bc) = (
        gpu.broken.iter().sum::<u64>(),
        cpu.broken.iter().sum::<u64>(),
    );
    assert!(bc > 50, "the case must break bonds: {bc}");
    assert!(
        bg.abs_diff(bc) as f64 <= 0.15 * bc as f64,
        "broken {bg} vs {bc}"
    );
}

#[test]
fn a_pair_list_that_must_grow_gives_the_bits_of_one_large_enough() {
    if gpu().is_none() {
        return;
    }
    let m = case();
    let steps = 4000;
    let run = |capacity: u32| {
        let mut e = GpuEngine::with_pair_capacity(gpu().unwrap(), &m, capacity).unwrap();
        e.advance(steps, |_, _| true).unwrap();
        let fx: Vec<f64> = e.take_probes().iter().map(|p| p.force.x).collect();
        (
            fx,
            e.positions().unwrap(),
            e.enlargements,
            e.pair_capacity(),
        )
    };
    // A list of 4 pairs overflows once the sheet breaks against the cone (hundreds of
    // unbonded pairs), and grows several times; the steps are taken again from where they
    // stopped.
    let small = run(4);
    let large = run(100_000);
    eprintln!("enlarged {} times to {} pairs", small.2, small.3);
    assert!(small.2 >= 2, "enlarged {} times", small.2);
    assert_eq!(large.2, 0);
    assert_eq!(small.0, large.0);
    assert_eq!(small.1, large.1);
}

#[test]
fn an_entry_list_that_must_grow_gives_the_bits_of_one_large_enough() {
    if gpu().is_none() {
        return;
    }
    let m = case();
    // The sheet meets the cone at step ~1,924 (below).
    let steps = 2500;
    let run = |entries: u32| {
        let mut e = GpuEngine::with_capacities(gpu().unwrap(), &m, 100_000, Some(entries)).unwrap();
        e.advance(steps, |_, _| true).unwrap();
        let fx: Vec<f64> = e.take_probes().iter().map(|p| p.force.x).collect();
        let state = e.engine_state().unwrap();
        let in_use = e.structure.entries_in_use(&e.gpu).unwrap();
        (
            fx,
            e.positions().unwrap(),
            e.entry_enlargements,
            state.wall_slot,
            in_use,
        )
    };
    // Four entries hold far fewer than the particles near the cone: the first build
    // overflows, the list grows and the step is taken again from where it stopped. 1,024
    // hold all 288 particles.
    let small = run(4);
    let large = run(1024);
    eprintln!(
        "entry list enlarged {} times; {} of {} particles hold entries at the end",
        small.2,
        small.4,
        m.particles.len()
    );
    assert!(small.2 >= 1, "enlarged {} times", small.2);
    // The sheet's far end is left out: the list is not every particle.
    assert!(small.4 > 0 && (small.4 as usize) < m.particles.len());
    assert_eq!(large.2, 0);
    assert!(
        small.0.iter().any(|&f| f != 0.0),
        "the sheet never met the cone"
    );
    assert_eq!(small.0, large.0);
    assert_eq!(small.1, large.1);
    assert_eq!(small.3, large.3);
    assert_eq!(small.4, large.4);
}

#[test]
fn level_cone_on_the_gpu_twice_gives_the_same_bits() {
    if gpu().is_none() {
        return;
    }
    let m = case();
    let a = on_gpu(&m, 1500);
    let b = on_gpu(&m, 1500);
    assert_eq!(a.fx, b.fx);
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.broken, b.broken);
}

/// The structure's displacement at the end of every 64-step batch, and Fx per step, on the
/// GPU and the CPU, for `m` with its structure moving as `motion`.
fn moving(motion: icedem::model::StructureMotion, steps: u64) -> [(Vec<DVec3>, Vec<f64>); 2] {
    let mut m = case();
    m.motion = motion;
    let mut e = GpuEngine::new(gpu().unwrap(), &m).unwrap();
    let mut gpu_u = Vec::new();
    e.advance(steps, |e, _| {
        gpu_u.push(e.structure_state.displacement);
        true
    })
    .unwrap();
    let gpu_fx = e.take_probes().iter().map(|p| p.force.x).collect();
    let mut sim = Simulation::new(&m, 1).unwrap();
    let mut cpu_u = Vec::new();
    let mut cpu_fx = Vec::new();
    sim.run(steps, |s, p| {
        cpu_fx.push(p.force.x);
        if s.step % icedem_gpu::engine::BATCH as u64 == 0 {
            cpu_u.push(s.structure_state.displacement);
        }
    });
    [(gpu_u, gpu_fx), (cpu_u, cpu_fx)]
}

#[test]
fn a_towed_and_a_sprung_structure_move_as_on_the_cpu() {
    if gpu().is_none() {
        return;
    }
    // Towed into the ice at 0.3 m/s: the displacement is v·t on both.
    let v = DVec3::new(-0.3, 0.0, 0.0);
    let [(gu, gf), (cu, cf)] = moving(icedem::model::StructureMotion::Towed(v), 4480);
    let du = gu
        .iter()
        .zip(&cu)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    let first = |v: &[f64]| v.iter().position(|&f| f > 0.0).unwrap();
    eprintln!(
        "towed: max |Δu| {du:.2e} m, first contact at step {} (CPU {})",
        first(&gf),
        first(&cf)
    );
    // f32 offsets accumulate v·Δt with a rounding of ≤ 2⁻²⁵·L per step (L = 0.125 m), as
    // particle positions do: 1.7·10⁻⁵ m over the 4,480 steps (measured: 9·10⁻⁶ m, of 6 mm).
    let bound = 4480.0 * 0.125 * 2f64.powi(-25);
    assert!(
        du < bound,
        "towed displacement differs by {du} m (bound {bound} m)"
    );
    assert!(first(&gf).abs_diff(first(&cf)) <= 2);

    // On springs, 5 Hz, 5 % damping, 20 t: the ice load deflects it by millimetres.
    let mass = 2e4;
    let k = mass * (2.0 * std::f64::consts::PI * 5.0f64).powi(2);
    let c = 2.0 * 0.05 * (k * mass).sqrt();
    let osc = icedem::physics::structure_dynamics::Oscillator {
        mass,
        stiffness: DVec3::new(k, k, 0.0),
        damping: DVec3::new(c, c, 0.0),
    };
    let [(gu, _), (cu, _)] = moving(icedem::model::StructureMotion::Springs(osc), 6016);
    let peak = cu.iter().map(|u| u.length()).fold(0.0, f64::max);
    let du = gu
        .iter()
        .zip(&cu)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f64::max);
    eprintln!("springs: peak |u| {peak:.3e} m, max |Δu| {du:.2e} m");
    assert!(peak > 1e-4, "the ice must deflect the structure: {peak} m");
    // The load histories agree to a few per cent after the first breaks (the fracture
    // tolerance of level_cone_on_the_gpu_follows_the_cpu); the deflection follows them.
    assert!(du < 0.05 * peak, "deflection differs by {du} m of {peak} m");
    assert!(
        gu.iter().all(|u| u.z == 0.0),
        "z has no spring: it stays fixed"
    );
}
