//! `icedem`: the command-line program (SPEC §4).

mod bench;
mod calibrate;
mod check;
mod standard;
mod validate;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use icedem::run::{run, Progress, RunOptions};
use icedem::scenario::{self, templates};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;

/// Sea ice against offshore structures, by the discrete element method.
#[derive(Parser)]
#[command(name = "icedem", version, about = "Sea ice loads on offshore structures by the discrete element method", long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Memory a model may use, e.g. 8G, 512M or 2GiB (default: the machine's free memory);
    /// a larger model is refused before it is built.
    #[arg(long, global = true, value_name = "BYTES", value_parser = icedem::engine::memory::parse_size)]
    max_memory: Option<u64>,
}

#[derive(Subcommand)]
enum Command {
    /// Write a commented template scenario.
    New {
        /// Template name: level-cone, level-cylinder, floes-polygon, floes-circle,
        /// floes-rectangle, ridge, floes-waves, jacket, mesh, monopile-vibration, towed-cone.
        template: String,
        /// Scenario file to write.
        #[arg(short, long)]
        output: PathBuf,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scenario and print the model summary and estimates.
    Check {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Worker threads for the run-time estimate (default: all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Draw a scenario's model (top and side views) to a PNG before running it.
    Preview {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Image file to write (PNG).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Run a scenario and write the results folder, plots included.
    Run {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Results folder.
        #[arg(short, long)]
        output: PathBuf,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Simulated time [s], overriding run.duration.
        #[arg(long)]
        duration: Option<f64>,
        /// No progress bar.
        #[arg(short, long)]
        quiet: bool,
    },
    /// Plot a results folder: PNGs of ice force and broken bonds in DIR/plots/.
    Plot {
        /// Results folder written by `icedem run`.
        dir: PathBuf,
    },
    /// Closed-form ice loads of the design standards (ISO 19906 crushing, Korzhavin,
    /// Croasdale 2D, Ralston), every term shown.
    Standard(standard::StandardArgs),
    /// Virtual three-point bending and uniaxial compression tests for the micro-parameters of
    /// a scenario: σf, σc, E and σc/σf, with sweeps and a target flexural strength.
    Calibrate(calibrate::CalibrateArgs),
    /// Run the validation suite: analytic cases, virtual strength tests and DEM loads against
    /// the design standards; writes DIR/report.md and exits non-zero if an analytic case fails.
    Validate(validate::ValidateArgs),
    /// Print the JSON Schema of the scenario file.
    Schema,
    /// Benchmark the CPU backend on a fixed bonded plate (particle-steps/s, bytes/particle).
    Bench {
        /// Steps per measurement.
        #[arg(long, default_value_t = 2000)]
        steps: u64,
        /// Thread counts to measure, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
    },
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so `icedem check … | head` would panic on the closed pipe; a
    // command-line tool should just stop quietly, as `cat` does.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    icedem::engine::memory::set_max_memory(cli.max_memory);
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            match e.downcast_ref::<scenario::ScenarioError>() {
                // Already formatted as `error: …` lines with locations, one per mistake.
                Some(diagnostics) => eprintln!("{diagnostics}"),
                None => eprintln!("error: {e:#}"),
            }
            ExitCode::FAILURE
        }
    }
}

fn load(file: &std::path::Path) -> Result<scenario::Scenario> {
    // ScenarioError's Display lists every diagnostic with its location.
    Ok(scenario::load(file)?)
}

fn dispatch(command: Command) -> Result<()> {
    match command {
        Command::New {
            template,
            output,
            force,
        } => {
            let Some(t) = templates::find(&template) else {
                let names: Vec<&str> = templates::TEMPLATES.iter().map(|t| t.name).collect();
                bail!(
                    "unknown template `{template}`; available: {}",
                    names.join(", ")
                );
            };
            if output.exists() && !force {
                bail!("{} exists; pass --force to overwrite it", output.display());
            }
            // A template's relative mesh paths are made absolute so the copy works anywhere.
            let source = t.with_absolute_paths(std::path::Path::new(templates::TEMPLATES_DIR));
            icedem::output::write_atomic(&output, source.as_bytes())
                .with_context(|| format!("writing {}", output.display()))?;
            println!(
                "wrote {} ({}): edit it, then `icedem check {}`",
                output.display(),
                t.description,
                output.display()
            );
            Ok(())
        }
        Command::Preview { file, output } => {
            let s = load(&file)?;
            check::fits(&file, &s)?;
            check::preview(&s, &output)?;
            println!("wrote {}", output.display());
            Ok(())
        }
        Command::Check { file, threads } => {
            let s = load(&file)?;
            check::print(&file, &s, threads)
        }
        Command::Run {
            file,
            output,
            threads,
            duration,
            quiet,
        } => {
            let s = load(&file)?;
            if let Some(d) = duration {
                if !(d.is_finite() && d > 0.0) {
                    bail!("--duration {d} must be > 0 [s]");
                }
            }
            if let icedem::scenario::Shape::Mesh {
                path,
                scale,
                rotation,
                translation,
            } = &s.structure.shape
            {
                check::print_mesh_warnings(path, *scale, *rotation, *translation);
            }
            let opts = RunOptions { threads, duration };
            let bar = if quiet {
                ProgressBar::hidden()
            } else {
                ProgressBar::new(1)
            };
            bar.set_style(
                ProgressStyle::with_template("{bar:30} {percent:>3}% t = {msg} eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            let duration_s = duration.unwrap_or(s.run.duration);
            let summary = run(&s, &output, &opts, |p: &Progress| {
                bar.set_length(p.steps);
                bar.set_position(p.step);
                let steps_per_s = p.step as f64 / p.elapsed_s.max(1e-9);
                bar.set_message(format!(
                    "{:.3}/{:.3} s  {:.0} steps/s  {:.2e} particle-steps/s",
                    p.time, duration_s, steps_per_s, p.particle_steps_per_s
                ));
            })?;
            bar.finish_and_clear();
            let plots = icedem::output::plot_results(&output)?;
            if !quiet {
                println!(
                    "{} particles, {} bonds, {} steps of {:.3e} s in {:.1} s on {} threads: {:.3e} particle-steps/s",
                    summary.particles, summary.bonds, summary.steps, summary.dt_s, summary.wall_time_s, summary.threads, summary.particle_steps_per_s
                );
                println!(
                    "ice force Fx: peak {:.1} kN, mean {:.1} kN; bonds broken: {} ({} tension, {} shear, {} compression)",
                    summary.peak_fx_N / 1e3,
                    summary.mean_fx_N / 1e3,
                    summary.broken_bonds,
                    summary.broken_tension,
                    summary.broken_shear,
                    summary.broken_compression
                );
                for p in plots {
                    println!("wrote {}", p.display());
                }
                println!("results in {}", output.display());
            }
            Ok(())
        }
        Command::Plot { dir } => {
            let written = icedem::output::plot_results(&dir)?;
            for p in written {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Standard(args) => standard::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Schema => {
            println!("{}", scenario::json_schema());
            Ok(())
        }
        Command::Bench { steps, threads } => bench::run(steps, &threads),
    }
}
