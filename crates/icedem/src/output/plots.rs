//! PNG plots of a run's time histories (plotters, bitmap backend).
//!
//! Text is drawn with the Ubuntu Light TTF embedded in `epaint_default_fonts`, registered once
//! with plotters under the generic family names, so plotting needs no system fonts. Each plot
//! is rendered into memory first, then encoded to `<name>.tmp.png` and renamed (an atomic
//! write: the encoder picks the format from the extension, hence `.tmp.png`, not `.png.tmp`).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::backend::RGBPixel;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use super::atomic::{partial_path, write_atomic};
use super::lines::parse_f64;
use super::manifest;
use super::number::{format_f64, tick_label};
use super::spectrum::{amplitude_spectrum, Spectrum};
use super::timeseries::{read_csv, Table};
use super::OutputError;

/// How many line numbers a warning about skipped rows lists before "…".
const SKIPPED_LINES_SHOWN: usize = 5;

/// Width of every plot [px].
pub const WIDTH: u32 = 1200;
/// Height of every plot [px].
pub const HEIGHT: u32 = 700;

/// Most tick labels on an axis [-] (plotters' default); the tick step follows from it.
pub(super) const MAX_TICKS: usize = 11;

/// Stroke width of a curve drawn on top [px]; one hidden at most of its points under a later
/// curve is drawn [`LAYER_WIDTH`] wider per curve above it, so it shows as a border.
const STROKE: u32 = 2;
/// Extra stroke width per curve drawn over a curve [px].
const LAYER_WIDTH: u32 = 3;
/// Most layers under one curve: a wider border would swamp the plot.
const MAX_LAYERS: u32 = 3;
/// Two curves "cover" each other at a point closer than this on the plot [px]: a 2 px stroke
/// then hides the other entirely.
const COVER_PX: f64 = 2.0;
/// Height of the plotting area [px], about: the picture less title, margins and the x labels.
const PLOT_HEIGHT_PX: f64 = (HEIGHT - 160) as f64;
/// Two curves are "equal" (said in the legend) when they differ by at most this fraction of
/// the figure's largest |y| at every point, at the same x.
pub const EQUAL_TOLERANCE: f64 = 1e-6;

/// Font families plotters may ask for; all map to the one embedded face.
const FAMILIES: [&str; 3] = ["sans-serif", "serif", "monospace"];

/// Registers the embedded font once per process; `false` if the font bytes were rejected.
pub fn ensure_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        FAMILIES.iter().all(|family| {
            register_font(
                family,
                FontStyle::Normal,
                epaint_default_fonts::UBUNTU_LIGHT,
            )
            .is_ok()
        })
    })
}

/// One curve of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Line colour.
    pub color: RGBColor,
    /// (x, y) points in the figure's units.
    pub points: Vec<(f64, f64)>,
    /// Draw a marker at each point and no line (measured points against a reference line).
    pub markers: bool,
}

/// What a plot shows, independent of where it is drawn (a PNG here, the viewer's panels).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above the plot.
    pub title: String,
    /// x-axis label with its unit.
    pub x_label: String,
    /// y-axis label with its unit.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// One series of a [`Chart`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points in plot units; non-finite points are left out.
    pub points: Vec<(f64, f64)>,
    /// Markers only (measurements) instead of a line (references, curves).
    pub markers: bool,
    /// RGB colour; `None` takes the next colour of the palette by position.
    pub color: Option<[u8; 3]>,
}

impl Series {
    /// The same series in the colour `rgb` (e.g. to pair a measurement with its reference).
    pub fn colored(mut self, rgb: [u8; 3]) -> Self {
        self.color = Some(rgb);
        self
    }

    /// A series drawn as a line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: false,
            color: None,
        }
    }

    /// A series drawn as markers.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: true,
            color: None,
        }
    }
}

/// A line/marker chart for reports (calibration curves, validation comparisons).
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// The series, coloured in order from a fixed palette.
    pub series: Vec<Series>,
}

/// Colours of [`Chart`] series, in order (cycled).
pub const PALETTE_RGB: [[u8; 3]; 6] = [
    [220, 30, 30],
    [30, 60, 220],
    [20, 150, 40],
    [20, 20, 20],
    [200, 120, 0],
    [140, 40, 160],
];

/// [`PALETTE_RGB`] as plotters colours.
const PALETTE: [RGBColor; 6] = {
    let p = PALETTE_RGB;
    [
        RGBColor(p[0][0], p[0][1], p[0][2]),
        RGBColor(p[1][0], p[1][1], p[1][2]),
        RGBColor(p[2][0], p[2][1], p[2][2]),
        RGBColor(p[3][0], p[3][1], p[3][2]),
        RGBColor(p[4][0], p[4][1], p[4][2]),
        RGBColor(p[5][0], p[5][1], p[5][2]),
    ]
};

/// Writes `chart` as a `WIDTH × HEIGHT` PNG at `path` (atomically; the folder must exist).
pub fn write_chart(chart: &Chart, path: &Path) -> Result<(), OutputError> {
    let fig = Figure {
        title: chart.title.clone(),
        x_label: chart.x_label.clone(),
        y_label: chart.y_label.clone(),
        curves: chart
            .series
            .iter()
            .enumerate()
            .map(|(k, s)| Curve {
                label: s.label.clone(),
                color: s
                    .color
                    .map(|[r, g, b]| RGBColor(r, g, b))
                    .unwrap_or(PALETTE[k % PALETTE.len()]),
                points: s.points.clone(),
                markers: s.markers,
            })
            .collect(),
    };
    let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    draw_into(&fig, &mut buf, path)?;
    save_png(&buf, (WIDTH, HEIGHT), path)
}

/// Renders `fig` into `buf`, turning a panic inside plotters into a plot error for `path`.
fn draw_into(fig: &Figure, buf: &mut [u8], path: &Path) -> Result<(), OutputError> {
    // plotters is third-party code fed with numbers from a results file; should it still
    // panic on some input, report that as a plot error instead of taking the program down.
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| render(fig, buf)))
        .unwrap_or_else(|_| Err("the plotting library failed on these values".into()))
        .map_err(|message| OutputError::Plot {
            path: path.to_path_buf(),
            message,
        })
}

/// The span of `values` (finite ones only), padded so curves do not sit on the frame and a
/// constant series still gets a usable axis.
///
/// The span is kept within ±`f64::MAX / 8` and at least a relative 1e-9 wide: plotters panics
/// on axes whose width overflows or underflows, and a diverged run can write such values.
pub(super) fn padded_range(values: impl Iterator<Item = f64>, pad_fraction: f64) -> (f64, f64) {
    const LIMIT: f64 = f64::MAX / 8.0;
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let (lo, hi) = (lo.clamp(-LIMIT, LIMIT), hi.clamp(-LIMIT, LIMIT));
    let span = hi - lo;
    if span <= 1e-9 * lo.abs().max(hi.abs()) || span < 1e-200 {
        let pad = (lo.abs() * 0.05).max(1.0);
        return (lo - pad, hi + pad);
    }
    let pad = span * pad_fraction;
    (lo - pad, hi + pad)
}

/// The tick step plotters takes for the axis `lo..hi` with at most `ticks` ticks: the step
/// its labels are formatted to.
pub(super) fn tick_step(lo: f64, hi: f64, ticks: usize) -> f64 {
    match RangedCoordf64::from(lo..hi).key_points(ticks).as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    }
}

/// Most ticks on an axis `lo..hi` of whole-number values: so many that the step stays at
/// least 1 (plotters' steps are 1, 2 or 5 × 10^k, and fewer ticks give no smaller step).
fn whole_ticks(lo: f64, hi: f64) -> usize {
    let units = (hi - lo).floor();
    if units.is_finite() && units >= 1.0 {
        (units as usize).saturating_add(1).clamp(2, MAX_TICKS)
    } else {
        2
    }
}

/// Whether `top`, drawn after `under`, hides it at most of its points: both sampled at the
/// same x, closer than `tol` in y at more than half of them.
fn covers(top: &[(f64, f64)], under: &[(f64, f64)], tol: f64) -> bool {
    if top.len() != under.len() || under.is_empty() {
        return false;
    }
    let hidden = top
        .iter()
        .zip(under)
        .filter(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= tol)
        .count();
    2 * hidden > under.len()
}

/// Stroke width of each curve of `fig` [px] on a y axis `y_span` long (plot units): curves
/// are drawn in order, so one that a later curve covers ([`covers`], within [`COVER_PX`])
/// is drawn [`LAYER_WIDTH`] wider per curve above it and shows as a border around them
/// (total under tension, two equal legs). Marker curves keep their size.
fn stroke_widths(fig: &Figure, y_span: f64) -> Vec<u32> {
    let tol = COVER_PX / PLOT_HEIGHT_PX * y_span;
    let n = fig.curves.len();
    let mut layers = vec![0u32; n];
    for j in (0..n).rev() {
        if fig.curves[j].markers {
            continue;
        }
        for k in j + 1..n {
            let top = &fig.curves[k];
            if !top.markers && covers(&top.points, &fig.curves[j].points, tol) {
                layers[j] = layers[j].max(layers[k] + 1).min(MAX_LAYERS);
            }
        }
    }
    layers.iter().map(|l| STROKE + LAYER_WIDTH * l).collect()
}

impl Figure {
    /// The figure with each curve that equals an earlier one at every point (the same x,
    /// y within [`EQUAL_TOLERANCE`] of the figure's largest |y|) labelled `"<label> (= <the
    /// earlier label>)"`: the legend says why two entries show as one line (two legs that
    /// carry the same load, a mode that broke no bond beside another).
    pub fn noting_equal_curves(mut self) -> Self {
        let scale = self
            .curves
            .iter()
            .flat_map(|c| &c.points)
            .map(|p| p.1.abs())
            .filter(|y| y.is_finite())
            .fold(0.0, f64::max);
        let tol = EQUAL_TOLERANCE * scale;
        let equal = |a: &[(f64, f64)], b: &[(f64, f64)]| {
            a.len() == b.len()
                && !a.is_empty()
                && a.iter()
                    .zip(b)
                    .all(|(p, q)| p.0 == q.0 && (p.1 - q.1).abs() <= tol)
        };
        let labels: Vec<String> = self.curves.iter().map(|c| c.label.clone()).collect();
        for j in 1..self.curves.len() {
            let (before, rest) = self.curves.split_at_mut(j);
            let c = &mut rest[0];
            if let Some(i) = before.iter().position(|b| equal(&b.points, &c.points)) {
                c.label = format!("{} (= {})", labels[j], labels[i]);
            }
        }
        self
    }
}

/// The axes of a [`Figure`] as drawn: ranges, the y axis's most ticks, and the tick steps
/// the labels are formatted to.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Axes {
    x: (f64, f64),
    y: (f64, f64),
    y_ticks: usize,
    x_step: f64,
    y_step: f64,
}

impl Axes {
    fn of(fig: &Figure) -> Self {
        let points = || fig.curves.iter().flat_map(|c| c.points.iter());
        let x = padded_range(points().map(|p| p.0), 0.0);
        let y = padded_range(points().map(|p| p.1), 0.05);
        // A count (broken bonds) gets no ticks between whole numbers, and every axis labels
        // its ticks with the decimals of its step ("150", "0.25"), not plotters' "150.0".
        let counts = points()
            .map(|p| p.1)
            .filter(|y| y.is_finite())
            .all(|y| y.fract() == 0.0);
        let y_ticks = if counts {
            whole_ticks(y.0, y.1)
        } else {
            MAX_TICKS
        };
        Axes {
            x,
            y,
            y_ticks,
            x_step: tick_step(x.0, x.1, MAX_TICKS),
            y_step: tick_step(y.0, y.1, y_ticks),
        }
    }
}

/// Draws `fig` into an RGB buffer of `WIDTH × HEIGHT` pixels.
fn render(fig: &Figure, buf: &mut [u8]) -> Result<(), String> {
    if !ensure_font() {
        return Err("the embedded font could not be loaded".into());
    }
    let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(buf, (WIDTH, HEIGHT))
        .map_err(|e| e.to_string())?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;

    let Axes {
        x: (x0, x1),
        y: (y0, y1),
        y_ticks,
        x_step,
        y_step,
    } = Axes::of(fig);
    let x_format = |v: &f64| tick_label(*v, x_step);
    let y_format = |v: &f64| tick_label(*v, y_step);
    let widths = stroke_widths(fig, y1 - y0);

    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.title, ("sans-serif", 32))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_labels(MAX_TICKS)
        .y_labels(y_ticks)
        .x_label_formatter(&x_format)
        .y_label_formatter(&y_format)
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 22))
        .draw()
        .map_err(|e| e.to_string())?;

    for (curve, &width) in fig.curves.iter().zip(&widths) {
        let color = curve.color;
        // Non-finite samples (a diverged run) are left out rather than drawn off the chart.
        let pts = curve
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let label = curve.label.clone();
        if curve.markers {
            chart
                .draw_series(pts.map(|p| Circle::new(p, 6, color.filled())))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 12, y), 6, color.filled()));
        } else {
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(width)))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(width + 1))
                });
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 20))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Image file extensions the encoder writes (lower case), each in its own format.
pub const IMAGE_EXTENSIONS: [&str; 4] = ["png", "jpg", "jpeg", "bmp"];

/// The extension of image file `path` (as written), or an error when the encoder cannot
/// write that format: the picture would otherwise be PNG bytes under another name.
pub fn image_extension(path: &Path) -> Result<String, OutputError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    if IMAGE_EXTENSIONS.contains(&ext.to_ascii_lowercase().as_str()) {
        Ok(ext)
    } else {
        Err(OutputError::Plot {
            path: path.to_path_buf(),
            message: format!(
                "cannot write an image with the extension {:?}: use .png, .jpg, .jpeg or .bmp \
                 (the format follows the extension)",
                ext
            ),
        })
    }
}

/// Encodes an RGB buffer of `width × height` pixels at `path`, atomically, in the format of
/// its extension (PNG, JPEG or BMP; see [`image_extension`]).
pub(super) fn save_png(
    buf: &[u8],
    (width, height): (u32, u32),
    path: &Path,
) -> Result<(), OutputError> {
    let ext = image_extension(path)?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    // The encoder picks the format from the extension, so the temporary keeps it.
    let tmp = path.with_file_name(format!("{stem}.tmp.{ext}"));
    let plot_err = |message: String| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    };
    let encoded = (|| {
        let mut backend = BitMapBackend::new(&tmp, (width, height));
        backend
            .blit_bitmap((0, 0), (width, height), buf)
            .map_err(|e| e.to_string())?;
        backend.present().map_err(|e| e.to_string())
    })();
    let result = encoded
        .map_err(plot_err)
        .and_then(|()| fs::rename(&tmp, path).map_err(|e| OutputError::io(path, e)));
    if result.is_err() {
        // Best effort: do not leave a half-encoded temporary behind.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// The column `name` of `table` read from `path`, or an error naming both.
fn column(table: &Table, name: &str, path: &Path) -> Result<Vec<f64>, OutputError> {
    table.column(name).ok_or_else(|| OutputError::Content {
        path: path.to_path_buf(),
        message: format!("no column `{name}` (columns: {})", table.columns.join(",")),
    })
}

/// A plot input as read: the table, the file it came from, and what the reader noticed.
struct Input {
    table: Table,
    path: PathBuf,
}

/// Reads the CSV input `name` of a plot from `dir`, or its `.partial` file (the stream of a
/// run that was interrupted) when the final file is missing; rows holding NaN or inf are
/// skipped with a warning naming their lines, and at least one data row must remain. Either
/// file being anything but a regular file (a FIFO) is refused before it is opened.
fn read_input(dir: &Path, name: &str, warnings: &mut Vec<String>) -> Result<Input, OutputError> {
    let path = dir.join(name);
    let partial = partial_path(&path);
    // `exists`, not `is_file`, here and in the probes below: a FIFO is refused by the reader
    // as what it is, not passed over as missing.
    let mut table = if !path.exists() && partial.exists() {
        warnings.push(format!(
            "{}: the run is unfinished (no {name}): plotting {} as far as it goes",
            dir.display(),
            partial.display()
        ));
        read_partial(&partial, warnings)?
    } else {
        read_csv(&path)?
    };
    let path = if path.exists() { path } else { partial };
    // read_csv refuses blank lines and has no comments, so row i is on line i + 2.
    let mut bad_lines = Vec::new();
    let mut line = 1;
    table.rows.retain(|row| {
        line += 1;
        let finite = row.iter().all(|v| v.is_finite());
        if !finite {
            bad_lines.push(line);
        }
        finite
    });
    if !bad_lines.is_empty() {
        let mut shown: Vec<String> = bad_lines
            .iter()
            .take(SKIPPED_LINES_SHOWN)
            .map(|l| l.to_string())
            .collect();
        if bad_lines.len() > SKIPPED_LINES_SHOWN {
            shown.push("…".into());
        }
        warnings.push(format!(
            "{}: skipped {} rows holding NaN or inf (lines {})",
            path.display(),
            bad_lines.len(),
            shown.join(", ")
        ));
    }
    if table.rows.is_empty() {
        let skipped = match bad_lines.len() {
            0 => String::new(),
            n => format!(" ({n} rows skipped for NaN or inf)"),
        };
        return Err(OutputError::Content {
            path,
            message: format!("no data rows to plot{skipped}"),
        });
    }
    Ok(Input { table, path })
}

/// Reads a `.partial` CSV: like [`read_csv`], except that a last line without its newline
/// (cut off when the run stopped) is skipped with a warning rather than refused.
fn read_partial(path: &Path, warnings: &mut Vec<String>) -> Result<Table, OutputError> {
    let bytes = crate::files::read_regular(path).map_err(|e| OutputError::io(path, e))?;
    let text = String::from_utf8_lossy(&bytes);
    let parse = |line: usize, message: String| OutputError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let complete = match text.rfind('\n') {
        Some(end) => &text[..=end],
        None => "",
    };
    let cut = text.len() - complete.len();
    let mut lines = complete.lines().enumerate().map(|(i, l)| (i + 1, l));
    let Some((_, header)) = lines.next() else {
        return Err(parse(1, "no complete header line yet".into()));
    };
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let mut rows = Vec::new();
    for (line, text) in lines {
        let fields: Vec<&str> = text.split(',').collect();
        if fields.len() != columns.len() {
            return Err(parse(
                line,
                format!("{} fields, the header has {}", fields.len(), columns.len()),
            ));
        }
        let row = fields
            .iter()
            .zip(&columns)
            .map(|(f, name)| parse_f64(f, name))
            .collect::<Result<Vec<f64>, String>>()
            .map_err(|m| parse(line, m))?;
        rows.push(row);
    }
    if cut > 0 {
        warnings.push(format!(
            "{}:{}: skipped the unfinished last line ({cut} bytes without a newline)",
            path.display(),
            rows.len() + 2
        ));
    }
    Ok(Table { columns, rows })
}

/// The time-history figures of a results folder with the PNG file name each is drawn to, in
/// the order ice force, broken bonds, with an `ice_force_parts.csv` (a composite structure)
/// the parts' loads beside the total, and with a `structure.csv` (a compliant or towed
/// structure) structure displacement and acceleration, each only where it is not 0
/// throughout; and what the reader noticed (see [`plot_results_noting`]), a figure left out
/// for being flat included. Curves equal to an earlier one say so in their label
/// ([`Figure::noting_equal_curves`]). Read as [`plot_results_noting`] reads them, for the PNG plots and
/// the viewer alike.
#[allow(clippy::type_complexity)]
pub fn result_figures(
    dir: &Path,
) -> Result<(Vec<(Figure, &'static str)>, Vec<String>), OutputError> {
    let mut warnings = Vec::new();
    let mut figs: Vec<(Figure, &'static str)> = figures(dir, &mut warnings)?
        .into_iter()
        .zip(["ice_force.png", "broken_bonds.png"])
        .collect();
    if let Some(parts) = parts_figure(dir, &mut warnings)? {
        figs.push((parts, "ice_force_parts.png"));
    }
    let structure = dir.join("structure.csv");
    if structure.exists() || partial_path(&structure).exists() {
        figs.extend(structure_figures(dir, &mut warnings)?);
    }
    let figs = figs
        .into_iter()
        .map(|(f, name)| (f.noting_equal_curves(), name))
        .collect();
    Ok((figs, warnings))
}

/// Pairs `time` with each of `values` scaled by `scale`.
fn series(time: &[f64], values: &[f64], scale: f64) -> Vec<(f64, f64)> {
    time.iter()
        .zip(values)
        .map(|(&t, &v)| (t, v * scale))
        .collect()
}

/// The two figures of a results folder, from `ice_force.csv` and `bonds.csv`.
fn figures(dir: &Path, warnings: &mut Vec<String>) -> Result<[Figure; 2], OutputError> {
    // Both inputs are read and checked before any plot is written, so a bad folder leaves
    // no half set of plots behind.
    let Input {
        table: force,
        path: force_path,
    } = read_input(dir, "ice_force.csv", warnings)?;
    let Input {
        table: bonds,
        path: bonds_path,
    } = read_input(dir, "bonds.csv", warnings)?;

    let t = column(&force, "time_s", &force_path)?;
    let kn = 1e-3; // N → kN
    let force_fig = Figure {
        title: "Global ice force".into(),
        x_label: "Time [s]".into(),
        y_label: "Force [kN]".into(),
        curves: vec![
            Curve {
                label: "Fx".into(),
                color: RGBColor(220, 30, 30),
                points: series(&t, &column(&force, "fx_N", &force_path)?, kn),
                markers: false,
            },
            Curve {
                label: "Fy".into(),
                color: RGBColor(30, 60, 220),
                points: series(&t, &column(&force, "fy_N", &force_path)?, kn),
                markers: false,
            },
            Curve {
                label: "Fz".into(),
                color: RGBColor(20, 150, 40),
                points: series(&t, &column(&force, "fz_N", &force_path)?, kn),
                markers: false,
            },
        ],
    };

    let t = column(&bonds, "time_s", &bonds_path)?;
    let bonds_fig = Figure {
        title: "Broken bonds".into(),
        x_label: "Time [s]".into(),
        y_label: "Broken bonds [-]".into(),
        curves: vec![
            Curve {
                label: "total".into(),
                color: RGBColor(20, 20, 20),
                points: series(&t, &column(&bonds, "broken", &bonds_path)?, 1.0),
                markers: false,
            },
            Curve {
                label: "tension".into(),
                color: RGBColor(220, 30, 30),
                points: series(&t, &column(&bonds, "broken_tension", &bonds_path)?, 1.0),
                markers: false,
            },
            Curve {
                label: "shear".into(),
                color: RGBColor(30, 60, 220),
                points: series(&t, &column(&bonds, "broken_shear", &bonds_path)?, 1.0),
                markers: false,
            },
        ],
    };
    // Results written before the compressive mode existed have no such column.
    let mut bonds_fig = bonds_fig;
    if let Some(c) = bonds.column("broken_compression") {
        bonds_fig.curves.push(Curve {
            label: "compression".into(),
            color: RGBColor(20, 150, 60),
            points: series(&t, &c, 1.0),
            markers: false,
        });
    }
    Ok([force_fig, bonds_fig])
}

/// The horizontal ice force Fx [kN] in total (from `ice_force.csv`) and on each part of a
/// composite structure (`ice_force_parts.csv`, columns `<part>_fx_N`); `None` for a
/// structure of one part.
fn parts_figure(dir: &Path, warnings: &mut Vec<String>) -> Result<Option<Figure>, OutputError> {
    let parts_csv = dir.join("ice_force_parts.csv");
    if !(parts_csv.exists() || partial_path(&parts_csv).exists()) {
        return Ok(None);
    }
    let Input { table, path } = read_input(dir, "ice_force_parts.csv", warnings)?;
    let names: Vec<String> = table
        .columns
        .iter()
        .filter_map(|c| c.strip_suffix("_fx_N").map(str::to_string))
        .collect();
    if names.len() < 2 {
        return Ok(None);
    }
    let Input {
        table: force,
        path: force_path,
    } = read_input(dir, "ice_force.csv", warnings)?;
    let kn = 1e-3;
    let mut curves = vec![Curve {
        label: "Fx total".into(),
        color: RGBColor(20, 20, 20),
        points: series(
            &column(&force, "time_s", &force_path)?,
            &column(&force, "fx_N", &force_path)?,
            kn,
        ),
        markers: false,
    }];
    let t = column(&table, "time_s", &path)?;
    for (k, name) in names.iter().enumerate() {
        curves.push(Curve {
            label: format!("Fx {name}"),
            color: PART_COLORS[k % PART_COLORS.len()],
            points: series(&t, &column(&table, &format!("{name}_fx_N"), &path)?, kn),
            markers: false,
        });
    }
    Ok(Some(Figure {
        title: "Ice force Fx, total and per part".into(),
        x_label: "Time [s]".into(),
        y_label: "Force [kN]".into(),
        curves,
    }))
}

/// Colours of the parts' curves, cycling.
const PART_COLORS: [RGBColor; 6] = [
    RGBColor(220, 30, 30),
    RGBColor(30, 60, 220),
    RGBColor(20, 150, 40),
    RGBColor(230, 140, 0),
    RGBColor(140, 40, 170),
    RGBColor(0, 150, 160),
];

/// Displacement [mm] and acceleration [m/s²] of the structure, from `structure.csv`, with
/// the PNG name of each; one that is 0 throughout (the acceleration of a towed structure,
/// both of one on springs the ice never reached) is left out, and `warnings` says why.
fn structure_figures(
    dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<Vec<(Figure, &'static str)>, OutputError> {
    let Input { table, path } = read_input(dir, "structure.csv", warnings)?;
    let t = column(&table, "time_s", &path)?;
    let colors = [
        RGBColor(220, 30, 30),
        RGBColor(30, 60, 220),
        RGBColor(20, 150, 40),
    ];
    let curves = |names: [&'static str; 3],
                  labels: [&'static str; 3],
                  scale: f64|
     -> Result<Vec<Curve>, OutputError> {
        let mut out = Vec::new();
        for k in 0..3 {
            out.push(Curve {
                label: labels[k].into(),
                color: colors[k],
                points: series(&t, &column(&table, names[k], &path)?, scale),
                markers: false,
            });
        }
        Ok(out)
    };
    let figs = [
        (
            Figure {
                title: "Structure displacement".into(),
                x_label: "Time [s]".into(),
                y_label: "Displacement [mm]".into(),
                curves: curves(["ux_m", "uy_m", "uz_m"], ["ux", "uy", "uz"], 1e3)?,
            },
            "displacement",
            "structure_displacement.png",
        ),
        (
            Figure {
                title: "Structure acceleration".into(),
                x_label: "Time [s]".into(),
                y_label: "Acceleration [m/s²]".into(),
                curves: curves(["ax_m_s2", "ay_m_s2", "az_m_s2"], ["ax", "ay", "az"], 1.0)?,
            },
            "acceleration",
            "structure_acceleration.png",
        ),
    ];
    let mut out = Vec::with_capacity(figs.len());
    for (fig, what, name) in figs {
        let flat = fig
            .curves
            .iter()
            .flat_map(|c| &c.points)
            .all(|p| p.1 == 0.0);
        if flat {
            // A picture of three lines on zero says nothing the sentence does not.
            warnings.push(format!(
                "{}: the structure's {what} is 0 throughout (it moves at a constant speed \
                 or stays put): no plots/{name}",
                path.display()
            ));
        } else {
            out.push((fig, name));
        }
    }
    Ok(out)
}

/// Plots a results folder: reads `dir/ice_force.csv` (`time_s,fx_N,fy_N,fz_N,…`) and
/// `dir/bonds.csv` (`time_s,intact,broken,broken_tension,broken_shear[,broken_compression]`), writes
/// `dir/plots/ice_force.png` (Fx, Fy, Fz [kN] against time [s]) and
/// `dir/plots/broken_bonds.png` (broken bonds in total, by tension, by shear), and returns the
/// paths written. With a `structure.csv` (a compliant or towed structure) it also writes
/// `structure_displacement.png` and `structure_acceleration.png` (each unless 0 throughout:
/// a towed structure has no acceleration plot), and for a structure that
/// vibrates (on springs) `structure_spectrum.png`, `ice_force_spectrum.png` and the numbers
/// behind them in `spectrum.csv` ([`vibration_spectra`]).
///
/// A missing, empty, truncated or malformed input, or one without data rows or a needed
/// column, is an error naming that file; nothing is plotted then.
pub fn plot_results(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    plot_results_noting(dir).map(|p| p.written)
}

/// What [`plot_results_noting`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct Plotted {
    /// The PNG files written.
    pub written: Vec<PathBuf>,
    /// What the reader noticed, each a sentence naming the file: an unfinished run read
    /// from its `.partial` files, rows skipped for NaN or inf values (with their lines).
    pub warnings: Vec<String>,
}

/// [`plot_results`], also for an unfinished run: a missing input is read from its
/// `.partial` file (the run was interrupted), and rows holding NaN or inf are skipped; both
/// are reported in [`Plotted::warnings`].
pub fn plot_results_noting(dir: &Path) -> Result<Plotted, OutputError> {
    let (mut figs, mut warnings) = result_figures(dir)?;
    let spectra = vibration_spectra(dir, &mut warnings)?;
    if let Some(v) = &spectra {
        let [d, f] = v.figures();
        figs.push((d.noting_equal_curves(), "structure_spectrum.png"));
        figs.push((f.noting_equal_curves(), "ice_force_spectrum.png"));
    }
    // The spectra read the inputs the time histories read: say what a reader noticed once.
    let mut said = std::collections::HashSet::new();
    warnings.retain(|w| said.insert(w.clone()));
    let out_dir = dir.join("plots");
    fs::create_dir_all(&out_dir).map_err(|e| OutputError::io(&out_dir, e))?;
    let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    let mut written = Vec::with_capacity(figs.len());
    for (fig, name) in &figs {
        let path = out_dir.join(name);
        manifest::note_path(dir, &path).map_err(|e| OutputError::io(&path, e))?;
        draw_into(fig, &mut buf, &path)?;
        save_png(&buf, (WIDTH, HEIGHT), &path)?;
        written.push(path);
    }
    if let Some(v) = &spectra {
        let path = out_dir.join(SPECTRUM_CSV);
        manifest::note_path(dir, &path).map_err(|e| OutputError::io(&path, e))?;
        write_atomic(&path, v.csv().as_bytes()).map_err(|e| OutputError::io(&path, e))?;
        written.push(path);
    }
    Ok(Plotted { written, warnings })
}

/// The numbers behind `structure_spectrum.png` and `ice_force_spectrum.png`, in `plots/`.
pub const SPECTRUM_CSV: &str = "spectrum.csv";

/// The amplitude spectra of a vibrating structure's displacement and of the ice load on it,
/// from the first row with an ice load on (the approach is no part of the vibration).
#[derive(Debug, Clone, PartialEq)]
pub struct VibrationSpectra {
    /// ux, uy [m].
    pub displacement: [Spectrum; 2],
    /// Fx, Fy [N].
    pub load: [Spectrum; 2],
    /// The simulated time the spectra start at [s].
    pub from_s: f64,
}

impl VibrationSpectra {
    /// The displacement [mm] and load [kN] spectra up to 20 Hz (or the Nyquist frequency):
    /// ice-induced vibration lies at the structure's first modes, well below.
    fn figures(&self) -> [Figure; 2] {
        const SHOWN_HZ: f64 = 20.0;
        let curve = |label: &str, color, s: &Spectrum, scale: f64| Curve {
            label: label.into(),
            color,
            points: s
                .frequency_hz
                .iter()
                .zip(&s.amplitude)
                .filter(|(f, _)| **f <= SHOWN_HZ)
                .map(|(f, a)| (*f, a * scale))
                .collect(),
            markers: false,
        };
        let (red, blue) = (RGBColor(220, 30, 30), RGBColor(30, 60, 220));
        let from = format!("{:.2}", self.from_s);
        [
            Figure {
                title: format!("Structure displacement spectrum (from t = {from} s)"),
                x_label: "Frequency [Hz]".into(),
                y_label: "Amplitude [mm]".into(),
                curves: vec![
                    curve("ux", red, &self.displacement[0], 1e3),
                    curve("uy", blue, &self.displacement[1], 1e3),
                ],
            },
            Figure {
                title: format!("Ice load spectrum (from t = {from} s)"),
                x_label: "Frequency [Hz]".into(),
                y_label: "Amplitude [kN]".into(),
                curves: vec![
                    curve("Fx", red, &self.load[0], 1e-3),
                    curve("Fy", blue, &self.load[1], 1e-3),
                ],
            },
        ]
    }

    /// `frequency_Hz,ux_m,uy_m,fx_N,fy_N`: one row per frequency bin, amplitudes.
    fn csv(&self) -> String {
        let mut out = String::from("frequency_Hz,ux_m,uy_m,fx_N,fy_N\n");
        let bins = self.displacement[0].frequency_hz.len();
        for j in 0..bins {
            let cell = |s: &Spectrum| s.amplitude.get(j).copied().unwrap_or(f64::NAN);
            out.push_str(&format!(
                "{},{},{},{},{}\n",
                format_f64(self.displacement[0].frequency_hz[j]),
                format_f64(cell(&self.displacement[0])),
                format_f64(cell(&self.displacement[1])),
                format_f64(cell(&self.load[0])),
                format_f64(cell(&self.load[1])),
            ));
        }
        out
    }
}

/// The spectra of a results folder whose structure accelerates (it is on springs); `None`
/// for a fixed or towed structure (nothing vibrates), for a record with fewer than 16 rows in
/// contact, or one whose rows are not equally spaced (said in `warnings`).
pub fn vibration_spectra(
    dir: &Path,
    warnings: &mut Vec<String>,
) -> Result<Option<VibrationSpectra>, OutputError> {
    let structure = dir.join("structure.csv");
    if !(structure.exists() || partial_path(&structure).exists()) {
        return Ok(None);
    }
    let Input { table, path } = read_input(dir, "structure.csv", warnings)?;
    let accelerates = ["ax_m_s2", "ay_m_s2"]
        .iter()
        .filter_map(|c| table.column(c))
        .any(|a| a.iter().any(|v| *v != 0.0));
    if !accelerates {
        return Ok(None);
    }
    let Input {
        table: force,
        path: force_path,
    } = read_input(dir, "ice_force.csv", warnings)?;
    let ft = column(&force, "time_s", &force_path)?;
    let fx = column(&force, "fx_N", &force_path)?;
    let fy = column(&force, "fy_N", &force_path)?;
    let Some(first) = fx.iter().zip(&fy).position(|(x, y)| *x != 0.0 || *y != 0.0) else {
        return Ok(None);
    };
    let from_s = ft[first];
    let st = column(&table, "time_s", &path)?;
    let s0 = st.iter().position(|t| *t >= from_s).unwrap_or(st.len());
    const MIN_ROWS: usize = 16;
    let (n_s, n_f) = (st.len() - s0, ft.len() - first);
    if n_s < MIN_ROWS || n_f < MIN_ROWS {
        return Ok(None);
    }
    // The rows are a whole number of steps apart; a run's last row may close a shorter
    // interval (the duration is not a multiple of output_interval) and is left out.
    let mut spacing = |t: &[f64], p: &Path| -> Option<(f64, usize)> {
        let dt = t[1] - t[0];
        let even = |w: &[f64]| ((w[1] - w[0]) - dt).abs() <= 1e-6 * dt;
        let rows = 1 + t.windows(2).take_while(|w| even(w)).count();
        if rows + 1 < t.len() || dt.is_nan() || dt <= 0.0 {
            warnings.push(format!(
                "{}: the rows are not equally spaced in time: no spectrum",
                p.display()
            ));
            return None;
        }
        Some((dt, rows))
    };
    let (Some((dt_s, rows_s)), Some((dt_f, rows_f))) = (
        spacing(&st[s0..], &path),
        spacing(&ft[first..], &force_path),
    ) else {
        return Ok(None);
    };
    let ux = column(&table, "ux_m", &path)?;
    let uy = column(&table, "uy_m", &path)?;
    Ok(Some(VibrationSpectra {
        displacement: [
            amplitude_spectrum(&ux[s0..s0 + rows_s], dt_s),
            amplitude_spectrum(&uy[s0..s0 + rows_s], dt_s),
        ],
        load: [
            amplitude_spectrum(&fx[first..first + rows_f], dt_f),
            amplitude_spectrum(&fy[first..first + rows_f], dt_f),
        ],
        from_s,
    }))
}

#[cfg(test)]
mod tests {
    // Rule: plots are real PNGs with visible curves and text, and bad inputs are named in the error.
    use super::*;

    fn write_inputs(dir: &Path) {
        let mut force = String::from("time_s,fx_N,fy_N,fz_N,mx_Nm,my_Nm,mz_Nm\n");
        let mut bonds =
            String::from("time_s,intact,broken,broken_tension,broken_shear,broken_compression\n");
        for i in 0..200 {
            let t = f64::from(i) * 0.01;
            let fx = 2e5 * (t * 7.0).sin().abs() + 1e4 * t;
            force.push_str(&format!(
                "{t},{fx},{},{},0,0,0\n",
                -3e4 * t,
                5e3 * (t * 3.0).cos()
            ));
            let tension = i / 3;
            let shear = i / 5;
            let compression = i / 7;
            bonds.push_str(&format!(
                "{t},{},{},{tension},{shear},{compression}\n",
                1000 - tension - shear - compression,
                tension + shear + compression
            ));
        }
        fs::write(dir.join("ice_force.csv"), force).unwrap();
        fs::write(dir.join("bonds.csv"), bonds).unwrap();
    }

    /// Counts pixels for which `pred(r, g, b)` holds.
    fn count(buf: &[u8], pred: impl Fn(u8, u8, u8) -> bool) -> usize {
        buf.chunks_exact(3)
            .filter(|p| pred(p[0], p[1], p[2]))
            .count()
    }

    #[test]
    fn plots_are_png_with_curves_and_text() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        let written = plot_results(dir.path()).unwrap();
        assert_eq!(
            written,
            [
                dir.path().join("plots/ice_force.png"),
                dir.path().join("plots/broken_bonds.png")
            ]
        );
        for path in &written {
            let bytes = fs::read(path).unwrap();
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
            // IHDR is the first chunk: width and height as big-endian u32 after the chunk type.
            assert_eq!(&bytes[12..16], b"IHDR");
            assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), WIDTH);
            assert_eq!(
                u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
                HEIGHT
            );
            // A blank 1200×700 image compresses to well under 10 KB; curves and text do not.
            assert!(
                bytes.len() > 15_000,
                "{} is only {} bytes",
                path.display(),
                bytes.len()
            );
        }
        let leftovers: Vec<_> = fs::read_dir(dir.path().join("plots"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }

    /// `structure.csv` and `ice_force.csv` of a structure on springs vibrating at `f` Hz with
    /// 3 mm amplitude from t = 0.5 s (the load on from then), sampled every 5 ms for 8 s, the
    /// last row closing a shorter interval; `towed`: a constant speed and no acceleration.
    fn write_vibration(dir: &Path, f: f64, towed: bool) {
        let mut force = String::from("time_s,fx_N,fy_N,fz_N\n");
        let mut st =
            String::from("time_s,ux_m,uy_m,uz_m,vx_m_s,vy_m_s,vz_m_s,ax_m_s2,ay_m_s2,az_m_s2\n");
        let w = 2.0 * std::f64::consts::PI * f;
        let mut times: Vec<f64> = (1..=1600).map(|i| f64::from(i) * 0.005).collect();
        times.push(8.002);
        for t in times {
            let on = t >= 0.5;
            let (u, v, a) = if towed {
                (0.1 * t, 0.1, 0.0)
            } else if on {
                let s = t - 0.5;
                (
                    0.003 * (w * s).sin(),
                    0.003 * w * (w * s).cos(),
                    -0.003 * w * w * (w * s).sin(),
                )
            } else {
                (0.0, 0.0, 0.0)
            };
            let fx = if on {
                1e5 + 4e4 * (w * (t - 0.5)).sin()
            } else {
                0.0
            };
            force.push_str(&format!("{t},{fx},0,0\n"));
            st.push_str(&format!("{t},{u},0,0,{v},0,0,{a},0,0\n"));
        }
        fs::write(dir.join("ice_force.csv"), force).unwrap();
        fs::write(dir.join("structure.csv"), st).unwrap();
    }

    #[test]
    fn an_unfinished_vibration_run_is_noted_once_per_file() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        write_vibration(dir.path(), 2.0, false);
        for name in ["ice_force.csv", "structure.csv"] {
            let path = dir.path().join(name);
            fs::rename(&path, partial_path(&path)).unwrap();
        }
        let plotted = plot_results_noting(dir.path()).unwrap();
        for name in ["ice_force.csv", "structure.csv"] {
            let notes = plotted
                .warnings
                .iter()
                .filter(|w| w.contains(&format!("(no {name})")))
                .count();
            assert_eq!(notes, 1, "{name}: {:?}", plotted.warnings);
        }
        assert!(plotted
            .written
            .contains(&dir.path().join("plots").join(SPECTRUM_CSV)));
    }

    #[test]
    fn a_vibrating_structure_gets_its_spectra_and_a_towed_one_none() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        write_vibration(dir.path(), 2.0, false);
        let mut warnings = Vec::new();
        let v = vibration_spectra(dir.path(), &mut warnings)
            .unwrap()
            .unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        assert!((v.from_s - 0.5).abs() < 1e-9, "{}", v.from_s);
        // 7.5 s of record in contact: bins 1/7.5 Hz apart; the peak on the bin nearest 2 Hz
        // (2.0 Hz is bin 15), amplitudes within the Hann window's scalloping (< 15 %).
        let (f, a) = v.displacement[0].dominant(0.3).unwrap();
        assert!((f - 2.0).abs() < 0.07, "f_u = {f}");
        assert!((a - 0.003).abs() < 0.15 * 0.003, "A_u = {a}");
        let (f, a) = v.load[0].dominant(0.3).unwrap();
        assert!(
            (f - 2.0).abs() < 0.07 && (a - 4e4).abs() < 0.15 * 4e4,
            "{f} {a}"
        );
        assert_eq!(v.displacement[1].dominant(0.0), None);

        let written = plot_results(dir.path()).unwrap();
        for name in [
            "structure_spectrum.png",
            "ice_force_spectrum.png",
            SPECTRUM_CSV,
        ] {
            assert!(
                written.contains(&dir.path().join("plots").join(name)),
                "{name} not in {written:?}"
            );
        }
        let csv = fs::read_to_string(dir.path().join("plots").join(SPECTRUM_CSV)).unwrap();
        assert!(
            csv.starts_with("frequency_Hz,ux_m,uy_m,fx_N,fy_N\n"),
            "{csv}"
        );
        assert_eq!(
            csv.lines().count(),
            1 + v.displacement[0].frequency_hz.len()
        );

        let towed = tempfile::tempdir().unwrap();
        write_inputs(towed.path());
        write_vibration(towed.path(), 2.0, true);
        assert_eq!(
            vibration_spectra(towed.path(), &mut Vec::new()).unwrap(),
            None
        );
        let written = plot_results(towed.path()).unwrap();
        assert!(
            !written
                .iter()
                .any(|p| p.ends_with("structure_spectrum.png")),
            "{written:?}"
        );
    }

    #[test]
    fn rendered_figure_shows_each_curve_and_the_title() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        let [force, _] = figures(dir.path(), &mut Vec::new()).unwrap();
        let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        render(&force, &mut buf).unwrap();
        let red = count(&buf, |r, g, b| r > 180 && g < 90 && b < 90);
        let blue = count(&buf, |r, g, b| b > 180 && r < 90 && g < 120);
        let green = count(&buf, |r, g, b| g > 110 && r < 80 && b < 90);
        assert!(
            red > 500 && blue > 500 && green > 500,
            "red {red}, blue {blue}, green {green}"
        );
        // The title is dark text in the top band; without a working font there would be none.
        let top = &buf[..(WIDTH * 60 * 3) as usize];
        let dark = count(top, |r, g, b| r < 100 && g < 100 && b < 100);
        assert!(dark > 200, "only {dark} dark pixels in the title band");
        let white = count(&buf, |r, g, b| r == 255 && g == 255 && b == 255);
        assert!(
            white > (WIDTH * HEIGHT / 2) as usize,
            "background should be mostly white"
        );
    }

    #[test]
    fn constant_and_single_sample_series_get_an_axis() {
        assert_eq!(padded_range([3.0].into_iter(), 0.05), (2.0, 4.0));
        assert_eq!(padded_range([f64::NAN].into_iter(), 0.05), (0.0, 1.0));
        let (lo, hi) = padded_range([0.0, 10.0, f64::INFINITY].into_iter(), 0.1);
        assert_eq!((lo, hi), (-1.0, 11.0));
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        // Rows with NaN or inf are skipped (and reported); the finite extremes are drawn.
        let force = "time_s,fx_N,fy_N,fz_N\n0,1e308,-1.7e308,NaN\n1e-300,-1e308,inf,0\n\
                     2e-300,1e308,-1.7e308,5e-324\n3e-300,-1e308,1.7e308,0\n";
        fs::write(dir.path().join("ice_force.csv"), force).unwrap();
        let bonds = "time_s,intact,broken,broken_tension,broken_shear\n\
                     -1.7e308,0,1.7e308,-1.7e308,0\n1.7e308,0,0,5e-324,-0\n";
        fs::write(dir.path().join("bonds.csv"), bonds).unwrap();
        // A diverged run may hold anything; plotting it must end in a picture or an error.
        let result = plot_results(dir.path());
        assert!(result.is_ok(), "{result:?}");
        // Nothing finite left: an error that says why, not an empty plot.
        let force = "time_s,fx_N,fy_N,fz_N\n0,1e308,-1.7e308,NaN\n1e-300,-1e308,inf,0\n";
        fs::write(dir.path().join("ice_force.csv"), force).unwrap();
        let e = plot_results(dir.path()).unwrap_err().to_string();
        assert!(
            e.ends_with("ice_force.csv: no data rows to plot (2 rows skipped for NaN or inf)"),
            "{e}"
        );
    }

    #[test]
    fn extreme_ranges_render() {
        let cases: [&[f64]; 6] = [
            &[-f64::MAX, f64::MAX],
            &[0.0, 5e-324],
            &[1e300, 1e300 * (1.0 + 1e-15)],
            &[f64::MAX, f64::MAX],
            &[-1e-310, 1e-310],
            &[f64::NAN, f64::INFINITY],
        ];
        let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        for xs in cases {
            for ys in cases {
                let points = xs.iter().copied().zip(ys.iter().copied()).collect();
                let fig = Figure {
                    title: "t".into(),
                    x_label: "x".into(),
                    y_label: "y".into(),
                    curves: vec![Curve {
                        label: "c".into(),
                        color: RED,
                        points,
                        markers: false,
                    }],
                };
                assert!(render(&fig, &mut buf).is_ok(), "x {xs:?} y {ys:?}");
            }
        }
    }

    #[test]
    fn chart_with_lines_and_markers_is_a_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("chart.png");
        let line: Vec<_> = (0..50)
            .map(|i| (f64::from(i), f64::from(i).sqrt()))
            .collect();
        let dots: Vec<_> = (0..10).map(|i| (f64::from(5 * i), f64::from(i))).collect();
        let chart = Chart {
            title: "σ against h/d".into(),
            x_label: "h/d [-]".into(),
            y_label: "σ [MPa]".into(),
            series: vec![
                Series::line("reference", line),
                Series::markers("DEM", dots),
            ],
        };
        write_chart(&chart, &path).unwrap();
        let bytes = fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert!(bytes.len() > 15_000, "{} bytes", bytes.len());
        assert!(!dir.path().join("chart.tmp.png").exists());
    }

    fn expect_error(prepare: impl FnOnce(&Path), needles: &[&str]) {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        prepare(dir.path());
        let err = plot_results(dir.path()).unwrap_err().to_string();
        for n in needles {
            assert!(err.contains(n), "`{err}` lacks `{n}`");
        }
        assert!(
            !dir.path().join("plots/ice_force.png").exists(),
            "nothing is plotted from a bad folder"
        );
    }

    #[test]
    fn non_finite_rows_are_skipped_with_their_lines() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        let path = dir.path().join("ice_force.csv");
        let mut lines: Vec<String> = fs::read_to_string(&path)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        // Data rows on lines 3, 10, 11, 12, 13, 14 and 15 (the header is line 1).
        for line in [3, 10, 11, 12, 13, 14, 15] {
            lines[line - 1] = format!("{},NaN,inf,0,0,0,0", line);
        }
        fs::write(&path, lines.join("\n") + "\n").unwrap();
        let p = plot_results_noting(dir.path()).unwrap();
        assert_eq!(p.written.len(), 2);
        assert_eq!(
            p.warnings,
            [format!(
                "{}: skipped 7 rows holding NaN or inf (lines 3, 10, 11, 12, 13, …)",
                path.display()
            )]
        );
    }

    #[test]
    fn an_interrupted_run_is_plotted_from_its_partial_files() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        let d = dir.path();
        fs::rename(d.join("bonds.csv"), d.join("bonds.csv.partial")).unwrap();
        let force = fs::read_to_string(d.join("ice_force.csv")).unwrap();
        fs::remove_file(d.join("ice_force.csv")).unwrap();
        // Cut mid-row, as a killed writer leaves it: 200 rows, the last one unfinished.
        let cut = &force[..force.len() - 5];
        fs::write(d.join("ice_force.csv.partial"), cut).unwrap();
        let p = plot_results_noting(d).unwrap();
        assert_eq!(p.written.len(), 2);
        let w = p.warnings.join("\n");
        assert!(
            w.contains("the run is unfinished (no ice_force.csv)"),
            "{w}"
        );
        assert!(w.contains("the run is unfinished (no bonds.csv)"), "{w}");
        assert!(
            w.contains("ice_force.csv.partial:201: skipped the unfinished last line"),
            "{w}"
        );
        // Neither a final nor a partial file: the error names the final one.
        fs::remove_file(d.join("bonds.csv.partial")).unwrap();
        let e = plot_results_noting(d).unwrap_err().to_string();
        assert!(e.contains("bonds.csv"), "{e}");
    }

    #[test]
    fn bad_inputs_are_named() {
        expect_error(
            |d| fs::remove_file(d.join("bonds.csv")).unwrap(),
            &["bonds.csv"],
        );
        expect_error(
            |d| fs::write(d.join("ice_force.csv"), "").unwrap(),
            &["ice_force.csv", "empty file"],
        );
        expect_error(
            |d| {
                fs::write(
                    d.join("ice_force.csv"),
                    "time_s,fx_N,fy_N,fz_N\n0,1,2,3\n0.1,4",
                )
                .unwrap()
            },
            &["ice_force.csv:3", "truncated"],
        );
        expect_error(
            |d| {
                fs::write(
                    d.join("bonds.csv"),
                    "time_s,intact,broken,broken_tension,broken_shear\n",
                )
                .unwrap()
            },
            &["bonds.csv", "no data rows"],
        );
        expect_error(
            |d| fs::write(d.join("ice_force.csv"), "time_s,fx_N,fy_N\n0,1,2\n").unwrap(),
            &["ice_force.csv", "no column `fz_N`"],
        );
    }

    /// The tick labels of `fig`'s axes as drawn: (x labels, y labels).
    fn tick_labels(fig: &Figure) -> (Vec<String>, Vec<String>) {
        let a = Axes::of(fig);
        let labels = |(lo, hi): (f64, f64), ticks: usize, step: f64| {
            RangedCoordf64::from(lo..hi)
                .key_points(ticks)
                .into_iter()
                .map(|v| tick_label(v, step))
                .collect::<Vec<_>>()
        };
        (
            labels(a.x, MAX_TICKS, a.x_step),
            labels(a.y, a.y_ticks, a.y_step),
        )
    }

    fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Curve {
        Curve {
            label: label.into(),
            color,
            points,
            markers: false,
        }
    }

    fn figure(curves: Vec<Curve>) -> Figure {
        Figure {
            title: "t".into(),
            x_label: "Time [s]".into(),
            y_label: "y".into(),
            curves,
        }
    }

    #[test]
    fn tick_labels_follow_the_step_and_counts_get_whole_ticks() {
        // Broken bonds 0, 1, 2 over 3 s: ticks at 0, 1, 2 only (not 0.0, 0.2 … 2.0).
        let bonds: Vec<_> = (0..=30)
            .map(|i| (f64::from(i) * 0.1, f64::from(i / 11)))
            .collect();
        let (x, y) = tick_labels(&figure(vec![line("total", RED, bonds)]));
        assert_eq!(y, ["0", "1", "2"]);
        assert_eq!(x, ["0.0", "0.5", "1.0", "1.5", "2.0", "2.5", "3.0"]);
        // A force of 0 … 500 kN: ticks 50 apart, labelled "150", not "150.0".
        let force: Vec<_> = (0..=100)
            .map(|i| (f64::from(i), 5.0 * f64::from(i) + 0.25))
            .collect();
        let (_, y) = tick_labels(&figure(vec![line("Fx", RED, force)]));
        assert!(y.contains(&"150".to_string()), "{y:?}");
        assert!(y.iter().all(|l| !l.contains('.')), "{y:?}");
        // 0 … 600 broken bonds: "600".
        let many: Vec<_> = (0..=600).map(|i| (f64::from(i), f64::from(i))).collect();
        let (x, y) = tick_labels(&figure(vec![line("total", RED, many)]));
        assert!(y.contains(&"600".to_string()), "{y:?}");
        assert!(x.iter().chain(&y).all(|l| !l.contains('.')), "{x:?} {y:?}");
    }

    /// ice_force_parts.csv of a hull and three legs: leg2 carries what leg1 does, leg3 what
    /// the hull does.
    fn write_equal_parts(dir: &Path) {
        let mut parts = String::from("time_s");
        for n in ["hull", "leg1", "leg2", "leg3"] {
            parts.push_str(&format!(",{n}_fx_N,{n}_fy_N,{n}_fz_N"));
        }
        parts.push('\n');
        let table = read_csv(&dir.join("ice_force.csv")).unwrap();
        for row in &table.rows {
            let (t, fx) = (row[0], row[1]);
            let (hull, leg) = (0.3 * fx, 0.2 * fx);
            parts.push_str(&format!("{t},{hull},0,0,{leg},0,0,{leg},0,0,{hull},0,0\n"));
        }
        fs::write(dir.join("ice_force_parts.csv"), parts).unwrap();
    }

    #[test]
    fn equal_curves_both_show_and_the_legend_says_so() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        write_equal_parts(dir.path());
        let (figs, _) = result_figures(dir.path()).unwrap();
        let (parts, _) = figs
            .iter()
            .find(|(_, n)| *n == "ice_force_parts.png")
            .unwrap();
        let labels: Vec<&str> = parts.curves.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "Fx total",
                "Fx hull",
                "Fx leg1",
                "Fx leg2 (= Fx leg1)",
                "Fx leg3 (= Fx hull)"
            ]
        );
        // The curve drawn first of an equal pair is the wider one, a border around the other.
        let y = Axes::of(parts).y;
        let widths = stroke_widths(parts, y.1 - y.0);
        assert_eq!(
            widths,
            [
                STROKE,
                STROKE + LAYER_WIDTH,
                STROKE + LAYER_WIDTH,
                STROKE,
                STROKE
            ]
        );
        // Every series' colour is on the picture, not only in the legend (a 24 px sample).
        let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        render(parts, &mut buf).unwrap();
        for c in &parts.curves {
            let RGBColor(r0, g0, b0) = c.color;
            let near = |a: u8, b: u8| a.abs_diff(b) <= 12;
            let n = count(&buf, |r, g, b| near(r, r0) && near(g, g0) && near(b, b0));
            assert!(n > 1500, "{}: {n} pixels of its colour", c.label);
        }
        // Bonds: no mode equals another here, so no label says so.
        let (bonds, _) = &figs[1];
        assert!(bonds.curves.iter().all(|c| !c.label.contains("(=")));
    }

    #[test]
    fn a_towed_structure_writes_no_flat_acceleration_plot() {
        let dir = tempfile::tempdir().unwrap();
        write_inputs(dir.path());
        write_vibration(dir.path(), 2.0, true);
        let p = plot_results_noting(dir.path()).unwrap();
        let plots = dir.path().join("plots");
        assert!(p
            .written
            .contains(&plots.join("structure_displacement.png")));
        assert!(!p
            .written
            .contains(&plots.join("structure_acceleration.png")));
        assert!(!plots.join("structure_acceleration.png").exists());
        let said: Vec<_> = p
            .warnings
            .iter()
            .filter(|w| w.contains("acceleration is 0 throughout"))
            .collect();
        assert_eq!(said.len(), 1, "{:?}", p.warnings);
        assert!(
            said[0].ends_with("no plots/structure_acceleration.png"),
            "{}",
            said[0]
        );
        // One on springs keeps both.
        let springs = tempfile::tempdir().unwrap();
        write_inputs(springs.path());
        write_vibration(springs.path(), 2.0, false);
        let p = plot_results_noting(springs.path()).unwrap();
        assert!(p
            .written
            .contains(&springs.path().join("plots/structure_acceleration.png")));
    }
}
