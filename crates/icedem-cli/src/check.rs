//! `icedem check`: the model summary an engineer reads before running.

use anyhow::{Context, Result};
use icedem::assemble::{build, Estimate};
use icedem::model::backend::Backend;
use icedem::model::Model;
use icedem::run::derived;
use icedem::scenario::{Scenario, Shape};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `icedem check` was asked.
#[derive(clap::Args)]
pub struct CheckArgs {
    /// Scenario file (TOML).
    pub file: PathBuf,
    /// Worker threads for the run-time estimate (default: all cores), at most 1024.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = crate::flags::threads)]
    pub threads: usize,
    /// Simulated time [s], overriding run.duration, as `icedem run --duration` does: the
    /// steps, wall time and output size of a short trial. Must be > 0 and ≤ 1e6.
    #[arg(long, allow_negative_numbers = true, value_name = "S", value_parser = crate::flags::positive("[s]"))]
    pub duration: Option<f64>,
}

/// Runs `icedem check` on the loaded scenario `s`.
pub fn command(args: &CheckArgs, mut s: Scenario) -> Result<()> {
    crate::flags::duration_in_range(args.duration)?;
    if let Some(d) = args.duration {
        s.run.duration = d;
    }
    print(&args.file, &s, args.threads)
}

/// Refuses, naming the file, a scenario whose model the engine cannot index or this process
/// cannot hold ([`icedem::assemble::Estimate::check`]), before anything is built; returns the
/// estimate.
pub fn fits(file: &Path, s: &Scenario) -> Result<Estimate> {
    let estimate = estimate(file, s)?;
    refuse_past_limits(file, &estimate)?;
    Ok(estimate)
}

/// The scenario's [`icedem::assemble::estimate`]; an error names the file.
fn estimate(file: &Path, s: &Scenario) -> Result<Estimate> {
    icedem::assemble::estimate(s).with_context(|| file.display().to_string())
}

/// [`fits`] for an estimate at hand.
fn refuse_past_limits(file: &Path, estimate: &Estimate) -> Result<()> {
    let limit = icedem::model::memory::limit();
    estimate
        .check(limit)
        .with_context(|| file.display().to_string())?;
    Ok(())
}

/// Prints `icedem check`'s summary of the scenario `s` read from `file`: the estimate, the
/// ice, the structure and the built model with its timed steps on `threads` threads and the
/// GPU's.
pub fn print(file: &Path, s: &Scenario, threads: usize) -> Result<()> {
    // The estimate first: a model too large for this machine is reported before it is built.
    let estimate = estimate(file, s)?;
    println!(
        "{}: {} ({})",
        file.display(),
        derived::estimate(&estimate).text,
        icedem::model::memory::limit()
    );
    refuse_past_limits(file, &estimate)?;
    // The mesh file's warnings come from a reading of their own, done before the model is
    // built so that its memory is given back first (a mesh of millions of triangles would
    // otherwise be held a third time).
    print_mesh_warnings(s);
    let model = build(s)?;
    let mut sim = icedem::engine::backend::cpu(&model, threads)?;
    println!("{}: ok", file.display());
    if !s.title.is_empty() {
        println!("  {}", s.title);
    }
    print_ice(s, &model, threads)?;
    print_structure(s, sim.as_ref())?;
    print_model(s, &model, sim.as_mut());
    // The CPU engine's memory is given back before the GPU's copy of the model is made.
    drop(sim);
    print_gpu_estimate(&model);
    Ok(())
}

/// Prints each line of `lines` on its own line, indented by its depth.
fn print_lines(lines: impl IntoIterator<Item = derived::Line>) {
    for l in lines {
        println!("{l}");
    }
}

/// The ice section: its properties and strengths, the bonds, crushing, the level sheet and
/// its lattice strengths, the floe and brash fields and the ridge; then the water's wave.
fn print_ice(s: &Scenario, model: &Model, threads: usize) -> Result<()> {
    println!("ice");
    print_lines(derived::ice(s));
    println!("{}", derived::crushing(s, model));
    print_lines(derived::level_ice(s, model));
    print_lattice_strengths(s, threads);
    print_lines(derived::floes(s)?);
    print_lines(derived::brash(s)?);
    print_lines(derived::ridge(s)?);
    if let Some(wave) = derived::wave(s) {
        println!("water");
        println!("{wave}");
    }
    Ok(())
}

/// The structure section ([`derived::structure`]): its shape (each part of a composite
/// under it), place, triangles, legs, motion and local-force panels.
fn print_structure(s: &Scenario, sim: &dyn Backend) -> Result<()> {
    println!("structure");
    let mut lines = derived::structure(s, sim).into_iter();
    if let Some(shape) = lines.next() {
        println!("{shape}");
    }
    if let Shape::Composite { parts } = &s.structure.shape {
        print_parts(parts)?;
    }
    print_lines(lines);
    Ok(())
}

/// The model section ([`derived::ModelFigures`]): counts, time step, steps and first
/// contact, then, after timing steps of the real model for the estimate, its memory,
/// checkpoint and wall time.
fn print_model(s: &Scenario, model: &Model, sim: &mut dyn Backend) {
    println!("model");
    print_lines(derived::ModelFigures::measure(s, model, sim).lines());
}

/// Steps the GPU backend takes before its sample is timed: the first submission compiles the
/// kernels and allocates the contact lists, which a run pays once.
const GPU_WARMUP_STEPS: u64 = 2;

/// The GPU backend's estimate beside the CPU's: one line of wall time and one of device
/// memory, or one line saying why the GPU cannot run this model here. A GPU that is missing,
/// refuses the model (a buffer past the device's limits) or fails while stepping is a
/// line of output, never a failure of `check`.
fn print_gpu_estimate(model: &icedem::model::Model) {
    // Device errors (wgpu's validation and out-of-memory errors) come back as errors: the
    // GPU crate installs a handler for them instead of wgpu's default panic.
    match gpu_sample(model) {
        Ok(g) => {
            println!(
                "  GPU: estimated wall time {} on {} ({:.2e} particle-steps/s; {}, after {GPU_WARMUP_STEPS} steps that compile the kernels){}",
                g.timing.estimate(model.steps),
                g.device.strip_prefix("GPU: ").unwrap_or(&g.device),
                g.timing.rate(),
                g.timing.method(),
                if g.software {
                    " (a software driver: a hardware GPU is many times faster)"
                } else {
                    ""
                }
            );
            println!(
                "  GPU: device memory {:.1} MiB ({:.0} bytes per particle, bonds included)",
                g.memory as f64 / 1048576.0,
                g.memory as f64 / g.particles.max(1) as f64
            );
        }
        Err(e) => println!("  GPU: not available ({e})"),
    }
}

/// What [`gpu_sample`] measured.
struct GpuSample {
    device: String,
    software: bool,
    timing: icedem::engine::timing::StepTiming,
    particles: usize,
    /// Device memory [bytes].
    memory: usize,
}

/// Loads the model on the GPU backend, takes the warm-up steps, then times its steps as the
/// CPU's are timed ([`icedem::engine::timing::time_steps`]).
fn gpu_sample(model: &icedem::model::Model) -> Result<GpuSample, String> {
    use icedem::model::backend::Backend;
    // The backend `--backend gpu` makes (`icedem_gpu::backend::make`), held by its own type
    // for the adapter's kind.
    let mut gpu = icedem_gpu::backend::GpuBackend::new(model)?;
    let software = gpu.engine().gpu.is_software();
    gpu.set_profiling(false);
    gpu.advance_plain(GPU_WARMUP_STEPS);
    if let Some(why) = gpu.failure() {
        return Err(why);
    }
    let timing = icedem::engine::timing::time_steps(&mut gpu);
    if let Some(why) = gpu.failure() {
        return Err(why);
    }
    Ok(GpuSample {
        device: gpu.device(),
        software,
        timing,
        particles: gpu.particle_count(),
        memory: gpu.memory_bytes(),
    })
}

/// The level sheet's σf and σc from the virtual tests of `icedem calibrate` at the sheet's
/// own h/d, beside the targets the scenario's T and S (or strengths) give: a fast estimate
/// (one beam and the prisms of the default series), not a cached table. Sheets thicker than
/// four particle diameters would take minutes here and are left to `icedem calibrate`.
fn print_lattice_strengths(s: &Scenario, threads: usize) {
    use icedem::calibrate::{bending, compression_series, BendingSpec, CompressionSpec, Micro};
    let Some(level) = &s.ice.level else { return };
    let ratio = level.thickness / level.particle_diameter;
    let targets = format!(
        "targets σf = {:.3} MPa, σc = {:.3} MPa",
        s.ice.flexural_strength / 1e6,
        s.ice.compressive_strength / 1e6
    );
    if ratio.is_nan() || ratio > 4.0 + 1e-9 {
        println!("  lattice strengths: h/d = {ratio:.2} > 4, run `icedem calibrate` for them ({targets})");
        return;
    }
    // A random packing's specimens are cut from a sheet of their own and take minutes to
    // break: the quick estimate would stop before they fail and print only a lower bound.
    if level.packing == icedem::scenario::Packing::Random {
        println!("  lattice strengths: not estimated for the random packing (its virtual tests take minutes), run `icedem calibrate` for them ({targets})");
        return;
    }
    let started = Instant::now();
    let result = Micro::from_scenario(s).and_then(|m| {
        let b = bending(
            &m,
            &BendingSpec {
                thickness_ratio: ratio,
                ..BendingSpec::default()
            },
            threads,
        )?;
        let c = compression_series(
            &m,
            &CompressionSpec {
                thickness_ratio: ratio,
                ..CompressionSpec::default()
            },
            3,
            threads,
        )?;
        Ok((b, c))
    });
    match result {
        Ok((b, c)) => {
            let f = if b.failed {
                format!("σf = {:.3} MPa", b.flexural_strength / 1e6)
            } else {
                format!(
                    "σf > {:.3} MPa (the beam did not fail)",
                    b.flexural_strength / 1e6
                )
            };
            let c_strength = c.strength();
            let c = match (c.strength(), c.not_reached()) {
                (Some(sc), _) if c.runs.len() > 1 => format!(
                    "σc = {:.3} ± {:.3} MPa over {} prisms",
                    sc / 1e6,
                    c.strength_sd() / 1e6,
                    c.runs.len()
                ),
                (Some(sc), _) => format!("σc = {:.3} MPa", sc / 1e6),
                (None, Some((p, _))) => format!("σc > {:.3} MPa (the prism did not fail)", p / 1e6),
                (None, None) => "σc not measured".to_string(),
            };
            println!(
                "  lattice strengths (estimate: `icedem calibrate`'s virtual tests at the sheet's h/d = {ratio:.2}, {:.1} s): {f}, {c}; {targets}",
                started.elapsed().as_secs_f64()
            );
            // SPEC §2.4b: the edge crushes only where the sheet behind it is stronger in
            // compression than pc; a weaker lattice spalls ahead of the face instead.
            if let (Some(k), Some(sc)) = (&s.element.crushing, c_strength) {
                let pc = k.pressure.unwrap_or(s.ice.compressive_strength);
                if pc > sc {
                    println!(
                        "  warning: the crushing pressure pc = {:.3} MPa exceeds the lattice's σc = {:.3} MPa from the virtual test: the sheet will fail in compression ahead of the structure instead of crushing at it; raise element.bond_compressive_strength_max (`icedem calibrate --target-compressive`) or lower element.crushing_pressure",
                        pc / 1e6,
                        sc / 1e6
                    );
                }
            }
        }
        Err(e) => println!("  lattice strengths: not estimated ({e}); {targets}"),
    }
}

/// `icedem preview`: top and side views of the built model.
pub fn preview(s: &Scenario, output: &Path) -> Result<()> {
    // A format we cannot write is refused before the model is built.
    icedem::output::plots::image_extension(output)?;
    let model = build(s)?;
    let positions: Vec<glam::DVec3> = model.particles.iter().map(|p| p.position).collect();
    let radii: Vec<f64> = model.particles.iter().map(|p| p.radius).collect();
    let bodies: Vec<u32> = model.particles.iter().map(|p| p.body).collect();
    let names: Vec<String> = model.bodies.iter().map(|b| b.name.clone()).collect();
    let lines = vec![
        format!(
            "{} particles, {} bonds, {}",
            positions.len(),
            model.bonds.len(),
            icedem::output::counted(model.bodies.len() as u64, "body", "bodies")
        ),
        format!(
            "Δt = {:.3e} s, {} steps for {} s",
            model.dt, model.steps, s.run.duration
        ),
    ];
    let input = icedem::output::PreviewInput {
        title: if s.title.is_empty() {
            "IceDEM model"
        } else {
            &s.title
        },
        positions: &positions,
        radii: &radii,
        bodies: &bodies,
        body_names: &names,
        mesh_vertices: &model.mesh.vertices,
        mesh_triangles: &model.mesh.triangles,
        water_level: 0.0,
        lines: &lines,
    };
    // The renderer draws the views where an adapter can (lavapipe included); else the
    // software rasteriser does (icedem::output::preview says why it stays).
    use icedem::output::preview::{Drawn, ViewDrawer};
    let mut gpu = icedem_render::preview::PreviewDrawer::new();
    let adapter = gpu
        .as_ref()
        .map(|d| d.adapter().to_string())
        .map_err(|_| ());
    let drawer = gpu.as_mut().ok().map(|d| d as &mut dyn ViewDrawer);
    let how = match (
        icedem::output::render_preview_with(output, &input, drawer)?,
        adapter,
    ) {
        (Drawn::Drawer(_), Ok(a)) => format!("the GPU renderer ({a})"),
        (Drawn::Software(Some(why)), _) => {
            format!("the software rasteriser (the GPU renderer failed: {why})")
        }
        (_, Err(_)) => "the software rasteriser (no usable GPU adapter)".into(),
        (_, Ok(_)) => "the software rasteriser (nothing to draw)".into(),
    };
    eprintln!("note: preview drawn by {how}");
    Ok(())
}

/// The parts of a composite structure, with their triangle counts, and a warning for each
/// pair of parts that intersect.
fn print_parts(parts: &[icedem::scenario::Part]) -> Result<()> {
    use icedem::assemble::structure::{part_mesh, parts_overlap, Overlap};
    let mut meshes = Vec::with_capacity(parts.len());
    for p in parts {
        let mesh = part_mesh(p)?;
        let what = derived::shape_words(&p.shape);
        println!(
            "    {}: {what} at [{}, {}, {}] m, {} triangles",
            p.name,
            p.position.x,
            p.position.y,
            p.position.z,
            mesh.triangles.len()
        );
        meshes.push(mesh);
    }
    for i in 0..meshes.len() {
        for j in i + 1..meshes.len() {
            match parts_overlap(&meshes[i], &meshes[j]) {
                Some(Overlap::Intersect) => eprintln!(
                    "warning: structure parts {} and {} intersect (a vertex of one lies inside the other): intended where one part passes through another, as a jack-up's legs through its hull; otherwise move them apart",
                    parts[i].name, parts[j].name
                ),
                Some(Overlap::BoxesOverlap) => eprintln!(
                    "warning: structure parts {} and {} may intersect (their bounding boxes overlap and one is an open surface)",
                    parts[i].name, parts[j].name
                ),
                None => {}
            }
        }
    }
    Ok(())
}

/// Prints the importer's warnings and notes about the scenario's mesh file, if its structure
/// is one (open surface, inconsistent or inward winding, normals that disagree with the
/// winding), to standard error; a file that cannot be read says nothing here (the build
/// reports it).
pub fn print_mesh_warnings(s: &Scenario) {
    if let Some(Ok(imported)) = icedem::assemble::mesh_io::scenario_mesh(s) {
        for m in imported.messages() {
            eprintln!("{m}");
        }
    }
}
