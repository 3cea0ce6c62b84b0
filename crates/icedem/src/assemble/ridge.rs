//! A first-year ridge as particles (SPEC §1.1): a bonded consolidated layer at the water line,
//! with a rubble sail above it and a rubble keel below it.
//!
//! # Geometry
//! The ridge axis runs along y, from `position[1]` to `position[1] + length`, at
//! x = `position[0]`; z = 0 is the water line. The cross-section (x–z) is symmetric about the
//! axis. With d the particle diameter and ρi/ρw the `draft_ratio`:
//!
//! - **Consolidated layer**: a slab of modelled thickness hc = nc·d, nc = round(hc,input/d) ≥ 1
//!   (rounded like the layers of a level sheet, see `level_ice`), floating at its hydrostatic
//!   draft: bottom zb = −(ρi/ρw)·hc, top zt = zb + hc. Its width is the keel's top width W.
//! - **Keel**: a trapezoid from zb down to z = −K (K = `keel_depth`), bottom width b
//!   (`keel_bottom_width`), sides at β (`keel_angle`) from the horizontal, so its top width is
//!   W = b + 2·(K − ρi/ρw·hc)/tan β and its half-width at height z is b/2 + (z + K)/tan β.
//! - **Sail**: a triangle on the consolidated layer up to z = H (`sail_height`), sides at α
//!   (`sail_angle`): base width 2·(H − zt)/tan α, clipped to |x| ≤ W/2 where wider (a
//!   pentagon then), so its half-width at height z is min(W/2, (H − z)/tan α).
//! - Along y the ridge is modelled as ny·d long, ny = round(length/d) ≥ 1, like the extents
//!   of a level sheet; section volumes are cross-section area × ny·d.
//!
//! Impossible geometry is a [`RidgeError`]: sides steeper than vertical (β or α outside
//! (0, 90°]: the section would overhang and, for large angles, get negative widths), a keel
//! that does not reach below the consolidated layer (K < ρi/ρw·hc), a sail below the layer's
//! top (H < zt), non-positive sizes, a porosity outside [0, 1).
//!
//! # Particles
//! Every particle sits at (or within a jitter of) a site of one cubic lattice of spacing d:
//! x = `position[0]` + i·d (i any integer: one column on the axis), y = `position[1]` +
//! (j + ½)·d, z = zb + (k + ½)·d (k any integer). Consolidated particles fill columns
//! |i| ≤ m, m = round((W/d − 1)/2) ≥ 0, so the layer is (2m + 1)·d wide (within d of W), radius
//! d/2, cell volume d³, no jitter. Rubble (sail, keel) takes the sites whose centre lies inside
//! its part's cross-section (1e-9·d tolerance), keeps exactly round((1 − φ)·V/d³) of them chosen
//! at random (V the section volume, φ the target porosity; at most all sites, so a target below
//! what the lattice resolves gives the lattice's own porosity) and jitters each by a uniform
//! offset in [−0.05·d, 0.05·d] per axis. Rubble radius is 0.45·d: face neighbours stay
//! ≥ 0.9·d apart after jitter and rubble–consolidated pairs ≥ 0.95·d, so nothing overlaps.
//! Each rubble particle represents a block of volume d³, so porosity = 1 − N·d³/V.
//!
//! # Resolution
//! The ridge reproduces its input to within one diameter (sail height, keel depth, layer
//! thickness and width, keel flanks) when each rubble part is resolved: at least ~3·d wide
//! (the keel on average, the sail at its base) and ~20 or more lattice rows long in y. A part
//! thinner than d still gets its axis column of sites while its volume asks for fewer
//! particles, so the thinning may remove its tip; one under d/2 tall has no sites at all.
//!
//! # Embedding in level ice
//! A cubic level sheet built by `level_ice::lattice` with the same d and `draft_ratio` shares
//! the consolidated layer's lattice planes (see [`is_aligned_with`]) when
//! - round(ice thickness/d) = nc (the same modelled thickness, hence the same z planes),
//! - (`position[0]` − ice x origin)/d − ½ is an integer (its x centres, origin + (i + ½)·d,
//!   fall on the ridge columns `position[0]` + i·d), and
//! - (`position[1]` − ice y origin)/d is an integer.
//!
//! Then the level-ice particles the consolidated layer replaces are exactly those with
//! |x − `position[0]`| < `consolidated_width`/2 and `position[1]` < y < `position[1]` + ny·d
//! (a margin of d/2 on either side of each test, so rounding cannot flip one); the remaining
//! level-ice neighbours touch the layer's edge columns at one diameter and bond like the sheet.
//! Rubble stays one layer spacing above or below the sheet's planes, so it never overlaps it.

use crate::scenario::{LevelIce, Packing, Ridge};
use glam::DVec3;
use rand::{Rng, SeedableRng};

/// Most particles a ridge may have [-]: a bound on memory (about 40 bytes each here, more in a
/// model), reached only by a particle diameter far too small for the ridge.
pub const MAX_PARTICLES: usize = 50_000_000;

/// Rubble jitter as a fraction of d [-]: breaks the lattice's regularity while 2·0.05·d plus
/// the rubble diameter 0.9·d still fits one lattice spacing.
const JITTER: f64 = 0.05;
/// Rubble radius as a fraction of d [-].
const RUBBLE_RADIUS: f64 = 0.45;

/// Which part of a ridge a particle belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RidgePart {
    /// Rubble above the consolidated layer.
    Sail,
    /// The refrozen layer at the water line, bonded like level ice.
    Consolidated,
    /// Rubble below the consolidated layer.
    Keel,
}

/// The particles of one ridge before they join a model: consolidated layer first (by layer,
/// then y, then x), then keel, then sail (each by lattice layer, then y, then x).
#[derive(Debug, Clone, PartialEq)]
pub struct RidgeParticles {
    /// Particle centres [m].
    pub positions: Vec<DVec3>,
    /// Particle radii [m]: d/2 in the consolidated layer, 0.45·d in the rubble.
    pub radii: Vec<f64>,
    /// Part of each particle.
    pub parts: Vec<RidgePart>,
    /// Represented volume of each particle [m³]: d³ (its lattice cell or rubble block).
    pub cell_volume: Vec<f64>,
    /// Lattice spacing d [m] (the particle diameter; also the represented prism height).
    pub layer_spacing: f64,
    /// Modelled consolidated-layer width (2m + 1)·d [m], within d of the keel's top width.
    pub consolidated_width: f64,
    /// Consolidated layer's (bottom, top) [m], z = 0 at the water line.
    pub z_consolidated: (f64, f64),
}

/// Why a ridge cannot be laid out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RidgeError {
    /// An input outside its range.
    #[error("{field} = {value} must be {expected}")]
    OutOfRange {
        /// Key of the input.
        field: &'static str,
        /// Given value [unit of the input].
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// The keel ends above the consolidated layer's bottom.
    #[error("ice.ridge.keel_depth = {keel_depth} m is shallower than the consolidated layer's draft {draft:.4} m (ρi/ρw × {thickness:.4} m modelled thickness): the keel must reach below the layer")]
    KeelAboveConsolidated {
        /// Keel depth [m].
        keel_depth: f64,
        /// Consolidated layer's draft [m].
        draft: f64,
        /// Modelled consolidated-layer thickness [m].
        thickness: f64,
    },
    /// The sail ends below the consolidated layer's top.
    #[error("ice.ridge.sail_height = {sail_height} m is below the consolidated layer's freeboard {freeboard:.4} m: the sail must reach above the layer")]
    SailBelowConsolidated {
        /// Sail height [m].
        sail_height: f64,
        /// Consolidated layer's top above the water line [m].
        freeboard: f64,
    },
    /// The particle diameter is too small for the ridge's size.
    #[error("the ridge would have up to {estimate:.3e} particles, more than {limit}: increase ice.ridge.particle_diameter")]
    TooManyParticles {
        /// Upper estimate of the particle count [-].
        estimate: f64,
        /// The limit [-].
        limit: usize,
    },
}

/// The cross-section of a validated ridge (see the module doc for the symbols).
#[derive(Debug, Clone, Copy)]
struct Section {
    /// d [m].
    d: f64,
    /// Axis x [m].
    x0: f64,
    /// Smallest y [m].
    y0: f64,
    /// ny [-].
    ny: usize,
    /// nc [-].
    layers: usize,
    /// zb [m].
    z_bottom: f64,
    /// zt [m].
    z_top: f64,
    /// W [m].
    width: f64,
    /// b [m].
    keel_bottom: f64,
    /// K [m].
    keel_depth: f64,
    /// 1/tan β [-].
    keel_run: f64,
    /// H [m].
    sail_height: f64,
    /// 1/tan α [-].
    sail_run: f64,
}

impl Section {
    fn new(r: &Ridge, draft_ratio: f64) -> Result<Self, RidgeError> {
        let out = |field, value, expected| RidgeError::OutOfRange {
            field,
            value,
            expected,
        };
        let positive = |field, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(value)
            } else {
                Err(out(field, value, "finite and > 0"))
            }
        };
        // A vertical side (90°) is a limit still meaningful; anything steeper overhangs.
        // The 1e-12 lets a degree value converted to radians land on 90° exactly.
        let angle = |field, value: f64| {
            if value.is_finite()
                && value > 0.0
                && value <= std::f64::consts::FRAC_PI_2 * (1.0 + 1e-12)
            {
                Ok(value.min(std::f64::consts::FRAC_PI_2))
            } else {
                Err(out(
                    field,
                    value,
                    "an angle in (0, π/2] rad from the horizontal: a steeper side overhangs",
                ))
            }
        };
        let d = positive("ice.ridge.particle_diameter", r.particle_diameter)?;
        let length = positive("ice.ridge.length", r.length)?;
        let thickness = positive("ice.ridge.consolidated_thickness", r.consolidated_thickness)?;
        let keel_depth = positive("ice.ridge.keel_depth", r.keel_depth)?;
        let keel_angle = angle("ice.ridge.keel_angle", r.keel_angle)?;
        let sail_angle = angle("ice.ridge.sail_angle", r.sail_angle)?;
        if !(r.keel_bottom_width.is_finite() && r.keel_bottom_width >= 0.0) {
            return Err(out(
                "ice.ridge.keel_bottom_width",
                r.keel_bottom_width,
                "finite and ≥ 0",
            ));
        }
        if !r.sail_height.is_finite() {
            return Err(out("ice.ridge.sail_height", r.sail_height, "finite"));
        }
        if !(r.rubble_porosity.is_finite() && (0.0..1.0).contains(&r.rubble_porosity)) {
            return Err(out(
                "ice.ridge.rubble_porosity",
                r.rubble_porosity,
                "in [0, 1)",
            ));
        }
        if !(draft_ratio.is_finite() && draft_ratio > 0.0 && draft_ratio < 1.0) {
            return Err(out(
                "ice density / water density",
                draft_ratio,
                "in (0, 1) so the ice floats",
            ));
        }
        for (field, value) in [
            ("ice.ridge.position[0]", r.position[0]),
            ("ice.ridge.position[1]", r.position[1]),
        ] {
            if !value.is_finite() {
                return Err(out(field, value, "finite"));
            }
        }

        let count = |extent: f64| ((extent / d).round() as usize).max(1);
        let layers = count(thickness);
        let ny = count(length);
        let modelled = layers as f64 * d;
        let z_bottom = -draft_ratio * modelled;
        let z_top = z_bottom + modelled;
        if keel_depth < -z_bottom {
            return Err(RidgeError::KeelAboveConsolidated {
                keel_depth,
                draft: -z_bottom,
                thickness: modelled,
            });
        }
        if r.sail_height < z_top {
            return Err(RidgeError::SailBelowConsolidated {
                sail_height: r.sail_height,
                freeboard: z_top,
            });
        }
        let keel_run = 1.0 / keel_angle.tan();
        let width = r.keel_bottom_width + 2.0 * (keel_depth + z_bottom) * keel_run;
        let s = Section {
            d,
            x0: r.position[0],
            y0: r.position[1],
            ny,
            layers,
            z_bottom,
            z_top,
            width,
            keel_bottom: r.keel_bottom_width,
            keel_depth,
            keel_run,
            sail_height: r.sail_height,
            sail_run: 1.0 / sail_angle.tan(),
        };
        // Bound the lattice before enumerating it: columns × rows × ny sites at most.
        let columns = s.width / d + 3.0;
        let rows = (r.sail_height + keel_depth) / d + 3.0;
        let estimate = columns * rows * ny as f64;
        if estimate > MAX_PARTICLES as f64 {
            return Err(RidgeError::TooManyParticles {
                estimate,
                limit: MAX_PARTICLES,
            });
        }
        Ok(s)
    }

    /// Half-width of a part's cross-section at height z, or None outside its z range [m].
    fn half_width(&self, part: RidgePart, z: f64) -> Option<f64> {
        let tol = 1e-9 * self.d;
        match part {
            RidgePart::Consolidated => {
                (z >= self.z_bottom - tol && z <= self.z_top + tol).then_some(0.5 * self.width)
            }
            RidgePart::Keel => (z >= -self.keel_depth - tol && z <= self.z_bottom + tol)
                .then(|| 0.5 * self.keel_bottom + (z + self.keel_depth).max(0.0) * self.keel_run),
            RidgePart::Sail => (z >= self.z_top - tol && z <= self.sail_height + tol)
                .then(|| (0.5 * self.width).min((self.sail_height - z).max(0.0) * self.sail_run)),
        }
    }

    /// Cross-section area of a part [m²].
    fn area(&self, part: RidgePart) -> f64 {
        match part {
            RidgePart::Consolidated => self.width * (self.z_top - self.z_bottom),
            RidgePart::Keel => {
                0.5 * (self.keel_bottom + self.width) * (self.keel_depth + self.z_bottom)
            }
            RidgePart::Sail => {
                let h = self.sail_height - self.z_top;
                let half_base = h * self.sail_run;
                if half_base <= 0.5 * self.width {
                    h * half_base
                } else {
                    // Clipped: full width up to where the flanks meet |x| = W/2, then a
                    // triangle of base W and height (W/2)·tan α.
                    self.width * h - 0.25 * self.width * self.width / self.sail_run
                }
            }
        }
    }

    /// Section volume of a part: area × modelled length ny·d [m³].
    fn volume(&self, part: RidgePart) -> f64 {
        self.area(part) * self.ny as f64 * self.d
    }

    /// Lattice sites of a rubble part whose centres lie inside its cross-section, as
    /// (x offset from the axis, z, y column j) [m, m, -], by layer, then j, then x.
    fn rubble_sites(&self, part: RidgePart) -> Vec<(f64, f64, usize)> {
        let d = self.d;
        let tol = 1e-9 * d;
        // Layers grow away from the consolidated layer: down for the keel, up for the sail.
        let (start, step) = match part {
            RidgePart::Keel => (self.z_bottom - 0.5 * d, -d),
            _ => (self.z_top + 0.5 * d, d),
        };
        let mut sites = Vec::new();
        for k in 0.. {
            let z = start + k as f64 * step;
            let Some(half) = self.half_width(part, z) else {
                break;
            };
            let n = ((half + tol) / d).floor() as i64;
            for j in 0..self.ny {
                sites.extend((-n..=n).map(|i| (i as f64 * d, z, j)));
            }
        }
        sites
    }
}

/// Lays out the particles of a ridge (see the module doc for geometry and alignment);
/// `draft_ratio` = ρi/ρw [-]; the rubble is the same for the same `seed`.
pub fn layout(r: &Ridge, draft_ratio: f64, seed: u64) -> Result<RidgeParticles, RidgeError> {
    let s = Section::new(r, draft_ratio)?;
    let d = s.d;
    let cell = d * d * d;
    let y = |j: usize| s.y0 + (j as f64 + 0.5) * d;
    let mut p = RidgeParticles {
        positions: Vec::new(),
        radii: Vec::new(),
        parts: Vec::new(),
        cell_volume: Vec::new(),
        layer_spacing: d,
        consolidated_width: 0.0,
        z_consolidated: (s.z_bottom, s.z_top),
    };

    // The odd column count nearest W/d (a column on the axis, like the rubble); at least one
    // column however narrow W is.
    let m = ((s.width / d - 1.0) / 2.0).round().max(0.0) as i64;
    p.consolidated_width = (2 * m + 1) as f64 * d;
    for k in 0..s.layers {
        let z = s.z_bottom + (k as f64 + 0.5) * d;
        for j in 0..s.ny {
            for i in -m..=m {
                p.positions.push(DVec3::new(s.x0 + i as f64 * d, y(j), z));
                p.radii.push(0.5 * d);
                p.parts.push(RidgePart::Consolidated);
                p.cell_volume.push(cell);
            }
        }
    }

    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let jitter = JITTER * d;
    for part in [RidgePart::Keel, RidgePart::Sail] {
        let sites = s.rubble_sites(part);
        let target = (1.0 - r.rubble_porosity) * s.volume(part) / cell;
        let keep = (target.round().max(0.0) as usize).min(sites.len());
        // Exactly `keep` sites rather than a coin per site: the porosity then hits the target
        // to within one site instead of to within the binomial scatter.
        let mut chosen = rand::seq::index::sample(&mut rng, sites.len(), keep).into_vec();
        chosen.sort_unstable();
        for index in chosen {
            let (x, z, j) = sites[index];
            let offset = DVec3::new(
                rng.random_range(-jitter..=jitter),
                rng.random_range(-jitter..=jitter),
                rng.random_range(-jitter..=jitter),
            );
            p.positions.push(DVec3::new(s.x0 + x, y(j), z) + offset);
            p.radii.push(RUBBLE_RADIUS * d);
            p.parts.push(part);
            p.cell_volume.push(cell);
        }
    }
    Ok(p)
}

/// Particles [`layout`] gives ridge `r` [-], from its cross-section without laying them
/// out: the consolidated layer's columns × layers × rows, and round((1 − φ)·V/d³) for sail and
/// keel (the rubble keeps at most that many of its sites). The same geometry errors as
/// [`layout`].
pub fn count(r: &Ridge, draft_ratio: f64) -> Result<f64, RidgeError> {
    let s = Section::new(r, draft_ratio)?;
    let d = s.d;
    let columns = 2.0 * ((s.width / d - 1.0) / 2.0).round().max(0.0) + 1.0;
    let consolidated = columns * s.layers as f64 * s.ny as f64;
    let rubble: f64 = [RidgePart::Keel, RidgePart::Sail]
        .iter()
        .map(|&part| {
            ((1.0 - r.rubble_porosity) * s.volume(part) / (d * d * d))
                .round()
                .max(0.0)
        })
        .sum();
    Ok(consolidated + rubble)
}

/// Porosity of one part [-]: 1 − Σ represented volume of its particles / its section volume
/// (area × modelled length ny·d). NaN where the ridge is invalid or the part's section is
/// empty (a sail of zero height).
pub fn porosity(p: &RidgeParticles, part: RidgePart, r: &Ridge, draft_ratio: f64) -> f64 {
    let Ok(s) = Section::new(r, draft_ratio) else {
        return f64::NAN;
    };
    let represented: f64 = p
        .parts
        .iter()
        .zip(&p.cell_volume)
        .filter(|(q, _)| **q == part)
        .map(|(_, v)| v)
        .sum();
    let volume = s.volume(part);
    if volume > 0.0 {
        1.0 - represented / volume
    } else {
        f64::NAN
    }
}

/// Whether a level sheet shares the ridge's consolidated lattice planes (module doc,
/// "Embedding in level ice"), to within 1e-6·d, when both are built with the same draft ratio.
pub fn is_aligned_with(r: &Ridge, ice: &LevelIce) -> bool {
    let d = r.particle_diameter;
    let whole = |v: f64| (v - v.round()).abs() < 1e-6;
    let layers = |h: f64| ((h / d).round() as i64).max(1);
    d > 0.0
        && ice.packing == Packing::Cubic
        && (ice.particle_diameter - d).abs() <= 1e-9 * d
        && layers(ice.thickness) == layers(r.consolidated_thickness)
        && whole((r.position[0] - ice.position[0]) / d - 0.5)
        && whole((r.position[1] - ice.position[1]) / d)
}

#[cfg(test)]
mod tests {
    // Rule pinned: a ridge's particles reproduce its input cross-section to within one
    // diameter, its rubble hits the target porosity, nothing overlaps, the same seed gives the
    // same ridge, the consolidated layer sits on the level-ice lattice, bad geometry is an error.
    use super::*;
    use crate::assemble::level_ice;
    use proptest::prelude::*;

    const RATIO: f64 = 0.9;

    /// A ridge of field-like proportions, big enough that one rubble site is < 1% of a part.
    fn ridge() -> Ridge {
        Ridge {
            length: 10.0,
            position: [3.0, -2.0],
            sail_height: 2.0,
            sail_angle: 25f64.to_radians(),
            consolidated_thickness: 1.5,
            keel_depth: 8.0,
            keel_bottom_width: 10.0,
            keel_angle: 30f64.to_radians(),
            particle_diameter: 0.5,
            rubble_cohesion: 1e3,
            rubble_friction_angle: 30f64.to_radians(),
            rubble_porosity: 0.3,
            consolidated_compressive_strength: 2e6,
            velocity: DVec3::ZERO,
        }
    }

    /// A small ridge for the brute-force overlap loop.
    fn small_ridge() -> Ridge {
        Ridge {
            length: 3.0,
            sail_height: 1.6,
            consolidated_thickness: 1.0,
            keel_depth: 3.0,
            keel_bottom_width: 2.0,
            ..ridge()
        }
    }

    /// The section corners the module doc defines, computed here from the inputs alone:
    /// consolidated (bottom, top) and one convex polygon (x from the axis, z) per part, CCW.
    struct Geometry {
        z_bottom: f64,
        top_width: f64,
        keel: Vec<(f64, f64)>,
        consolidated: Vec<(f64, f64)>,
        sail: Vec<(f64, f64)>,
    }

    fn geometry(r: &Ridge, ratio: f64) -> Geometry {
        let d = r.particle_diameter;
        let hc = (r.consolidated_thickness / d).round().max(1.0) * d;
        let (zb, zt) = (-ratio * hc, (1.0 - ratio) * hc);
        let (b, k, h) = (r.keel_bottom_width, r.keel_depth, r.sail_height);
        let w = b + 2.0 * (k + zb) / r.keel_angle.tan();
        let half_base = (h - zt) / r.sail_angle.tan();
        let sail = if half_base <= 0.5 * w {
            vec![(-half_base, zt), (half_base, zt), (0.0, h)]
        } else {
            let z1 = h - 0.5 * w * r.sail_angle.tan();
            vec![
                (-0.5 * w, zt),
                (0.5 * w, zt),
                (0.5 * w, z1),
                (0.0, h),
                (-0.5 * w, z1),
            ]
        };
        Geometry {
            z_bottom: zb,
            top_width: w,
            keel: vec![(-0.5 * b, -k), (0.5 * b, -k), (0.5 * w, zb), (-0.5 * w, zb)],
            consolidated: vec![(-0.5 * w, zb), (0.5 * w, zb), (0.5 * w, zt), (-0.5 * w, zt)],
            sail,
        }
    }

    impl Geometry {
        fn polygon(&self, part: RidgePart) -> &[(f64, f64)] {
            match part {
                RidgePart::Sail => &self.sail,
                RidgePart::Consolidated => &self.consolidated,
                RidgePart::Keel => &self.keel,
            }
        }
    }

    /// Shoelace area of a polygon [m²].
    fn area(poly: &[(f64, f64)]) -> f64 {
        let n = poly.len();
        0.5 * (0..n)
            .map(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
    }

    /// Distance from a point to a convex CCW polygon, 0 inside [m].
    fn distance(poly: &[(f64, f64)], p: (f64, f64)) -> f64 {
        let n = poly.len();
        let edges = (0..n).map(|i| (poly[i], poly[(i + 1) % n]));
        let inside = edges
            .clone()
            .all(|(a, b)| (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0) >= 0.0);
        if inside {
            return 0.0;
        }
        edges
            .map(|(a, b)| {
                let (ex, ez) = (b.0 - a.0, b.1 - a.1);
                let len2 = ex * ex + ez * ez;
                let t = if len2 > 0.0 {
                    (((p.0 - a.0) * ex + (p.1 - a.1) * ez) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                ((p.0 - a.0 - t * ex).powi(2) + (p.1 - a.1 - t * ez).powi(2)).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn of(p: &RidgeParticles, part: RidgePart) -> impl Iterator<Item = (DVec3, f64)> + '_ {
        (0..p.positions.len())
            .filter(move |&i| p.parts[i] == part)
            .map(|i| (p.positions[i], p.radii[i]))
    }

    /// Checks the "within one diameter" rules on sail height, keel depth, consolidated
    /// thickness and width, keel bottom and top widths; returns the first failure.
    fn dimension_errors(r: &Ridge, ratio: f64, p: &RidgeParticles) -> Result<(), String> {
        let d = r.particle_diameter;
        let g = geometry(r, ratio);
        let top = p.positions.iter().zip(&p.radii).map(|(q, r)| q.z + r);
        let bottom = p.positions.iter().zip(&p.radii).map(|(q, r)| q.z - r);
        let top = top.fold(f64::NEG_INFINITY, f64::max);
        let bottom = bottom.fold(f64::INFINITY, f64::min);
        let c = || of(p, RidgePart::Consolidated);
        let c_top = c().map(|(q, r)| q.z + r).fold(f64::NEG_INFINITY, f64::max);
        let c_bottom = c().map(|(q, r)| q.z - r).fold(f64::INFINITY, f64::min);
        let c_right = c().map(|(q, r)| q.x + r).fold(f64::NEG_INFINITY, f64::max);
        let c_left = c().map(|(q, r)| q.x - r).fold(f64::INFINITY, f64::min);
        // Keel flanks: snap each particle to its lattice site (jitter ≤ 0.05·d is pinned
        // elsewhere), take each layer's outer cell edge and carry it down (bottom width) or
        // up (top width) along the input slope; the layer mean is the measured width.
        let cot = 1.0 / r.keel_angle.tan();
        let mut rows: std::collections::BTreeMap<i64, f64> = Default::default();
        for (q, _) in of(p, RidgePart::Keel) {
            let k = ((g.z_bottom - q.z) / d - 0.5).round() as i64;
            let i = ((q.x - r.position[0]) / d).round().abs();
            let e = rows.entry(k).or_insert(0.0);
            *e = e.max(i * d + 0.5 * d);
        }
        let mut checks = vec![
            ("sail height", top, r.sail_height),
            ("keel depth", -bottom, r.keel_depth),
            (
                "consolidated thickness",
                c_top - c_bottom,
                r.consolidated_thickness,
            ),
            ("consolidated width", c_right - c_left, g.top_width),
            (
                "reported consolidated width",
                p.consolidated_width,
                g.top_width,
            ),
        ];
        if !rows.is_empty() {
            let n = rows.len() as f64;
            let z = |k: i64| g.z_bottom - (k as f64 + 0.5) * d;
            let bottom_w = rows
                .iter()
                .map(|(&k, e)| 2.0 * (e - (z(k) + r.keel_depth) * cot));
            let top_w = rows
                .iter()
                .map(|(&k, e)| 2.0 * (e + (g.z_bottom - z(k)) * cot));
            checks.push((
                "keel bottom width",
                bottom_w.sum::<f64>() / n,
                r.keel_bottom_width,
            ));
            checks.push(("keel top width", top_w.sum::<f64>() / n, g.top_width));
        }
        for (name, got, want) in checks {
            // Tolerance: one diameter (the lattice quantum), plus 1e-9 for rounding.
            if (got - want).abs() > d + 1e-9 {
                return Err(format!("{name}: {got} vs input {want} (d = {d})"));
            }
        }
        Ok(())
    }

    /// Largest distance of a particle outside its part's section, in radii (≤ 1 passes).
    fn worst_outside(r: &Ridge, ratio: f64, p: &RidgeParticles) -> f64 {
        let g = geometry(r, ratio);
        (0..p.positions.len())
            .map(|i| {
                let q = p.positions[i];
                distance(g.polygon(p.parts[i]), (q.x - r.position[0], q.z)) / p.radii[i]
            })
            .fold(0.0, f64::max)
    }

    /// Smallest gap between two particles, by a sweep over x (exact: pairs farther apart
    /// in x than the largest diameter cannot touch) [m].
    fn smallest_gap(p: &RidgeParticles) -> f64 {
        let mut order: Vec<usize> = (0..p.positions.len()).collect();
        order.sort_by(|&a, &b| p.positions[a].x.total_cmp(&p.positions[b].x));
        let reach = 2.0 * p.radii.iter().cloned().fold(0.0, f64::max);
        let mut gap = f64::INFINITY;
        for (n, &a) in order.iter().enumerate() {
            for &b in &order[n + 1..] {
                if p.positions[b].x - p.positions[a].x > reach {
                    break;
                }
                let dist = (p.positions[a] - p.positions[b]).length();
                gap = gap.min(dist - p.radii[a] - p.radii[b]);
            }
        }
        gap
    }

    #[test]
    fn dimensions_match_the_input_within_one_diameter() {
        let cases = [
            ridge(),
            // Steep sides, a thickness off the lattice, a narrow keel.
            Ridge {
                sail_angle: 60f64.to_radians(),
                keel_angle: 45f64.to_radians(),
                consolidated_thickness: 1.3,
                keel_bottom_width: 1.7,
                ..ridge()
            },
            // Vertical keel walls, triangular-bottomed keel with shallow sail.
            Ridge {
                keel_angle: std::f64::consts::FRAC_PI_2,
                keel_bottom_width: 4.3,
                sail_angle: 20f64.to_radians(),
                ..ridge()
            },
            Ridge {
                keel_bottom_width: 0.0,
                keel_angle: 20f64.to_radians(),
                sail_height: 3.3,
                ..ridge()
            },
        ];
        for r in cases {
            let p = layout(&r, RATIO, 1).unwrap();
            dimension_errors(&r, RATIO, &p).unwrap();
            // The count without the layout bounds it, by rounding of the rubble at most.
            let counted = count(&r, RATIO).unwrap();
            let n = p.positions.len() as f64;
            assert!(counted >= n && counted <= n + 2.0, "{counted} vs {n}");
        }
    }

    #[test]
    fn rubble_porosity_hits_the_target() {
        for target in [0.2, 0.3, 0.4] {
            let r = Ridge {
                rubble_porosity: target,
                ..ridge()
            };
            let p = layout(&r, RATIO, 7).unwrap();
            let g = geometry(&r, RATIO);
            let d = r.particle_diameter;
            for part in [RidgePart::Sail, RidgePart::Keel] {
                // Length 10 m is 20 whole diameters, so the modelled length is the input's.
                let volume = area(g.polygon(part)) * r.length;
                let site = d * d * d / volume;
                assert!(site < 0.01, "{part:?}: one site is {site} of the part");
                let n = p.parts.iter().filter(|&&q| q == part).count() as f64;
                let measured = 1.0 - n * d * d * d / volume;
                let reported = porosity(&p, part, &r, RATIO);
                // Tolerances: ±0.03 (the rule); the exact count lands within one site.
                assert!(
                    (measured - target).abs() <= 0.03,
                    "{part:?} {measured} vs {target}"
                );
                assert!(
                    (measured - target).abs() <= site + 1e-12,
                    "{part:?} {measured}"
                );
                assert!(
                    (reported - measured).abs() < 1e-12,
                    "{reported} vs {measured}"
                );
            }
        }
    }

    #[test]
    fn no_two_particles_overlap_brute_force() {
        let r = small_ridge();
        let p = layout(&r, RATIO, 3).unwrap();
        assert!(p.parts.contains(&RidgePart::Sail) && p.parts.contains(&RidgePart::Keel));
        let n = p.positions.len();
        for a in 0..n {
            for b in a + 1..n {
                let dist = (p.positions[a] - p.positions[b]).length();
                assert!(
                    dist >= p.radii[a] + p.radii[b] - 1e-9,
                    "{a} {b}: {dist} < {} + {}",
                    p.radii[a],
                    p.radii[b]
                );
            }
        }
    }

    #[test]
    fn same_seed_same_ridge_other_seed_other_rubble() {
        let r = small_ridge();
        let (a, b, c) = (
            layout(&r, RATIO, 11).unwrap(),
            layout(&r, RATIO, 11).unwrap(),
            layout(&r, RATIO, 12).unwrap(),
        );
        assert_eq!(a, b);
        let consolidated = |p: &RidgeParticles| of(p, RidgePart::Consolidated).collect::<Vec<_>>();
        assert_eq!(
            consolidated(&a),
            consolidated(&c),
            "the lattice does not depend on the seed"
        );
        let rubble = |p: &RidgeParticles| {
            of(p, RidgePart::Keel)
                .chain(of(p, RidgePart::Sail))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            rubble(&a).len(),
            rubble(&c).len(),
            "the count is set by the porosity"
        );
        assert_ne!(rubble(&a), rubble(&c));
    }

    #[test]
    fn every_particle_lies_in_its_part() {
        for r in [ridge(), small_ridge()] {
            let p = layout(&r, RATIO, 5).unwrap();
            let worst = worst_outside(&r, RATIO, &p);
            assert!(worst <= 1.0, "a particle is {worst} radii outside its part");
        }
    }

    #[test]
    fn particles_sit_on_the_lattice_with_their_radii() {
        let r = ridge();
        let d = r.particle_diameter;
        let p = layout(&r, RATIO, 9).unwrap();
        let g = geometry(&r, RATIO);
        for i in 0..p.positions.len() {
            let q = p.positions[i];
            // The lattice of the module doc: x0 + i·d, y0 + (j + ½)·d, zb + (k + ½)·d.
            let off = DVec3::new(
                (q.x - r.position[0]) / d,
                (q.y - r.position[1]) / d - 0.5,
                (q.z - g.z_bottom) / d - 0.5,
            );
            let jitter = (off - off.round()).abs().max_element() * d;
            let (radius, allowed) = match p.parts[i] {
                RidgePart::Consolidated => (0.5 * d, 1e-9),
                _ => (0.45 * d, 0.05 * d + 1e-9),
            };
            assert!(jitter <= allowed, "{:?} {i}: {jitter}", p.parts[i]);
            assert!((p.radii[i] - radius).abs() < 1e-15);
            assert!((p.cell_volume[i] - d * d * d).abs() < 1e-15);
        }
        assert_eq!(p.layer_spacing, d);
        // 1.5 m at 0.5 m spacing is 3 layers: bottom −0.9·1.5, top 0.1·1.5.
        assert!((p.z_consolidated.0 + 1.35).abs() < 1e-12);
        assert!((p.z_consolidated.1 - 0.15).abs() < 1e-12);
    }

    #[test]
    fn a_wide_sail_is_clipped_to_the_consolidated_width() {
        // Sail half-base (3 − 0.15)/tan 10° ≈ 16 m against a top width of 2 + 2·5.65/tan 60°
        // ≈ 8.5 m: the sail is a pentagon.
        let r = Ridge {
            sail_height: 3.0,
            sail_angle: 10f64.to_radians(),
            keel_depth: 7.0,
            keel_bottom_width: 2.0,
            keel_angle: 60f64.to_radians(),
            ..ridge()
        };
        let g = geometry(&r, RATIO);
        assert_eq!(g.sail.len(), 5);
        let p = layout(&r, RATIO, 2).unwrap();
        let rad = 0.45 * r.particle_diameter;
        for (q, _) in of(&p, RidgePart::Sail) {
            assert!((q.x - r.position[0]).abs() <= 0.5 * g.top_width + rad);
        }
        let measured = porosity(&p, RidgePart::Sail, &r, RATIO);
        let n = of(&p, RidgePart::Sail).count() as f64;
        let expected = 1.0 - n * 0.125 / (area(&g.sail) * r.length);
        // Tolerances: the reported value against the shoelace area; the target to ±0.03.
        assert!(
            (measured - expected).abs() < 1e-9,
            "{measured} vs {expected}"
        );
        assert!((measured - r.rubble_porosity).abs() <= 0.03, "{measured}");
        dimension_errors(&r, RATIO, &p).unwrap();
        assert!(worst_outside(&r, RATIO, &p) <= 1.0);
    }

    #[test]
    fn consolidated_layer_shares_the_level_ice_lattice() {
        let r = ridge();
        let d = r.particle_diameter;
        // x origin on a half-diameter from the axis, y origin whole diameters from the ridge's.
        let ice = LevelIce {
            length: 60.0,
            width: 14.0,
            thickness: r.consolidated_thickness,
            particle_diameter: d,
            packing: Packing::Cubic,
            position: [r.position[0] - 0.5 * d - 60.0 * d, r.position[1] - 4.0 * d],
            velocity: DVec3::ZERO,
            kb_kn: 0.0,
            ramp_time: 0.0,
        };
        assert!(is_aligned_with(&r, &ice));
        let sheet = level_ice::lattice(&ice, RATIO, 0);
        let p = layout(&r, RATIO, 0).unwrap();
        let replaced: Vec<DVec3> = sheet
            .positions
            .iter()
            .copied()
            .filter(|q| {
                (q.x - r.position[0]).abs() < 0.5 * p.consolidated_width
                    && q.y > r.position[1]
                    && q.y < r.position[1] + r.length
            })
            .collect();
        let own: Vec<DVec3> = of(&p, RidgePart::Consolidated).map(|(q, _)| q).collect();
        assert_eq!(replaced.len(), own.len());
        for q in &own {
            assert!(
                replaced.iter().any(|s| (*s - *q).length() < 1e-9),
                "{q} is not a level-ice site"
            );
        }
        // The kept sheet touches the layer's edge columns at exactly one diameter (bondable).
        let edge = own.iter().map(|q| q.x).fold(f64::NEG_INFINITY, f64::max);
        let touching = sheet
            .positions
            .iter()
            .filter(|s| {
                own.iter()
                    .any(|q| ((*s - *q).length() - d).abs() < 1e-9 && s.x > edge)
            })
            .count();
        assert_eq!(
            touching,
            20 * 3,
            "one neighbour per edge particle (20 rows × 3 layers)"
        );

        let shifted = |dx: f64, dy: f64, h: f64| LevelIce {
            position: [ice.position[0] + dx, ice.position[1] + dy],
            thickness: h,
            ..ice.clone()
        };
        assert!(!is_aligned_with(&r, &shifted(0.5 * d, 0.0, ice.thickness)));
        assert!(!is_aligned_with(&r, &shifted(0.0, 0.3 * d, ice.thickness)));
        assert!(!is_aligned_with(&r, &shifted(0.0, 0.0, 2.0)));
        assert!(
            is_aligned_with(&r, &shifted(3.0 * d, -d, 1.6)),
            "1.6 m still rounds to 3 layers"
        );
    }

    #[test]
    fn impossible_geometry_is_an_error() {
        let out = |f: &'static str| move |e: &RidgeError| matches!(e, RidgeError::OutOfRange { field, .. } if *field == f);
        type IsExpected = Box<dyn Fn(&RidgeError) -> bool>;
        let bad: Vec<(Ridge, f64, IsExpected)> = vec![
            (
                Ridge {
                    keel_angle: 100f64.to_radians(),
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.keel_angle")),
            ),
            (
                Ridge {
                    keel_angle: 0.0,
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.keel_angle")),
            ),
            (
                Ridge {
                    sail_angle: -0.3,
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.sail_angle")),
            ),
            (
                Ridge {
                    keel_bottom_width: -1.0,
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.keel_bottom_width")),
            ),
            (
                Ridge {
                    particle_diameter: f64::NAN,
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.particle_diameter")),
            ),
            (
                Ridge {
                    length: 0.0,
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.length")),
            ),
            (
                Ridge {
                    rubble_porosity: 1.0,
                    ..ridge()
                },
                RATIO,
                Box::new(out("ice.ridge.rubble_porosity")),
            ),
            (ridge(), 1.1, Box::new(out("ice density / water density"))),
            (
                Ridge {
                    keel_depth: 1.0,
                    ..ridge()
                },
                RATIO,
                Box::new(|e: &RidgeError| matches!(e, RidgeError::KeelAboveConsolidated { .. })),
            ),
            (
                Ridge {
                    sail_height: 0.1,
                    ..ridge()
                },
                RATIO,
                Box::new(|e: &RidgeError| matches!(e, RidgeError::SailBelowConsolidated { .. })),
            ),
            (
                Ridge {
                    particle_diameter: 1e-4,
                    ..ridge()
                },
                RATIO,
                Box::new(|e: &RidgeError| matches!(e, RidgeError::TooManyParticles { .. })),
            ),
        ];
        for (r, ratio, is_expected) in bad {
            match layout(&r, ratio, 0) {
                Err(e) => assert!(is_expected(&e), "unexpected error {e}"),
                Ok(_) => panic!("{r:?} was accepted"),
            }
            assert!(porosity(
                &layout(&ridge(), RATIO, 0).unwrap(),
                RidgePart::Keel,
                &r,
                ratio
            )
            .is_nan());
        }
    }

    proptest! {
        // Rejects (unresolved shapes) are cheap: they never reach the layout.
        #![proptest_config(ProptestConfig {
            cases: 32,
            max_global_rejects: 100_000,
            ..ProptestConfig::default()
        })]
        // Random valid geometry: the rules above hold for any input, not just typical shapes.
        #[test]
        fn any_valid_ridge_keeps_the_rules(
            ratio in 0.85f64..0.95,
            thickness in 0.6f64..3.0,
            keel_extra in 0.0f64..5.0,
            bottom in 0.0f64..5.0,
            keel_deg in 15.0f64..=90.0,
            sail_extra in 0.0f64..3.0,
            sail_deg in 15.0f64..=90.0,
            porosity_target in 0.0f64..0.6,
            seed in any::<u64>(),
        ) {
            let d = 1.0;
            let hc = (thickness / d).round().max(1.0) * d;
            let r = Ridge {
                // 40 rows along y: the chance that thinning empties a part's outermost site
                // in every row (≤ 0.6^40 ≈ 1e-9) is negligible.
                length: 40.0,
                position: [-1.3, 4.2],
                sail_height: (1.0 - ratio) * hc + sail_extra,
                sail_angle: sail_deg.to_radians(),
                consolidated_thickness: thickness,
                keel_depth: ratio * hc + keel_extra,
                keel_bottom_width: bottom,
                keel_angle: keel_deg.to_radians(),
                particle_diameter: d,
                rubble_porosity: porosity_target,
                ..ridge()
            };
            // Resolved parts only (module doc, "Resolution"): a part either has no lattice
            // layer (under d/2 tall) or is at least 3·d wide on average / at its base.
            let top = bottom + 2.0 * keel_extra / keel_deg.to_radians().tan();
            let sail_base = (2.0 * sail_extra / sail_deg.to_radians().tan()).min(top);
            prop_assume!(keel_extra < 0.5 * d || bottom + top >= 6.0 * d);
            prop_assume!(sail_extra < 0.5 * d || sail_base >= 3.0 * d);
            let p = layout(&r, ratio, seed).unwrap();
            prop_assert_eq!(&p, &layout(&r, ratio, seed).unwrap());
            if let Err(e) = dimension_errors(&r, ratio, &p) {
                return Err(TestCaseError::fail(e));
            }
            let worst = worst_outside(&r, ratio, &p);
            prop_assert!(worst <= 1.0, "{} radii outside", worst);
            let gap = smallest_gap(&p);
            prop_assert!(gap >= -1e-9, "overlap {}", gap);
        }
    }
}
