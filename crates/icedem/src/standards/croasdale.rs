//! Croasdale 2D method for sloping structures and cones: Croasdale & Cammaert (1994),
//! ISO 19906:2010 A.8.2.4.4.
//!
//! Lc = [E h³ / (12 ρw g (1−ν²))]^¼, lc = D + π² Lc / 4, ξ = (sin α + μ cos α)/(cos α − μ sin α),
//! q = 1 − tan θ / tan α; breaking H_B, rubble push H_P, ride-up H_R (through P), rubble lift
//! H_L, block turning H_T; H = (H_P + H_L + H_T + H_R + H_B) / (1 − H_B/(σf lc h)).

use super::StandardError;
use super::{acute_angle, err, non_negative, positive, positive_denominator, Breakdown};
use std::f64::consts::PI;

/// Inputs of the Croasdale 2D method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CroasdaleInput {
    /// Ice thickness h [m] (`--h`).
    pub h: f64,
    /// Structure width at the waterline D [m] (`--d`).
    pub d: f64,
    /// Flexural strength σf [Pa] (`--sigma-f`).
    pub sigma_f: f64,
    /// Young's modulus of the ice E [Pa] (`--e`).
    pub e: f64,
    /// Poisson's ratio ν [-] (`--nu`), in [0, 0.5).
    pub nu: f64,
    /// Water density ρw [kg/m³] (`--rho-w`).
    pub rho_w: f64,
    /// Ice density ρi [kg/m³] (`--rho-i`).
    pub rho_i: f64,
    /// Slope angle α from horizontal [°] (`--alpha-deg`), in (0°, 90°).
    pub alpha_deg: f64,
    /// Ice–structure friction μ [-] (`--mu`).
    pub mu: f64,
    /// Ice–ice friction μi [-] (`--mu-i`).
    pub mu_i: f64,
    /// Rubble height hr [m] (`--h-r`).
    pub h_r: f64,
    /// Rubble porosity e [-] (`--porosity`), in [0, 1).
    pub porosity: f64,
    /// Rubble angle θ from horizontal [°] (`--theta-deg`), in (0°, 90°).
    pub theta_deg: f64,
    /// Rubble friction angle φ [°] (`--phi-deg`), in [0°, 90°).
    pub phi_deg: f64,
    /// Rubble cohesion c [Pa] (`--cohesion`).
    pub cohesion: f64,
    /// Gravity g [m/s²] (`--g`, default [`super::G`]).
    pub g: f64,
}

/// The inputs as checked, angles in radians.
struct Checked {
    /// Ice thickness h [m].
    h: f64,
    /// Waterline width D [m].
    d: f64,
    /// Flexural strength σf [Pa].
    sigma_f: f64,
    /// Young's modulus E [Pa].
    e: f64,
    /// Poisson's ratio ν [-].
    nu: f64,
    /// Water density ρw [kg/m³].
    rho_w: f64,
    /// Ice density ρi [kg/m³].
    rho_i: f64,
    /// Ice–structure friction μ [-].
    mu: f64,
    /// Ice–ice friction μi [-].
    mu_i: f64,
    /// Rubble height hr [m].
    h_r: f64,
    /// Rubble porosity e [-].
    por: f64,
    /// Rubble angle θ [rad].
    theta: f64,
    /// Rubble friction angle φ [rad].
    phi: f64,
    /// Rubble cohesion c [Pa].
    c: f64,
    /// Gravity g [m/s²].
    g: f64,
}

/// Checks every input and converts the angles to radians; also returns the slope angle α
/// [rad].
fn check(input: &CroasdaleInput) -> Result<(Checked, f64), StandardError> {
    let h = positive("--h", input.h)?;
    let d = positive("--d", input.d)?;
    let sigma_f = positive("--sigma-f", input.sigma_f)?;
    let e = positive("--e", input.e)?;
    let nu = input.nu;
    if !(nu.is_finite() && (0.0..0.5).contains(&nu)) {
        return Err(err(
            "--nu",
            format!("Poisson's ratio must be in [0, 0.5), got {nu}"),
        ));
    }
    let rho_w = positive("--rho-w", input.rho_w)?;
    let rho_i = positive("--rho-i", input.rho_i)?;
    let alpha = acute_angle("--alpha-deg", input.alpha_deg)?;
    let mu = non_negative("--mu", input.mu)?;
    let mu_i = non_negative("--mu-i", input.mu_i)?;
    let h_r = non_negative("--h-r", input.h_r)?;
    let por = input.porosity;
    if !(por.is_finite() && (0.0..1.0).contains(&por)) {
        return Err(err("--porosity", format!("must be in [0, 1), got {por}")));
    }
    let theta = acute_angle("--theta-deg", input.theta_deg)?;
    let phi_deg = input.phi_deg;
    if !(phi_deg.is_finite() && (0.0..90.0).contains(&phi_deg)) {
        return Err(err(
            "--phi-deg",
            format!("must be an angle in [0°, 90°), got {phi_deg}°"),
        ));
    }
    let phi = phi_deg.to_radians();
    let c = non_negative("--cohesion", input.cohesion)?;
    let g = positive("--g", input.g)?;
    let k = Checked {
        h,
        d,
        sigma_f,
        e,
        nu,
        rho_w,
        rho_i,
        mu,
        mu_i,
        h_r,
        por,
        theta,
        phi,
        c,
        g,
    };
    Ok((k, alpha))
}

/// The trigonometry of the slope angle α and the rubble angle θ the terms share.
struct Slope {
    /// sin α, cos α, tan α [-].
    sa: f64,
    ca: f64,
    ta: f64,
    /// cot α, cot θ [-].
    cot_a: f64,
    cot_t: f64,
    /// cos α − μ sin α, the ride-up and breaking denominator [-].
    denom_r: f64,
    /// sin α − μ cos α, the block-turning denominator [-].
    denom_t: f64,
}

impl Slope {
    /// The slope of angle `alpha` [rad] with friction μ and rubble angle θ of `k`; refuses a
    /// friction that makes a denominator ≤ 0 (the ice would not slide up).
    fn of(alpha: f64, k: &Checked) -> Result<Slope, StandardError> {
        let (sa, ca, ta) = (alpha.sin(), alpha.cos(), alpha.tan());
        let cot_a = 1.0 / ta;
        let cot_t = 1.0 / k.theta.tan();
        let denom_r = positive_denominator("--mu", "cos α − μ sin α", ca - k.mu * sa)?;
        let denom_t = positive_denominator("--mu", "sin α − μ cos α", sa - k.mu * ca)?;
        Ok(Slope {
            sa,
            ca,
            ta,
            cot_a,
            cot_t,
            denom_r,
            denom_t,
        })
    }
}

/// Pushes the characteristic length Lc = [E h³ / (12 ρw g (1−ν²))]^¼ [m], the crack-length
/// modified width lc = D + π² Lc / 4 [m] and the slope factor
/// ξ = (sin α + μ cos α)/(cos α − μ sin α) [-]; returns (lc, ξ).
fn lengths_and_slope_factor(b: &mut Breakdown, k: &Checked, s: &Slope) -> (f64, f64) {
    let (h, e, g) = (k.h, k.e, k.g);
    let lc_big = b.push(
        "Lc",
        "characteristic length [E h^3 / (12 rho_w g (1 - nu^2))]^(1/4)",
        (e * h.powi(3) / (12.0 * k.rho_w * g * (1.0 - k.nu * k.nu))).powf(0.25),
        "m",
    );
    let lc = b.push(
        "lc",
        "crack-length modified width D + pi^2 Lc / 4",
        k.d + PI * PI * lc_big / 4.0,
        "m",
    );
    let xi = b.push(
        "xi",
        "(sin a + mu cos a) / (cos a - mu sin a)",
        (s.sa + k.mu * s.ca) / s.denom_r,
        "-",
    );
    (lc, xi)
}

/// Pushes the rubble factor q = 1 − tan θ / tan α [-]; refuses a rubble angle steeper than
/// the slope where there is rubble.
fn rubble_factor(
    b: &mut Breakdown,
    input: &CroasdaleInput,
    k: &Checked,
    s: &Slope,
) -> Result<f64, StandardError> {
    let q = 1.0 - k.theta.tan() / s.ta;
    if k.h_r > 0.0 && q < 0.0 {
        return Err(err(
            "--theta-deg",
            format!(
                "rubble angle θ = {}° must not exceed the slope angle α = {}°",
                input.theta_deg, input.alpha_deg
            ),
        ));
    }
    Ok(b.push("q", "1 - tan theta / tan a", q, "-"))
}

/// Pushes the breaking term H_B = 0.68 ξ σf (ρw g h⁵ / E)^¼ lc [N].
fn breaking(b: &mut Breakdown, k: &Checked, xi: f64, lc: f64) -> f64 {
    b.push(
        "H_B",
        "breaking: 0.68 xi sigma_f (rho_w g h^5 / E)^(1/4) lc",
        0.68 * xi * k.sigma_f * (k.rho_w * k.g * k.h.powi(5) / k.e).powf(0.25) * lc,
        "N",
    )
}

/// Pushes the rubble-push term H_P = D hr² μi ρi g (1−e) q² / (2 tan θ) [N]; `wr` is the
/// rubble unit weight ρi g (1−e) [N/m³].
fn rubble_push(b: &mut Breakdown, k: &Checked, q: f64, wr: f64) -> f64 {
    b.push(
        "H_P",
        "push through rubble: D hr^2 mu_i rho_i g (1-e) q^2 / (2 tan theta)",
        k.d * k.h_r * k.h_r * k.mu_i * wr * q * q / (2.0 * k.theta.tan()),
        "N",
    )
}

/// Pushes the ride-up force per unit width P [N/m] (rubble on the sheet riding up and the
/// sheet itself) and the ride-up term H_R = D P / (cos α − μ sin α) [N]; returns H_R.
fn ride_up(b: &mut Breakdown, k: &Checked, s: &Slope, q: f64, wr: f64) -> f64 {
    let (mu, mu_i, h_r) = (k.mu, k.mu_i, k.h_r);
    let (sa, ca) = (s.sa, s.ca);
    let p = b.push(
        "P",
        "ride-up force per unit width on the slope",
        0.5 * mu_i * (mu_i + mu) * wr * h_r * h_r * sa * (s.cot_t - s.cot_a) * q
            + 0.5 * (mu_i + mu) * wr * h_r * h_r * ca * s.cot_a * q
            + h_r * k.h * k.rho_i * k.g * (sa + mu * ca) / sa,
        "N/m",
    );
    b.push(
        "H_R",
        "ride-up: D P / (cos a - mu sin a)",
        k.d * p / s.denom_r,
        "N",
    )
}

/// Pushes the rubble-lift term
/// H_L = ξ D hr q [hr ρi g (1−e) (cot θ − cot α + tan φ q)/2 + c] [N].
fn rubble_lift(b: &mut Breakdown, k: &Checked, s: &Slope, xi: f64, q: f64, wr: f64) -> f64 {
    let h_r = k.h_r;
    b.push(
        "H_L",
        "lift rubble: xi D hr q [hr rho_i g (1-e) (cot theta - cot a + tan phi q)/2 + c]",
        xi * k.d * h_r * q * (0.5 * h_r * wr * (s.cot_t - s.cot_a + k.phi.tan() * q) + k.c),
        "N",
    )
}

/// Pushes the block-turning term H_T = 1.5 D h² ρi g cos α / (sin α − μ cos α) [N].
fn block_turning(b: &mut Breakdown, k: &Checked, s: &Slope) -> f64 {
    b.push(
        "H_T",
        "turn blocks at the top: 1.5 D h^2 rho_i g cos a / (sin a - mu cos a)",
        1.5 * k.d * k.h * k.h * k.rho_i * k.g * s.ca / s.denom_t,
        "N",
    )
}

/// Horizontal load of the Croasdale 2D method (ISO 19906:2010 A.8.2.4.4, SPEC §6). Terms:
/// `Lc`, `lc`, `xi`, `q`, `H_B`, `H_P`, `P`, `H_R`, `H_L`, `H_T`, `H_sum`,
/// `1-H_B/(sf lc h)`; total H [N].
pub fn croasdale(input: &CroasdaleInput) -> Result<Breakdown, StandardError> {
    let (k, alpha) = check(input)?;
    let s = Slope::of(alpha, &k)?;
    let mut b = Breakdown::new("croasdale");
    let (lc, xi) = lengths_and_slope_factor(&mut b, &k, &s);
    let q = rubble_factor(&mut b, input, &k, &s)?;
    // The five terms, in the order ISO 19906 lists them: breaking, rubble push, ride-up,
    // rubble lift, block turning.
    let h_b = breaking(&mut b, &k, xi, lc);
    let wr = k.rho_i * k.g * (1.0 - k.por); // rubble unit weight [N/m³]
    let h_p = rubble_push(&mut b, &k, q, wr);
    let h_ride = ride_up(&mut b, &k, &s, q, wr);
    let h_l = rubble_lift(&mut b, &k, &s, xi, q, wr);
    let h_t = block_turning(&mut b, &k, &s);
    let sum = b.push(
        "H_sum",
        "H_P + H_L + H_T + H_R + H_B",
        h_p + h_l + h_t + h_ride + h_b,
        "N",
    );
    let f = positive_denominator(
        "--alpha-deg/--mu",
        "1 − H_B/(σf·lc·h)",
        1.0 - h_b / (k.sigma_f * lc * k.h),
    )?;
    b.push(
        "1-H_B/(sf lc h)",
        "breaking interaction denominator",
        f,
        "-",
    );
    b.total = sum / f;
    b.checked(&[
        ("--h", input.h),
        ("--d", input.d),
        ("--sigma-f", input.sigma_f),
        ("--e", input.e),
        ("--nu", input.nu),
        ("--rho-w", input.rho_w),
        ("--rho-i", input.rho_i),
        ("--alpha-deg", input.alpha_deg),
        ("--mu", input.mu),
        ("--mu-i", input.mu_i),
        ("--h-r", input.h_r),
        ("--porosity", input.porosity),
        ("--theta-deg", input.theta_deg),
        ("--phi-deg", input.phi_deg),
        ("--cohesion", input.cohesion),
        ("--g", input.g),
    ])
}

#[cfg(test)]
// Hand-computed values are written with all the digits the computation gave.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    use crate::standards::assert_close as close;

    fn base() -> CroasdaleInput {
        CroasdaleInput {
            h: 0.5,
            d: 10.0,
            sigma_f: 0.7e6,
            e: 5e9,
            nu: 0.3,
            rho_w: 1025.0,
            rho_i: 900.0,
            alpha_deg: 45.0,
            mu: 0.1,
            mu_i: 0.5,
            h_r: 5.0,
            porosity: 0.2,
            theta_deg: 30.0,
            phi_deg: 45.0,
            cohesion: 1000.0,
            g: crate::standards::G,
        }
    }

    #[test]
    fn by_hand() {
        // h = 0.5, D = 10, σf = 0.7 MPa, E = 5 GPa, ν = 0.3, ρw = 1025, ρi = 900, α = 45°,
        // μ = 0.1, μi = 0.5, hr = 5, e = 0.2, θ = 30°, φ = 45°, c = 1 kPa, g = 9.80665
        // (evaluated term by term with 30-digit arithmetic, mpmath):
        // Lc = [5e9·0.125/(12·1025·g·0.91)]^¼ = 8.6866677236547851 m
        // lc = 10 + π²·Lc/4 = 31.433493499046037 m
        // ξ = (0.7071068·1.1)/(0.7071068·0.9) = 11/9 = 1.2222222222222222
        // q = 1 − tan30°/tan45° = 1 − 1/√3 = 0.42264973081037424
        // H_B = 0.68·ξ·0.7e6·(1025·g·0.03125/5e9)^¼·lc = 289521.56584394453 N
        // H_P = 10·25·0.5·900·g·0.8·q²/(2 tan30°) = 136538.46312271983 N
        // P = ½·0.5·0.6·7061.…·25·sin45°·(√3 − 1)·q + ½·0.6·7061.…·25·cos45°·1·q
        //     + 5·0.5·900·g·1.1 = 45890.618477458188 N/m
        // H_R = 10·P/(0.9·cos45°) = 721101.50040567471 N
        // H_L = ξ·10·5·q·[½·5·7061.…·(√3 − 1 + q) + 1000] = 552286.10514395822 N
        // H_T = 1.5·10·0.25·900·g·cos45°/(0.9 sin45°) = 36774.9375 N   (exactly 1.5·2.5·9·g·100/0.9/… )
        // Σ = 1736222.5720162973 N, 1 − H_B/(σf·lc·h) = 0.97368397903768011,
        // H = Σ/0.97368… = 1783147.9303297729 N.
        let b = croasdale(&base()).unwrap();
        assert_eq!(b.method, "croasdale");
        close(b.term("Lc").unwrap(), 8.6866677236547851);
        close(b.term("lc").unwrap(), 31.433493499046037);
        close(b.term("xi").unwrap(), 11.0 / 9.0);
        close(b.term("q").unwrap(), 0.42264973081037424);
        close(b.term("H_B").unwrap(), 289521.56584394453);
        close(b.term("H_P").unwrap(), 136538.46312271983);
        close(b.term("P").unwrap(), 45890.618477458188);
        close(b.term("H_R").unwrap(), 721101.50040567471);
        close(b.term("H_L").unwrap(), 552286.10514395822);
        close(b.term("H_T").unwrap(), 36774.9375);
        close(b.term("H_sum").unwrap(), 1736222.5720162973);
        close(b.term("1-H_B/(sf lc h)").unwrap(), 0.97368397903768011);
        close(b.total, 1783147.9303297729);
    }

    #[test]
    fn no_rubble_leaves_breaking_and_turning() {
        // hr = 0, c = 0: H_P = P = H_R = H_L = 0, H = (H_B + H_T)/(1 − H_B/(σf lc h)).
        let b = croasdale(&CroasdaleInput {
            h_r: 0.0,
            cohesion: 0.0,
            ..base()
        })
        .unwrap();
        for k in ["H_P", "P", "H_R", "H_L"] {
            assert_eq!(b.term(k), Some(0.0), "{k}");
        }
        let (hb, ht, f) = (
            b.term("H_B").unwrap(),
            b.term("H_T").unwrap(),
            b.term("1-H_B/(sf lc h)").unwrap(),
        );
        close(b.total, (hb + ht) / f);
    }

    #[test]
    fn invalid_inputs_name_the_flag() {
        let flag = |i: CroasdaleInput| croasdale(&i).unwrap_err().flag;
        assert_eq!(flag(CroasdaleInput { h: 0.0, ..base() }), "--h");
        assert_eq!(flag(CroasdaleInput { d: -1.0, ..base() }), "--d");
        assert_eq!(flag(CroasdaleInput { e: 0.0, ..base() }), "--e");
        assert_eq!(flag(CroasdaleInput { nu: 0.5, ..base() }), "--nu");
        assert_eq!(
            flag(CroasdaleInput {
                alpha_deg: 90.0,
                ..base()
            }),
            "--alpha-deg"
        );
        assert_eq!(
            flag(CroasdaleInput {
                alpha_deg: 0.0,
                ..base()
            }),
            "--alpha-deg"
        );
        assert_eq!(
            flag(CroasdaleInput {
                porosity: 1.0,
                ..base()
            }),
            "--porosity"
        );
        assert_eq!(
            flag(CroasdaleInput {
                theta_deg: 50.0,
                ..base()
            }),
            "--theta-deg"
        );
        assert_eq!(
            flag(CroasdaleInput {
                phi_deg: -1.0,
                ..base()
            }),
            "--phi-deg"
        );
        assert_eq!(flag(CroasdaleInput { g: 0.0, ..base() }), "--g");
        // cos α − μ sin α ≤ 0: α = 80°, μ = 0.2 → 0.1736 − 0.1970 < 0.
        assert_eq!(
            flag(CroasdaleInput {
                alpha_deg: 80.0,
                mu: 0.2,
                theta_deg: 30.0,
                ..base()
            }),
            "--mu"
        );
        // sin α − μ cos α ≤ 0: α = 20°, μ = 0.5 → 0.342 − 0.470 < 0.
        assert_eq!(
            flag(CroasdaleInput {
                alpha_deg: 20.0,
                mu: 0.5,
                theta_deg: 10.0,
                ..base()
            }),
            "--mu"
        );
        // 1 − H_B/(σf lc h) = 1 − 0.68 ξ (ρw g h/E)^¼ ≤ 0: α = 85°, μ = 0, soft thick ice.
        let e = croasdale(&CroasdaleInput {
            alpha_deg: 85.0,
            mu: 0.0,
            e: 1e6,
            h: 3.0,
            ..base()
        })
        .unwrap_err();
        assert_eq!(e.flag, "--alpha-deg/--mu");
    }
}
