//! One DEM run of a validation case: the scenario is built and stepped here (not through
//! [`crate::run::run`], which keeps no bond state), the ice force is averaged over each output
//! interval, and `dir/cases/<name>/` receives `scenario.resolved.toml` (to rerun the case with
//! `icedem run`) and `ice_force.csv`.

use std::path::Path;
use std::time::Instant;

use glam::DVec3;

use super::failed;
use crate::build::build;
use crate::engine::Simulation;
use crate::output::{write_atomic, OutputError, TimeSeriesWriter};
use crate::scenario::{resolved_toml, Scenario};
use crate::validation::CaseError;

/// What a finished run leaves for the analysis.
#[derive(Debug, Clone)]
pub(crate) struct CaseRun {
    /// Particles [-].
    pub particles: usize,
    /// Bonds at the start [-].
    pub bonds: usize,
    /// Bonds broken [-].
    pub broken: u64,
    /// Time step Δt [s].
    pub dt: f64,
    /// Steps run [-].
    pub steps: u64,
    /// Layers through the thickness [-].
    pub layers: usize,
    /// End time of each output interval [s].
    pub time: Vec<f64>,
    /// Mean Fx over each output interval [N].
    pub fx: Vec<f64>,
    /// Particle centres as built (the intact sheet) [m].
    pub initial: Vec<DVec3>,
    /// Particle pairs of the bonds intact at the end [-].
    pub intact: Vec<[u32; 2]>,
    /// Particles tied to the far-edge anchors [-].
    pub anchored: Vec<u32>,
    /// Wall time of the stepping [s].
    pub wall_s: f64,
}

/// Builds and runs `s` for its duration on `threads` threads, writing `dir/cases/<name>/`.
pub(crate) fn run_case(
    s: &Scenario,
    name: &str,
    dir: &Path,
    threads: usize,
) -> Result<CaseRun, CaseError> {
    let out = dir.join("cases").join(name);
    std::fs::create_dir_all(&out).map_err(|e| OutputError::io(&out, e))?;
    let resolved = out.join("scenario.resolved.toml");
    write_atomic(&resolved, resolved_toml(s).as_bytes())
        .map_err(|e| OutputError::io(&resolved, e))?;
    let model = build(s).map_err(|e| failed(name, e))?;
    let mut sim = Simulation::new(&model, threads).map_err(|e| failed(name, e))?;
    let csv = out.join("ice_force.csv");
    let mut writer = TimeSeriesWriter::new(&csv, &["time_s", "fx_N", "fy_N", "fz_N"])
        .map_err(|e| OutputError::io(&csv, e))?;

    let steps_per_row = ((s.run.output_interval / model.dt).round() as u64).max(1);
    let (mut time, mut fx) = (Vec::new(), Vec::new());
    let started = Instant::now();
    let mut done = 0;
    while done < model.steps {
        let block = steps_per_row.min(model.steps - done);
        let mut sum = DVec3::ZERO;
        sim.run(block, |_, p| sum += p.force);
        done += block;
        let f = sum / block as f64;
        if !f.is_finite() || sim.position.iter().any(|p| !p.is_finite()) {
            return Err(failed(
                name,
                format!("the simulation became unstable at t = {:.4} s", sim.time),
            ));
        }
        writer
            .write_row(&[sim.time, f.x, f.y, f.z])
            .map_err(|e| OutputError::io(&csv, e))?;
        time.push(sim.time);
        fx.push(f.x);
    }
    let wall_s = started.elapsed().as_secs_f64();
    writer.finish().map_err(|e| OutputError::io(&csv, e))?;
    Ok(CaseRun {
        particles: sim.particle_count(),
        bonds: sim.bond_count(),
        broken: sim.broken_total(),
        dt: model.dt,
        steps: model.steps,
        layers: model.layers,
        time,
        fx,
        initial: model.particles.iter().map(|p| p.position).collect(),
        intact: sim.intact_bond_pairs().collect(),
        anchored: model.anchors.iter().map(|a| a.particle).collect(),
        wall_s,
    })
}

/// Mean and peak of a load history over its contact phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LoadStats {
    /// Largest output-interval mean over the whole run [N].
    pub peak: f64,
    /// Mean over the averaging window [N].
    pub mean: f64,
    /// Start of the averaging window [s].
    pub from: f64,
    /// Rows in the window [-].
    pub rows: usize,
}

/// Peak over the whole history, and the mean from the later of `t_min` [s] and the first
/// time the load reaches 10 % of its peak (so the approach before contact, and for a
/// cylinder the growth of the contact width, do not dilute the mean). `None` without a
/// positive load or rows in the window.
pub(crate) fn load_stats(time: &[f64], f: &[f64], t_min: f64) -> Option<LoadStats> {
    let peak = f.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if peak.is_nan() || peak <= 0.0 {
        return None;
    }
    let first = time
        .iter()
        .zip(f)
        .find(|(_, &v)| v >= 0.1 * peak)
        .map(|(&t, _)| t)?;
    let from = first.max(t_min);
    let window: Vec<f64> = time
        .iter()
        .zip(f)
        .filter(|(&t, _)| t >= from)
        .map(|(_, &v)| v)
        .collect();
    if window.is_empty() {
        return None;
    }
    Some(LoadStats {
        peak,
        mean: window.iter().sum::<f64>() / window.len() as f64,
        from,
        rows: window.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_skip_the_approach() {
        // 0 before t = 1, then alternating 10 and 20: peak 20, mean 15 from t = 1.
        let time: Vec<f64> = (1..=40).map(|k| k as f64 * 0.1).collect();
        let f: Vec<f64> = time
            .iter()
            .enumerate()
            .map(|(k, &t)| {
                if t < 1.0 - 1e-9 {
                    0.0
                } else if k % 2 == 0 {
                    10.0
                } else {
                    20.0
                }
            })
            .collect();
        let s = load_stats(&time, &f, 0.0).unwrap();
        assert_eq!(s.peak, 20.0);
        assert!((s.from - 1.0).abs() < 1e-12);
        assert_eq!(s.rows, 31);
        // 16 values of 20 and 15 of 10 from index 9 (t = 1.0, odd index → 20).
        assert!((s.mean - (16.0 * 20.0 + 15.0 * 10.0) / 31.0).abs() < 1e-12);
        // A later window start is honoured.
        let s2 = load_stats(&time, &f, 3.05).unwrap();
        assert_eq!(s2.rows, 10);
        assert_eq!(load_stats(&time, &vec![0.0; 40], 0.0), None);
    }
}
