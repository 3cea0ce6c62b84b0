//! Deterministic, exactly round-tripping text for `f64`.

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
}
