//! What the editor shows beside the forms: the quantities `icedem check` derives from a
//! valid scenario, at once from the scenario and its geometric estimate, and from the built
//! model (Δt, steps, memory, a timed sample of steps for the wall time) in a background
//! thread, which also gives the 3D preview.

use std::sync::mpsc;
use std::time::Instant;

use icedem::assemble;
use icedem::model::Model;
use icedem::output::counted;
use icedem::run::derived::{self, Line};
use icedem::scenario::Scenario;

use icedem_render::source::Results;

/// Lines derived from the scenario alone (cheap: on every edit): those of `icedem check`
/// ([`derived::scenario`]).
pub fn scenario_lines(s: &Scenario) -> Vec<Line> {
    derived::scenario(s)
}

/// What the background build gives.
pub struct Built {
    /// The lines of the built model: particles, bonds, Δt, steps, memory, wall time.
    pub lines: Vec<String>,
    /// The model as a one-frame result for the preview.
    pub preview: Results,
}

/// Builds `s` in a background thread, times a few steps on `threads` threads and makes the
/// preview; the answer comes on the returned channel.
pub fn build_in_background(
    s: Scenario,
    path: std::path::PathBuf,
    threads: usize,
) -> mpsc::Receiver<Result<Built, String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(built(&s, &path, threads));
    });
    rx
}

/// Builds `s`, then the lines of `icedem check`'s model section for it, after timing steps
/// on `threads` threads, and the preview.
fn built(s: &Scenario, path: &std::path::Path, threads: usize) -> Result<Built, String> {
    let est = assemble::estimate(s).map_err(|e| e.to_string())?;
    est.check(icedem::model::memory::limit())
        .map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let model: Model = assemble::build(s).map_err(|e| e.to_string())?;
    let build_s = t0.elapsed().as_secs_f64();
    let mut lines = vec![format!(
        "{}, built in {:.2} s",
        counted(model.bodies.len() as u64, "ice body", "ice bodies"),
        build_s
    )];
    // The figures and the timing of `icedem check`, so that the two print one figure.
    let figures = match icedem::engine::backend::cpu(&model, threads) {
        Ok(mut sim) => derived::ModelFigures::measure(s, &model, sim.as_mut()),
        Err(e) => {
            lines.push(format!("the CPU engine refuses the model: {e}"));
            derived::ModelFigures::counted(s, &model, model.particles.len(), model.bonds.len())
        }
    };
    lines.extend(figures.lines().into_iter().map(|l| l.text));
    let preview = Results::of_model(&model, assemble::wave(s), path);
    Ok(Built { lines, preview })
}
