//! One DEM run of a validation case, through the run driver ([`crate::run::Driver`]) with one
//! sink of its own: the ice force averaged over each output interval goes to memory (for the
//! analysis) and to `dir/cases/<name>/ice_force.csv`, beside `scenario.resolved.toml` (to
//! rerun the case with `icedem run`). The simulation stays available for the broken pieces.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::DVec3;

use super::failed;
use crate::assemble::build;
use crate::engine::backend;
use crate::model::backend::Backend;
use crate::output::{write_atomic, OutputError, TimeSeriesWriter};
use crate::run::{Control, Driver, Ending, Row, RunError, Schedule, Sink};
use crate::scenario::{resolved_toml, Scenario};
use crate::validation::CaseError;
use crate::validation::SuiteOptions;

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
    /// Mean Fx carried by contacts held at the crushing limit over each interval [N] (zeros
    /// without the crushing contact).
    pub crushing_fx: Vec<f64>,
    /// Crushing pressure pc of the run [Pa] (`None`: the crushing contact is off).
    pub crushing_pressure: Option<f64>,
    /// Ice volume crushed away at the structure [m³].
    pub crushed_volume: f64,
    /// Particles removed by crushing [-].
    pub removed: u64,
    /// Particle centres as built (the intact sheet) [m].
    pub initial: Vec<DVec3>,
    /// Particle pairs of the bonds intact at the end [-].
    pub intact: Vec<[u32; 2]>,
    /// Particles tied to the far-edge anchors [-].
    pub anchored: Vec<u32>,
    /// Wall time of the stepping [s].
    pub wall_s: f64,
}

/// The runs made so far in this suite: (the resolved scenario, the backend, the run's
/// `ice_force.csv`, the run); only a suite writing into the same folder reuses them. A run is deterministic (the same scenario and seed give the same
/// bits on a backend, for any thread count), so a second case with the same scenario — the
/// time-step study's Tbc/50 runs are the quick suite's cylinder and cone — takes the first
/// one's result instead of stepping it again. [`forget_runs`] empties it at each suite's
/// start and end.
type Made = (String, Option<usize>, PathBuf, CaseRun);
static MADE: Mutex<Vec<Made>> = Mutex::new(Vec::new());

/// Empties the runs [`run_case`] remembers.
pub(crate) fn forget_runs() {
    MADE.lock().unwrap_or_else(|e| e.into_inner()).clear();
}

/// Builds and runs `s` for its duration on the backend and threads of `opts`, writing
/// `dir/cases/<name>/`; a scenario this suite ran before is not run again (its
/// `ice_force.csv` is copied, its result reused: [`MADE`]).
pub(crate) fn run_case(
    s: &Scenario,
    name: &str,
    dir: &Path,
    opts: &SuiteOptions,
) -> Result<CaseRun, CaseError> {
    let out = dir.join("cases").join(name);
    std::fs::create_dir_all(&out).map_err(|e| OutputError::io(&out, e))?;
    let resolved = out.join("scenario.resolved.toml");
    let text = resolved_toml(s);
    write_atomic(&resolved, text.as_bytes()).map_err(|e| OutputError::io(&resolved, e))?;
    let csv = out.join("ice_force.csv");
    let backend_key = opts.backend.map(|f| f as usize);
    let made = MADE
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .find(|m| m.0 == text && m.1 == backend_key && m.2.starts_with(dir))
        .map(|m| (m.2.clone(), m.3.clone()));
    if let Some((earlier, run)) = made {
        if earlier != csv {
            let bytes = std::fs::read(&earlier).map_err(|e| OutputError::io(&earlier, e))?;
            write_atomic(&csv, &bytes).map_err(|e| OutputError::io(&csv, e))?;
        }
        return Ok(run);
    }
    let run = step_case(s, name, &csv, opts)?;
    MADE.lock()
        .unwrap_or_else(|e| e.into_inner())
        .push((text, backend_key, csv, run.clone()));
    Ok(run)
}

/// Builds and steps `s`, writing its force history to `csv`.
fn step_case(
    s: &Scenario,
    name: &str,
    csv: &Path,
    opts: &SuiteOptions,
) -> Result<CaseRun, CaseError> {
    let model = build(s).map_err(|e| failed(name, e))?;
    let sim = match opts.backend {
        None => backend::cpu(&model, opts.threads).map_err(|e| failed(name, e))?,
        Some(make) => make(&model, opts.threads).map_err(|e| failed(name, e))?,
    };
    let writer = TimeSeriesWriter::new(csv, &["time_s", "fx_N", "fy_N", "fz_N"])
        .map_err(|e| OutputError::io(csv, e))?;
    let series = Arc::new(Mutex::new(Series::default()));
    let sink = CaseSink {
        path: csv.to_path_buf(),
        writer,
        series: series.clone(),
    };
    let schedule = Schedule::new(&model, s.run.output_interval, s.run.frame_interval);
    let mut driver = Driver::new(sim, schedule, vec![Box::new(sink)]);
    let started = Instant::now();
    let ending = driver
        .advance(&mut Control::none(), |_| {})
        .map_err(|e| failed(name, e))?;
    if let Ending::Failed(diagnosis) = ending {
        return Err(failed(name, diagnosis));
    }
    let wall_s = started.elapsed().as_secs_f64();
    let sim = driver.finish().map_err(|e| failed(name, e))?;
    // The series come back through the slot shared with the sink (the driver owns its sinks).
    let Series {
        time,
        fx,
        crushing_fx,
    } = std::mem::take(&mut *series.lock().unwrap_or_else(|e| e.into_inner()));
    let crushing = sim.crushing();
    Ok(CaseRun {
        particles: sim.particle_count(),
        bonds: sim.bond_count(),
        broken: sim.broken_total(),
        dt: model.dt,
        steps: model.steps,
        layers: model.layers,
        time,
        fx,
        crushing_fx,
        crushing_pressure: model.crushing.map(|k| k.law.pressure),
        crushed_volume: crushing.volume,
        removed: crushing.removed,
        initial: model.particles.iter().map(|p| p.position).collect(),
        intact: sim.intact_bond_pairs(),
        anchored: model.anchors.iter().map(|a| a.particle).collect(),
        wall_s,
    })
}

/// The force history of a case run.
#[derive(Debug, Default)]
struct Series {
    time: Vec<f64>,
    fx: Vec<f64>,
    crushing_fx: Vec<f64>,
}

/// The one output of a case run: `ice_force.csv` (Fx, Fy, Fz) and the Fx series in memory.
struct CaseSink {
    path: PathBuf,
    writer: TimeSeriesWriter,
    series: Arc<Mutex<Series>>,
}

impl Sink for CaseSink {
    fn name(&self) -> &'static str {
        "case"
    }

    fn row(&mut self, _b: &dyn Backend, r: &Row) -> Result<(), RunError> {
        let f = r.force;
        self.writer
            .write_row(&[r.time, f.x, f.y, f.z])
            .map_err(|source| RunError::Io {
                path: self.path.clone(),
                source,
            })?;
        let mut s = self.series.lock().unwrap_or_else(|e| e.into_inner());
        s.time.push(r.time);
        s.fx.push(f.x);
        s.crushing_fx.push(r.crushing_force.x);
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        // Validation cases are short and never checkpointed.
        Ok(Vec::new())
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        let path = self.path;
        self.writer
            .finish()
            .map_err(|source| RunError::Io { path, source })
    }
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
