//! `icedem gui`: the pre-processor window of the seed program. A scenario is built in tabs
//! (Sea ice, Water, Structure, Element, Run), every field checked as it is typed by the
//! validator of `icedem check` with its message beside the field, the derived quantities
//! updated live; Preview draws the built model with the player's renderer; Run computes in
//! the background with progress and cancel, and the results folder opens in the player as
//! its frames arrive. One window, from an empty scenario to a played-back result.
//!
//! - [`document`]: the TOML being edited (comments and order kept) and its check;
//! - [`forms`]: the tabs' fields, made from the scenario format's doc comments;
//! - [`derived`]: the quantities of `icedem check`, and the background build;
//! - [`dialog`]: the platform's file dialogs, beside each typed path.

pub mod derived;
pub mod dialog;
pub mod document;
pub mod forms;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::{Duration, Instant};

use egui::RichText;
use icedem::assemble::mesh_io::{scenario_mesh, MeshMessage};
use icedem::model::backend::BackendMaker;
use icedem::output::counted;
use icedem::run::derived::{self as quantities, Topic};
use icedem::run::{Progress, RunOptions, RunStatus, Summary};
use icedem::scenario::templates::TEMPLATES;

use crate::player::Player;
use dialog::{Dialog, Outcome, Purpose};
use document::{Check, Document};
use forms::{Form, Tab, BODIES, ERROR, FLOE_KINDS, STRUCTURE_KINDS};
use icedem_render::source::Results;

/// The kinds of a composite structure's parts (`[[structure.parts]]`).
const PART_KINDS: [&str; 3] = ["cylinder", "cone", "mesh"];
/// The array of tables of a composite structure's parts.
const PARTS: &str = "structure.parts";

/// How long typing must pause before the model is rebuilt.
const REBUILD_AFTER: Duration = Duration::from_millis(500);
/// Models up to this many particles (by the geometric estimate) are rebuilt as they are
/// edited; larger ones when Preview asks.
const LIVE_BUILD_PARTICLES: f64 = 2e5;

/// A backend the Run tab offers: its name and how to make it (`None`: the CPU engine).
pub type BackendChoice = (&'static str, Option<BackendMaker>);

/// A run in the background.
struct RunJob {
    dir: PathBuf,
    stop: Arc<AtomicBool>,
    progress: Arc<Mutex<Option<Progress>>>,
    done: mpsc::Receiver<Result<Summary, String>>,
}

/// The editor's state.
pub struct Editor {
    doc: Document,
    check: Check,
    buffers: HashMap<String, String>,
    tab: Tab,
    render_state: egui_wgpu::RenderState,
    template: usize,
    open_path: String,
    save_path: String,
    message: String,
    derived: Vec<quantities::Line>,
    built: Vec<String>,
    building: Option<mpsc::Receiver<Result<derived::Built, String>>>,
    /// When the document last changed and the model is not rebuilt yet.
    stale_since: Option<Instant>,
    /// Counts the document's changes, so a model knows which state it was built from.
    generation: u64,
    /// The generation the build going on started from.
    building_generation: u64,
    /// The generation `built` and `preview` show, if any.
    built_generation: Option<u64>,
    /// The file dialog open now, if any.
    dialog: Option<Dialog>,
    /// The results folder typed in the Results tab.
    results_open_path: String,
    /// What opening a results folder said last.
    results_message: String,
    preview: Option<Player>,
    results: Option<Player>,
    run: Option<RunJob>,
    run_message: String,
    results_dir: String,
    overwrite: bool,
    threads: usize,
    backends: Vec<BackendChoice>,
    backend: usize,
}

impl Editor {
    /// An editor of `doc` drawing with `rs`; `backends` are what the Run tab offers (the CPU
    /// first).
    pub fn new(rs: egui_wgpu::RenderState, doc: Document, backends: Vec<BackendChoice>) -> Self {
        let mut e = Editor {
            doc,
            check: Check::default(),
            buffers: HashMap::new(),
            tab: Tab::SeaIce,
            render_state: rs,
            template: 0,
            open_path: String::new(),
            save_path: String::new(),
            message: String::new(),
            derived: Vec::new(),
            built: Vec::new(),
            building: None,
            stale_since: None,
            generation: 0,
            building_generation: 0,
            built_generation: None,
            dialog: None,
            results_open_path: String::new(),
            results_message: String::new(),
            preview: None,
            results: None,
            run: None,
            run_message: String::new(),
            results_dir: String::new(),
            overwrite: false,
            threads: 0,
            backends: if backends.is_empty() {
                vec![("cpu", None)]
            } else {
                backends
            },
            backend: 0,
        };
        e.reload();
        e
    }

    /// The document (for tests and the window's title).
    pub fn document(&self) -> &Document {
        &self.doc
    }

    /// The validator's verdict on the document now.
    pub fn check(&self) -> &Check {
        &self.check
    }

    /// The derived quantities shown now, as sentences.
    pub fn derived(&self) -> Vec<String> {
        self.derived.iter().map(|l| l.text.clone()).collect()
    }

    /// The derived lines about `topic`, for the tab that edits it.
    fn derived_about(&self, topic: Topic) -> impl Iterator<Item = &quantities::Line> {
        self.derived.iter().filter(move |l| l.topic == topic)
    }

    /// The tab shown.
    pub fn tab(&self) -> Tab {
        self.tab
    }

    /// Shows `tab`.
    pub fn set_tab(&mut self, tab: Tab) {
        self.tab = tab;
    }

    /// Whether a run is going on.
    pub fn is_running(&self) -> bool {
        self.run.is_some()
    }

    /// The player of the run's results, once its first frame is there.
    pub fn results(&self) -> Option<&Player> {
        self.results.as_ref()
    }

    /// Sets the folder the next run writes into.
    pub fn set_results_dir(&mut self, dir: &Path) {
        self.results_dir = dir.display().to_string();
    }

    /// The last message of a run (finished, stopped, failed).
    pub fn run_message(&self) -> &str {
        &self.run_message
    }

    /// The lines of the last built model (empty before the first build).
    pub fn model_lines(&self) -> &[String] {
        &self.built
    }

    /// Whether the model shown was built from the document as it is now.
    pub fn model_is_current(&self) -> bool {
        self.built_generation == Some(self.generation)
    }

    /// Opens the results folder `dir` in the Results tab (and shows the tab).
    pub fn open_results(&mut self, dir: &Path) -> Result<(), String> {
        let r = Results::open(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let p = Player::on(self.render_state.clone(), r)
            .map_err(|e| format!("{}: {e}", dir.display()))?;
        self.results = Some(p);
        self.results_open_path = dir.display().to_string();
        self.results_message = format!("opened {}", dir.display());
        self.tab = Tab::Results;
        Ok(())
    }

    /// After a new document: fields from the file, check, paths.
    fn reload(&mut self) {
        self.buffers.clear();
        self.preview = None;
        self.built.clear();
        if let Some(p) = &self.doc.path {
            self.save_path = p.display().to_string();
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("scenario");
            self.results_dir = p
                .with_file_name(format!("{stem}-results"))
                .display()
                .to_string();
        } else {
            self.save_path = "scenario.toml".into();
            self.results_dir = "scenario-results".into();
        }
        self.recheck();
    }

    /// Checks the document again and schedules a rebuild of the model.
    fn recheck(&mut self) {
        self.generation += 1;
        self.check = self.doc.check();
        self.derived = self
            .check
            .scenario
            .as_ref()
            .map(derived::scenario_lines)
            .unwrap_or_default();
        self.stale_since = Some(Instant::now());
    }

    /// Starts the background build of a valid document.
    fn start_build(&mut self) {
        let Some(s) = self.check.scenario.clone() else {
            return;
        };
        let path = self
            .doc
            .path
            .clone()
            .unwrap_or_else(|| PathBuf::from(&self.save_path));
        self.building = Some(derived::build_in_background(s, path, self.threads));
        self.building_generation = self.generation;
        self.stale_since = None;
    }

    fn poll_build(&mut self) {
        let Some(rx) = &self.building else {
            return;
        };
        match rx.try_recv() {
            Ok(Ok(b)) => {
                self.built = b.lines;
                self.preview = Player::on(self.render_state.clone(), b.preview).ok();
                self.building = None;
                self.built_generation = Some(self.building_generation);
            }
            Ok(Err(e)) => {
                self.built = vec![format!("the model cannot be built: {e}")];
                self.preview = None;
                self.building = None;
                self.built_generation = Some(self.building_generation);
            }
            Err(mpsc::TryRecvError::Empty) => {}
            Err(mpsc::TryRecvError::Disconnected) => self.building = None,
        }
    }

    /// Rebuilds after a pause in typing, for small models or when the preview is shown.
    fn maybe_rebuild(&mut self) {
        let Some(t) = self.stale_since else {
            return;
        };
        if self.building.is_some() || t.elapsed() < REBUILD_AFTER {
            return;
        }
        let small = self
            .check
            .scenario
            .as_ref()
            .and_then(|s| icedem::assemble::estimate(s).ok())
            .is_some_and(|e| e.particles <= LIVE_BUILD_PARTICLES);
        if small || self.tab == Tab::Preview {
            self.start_build();
        }
    }

    /// Types `text` into the field of `key` as a user would (tests), and checks again.
    pub fn type_value(&mut self, key: &str, text: &str) -> Result<(), String> {
        self.doc.set_text(key, text)?;
        self.buffers.clear();
        self.recheck();
        Ok(())
    }

    /// Saves the document to `path`.
    pub fn save_as(&mut self, path: &Path) -> Result<(), String> {
        self.doc.save(path)?;
        self.reload();
        Ok(())
    }

    /// Starts a run of the valid document into the results folder; refused with the reason
    /// while the document has errors or a run is going on.
    pub fn start_run(&mut self) -> Result<(), String> {
        if self.run.is_some() {
            return Err("a run is going on".into());
        }
        let Some(s) = self.check.scenario.clone() else {
            return Err(format!(
                "the scenario has {}: see the fields in red",
                counted(self.check.all.len() as u64, "error", "errors")
            ));
        };
        let dir = PathBuf::from(self.results_dir.trim());
        if dir.as_os_str().is_empty() {
            return Err("give the results folder".into());
        }
        let stop = Arc::new(AtomicBool::new(false));
        let progress = Arc::new(Mutex::new(None));
        let opts = RunOptions {
            threads: self.threads,
            duration: None,
            overwrite: self.overwrite,
            stop: Some(stop.clone()),
            backend: self.backends[self.backend].1,
        };
        let (tx, rx) = mpsc::channel();
        let p = progress.clone();
        let d = dir.clone();
        std::thread::spawn(move || {
            let r = icedem::run::run(&s, &d, &opts, |q| {
                if let Ok(mut g) = p.lock() {
                    *g = Some(*q);
                }
            });
            let _ = tx.send(r.map_err(|e| e.to_string()));
        });
        self.results = None;
        self.run_message = format!("running into {}", dir.display());
        self.run = Some(RunJob {
            dir,
            stop,
            progress,
            done: rx,
        });
        Ok(())
    }

    /// Asks the run to stop after its current step (with a checkpoint to resume from).
    pub fn cancel_run(&mut self) {
        if let Some(r) = &self.run {
            r.stop.store(true, Ordering::Relaxed);
        }
    }

    /// Follows the run: opens its results in the player at its first frame, and takes its
    /// ending.
    pub fn poll_run(&mut self) {
        let Some(job) = &self.run else {
            return;
        };
        if self.results.is_none() {
            if let Ok(r) = Results::open(&job.dir) {
                if r.frame_count() > 0 {
                    self.results = Player::on(self.render_state.clone(), r).ok();
                    if self.results.is_some() {
                        self.tab = Tab::Results;
                    }
                }
            }
        }
        match job.done.try_recv() {
            Ok(r) => {
                let dir = job.dir.clone();
                self.run_message = match r {
                    Ok(s) => format!(
                        "{}: {} after {} of wall time; peak Fx {:.1} kN, mean {:.1} kN{}",
                        dir.display(),
                        match s.status {
                            RunStatus::Finished => "finished",
                            RunStatus::Stopped => "stopped (icedem run --resume continues it)",
                            RunStatus::Failed => "failed",
                        },
                        icedem::engine::timing::human(s.wall_time_s),
                        s.peak_fx_N / 1e3,
                        s.mean_fx_N / 1e3,
                        s.diagnosis.map(|d| format!(": {d}")).unwrap_or_default()
                    ),
                    Err(e) => format!("the run failed: {e}"),
                };
                self.run = None;
                if let Ok(r) = Results::open(&dir) {
                    self.results = Player::on(self.render_state.clone(), r).ok();
                }
            }
            Err(mpsc::TryRecvError::Empty) => {}
            Err(mpsc::TryRecvError::Disconnected) => self.run = None,
        }
    }

    /// Opens the scenario file `p` in place of the document.
    fn open_scenario(&mut self, p: &Path) {
        match Document::open(p) {
            Ok(d) => {
                self.doc = d;
                self.reload();
                self.open_path = p.display().to_string();
                self.message = format!("opened {}", p.display());
            }
            Err(e) => self.message = e,
        }
    }

    /// Saves the document to `p`, saying how that went.
    fn save_to(&mut self, p: &Path) {
        self.message = match self.save_as(p) {
            Ok(()) => format!("saved {}", p.display()),
            Err(e) => e,
        };
    }

    /// A button that opens a file dialog, greyed while one is open; whether it was clicked.
    fn dialog_button(&self, ui: &mut egui::Ui, text: &str, hover: &str) -> bool {
        ui.add_enabled(self.dialog.is_none(), egui::Button::new(text))
            .on_hover_text(hover)
            .on_disabled_hover_text("a file dialog is open")
            .clicked()
    }

    /// Opens the file dialog for `purpose`; where none can open, says so where its answer
    /// would have gone.
    fn start_dialog(&mut self, purpose: Purpose, start: Option<PathBuf>) {
        match dialog::open(purpose, start) {
            Ok(d) => self.dialog = Some(d),
            Err(why) => self.dialog_said(purpose, why),
        }
    }

    /// Puts a dialog's message beside the field it was for.
    fn dialog_said(&mut self, purpose: Purpose, text: String) {
        match purpose {
            Purpose::OpenScenario | Purpose::SaveScenario => self.message = text,
            Purpose::RunFolder => self.run_message = text,
            Purpose::OpenResults => self.results_message = text,
        }
    }

    /// Takes the answer of the file dialog, once it has one.
    fn poll_dialog(&mut self) {
        let Some(d) = &self.dialog else {
            return;
        };
        let Some(outcome) = d.poll() else {
            return;
        };
        let purpose = d.purpose;
        self.dialog = None;
        match outcome {
            Outcome::Chosen(p) => match purpose {
                Purpose::OpenScenario => self.open_scenario(&p),
                Purpose::SaveScenario => {
                    self.save_path = p.display().to_string();
                    self.save_to(&p);
                }
                Purpose::RunFolder => self.results_dir = p.display().to_string(),
                Purpose::OpenResults => {
                    self.results_open_path = p.display().to_string();
                    if let Err(e) = self.open_results(&p) {
                        self.results_message = e;
                    }
                }
            },
            Outcome::Cancelled => {}
            Outcome::Unavailable(why) => self.dialog_said(purpose, why),
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("Template");
            egui::ComboBox::from_id_salt("template")
                .selected_text(TEMPLATES[self.template].name)
                .width(150.0)
                .show_ui(ui, |ui| {
                    for (i, t) in TEMPLATES.iter().enumerate() {
                        ui.selectable_value(&mut self.template, i, t.name)
                            .on_hover_text(t.description);
                    }
                })
                .response
                .labelled_by(l.id);
            if ui
                .button("New")
                .on_hover_text("A new scenario from the template chosen at the left")
                .clicked()
            {
                if let Some(d) = Document::template(TEMPLATES[self.template].name) {
                    self.doc = d;
                    self.reload();
                    self.message = format!("new scenario from {}", TEMPLATES[self.template].name);
                }
            }
            ui.separator();
            let l = ui.label("File");
            ui.add(
                egui::TextEdit::singleline(&mut self.open_path)
                    .desired_width(200.0)
                    .hint_text("file.toml to open"),
            )
            .labelled_by(l.id);
            if ui.button("Open").clicked() {
                let p = PathBuf::from(self.open_path.trim());
                self.open_scenario(&p);
            }
            if self.dialog_button(ui, "Open…", "Choose the scenario file in a file dialog") {
                let start = self.doc.path.clone();
                self.start_dialog(Purpose::OpenScenario, start);
            }
            ui.separator();
            let save = self.doc.path.clone();
            if ui
                .add_enabled(save.is_some(), egui::Button::new("Save"))
                .clicked()
            {
                if let Some(p) = save {
                    self.message = match self.save_as(&p) {
                        Ok(()) => format!("saved {}", p.display()),
                        Err(e) => e,
                    };
                }
            }
            let b = ui.button("Save as");
            ui.add(egui::TextEdit::singleline(&mut self.save_path).desired_width(200.0))
                .labelled_by(b.id);
            if b.clicked() {
                let p = PathBuf::from(self.save_path.trim());
                self.save_to(&p);
            }
            if self.dialog_button(ui, "Save as…", "Choose where to save in a file dialog") {
                let start = Some(PathBuf::from(self.save_path.trim()));
                self.start_dialog(Purpose::SaveScenario, start);
            }
            ui.separator();
            let name = self
                .doc
                .path
                .as_ref()
                .map_or("unsaved scenario".into(), |p| p.display().to_string());
            ui.label(if self.doc.modified {
                format!("{name} (modified)")
            } else {
                name
            });
        });
        if !self.message.is_empty() {
            ui.label(&self.message);
        }
        ui.horizontal(|ui| {
            for t in Tab::ALL {
                ui.selectable_value(&mut self.tab, t, t.title());
            }
        });
    }

    fn side_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Check");
        if self.check.scenario.is_some() {
            ui.label(RichText::new("the scenario is valid").color(egui::Color32::DARK_GREEN));
        } else {
            ui.label(
                RichText::new(counted(self.check.all.len() as u64, "error", "errors")).color(ERROR),
            );
            // At the body's size: these sentences are what the user must act on.
            for e in &self.check.all {
                ui.label(RichText::new(e).color(ERROR));
            }
        }
        ui.separator();
        ui.heading("Derived");
        for l in &self.derived {
            ui.label(&l.text);
        }
        ui.separator();
        ui.heading("Model");
        if self.building.is_some() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("building the model…");
            });
        }
        // A model of an earlier state of the document is kept (it is still worth reading)
        // but greyed and said to be out of date.
        let current = self.model_is_current();
        if !current && !self.built.is_empty() {
            ui.label(RichText::new(self.out_of_date()).italics().weak());
        }
        for l in &self.built {
            ui.label(if current {
                RichText::new(l)
            } else {
                RichText::new(l).weak()
            });
        }
        if self.check.scenario.is_some()
            && self.building.is_none()
            && ui.button("Build the model").clicked()
        {
            self.start_build();
        }
    }

    /// What the out-of-date model is of.
    fn out_of_date(&self) -> &'static str {
        if self.check.scenario.is_none() {
            "model of the last valid scenario (out of date)"
        } else {
            "model before the last edit (out of date)"
        }
    }

    /// The Results tab's way to open a results folder: a typed path, Open, and a dialog.
    fn results_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("Results folder to open");
            ui.add(
                egui::TextEdit::singleline(&mut self.results_open_path)
                    .desired_width(320.0)
                    .hint_text("a folder written by a run"),
            )
            .labelled_by(l.id);
            if ui
                .button("Open folder")
                .on_hover_text("Open the folder typed at the left")
                .clicked()
            {
                let p = PathBuf::from(self.results_open_path.trim());
                if let Err(e) = self.open_results(&p) {
                    self.results_message = e;
                }
            }
            if self.dialog_button(
                ui,
                "Open results folder…",
                "Choose a results folder in a file dialog",
            ) {
                let start = Some(PathBuf::from(self.results_dir.trim()));
                self.start_dialog(Purpose::OpenResults, start);
            }
        });
        if !self.results_message.is_empty() {
            ui.label(&self.results_message);
        }
    }

    fn run_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let l = ui.label("Results folder");
            ui.add(egui::TextEdit::singleline(&mut self.results_dir).desired_width(260.0))
                .labelled_by(l.id);
            if self.dialog_button(ui, "Choose…", "Choose the results folder in a file dialog") {
                let start = Some(PathBuf::from(self.results_dir.trim()));
                self.start_dialog(Purpose::RunFolder, start);
            }
            ui.checkbox(&mut self.overwrite, "replace an earlier run there");
            egui::ComboBox::from_label("backend")
                .selected_text(self.backends[self.backend].0)
                .show_ui(ui, |ui| {
                    for (i, (n, _)) in self.backends.iter().enumerate() {
                        ui.selectable_value(&mut self.backend, i, *n);
                    }
                });
            ui.add(
                egui::DragValue::new(&mut self.threads)
                    .range(0..=1024)
                    .prefix("threads ")
                    .custom_formatter(|n, _| {
                        if n == 0.0 {
                            "all cores".into()
                        } else {
                            format!("{n:.0}")
                        }
                    }),
            );
            let can_run = self.check.scenario.is_some() && self.run.is_none();
            let why = if self.run.is_some() {
                "a run is going on"
            } else {
                "fix the fields in red first"
            };
            if ui
                .add_enabled(
                    can_run,
                    egui::Button::new(RichText::new("Start run").strong()),
                )
                .on_disabled_hover_text(why)
                .clicked()
            {
                if let Err(e) = self.start_run() {
                    self.run_message = e;
                }
            }
            if self.run.is_some() && ui.button("Cancel").clicked() {
                self.cancel_run();
            }
        });
        if let Some(job) = &self.run {
            let p = job.progress.lock().ok().and_then(|g| *g);
            match p {
                Some(p) => {
                    let f = p.step as f32 / p.steps.max(1) as f32;
                    let eta = if p.step > 0 {
                        p.elapsed_s * (p.steps - p.step) as f64 / p.step as f64
                    } else {
                        f64::NAN
                    };
                    ui.add(egui::ProgressBar::new(f).text(format!(
                        "t = {:.3} s, {:.2e} particle-steps/s, ETA {}",
                        p.time,
                        p.particle_steps_per_s,
                        if eta.is_finite() {
                            icedem::engine::timing::human(eta)
                        } else {
                            "…".into()
                        }
                    )));
                }
                None => {
                    ui.horizontal(|ui| {
                        ui.spinner();
                        ui.label("building the model…");
                    });
                }
            }
        }
        if !self.run_message.is_empty() {
            ui.label(&self.run_message);
        }
    }

    fn form(&mut self) -> Form<'_> {
        let kind = self.doc.string("structure.kind").unwrap_or_default();
        Form {
            doc: &mut self.doc,
            check: &self.check,
            buffers: &mut self.buffers,
            kinds: vec![("structure".into(), kind)],
            changed: false,
        }
    }

    /// The Ice tab: the ice's properties, then its body.
    fn sea_ice(&mut self, ui: &mut egui::Ui) {
        self.ice_properties(ui);
        ui.separator();
        self.ice_body(ui);
    }

    /// The ice's properties, given physically (T, S) or as strengths (σf, σc), with the
    /// strengths derived from them.
    fn ice_properties(&mut self, ui: &mut egui::Ui) {
        ui.heading("Ice properties");
        let physical = self.doc.has("ice.temperature_c") || self.doc.has("ice.salinity_ppt");
        let mut choice = physical;
        ui.horizontal(|ui| {
            ui.radio_value(&mut choice, true, "Physical property (T, S)");
            ui.radio_value(&mut choice, false, "Strength (σf, σc)");
        });
        if choice != physical {
            let (from, to) = if choice {
                (
                    ["ice.flexural_strength", "ice.compressive_strength"],
                    [("ice.temperature_c", "-10.0"), ("ice.salinity_ppt", "5.0")],
                )
            } else {
                let s = self.check.scenario.as_ref();
                let sf = s.map_or(0.6e6, |s| s.ice.flexural_strength);
                let sc = s.map_or(3.0e6, |s| s.ice.compressive_strength);
                self.doc.remove("ice.temperature_c");
                self.doc.remove("ice.salinity_ppt");
                let _ = self
                    .doc
                    .set_text("ice.flexural_strength", &format!("{:.4e}", sf));
                let _ = self
                    .doc
                    .set_text("ice.compressive_strength", &format!("{:.4e}", sc));
                ([""; 2], [("", ""); 2])
            };
            for k in from.iter().filter(|k| !k.is_empty()) {
                self.doc.remove(k);
            }
            for (k, v) in to.iter().filter(|(k, _)| !k.is_empty()) {
                let _ = self.doc.set_text(k, v);
            }
            self.buffers.clear();
            self.recheck();
        }
        let mut f = self.form();
        if choice {
            f.field(ui, "ice.temperature_c");
            f.field(ui, "ice.salinity_ppt");
        } else {
            f.field(ui, "ice.flexural_strength");
            f.field(ui, "ice.compressive_strength");
        }
        f.field(ui, "ice.density");
        f.field(ui, "ice.strain_rate");
        let changed = f.changed;
        if let Some(s) = &self.check.scenario {
            let i = &s.ice;
            ui.label(
                RichText::new(format!(
                    "derived: β = {:.3}, σf = {:.3} MPa, σc = {:.3} MPa",
                    i.beta,
                    i.flexural_strength / 1e6,
                    i.compressive_strength / 1e6
                ))
                .italics(),
            );
        }
        if changed {
            self.recheck();
        }
    }

    /// The ice body: level ice, floes, brash or a ridge, and the fields of the one chosen.
    fn ice_body(&mut self, ui: &mut egui::Ui) {
        ui.heading("Ice body");
        let present: Vec<usize> = (0..BODIES.len())
            .filter(|&i| self.doc.has(BODIES[i].1))
            .collect();
        let current = present.first().copied();
        let mut pick = current;
        ui.horizontal(|ui| {
            for (i, (name, _, _)) in BODIES.iter().enumerate() {
                ui.radio_value(&mut pick, Some(i), *name);
            }
        });
        if pick != current {
            if let Some(i) = pick {
                for (_, key, _) in BODIES {
                    self.doc.remove(key);
                }
                if let Some(t) = Document::template(BODIES[i].2) {
                    self.doc.copy_table(BODIES[i].1, &t);
                }
                self.buffers.clear();
                self.recheck();
            }
        }
        let Some(i) = pick else {
            return;
        };
        let table = BODIES[i].1;
        if table == "ice.floes" {
            self.floe_kind(ui);
            let kind = self.doc.string("ice.floes.kind").unwrap_or_default();
            let shared = [
                "length",
                "width",
                "position",
                "concentration",
                "particle_diameter",
                "packing",
                "velocity",
            ];
            let mut f = self.form();
            for k in shared.iter().chain(forms::floe_keys(&kind)) {
                f.field(ui, &format!("ice.floes.{k}"));
            }
            if f.changed {
                self.recheck();
            }
        } else {
            let mut f = self.form();
            f.table(ui, table, &[]);
            if f.changed {
                self.recheck();
            }
        }
        for (j, (name, key, _)) in BODIES.iter().enumerate() {
            if j != i && present.contains(&j) {
                ui.label(format!(
                    "{name} ice ([{key}]) is in the file too; its keys are in the file"
                ));
            }
        }
    }

    /// The floe shape: switching fills the keys the new shape needs from its template.
    fn floe_kind(&mut self, ui: &mut egui::Ui) {
        let kind = self.doc.string("ice.floes.kind").unwrap_or_default();
        let mut pick = kind.clone();
        ui.horizontal(|ui| {
            forms::label(ui, "Floe type");
            for (k, _) in FLOE_KINDS {
                ui.radio_value(&mut pick, k.to_string(), k);
            }
        });
        if pick != kind {
            let _ = self.doc.set_text("ice.floes.kind", &format!("\"{pick}\""));
            for (k, _) in FLOE_KINDS {
                if k != pick {
                    for key in forms::floe_keys(k) {
                        if !forms::floe_keys(&pick).contains(key) {
                            self.doc.remove(&format!("ice.floes.{key}"));
                        }
                    }
                }
            }
            let template = FLOE_KINDS.iter().find(|(k, _)| *k == pick).map(|(_, t)| *t);
            if let Some(t) = template.and_then(Document::template) {
                for key in forms::floe_keys(&pick) {
                    let path = format!("ice.floes.{key}");
                    if !self.doc.has(&path) {
                        if let Some(v) = t.value_text(&path) {
                            let _ = self.doc.set_text(&path, &v);
                        }
                    }
                }
            }
            self.buffers.clear();
            self.recheck();
        }
    }

    fn water(&mut self, ui: &mut egui::Ui) {
        ui.heading("Water");
        let mut f = self.form();
        f.table(ui, "water", &["wave"]);
        let changed = f.changed;
        if changed {
            self.recheck();
        }
        ui.separator();
        let had = self.doc.has("water.wave");
        let mut wave = had;
        ui.checkbox(&mut wave, "Regular waves");
        if wave != had {
            if wave {
                if let Some(t) = Document::template("floes-waves") {
                    self.doc.copy_table("water.wave", &t);
                }
            } else {
                self.doc.remove("water.wave");
            }
            self.buffers.clear();
            self.recheck();
        }
        if wave {
            let mut f = self.form();
            f.table(ui, "water.wave", &[]);
            if f.changed {
                self.recheck();
            }
            if let Some((w, _)) = self
                .check
                .scenario
                .as_ref()
                .and_then(icedem::assemble::wave)
            {
                ui.label(
                    RichText::new(format!(
                        "period T = {:.3} s, phase speed {:.3} m/s, length {:.3} m",
                        w.period(),
                        w.phase_speed(),
                        std::f64::consts::TAU / w.k
                    ))
                    .italics(),
                );
            }
        }
    }

    fn structure(&mut self, ui: &mut egui::Ui) {
        ui.heading("Structure");
        let kind = self.doc.string("structure.kind").unwrap_or_default();
        let mut pick = kind.clone();
        ui.horizontal(|ui| {
            forms::label(ui, "Kind");
            for (k, _) in STRUCTURE_KINDS {
                ui.radio_value(&mut pick, k.to_string(), k);
            }
        });
        if pick != kind {
            if let Some(t) = STRUCTURE_KINDS
                .iter()
                .find(|(k, _)| *k == pick)
                .and_then(|(_, t)| Document::template(t))
            {
                self.doc.copy_table("structure", &t);
            }
            self.buffers.clear();
            self.recheck();
        }
        let mut f = self.form();
        f.table(
            ui,
            "structure",
            &["kind", "dynamics", "panels", "parts", "legs"],
        );
        let changed = f.changed;
        if changed {
            self.recheck();
        }
        if pick == "composite" {
            self.parts(ui);
        } else {
            self.legs(ui);
        }
        if pick == "mesh" {
            self.mesh_notes(ui);
        }

        ui.separator();
        ui.heading("Motion");
        let mode = if self.doc.has("structure.dynamics.velocity") {
            2
        } else if self.doc.has("structure.dynamics") {
            1
        } else {
            0
        };
        let mut m = mode;
        ui.horizontal(|ui| {
            ui.radio_value(&mut m, 0, "Fixed");
            ui.radio_value(&mut m, 1, "On springs (mass, stiffness, damping)");
            ui.radio_value(&mut m, 2, "Towed");
        });
        if m != mode {
            self.doc.remove("structure.dynamics");
            let t = ["", "monopile-vibration", "towed-cone"][m];
            if let Some(t) = Document::template(t) {
                self.doc.copy_table("structure.dynamics", &t);
            }
            self.buffers.clear();
            self.recheck();
        }
        let mut f = self.form();
        match m {
            1 => {
                f.field(ui, "structure.dynamics.mass");
                f.field(ui, "structure.dynamics.stiffness");
                f.field(ui, "structure.dynamics.damping");
            }
            2 => f.field(ui, "structure.dynamics.velocity"),
            _ => {}
        }
        if f.changed {
            self.recheck();
        }
        for l in self.derived_about(Topic::Structure) {
            ui.label(RichText::new(&l.text).italics());
        }

        ui.separator();
        let had = self.doc.has("structure.panels");
        let mut panels = had;
        ui.checkbox(&mut panels, "Local-pressure panels");
        if panels != had {
            if panels {
                if let Some(t) = Document::template("jacket") {
                    self.doc.copy_table("structure.panels", &t);
                }
            } else {
                self.doc.remove("structure.panels");
            }
            self.buffers.clear();
            self.recheck();
        }
        if panels {
            let mut f = self.form();
            f.table(ui, "structure.panels", &[]);
            if f.changed {
                self.recheck();
            }
        }
    }

    /// The parts of a composite structure (`[[structure.parts]]`), one folding section each:
    /// its kind, its keys, a button that removes it; and buttons that add a part.
    fn parts(&mut self, ui: &mut egui::Ui) {
        ui.separator();
        let n = self.doc.tables_len(PARTS);
        ui.label(
            RichText::new(format!(
                "Parts ({n}), moving together as one rigid structure"
            ))
            .strong(),
        );
        // A message of the list itself (none, too many); those of a part are in its section.
        for m in self.check.by_key.get(PARTS).into_iter().flatten() {
            ui.label(RichText::new(m).color(ERROR));
        }
        let mut remove = None;
        for i in 0..n {
            let pre = format!("{PARTS}[{i}]");
            let kind = self.doc.string(&format!("{pre}.kind")).unwrap_or_default();
            let name = self
                .doc
                .string(&format!("{pre}.name"))
                .unwrap_or_else(|| format!("part {}", i + 1));
            let errors = self.check.of(&pre).len();
            let head = if errors > 0 {
                format!(
                    "{name} ({kind}), {}",
                    counted(errors as u64, "error", "errors")
                )
            } else {
                format!("{name} ({kind})")
            };
            let head = if errors > 0 {
                RichText::new(head).color(ERROR)
            } else {
                RichText::new(head)
            };
            egui::CollapsingHeader::new(head)
                .id_salt(("structure part", i))
                .show(ui, |ui| {
                    let mut pick = kind.clone();
                    ui.horizontal(|ui| {
                        let l = forms::label(ui, "Part kind");
                        egui::ComboBox::from_id_salt(format!("{pre}.kind"))
                            .selected_text(pick.clone())
                            .width(150.0)
                            .show_ui(ui, |ui| {
                                for k in PART_KINDS {
                                    ui.selectable_value(&mut pick, k.to_string(), k);
                                }
                            })
                            .response
                            .labelled_by(l.id);
                    });
                    if pick != kind {
                        self.set_part_kind(i, &pick);
                    }
                    let mut f = self.form();
                    f.kinds.push((PARTS.into(), pick.clone()));
                    let kinds = f.kinds.clone();
                    let kinds: Vec<(&str, &str)> = kinds
                        .iter()
                        .map(|(a, b)| (a.as_str(), b.as_str()))
                        .collect();
                    for k in forms::keys_of(PARTS, &kinds, &["kind"]) {
                        f.field_at(ui, &format!("{PARTS}.{k}"), &format!("{pre}.{k}"));
                    }
                    if f.changed {
                        self.recheck();
                    }
                    if ui.button(format!("Remove {name}")).clicked() {
                        remove = Some(i);
                    }
                });
        }
        if let Some(i) = remove {
            self.doc.remove_table(PARTS, i);
            self.buffers.clear();
            self.recheck();
        }
        ui.horizontal(|ui| {
            ui.label("Add a part:");
            for k in PART_KINDS {
                if ui.button(format!("+ {k}")).clicked() {
                    self.add_part(k);
                }
            }
        });
    }

    /// The keys of a part of `kind`, but its kind.
    fn part_keys(kind: &str) -> Vec<String> {
        forms::keys_of(
            PARTS,
            &[("structure", "composite"), (PARTS, kind)],
            &["kind"],
        )
    }

    /// Fills the missing keys of part `i` (of `kind`) from the single structure of that kind
    /// in its template (a cone part gets the cone template's cone).
    fn fill_part(&mut self, i: usize, kind: &str) {
        let template = STRUCTURE_KINDS
            .iter()
            .find(|(k, _)| *k == kind)
            .and_then(|(_, t)| Document::template(t));
        let Some(t) = template else {
            return;
        };
        for k in Self::part_keys(kind) {
            let key = format!("{PARTS}[{i}].{k}");
            if !self.doc.has(&key) {
                if let Some(v) = t.value_text(&format!("structure.{k}")) {
                    let _ = self.doc.set_text(&key, &v);
                }
            }
        }
    }

    /// Adds a part of `kind`, named `partN`, its keys from the template of that kind.
    fn add_part(&mut self, kind: &str) {
        let n = self.doc.tables_len(PARTS);
        let names: Vec<String> = (0..n)
            .filter_map(|i| self.doc.string(&format!("{PARTS}[{i}].name")))
            .collect();
        let name = (n + 1..)
            .map(|j| format!("part{j}"))
            .find(|c| !names.contains(c))
            .unwrap_or_default();
        let mut t = toml_edit::Table::new();
        t.insert("kind", toml_edit::value(kind));
        t.insert("name", toml_edit::value(name));
        self.doc.push_table(PARTS, t);
        self.fill_part(n, kind);
        self.buffers.clear();
        self.recheck();
    }

    /// Changes part `i` to `kind`: keys the new kind lacks go, those it needs come from its
    /// template; the shared ones (name, position, rotation) stay.
    fn set_part_kind(&mut self, i: usize, kind: &str) {
        let old = self
            .doc
            .string(&format!("{PARTS}[{i}].kind"))
            .unwrap_or_default();
        let _ = self
            .doc
            .set_text(&format!("{PARTS}[{i}].kind"), &format!("\"{kind}\""));
        let keep = Self::part_keys(kind);
        for k in Self::part_keys(&old) {
            if !keep.contains(&k) {
                self.doc.remove(&format!("{PARTS}[{i}].{k}"));
            }
        }
        self.fill_part(i, kind);
        self.buffers.clear();
        self.recheck();
    }

    /// The legs as a TOML list `[[dx, dy], …]`.
    fn legs(&mut self, ui: &mut egui::Ui) {
        let key = "structure.legs";
        let current = self.doc.value_text(key).unwrap_or_default();
        let mut text = self.buffers.get(key).cloned().unwrap_or(current);
        ui.horizontal(|ui| {
            let l = forms::label(ui, "Legs [[dx, dy], …]").on_hover_text(
                icedem::scenario::key_doc(key, &[("structure", "cylinder")])
                    .map(|d| d.description)
                    .unwrap_or_default(),
            );
            let r = ui
                .add(
                    egui::TextEdit::singleline(&mut text)
                        .desired_width(330.0)
                        .hint_text("one leg at [0, 0]"),
                )
                .labelled_by(l.id);
            ui.label("m");
            if r.changed() {
                self.buffers.insert(key.into(), text.clone());
                if text.trim().is_empty() {
                    self.doc.remove(key);
                    self.recheck();
                } else if self.doc.set_text(key, &text).is_ok() {
                    self.recheck();
                }
            }
        });
        for m in self.check.of(key) {
            ui.label(RichText::new(m).color(ERROR));
        }
    }

    /// What the mesh reader says of the imported mesh (warnings and notes of `check`).
    fn mesh_notes(&mut self, ui: &mut egui::Ui) {
        let Some(s) = &self.check.scenario else {
            return;
        };
        match scenario_mesh(s) {
            None => {}
            Some(Ok(m)) => {
                ui.label(format!(
                    "mesh: {} nodes, {} triangles (STL, OBJ or the plain node/triangle format)",
                    m.mesh.vertices.len(),
                    m.mesh.triangles.len()
                ));
                for message in m.messages() {
                    let text = RichText::new(message.to_string());
                    ui.label(match message {
                        MeshMessage::Warning(_) => text.color(ERROR),
                        MeshMessage::Note(_) => text,
                    });
                }
            }
            Some(Err(e)) => {
                ui.label(RichText::new(e.to_string()).color(ERROR));
            }
        }
    }

    fn element(&mut self, ui: &mut egui::Ui) {
        ui.heading("Element parameters");
        let mut f = self.form();
        f.table(ui, "element", &[]);
        if f.changed {
            self.recheck();
        }
        for l in self.derived_about(Topic::Bonds) {
            ui.label(RichText::new(&l.text).italics());
        }
    }

    fn run_tab(&mut self, ui: &mut egui::Ui) {
        ui.heading("Run");
        let mut f = self.form();
        f.table(ui, "run", &[]);
        if f.changed {
            self.recheck();
        }
        ui.label("The backend, threads and results folder are in the bar below.");
    }

    /// The window's content.
    pub fn show(&mut self, ui: &mut egui::Ui) {
        self.poll_build();
        self.poll_run();
        self.poll_dialog();
        self.maybe_rebuild();
        egui::Panel::top("editor_top").show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("editor_run").show(ui, |ui| self.run_bar(ui));
        match self.tab {
            Tab::Preview => {
                if self.preview.is_some() && !self.model_is_current() {
                    let note = self.out_of_date();
                    egui::Panel::top("preview_note").show(ui, |ui| {
                        ui.label(RichText::new(note).italics().weak());
                    });
                }
                if let Some(p) = &mut self.preview {
                    p.show(ui);
                } else {
                    egui::CentralPanel::default_margins().show(ui, |ui| {
                        if self.building.is_some() {
                            ui.spinner();
                        }
                        ui.label(if self.check.scenario.is_some() {
                            "building the model…"
                        } else {
                            "fix the fields in red to see the model"
                        });
                        for l in &self.built {
                            ui.label(l);
                        }
                    });
                }
            }
            Tab::Results => {
                egui::Panel::top("results_open").show(ui, |ui| self.results_bar(ui));
                if let Some(p) = &mut self.results {
                    p.show(ui);
                } else {
                    egui::CentralPanel::default_margins().show(ui, |ui| {
                        ui.label(
                            "no results yet: Run shows them here as the frames arrive, or \
                             open a results folder above",
                        );
                    });
                }
            }
            tab => {
                egui::Panel::right("editor_side")
                    .resizable(true)
                    .default_size(420.0)
                    .show(ui, |ui| {
                        egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui));
                    });
                egui::CentralPanel::default_margins().show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| match tab {
                        Tab::SeaIce => self.sea_ice(ui),
                        Tab::Water => self.water(ui),
                        Tab::Structure => self.structure(ui),
                        Tab::Element => self.element(ui),
                        _ => self.run_tab(ui),
                    });
                });
            }
        }
        if self.run.is_some()
            || self.building.is_some()
            || self.stale_since.is_some()
            || self.dialog.is_some()
        {
            ui.ctx().request_repaint_after(Duration::from_millis(100));
        }
    }
}

impl eframe::App for Editor {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

/// Opens the editor window on `file` (or on the first template when none) and returns when
/// it is closed.
pub fn run(file: Option<&Path>, backends: Vec<BackendChoice>) -> Result<(), String> {
    let doc = match file {
        Some(f) if f.exists() => Document::open(f)?,
        Some(f) => {
            // A new file: the first template, to be saved there.
            let mut d = Document::template(TEMPLATES[0].name).ok_or("no templates")?;
            d.path = Some(f.to_path_buf());
            d.modified = true;
            d
        }
        None => Document::template(TEMPLATES[0].name).ok_or("no templates")?,
    };
    let title = "IceDEM".to_string();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title(title.clone()),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        &title,
        options,
        Box::new(move |cc| {
            cc.egui_ctx.set_theme(egui::Theme::Light);
            let rs = cc
                .wgpu_render_state
                .clone()
                .ok_or("the window has no wgpu renderer (eframe must run with wgpu)")?;
            Ok(Box::new(Editor::new(rs, doc, backends)))
        }),
    )
    .map_err(|e| format!("the window could not be opened: {e}"))
}
