//! Series tools for the analytic cases: zero crossings, peaks and the logarithmic decrement
//! of a sampled free vibration.

use std::f64::consts::PI;

/// Times [s] of the downward zero crossings of the samples `x` at times `t`, each found by
/// linear interpolation between the two samples that bracket it.
pub fn downward_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = t.len().min(x.len());
    (1..n)
        .filter(|&i| x[i - 1] > 0.0 && x[i] <= 0.0)
        .map(|i| {
            let frac = x[i - 1] / (x[i - 1] - x[i]);
            t[i - 1] + frac * (t[i] - t[i - 1])
        })
        .collect()
}

/// Positive local maxima of `x` as (time [s], value), each refined by the parabola through
/// the sample and its two neighbours (so a peak between samples is not under-read).
pub fn positive_peaks(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    let n = t.len().min(x.len());
    let mut peaks = Vec::new();
    for i in 1..n.saturating_sub(1) {
        let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
        if b > 0.0 && b >= a && b > c {
            // Vertex of the parabola through (−1, a), (0, b), (1, c) in units of the step.
            let curvature = a - 2.0 * b + c;
            let s = if curvature < 0.0 {
                0.5 * (a - c) / curvature
            } else {
                0.0
            };
            let h = 0.5 * (t[i + 1] - t[i - 1]);
            peaks.push((t[i] + s * h, b - 0.25 * (a - c) * s));
        }
    }
    peaks
}

/// Mean frequency [Hz] from successive crossing times [s]: (n − 1)/(t_last − t_first);
/// `None` with fewer than two crossings.
pub fn frequency(crossings: &[f64]) -> Option<f64> {
    match crossings {
        [first, .., last] if last > first => Some((crossings.len() - 1) as f64 / (last - first)),
        _ => None,
    }
}

/// Damping ratio ζ [-] from the logarithmic decrement of successive positive peaks:
/// δ = ln(x₀/xₙ)/n over the n periods between the first and the last peak, and
/// ζ = δ/√(4π² + δ²) (exact for a viscously damped oscillator, whose peaks fall by
/// exp(−ζ·ωₙ·T_d) per damped period T_d = 2π/(ωₙ·√(1 − ζ²))). `None` with fewer than two
/// peaks or a non-positive peak.
pub fn damping_ratio(peaks: &[(f64, f64)]) -> Option<f64> {
    match peaks {
        [(_, first), .., (_, last)] if *first > 0.0 && *last > 0.0 => {
            let delta = (first / last).ln() / (peaks.len() - 1) as f64;
            Some(delta / (4.0 * PI * PI + delta * delta).sqrt())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: crossings, peaks and the logarithmic decrement recover the frequency and
    // damping ratio of a sampled damped cosine to far better than the validation bands.
    use super::*;
    use std::f64::consts::TAU;

    /// x(t) = e^(−ζωₙt)·cos(ω_d·t) sampled every `dt` for `duration`.
    fn damped(fn_: f64, zeta: f64, dt: f64, duration: f64) -> (Vec<f64>, Vec<f64>) {
        let wn = TAU * fn_;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let n = (duration / dt) as usize;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let x = t
            .iter()
            .map(|&t| (-zeta * wn * t).exp() * (wd * t).cos())
            .collect();
        (t, x)
    }

    #[test]
    fn damped_cosine_gives_back_its_frequency_and_damping() {
        for (fn_, zeta) in [(1.0, 0.02), (2.5, 0.05), (0.4, 0.2)] {
            // A coarse step: 40 samples per period.
            let dt = 1.0 / (40.0 * fn_);
            let (t, x) = damped(fn_, zeta, dt, 8.0 / fn_);
            let fd = fn_ * (1.0f64 - zeta * zeta).sqrt();
            let f = frequency(&downward_crossings(&t, &x)).unwrap();
            assert!((f / fd - 1.0).abs() < 1e-4, "f = {f}, expected {fd}");
            let peaks = positive_peaks(&t, &x);
            // One peak per period from t = 0 on (the sample at t = 0 has no left neighbour).
            assert!(peaks.len() >= 7, "{} peaks", peaks.len());
            let z = damping_ratio(&peaks[..]).unwrap();
            assert!((z / zeta - 1.0).abs() < 2e-3, "ζ = {z}, expected {zeta}");
        }
    }

    #[test]
    fn parabolic_refinement_finds_a_peak_between_samples() {
        // A parabola with its vertex at t = 0.03, sampled every 0.1: exact after refinement.
        let t: Vec<f64> = (-10..=10).map(|k| k as f64 * 0.1).collect();
        let x: Vec<f64> = t.iter().map(|&t| 1.0 - (t - 0.03) * (t - 0.03)).collect();
        let peaks = positive_peaks(&t, &x);
        assert_eq!(peaks.len(), 1);
        assert!((peaks[0].0 - 0.03).abs() < 1e-12, "{:?}", peaks[0]);
        assert!((peaks[0].1 - 1.0).abs() < 1e-12, "{:?}", peaks[0]);
    }

    #[test]
    fn crossings_interpolate_linearly_and_too_few_give_none() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let x = [1.0, -3.0, 2.0, 2.0];
        assert_eq!(downward_crossings(&t, &x), vec![0.25]);
        assert_eq!(frequency(&[0.25]), None);
        // Crossings 2 s apart: 0.5 Hz.
        assert_eq!(frequency(&[1.0, 3.0, 5.0]), Some(0.5));
        assert_eq!(damping_ratio(&[(0.0, 1.0)]), None);
        assert_eq!(damping_ratio(&[(0.0, 1.0), (1.0, -0.1)]), None);
        // No decay: ζ = 0.
        assert_eq!(damping_ratio(&[(0.0, 1.0), (1.0, 1.0)]), Some(0.0));
    }
}
