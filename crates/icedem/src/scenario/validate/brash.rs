//! Validation of `[ice.brash]`: the field's rectangle, concentration, the truncated size and
//! thickness distributions and the layer thickness, with the limits the builder keeps to.

use super::{fmt_num, Checker};
use crate::scenario::model::{Bounded, BrashField};
use crate::scenario::raw::RawBrash;

/// Highest surface concentration a brash field may ask for [-]: the shelf packing of
/// the builder (`assemble::brash::generate`) lays sorted pieces row by row and reaches about 0.95 for the size spreads of
/// brash; 0.9 leaves room for the clearances and the row ends.
pub const MAX_CONCENTRATION: f64 = 0.9;
/// Default limits of a piece's size and thickness, in standard deviations from the mean [-]:
/// at ±3σ the truncation changes the mean by nothing and the standard deviation by 1.4 %.
pub const TRUNCATION_STDS: f64 = 3.0;
/// Most pieces one column of the layer may hold [-]: each piece under the top one lifts the
/// column by (ρw − ρi)/ρi of its weight, and past about six (ρi/ρw ≈ 0.88) the top piece
/// would float clear of the water on the pieces below.
pub const MAX_PIECES_DEEP: usize = 6;
/// Pieces per column of a layer `layer_thickness` thick of pieces `thickness_mean` thick
/// [-]: max(1, round(layer/thickness)).
pub fn pieces_deep(layer_thickness: f64, thickness_mean: f64) -> usize {
    ((layer_thickness / thickness_mean).round() as usize).max(1)
}

fn p(k: &str) -> String {
    format!("ice.brash.{k}")
}

/// A truncated normal of `[ice.brash]`: `name` is `size` or `thickness`; its limits default
/// to mean ∓ [`TRUNCATION_STDS`]·σ. `None` when a rule is broken (with an error).
fn bounded(
    c: &mut Checker<'_, '_>,
    name: &str,
    mean: f64,
    variance: f64,
    min: Option<f64>,
    max: Option<f64>,
) -> Option<Bounded> {
    let (km, kv, klo, khi) = (
        p(&format!("{name}_mean")),
        p(&format!("{name}_variance")),
        p(&format!("{name}_min")),
        p(&format!("{name}_max")),
    );
    let mean = c.finite(&km, mean);
    c.positive(&km, mean);
    let variance = c.finite(&kv, variance);
    c.non_negative(&kv, variance);
    if !c.ok(&[&km, &kv]) {
        return None;
    }
    let std = variance.sqrt();
    let lo = c.or_default(&klo, min, mean - TRUNCATION_STDS * std);
    let hi = c.or_default(&khi, max, mean + TRUNCATION_STDS * std);
    if c.ok(&[&klo]) && (lo.is_nan() || lo <= 0.0) {
        c.err(
            &klo,
            format!(
                "must be > 0 (a piece of no {name}); by default it is {name}_mean − \
                 {TRUNCATION_STDS}·√{name}_variance: give it"
            ),
        );
    }
    if c.ok(&[&klo]) && lo > mean {
        c.err(&klo, format!("must be ≤ {km} = {}", fmt_num(mean)));
    }
    if c.ok(&[&khi]) && (hi.is_nan() || hi < mean) {
        c.err(&khi, format!("must be ≥ {km} = {}", fmt_num(mean)));
    }
    c.ok(&[&klo, &khi]).then_some(Bounded {
        mean,
        variance,
        min: lo,
        max: hi,
    })
}

/// The checked brash field, or `None` with the errors.
pub(super) fn brash(c: &mut Checker<'_, '_>, b: &RawBrash) -> Option<BrashField> {
    let plain = BrashField::from_keys(c, b);
    let length = c.finite(&p("length"), b.length);
    c.positive(&p("length"), length);
    let width = c.finite(&p("width"), b.width);
    c.positive(&p("width"), width);
    for (i, x) in b.position.iter().enumerate() {
        let k = format!("ice.brash.position[{i}]");
        c.finite(&k, *x);
        c.in_domain(&k, *x);
    }
    let [x0, y0] = b.position;
    c.reach_in_domain(&p("length"), "ice.brash.position[0]", x0, length, "x");
    c.reach_in_domain(&p("width"), "ice.brash.position[1]", y0, width, "y");
    let conc = c.finite(&p("concentration"), b.concentration);
    if c.ok(&[&p("concentration")]) && !(conc > 0.0 && conc <= MAX_CONCENTRATION) {
        c.err(
            &p("concentration"),
            format!(
                "must lie in 0 < C ≤ {MAX_CONCENTRATION}: denser, the pieces cannot be laid \
                 without overlap"
            ),
        );
    }
    let size = bounded(
        c,
        "size",
        b.size_mean,
        b.size_variance,
        b.size_min,
        b.size_max,
    );
    let thickness = bounded(
        c,
        "thickness",
        b.thickness_mean,
        b.thickness_variance,
        b.thickness_min,
        b.thickness_max,
    );
    if let Some(size) = &size {
        let smaller = length.min(width);
        if c.ok(&[&p("length"), &p("width"), &p("size_max")]) && size.max >= smaller {
            c.err(
                &p("size_max"),
                format!(
                    "must be < min(ice.brash.length, ice.brash.width) = {}: every piece must \
                     fit in the field",
                    fmt_num(smaller)
                ),
            );
        }
    }
    let layer = match (b.layer_thickness, &thickness) {
        (Some(h), _) => c.finite(&p("layer_thickness"), h),
        (None, Some(t)) => c.or_default(&p("layer_thickness"), None, t.mean),
        (None, None) => f64::NAN,
    };
    if b.layer_thickness.is_some() {
        c.positive(&p("layer_thickness"), layer);
    }
    if let Some(t) = &thickness {
        if c.ok(&[&p("layer_thickness")]) && layer > 0.0 {
            let deep = pieces_deep(layer, t.mean);
            if deep > MAX_PIECES_DEEP {
                c.err(
                    &p("layer_thickness"),
                    format!(
                        "gives {deep} pieces per column (round(layer_thickness / \
                         thickness_mean = {})); at most {MAX_PIECES_DEEP}: deeper, the top \
                         piece of a column is lifted out of the water by the pieces under it",
                        fmt_num(t.mean)
                    ),
                );
            }
        }
    }
    let keys = [
        "length",
        "width",
        "position[0]",
        "position[1]",
        "concentration",
        "layer_thickness",
        "max_particles_across",
        "velocity[0]",
        "velocity[1]",
        "velocity[2]",
        "size_max",
    ];
    let keys: Vec<String> = keys.iter().map(|k| p(k)).collect();
    let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
    if !c.ok(&keys) {
        return None;
    }
    let (size, thickness) = (size?, thickness?);
    Some(BrashField {
        length,
        width,
        position: b.position,
        concentration: conc,
        size_mean: size.mean,
        size_variance: size.variance,
        size_min: size.min,
        size_max: size.max,
        thickness_mean: thickness.mean,
        thickness_variance: thickness.variance,
        thickness_min: thickness.min,
        thickness_max: thickness.max,
        layer_thickness: layer,
        ..plain
    })
}
