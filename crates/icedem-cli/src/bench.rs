//! `icedem bench`: a fixed bonded plate pushed by a rigid cylinder, timed per thread count.
//!
//! The case (issue 2): 200 × 100 × 2 spheres of 0.1 m on a cubic lattice (99,400 bonds),
//! density 900 kg/m³, drifting at 1 m/s into a fixed vertical cylinder placed 0.5 mm from its
//! leading edge, so the contacts and breaking start within the first hundred steps.

use anyhow::Result;
use glam::DVec3;
use icedem::build::build;
use icedem::scenario::{self, Shape};
use std::time::Instant;

fn case() -> Result<scenario::Scenario> {
    let src = scenario::templates::find("level-cylinder")
        .map(|t| t.source)
        .unwrap_or_default();
    let mut s =
        scenario::parse(src, "level-cylinder template").map_err(|e| anyhow::anyhow!("{e}"))?;
    let radius = 1.0;
    s.ice.density = 900.0;
    s.ice.level = Some(scenario::LevelIce {
        length: 20.0,
        width: 10.0,
        thickness: 0.2,
        particle_diameter: 0.1,
        packing: scenario::Packing::Cubic,
        position: [-radius - 0.0005 - 20.0, -5.0],
        velocity: DVec3::new(1.0, 0.0, 0.0),
        kb_kn: 1.0,
        ramp_time: 0.0,
    });
    s.structure.shape = Shape::Cylinder {
        radius,
        height: 4.0,
    };
    s.structure.position = DVec3::new(0.0, 0.0, -2.0);
    Ok(s)
}

pub fn run(steps: u64, threads: &[usize]) -> Result<()> {
    let s = case()?;
    let model = build(&s)?;
    println!(
        "bench: bonded plate {} particles, {} bonds, Δt = {:.3e} s, {} steps",
        model.particles.len(),
        model.bonds.len(),
        model.dt,
        steps
    );
    println!(
        "{:>7} {:>10} {:>16} {:>10} {:>9} {:>9} {:>9} {:>9} {:>8}",
        "threads",
        "wall_s",
        "particle-steps/s",
        "bytes/part",
        "neighbors",
        "contacts",
        "bonds",
        "integrate",
        "broken"
    );
    let mut first: Option<Vec<DVec3>> = None;
    for &t in threads {
        let mut sim = icedem::engine::backend::cpu(&model, t)?;
        let t0 = Instant::now();
        sim.advance_plain(steps);
        let wall = t0.elapsed().as_secs_f64();
        let n = sim.particle_count() as f64;
        let stages = sim.stage_times();
        let total = stages
            .iter()
            .map(|(_, d)| d.as_secs_f64())
            .sum::<f64>()
            .max(1e-12);
        let pct: Vec<String> = stages
            .iter()
            .map(|(_, d)| format!("{:.0}%", 100.0 * d.as_secs_f64() / total))
            .collect();
        // The columns of the header, in the CPU backend's stage order.
        let stage = |k: usize| pct.get(k).map_or("-", |s| s.as_str());
        println!(
            "{:>7} {:>10.2} {:>16.3e} {:>10.0} {:>9} {:>9} {:>9} {:>9} {:>8}",
            sim.threads(),
            wall,
            n * steps as f64 / wall,
            sim.memory_bytes() as f64 / n,
            stage(0),
            stage(1),
            stage(2),
            stage(3),
            sim.broken_total()
        );
        // The same bits for any thread count (DESIGN.md): check it here too.
        match &first {
            None => first = Some(sim.positions().to_vec()),
            Some(p) => {
                if p.as_slice() != sim.positions() {
                    anyhow::bail!("positions differ between thread counts: determinism is broken");
                }
            }
        }
    }
    Ok(())
}
