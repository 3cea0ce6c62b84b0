//! Floe fields (SPEC §1.1): polygon floes from a seeded Voronoi tessellation thinned at
//! random to the target concentration, or circular / rectangular floes of normally
//! distributed size and thickness placed without overlap; and the particle lattice of one
//! floe ([`fill`]).
//!
//! Everything is deterministic: the same field and seed give bit-identical floes (one
//! `Pcg64` stream, no hash-map iteration, stable sorts).

use super::draws::{truncated, BoxMuller};
use super::packing;
use crate::scenario::{FloeField, FloeShapes, Normal, Packing};
use glam::DVec3;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// How far the generated concentration may lie from the target [-] (absolute, SPEC §1.1).
pub const CONCENTRATION_TOLERANCE: f64 = 0.02;

/// Most floes one field may hold [-]: beyond this the field (and its particles) would not
/// fit in memory, so [`generate`] refuses instead of allocating.
pub const MAX_FLOES: usize = 2_000_000;

/// Random positions tried for a circle / rectangle floe before contact placement [-].
const UNIFORM_TRIES: usize = 40;
/// Placements against a placed floe tried after the uniform ones [-]: they fill the gaps
/// uniform sampling cannot find near jamming (random sequential adsorption of discs stalls
/// near 0.55 of *effective* cover, and the clearance inflates every floe).
const CONTACT_TRIES: usize = 80;
/// Drawing rounds for circle / rectangle fields [-]: each round draws the missing area anew.
const MAX_ROUNDS: usize = 64;
/// After a floe finds no room, the round skips floes larger than this fraction of its area
/// [-]: they would almost surely fail too, and near jamming trying them all burns the time.
const SKIP_AFTER_FAILURE: f64 = 0.9;
/// Rounds in a row that place nothing before the field counts as jammed [-].
const MAX_IDLE_ROUNDS: usize = 8;
/// Least area drawn per round, as a share of the target floe area [-].
const MIN_POOL_SHARE: f64 = 0.05;
/// Fewest floes drawn per round [-].
const MIN_POOL: usize = 16;

type P2 = [f64; 2];

/// One floe of a field.
#[derive(Debug, Clone, PartialEq)]
pub struct Floe {
    /// Plan shape.
    pub outline: FloeOutline,
    /// Thickness h [m].
    pub thickness: f64,
    /// Plan centre, absolute [x, y] [m]: the polygon's centroid, the circle's or rectangle's
    /// centre.
    pub center: [f64; 2],
}

/// The plan shape of a floe.
#[derive(Debug, Clone, PartialEq)]
pub enum FloeOutline {
    /// A convex polygon: counter-clockwise vertices, absolute [x, y] [m].
    Polygon(Vec<[f64; 2]>),
    /// A circle about the floe centre.
    Circle {
        /// Radius [m].
        radius: f64,
    },
    /// A rectangle about the floe centre.
    Rectangle {
        /// Long side [m].
        length: f64,
        /// Short side [m].
        width: f64,
        /// Angle of the long side from +x towards +y [rad].
        angle: f64,
    },
}

/// Why a floe field could not be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FloeError {
    /// A field parameter is out of range (the validated scenario should never get here).
    #[error("floe field: {what} = {value} is invalid: {rule}")]
    Invalid {
        /// The parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        rule: &'static str,
    },
    /// The field would hold too many floes.
    #[error("floe field: about {count} floes exceed the limit of {max}: use larger floes or a smaller area")]
    TooManyFloes {
        /// Estimated or reached number of floes [-].
        count: usize,
        /// The limit [-].
        max: usize,
    },
    /// A size or thickness distribution lies (almost) entirely below one particle diameter.
    #[error("floe field: {what} ~ Normal(mean {mean} m, std {std} m) almost never reaches the minimum {minimum} m (one particle): raise the mean or lower the particle diameter")]
    BelowMinimum {
        /// The quantity ("diameter", "length" or "thickness").
        what: &'static str,
        /// Mean [m].
        mean: f64,
        /// Standard deviation [m].
        std: f64,
        /// The truncation limit [m].
        minimum: f64,
    },
    /// The polygon target exceeds what the (gap-shrunk) tessellation covers.
    #[error("floe field: concentration {target} exceeds the maximum {max:.3} of this polygon tessellation (cells are shrunk by half a particle diameter per side so floes do not touch): lower the concentration, or use a larger average floe size or smaller particles")]
    PolygonConcentrationTooHigh {
        /// Requested concentration [-].
        target: f64,
        /// Concentration of the complete shrunk tessellation [-].
        max: f64,
    },
    /// Polygon floes too coarse for the area to land within the tolerance.
    #[error("floe field: polygon floes reach concentration {reached:.3}, not {target} ± 0.02: the floes are too large for the area; use a smaller average floe size or a larger area")]
    PolygonConcentrationMissed {
        /// Requested concentration [-].
        target: f64,
        /// Closest concentration reached [-].
        reached: f64,
    },
    /// Circles / rectangles could not be packed to the target.
    #[error("floe field: concentration {target} not reached: {placed} floes placed without overlap cover {reached:.3}; lower the concentration or use polygon floes (they tile the area)")]
    ConcentrationNotReached {
        /// Requested concentration [-].
        target: f64,
        /// Concentration reached [-].
        reached: f64,
        /// Floes placed [-].
        placed: usize,
    },
}

/// Plan area of a floe [m²].
pub fn floe_area(f: &Floe) -> f64 {
    match &f.outline {
        FloeOutline::Polygon(v) => polygon_area(v),
        FloeOutline::Circle { radius } => std::f64::consts::PI * radius * radius,
        FloeOutline::Rectangle { length, width, .. } => length * width,
    }
}

/// Concentration of floes over a field's area: Σ floe area / (L·W) [-].
pub fn concentration(floes: &[Floe], field: &FloeField) -> f64 {
    floes.iter().map(floe_area).sum::<f64>() / (field.length * field.width)
}

/// Generates the floes of a field (SPEC §1.1) from a seed.
///
/// * Polygon: a jittered grid of ≈ L·W / size² seeds; each Voronoi cell (the area clipped
///   by the bisectors of nearby seeds) is shrunk inward by half the floe's particle
///   diameter per side, so particles of neighbouring floes start at least one diameter
///   apart; floes are then removed in a seeded random order until the concentration is
///   closest to the target. Every floe gets the field's thickness.
/// * Circle / rectangle: sizes and thicknesses are drawn from their normals truncated
///   (by resampling) below at one particle diameter (a rectangle's *short* side); floes are
///   placed largest first at random positions fully inside the area, at least one particle
///   diameter apart (more when the floes' adjusted diameters are larger, see [`fill`]),
///   rectangles randomly oriented, until the concentration is within
///   [`CONCENTRATION_TOLERANCE`] of the target.
///
/// The result lies within [`CONCENTRATION_TOLERANCE`] of the target or an error says why
/// not (and, for polygons, what the tessellation can reach).
///
/// Reachable concentrations (measured, 150 m × 150 m, size ~ Normal(5 m, 1 m²)):
/// * polygons: 1 − (gap loss) ≈ 1 − perimeter·d'/(2·area) per floe, ≈ 0.90 for 10 m floes
///   and d = 0.5 m; anything up to that lands within ±0.01 once the field holds ≥ 50 floes;
/// * circles: ≈ 0.54 with floes ten particle diameters across (d = 0.5 m), ≈ 0.65 at forty
///   (d = 0.125 m);
/// * rectangles (aspect 0.7): ≈ 0.52 at ten diameters, ≈ 0.65 at forty.
///
/// Beyond that the field jams (random placement with a clearance) and the error suggests
/// polygon floes, which tile the area.
pub fn generate(field: &FloeField, seed: u64) -> Result<Vec<Floe>, FloeError> {
    check_field(field)?;
    let mut rng = Pcg64::seed_from_u64(seed);
    match field.shapes {
        FloeShapes::Polygon {
            average_size,
            thickness,
        } => polygon_field(field, average_size, thickness, &mut rng),
        FloeShapes::Circle {
            diameter,
            thickness,
        } => placed_field(field, Kind::Circle { diameter }, thickness, &mut rng),
        FloeShapes::Rectangle {
            length,
            aspect_ratio,
            thickness,
        } => placed_field(
            field,
            Kind::Rectangle {
                length,
                aspect_ratio,
            },
            thickness,
            &mut rng,
        ),
    }
}

pub use super::packing::{layer_fit, LayerFit};

/// The particles of one floe before they join a model.
#[derive(Debug, Clone, PartialEq)]
pub struct FloeParticles {
    /// Particle centres [m].
    pub positions: Vec<DVec3>,
    /// Adjusted particle diameter d' [m] (see [`layer_fit`]).
    pub diameter: f64,
    /// Particle radii [m]: d'/2, for the irregular packing half the distance to the nearest
    /// neighbour ([`packing::nearest_neighbour_radii`]), for the random packing within
    /// [`packing::random::RADIUS_BAND`]·d/2 (shrunk to fit by at most a few per cent).
    pub radii: Vec<f64>,
    /// Volume each particle represents [m³]: d'³ (cubic) or d'³/√2 (hexagonal), or for the
    /// random packing its sphere's share of the floe ([`packing::random::prisms`]).
    pub volumes: Vec<f64>,
    /// Height of each particle's buoyancy prism [m]: the layer spacing, or for the random
    /// packing [`packing::random::prisms`]'.
    pub heights: Vec<f64>,
    /// Layer spacing [m]; layers × layer spacing = the floe's thickness exactly.
    pub layer_spacing: f64,
    /// Number of layers [-].
    pub layers: usize,
}

/// Fills a floe with a lattice of particles: cubic or hexagonal close packing as in a level
/// sheet, with the diameter adjusted by [`layer_fit`] so the layers make up the floe's
/// thickness exactly (the irregular packing is the hexagonal one perturbed by
/// [`packing::perturb`] with `seed`; the random packing is [`packing::random::pack`] of the
/// outline's bounding box, seeded by `seed`, less the spheres not wholly inside the outline,
/// so that it never reaches past it). A lattice point is kept when its centre lies inside the outline
/// (boundary inclusive to 1e-9·d'); the lattice is centred on the floe centre (aligned with
/// a rectangle's sides, with round(side/d') points along each). Layer k is centred at
/// z = −draft_ratio·h + (k + ½)·layer spacing, so the floe floats at its draft when
/// `draft_ratio` = ρi/ρw.
///
/// A floe too small for any lattice point still gets one particle per layer at its centre
/// (a single column), so it keeps its thickness and some mass. A floe with a non-positive
/// or non-finite thickness or diameter, or more layers than the engine can index, gets no
/// particles. The caller bounds the particle count with [`count`] before filling huge floes.
pub fn fill(
    f: &Floe,
    particle_diameter: f64,
    packing: Packing,
    draft_ratio: f64,
    seed: u64,
) -> FloeParticles {
    let fit = layer_fit(f.thickness, particle_diameter, packing);
    let d = fit.diameter;
    let out = FloeParticles {
        positions: Vec::new(),
        radii: Vec::new(),
        diameter: d,
        volumes: Vec::new(),
        heights: Vec::new(),
        layer_spacing: fit.layer_spacing,
        layers: fit.layers,
    };
    let valid = |x: f64| x.is_finite() && x > 0.0;
    if !(valid(f.thickness) && valid(d) && f.center.iter().all(|c| c.is_finite())) {
        return out;
    }
    // More layers than the engine can index (a diameter like 1e-30 m): no particles rather
    // than a single column too long to allocate. The builder refuses such a floe before, by
    // its [`count`].
    if fit.layers as f64 > crate::model::memory::MAX_PARTICLES {
        return out;
    }
    let o = LocalOutline::new(f, d);
    let row = d * packing::row_ratio(packing);
    let (hx, hy) = o.half;
    if !(valid(hx) && valid(hy)) || (hx / d) * (hy / row) > 1e12 {
        // Degenerate or absurd outline: the single-column fallback below.
        return single_column(out, f, draft_ratio, packing::cell_volume(packing, d));
    }
    if packing == Packing::Random {
        return fill_random(out, f, &o, particle_diameter, draft_ratio, seed);
    }
    fill_lattice(out, f, &o, fit, packing, draft_ratio, seed)
}

/// A floe's outline in its lattice frame, centred on the floe and rotated with a rectangle
/// (else along the global axes): its bounding box and the tests of what lies inside.
struct LocalOutline<'a> {
    outline: &'a FloeOutline,
    /// A polygon's vertices relative to the centre [m] (empty for other outlines).
    polygon: Vec<P2>,
    /// Half extents along the frame's axes [m].
    half: (f64, f64),
    /// Bounding box in the frame [m]: the lattice range and a cheap first test.
    lo: P2,
    hi: P2,
    /// Tolerance of the boundary, 1e-9·d' [m].
    eps: f64,
    /// The floe's centre [m].
    center: P2,
    /// Sine and cosine of the frame's angle [-].
    sin: f64,
    cos: f64,
}

impl<'a> LocalOutline<'a> {
    /// The frame of floe `f` filled with particles of diameter `d` [m].
    fn new(f: &'a Floe, d: f64) -> Self {
        let [cx, cy] = f.center;
        // Lattice frame: rotated with a rectangle, else the global axes.
        let angle = match f.outline {
            FloeOutline::Rectangle { angle, .. } => angle,
            _ => 0.0,
        };
        let (sin, cos) = angle.sin_cos();
        let local_polygon: Vec<P2> = match &f.outline {
            FloeOutline::Polygon(v) => v.iter().map(|p| [p[0] - cx, p[1] - cy]).collect(),
            _ => Vec::new(),
        };
        let eps = 1e-9 * d;
        let (hx, hy) = match &f.outline {
            FloeOutline::Circle { radius } => (*radius, *radius),
            FloeOutline::Rectangle { length, width, .. } => (0.5 * length, 0.5 * width),
            FloeOutline::Polygon(_) => local_polygon.iter().fold((0.0f64, 0.0f64), |(a, b), p| {
                (a.max(p[0].abs()), b.max(p[1].abs()))
            }),
        };
        let (lo, hi) = match &f.outline {
            FloeOutline::Polygon(_) => local_polygon.iter().fold(
                ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
                |(lo, hi), p| {
                    (
                        [lo[0].min(p[0]), lo[1].min(p[1])],
                        [hi[0].max(p[0]), hi[1].max(p[1])],
                    )
                },
            ),
            _ => ([-hx, -hy], [hx, hy]),
        };
        LocalOutline {
            outline: &f.outline,
            polygon: local_polygon,
            half: (hx, hy),
            lo,
            hi,
            eps,
            center: [cx, cy],
            sin,
            cos,
        }
    }

    /// Whether the point (u, v) of the frame lies inside the outline (boundary inclusive to
    /// [`eps`](Self::eps)).
    fn inside(&self, u: f64, v: f64) -> bool {
        let (lo, hi, eps) = (self.lo, self.hi, self.eps);
        if u < lo[0] - eps || u > hi[0] + eps || v < lo[1] - eps || v > hi[1] + eps {
            return false;
        }
        match self.outline {
            FloeOutline::Circle { radius } => u.hypot(v) <= radius + eps,
            FloeOutline::Rectangle { .. } => true, // its bounding box
            FloeOutline::Polygon(_) => inside_polygon(&self.polygon, [u, v], eps),
        }
    }

    /// Whether the sphere at `q` of radius `r` [m] of a packing of the bounding box lies
    /// wholly inside: its centre at least r from every edge of the outline.
    fn within(&self, q: DVec3, r: f64) -> bool {
        let eps = self.eps;
        match self.outline {
            FloeOutline::Circle { radius } => q.x.hypot(q.y) + r <= radius + eps,
            FloeOutline::Rectangle { .. } => true, // the packed box
            FloeOutline::Polygon(_) => {
                let local_polygon = &self.polygon;
                let n = local_polygon.len();
                inside_polygon(local_polygon, [q.x, q.y], eps)
                    && (0..n).all(|i| {
                        let (a, b) = (local_polygon[i], local_polygon[(i + 1) % n]);
                        point_segment_distance([q.x, q.y], a, b) >= r - eps
                    })
            }
        }
    }

    /// The point (u, v, z) of the frame in the global frame [m].
    fn global(&self, u: f64, v: f64, z: f64) -> DVec3 {
        let ([cx, cy], sin, cos) = (self.center, self.sin, self.cos);
        DVec3::new(cx + cos * u - sin * v, cy + sin * u + cos * v, z)
    }
}

/// [`fill`] with the random packing: the spheres of [`packing::random::pack`] of the
/// outline's bounding box that lie wholly inside it, each with its buoyancy prism.
fn fill_random(
    mut out: FloeParticles,
    f: &Floe,
    o: &LocalOutline,
    particle_diameter: f64,
    draft_ratio: f64,
    seed: u64,
) -> FloeParticles {
    let (lo, hi) = (o.lo, o.hi);
    let z_bottom = -draft_ratio * f.thickness;
    let box_lo = DVec3::new(lo[0], lo[1], z_bottom);
    let box_hi = DVec3::new(hi[0], hi[1], z_bottom + f.thickness);
    let p = packing::random::pack(box_lo, box_hi, particle_diameter, seed);
    for (q, r) in p.positions.iter().zip(&p.radii) {
        if o.within(*q, *r) {
            out.positions.push(o.global(q.x, q.y, q.z));
            out.radii.push(*r);
        }
    }
    if out.positions.is_empty() {
        let d = out.diameter;
        return single_column(
            out,
            f,
            draft_ratio,
            packing::cell_volume(Packing::Random, d),
        );
    }
    out.diameter = p.scale * particle_diameter;
    (out.volumes, out.heights) = packing::random::prisms(
        &out.positions,
        &out.radii,
        z_bottom,
        f.thickness,
        floe_area(f) * f.thickness,
        draft_ratio,
    );
    out
}

/// [`fill`] with a lattice packing (cubic, hexagonal or irregular): the lattice points
/// inside the outline, layer by layer.
fn fill_lattice(
    mut out: FloeParticles,
    f: &Floe,
    o: &LocalOutline,
    fit: LayerFit,
    packing: Packing,
    draft_ratio: f64,
    seed: u64,
) -> FloeParticles {
    let d = fit.diameter;
    let (hx, hy) = o.half;
    let (lo, hi) = (o.lo, o.hi);
    let row = d * packing::row_ratio(packing);
    let hexagonal = packing != Packing::Cubic;
    let z_bottom = -draft_ratio * f.thickness;
    // Centre round(2h/s) points on each axis: an even count straddles the centre.
    let offset = |half: f64, s: f64| {
        let n = (2.0 * half / s).round();
        if n >= 1.0 && n % 2.0 == 0.0 {
            0.5 * s
        } else {
            0.0
        }
    };
    let (ox, oy) = (offset(hx, d), offset(hy, row));
    // Hexagonal shifts move a point by up to +d' in u and +d'/(2√3) < one row in v: one
    // extra index below covers them.
    let range = |lo: f64, hi: f64, o: f64, s: f64| {
        (
            ((lo - o) / s).floor() as i64 - 1,
            ((hi - o) / s).ceil() as i64,
        )
    };
    let (ilo, ihi) = range(lo[0], hi[0], ox, d);
    let (jlo, jhi) = range(lo[1], hi[1], oy, row);
    for k in 0..fit.layers {
        let z = z_bottom + (k as f64 + 0.5) * fit.layer_spacing;
        for j in jlo..=jhi {
            for i in ilo..=ihi {
                let (mut u, mut v) = (ox + i as f64 * d, oy + j as f64 * row);
                if hexagonal {
                    let (du, dv) = packing::hexagonal_offset(j, k);
                    u += du * d;
                    v += dv * d;
                }
                if o.inside(u, v) {
                    out.positions.push(o.global(u, v, z));
                }
            }
        }
    }
    if out.positions.is_empty() {
        return single_column(out, f, draft_ratio, packing::cell_volume(packing, d));
    }
    if packing == Packing::Irregular {
        out.radii = packing::irregular(&mut out.positions, d, seed);
    } else {
        out.radii = vec![0.5 * d; out.positions.len()];
    }
    out.volumes = vec![packing::cell_volume(packing, d); out.positions.len()];
    out.heights = vec![fit.layer_spacing; out.positions.len()];
    out
}

/// Particles [`fill`] gives floe `f` [-], from its outline without laying them out: per
/// layer at most area/cell + perimeter/d' + 1 lattice points of a convex outline (the area
/// term counts the cells inside, the perimeter term the points on the cells cut by the edge),
/// and at least the single column. In f64, so an absurd floe gives a huge figure (or
/// infinity), never an overflow.
///
/// The random packing: the spheres [`packing::random::count`] puts in the outline's bounding
/// box (what [`fill`] packs before it keeps those inside), plus the single column.
pub fn count(f: &Floe, particle_diameter: f64, packing: Packing) -> f64 {
    let fit = layer_fit(f.thickness, particle_diameter, packing);
    if packing == Packing::Random {
        let (sx, sy) = match &f.outline {
            FloeOutline::Polygon(v) => {
                let span = |k: usize| {
                    let (lo, hi) = v
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                            (a.min(p[k]), b.max(p[k]))
                        });
                    hi - lo
                };
                (span(0), span(1))
            }
            FloeOutline::Circle { radius } => (2.0 * radius, 2.0 * radius),
            FloeOutline::Rectangle { length, width, .. } => (*length, *width),
        };
        let extent = DVec3::new(sx, sy, f.thickness);
        return packing::random::count(extent, particle_diameter) + fit.layers as f64;
    }
    let d = fit.diameter;
    let perimeter = match &f.outline {
        FloeOutline::Polygon(v) => (0..v.len())
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                (b[0] - a[0]).hypot(b[1] - a[1])
            })
            .sum(),
        FloeOutline::Circle { radius } => TAU * radius,
        FloeOutline::Rectangle { length, width, .. } => 2.0 * (length + width),
    };
    let cell = d * d * packing::row_ratio(packing);
    let per_layer = floe_area(f) / cell + perimeter / d + 1.0;
    per_layer * fit.layers as f64
}

/// One particle per layer at the floe centre: the fill of a floe smaller than its lattice.
fn single_column(
    mut out: FloeParticles,
    f: &Floe,
    draft_ratio: f64,
    cell_volume: f64,
) -> FloeParticles {
    let z_bottom = -draft_ratio * f.thickness;
    out.positions = (0..out.layers)
        .map(|k| {
            DVec3::new(
                f.center[0],
                f.center[1],
                z_bottom + (k as f64 + 0.5) * out.layer_spacing,
            )
        })
        .collect();
    out.radii = vec![0.5 * out.diameter; out.positions.len()];
    out.volumes = vec![cell_volume; out.positions.len()];
    out.heights = vec![out.layer_spacing; out.positions.len()];
    out
}

// ---------------------------------------------------------------------------------------
// Input checks

fn check_field(field: &FloeField) -> Result<(), FloeError> {
    let positive = |what: &'static str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(FloeError::Invalid {
                what,
                value,
                rule: "must be finite and > 0",
            })
        }
    };
    positive("length", field.length)?;
    positive("width", field.width)?;
    positive("particle_diameter", field.particle_diameter)?;
    for (i, &p) in field.position.iter().enumerate() {
        if !p.is_finite() {
            return Err(FloeError::Invalid {
                what: if i == 0 { "position[0]" } else { "position[1]" },
                value: p,
                rule: "must be finite",
            });
        }
    }
    let c = field.concentration;
    if !(c.is_finite() && c > 0.0 && c <= 1.0) {
        return Err(FloeError::Invalid {
            what: "concentration",
            value: c,
            rule: "must lie in (0, 1]",
        });
    }
    let normal = |what: &'static str, n: Normal| {
        positive(what, n.mean)?;
        if n.variance.is_finite() && n.variance >= 0.0 {
            Ok(())
        } else {
            Err(FloeError::Invalid {
                what,
                value: n.variance,
                rule: "variance must be finite and ≥ 0",
            })
        }
    };
    match field.shapes {
        FloeShapes::Polygon {
            average_size,
            thickness,
        } => {
            positive("average_size", average_size)?;
            positive("thickness", thickness)?;
        }
        FloeShapes::Circle {
            diameter,
            thickness,
        } => {
            normal("diameter", diameter)?;
            normal("thickness", thickness)?;
        }
        FloeShapes::Rectangle {
            length,
            aspect_ratio,
            thickness,
        } => {
            normal("length", length)?;
            positive("aspect_ratio", aspect_ratio)?;
            normal("thickness", thickness)?;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Polygon fields

/// A jittered grid of Voronoi seeds over the field, in field-local coordinates (origin at
/// the field corner): nx × ny cells, one seed per cell.
struct SeedGrid {
    nx: usize,
    ny: usize,
    /// Cell size along x and y [m].
    a: f64,
    b: f64,
    /// Seeds, row-major (index j·nx + i).
    seeds: Vec<P2>,
}

fn seed_grid(field: &FloeField, average_size: f64, rng: &mut Pcg64) -> Result<SeedGrid, FloeError> {
    let count = |extent: f64| (extent / average_size).round().max(1.0);
    let (fx, fy) = (count(field.length), count(field.width));
    if fx * fy > MAX_FLOES as f64 {
        return Err(FloeError::TooManyFloes {
            count: (fx * fy).min(usize::MAX as f64) as usize,
            max: MAX_FLOES,
        });
    }
    let (nx, ny) = (fx as usize, fy as usize);
    let (a, b) = (field.length / fx, field.width / fy);
    // Seeds in the central 80 % of their cell: irregular cells without needle slivers.
    let mut seeds = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let u = 0.1 + 0.8 * rng.random::<f64>();
            let v = 0.1 + 0.8 * rng.random::<f64>();
            seeds.push([(i as f64 + u) * a, (j as f64 + v) * b]);
        }
    }
    Ok(SeedGrid {
        nx,
        ny,
        a,
        b,
        seeds,
    })
}

/// The Voronoi cells of the seeds clipped to the field rectangle (local coordinates, CCW).
///
/// A cell is clipped by the seeds of grid rings 1, 2, … around its own grid cell until the
/// security radius proves it final: seeds outside ring k are at least k·min(a, b) away, and
/// a seed farther than twice the cell's farthest vertex cannot cut it. O(N) for a grid of
/// seeds.
fn voronoi_cells(field: &FloeField, g: &SeedGrid) -> Vec<Vec<P2>> {
    let rect = vec![
        [0.0, 0.0],
        [field.length, 0.0],
        [field.length, field.width],
        [0.0, field.width],
    ];
    let min_cell = g.a.min(g.b);
    let max_ring = g.nx.max(g.ny);
    let mut cells = Vec::with_capacity(g.seeds.len());
    let mut scratch = Vec::new();
    for j in 0..g.ny {
        for i in 0..g.nx {
            let s = g.seeds[j * g.nx + i];
            let mut cell = rect.clone();
            for k in 1..=max_ring {
                let ki = k as i64;
                for dj in -ki..=ki {
                    for di in -ki..=ki {
                        if di.abs() != ki && dj.abs() != ki {
                            continue; // inside the ring: done earlier
                        }
                        let (ii, jj) = (i as i64 + di, j as i64 + dj);
                        if ii < 0 || jj < 0 || ii >= g.nx as i64 || jj >= g.ny as i64 {
                            continue;
                        }
                        let q = g.seeds[jj as usize * g.nx + ii as usize];
                        // Points closer to s than to q: (q − s)·x ≤ (q − s)·(s + q)/2.
                        let n = [q[0] - s[0], q[1] - s[1]];
                        let c = n[0] * 0.5 * (s[0] + q[0]) + n[1] * 0.5 * (s[1] + q[1]);
                        clip_half_plane(&cell, n, c, &mut scratch);
                        std::mem::swap(&mut cell, &mut scratch);
                    }
                }
                let r_max = cell
                    .iter()
                    .map(|v| (v[0] - s[0]).hypot(v[1] - s[1]))
                    .fold(0.0, f64::max);
                if 2.0 * r_max <= k as f64 * min_cell {
                    break;
                }
            }
            cells.push(cell);
        }
    }
    cells
}

fn polygon_field(
    field: &FloeField,
    average_size: f64,
    thickness: f64,
    rng: &mut Pcg64,
) -> Result<Vec<Floe>, FloeError> {
    let grid = seed_grid(field, average_size, rng)?;
    let cells = voronoi_cells(field, &grid);
    let fit = layer_fit(thickness, field.particle_diameter, field.packing);
    // Half a diameter per side: neighbouring floes' particle centres start ≥ one (adjusted)
    // diameter apart, so no two particles of different floes overlap.
    let gap = 0.5 * fit.diameter.max(field.particle_diameter);
    let [x0, y0] = field.position;
    let mut floes = Vec::with_capacity(cells.len());
    for cell in &cells {
        let shrunk = shrink_convex(cell, gap);
        let area = polygon_area(&shrunk);
        if shrunk.len() < 3 || area <= 1e-12 * average_size * average_size {
            continue; // the cell was thinner than the gap
        }
        let c = polygon_centroid(&shrunk, area);
        floes.push(Floe {
            outline: FloeOutline::Polygon(shrunk.iter().map(|p| [p[0] + x0, p[1] + y0]).collect()),
            thickness,
            center: [c[0] + x0, c[1] + y0],
        });
    }
    let field_area = field.length * field.width;
    let areas: Vec<f64> = floes.iter().map(floe_area).collect();
    let mut area: f64 = areas.iter().sum();
    let target = field.concentration;
    let max = area / field_area;
    if target > max + CONCENTRATION_TOLERANCE {
        return Err(FloeError::PolygonConcentrationTooHigh { target, max });
    }
    // Remove in a random order, skipping a floe whose removal would fall below the target;
    // after the pass every remaining floe is larger than the excess, so one last removal of
    // the smallest remaining floe (when it gets closer) leaves |C − target| ≤ half the
    // smallest floe's share: ≤ 0.01 once the field holds ≥ 50 floes.
    let target_area = target * field_area;
    let mut order: Vec<usize> = (0..floes.len()).collect();
    order.shuffle(rng);
    let mut keep = vec![true; floes.len()];
    for &i in &order {
        if area - areas[i] >= target_area {
            keep[i] = false;
            area -= areas[i];
        }
    }
    let excess = area - target_area;
    let smallest = order
        .iter()
        .copied()
        .filter(|&i| keep[i])
        .min_by(|&p, &q| areas[p].total_cmp(&areas[q]));
    if let Some(i) = smallest {
        if (excess - areas[i]).abs() < excess {
            keep[i] = false;
            area -= areas[i];
        }
    }
    let reached = area / field_area;
    if (reached - target).abs() > CONCENTRATION_TOLERANCE {
        return Err(FloeError::PolygonConcentrationMissed { target, reached });
    }
    Ok(floes
        .into_iter()
        .zip(keep)
        .filter_map(|(f, k)| k.then_some(f))
        .collect())
}

// ---------------------------------------------------------------------------------------
// Circle and rectangle fields

#[derive(Clone, Copy)]
enum Kind {
    Circle { diameter: Normal },
    Rectangle { length: Normal, aspect_ratio: f64 },
}

/// A floe being placed, in field-local coordinates.
#[derive(Clone, Copy)]
struct Body {
    /// Circle: radius; rectangle: half length.
    a: f64,
    /// Rectangle: half width (0 for a circle).
    b: f64,
    /// Circle or rectangle.
    rectangle: bool,
    angle: f64,
    center: P2,
    thickness: f64,
    /// Adjusted particle diameter of this floe (sets its clearance) [m].
    lattice_diameter: f64,
    area: f64,
    /// Bounding radius about the centre [m].
    bound: f64,
}

impl Body {
    /// Half extents of the axis-aligned bounding box.
    fn half_extents(&self) -> P2 {
        if self.rectangle {
            let (s, c) = self.angle.sin_cos();
            [
                self.a * c.abs() + self.b * s.abs(),
                self.a * s.abs() + self.b * c.abs(),
            ]
        } else {
            [self.a, self.a]
        }
    }

    fn corners(&self) -> [P2; 4] {
        let (s, c) = self.angle.sin_cos();
        let [x, y] = self.center;
        let ex = [c * self.a, s * self.a];
        let ey = [-s * self.b, c * self.b];
        // Counter-clockwise.
        [
            [x - ex[0] - ey[0], y - ex[1] - ey[1]],
            [x + ex[0] - ey[0], y + ex[1] - ey[1]],
            [x + ex[0] + ey[0], y + ex[1] + ey[1]],
            [x - ex[0] + ey[0], y - ex[1] + ey[1]],
        ]
    }
}

/// Distance between two bodies of the same kind [m]; ≤ 0 when they overlap.
fn body_distance(p: &Body, q: &Body) -> f64 {
    if !p.rectangle {
        return (p.center[0] - q.center[0]).hypot(p.center[1] - q.center[1]) - p.a - q.a;
    }
    convex_distance(&p.corners(), &q.corners())
}

/// Exact distance between two convex CCW polygons [m]: 0 when they intersect (no separating
/// axis among the edge normals), else the smallest vertex–edge distance, which is where
/// the closest points of disjoint convex polygons lie.
fn convex_distance(p: &[P2], q: &[P2]) -> f64 {
    let separated = |p: &[P2], q: &[P2]| {
        (0..p.len()).any(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            let n = [b[1] - a[1], a[0] - b[0]]; // outward for CCW
            let pa = n[0] * a[0] + n[1] * a[1];
            q.iter().all(|v| n[0] * v[0] + n[1] * v[1] > pa)
        })
    };
    if !separated(p, q) && !separated(q, p) {
        return 0.0;
    }
    let mut best = f64::INFINITY;
    for (s, t) in [(p, q), (q, p)] {
        for v in s {
            for i in 0..t.len() {
                best = best.min(point_segment_distance(*v, t[i], t[(i + 1) % t.len()]));
            }
        }
    }
    best
}

fn point_segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let (ab, ap) = ([b[0] - a[0], b[1] - a[1]], [p[0] - a[0], p[1] - a[1]]);
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (ap[0] - t * ab[0]).hypot(ap[1] - t * ab[1])
}

/// Clearance between two floes [m]: one particle diameter, or the mean of their adjusted
/// diameters when larger, so their particles (centres inside the outlines) never overlap.
fn clearance(d: f64, p: &Body, q: &Body) -> f64 {
    d.max(0.5 * (p.lattice_diameter + q.lattice_diameter))
}

/// Placed floes bucketed by centre on a uniform grid (insertion order kept per bucket).
struct Buckets {
    cell: f64,
    nx: usize,
    ny: usize,
    items: Vec<Vec<u32>>,
}

impl Buckets {
    fn new(length: f64, width: f64, cell: f64) -> Self {
        // At most ~3·10⁶ buckets, whatever the floe size and the area's aspect.
        let cell = cell
            .max((length * width / 1e6).sqrt())
            .max(length.max(width) / 1e6);
        let nx = ((length / cell).ceil() as usize).max(1);
        let ny = ((width / cell).ceil() as usize).max(1);
        Buckets {
            cell,
            nx,
            ny,
            items: vec![Vec::new(); nx * ny],
        }
    }

    fn index(&self, v: f64, n: usize) -> usize {
        ((v / self.cell).floor().max(0.0) as usize).min(n - 1)
    }

    fn insert(&mut self, c: P2, id: u32) {
        let (i, j) = (self.index(c[0], self.nx), self.index(c[1], self.ny));
        self.items[j * self.nx + i].push(id);
    }

    /// The placed floe whose centre is nearest `p` (first found on ties), if any.
    fn nearest(&self, p: P2, placed: &[Body]) -> Option<u32> {
        let (ci, cj) = (
            self.index(p[0], self.nx) as i64,
            self.index(p[1], self.ny) as i64,
        );
        let mut best: Option<(f64, u32)> = None;
        for k in 0..=self.nx.max(self.ny) as i64 {
            for j in (cj - k).max(0)..=(cj + k).min(self.ny as i64 - 1) {
                for i in (ci - k).max(0)..=(ci + k).min(self.nx as i64 - 1) {
                    if (i - ci).abs() != k && (j - cj).abs() != k {
                        continue; // inside the ring: seen already
                    }
                    for &id in &self.items[j as usize * self.nx + i as usize] {
                        let c = placed[id as usize].center;
                        let dist = (c[0] - p[0]).hypot(c[1] - p[1]);
                        if best.is_none_or(|(b, _)| dist < b) {
                            best = Some((dist, id));
                        }
                    }
                }
            }
            // Centres beyond ring k lie at least k cells from p.
            if best.is_some_and(|(b, _)| b <= k as f64 * self.cell) {
                break;
            }
        }
        best.map(|(_, id)| id)
    }

    /// Calls `f` for every floe whose centre may lie within `reach` of `c`; stops early when
    /// `f` returns false, and returns false then.
    fn all_near(&self, c: P2, reach: f64, mut f: impl FnMut(u32) -> bool) -> bool {
        let (i0, i1) = (
            self.index(c[0] - reach, self.nx),
            self.index(c[0] + reach, self.nx),
        );
        let (j0, j1) = (
            self.index(c[1] - reach, self.ny),
            self.index(c[1] + reach, self.ny),
        );
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &id in &self.items[j * self.nx + i] {
                    if !f(id) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// A draw from Normal(mean, variance) truncated below at `minimum`, by resampling so no
/// probability piles up at the limit.
fn truncated_normal(
    rng: &mut Pcg64,
    n: Normal,
    minimum: f64,
    what: &'static str,
) -> Result<f64, FloeError> {
    let std = n.variance.sqrt();
    let dist = BoxMuller { mean: n.mean, std };
    truncated(rng, &dist, minimum, f64::INFINITY).ok_or(FloeError::BelowMinimum {
        what,
        mean: n.mean,
        std,
        minimum,
    })
}

fn draw_body(
    kind: Kind,
    thickness: Normal,
    field: &FloeField,
    rng: &mut Pcg64,
) -> Result<Body, FloeError> {
    let d = field.particle_diameter;
    let (a, b, rectangle) = match kind {
        Kind::Circle { diameter } => (
            0.5 * truncated_normal(rng, diameter, d, "diameter")?,
            0.0,
            false,
        ),
        Kind::Rectangle {
            length,
            aspect_ratio,
        } => {
            // Both sides must hold a particle: the short side is aspect·length (or length).
            let minimum = d / aspect_ratio.min(1.0);
            let l = truncated_normal(rng, length, minimum, "length")?;
            (0.5 * l, 0.5 * l * aspect_ratio, true)
        }
    };
    let h = truncated_normal(rng, thickness, d, "thickness")?;
    let fit = layer_fit(h, d, field.packing);
    Ok(Body {
        a,
        b,
        rectangle,
        angle: 0.0,
        center: [0.0, 0.0],
        thickness: h,
        lattice_diameter: fit.diameter,
        area: if rectangle { 4.0 * a * b } else { PI * a * a },
        bound: a.hypot(b),
    })
}

/// The field's area, `length` × `width` [m], and its particle diameter `d` [m]: where
/// [`placed_field`] may put floes and the clearance it keeps.
#[derive(Clone, Copy)]
struct Room {
    length: f64,
    width: f64,
    d: f64,
}

/// Circular or rectangular floes placed at random without overlap (with the clearance of
/// [`clearance`]), round by round, until their area reaches the field's concentration.
fn placed_field(
    field: &FloeField,
    kind: Kind,
    thickness: Normal,
    rng: &mut Pcg64,
) -> Result<Vec<Floe>, FloeError> {
    let (length, width, d) = (field.length, field.width, field.particle_diameter);
    let room = Room { length, width, d };
    let field_area = length * width;
    let target = field.concentration;
    let target_area = target * field_area;
    let tolerance_area = CONCENTRATION_TOLERANCE * field_area;
    let mut placed: Vec<Body> = Vec::new();
    let mut buckets: Option<Buckets> = None;
    let mut placed_area = 0.0;
    // Largest bounding radius and clearance among placed floes: the neighbour-search reach.
    let (mut max_bound, mut max_clear) = (0.0f64, d);
    let mut drawn = 0usize;
    let mut idle_rounds = 0;
    for _ in 0..MAX_ROUNDS {
        let remaining = target_area - placed_area;
        // Close enough: a tenth of the tolerance is left at most.
        if remaining <= 0.1 * tolerance_area {
            break;
        }
        // Near jamming most floes find no room: a round then still tries a few floes, and in
        // a large field floes worth a twentieth of the target area, so the effort to fill
        // the last gaps grows with the field.
        let pool_goal = remaining.max(MIN_POOL_SHARE * target_area);
        let pool = draw_pool(kind, thickness, field, rng, pool_goal, &mut drawn)?;
        let bk = buckets
            .get_or_insert_with(|| Buckets::new(length, width, 2.0 * pool[0].bound + 2.0 * d));
        let placed_before = placed.len();
        let mut skip_above = f64::INFINITY;
        for mut body in pool {
            let remaining = target_area - placed_area;
            // Skip a floe that overshoots by more than the tolerance, or that would leave
            // the concentration farther from the target than it is now.
            if body.area
                > (remaining + tolerance_area)
                    .min(2.0 * remaining)
                    .min(skip_above)
            {
                continue;
            }
            if !try_place(&mut body, &placed, bk, room, (max_bound, max_clear), rng) {
                skip_above = SKIP_AFTER_FAILURE * body.area;
            } else {
                let id = placed.len() as u32;
                bk.insert(body.center, id);
                max_bound = max_bound.max(body.bound);
                max_clear = max_clear.max(body.lattice_diameter);
                placed_area += body.area;
                placed.push(body);
            }
        }
        if placed.len() == placed_before {
            idle_rounds += 1;
            if idle_rounds >= MAX_IDLE_ROUNDS {
                break; // the area is jammed for these floes
            }
        } else {
            idle_rounds = 0;
        }
    }
    let reached = placed_area / field_area;
    if (reached - target).abs() > CONCENTRATION_TOLERANCE {
        return Err(FloeError::ConcentrationNotReached {
            target,
            reached,
            placed: placed.len(),
        });
    }
    Ok(floes_of(&placed, field.position))
}

/// Draws floes until their area reaches `goal` [m²] (and at least [`MIN_POOL`] of them),
/// largest first; `drawn` counts every floe drawn for the field, refused past [`MAX_FLOES`].
fn draw_pool(
    kind: Kind,
    thickness: Normal,
    field: &FloeField,
    rng: &mut Pcg64,
    goal: f64,
    drawn: &mut usize,
) -> Result<Vec<Body>, FloeError> {
    let mut pool = Vec::new();
    let mut pool_area = 0.0;
    while pool_area < goal || pool.len() < MIN_POOL {
        let body = draw_body(kind, thickness, field, rng)?;
        pool_area += body.area;
        pool.push(body);
        *drawn += 1;
        if *drawn > MAX_FLOES {
            return Err(FloeError::TooManyFloes {
                count: *drawn,
                max: MAX_FLOES,
            });
        }
    }
    pool.sort_by(|p, q| q.area.total_cmp(&p.area)); // stable: ties keep draw order
    Ok(pool)
}

/// Tries to place `body`: first at uniformly random centres, then into the gaps beside
/// placed floes ([`into_gap`]); true when it fits (its centre and angle then set).
/// `max_bound` and `max_clear` are the largest bounding radius and clearance among the placed
/// floes [m]: the reach of the neighbour search.
fn try_place(
    body: &mut Body,
    placed: &[Body],
    bk: &Buckets,
    room: Room,
    (max_bound, max_clear): (f64, f64),
    rng: &mut Pcg64,
) -> bool {
    let Room { length, width, d } = room;
    let reach_base = body.bound + max_bound;
    for attempt in 0..UNIFORM_TRIES + CONTACT_TRIES {
        if body.rectangle {
            body.angle = PI * rng.random::<f64>();
        }
        let [hx, hy] = body.half_extents();
        if 2.0 * hx > length || 2.0 * hy > width {
            continue; // does not fit this way round
        }
        if attempt < UNIFORM_TRIES || placed.is_empty() {
            body.center = [
                hx + (length - 2.0 * hx) * rng.random::<f64>(),
                hy + (width - 2.0 * hy) * rng.random::<f64>(),
            ];
        } else {
            // Into a gap: against the placed floe nearest a random point, on the
            // side facing that point. Points fall mostly in the large gaps, so
            // this finds the room that uniform sampling misses near jamming.
            let p = [length * rng.random::<f64>(), width * rng.random::<f64>()];
            let Some(qi) = bk.nearest(p, placed) else {
                continue;
            };
            let q = placed[qi as usize];
            into_gap(body, &q, p, d, rng);
        }
        if fits(
            body,
            placed,
            bk,
            room,
            reach_base + max_clear.max(d.max(body.lattice_diameter)),
        ) {
            return true;
        }
    }
    false
}

/// Whether `body` lies inside the room and clear of every placed floe within `reach` [m] of
/// its centre.
fn fits(body: &Body, placed: &[Body], bk: &Buckets, room: Room, reach: f64) -> bool {
    let [hx, hy] = body.half_extents();
    let [x, y] = body.center;
    if x - hx < 0.0 || x + hx > room.length || y - hy < 0.0 || y + hy > room.width {
        return false;
    }
    bk.all_near(body.center, reach, |id| {
        let q = &placed[id as usize];
        let clear = clearance(room.d, body, q);
        // Bounding circles far enough apart settle most pairs without the exact test.
        let centres = (body.center[0] - q.center[0]).hypot(body.center[1] - q.center[1]);
        centres - body.bound - q.bound >= clear || body_distance(body, q) >= clear
    })
}

/// Puts `body` against the placed floe `q`, on the side facing the random point `p`, with
/// the clearance for particles of `d` [m]: brick-wise beside a rectangle most of the time,
/// else touching along the ray from `q`'s centre towards `p`.
fn into_gap(body: &mut Body, q: &Body, p: P2, d: f64, rng: &mut Pcg64) {
    let clear = clearance(d, body, q);
    let want = clear * (1.0 + 1e-6); // margin over round-off
    let (dx, dy) = (p[0] - q.center[0], p[1] - q.center[1]);
    let theta = if dx == 0.0 && dy == 0.0 {
        TAU * rng.random::<f64>()
    } else {
        dy.atan2(dx)
    };
    if body.rectangle && rng.random::<f64>() < 0.75 {
        brick_wise(body, q, theta, [dx, dy], want, rng);
    } else {
        body.center = touching(body, q, want, q.center, [theta.cos(), theta.sin()]);
    }
}

/// Puts the rectangle `body` parallel or crosswise to the rectangle `q`, against the face of
/// `q` at the angle `theta` (towards the point `q.center + [dx, dy]`), `want` [m] from it.
fn brick_wise(body: &mut Body, q: &Body, theta: f64, [dx, dy]: P2, want: f64, rng: &mut Pcg64) {
    // Brick-wise: parallel or crosswise to q, against the face of q
    // facing the point. Randomly oriented rectangles jam near 0.5 with
    // the clearance; aligned neighbours fill the gaps much better.
    let turn = rng.random_range(0..2u32);
    let face = ((theta - q.angle) / FRAC_PI_2).round().rem_euclid(4.0) as u32;
    body.angle = (q.angle + f64::from(turn) * FRAC_PI_2).rem_euclid(PI);
    let phi = q.angle + f64::from(face) * FRAC_PI_2;
    let (s, c) = phi.sin_cos();
    // Half sides along the face normal n = (c, s) and tangent (−s, c).
    let (q_n, q_t) = if face % 2 == 0 {
        (q.a, q.b)
    } else {
        (q.b, q.a)
    };
    let (own_n, own_t) = if (face + turn) % 2 == 0 {
        (body.a, body.b)
    } else {
        (body.b, body.a)
    };
    let reach_t = q_t + own_t;
    // Slide towards the point; half the time flush with q's corner on
    // that side, which leaves the straightest gaps to fill next.
    let toward = -s * dx + c * dy;
    let slide = if rng.random::<bool>() {
        (q_t - own_t).abs().copysign(toward)
    } else {
        toward.clamp(-reach_t, reach_t)
    };
    // Aligned boxes: the gap is the separation along n (or more, where
    // the tangent spans do not overlap).
    let t = q_n + own_n + want;
    body.center = [
        q.center[0] + t * c - slide * s,
        q.center[1] + t * s + slide * c,
    ];
}

/// The placed floes as the field's floes, their centres moved to the field's `position`.
fn floes_of(placed: &[Body], [x0, y0]: [f64; 2]) -> Vec<Floe> {
    placed
        .iter()
        .map(|b| Floe {
            outline: if b.rectangle {
                FloeOutline::Rectangle {
                    length: 2.0 * b.a,
                    width: 2.0 * b.b,
                    angle: b.angle,
                }
            } else {
                FloeOutline::Circle { radius: b.a }
            },
            thickness: b.thickness,
            center: [b.center[0] + x0, b.center[1] + y0],
        })
        .collect()
}

/// The centre on the ray `origin + t·dir` (t ≥ 0, `dir` a unit vector, `origin` a centre
/// at which `body` overlaps `q`) that puts `body` (at its orientation) just beyond `want`
/// from `q`: a bisection whose upper end always keeps that distance. Translating a convex body along a ray, its distance to another convex body is
/// convex in t, hence non-decreasing once positive, so bisection finds the contact.
fn touching(body: &Body, q: &Body, want: f64, origin: P2, dir: P2) -> P2 {
    let mut probe = *body;
    let mut at = |t: f64| {
        probe.center = [origin[0] + t * dir[0], origin[1] + t * dir[1]];
        body_distance(&probe, q)
    };
    // At this t the bounding circles are `want` apart along any ray from q's centre, and
    // along a face normal from a slid origin (separation along the normal ≥ t − both halves).
    let (mut lo, mut hi) = (0.0, body.bound + q.bound + want * 1.01);
    // 2⁻³² of a floe size: far below the clearance margin.
    for _ in 0..32 {
        let mid = 0.5 * (lo + hi);
        if at(mid) >= want {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    [origin[0] + hi * dir[0], origin[1] + hi * dir[1]]
}

// ---------------------------------------------------------------------------------------
// Polygon geometry

fn polygon_area(p: &[P2]) -> f64 {
    let n = p.len();
    if n < 3 {
        return 0.0;
    }
    // Shoelace about the first vertex: less cancellation for polygons far from the origin.
    let o = p[0];
    let mut twice = 0.0;
    for i in 1..n - 1 {
        let (a, b) = (p[i], p[i + 1]);
        twice += (a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]);
    }
    0.5 * twice
}

fn polygon_centroid(p: &[P2], area: f64) -> P2 {
    let o = p[0];
    let (mut cx, mut cy) = (0.0, 0.0);
    for i in 1..p.len() - 1 {
        let (a, b) = (
            [p[i][0] - o[0], p[i][1] - o[1]],
            [p[i + 1][0] - o[0], p[i + 1][1] - o[1]],
        );
        let cross = a[0] * b[1] - b[0] * a[1];
        cx += (a[0] + b[0]) * cross;
        cy += (a[1] + b[1]) * cross;
    }
    [o[0] + cx / (6.0 * area), o[1] + cy / (6.0 * area)]
}

/// Clips a convex CCW polygon to the half-plane n·x ≤ c (Sutherland–Hodgman), into `out`.
fn clip_half_plane(poly: &[P2], n: P2, c: f64, out: &mut Vec<P2>) {
    out.clear();
    let len = poly.len();
    for i in 0..len {
        let (a, b) = (poly[i], poly[(i + 1) % len]);
        let da = n[0] * a[0] + n[1] * a[1] - c;
        let db = n[0] * b[0] + n[1] * b[1] - c;
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            let t = da / (da - db);
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
}

/// A convex CCW polygon with every edge moved inward by `gap`: the intersection of the
/// shifted edge half-planes (empty when the polygon is thinner than 2·gap).
fn shrink_convex(poly: &[P2], gap: f64) -> Vec<P2> {
    let mut cur = poly.to_vec();
    let mut scratch = Vec::new();
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        if len <= 0.0 {
            continue;
        }
        let n = [(b[1] - a[1]) / len, (a[0] - b[0]) / len]; // outward unit normal (CCW)
        let c = n[0] * a[0] + n[1] * a[1] - gap;
        clip_half_plane(&cur, n, c, &mut scratch);
        std::mem::swap(&mut cur, &mut scratch);
        if cur.len() < 3 {
            return Vec::new();
        }
    }
    cur
}

/// Whether p lies inside a polygon or within `eps` of its boundary (even–odd rule, so any
/// simple polygon works, not only the convex cells generated here).
fn inside_polygon(poly: &[P2], p: P2, eps: f64) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    // Only points the crossing test calls outside need the (costlier) boundary check.
    inside || (0..n).any(|i| point_segment_distance(p, poly[i], poly[(i + 1) % n]) <= eps)
}

#[cfg(test)]
mod tests {
    // Rule pinned: floe fields hit their target concentration (±0.02) without overlap, with
    // the requested size and thickness statistics, reproducibly per seed; a floe's particles
    // lie inside its outline and its layers make up its thickness exactly.
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    fn field(length: f64, width: f64, concentration: f64, shapes: FloeShapes) -> FloeField {
        FloeField {
            length,
            width,
            position: [-40.0, 15.0],
            concentration,
            shapes,
            particle_diameter: 0.5,
            packing: Packing::Cubic,
            velocity: DVec3::ZERO,
        }
    }

    fn polygons(size: f64, thickness: f64) -> FloeShapes {
        FloeShapes::Polygon {
            average_size: size,
            thickness,
        }
    }

    fn normal(mean: f64, variance: f64) -> Normal {
        Normal { mean, variance }
    }

    // Mean 5 m, variance 1 m²: the truncation at d = 0.5 m lies 4.5 σ below the mean.
    fn circles() -> FloeShapes {
        FloeShapes::Circle {
            diameter: normal(5.0, 1.0),
            thickness: normal(1.5, 0.04),
        }
    }

    // Short side 0.7·length: truncation at 0.5/0.7 m lies 4.3 σ below the mean length.
    fn rectangles() -> FloeShapes {
        FloeShapes::Rectangle {
            length: normal(5.0, 1.0),
            aspect_ratio: 0.7,
            thickness: normal(1.5, 0.04),
        }
    }

    fn corners(f: &Floe) -> Vec<P2> {
        let FloeOutline::Rectangle {
            length,
            width,
            angle,
        } = f.outline
        else {
            panic!("not a rectangle")
        };
        let (s, c) = angle.sin_cos();
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|(u, v)| {
                let (u, v) = (0.5 * length * u, 0.5 * width * v);
                [f.center[0] + c * u - s * v, f.center[1] + s * u + c * v]
            })
            .collect()
    }

    fn segments_cross(a: P2, b: P2, c: P2, d: P2) -> bool {
        let orient =
            |p: P2, q: P2, r: P2| (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
        let (o1, o2) = (orient(a, b, c), orient(a, b, d));
        let (o3, o4) = (orient(c, d, a), orient(c, d, b));
        o1 * o2 <= 0.0 && o3 * o4 <= 0.0
    }

    /// Distance between two polygons by brute force, independent of the SAT in the code:
    /// 0 if edges cross or one contains the other, else the least vertex–edge distance.
    fn brute_distance(p: &[P2], q: &[P2]) -> f64 {
        let n = |s: &[P2], i: usize| s[(i + 1) % s.len()];
        for i in 0..p.len() {
            for j in 0..q.len() {
                if segments_cross(p[i], n(p, i), q[j], n(q, j)) {
                    return 0.0;
                }
            }
        }
        if inside_polygon(q, p[0], 0.0) || inside_polygon(p, q[0], 0.0) {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for (s, t) in [(p, q), (q, p)] {
            for v in s {
                for j in 0..t.len() {
                    best = best.min(point_segment_distance(*v, t[j], n(t, j)));
                }
            }
        }
        best
    }

    fn mean_std(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let v = x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0);
        (m, v.sqrt())
    }

    #[test]
    fn voronoi_cells_tile_the_area() {
        let f = field(97.0, 61.0, 0.5, polygons(7.0, 1.0));
        let mut rng = Pcg64::seed_from_u64(3);
        let g = seed_grid(&f, 7.0, &mut rng).unwrap();
        let cells = voronoi_cells(&f, &g);
        assert_eq!(cells.len(), 14 * 9);
        let total: f64 = cells.iter().map(|c| polygon_area(c)).sum();
        // Tolerance 1e-9 relative to L·W (round-off of independent clippings).
        assert!((total - 97.0 * 61.0).abs() <= 1e-9 * 97.0 * 61.0, "{total}");
        for (c, s) in cells.iter().zip(&g.seeds) {
            assert!(polygon_area(c) > 0.0, "cell not CCW");
            assert!(inside_polygon(c, *s, 0.0), "seed outside its cell");
        }
    }

    #[test]
    fn voronoi_cells_are_nearest_seed_regions() {
        // Brute force: every cell vertex is (to 1e-9 m) no closer to another seed.
        let f = field(40.0, 30.0, 0.5, polygons(5.0, 1.0));
        let mut rng = Pcg64::seed_from_u64(11);
        let g = seed_grid(&f, 5.0, &mut rng).unwrap();
        let cells = voronoi_cells(&f, &g);
        for (c, s) in cells.iter().zip(&g.seeds) {
            for v in c {
                let own = (v[0] - s[0]).hypot(v[1] - s[1]);
                for q in &g.seeds {
                    assert!((v[0] - q[0]).hypot(v[1] - q[1]) >= own - 1e-9);
                }
            }
        }
    }

    #[test]
    fn polygon_concentration_hits_targets() {
        for (i, target) in [0.3, 0.5, 0.7].into_iter().enumerate() {
            let f = field(300.0, 300.0, target, polygons(10.0, 1.2));
            let floes = generate(&f, 100 + i as u64).unwrap();
            assert!(floes.len() >= 200, "{} floes", floes.len());
            let c = concentration(&floes, &f);
            assert!((c - target).abs() <= 0.02, "target {target}: {c}");
            assert!(floes.iter().all(|f| f.thickness == 1.2));
            for fl in &floes {
                let FloeOutline::Polygon(v) = &fl.outline else {
                    panic!("not a polygon")
                };
                assert!(polygon_area(v) > 0.0);
                // Inside the area by the gap (0.25 m here), to 1e-9 m.
                for p in v {
                    assert!(p[0] >= -40.0 + 0.25 - 1e-9 && p[0] <= 260.0 - 0.25 + 1e-9);
                    assert!(p[1] >= 15.0 + 0.25 - 1e-9 && p[1] <= 315.0 - 0.25 + 1e-9);
                }
            }
        }
    }

    #[test]
    fn polygon_floes_particles_stay_one_diameter_apart() {
        let f = field(160.0, 160.0, 0.7, polygons(10.0, 0.5));
        let floes = generate(&f, 5).unwrap();
        assert!(floes.len() >= 150);
        let mut particles: Vec<(usize, DVec3)> = Vec::new();
        let mut d = 0.0;
        for (i, fl) in floes.iter().enumerate() {
            let p = fill(fl, f.particle_diameter, f.packing, 0.9, 1);
            d = p.diameter;
            particles.extend(p.positions.into_iter().map(|x| (i, x)));
        }
        // Hash on cells of one diameter; only pairs of different floes matter.
        let key = |p: DVec3| ((p.x / d).floor() as i64, (p.y / d).floor() as i64);
        let mut cells: BTreeMap<(i64, i64), Vec<usize>> = BTreeMap::new();
        for (k, (_, p)) in particles.iter().enumerate() {
            cells.entry(key(*p)).or_default().push(k);
        }
        let mut checked = 0;
        for (k, (floe, p)) in particles.iter().enumerate() {
            let (cx, cy) = key(*p);
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for &m in cells.get(&(cx + dx, cy + dy)).map_or(&[][..], |v| &v[..]) {
                        let (other, q) = particles[m];
                        if m > k && other != *floe {
                            checked += 1;
                            // Tolerance 1 % of d.
                            assert!((*p - q).length() >= 0.99 * d, "floes {floe} and {other}");
                        }
                    }
                }
            }
        }
        assert!(checked > 0, "no neighbouring floes were compared");
    }

    #[test]
    fn polygon_target_above_tessellation_is_an_error() {
        let f = field(100.0, 100.0, 0.99, polygons(10.0, 1.0));
        match generate(&f, 1) {
            Err(FloeError::PolygonConcentrationTooHigh { target, max }) => {
                assert_eq!(target, 0.99);
                // Gap 0.25 m per side on ~10 m cells loses ≈ 10 %: max ≈ 0.9.
                assert!(max > 0.85 && max < 0.95, "{max}");
                let msg = generate(&f, 1).unwrap_err().to_string();
                assert!(msg.contains("maximum"), "{msg}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn circle_and_rectangle_concentration_hits_targets() {
        for shapes in [circles(), rectangles()] {
            for target in [0.3, 0.5] {
                let f = field(150.0, 150.0, target, shapes);
                let floes = generate(&f, 9).unwrap();
                assert!(floes.len() >= 200, "{} floes", floes.len());
                let c = concentration(&floes, &f);
                assert!((c - target).abs() <= 0.02, "target {target}: {c}");
            }
        }
    }

    #[test]
    fn circles_and_rectangles_never_overlap_and_stay_inside() {
        for shapes in [circles(), rectangles()] {
            let f = field(120.0, 100.0, 0.5, shapes);
            let floes = generate(&f, 21).unwrap();
            let (x0, y0, x1, y1) = (-40.0, 15.0, 80.0, 115.0);
            for (i, a) in floes.iter().enumerate() {
                match a.outline {
                    FloeOutline::Circle { radius } => {
                        let [x, y] = a.center;
                        // Inside to 1e-9 m.
                        assert!(x - radius >= x0 - 1e-9 && x + radius <= x1 + 1e-9);
                        assert!(y - radius >= y0 - 1e-9 && y + radius <= y1 + 1e-9);
                    }
                    _ => {
                        for p in corners(a) {
                            assert!(p[0] >= x0 - 1e-9 && p[0] <= x1 + 1e-9);
                            assert!(p[1] >= y0 - 1e-9 && p[1] <= y1 + 1e-9);
                        }
                    }
                }
                for b in &floes[i + 1..] {
                    let gap = match (&a.outline, &b.outline) {
                        (
                            FloeOutline::Circle { radius: ra },
                            FloeOutline::Circle { radius: rb },
                        ) => (a.center[0] - b.center[0]).hypot(a.center[1] - b.center[1]) - ra - rb,
                        _ => brute_distance(&corners(a), &corners(b)),
                    };
                    // Clearance one particle diameter (0.5 m), to 1e-9 relative.
                    assert!(gap >= 0.5 * (1.0 - 1e-9), "gap {gap}");
                }
            }
        }
    }

    #[test]
    fn sizes_and_thicknesses_follow_the_normals() {
        for shapes in [circles(), rectangles()] {
            let f = field(250.0, 250.0, 0.3, shapes);
            let floes = generate(&f, 17).unwrap();
            assert!(floes.len() >= 200);
            let sizes: Vec<f64> = floes
                .iter()
                .map(|f| match f.outline {
                    FloeOutline::Circle { radius } => 2.0 * radius,
                    FloeOutline::Rectangle { length, width, .. } => {
                        assert!((width - 0.7 * length).abs() < 1e-12);
                        length
                    }
                    FloeOutline::Polygon(_) => unreachable!(),
                })
                .collect();
            let h: Vec<f64> = floes.iter().map(|f| f.thickness).collect();
            let (m, s) = mean_std(&sizes);
            // Within 10 % of the inputs: mean 5 m, std 1 m.
            assert!(
                (m - 5.0).abs() <= 0.5 && (s - 1.0).abs() <= 0.1,
                "size {m} ± {s}"
            );
            let (m, s) = mean_std(&h);
            assert!(
                (m - 1.5).abs() <= 0.15 && (s - 0.2).abs() <= 0.02,
                "thickness {m} ± {s}"
            );
        }
    }

    #[test]
    fn truncated_normal_resamples_instead_of_clamping() {
        let mut rng = Pcg64::seed_from_u64(2);
        let n = normal(0.5, 0.01); // half the mass lies below the 0.5 limit
        let x: Vec<f64> = (0..20_000)
            .map(|_| truncated_normal(&mut rng, n, 0.5, "diameter").unwrap())
            .collect();
        assert!(x.iter().all(|&v| v >= 0.5));
        // Clamping would pile ~50 % exactly at 0.5; a resampled half-normal puts ~0.8 % of
        // its mass within 0.001 (σ/100) of the limit. Tolerance: below 2 %.
        let near = x.iter().filter(|&&v| v < 0.501).count() as f64 / x.len() as f64;
        assert!(near < 0.02, "{near}");
        // Mean of a half-normal: 0.5 + σ·√(2/π) = 0.5798; tolerance 0.005 (≈ 8 standard errors).
        let m = x.iter().sum::<f64>() / x.len() as f64;
        assert!((m - 0.5798).abs() < 0.005, "{m}");
        assert!(matches!(
            truncated_normal(&mut rng, normal(0.1, 1e-4), 0.5, "thickness"),
            Err(FloeError::BelowMinimum { .. })
        ));
    }

    #[test]
    fn unreachable_circle_concentration_is_an_error() {
        let f = field(60.0, 60.0, 0.9, circles());
        match generate(&f, 4) {
            Err(e @ FloeError::ConcentrationNotReached { .. }) => {
                let FloeError::ConcentrationNotReached { reached, .. } = e else {
                    unreachable!()
                };
                assert!(reached > 0.3 && reached < 0.88, "{reached}");
                let msg = e.to_string();
                assert!(msg.contains("polygon") && msg.contains("lower"), "{msg}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn invalid_fields_are_errors_not_panics() {
        let mut f = field(100.0, 100.0, 0.5, circles());
        f.concentration = 1.5;
        assert!(matches!(
            generate(&f, 0),
            Err(FloeError::Invalid {
                what: "concentration",
                ..
            })
        ));
        let f = field(f64::NAN, 100.0, 0.5, polygons(10.0, 1.0));
        assert!(matches!(
            generate(&f, 0),
            Err(FloeError::Invalid { what: "length", .. })
        ));
        let f = field(1e9, 1e9, 0.5, polygons(1.0, 1.0));
        assert!(matches!(
            generate(&f, 0),
            Err(FloeError::TooManyFloes { .. })
        ));
        let f = field(
            100.0,
            100.0,
            0.5,
            FloeShapes::Circle {
                diameter: normal(0.1, 1e-4),
                thickness: normal(1.0, 0.01),
            },
        );
        assert!(matches!(
            generate(&f, 0),
            Err(FloeError::BelowMinimum {
                what: "diameter",
                ..
            })
        ));
    }

    #[test]
    fn same_seed_same_field_other_seed_other_field() {
        for shapes in [polygons(8.0, 1.0), circles(), rectangles()] {
            let f = field(80.0, 60.0, 0.4, shapes);
            let a = generate(&f, 42).unwrap();
            assert_eq!(a, generate(&f, 42).unwrap());
            assert_ne!(a, generate(&f, 43).unwrap());
        }
    }

    #[test]
    fn layer_fit_makes_up_the_thickness_exactly() {
        let c = layer_fit(1.0, 0.3, Packing::Cubic);
        assert_eq!(c.layers, 3);
        assert!((c.diameter - 1.0 / 3.0).abs() < 1e-15);
        let h = layer_fit(1.0, 0.3, Packing::Hexagonal);
        // 1.0 / (0.3·√(2/3)) = 4.08 → 4 layers, d' = 1/(4·√(2/3)).
        assert_eq!(h.layers, 4);
        assert!((h.diameter - 1.0 / (4.0 * (2.0f64 / 3.0).sqrt())).abs() < 1e-15);
        assert!((h.layers as f64 * h.layer_spacing - 1.0).abs() < 1e-15);
        // Thinner than one layer: one layer of the full thickness.
        assert_eq!(layer_fit(0.1, 0.3, Packing::Cubic).layers, 1);
    }

    #[test]
    fn big_circle_fill_matches_area_and_thickness() {
        for packing in [Packing::Cubic, Packing::Hexagonal] {
            let floe = Floe {
                outline: FloeOutline::Circle { radius: 25.0 },
                thickness: 1.3,
                center: [3.0, -7.0],
            };
            let p = fill(&floe, 0.5, packing, 0.9, 1);
            // Cubic: 1.3/0.5 = 2.6 → 3 layers; hexagonal: 1.3/(0.5·0.8165) = 3.18 → 3.
            assert_eq!(p.layers, 3);
            assert!((p.layers as f64 * p.layer_spacing - 1.3).abs() < 1e-12);
            let expected = std::f64::consts::PI * 625.0 * 1.3 / p.volumes[0];
            let n = p.positions.len() as f64;
            // R/d' ≈ 50–58: lattice points in a disc match the area to well under 1 %.
            assert!(
                (n / expected - 1.0).abs() < 0.01,
                "{packing:?}: {n} vs {expected}"
            );
            for q in &p.positions {
                assert!((q.x - 3.0).hypot(q.y + 7.0) <= 25.0 + 1e-9);
            }
            // The count without filling bounds the fill, by the edge cells at most.
            let counted = count(&floe, 0.5, packing);
            assert!(
                counted >= n && counted < 1.06 * n,
                "{packing:?}: {counted} vs {n}"
            );
            let zmin = p
                .positions
                .iter()
                .map(|q| q.z)
                .fold(f64::INFINITY, f64::min);
            let zmax = p
                .positions
                .iter()
                .map(|q| q.z)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!((zmin - 0.5 * p.layer_spacing + 0.9 * 1.3).abs() < 1e-12);
            assert!((zmax + 0.5 * p.layer_spacing - 0.1 * 1.3).abs() < 1e-12);
        }
    }

    #[test]
    fn rotated_rectangle_fill_is_a_rotated_grid() {
        let floe = Floe {
            outline: FloeOutline::Rectangle {
                length: 6.1,
                width: 2.9,
                angle: 0.7,
            },
            thickness: 1.0,
            center: [10.0, 20.0],
        };
        let p = fill(&floe, 0.5, Packing::Cubic, 0.9, 1);
        assert_eq!(p.layers, 2);
        // round(6.1/0.5) · round(2.9/0.5) = 12 · 6 points per layer.
        assert_eq!(p.positions.len(), 2 * 12 * 6);
        let (s, c) = 0.7f64.sin_cos();
        for q in &p.positions {
            let (dx, dy) = (q.x - 10.0, q.y - 20.0);
            let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
            assert!(u.abs() <= 3.05 + 1e-9 && v.abs() <= 1.45 + 1e-9);
        }
    }

    #[test]
    fn a_floe_of_absurdly_many_layers_gets_no_particles_rather_than_a_panic() {
        // Once "capacity overflow" in the single-column fill (particle_diameter = 1e-30 m).
        let floe = Floe {
            outline: FloeOutline::Circle { radius: 1.0 },
            thickness: 0.25,
            center: [0.0, 0.0],
        };
        let p = fill(&floe, 1e-30, Packing::Cubic, 0.9, 1);
        assert!(p.positions.is_empty() && p.radii.is_empty());
        assert!(count(&floe, 1e-30, Packing::Cubic) > 1e50);
    }

    #[test]
    fn a_floe_smaller_than_a_particle_gets_one_column() {
        let floe = Floe {
            outline: FloeOutline::Polygon(vec![[0.0, 0.0], [0.1, 0.0], [0.05, 0.08]]),
            thickness: 1.0,
            center: [0.05, 0.03],
        };
        let p = fill(&floe, 0.5, Packing::Cubic, 0.9, 1);
        assert_eq!(p.positions.len(), p.layers);
        assert!(count(&floe, 0.5, Packing::Cubic) >= p.layers as f64);
        assert!(p.positions.iter().all(|q| q.x == 0.05 && q.y == 0.03));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn fill_stays_inside_and_fills_the_thickness(
            length in 0.3f64..12.0,
            aspect in 0.2f64..1.0,
            angle in 0.0f64..6.3,
            h in 0.2f64..3.0,
            hexagonal in any::<bool>(),
        ) {
            let packing = if hexagonal { Packing::Hexagonal } else { Packing::Cubic };
            let width = aspect * length;
            let rect = Floe {
                outline: FloeOutline::Rectangle { length, width, angle },
                thickness: h,
                center: [1.0, 2.0],
            };
            let corners = corners(&rect);
            let poly = Floe { outline: FloeOutline::Polygon(corners.clone()), ..rect.clone() };
            for f in [&rect, &poly] {
                let p = fill(f, 0.4, packing, 0.9, 1);
                prop_assert!(!p.positions.is_empty());
                prop_assert!(count(f, 0.4, packing) >= p.positions.len() as f64);
                prop_assert!((p.layers as f64 * p.layer_spacing - h).abs() < 1e-12);
                let single = p.positions.len() == p.layers;
                for q in &p.positions {
                    prop_assert!(single || inside_polygon(&corners, [q.x, q.y], 1e-9));
                }
            }
        }
    }
}
