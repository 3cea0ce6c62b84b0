//! From a frame to what the renderer draws: the scene origin (positions become f32 relative
//! to it), each particle's sphere and colour, the bond-break markers, the structure and the
//! water plane. The window and the headless commands build their pictures through here.

use glam::{DVec3, Vec3};
use icedem::output::frame_store::Frame;
use icedem::physics::water::surface;

use crate::camera::{Camera, View};
use crate::colour::{pack, table_index, ColorBy, ColorMap, Range, TABLE_SIZE};
use crate::render::{Renderer, Sphere, Style};
use crate::source::{Break, Results};

/// How particles are coloured and what else is shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// The quantity that gives a particle its colour.
    pub color_by: ColorBy,
    /// The colour map.
    pub map: ColorMap,
    /// A fixed colour-bar range, or `None` for the quantity's natural range
    /// ([`ColorBy::natural_range`]: 0..1 for the crushed fraction), else the frame's own.
    pub range: Option<Range>,
    /// The colour of every particle under [`ColorBy::Constant`], sRGB.
    pub constant: [u8; 3],
    /// Background, structure, water, lighting.
    pub style: Style,
    /// Show the bond breaks so far as markers.
    pub breaks: bool,
}

impl Default for Look {
    fn default() -> Self {
        Look {
            color_by: ColorBy::Speed,
            map: ColorMap::Turbo,
            range: None,
            constant: [230, 235, 245],
            style: Style::default(),
            breaks: false,
        }
    }
}

/// Break marker colours by mode (1 tension, 2 shear, 3 compression, 4 crushing at the
/// structure; 0 unknown), sRGB.
pub const BREAK_COLORS: [[u8; 3]; 5] = [
    [90, 90, 90],
    [220, 30, 30],
    [30, 60, 220],
    [20, 150, 60],
    [230, 140, 0],
];

/// The fixed frame of reference of one results folder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scene {
    /// World point at the scene's zero [m].
    pub origin: DVec3,
    /// Lower corner of the first frame's particles and the structure, scene coordinates [m].
    pub lo: Vec3,
    /// Upper corner [m].
    pub hi: Vec3,
    /// Median particle diameter of the first frame [m].
    pub diameter: f32,
}

impl Scene {
    /// The scene of `results`, set from its first frame `first`.
    pub fn new(results: &Results, first: &Frame) -> Scene {
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let mut grow = |p: DVec3, r: f64| {
            if p.is_finite() {
                lo = lo.min(p - r);
                hi = hi.max(p + r);
            }
        };
        for i in 0..first.len() {
            grow(first.position(i), first.diameters[i] as f64 * 0.5);
        }
        for v in &results.vertices {
            grow(*v, 0.0);
        }
        if lo.x > hi.x {
            lo = DVec3::splat(-1.0);
            hi = DVec3::splat(1.0);
        }
        let origin = (lo + hi) * 0.5;
        let mut d: Vec<f32> = first
            .diameters
            .iter()
            .copied()
            .filter(|d| d.is_finite())
            .collect();
        d.sort_by(f32::total_cmp);
        Scene {
            origin,
            lo: (lo - origin).as_vec3(),
            hi: (hi - origin).as_vec3(),
            diameter: d.get(d.len() / 2).copied().unwrap_or(0.1),
        }
    }

    /// A world point in scene coordinates [m].
    pub fn local(&self, p: DVec3) -> Vec3 {
        (p - self.origin).as_vec3()
    }

    /// A camera that shows the whole scene (the first frame and the structure) from `view`,
    /// fitted to a viewport of `aspect` = width / height.
    pub fn camera(&self, view: View, aspect: f32) -> Camera {
        Camera::framing(self.lo, self.hi, view, aspect)
    }

    /// The box of what `frame` shows, in scene coordinates [m]: its drawn particles (a
    /// removed one is not) and the structure where it is in that frame; the scene's box
    /// where the frame has no particle drawn.
    pub fn bounds(&self, results: &Results, frame: &Frame) -> (Vec3, Vec3) {
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let shift = self.local(frame.origin);
        for (p, &d) in frame.positions.iter().zip(&frame.diameters) {
            let c = shift + Vec3::from_array(*p);
            if drawn(d) && c.is_finite() {
                lo = lo.min(c - 0.5 * d);
                hi = hi.max(c + 0.5 * d);
            }
        }
        let offset = structure_offset(frame);
        for v in &results.vertices {
            let v = self.local(*v) + offset;
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if lo.x > hi.x {
            (self.lo, self.hi)
        } else {
            (lo, hi)
        }
    }

    /// The colouring values of `frame` under `look` and the colour-bar range they use:
    /// `look.range`, else the quantity's natural range, else the range of the particles drawn
    /// (a removed particle, diameter 0, is not drawn and takes no part in it), widened where
    /// it is narrow ([`ColorBy::range_of`]: a uniform field is drawn in one colour). `initial`: the
    /// diameters of `frame`'s particles at the start of the run [m], for the crushed fraction
    /// ([`Results::initial_diameters`]).
    pub fn range(frame: &Frame, initial: Option<&[f32]>, look: &Look) -> (Option<Vec<f32>>, Range) {
        let values = look.color_by.values(frame, initial);
        let range = match (&values, look.range.or(look.color_by.natural_range())) {
            (_, Some(r)) => r,
            (Some(v), None) => look.color_by.range_of(
                v.iter()
                    .zip(&frame.diameters)
                    .filter(|(_, &d)| drawn(d))
                    .map(|(&v, _)| v),
            ),
            (None, None) => Range { min: 0.0, max: 1.0 },
        };
        (values, range)
    }

    /// One sphere per particle of `frame` that is drawn (a removed one, diameter 0, is not),
    /// coloured by `look`; returns the range used. `initial` as for [`Scene::range`].
    pub fn spheres(
        &self,
        frame: &Frame,
        initial: Option<&[f32]>,
        look: &Look,
        out: &mut Vec<Sphere>,
    ) -> Range {
        let (values, range) = Self::range(frame, initial, look);
        let table = look.map.table(TABLE_SIZE);
        let shift = self.local(frame.origin);
        out.clear();
        out.reserve(frame.len());
        for i in 0..frame.len() {
            if !drawn(frame.diameters[i]) {
                continue;
            }
            let [x, y, z] = frame.positions[i];
            let rgb = match &values {
                Some(v) => table[table_index(range.fraction(v[i]))],
                None => look.constant,
            };
            out.push(Sphere {
                centre: (shift + Vec3::new(x, y, z)).to_array(),
                radius: frame.diameters[i] * 0.5,
                color: pack(rgb, 255),
            });
        }
        range
    }

    /// Markers for `breaks`, a third of the median diameter across, coloured by mode.
    pub fn markers(&self, breaks: &[Break], out: &mut Vec<Sphere>) {
        out.clear();
        out.extend(breaks.iter().map(|b| Sphere {
            centre: self.local(b.position).to_array(),
            radius: self.diameter / 6.0,
            color: pack(
                BREAK_COLORS[(b.mode as usize).min(BREAK_COLORS.len() - 1)],
                255,
            ),
        }));
    }

    /// Hands the structure (at rest) and the water at time 0 to `renderer`.
    pub fn upload_static(&self, results: &Results, renderer: &mut Renderer) {
        let verts: Vec<Vec3> = results.vertices.iter().map(|v| self.local(*v)).collect();
        renderer.set_structure(&verts, &results.triangles);
        self.upload_water(results, 0.0, renderer);
    }

    /// The water at time `t` [s] over the scene's box and a quarter of its size around it:
    /// the still-water level z = 0, or the wave's surface η(x, y, t) as the engine computes
    /// it (a grid of at most 160 × 160 cells, 12 per wave length where that fits).
    pub fn upload_water(&self, results: &Results, t: f64, renderer: &mut Renderer) {
        let margin = (self.hi - self.lo) * 0.25;
        let lo = [self.lo.x - margin.x, self.lo.y - margin.y];
        let hi = [self.hi.x + margin.x, self.hi.y + margin.y];
        let z0 = self.local(DVec3::ZERO).z;
        let Some((wave, ramp)) = &results.wave else {
            renderer.set_water(lo, hi, 2, 2, &[z0; 4]);
            return;
        };
        let cell = (std::f64::consts::TAU / wave.k / 12.0) as f32;
        let cells = |span: f32| ((span / cell).ceil() as usize).clamp(1, 160);
        let (nx, ny) = (cells(hi[0] - lo[0]) + 1, cells(hi[1] - lo[1]) + 1);
        let mut z = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let x = lo[0] + (hi[0] - lo[0]) * i as f32 / (nx - 1) as f32;
                let y = lo[1] + (hi[1] - lo[1]) * j as f32 / (ny - 1) as f32;
                let w = self.origin + DVec3::new(x as f64, y as f64, 0.0);
                z.push(z0 + surface(wave, *ramp, w.x, w.y, t) as f32);
            }
        }
        renderer.set_water(lo, hi, nx, ny, &z);
    }
}

/// Whether a particle of diameter `d` [m] is drawn: crushing removes a particle by setting
/// its diameter to 0 (SPEC §2.4b), and the frame store keeps its slot.
fn drawn(d: f32) -> bool {
    d > 0.0
}

/// Everything the renderer needs for one frame, rebuilt when the frame or the look changes.
pub struct Staged {
    /// The particles' spheres.
    pub spheres: Vec<Sphere>,
    /// The break markers.
    pub markers: Vec<Sphere>,
    /// The colour-bar range of the frame.
    pub range: Range,
}

impl Staged {
    /// Builds the spheres and markers of `frame`, frame `k` of `results`, and uploads them to
    /// `renderer`.
    pub fn stage(
        scene: &Scene,
        results: &Results,
        k: usize,
        frame: &Frame,
        look: &Look,
        renderer: &mut Renderer,
        into: Option<Staged>,
    ) -> Staged {
        let mut s = into.unwrap_or(Staged {
            spheres: Vec::new(),
            markers: Vec::new(),
            range: Range { min: 0.0, max: 1.0 },
        });
        let initial = look
            .color_by
            .needs_initial_diameters()
            .then(|| results.initial_diameters(k).ok())
            .flatten();
        s.range = scene.spheres(frame, initial.as_deref(), look, &mut s.spheres);
        if look.breaks {
            scene.markers(results.breaks_until(frame.time), &mut s.markers);
        } else {
            s.markers.clear();
        }
        renderer.set_particles(&s.spheres);
        renderer.set_markers(&s.markers);
        if results.wave.is_some() {
            scene.upload_water(results, frame.time, renderer);
        }
        s
    }
}

/// What a pass over frames `ks` of `results` finds: the range of `look`'s values over all of
/// them (as [`Scene::range`] gives one frame's, so `look.range` or the natural range where
/// there is one) and the box of all they show ([`Scene::bounds`]), for a video in one range
/// and one camera. It reads one frame at a time.
pub fn run_pass(
    scene: &Scene,
    results: &mut Results,
    ks: impl IntoIterator<Item = usize>,
    look: &Look,
) -> Result<(Range, (Vec3, Vec3)), crate::source::SourceError> {
    let mut frame = Frame::default();
    let mut range: Option<Range> = None;
    let mut bounds: Option<(Vec3, Vec3)> = None;
    for k in ks {
        results.read_frame(k, &mut frame)?;
        let initial = look
            .color_by
            .needs_initial_diameters()
            .then(|| results.initial_diameters(k).ok())
            .flatten();
        let (_, r) = Scene::range(&frame, initial.as_deref(), look);
        // Each frame's range is widened already, and a union of widened ranges holds the
        // true one: the run's range is the frames' union.
        range = Some(range.map_or(r, |a| a.union(r)));
        let (lo, hi) = scene.bounds(results, &frame);
        bounds = Some(bounds.map_or((lo, hi), |(a, b)| (a.min(lo), b.max(hi))));
    }
    Ok((
        range.unwrap_or(Range { min: 0.0, max: 1.0 }),
        bounds.unwrap_or((scene.lo, scene.hi)),
    ))
}

/// The structure's offset in a frame, in scene units (it moves rigidly with its displacement).
pub fn structure_offset(frame: &Frame) -> Vec3 {
    frame.structure_displacement.as_vec3()
}
