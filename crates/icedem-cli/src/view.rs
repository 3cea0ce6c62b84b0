//! `icedem view`, `icedem render` and `icedem video`: the player window and its headless
//! pictures and videos (crate `icedem-viewer`).
//!
//! Every float flag refuses NaN and ±inf when the command line is parsed: `--time`, `--from`
//! and `--to` (finite, any sign), `--zoom` and `--fps` (finite, > 0), `--range` (finite,
//! MIN < MAX).

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use icedem_render::camera::View;
use icedem_render::colour::{ColorBy, ColorMap, Range};
use icedem_render::headless::{self, Picture, VideoOutput};
use icedem_render::options::{
    parse_range, parse_rgb, parse_rgba, parse_size, parse_zoom, PictureOptions,
};
use icedem_render::source::Results;

use crate::flags::finite;

/// How a picture looks: shared by `render` and `video`.
#[derive(Args, Debug, Clone)]
pub struct LookArgs {
    /// Colour particles by: speed, diameter, crushed-fraction (1 − (d/d0)³, the share of the
    /// particle's volume at the start of the run crushed away at the structure), constant,
    /// body, height, broken-bonds, spin, or a component of a column: x, y (position), vx, vy,
    /// vz (velocity), wx, wy, wz (angular velocity).
    #[arg(long, default_value = "speed", value_parser = ColorBy::parse)]
    color_by: ColorBy,
    /// Colour map: turbo, viridis, rainbow, greys.
    #[arg(long, default_value = "turbo", value_parser = ColorMap::parse)]
    map: ColorMap,
    /// Fixed colour-bar range MIN,MAX in the unit of --color-by (default: 0,1 for
    /// crushed-fraction; else the picture's own range, and for a video one range over all
    /// its frames; a range narrower than 0.001 in the unit (1 for body and broken-bonds),
    /// or for speed, spin, diameter and the velocity components than 1 % of its larger end,
    /// is widened about its centre, so a uniform field shows in one colour).
    #[arg(long, value_name = "MIN,MAX", value_parser = parse_range, allow_hyphen_values = true)]
    range: Option<Range>,
    /// Camera: iso, x (along +x), y (along +y), top.
    #[arg(long, default_value = "iso", value_parser = View::parse)]
    camera: View,
    /// Orthographic projection instead of perspective.
    #[arg(long)]
    ortho: bool,
    /// Zoom factor: 2 shows half the width and height of the default view (the model's box
    /// fitted to the picture with a 5 % margin), about the box's centre.
    #[arg(long, default_value_t = 1.0, value_parser = parse_zoom)]
    zoom: f32,
    /// Picture size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// Background colour, #rrggbb.
    #[arg(long, value_parser = parse_rgb)]
    background: Option<[u8; 3]>,
    /// Structure colour and opacity, #rrggbbaa or #rrggbb (opaque).
    #[arg(long, value_parser = parse_rgba)]
    structure_color: Option<[u8; 4]>,
    /// Water colour and opacity, #rrggbbaa or #rrggbb; an opacity of 00 hides the water.
    #[arg(long, value_parser = parse_rgba)]
    water_color: Option<[u8; 4]>,
    /// Hide the water plane.
    #[arg(long)]
    no_water: bool,
    /// Show the bond breaks so far as points (red tension, blue shear, green compression,
    /// orange crushing at the structure).
    #[arg(long)]
    breaks: bool,
    /// No lighting: every particle shows exactly its colour-bar colour.
    #[arg(long)]
    flat: bool,
    /// Leave out the colour bar.
    #[arg(long)]
    no_color_bar: bool,
}

impl LookArgs {
    fn picture(&self) -> Picture {
        PictureOptions {
            color_by: self.color_by,
            map: self.map,
            range: self.range,
            camera: self.camera,
            ortho: self.ortho,
            zoom: self.zoom,
            size: self.size,
            background: self.background,
            structure_color: self.structure_color,
            water_color: self.water_color,
            no_water: self.no_water,
            breaks: self.breaks,
            flat: self.flat,
            no_color_bar: self.no_color_bar,
        }
        .picture()
    }
}

/// `icedem render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Results folder of `icedem run`, or an ANIMATION_3D.DAT file.
    path: PathBuf,
    /// Time of the frame [s]: the last frame at or before it (default: the last frame).
    #[arg(long, allow_hyphen_values = true, value_parser = finite("[s]"))]
    time: Option<f64>,
    /// Picture to write: PNG, JPEG or BMP by its extension.
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    look: LookArgs,
}

/// `icedem video`.
#[derive(Args, Debug)]
pub struct VideoArgs {
    /// Results folder of `icedem run`, or an ANIMATION_3D.DAT file.
    path: PathBuf,
    /// Video to write (MP4 through ffmpeg; without ffmpeg, numbered PNGs in <name>_frames/).
    #[arg(short, long)]
    output: PathBuf,
    /// Video frames per second; each stored frame is one video frame.
    #[arg(long, default_value_t = 25.0, value_parser = positive_f64)]
    fps: f64,
    /// First time to include [s].
    #[arg(long, allow_hyphen_values = true, value_parser = finite("[s]"))]
    from: Option<f64>,
    /// Last time to include [s].
    #[arg(long, allow_hyphen_values = true, value_parser = finite("[s]"))]
    to: Option<f64>,
    /// Write numbered PNGs even when ffmpeg is installed.
    #[arg(long)]
    png: bool,
    /// Colour each frame by its own range (the colours of a value then change between
    /// frames); by default a first pass over the frames finds one range for all of them.
    #[arg(long, conflicts_with = "range")]
    range_per_frame: bool,
    #[command(flatten)]
    look: LookArgs,
}

fn open(path: &std::path::Path) -> Result<Results> {
    let r = Results::open(path)?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    Ok(r)
}

/// `icedem gui [FILE]`: the editor offers the CPU engine and the GPU backend.
pub fn gui(file: Option<&std::path::Path>) -> Result<()> {
    let backends: Vec<icedem_viewer::editor::BackendChoice> =
        vec![("cpu", None), ("gpu", Some(icedem_gpu::backend::make))];
    icedem_viewer::editor::run(file, backends).map_err(anyhow::Error::msg)
}

/// `icedem view PATH`.
pub fn view(path: &std::path::Path) -> Result<()> {
    if icedem_viewer::study::is_study(path) {
        return icedem_viewer::study::run(path).map_err(anyhow::Error::msg);
    }
    icedem_viewer::player::run(path).map_err(anyhow::Error::msg)
}

/// `icedem render`.
pub fn render(a: &RenderArgs) -> Result<()> {
    let results = open(&a.path)?;
    let time = a.time.unwrap_or(f64::INFINITY);
    let t = headless::render_picture(results, time, &a.look.picture(), &a.output)?;
    println!(
        "wrote {} (frame at t = {} s)",
        a.output.display(),
        icedem::output::significant(t, 6)
    );
    Ok(())
}

/// `icedem video`.
pub fn video(a: &VideoArgs) -> Result<()> {
    let results = open(&a.path)?;
    let from = a.from.unwrap_or(f64::NEG_INFINITY);
    let to = a.to.unwrap_or(f64::INFINITY);
    if from > to {
        bail!("--from {from} is after --to {to}");
    }
    let ffmpeg = !a.png && headless::ffmpeg_available();
    if !ffmpeg && !a.png {
        eprintln!(
            "warning: ffmpeg not found: writing numbered PNG frames instead of {}",
            a.output.display()
        );
    }
    let bar = indicatif::ProgressBar::new(0);
    let picture = Picture {
        range_per_frame: a.range_per_frame,
        ..a.look.picture()
    };
    let out = headless::render_video(
        results,
        &picture,
        &a.output,
        a.fps,
        (from, to),
        ffmpeg,
        |d, t| {
            bar.set_length(t as u64);
            bar.set_position(d as u64);
        },
    )?;
    bar.finish_and_clear();
    match out {
        VideoOutput::Mp4(p) => println!("wrote {}", p.display()),
        VideoOutput::Pngs(d) => println!("wrote numbered PNG frames into {}", d.display()),
    }
    Ok(())
}

fn positive_f64(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1000.0 => Ok(v),
        _ => Err(format!("must be in (0, 1000] [frames/s], got {s}")),
    }
}
