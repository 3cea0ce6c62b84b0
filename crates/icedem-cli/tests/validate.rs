//! Rule pinned: `icedem validate --quick` runs the whole reduced suite, passes every analytic
//! check, and writes a report with a table row per check, the plots it links, and checks.csv.

use std::process::Command;

#[test]
fn quick_validation_passes_and_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("validation");
    let o = Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(["validate", "--quick", "--threads", "2", "-o"])
        .arg(&out)
        .output()
        .expect("the icedem binary runs");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains("report: "), "{stdout}");

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("**Result: PASS.**"), "{report}");
    for heading in [
        "restitution",
        "draft",
        "terminal velocity",
        "cantilever",
        "SDOF",
        "bending",
        "compression",
        "ISO 19906",
        "Croasdale",
        "Ralston",
        "breaking length",
    ] {
        assert!(
            report.to_lowercase().contains(&heading.to_lowercase()),
            "the report has no `{heading}`"
        );
    }
    // Every linked plot exists and is a PNG.
    let mut linked = 0;
    for line in report.lines().filter(|l| l.starts_with("![")) {
        let path = line
            .rsplit_once('(')
            .and_then(|(_, p)| p.strip_suffix(')'))
            .unwrap_or_else(|| panic!("bad image line {line}"));
        let bytes = std::fs::read(out.join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert_eq!(&bytes[..4], b"\x89PNG", "{path}");
        linked += 1;
    }
    assert!(linked >= 5, "only {linked} plots linked");

    // checks.csv: a header and one row per check, every analytic one passed.
    let csv = std::fs::read_to_string(out.join("checks.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.len() >= 10, "{csv}");
    let analytic: Vec<&&str> = rows.iter().filter(|r| r.contains(",analytic,")).collect();
    assert!(analytic.len() >= 5, "{csv}");
    assert!(analytic.iter().all(|r| r.ends_with(",true")), "{csv}");
    // No temporary or partial file is left behind.
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !name.contains(".tmp") && !name.contains(".partial"),
            "left behind: {name}"
        );
    }
}
