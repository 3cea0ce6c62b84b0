//! Rule pinned: the quick analytic validation set runs, writes its plots, and every check of
//! it is inside its band (restitution ±1 %, draft ±2 %, terminal velocity ±1 %, cantilever
//! ±10 % and π/4·E ±5 %, structure frequency ±1 % and damping ratio ±5 %).

use std::time::Instant;

use icedem::validation::analytic;
use icedem::validation::{Kind, SuiteOptions};

#[test]
fn quick_analytic_cases_pass() {
    let dir = tempfile::tempdir().unwrap();
    let opts = SuiteOptions {
        quick: true,
        threads: 2,
        backend: None,
    };
    let start = Instant::now();
    let sections = analytic::all(&opts, dir.path(), &mut |line| eprintln!("{line}")).unwrap();
    eprintln!("all: {:.1} s", start.elapsed().as_secs_f64());
    assert_eq!(sections.len(), 7);
    let mut failures = Vec::new();
    for s in &sections {
        assert!(!s.checks.is_empty(), "{}: no checks", s.title);
        assert!(!s.body.is_empty(), "{}: no body", s.title);
        for p in &s.plots {
            let path = dir.path().join(p);
            let bytes = std::fs::read(&path).unwrap();
            assert!(bytes.starts_with(b"\x89PNG"), "{}", path.display());
        }
        for c in &s.checks {
            assert_eq!(c.kind, Kind::Analytic, "{}", c.name);
            eprintln!(
                "{:<45} {:>14.6e} {:>14.6e} {:+.3} % {}",
                c.name,
                c.measured,
                c.reference,
                (c.measured / c.reference - 1.0) * 100.0,
                if c.passed() { "ok" } else { "FAIL" }
            );
            if !c.passed() {
                failures.push(c.name.clone());
            }
        }
    }
    assert!(failures.is_empty(), "failed: {failures:?}");
}
