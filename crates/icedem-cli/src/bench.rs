//! `icedem bench`: a fixed bonded plate pushed by a rigid cylinder, timed per backend, thread
//! count and plate size.
//!
//! The case (issue 2): 200 × 100 × 2 spheres of 0.1 m on a cubic lattice (99,400 bonds),
//! density 900 kg/m³, drifting at 1 m/s into a fixed vertical cylinder placed 0.5 mm from its
//! leading edge, so the contacts and breaking start within the first hundred steps.
//! `--particles N` scales the plate (twice as long as wide, two layers) to about N spheres.

use crate::backend::BackendArg;
use crate::flags;
use anyhow::Result;
use glam::DVec3;
use icedem::assemble::build;
use icedem::scenario::{self, Shape};
use std::time::Instant;

/// What `icedem bench` was asked.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// Steps per measurement, 1..=1e9.
    #[arg(long, default_value_t = 2000, allow_negative_numbers = true, value_parser = flags::count(flags::MAX_BENCH_STEPS))]
    pub steps: u64,
    /// Thread counts to measure (CPU backend), comma-separated, each 1..=1024.
    #[arg(long, value_delimiter = ',', default_value = "1,2", allow_negative_numbers = true, value_parser = flags::bench_threads)]
    pub threads: Vec<usize>,
    /// Plate sizes to measure [particles], comma-separated (e.g. 1e5,1e6,4e6); default the
    /// 40,000-particle plate.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = flags::bench_particles)]
    pub particles: Vec<usize>,
    /// The engine: cpu or gpu (auto picks as `run --backend auto` does).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: BackendArg,
    /// Benchmark the viewer's renderer instead of an engine: frames/s drawing and playing
    /// --particles (default 1e5,1e6) at 1280×720, and the time from opening a 1 GB results
    /// folder to its first frame drawn.
    #[arg(long)]
    pub viewer: bool,
}

/// The plate of about `particles` spheres (None: 200 × 100 × 2).
fn case(particles: Option<usize>) -> Result<scenario::Scenario> {
    let src = scenario::templates::find("level-cylinder")
        .map(|t| t.source)
        .unwrap_or_default();
    let mut s =
        scenario::parse(src, "level-cylinder template").map_err(|e| anyhow::anyhow!("{e}"))?;
    let radius = 1.0;
    let d = 0.1;
    // Two layers, length = 2 × width: N = 2·(L/d)·(W/d) = 4·(W/d)².
    let width = particles.map_or(10.0, |n| (d * (n as f64 / 4.0).sqrt()).round().max(1.0));
    let length = 2.0 * width;
    s.ice.density = 900.0;
    s.ice.level = Some(scenario::LevelIce {
        length,
        width,
        thickness: 0.2,
        particle_diameter: d,
        packing: scenario::Packing::Cubic,
        position: [-radius - 0.0005 - length, -0.5 * width],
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

/// Steps a GPU bench times stage by stage after the timed run [-].
const PROFILED_STEPS: u64 = 20;

pub fn run(args: &BenchArgs) -> Result<()> {
    if args.viewer {
        return viewer(args);
    }
    let sizes: Vec<Option<usize>> = if args.particles.is_empty() {
        vec![None]
    } else {
        args.particles.iter().map(|&n| Some(n)).collect()
    };
    // A size that fails (a model larger than a device buffer, say) is reported and the
    // others still run; the command fails at the end.
    let mut failed = 0;
    for size in sizes {
        if let Err(e) = bench_size(args, size) {
            eprintln!("error: {e:#}");
            failed += 1;
        }
    }
    if failed > 0 {
        anyhow::bail!("{failed} of the sizes could not be benched");
    }
    Ok(())
}

/// One size of the bench: the plate of about `size` particles (the default plate without).
fn bench_size(args: &BenchArgs, size: Option<usize>) -> Result<()> {
    let steps = args.steps;
    let s = case(size)?;
    let model = build(&s)?;
    println!(
        "bench: bonded plate {} particles, {} bonds, Δt = {:.3e} s, {} steps, backend {}",
        model.particles.len(),
        model.bonds.len(),
        model.dt,
        steps,
        clap::ValueEnum::to_possible_value(&args.backend)
            .map_or("?".into(), |v| v.get_name().to_string())
    );
    // The GPU backend is one device: one measurement, no thread counts.
    let threads: Vec<usize> = if args.backend == BackendArg::Cpu {
        args.threads.clone()
    } else {
        vec![0]
    };
    let mut first: Option<Vec<DVec3>> = None;
    let mut header = false;
    for &t in &threads {
        let mut sim = args.backend.make(&model, t)?;
        let t0 = Instant::now();
        sim.advance_plain(steps);
        if let Some(why) = sim.failure() {
            anyhow::bail!("{why}");
        }
        let wall = t0.elapsed().as_secs_f64();
        let n = sim.particle_count() as f64;
        let memory = sim.memory_bytes();
        if args.backend != BackendArg::Cpu {
            // A device runs a batch of steps as one submission; the split by stage comes
            // from further steps with each stage submitted and waited for on its own.
            sim.set_profiling(true);
            sim.advance_plain(steps.min(PROFILED_STEPS));
        }
        let stages = sim.stage_times();
        if !header {
            println!("device: {}", sim.device());
            print!(
                "{:>7} {:>10} {:>16} {:>10}",
                "threads", "wall_s", "particle-steps/s", "bytes/part"
            );
            for (name, _) in &stages {
                print!(" {name:>9}");
            }
            println!(" {:>8}", "broken");
            header = true;
        }
        let total = stages
            .iter()
            .map(|(_, d)| d.as_secs_f64())
            .sum::<f64>()
            .max(1e-12);
        print!(
            "{:>7} {:>10.2} {:>16.3e} {:>10.0}",
            sim.threads(),
            wall,
            n * steps as f64 / wall,
            memory as f64 / n,
        );
        for (_, d) in &stages {
            print!(" {:>8.0}%", 100.0 * d.as_secs_f64() / total);
        }
        println!(" {:>8}", sim.broken_total());
        let parts = sim.memory_parts();
        if !parts.is_empty() {
            let split: Vec<String> = parts
                .iter()
                .map(|(what, b)| format!("{what} {:.0}", *b as f64 / n))
                .collect();
            println!("        bytes/part on the device: {}", split.join(", "));
        }
        if let Some(bytes) = sim.traffic_per_step() {
            // The rate of the timed run, before the profiled steps.
            let rate = n * steps as f64 / wall;
            let per = bytes as f64 / n;
            println!(
                "        device traffic: at least {per:.0} B per particle-step, so at least {:.2} GB/s achieved",
                per * rate / 1e9
            );
        }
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

/// `icedem bench --viewer`.
fn viewer(args: &BenchArgs) -> Result<()> {
    use icedem_viewer::bench;
    let (_, _, adapter) = icedem_render::headless::device()?;
    println!("viewer renderer on {adapter}, 1280×720 pixels");
    let sizes = if args.particles.is_empty() {
        vec![100_000, 1_000_000]
    } else {
        args.particles.clone()
    };
    let frames = 20;
    println!(
        "{:>12} {:>14} {:>14}",
        "particles", "draw [fps]", "play [fps]"
    );
    for n in sizes {
        let r = bench::measure(n, (1280, 720), frames)?;
        println!(
            "{:>12} {:>14.2} {:>14.2}",
            r.particles, r.draw_fps, r.play_fps
        );
    }
    let o = bench::opening(1 << 30, 1_000_000, (1280, 720))?;
    println!(
        "opening a {:.2} GB results folder ({} frames of {} particles): device {:.3} s, \
         open {:.3} s, first frame drawn {:.3} s later",
        o.bytes as f64 / 1e9,
        o.frames,
        o.particles,
        o.device_s,
        o.open_s,
        o.first_frame_s
    );
    Ok(())
}
