//! Helpers shared by the CLI test files: run the built binary, read its output.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// Runs `icedem ARGS` in `dir`.
pub fn icedem(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_icedem"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the icedem binary runs")
}

/// stdout followed by stderr.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
