//! Korzhavin's crushing load on a vertical structure, as used in IEC 61400-3 (Annex E) and
//! Chinese offshore practice.
//!
//! F = I·m·k·σc·D·h,  I = √(1 + 5h/D).

use super::{positive, Breakdown, StandardError};

/// Inputs of Korzhavin's formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KorzhavinInput {
    /// Ice thickness h [m] (`--h`).
    pub h: f64,
    /// Structure width at the waterline D [m] (`--d`).
    pub d: f64,
    /// Uniaxial compressive strength of the ice σc [Pa] (`--sigma-c`).
    pub sigma_c: f64,
    /// Shape factor m [-] (`--m`): 0.9 for a circular face, 1.0 for a flat one.
    pub m: f64,
    /// Contact factor k [-] (`--k`), about 0.3–0.5.
    pub k: f64,
}

/// Korzhavin's formula (IEC 61400-3). Terms: `I`, `m`, `k`; total F [N].
pub fn korzhavin(input: &KorzhavinInput) -> Result<Breakdown, StandardError> {
    let h = positive("--h", input.h)?;
    let d = positive("--d", input.d)?;
    let sigma_c = positive("--sigma-c", input.sigma_c)?;
    let m = positive("--m", input.m)?;
    let k = positive("--k", input.k)?;
    let mut b = Breakdown::new("korzhavin");
    let i = b.push(
        "I",
        "indentation factor sqrt(1 + 5h/D)",
        (1.0 + 5.0 * h / d).sqrt(),
        "-",
    );
    b.push("m", "shape factor", m, "-");
    b.push("k", "contact factor", k, "-");
    b.total = i * m * k * sigma_c * d * h;
    b.checked(&[
        ("--h", input.h),
        ("--d", input.d),
        ("--sigma-c", input.sigma_c),
        ("--m", input.m),
        ("--k", input.k),
    ])
}

#[cfg(test)]
// Hand-computed values are written with all the digits the computation gave.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    use crate::standards::assert_close as close;

    #[test]
    fn by_hand() {
        // h = 0.6 m, D = 8 m, σc = 2.5 MPa, m = 0.9, k = 0.5 → I = √(1 + 3/8) = √1.375
        // = 1.1726039399558574, F = 1.1726039399558574 · 0.9 · 0.5 · 2.5e6 · 8 · 0.6
        // = 6 332 061.27576163 N.
        let b = korzhavin(&KorzhavinInput {
            h: 0.6,
            d: 8.0,
            sigma_c: 2.5e6,
            m: 0.9,
            k: 0.5,
        })
        .unwrap();
        assert_eq!(b.method, "korzhavin");
        close(b.term("I").unwrap(), 1.1726039399558574);
        close(b.term("m").unwrap(), 0.9);
        close(b.term("k").unwrap(), 0.5);
        close(b.total, 6_332_061.27576163);
    }

    #[test]
    fn invalid_inputs_name_the_flag() {
        let ok = KorzhavinInput {
            h: 0.6,
            d: 8.0,
            sigma_c: 2.5e6,
            m: 0.9,
            k: 0.5,
        };
        let flag = |i: KorzhavinInput| korzhavin(&i).unwrap_err().flag;
        assert_eq!(flag(KorzhavinInput { h: -0.1, ..ok }), "--h");
        assert_eq!(flag(KorzhavinInput { d: 0.0, ..ok }), "--d");
        assert_eq!(flag(KorzhavinInput { sigma_c: 0.0, ..ok }), "--sigma-c");
        assert_eq!(flag(KorzhavinInput { m: 0.0, ..ok }), "--m");
        assert_eq!(
            flag(KorzhavinInput {
                k: f64::INFINITY,
                ..ok
            }),
            "--k"
        );
    }
}
