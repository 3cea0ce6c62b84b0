//! Rule pinned: a level-ice sheet crushing and breaking against the level-cone template's cone
//! gives, on the GPU, the CPU's ice force history and broken bonds within stated tolerances;
//! run twice on the GPU it gives the same bits.

mod common;

use common::*;
use glam::DVec3;
use icedem::build::{build, Model};
use icedem::engine::Simulation;
use icedem::scenario::{self, templates};
use icedem_gpu::engine::GpuEngine;

/// The level-cone template's sheet cut to 1.5 m × 1.5 m in front of the cone, drifting at
/// full speed from the start, 5 mm from touching it (as the CPU golden test cuts it).
fn case() -> Model {
    let t = templates::find("level-cone").expect("shipped template");
    let text = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
    let mut s = scenario::parse(&text, "level-cone.toml").expect("template validates");
    let level = s.ice.level.as_mut().expect("level ice");
    let front = level.position[0] + level.length;
    let centre = level.position[1] + 0.5 * level.width;
    level.ramp_time = 0.0;
    level.length = 1.5;
    level.width = 1.5;
    level.position = [front - 1.5, centre - 0.75];
    for _ in 0..400 {
        let mut next = s.clone();
        next.ice.level.as_mut().unwrap().position[0] += 0.01;
        if build(&next).is_err() {
            s.ice.level.as_mut().unwrap().position[0] -= 0.005;
            break;
        }
        s = next;
    }
    build(&s).expect("builds")
}

struct History {
    fx: Vec<f64>,
    broken: [u64; 3],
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
