//! The suite driver and `report.md`: runs the case groups in order (analytic, strength,
//! against standards, time step), then writes the report, a machine-readable `checks.csv` and the plots.
//!
//! A case group that cannot run (a build error, an unwritable plot) does not stop the others:
//! its error goes into the report and makes the suite fail, like a failed analytic check.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use super::{
    against_standards, analytic, strength, time_step, CaseError, Check, Kind, Section, SuiteOptions,
};
use crate::output::{write_atomic, OutputError};

/// The outcome of a suite.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SuiteResult {
    /// Every case's section, in report order.
    pub sections: Vec<Section>,
    /// Case groups that could not run, as `group: message`.
    pub errors: Vec<String>,
    /// Wall time of the whole suite [s].
    pub wall_s: f64,
}

impl SuiteResult {
    /// Every check of every section, in report order.
    pub fn checks(&self) -> impl Iterator<Item = (&Section, &Check)> {
        self.sections
            .iter()
            .flat_map(|s| s.checks.iter().map(move |c| (s, c)))
    }

    /// Analytic checks outside their band.
    pub fn analytic_failures(&self) -> Vec<&Check> {
        self.checks()
            .map(|(_, c)| c)
            .filter(|c| c.kind == Kind::Analytic && !c.passed())
            .collect()
    }

    /// Whether the suite passed: every group ran, at least one analytic check ran, and every
    /// analytic check is inside its band. Comparisons with design formulas outside their band
    /// are reported, not failures.
    pub fn passed(&self) -> bool {
        self.errors.is_empty()
            && self.tally(Kind::Analytic).1 > 0
            && self.analytic_failures().is_empty()
    }

    /// (inside, total) over the checks of `kind`.
    pub fn tally(&self, kind: Kind) -> (usize, usize) {
        let of_kind: Vec<_> = self.checks().filter(|(_, c)| c.kind == kind).collect();
        let inside = of_kind.iter().filter(|(_, c)| c.passed()).count();
        (inside, of_kind.len())
    }
}

/// A case group: its name and its runner.
type Group = (
    &'static str,
    fn(&SuiteOptions, &Path, &mut dyn FnMut(&str)) -> Result<Vec<Section>, CaseError>,
);

/// The groups in report order.
const GROUPS: [Group; 4] = [
    ("analytic", analytic::all),
    ("strength", strength::all),
    ("against standards", against_standards::all),
    ("time step", time_step::all),
];

/// Runs the suite and writes `dir/report.md`, `dir/checks.csv` and `dir/plots/*.png`
/// (`dir` is created if missing). Returns the result even when checks fail; an `Err` only
/// when the report itself cannot be written.
pub fn run_suite(
    opts: &SuiteOptions,
    dir: &Path,
    log: &mut dyn FnMut(&str),
) -> Result<SuiteResult, CaseError> {
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| OutputError::io(&plots, e))?;
    let start = Instant::now();
    let mut result = SuiteResult::default();
    against_standards::dem::forget_runs();
    for (name, group) in GROUPS {
        log(&format!("{name} cases…"));
        match group(opts, dir, log) {
            Ok(sections) => result.sections.extend(sections),
            Err(e) => {
                log(&format!("{name}: could not run: {e}"));
                result.errors.push(format!("{name}: {e}"));
            }
        }
    }
    against_standards::dem::forget_runs();
    result.wall_s = start.elapsed().as_secs_f64();
    write_atomic(&dir.join("checks.csv"), checks_csv(&result).as_bytes())
        .map_err(|e| OutputError::io(dir.join("checks.csv"), e))?;
    write_atomic(
        &dir.join("report.md"),
        report_markdown(opts, &result).as_bytes(),
    )
    .map_err(|e| OutputError::io(dir.join("report.md"), e))?;
    Ok(result)
}

/// `x` with 4 significant digits, in plain notation where that is readable.
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor();
    if (-3.0..6.0).contains(&mag) {
        let decimals = (3.0 - mag).max(0.0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// measured/reference, or `–` when the reference is zero.
fn ratio(c: &Check) -> String {
    if c.reference == 0.0 {
        "–".into()
    } else {
        format!("{:.3}", c.measured / c.reference)
    }
}

/// The verdict column: analytic checks pass or fail; comparisons are inside or outside.
fn verdict(c: &Check) -> &'static str {
    match (c.kind, c.passed()) {
        (Kind::Analytic, true) => "PASS",
        (Kind::Analytic, false) => "**FAIL**",
        (Kind::Comparison, true) => "inside",
        (Kind::Comparison, false) => "outside",
    }
}

/// Markdown table cells may not hold `|` or line breaks.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The table of `checks`, with the case column when `with_case`.
fn checks_table<'a>(
    rows: impl Iterator<Item = (&'a Section, &'a Check)>,
    with_case: bool,
) -> String {
    let mut t = String::new();
    if with_case {
        t.push_str("| case | check | measured | reference | unit | ratio | source | accepted band | result |\n");
        t.push_str("|---|---|---:|---:|---|---:|---|---|---|\n");
    } else {
        t.push_str(
            "| check | measured | reference | unit | ratio | source | accepted band | result |\n",
        );
        t.push_str("|---|---:|---:|---|---:|---|---|---|\n");
    }
    for (s, c) in rows {
        if with_case {
            let _ = write!(t, "| {} ", cell(&s.title));
        }
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            cell(&c.name),
            sig(c.measured),
            sig(c.reference),
            cell(&c.unit),
            ratio(c),
            cell(&c.source),
            cell(&c.band.describe()),
            verdict(c)
        );
    }
    t
}

/// The whole `report.md`.
pub fn report_markdown(opts: &SuiteOptions, r: &SuiteResult) -> String {
    let mut md = String::new();
    let (a_in, a_all) = r.tally(Kind::Analytic);
    let (c_in, c_all) = r.tally(Kind::Comparison);
    let _ = writeln!(md, "# IceDEM validation report\n");
    let _ = writeln!(
        md,
        "IceDEM {} · `icedem validate{}` · {} · suite wall time {:.1} s\n",
        env!("CARGO_PKG_VERSION"),
        if opts.quick { " --quick" } else { "" },
        match (opts.backend.is_some(), opts.threads) {
            (true, _) => "DEM cases on the GPU backend".to_string(),
            (false, 0) => "all cores".to_string(),
            (false, t) => crate::output::counted(t as u64, "thread", "threads"),
        },
        r.wall_s
    );
    if opts.quick {
        md.push_str(
            "This is the **quick** set: reduced sizes and durations so that it runs in a few \
             minutes. Its analytic checks are full-strength; its strength and design-standard \
             figures are indicative only. Run `icedem validate` (without `--quick`) for the \
             release figures.\n\n",
        );
    }
    let _ = writeln!(
        md,
        "**Result: {}.** Analytic checks passed: {a_in} of {a_all}. Comparisons inside the \
         band a practitioner would accept: {c_in} of {c_all}.\n",
        if r.passed() { "PASS" } else { "FAIL" }
    );
    md.push_str(
        "Analytic checks compare with closed-form mechanics the code must reproduce; any of \
         them outside its tolerance fails the suite (non-zero exit). Comparisons put the model \
         next to design formulas and laboratory ranges; being outside their band is reported, \
         not a failure: it says how this model, at these micro-parameters, relates to the \
         standard.\n\n",
    );
    if !r.errors.is_empty() {
        md.push_str("## Cases that could not run\n\n");
        for e in &r.errors {
            let _ = writeln!(md, "- {}", cell(e));
        }
        md.push('\n');
    }
    md.push_str("## Summary\n\n");
    md.push_str(&checks_table(r.checks(), true));
    md.push('\n');
    for s in &r.sections {
        let _ = writeln!(md, "## {}\n", s.title);
        md.push_str(s.body.trim_end());
        md.push_str("\n\n");
        if !s.checks.is_empty() {
            md.push_str(&checks_table(s.checks.iter().map(|c| (s, c)), false));
            md.push('\n');
        }
        for p in &s.plots {
            let _ = writeln!(md, "![{}]({})\n", s.title, p.display());
        }
        let _ = writeln!(md, "Wall time: {:.1} s.\n", s.wall_s);
    }
    md
}

/// `checks.csv`: one row per check, for scripts.
fn checks_csv(r: &SuiteResult) -> String {
    let mut csv = String::from("case,check,unit,measured,reference,ratio,band,kind,passed\n");
    let q = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    for (s, c) in r.checks() {
        let _ = writeln!(
            csv,
            "{},{},{},{:e},{:e},{},{},{},{}",
            q(&s.title),
            q(&c.name),
            q(&c.unit),
            c.measured,
            c.reference,
            if c.reference == 0.0 {
                String::new()
            } else {
                format!("{:e}", c.measured / c.reference)
            },
            q(&c.band.describe()),
            match c.kind {
                Kind::Analytic => "analytic",
                Kind::Comparison => "comparison",
            },
            c.passed()
        );
    }
    csv
}

#[cfg(test)]
mod tests {
    // Rule: the report says PASS only when every analytic check is inside its band and every
    // group ran; comparisons outside their band are reported without failing the suite.
    use super::*;
    use crate::validation::Band;

    fn check(kind: Kind, measured: f64) -> Check {
        Check {
            name: "x | y".into(),
            unit: "m".into(),
            measured,
            reference: 1.0,
            source: "closed form".into(),
            band: Band::Relative(0.01),
            kind,
        }
    }

    fn result(checks: Vec<Check>) -> SuiteResult {
        SuiteResult {
            sections: vec![Section {
                title: "Case".into(),
                body: "Set-up.".into(),
                checks,
                plots: vec!["plots/a.png".into()],
                wall_s: 1.5,
            }],
            errors: vec![],
            wall_s: 2.0,
        }
    }

    #[test]
    fn bands_contain_what_they_say() {
        assert!(Band::Relative(0.01).contains(1.009, 1.0));
        assert!(!Band::Relative(0.01).contains(1.011, 1.0));
        assert!(Band::Absolute(0.1).contains(-0.05, 0.0));
        assert!(!Band::Absolute(0.1).contains(0.2, 0.0));
        let r = Band::Ratio { lo: 0.5, hi: 2.0 };
        assert!(r.contains(1.9, 1.0) && r.contains(0.5, 1.0));
        assert!(!r.contains(2.1, 1.0) && !r.contains(0.49, 1.0));
        assert!(!Band::Relative(0.5).contains(f64::NAN, 1.0));
        assert_eq!(Band::Relative(0.01).describe(), "±1 %");
        assert_eq!(r.describe(), "0.5–2 × reference");
        let range = Band::Range { lo: 3.0, hi: 10.0 };
        assert!(range.contains(3.0, 5.0) && range.contains(9.9, 5.0));
        assert!(!range.contains(2.9, 5.0) && !range.contains(10.5, 5.0));
        assert_eq!(range.describe(), "3–10");
    }

    #[test]
    fn analytic_failure_fails_and_comparison_does_not() {
        let opts = SuiteOptions {
            quick: true,
            threads: 1,
            backend: None,
        };
        let ok = result(vec![
            check(Kind::Analytic, 1.005),
            check(Kind::Comparison, 3.0),
        ]);
        assert!(ok.passed());
        assert_eq!(ok.tally(Kind::Comparison), (0, 1));
        let md = report_markdown(&opts, &ok);
        assert!(md.contains("**Result: PASS.**"), "{md}");
        assert!(md.contains("| outside |"));
        assert!(md.contains("x \\| y"), "pipes are escaped");
        assert!(md.contains("![Case](plots/a.png)"));
        let bad = result(vec![check(Kind::Analytic, 1.05)]);
        assert!(!bad.passed());
        let md = report_markdown(&opts, &bad);
        assert!(md.contains("**Result: FAIL.**") && md.contains("**FAIL**"));
        let mut broken = result(vec![]);
        broken.errors.push("strength: no beam".into());
        assert!(!broken.passed());
        assert!(report_markdown(&opts, &broken).contains("strength: no beam"));
        // A suite in which no analytic check ran proves nothing.
        assert!(!result(vec![check(Kind::Comparison, 1.0)]).passed());
    }

    #[test]
    fn checks_csv_has_a_row_per_check() {
        let r = result(vec![
            check(Kind::Analytic, 1.005),
            check(Kind::Comparison, 3.0),
        ]);
        let csv = checks_csv(&r);
        let lines: Vec<_> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[1].ends_with(",analytic,true"), "{}", lines[1]);
        assert!(lines[2].ends_with(",comparison,false"), "{}", lines[2]);
    }

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.26341), "0.2634");
        assert_eq!(sig(77500.0), "77500");
        assert_eq!(sig(1.2e6), "1.200e6");
        assert_eq!(sig(-3.5e-5), "-3.500e-5");
        assert_eq!(sig(0.0), "0");
    }
}
