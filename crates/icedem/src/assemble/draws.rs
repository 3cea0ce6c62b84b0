//! Draws from a distribution truncated to an interval, by resampling: what the floe and
//! brash field generators draw their sizes and thicknesses with. Resampling, not clamping,
//! so that no probability piles up at the limits.
//!
//! The floe fields draw their normals by Box–Muller ([`BoxMuller`]), the brash fields by
//! `rand_distr::Normal`. Both stay as they are: `rand_distr::Normal` is a ziggurat, which
//! consumes the `Pcg64` stream differently and gives other numbers, so drawing floes with it
//! would change every generated floe field and the golden digests of their runs.

use rand::Rng;
use rand_distr::Distribution;

/// Normal(mean, std²) drawn by Box–Muller: two uniforms a draw, the cosine one of the pair
/// kept, the sine one dropped (the stream stays simple). What the floe fields draw with;
/// kept rather than `rand_distr::Normal` (a ziggurat: other numbers from the same stream)
/// because the floe fields it draws, and the golden digests of their runs, must not change.
#[derive(Debug, Clone, Copy)]
pub struct BoxMuller {
    /// Mean [unit of the quantity].
    pub mean: f64,
    /// Standard deviation [unit of the quantity].
    pub std: f64,
}

impl Distribution<f64> for BoxMuller {
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let u1 = 1.0 - rng.random::<f64>(); // (0, 1]: ln is finite
        let u2 = rng.random::<f64>();
        self.mean + self.std * ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos())
    }
}

/// Draws of a truncated distribution before giving up [-].
pub const MAX_RESAMPLES: usize = 10_000;

/// A draw of `dist` within `lo..=hi`, drawn again until it lies there; `None` when
/// [`MAX_RESAMPLES`] draws all fall outside (or are NaN).
pub fn truncated<R: Rng + ?Sized>(
    rng: &mut R,
    dist: &impl Distribution<f64>,
    lo: f64,
    hi: f64,
) -> Option<f64> {
    for _ in 0..MAX_RESAMPLES {
        let x = dist.sample(rng);
        if x >= lo && x <= hi {
            return Some(x);
        }
    }
    None
}
