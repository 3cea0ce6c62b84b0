//! Closed-form design-standard ice loads (SPEC §6; formulas in STANDARDS.md), each a pure
//! function of a plain input struct returning every intermediate term.
//!
//! - [`iso_crushing`]: ISO 19906:2010 A.8.2.4.3, global crushing on a vertical structure.
//! - [`korzhavin`]: Korzhavin's formula for vertical structures, as used in IEC 61400-3.
//! - [`croasdale`]: Croasdale & Cammaert (1994) 2D method for sloping structures,
//!   ISO 19906:2010 A.8.2.4.4.
//! - [`ralston`]: Ralston (1977) plastic-limit method for cones, as used in IEC 61400-3.
//!
//! All quantities are SI: lengths [m], stresses [Pa], densities [kg/m³], forces [N]; angles
//! are given in degrees [°] in the inputs.

pub mod croasdale;
pub mod iso_crushing;
pub mod korzhavin;
pub mod ralston;

pub use croasdale::{croasdale, CroasdaleInput};
pub use iso_crushing::{iso_crushing, IsoCrushingInput};
pub use korzhavin::{korzhavin, KorzhavinInput};
pub use ralston::{ralston, RalstonInput};

/// Standard gravity [m/s²].
pub const G: f64 = 9.80665;

/// One named intermediate quantity of a closed-form method.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Short symbol, e.g. `p_G`, unique within a [`Breakdown`].
    pub key: &'static str,
    /// What it is, in words.
    pub description: &'static str,
    /// Its value in `unit`.
    pub value: f64,
    /// SI unit, `-` for dimensionless.
    pub unit: &'static str,
}

/// The result of a method: every intermediate term in order of computation, and the
/// horizontal ice load.
#[derive(Debug, Clone, PartialEq)]
pub struct Breakdown {
    /// Method name, as the CLI subcommand spells it (e.g. `iso-crushing`).
    pub method: &'static str,
    /// Intermediate quantities in order of computation.
    pub terms: Vec<Term>,
    /// Horizontal ice load [N].
    pub total: f64,
}

impl Breakdown {
    pub(crate) fn new(method: &'static str) -> Self {
        Breakdown {
            method,
            terms: Vec::new(),
            total: 0.0,
        }
    }

    /// Record a term and hand its value back, so formulas read in order.
    pub(crate) fn push(
        &mut self,
        key: &'static str,
        description: &'static str,
        value: f64,
        unit: &'static str,
    ) -> f64 {
        debug_assert!(self.term(key).is_none(), "duplicate term key {key}");
        self.terms.push(Term {
            key,
            description,
            value,
            unit,
        });
        value
    }

    /// The value of the term named `key`, if present.
    pub fn term(&self, key: &str) -> Option<f64> {
        self.terms.iter().find(|t| t.key == key).map(|t| t.value)
    }

    /// The breakdown, or an error when a term or the total is not finite: inputs that are
    /// each valid can still overflow or underflow a formula (a thickness of 1e-308 m makes
    /// 0·∞). The error names the input of most extreme magnitude among `inputs` (flag and
    /// value) and lists the others.
    pub(crate) fn checked(self, inputs: &[(&'static str, f64)]) -> Result<Self, StandardError> {
        let bad = self
            .terms
            .iter()
            .find(|t| !t.value.is_finite())
            .map(|t| {
                format!(
                    "term {} ({}) = {} {}",
                    t.key, t.description, t.value, t.unit
                )
            })
            .or_else(|| (!self.total.is_finite()).then(|| format!("the total = {} N", self.total)));
        let Some(bad) = bad else {
            return Ok(self);
        };
        // Distance from 1 in decades; a zero is harmless and counts as 1.
        let decades = |v: f64| if v == 0.0 { 0.0 } else { v.abs().log10().abs() };
        let worst = inputs
            .iter()
            .copied()
            .max_by(|a, b| decades(a.1).total_cmp(&decades(b.1)))
            .unwrap_or(("the inputs", f64::NAN));
        let all: Vec<String> = inputs
            .iter()
            .map(|(f, v)| format!("{f} {}", short(*v)))
            .collect();
        Err(err(
            worst.0,
            format!(
                "{} gives {bad}, which is not finite: the inputs ({}) overflow or underflow the \
                 formula; give values of physical size",
                short(worst.1),
                all.join(" ")
            ),
        ))
    }

    /// `{"method": …, "terms": {key: value, …}, "total_N": …}`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut terms = serde_json::Map::new();
        for t in &self.terms {
            terms.insert(t.key.to_string(), serde_json::json!(t.value));
        }
        serde_json::json!({
            "method": self.method,
            "terms": serde_json::Value::Object(terms),
            "total_N": self.total,
        })
    }
}

/// An input a method cannot use; `flag` is the CLI flag (e.g. `--h`) that carries it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{flag}: {message}")]
pub struct StandardError {
    /// The CLI flag (or flags, `--alpha-deg/--mu`) at fault.
    pub flag: &'static str,
    /// What is wrong, with the value.
    pub message: String,
}

/// A number as written on a command line: exponent form when very large or small.
fn short(v: f64) -> String {
    if v != 0.0 && v.is_finite() && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

pub(crate) fn err(flag: &'static str, message: impl Into<String>) -> StandardError {
    StandardError {
        flag,
        message: message.into(),
    }
}

/// `v` must be finite and > 0.
pub(crate) fn positive(flag: &'static str, v: f64) -> Result<f64, StandardError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(err(flag, format!("must be a positive number, got {v}")))
    }
}

/// `v` must be finite and ≥ 0.
pub(crate) fn non_negative(flag: &'static str, v: f64) -> Result<f64, StandardError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(err(flag, format!("must be a non-negative number, got {v}")))
    }
}

/// An angle in degrees strictly inside (0°, 90°), returned in radians.
pub(crate) fn acute_angle(flag: &'static str, deg: f64) -> Result<f64, StandardError> {
    if deg.is_finite() && deg > 0.0 && deg < 90.0 {
        Ok(deg.to_radians())
    } else {
        Err(err(
            flag,
            format!("must be an angle strictly between 0° and 90°, got {deg}°"),
        ))
    }
}

/// A denominator that must be > 0 (a method outside its range of validity otherwise).
pub(crate) fn positive_denominator(
    flag: &'static str,
    what: &str,
    v: f64,
) -> Result<f64, StandardError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(err(
            flag,
            format!("{what} = {v} must be > 0; the method does not apply"),
        ))
    }
}

/// Arithmetic–geometric mean of K(m) and E(m): returns (K, E) for parameter 0 ≤ m < 1.
fn agm_elliptic(m: f64) -> (f64, f64) {
    debug_assert!(
        (0.0..1.0).contains(&m),
        "elliptic parameter m = {m} outside [0, 1)"
    );
    let mut a = 1.0_f64;
    let mut b = (1.0 - m).sqrt();
    // E = K·(1 − Σ 2^(n−1)·c_n²), c_0² = m.
    let mut sum = 0.5 * m;
    let mut pow = 0.5_f64;
    for _ in 0..64 {
        let c = 0.5 * (a - b);
        let a_next = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = a_next;
        pow *= 2.0;
        sum += pow * c * c;
        if c.abs() <= 1e-16 * a {
            break;
        }
    }
    let k = std::f64::consts::FRAC_PI_2 / a;
    (k, k * (1.0 - sum))
}

/// Complete elliptic integral of the first kind K(m) = ∫₀^{π/2} dθ / √(1 − m sin²θ), with
/// parameter m = k² in [0, 1), by the arithmetic–geometric mean (relative error ~1e-16).
pub fn elliptic_k(m: f64) -> f64 {
    agm_elliptic(m).0
}

/// Complete elliptic integral of the second kind E(m) = ∫₀^{π/2} √(1 − m sin²θ) dθ, with
/// parameter m = k² in [0, 1), by the arithmetic–geometric mean.
pub fn elliptic_e(m: f64) -> f64 {
    agm_elliptic(m).1
}

/// Test helper shared by the methods' tests: `a` equals the hand value `b` to 1e-12 relative.
#[cfg(test)]
pub(crate) fn assert_close(a: f64, b: f64) {
    assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
}

#[cfg(test)]
// Hand-computed values are written with all the digits the computation gave.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: f64, b: f64, rel: f64) {
        assert!((a - b).abs() <= rel * b.abs().max(1e-300), "{a} vs {b}");
    }

    #[test]
    fn elliptic_known_values() {
        close(elliptic_k(0.0), FRAC_PI_2, 1e-15);
        close(elliptic_e(0.0), FRAC_PI_2, 1e-15);
        close(elliptic_k(0.5), 1.8540746773013719, 1e-15);
        close(elliptic_e(0.5), 1.3506438810476755, 1e-15);
        // m = sin²(80°): K = 3.1533852519804…, E = 1.0401143957…  (A&S table 17.5, α = 80°)
        let m = 80f64.to_radians().sin().powi(2);
        close(elliptic_k(m), 3.153385251887839, 1e-12);
        close(elliptic_e(m), 1.040114395706011, 1e-12);
    }

    #[test]
    fn json_shape() {
        let mut b = Breakdown::new("demo");
        b.push("a", "first", 1.5, "m");
        b.push("b_c", "second", -2.0, "-");
        b.total = 3.0e6;
        let j = b.to_json();
        assert_eq!(j["method"], "demo");
        assert_eq!(j["terms"]["a"], 1.5);
        assert_eq!(j["terms"]["b_c"], -2.0);
        assert_eq!(j["terms"].as_object().map(|o| o.len()), Some(2));
        assert_eq!(j["total_N"], 3.0e6);
        assert_eq!(j.as_object().map(|o| o.len()), Some(3));
        assert_eq!(b.term("a"), Some(1.5));
        assert_eq!(b.term("zz"), None);
    }

    #[test]
    fn validators_name_the_flag() {
        assert_eq!(positive("--h", 0.0).unwrap_err().flag, "--h");
        assert!(positive("--h", f64::NAN).is_err());
        assert!(non_negative("--mu", -0.1).is_err());
        assert!(non_negative("--mu", 0.0).is_ok());
        assert!(acute_angle("--alpha-deg", 90.0).is_err());
        assert!(acute_angle("--alpha-deg", 0.0).is_err());
        close(
            acute_angle("--alpha-deg", 45.0).unwrap(),
            std::f64::consts::FRAC_PI_4,
            1e-15,
        );
        let e = positive("--h", -1.0).unwrap_err();
        assert!(e.to_string().starts_with("--h: "), "{e}");
    }
}
