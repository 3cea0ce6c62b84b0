//! The flexural failure peaks of a load history on a cone, and their period: what the cone
//! case counts and the breaking-length analysis reads (a file of its own, beneath both, so
//! that neither imports the other for it).

/// Load peaks closer than this much drift, in ice thicknesses, are one failure event [h]:
/// a flexural failure cannot recur before the ice has moved on by about its thickness, while
/// the impacts of the broken pieces of one failure come within a few ms of each other.
pub(crate) const MIN_GAP_H: f64 = 1.0;
/// Peaks count as flexural failures above this fraction of the largest load [-].
pub(crate) const PEAK_THRESHOLD: f64 = 0.25;
/// ... and when the load drops below this fraction of the smaller neighbouring peak [-].
pub(crate) const PEAK_DROP: f64 = 0.5;

/// Failure peaks of a load history `f` sampled at `time`: interior local maxima of at least
/// `threshold`, two consecutive ones counting apart only when the load drops below
/// `drop`·(the smaller of the two) between them and they are at least `min_gap` apart in
/// time; maxima not so separated are one failure event, kept at its largest. Returns their
/// indices in time order.
pub(crate) fn failure_peaks(
    time: &[f64],
    f: &[f64],
    threshold: f64,
    drop: f64,
    min_gap: f64,
) -> Vec<usize> {
    let n = f.len().min(time.len());
    let mut peaks: Vec<usize> = Vec::new();
    for i in 1..n.saturating_sub(1) {
        // A plateau counts once, at its first sample.
        if !(f[i] >= threshold && f[i] > f[i - 1] && f[i] >= f[i + 1]) {
            continue;
        }
        match peaks.last().copied() {
            None => peaks.push(i),
            Some(p) => {
                let valley = f[p..=i].iter().cloned().fold(f64::INFINITY, f64::min);
                if valley < drop * f[p].min(f[i]) && time[i] - time[p] >= min_gap {
                    peaks.push(i);
                } else if f[i] > f[p] {
                    *peaks.last_mut().expect("non-empty") = i;
                }
            }
        }
    }
    peaks
}

/// Mean period between successive peaks [s] (`None` with fewer than two).
pub(crate) fn mean_period(time: &[f64], peaks: &[usize]) -> Option<f64> {
    match (peaks.first(), peaks.last()) {
        (Some(&a), Some(&b)) if peaks.len() >= 2 => {
            Some((time[b] - time[a]) / (peaks.len() - 1) as f64)
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sawtooth_period() {
        // A sawtooth of period 0.4 s sampled every 5 ms: linear rise 0 → 1 over 0.36 s, drop
        // to 0 over 0.04 s; small ripple on the rise must not add peaks.
        let dt = 0.005;
        let period = 0.4;
        let time: Vec<f64> = (0..800).map(|k| (k + 1) as f64 * dt).collect();
        let f: Vec<f64> = (0..800)
            .map(|k| {
                let phase = (k % 80) as f64; // 80 samples a period
                let base = if phase < 72.0 {
                    phase / 72.0
                } else {
                    1.0 - (phase - 72.0) / 8.0
                };
                base + 0.02 * ((k % 4) as f64 - 1.5).signum()
            })
            .collect();
        let peaks = failure_peaks(&time, &f, 0.3, 0.5, 0.0);
        assert_eq!(peaks.len(), 10, "{peaks:?}");
        // Peaks at the top of each tooth (sample 71 or 72 of the period, ripple included).
        for (j, &p) in peaks.iter().enumerate() {
            assert!(p / 80 == j && (70..=72).contains(&(p % 80)), "{j}: {p}");
        }
        let t = mean_period(&time, &peaks).unwrap();
        // Every tooth peaks at the same phase, so the period is exact.
        assert!((t - period).abs() < 1e-9, "{t}");
    }

    #[test]
    fn exact_period_when_the_tops_are_sampled() {
        // Triangle peaks at exactly every 7th sample.
        let f: Vec<f64> = (0..50)
            .map(|k| match k % 7 {
                3 => 5.0,
                2 | 4 => 2.0,
                _ => 0.5,
            })
            .collect();
        let time: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
        let peaks = failure_peaks(&time, &f, 1.0, 0.5, 0.0);
        assert_eq!(peaks, vec![3, 10, 17, 24, 31, 38, 45]);
        assert!((mean_period(&time, &peaks).unwrap() - 0.07).abs() < 1e-12);
        // Without deep enough drops (valleys at 0.5 of 5 but drop factor 0.05) they merge.
        assert_eq!(failure_peaks(&time, &f, 1.0, 0.05, 0.0).len(), 1);
        // Peaks closer than the minimum gap are one event: every other tooth counts.
        let far = failure_peaks(&time, &f, 1.0, 0.5, 0.1);
        assert_eq!(far, vec![3, 17, 31, 45]);
        assert!((mean_period(&time, &far).unwrap() - 0.14).abs() < 1e-12);
        assert_eq!(mean_period(&time, &[3]), None);
    }
}
