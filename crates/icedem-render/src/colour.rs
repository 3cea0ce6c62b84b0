//! Particle colouring: what a colour stands for ([`ColorBy`]), the colour maps, and the range
//! a colour bar shows.
//!
//! Turbo, viridis and greys come from the `colorous` crate (the d3-scale-chromatic maps);
//! `rainbow` is the seed program's blue → red bar (its manual: "the redder, the larger"),
//! which no crate holds in that form.

use icedem::output::frame_store::Frame;

/// The per-particle quantity that gives a particle its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorBy {
    /// |v| [m/s].
    #[default]
    Speed,
    /// Diameter [m].
    Diameter,
    /// One colour for every particle.
    Constant,
    /// The ice body id [-] (floe, sheet, ridge part).
    Body,
    /// The height z of the centre [m].
    Height,
    /// Broken bonds of the particle [-] (the seed's `custom` column).
    BrokenBonds,
    /// |ω| [rad/s].
    Spin,
    /// Crushed fraction 1 − (d/d0)³ [-]: the share of its initial volume a particle has lost
    /// to crushing at the structure (SPEC §2.4b), d its diameter in the frame and d0 at the
    /// start of the run ([`crushed_fraction`]). Its colour bar spans 0..1
    /// ([`ColorBy::natural_range`]). A removed particle (diameter 0) has none (NaN): it is not
    /// drawn and takes no part in a range.
    CrushedFraction,
    /// A component of a vector column: position x or y (z is [`ColorBy::Height`]) [m],
    /// velocity [m/s] or angular velocity [rad/s] along x, y or z; with the columns above,
    /// every per-particle column of a frame.
    Component(Column, Axis),
}

/// A vector column of a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    /// Position [m].
    Position,
    /// Velocity [m/s].
    Velocity,
    /// Angular velocity [rad/s].
    AngularVelocity,
}

/// A Cartesian axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl ColorBy {
    /// Every choice, in menu order.
    pub const ALL: [ColorBy; 16] = [
        ColorBy::Speed,
        ColorBy::Diameter,
        ColorBy::CrushedFraction,
        ColorBy::Constant,
        ColorBy::Body,
        ColorBy::Height,
        ColorBy::BrokenBonds,
        ColorBy::Spin,
        ColorBy::Component(Column::Position, Axis::X),
        ColorBy::Component(Column::Position, Axis::Y),
        ColorBy::Component(Column::Velocity, Axis::X),
        ColorBy::Component(Column::Velocity, Axis::Y),
        ColorBy::Component(Column::Velocity, Axis::Z),
        ColorBy::Component(Column::AngularVelocity, Axis::X),
        ColorBy::Component(Column::AngularVelocity, Axis::Y),
        ColorBy::Component(Column::AngularVelocity, Axis::Z),
    ];

    /// The name used on the command line and in menus.
    pub fn name(self) -> &'static str {
        match self {
            ColorBy::Speed => "speed",
            ColorBy::Diameter => "diameter",
            ColorBy::CrushedFraction => "crushed-fraction",
            ColorBy::Constant => "constant",
            ColorBy::Body => "body",
            ColorBy::Height => "height",
            ColorBy::BrokenBonds => "broken-bonds",
            ColorBy::Spin => "spin",
            ColorBy::Component(c, a) => match (c, a) {
                (Column::Position, Axis::X) => "x",
                (Column::Position, Axis::Y) => "y",
                (Column::Position, Axis::Z) => "z",
                (Column::Velocity, Axis::X) => "vx",
                (Column::Velocity, Axis::Y) => "vy",
                (Column::Velocity, Axis::Z) => "vz",
                (Column::AngularVelocity, Axis::X) => "wx",
                (Column::AngularVelocity, Axis::Y) => "wy",
                (Column::AngularVelocity, Axis::Z) => "wz",
            },
        }
    }

    /// The colour bar's title, with the unit.
    pub fn label(self) -> &'static str {
        match self {
            ColorBy::Speed => "speed [m/s]",
            ColorBy::Diameter => "diameter [m]",
            ColorBy::CrushedFraction => "crushed fraction [-]",
            ColorBy::Constant => "",
            ColorBy::Body => "ice body [-]",
            ColorBy::Height => "height z [m]",
            ColorBy::BrokenBonds => "broken bonds [-]",
            ColorBy::Spin => "angular speed [rad/s]",
            ColorBy::Component(c, a) => match (c, a) {
                (Column::Position, Axis::X) => "x [m]",
                (Column::Position, Axis::Y) => "y [m]",
                (Column::Position, Axis::Z) => "height z [m]",
                (Column::Velocity, Axis::X) => "velocity vx [m/s]",
                (Column::Velocity, Axis::Y) => "velocity vy [m/s]",
                (Column::Velocity, Axis::Z) => "velocity vz [m/s]",
                (Column::AngularVelocity, Axis::X) => "angular velocity ωx [rad/s]",
                (Column::AngularVelocity, Axis::Y) => "angular velocity ωy [rad/s]",
                (Column::AngularVelocity, Axis::Z) => "angular velocity ωz [rad/s]",
            },
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|c| c.name()).collect();
                format!(
                    "unknown colouring `{s}`: choose one of {}",
                    names.join(", ")
                )
            })
    }

    /// The colour-bar range the quantity has by its nature, used unless one is fixed:
    /// 0..1 for [`ColorBy::CrushedFraction`]; `None` (each frame's own range) for the rest.
    pub fn natural_range(self) -> Option<Range> {
        match self {
            ColorBy::CrushedFraction => Some(Range { min: 0.0, max: 1.0 }),
            _ => None,
        }
    }

    /// Whether [`ColorBy::values`] needs the particles' diameters at the start of the run.
    pub fn needs_initial_diameters(self) -> bool {
        self == ColorBy::CrushedFraction
    }

    /// The quantity of every particle of `frame` (`None` for [`ColorBy::Constant`]).
    /// `initial` holds the diameters of `frame`'s particles at the start of the run [m], in
    /// its order (see [`crate::source::Results::initial_diameters`]); only
    /// [`ColorBy::CrushedFraction`] reads it, and without it gives NaN for every particle.
    pub fn values(self, frame: &Frame, initial: Option<&[f32]>) -> Option<Vec<f32>> {
        let norm = |v: &[f32; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        Some(match self {
            ColorBy::Speed => frame.velocities.iter().map(norm).collect(),
            ColorBy::Spin => frame.angular_velocities.iter().map(norm).collect(),
            ColorBy::Diameter => frame.diameters.clone(),
            ColorBy::CrushedFraction => crushed_fraction(&frame.diameters, initial.unwrap_or(&[])),
            ColorBy::Constant => return None,
            ColorBy::Body => frame.bodies.iter().map(|&b| b as f32).collect(),
            ColorBy::BrokenBonds => frame.broken_bonds.iter().map(|&b| b as f32).collect(),
            ColorBy::Height => (0..frame.len())
                .map(|i| frame.position(i).z as f32)
                .collect(),
            ColorBy::Component(c, a) => {
                let k = a as usize;
                match c {
                    Column::Position => (0..frame.len())
                        .map(|i| frame.position(i)[k] as f32)
                        .collect(),
                    Column::Velocity => frame.velocities.iter().map(|v| v[k]).collect(),
                    Column::AngularVelocity => {
                        frame.angular_velocities.iter().map(|v| v[k]).collect()
                    }
                }
            }
        })
    }
}

/// The crushed fraction 1 − (d/d0)³ [-] of each particle: `d` its diameter now, `d0` at the
/// start of the run [m], index by index. NaN where it is undefined: a removed particle
/// (d = 0: the frame store keeps its slot with diameter 0; it lost all its volume, but it is
/// gone, not a fully crushed particle to colour), a particle with no (or no positive) d0.
pub fn crushed_fraction(d: &[f32], d0: &[f32]) -> Vec<f32> {
    d.iter()
        .enumerate()
        .map(|(i, &d)| match d0.get(i) {
            Some(&d0) if d > 0.0 && d.is_finite() && d0 > 0.0 && d0.is_finite() => {
                // In f64: for an untouched particle d == d0 bit for bit, so 0 exactly.
                let r = d as f64 / d0 as f64;
                (1.0 - r * r * r) as f32
            }
            _ => f32::NAN,
        })
        .collect()
}

/// A colour map: t in [0, 1] → sRGB.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Perceptually uniform dark blue → yellow.
    Viridis,
    /// Improved rainbow, dark blue → red.
    #[default]
    Turbo,
    /// The seed program's bar: blue → cyan → green → yellow → red.
    Rainbow,
    /// Light grey → black.
    Greys,
}

impl ColorMap {
    /// Every map, in menu order.
    pub const ALL: [ColorMap; 4] = [
        ColorMap::Turbo,
        ColorMap::Viridis,
        ColorMap::Rainbow,
        ColorMap::Greys,
    ];

    /// The name used on the command line and in menus.
    pub fn name(self) -> &'static str {
        match self {
            ColorMap::Viridis => "viridis",
            ColorMap::Turbo => "turbo",
            ColorMap::Rainbow => "rainbow",
            ColorMap::Greys => "greys",
        }
    }

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|c| c.name()).collect();
                format!(
                    "unknown colour map `{s}`: choose one of {}",
                    names.join(", ")
                )
            })
    }

    /// The colour at `t` (clamped to [0, 1]; NaN gives the bottom colour).
    pub fn at(self, t: f32) -> [u8; 3] {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } as f64;
        let c = match self {
            ColorMap::Viridis => colorous::VIRIDIS.eval_continuous(t),
            ColorMap::Turbo => colorous::TURBO.eval_continuous(t),
            ColorMap::Greys => colorous::GREYS.eval_continuous(0.1 + 0.85 * t),
            ColorMap::Rainbow => {
                return rainbow(t).map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
            }
        };
        [c.r, c.g, c.b]
    }

    /// `n` ≥ 2 colours from bottom to top, for a colour bar or a lookup table.
    pub fn table(self, n: usize) -> Vec<[u8; 3]> {
        let n = n.max(2);
        (0..n).map(|k| self.at(k as f32 / (n - 1) as f32)).collect()
    }
}

/// Blue → cyan → green → yellow → red, piecewise linear in four equal parts.
fn rainbow(t: f64) -> [f64; 3] {
    let s = t * 4.0;
    match s {
        s if s < 1.0 => [0.0, s, 1.0],
        s if s < 2.0 => [0.0, 1.0, 2.0 - s],
        s if s < 3.0 => [s - 2.0, 1.0, 0.0],
        s => [1.0, (4.0 - s).max(0.0), 0.0],
    }
}

/// The narrowest span a colour bar shows of a quantity whose magnitude is its scale (speed,
/// spin, diameter, a velocity or angular velocity component), as a fraction of the larger
/// magnitude of the range's ends [-]. A frame's own range is the spread of its values: the
/// level-cone sheet drifting at 1 m/s spreads by 2 mm/s in its first frames (and a sheet at
/// rest by round-off), which stretched over the whole map is a rainbow. A narrower range is
/// widened about its centre to this span, so a spread under 1 % tints the field about the
/// middle colour, and a uniform field is the middle colour.
pub const MIN_RELATIVE_SPAN: f32 = 1e-2;

/// The narrowest span of any range as a fraction of the larger magnitude of its ends [-]:
/// a position far from the origin, 25 km say, is resolved in f32 to 2 mm (10⁻⁷ of it), and
/// a bar finer than this fraction would have ends that round to the same number.
pub const RESOLVED_SPAN: f32 = 1e-5;

impl ColorBy {
    /// The narrowest span a range of this quantity is widened to, in its own unit: 1 for the
    /// counts and ids (a body id or a bond count has no finer step), 10⁻³ for the rest
    /// (1 mm, 1 mm/s, 1 mrad/s, a crushed fraction of 0.1 %): the floor where the values
    /// sit near zero, or where their magnitude says nothing of their scale (a position's is
    /// where the origin lies).
    pub fn min_span(self) -> f32 {
        match self {
            ColorBy::Body | ColorBy::BrokenBonds | ColorBy::Constant => 1.0,
            _ => 1e-3,
        }
    }

    /// The narrowest span as a fraction of the larger magnitude of the range's ends:
    /// [`MIN_RELATIVE_SPAN`] for the quantities whose magnitude is their scale,
    /// [`RESOLVED_SPAN`] for positions, heights, counts and ids.
    pub fn min_relative_span(self) -> f32 {
        match self {
            ColorBy::Speed
            | ColorBy::Spin
            | ColorBy::Diameter
            | ColorBy::Component(Column::Velocity | Column::AngularVelocity, _) => {
                MIN_RELATIVE_SPAN
            }
            _ => RESOLVED_SPAN,
        }
    }

    /// The colour-bar range of `values` (the finite ones): their smallest and largest,
    /// widened ([`Range::widened`]) to this quantity's [`ColorBy::min_span`] and
    /// [`ColorBy::min_relative_span`].
    pub fn range_of(self, values: impl IntoIterator<Item = f32>) -> Range {
        match extent(values) {
            Some((min, max)) => {
                Range { min, max }.widened(self.min_span(), self.min_relative_span())
            }
            None => Range { min: 0.0, max: 1.0 },
        }
    }
}

/// The smallest and largest finite value, if there is one.
fn extent(values: impl IntoIterator<Item = f32>) -> Option<(f32, f32)> {
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then_some((lo, hi))
}

/// Entries of the table particles take their colour from: odd, so that the middle of a
/// range, where a uniform field sits, is an entry and not the rounding boundary between two
/// (where round-off would split a uniform field into two colours).
pub const TABLE_SIZE: usize = 257;

/// The entry of a [`TABLE_SIZE`] table ([`ColorMap::table`]) for `t` (clamped to [0, 1];
/// NaN gives the bottom entry).
pub fn table_index(t: f32) -> usize {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    (t * (TABLE_SIZE - 1) as f32).round() as usize
}

impl ColorBy {}

/// The range a colour bar spans [unit of the quantity].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Value at the bottom colour.
    pub min: f32,
    /// Value at the top colour.
    pub max: f32,
}

impl Range {
    /// The smallest and largest finite value (0..1 when there is none); a range of one value
    /// is widened by ±0.5 so that value sits mid-bar.
    pub fn of(values: &[f32]) -> Range {
        Self::of_iter(values.iter().copied())
    }

    /// [`Range::of`] the values an iterator gives.
    pub fn of_iter(values: impl IntoIterator<Item = f32>) -> Range {
        let Some((lo, hi)) = extent(values) else {
            return Range { min: 0.0, max: 1.0 };
        };
        if lo == hi {
            return Range {
                min: lo - 0.5,
                max: hi + 0.5,
            };
        }
        Range { min: lo, max: hi }
    }

    /// The range that holds both (the range of a run from those of its frames).
    pub fn union(self, other: Range) -> Range {
        Range {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// This range, widened about its centre where it is narrower than `min_span` [unit of the
    /// quantity] or than `relative` (at least [`RESOLVED_SPAN`]) of the larger magnitude of
    /// its ends.
    pub fn widened(self, min_span: f32, relative: f32) -> Range {
        let scale = self.min.abs().max(self.max.abs());
        let span = (relative.max(RESOLVED_SPAN) * scale).max(min_span);
        if self.max - self.min >= span {
            return self;
        }
        // In f64: the centre of two f32 ends and its ± half span, rounded once.
        let c = 0.5 * (self.min as f64 + self.max as f64);
        let h = 0.5 * span as f64;
        Range {
            min: (c - h) as f32,
            max: (c + h) as f32,
        }
    }

    /// The colour bar's labels, bottom, middle and top, all with the same decimals: those of
    /// 3 significant digits of the larger end (scientific outside 10⁻³..10⁴), and more where
    /// the range is narrow, so the three labels always differ. The bar of a picture, the
    /// window's bar and its range boxes all show these.
    pub fn ticks(&self) -> [String; 3] {
        let mid = 0.5 * (self.min + self.max);
        let values = [self.min, mid, self.max];
        let a = self.min.abs().max(self.max.abs());
        let step = (0.5 * (self.max - self.min)).abs();
        // The decimal exponent of the step between labels: one digit at that place tells
        // them apart.
        let step_exp = if step > 0.0 {
            step.log10().floor() as i32
        } else {
            0
        };
        if a != 0.0 && !(1e-3..1e4).contains(&a) {
            let exp = a.log10().floor() as i32;
            let d = (exp - step_exp).clamp(2, 8) as usize;
            values.map(|v| format!("{v:.d$e}"))
        } else {
            let d = default_decimals(a).max((-step_exp).clamp(0, 9) as usize);
            values.map(|v| format!("{v:.d$}"))
        }
    }

    /// Where `v` lies in the range, 0 at `min`, 1 at `max` (not clamped).
    pub fn fraction(&self, v: f32) -> f32 {
        let span = self.max - self.min;
        if span > 0.0 {
            (v - self.min) / span
        } else {
            0.5
        }
    }
}

/// Decimals for 3 significant digits of a number of magnitude `a` in 10⁻³..10⁴.
fn default_decimals(a: f32) -> usize {
    if a >= 100.0 {
        0
    } else if a >= 10.0 {
        1
    } else if a >= 1.0 {
        2
    } else {
        3
    }
}

/// Packs sRGB and an alpha into the renderer's `Unorm8x4` colour.
pub fn pack(rgb: [u8; 3], alpha: u8) -> u32 {
    u32::from_le_bytes([rgb[0], rgb[1], rgb[2], alpha])
}

#[cfg(test)]
mod tests {
    // Rule: maps run from their documented bottom to top colours and ranges map ends to ends;
    // a range is never narrower than its floors, and its bar labels always differ.
    use super::*;

    #[test]
    fn maps_have_their_documented_ends() {
        // Turbo (d3's polynomial form): near black at 0, dark red at 1.
        let lo = ColorMap::Turbo.at(0.0);
        let hi = ColorMap::Turbo.at(1.0);
        assert!(lo.iter().all(|&c| c < 40), "{lo:?}");
        assert!(hi[0] > 100 && hi[1] < 30 && hi[2] < 30, "{hi:?}");
        // Viridis: #440154 at 0, #fde725 at 1.
        let close = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 6);
        assert!(close(ColorMap::Viridis.at(0.0), [0x44, 0x01, 0x54]));
        assert!(close(ColorMap::Viridis.at(1.0), [0xfd, 0xe7, 0x25]));
        assert_eq!(ColorMap::Rainbow.at(0.0), [0, 0, 255]);
        assert_eq!(ColorMap::Rainbow.at(0.5), [0, 255, 0]);
        assert_eq!(ColorMap::Rainbow.at(1.0), [255, 0, 0]);
        // Out of range and NaN clamp instead of wrapping.
        assert_eq!(ColorMap::Rainbow.at(7.0), [255, 0, 0]);
        assert_eq!(ColorMap::Rainbow.at(f32::NAN), [0, 0, 255]);
    }

    #[test]
    fn ranges_cover_finite_values_only() {
        let r = Range::of(&[3.0, f32::NAN, -1.0, f32::INFINITY, 2.0]);
        assert_eq!(
            r,
            Range {
                min: -1.0,
                max: 3.0
            }
        );
        assert_eq!(r.fraction(-1.0), 0.0);
        assert_eq!(r.fraction(3.0), 1.0);
        assert_eq!(Range::of(&[2.0, 2.0]), Range { min: 1.5, max: 2.5 });
        assert_eq!(Range::of(&[]), Range { min: 0.0, max: 1.0 });
    }

    #[test]
    fn a_field_uniform_but_for_round_off_is_one_colour_mid_map() {
        // A sheet drifting at 1 m/s, its speeds a few f32 ulps apart.
        let speeds: Vec<f32> = (0..100).map(|i| 1.0 + (i % 7) as f32 * 1.2e-7).collect();
        let r = ColorBy::Speed.range_of(speeds.iter().copied());
        assert!(r.max - r.min >= 1e-2 * 0.999, "{r:?}");
        assert!((0.5 * (r.min + r.max) - 1.0).abs() < 1e-6, "centred: {r:?}");
        let table = ColorMap::Turbo.table(TABLE_SIZE);
        let colour = |v: f32| table[table_index(r.fraction(v))];
        assert!(speeds.iter().all(|&v| colour(v) == colour(1.0)));
        assert_eq!(colour(1.0), table[TABLE_SIZE / 2], "mid-map");
        // Exactly uniform: the same, where ±0.5 once made the bar read 0.500..1.50.
        let r = ColorBy::Speed.range_of([2.0; 5]);
        assert!((r.max - r.min - 2e-2).abs() < 1e-6, "{r:?}");
        // A spread of 0.2 %, as the level-cone sheet's at t = 0.1 s, tints the middle fifth.
        let r = ColorBy::Speed.range_of([1.0, 1.002]);
        assert!(
            (r.fraction(1.002) - r.fraction(1.0) - 0.2).abs() < 1e-3,
            "{r:?}"
        );
        // A position's magnitude is where the origin lies, not its scale: 1 mm stays 1 mm
        // at x = 7 m, and far out the span is what f32 resolves.
        let x = ColorBy::Component(Column::Position, Axis::X);
        let r = x.range_of([7.0, 7.0005]);
        assert!((r.max - r.min - 1e-3).abs() < 1e-5, "{r:?}");
        let r = x.range_of([25_000.0; 2]);
        assert!(r.max - r.min >= 0.2 && r.max > r.min, "{r:?}");
        // Near zero the floor of the quantity holds: 1 mm/s for a velocity component.
        let r = ColorBy::Component(Column::Velocity, Axis::Z).range_of([1e-9, -2e-9]);
        assert!((r.max - r.min - 1e-3).abs() < 1e-9, "{r:?}");
        // A count's floor is one count: a uniform count sits mid-bar between ±0.5.
        assert_eq!(
            ColorBy::BrokenBonds.range_of([3.0, 3.0]),
            Range { min: 2.5, max: 3.5 }
        );
        // A range wider than the floors is the values' own.
        let wide = ColorBy::Speed.range_of([0.875, 2.69]);
        assert_eq!(
            wide,
            Range {
                min: 0.875,
                max: 2.69
            }
        );
    }

    #[test]
    fn the_bar_labels_always_differ_and_read_the_range() {
        // Widened ranges about 1, 0, large and small values, as narrow as the rule allows,
        // and ordinary ones: bottom, middle and top labels must differ and parse back to
        // within a label step of the ends.
        let mut ranges = vec![
            Range {
                min: 0.875,
                max: 2.69,
            },
            Range {
                min: 0.0,
                max: 3000.0,
            },
            Range {
                min: -2.5,
                max: 2.5,
            },
        ];
        for (c, v) in [
            (ColorBy::Speed, 1.0f32),
            (ColorBy::Speed, 0.0),
            (ColorBy::Component(Column::Position, Axis::X), 25_000.0),
            (ColorBy::Component(Column::Position, Axis::X), -7.3),
            (ColorBy::Diameter, 0.25),
            (ColorBy::Spin, 3.0e-4),
            (ColorBy::Body, 4.0),
        ] {
            ranges.push(c.range_of([v, v]));
        }
        for r in ranges {
            let t = r.ticks();
            assert!(t[0] != t[1] && t[1] != t[2] && t[0] != t[2], "{r:?}: {t:?}");
            let step = 0.5 * (r.max - r.min);
            let back: Vec<f32> = t.iter().map(|s| s.parse().unwrap()).collect();
            for (b, v) in back.iter().zip([r.min, 0.5 * (r.min + r.max), r.max]) {
                assert!((b - v).abs() <= 0.5 * step, "{r:?}: {t:?}");
            }
        }
        // The case of issue 23: the bar read 1.00 / 1.00 / 1.000.
        assert_eq!(
            ColorBy::Speed.range_of([1.0; 3]).ticks(),
            ["0.995", "1.000", "1.005"]
        );
        assert_eq!(
            Range {
                min: 0.875,
                max: 2.69
            }
            .ticks(),
            ["0.88", "1.78", "2.69"]
        );
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_choices() {
        for c in ColorBy::ALL {
            assert_eq!(ColorBy::parse(c.name()), Ok(c));
        }
        for m in ColorMap::ALL {
            assert_eq!(ColorMap::parse(m.name()), Ok(m));
        }
        let e = ColorBy::parse("colour").unwrap_err();
        assert!(e.contains("speed") && e.contains("broken-bonds"), "{e}");
    }

    #[test]
    fn components_pick_their_column_and_axis() {
        let frame = Frame {
            time: 0.0,
            step: 0,
            structure_displacement: glam::DVec3::ZERO,
            origin: glam::DVec3::new(100.0, 200.0, 0.0),
            positions: vec![[1.0, 2.0, 3.0], [-1.0, -2.0, -3.0]],
            velocities: vec![[0.5, -0.25, 4.0], [0.0, 1.0, 0.0]],
            angular_velocities: vec![[7.0, 8.0, 9.0], [-7.0, -8.0, -9.0]],
            diameters: vec![0.1, 0.2],
            bodies: vec![0, 1],
            broken_bonds: vec![0, 2],
        };
        let v = |name: &str| ColorBy::parse(name).unwrap().values(&frame, None).unwrap();
        assert_eq!(v("x"), [101.0, 99.0]);
        assert_eq!(v("y"), [202.0, 198.0]);
        assert_eq!(v("height"), [3.0, -3.0]);
        assert_eq!(v("vx"), [0.5, 0.0]);
        assert_eq!(v("vy"), [-0.25, 1.0]);
        assert_eq!(v("vz"), [4.0, 0.0]);
        assert_eq!(v("wx"), [7.0, -7.0]);
        assert_eq!(v("wz"), [9.0, -9.0]);
        assert_eq!(ColorBy::parse("vz").unwrap().label(), "velocity vz [m/s]");
    }

    #[test]
    fn crushed_fraction_is_the_volume_lost_and_removed_particles_have_none() {
        // Diameters (d0, d0·0.5^(1/3), 0 = removed) against d0: half the volume is gone from
        // the second particle, the third is gone.
        let d0 = 0.3_f32;
        let half = (d0 as f64 * 0.5_f64.cbrt()) as f32;
        let frame = Frame {
            time: 1.0,
            step: 10,
            structure_displacement: glam::DVec3::ZERO,
            origin: glam::DVec3::ZERO,
            positions: vec![[0.0; 3]; 3],
            velocities: vec![[0.0; 3]; 3],
            angular_velocities: vec![[0.0; 3]; 3],
            diameters: vec![d0, half, 0.0],
            bodies: vec![0; 3],
            broken_bonds: vec![0; 3],
        };
        let c = ColorBy::parse("crushed-fraction").unwrap();
        assert_eq!(c, ColorBy::CrushedFraction);
        assert_eq!(c.label(), "crushed fraction [-]");
        let v = c.values(&frame, Some(&[d0, d0, d0])).unwrap();
        assert_eq!(v[0], 0.0);
        assert!((v[1] - 0.5).abs() < 1e-6, "{}", v[1]);
        assert!(
            v[2].is_nan(),
            "a removed particle is not crushed fraction 1: {}",
            v[2]
        );
        // Its colour bar spans 0..1 whatever the frame holds; a frame's own range would
        // leave the removed particle out.
        assert_eq!(c.natural_range(), Some(Range { min: 0.0, max: 1.0 }));
        assert_eq!(ColorBy::Diameter.natural_range(), None);
        let own = Range::of(&v);
        assert!(own.min == 0.0 && (own.max - 0.5).abs() < 1e-6, "{own:?}");
        // Without the initial diameters, or past their end, there is nothing to show.
        assert!(c.values(&frame, None).unwrap().iter().all(|x| x.is_nan()));
        let short = c.values(&frame, Some(&[d0])).unwrap();
        assert_eq!(short[0], 0.0);
        assert!(short[1].is_nan());
        // Only this colouring needs them.
        assert!(c.needs_initial_diameters() && !ColorBy::Diameter.needs_initial_diameters());
    }
}
