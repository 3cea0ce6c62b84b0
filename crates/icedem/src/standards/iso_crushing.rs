//! Global ice crushing load on a vertical structure, ISO 19906:2010 A.8.2.4.3.
//!
//! F_G = p_G·h·w,  p_G = C_R·(h/h1)^n·(w/h)^m,  h1 = 1 m,  m = −0.16,
//! n = −0.5 + h/5 for h < 1 m and n = −0.3 for h ≥ 1 m.

use super::{positive, Breakdown, StandardError};

/// Inputs of the ISO 19906 global crushing formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoCrushingInput {
    /// Ice thickness h [m] (`--h`).
    pub h: f64,
    /// Structure width at the waterline w [m] (`--w`).
    pub w: f64,
    /// Ice strength coefficient C_R [Pa] (`--cr`), regionally about 1–3 MPa.
    pub cr: f64,
}

/// Global crushing load, ISO 19906:2010 A.8.2.4.3 (eq. A.8-20/21). Terms: `h1`, `n`, `m`,
/// `w/h`, `p_G`; total F_G [N].
pub fn iso_crushing(input: &IsoCrushingInput) -> Result<Breakdown, StandardError> {
    let h = positive("--h", input.h)?;
    let w = positive("--w", input.w)?;
    let cr = positive("--cr", input.cr)?;
    let mut b = Breakdown::new("iso-crushing");
    let h1 = b.push("h1", "reference thickness", 1.0, "m");
    let n = b.push(
        "n",
        "thickness exponent: -0.5 + h/5 for h < 1 m, -0.3 otherwise",
        if h < 1.0 { -0.5 + h / 5.0 } else { -0.3 },
        "-",
    );
    let m = b.push("m", "aspect-ratio exponent", -0.16, "-");
    let aspect = b.push("w/h", "aspect ratio", w / h, "-");
    let p_g = b.push(
        "p_G",
        "global average ice pressure C_R (h/h1)^n (w/h)^m",
        cr * (h / h1).powf(n) * aspect.powf(m),
        "Pa",
    );
    b.total = p_g * h * w;
    b.checked(&[("--h", input.h), ("--w", input.w), ("--cr", input.cr)])
}

#[cfg(test)]
// Hand-computed values are written with all the digits the computation gave.
#[allow(clippy::excessive_precision)]
mod tests {
    use super::*;

    use crate::standards::assert_close as close;

    #[test]
    fn thin_ice_by_hand() {
        // h = 0.5 m, w = 10 m, C_R = 2.8 MPa → n = −0.5 + 0.5/5 = −0.4, m = −0.16, w/h = 20,
        // p_G = 2.8e6 · 0.5^−0.4 · 20^−0.16 = 2.8e6 · 1.3195079107728942 · 0.6192060638168891
        //     = 2 287 732.438893806 Pa,  F_G = p_G · 0.5 · 10 = 11 438 662.194469031 N.
        let b = iso_crushing(&IsoCrushingInput {
            h: 0.5,
            w: 10.0,
            cr: 2.8e6,
        })
        .unwrap();
        assert_eq!(b.method, "iso-crushing");
        close(b.term("n").unwrap(), -0.4);
        close(b.term("m").unwrap(), -0.16);
        close(b.term("w/h").unwrap(), 20.0);
        close(b.term("p_G").unwrap(), 2_287_732.438893806);
        close(b.total, 11_438_662.194469031);
    }

    #[test]
    fn thick_ice_by_hand() {
        // h = 1.5 m, w = 10 m, C_R = 1.8 MPa → n = −0.3,
        // p_G = 1.8e6 · 1.5^−0.3 · (10/1.5)^−0.16 = 1 176 575.305119119 Pa,
        // F_G = p_G · 1.5 · 10 = 17 648 629.576786786 N.
        let b = iso_crushing(&IsoCrushingInput {
            h: 1.5,
            w: 10.0,
            cr: 1.8e6,
        })
        .unwrap();
        close(b.term("n").unwrap(), -0.3);
        close(b.term("p_G").unwrap(), 1_176_575.305119119);
        close(b.total, 17_648_629.576786786);
    }

    #[test]
    fn n_switches_at_one_metre() {
        let n = |h| {
            iso_crushing(&IsoCrushingInput {
                h,
                w: 10.0,
                cr: 2e6,
            })
            .unwrap()
            .term("n")
        };
        close(n(0.999_999).unwrap(), -0.5 + 0.999_999 / 5.0);
        close(n(1.0).unwrap(), -0.3);
    }

    #[test]
    fn invalid_inputs_name_the_flag() {
        let ok = IsoCrushingInput {
            h: 0.5,
            w: 10.0,
            cr: 2.8e6,
        };
        let flag = |i: IsoCrushingInput| iso_crushing(&i).unwrap_err().flag;
        assert_eq!(flag(IsoCrushingInput { h: 0.0, ..ok }), "--h");
        assert_eq!(flag(IsoCrushingInput { w: -1.0, ..ok }), "--w");
        assert_eq!(flag(IsoCrushingInput { cr: f64::NAN, ..ok }), "--cr");
    }
}
