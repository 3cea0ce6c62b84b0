//! Pictures and videos without a window (`icedem render`, `icedem video`): the scene drawn
//! by the window's renderer into an offscreen target, read back, a colour bar drawn over it
//! (plotters with the embedded font the PNG plots use), saved by the file's extension.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use icedem::output::frame_store::Frame;
use plotters::prelude::*;

use crate::camera::{Camera, View};
use crate::colour::{ColorBy, ColorMap, Range};
use crate::render::{Renderer, Target};
use crate::scene::{run_pass, structure_offset, Look, Scene, Staged};
use crate::source::{Results, SourceError};
use icedem_gpu::device::{describe_adapter, ErrorSink, Needs};

/// Why a picture or video was not made.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter can draw, or the device could not be created.
    #[error("no usable GPU adapter for drawing ({0}); {advice}", advice = icedem_gpu::device::DRIVER_ADVICE)]
    NoAdapter(String),
    /// The results could not be read.
    #[error(transparent)]
    Source(#[from] SourceError),
    /// A bad option.
    #[error("{0}")]
    Option(String),
    /// Writing a file failed.
    #[error("{path}: {why}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        why: String,
    },
    /// The GPU failed while drawing or reading back.
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// What drawing needs of an adapter: render pipelines within WebGL2's limits, which every
/// Vulkan, Metal, DX12 and GL adapter offers (no texture view formats, no compute).
pub fn needs() -> Needs {
    Needs {
        purpose: "drawing",
        downlevel: wgpu::DownlevelFlags::empty(),
        features: wgpu::Features::empty(),
        limits: wgpu::Limits::downlevel_webgl2_defaults(),
    }
}

/// A device for drawing without a window: the best adapter that can draw
/// ([`icedem_gpu::device::choose_adapter`]: `WGPU_BACKEND` chooses the API, a hardware one
/// before a software one), with its largest textures and buffers.
pub fn device() -> Result<(wgpu::Device, wgpu::Queue, String), RenderError> {
    let needs = needs();
    let adapter = icedem_gpu::device::choose_adapter(&needs, wgpu::Backends::all())
        .map_err(RenderError::NoAdapter)?;
    let info = adapter.get_info();
    let offered = adapter.limits();
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("icedem viewer"),
        required_limits: wgpu::Limits {
            max_buffer_size: offered.max_buffer_size,
            ..needs.limits.using_resolution(offered)
        },
        ..Default::default()
    }))
    .map_err(|e| RenderError::NoAdapter(format!("{}: {e}", describe_adapter(&info))))?;
    Ok((device, queue, describe_adapter(&info)))
}

/// What a picture shows and how big it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Picture {
    /// Width [pixels].
    pub width: u32,
    /// Height [pixels].
    pub height: u32,
    /// Colours, style, markers.
    pub look: Look,
    /// The named view the camera starts from.
    pub view: View,
    /// Orthographic projection.
    pub orthographic: bool,
    /// Magnification of the fitted view ([`Camera::magnify`]): 2 shows half its width and
    /// height, about the centre of the model's box.
    pub zoom: f32,
    /// Draw the colour bar.
    pub color_bar: bool,
    /// A camera to use instead of `view`, `orthographic` and `zoom` (the window's own).
    pub camera: Option<Camera>,
    /// In a video, colour each frame by its own range; without it (and without a fixed
    /// `look.range` or a natural one) one range over all the video's frames, so a speed has
    /// one colour throughout.
    pub range_per_frame: bool,
}

impl Default for Picture {
    fn default() -> Self {
        Picture {
            width: 1280,
            height: 720,
            look: Look::default(),
            view: View::Iso,
            orthographic: false,
            zoom: 1.0,
            color_bar: true,
            camera: None,
            range_per_frame: false,
        }
    }
}

impl Picture {
    /// Pixels kept at the right for the colour bar (0 without one).
    pub fn bar_room(&self) -> u32 {
        if self.color_bar && self.look.color_by != ColorBy::Constant {
            bar_width(self.height)
        } else {
            0
        }
    }

    /// Width / height of the part of the picture the scene takes (all but the bar's strip).
    pub fn scene_aspect(&self) -> f32 {
        self.width.saturating_sub(self.bar_room()).max(1) as f32 / self.height.max(1) as f32
    }

    /// The camera of this picture: `camera`, else `view` fitted to the box `lo..hi` [m]
    /// (what the picture shows, [`Scene::bounds`]) and magnified by `zoom`.
    pub fn camera(&self, (lo, hi): (glam::Vec3, glam::Vec3)) -> Camera {
        if let Some(c) = self.camera {
            return c;
        }
        let aspect = self.scene_aspect();
        let mut c = Camera::framing(lo, hi, self.view, aspect);
        c.orthographic = self.orthographic;
        c.fit(lo, hi, aspect);
        c.magnify(self.zoom);
        c
    }
}

/// Draws pictures of one results folder.
pub struct Painter {
    /// The results drawn.
    pub results: Results,
    /// Their frame of reference.
    pub scene: Scene,
    renderer: Renderer,
    target: Target,
    frame: Frame,
    staged: Option<Staged>,
    /// The device's validation and out-of-memory errors, which wgpu would panic on.
    errors: ErrorSink,
    /// The adapter drawing, in words.
    pub adapter: String,
    /// The box the camera is fitted to for every frame (a video's, over all its frames), or
    /// `None`: each frame's own ([`Scene::bounds`]).
    pub fit: Option<(glam::Vec3, glam::Vec3)>,
    /// The box of the frame drawn last.
    shown: (glam::Vec3, glam::Vec3),
}

impl Painter {
    /// A painter of `results` at the size of `picture`.
    pub fn new(mut results: Results, picture: &Picture) -> Result<Painter, RenderError> {
        if results.frame_count() == 0 {
            return Err(RenderError::Option(format!(
                "{}: no frames to draw yet",
                results.path().display()
            )));
        }
        let (device, queue, adapter) = device()?;
        let errors = ErrorSink::install(&device);
        fits(&device, picture)?;
        let mut frame = Frame::default();
        results.read_frame(0, &mut frame)?;
        let scene = Scene::new(&results, &frame);
        let mut renderer = Renderer::new(&device, &queue);
        scene.upload_static(&results, &mut renderer);
        let target = Target::offscreen(&device, picture.width, picture.height);
        if let Some(e) = errors.take() {
            return Err(RenderError::Draw(format!("{adapter}: {e}")));
        }
        Ok(Painter {
            results,
            scene,
            renderer,
            target,
            frame,
            shown: (scene.lo, scene.hi),
            staged: None,
            errors,
            adapter,
            fit: None,
        })
    }

    /// Draws frame `k` and returns its RGB pixels (rows top to bottom) and its range.
    pub fn draw(&mut self, k: usize, picture: &Picture) -> Result<(Vec<u8>, Range), RenderError> {
        if self.target.size() != (picture.width, picture.height) {
            fits(self.renderer.device(), picture)?;
            self.target = Target::offscreen(self.renderer.device(), picture.width, picture.height);
        }
        self.results.read_frame(k, &mut self.frame)?;
        if picture.look.color_by.needs_initial_diameters() {
            if let Err(why) = self.results.initial_diameters(k) {
                return Err(RenderError::Option(format!(
                    "no {}: {why}",
                    picture.look.color_by.label()
                )));
            }
        }
        let staged = Staged::stage(
            &self.scene,
            &self.results,
            k,
            &self.frame,
            &picture.look,
            &mut self.renderer,
            self.staged.take(),
        );
        let range = staged.range;
        self.staged = Some(staged);
        self.shown = self.scene.bounds(&self.results, &self.frame);
        let camera = self.camera(picture);
        self.renderer.render(
            &self.target,
            &camera,
            &picture.look.style,
            structure_offset(&self.frame),
            picture.bar_room(),
        );
        let read = self
            .target
            .read(self.renderer.device(), self.renderer.queue());
        if let Some(e) = self.errors.take() {
            return Err(RenderError::Draw(format!("{}: {e}", self.adapter)));
        }
        let rgba = read.map_err(RenderError::Draw)?;
        let mut rgb: Vec<u8> = rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        if picture.color_bar && picture.look.color_by != ColorBy::Constant {
            let label = picture.look.color_by.label();
            draw_color_bar(
                &mut rgb,
                (picture.width, picture.height),
                picture.look.map,
                range,
                label,
                self.frame.time,
            )
            .map_err(RenderError::Draw)?;
        }
        Ok((rgb, range))
    }

    /// The camera the last frame was drawn with (fitted to [`Painter::fit`] or to that
    /// frame's box).
    pub fn camera(&self, picture: &Picture) -> Camera {
        picture.camera(self.fit.unwrap_or(self.shown))
    }

    /// The time of frame `k` [s].
    pub fn time(&self, k: usize) -> f64 {
        self.results.time(k).unwrap_or(0.0)
    }
}

/// Whether `device` can hold a target of the size of `picture`.
fn fits(device: &wgpu::Device, picture: &Picture) -> Result<(), RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    if picture.width > max || picture.height > max {
        return Err(RenderError::Option(format!(
            "a {}x{} picture is larger than the GPU's textures ({max} pixels a side)",
            picture.width, picture.height
        )));
    }
    Ok(())
}

/// Draws a vertical colour bar with its title, range and the frame's time at the right edge
/// of an RGB picture.
pub fn draw_color_bar(
    rgb: &mut [u8],
    (w, h): (u32, u32),
    map: ColorMap,
    range: Range,
    title: &str,
    time: f64,
) -> Result<(), String> {
    if !icedem::output::plots::ensure_font() {
        return Err("the embedded font could not be loaded".into());
    }
    let area = BitMapBackend::with_buffer(rgb, (w, h)).into_drawing_area();
    let s = scale(h);
    let bar_w = (22.0 * s) as i32;
    let bar_h = (h as f64 * 0.55) as i32;
    let x0 = w as i32 - bar_width(h) as i32 + (40.0 * s) as i32;
    let y0 = (h as i32 - bar_h) / 2;
    let font = ("sans-serif", (18.0 * s) as u32).into_font().color(&BLACK);
    let table = map.table(bar_h.max(2) as usize);
    for (k, c) in table.iter().enumerate() {
        let y = y0 + bar_h - 1 - k as i32;
        area.draw(&Rectangle::new(
            [(x0, y), (x0 + bar_w, y + 1)],
            RGBColor(c[0], c[1], c[2]).filled(),
        ))
        .map_err(|e| e.to_string())?;
    }
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + bar_w, y0 + bar_h)],
        BLACK.stroke_width(1),
    ))
    .map_err(|e| e.to_string())?;
    let tx = x0 + bar_w + (6.0 * s) as i32;
    let half = (9.0 * s) as i32;
    let [lo, mid, hi] = range.ticks();
    for (text, y) in [(hi, y0), (mid, y0 + bar_h / 2), (lo, y0 + bar_h)] {
        area.draw(&Text::new(text, (tx, y - half), font.clone()))
            .map_err(|e| e.to_string())?;
    }
    area.draw(&Text::new(
        title.to_string(),
        (x0 - (40.0 * s) as i32, y0 - (36.0 * s) as i32),
        font.clone(),
    ))
    .map_err(|e| e.to_string())?;
    area.draw(&Text::new(
        format!("t = {time:.3} s"),
        ((12.0 * s) as i32, (10.0 * s) as i32),
        font,
    ))
    .map_err(|e| e.to_string())?;
    area.present().map_err(|e| e.to_string())
}

/// Text scale of a picture `h` pixels high (1 at 720 pixels).
fn scale(h: u32) -> f64 {
    (h as f64 / 720.0).max(0.5)
}

/// Width of the strip the colour bar and its labels take at the right of a picture [pixels].
pub fn bar_width(h: u32) -> u32 {
    (180.0 * scale(h)) as u32
}

/// Saves RGB pixels as PNG, JPEG or BMP by `path`'s extension, atomically (a temporary file
/// renamed into place).
pub fn save_image(rgb: &[u8], (w, h): (u32, u32), path: &Path) -> Result<(), RenderError> {
    let fail = |why: String| RenderError::Write {
        path: path.to_path_buf(),
        why,
    };
    let format = image_format(path).map_err(RenderError::Option)?;
    let img = image::RgbImage::from_raw(w, h, rgb.to_vec())
        .ok_or_else(|| fail("picture size does not match its pixels".into()))?;
    let tmp = icedem::output::atomic::partial_path(path);
    img.save_with_format(&tmp, format)
        .map_err(|e| fail(e.to_string()))?;
    std::fs::rename(&tmp, path).map_err(|e| fail(e.to_string()))
}

/// The picture format of `path`: `.png`, `.jpg`/`.jpeg` or `.bmp`.
pub fn image_format(path: &Path) -> Result<image::ImageFormat, String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => Ok(image::ImageFormat::Png),
        Some("jpg" | "jpeg") => Ok(image::ImageFormat::Jpeg),
        Some("bmp") => Ok(image::ImageFormat::Bmp),
        _ => Err(format!(
            "{}: the picture's format comes from its extension: .png, .jpg, .jpeg or .bmp",
            path.display()
        )),
    }
}

/// Renders frame nearest before `time` [s] of `results` to `out`.
pub fn render_picture(
    results: Results,
    time: f64,
    picture: &Picture,
    out: &Path,
) -> Result<f64, RenderError> {
    image_format(out).map_err(RenderError::Option)?;
    let k = results
        .frame_at(time)
        .ok_or_else(|| RenderError::Option("the results hold no frames".into()))?;
    let mut p = Painter::new(results, picture)?;
    let (rgb, _) = p.draw(k, picture)?;
    save_image(&rgb, (picture.width, picture.height), out)?;
    Ok(p.time(k))
}

/// How a video was written.
#[derive(Debug, Clone, PartialEq)]
pub enum VideoOutput {
    /// An MP4 file encoded by ffmpeg.
    Mp4(PathBuf),
    /// ffmpeg was not found: a folder of numbered PNG files.
    Pngs(PathBuf),
}

/// Whether `ffmpeg` can be run.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Renders the frames with time in `from..=to` [s] at `fps` frames per second of video:
/// an MP4 through ffmpeg when it is installed, else numbered PNGs in `<out without
/// extension>_frames/`. `progress(done, total)` is called after each frame. A first pass
/// over the frames fits one camera to all they show and, unless `picture.range_per_frame`,
/// finds one colour range for all of them ([`run_pass`]).
pub fn render_video(
    results: Results,
    picture: &Picture,
    out: &Path,
    fps: f64,
    (from, to): (f64, f64),
    use_ffmpeg: bool,
    mut progress: impl FnMut(usize, usize),
) -> Result<VideoOutput, RenderError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(RenderError::Option(format!("--fps {fps} must be > 0")));
    }
    let frames: Vec<usize> = (0..results.frame_count())
        .filter(|&k| {
            results
                .time(k)
                .is_some_and(|t| t >= from - 1e-12 && t <= to + 1e-12)
        })
        .collect();
    if frames.is_empty() {
        return Err(RenderError::Option(format!(
            "no frames between {from} s and {to} s (the results hold {} frames)",
            results.frame_count()
        )));
    }
    // yuv420p wants even sizes.
    let mut picture = *picture;
    picture.width &= !1;
    picture.height &= !1;
    let mut painter = Painter::new(results, &picture)?;
    // A first pass, one frame at a time: one camera for the whole video, fitted to all its
    // frames show, and one colour range unless each frame is to have its own.
    let (range, bounds) = run_pass(
        &painter.scene,
        &mut painter.results,
        frames.iter().copied(),
        &picture.look,
    )?;
    painter.fit = Some(bounds);
    if !picture.range_per_frame {
        picture.look.range = Some(range);
    }
    let size = (picture.width, picture.height);
    let total = frames.len();
    let fail = |why: String| RenderError::Write {
        path: out.to_path_buf(),
        why,
    };
    if use_ffmpeg {
        let tmp = icedem::output::atomic::partial_path(out);
        let mut child = Command::new("ffmpeg")
            .args([
                "-y",
                "-loglevel",
                "error",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "rgb24",
                "-s",
            ])
            .arg(format!("{}x{}", size.0, size.1))
            .arg("-r")
            .arg(format!("{fps}"))
            .args([
                "-i", "-", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4",
            ])
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| fail(format!("ffmpeg did not start: {e}")))?;
        let mut stdin = child
            .stdin
            .take()
            .ok_or_else(|| fail("no pipe to ffmpeg".into()))?;
        for (i, &k) in frames.iter().enumerate() {
            let (rgb, _) = painter.draw(k, &picture)?;
            if let Err(e) = stdin.write_all(&rgb) {
                drop(stdin);
                let out = child.wait_with_output().ok();
                let msg = out
                    .map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
                    .unwrap_or_default();
                let _ = std::fs::remove_file(&tmp);
                return Err(fail(format!(
                    "ffmpeg stopped taking frames ({e}): {}",
                    msg.trim()
                )));
            }
            progress(i + 1, total);
        }
        drop(stdin);
        let o = child.wait_with_output().map_err(|e| fail(e.to_string()))?;
        if !o.status.success() {
            let _ = std::fs::remove_file(&tmp);
            return Err(fail(format!(
                "ffmpeg failed: {}",
                String::from_utf8_lossy(&o.stderr).trim()
            )));
        }
        std::fs::rename(&tmp, out).map_err(|e| fail(e.to_string()))?;
        Ok(VideoOutput::Mp4(out.to_path_buf()))
    } else {
        let dir = png_folder(out);
        std::fs::create_dir_all(&dir).map_err(|e| RenderError::Write {
            path: dir.clone(),
            why: e.to_string(),
        })?;
        for (i, &k) in frames.iter().enumerate() {
            let (rgb, _) = painter.draw(k, &picture)?;
            save_image(&rgb, size, &dir.join(format!("frame_{i:05}.png")))?;
            progress(i + 1, total);
        }
        Ok(VideoOutput::Pngs(dir))
    }
}

/// Where the PNG sequence of a video `out` goes: `<out without extension>_frames/`.
pub fn png_folder(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "video".into());
    out.with_file_name(format!("{stem}_frames"))
}
