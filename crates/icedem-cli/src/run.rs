//! `icedem run`: a fresh run into a results folder, or `--resume DIR` of a stopped one, with a
//! progress bar and clean stops on SIGINT/SIGTERM (finish the step, checkpoint, flush, write
//! `summary.json` with `"status": "stopped"`).

use crate::{check, flags};
use anyhow::{bail, Result};
use icedem::output::counted;
use icedem::run::{
    lock_existing, lock_new, resume_locked, run_locked, Progress, RunOptions, RunStatus, Summary,
};
use icedem::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Exit status of a run stopped by a signal (128 + SIGINT, as shells report it).
pub const STOPPED_EXIT: u8 = 130;

/// The run ended on a stop request; the message has been printed.
#[derive(Debug)]
pub struct Stopped;

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the run was stopped")
    }
}

impl std::error::Error for Stopped {}

/// What `icedem run` was asked.
#[derive(clap::Args)]
pub struct RunArgs {
    /// Scenario file (TOML); optional with --resume (then it must be the run's scenario).
    pub file: Option<PathBuf>,
    /// Results folder (refused if it holds another run's files, unless --overwrite).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Continue the stopped or killed run in this results folder from its checkpoint.
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Remove another run's files from the results folder before running.
    #[arg(long)]
    pub overwrite: bool,
    /// Worker threads (default: all cores), at most 1024. Results do not depend on it.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = flags::threads)]
    pub threads: usize,
    /// Simulated time [s], overriding run.duration. Must be > 0 and ≤ 1e6.
    #[arg(long, allow_negative_numbers = true, value_name = "S", value_parser = flags::positive("[s]"))]
    pub duration: Option<f64>,
    /// No progress bar and no summary lines (as --progress none, and quieter).
    #[arg(short, long)]
    pub quiet: bool,
    /// How progress is shown on standard error: `bar` (redrawn in place), `plain` (a line
    /// every 10 s of wall time, for logs and schedulers) or `none`. Default: a bar on a
    /// terminal, plain lines otherwise.
    #[arg(long, value_enum, value_name = "HOW")]
    pub progress: Option<ProgressArg>,
    /// The engine: cpu, gpu, or auto (a hardware GPU when one is usable, else the CPU).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: crate::backend::BackendArg,
}

/// How `icedem run` shows its progress.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressArg {
    /// A bar redrawn in place on a terminal.
    Bar,
    /// A line every [`PLAIN_INTERVAL_S`] of wall time.
    Plain,
    /// Nothing.
    None,
}

/// Wall time between two plain progress lines [s]: often enough that a job's log shows it
/// is alive, rarely enough that a long run's log stays short (a line per 10 s is 360 an hour).
pub const PLAIN_INTERVAL_S: f64 = 10.0;

/// The progress display `args` asks for: `--quiet` shows none; without `--progress`, a bar
/// where standard error is a terminal and plain lines where it is not (a log file, a pipe,
/// a scheduler's output file), which an in-place bar would leave empty until the end.
fn progress_mode(args: &RunArgs) -> ProgressArg {
    use std::io::IsTerminal;
    match (args.quiet, args.progress) {
        (true, _) => ProgressArg::None,
        (false, Some(p)) => p,
        (false, None) if std::io::stderr().is_terminal() => ProgressArg::Bar,
        (false, None) => ProgressArg::Plain,
    }
}

/// The plain progress line: `t = 0.42 s of 3.00 s (14 %), 2.1e6 particle-steps/s, eta 5 min`.
/// `start_step` is the step this session began at (0, or the checkpoint's step), from which
/// the rate of steps, and so the time left, is measured.
pub fn progress_line(p: &Progress, start_step: u64) -> String {
    // time = step·Δt, so the duration is steps·Δt = time·steps/step.
    let duration = if p.step > 0 {
        p.time * p.steps as f64 / p.step as f64
    } else {
        0.0
    };
    let done = p.step.saturating_sub(start_step);
    let eta = if done > 0 && p.elapsed_s > 0.0 {
        icedem::engine::timing::human(
            p.elapsed_s / done as f64 * p.steps.saturating_sub(p.step) as f64,
        )
    } else {
        "unknown".to_string()
    };
    format!(
        "t = {:.2} s of {:.2} s ({:.0} %), {:.1e} particle-steps/s, eta {eta}",
        p.time,
        duration,
        100.0 * p.step as f64 / p.steps.max(1) as f64,
        p.particle_steps_per_s
    )
}

/// A flag that SIGINT and SIGTERM set; a second signal ends the process at once.
fn stop_flag() -> Result<Arc<AtomicBool>> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // Order matters: the conditional exit sees the flag as the first signal left it.
        signal_hook::flag::register_conditional_shutdown(sig, STOPPED_EXIT as i32, flag.clone())?;
        signal_hook::flag::register(sig, flag.clone())?;
    }
    Ok(flag)
}

/// The progress bar of `--progress bar` and the readout its style draws (the simulated time
/// and rate, set by each report).
fn progress_bar() -> (ProgressBar, Arc<std::sync::Mutex<String>>) {
    // Hidden until the first progress report has set its length, position and message: a
    // bar drawn before then showed the resumed position against a length of 1, or a stale
    // message ("13 % t = 0.000 s").
    let bar = ProgressBar::hidden();
    // The simulated time and rate are read by the style when it draws, not set with
    // set_message: each setter draws (rate-limited), so a message set apart from the
    // position drew one beside the other's stale value.
    let readout = Arc::new(std::sync::Mutex::new(String::new()));
    let shown = readout.clone();
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}% t = {readout} eta {eta}")
            .map(|st| {
                st.with_key(
                    "readout",
                    move |_: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        if let Ok(t) = shown.lock() {
                            let _ = w.write_str(&t);
                        }
                    },
                )
            })
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    (bar, readout)
}

/// Runs `icedem run`.
pub fn command(args: RunArgs, load: impl Fn(&Path) -> Result<Scenario>) -> Result<()> {
    flags::duration_in_range(args.duration)?;
    let scenario = args.file.as_deref().map(&load).transpose()?;
    if let (Some(file), Some(s)) = (&args.file, &scenario) {
        // The model's size against the memory limit, before anything is built; the error
        // names the file.
        check::fits(file, s)?;
    }
    if let Some(s) = &scenario {
        check::print_mesh_warnings(s);
    }
    let opts = RunOptions {
        threads: args.threads,
        duration: args.duration,
        overwrite: args.overwrite,
        stop: Some(stop_flag()?),
        backend: args.backend.maker(),
    };
    let mode = progress_mode(&args);
    let (bar, readout) = progress_bar();
    let resuming = args.resume.is_some();
    let mut start: Option<u64> = None;
    let mut last_line = 0.0;
    let mut show = |p: &Progress| {
        let first = start.is_none();
        let start_step = *start.get_or_insert(p.step);
        if first && resuming {
            // Not bar.println: a bar drawn nowhere (no terminal) prints nothing.
            eprintln!(
                "resuming from t = {:.6} s (step {} of {})",
                p.time, p.step, p.steps
            );
        }
        match mode {
            ProgressArg::Bar => {
                if let Ok(mut t) = readout.lock() {
                    *t = format!(
                        "{:.3} s  {:.2e} particle-steps/s",
                        p.time, p.particle_steps_per_s
                    );
                }
                // The length once, before the first position: every setter draws (what
                // it has), and only the position's update should.
                if first {
                    bar.set_length(p.steps);
                }
                bar.set_position(p.step);
                if first {
                    bar.reset_eta();
                    bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                    bar.tick();
                }
            }
            ProgressArg::Plain => {
                if p.elapsed_s - last_line >= PLAIN_INTERVAL_S {
                    last_line = p.elapsed_s;
                    eprintln!("{}", progress_line(p, start_step));
                }
            }
            ProgressArg::None => {}
        }
    };
    // The folder stays locked until its plots are written too.
    let (lock, summary) = match (&args.resume, &args.output, &scenario) {
        (Some(dir), None, given) => {
            if args.overwrite {
                bail!("--overwrite starts a new run; it cannot be combined with --resume");
            }
            if args.duration.is_some() && given.is_none() {
                bail!("--duration cannot change a run being resumed: it continues to the duration it started with");
            }
            let lock = lock_existing(dir)?;
            let summary = resume_locked(&lock, given.as_ref(), &opts, &mut show);
            (lock, summary)
        }
        (None, Some(dir), Some(s)) => {
            let lock = lock_new(dir, args.overwrite)?;
            let summary = run_locked(&lock, s, &opts, &mut show);
            (lock, summary)
        }
        (None, Some(_), None) => bail!("a new run needs a scenario file: icedem run FILE -o DIR"),
        (None, None, _) => {
            bail!("give the results folder: icedem run FILE -o DIR (or --resume DIR)")
        }
        (Some(_), Some(_), _) => {
            bail!("--resume DIR continues the run in DIR; it takes no -o/--output")
        }
    };
    bar.finish_and_clear();
    let summary = summary?;
    report(lock.dir(), &summary, args.quiet)
}

fn report(dir: &Path, summary: &Summary, quiet: bool) -> Result<()> {
    if summary.status == RunStatus::Stopped {
        eprintln!(
            "stopped at t = {:.4} s (step {}): checkpoint written; the streamed files stay .partial; continue with: icedem run --resume {}",
            summary.duration_s,
            summary.steps,
            dir.display()
        );
        return Err(Stopped.into());
    }
    let plotted = icedem::output::plot_results_noting(dir)?;
    // What the plots left out (a flat acceleration plot) or read around is said even when
    // quiet: it explains a missing file.
    for w in &plotted.warnings {
        eprintln!("warning: {w}");
    }
    if !quiet {
        println!(
            "{}, {}, {} of {:.3e} s in {:.1} s on {}: {:.3e} particle-steps/s",
            counted(summary.particles as u64, "particle", "particles"),
            counted(summary.bonds as u64, "bond", "bonds"),
            counted(summary.steps, "step", "steps"),
            summary.dt_s,
            summary.wall_time_s,
            summary.device,
            summary.particle_steps_per_s
        );
        println!(
            "ice force Fx: peak {:.1} kN, mean {:.1} kN; Fz: peak {:.1} kN, mean {:.1} kN; bonds broken: {} ({} tension, {} shear, {} compression, {} crushing)",
            summary.peak_fx_N / 1e3,
            summary.mean_fx_N / 1e3,
            summary.peak_fz_N / 1e3,
            summary.mean_fz_N / 1e3,
            summary.broken_bonds,
            summary.broken_tension,
            summary.broken_shear,
            summary.broken_compression,
            summary.broken_crushing
        );
        if let (Some(v), Some(removed), Some(fx)) = (
            summary.crushed_volume_m3,
            summary.removed_particles,
            summary.mean_crushing_fx_N,
        ) {
            println!(
                "crushing: {v:.4e} m³ of ice crushed at the structure, {} removed; contacts at the crushing limit carried a mean Fx of {:.1} kN ({:.0} % of the mean)",
                counted(removed, "particle", "particles"),
                fx / 1e3,
                if summary.mean_fx_N != 0.0 { 100.0 * fx / summary.mean_fx_N } else { 0.0 }
            );
        }
        for p in plotted.written {
            println!("wrote {}", p.display());
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    // Rule: the plain progress line states the simulated time of the whole, the share done,
    // the rate and the time left from this session's own pace.
    use super::*;

    #[test]
    fn the_plain_line_says_time_share_rate_and_eta() {
        let p = Progress {
            step: 140,
            steps: 1000,
            time: 0.42,
            elapsed_s: 70.0,
            particle_steps_per_s: 2.1e6,
        };
        // 140 steps in 70 s: 860 left take 430 s.
        assert_eq!(
            progress_line(&p, 0),
            "t = 0.42 s of 3.00 s (14 %), 2.1e6 particle-steps/s, eta 7.2 min"
        );
        // Resumed at step 100: 40 steps in 70 s, 860 left take 1505 s.
        assert!(progress_line(&p, 100).ends_with("eta 25.1 min"));
        let start = Progress {
            step: 0,
            elapsed_s: 0.0,
            ..p
        };
        assert!(progress_line(&start, 0).ends_with("eta unknown"));
    }
}
