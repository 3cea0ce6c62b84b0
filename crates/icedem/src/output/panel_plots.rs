//! PNG plots of the local panel pressures (SPEC §1.2, §3): a heat map of each panel's peak
//! pressure and the pressure–area curve.
//!
//! Like [`super::plots`], each figure is rendered into memory with the embedded font and then
//! written atomically; the plotting library is called behind `catch_unwind`, so odd values end
//! in a picture or an error, never a panic.

use std::fs;
use std::path::{Path, PathBuf};

use plotters::backend::RGBPixel;
use plotters::prelude::*;

use super::number::tick_label;
use super::plots::{ensure_font, save_png, tick_step, HEIGHT, MAX_TICKS, WIDTH};
use super::OutputError;

/// Pa → MPa.
const MPA: f64 = 1e-6;

/// Colour of a cell without a finite value.
const NO_DATA: RGBColor = RGBColor(200, 200, 200);

/// Stops of the colour map, low to high (viridis-like: dark blue → green → yellow).
const STOPS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// The colour of `t` ∈ [0, 1] on the map (clamped; NaN gives the low end).
fn colormap(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The span of the finite `values`, widened when (nearly) constant; (0, 1) without any: the
/// time-history plots' range without padding.
fn value_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    super::plots::padded_range(values, 0.0)
}

/// A logarithmic axis range [lo, hi] (both > 0) around the positive `values`, padded by a
/// factor 1.5 and kept within 10^±100; (0.1, 10) without any.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    const LO: f64 = 1e-100;
    const HI: f64 = 1e100;
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.1, 10.0);
    }
    (
        (lo / 1.5).clamp(LO, HI / 10.0),
        (hi * 1.5).clamp(LO * 10.0, HI),
    )
}

/// The label of the logarithmic axis position `v`: 10^v to 3 significant digits.
fn power_label(v: f64) -> String {
    let x = 10f64.powf(v);
    if !(1e-3..1e4).contains(&x) {
        format!("{x:.2e}")
    } else {
        let digits = (2 - x.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    }
}

/// The heat map's input: rows × columns per leg, legs side by side.
struct HeatMap<'a> {
    names: &'a [String],
    rows: usize,
    columns: usize,
    legs: usize,
    /// Peak pressure of each panel [Pa], in panel order `(leg·rows + row)·columns + column`.
    values: &'a [f64],
}

impl HeatMap<'_> {
    /// x of (leg, column) on the map: legs are separated by one empty column.
    fn x(&self, leg: usize, column: usize) -> f64 {
        (leg * (self.columns + 1) + column) as f64
    }

    /// (leg, column) at the map's x, if a column is there.
    fn column_at(&self, x: f64) -> Option<(usize, usize)> {
        if x.is_nan() || x < 0.0 || self.columns == 0 {
            return None;
        }
        let i = x.round() as usize;
        let (leg, column) = (i / (self.columns + 1), i % (self.columns + 1));
        (leg < self.legs && column < self.columns).then_some((leg, column))
    }

    /// Peak pressure of (leg, row, column) [MPa], if finite.
    fn value(&self, leg: usize, row: usize, column: usize) -> Option<f64> {
        let i = (leg * self.rows + row) * self.columns + column;
        self.values
            .get(i)
            .map(|p| p * MPA)
            .filter(|p| p.is_finite())
    }

    /// The finite values [MPa] of the cells on the map.
    fn finite_values(&self) -> impl Iterator<Item = f64> + '_ {
        let cells = self.rows * self.columns * self.legs;
        self.values[..cells.min(self.values.len())]
            .iter()
            .map(|p| p * MPA)
            .filter(|p| p.is_finite())
    }
}

/// Draws the heat map of peak panel pressures into an RGB buffer of `WIDTH × HEIGHT`.
fn render_heat_map(map: &HeatMap, buf: &mut [u8]) -> Result<(), String> {
    if !ensure_font() {
        return Err("the embedded font could not be loaded".into());
    }
    let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(buf, (WIDTH, HEIGHT))
        .map_err(|e| e.to_string())?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (lo, hi) = value_range(map.finite_values());

    let title = heat_map_title(map);
    let (left, right) = root.split_horizontally(WIDTH - 170);

    let x_max = if map.legs == 0 {
        0.0
    } else {
        map.x(map.legs - 1, map.columns.saturating_sub(1))
    };
    let y_max = map.rows.saturating_sub(1) as f64;
    let mut chart = ChartBuilder::on(&left)
        .caption(&title, ("sans-serif", 30))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5..x_max + 0.5, -0.5..y_max + 0.5)
        .map_err(|e| e.to_string())?;
    let angle = if map.columns == 0 {
        0.0
    } else {
        360.0 / map.columns as f64
    };
    let x_labels = |x: &f64| match map.column_at(*x) {
        Some((_, c)) if (x - x.round()).abs() < 1e-6 => {
            format!("{c} ({:.0}°)", (c as f64 + 0.5) * angle)
        }
        _ => String::new(),
    };
    let y_labels = |y: &f64| {
        if (y - y.round()).abs() < 1e-6 && *y >= 0.0 {
            format!("{}", y.round() as i64)
        } else {
            String::new()
        }
    };
    let total_columns = (x_max + 1.0) as usize;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(total_columns.clamp(2, 16))
        .y_labels(map.rows.clamp(2, 20))
        .x_label_formatter(&x_labels)
        .y_label_formatter(&y_labels)
        .x_desc("column (angle)")
        .y_desc("row (elevation)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 22))
        .draw()
        .map_err(|e| e.to_string())?;
    let mut cells = Vec::with_capacity(map.rows * map.columns * map.legs);
    for leg in 0..map.legs {
        for row in 0..map.rows {
            for column in 0..map.columns {
                let colour = match map.value(leg, row, column) {
                    Some(p) => colormap((p - lo) / (hi - lo)),
                    None => NO_DATA,
                };
                let (x, y) = (map.x(leg, column), row as f64);
                cells.push(Rectangle::new(
                    [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)],
                    colour.filled(),
                ));
            }
        }
    }
    chart.draw_series(cells).map_err(|e| e.to_string())?;

    draw_colour_bar(&right, lo, hi)?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// The heat map's title, naming the hottest panel and its peak pressure [MPa].
fn heat_map_title(map: &HeatMap) -> String {
    let cells = map.rows * map.columns * map.legs;
    let hottest = map.values[..cells.min(map.values.len())]
        .iter()
        .enumerate()
        .filter(|(_, p)| p.is_finite())
        .fold(None, |best: Option<(usize, f64)>, (i, &p)| match best {
            Some((_, b)) if b >= p => best,
            _ => Some((i, p)),
        });
    match hottest {
        Some((i, p)) => {
            let name = map
                .names
                .get(i)
                .map_or(String::new(), |n| format!(" at {n}"));
            format!("Peak panel pressure (max {:.3} MPa{name})", p * MPA)
        }
        None => "Peak panel pressure (no data)".to_string(),
    }
}

/// Draws the colour bar of the heat map, `lo..hi` [MPa], into `area`.
fn draw_colour_bar(
    area: &DrawingArea<BitMapBackend<'_, RGBPixel>, plotters::coord::Shift>,
    lo: f64,
    hi: f64,
) -> Result<(), String> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(70)
        .margin_bottom(80)
        .margin_right(20)
        .y_label_area_size(90)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| e.to_string())?;
    // Labels to the decimals of the step ("2", "2.5"), as on the time-history plots.
    let bar_step = tick_step(lo, hi, MAX_TICKS);
    let bar_format = |v: &f64| tick_label(*v, bar_step);
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(MAX_TICKS)
        .y_label_formatter(&bar_format)
        .y_desc("peak pressure [MPa]")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| e.to_string())?;
    const STEPS: usize = 100;
    bar.draw_series((0..STEPS).map(|i| {
        let (t0, t1) = (i as f64 / STEPS as f64, (i + 1) as f64 / STEPS as f64);
        Rectangle::new(
            [(0.0, lo + (hi - lo) * t0), (1.0, lo + (hi - lo) * t1)],
            colormap((t0 + t1) / 2.0).filled(),
        )
    }))
    .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws the log–log pressure–area curve (points [m², Pa]) into an RGB buffer.
fn render_curve(curve: &[(f64, f64)], buf: &mut [u8]) -> Result<(), String> {
    if !ensure_font() {
        return Err("the embedded font could not be loaded".into());
    }
    let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(buf, (WIDTH, HEIGHT))
        .map_err(|e| e.to_string())?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (x0, x1) = log_range(curve.iter().map(|p| p.0));
    let (y0, y1) = log_range(curve.iter().map(|p| p.1 * MPA));
    // Only points on both logarithmic axes are drawn (positive, finite, within the ranges).
    let points: Vec<(f64, f64)> = curve
        .iter()
        .map(|&(a, p)| (a, p * MPA))
        .filter(|&(a, p)| a >= x0 && a <= x1 && p >= y0 && p <= y1)
        .collect();
    let title = if points.is_empty() {
        "Pressure–area curve (no data)"
    } else {
        "Pressure–area curve"
    };
    // Plotted as log₁₀ values on linear axes, labelled with the values themselves: plotters'
    // own logarithmic axes leave decades below 1 unlabelled.
    let logs: Vec<(f64, f64)> = points
        .iter()
        .map(|&(a, p)| (a.log10(), p.log10()))
        .collect();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 32))
        .margin(20)
        .x_label_area_size(60)
        .y_label_area_size(90)
        .build_cartesian_2d(x0.log10()..x1.log10(), y0.log10()..y1.log10())
        .map_err(|e| e.to_string())?;
    let label = |v: &f64| power_label(*v);
    chart
        .configure_mesh()
        .x_labels(10)
        .y_labels(10)
        .x_label_formatter(&label)
        .y_label_formatter(&label)
        .x_desc("area [m²] (log scale)")
        .y_desc("peak pressure [MPa] (log scale)")
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 22))
        .draw()
        .map_err(|e| e.to_string())?;
    let colour = RGBColor(220, 30, 30);
    chart
        .draw_series(LineSeries::new(
            logs.iter().copied(),
            colour.stroke_width(2),
        ))
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(logs.iter().map(|&p| Circle::new(p, 6, colour.filled())))
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Runs a renderer behind `catch_unwind`: plotters is third-party code fed with numbers from a
/// run, and a panic there is reported as a plot error for `path`.
fn render_safely(
    path: &Path,
    buf: &mut [u8],
    draw: impl FnOnce(&mut [u8]) -> Result<(), String>,
) -> Result<(), OutputError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| draw(buf)))
        .unwrap_or_else(|_| Err("the plotting library failed on these values".into()))
        .map_err(|message| OutputError::Plot {
            path: path.to_path_buf(),
            message,
        })
}

/// Plots the local panel pressures into `dir/plots/`, returning the paths written:
///
/// - `panel_peak_pressure.png`: a heat map of `peak_pressure` [Pa] (one value per panel, in
///   panel order `(leg·rows + row)·columns_per_leg + column`, as `PanelLayout` numbers them),
///   rows (elevation) up, columns (angle) across, the legs side by side, with a colour bar in
///   MPa; the title names the hottest panel by its entry in `layout_names` (the CSV column
///   names in the same order). Missing or non-finite values are drawn grey.
/// - `pressure_area.png`: the pressure–area curve `curve` ((area [m²], peak pressure [Pa])
///   pairs, e.g. from `pressure_area_curve`) on log–log axes [m², MPa], points and line;
///   pairs that are not positive and finite are left out.
///
/// Empty data gives empty (but valid) plots. Both figures are rendered before either is
/// written.
pub fn plot_panels(
    dir: &Path,
    layout_names: &[String],
    rows: usize,
    columns_per_leg: usize,
    legs: usize,
    peak_pressure: &[f64],
    curve: &[(f64, f64)],
) -> Result<Vec<PathBuf>, OutputError> {
    let out_dir = dir.join("plots");
    let map_path = out_dir.join("panel_peak_pressure.png");
    let curve_path = out_dir.join("pressure_area.png");
    // Guard memory and drawing time: more cells than a 1200 px picture can show is an error.
    const MAX_CELLS: usize = 1_000_000;
    let cells = rows
        .checked_mul(columns_per_leg)
        .and_then(|c| c.checked_mul(legs))
        .filter(|&c| c <= MAX_CELLS);
    if cells.is_none() {
        return Err(OutputError::Plot {
            path: map_path,
            message: format!(
                "{rows} rows × {columns_per_leg} columns × {legs} legs is more than {MAX_CELLS} panels to draw"
            ),
        });
    }
    let map = HeatMap {
        names: layout_names,
        rows,
        columns: columns_per_leg,
        legs,
        values: peak_pressure,
    };
    let size = (WIDTH * HEIGHT * 3) as usize;
    let mut map_buf = vec![0u8; size];
    let mut curve_buf = vec![0u8; size];
    render_safely(&map_path, &mut map_buf, |b| render_heat_map(&map, b))?;
    render_safely(&curve_path, &mut curve_buf, |b| render_curve(curve, b))?;
    fs::create_dir_all(&out_dir).map_err(|e| OutputError::io(&out_dir, e))?;
    for p in [&map_path, &curve_path] {
        super::manifest::note_path(dir, p).map_err(|e| OutputError::io(p, e))?;
    }
    save_png(&map_buf, (WIDTH, HEIGHT), &map_path)?;
    save_png(&curve_buf, (WIDTH, HEIGHT), &curve_path)?;
    Ok(vec![map_path, curve_path])
}

#[cfg(test)]
mod tests {
    // Rule: panel plots are real PNGs of the plot size showing the data, and empty, NaN or extreme data end in a picture, never a panic.
    use super::*;

    fn names(rows: usize, columns: usize, legs: usize) -> Vec<String> {
        let mut v = Vec::new();
        for l in 0..legs {
            for r in 0..rows {
                for c in 0..columns {
                    v.push(format!("p_l{l}_r{r}_c{c}_Pa"));
                }
            }
        }
        v
    }

    /// Synthetic peaks [Pa]: highest on row 1, column 2 of each leg, up to 4 MPa.
    fn peaks(rows: usize, columns: usize, legs: usize) -> Vec<f64> {
        let mut v = Vec::new();
        for l in 0..legs {
            for r in 0..rows {
                for c in 0..columns {
                    let d = (r as f64 - 1.0).powi(2) + (c as f64 - 2.0).powi(2);
                    v.push(4e6 / (1.0 + d) / (1.0 + l as f64));
                }
            }
        }
        v
    }

    /// A synthetic curve p = 3 MPa · A^−0.5 for A = 0.5 … 64 m².
    fn curve() -> Vec<(f64, f64)> {
        (0..8)
            .map(|k| {
                let a = 0.5 * 2f64.powi(k);
                (a, 3e6 / a.sqrt())
            })
            .collect()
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

    fn count(buf: &[u8], pred: impl Fn(u8, u8, u8) -> bool) -> usize {
        buf.chunks_exact(3)
            .filter(|p| pred(p[0], p[1], p[2]))
            .count()
    }

    #[test]
    fn synthetic_panels_plot_as_pngs() {
        let dir = tempfile::tempdir().unwrap();
        let (rows, columns, legs) = (4, 8, 2);
        let written = plot_panels(
            dir.path(),
            &names(rows, columns, legs),
            rows,
            columns,
            legs,
            &peaks(rows, columns, legs),
            &curve(),
        )
        .unwrap();
        assert_eq!(
            written,
            [
                dir.path().join("plots/panel_peak_pressure.png"),
                dir.path().join("plots/pressure_area.png")
            ]
        );
        for path in &written {
            assert_png(path);
            let len = fs::metadata(path).unwrap().len();
            // A blank picture compresses to well under 10 KB; cells, curves and text do not.
            assert!(len > 15_000, "{} is only {len} bytes", path.display());
        }
        let leftovers: Vec<_> = fs::read_dir(dir.path().join("plots"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }

    #[test]
    fn heat_map_shows_the_colour_scale_and_the_title() {
        let (rows, columns, legs) = (4, 8, 2);
        let n = names(rows, columns, legs);
        let v = peaks(rows, columns, legs);
        let map = HeatMap {
            names: &n,
            rows,
            columns,
            legs,
            values: &v,
        };
        let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        render_heat_map(&map, &mut buf).unwrap();
        // The hottest cell (and the top of the bar) is yellow, the coolest dark purple.
        let (r, g, b) = STOPS[4];
        let hot = count(&buf, |x, y, z| x == r && y == g && z == b);
        let cold = count(&buf, |x, y, z| {
            x.abs_diff(STOPS[0].0) < 20
                && y.abs_diff(STOPS[0].1) < 20
                && z.abs_diff(STOPS[0].2) < 20
        });
        assert!(hot > 1000 && cold > 1000, "hot {hot}, cold {cold}");
        let top = &buf[..(WIDTH * 60 * 3) as usize];
        let dark = count(top, |r, g, b| r < 100 && g < 100 && b < 100);
        assert!(dark > 200, "only {dark} dark pixels in the title band");
        assert_eq!(colormap(0.0), RGBColor(68, 1, 84));
        assert_eq!(colormap(1.0), RGBColor(253, 231, 37));
        assert_eq!(colormap(f64::NAN), colormap(0.0));
    }

    #[test]
    fn pressure_area_curve_is_drawn_in_red() {
        let mut buf = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
        render_curve(&curve(), &mut buf).unwrap();
        let red = count(&buf, |r, g, b| r > 180 && g < 90 && b < 90);
        assert!(red > 2000, "red {red}");
    }

    #[test]
    fn empty_and_nan_data_do_not_panic() {
        let nan_curve = [(f64::NAN, 1e6), (1.0, f64::NAN), (-1.0, 1e6), (0.0, 0.0)];
        type Case = (usize, usize, usize, Vec<f64>, Vec<(f64, f64)>);
        let cases: Vec<Case> = vec![
            (0, 0, 0, vec![], vec![]),
            (3, 4, 1, vec![], vec![]),
            (3, 4, 1, vec![f64::NAN; 12], nan_curve.to_vec()),
            (2, 2, 1, vec![1e6; 4], vec![(1.0, 1e6)]),
            (
                2,
                3,
                1,
                vec![f64::INFINITY, -f64::MAX, f64::MAX, 5e-324, 0.0, -0.0],
                vec![(5e-324, f64::MAX), (f64::MAX, 5e-324), (1e-300, 1e300)],
            ),
            (1, 1, 3, vec![1.0, 2.0], vec![(1.0, 1.0), (1.0, 1.0)]),
        ];
        for (rows, columns, legs, values, curve) in cases {
            let dir = tempfile::tempdir().unwrap();
            let result = plot_panels(
                dir.path(),
                &names(rows, columns, legs),
                rows,
                columns,
                legs,
                &values,
                &curve,
            );
            let written = result.unwrap_or_else(|e| panic!("{rows}×{columns}×{legs}: {e}"));
            for path in &written {
                assert_png(path);
            }
        }
    }

    #[test]
    fn absurd_panel_counts_are_an_error_naming_the_plot() {
        let dir = tempfile::tempdir().unwrap();
        let err = plot_panels(dir.path(), &[], usize::MAX, 2, 1, &[], &[]).unwrap_err();
        assert!(err.to_string().contains("panel_peak_pressure.png"), "{err}");
        assert!(!dir.path().join("plots").exists());
    }

    #[test]
    fn ranges_are_usable() {
        assert_eq!(value_range([f64::NAN].into_iter()), (0.0, 1.0));
        assert_eq!(value_range([2.0, 2.0].into_iter()), (1.0, 3.0));
        assert_eq!(value_range([1.0, 5.0].into_iter()), (1.0, 5.0));
        assert_eq!(log_range([-1.0, 0.0].into_iter()), (0.1, 10.0));
        let (lo, hi) = log_range([2.0, 8.0].into_iter());
        assert!((lo - 2.0 / 1.5).abs() < 1e-15 && (hi - 12.0).abs() < 1e-15);
        assert_eq!(power_label(0.0), "1.00");
        assert_eq!(power_label(2.0f64.log10() - 1.0), "0.200");
        assert_eq!(power_label(2.5), "316");
        assert_eq!(power_label(-5.0), "1.00e-5");
    }
}
