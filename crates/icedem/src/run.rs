//! A whole run: build the model, step it, and write the results folder.
//!
//! Files (README "Results"): `scenario.resolved.toml`, `ice_force.csv`, `bonds.csv`,
//! `bond_breaks.csv`, `ANIMATION_3D.DAT`, `particles.pvd` + `frames/particles_NNNNNN.vtp`,
//! `structure.vtp`, and last `summary.json`. Streamed files grow as `<name>.partial` and get
//! their final name when the run completes; whole files are written atomically; so an
//! interrupted run never leaves a half-written file under a final name, and `summary.json`
//! exists only for a finished run.

use crate::build::{build, BuildError, Model, StructureMotion};
use crate::engine::panels::pressure_area_curve;
use crate::engine::{EngineError, Simulation, StepProbe};
use crate::output::panel_plots::plot_panels;
use crate::output::{
    write_atomic, write_mesh_vtp, write_particles_vtp, AnimationWriter, PartialFile, ParticleFrame,
    PvdCollection, TimeSeriesWriter,
};
use crate::scenario::{resolved_toml, Scenario};
use glam::DVec3;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Header of `ice_force.csv`.
pub const ICE_FORCE_COLUMNS: [&str; 7] =
    ["time_s", "fx_N", "fy_N", "fz_N", "mx_Nm", "my_Nm", "mz_Nm"];
/// Header of `structure.csv`.
pub const STRUCTURE_COLUMNS: [&str; 10] = [
    "time_s", "ux_m", "uy_m", "uz_m", "vx_m_s", "vy_m_s", "vz_m_s", "ax_m_s2", "ay_m_s2", "az_m_s2",
];
/// Header of `bonds.csv`.
pub const BONDS_COLUMNS: [&str; 6] = [
    "time_s",
    "intact",
    "broken",
    "broken_tension",
    "broken_shear",
    "broken_compression",
];

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The model could not be built.
    #[error(transparent)]
    Build(#[from] BuildError),
    /// The engine could not start.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// A result file could not be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("{0}")]
    Plot(String),
    /// The simulation blew up (a non-finite position).
    #[error("the simulation became unstable at t = {time:.6} s (non-finite particle state); reduce run.time_step or check the element parameters")]
    Unstable {
        /// Simulated time [s].
        time: f64,
    },
}

/// Options of a run beyond the scenario.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Overrides `run.duration` [s].
    pub duration: Option<f64>,
}

/// Progress of a run, reported a few times a second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Steps done [-].
    pub step: u64,
    /// Steps in all [-].
    pub steps: u64,
    /// Simulated time [s].
    pub time: f64,
    /// Wall time so far [s].
    pub elapsed_s: f64,
    /// Particle-steps per second so far [1/s].
    pub particle_steps_per_s: f64,
}

/// The summary of a finished run (`summary.json`).
// Field names are the JSON keys, with the unit suffix of the CSV headers (`_N`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// Scenario title.
    pub title: String,
    /// Particles [-].
    pub particles: usize,
    /// Bonds at the start [-].
    pub bonds: usize,
    /// Time step [s].
    pub dt_s: f64,
    /// Automatic time step Tbc/divisor [s].
    pub auto_dt_s: f64,
    /// Steps run [-].
    pub steps: u64,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Wall time of the stepping [s].
    pub wall_time_s: f64,
    /// Particle-steps per second [1/s].
    pub particle_steps_per_s: f64,
    /// Worker threads [-].
    pub threads: usize,
    /// State memory [bytes].
    pub memory_bytes: usize,
    /// State memory per particle, bonds included [bytes].
    pub bytes_per_particle: f64,
    /// Peak of Fx over the output rows (interval means) [N].
    pub peak_fx_N: f64,
    /// Peak of the instantaneous Fx over all steps [N].
    pub peak_fx_instant_N: f64,
    /// Mean Fx over the run [N].
    pub mean_fx_N: f64,
    /// Standard deviation of Fx over the output rows [N].
    pub std_fx_N: f64,
    /// Peak |Fy| over the output rows [N].
    pub peak_abs_fy_N: f64,
    /// Peak of Fz over the output rows [N].
    pub peak_fz_N: f64,
    /// Mean Fz over the run [N].
    pub mean_fz_N: f64,
    /// Bonds broken [-].
    pub broken_bonds: u64,
    /// Bonds broken in tension [-].
    pub broken_tension: u64,
    /// Bonds broken in shear [-].
    pub broken_shear: u64,
    /// Bonds broken in compression [-].
    pub broken_compression: u64,
    /// Animation frames written [-].
    pub frames: usize,
    /// Modelled ice thickness (layers × layer spacing) [m].
    pub modelled_thickness_m: f64,
    /// Largest |displacement| of the structure per direction [m] (0 when fixed).
    pub peak_displacement_m: [f64; 3],
    /// Largest |acceleration| of the structure per direction [m/s²].
    pub peak_acceleration_m_s2: [f64; 3],
    /// Largest panel pressure over the output rows [Pa] (absent without panels).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_panel_pressure_Pa: Option<f64>,
    /// Pressure–area curve: (area [m²], peak pressure [Pa]) for 1, 2, 4 … merged panels.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pressure_area: Vec<(f64, f64)>,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The per-particle "custom" colouring quantity in the frames: broken bonds of the particle.
fn frame<'a>(
    sim: &'a Simulation,
    diameters: &'a [f64],
    ids: &'a [u32],
    custom: &'a [f64],
) -> ParticleFrame<'a> {
    ParticleFrame {
        time: sim.time,
        ids,
        positions: &sim.position,
        velocities: &sim.velocity,
        angular_velocities: &sim.omega,
        diameters,
        broken_bonds: &sim.broken_bonds,
        custom,
    }
}

/// Builds the model of a scenario with the run's duration override applied.
pub fn prepare(scenario: &Scenario, opts: &RunOptions) -> Result<(Scenario, Model), RunError> {
    let mut s = scenario.clone();
    if let Some(d) = opts.duration {
        s.run.duration = d;
        // Keep the resolved scenario valid (output_interval ≤ duration): a short trial run
        // then writes one row at its end.
        s.run.output_interval = s.run.output_interval.min(d);
    }
    let model = build(&s)?;
    Ok((s, model))
}

/// Runs a scenario and writes its results into `out_dir` (created if missing).
pub fn run(
    scenario: &Scenario,
    out_dir: &Path,
    opts: &RunOptions,
    mut progress: impl FnMut(&Progress) + Send,
) -> Result<Summary, RunError> {
    let (s, model) = prepare(scenario, opts)?;
    std::fs::create_dir_all(out_dir.join("frames")).map_err(io_err(out_dir))?;
    let path = |name: &str| out_dir.join(name);
    // A summary from an earlier run in this folder would describe other results.
    let _ = std::fs::remove_file(path("summary.json"));
    write_atomic(
        &path("scenario.resolved.toml"),
        resolved_toml(&s).as_bytes(),
    )
    .map_err(io_err(&path("scenario.resolved.toml")))?;

    let mut sim = Simulation::new(&model, opts.threads)?;
    let mesh = sim.mesh().clone();
    write_mesh_vtp(&path("structure.vtp"), &mesh.vertices, &mesh.triangles)
        .map_err(io_err(&path("structure.vtp")))?;

    let mut forces = TimeSeriesWriter::new(&path("ice_force.csv"), &ICE_FORCE_COLUMNS)
        .map_err(io_err(&path("ice_force.csv")))?;
    let mut bonds = TimeSeriesWriter::new(&path("bonds.csv"), &BONDS_COLUMNS)
        .map_err(io_err(&path("bonds.csv")))?;
    let mut breaks =
        PartialFile::create(&path("bond_breaks.csv")).map_err(io_err(&path("bond_breaks.csv")))?;
    writeln!(breaks, "time_s,x_m,y_m,z_m,mode,particle_a,particle_b")
        .map_err(io_err(&path("bond_breaks.csv")))?;
    // A moving structure gets its motion history; panels their pressure history.
    let mut structure = match model.motion {
        StructureMotion::Fixed => None,
        _ => Some(
            TimeSeriesWriter::new(&path("structure.csv"), &STRUCTURE_COLUMNS)
                .map_err(io_err(&path("structure.csv")))?,
        ),
    };
    let panel_names: Vec<String> = sim.panels().map(|p| p.column_names()).unwrap_or_default();
    let mut panels = match sim.panels() {
        Some(_) => {
            let mut cols: Vec<&str> = vec!["time_s"];
            cols.extend(panel_names.iter().map(|c| c.as_str()));
            Some(
                TimeSeriesWriter::new(&path("panels.csv"), &cols)
                    .map_err(io_err(&path("panels.csv")))?,
            )
        }
        None => None,
    };
    let n_panels = panel_names.len();
    let mut panel_acc = vec![DVec3::ZERO; n_panels];
    let mut panel_rows: Vec<Vec<DVec3>> = Vec::new();
    let mut peak_pressure = vec![f64::NEG_INFINITY; n_panels];
    let (mut peak_u, mut peak_a) = (DVec3::ZERO, DVec3::ZERO);
    let mut animation =
        AnimationWriter::create(&path("ANIMATION_3D.DAT"), &mesh.vertices, &mesh.triangles)
            .map_err(io_err(&path("ANIMATION_3D.DAT")))?;
    let mut pvd = PvdCollection::new();

    let n = sim.particle_count();
    let diameters: Vec<f64> = sim.radius.iter().map(|r| 2.0 * r).collect();
    let ids: Vec<u32> = (0..n as u32).collect();
    let write_frame = |sim: &Simulation,
                       pvd: &mut PvdCollection,
                       animation: &mut AnimationWriter|
     -> Result<(), RunError> {
        let custom: Vec<f64> = sim.broken_bonds.iter().map(|&b| b as f64).collect();
        let f = frame(sim, &diameters, &ids, &custom);
        let name = format!("frames/particles_{:06}.vtp", pvd.entries().len());
        write_particles_vtp(&path(&name), &f).map_err(io_err(&path(&name)))?;
        pvd.push(sim.time, &name);
        pvd.write(&path("particles.pvd"))
            .map_err(io_err(&path("particles.pvd")))?;
        animation
            .write_frame(&f)
            .map_err(io_err(&path("ANIMATION_3D.DAT")))
    };
    write_frame(&sim, &mut pvd, &mut animation)?;

    let steps = model.steps;
    let dt = model.dt;
    let steps_per_row = ((s.run.output_interval / dt).round() as u64).max(1);
    let steps_per_frame = ((s.run.frame_interval / dt).round() as u64).max(1);
    // Statistics of the output rows and of every step.
    let mut acc = (DVec3::ZERO, DVec3::ZERO, 0u64);
    let mut rows_fx: Vec<f64> = Vec::new();
    let (mut rows_fy_abs_max, mut rows_fz_max) = (0.0f64, f64::NEG_INFINITY);
    let (mut sum_fx, mut sum_fz, mut peak_instant) = (0.0, 0.0, f64::NEG_INFINITY);
    let started = Instant::now();
    let mut last_report = Instant::now();
    let mut failure: Option<RunError> = None;
    let mut done = 0u64;
    // Step in blocks between outputs; the closure records each step's probe.
    while done < steps && failure.is_none() {
        let block = (steps - done)
            .min(steps_per_row - done % steps_per_row)
            .min(steps_per_frame - done % steps_per_frame);
        sim.run(block, |sim, p: &StepProbe| {
            for (a, f) in panel_acc.iter_mut().zip(&sim.panel_forces) {
                *a += *f;
            }
            acc.0 += p.force;
            acc.1 += p.moment;
            acc.2 += 1;
            sum_fx += p.force.x;
            sum_fz += p.force.z;
            peak_instant = peak_instant.max(p.force.x);
        });
        done += block;
        if done % steps_per_row == 0 || done == steps {
            let (f, m) = (acc.0 / acc.2 as f64, acc.1 / acc.2 as f64);
            let steps_in_row = acc.2 as f64;
            acc = (DVec3::ZERO, DVec3::ZERO, 0);
            if let (Some(w), Some(layout)) = (panels.as_mut(), sim.panels()) {
                let mean: Vec<DVec3> = panel_acc.iter().map(|a| *a / steps_in_row).collect();
                panel_acc.iter_mut().for_each(|a| *a = DVec3::ZERO);
                let pressures = layout.pressures(&mean);
                for (peak, p) in peak_pressure.iter_mut().zip(&pressures) {
                    *peak = peak.max(*p);
                }
                let mut row = vec![sim.time];
                row.extend(pressures);
                w.write_row(&row).map_err(io_err(&path("panels.csv")))?;
                panel_rows.push(mean);
            }
            if let Some(w) = structure.as_mut() {
                let st = &sim.structure_state;
                let (u, v, a) = (
                    sim.structure_displacement,
                    sim.structure_velocity,
                    st.acceleration,
                );
                peak_u = peak_u.max(u.abs());
                peak_a = peak_a.max(a.abs());
                w.write_row(&[sim.time, u.x, u.y, u.z, v.x, v.y, v.z, a.x, a.y, a.z])
                    .map_err(io_err(&path("structure.csv")))?;
            }
            forces
                .write_row(&[sim.time, f.x, f.y, f.z, m.x, m.y, m.z])
                .map_err(io_err(&path("ice_force.csv")))?;
            rows_fx.push(f.x);
            rows_fy_abs_max = rows_fy_abs_max.max(f.y.abs());
            rows_fz_max = rows_fz_max.max(f.z);
            let [t, sh, c] = sim.broken_by_mode;
            bonds
                .write_row(&[
                    sim.time,
                    sim.intact_bonds() as f64,
                    (t + sh + c) as f64,
                    t as f64,
                    sh as f64,
                    c as f64,
                ])
                .map_err(io_err(&path("bonds.csv")))?;
            for b in sim.take_breaks() {
                let mode = b.mode.name();
                writeln!(
                    breaks,
                    "{},{},{},{},{},{},{}",
                    b.time,
                    b.position.x,
                    b.position.y,
                    b.position.z,
                    mode,
                    b.particles[0],
                    b.particles[1]
                )
                .map_err(io_err(&path("bond_breaks.csv")))?;
            }
            if !f.is_finite() || sim.position.iter().any(|p| !p.is_finite()) {
                failure = Some(RunError::Unstable { time: sim.time });
            }
        }
        if done % steps_per_frame == 0 && failure.is_none() {
            write_frame(&sim, &mut pvd, &mut animation)?;
        }
        if last_report.elapsed().as_secs_f64() > 0.2 || done == steps {
            last_report = Instant::now();
            let elapsed = started.elapsed().as_secs_f64();
            progress(&Progress {
                step: done,
                steps,
                time: sim.time,
                elapsed_s: elapsed,
                particle_steps_per_s: (done as f64 * n as f64) / elapsed.max(1e-9),
            });
        }
    }
    if let Some(e) = failure {
        // The streamed files stay `.partial`: visibly incomplete.
        return Err(e);
    }
    let wall = started.elapsed().as_secs_f64();
    forces.finish().map_err(io_err(&path("ice_force.csv")))?;
    bonds.finish().map_err(io_err(&path("bonds.csv")))?;
    breaks.finish().map_err(io_err(&path("bond_breaks.csv")))?;
    animation
        .finish()
        .map_err(io_err(&path("ANIMATION_3D.DAT")))?;
    if let Some(w) = structure {
        w.finish().map_err(io_err(&path("structure.csv")))?;
    }
    let mut panel_curve = Vec::new();
    if let (Some(w), Some(layout)) = (panels, sim.panels()) {
        w.finish().map_err(io_err(&path("panels.csv")))?;
        panel_curve = pressure_area_curve(layout, &panel_rows);
        plot_panels(
            out_dir,
            &panel_names,
            layout.rows(),
            layout.columns(),
            layout.legs(),
            &peak_pressure,
            &panel_curve,
        )
        .map_err(|e| RunError::Plot(e.to_string()))?;
    }

    let rows = rows_fx.len().max(1) as f64;
    let mean_rows = rows_fx.iter().sum::<f64>() / rows;
    let var = rows_fx.iter().map(|f| (f - mean_rows).powi(2)).sum::<f64>() / rows;
    let memory = sim.memory_bytes();
    let [bt, bs, bc] = sim.broken_by_mode;
    let summary = Summary {
        title: s.title.clone(),
        particles: n,
        bonds: sim.bond_count(),
        dt_s: dt,
        auto_dt_s: model.auto_dt,
        steps,
        duration_s: sim.time,
        wall_time_s: wall,
        particle_steps_per_s: steps as f64 * n as f64 / wall.max(1e-9),
        threads: sim.threads(),
        memory_bytes: memory,
        bytes_per_particle: memory as f64 / n.max(1) as f64,
        peak_fx_N: rows_fx.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        peak_fx_instant_N: peak_instant,
        mean_fx_N: sum_fx / steps.max(1) as f64,
        std_fx_N: var.sqrt(),
        peak_abs_fy_N: rows_fy_abs_max,
        peak_fz_N: rows_fz_max,
        mean_fz_N: sum_fz / steps.max(1) as f64,
        broken_bonds: bt + bs + bc,
        broken_tension: bt,
        broken_shear: bs,
        broken_compression: bc,
        frames: pvd.entries().len(),
        modelled_thickness_m: model.modelled_thickness,
        peak_displacement_m: peak_u.to_array(),
        peak_acceleration_m_s2: peak_a.to_array(),
        peak_panel_pressure_Pa: (n_panels > 0).then(|| {
            peak_pressure
                .iter()
                .cloned()
                .fold(f64::NEG_INFINITY, f64::max)
        }),
        pressure_area: panel_curve,
    };
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    write_atomic(&path("summary.json"), json.as_bytes()).map_err(io_err(&path("summary.json")))?;
    Ok(summary)
}
