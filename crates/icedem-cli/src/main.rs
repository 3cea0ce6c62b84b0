//! `icedem`: the command-line program (SPEC §4).

mod backend;
mod bench;
mod calibrate;
mod check;
mod flags;
mod run;
mod standard;
mod study;
mod validate;
mod view;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use icedem::scenario::{self, templates};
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
    #[arg(long, global = true, value_name = "BYTES", value_parser = icedem::model::memory::parse_size)]
    max_memory: Option<u64>,
}

#[derive(Subcommand)]
enum Command {
    /// Write a commented template scenario.
    New {
        /// Template name: level-cone, level-cylinder, floes-polygon, floes-circle,
        /// floes-rectangle, ridge, floes-waves, jacket, mesh, monopile-vibration, jack-up,
        /// brash-channel, towed-cone.
        template: String,
        /// Scenario file to write (its folder is made where missing); a template with a mesh
        /// also writes the mesh into meshes/ beside it, named relative to the file.
        #[arg(short, long)]
        output: PathBuf,
        /// Overwrite an existing scenario file, and mesh files of the same name.
        #[arg(long)]
        force: bool,
    },
    /// Validate a scenario and print the model summary and estimates.
    Check(check::CheckArgs),
    /// Draw a scenario's model (top and side views) to an image before running it.
    Preview {
        /// Scenario file (TOML).
        file: PathBuf,
        /// Image file to write: PNG, JPEG or BMP by its extension (.png, .jpg, .jpeg, .bmp).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Run a scenario and write the results folder, plots included; Ctrl-C stops it with a
    /// checkpoint, and `--resume DIR` continues it.
    Run(run::RunArgs),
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
    /// Print the JSON Schema of the scenario file (`--study`: of the study file of `icedem
    /// study`), for editors; docs/scenario-reference.md and docs/study-reference.md are the
    /// same keys in words.
    Schema {
        /// The study file's schema instead of the scenario's.
        #[arg(long)]
        study: bool,
    },
    /// Benchmark a backend on a fixed bonded plate (particle-steps/s, bytes/particle, time per stage).
    Bench(bench::BenchArgs),
    /// Play a results folder (or an ANIMATION_3D.DAT file) in a 3D window: playback, camera,
    /// colours, time histories, pictures and video; a folder still being written is followed.
    /// A study folder (`icedem study run`) opens as the list of its runs beside the player.
    View {
        /// Results folder of `icedem run`, a study folder, or an ANIMATION_3D.DAT file.
        path: PathBuf,
    },
    /// Build a scenario in a window (tabs for sea ice, water, structure, element and run,
    /// checked as it is typed), preview the model in 3D, run it and play the results.
    Gui {
        /// Scenario file to edit (a new one is started from the first template).
        file: Option<PathBuf>,
    },
    /// Draw one frame of a results folder to a picture without a window.
    Render(view::RenderArgs),
    /// Draw the frames of a results folder to a video (MP4 through ffmpeg, else PNGs).
    Video(view::VideoArgs),
    /// Design-load studies: a grid or a Monte Carlo sample of a scenario's keys, run on this
    /// machine or as a Slurm job array, gathered into one table beside the standards. The
    /// study file's keys: docs/study-reference.md; its JSON Schema: `icedem schema --study`.
    Study(study::StudyArgs),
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
    icedem::model::memory::set_max_memory(cli.max_memory);
    match dispatch(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<run::Stopped>() => ExitCode::from(run::STOPPED_EXIT),
        Err(e) if e.is::<study::Reported>() => ExitCode::FAILURE,
        Err(e) => {
            match e.downcast_ref::<scenario::ScenarioError>() {
                // Already formatted as `error: …` lines with locations, one per mistake.
                Some(diagnostics @ scenario::ScenarioError::Invalid(_)) => {
                    eprintln!("{diagnostics}")
                }
                _ => eprintln!("error: {}", chain(&e)),
            }
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, `: `-separated like `{e:#}`, leaving out a cause whose text
/// the message already holds: several error types quote their cause and also return it as
/// `source()`, and the user should read each cause once.
fn chain(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let t = cause.to_string();
        if !text.contains(&t) {
            text.push_str(": ");
            text.push_str(&t);
        }
    }
    text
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
            if let Some(t) = templates::find_study(&template) {
                return study::new_template(t, &output, force);
            }
            let Some(t) = templates::find(&template) else {
                let names: Vec<&str> = templates::TEMPLATES
                    .iter()
                    .chain(templates::STUDY_TEMPLATES)
                    .map(|t| t.name)
                    .collect();
                bail!(
                    "unknown template `{template}`; available: {}",
                    names.join(", ")
                );
            };
            if output.exists() && !force {
                bail!("{} exists; pass --force to overwrite it", output.display());
            }
            // The meshes go beside the scenario and are named relative to it, so the folder
            // works wherever it is moved or copied, and from an installed binary far from
            // the source tree.
            let standalone = t.standalone();
            let dir = output
                .parent()
                .filter(|d| !d.as_os_str().is_empty())
                .unwrap_or(std::path::Path::new("."));
            // Every refusal before any write: a refused `new` leaves nothing behind.
            let mut meshes = Vec::new();
            for (rel, bytes) in &standalone.files {
                let path = dir.join(rel);
                match std::fs::read(&path) {
                    Ok(old) if old == *bytes => {}
                    Ok(_) if !force => bail!(
                        "{} exists and is not the mesh the {} template names; move it away, \
                         or pass --force to overwrite it",
                        path.display(),
                        t.name
                    ),
                    Err(e) if e.kind() != std::io::ErrorKind::NotFound && !force => {
                        bail!("{} cannot be read: {e}", path.display())
                    }
                    _ => meshes.push((path, *bytes)),
                }
            }
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            for (path, bytes) in &meshes {
                if let Some(d) = path.parent() {
                    std::fs::create_dir_all(d)
                        .with_context(|| format!("creating {}", d.display()))?;
                }
                icedem::output::write_atomic(path, bytes)
                    .with_context(|| format!("writing {}", path.display()))?;
                println!("wrote {}", path.display());
            }
            icedem::output::write_atomic(&output, standalone.text.as_bytes())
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
        Command::Check(args) => {
            let s = load(&args.file)?;
            check::command(&args, s)
        }
        Command::Run(args) => run::command(args, load),
        Command::Plot { dir } => {
            let plotted = icedem::output::plot_results_noting(&dir)?;
            for w in &plotted.warnings {
                eprintln!("warning: {w}");
            }
            for p in plotted.written {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Standard(args) => standard::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Validate(args) => validate::run(&args),
        Command::Schema { study } => {
            if study {
                println!("{}", icedem::study::json_schema());
            } else {
                println!("{}", scenario::json_schema());
            }
            Ok(())
        }
        Command::Bench(args) => bench::run(&args),
        Command::View { path } => view::view(&path),
        Command::Gui { file } => view::gui(file.as_deref()),
        Command::Render(args) => view::render(&args),
        Command::Video(args) => view::video(&args),
        Command::Study(args) => study::command(args),
    }
}
