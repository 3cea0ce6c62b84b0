//! A picture of a model before it runs (SPEC §1.4): one PNG with a top view (x–y) and a side
//! view (x–z) of the particles and the structure, the still water line, a title, summary lines
//! and a legend of the ice bodies.
//!
//! Rendering choices (the software path; the drawer's views share its panels and scale):
//!
//! - Both panels share one scale [px/m] and one x pixel mapping, and each has an equal aspect
//!   ratio (1 m in x is as many pixels as 1 m in y or z). The scale is the largest at which the
//!   model fits; a panel whose extent would be thinner than [`MIN_PANEL_HEIGHT`] px (the side
//!   view of a flat ice sheet without a structure) is padded in its vertical coordinate, never
//!   stretched.
//! - Particles are rasterised straight into the pixel buffer (plotters draws only the frames,
//!   ticks, text and legend): with fewer than [`CIRCLE_LIMIT`] particles each is a filled circle
//!   of its true radius (with a darker rim once it is at least 3 px wide, so touching particles
//!   stay distinguishable); from [`CIRCLE_LIMIT`] on each is a filled square block of side
//!   2r (SPEC: "for large models the preview may draw blocks instead of spheres"). Anything
//!   smaller than a pixel still shows as one pixel. Particles are painted far to near (top view:
//!   by rising z; side view, seen from −y: by falling y).
//! - Colour is by body id from a fixed qualitative palette ([`body_color`], Tableau 10 without
//!   its grey, which is the structure's colour); with more bodies than colours they repeat.
//! - The structure is drawn over the ice, in grey: a translucent silhouette of its projected
//!   triangles (so an overlap of ice and structure shows), its outline, and its feature edges
//!   (open boundaries and creases sharper than 30°; the edges inside a smooth surface would
//!   only hatch the picture).
//! - The still water line is a blue line across the side view, under the particles, so
//!   floating ice shows its freeboard against it.
//! - Particles with a non-finite position or radius (or a negative radius) and triangles with a
//!   missing or non-finite vertex are skipped and counted in a note; huge coordinates are
//!   clamped to ±[`f64::MAX`]/8 so extents stay finite.
//!
//! The image is rendered into memory and written atomically, like the plots of
//! [`super::plots`], whose embedded font it shares.
//!
//! Two paths draw the particles and the structure inside the views; everything else (header,
//! frames, ticks, legend, the water line) is this module's in both:
//!
//! - a [`ViewDrawer`] — the headless GPU renderer of crate `icedem-render`, which `icedem
//!   preview` passes to [`render_preview_with`] where a GPU adapter (lavapipe included) can
//!   draw — draws each view through an orthographic camera fitted to its pixels, particles as
//!   lit spheres in their body colour, the structure as a translucent shaded surface;
//! - this module's software rasteriser (circles or blocks, the structure's silhouette and
//!   edges, below) draws them where no drawer is given or the drawer fails. It stays because
//!   a machine without any Vulkan, Metal, DX12 or GL adapter (a bare server, a CI runner
//!   without mesa) must still get a preview: `check` and `preview` are the first thing a user
//!   runs, before any GPU is set up, and this crate builds without a GPU stack at all.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use glam::DVec3;
use plotters::backend::RGBPixel;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::plots::{ensure_font, save_png};
use super::OutputError;

/// Width of the preview image [px].
pub const WIDTH: u32 = 1600;
/// Height of the preview image [px].
pub const HEIGHT: u32 = 1000;
/// Particle count from which particles are drawn as square blocks instead of circles [-].
pub const CIRCLE_LIMIT: usize = 200_000;
/// Most bodies listed by name in the legend; with more, a note gives their number [-].
pub const LEGEND_LIMIT: usize = 12;
/// Smallest height of a view's plotting area [px].
pub const MIN_PANEL_HEIGHT: u32 = 120;

/// What the preview shows; all slices of particles have one entry per particle.
#[derive(Debug, Clone, Copy)]
pub struct PreviewInput<'a> {
    /// Title line at the top of the image.
    pub title: &'a str,
    /// Particle centres [m].
    pub positions: &'a [DVec3],
    /// Particle radii [m].
    pub radii: &'a [f64],
    /// Body id of each particle; picks its colour and its legend entry.
    pub bodies: &'a [u32],
    /// Legend text per body id (index = id), e.g. "level ice", "floe 12", "ridge keel"; an id
    /// without a name is shown as "body N".
    pub body_names: &'a [String],
    /// Structure mesh vertices [m].
    pub mesh_vertices: &'a [DVec3],
    /// Structure mesh triangles, as indices into `mesh_vertices`.
    pub mesh_triangles: &'a [[u32; 3]],
    /// z of the still water line [m].
    pub water_level: f64,
    /// Summary text lines printed under the title (particles, bonds, Δt …).
    pub lines: &'a [String],
}

/// Draws `input` as a PNG of [`WIDTH`] × [`HEIGHT`] pixels at `path`, written atomically, by
/// the software rasteriser alone ([`render_preview_with`] without a drawer).
///
/// Particle slices of unequal length are an error; so is a file that cannot be written. Every
/// error names `path`. Bad values (NaN positions, dangling triangle indices, huge extents) are
/// skipped or clamped, not errors: a preview is for looking at a model, including a broken one.
pub fn render_preview(path: &Path, input: &PreviewInput) -> Result<(), OutputError> {
    render_preview_with(path, input, None).map(|_| ())
}

/// Which view a [`ViewDrawer`] draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViewKind {
    /// From above (+z), x to the right, y up the picture.
    Top,
    /// From −y, x to the right, z up the picture.
    Side,
}

/// The plotting area of one view as a [`ViewDrawer`] fills it: `width` × `height` pixels
/// showing the model's (a, b) = (x, y) in the top view and (x, z) in the side view from
/// `left`..`left + width / scale` and `bottom`..`bottom + height / scale` [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewArea {
    /// The view.
    pub kind: ViewKind,
    /// Width of the area [px].
    pub width: u32,
    /// Height of the area [px].
    pub height: u32,
    /// Model coordinate a at the left edge [m].
    pub left: f64,
    /// Model coordinate b at the bottom edge [m].
    pub bottom: f64,
    /// Pixels per metre, along a and b alike [px/m].
    pub scale: f64,
    /// Lower corner of everything drawn (particles, structure, water line) [m].
    pub lo: DVec3,
    /// Upper corner [m].
    pub hi: DVec3,
}

/// One particle as the views draw it: finite, coordinates clamped to ±[`f64::MAX`]/8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    /// Centre [m].
    pub p: DVec3,
    /// Radius [m], ≥ 0.
    pub r: f64,
    /// Body id; its colour is [`body_color`].
    pub body: u32,
}

/// What the views show, bad values left out: the particles and the structure's triangles.
#[derive(Debug, Clone, Copy)]
pub struct Drawable<'a> {
    /// The particles with finite centre and radius.
    pub dots: &'a [Dot],
    /// The structure triangles whose three vertices exist and are finite [m].
    pub triangles: &'a [[DVec3; 3]],
}

/// The pixel a [`ViewDrawer`] leaves where it draws nothing, so the frame's grid and the
/// water line show through: magenta, a colour no body nor the structure has.
pub const KEY: [u8; 3] = [255, 0, 255];

/// Draws the particles and the structure of the views in place of the software rasteriser
/// (the headless GPU renderer of crate `icedem-render`).
pub trait ViewDrawer {
    /// How the particles are drawn, for the top view's title, e.g. "particles as lit spheres
    /// drawn on llvmpipe".
    fn describe(&self) -> String;
    /// The RGB pixels of `area` (rows top to bottom, 3 bytes a pixel) showing `what`, [`KEY`]
    /// where nothing is drawn; an error makes the software rasteriser draw the preview.
    fn draw(&mut self, what: &Drawable, area: &ViewArea) -> Result<Vec<u8>, String>;
}

/// Which path drew a preview's views.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Drawn {
    /// The [`ViewDrawer`]; its description.
    Drawer(String),
    /// The software rasteriser; why the drawer did not (`None`: none was given, or there was
    /// nothing to draw).
    Software(Option<String>),
}

/// [`render_preview`], the views drawn by `drawer` where one is given and succeeds, else by
/// the software rasteriser; says which drew them.
pub fn render_preview_with(
    path: &Path,
    input: &PreviewInput,
    drawer: Option<&mut dyn ViewDrawer>,
) -> Result<Drawn, OutputError> {
    let (n, nr, nb) = (input.positions.len(), input.radii.len(), input.bodies.len());
    if n != nr || n != nb {
        return Err(OutputError::Content {
            path: path.to_path_buf(),
            message: format!(
                "preview input has {n} positions, {nr} radii and {nb} body ids; \
                 they must be equal in number"
            ),
        });
    }
    let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    // plotters is third-party code fed with the model's numbers; should it still panic on some
    // input, report that as a plot error instead of taking the program down.
    let rendered = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        render_with(input, &mut buf, drawer)
    }))
    .unwrap_or_else(|_| Err("the plotting library failed on these values".into()));
    let layout = rendered.map_err(|message| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    })?;
    save_png(&buf, (WIDTH, HEIGHT), path)?;
    Ok(layout.drawn)
}

/// The colour of body `body`: a fixed qualitative palette, cycling.
pub fn body_color(body: u32) -> RGBColor {
    PALETTE[body as usize % PALETTE.len()]
}

/// Tableau 10 without its grey (grey is the structure).
const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
const BACKGROUND: RGBColor = WHITE;
/// The still water line; a deeper blue than the palette's.
const WATER: RGBColor = RGBColor(0, 50, 230);
/// Grey blended over the structure's silhouette, and its weight.
const STRUCTURE_FILL: RGBColor = RGBColor(110, 110, 110);
const STRUCTURE_ALPHA: f64 = 0.45;
/// The structure's projected triangle edges.
const STRUCTURE_EDGE: RGBColor = RGBColor(85, 85, 85);
/// Faces meeting at more than this angle show their common edge [°].
const CREASE_DEG: f64 = 30.0;
const GRID: RGBColor = RGBColor(228, 228, 228);

/// Coordinates are clamped to ±LIMIT so sums and spans of them stay finite.
const LIMIT: f64 = f64::MAX / 8.0;

// Layout [px].
const MARGIN_LEFT: i32 = 16;
const MARGIN_RIGHT: i32 = 30;
const MARGIN_BOTTOM: i32 = 8;
const Y_LABEL_W: i32 = 96;
const X_LABEL_H: i32 = 52;
const PANEL_TITLE_H: i32 = 30;
const PANEL_GAP: i32 = 6;
const HEADER_TOP: i32 = 56;
const ROW_H: i32 = 23;
const MAX_ROWS: usize = 8;
/// Where the legend starts, as a fraction of the width.
const LEGEND_X: f64 = 0.62;

const FONT: &str = "sans-serif";

type Area<'b> = DrawingArea<BitMapBackend<'b, RGBPixel>, Shift>;

/// How particles are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Circles,
    Blocks,
}

/// A view's plotting area in pixels and its map from model coordinates (a, b) — (x, y) in the
/// top view, (x, z) in the side view.
#[derive(Debug, Clone, Copy)]
struct Panel {
    /// Left, top pixel of the plotting area.
    x0: i32,
    y0: i32,
    /// Size of the plotting area [px].
    w: i32,
    h: i32,
    /// Model coordinates at the left and bottom edges [m].
    a0: f64,
    b0: f64,
    /// Pixels per metre along a and along b [px/m] (equal but for rounding).
    sa: f64,
    sb: f64,
}

impl Panel {
    /// Model span along a and b [m].
    fn spans(&self) -> (f64, f64) {
        (f64::from(self.w) / self.sa, f64::from(self.h) / self.sb)
    }

    /// Pixel position (continuous; pixel (i, j) covers [i, i+1) × [j, j+1)) of (a, b).
    fn pixel(self, a: f64, b: f64) -> (f64, f64) {
        (
            f64::from(self.x0) + (a - self.a0) * self.sa,
            f64::from(self.y0 + self.h) - (b - self.b0) * self.sb,
        )
    }

    /// Clipped integer pixel span [lo, hi) along x of continuous [a, b].
    fn clip_x(&self, lo: f64, hi: f64) -> (i64, i64) {
        let (x0, x1) = (i64::from(self.x0), i64::from(self.x0 + self.w));
        ((lo.floor() as i64).max(x0), (hi.ceil() as i64).min(x1))
    }

    fn clip_y(&self, lo: f64, hi: f64) -> (i64, i64) {
        let (y0, y1) = (i64::from(self.y0), i64::from(self.y0 + self.h));
        ((lo.floor() as i64).max(y0), (hi.ceil() as i64).min(y1))
    }

    fn contains(&self, x: i64, y: i64) -> bool {
        x >= i64::from(self.x0)
            && x < i64::from(self.x0 + self.w)
            && y >= i64::from(self.y0)
            && y < i64::from(self.y0 + self.h)
    }
}

/// The legend as planned.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Legend {
    /// No particles, no legend.
    None,
    /// One entry per body id present: (id, particle count).
    Entries(Vec<(u32, usize)>),
    /// Too many bodies to list; their number.
    Count(usize),
}

/// Where things went; read by the tests only.
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone)]
struct Layout {
    top: Option<Panel>,
    side: Option<Panel>,
    mode: Mode,
    legend: Legend,
    /// Pixel row of the water line in the side view, if it is inside it.
    water_row: Option<i64>,
    /// Which path drew the views.
    drawn: Drawn,
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn clamp(v: f64) -> f64 {
    v.clamp(-LIMIT, LIMIT)
}

fn clamp3(v: DVec3) -> DVec3 {
    DVec3::new(clamp(v.x), clamp(v.y), clamp(v.z))
}

/// The particles that can be drawn, and how many were skipped.
fn gather_dots(input: &PreviewInput) -> (Vec<Dot>, usize) {
    let mut dots = Vec::with_capacity(input.positions.len());
    for ((&p, &r), &body) in input.positions.iter().zip(input.radii).zip(input.bodies) {
        if p.is_finite() && r.is_finite() && r >= 0.0 {
            dots.push(Dot {
                p: clamp3(p),
                r: r.min(LIMIT),
                body,
            });
        }
    }
    let skipped = input.positions.len() - dots.len();
    (dots, skipped)
}

/// The structure triangles that can be drawn, and how many were skipped.
fn gather_triangles(input: &PreviewInput) -> (Vec<[DVec3; 3]>, usize) {
    let vertex = |i: u32| {
        input
            .mesh_vertices
            .get(i as usize)
            .copied()
            .filter(|v| v.is_finite())
            .map(clamp3)
    };
    let tris: Vec<[DVec3; 3]> = input
        .mesh_triangles
        .iter()
        .filter_map(|t| Some([vertex(t[0])?, vertex(t[1])?, vertex(t[2])?]))
        .collect();
    let skipped = input.mesh_triangles.len() - tris.len();
    (tris, skipped)
}

/// Lower and upper corner of everything drawn, or `None` if nothing is.
fn bounds(dots: &[Dot], tris: &[[DVec3; 3]], water_level: f64) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for d in dots {
        lo = lo.min(d.p - d.r);
        hi = hi.max(d.p + d.r);
    }
    for v in tris.iter().flatten() {
        lo = lo.min(*v);
        hi = hi.max(*v);
    }
    if lo.x > hi.x {
        return None;
    }
    if water_level.is_finite() {
        let w = clamp(water_level);
        lo.z = lo.z.min(w);
        hi.z = hi.z.max(w);
    }
    Some((lo, hi))
}

/// Centre and padded span of [lo, hi] [m]; never zero, so a single point gets a view.
fn centre_span(lo: f64, hi: f64) -> (f64, f64) {
    let centre = 0.5 * lo + 0.5 * hi;
    let span = ((hi - lo) * 1.08).max(1e-9 * centre.abs()).max(1e-6);
    (centre, span)
}

/// The two panels for extents `lo..hi` below a header `header_h` px high.
fn panels(lo: DVec3, hi: DVec3, header_h: i32) -> (Panel, Panel) {
    let (cx, xs) = centre_span(lo.x, hi.x);
    let (cy, ys) = centre_span(lo.y, hi.y);
    let (cz, zs) = centre_span(lo.z, hi.z);
    let avail_w = f64::from(WIDTH as i32 - MARGIN_LEFT - Y_LABEL_W - MARGIN_RIGHT);
    let avail_h = f64::from(
        HEIGHT as i32 - header_h - 2 * (PANEL_TITLE_H + X_LABEL_H) - PANEL_GAP - MARGIN_BOTTOM,
    );
    let min_h = f64::from(MIN_PANEL_HEIGHT);
    // The largest scale s [px/m] at which both views fit: width xs·s ≤ avail_w and heights
    // max(ys·s, min_h) + max(zs·s, min_h) ≤ avail_h. The height is piecewise linear in s, so
    // the limit is one of three candidates (both views above their minimum, or one at it).
    let need = |s: f64| (ys * s).max(min_h) + (zs * s).max(min_h);
    let s_w = avail_w / xs;
    let s_h = [
        avail_h / (ys + zs),
        (avail_h - min_h) / ys,
        (avail_h - min_h) / zs,
    ]
    .into_iter()
    .filter(|&s| s.is_finite() && s > 0.0 && need(s) <= avail_h * (1.0 + 1e-9))
    .fold(0.0, f64::max);
    let s = if s_h > 0.0 { s_w.min(s_h) } else { s_w };

    let w = (xs * s).min(avail_w).floor().max(1.0);
    let h_top = (ys * s).max(min_h).min(avail_h - min_h).floor();
    let h_side = (zs * s).max(min_h).min(avail_h - h_top).floor();
    let x0 = MARGIN_LEFT + Y_LABEL_W + ((avail_w - w) / 2.0) as i32;
    let top_y0 = header_h + PANEL_TITLE_H;
    let side_y0 = top_y0 + h_top as i32 + X_LABEL_H + PANEL_GAP + PANEL_TITLE_H;
    let panel = |y0: i32, h: f64, cb: f64| Panel {
        x0,
        y0,
        w: w as i32,
        h: h as i32,
        a0: cx - 0.5 * w / s,
        b0: cb - 0.5 * h / s,
        sa: s,
        sb: s,
    };
    (panel(top_y0, h_top, cy), panel(side_y0, h_side, cz))
}

/// Number of header rows for `lines` summary lines in `cols` columns, capped.
fn rows_for(n: usize, cols: usize) -> usize {
    n.div_ceil(cols).min(MAX_ROWS)
}

fn line_columns(n: usize) -> usize {
    if n <= 4 {
        1
    } else {
        2
    }
}

fn legend_columns(n: usize) -> usize {
    if n <= 6 {
        1
    } else {
        2
    }
}

fn plan_legend(dots: &[Dot]) -> Legend {
    if dots.is_empty() {
        return Legend::None;
    }
    let mut counts: BTreeMap<u32, usize> = BTreeMap::new();
    for d in dots {
        *counts.entry(d.body).or_default() += 1;
    }
    if counts.len() > LEGEND_LIMIT {
        Legend::Count(counts.len())
    } else {
        Legend::Entries(counts.into_iter().collect())
    }
}

fn header_height(n_lines: usize, legend: &Legend) -> i32 {
    let legend_rows = match legend {
        Legend::None => 0,
        Legend::Entries(e) => rows_for(e.len(), legend_columns(e.len())),
        Legend::Count(_) => 1,
    };
    let rows = rows_for(n_lines, line_columns(n_lines))
        .max(legend_rows)
        .max(1);
    HEADER_TOP + ROW_H * rows as i32 + 8
}

/// `text` cut with "…" to fit `max_w` px in `style`.
fn fit(area: &Area, text: &str, style: &TextStyle, max_w: i32) -> Result<String, String> {
    let width = |t: &str| -> Result<i32, String> {
        Ok(area.estimate_text_size(t, style).map_err(err)?.0 as i32)
    };
    if width(text)? <= max_w {
        return Ok(text.to_string());
    }
    let chars: Vec<char> = text.chars().collect();
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let candidate: String = chars[..mid].iter().chain(['…'].iter()).collect();
        if width(&candidate)? <= max_w {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    Ok(chars[..lo].iter().chain(['…'].iter()).collect())
}

/// Title, summary lines and legend.
fn draw_header(
    root: &Area,
    input: &PreviewInput,
    legend: &Legend,
    names: impl Fn(u32) -> String,
) -> Result<(), String> {
    let width = WIDTH as i32;
    let title_style = TextStyle::from((FONT, 30).into_font()).color(&BLACK);
    let text_style = TextStyle::from((FONT, 18).into_font()).color(&BLACK);
    let title = fit(root, input.title, &title_style, width - 2 * MARGIN_LEFT)?;
    root.draw_text(&title, &title_style, (MARGIN_LEFT, 12))
        .map_err(err)?;

    let lines_w = if *legend == Legend::None {
        width - 2 * MARGIN_LEFT
    } else {
        (f64::from(width) * LEGEND_X) as i32 - MARGIN_LEFT - 20
    };
    let n = input.lines.len();
    let cols = line_columns(n);
    let rows = rows_for(n, cols);
    let shown = (rows * cols).min(n);
    let col_w = lines_w / cols as i32;
    for (k, line) in input.lines.iter().take(shown).enumerate() {
        let text = if k + 1 == shown && shown < n {
            format!("… and {} more lines", n - shown + 1)
        } else {
            line.clone()
        };
        let (col, row) = (k / rows, k % rows);
        let pos = (
            MARGIN_LEFT + col as i32 * col_w,
            HEADER_TOP + row as i32 * ROW_H,
        );
        let text = fit(root, &text, &text_style, col_w - 12)?;
        root.draw_text(&text, &text_style, pos).map_err(err)?;
    }

    let legend_x = (f64::from(width) * LEGEND_X) as i32;
    let legend_w = width - legend_x - MARGIN_RIGHT;
    match legend {
        Legend::None => {}
        Legend::Count(count) => {
            let text = format!("{count} bodies (colours repeat)");
            root.draw_text(&text, &text_style, (legend_x, HEADER_TOP))
                .map_err(err)?;
        }
        Legend::Entries(entries) => {
            let cols = legend_columns(entries.len());
            let rows = rows_for(entries.len(), cols);
            let col_w = legend_w / cols as i32;
            for (k, &(body, count)) in entries.iter().enumerate() {
                let (col, row) = (k / rows, k % rows);
                let (x, y) = (
                    legend_x + col as i32 * col_w,
                    HEADER_TOP + row as i32 * ROW_H,
                );
                root.draw(&Rectangle::new(
                    [(x, y + 2), (x + 15, y + 17)],
                    body_color(body).filled(),
                ))
                .map_err(err)?;
                let text = format!("{} ({count})", names(body));
                let text = fit(root, &text, &text_style, col_w - 32)?;
                root.draw_text(&text, &text_style, (x + 22, y))
                    .map_err(err)?;
            }
        }
    }
    Ok(())
}

/// Frame, ticks, axis labels and panel title of one view.
fn draw_frame(root: &Area, panel: &Panel, labels: (&str, &str), title: &str) -> Result<(), String> {
    let area = root.clone().shrink(
        (panel.x0 - Y_LABEL_W, panel.y0),
        (panel.w + Y_LABEL_W, panel.h + X_LABEL_H),
    );
    let (sa, sb) = panel.spans();
    let (x_labels, y_labels) = ((panel.w / 110).max(2), (panel.h / 60).max(2));
    let x_fmt = |v: &f64| tick(*v, sa / f64::from(x_labels));
    let y_fmt = |v: &f64| tick(*v, sb / f64::from(y_labels));
    let mut chart = ChartBuilder::on(&area)
        .x_label_area_size(X_LABEL_H)
        .y_label_area_size(Y_LABEL_W)
        .build_cartesian_2d(panel.a0..panel.a0 + sa, panel.b0..panel.b0 + sb)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(labels.0)
        .y_desc(labels.1)
        .x_labels(x_labels as usize)
        .y_labels(y_labels as usize)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 19))
        .bold_line_style(GRID)
        .light_line_style(BACKGROUND)
        .draw()
        .map_err(err)?;
    let style = TextStyle::from((FONT, 19).into_font()).color(&BLACK);
    let title = fit(root, title, &style, WIDTH as i32 - MARGIN_RIGHT - panel.x0)?;
    root.draw_text(&title, &style, (panel.x0, panel.y0 - PANEL_TITLE_H + 4))
        .map_err(err)?;
    Ok(())
}

/// Writes one pixel of the RGB buffer (caller has clipped).
fn put(buf: &mut [u8], x: i64, y: i64, c: RGBColor) {
    let i = (y as usize * WIDTH as usize + x as usize) * 3;
    buf[i..i + 3].copy_from_slice(&[c.0, c.1, c.2]);
}

/// Blends `c` with weight `alpha` over one pixel (caller has clipped).
fn blend(buf: &mut [u8], x: i64, y: i64, c: RGBColor, alpha: f64) {
    let i = (y as usize * WIDTH as usize + x as usize) * 3;
    for (dst, src) in buf[i..i + 3].iter_mut().zip([c.0, c.1, c.2]) {
        *dst = (f64::from(*dst) * (1.0 - alpha) + f64::from(src) * alpha).round() as u8;
    }
}

fn darker(c: RGBColor) -> RGBColor {
    let f = |v: u8| (f64::from(v) * 0.7) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Paints the particles of one view, far to near; `project` gives (a, b, depth), depth rising
/// towards the viewer.
fn draw_particles(
    buf: &mut [u8],
    panel: &Panel,
    dots: &[Dot],
    mode: Mode,
    project: impl Fn(DVec3) -> (f64, f64, f64),
) {
    let mut order: Vec<(f64, u32)> = dots
        .iter()
        .enumerate()
        .map(|(i, d)| (project(d.p).2, i as u32))
        .collect();
    order.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    for &(_, i) in &order {
        let d = dots[i as usize];
        let (a, b, _) = project(d.p);
        let (cx, cy) = panel.pixel(a, b);
        let rp = d.r * panel.sa;
        let color = body_color(d.body);
        if rp < 0.75 {
            // Below a pixel: one pixel, so small particles in a large domain stay visible.
            let (x, y) = (cx.floor() as i64, cy.floor() as i64);
            if panel.contains(x, y) {
                put(buf, x, y, color);
            }
            continue;
        }
        match mode {
            Mode::Blocks => {
                let side = (2.0 * rp).round().max(1.0);
                let (x_lo, x_hi) =
                    panel.clip_x((cx - 0.5 * side).round(), (cx - 0.5 * side).round() + side);
                let (y_lo, y_hi) =
                    panel.clip_y((cy - 0.5 * side).round(), (cy - 0.5 * side).round() + side);
                for y in y_lo..y_hi {
                    for x in x_lo..x_hi {
                        put(buf, x, y, color);
                    }
                }
            }
            Mode::Circles => {
                let rim = darker(color);
                let r2 = rp * rp;
                let inner2 = if rp >= 1.5 { (rp - 1.0).powi(2) } else { -1.0 };
                let (x_lo, x_hi) = panel.clip_x(cx - rp, cx + rp);
                let (y_lo, y_hi) = panel.clip_y(cy - rp, cy + rp);
                for y in y_lo..y_hi {
                    let dy = y as f64 + 0.5 - cy;
                    for x in x_lo..x_hi {
                        let dx = x as f64 + 0.5 - cx;
                        let q = dx * dx + dy * dy;
                        if q <= r2 {
                            put(
                                buf,
                                x,
                                y,
                                if inner2 >= 0.0 && q > inner2 {
                                    rim
                                } else {
                                    color
                                },
                            );
                        }
                    }
                }
            }
        }
    }
}

/// A 1 px line from `p` to `q` (continuous pixel coordinates), clipped to the panel.
fn draw_line(buf: &mut [u8], panel: &Panel, p: (f64, f64), q: (f64, f64), c: RGBColor) {
    let clampf = |v: f64| v.clamp(-1e6, 1e6);
    let (px, py, qx, qy) = (clampf(p.0), clampf(p.1), clampf(q.0), clampf(q.1));
    // Entirely outside on one side: nothing to draw.
    let (x0, x1) = (f64::from(panel.x0), f64::from(panel.x0 + panel.w));
    let (y0, y1) = (f64::from(panel.y0), f64::from(panel.y0 + panel.h));
    if px.max(qx) < x0 || px.min(qx) > x1 || py.max(qy) < y0 || py.min(qy) > y1 {
        return;
    }
    let steps = (qx - px).abs().max((qy - py).abs()).ceil().max(1.0) as i64;
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let (x, y) = (
            (px + (qx - px) * t).floor() as i64,
            (py + (qy - py) * t).floor() as i64,
        );
        if panel.contains(x, y) {
            put(buf, x, y, c);
        }
    }
}

/// The structure over one view: translucent silhouette of its projected triangles, its
/// outline, then its feature `edges`.
fn draw_structure(
    buf: &mut [u8],
    panel: &Panel,
    tris: &[[DVec3; 3]],
    edges: &[(DVec3, DVec3)],
    project: impl Fn(DVec3) -> (f64, f64),
) {
    if tris.is_empty() {
        return;
    }
    let (w, h) = (panel.w as usize, panel.h as usize);
    let mut mask = vec![false; w * h];
    let px: Vec<[(f64, f64); 3]> = tris
        .iter()
        .map(|t| {
            t.map(|v| {
                let (a, b) = project(v);
                panel.pixel(a, b)
            })
        })
        .collect();
    for t in &px {
        let [p0, p1, p2] = *t;
        let area = (p1.0 - p0.0) * (p2.1 - p0.1) - (p2.0 - p0.0) * (p1.1 - p0.1);
        if area.abs() < 1e-12 || !area.is_finite() {
            continue; // seen edge-on: only its edges show
        }
        let (x_lo, x_hi) = panel.clip_x(p0.0.min(p1.0).min(p2.0), p0.0.max(p1.0).max(p2.0));
        let (y_lo, y_hi) = panel.clip_y(p0.1.min(p1.1).min(p2.1), p0.1.max(p1.1).max(p2.1));
        let edge = |a: (f64, f64), b: (f64, f64), x: f64, y: f64| {
            ((b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0)) * area.signum()
        };
        for y in y_lo..y_hi {
            let yc = y as f64 + 0.5;
            for x in x_lo..x_hi {
                let xc = x as f64 + 0.5;
                if edge(p0, p1, xc, yc) >= 0.0
                    && edge(p1, p2, xc, yc) >= 0.0
                    && edge(p2, p0, xc, yc) >= 0.0
                {
                    let (i, j) = (
                        (x - i64::from(panel.x0)) as usize,
                        (y - i64::from(panel.y0)) as usize,
                    );
                    mask[j * w + i] = true;
                }
            }
        }
    }
    for j in 0..h {
        for i in 0..w {
            if mask[j * w + i] {
                let (x, y) = (
                    i as i64 + i64::from(panel.x0),
                    j as i64 + i64::from(panel.y0),
                );
                blend(buf, x, y, STRUCTURE_FILL, STRUCTURE_ALPHA);
            }
        }
    }
    // The silhouette's outline: masked pixels with an unmasked 4-neighbour.
    let masked = |i: usize, j: usize| mask[j * w + i];
    for j in 0..h {
        for i in 0..w {
            let inner = i > 0 && j > 0 && i + 1 < w && j + 1 < h;
            if masked(i, j)
                && (!inner
                    || !masked(i - 1, j)
                    || !masked(i + 1, j)
                    || !masked(i, j - 1)
                    || !masked(i, j + 1))
            {
                let (x, y) = (
                    i as i64 + i64::from(panel.x0),
                    j as i64 + i64::from(panel.y0),
                );
                put(buf, x, y, STRUCTURE_EDGE);
            }
        }
    }
    for (a, b) in edges {
        let ((a0, a1), (b0, b1)) = (project(*a), project(*b));
        draw_line(
            buf,
            panel,
            panel.pixel(a0, a1),
            panel.pixel(b0, b1),
            STRUCTURE_EDGE,
        );
    }
}

/// A mesh edge while looking for feature edges.
struct Edge {
    ends: (DVec3, DVec3),
    /// Unit normal of the first face met.
    normal: DVec3,
    /// Faces sharing the edge.
    faces: usize,
    /// Two of them meet at more than [`CREASE_DEG`].
    crease: bool,
}

/// The mesh edges worth drawing: open boundaries, edges of more than two triangles and
/// creases (faces meeting at more than [`CREASE_DEG`]). The edges inside a flat or gently
/// curved surface (a cap's fan, a cylinder wall's diagonals) would only hatch the picture.
/// Vertices are matched by position, so a triangle soup (STL-style) works too.
fn feature_edges(tris: &[[DVec3; 3]]) -> Vec<(DVec3, DVec3)> {
    let cos_crease = CREASE_DEG.to_radians().cos();
    // +0.0 turns −0.0 into 0.0, so both get the same key.
    let key = |v: DVec3| {
        [
            (v.x + 0.0).to_bits(),
            (v.y + 0.0).to_bits(),
            (v.z + 0.0).to_bits(),
        ]
    };
    let mut map: HashMap<([u64; 3], [u64; 3]), Edge> = HashMap::new();
    for t in tris {
        let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
        if n == DVec3::ZERO {
            continue; // degenerate in 3D: no face, no edges of its own
        }
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let (ka, kb) = (key(a), key(b));
            let k = if ka <= kb { (ka, kb) } else { (kb, ka) };
            let e = map.entry(k).or_insert(Edge {
                ends: (a, b),
                normal: n,
                faces: 0,
                crease: false,
            });
            e.faces += 1;
            // Normals of consistently wound neighbours agree; |dot| also accepts flipped ones.
            if e.faces > 1 && e.normal.dot(n).abs() < cos_crease {
                e.crease = true;
            }
        }
    }
    // Hash order is arbitrary, but every edge is drawn in one colour, so the picture is not.
    map.into_values()
        .filter(|e| e.faces != 2 || e.crease)
        .map(|e| e.ends)
        .collect()
}

/// Draws the preview into an RGB buffer of [`WIDTH`] × [`HEIGHT`] pixels.
/// The preview into `buf` by the software rasteriser alone (what the tests look at).
#[cfg(test)]
fn render(input: &PreviewInput, buf: &mut [u8]) -> Result<Layout, String> {
    render_with(input, buf, None)
}

/// The area of `panel` as a drawer sees it.
fn view_area(kind: ViewKind, panel: &Panel, (lo, hi): (DVec3, DVec3)) -> ViewArea {
    ViewArea {
        kind,
        width: panel.w as u32,
        height: panel.h as u32,
        left: panel.a0,
        bottom: panel.b0,
        scale: panel.sa,
        lo,
        hi,
    }
}

/// Both views drawn by `drawer`, or why not.
fn drawer_views(
    drawer: &mut dyn ViewDrawer,
    what: &Drawable,
    (top, side): (&Panel, &Panel),
    bounds: (DVec3, DVec3),
) -> Result<[Vec<u8>; 2], String> {
    let mut draw = |kind, panel: &Panel| {
        let rgb = drawer.draw(what, &view_area(kind, panel, bounds))?;
        if rgb.len() != (panel.w * panel.h * 3) as usize {
            return Err(format!(
                "the drawer gave {} bytes for a {}x{} view",
                rgb.len(),
                panel.w,
                panel.h
            ));
        }
        Ok(rgb)
    };
    Ok([draw(ViewKind::Top, top)?, draw(ViewKind::Side, side)?])
}

/// Copies a drawer's view into the panel, leaving what lies beneath where it has [`KEY`].
fn paste(buf: &mut [u8], panel: &Panel, rgb: &[u8]) {
    let w = panel.w as usize;
    for (k, px) in rgb.chunks_exact(3).enumerate() {
        if px != KEY {
            let (x, y) = (
                (k % w) as i64 + i64::from(panel.x0),
                (k / w) as i64 + i64::from(panel.y0),
            );
            put(buf, x, y, RGBColor(px[0], px[1], px[2]));
        }
    }
}

/// The top view's note on how particles are drawn and what was skipped.
fn view_note(drawn: &Drawn, mode: Mode, skipped_dots: usize, skipped_tris: usize) -> String {
    let mut how = match (drawn, mode) {
        (Drawn::Drawer(d), _) => d.clone(),
        (Drawn::Software(_), Mode::Circles) => "particles as circles of true radius".to_string(),
        (Drawn::Software(_), Mode::Blocks) => {
            format!("particles as blocks (≥ {CIRCLE_LIMIT} particles)")
        }
    };
    if skipped_dots > 0 {
        how.push_str(&format!(
            " · {skipped_dots} particles with non-finite values not drawn"
        ));
    }
    if skipped_tris > 0 {
        how.push_str(&format!(" · {skipped_tris} bad triangles not drawn"));
    }
    how
}

/// The water line across the side view, 2 px thick; its row if it is inside the view.
fn draw_water(buf: &mut [u8], side: &Panel, water_level: f64) -> Option<i64> {
    if !water_level.is_finite() {
        return None;
    }
    let (_, y) = side.pixel(side.a0, clamp(water_level));
    let row = y.floor() as i64;
    for r in [row - 1, row] {
        for x in i64::from(side.x0)..i64::from(side.x0 + side.w) {
            if side.contains(x, r) {
                put(buf, x, r, WATER);
            }
        }
    }
    side.contains(i64::from(side.x0), row).then_some(row)
}

/// The preview into `buf`, the views drawn by `drawer` where one is given and succeeds.
fn render_with(
    input: &PreviewInput,
    buf: &mut [u8],
    drawer: Option<&mut dyn ViewDrawer>,
) -> Result<Layout, String> {
    if !ensure_font() {
        return Err("the embedded font could not be loaded".into());
    }
    let (dots, skipped_dots) = gather_dots(input);
    let (tris, skipped_tris) = gather_triangles(input);
    let mode = if dots.len() < CIRCLE_LIMIT {
        Mode::Circles
    } else {
        Mode::Blocks
    };
    let legend = plan_legend(&dots);
    let header_h = header_height(input.lines.len(), &legend);
    let names = |body: u32| {
        input
            .body_names
            .get(body as usize)
            .cloned()
            .unwrap_or_else(|| format!("body {body}"))
    };
    let extent = bounds(&dots, &tris, input.water_level);
    let panels = extent.map(|(lo, hi)| panels(lo, hi, header_h));
    let what = Drawable {
        dots: &dots,
        triangles: &tris,
    };
    let (views, drawn) = match (drawer, &panels, extent) {
        (Some(d), Some((top, side)), Some(b)) => match drawer_views(d, &what, (top, side), b) {
            Ok(v) => (Some(v), Drawn::Drawer(d.describe())),
            Err(why) => (None, Drawn::Software(Some(why))),
        },
        _ => (None, Drawn::Software(None)),
    };

    // Pass 1 (plotters): background, header, frames and ticks.
    {
        let backend =
            BitMapBackend::<RGBPixel>::with_buffer_and_format(buf, (WIDTH, HEIGHT)).map_err(err)?;
        let root = backend.into_drawing_area();
        root.fill(&BACKGROUND).map_err(err)?;
        draw_header(&root, input, &legend, names)?;
        match &panels {
            None => {
                let style = TextStyle::from((FONT, 22).into_font()).color(&BLACK);
                let text =
                    "Nothing to draw: no particle or structure triangle with finite coordinates.";
                root.draw_text(text, &style, (MARGIN_LEFT, header_h + 20))
                    .map_err(err)?;
            }
            Some((top, side)) => {
                let note = view_note(&drawn, mode, skipped_dots, skipped_tris);
                let metres_per_px = 1.0 / top.sa;
                draw_frame(
                    &root,
                    top,
                    ("x [m]", "y [m]"),
                    &format!(
                        "Top view (x–y) · 1 px = {} m · {note}",
                        short(metres_per_px)
                    ),
                )?;
                draw_frame(
                    &root,
                    side,
                    ("x [m]", "z [m]"),
                    "Side view (x–z), seen from −y · blue: still water line · grey: structure",
                )?;
            }
        }
        root.present().map_err(err)?;
    }

    let mut water_row = None;
    if let Some((top, side)) = &panels {
        // Pass 2 (raw pixels): water line, particles over it (floating ice hides it where it
        // lies), then the structure over both.
        water_row = draw_water(buf, side, input.water_level);
        if let Some([t, s]) = &views {
            paste(buf, top, t);
            paste(buf, side, s);
        } else {
            draw_particles(buf, top, &dots, mode, |p| (p.x, p.y, p.z));
            draw_particles(buf, side, &dots, mode, |p| (p.x, p.z, -p.y));
            let edges = feature_edges(&tris);
            draw_structure(buf, top, &tris, &edges, |p| (p.x, p.y));
            draw_structure(buf, side, &tris, &edges, |p| (p.x, p.z));
        }
    }
    Ok(Layout {
        top: panels.map(|p| p.0),
        side: panels.map(|p| p.1),
        mode,
        legend,
        water_row,
        drawn,
    })
}

/// A tick label for `v` on an axis whose ticks are about `step` apart [m]: as many decimals as
/// the step needs, or an exponent for very large and very small numbers (plotters' own labels
/// print every digit of 1e300).
fn tick(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !(1e-3..1e6).contains(&v.abs()) || !(1e-4..1e6).contains(&step) {
        return format!("{v:.2e}");
    }
    let decimals = (-step.log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.decimals$}")
}

/// A length for a note: three significant digits.
fn short(v: f64) -> String {
    if (1e-3..1e5).contains(&v.abs()) {
        let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.2e}")
    }
}

#[cfg(test)]
mod tests {
    // Rule: a preview is a real PNG at the stated size that shows every body's colour, the
    // structure and the water line at one equal scale, and it survives any input.
    use super::*;
    use std::fs;
    use std::time::Instant;

    fn count(buf: &[u8], pred: impl Fn(u8, u8, u8) -> bool) -> usize {
        buf.chunks_exact(3)
            .filter(|p| pred(p[0], p[1], p[2]))
            .count()
    }

    fn is(c: RGBColor) -> impl Fn(u8, u8, u8) -> bool {
        move |r, g, b| (r, g, b) == (c.0, c.1, c.2)
    }

    /// Pixels of colour `c` inside `panel`.
    fn count_in(buf: &[u8], panel: &Panel, c: RGBColor) -> usize {
        let mut n = 0;
        for y in panel.y0..panel.y0 + panel.h {
            for x in panel.x0..panel.x0 + panel.w {
                let i = (y as usize * WIDTH as usize + x as usize) * 3;
                if buf[i..i + 3] == [c.0, c.1, c.2] {
                    n += 1;
                }
            }
        }
        n
    }

    struct Model {
        positions: Vec<DVec3>,
        radii: Vec<f64>,
        bodies: Vec<u32>,
        names: Vec<String>,
        vertices: Vec<DVec3>,
        triangles: Vec<[u32; 3]>,
        lines: Vec<String>,
    }

    impl Model {
        fn input(&self) -> PreviewInput<'_> {
            PreviewInput {
                title: "Level ice against a cylinder",
                positions: &self.positions,
                radii: &self.radii,
                bodies: &self.bodies,
                body_names: &self.names,
                mesh_vertices: &self.vertices,
                mesh_triangles: &self.triangles,
                water_level: 0.0,
                lines: &self.lines,
            }
        }
    }

    /// A closed vertical cylinder (side + caps) centred at (x, y), from z0 to z1.
    fn cylinder(
        x: f64,
        y: f64,
        radius: f64,
        z0: f64,
        z1: f64,
        n: u32,
    ) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        for z in [z0, z1] {
            for k in 0..n {
                let a = f64::from(k) / f64::from(n) * std::f64::consts::TAU;
                v.push(DVec3::new(x + radius * a.cos(), y + radius * a.sin(), z));
            }
        }
        v.push(DVec3::new(x, y, z0));
        v.push(DVec3::new(x, y, z1));
        let (c0, c1) = (2 * n, 2 * n + 1);
        let mut t = Vec::new();
        for k in 0..n {
            let k1 = (k + 1) % n;
            t.push([k, k1, n + k]);
            t.push([k1, n + k1, n + k]);
            t.push([c0, k1, k]);
            t.push([c1, n + k, n + k1]);
        }
        (v, t)
    }

    /// A level sheet (body 0), two small floes (bodies 1, 2) and a cylinder.
    fn small_model() -> Model {
        let r = 0.5;
        let mut positions = Vec::new();
        let mut bodies = Vec::new();
        // Level ice: 60 × 24 m, one layer at the water line, ending at x = 30.
        for i in 0..60 {
            for j in 0..24 {
                positions.push(DVec3::new(
                    -30.0 + r + f64::from(i),
                    -12.0 + r + f64::from(j),
                    0.0,
                ));
                bodies.push(0);
            }
        }
        // Two floes ahead of it, 4 × 4 particles each.
        for (body, (fx, fy)) in [(1u32, (34.0, -8.0)), (2, (39.0, 4.0))] {
            for i in 0..4 {
                for j in 0..4 {
                    positions.push(DVec3::new(fx + f64::from(i), fy + f64::from(j), 0.0));
                    bodies.push(body);
                }
            }
        }
        let radii = vec![r; positions.len()];
        let (vertices, triangles) = cylinder(48.0, 0.0, 4.0, -15.0, 8.0, 32);
        Model {
            radii,
            positions,
            bodies,
            names: vec!["level ice".into(), "floe 1".into(), "floe 2".into()],
            vertices,
            triangles,
            lines: vec![
                "1472 particles, 2820 bonds".into(),
                "Δt = 2.1e-5 s, 476 190 steps for 10 s".into(),
                "memory ≈ 2 MB, run time ≈ 3 min".into(),
            ],
        }
    }

    fn assert_png(path: &Path) {
        let bytes = fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
        assert_eq!(&bytes[12..16], b"IHDR");
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), WIDTH);
        assert_eq!(
            u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
            HEIGHT
        );
    }

    fn no_leftovers(dir: &Path) {
        let left: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("tmp"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }

    fn render_to_buffer(input: &PreviewInput) -> (Vec<u8>, Layout) {
        let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        let layout = render(input, &mut buf).unwrap();
        (buf, layout)
    }

    #[test]
    fn level_sheet_and_cylinder_render_to_png() {
        let model = small_model();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("preview.png");
        render_preview(&path, &model.input()).unwrap();
        assert_png(&path);
        no_leftovers(dir.path());
        if let Ok(keep) = std::env::var("ICEDEM_KEEP_PREVIEW") {
            fs::copy(&path, keep).unwrap();
        }
    }

    #[test]
    fn body_colours_structure_and_water_line_show() {
        let model = small_model();
        let (buf, layout) = render_to_buffer(&model.input());
        assert_eq!(layout.mode, Mode::Circles);
        assert_eq!(
            layout.legend,
            Legend::Entries(vec![(0, 1440), (1, 16), (2, 16)])
        );
        let (top, side) = (layout.top.unwrap(), layout.side.unwrap());
        for body in 0..3 {
            let c = body_color(body);
            assert!(count_in(&buf, &top, c) > 100, "body {body} in the top view");
            assert!(
                count_in(&buf, &side, c) > 10,
                "body {body} in the side view"
            );
        }
        // The water line runs across the side view, 2 px, hidden where ice floats on it.
        let water = count_in(&buf, &side, WATER);
        assert!(
            water > side.w as usize / 4,
            "only {water} water-line pixels"
        );
        assert_eq!(count_in(&buf, &top, WATER), 0);
        let row = layout.water_row.unwrap();
        let (_, y) = side.pixel(0.0, 0.0);
        assert!((row - y.floor() as i64).abs() <= 1);
        // The structure: its edge colour in both views.
        assert!(count_in(&buf, &top, STRUCTURE_EDGE) > 100);
        assert!(count_in(&buf, &side, STRUCTURE_EDGE) > 100);
        // Title: dark text in the top band.
        let dark = count(&buf[..(WIDTH * 50 * 3) as usize], |r, g, b| {
            r < 100 && g < 100 && b < 100
        });
        assert!(dark > 200, "only {dark} dark pixels in the title band");
        let white = count(&buf, is(WHITE));
        assert!(
            white > (WIDTH * HEIGHT / 2) as usize,
            "background should dominate: {white}"
        );
    }

    #[test]
    fn views_share_one_equal_scale() {
        let model = small_model();
        let (_, layout) = render_to_buffer(&model.input());
        let (top, side) = (layout.top.unwrap(), layout.side.unwrap());
        assert_eq!(top.sa, top.sb);
        assert_eq!(top.sa, side.sa);
        assert_eq!(side.sa, side.sb);
        assert_eq!((top.x0, top.w, top.a0), (side.x0, side.w, side.a0));
        // The model fits: x from −30 to 52 m, y ±12 m, z from −15 to 8 m.
        let (ta, tb) = top.spans();
        let (_, sb) = side.spans();
        assert!(top.a0 <= -30.0 && top.a0 + ta >= 52.0);
        assert!(top.b0 <= -12.0 && top.b0 + tb >= 12.0);
        assert!(side.b0 <= -15.0 && side.b0 + sb >= 8.0);
        // The panels stay inside the image and below one another.
        assert!(top.y0 + top.h < side.y0);
        assert!(side.y0 + side.h <= HEIGHT as i32);
        assert!(top.x0 + top.w <= WIDTH as i32);
    }

    #[test]
    fn a_circle_has_its_true_radius() {
        let positions = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(20.0, 5.0, 0.0)];
        let radii = [2.0, 0.5];
        let bodies = [3, 4];
        let input = PreviewInput {
            title: "two spheres",
            positions: &positions,
            radii: &radii,
            bodies: &bodies,
            body_names: &[],
            mesh_vertices: &[],
            mesh_triangles: &[],
            water_level: 0.0,
            lines: &[],
        };
        let (buf, layout) = render_to_buffer(&input);
        let top = layout.top.unwrap();
        let c = body_color(3);
        let inside = count_in(&buf, &top, c) + count_in(&buf, &top, darker(c));
        let expected = std::f64::consts::PI * (2.0 * top.sa).powi(2);
        assert!(
            (inside as f64 - expected).abs() < 0.05 * expected,
            "{inside} px for a circle of {expected:.0} px²"
        );
        assert_eq!(layout.legend, Legend::Entries(vec![(3, 1), (4, 1)]));
    }

    #[test]
    fn a_large_field_renders_as_blocks_quickly() {
        // 600 × 500 particles of radius 0.1 m in 80 floes of 15 × 10 m: 300,000 particles.
        let (nx, ny) = (600, 500);
        let mut positions = Vec::with_capacity(nx * ny);
        let mut bodies = Vec::with_capacity(nx * ny);
        for i in 0..nx {
            for j in 0..ny {
                let (x, y) = (0.1 + 0.2 * i as f64, 0.1 + 0.2 * j as f64);
                positions.push(DVec3::new(x, y, 0.02 * ((i * 7 + j * 3) % 5) as f64));
                bodies.push((x / 15.0) as u32 * 10 + (y / 10.0) as u32);
            }
        }
        let radii = vec![0.1; positions.len()];
        let (vertices, triangles) = cylinder(130.0, 50.0, 5.0, -20.0, 10.0, 48);
        let lines: Vec<String> = (0..20).map(|k| format!("summary line {k}")).collect();
        let input = PreviewInput {
            title: "300,000 particles",
            positions: &positions,
            radii: &radii,
            bodies: &bodies,
            body_names: &[],
            mesh_vertices: &vertices,
            mesh_triangles: &triangles,
            water_level: 0.0,
            lines: &lines,
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("large.png");
        let start = Instant::now();
        render_preview(&path, &input).unwrap();
        let seconds = start.elapsed().as_secs_f64();
        assert_png(&path);
        // A few seconds in the opt-level-2 dev profile; the bound leaves room for slow machines.
        assert!(seconds < 20.0, "took {seconds:.1} s");
        if let Ok(keep) = std::env::var("ICEDEM_KEEP_PREVIEW_LARGE") {
            fs::copy(&path, keep).unwrap();
        }

        let (buf, layout) = render_to_buffer(&input);
        assert_eq!(layout.mode, Mode::Blocks);
        assert_eq!(layout.legend, Legend::Count(80));
        let top = layout.top.unwrap();
        for body in 0..PALETTE.len() as u32 {
            assert!(
                count_in(&buf, &top, body_color(body)) > 100,
                "colour {body}"
            );
        }
        assert!(count_in(&buf, &layout.side.unwrap(), WATER) > 0);
    }

    #[test]
    fn empty_input_renders_the_title_only() {
        let input = PreviewInput {
            title: "Empty model",
            positions: &[],
            radii: &[],
            bodies: &[],
            body_names: &[],
            mesh_vertices: &[],
            mesh_triangles: &[],
            water_level: 0.0,
            lines: &[],
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("empty.png");
        render_preview(&path, &input).unwrap();
        assert_png(&path);
        let (buf, layout) = render_to_buffer(&input);
        assert!(layout.top.is_none() && layout.side.is_none());
        assert_eq!(layout.legend, Legend::None);
        let dark = count(&buf[..(WIDTH * 50 * 3) as usize], |r, g, b| {
            r < 100 && g < 100 && b < 100
        });
        assert!(dark > 100, "title missing: {dark}");
        assert!(count(&buf, is(WHITE)) > (WIDTH * HEIGHT * 9 / 10) as usize);
    }

    #[test]
    fn single_particle_nan_and_bad_triangles_do_not_panic() {
        let nan = f64::NAN;
        let cases: Vec<(Vec<DVec3>, Vec<f64>)> = vec![
            (vec![DVec3::ZERO], vec![0.5]),
            (vec![DVec3::ZERO], vec![0.0]),
            (vec![DVec3::new(1e5, -3.0, 2.0)], vec![1e-9]),
            (
                vec![
                    DVec3::new(nan, 0.0, 0.0),
                    DVec3::new(1.0, 2.0, 0.0),
                    DVec3::ZERO,
                ],
                vec![0.5, 0.5, nan],
            ),
            (vec![DVec3::splat(nan)], vec![1.0]),
            (
                vec![DVec3::new(f64::INFINITY, 0.0, 0.0), DVec3::ZERO],
                vec![1.0, -1.0],
            ),
        ];
        let vertices = [DVec3::ZERO, DVec3::X, DVec3::new(nan, 0.0, 1.0)];
        let triangles = [[0, 1, 2], [0, 1, 7], [0, 1, 1]];
        for (positions, radii) in &cases {
            let bodies = vec![u32::MAX; positions.len()];
            for (v, t) in [(&vertices[..], &triangles[..]), (&[][..], &[][..])] {
                let input = PreviewInput {
                    title: "odd input",
                    positions,
                    radii,
                    bodies: &bodies,
                    body_names: &[],
                    mesh_vertices: v,
                    mesh_triangles: t,
                    water_level: nan,
                    lines: &["one line".into()],
                };
                let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
                let result = render(&input, &mut buf);
                assert!(result.is_ok(), "{positions:?} {radii:?}: {result:?}");
            }
        }
    }

    #[test]
    fn huge_extents_do_not_panic() {
        let cases: Vec<(Vec<DVec3>, Vec<f64>)> = vec![
            (
                vec![DVec3::splat(-1e300), DVec3::splat(1e300)],
                vec![1.0, 1.0],
            ),
            (
                vec![DVec3::splat(f64::MAX), DVec3::splat(-f64::MAX)],
                vec![f64::MAX, 0.0],
            ),
            (vec![DVec3::new(1e300, 0.0, 0.0)], vec![1e-300]),
            (
                vec![DVec3::new(0.0, 0.0, 0.0), DVec3::new(1e7, 0.0, 0.0)],
                vec![1.0, 1.0],
            ),
            (vec![DVec3::new(5e-324, 0.0, -5e-324)], vec![5e-324]),
        ];
        let vertices = [
            DVec3::splat(-1e308),
            DVec3::new(1e308, 0.0, 0.0),
            DVec3::new(0.0, 1e308, 1e308),
        ];
        let triangles = [[0, 1, 2]];
        for (positions, radii) in &cases {
            let bodies = vec![0; positions.len()];
            for (v, t) in [(&vertices[..], &triangles[..]), (&[][..], &[][..])] {
                for water_level in [0.0, 1e308, -f64::MAX] {
                    let input = PreviewInput {
                        title: "huge",
                        positions,
                        radii,
                        bodies: &bodies,
                        body_names: &[],
                        mesh_vertices: v,
                        mesh_triangles: t,
                        water_level,
                        lines: &[],
                    };
                    let dir = tempfile::tempdir().unwrap();
                    let path = dir.path().join("huge.png");
                    let result = render_preview(&path, &input);
                    assert!(
                        result.is_ok(),
                        "{positions:?} {radii:?} {water_level}: {result:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn legend_lists_up_to_twelve_bodies() {
        for (n, expected_entries) in [(12u32, true), (13, false)] {
            let positions: Vec<DVec3> =
                (0..n).map(|i| DVec3::new(f64::from(i), 0.0, 0.0)).collect();
            let bodies: Vec<u32> = (0..n).collect();
            let radii = vec![0.4; n as usize];
            let names: Vec<String> = (0..n)
                .map(|i| format!("floe {i} with a long descriptive name"))
                .collect();
            let input = PreviewInput {
                title: "floes",
                positions: &positions,
                radii: &radii,
                bodies: &bodies,
                body_names: &names,
                mesh_vertices: &[],
                mesh_triangles: &[],
                water_level: 0.0,
                lines: &[],
            };
            let (_, layout) = render_to_buffer(&input);
            match layout.legend {
                Legend::Entries(e) => assert!(expected_entries && e.len() == n as usize),
                Legend::Count(c) => assert!(!expected_entries && c == n as usize),
                Legend::None => panic!("no legend"),
            }
        }
    }

    #[test]
    fn errors_name_the_file() {
        let model = small_model();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("missing-dir/preview.png");
        let err = render_preview(&path, &model.input())
            .unwrap_err()
            .to_string();
        assert!(err.contains("preview.png"), "{err}");

        let path = dir.path().join("short.png");
        let mut input = model.input();
        input.radii = &model.radii[1..];
        let err = render_preview(&path, &input).unwrap_err().to_string();
        assert!(err.contains("short.png") && err.contains("radii"), "{err}");
        assert!(!path.exists());
    }

    #[test]
    fn palette_cycles_and_avoids_the_reserved_colours() {
        assert_eq!(body_color(0), body_color(PALETTE.len() as u32));
        assert_eq!(
            body_color(u32::MAX),
            PALETTE[u32::MAX as usize % PALETTE.len()]
        );
        for c in PALETTE {
            assert_ne!(c, WATER);
            assert_ne!(c, STRUCTURE_EDGE);
            assert_ne!(c, BACKGROUND);
        }
    }

    #[test]
    fn tick_labels_stay_short() {
        assert_eq!(tick(-30.0, 8.2), "-30");
        assert_eq!(tick(2.5, 0.4), "2.5");
        assert_eq!(tick(0.0, 1e299), "0");
        assert_eq!(tick(-5.0e299, 1e299), "-5.00e299");
        assert_eq!(tick(1.5e-7, 1e-7), "1.50e-7");
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.0625), "0.0625");
        assert_eq!(short(12.345), "12.3");
        assert_eq!(short(1e300), "1.00e300");
    }
}
