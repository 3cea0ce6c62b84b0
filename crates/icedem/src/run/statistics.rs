//! The force statistics of a run over its output rows: the sink that gives the summary its
//! peaks, mean and standard deviation of the ice force.

use super::codec::{decode_part, encode_part};
use super::sink::{Row, Sink};
use super::summary::Summary;
use super::RunError;
use crate::model::backend::{larger_magnitude, Backend};
use serde::{Deserialize, Serialize};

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
            Some(b) => decode_part::<Statistics>("statistics", b)?,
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
        encode_part(self)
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
        let back: Statistics = decode_part("statistics", &bytes).unwrap();
        let mut again = Summary::default();
        back.report(&sim, &mut again);
        assert_eq!(
            (again.peak_fx_N, again.peak_fy_N, again.peak_fz_N),
            (134e3, -8.6e3, -65e3)
        );
    }
}
