//! `icedem check`: the model summary an engineer reads before running.

use anyhow::{Context, Result};
use icedem::assemble::{build, Estimate};
use icedem::engine::timing::human;
use icedem::model::memory::{format_bytes, format_count};
use icedem::scenario::{Scenario, Shape, StrengthSource};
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

pub fn print(file: &Path, s: &Scenario, threads: usize) -> Result<()> {
    // The estimate first: a model too large for this machine is reported before it is built.
    let estimate = estimate(file, s)?;
    println!(
        "{}: counted from the geometry before building: at most {} particles, {} bonds, {} structure triangles, {} of memory ({})",
        file.display(),
        format_count(estimate.particles),
        format_count(estimate.bonds),
        format_count(estimate.mesh.triangles),
        format_bytes(estimate.bytes),
        icedem::model::memory::limit()
    );
    refuse_past_limits(file, &estimate)?;
    // The mesh file's warnings come from a reading of their own, done before the model is
    // built so that its memory is given back first (a mesh of millions of triangles would
    // otherwise be held a third time).
    if let Shape::Mesh {
        path,
        scale,
        rotation,
        translation,
    } = &s.structure.shape
    {
        print_mesh_warnings(path, *scale, *rotation, *translation);
    }
    let model = build(s)?;
    let mut sim = icedem::engine::backend::cpu(&model, threads)?;
    let ice = &s.ice;
    println!("{}: ok", file.display());
    if !s.title.is_empty() {
        println!("  {}", s.title);
    }
    println!("ice");
    match ice.source {
        StrengthSource::PhysicalProperties => println!(
            "  given: T = {} °C, S = {} ‰, ρi = {} kg/m³",
            ice.temperature_c.unwrap_or(f64::NAN),
            ice.salinity_ppt.unwrap_or(f64::NAN),
            ice.density
        ),
        StrengthSource::Strengths => println!(
            "  given: σf = {:.3} MPa, ρi = {} kg/m³",
            ice.flexural_strength / 1e6,
            ice.density
        ),
    }
    println!(
        "  brine volume νb = {:.2} ‰, β = exp(-4.29·√νb) = {:.3}",
        ice.brine_volume * 1e3,
        ice.beta
    );
    println!(
        "  flexural strength σf = {:.3} MPa (Timco & O'Brien 1994), compressive σc = {:.3} MPa (Timco & Frederking 1990, ε̇ = {:e} 1/s)",
        ice.flexural_strength / 1e6,
        ice.compressive_strength / 1e6,
        ice.strain_rate
    );
    let e = &s.element;
    println!(
        "  bond strength σb = β·σb,max = {:.3} MPa (tension), τb = {:.3} MPa (shear)",
        e.bond_tensile_strength / 1e6,
        e.bond_shear_strength / 1e6
    );
    match e.failure {
        icedem::scenario::FailureModel::Seed => {
            println!("  bond failure \"seed\": tension (SPEC 10) and shear (SPEC 11) only")
        }
        icedem::scenario::FailureModel::MohrCoulomb => println!(
            "  bond failure \"mohr-coulomb\": tension σb, shear τb + tan({:.1}°)·σn (SPEC 11a), compression σcb = β·σcb,max = {:.3} MPa (SPEC 11b)",
            e.bond_friction_angle.to_degrees(),
            e.bond_compressive_strength / 1e6
        ),
    }
    match (&e.crushing, &model.crushing) {
        (Some(k), Some(m)) => println!(
            "  crushing at the structure (SPEC §2.4b): pc = {:.3} MPa ({}){}, particles removed below {:.0} % of their volume",
            m.law.pressure / 1e6,
            if k.pressure.is_some() { "given" } else { "the ice's σc" },
            if m.law.exponent != 0.0 {
                format!(
                    " at 1 m², pc = p0·(A_nom/1 m²)^{} over A_nom = {:.3} m × the width in contact",
                    m.law.exponent, m.thickness
                )
            } else {
                String::new()
            },
            100.0 * m.law.removal_fraction
        ),
        _ => println!("  crushing at the structure: off (elastic contact; [element] crushing = true turns it on, SPEC §2.4b)"),
    }
    if let Some(lvl) = &ice.level {
        // A random packing has no layers: its spheres fill the box, their diameters in a band
        // around d (assemble::packing::random).
        let random = lvl.packing == icedem::scenario::Packing::Random;
        println!(
        "  level ice {} × {} m, h = {} m modelled as {}{:.4} m{} ({:.4} m), draft {:.4} m, V = [{}, {}, {}] m/s, Kb/Kn = {}",
        lvl.length,
        lvl.width,
        lvl.thickness,
        if random {
            "a random packing of spheres of mean d = ".to_string()
        } else {
            format!("{} {} layers of d = ", model.layers, lvl.packing.name())
        },
        model.level_diameter,
        if random {
            let (lo, hi) = icedem::assemble::packing::random::RADIUS_BAND;
            format!(" (given {} m; radii in {lo}–{hi} × d/2, packed densely in the box)", lvl.particle_diameter)
        } else if (model.level_diameter - lvl.particle_diameter).abs() > 1e-12 * lvl.particle_diameter {
            format!(" (given {} m, adjusted so whole layers fill h)", lvl.particle_diameter)
        } else {
            String::new()
        },
        model.modelled_thickness,
        ice.density / s.water.density * model.modelled_thickness,
        lvl.velocity.x,
        lvl.velocity.y,
        lvl.velocity.z,
        lvl.kb_kn
    );
    }
    print_lattice_strengths(s, threads);
    print_floes_ridge_wave(s)?;
    println!("structure");
    match &s.structure.shape {
        Shape::Mesh { path, scale, .. } => {
            println!("  mesh {} (scale {scale})", path.display());
        }
        Shape::Cylinder { radius, height } => {
            println!("  vertical cylinder R = {radius} m, H = {height} m")
        }
        Shape::Cone {
            direction,
            waterline_diameter,
            angle,
            ..
        } => {
            println!(
                "  {} cone, waterline diameter {waterline_diameter} m, angle {:.1}°",
                direction.name(),
                angle.to_degrees()
            )
        }
        Shape::Composite { parts } => print_parts(parts)?,
    }
    let mesh = sim.mesh();
    println!(
        "  at [{}, {}, {}] m, {} triangles, {}",
        s.structure.position.x,
        s.structure.position.y,
        s.structure.position.z,
        mesh.triangles.len(),
        if mesh.is_watertight() {
            "watertight"
        } else {
            "open (not watertight)"
        }
    );
    if s.structure.legs.len() > 1 {
        let legs: Vec<String> = s
            .structure
            .legs
            .iter()
            .map(|o| format!("[{}, {}]", o.x, o.y))
            .collect();
        println!("  {} legs at offsets {}", legs.len(), legs.join(", "));
    }
    match &s.structure.dynamics {
        icedem::scenario::Dynamics::Fixed => println!("  fixed in place"),
        icedem::scenario::Dynamics::Towed { velocity } => {
            println!(
                "  towed at [{}, {}, {}] m/s",
                velocity.x, velocity.y, velocity.z
            )
        }
        icedem::scenario::Dynamics::Springs {
            mass,
            stiffness,
            damping,
        } => {
            let osc = icedem::physics::structure_dynamics::Oscillator {
                mass: *mass,
                stiffness: *stiffness,
                damping: *damping,
            };
            let (f, z) = (osc.natural_frequency(), osc.damping_ratio());
            println!("  on springs, M = {mass} kg:");
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                if stiffness[k] > 0.0 {
                    println!("    {axis}: k = {:e} N/m, c = {:e} N·s/m: natural frequency {:.4} Hz (period {:.4} s), damping ratio {:.4}", stiffness[k], damping[k], f[k], 1.0 / f[k], z[k]);
                } else {
                    println!("    {axis}: fixed (no stiffness)");
                }
            }
        }
    }
    if let Some(layout) = sim.panels() {
        let p = s.structure.panels.as_ref();
        println!(
            "  {} local-force panels: {} rows of {} m from z = {} m, {:.1}° each",
            layout.count(),
            p.map_or(0, |p| p.rows),
            p.map_or(0.0, |p| p.row_height),
            p.map_or(0.0, |p| p.bottom),
            p.map_or(0.0, |p| p.angle.to_degrees())
        );
    }
    println!("model");
    println!("  particles {}", sim.particle_count());
    println!("  bonds {}", sim.bond_count());
    println!("  boundary springs {}", model.anchors.len());
    let dt_kind = if s.run.time_step.is_some() {
        "fixed"
    } else {
        "automatic"
    };
    println!(
        "  Δt = {:.4e} s ({dt_kind}; Tbc/{} = {:.4e} s)",
        model.dt, s.run.time_step_divisor, model.auto_dt
    );
    println!("  steps {} for {} s", model.steps, s.run.duration);
    print_first_contact(s, &model);

    // Time steps of the real model for the estimate, and measure its memory after them
    // (the contact lists exist from the first step).
    let timing = icedem::engine::timing::time_steps(sim.as_mut());
    let mem = sim.memory_bytes();
    println!(
        "  memory {:.1} MiB ({:.0} bytes per particle, bonds included)",
        mem as f64 / 1048576.0,
        mem as f64 / sim.particle_count().max(1) as f64
    );
    let ckpt = icedem::run::checkpoint::engine_bytes(sim.as_mut());
    let every = if s.run.checkpoint_interval > 0.0 {
        format!(
            "every {} of wall time (run.checkpoint_interval) and",
            human(s.run.checkpoint_interval)
        )
    } else {
        "only".to_string()
    };
    println!(
        "  checkpoint {} ({:.0} bytes per particle at the start) {every} when the run is stopped; `icedem run --resume DIR` continues from it",
        format_bytes(ckpt as f64),
        ckpt as f64 / sim.particle_count().max(1) as f64
    );
    println!(
        "  estimated wall time {} on {} ({:.2e} particle-steps/s; {}, ± their standard deviation)",
        timing.estimate(model.steps),
        icedem::output::counted(sim.threads() as u64, "thread", "threads"),
        timing.rate(),
        timing.method()
    );
    // The CPU engine's memory is given back before the GPU's copy of the model is made.
    drop(sim);
    print_gpu_estimate(&model);
    Ok(())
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

/// When the drifting ice first touches the structure, from the ice's leading spheres, the
/// structure's surface and the relative drift with its ramp
/// ([`icedem::assemble::first_contact::first_contact`]).
fn print_first_contact(s: &Scenario, model: &icedem::model::Model) {
    use icedem::assemble::first_contact::{first_contact, FirstContact};
    match first_contact(s, model) {
        FirstContact::AtStart => println!("  ice and structure touch at t = 0"),
        FirstContact::At { time, gap } => println!(
            "  first contact of ice and structure at t = {time:.3} s (the leading ice {gap:.3} m from the structure){}",
            if time > s.run.duration {
                format!(", after the run's {} s", s.run.duration)
            } else {
                String::new()
            }
        ),
        FirstContact::Never => println!("  first contact: none (the ice does not drift onto the structure)"),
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
    icedem::output::render_preview(output, &input)?;
    Ok(())
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let n = v.len().max(1) as f64;
    let m = v.iter().sum::<f64>() / n;
    (
        m,
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt(),
    )
}

/// The parts of a composite structure, with their triangle counts, and a warning for each
/// pair of parts that intersect.
fn print_parts(parts: &[icedem::scenario::Part]) -> Result<()> {
    use icedem::assemble::structure::{part_mesh, parts_overlap, Overlap};
    println!(
        "  composite structure of {}, moving as one:",
        icedem::output::counted(parts.len() as u64, "part", "parts")
    );
    let mut meshes = Vec::with_capacity(parts.len());
    for p in parts {
        let mesh = part_mesh(p)?;
        let what = match &p.shape {
            Shape::Cylinder { radius, height } => {
                format!("cylinder R = {radius} m, H = {height} m")
            }
            Shape::Cone {
                direction,
                waterline_diameter,
                angle,
                ..
            } => format!(
                "{} cone, waterline diameter {waterline_diameter} m, angle {:.1}°",
                direction.name(),
                angle.to_degrees()
            ),
            Shape::Mesh { path, scale, .. } => format!("mesh {} (scale {scale})", path.display()),
            Shape::Composite { .. } => "composite".into(),
        };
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

/// The derived quantities of floe fields, brash fields, ridges and waves an engineer checks.
fn print_floes_ridge_wave(s: &Scenario) -> Result<()> {
    use icedem::assemble::{floes, ridge};
    let draft_ratio = s.ice.density / s.water.density;
    if let Some(f) = &s.ice.floes {
        let field = floes::generate(f, s.run.seed)?;
        let sizes: Vec<f64> = field
            .iter()
            .map(|fl| match &fl.outline {
                floes::FloeOutline::Circle { radius } => 2.0 * radius,
                floes::FloeOutline::Rectangle { length, .. } => *length,
                floes::FloeOutline::Polygon(_) => floes::floe_area(fl).sqrt(),
            })
            .collect();
        let thick: Vec<f64> = field.iter().map(|fl| fl.thickness).collect();
        let (sm, ss) = mean_std(&sizes);
        let (tm, ts) = mean_std(&thick);
        let what = match f.shapes {
            icedem::scenario::FloeShapes::Polygon { .. } => "polygon (size = √area)",
            icedem::scenario::FloeShapes::Circle { .. } => "circle (size = diameter)",
            icedem::scenario::FloeShapes::Rectangle { .. } => "rectangle (size = long side)",
        };
        println!(
            "  floe field {} × {} m: {} {what} floes, concentration {:.3} (target {})",
            f.length,
            f.width,
            field.len(),
            floes::concentration(&field, f),
            f.concentration
        );
        println!(
            "  floe size mean {sm:.3} m, std {ss:.3} m; thickness mean {tm:.3} m, std {ts:.3} m"
        );
    }
    if let Some(b) = &s.ice.brash {
        let pieces = icedem::assemble::brash::generate(b, draft_ratio, s.run.seed)?;
        let st = icedem::assemble::brash::stats(&pieces, b);
        println!(
            "  brash field {} × {} m: {} pieces in {} columns ({} single particles, the others bonded clusters), concentration {:.3} (target {})",
            b.length,
            b.width,
            st.pieces,
            st.columns,
            st.single,
            st.concentration,
            b.concentration
        );
        println!(
            "  piece size mean {:.3} m, std {:.3} m (target {} m, {:.3} m, limits {:.3}…{:.3} m); thickness mean {:.3} m, std {:.3} m (target {} m, {:.3} m, limits {:.3}…{:.3} m)",
            st.size_mean,
            st.size_std,
            b.size.mean,
            b.size.variance.sqrt(),
            b.size.min,
            b.size.max,
            st.thickness_mean,
            st.thickness_std,
            b.thickness.mean,
            b.thickness.variance.sqrt(),
            b.thickness.min,
            b.thickness.max
        );
        println!(
            "  brash layer thickness {:.3} m ({} pieces deep; target {} m), porosity {:.3} (water share of field area × layer thickness)",
            st.layer_thickness,
            icedem::scenario::validate::brash::pieces_deep(b.layer_thickness, b.thickness.mean),
            b.layer_thickness,
            st.porosity
        );
    }
    if let Some(r) = &s.ice.ridge {
        let rp = ridge::layout(r, draft_ratio, s.run.seed)?;
        println!(
            "  ridge {} m long at x = {} m: sail {} m ({:.0}°), consolidated layer {} m (z {:.3}…{:.3} m, {:.2} m wide), keel {} m deep ({:.0}°, bottom {} m wide)",
            r.length,
            r.position[0],
            r.sail_height,
            r.sail_angle.to_degrees(),
            r.consolidated_thickness,
            rp.z_consolidated.0,
            rp.z_consolidated.1,
            rp.consolidated_width,
            r.keel_depth,
            r.keel_angle.to_degrees(),
            r.keel_bottom_width
        );
        println!(
            "  rubble porosity: sail {:.3}, keel {:.3} (target {}); cohesion {} Pa, friction tan φ = {:.3}; consolidated σc = {:.3} MPa",
            ridge::porosity(&rp, ridge::RidgePart::Sail, r, draft_ratio),
            ridge::porosity(&rp, ridge::RidgePart::Keel, r, draft_ratio),
            r.rubble_porosity,
            r.rubble_cohesion,
            r.rubble_friction_angle.tan(),
            r.consolidated_compressive_strength / 1e6
        );
    }
    if let Some(w) = &s.water.wave {
        let k = icedem::physics::wave::WaveKinematics::new(
            w.length,
            w.height,
            w.depth,
            w.direction,
            s.water.gravity,
        );
        println!("water");
        println!(
            "  wave λ = {:.3} m, H = {} m, depth {} m: period T = {:.3} s ({}), phase speed {:.3} m/s, group speed {:.3} m/s, steepness H/λ = {:.4}",
            w.length,
            w.height,
            w.depth,
            w.period,
            if w.period_given { "given; λ derived" } else { "derived" },
            k.phase_speed(),
            k.group_speed(),
            w.height / w.length
        );
    }
    Ok(())
}

/// Prints the importer's warnings about a mesh file (open surface, inconsistent or inward
/// winding, normals that disagree with the winding) to standard error.
pub fn print_mesh_warnings(
    path: &Path,
    scale: f64,
    rotation: glam::DVec3,
    translation: glam::DVec3,
) {
    if let Ok(imported) = icedem::assemble::mesh_io::load_shape(path, scale, rotation, translation)
    {
        for w in &imported.warnings {
            eprintln!("warning: {w}");
        }
        for n in &imported.notes {
            eprintln!("note: {n}");
        }
    }
}
