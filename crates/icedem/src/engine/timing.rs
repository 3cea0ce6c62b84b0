//! The wall-time estimate of a run from a timed sample of its own steps, shared by
//! `icedem check` and the scenario window so that the two print one figure.
//!
//! Why not a handful of steps from t = 0: the first steps build the neighbour lists and grow
//! the contact arrays (a run pays that once), and a sample of milliseconds on a busy machine
//! is mostly scheduler noise; the estimates of 20 steps differed threefold between two
//! callers. So the sample starts after warm-up steps, lasts about a second, and is repeated
//! to say how far its repetitions spread.

use crate::model::backend::Backend;
use std::time::Instant;

/// Steps taken before timing, untimed [-]: the first step builds the neighbour lists and the
/// contact arrays grow over the next few.
pub const WARMUP_STEPS: u64 = 5;

/// Repetitions of the timed sample [-].
pub const SAMPLES: usize = 5;

/// Wall time the timed samples take together, about [s].
pub const BUDGET_S: f64 = 1.0;

/// A timed sample of steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTiming {
    /// Mean wall time per step over the samples [s].
    pub per_step_s: f64,
    /// Relative standard deviation of the per-step times of the samples [-].
    pub spread: f64,
    /// Steps in each sample [-].
    pub steps_per_sample: u64,
    /// Samples taken [-].
    pub samples: usize,
    /// Particles of the model [-].
    pub particles: usize,
}

impl StepTiming {
    /// Particle-steps per second [1/s].
    pub fn rate(&self) -> f64 {
        self.particles as f64 / self.per_step_s.max(1e-12)
    }

    /// The estimate for `steps` steps: "2.7 min ± 10 %".
    pub fn estimate(&self, steps: u64) -> String {
        format!(
            "{} ± {:.0} %",
            human(self.per_step_s * steps as f64),
            100.0 * self.spread
        )
    }

    /// How it was measured: "5 samples of 40 steps after 5 warm-up steps".
    pub fn method(&self) -> String {
        format!(
            "{} samples of {} steps after {WARMUP_STEPS} warm-up steps",
            self.samples, self.steps_per_sample
        )
    }
}

/// Times `sim`: [`WARMUP_STEPS`] untimed, then [`SAMPLES`] samples of as many steps as fill
/// [`BUDGET_S`] together (at least one step each). The model advances by all these steps.
pub fn time_steps(sim: &mut dyn Backend) -> StepTiming {
    sim.advance_plain(WARMUP_STEPS);
    // One step gauges the sample's length.
    let t0 = Instant::now();
    sim.advance_plain(1);
    let one = t0.elapsed().as_secs_f64().max(1e-9);
    let steps = ((BUDGET_S / SAMPLES as f64 / one) as u64).clamp(1, 100_000);
    let times: Vec<f64> = (0..SAMPLES)
        .map(|_| {
            let t0 = Instant::now();
            sim.advance_plain(steps);
            t0.elapsed().as_secs_f64() / steps as f64
        })
        .collect();
    let (mean, sd) = mean_sd(&times);
    StepTiming {
        per_step_s: mean,
        spread: if mean > 0.0 { sd / mean } else { 0.0 },
        steps_per_sample: steps,
        samples: SAMPLES,
        particles: sim.particle_count(),
    }
}

/// Mean and sample standard deviation (n − 1) of `v`.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n.max(1.0);
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

/// A duration in words: `42 s`, `7.5 min`, `3.2 h`.
pub fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    // Rule: the estimate scales the mean step time by the step count and states the spread.
    use super::*;

    #[test]
    fn the_estimate_says_the_time_and_its_spread() {
        let t = StepTiming {
            per_step_s: 1e-3,
            spread: 0.1,
            steps_per_sample: 200,
            samples: 5,
            particles: 1000,
        };
        assert_eq!(t.estimate(720_000), "12.0 min ± 10 %");
        assert_eq!(t.estimate(30_000), "30 s ± 10 %");
        assert!((t.rate() - 1e6).abs() < 1e-6);
        assert_eq!(mean_sd(&[1.0, 3.0]), (2.0, 2f64.sqrt()));
    }
}
