//! A regular wave: dispersion, surface elevation and orbital kinematics (SPEC §1.1, §2.3).
//!
//! - Dispersion: linear, finite depth, with the Stokes amplitude correction of SPEC §1.1,
//!   ω² = g·k·tanh(k·d)·(1 + (k·H/2)²), k = 2π/λ. The user gives λ (then ω follows in closed
//!   form, [`omega_from_length`]) or the period (then λ is found by a safeguarded Newton
//!   iteration on k, [`length_from_period`]).
//! - Surface: η = a·cos θ, a = H/2, θ = k·(d̂·x) − ω·t + φ.
//! - Orbital velocity: linear finite-depth (Airy) theory, driven by the corrected ω,
//!   u_h = a·ω·cosh(k(z+d))/sinh(kd)·cos θ along d̂, w = a·ω·sinh(k(z+d))/sinh(kd)·sin θ.
//!
//! Choices:
//! - **Wheeler stretching.** Linear theory holds only up to the still-water level z = 0, but
//!   ice floats on the moving surface z = η. Within the water column (−d < z < η) the profile
//!   is evaluated at the stretched height z′ = d·(z − η)/(d + η), which maps the seabed to
//!   itself and the instantaneous surface to z′ = 0. So the velocity at the surface is the
//!   linear velocity at z = 0 — under the crest u_h = a·ω·coth(kd) — instead of growing
//!   exponentially above z = 0 (plain extrapolation) or staying frozen at the z = 0 value
//!   down to the trough (constant extension). Above the surface (z ≥ η) the surface value
//!   is returned, below the seabed (z ≤ −d) the seabed value. The price: the stretched field
//!   is divergence-free only to first order, its divergence is O(k·a) relative to the
//!   velocity gradients (zero at the zero crossings of η); the acceleration jumps at z = η,
//!   where the stretching stops.
//! - **Deep-water guard.** cosh and sinh overflow for k·d > ~710 and lose meaning long before
//!   that. The depth ratios are computed in the exact, overflow-free form
//!   cosh(k·s)/sinh(k·d) = e^{k(s−d)}·(1 + e^{−2ks})/(1 − e^{−2kd}) with s = z′ + d ∈ [0, d]
//!   (and the same with 1 − e^{−2ks} for sinh), where every exponent is ≤ 0. For k·d ≫ 1 it
//!   becomes the deep-water form e^{k·z′} by itself, with no threshold to switch at, and it
//!   stays accurate in shallow water through `expm1`.

use glam::DVec3;
use std::f64::consts::PI;
use thiserror::Error;

/// Relative step in k at which the inverse dispersion iteration stops [-]. Newton converges
/// quadratically, so the error left after a step this small is far below 1e-12.
const K_REL_TOL: f64 = 1e-13;
/// Most iterations of the inverse dispersion solve (bracketing and Newton/bisection each).
const MAX_ITERATIONS: usize = 200;

/// A wave input that is not usable, or a dispersion relation that could not be inverted.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WaveError {
    /// An input is not finite or outside its allowed range.
    #[error("wave {name} = {value} must be {rule} [{unit}]")]
    InvalidInput {
        /// Name of the input (`length`, `height`, `depth`, `period`, `gravity`, `direction`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The rule it breaks, e.g. "finite and > 0".
        rule: &'static str,
        /// Unit of the value.
        unit: &'static str,
    },
    /// The inverse dispersion relation did not converge.
    #[error(
        "wave period {period} s: the dispersion relation did not converge in {iterations} iterations"
    )]
    NoConvergence {
        /// Period T [s].
        period: f64,
        /// Iterations spent [-].
        iterations: usize,
    },
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
    unit: &'static str,
) -> Result<(), WaveError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(WaveError::InvalidInput {
            name,
            value,
            rule,
            unit,
        })
    }
}

/// Squared angular frequency ω² [rad²/s²] at wave number `k` [1/m].
fn omega_squared(k: f64, height: f64, depth: f64, g: f64) -> f64 {
    let stokes = 0.5 * k * height;
    // SPEC §1.1: ω² = g·k·tanh(k·d)·(1 + (k·H/2)²)
    g * k * (k * depth).tanh() * (1.0 + stokes * stokes)
}

/// Derivative d(ω²)/dk [rad²·m/s²] at wave number `k` [1/m].
fn omega_squared_dk(k: f64, height: f64, depth: f64, g: f64) -> f64 {
    let kd = k * depth;
    let tanh = kd.tanh();
    // sech²(kd) = 1 − tanh²(kd) underflows harmlessly to 0 in deep water.
    let sech2 = 1.0 - tanh * tanh;
    let stokes = 0.5 * k * height;
    let linear = g * (tanh + kd * sech2);
    linear * (1.0 + stokes * stokes) + g * k * tanh * (0.5 * k * height * height)
}

/// Angular frequency ω [rad/s] of a wave of length `length` λ [m], height `height` H [m] in
/// water of depth `depth` d [m] under gravity `g` [m/s²].
///
/// Closed form, no iteration. The inputs are taken as validated (λ, d, g finite and > 0,
/// H finite and ≥ 0, see [`WaveKinematics::try_new`]); otherwise the result may be NaN.
pub fn omega_from_length(length: f64, height: f64, depth: f64, g: f64) -> f64 {
    let k = 2.0 * PI / length;
    omega_squared(k, height, depth, g).sqrt()
}

/// Wave length λ [m] of a wave of period `period` T [s], height `height` H [m] in water of
/// depth `depth` d [m] under gravity `g` [m/s²]: the inverse of [`omega_from_length`].
///
/// ω²(k) = g·k·tanh(kd)·(1 + (kH/2)²) increases strictly with k from 0, so the root is
/// unique; it is bracketed by doubling, then found by Newton steps that fall back to bisection
/// whenever a step leaves the bracket, to a relative step of 1e-13 in k.
///
/// Errors if T, d or g is not finite and > 0, if H is not finite and ≥ 0, or (not expected
/// for valid inputs) if the iteration does not converge.
pub fn length_from_period(period: f64, height: f64, depth: f64, g: f64) -> Result<f64, WaveError> {
    check("period", period, period > 0.0, "finite and > 0", "s")?;
    check("height", height, height >= 0.0, "finite and ≥ 0", "m")?;
    check("depth", depth, depth > 0.0, "finite and > 0", "m")?;
    check("gravity", g, g > 0.0, "finite and > 0", "m/s²")?;
    let omega = 2.0 * PI / period;
    let target = omega * omega;
    let residual = |k: f64| omega_squared(k, height, depth, g) - target;
    let no_convergence = |iterations| WaveError::NoConvergence { period, iterations };

    // Start from the linear approximation of Fenton & McKee (1990), good to ~1 %:
    // k ≈ k∞ / tanh((k∞·d)^{3/4})^{2/3}, k∞ = ω²/g.
    let k_deep = target / g;
    let guess = k_deep / (k_deep * depth).powf(0.75).tanh().powf(2.0 / 3.0);
    if !(guess.is_finite() && guess > 0.0) {
        return Err(no_convergence(0));
    }

    // Bracket: residual(lo) < 0 < residual(hi); residual(0) = −ω² < 0.
    let mut lo = 0.0;
    let mut hi = guess;
    let mut doublings = 0;
    while residual(hi) < 0.0 {
        lo = hi;
        hi *= 2.0;
        doublings += 1;
        if doublings > MAX_ITERATIONS || !hi.is_finite() {
            return Err(no_convergence(doublings));
        }
    }
    if lo == 0.0 {
        // The guess overshoots: halve down to a lower bound (never past the true root).
        lo = hi;
        while residual(lo) > 0.0 {
            hi = lo;
            lo *= 0.5;
            doublings += 1;
            if doublings > MAX_ITERATIONS || lo == 0.0 {
                return Err(no_convergence(doublings));
            }
        }
    }

    let mut k = guess.clamp(lo, hi);
    for _ in 0..MAX_ITERATIONS {
        let f = residual(k);
        if f == 0.0 {
            return Ok(2.0 * PI / k);
        }
        if f < 0.0 {
            lo = k;
        } else {
            hi = k;
        }
        let slope = omega_squared_dk(k, height, depth, g);
        let newton = k - f / slope;
        let next = if slope > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        let step = (next - k).abs();
        k = next;
        if step <= K_REL_TOL * k || hi - lo <= K_REL_TOL * k {
            return Ok(2.0 * PI / k);
        }
    }
    Err(no_convergence(MAX_ITERATIONS))
}

/// A regular wave and its linear orbital kinematics (SPEC §1.1, §2.3). Still water is at
/// z = 0, the seabed at z = −d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveKinematics {
    /// Amplitude a = H/2 [m].
    pub amplitude: f64,
    /// Wave number k = 2π/λ [1/m].
    pub k: f64,
    /// Angular frequency ω [rad/s], from the Stokes-corrected dispersion relation.
    pub omega: f64,
    /// Water depth d [m].
    pub depth: f64,
    /// Direction of propagation d̂ [-]: a horizontal unit vector.
    pub direction: DVec3,
    /// Phase φ [rad] at x = 0, t = 0: the crest is at the origin at t = 0 when φ = 0.
    pub phase: f64,
}

impl WaveKinematics {
    /// A wave of length `length` λ [m] and height `height` H [m] in water of depth `depth`
    /// d [m], travelling at `direction_rad` [rad] from +x towards +y, under gravity `g`
    /// [m/s²]; phase 0.
    ///
    /// The inputs are taken as validated; [`WaveKinematics::try_new`] checks them.
    pub fn new(length: f64, height: f64, depth: f64, direction_rad: f64, g: f64) -> Self {
        let (sin, cos) = direction_rad.sin_cos();
        Self {
            amplitude: 0.5 * height,
            k: 2.0 * PI / length,
            omega: omega_from_length(length, height, depth, g),
            depth,
            direction: DVec3::new(cos, sin, 0.0),
            phase: 0.0,
        }
    }

    /// [`WaveKinematics::new`] after checking the inputs [m, m, m, rad, m/s²].
    ///
    /// Errors unless λ, d and g are finite and > 0, H is finite and ≥ 0 with H/2 < d (the
    /// trough must stay above the seabed for the stretching to be defined), and the direction
    /// is finite.
    pub fn try_new(
        length: f64,
        height: f64,
        depth: f64,
        direction_rad: f64,
        g: f64,
    ) -> Result<Self, WaveError> {
        check("length", length, length > 0.0, "finite and > 0", "m")?;
        check("height", height, height >= 0.0, "finite and ≥ 0", "m")?;
        check("depth", depth, depth > 0.0, "finite and > 0", "m")?;
        check(
            "height",
            height,
            0.5 * height < depth,
            "less than twice the depth (trough above the seabed)",
            "m",
        )?;
        check("direction", direction_rad, true, "finite", "rad")?;
        check("gravity", g, g > 0.0, "finite and > 0", "m/s²")?;
        Ok(Self::new(length, height, depth, direction_rad, g))
    }

    /// Period T = 2π/ω [s].
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    /// Phase speed c = ω/k [m/s] (with the Stokes-corrected ω).
    pub fn phase_speed(&self) -> f64 {
        self.omega / self.k
    }

    /// Group speed c_g [m/s] of linear finite-depth theory: c_g = dω/dk of ω² = g·k·tanh(kd),
    /// c_g = ½·c·(1 + 2kd/sinh(2kd)), from the linear phase speed c = √(g·tanh(kd)/k).
    ///
    /// The Stokes amplitude correction is left out: it is a change of the frequency of a
    /// finite wave, not a change of the speed at which its energy travels in linear theory.
    /// The gravity is recovered from ω, so it needs no argument. Deep water: c_g → c/2;
    /// shallow water: c_g → c → √(g·d).
    pub fn group_speed(&self) -> f64 {
        let kd = self.k * self.depth;
        let stokes = 0.5 * self.k * 2.0 * self.amplitude;
        // Linear ω² = ω²_corrected / (1 + (kH/2)²).
        let omega_linear = self.omega / (1.0 + stokes * stokes).sqrt();
        let c = omega_linear / self.k;
        // 2kd/sinh(2kd) → 0 once sinh overflows to ∞, which is the deep-water limit.
        let ratio = 2.0 * kd / (2.0 * kd).sinh();
        0.5 * c * (1.0 + ratio)
    }

    /// Phase θ = k·(d̂·x) − ω·t + φ [rad] at horizontal position (x, y) [m] and time t [s].
    fn theta(&self, x: f64, y: f64, t: f64) -> f64 {
        let along = self.direction.x * x + self.direction.y * y;
        self.k * along - self.omega * t + self.phase
    }

    /// Surface elevation η [m] above still water at horizontal position (x, y) [m] and time
    /// t [s]: η = a·cos(k·(d̂·x) − ω·t + φ).
    pub fn elevation(&self, x: f64, y: f64, t: f64) -> f64 {
        self.amplitude * self.theta(x, y, t).cos()
    }

    /// Wheeler-stretched height z′ ∈ [−d, 0] [m] of height z [m] under surface η [m], and
    /// dz′/dη [-] (zero outside the water column, where z′ is pinned).
    fn stretched(&self, z: f64, eta: f64) -> (f64, f64) {
        let d = self.depth;
        if z >= eta {
            (0.0, 0.0)
        } else if z <= -d {
            (-d, 0.0)
        } else {
            let column = d + eta;
            // Wheeler: z′ = d·(z − η)/(d + η)
            let zs = (d * (z - eta) / column).clamp(-d, 0.0);
            (zs, -d * (d + z) / (column * column))
        }
    }

    /// Depth ratios (cosh(k(z′+d))/sinh(kd), sinh(k(z′+d))/sinh(kd)) [-], overflow-free.
    fn depth_ratios(&self, zs: f64) -> (f64, f64) {
        let k = self.k;
        let zs = zs.clamp(-self.depth, 0.0);
        let s = zs + self.depth;
        // cosh(ks)/sinh(kd) = e^{k(s−d)}·(1 + e^{−2ks})/(1 − e^{−2kd}), all exponents ≤ 0;
        // s − d = z′.
        let decay = (k * zs).exp();
        let denominator = -(-2.0 * k * self.depth).exp_m1();
        let cosh = decay * (1.0 + (-2.0 * k * s).exp()) / denominator;
        let sinh = decay * -(-2.0 * k * s).exp_m1() / denominator;
        (cosh, sinh)
    }

    /// Orbital velocity u [m/s] at point p [m] and time t [s], linear finite-depth theory
    /// with Wheeler stretching: u_h = a·ω·cosh(k(z′+d))/sinh(kd)·cos θ along d̂,
    /// w = a·ω·sinh(k(z′+d))/sinh(kd)·sin θ; the surface value above η, the seabed value
    /// below −d (see the module docs).
    pub fn velocity(&self, p: DVec3, t: f64) -> DVec3 {
        let theta = self.theta(p.x, p.y, t);
        let (sin, cos) = theta.sin_cos();
        let (zs, _) = self.stretched(p.z, self.amplitude * cos);
        let (ch, sh) = self.depth_ratios(zs);
        let scale = self.amplitude * self.omega;
        // SPEC §2.3 orbital kinematics of the §1.1 wave (Airy): u_h ∝ cosh, w ∝ sinh.
        self.direction * (scale * ch * cos) + DVec3::Z * (scale * sh * sin)
    }

    /// Local acceleration ∂u/∂t [m/s²] at the fixed point p [m] and time t [s] of the field
    /// of [`WaveKinematics::velocity`], including the motion of the stretched height z′; the
    /// convective term u·∇u is left out (linear theory).
    pub fn acceleration(&self, p: DVec3, t: f64) -> DVec3 {
        let theta = self.theta(p.x, p.y, t);
        let (sin, cos) = theta.sin_cos();
        let (zs, dzs_deta) = self.stretched(p.z, self.amplitude * cos);
        let (ch, sh) = self.depth_ratios(zs);
        let omega = self.omega;
        let scale = self.amplitude * omega;
        // ∂η/∂t = a·ω·sin θ, so ∂z′/∂t = dz′/dη · a·ω·sin θ.
        let dzs_dt = dzs_deta * scale * sin;
        let k = self.k;
        let du = scale * (omega * ch * sin + k * sh * dzs_dt * cos);
        let dw = scale * (-omega * sh * cos + k * ch * dzs_dt * sin);
        self.direction * du + DVec3::Z * dw
    }
}

#[cfg(test)]
mod tests {
    // Rule pinned: the wave obeys SPEC §1.1's dispersion ω² = g·k·tanh(kd)·(1 + (kH/2)²) and
    // its limits, the period inverts it, and the orbital field has Airy's values, derivative
    // and (near-)zero divergence.
    use super::*;
    use proptest::prelude::*;

    const G: f64 = 9.81;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Dispersion written out again, independently of the module's helper.
    fn dispersion_residual(length: f64, height: f64, depth: f64, omega: f64) -> f64 {
        let k = 2.0 * PI / length;
        let rhs = G * k * (k * depth).tanh() * (1.0 + (k * height / 2.0).powi(2));
        (omega * omega - rhs) / rhs
    }

    #[test]
    fn omega_satisfies_the_dispersion_relation() {
        for &length in &[1.0, 10.0, 50.0, 200.0, 1000.0] {
            for &depth in &[0.5, 5.0, 20.0, 100.0, 4000.0] {
                for &height in &[0.0, 0.1, 1.0, 5.0] {
                    let omega = omega_from_length(length, height, depth, G);
                    let r = dispersion_residual(length, height, depth, omega);
                    assert!(r.abs() < 1e-12, "λ={length} d={depth} H={height}: {r}");
                }
            }
        }
    }

    #[test]
    fn deep_water_limit_is_omega_squared_equals_g_k() {
        // kd = 2π·1000/10 ≈ 628: tanh = 1 to machine precision; H = 0.
        let (length, depth) = (10.0, 1000.0);
        let k = 2.0 * PI / length;
        let omega = omega_from_length(length, 0.0, depth, G);
        assert!(rel(omega * omega, G * k) < 1e-14);
        let wave = WaveKinematics::new(length, 0.0, depth, 0.0, G);
        // Deep-water group speed is half the phase speed √(g/k).
        assert!(rel(wave.phase_speed(), (G / k).sqrt()) < 1e-14);
        assert!(rel(wave.group_speed(), 0.5 * (G / k).sqrt()) < 1e-14);
    }

    #[test]
    fn shallow_water_limit_is_c_equals_sqrt_g_d() {
        // kd = 2π·1/10000 ≈ 6.3e-4: c = √(gd)·(1 − (kd)²/6 + …), error ~7e-8.
        let (length, depth) = (10_000.0, 1.0);
        let wave = WaveKinematics::new(length, 0.0, depth, 0.0, G);
        let c0 = (G * depth).sqrt();
        assert!(rel(wave.phase_speed(), c0) < 1e-6);
        // Non-dispersive: the group speed equals the phase speed.
        assert!(rel(wave.group_speed(), c0) < 1e-6);
    }

    #[test]
    fn group_speed_is_d_omega_d_k_of_linear_dispersion() {
        // Central difference of the linear ω(k) = √(g·k·tanh(kd)).
        let (length, height, depth) = (60.0, 2.0, 15.0);
        let k = 2.0 * PI / length;
        let omega_linear = |k: f64| (G * k * (k * depth).tanh()).sqrt();
        let dk = 1e-5 * k;
        let fd = (omega_linear(k + dk) - omega_linear(k - dk)) / (2.0 * dk);
        let wave = WaveKinematics::new(length, height, depth, 0.3, G);
        assert!(rel(wave.group_speed(), fd) < 1e-8);
    }

    #[test]
    fn stokes_correction_raises_omega_by_its_factor() {
        for &(length, height, depth) in &[(50.0, 1.0, 20.0), (20.0, 2.5, 3.0), (300.0, 20.0, 1e3)] {
            let k = 2.0 * PI / length;
            let factor = (1.0 + (k * height / 2.0).powi(2)).sqrt();
            let linear = omega_from_length(length, 0.0, depth, G);
            let corrected = omega_from_length(length, height, depth, G);
            assert!(corrected > linear);
            assert!(rel(corrected / linear, factor) < 1e-14);
        }
    }

    #[test]
    fn hand_computed_period_for_a_50_m_wave_in_20_m_of_water() {
        // λ = 50 m, H = 1 m, d = 20 m, g = 9.81 m/s², by hand:
        //   k = 2π/50 = 0.1256637 1/m, kd = 2.513274, tanh(kd) = 0.986963
        //   g·k = 1.232761, (kH/2)² = 0.0628319² = 0.00394784
        //   ω² = 1.232761 · 0.986963 · 1.00394784 = 1.221492 rad²/s², ω = 1.105212 rad/s
        //   T = 2π/ω = 5.68505 s
        let wave = WaveKinematics::new(50.0, 1.0, 20.0, 0.0, 9.81);
        assert!((wave.period() - 5.68505).abs() < 1e-5, "{}", wave.period());
        assert!((wave.omega - 1.105212).abs() < 1e-6);
    }

    #[test]
    fn length_from_period_inverts_omega_from_length() {
        for &period in &[0.5, 2.0, 5.685_052_593_806_913, 10.0, 20.0] {
            for &depth in &[0.3, 2.0, 20.0, 500.0, 1e4] {
                for &height in &[0.0, 0.05, 0.5, 3.0] {
                    let length = length_from_period(period, height, depth, G).unwrap();
                    let omega = omega_from_length(length, height, depth, G);
                    assert!(
                        rel(2.0 * PI / omega, period) < 1e-12,
                        "T={period} d={depth} H={height}"
                    );
                    // And the other way round.
                    let back = length_from_period(2.0 * PI / omega, height, depth, G).unwrap();
                    assert!(rel(back, length) < 1e-12);
                }
            }
        }
        // The hand example: T = 5.685052593806913 s gives λ = 50 m back.
        let length = length_from_period(5.685_052_593_806_913, 1.0, 20.0, 9.81).unwrap();
        assert!(rel(length, 50.0) < 1e-12, "{length}");
    }

    #[test]
    fn invalid_inputs_are_errors() {
        for (t, h, d, g) in [
            (0.0, 1.0, 10.0, G),
            (-1.0, 1.0, 10.0, G),
            (f64::NAN, 1.0, 10.0, G),
            (5.0, -1.0, 10.0, G),
            (5.0, 1.0, 0.0, G),
            (5.0, 1.0, f64::INFINITY, G),
            (5.0, 1.0, 10.0, 0.0),
        ] {
            assert!(matches!(
                length_from_period(t, h, d, g),
                Err(WaveError::InvalidInput { .. })
            ));
        }
        assert!(WaveKinematics::try_new(50.0, 1.0, 20.0, 0.2, G).is_ok());
        for (l, h, d, a) in [
            (0.0, 1.0, 20.0, 0.0),
            (50.0, -1.0, 20.0, 0.0),
            (50.0, 1.0, -2.0, 0.0),
            (50.0, 40.0, 20.0, 0.0),
            (50.0, 1.0, 20.0, f64::NAN),
        ] {
            assert!(WaveKinematics::try_new(l, h, d, a, G).is_err());
        }
        let message = length_from_period(-1.0, 1.0, 10.0, G)
            .unwrap_err()
            .to_string();
        assert_eq!(message, "wave period = -1 must be finite and > 0 [s]");
    }

    fn example() -> WaveKinematics {
        WaveKinematics::new(50.0, 1.0, 20.0, 30f64.to_radians(), G)
    }

    #[test]
    fn crest_has_the_coth_surface_speed_and_no_vertical_speed() {
        let wave = example();
        let (a, k, omega, d) = (wave.amplitude, wave.k, wave.omega, wave.depth);
        let coth = 1.0 / (k * d).tanh();
        let dir = DVec3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
        // Crest at the origin at t = 0 (φ = 0) and one period later one wave length on.
        for (x, t) in [(DVec3::ZERO, 0.0), (dir * 50.0, wave.period())] {
            assert!(rel(wave.elevation(x.x, x.y, t), a) < 1e-12);
            // At the surface z = η = a (Wheeler: the linear z = 0 value) and above it.
            for z in [a, 2.0] {
                let u = wave.velocity(x + DVec3::Z * z, t);
                let expected = dir * (a * omega * coth);
                assert!((u - expected).length() < 1e-12 * a * omega, "z={z}: {u}");
            }
        }
        // Trough: the same speed backwards.
        let trough = dir * 25.0;
        let u = wave.velocity(trough - DVec3::Z * a, 0.0);
        assert!((u + dir * (a * omega * coth)).length() < 1e-12 * a * omega);
    }

    #[test]
    fn zero_crossing_has_no_horizontal_speed() {
        let wave = example();
        let (a, k, omega, d) = (wave.amplitude, wave.k, wave.omega, wave.depth);
        // θ = π/2 at x = 0 when ω·t = −π/2: η = 0, rising at ∂η/∂t = a·ω.
        let t = -0.25 * wave.period();
        assert!(wave.elevation(0.0, 0.0, t).abs() < 1e-12 * a);
        for z in [0.0, -5.0, -d] {
            let u = wave.velocity(DVec3::new(0.0, 0.0, z), t);
            let horizontal = u.truncate().length();
            assert!(horizontal < 1e-12 * a * omega, "z={z}: {u}");
            // η = 0 here, so z′ = z: w = a·ω·sinh(k(z+d))/sinh(kd).
            let w = a * omega * (k * (z + d)).sinh() / (k * d).sinh();
            assert!((u.z - w).abs() < 1e-12 * a * omega, "z={z}: {} vs {w}", u.z);
        }
        // At the surface w = a·ω = ∂η/∂t (kinematic surface condition of linear theory).
        assert!(rel(wave.velocity(DVec3::ZERO, t).z, a * omega) < 1e-12);
    }

    #[test]
    fn above_the_surface_and_below_the_seabed_the_edge_values_hold() {
        let wave = example();
        let d = wave.depth;
        for &(x, t) in &[(3.0, 0.1), (17.0, 2.0), (40.0, 4.4)] {
            let p = DVec3::new(x, 0.5 * x, 0.0);
            let eta = wave.elevation(p.x, p.y, t);
            let surface = wave.velocity(p + DVec3::Z * eta, t);
            let above = wave.velocity(p + DVec3::Z * (eta + 3.0), t);
            assert_eq!(surface, above);
            let seabed = wave.velocity(p - DVec3::Z * d, t);
            let below = wave.velocity(p - DVec3::Z * (d + 10.0), t);
            assert_eq!(seabed, below);
            // No flow through the seabed.
            assert!(seabed.z.abs() < 1e-15);
            assert_eq!(wave.acceleration(p - DVec3::Z * (d + 1.0), t).z, 0.0);
        }
    }

    #[test]
    fn acceleration_is_the_time_derivative_of_velocity() {
        for wave in [example(), WaveKinematics::new(12.0, 1.5, 2.0, -1.0, G)] {
            let dt = 1e-5 * wave.period();
            let scale = wave.amplitude * wave.omega * wave.omega;
            for i in 0..12 {
                let t = 0.37 * i as f64;
                let x = 3.1 * i as f64;
                let p0 = DVec3::new(x, -0.7 * x, 0.0);
                let eta = wave.elevation(p0.x, p0.y, t);
                for frac in [0.05, 0.3, 0.7, 0.99, 1.5] {
                    // Fractions of the column below the surface; 1.5 is below the seabed.
                    let z = eta - frac * (wave.depth + eta);
                    let p = DVec3::new(p0.x, p0.y, z);
                    let fd = (wave.velocity(p, t + dt) - wave.velocity(p, t - dt)) / (2.0 * dt);
                    let acc = wave.acceleration(p, t);
                    assert!(
                        (acc - fd).length() < 1e-6 * scale,
                        "t={t} z={z}: {acc} vs {fd}"
                    );
                }
                // Above the surface: the surface value's derivative.
                let p = DVec3::new(p0.x, p0.y, wave.amplitude + 1.0);
                let fd = (wave.velocity(p, t + dt) - wave.velocity(p, t - dt)) / (2.0 * dt);
                assert!((wave.acceleration(p, t) - fd).length() < 1e-6 * scale);
            }
        }
    }

    fn divergence(wave: &WaveKinematics, p: DVec3, t: f64) -> f64 {
        let h = 1e-5 / wave.k;
        let du = |e: DVec3| (wave.velocity(p + e * h, t) - wave.velocity(p - e * h, t)) / (2.0 * h);
        du(DVec3::X).x + du(DVec3::Y).y + du(DVec3::Z).z
    }

    #[test]
    fn velocity_field_is_divergence_free_below_the_surface() {
        // Linear limit (k·a = 6e-9): the stretching's O(k·a) defect is below the tolerance.
        let small = WaveKinematics::new(50.0, 1e-7, 20.0, 0.4, G);
        let anywhere: Vec<_> = (0..10)
            .map(|i| {
                (
                    DVec3::new(2.3 * i as f64, 1.1 * i as f64, 0.0),
                    0.61 * i as f64,
                )
            })
            .collect();
        // Finite amplitude at the zero crossings θ = π/2 + nπ, where η = 0 and the stretching
        // is neutral.
        let finite = example();
        let t_cross = -0.25 * finite.period();
        let crossings: Vec<_> = (0..4)
            .map(|n| (finite.direction * (25.0 * n as f64), t_cross))
            .collect();
        for (wave, points) in [(small, anywhere), (finite, crossings)] {
            let scale = wave.amplitude * wave.omega * wave.k / (wave.k * wave.depth).tanh();
            for (p, t) in points {
                let eta = wave.elevation(p.x, p.y, t);
                for frac in [0.1, 0.4, 0.8, 0.95] {
                    let q = DVec3::new(p.x, p.y, eta - frac * (wave.depth + eta));
                    let div = divergence(&wave, q, t);
                    assert!(div.abs() < 1e-7 * scale, "{q} t={t}: {div}");
                }
            }
        }
    }

    #[test]
    fn stretching_divergence_shrinks_with_amplitude() {
        // Away from the zero crossings Wheeler stretching is divergence-free only to first
        // order: halving H halves the relative divergence (for small k·a).
        let at = |height: f64| {
            let wave = WaveKinematics::new(50.0, height, 20.0, 0.0, G);
            let scale = wave.amplitude * wave.omega * wave.k;
            let t = 0.1 * wave.period();
            let q = DVec3::new(0.0, 0.0, -5.0);
            divergence(&wave, q, t) / scale
        };
        let (big, half) = (at(0.2), at(0.1));
        assert!(big.abs() > 1e-4, "{big}");
        assert!((big / half - 2.0).abs() < 0.05, "{big} {half}");
    }

    #[test]
    fn deep_water_guard_gives_exponential_profile_without_overflow() {
        // k = 1 1/m, d = 1000 m: kd = 1000, where cosh and sinh overflow.
        let wave = WaveKinematics::new(2.0 * PI, 0.2, 1000.0, 0.0, G);
        let (a, omega) = (wave.amplitude, wave.omega);
        for z in [0.0, -0.5, -3.0, -700.0, -1000.0, -2000.0] {
            // Crest at x = 0, t = 0: η = a, z′ = d·(z − a)/(d + a); u = a·ω·e^{k·z′}.
            let zs = if z <= -1000.0 {
                -1000.0
            } else {
                1000.0 * (z - a) / (1000.0 + a)
            };
            let u = wave.velocity(DVec3::new(0.0, 0.0, z), 0.0);
            assert!(u.is_finite());
            let expected = a * omega * zs.exp();
            assert!(
                (u.x - expected).abs() <= 1e-12 * expected,
                "z={z}: {} vs {expected}",
                u.x
            );
            assert!(u.z.abs() < 1e-12 * a * omega);
            assert!(wave.acceleration(DVec3::new(0.0, 0.0, z), 0.3).is_finite());
        }
    }

    #[test]
    fn overflow_free_ratios_match_cosh_and_sinh() {
        // Moderate and shallow kd, where the textbook form is exact, against the rewritten one.
        for &(length, depth) in &[(50.0, 20.0), (1000.0, 0.5), (10.0, 30.0)] {
            let wave = WaveKinematics::new(length, 1e-3, depth, 0.0, G);
            let k = wave.k;
            for frac in [0.0, 0.2, 0.5, 0.9, 1.0] {
                let zs = -frac * depth;
                let (ch, sh) = wave.depth_ratios(zs);
                let ch_ref = (k * (zs + depth)).cosh() / (k * depth).sinh();
                let sh_ref = (k * (zs + depth)).sinh() / (k * depth).sinh();
                assert!(rel(ch, ch_ref) < 1e-12, "{length} {depth} {frac}");
                assert!(
                    (sh - sh_ref).abs() < 1e-12 * ch_ref,
                    "{length} {depth} {frac}"
                );
            }
        }
    }

    proptest! {
        #[test]
        fn velocity_is_finite_and_bounded_by_the_surface_speeds(
            length in 1.0f64..2000.0,
            depth in 0.2f64..5000.0,
            steep in 0.0f64..0.14,
            angle in -PI..PI,
            x in -1e3f64..1e3, y in -1e3f64..1e3, zf in -1.5f64..0.2, t in -100.0f64..100.0,
        ) {
            let height = (steep * length).min(1.5 * depth);
            let wave = WaveKinematics::try_new(length, height, depth, angle, G).unwrap();
            let z = zf * depth;
            let u = wave.velocity(DVec3::new(x, y, z), t);
            let acc = wave.acceleration(DVec3::new(x, y, z), t);
            prop_assert!(u.is_finite() && acc.is_finite());
            let (a, k, omega) = (wave.amplitude, wave.k, wave.omega);
            let coth = 1.0 / (k * depth).tanh();
            prop_assert!(u.truncate().length() <= a * omega * coth * (1.0 + 1e-12) + 1e-300);
            prop_assert!(u.z.abs() <= a * omega * (1.0 + 1e-12) + 1e-300);
            // Horizontal velocity lies along the direction of propagation.
            prop_assert!(u.truncate().perp_dot(wave.direction.truncate()).abs()
                <= 1e-12 * a * omega * coth + 1e-300);
        }

        #[test]
        fn period_round_trips_through_the_length(
            period in 0.2f64..40.0,
            depth in 0.1f64..1e4,
            steep in 0.0f64..0.5,
        ) {
            // Height as a fraction of the deep-water length, so k·H/2 stays moderate.
            let height = steep * G * period * period / (2.0 * PI) * 0.3;
            let length = length_from_period(period, height, depth, G).unwrap();
            let omega = omega_from_length(length, height, depth, G);
            prop_assert!(rel(2.0 * PI / omega, period) < 1e-12);
        }
    }
}
