//! `icedem validate`: the validation suite (analytic cases, virtual strength tests, DEM
//! against the design standards), written to DIR/report.md with plots and checks.csv.

use std::path::PathBuf;

use anyhow::{bail, Result};
use icedem::validation::{run_suite, Kind, SuiteOptions};

/// Flags of `icedem validate`.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// The reduced set: a few minutes on 2 cores (indicative strength and standards figures;
    /// the analytic checks are complete).
    #[arg(long)]
    pub quick: bool,
    /// Report folder: report.md, checks.csv, plots/ and the cases' results.
    #[arg(short, long, default_value = "validation")]
    pub output: PathBuf,
    /// Worker threads of each simulation (default: all cores), at most 1024. Results do not
    /// depend on it.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = crate::flags::threads)]
    pub threads: usize,
    /// The engine of the DEM cases against the standards and the time-step study: cpu, gpu
    /// or auto (the analytic cases and the strength tests run on the CPU).
    #[arg(long, value_enum, default_value = "cpu")]
    pub backend: crate::backend::BackendArg,
    /// Only the final verdict and the report's path.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs the suite; an error (non-zero exit) when an analytic check fails or a case cannot run.
pub fn run(args: &ValidateArgs) -> Result<()> {
    // A folder we cannot write is found now, not after minutes of simulation.
    crate::flags::writable_folder("--output", &args.output)?;
    let opts = SuiteOptions {
        quick: args.quick,
        threads: args.threads,
        backend: args.backend.maker(),
    };
    let quiet = args.quiet;
    let mut log = |line: &str| {
        if !quiet {
            eprintln!("{line}");
        }
    };
    let result = run_suite(&opts, &args.output, &mut log)?;
    if !quiet {
        for (section, c) in result.checks() {
            let verdict = match (c.kind, c.passed()) {
                (Kind::Analytic, true) => "PASS",
                (Kind::Analytic, false) => "FAIL",
                (Kind::Comparison, true) => "inside",
                (Kind::Comparison, false) => "outside",
            };
            println!(
                "{verdict:>7}  {}: {}: {} vs {} {} ({})",
                section.title,
                c.name,
                icedem::validation::report::sig(c.measured),
                icedem::validation::report::sig(c.reference),
                c.unit,
                c.band.describe()
            );
        }
    }
    let (a_in, a_all) = result.tally(Kind::Analytic);
    let (c_in, c_all) = result.tally(Kind::Comparison);
    println!(
        "analytic checks passed: {a_in}/{a_all}; comparisons inside their band: {c_in}/{c_all}; wall time {:.1} s",
        result.wall_s
    );
    println!("report: {}", args.output.join("report.md").display());
    for e in &result.errors {
        eprintln!("error: {e}");
    }
    if !result.passed() {
        let failed: Vec<String> = result
            .analytic_failures()
            .iter()
            .map(|c| c.name.clone())
            .collect();
        if failed.is_empty() {
            if a_all == 0 {
                bail!("no analytic check ran");
            }
            bail!(
                "{} could not run",
                icedem::output::counted(result.errors.len() as u64, "case group", "case groups")
            );
        }
        bail!("analytic checks failed: {}", failed.join("; "));
    }
    Ok(())
}
