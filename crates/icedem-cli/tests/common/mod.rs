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

/// A 1.5 m × 1.5 m sheet a few cm from the cone, 0.12 s (about 4 s of wall time), checkpoints as often as possible
/// (`checkpoint_interval` of 1 µs of wall time: one after every output row), so that kills
/// often land inside a checkpoint write.
pub fn small_cone() -> String {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../icedem/templates/level-cone.toml");
    std::fs::read_to_string(p)
        .unwrap()
        .replace("length = 6.0", "length = 1.5")
        .replace("width = 4.0", "width = 1.5")
        .replace("position = [-6.88, -2.0]", "position = [-2.40, -0.75]")
        .replace("output_interval = 0.005", "output_interval = 0.002")
        .replace("frame_interval = 0.1", "frame_interval = 0.01")
        .replace(
            "duration = 3.0",
            "duration = 0.12\ncheckpoint_interval = 1e-6",
        )
}
