//! Ralston (1977) plastic-limit ice load on a cone, as used in IEC 61400-3.
//!
//! g_r = (sin α + α/cos α)/(2μα cos α + ½π sin²α), G = ρi g D²/(4 σf h),
//! x = 1 + 1/√(3G + Y/2), Y = 2.711 (Tresca);
//! H_B = (σf h²/3) tan α/(1 − g_r μ) [G (x−1)(x+2) + (1 + Y x ln x)/(x−1)],
//! W = ρi g hR (D² − D_T²)/(4 cos α), f = μ K(α) cos α + sin α,
//! H_R = W [tan α + μ (E(α) − f g_r cos α)]/(1 − g_r μ), H = H_B + H_R;
//! K, E complete elliptic integrals with parameter m = sin²α.

use super::{acute_angle, elliptic_e, elliptic_k, err, non_negative, positive};
use super::{positive_denominator, Breakdown, StandardError};
use std::f64::consts::PI;

/// Yield criterion constant Y for the Tresca criterion (Ralston 1977).
pub const Y_TRESCA: f64 = 2.711;

/// Inputs of Ralston's formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RalstonInput {
    /// Ice thickness h [m] (`--h`).
    pub h: f64,
    /// Cone diameter at the waterline D [m] (`--d`).
    pub d: f64,
    /// Cone top diameter D_T [m] (`--d-top`), in [0, D).
    pub d_top: f64,
    /// Flexural strength σf [Pa] (`--sigma-f`).
    pub sigma_f: f64,
    /// Ice density ρi [kg/m³] (`--rho-i`).
    pub rho_i: f64,
    /// Cone angle α from horizontal [°] (`--alpha-deg`), in (0°, 90°).
    pub alpha_deg: f64,
    /// Ice–structure friction μ [-] (`--mu`).
    pub mu: f64,
    /// Ride-up ice thickness hR [m] (`--h-ride`).
    pub h_ride: f64,
    /// Gravity g [m/s²] (`--g`, default [`super::G`]).
    pub g: f64,
}

/// Horizontal cone load by Ralston (1977). Terms: `g_r`, `Y`, `G`, `x`, `H_B`, `W`, `K`, `E`,
/// `f`, `H_R`; total H = H_B + H_R [N].
pub fn ralston(input: &RalstonInput) -> Result<Breakdown, StandardError> {
    let h = positive("--h", input.h)?;
    let d = positive("--d", input.d)?;
    let d_top = non_negative("--d-top", input.d_top)?;
    if d_top >= d {
        return Err(err(
            "--d-top",
            format!("cone top diameter {d_top} m must be below the waterline diameter {d} m"),
        ));
    }
    let sigma_f = positive("--sigma-f", input.sigma_f)?;
    let rho_i = positive("--rho-i", input.rho_i)?;
    let alpha = acute_angle("--alpha-deg", input.alpha_deg)?;
    let mu = non_negative("--mu", input.mu)?;
    let h_ride = non_negative("--h-ride", input.h_ride)?;
    let g = positive("--g", input.g)?;
    let (sa, ca, ta) = (alpha.sin(), alpha.cos(), alpha.tan());

    let mut b = Breakdown::new("ralston");
    let g_r = b.push(
        "g_r",
        "(sin a + a / cos a) / (2 mu a cos a + pi sin^2 a / 2), a in radians",
        (sa + alpha / ca) / (2.0 * mu * alpha * ca + 0.5 * PI * sa * sa),
        "-",
    );
    let denom = positive_denominator("--mu", "1 − g_r·μ", 1.0 - g_r * mu)?;
    let y = b.push("Y", "yield constant (Tresca)", Y_TRESCA, "-");
    let gg = b.push(
        "G",
        "rho_i g D^2 / (4 sigma_f h)",
        rho_i * g * d * d / (4.0 * sigma_f * h),
        "-",
    );
    let x = b.push(
        "x",
        "1 + 1 / sqrt(3G + Y/2)",
        1.0 + 1.0 / (3.0 * gg + 0.5 * y).sqrt(),
        "-",
    );
    let h_b = b.push(
        "H_B",
        "breaking: (sigma_f h^2/3) tan a/(1 - g_r mu) [G(x-1)(x+2) + (1 + Y x ln x)/(x-1)]",
        sigma_f * h * h / 3.0 * ta / denom
            * (gg * (x - 1.0) * (x + 2.0) + (1.0 + y * x * x.ln()) / (x - 1.0)),
        "N",
    );
    let w = b.push(
        "W",
        "weight of ride-up ice: rho_i g hR (D^2 - D_T^2) / (4 cos a)",
        rho_i * g * h_ride * (d * d - d_top * d_top) / (4.0 * ca),
        "N",
    );
    let m = sa * sa;
    let k = b.push(
        "K",
        "complete elliptic integral of the first kind, m = sin^2 a",
        elliptic_k(m),
        "-",
    );
    let e = b.push(
        "E",
        "complete elliptic integral of the second kind, m = sin^2 a",
        elliptic_e(m),
        "-",
    );
    let f = b.push("f", "mu K cos a + sin a", mu * k * ca + sa, "-");
    let h_r = b.push(
        "H_R",
        "ride-up: W [tan a + mu (E - f g_r cos a)] / (1 - g_r mu)",
        w * (ta + mu * (e - f * g_r * ca)) / denom,
        "N",
    );
    b.total = h_b + h_r;
    b.checked(&[
        ("--h", input.h),
        ("--d", input.d),
        ("--d-top", input.d_top),
        ("--sigma-f", input.sigma_f),
        ("--rho-i", input.rho_i),
        ("--alpha-deg", input.alpha_deg),
        ("--mu", input.mu),
        ("--h-ride", input.h_ride),
        ("--g", input.g),
    ])
}

#[cfg(test)]
// Hand-computed values are written with all the digits the computation gave.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    use crate::standards::assert_close as close;

    fn base() -> RalstonInput {
        RalstonInput {
            h: 0.5,
            d: 10.0,
            d_top: 4.0,
            sigma_f: 0.7e6,
            rho_i: 900.0,
            alpha_deg: 45.0,
            mu: 0.1,
            h_ride: 0.5,
            g: crate::standards::G,
        }
    }

    #[test]
    fn by_hand() {
        // h = 0.5, D = 10, D_T = 4, σf = 0.7 MPa, ρi = 900, α = 45° (π/4), μ = 0.1, hR = 0.5,
        // g = 9.80665 (30-digit arithmetic, mpmath):
        // g_r = (0.70711 + (π/4)/0.70711)/(2·0.1·(π/4)·0.70711 + ½π·½) = 2.0277611469966172
        // G = 900·g·100/(4·0.7e6·0.5) = 0.6304275,  x = 1 + 1/√(3G + 2.711/2) = 1.5549749768638251
        // H_B = (0.7e6·0.25/3)·1/(1 − 0.20278)·[G·0.55497·3.55497 + (1 + 2.711·x·ln x)/0.55497]
        //     = 468214.98400489487 N
        // W = 900·g·0.5·(100 − 16)/(4 cos45°) = 131059.19072716576 N
        // K(½) = 1.8540746773013719, E(½) = 1.3506438810476755,
        // f = 0.1·K·cos45° + sin45° = 0.83820965890115351
        // H_R = W·[1 + 0.1·(E − f·g_r·cos45°)]/(1 − 0.20278) = 166840.35899129359 N
        // H = H_B + H_R = 635055.34299618846 N.
        let b = ralston(&base()).unwrap();
        assert_eq!(b.method, "ralston");
        close(b.term("g_r").unwrap(), 2.0277611469966172);
        close(b.term("Y").unwrap(), 2.711);
        close(b.term("G").unwrap(), 0.6304275);
        close(b.term("x").unwrap(), 1.5549749768638251);
        close(b.term("H_B").unwrap(), 468214.98400489487);
        close(b.term("W").unwrap(), 131059.19072716576);
        close(b.term("K").unwrap(), 1.8540746773013719);
        close(b.term("E").unwrap(), 1.3506438810476755);
        close(b.term("f").unwrap(), 0.83820965890115351);
        close(b.term("H_R").unwrap(), 166840.35899129359);
        close(b.total, 635055.34299618846);
    }

    #[test]
    fn extreme_inputs_that_make_a_term_non_finite_are_errors_naming_them() {
        // Each input is valid on its own, but 1e-308 m of ice divides by ~0 in G.
        let e = ralston(&RalstonInput {
            h: 1e-308,
            ..base()
        })
        .unwrap_err();
        assert_eq!(e.flag, "--h");
        assert!(e.message.contains("which is not finite"), "{e}");
        assert!(e.message.contains("--h 1e-308 --d 10"), "{e}");
        let e = ralston(&RalstonInput { d: 1e308, ..base() }).unwrap_err();
        assert_eq!(e.flag, "--d", "{e}");
    }

    #[test]
    fn invalid_inputs_name_the_flag() {
        let flag = |i: RalstonInput| ralston(&i).unwrap_err().flag;
        assert_eq!(flag(RalstonInput { h: 0.0, ..base() }), "--h");
        assert_eq!(flag(RalstonInput { d: 0.0, ..base() }), "--d");
        assert_eq!(
            flag(RalstonInput {
                d_top: 10.0,
                ..base()
            }),
            "--d-top"
        );
        assert_eq!(
            flag(RalstonInput {
                d_top: -1.0,
                ..base()
            }),
            "--d-top"
        );
        assert_eq!(
            flag(RalstonInput {
                sigma_f: -1.0,
                ..base()
            }),
            "--sigma-f"
        );
        assert_eq!(
            flag(RalstonInput {
                rho_i: 0.0,
                ..base()
            }),
            "--rho-i"
        );
        assert_eq!(
            flag(RalstonInput {
                alpha_deg: 95.0,
                ..base()
            }),
            "--alpha-deg"
        );
        assert_eq!(flag(RalstonInput { mu: -0.1, ..base() }), "--mu");
        assert_eq!(
            flag(RalstonInput {
                h_ride: f64::NAN,
                ..base()
            }),
            "--h-ride"
        );
        // 1 − g_r μ ≤ 0: α = 60°, μ = 0.9 → g_r = (0.86603 + 1.0472/0.5)/(2·0.9·1.0472·0.5
        // + ½π·0.75) = 2.9604/2.1206 = 1.39605, 1 − 0.9·1.39605 = −0.25644.
        assert_eq!(
            flag(RalstonInput {
                alpha_deg: 60.0,
                mu: 0.9,
                ..base()
            }),
            "--mu"
        );
        // α = 60°, μ = 0.5: 1 − 0.5·1.73969 = 0.13016 > 0, valid.
        assert!(ralston(&RalstonInput {
            alpha_deg: 60.0,
            mu: 0.5,
            ..base()
        })
        .is_ok());
    }
}
