//! `summary.json` and the statistics sink that fills its force figures.

use super::driver::{Row, Sink};
use super::RunError;
use crate::model::backend::{larger_magnitude, Backend};
use serde::{Deserialize, Serialize};

/// How a run ended.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// Every step was run; all files have their final names.
    #[default]
    Finished,
    /// Stopped on request (a signal) after a checkpoint: `icedem run --resume DIR` continues.
    Stopped,
    /// Stopped by an error or an instability; `diagnosis` says which.
    Failed,
}

/// The summary of a run (`summary.json`): written when the run finishes, stops or fails; its
/// `status` says which.
// Field names are the JSON keys, with the unit suffix of the CSV headers (`_N`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Summary {
    /// `finished`, `stopped` (resumable) or `failed`.
    pub status: RunStatus,
    /// How to continue a stopped run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resume: Option<String>,
    /// Why a failed run failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnosis: Option<String>,
    /// Scenario title.
    pub title: String,
    /// The run's id: 16 hex digits, the hash of `scenario.resolved.toml`
    /// ([`crate::output::frame_store::run_id`]); `frames.bin` carries the same id, so a
    /// reader can tell the folder's frame store from another run's (absent only from a
    /// summary made without a frame store).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub run_id: String,
    /// Particles [-].
    pub particles: usize,
    /// Bonds at the start [-].
    pub bonds: usize,
    /// Time step [s].
    pub dt_s: f64,
    /// Automatic time step Tbc/divisor [s].
    pub auto_dt_s: f64,
    /// Steps run [-] (all of them unless stopped or failed).
    pub steps: u64,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Wall time of the stepping, over every session of a resumed run [s].
    pub wall_time_s: f64,
    /// Particle-steps per second [1/s].
    pub particle_steps_per_s: f64,
    /// Worker threads [-].
    pub threads: usize,
    /// What the run stepped on: `CPU, 2 threads` or `GPU: <adapter> (<API>)`.
    pub device: String,
    /// State memory [bytes].
    pub memory_bytes: usize,
    /// State memory per particle, bonds included [bytes].
    pub bytes_per_particle: f64,
    /// Fx of the output row (interval mean) of largest |Fx|, with its sign [N].
    pub peak_fx_N: f64,
    /// The instantaneous Fx of largest magnitude over all steps, with its sign [N].
    pub peak_fx_instant_N: f64,
    /// Mean Fx over the run [N].
    pub mean_fx_N: f64,
    /// Standard deviation of Fx over the output rows [N].
    pub std_fx_N: f64,
    /// Fy of the output row of largest |Fy|, with its sign [N].
    pub peak_fy_N: f64,
    /// Fz of the output row of largest |Fz|, with its sign [N] (on a cone, the downward
    /// load of the ice riding up: negative).
    pub peak_fz_N: f64,
    /// Mean Fz over the run [N].
    pub mean_fz_N: f64,
    /// Bonds broken [-].
    pub broken_bonds: u64,
    /// Bonds broken in tension [-].
    pub broken_tension: u64,
    /// Bonds broken in shear [-].
    pub broken_shear: u64,
    /// Bonds broken in compression [-].
    pub broken_compression: u64,
    /// Bonds ended by crushing at the structure (a particle removed) [-].
    pub broken_crushing: u64,
    /// Sphere volume crushed away at the structure [m³] (absent without the crushing
    /// contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crushed_volume_m3: Option<f64>,
    /// Particles removed by crushing [-] (absent without the crushing contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub removed_particles: Option<u64>,
    /// Mean Fx carried by contacts held at the crushing limit [N] (absent without the
    /// crushing contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_crushing_fx_N: Option<f64>,
    /// Animation frames written [-].
    pub frames: usize,
    /// Modelled ice thickness (layers × layer spacing) [m].
    pub modelled_thickness_m: f64,
    /// The structure's displacement of largest magnitude per direction, with its sign [m]
    /// (0 when fixed).
    pub peak_displacement_m: [f64; 3],
    /// Its acceleration of largest magnitude per direction, with its sign [m/s²].
    pub peak_acceleration_m_s2: [f64; 3],
    /// Largest panel pressure over the output rows [Pa] (absent without panels).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_panel_pressure_Pa: Option<f64>,
    /// Pressure–area curve: (area [m²], peak pressure [Pa]) for 1, 2, 4 … merged panels.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pressure_area: Vec<(f64, f64)>,
}

/// Force statistics over the output rows (those over every step come from the driver's
/// [`crate::model::backend::RunSums`]). Peaks are of magnitude, with their sign
/// ([`larger_magnitude`]).
// The fields keep the types and order they had when the Fy peak was |Fy| and the Fz peak the
// largest value: a checkpoint stores them by position (postcard).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Statistics {
    rows_fx: Vec<f64>,
    /// Fy of largest magnitude so far [N]; 0 before the first row, the smallest magnitude.
    rows_fy_peak: f64,
    rows_fz_peak: Option<f64>,
}

impl Statistics {
    /// A sink with the state of a checkpoint (`None`: a fresh run).
    pub fn sink(saved: Option<&[u8]>) -> Result<Box<dyn Sink>, RunError> {
        Ok(Box::new(match saved {
            Some(b) => super::checkpoint::decode_part::<Statistics>("statistics", b)?,
            None => Statistics::default(),
        }))
    }
}

impl Sink for Statistics {
    fn name(&self) -> &'static str {
        "statistics"
    }

    fn row(&mut self, _b: &dyn Backend, row: &Row) -> Result<(), RunError> {
        self.rows_fx.push(row.force.x);
        self.rows_fy_peak = larger_magnitude(self.rows_fy_peak, row.force.y);
        let z = row.force.z;
        self.rows_fz_peak = Some(self.rows_fz_peak.map_or(z, |m| larger_magnitude(m, z)));
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, RunError> {
        super::checkpoint::encode_part(self)
    }

    fn report(&self, _b: &dyn Backend, s: &mut Summary) {
        let rows = self.rows_fx.len().max(1) as f64;
        let mean_rows = self.rows_fx.iter().sum::<f64>() / rows;
        let var = self
            .rows_fx
            .iter()
            .map(|f| (f - mean_rows).powi(2))
            .sum::<f64>()
            / rows;
        s.peak_fx_N = self
            .rows_fx
            .iter()
            .copied()
            .reduce(larger_magnitude)
            .unwrap_or(f64::NEG_INFINITY);
        s.std_fx_N = var.sqrt();
        s.peak_fy_N = self.rows_fy_peak;
        s.peak_fz_N = self.rows_fz_peak.unwrap_or(f64::NEG_INFINITY);
    }

    fn finish(self: Box<Self>, _b: &dyn Backend) -> Result<(), RunError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    // Rule: a summary peak is the largest magnitude with its sign, for every force component.
    use super::*;
    use crate::engine::Simulation;
    use glam::DVec3;

    #[test]
    fn peaks_are_the_largest_magnitude_with_its_sign() {
        let s = crate::calibrate::default_scenario().unwrap();
        let model = crate::assemble::build(&s).unwrap();
        let sim = Simulation::new(&model, 1).unwrap();
        let mut stats = Statistics::default();
        // Fz as on the level cone: a few newtons up at first, then the ice riding up pulls it
        // down to −65 kN; Fx pushes (+134 kN at most) and dips to −20 kN; Fy swings ±, its
        // largest magnitude negative.
        let rows = [
            DVec3::new(1e3, 500.0, 2.7),
            DVec3::new(134e3, -8.6e3, -40e3),
            DVec3::new(-20e3, 3e3, -65e3),
            DVec3::new(5e3, 0.0, -1e3),
        ];
        for (k, force) in rows.into_iter().enumerate() {
            let row = Row {
                time: k as f64 * 0.1,
                force,
                moment: DVec3::ZERO,
                panel_forces: &[],
                part_forces: &[],
                breaks: &[],
                crushing_force: DVec3::ZERO,
                crushing_contacts: 0.0,
            };
            stats.row(&sim, &row).unwrap();
        }
        let mut summary = Summary::default();
        stats.report(&sim, &mut summary);
        assert_eq!(summary.peak_fz_N, -65e3);
        assert_eq!(summary.peak_fx_N, 134e3);
        assert_eq!(summary.peak_fy_N, -8.6e3);
        // The state a checkpoint keeps decodes to the same peaks.
        let bytes = stats.save().unwrap();
        let back: Statistics = crate::run::checkpoint::decode_part("statistics", &bytes).unwrap();
        let mut again = Summary::default();
        back.report(&sim, &mut again);
        assert_eq!(
            (again.peak_fx_N, again.peak_fy_N, again.peak_fz_N),
            (134e3, -8.6e3, -65e3)
        );
    }
}
