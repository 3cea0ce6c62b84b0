//! `icedem calibrate`: virtual three-point bending and uniaxial compression tests for the
//! micro-parameters of a scenario (SPEC §4), with sweeps over σb,max and h/d and a search for
//! the σb,max that gives a target flexural strength.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use icedem::calibrate::{
    output, sweep, target_compressive, target_flexural, BendingSpec, CompressionSpec, Micro,
    SweepSpec,
};
use icedem::scenario::validate::{BOND_COMPRESSIVE_STRENGTH_MAX_RANGE, BOND_STRENGTH_MAX_RANGE};

/// Flags of `icedem calibrate`.
#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// Scenario file (TOML) whose level ice (particle diameter, packing, density, β) and
    /// [element] section give the micro-parameters; the level-cone template's by default.
    pub scenario: Option<PathBuf>,
    /// Output folder: calibration.csv and plots/*.png.
    #[arg(short, long, default_value = "calibration")]
    pub output: PathBuf,
    /// Thickness over particle diameter h/d of the specimens, comma-separated, each in
    /// 1..=12 (default 2,3,4,6; with --quick 2,3,4).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = crate::flags::within(MIN_THICKNESS_RATIO, MAX_THICKNESS_RATIO, "[-]"))]
    pub thickness_ratio: Vec<f64>,
    /// Maximum bond tensile strengths σb,max to sweep [Pa], comma-separated, each in
    /// 1e3..=1e8 as element.bond_tensile_strength_max (default: the scenario's). τb,max keeps
    /// the scenario's ratio τb,max/σb,max; bonds get β·σb,max.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = crate::flags::within(BOND_STRENGTH_MAX_RANGE.0, BOND_STRENGTH_MAX_RANGE.1, "[Pa]"))]
    pub bond_strength: Vec<f64>,
    /// Find the σb,max that gives this flexural strength [Pa] (within 2 %) on the beam of the
    /// largest h/d, print it, and run the table at that σb,max. Without a value: the
    /// scenario's σf (from its brine volume, or as given). In 1e3..=1e8.
    #[arg(long, allow_negative_numbers = true, num_args = 0..=1, value_name = "PA", value_parser = crate::flags::within(BOND_STRENGTH_MAX_RANGE.0, BOND_STRENGTH_MAX_RANGE.1, "[Pa]"))]
    pub target_flexural: Option<Option<f64>>,
    /// Find the bond compressive strength σcb,max that gives this compressive strength [Pa]
    /// (the mean over --realisations prisms within 10 %) at the largest h/d, after the
    /// flexural target if both are given, print it, and run the table with it. Without a
    /// value: the scenario's σc. Needs element.failure = "mohr-coulomb". In 1e3..=1e9.
    #[arg(long, allow_negative_numbers = true, num_args = 0..=1, value_name = "PA", value_parser = crate::flags::within(BOND_COMPRESSIVE_STRENGTH_MAX_RANGE.0, BOND_COMPRESSIVE_STRENGTH_MAX_RANGE.1, "[Pa]"))]
    pub target_compressive: Option<Option<f64>>,
    /// Isotropy: also test beams cut at these angles to the sheet's x-axis [deg],
    /// comma-separated, each in -180..=180 (e.g. 0,30,45,90), at the largest h/d; prints σf
    /// at each angle and their spread, and writes orientations.csv. A lattice breaks easiest
    /// along its rows; a random packing should not care.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, value_parser = crate::flags::within(-180.0, 180.0, "[deg]"))]
    pub orientations: Vec<f64>,
    /// Smaller specimens (h/d ≤ 4) for a quick look.
    #[arg(long)]
    pub quick: bool,
    /// Bending only: skip the compression prisms.
    #[arg(long)]
    pub bending_only: bool,
    /// Compression prisms per point, one per seed of the position imperfection; σc is their
    /// mean (it scatters by about ±15 % between realisations). In 1..=100.
    #[arg(long, default_value_t = 3, allow_negative_numbers = true, value_parser = realisations)]
    pub realisations: u32,
    /// Worker threads of each simulation (default: all cores), at most 1024. Results do not
    /// depend on it.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = crate::flags::threads)]
    pub threads: usize,
    /// No progress lines.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Thinnest specimen the flags accept, in particle diameters [-]: one layer has no bending.
const MIN_THICKNESS_RATIO: f64 = 1.0;
/// Thickest specimen the flags accept, in particle diameters [-]: the beam grows as (h/d)³.
const MAX_THICKNESS_RATIO: f64 = 12.0;
/// Most compression prisms per point [-].
const MAX_REALISATIONS: u32 = 100;

/// The value of `--realisations`: 1..=[`MAX_REALISATIONS`].
fn realisations(s: &str) -> Result<u32, String> {
    let n = crate::flags::count(u64::from(MAX_REALISATIONS))(s)?;
    // count() has checked n ≤ MAX_REALISATIONS, which fits u32.
    Ok(u32::try_from(n).unwrap_or(MAX_REALISATIONS))
}

fn check_positive(flag: &str, values: &[f64], unit: &str) -> Result<()> {
    for &v in values {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag} {v} must be > 0 {unit}");
        }
    }
    Ok(())
}

/// Runs `icedem calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<()> {
    let ratios = thickness_ratios(args)?;
    let scenario = match &args.scenario {
        Some(file) => crate::load(file)?,
        None => icedem::calibrate::default_scenario()?,
    };
    let source = args
        .scenario
        .as_ref()
        .map_or("the level-cone template".to_string(), |p| {
            p.display().to_string()
        });
    let mut micro = Micro::from_scenario(&scenario).with_context(|| source.clone())?;
    let bending_spec = BendingSpec::default();
    let compression_spec = CompressionSpec::default();
    let quiet = args.quiet;
    let mut log = |line: &str| {
        if !quiet {
            eprintln!("{line}");
        }
    };
    // Every input is checked; a folder we cannot write is found now, not after minutes of
    // simulation.
    crate::flags::writable_folder("--output", &args.output)?;
    print_setup(&micro, &source, &bending_spec, &compression_spec);

    let largest = ratios.iter().cloned().fold(0.0, f64::max);
    let mut strengths = args.bond_strength.clone();
    let mut target_lines = Vec::new();
    // A flag without a value targets the scenario's own strengths.
    if let Some(target) = args
        .target_flexural
        .map(|t| t.unwrap_or(scenario.ice.flexural_strength))
    {
        let spec = BendingSpec {
            thickness_ratio: largest,
            ..bending_spec
        };
        let (line, strength_max) = flexural_target(&micro, target, &spec, args, &mut log)?;
        target_lines.push(line);
        if strengths.is_empty() {
            strengths = vec![strength_max];
        }
        micro = micro.with_bond_strength_max(strength_max);
    }
    if let Some(target) = args
        .target_compressive
        .map(|t| t.unwrap_or(scenario.ice.compressive_strength))
    {
        let spec = CompressionSpec {
            thickness_ratio: largest,
            ..compression_spec
        };
        let (line, strength_max) = compressive_target(&micro, target, &spec, args, &mut log)?;
        target_lines.push(line);
        micro = micro.with_compressive_strength_max(strength_max);
    }
    let spec = SweepSpec {
        bending: bending_spec,
        compression: compression_spec,
        thickness_ratios: ratios,
        bond_strengths: strengths,
        bending_only: args.bending_only,
        realisations: args.realisations,
    };
    let points = sweep(&micro, &spec, args.threads, &mut log)?;
    print_table(&points);
    let orientations = orientations(&micro, &bending_spec, largest, args)?;
    if !target_lines.is_empty() {
        println!("\nlines to paste into [element]:");
        for line in &target_lines {
            println!("{line}");
        }
    }
    write_outputs(&points, &args.output)?;
    write_orientations(&orientations, &args.output)
}

/// The specimens' h/d of `--thickness-ratio` (or the defaults), with every numeric flag
/// checked before anything is loaded.
fn thickness_ratios(args: &CalibrateArgs) -> Result<Vec<f64>> {
    let ratios = if args.thickness_ratio.is_empty() {
        if args.quick {
            vec![2.0, 3.0, 4.0]
        } else {
            vec![2.0, 3.0, 4.0, 6.0]
        }
    } else {
        args.thickness_ratio.clone()
    };
    check_positive("--thickness-ratio", &ratios, "[-]")?;
    if args.quick {
        if let Some(r) = ratios.iter().find(|&&r| r > 4.0) {
            bail!("--thickness-ratio {r} is above 4, the largest --quick allows [-]");
        }
    }
    check_positive("--bond-strength", &args.bond_strength, "[Pa]")?;
    if args.realisations == 0 {
        bail!("--realisations 0 must be ≥ 1 [-]");
    }
    for (flag, t) in [
        ("--target-flexural", args.target_flexural),
        ("--target-compressive", args.target_compressive),
    ] {
        if let Some(Some(t)) = t {
            check_positive(flag, &[t], "[Pa]")?;
        }
    }
    Ok(ratios)
}

/// Searches the σb,max that gives the flexural strength `target` [Pa] on the beam of `spec`,
/// prints the line to paste into [element] and returns it with that σb,max [Pa].
fn flexural_target(
    micro: &Micro,
    target: f64,
    spec: &BendingSpec,
    args: &CalibrateArgs,
    log: &mut dyn FnMut(&str),
) -> Result<(String, f64)> {
    let t = target_flexural(micro, target, 0.02, spec, args.threads, log)?;
    let line = format!(
        "bond_tensile_strength_max = {:.3e}   # [Pa] gives σf = {:.3} MPa (target {:.3} MPa, {:.1} %) at h/d = {}, {} beam tests",
        t.bond_strength_max,
        t.flexural_strength / 1e6,
        target / 1e6,
        t.error * 100.0,
        spec.thickness_ratio,
        t.evaluations.len()
    );
    println!("{line}");
    Ok((line, t.bond_strength_max))
}

/// Searches the σcb,max that gives the compressive strength `target` [Pa] on the prisms of
/// `spec`, prints the line to paste into [element] and returns it with that σcb,max [Pa].
fn compressive_target(
    micro: &Micro,
    target: f64,
    spec: &CompressionSpec,
    args: &CalibrateArgs,
    log: &mut dyn FnMut(&str),
) -> Result<(String, f64)> {
    let t = target_compressive(
        micro,
        target,
        0.10,
        spec,
        args.realisations,
        args.threads,
        log,
    )?;
    let line = format!(
        "bond_compressive_strength_max = {:.3e}   # [Pa] gives σc = {:.3} ± {:.3} MPa (target {:.3} MPa, {:.1} %) at h/d = {}, {} prism series of {}",
        t.compressive_strength_max,
        t.compressive_strength / 1e6,
        t.compressive_strength_sd / 1e6,
        target / 1e6,
        t.error * 100.0,
        spec.thickness_ratio,
        t.evaluations.len(),
        args.realisations
    );
    println!("{line}");
    Ok((line, t.compressive_strength_max))
}

/// The sweep's table, and a note for each beam that did not fail.
fn print_table(points: &[icedem::calibrate::SweepPoint]) {
    println!();
    print!("{}", output::table(points));
    for p in points {
        if !p.bending.failed {
            println!(
                "note: the beam of h/d = {} did not fail (σ > {:.3} MPa at the deflection limit)",
                p.thickness_ratio,
                p.bending.flexural_strength / 1e6
            );
        }
    }
}

/// `orientations.csv` in `dir`: σf of the beams of `--orientations` (nothing without them).
fn write_orientations(
    orientations: &[(f64, icedem::calibrate::BendingResult)],
    dir: &Path,
) -> Result<()> {
    if orientations.is_empty() {
        return Ok(());
    }
    let csv = dir.join("orientations.csv");
    let mut text = String::from("orientation_deg,flexural_strength_Pa,failed\n");
    for (angle, b) in orientations {
        text.push_str(&format!(
            "{},{},{}\n",
            icedem::output::format_f64(*angle),
            icedem::output::format_f64(b.flexural_strength),
            b.failed
        ));
    }
    icedem::output::write_atomic(&csv, text.as_bytes())
        .with_context(|| format!("writing {}", csv.display()))?;
    println!("wrote {}", csv.display());
    Ok(())
}

/// Width over thickness of the beams of `--orientations` [-]: a beam one thickness wide cut
/// across a lattice at 30° keeps a zig-zag chain of spheres, not a beam; all angles, 0°
/// included, get this width so that they differ in the angle only.
const ORIENTATION_WIDTH_RATIO: f64 = 3.0;

/// The beam of h/d = `ratio` cut at each of `args.orientations` [deg] to the sheet's x-axis, printed
/// with the spread of σf (largest over smallest, less one).
fn orientations(
    micro: &Micro,
    spec: &BendingSpec,
    ratio: f64,
    args: &CalibrateArgs,
) -> Result<Vec<(f64, icedem::calibrate::BendingResult)>> {
    let angles = &args.orientations;
    if angles.is_empty() {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    for &angle in angles {
        if !args.quiet {
            eprintln!("beam at {angle}° to the sheet's x-axis, h/d = {ratio}…");
        }
        let b = icedem::calibrate::bending(
            micro,
            &BendingSpec {
                thickness_ratio: ratio,
                orientation: angle.to_radians(),
                width_ratio: spec.width_ratio.max(ORIENTATION_WIDTH_RATIO),
                ..*spec
            },
            args.threads,
        )?;
        out.push((angle, b));
    }
    println!(
        "\nσf of beams cut at angles to the sheet's x-axis (h/d = {ratio}, b = {}·h):",
        spec.width_ratio.max(ORIENTATION_WIDTH_RATIO)
    );
    for (angle, b) in &out {
        println!(
            "  {angle:>6}°: σf = {:.3} MPa{}",
            b.flexural_strength / 1e6,
            if b.failed {
                ""
            } else {
                " (did not fail: a lower bound)"
            }
        );
    }
    let (lo, hi) = out
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), (_, b)| {
            (lo.min(b.flexural_strength), hi.max(b.flexural_strength))
        });
    println!(
        "  spread: the largest is {:.1} % above the smallest",
        (hi / lo - 1.0) * 100.0
    );
    Ok(out)
}

fn print_setup(m: &Micro, source: &str, b: &BendingSpec, c: &CompressionSpec) {
    let e = &m.element;
    println!("micro-parameters from {source}:");
    println!(
        "  d = {} m, {} packing, ρ = {} kg/m³, E = {:.3e} Pa, Ks/Kn = {}, μ = {}, λ = {}, bond damping {}",
        m.particle_diameter,
        m.packing.name(),
        m.density,
        e.youngs_modulus,
        e.stiffness_ratio,
        e.friction,
        e.bond_radius_multiplier,
        e.bond_damping_ratio
    );
    println!(
        "  σb,max = {:.3e} Pa, τb,max = {:.3e} Pa, β = {:.3}: σb = {:.3e} Pa, τb = {:.3e} Pa",
        e.bond_tensile_strength_max,
        e.bond_shear_strength_max,
        m.beta,
        e.bond_tensile_strength,
        e.bond_shear_strength
    );
    match e.failure {
        icedem::scenario::FailureModel::MohrCoulomb => println!(
            "  failure \"mohr-coulomb\": φb = {:.1}°, σcb,max = {:.3e} Pa: σcb = {:.3e} Pa",
            e.bond_friction_angle.to_degrees(),
            e.bond_compressive_strength_max,
            e.bond_compressive_strength
        ),
        icedem::scenario::FailureModel::Seed => {
            println!("  failure \"seed\": tension and shear only")
        }
    }
    println!(
        "beam: L = {}·h, b = {}·h, overhang {}·d, frictionless supports and indenter of radius d; indenter speed: σb at the extreme fibre after {} lowest periods; local damping {}; no water, no gravity",
        b.span_ratio, b.width_ratio, b.overhang, b.loading_periods, b.local_damping
    );
    println!(
        "prism: h × h × {}·h, frictionless plane platens along x; strain 4·σb/E after {} axial periods; imperfection ±{}·d (seeds {}…), plane ends; stops at ε = {} %",
        c.length_ratio,
        c.loading_periods,
        c.imperfection,
        c.seed,
        c.strain_limit * 100.0
    );
}

fn write_outputs(points: &[icedem::calibrate::SweepPoint], dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    // Strain rates and sizes of every specimen, for the record.
    println!();
    for p in points {
        let b = &p.bending;
        print!(
            "h/d = {}: beam {:.3} × {:.3} m, span {:.3} m, {} particles, ε̇ = {:.2e} 1/s",
            p.thickness_ratio, b.thickness, b.width, b.span, b.particles, b.strain_rate
        );
        if let Some(c) = p.compression.as_ref().and_then(|c| c.runs.first()) {
            print!(
                "; prism {:.3} m long, {} particles, ε̇ = {:.2e} 1/s",
                c.length, c.particles, c.strain_rate
            );
        }
        println!();
    }
    let csv = dir.join("calibration.csv");
    icedem::output::write_atomic(&csv, output::csv(points).as_bytes())
        .with_context(|| format!("writing {}", csv.display()))?;
    println!("wrote {}", csv.display());
    for p in output::write_plots(points, dir)? {
        println!("wrote {}", dir.join(p).display());
    }
    Ok(())
}
