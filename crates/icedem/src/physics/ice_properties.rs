//! Sea-ice properties from temperature and salinity, and back (SPEC §1.1, §2.2, STANDARDS.md
//! "Ice properties").
//!
//! - Brine volume, Frankenstein & Garner (1967): νb [‰] = S·(0.532 + 49.185/|T|), valid for
//!   −22.9 °C ≤ T ≤ −0.5 °C (SPEC 15). Outside that range the functions return an error; they
//!   never clamp.
//! - Bond strength reduction of IceDEM: β = exp(−4.29·√νb), νb as a fraction (SPEC 14).
//! - Flexural strength, Timco & O'Brien (1994): σf = 1.76·exp(−5.88·√νb) MPa, νb as a fraction.
//! - Uniaxial compressive strength, Timco & Frederking (1990), horizontally loaded columnar
//!   sea ice: σc = 37·ε̇^0.22·(1 − √(νT/270)) MPa with ε̇ in 1/s and the total porosity νT in ‰.
//!   We take νT = νb (air porosity neglected, as usual for first-year sea ice).
//!
//! Why this compressive relation: level ice in the Bohai Sea and the Baltic is columnar
//! first-year ice loaded in the plane of the sheet, which is the case the horizontal-columnar
//! fit covers. Its data span strain rates of about 10⁻⁷–10⁻⁴ 1/s (the ductile and
//! ductile-to-brittle range); above that the ice fails in brittle crushing and the relation
//! over-predicts, so strain rates outside that window are an extrapolation. It reaches zero
//! at νT = 270 ‰, where it stops being meaningful.
//!
//! Brine volumes are fractions [-] everywhere in this module except [`brine_volume_ppt`].

use thiserror::Error;

/// Lowest temperature for which SPEC (15) is valid [°C].
pub const BRINE_T_MIN_C: f64 = -22.9;
/// Highest temperature for which SPEC (15) is valid [°C].
pub const BRINE_T_MAX_C: f64 = -0.5;
/// Flexural strength of brine-free ice in Timco & O'Brien (1994) [Pa].
pub const FLEXURAL_STRENGTH_MAX: f64 = 1.76e6;
/// Total porosity at which Timco & Frederking's compressive strength reaches zero, as a
/// fraction [-] (270 ‰).
pub const COMPRESSIVE_POROSITY_LIMIT: f64 = 0.270;

/// An ice property asked for outside the range where its formula holds.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IcePropertyError {
    /// The temperature is outside the validity range of SPEC (15).
    #[error(
        "ice temperature {temperature_c} °C is outside the range -22.9 ≤ T ≤ -0.5 °C where the brine-volume relation (Frankenstein & Garner 1967) holds"
    )]
    TemperatureOutOfRange {
        /// The temperature given [°C].
        temperature_c: f64,
    },
    /// The salinity is negative or not a finite number.
    #[error("ice salinity {salinity_ppt} ‰ must be a finite number ≥ 0")]
    InvalidSalinity {
        /// The salinity given [‰].
        salinity_ppt: f64,
    },
    /// The flexural strength cannot come from Timco & O'Brien (1994).
    #[error(
        "flexural strength {sigma_f} Pa must be > 0 and ≤ 1.76e6 Pa (Timco & O'Brien 1994, brine-free ice)"
    )]
    FlexuralOutOfRange {
        /// The flexural strength given [Pa].
        sigma_f: f64,
    },
    /// The compressive strength cannot come from Timco & Frederking (1990) at this strain rate.
    #[error(
        "compressive strength {sigma_c} Pa must be > 0 and ≤ {max} Pa (Timco & Frederking 1990 at strain rate {strain_rate} 1/s)"
    )]
    CompressiveOutOfRange {
        /// The compressive strength given [Pa].
        sigma_c: f64,
        /// The strength of porosity-free ice at this strain rate [Pa].
        max: f64,
        /// The strain rate [1/s].
        strain_rate: f64,
    },
    /// The strain rate is not a finite positive number.
    #[error("strain rate {strain_rate} 1/s must be a finite number > 0")]
    InvalidStrainRate {
        /// The strain rate given [1/s].
        strain_rate: f64,
    },
}

/// Brine volume νb [‰] from temperature and salinity, SPEC (15) (Frankenstein & Garner 1967).
///
/// Errors when T is outside −22.9 ≤ T ≤ −0.5 °C (or not finite) and when S is negative.
pub fn brine_volume_ppt(temperature_c: f64, salinity_ppt: f64) -> Result<f64, IcePropertyError> {
    if !(BRINE_T_MIN_C..=BRINE_T_MAX_C).contains(&temperature_c) {
        return Err(IcePropertyError::TemperatureOutOfRange { temperature_c });
    }
    if !(salinity_ppt.is_finite() && salinity_ppt >= 0.0) {
        return Err(IcePropertyError::InvalidSalinity { salinity_ppt });
    }
    // SPEC (15): νb = S·(0.532 + 49.185/|T|) [‰]
    Ok(salinity_ppt * (0.532 + 49.185 / temperature_c.abs()))
}

/// Bond strength reduction factor β [-] for a brine volume fraction νb [-], SPEC (14).
pub fn beta(brine_volume_fraction: f64) -> f64 {
    // SPEC (14): β = exp(−4.29·√νb), νb as a fraction
    (-4.29 * brine_volume_fraction.max(0.0).sqrt()).exp()
}

/// Flexural strength σf [Pa] for a brine volume fraction νb [-] (Timco & O'Brien 1994).
pub fn flexural_strength(brine_volume_fraction: f64) -> f64 {
    // Timco & O'Brien (1994): σf = 1.76·exp(−5.88·√νb) MPa
    FLEXURAL_STRENGTH_MAX * (-5.88 * brine_volume_fraction.max(0.0).sqrt()).exp()
}

/// Brine volume fraction νb [-] whose Timco & O'Brien (1994) flexural strength is `sigma_f`
/// [Pa]: νb = (ln(1.76 MPa/σf)/5.88)².
///
/// Errors unless 0 < σf ≤ 1.76e6 Pa.
pub fn brine_volume_from_flexural(sigma_f: f64) -> Result<f64, IcePropertyError> {
    if !(sigma_f > 0.0 && sigma_f <= FLEXURAL_STRENGTH_MAX) {
        return Err(IcePropertyError::FlexuralOutOfRange { sigma_f });
    }
    let root = (FLEXURAL_STRENGTH_MAX / sigma_f).ln() / 5.88;
    Ok(root * root)
}

/// Strength of porosity-free horizontally loaded columnar ice, 37·ε̇^0.22 MPa [Pa].
fn compressive_strength_max(strain_rate: f64) -> f64 {
    37.0e6 * strain_rate.powf(0.22)
}

/// Uniaxial compressive strength σc [Pa] for a brine volume fraction νb [-] and a strain rate
/// ε̇ [1/s] (Timco & Frederking 1990, horizontally loaded columnar sea ice).
///
/// σc = 37·ε̇^0.22·(1 − √(νb[‰]/270)) MPa; 0 at and beyond νb = 270 ‰ (the fit's end), and 0
/// for a strain rate that is not positive. See the module docs for the validity range.
pub fn compressive_strength(brine_volume_fraction: f64, strain_rate: f64) -> f64 {
    if strain_rate.is_nan() || strain_rate <= 0.0 {
        return 0.0;
    }
    // Timco & Frederking (1990): σc = 37·ε̇^0.22·(1 − √(νT/270)) MPa, νT in ‰
    let porosity_ppt = brine_volume_fraction.max(0.0) * 1000.0;
    let factor = 1.0 - (porosity_ppt / 270.0).sqrt();
    (compressive_strength_max(strain_rate) * factor).max(0.0)
}

/// Brine volume fraction νb [-] whose Timco & Frederking (1990) compressive strength at
/// strain rate ε̇ [1/s] is `sigma_c` [Pa]: νb = 0.270·(1 − σc/(37 MPa·ε̇^0.22))².
///
/// Errors unless ε̇ > 0 and 0 < σc ≤ 37·ε̇^0.22 MPa.
pub fn brine_volume_from_compressive(
    sigma_c: f64,
    strain_rate: f64,
) -> Result<f64, IcePropertyError> {
    if !(strain_rate.is_finite() && strain_rate > 0.0) {
        return Err(IcePropertyError::InvalidStrainRate { strain_rate });
    }
    let max = compressive_strength_max(strain_rate);
    if !(sigma_c > 0.0 && sigma_c <= max) {
        return Err(IcePropertyError::CompressiveOutOfRange {
            sigma_c,
            max,
            strain_rate,
        });
    }
    let deficit = 1.0 - sigma_c / max;
    Ok(COMPRESSIVE_POROSITY_LIMIT * deficit * deficit)
}

#[cfg(test)]
mod tests {
    // Rule pinned: the ice-property formulas give SPEC §2.2's example values, their inverses
    // round-trip, and temperatures outside −22.9..−0.5 °C are errors, not clamps.
    use super::*;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn spec_example_brine_volume_and_beta() {
        // By hand: 5·(0.532 + 49.185/10) = 5·5.4505 = 27.2525 ‰.
        let nb_ppt = brine_volume_ppt(-10.0, 5.0).unwrap();
        assert!(close(nb_ppt, 27.2525, 1e-12), "{nb_ppt}");
        let nb = nb_ppt / 1000.0;
        assert!(
            (nb - 0.0272).abs() < 0.00006,
            "SPEC says νb = 0.0272, got {nb}"
        );
        // SPEC §2.2: β = 0.493; exp(−4.29·0.1650833) = exp(−0.7082074) = 0.4925263.
        let b = beta(nb);
        assert!((b - 0.493).abs() < 0.0005, "{b}");
        assert!(close(b, 0.4925263, 1e-6), "{b}");
    }

    #[test]
    fn flexural_strength_by_hand() {
        // √0.0272525 = 0.1650833; 5.88·that = 0.9706898; exp(−0.9706898) = 0.3788216;
        // ·1.76 MPa = 0.666726 MPa.
        let sf = flexural_strength(0.0272525);
        assert!(close(sf, 0.666726e6, 1e-5), "{sf}");
        assert_eq!(flexural_strength(0.0), 1.76e6);
    }

    #[test]
    fn compressive_strength_by_hand() {
        // ε̇ = 1e-3: 1e-3^0.22 = 10^-0.66 = 0.2187762; ·37 = 8.094720 MPa;
        // √(27.2525/270) = √0.1009352 = 0.3177031; ·(1 − that) = 5.522999 MPa.
        let sc = compressive_strength(0.0272525, 1e-3);
        assert!(close(sc, 5.523002e6, 1e-5), "{sc}");
        assert_eq!(compressive_strength(0.3, 1e-3), 0.0);
    }

    #[test]
    fn inverses_round_trip() {
        for nb in [0.0, 1e-4, 0.0272525, 0.1, 0.25] {
            let back = brine_volume_from_flexural(flexural_strength(nb)).unwrap();
            assert!((back - nb).abs() < 1e-12, "{nb} -> {back}");
            for rate in [1e-7, 1e-3, 1e-1] {
                let back =
                    brine_volume_from_compressive(compressive_strength(nb, rate), rate).unwrap();
                assert!((back - nb).abs() < 1e-12, "{nb} at {rate} -> {back}");
            }
        }
    }

    #[test]
    fn temperatures_outside_validity_are_errors() {
        for t in [
            -25.0,
            -0.2,
            -22.91,
            -0.49,
            0.0,
            5.0,
            f64::NAN,
            f64::NEG_INFINITY,
        ] {
            assert!(
                matches!(
                    brine_volume_ppt(t, 5.0),
                    Err(IcePropertyError::TemperatureOutOfRange { .. })
                ),
                "T = {t}"
            );
        }
        assert!(brine_volume_ppt(-22.9, 5.0).is_ok());
        assert!(brine_volume_ppt(-0.5, 5.0).is_ok());
        let msg = brine_volume_ppt(-25.0, 5.0).unwrap_err().to_string();
        assert!(msg.contains("-25") && msg.contains("-22.9"), "{msg}");
    }

    #[test]
    fn inverse_inputs_outside_range_are_errors() {
        assert!(brine_volume_from_flexural(0.0).is_err());
        assert!(brine_volume_from_flexural(1.8e6).is_err());
        assert!(brine_volume_from_flexural(f64::NAN).is_err());
        assert!(brine_volume_from_compressive(9e6, 1e-3).is_err());
        assert!(brine_volume_from_compressive(1e6, 0.0).is_err());
        assert!(brine_volume_ppt(-10.0, -1.0).is_err());
    }
}
