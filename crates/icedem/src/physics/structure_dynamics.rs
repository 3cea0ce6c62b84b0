//! The structure as a rigid body on springs (SPEC §1.2): three uncoupled translational
//! single-degree-of-freedom oscillators, M·ẍ + C·ẋ + K·x = F_ice per direction.
//!
//! The structure is integrated by the particles' scheme ([`integrate::advance`]: leapfrog with
//! a full-step velocity estimate), so both share one time line: the force of step n acts on
//! x(tₙ) and v(tₙ), and both advance to tₙ₊₁ together. The damping force reads the full-step
//! velocity estimate, as the particles' dashpots do.
//!
//! A direction is free only when its stiffness and the mass are finite and > 0 and its damping
//! is finite; any other
//! direction is held fixed (displacement, velocities and acceleration stay exactly 0), which is
//! what "no stiffness given ⇒ fixed" means in the SPEC, and keeps a bad value from turning
//! into NaN motion.

use glam::{BVec3, DVec3};

use super::integrate;

/// Mass, stiffness and damping of the structure's three translational directions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Structure mass M [kg] (the same in every direction).
    pub mass: f64,
    /// Spring stiffness (kx, ky, kz) [N/m]; 0 holds that direction fixed.
    pub stiffness: DVec3,
    /// Viscous damping (cx, cy, cz) [N·s/m].
    pub damping: DVec3,
}

/// Motion of the structure's reference point relative to its rest position.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StructureState {
    /// Displacement x(t) from the rest position [m].
    pub displacement: DVec3,
    /// Velocity estimate at the full step v(t) [m/s] (what the damping and the contacts read).
    pub velocity: DVec3,
    /// Half-step velocity v(t − Δt/2) [m/s] that moved the structure to `displacement`.
    pub velocity_half: DVec3,
    /// Acceleration a(t − Δt) [m/s²] of the last step, i.e. at the time of the force that
    /// step was given.
    pub acceleration: DVec3,
}

impl Oscillator {
    /// Which directions are free (see the module docs).
    fn free(&self) -> BVec3 {
        let mass_ok = self.mass.is_finite() && self.mass > 0.0;
        let free = |k: f64, c: f64| mass_ok && k.is_finite() && k > 0.0 && c.is_finite();
        BVec3::new(
            free(self.stiffness.x, self.damping.x),
            free(self.stiffness.y, self.damping.y),
            free(self.stiffness.z, self.damping.z),
        )
    }

    /// Which directions are free, as bools (x, y, z): the GPU backend uploads them.
    pub fn free_directions(&self) -> [bool; 3] {
        let f = self.free();
        [f.x, f.y, f.z]
    }

    /// Undamped angular natural frequency ωₙ = √(k/M) per direction [rad/s], 0 where fixed.
    fn angular_frequency(&self) -> DVec3 {
        let w = (self.stiffness / self.mass).map(f64::sqrt);
        DVec3::select(self.free(), w, DVec3::ZERO)
    }

    /// Undamped natural frequency fₙ = √(k/M)/(2π) per direction [Hz]; 0 where fixed.
    pub fn natural_frequency(&self) -> DVec3 {
        self.angular_frequency() / std::f64::consts::TAU
    }

    /// Damping ratio ζ = c/(2√(k·M)) per direction [-]; 0 where fixed.
    pub fn damping_ratio(&self) -> DVec3 {
        let zeta = self.damping / (2.0 * (self.stiffness * self.mass).map(f64::sqrt));
        DVec3::select(self.free(), zeta, DVec3::ZERO)
    }

    /// Advances `s` by `dt` [s] under the ice force `force` [N] acting at the current step.
    ///
    /// a = (F − C·v − K·x)/M per free direction (SPEC §1.2: M·ẍ + C·ẋ + K·x = F_ice), with v
    /// the full-step velocity estimate, then [`integrate::advance`]. Fixed directions are set
    /// to exactly 0. A non-finite force component is treated as 0, so one bad contact cannot
    /// poison the structure's state.
    pub fn step(&self, s: &mut StructureState, force: DVec3, dt: f64) {
        let free = self.free();
        let force = DVec3::select(force.is_finite_mask(), force, DVec3::ZERO);
        // M·ẍ + C·ẋ + K·x = F (SPEC §1.2), solved for ẍ with the full-step velocity.
        let a = (force - self.damping * s.velocity - self.stiffness * s.displacement) / self.mass;
        let a = DVec3::select(free, a, DVec3::ZERO);
        integrate::advance(
            &mut s.displacement,
            &mut s.velocity_half,
            &mut s.velocity,
            a,
            dt,
        );
        // select, not a multiply by a 0/1 mask: 0·NaN would still be NaN.
        s.acceleration = a;
        s.displacement = DVec3::select(free, s.displacement, DVec3::ZERO);
        s.velocity = DVec3::select(free, s.velocity, DVec3::ZERO);
        s.velocity_half = DVec3::select(free, s.velocity_half, DVec3::ZERO);
    }

    /// A safe time step for this oscillator [s]: min over free directions of
    /// 0.1 / (ωₙ·(ζ + √(1 + ζ²))), infinite when every direction is fixed.
    ///
    /// The explicit scheme is stable for ωₙ·Δt < 2 without damping and for
    /// Δt < 2/(ωₙ·(ζ + √(1 + ζ²))) with the damping read explicitly; the factor 0.1 (instead
    /// of 2) keeps the period error below (ωₙΔt)²/24 ≈ 4·10⁻⁴ as well.
    pub fn stable_step(&self) -> f64 {
        let w = self.angular_frequency();
        let zeta = self.damping_ratio();
        (0..3)
            .filter(|&i| w[i] > 0.0)
            .map(|i| {
                let z = zeta[i].max(0.0);
                0.1 / (w[i] * (z + (1.0 + z * z).sqrt()))
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// Steady-state amplitude |X| [m] of direction `axis` (0 = x, 1 = y, 2 = z) under the
/// harmonic force F₀·sin(ωt) of amplitude `force_amplitude` [N] and angular frequency
/// `omega` [rad/s]: |X| = F₀ / √((k − M·ω²)² + (c·ω)²).
///
/// 0 for a fixed direction or an axis beyond 2; infinite for undamped resonance.
pub fn harmonic_amplitude(osc: &Oscillator, axis: usize, force_amplitude: f64, omega: f64) -> f64 {
    if axis > 2 || !osc.free().test(axis) {
        return 0.0;
    }
    let (k, c, m) = (osc.stiffness[axis], osc.damping[axis], osc.mass);
    let denominator = ((k - m * omega * omega).powi(2) + (c * omega).powi(2)).sqrt();
    if denominator == 0.0 {
        f64::INFINITY
    } else {
        force_amplitude.abs() / denominator
    }
}

#[cfg(test)]
mod tests {
    // Rule: the structure oscillates at √(k/M) with ζ = c/(2√(kM)), answers harmonic forcing with the closed-form amplitude, never moves where fixed, and keeps its energy without damping.
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::{PI, TAU};

    /// Jacket-like values: M = 2·10⁶ kg, fₙ = (0.5, 1.3, –) Hz, ζ = (0.02, 0.05, –); z fixed.
    fn jacket() -> Oscillator {
        let mass = 2.0e6;
        let wx = TAU * 0.5;
        let wy = TAU * 1.3;
        Oscillator {
            mass,
            stiffness: DVec3::new(mass * wx * wx, mass * wy * wy, 0.0),
            damping: DVec3::new(2.0 * 0.02 * mass * wx, 2.0 * 0.05 * mass * wy, 1.0e6),
        }
    }

    #[test]
    fn natural_frequency_and_damping_ratio_follow_the_closed_forms() {
        let osc = jacket();
        let f = osc.natural_frequency();
        let z = osc.damping_ratio();
        assert!(
            (f.x - 0.5).abs() < 1e-12 && (f.y - 1.3).abs() < 1e-12,
            "{f}"
        );
        assert_eq!(f.z, 0.0);
        assert!(
            (z.x - 0.02).abs() < 1e-12 && (z.y - 0.05).abs() < 1e-12,
            "{z}"
        );
        assert_eq!(z.z, 0.0);
        // The y direction is the stiffest: 0.1/(ω(ζ + √(1+ζ²))).
        let wy = TAU * 1.3;
        let expected = 0.1 / (wy * (0.05 + (1.0f64 + 0.05 * 0.05).sqrt()));
        assert!((osc.stable_step() - expected).abs() < 1e-15);
        let fixed = Oscillator {
            mass: 1.0,
            stiffness: DVec3::ZERO,
            damping: DVec3::ONE,
        };
        assert_eq!(fixed.stable_step(), f64::INFINITY);
    }

    /// Times [s] of the downward zero crossings and the positive peaks of a sampled series.
    fn crossings_and_peaks(t: &[f64], x: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let mut crossings = Vec::new();
        let mut peaks = Vec::new();
        for i in 1..x.len() - 1 {
            if x[i] > 0.0 && x[i + 1] <= 0.0 {
                let frac = x[i] / (x[i] - x[i + 1]);
                crossings.push(t[i] + frac * (t[i + 1] - t[i]));
            }
            if x[i] > 0.0 && x[i] >= x[i - 1] && x[i] > x[i + 1] {
                peaks.push(x[i]);
            }
        }
        (crossings, peaks)
    }

    #[test]
    fn free_vibration_has_the_analytic_frequency_and_logarithmic_decrement() {
        let osc = jacket();
        // Δt like the DEM's: 10⁻⁴ s, four orders below the 2 s period.
        let dt = 1e-4;
        let mut s = StructureState {
            displacement: DVec3::new(0.05, 0.02, 0.0),
            ..Default::default()
        };
        let steps = (24.0 / dt) as usize; // 12 periods in x, 31 in y
        let (mut t, mut x, mut y) = (Vec::new(), Vec::new(), Vec::new());
        for n in 0..steps {
            osc.step(&mut s, DVec3::ZERO, dt);
            t.push((n + 1) as f64 * dt);
            x.push(s.displacement.x);
            y.push(s.displacement.y);
        }
        let fn_ = osc.natural_frequency();
        let zeta = osc.damping_ratio();
        for (axis, series) in [(0, &x), (1, &y)] {
            let (crossings, peaks) = crossings_and_peaks(&t, series);
            assert!(
                crossings.len() >= 11,
                "axis {axis}: {} crossings",
                crossings.len()
            );
            let periods = (crossings.len() - 1) as f64;
            let measured_f = periods / (crossings[crossings.len() - 1] - crossings[0]);
            // Damped frequency f_d = fₙ·√(1 − ζ²).
            let fd = fn_[axis] * (1.0 - zeta[axis] * zeta[axis]).sqrt();
            assert!(
                (measured_f - fd).abs() < 0.01 * fd,
                "axis {axis}: f = {measured_f} Hz, analytic {fd} Hz"
            );
            // Logarithmic decrement δ = ln(x₀/xₙ)/n, ζ = δ/√(4π² + δ²).
            let n = (peaks.len() - 1) as f64;
            let delta = (peaks[0] / peaks[peaks.len() - 1]).ln() / n;
            let measured_zeta = delta / (4.0 * PI * PI + delta * delta).sqrt();
            assert!(
                (measured_zeta - zeta[axis]).abs() < 0.05 * zeta[axis],
                "axis {axis}: ζ = {measured_zeta}, analytic {}",
                zeta[axis]
            );
        }
    }

    /// Amplitude [m] of the least-squares fit x ≈ a·sin(ωt) + b·cos(ωt) + c to the samples.
    fn fitted_amplitude(t: &[f64], x: &[f64], omega: f64) -> f64 {
        // Normal equations of the 3-parameter fit, solved by Cramer's rule.
        let mut m = [[0.0f64; 3]; 3];
        let mut r = [0.0f64; 3];
        for (&ti, &xi) in t.iter().zip(x) {
            let phi = [(omega * ti).sin(), (omega * ti).cos(), 1.0];
            for i in 0..3 {
                r[i] += phi[i] * xi;
                for j in 0..3 {
                    m[i][j] += phi[i] * phi[j];
                }
            }
        }
        let det = |m: &[[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(&m);
        let solve = |col: usize| {
            let mut mc = m;
            for i in 0..3 {
                mc[i][col] = r[i];
            }
            det(&mc) / d
        };
        solve(0).hypot(solve(1))
    }

    #[test]
    fn harmonic_forcing_reaches_the_closed_form_amplitude() {
        let osc = jacket();
        let wn = TAU * osc.natural_frequency().x;
        let zeta = osc.damping_ratio().x;
        let f0 = 1.0e6;
        let dt = 5e-4;
        for ratio in [0.5, 0.97, 1.0, 2.0] {
            let omega = ratio * wn;
            let period = TAU / omega;
            // 30 forcing periods at least, and long enough for the transient to fall to e⁻¹².
            let duration = (30.0 * period).max(12.0 / (zeta * wn));
            let steps = (duration / dt).ceil() as usize;
            let fit_from = steps - (5.0 * period / dt) as usize;
            let mut s = StructureState::default();
            let (mut t, mut x) = (Vec::new(), Vec::new());
            for n in 0..steps {
                let time = n as f64 * dt;
                osc.step(&mut s, DVec3::new(f0 * (omega * time).sin(), 0.0, 0.0), dt);
                if n >= fit_from {
                    t.push(time + dt);
                    x.push(s.displacement.x);
                }
            }
            let measured = fitted_amplitude(&t, &x, omega);
            let expected = harmonic_amplitude(&osc, 0, f0, omega);
            assert!(
                (measured - expected).abs() < 0.02 * expected,
                "ω/ωₙ = {ratio}: amplitude {measured} m, closed form {expected} m"
            );
        }
    }

    #[test]
    fn harmonic_amplitude_limits() {
        let osc = jacket();
        let k = osc.stiffness.x;
        // Static limit F/k, resonance F/(cωₙ), fixed axis and bad axis 0.
        assert!((harmonic_amplitude(&osc, 0, 3.0, 0.0) - 3.0 / k).abs() < 1e-18);
        let wn = (k / osc.mass).sqrt();
        let at_resonance = harmonic_amplitude(&osc, 0, 1.0, wn);
        assert!((at_resonance - 1.0 / (osc.damping.x * wn)).abs() < 1e-12 * at_resonance);
        assert_eq!(harmonic_amplitude(&osc, 2, 1.0, 1.0), 0.0);
        assert_eq!(harmonic_amplitude(&osc, 7, 1.0, 1.0), 0.0);
        let undamped = Oscillator {
            damping: DVec3::ZERO,
            ..osc
        };
        assert_eq!(harmonic_amplitude(&undamped, 0, 1.0, wn), f64::INFINITY);
    }

    #[test]
    fn zero_damping_conserves_energy() {
        let osc = Oscillator {
            damping: DVec3::ZERO,
            ..jacket()
        };
        let dt = 1e-3;
        let mut s = StructureState {
            displacement: DVec3::new(0.1, 0.0, 0.0),
            velocity: DVec3::new(0.0, 0.3, 0.0),
            velocity_half: DVec3::new(0.0, 0.3, 0.0),
            ..Default::default()
        };
        let energy = |s: &StructureState| {
            0.5 * osc.mass * s.velocity.length_squared()
                + 0.5 * (osc.stiffness * s.displacement * s.displacement).element_sum()
        };
        let e0 = energy(&s);
        // 100 periods of the slower (x) direction, 260 of y.
        let steps = (200.0 / dt) as usize;
        let mut worst = 0.0f64;
        for _ in 0..steps {
            osc.step(&mut s, DVec3::ZERO, dt);
            worst = worst.max((energy(&s) - e0).abs() / e0);
        }
        // Leapfrog has no energy drift; the full-step velocity estimate is off by
        // ≈ ȧ·Δt²/2, a relative energy error of order (ωΔt)² = 6.7·10⁻⁵ for y.
        let wy = TAU * osc.natural_frequency().y;
        let tolerance = (wy * dt).powi(2);
        assert!(
            worst < tolerance,
            "energy error {worst}, tolerance {tolerance}"
        );
    }

    #[test]
    fn nothing_moves_without_mass_or_stiffness() {
        let bad = [
            Oscillator {
                mass: 0.0,
                ..jacket()
            },
            Oscillator {
                mass: f64::NAN,
                ..jacket()
            },
            Oscillator {
                mass: 1.0,
                stiffness: DVec3::new(-1.0, f64::INFINITY, f64::NAN),
                damping: DVec3::ONE,
            },
        ];
        for osc in bad {
            let mut s = StructureState::default();
            for _ in 0..100 {
                osc.step(&mut s, DVec3::new(1e9, -1e9, 1e9), 1e-3);
            }
            assert_eq!(s, StructureState::default(), "{osc:?}");
            assert_eq!(osc.natural_frequency(), DVec3::ZERO);
            assert_eq!(osc.stable_step(), f64::INFINITY);
        }
    }

    proptest! {
        #[test]
        fn a_fixed_direction_never_moves(
            forces in proptest::collection::vec((-1e8f64..1e8, -1e8f64..1e8, -1e8f64..1e8), 1..200),
            dt in 1e-6f64..1e-2,
        ) {
            let osc = jacket();
            let mut s = StructureState::default();
            for (fx, fy, fz) in forces {
                osc.step(&mut s, DVec3::new(fx, fy, fz), dt);
                prop_assert_eq!(s.displacement.z, 0.0);
                prop_assert_eq!(s.velocity.z, 0.0);
                prop_assert_eq!(s.velocity_half.z, 0.0);
                prop_assert_eq!(s.acceleration.z, 0.0);
                prop_assert!(s.displacement.is_finite());
            }
        }
    }

    #[test]
    fn a_non_finite_force_is_ignored() {
        let osc = jacket();
        let mut s = StructureState::default();
        osc.step(&mut s, DVec3::new(f64::NAN, f64::INFINITY, 1.0), 1e-3);
        assert_eq!(s, StructureState::default());
    }
}
