//! Numbers as text: deterministic, exactly round-tripping `f64` for files, tick labels that
//! follow their axis step for plots, and counts with their noun in the right number.

use std::fmt::Write as _;

/// Formats `x` with the shortest digits that parse back to the same bits.
///
/// Plain decimal (`0.25`, `-1500`, `-0`) for magnitudes in [1e-4, 1e15), where it is short and
/// readable; otherwise exponent form (`1.5e-7`, `2e20`), because Rust's plain `Display` would
/// spell out hundreds of zeros. Both forms are Rust's shortest round-trip digits, so the text
/// depends only on the bits. Non-finite values are `NaN`, `inf`, `-inf`, which Rust, Python and
/// most CSV readers parse.
pub fn format_f64(x: f64) -> String {
    let mut s = String::with_capacity(24);
    push_f64(&mut s, x);
    s
}

/// Appends [`format_f64`]`(x)` to `out` without allocating.
pub(crate) fn push_f64(out: &mut String, x: f64) {
    let a = x.abs();
    // Writing into a String cannot fail; the result is ignored rather than unwrapped.
    let _ = if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

/// The decimals a tick `step` needs to tell its ticks apart: 0 for 50 or 2, 1 for 0.5, 2 for
/// 0.25; at most 15 (and 0 for a step that is not positive and finite).
pub(crate) fn step_decimals(step: f64) -> usize {
    if !(step.is_finite() && step > 0.0) {
        return 0;
    }
    // A step of plotters' is 1, 2 or 5 × 10^k but carries rounding (0.30000000000000004):
    // the first scale that makes it whole within 1e-6 of a unit is taken.
    (0..=15)
        .find(|&d| {
            let s = step * 10f64.powi(d as i32);
            (s - s.round()).abs() <= 1e-6 * s.max(1.0)
        })
        .unwrap_or(15)
}

/// The label of tick value `v` on an axis whose ticks are `step` apart: as many decimals as
/// the step needs, no more (`150`, not `150.0`; `0.25`; `1.5`), so the labels of one axis share
/// their format. Past 10⁶, or for steps under 10⁻⁴, exponent form with the mantissa digits
/// the step needs (`1.5e8`). A tick that rounds to zero reads `0`, never `-0`.
pub fn tick_label(v: f64, step: f64) -> String {
    if !v.is_finite() {
        return format_f64(v);
    }
    let big = v.abs().max(step.abs());
    if big >= 1e6 || (step > 0.0 && step < 1e-4) {
        if v == 0.0 {
            return "0".into();
        }
        let e = big.log10().floor();
        let digits = step_decimals(step / 10f64.powf(e));
        return format!("{v:.digits$e}");
    }
    let d = step_decimals(step);
    let s = format!("{v:.d$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        return s[1..].to_string();
    }
    s
}

/// `x` to `digits` significant digits (at least 1), in the short form of [`format_f64`]:
/// `0.599974` for 0.5999737424239343 and 6 digits, `0.6` for 0.6 (no trailing zeros).
pub fn significant(x: f64, digits: usize) -> String {
    let prec = digits.max(1) - 1;
    // Rounded through decimal text, the value's shortest digits are the rounded ones.
    format_f64(format!("{x:.prec$e}").parse().unwrap_or(x))
}

/// `n` with its noun in the right number: `1 thread`, `2 threads`, `0 bodies`.
pub fn counted(n: u64, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    // Rule: formatted numbers parse back to the identical bits, in a short form.
    use super::*;

    #[test]
    fn round_trips_bit_for_bit() {
        let values = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            0.1,
            1.0 / 3.0,
            1e-4,
            9.999e-5,
            1e15,
            999_999_999_999_999.9,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
            123456.789e10,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for x in values {
            let s = format_f64(x);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x:?} -> {s}");
        }
        assert!(format_f64(f64::NAN).parse::<f64>().unwrap().is_nan());
    }

    #[test]
    fn short_forms() {
        assert_eq!(format_f64(0.25), "0.25");
        assert_eq!(format_f64(-1500.0), "-1500");
        assert_eq!(format_f64(-0.0), "-0");
        assert_eq!(format_f64(1.5e-7), "1.5e-7");
        assert_eq!(format_f64(2e20), "2e20");
        assert!(format_f64(f64::MAX).len() < 30);
        assert!(format_f64(5e-324).len() < 30);
    }

    #[test]
    fn tick_labels_follow_the_step() {
        // Whole steps: no decimals ("150", not "150.0"); fractional ones: as many as they need.
        assert_eq!(tick_label(150.0, 50.0), "150");
        assert_eq!(tick_label(600.0, 200.0), "600");
        assert_eq!(tick_label(0.0, 1.0), "0");
        assert_eq!(tick_label(2.0, 1.0), "2");
        assert_eq!(tick_label(1.0, 0.5), "1.0");
        assert_eq!(tick_label(1.5, 0.5), "1.5");
        assert_eq!(tick_label(0.75, 0.25), "0.75");
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
        assert_eq!(tick_label(-1e-17, 0.2), "0.0");
        assert_eq!(tick_label(-20.0, 20.0), "-20");
        // Large and tiny: exponent form, the mantissa to the step.
        assert_eq!(tick_label(1.5e8, 5e7), "1.5e8");
        assert_eq!(tick_label(2e-5, 1e-5), "2e-5");
        assert_eq!(tick_label(0.0, 1e-5), "0");
        assert_eq!(step_decimals(f64::NAN), 0);
        assert_eq!(step_decimals(0.0), 0);
    }

    #[test]
    fn significant_digits() {
        assert_eq!(significant(0.5999737424239343, 6), "0.599974");
        assert_eq!(significant(0.6, 6), "0.6");
        assert_eq!(significant(1234567.0, 3), "1230000");
        assert_eq!(significant(-2.5e-7, 6), "-2.5e-7");
        assert_eq!(significant(0.0, 6), "0");
    }

    #[test]
    fn counts_take_the_noun_in_their_number() {
        assert_eq!(counted(1, "thread", "threads"), "1 thread");
        assert_eq!(counted(2, "thread", "threads"), "2 threads");
        assert_eq!(counted(0, "body", "bodies"), "0 bodies");
        assert_eq!(counted(1, "body", "bodies"), "1 body");
    }
}
