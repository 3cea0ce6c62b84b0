//! Value parsers for the numeric command-line flags: each checks its range when clap parses
//! the command line, before any work starts, and says the rule and the unit:
//! `error: invalid value '-1' for '--duration <S>': must be > 0 [s], got -1`.
//!
//! The flags that take them also set `allow_negative_numbers`, so `-1` reaches the parser
//! as a value instead of being taken for an unknown flag.

/// Most worker threads a flag accepts [-]: far above any machine this runs on, low enough
/// that a typo (`--threads 100000`) does not try to spawn a thread per particle.
pub const MAX_THREADS: usize = 1024;

/// Most steps `icedem bench` measures per thread count [-] (1e9 takes days).
pub const MAX_BENCH_STEPS: u64 = 1_000_000_000;

/// Most particles of a bench plate [-] (10⁸ spheres need tens of GB).
pub const MAX_BENCH_PARTICLES: f64 = 1e8;

/// A particle count of a bench plate, in plain or exponent form (`1e6`), 1,000..=1e8.
pub fn bench_particles(s: &str) -> Result<usize, String> {
    let v = number(s)?;
    if v.is_finite() && v.fract() == 0.0 && (1e3..=MAX_BENCH_PARTICLES).contains(&v) {
        Ok(v as usize)
    } else {
        Err(format!(
            "must be a whole number in 1e3..={}, got {s}",
            show(MAX_BENCH_PARTICLES)
        ))
    }
}

/// Largest magnitude a design-standard input may have [-] in its SI unit: no ice load
/// input comes near it (E ≈ 1e10 Pa), and the formulas square and cube their inputs.
pub const MAX_STANDARD_INPUT: f64 = 1e15;

/// A bound as text: plain between 1e-3 and 1e5, in exponent form outside.
fn show(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("`{s}` is not a number"))
}

/// A finite number > 0 in `unit` (e.g. `"[s]"`).
pub fn positive(unit: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |s| {
        let v = number(s)?;
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(format!("must be > 0 {unit}, got {s}"))
        }
    }
}

/// A finite number in `unit`, of any sign (`nan`, `inf` and `1e309`, which parses as inf,
/// are refused).
pub fn finite(unit: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |s| match number(s)? {
        v if v.is_finite() => Ok(v),
        _ => Err(format!("must be a finite number {unit}, got {s}")),
    }
}

/// A finite number in `lo..=hi` in `unit`.
pub fn within(
    lo: f64,
    hi: f64,
    unit: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |s| {
        let v = number(s)?;
        if (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(format!(
                "must lie in {}..={} {unit}, got {s}",
                show(lo),
                show(hi)
            ))
        }
    }
}

/// An input of a design-standard formula: finite, |v| ≤ [`MAX_STANDARD_INPUT`]. The
/// method's own rules (positive, an acute angle, …) follow in the library.
pub fn standard_input(s: &str) -> Result<f64, String> {
    let v = number(s)?;
    if v.is_finite() && v.abs() <= MAX_STANDARD_INPUT {
        Ok(v)
    } else {
        Err(format!(
            "must be a finite number of magnitude ≤ {} (SI units), got {s}",
            show(MAX_STANDARD_INPUT)
        ))
    }
}

/// A thread count: 0 (all cores) up to [`MAX_THREADS`].
pub fn threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i64>() {
        Ok(n) if (0..=MAX_THREADS as i64).contains(&n) => Ok(n as usize),
        Ok(_) => Err(format!(
            "must lie in 0..={MAX_THREADS} (0: all cores), got {s}"
        )),
        Err(_) => Err(format!("`{s}` is not a whole number")),
    }
}

/// A thread count of `bench`: 1 up to [`MAX_THREADS`].
pub fn bench_threads(s: &str) -> Result<usize, String> {
    match threads(s) {
        Ok(0) => Err(format!("must lie in 1..={MAX_THREADS}, got {s}")),
        other => other,
    }
}

/// A count of at least 1 and at most `max`.
pub fn count(max: u64) -> impl Fn(&str) -> Result<u64, String> + Clone {
    move |s| match s.trim().parse::<i128>() {
        Ok(n) if n >= 1 && n <= i128::from(max) => Ok(n as u64),
        Ok(_) => Err(format!("must lie in 1..={max}, got {s}")),
        Err(_) => Err(format!("`{s}` is not a whole number")),
    }
}

/// Refuses a `--duration` (of `run` or `check`) past the longest run a scenario may ask
/// for ([`icedem::scenario::validate::MAX_DURATION`]); its sign and finiteness were
/// checked by [`positive`] when the command line was parsed.
pub fn duration_in_range(duration: Option<f64>) -> anyhow::Result<()> {
    if let Some(d) = duration {
        let max = icedem::scenario::validate::MAX_DURATION;
        if !(d.is_finite() && d > 0.0 && d <= max) {
            anyhow::bail!("--duration {d:e} must lie in 0..={max:e} [s]");
        }
    }
    Ok(())
}

/// Creates the output folder `dir` of flag `flag` (and its parents) and checks that a file
/// can be written in it, so a bad path is an error before any computation, not after it.
pub fn writable_folder(flag: &str, dir: &std::path::Path) -> anyhow::Result<()> {
    use anyhow::Context;
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{flag} {}: cannot create the folder", dir.display()))?;
    let probe = dir.join(format!(".icedem-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .with_context(|| format!("{flag} {}: cannot write in the folder", dir.display()))?;
    // The probe is ours and empty; failing to remove it is harmless.
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

#[cfg(test)]
mod tests {
    // Rule: every numeric flag parser refuses non-finite, out-of-range and non-numeric text
    // with the rule, the unit and the value, and passes the edges of its range.
    use super::*;

    #[test]
    fn parsers_state_rule_unit_and_value() {
        let p = positive("[s]");
        assert_eq!(p("2.5"), Ok(2.5));
        assert_eq!(p("-1"), Err("must be > 0 [s], got -1".into()));
        assert_eq!(p("0"), Err("must be > 0 [s], got 0".into()));
        assert_eq!(p("inf"), Err("must be > 0 [s], got inf".into()));
        assert_eq!(p("NaN"), Err("must be > 0 [s], got NaN".into()));
        assert_eq!(p("x"), Err("`x` is not a number".into()));
        let w = within(1e3, 1e8, "[Pa]");
        assert_eq!(w("1e3"), Ok(1e3));
        assert_eq!(w("1e8"), Ok(1e8));
        assert_eq!(
            w("1e308"),
            Err("must lie in 1000..=1e8 [Pa], got 1e308".into())
        );
        assert_eq!(threads("0"), Ok(0));
        assert_eq!(threads("1024"), Ok(1024));
        assert!(threads("1025").unwrap_err().contains("0..=1024"));
        assert!(threads("-1").unwrap_err().contains("got -1"));
        assert!(bench_threads("0").is_err());
        assert_eq!(count(10)("10"), Ok(10));
        assert!(count(10)("0").is_err());
        assert!(standard_input("1e308").is_err());
        assert_eq!(standard_input("-0.5"), Ok(-0.5));
    }
}
