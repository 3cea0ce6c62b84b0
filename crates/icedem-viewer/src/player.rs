//! `icedem view`: the 3D player of a results folder (the seed's post-processor): play,
//! pause, reset, step, speed, loop and a time slider; a camera to rotate, pan and zoom; the
//! colouring of the particles with its colour bar; structure, water and background colours;
//! the time histories beside the view, with a cursor at the frame shown (click a curve to
//! go to that time); a picture of the view and a video of the run.
//!
//! The 3D view is the shared renderer ([`icedem_render::render`]) drawing into its own target, shown
//! as an egui image: the window and `icedem render` draw the same pixels.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::{Color32, RichText};
use icedem::output::frame_store::Frame;

use icedem_render::camera::{Camera, View};
use icedem_render::colour::{ColorBy, ColorMap, Range};
use icedem_render::headless::{self, Picture, RenderError, VideoOutput};
use icedem_render::render::{Renderer, Target};
use icedem_render::scene::{run_pass, structure_offset, Look, Scene, Staged};
use icedem_render::source::Results;

/// Width of the colour-bar strip at the right of the 3D view [pixels].
const BAR_ROOM: u32 = 120;

/// How often a folder still being written is checked for new frames.
const REFRESH: Duration = Duration::from_secs(1);

/// Where the colour bar's range comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum RangeMode {
    /// The frame shown: its own spread of values.
    Frame,
    /// One range over every frame of the run (a first pass over them), so a value keeps its
    /// colour while playing.
    Run,
    /// The range typed in.
    Fixed,
}

/// A video being written in the background.
struct VideoJob {
    done: Arc<AtomicUsize>,
    total: usize,
    handle: std::thread::JoinHandle<Result<VideoOutput, RenderError>>,
}

/// The player's state.
pub struct Player {
    results: Results,
    scene: Scene,
    render_state: egui_wgpu::RenderState,
    renderer: Renderer,
    target: Target,
    texture: egui::TextureId,
    frame: Frame,
    /// The frame shown.
    k: usize,
    /// The frame held in `frame`.
    loaded: Option<usize>,
    staged: Option<Staged>,
    /// The look `staged` was made with.
    staged_look: Option<Look>,
    /// The picture must be redrawn.
    dirty: bool,
    restage: bool,
    look: Look,
    range_mode: RangeMode,
    /// The colour bar's range: the one the bar and the range boxes show.
    range: Range,
    /// The whole run's range, for the colouring and frame count it was found for.
    run_range: Option<(ColorBy, usize, Range)>,
    camera: Camera,
    /// Fit the camera to the frame shown at the next draw, keeping its direction (on
    /// opening, after a named view, on "Fit").
    refit: bool,
    /// When the last frames were drawn anew, for the frames/s shown (the last second's).
    shown_at: std::collections::VecDeque<Instant>,
    playing: bool,
    looping: bool,
    /// Playback rate [frames per second].
    fps: f32,
    clock: f32,
    auto_rotate: bool,
    curves: Vec<bool>,
    /// The panel whose pressure is plotted (a column of `panels.csv` after the time).
    panel: usize,
    picture_path: String,
    picture_size: [u32; 2],
    video_path: String,
    video_fps: f64,
    video: Option<VideoJob>,
    message: String,
    last_refresh: Instant,
    /// Physical pixels per egui point.
    ppp: f32,
}

impl Player {
    /// A player of `results` on the window's wgpu device.
    pub fn new(cc: &eframe::CreationContext<'_>, results: Results) -> Result<Player, String> {
        let rs = cc
            .wgpu_render_state
            .clone()
            .ok_or("the window has no wgpu renderer (eframe must run with wgpu)")?;
        // Light, as the seed's post-processor and the PNG plots are: the plots' curve colours
        // (a black total among them) are chosen for a white background.
        cc.egui_ctx.set_theme(egui::Theme::Light);
        Player::on(rs, results)
    }

    /// A player of `results` drawing with `rs` (the window's wgpu state), to be shown inside
    /// another window's panel ([`Player::show`]): the editor's preview and results.
    pub fn on(rs: egui_wgpu::RenderState, mut results: Results) -> Result<Player, String> {
        let mut frame = Frame::default();
        if results.frame_count() > 0 {
            results
                .read_frame(0, &mut frame)
                .map_err(|e| e.to_string())?;
        }
        let scene = Scene::new(&results, &frame);
        let mut renderer = Renderer::new(&rs.device, &rs.queue);
        scene.upload_static(&results, &mut renderer);
        let target = Target::new(&rs.device, 640, 480);
        let texture = rs.renderer.write().register_native_texture(
            &rs.device,
            target.egui_view(),
            wgpu::FilterMode::Linear,
        );
        let curves = vec![true; results.figures.len()];
        let dir = if results.is_folder() {
            results.path().to_path_buf()
        } else {
            results
                .path()
                .parent()
                .map(Path::to_path_buf)
                .unwrap_or_default()
        };
        let message = results.warnings.join("\n");
        Ok(Player {
            camera: scene.camera(View::Iso, 4.0 / 3.0),
            refit: true,
            shown_at: Default::default(),
            scene,
            render_state: rs,
            renderer,
            target,
            texture,
            loaded: results.frame_count().gt(&0).then_some(0),
            frame,
            results,
            k: 0,
            staged: None,
            staged_look: None,
            dirty: true,
            restage: true,
            look: Look::default(),
            range_mode: RangeMode::Frame,
            range: Range { min: 0.0, max: 1.0 },
            run_range: None,
            playing: false,
            looping: true,
            fps: 10.0,
            clock: 0.0,
            auto_rotate: false,
            curves,
            panel: 0,
            picture_path: dir.join("picture.png").display().to_string(),
            picture_size: [1920, 1080],
            video_path: dir.join("run.mp4").display().to_string(),
            video_fps: 25.0,
            video: None,
            message,
            last_refresh: Instant::now(),
            ppp: 1.0,
        })
    }

    /// Changes the colours and style (as the controls do).
    pub fn set_look(&mut self, look: Look) {
        self.look = look;
        self.restage = true;
    }

    /// The frame shown.
    pub fn frame_index(&self) -> usize {
        self.k
    }

    /// Frames available.
    pub fn frame_count(&self) -> usize {
        self.results.frame_count()
    }

    /// The camera of the 3D view.
    pub fn camera(&self) -> Camera {
        self.camera
    }

    /// The camera, to move (the view is redrawn).
    pub fn camera_mut(&mut self) -> &mut Camera {
        self.dirty = true;
        &mut self.camera
    }

    /// The frame of reference the view draws in.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The pixels the scene takes in the 3D view (less the colour bar's strip), width and
    /// height.
    pub fn view_size(&self) -> (u32, u32) {
        let (w, h) = self.target.size();
        (w.saturating_sub(self.bar_room()).max(1), h)
    }

    /// Whether playback runs.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Shows frame `k` (clamped to the frames there are).
    pub fn go_to(&mut self, k: usize) {
        let k = k.min(self.frame_count().saturating_sub(1));
        if k != self.k {
            self.k = k;
            self.dirty = true;
        }
    }

    /// The time of the frame shown [s].
    pub fn time(&self) -> f64 {
        self.results.time(self.k).unwrap_or(0.0)
    }

    fn advance(&mut self, dt: f32) {
        if !self.playing || self.frame_count() < 2 {
            return;
        }
        self.clock += dt * self.fps;
        while self.clock >= 1.0 {
            self.clock -= 1.0;
            if self.k + 1 < self.frame_count() {
                self.go_to(self.k + 1);
            } else if self.looping {
                self.go_to(0);
            } else {
                self.playing = false;
                self.clock = 0.0;
                break;
            }
        }
    }

    fn look_now(&self) -> Look {
        let mut look = self.look;
        look.range = match self.range_mode {
            RangeMode::Frame => None,
            RangeMode::Fixed => Some(self.range),
            RangeMode::Run => self
                .run_range
                .filter(|&(c, n, _)| c == look.color_by && n == self.frame_count())
                .map(|(_, _, r)| r),
        };
        look
    }

    /// The range over the whole run, found once per colouring and frame count.
    fn update_run_range(&mut self) {
        let (c, n) = (self.look.color_by, self.frame_count());
        if self.range_mode != RangeMode::Run
            || self.run_range.is_some_and(|(rc, rn, _)| rc == c && rn == n)
        {
            return;
        }
        let mut look = self.look;
        look.range = None;
        match run_pass(&self.scene, &mut self.results, 0..n, &look) {
            Ok((r, _)) => {
                self.run_range = Some((c, n, r));
                self.restage = true;
            }
            Err(e) => {
                self.message = e.to_string();
                self.range_mode = RangeMode::Frame;
            }
        }
    }

    /// Loads and stages the frame shown (its spheres and the range the bar and the boxes
    /// show), before any panel shows the range.
    fn prepare(&mut self) {
        self.update_run_range();
        if Some(self.look_now()) != self.staged_look {
            self.restage = true;
        }
        if self.frame_count() > 0 && self.loaded != Some(self.k) {
            match self.results.read_frame(self.k, &mut self.frame) {
                Ok(()) => {
                    self.loaded = Some(self.k);
                    self.restage = true;
                }
                Err(e) => {
                    self.message = e.to_string();
                    self.playing = false;
                }
            }
        }
        if self.restage {
            let look = self.look_now();
            let k = self.loaded.unwrap_or(0);
            if self.loaded.is_some() && look.color_by.needs_initial_diameters() {
                if let Err(why) = self.results.initial_diameters(k) {
                    self.message = format!("no {}: {why}", look.color_by.label());
                }
            }
            let staged = Staged::stage(
                &self.scene,
                &self.results,
                k,
                &self.frame,
                &look,
                &mut self.renderer,
                self.staged.take(),
            );
            if self.range_mode != RangeMode::Fixed {
                self.range = staged.range;
            }
            self.staged = Some(staged);
            self.staged_look = Some(self.look_now());
            self.restage = false;
            self.dirty = true;
        }
    }

    /// Draws the frame prepared into the view's target of `size` pixels when anything
    /// changed.
    fn draw(&mut self, size: [u32; 2]) {
        if self.target.size() != (size[0], size[1]) {
            self.target = Target::new(&self.render_state.device, size[0], size[1]);
            self.render_state
                .renderer
                .write()
                .update_egui_texture_from_wgpu_texture(
                    &self.render_state.device,
                    self.target.egui_view(),
                    wgpu::FilterMode::Linear,
                    self.texture,
                );
            self.dirty = true;
        }
        self.prepare();
        if self.refit {
            let (lo, hi) = self.scene.bounds(&self.results, &self.frame);
            self.camera.fit(lo, hi, self.scene_aspect());
            self.refit = false;
            self.dirty = true;
        }
        if self.dirty {
            let now = Instant::now();
            self.shown_at.push_back(now);
            while self
                .shown_at
                .front()
                .is_some_and(|t| now.duration_since(*t) > Duration::from_secs(1))
            {
                self.shown_at.pop_front();
            }
            self.renderer.render(
                &self.target,
                &self.camera,
                &self.look.style,
                structure_offset(&self.frame),
                self.bar_room(),
            );
            self.dirty = false;
        }
    }

    fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let n = self.frame_count();
            if ui
                .button(if self.playing { "Pause" } else { "Play" })
                .clicked()
            {
                self.playing = !self.playing;
                if self.playing && self.k + 1 >= n && !self.looping {
                    self.go_to(0);
                }
            }
            if ui
                .button("Reset")
                .on_hover_text("Back to the first frame")
                .clicked()
            {
                self.playing = false;
                self.go_to(0);
            }
            if ui
                .button("< Step")
                .on_hover_text("One frame back")
                .clicked()
            {
                self.playing = false;
                self.go_to(self.k.saturating_sub(1));
            }
            if ui
                .button("Step >")
                .on_hover_text("One frame forward")
                .clicked()
            {
                self.playing = false;
                self.go_to(self.k + 1);
            }
            ui.add(
                egui::Slider::new(&mut self.fps, 1.0..=60.0)
                    .logarithmic(true)
                    .text("frames/s"),
            );
            ui.checkbox(&mut self.looping, "Loop");
            // What the view achieves, beside the rate asked for: a large run may draw slower.
            ui.label(format!("drawing {} frames/s", self.drawn_rate()))
                .on_hover_text("Pictures drawn anew in the last second");
            ui.separator();
            if ui
                .toggle_value(&mut self.auto_rotate, "Auto-rotate")
                .changed()
            {
                self.dirty = true;
            }
            ui.separator();
            for (i, fig) in self.results.figures.iter().enumerate() {
                if let Some(on) = self.curves.get_mut(i) {
                    ui.toggle_value(on, fig.title.as_str());
                }
            }
        });
    }

    fn timeline(&mut self, ui: &mut egui::Ui) {
        let n = self.frame_count();
        ui.horizontal(|ui| {
            let mut k = self.k;
            let l = ui.label("Time");
            let width = (ui.available_width() - 260.0).max(100.0);
            ui.spacing_mut().slider_width = width;
            if ui
                .add_enabled(
                    n > 1,
                    egui::Slider::new(&mut k, 0..=n.saturating_sub(1)).show_value(false),
                )
                .labelled_by(l.id)
                .changed()
            {
                self.go_to(k);
            }
            ui.label(format!(
                "t = {:.3} s   frame {} of {}",
                self.time(),
                self.k + 1,
                n
            ));
        });
    }

    /// The side panel: how particles are coloured, the colours, the camera and the pictures
    /// saved; a change restages the frame or redraws it.
    fn controls(&mut self, ui: &mut egui::Ui) {
        let before = self.look_now();
        let camera_before = self.camera;
        self.particle_controls(ui);
        ui.separator();
        self.colour_controls(ui);
        ui.separator();
        self.camera_controls(ui);
        ui.separator();
        self.save_controls(ui);
        if self.look_now() != before {
            self.restage = true;
        }
        if self.camera != camera_before {
            self.dirty = true;
        }
        if !self.message.is_empty() {
            ui.separator();
            ui.label(RichText::new(&self.message).color(Color32::from_rgb(180, 90, 0)));
        }
    }

    /// What the particles are coloured by, with which map and range, and the bond breaks.
    fn particle_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Particles");
        // The menu shows each quantity with its unit (the colour bar's title).
        let shown = |c: ColorBy| match c {
            ColorBy::Constant => "one colour",
            c => c.label(),
        };
        egui::ComboBox::from_label("Colour by")
            .selected_text(shown(self.look.color_by))
            .show_ui(ui, |ui| {
                for c in ColorBy::ALL {
                    ui.selectable_value(&mut self.look.color_by, c, shown(c));
                }
            });
        if self.look.color_by == ColorBy::Constant {
            ui.horizontal(|ui| {
                ui.color_edit_button_srgb(&mut self.look.constant);
                ui.label("Particle colour");
            });
        } else {
            egui::ComboBox::from_label("Colour map")
                .selected_text(self.look.map.name())
                .show_ui(ui, |ui| {
                    for m in ColorMap::ALL {
                        ui.selectable_value(&mut self.look.map, m, m.name());
                    }
                });
            self.range_controls(ui);
        }
        ui.checkbox(&mut self.look.breaks, "Bond breaks as points")
            .on_hover_text("Where bonds broke so far: red tension, blue shear, green compression, orange crushing at the structure");
    }

    /// The colour bar's range: each frame's, the whole run's or typed in, with its ends.
    fn range_controls(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.label("Range");
            for (mode, name, tip) in [
                (
                    RangeMode::Frame,
                    "this frame",
                    "Each frame's own spread of values",
                ),
                (
                    RangeMode::Run,
                    "whole run",
                    "One range over every frame, so a value keeps its colour",
                ),
                (RangeMode::Fixed, "fixed", "The range typed in below"),
            ] {
                ui.selectable_value(&mut self.range_mode, mode, name)
                    .on_hover_text(tip);
            }
        });
        // The boxes show the bar's range: stage now, should the choices above have
        // changed it, and show its ends as the bar writes them unless they are typed in.
        self.prepare();
        let fixed = self.range_mode == RangeMode::Fixed;
        let [lo, _, hi] = self.range.ticks();
        ui.add_enabled_ui(fixed, |ui| {
            ui.horizontal(|ui| {
                for (v, prefix, text) in [
                    (&mut self.range.min, "min ", lo),
                    (&mut self.range.max, "max ", hi),
                ] {
                    let mut d = egui::DragValue::new(v).speed(0.01).prefix(prefix);
                    if !fixed {
                        d = d.custom_formatter(move |_, _| text.clone());
                    }
                    ui.add(d);
                }
            });
        });
    }

    /// The background's, structure's and water's colours, the water plane and lighting.
    fn colour_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Colours");
        ui.horizontal(|ui| {
            ui.color_edit_button_srgb(&mut self.look.style.background);
            ui.label("Background");
        });
        ui.horizontal(|ui| {
            ui.color_edit_button_srgba_unmultiplied(&mut self.look.style.structure);
            ui.label("Structure (colour, opacity)");
        });
        ui.horizontal(|ui| {
            ui.color_edit_button_srgba_unmultiplied(&mut self.look.style.water);
            ui.label("Water (colour, opacity)");
        });
        let mut water = self.look.style.water[3] > 0;
        if ui.checkbox(&mut water, "Water plane").changed() {
            self.look.style.water[3] = if water { 90 } else { 0 };
        }
        ui.checkbox(&mut self.look.style.lighting, "Lighting")
            .on_hover_text("Off: every particle shows exactly its colour-bar colour");
    }

    /// The projection, the views along the axes and the fit.
    fn camera_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Camera");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.camera.orthographic, false, "Perspective");
            ui.selectable_value(&mut self.camera.orthographic, true, "Orthographic");
        });
        ui.horizontal(|ui| {
            for v in View::ALL {
                if ui
                    .button(v.name())
                    .on_hover_text("View along this axis")
                    .clicked()
                {
                    // A new direction shows the whole model, whatever the zoom was.
                    self.camera.set_view(v);
                    self.refit = true;
                }
            }
            if ui
                .button("Fit")
                .on_hover_text("Show the whole frame from this direction")
                .clicked()
            {
                self.refit = true;
            }
        });
        ui.label(
            RichText::new("Drag: rotate · right-drag or Shift+drag: pan · wheel: zoom").small(),
        );
    }

    /// Pixels of the view kept at the right for the colour bar.
    fn bar_room(&self) -> u32 {
        if self.look.color_by == ColorBy::Constant {
            0
        } else {
            (BAR_ROOM as f32 * self.ppp) as u32
        }
    }

    /// Width / height of the part of the view the scene takes.
    fn scene_aspect(&self) -> f32 {
        let (w, h) = self.target.size();
        w.saturating_sub(self.bar_room()).max(1) as f32 / h.max(1) as f32
    }

    /// How many pictures were drawn anew in the last second [frames/s].
    fn drawn_rate(&self) -> usize {
        let second = Duration::from_secs(1);
        self.shown_at
            .iter()
            .filter(|t| t.elapsed() <= second)
            .count()
    }

    fn picture(&self) -> Picture {
        Picture {
            width: self.picture_size[0],
            height: self.picture_size[1],
            look: self.look_now(),
            view: View::Iso,
            orthographic: self.camera.orthographic,
            zoom: 1.0,
            color_bar: true,
            camera: Some(self.camera),
            // A video has one range over its frames unless one is typed in ("this frame"
            // is for looking, not for a video whose colours would jump).
            range_per_frame: false,
        }
    }

    fn save_controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Picture and video");
        ui.horizontal(|ui| {
            let l = ui.label("Picture");
            ui.text_edit_singleline(&mut self.picture_path)
                .labelled_by(l.id);
        });
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut self.picture_size[0])
                    .range(16..=8192)
                    .suffix(" px"),
            );
            ui.label("×");
            ui.add(
                egui::DragValue::new(&mut self.picture_size[1])
                    .range(16..=8192)
                    .suffix(" px"),
            );
            if ui
                .button("Window size")
                .on_hover_text("The size of the 3D view as it is on screen")
                .clicked()
            {
                let (w, h) = self.target.size();
                self.picture_size = [w, h];
            }
            if ui
                .button("Save picture")
                .on_hover_text("PNG, JPEG or BMP by the extension")
                .clicked()
            {
                self.message = match self.save_picture(Path::new(&self.picture_path.clone())) {
                    Ok(()) => format!("wrote {}", self.picture_path),
                    Err(e) => e.to_string(),
                };
            }
        });
        ui.horizontal(|ui| {
            let l = ui.label("Video");
            ui.text_edit_singleline(&mut self.video_path)
                .labelled_by(l.id);
        });
        ui.horizontal(|ui| {
            ui.add(
                egui::DragValue::new(&mut self.video_fps)
                    .range(1.0..=120.0)
                    .suffix(" fps"),
            );
            let busy = self.video.is_some();
            if ui
                .add_enabled(!busy, egui::Button::new("Export video"))
                .on_hover_text("MP4 through ffmpeg when installed, numbered PNGs otherwise")
                .clicked()
            {
                self.start_video();
            }
        });
        if let Some(job) = &self.video {
            let done = job.done.load(Ordering::Relaxed);
            ui.add(
                egui::ProgressBar::new(done as f32 / job.total.max(1) as f32)
                    .text(format!("{done} of {} frames", job.total)),
            );
        }
    }

    /// Draws the view at the picture size with its colour bar and saves it.
    pub fn save_picture(&mut self, path: &Path) -> Result<(), RenderError> {
        headless::image_format(path).map_err(RenderError::Option)?;
        let p = self.picture();
        let target = Target::new(&self.render_state.device, p.width, p.height);
        self.renderer.render(
            &target,
            &self.camera,
            &self.look.style,
            structure_offset(&self.frame),
            p.bar_room(),
        );
        let rgba = target
            .read(&self.render_state.device, &self.render_state.queue)
            .map_err(RenderError::Draw)?;
        let mut rgb: Vec<u8> = rgba
            .chunks_exact(4)
            .flat_map(|q| [q[0], q[1], q[2]])
            .collect();
        if self.look.color_by != ColorBy::Constant {
            headless::draw_color_bar(
                &mut rgb,
                (p.width, p.height),
                self.look.map,
                self.range,
                self.look.color_by.label(),
                self.time(),
            )
            .map_err(RenderError::Draw)?;
        }
        headless::save_image(&rgb, (p.width, p.height), path)
    }

    fn start_video(&mut self) {
        let picture = self.picture();
        let source = self.results.path().to_path_buf();
        let out = PathBuf::from(&self.video_path);
        let fps = self.video_fps;
        let total = self.frame_count();
        let done = Arc::new(AtomicUsize::new(0));
        let counter = done.clone();
        let handle = std::thread::spawn(move || {
            let results = Results::open(&source)?;
            headless::render_video(
                results,
                &picture,
                &out,
                fps,
                (f64::NEG_INFINITY, f64::INFINITY),
                headless::ffmpeg_available(),
                |d, _| counter.store(d, Ordering::Relaxed),
            )
        });
        self.video = Some(VideoJob {
            done,
            total,
            handle,
        });
    }

    fn poll_video(&mut self) {
        if self.video.as_ref().is_some_and(|j| j.handle.is_finished()) {
            if let Some(job) = self.video.take() {
                self.message = match job.handle.join() {
                    Ok(Ok(VideoOutput::Mp4(p))) => format!("wrote {}", p.display()),
                    Ok(Ok(VideoOutput::Pngs(d))) => format!(
                        "ffmpeg not found: wrote numbered PNG frames into {}",
                        d.display()
                    ),
                    Ok(Err(e)) => e.to_string(),
                    Err(_) => "the video export stopped unexpectedly".into(),
                };
            }
        }
    }

    fn plots(&mut self, ui: &mut egui::Ui) {
        let shown: Vec<usize> = (0..self.results.figures.len())
            .filter(|&i| self.curves[i])
            .collect();
        let panel_columns: Vec<String> = self
            .results
            .panels
            .as_ref()
            .map(|t| t.columns.iter().skip(1).cloned().collect())
            .unwrap_or_default();
        if shown.is_empty() && panel_columns.is_empty() {
            ui.label("No time histories in this folder.");
            return;
        }
        let n_plots = shown.len() + usize::from(!panel_columns.is_empty());
        let h = (ui.available_height() / n_plots as f32 - 8.0).max(80.0);
        let t = self.time();
        let mut jump = None;
        egui::ScrollArea::vertical().show(ui, |ui| {
            for &i in &shown {
                let fig = &self.results.figures[i];
                ui.label(RichText::new(&fig.title).strong());
                let r = egui_plot::Plot::new(("figure", i))
                    .height(h - 20.0)
                    .legend(egui_plot::Legend::default())
                    .x_axis_label(fig.x_label.clone())
                    .y_axis_label(fig.y_label.clone())
                    .allow_drag(false)
                    .show(ui, |p| {
                        for c in &fig.curves {
                            let pts: Vec<[f64; 2]> =
                                c.points.iter().map(|&(x, y)| [x, y]).collect();
                            p.line(
                                egui_plot::Line::new(c.label.clone(), pts)
                                    .color(Color32::from_rgb(c.color.0, c.color.1, c.color.2)),
                            );
                        }
                        p.vline(egui_plot::VLine::new("", t).color(Color32::from_gray(60)));
                        p.pointer_coordinate()
                    });
                if r.response.clicked() {
                    if let Some(at) = r.inner {
                        jump = Some(at.x);
                    }
                }
            }
        });
        if !panel_columns.is_empty() {
            let pick = self.panel.min(panel_columns.len() - 1);
            egui::ComboBox::from_label("Panel pressure")
                .selected_text(panel_columns[pick].as_str())
                .show_ui(ui, |ui| {
                    for (i, c) in panel_columns.iter().enumerate() {
                        ui.selectable_value(&mut self.panel, i, c.as_str());
                    }
                });
            if let Some(table) = &self.results.panels {
                let col = |k: usize| {
                    table
                        .rows
                        .iter()
                        .map(move |r| r.get(k).copied().unwrap_or(f64::NAN))
                };
                let pts: Vec<[f64; 2]> = col(0)
                    .zip(col(pick + 1))
                    .map(|(t, p)| [t, p * 1e-3])
                    .collect();
                let r = egui_plot::Plot::new("panel")
                    .height(h - 30.0)
                    .x_axis_label("Time [s]")
                    .y_axis_label("Pressure [kPa]")
                    .allow_drag(false)
                    .show(ui, |p| {
                        p.line(
                            egui_plot::Line::new(panel_columns[pick].clone(), pts)
                                .color(Color32::from_rgb(120, 40, 160)),
                        );
                        p.vline(egui_plot::VLine::new("", t).color(Color32::from_gray(60)));
                        p.pointer_coordinate()
                    });
                if r.response.clicked() {
                    jump = r.inner.map(|at| at.x);
                }
            }
        }
        if let Some(time) = jump {
            if let Some(k) = self.results.frame_at(time) {
                self.playing = false;
                self.go_to(k);
            }
        }
    }

    fn view3d(&mut self, ui: &mut egui::Ui) {
        let avail = ui.available_size();
        let ppp = ui.ctx().pixels_per_point();
        if ppp != self.ppp {
            self.ppp = ppp;
            self.dirty = true;
        }
        let px = [
            ((avail.x * ppp) as u32).max(16),
            ((avail.y * ppp) as u32).max(16),
        ];
        if self.auto_rotate {
            let dt = ui.input(|i| i.stable_dt).min(0.1);
            self.camera.orbit(0.4 * dt, 0.0);
            self.dirty = true;
        }
        self.draw(px);
        let img = egui::Image::new((self.texture, avail)).sense(egui::Sense::click_and_drag());
        let r = ui.add(img);
        let camera_before = self.camera;
        if r.dragged() {
            let d = r.drag_delta();
            let pan = r.dragged_by(egui::PointerButton::Secondary)
                || r.dragged_by(egui::PointerButton::Middle)
                || ui.input(|i| i.modifiers.shift);
            if pan {
                self.camera.pan(d.x / avail.y, d.y / avail.y);
            } else {
                self.camera.orbit(d.x * 0.01, d.y * 0.01);
            }
        }
        if r.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom((-scroll * 0.002).exp());
            }
        }
        if self.camera != camera_before {
            self.dirty = true;
        }
        if self.look.color_by != ColorBy::Constant {
            color_bar(
                ui,
                r.rect,
                self.look.map,
                self.range,
                self.look.color_by.label(),
            );
        }
        if self.frame_count() == 0 {
            ui.painter().text(
                r.rect.center(),
                egui::Align2::CENTER_CENTER,
                "no frames yet",
                egui::FontId::proportional(20.0),
                Color32::GRAY,
            );
        }
    }
}

/// The colour bar, drawn over the right edge of the 3D view, with its title and range.
fn color_bar(ui: &egui::Ui, rect: egui::Rect, map: ColorMap, range: Range, title: &str) {
    let painter = ui.painter_at(rect);
    let h = (rect.height() * 0.5).max(60.0);
    let bar = egui::Rect::from_min_size(
        egui::pos2(
            rect.right() - BAR_ROOM as f32 + 30.0,
            rect.center().y - h * 0.5,
        ),
        egui::vec2(18.0, h),
    );
    let n = 64;
    let table = map.table(n);
    let mut mesh = egui::Mesh::default();
    for (k, c) in table.iter().enumerate() {
        let y = bar.bottom() - bar.height() * k as f32 / (n - 1) as f32;
        let col = Color32::from_rgb(c[0], c[1], c[2]);
        mesh.colored_vertex(egui::pos2(bar.left(), y), col);
        mesh.colored_vertex(egui::pos2(bar.right(), y), col);
        if k > 0 {
            let i = (2 * k) as u32;
            mesh.add_triangle(i - 2, i - 1, i);
            mesh.add_triangle(i - 1, i + 1, i);
        }
    }
    painter.add(mesh);
    painter.rect_stroke(
        bar,
        0.0,
        egui::Stroke::new(1.0, Color32::BLACK),
        egui::StrokeKind::Outside,
    );
    let font = egui::FontId::proportional(13.0);
    let text = Color32::BLACK;
    let label = |pos: egui::Pos2, s: String, align| {
        painter.text(pos, align, s, font.clone(), text);
    };
    let [lo, mid, hi] = range.ticks();
    for (y, text) in [(bar.top(), hi), (bar.center().y, mid), (bar.bottom(), lo)] {
        label(
            egui::pos2(bar.right() + 4.0, y),
            text,
            egui::Align2::LEFT_CENTER,
        );
    }
    label(
        egui::pos2(bar.center().x, bar.top() - 12.0),
        title.to_string(),
        egui::Align2::CENTER_BOTTOM,
    );
}

impl eframe::App for Player {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

impl Player {
    /// The player's panels and 3D view in `ui`.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let dt = ui.input(|i| i.stable_dt).min(0.25);
        self.advance(dt);
        self.prepare();
        self.poll_video();
        if self.last_refresh.elapsed() >= REFRESH {
            self.last_refresh = Instant::now();
            if self.results.refresh() {
                self.curves.resize(self.results.figures.len(), true);
            }
        }
        egui::Panel::top("player_toolbar").show(ui, |ui| self.toolbar(ui));
        egui::Panel::bottom("player_timeline").show(ui, |ui| self.timeline(ui));
        egui::Panel::left("player_controls")
            .resizable(true)
            .default_size(270.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        if self.results.is_folder() {
            egui::Panel::right("player_curves")
                .resizable(true)
                .default_size(480.0)
                .show(ui, |ui| self.plots(ui));
        }
        egui::CentralPanel::default_margins().show(ui, |ui| self.view3d(ui));
        if self.playing || self.auto_rotate || self.video.is_some() {
            ui.ctx().request_repaint();
        } else {
            ui.ctx().request_repaint_after(REFRESH);
        }
    }
}

/// Opens the window on `path` (a results folder or an `ANIMATION_3D.DAT`) and returns when
/// it is closed. The results are opened first, so a bad path is an error before any window.
pub fn run(path: &Path) -> Result<(), String> {
    let results = Results::open(path).map_err(|e| e.to_string())?;
    let title = format!("IceDEM — {}", path.display());
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1500.0, 900.0])
            .with_title(title.clone()),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        &title,
        options,
        Box::new(move |cc| Ok(Box::new(Player::new(cc, results)?))),
    )
    .map_err(|e| format!("the window could not be opened: {e}"))
}
