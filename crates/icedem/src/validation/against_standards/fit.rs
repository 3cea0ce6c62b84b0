//! Power-law fit F = C·h^a·(D/h)^b by least squares on ln F, so the DEM loads of the cylinder
//! sweep and the standards' own values at the same (h, D) are compared exponent by exponent.

/// A fitted power law F = C·h^a·(D/h)^b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PowerLaw {
    /// Prefactor C [N] (h in m).
    pub c: f64,
    /// Exponent of the thickness h [-].
    pub a: f64,
    /// Exponent of the aspect ratio D/h [-].
    pub b: f64,
}

/// Least-squares fit of ln F = ln C + a·ln h + b·ln(D/h) over the points `(h [m], D [m],
/// F [N])`. `None` when the points do not determine the three parameters (fewer than three,
/// a non-positive value, or h and D/h not varying independently).
pub(crate) fn power_law_fit(points: &[(f64, f64, f64)]) -> Option<PowerLaw> {
    if points.len() < 3 {
        return None;
    }
    // Normal equations AᵀA·p = Aᵀy with rows [1, ln h, ln(D/h)], y = ln F. The columns are
    // centred first so the 2×2 system for (a, b) is well conditioned.
    let mut rows = Vec::with_capacity(points.len());
    for &(h, d, f) in points {
        if !(h > 0.0 && d > 0.0 && f > 0.0 && h.is_finite() && d.is_finite() && f.is_finite()) {
            return None;
        }
        rows.push(((h).ln(), (d / h).ln(), f.ln()));
    }
    let n = rows.len() as f64;
    let (mx, mz, my) = rows.iter().fold((0.0, 0.0, 0.0), |acc, r| {
        (acc.0 + r.0 / n, acc.1 + r.1 / n, acc.2 + r.2 / n)
    });
    let (mut sxx, mut sxz, mut szz, mut sxy, mut szy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, z, y) in &rows {
        let (x, z, y) = (x - mx, z - mz, y - my);
        sxx += x * x;
        sxz += x * z;
        szz += z * z;
        sxy += x * y;
        szy += z * y;
    }
    let det = sxx * szz - sxz * sxz;
    // Relative to the spread of the data: h and D/h must not be (nearly) collinear.
    if det.is_nan() || det.abs() <= 1e-12 * (sxx * szz).max(f64::MIN_POSITIVE) {
        return None;
    }
    let a = (sxy * szz - szy * sxz) / det;
    let b = (szy * sxx - sxy * sxz) / det;
    let c = (my - a * mx - b * mz).exp();
    Some(PowerLaw { c, a, b })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3 × 3 grid of the full sweep.
    fn grid() -> Vec<(f64, f64)> {
        let mut g = Vec::new();
        for h in [0.2, 0.3, 0.4] {
            for d in [0.5, 1.0, 1.5] {
                g.push((h, d));
            }
        }
        g
    }

    #[test]
    fn recovers_known_exponents_exactly() {
        for (c, a, b) in [(2.0e6, 1.5, 0.84), (3.3e5, 2.0, 0.6), (1.0, -0.3, 1.7)] {
            let pts: Vec<_> = grid()
                .into_iter()
                .map(|(h, d)| (h, d, c * h.powf(a) * (d / h).powf(b)))
                .collect();
            let fit = power_law_fit(&pts).expect("fit");
            assert!((fit.a - a).abs() < 1e-10, "a {} vs {a}", fit.a);
            assert!((fit.b - b).abs() < 1e-10, "b {} vs {b}", fit.b);
            assert!((fit.c / c - 1.0).abs() < 1e-10, "C {} vs {c}", fit.c);
        }
    }

    #[test]
    fn least_squares_with_scatter() {
        // ±5 % multiplicative scatter: the fit stays near the exponents of the law beneath.
        let pts: Vec<_> = grid()
            .into_iter()
            .enumerate()
            .map(|(k, (h, d))| {
                let s = if k % 2 == 0 { 1.05 } else { 0.95 };
                (h, d, s * 1e6 * h.powf(1.5) * (d / h).powf(0.8))
            })
            .collect();
        let fit = power_law_fit(&pts).expect("fit");
        assert!(
            (fit.a - 1.5).abs() < 0.1 && (fit.b - 0.8).abs() < 0.1,
            "{fit:?}"
        );
    }

    #[test]
    fn refuses_undetermined_data() {
        assert_eq!(power_law_fit(&[(0.1, 1.0, 1.0), (0.2, 1.0, 2.0)]), None);
        // D/h constant: ln(D/h) does not vary.
        let same_ratio: Vec<_> = [0.1, 0.2, 0.3]
            .iter()
            .map(|&h| (h, 4.0 * h, h * h))
            .collect();
        assert_eq!(power_law_fit(&same_ratio), None);
        assert_eq!(
            power_law_fit(&[(0.1, 1.0, 1.0), (0.2, 1.0, -2.0), (0.3, 2.0, 3.0)]),
            None
        );
    }
}
