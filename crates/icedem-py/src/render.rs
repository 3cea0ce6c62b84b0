//! `Results.render`: a picture of a results folder drawn by the headless renderer (crate
//! `icedem-render`), through the library function `icedem render` calls
//! ([`icedem_render::headless::render_picture`]) and the same options, defaults and checks
//! ([`icedem_render::options`]), so that both write the same picture from the same words.

use std::path::PathBuf;

use icedem_render::camera::View;
use icedem_render::colour::{ColorBy, ColorMap};
use icedem_render::headless::{render_picture, RenderError};
use icedem_render::options::{
    check_pixels, check_range, check_zoom, parse_rgb, parse_rgba, PictureOptions,
};
use icedem_render::source::Results;
use pyo3::prelude::*;

use crate::errors::{guarded, results_error, IcedemError};

/// `option: why` as an `icedem.IcedemError`.
fn bad(option: &str, why: String) -> PyErr {
    IcedemError::new_err(format!("{option}: {why}"))
}

/// The library's error as the exception to raise: a folder that cannot be read is an
/// `icedem.ResultsError`, the rest (no adapter, a bad option, a file not written) an
/// `icedem.IcedemError`; the message is the CLI's.
fn render_error(e: RenderError) -> PyErr {
    match e {
        RenderError::Source(s) => results_error(s),
        e => IcedemError::new_err(e.to_string()),
    }
}

/// What the keywords ask for, checked as the CLI checks its flags; `None` keeps
/// [`PictureOptions::default`] (the CLI's default).
#[allow(clippy::too_many_arguments)]
fn options(
    color_by: Option<&str>,
    map: Option<&str>,
    range: Option<(f32, f32)>,
    camera: Option<&str>,
    ortho: bool,
    zoom: Option<f32>,
    size: Option<(u32, u32)>,
    colours: [Option<&str>; 3],
    (water, breaks, flat, color_bar): (bool, bool, bool, bool),
) -> PyResult<PictureOptions> {
    let mut o = PictureOptions::default();
    if let Some(c) = color_by {
        o.color_by = ColorBy::parse(c).map_err(|e| bad("color_by", e))?;
    }
    if let Some(m) = map {
        o.map = ColorMap::parse(m).map_err(|e| bad("map", e))?;
    }
    if let Some((lo, hi)) = range {
        o.range = Some(check_range(lo, hi).map_err(|e| bad("range", e))?);
    }
    if let Some(c) = camera {
        o.camera = View::parse(c).map_err(|e| bad("camera", e))?;
    }
    if let Some(z) = zoom {
        o.zoom = check_zoom(z).map_err(|e| bad("zoom", e))?;
    }
    if let Some((w, h)) = size {
        let px = |v| check_pixels(v).map_err(|e| bad("size", e));
        o.size = (px(w)?, px(h)?);
    }
    let [background, structure, water_color] = colours;
    if let Some(b) = background {
        o.background = Some(parse_rgb(b).map_err(|e| bad("background", e))?);
    }
    if let Some(s) = structure {
        o.structure_color = Some(parse_rgba(s).map_err(|e| bad("structure_color", e))?);
    }
    if let Some(w) = water_color {
        o.water_color = Some(parse_rgba(w).map_err(|e| bad("water_color", e))?);
    }
    o.ortho = ortho;
    o.no_water = !water;
    o.breaks = breaks;
    o.flat = flat;
    o.no_color_bar = !color_bar;
    Ok(o)
}

/// Draws frame `time` [s] of the results at `dir` (the last frame at or before it; `None`:
/// the last) into the picture `path` (PNG, JPEG or BMP by its extension), as `icedem render
/// DIR --time TIME -o PATH` with the same options does; returns the frame's time [s] and the
/// folder's warnings. The GIL is released while it draws.
#[pyfunction]
#[pyo3(signature = (
    dir, path, time=None, color_by=None, map=None, range=None, camera=None, ortho=false,
    zoom=None, size=None, background=None, structure_color=None, water_color=None,
    water=true, breaks=false, flat=false, color_bar=true
))]
#[allow(clippy::too_many_arguments)]
pub fn render(
    py: Python<'_>,
    dir: PathBuf,
    path: PathBuf,
    time: Option<f64>,
    color_by: Option<String>,
    map: Option<String>,
    range: Option<(f32, f32)>,
    camera: Option<String>,
    ortho: bool,
    zoom: Option<f32>,
    size: Option<(u32, u32)>,
    background: Option<String>,
    structure_color: Option<String>,
    water_color: Option<String>,
    water: bool,
    breaks: bool,
    flat: bool,
    color_bar: bool,
) -> PyResult<(f64, Vec<String>)> {
    if let Some(t) = time.filter(|t| !t.is_finite()) {
        return Err(bad("time", format!("must be a finite number [s], got {t}")));
    }
    let picture = options(
        color_by.as_deref(),
        map.as_deref(),
        range,
        camera.as_deref(),
        ortho,
        zoom,
        size,
        [
            background.as_deref(),
            structure_color.as_deref(),
            water_color.as_deref(),
        ],
        (water, breaks, flat, color_bar),
    )?
    .picture();
    py.detach(|| {
        guarded(|| {
            let results = Results::open(&dir).map_err(results_error)?;
            let warnings = results.warnings.iter().map(|w| w.to_string()).collect();
            let t = render_picture(results, time.unwrap_or(f64::INFINITY), &picture, &path)
                .map_err(render_error)?;
            Ok((t, warnings))
        })
    })
}
