//! A study folder in the player (`icedem view STUDY_DIR`, docs/study.md): the list of its
//! runs — each point's id, values, state and peak Fx, read from `study.json` and the runs'
//! folders — beside the player of the run chosen. The list is reread every few seconds, so a
//! study still running (here or on a Slurm array) is followed as its points end.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use icedem::study::folder::{point_state, run_dir, MANIFEST};
use icedem::study::{Manifest, PointStatus};

use crate::player::Player;
use icedem_render::source::Results;

/// How often the list is reread from the folder.
const REFRESH: Duration = Duration::from_secs(2);

/// Whether `path` is a study folder (it holds `study.json`).
pub fn is_study(path: &Path) -> bool {
    path.join(MANIFEST).is_file()
}

/// One run of a study, as the list shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The point's id (its folder's name under `runs/`).
    pub id: String,
    /// Its varied keys and values: `ice.level.thickness = 0.3, structure.radius = 0.5`.
    pub values: String,
    /// Where it stands.
    pub status: PointStatus,
    /// The peak horizontal load of a run that wrote its summary [N].
    pub peak_fx_n: Option<f64>,
    /// Its results folder.
    pub dir: PathBuf,
}

impl RunRow {
    /// The row's text: `0003  finished  12.30 kN  ice.level.thickness = 0.3`.
    pub fn label(&self) -> String {
        let load = self
            .peak_fx_n
            .map_or_else(|| "—".to_string(), |f| format!("{:.2} kN", f / 1e3));
        format!(
            "{}  {}  {}  {}",
            self.id,
            self.status.word(),
            load,
            self.values
        )
    }

    /// A run whose folder holds results to play (pending points have none yet).
    pub fn playable(&self) -> bool {
        self.status != PointStatus::Pending && self.dir.is_dir()
    }
}

/// The study in `dir`: its manifest and one row per point, in the manifest's order.
pub fn rows(dir: &Path) -> Result<(Manifest, Vec<RunRow>), String> {
    let manifest = Manifest::read(dir)?;
    let rows = manifest
        .points
        .iter()
        .map(|p| {
            let state = point_state(dir, &p.id);
            let values = manifest
                .keys
                .iter()
                .zip(&p.values)
                .map(|(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ");
            let peak_fx_n = state
                .summary
                .as_ref()
                .and_then(|s| s.get("peak_fx_N")?.as_f64());
            RunRow {
                id: p.id.clone(),
                values,
                status: state.status,
                peak_fx_n,
                dir: run_dir(dir, &p.id),
            }
        })
        .collect();
    Ok((manifest, rows))
}

/// The study window's state: the list and the player of the chosen run.
pub struct StudyPlayer {
    dir: PathBuf,
    title: String,
    rows: Vec<RunRow>,
    chosen: Option<usize>,
    player: Option<Player>,
    render_state: egui_wgpu::RenderState,
    message: String,
    last_refresh: Instant,
}

impl StudyPlayer {
    /// The study in `dir`, its first playable run open.
    fn new(cc: &eframe::CreationContext<'_>, dir: PathBuf) -> Result<StudyPlayer, String> {
        let render_state = cc
            .wgpu_render_state
            .clone()
            .ok_or("the window has no wgpu renderer (eframe must run with wgpu)")?;
        // Light, as the player is (its plot colours are chosen for a white background).
        cc.egui_ctx.set_theme(egui::Theme::Light);
        let (manifest, rows) = rows(&dir)?;
        let mut s = StudyPlayer {
            dir,
            title: manifest.title,
            rows,
            chosen: None,
            player: None,
            render_state,
            message: String::new(),
            last_refresh: Instant::now(),
        };
        if let Some(i) = s.rows.iter().position(RunRow::playable) {
            s.choose(i);
        }
        Ok(s)
    }

    /// Opens run `i` in the player; a run that cannot be opened says why and keeps the last.
    fn choose(&mut self, i: usize) {
        let row = &self.rows[i];
        match Results::open(&row.dir)
            .map_err(|e| e.to_string())
            .and_then(|r| Player::on(self.render_state.clone(), r))
        {
            Ok(p) => {
                self.player = Some(p);
                self.chosen = Some(i);
                self.message.clear();
            }
            Err(e) => self.message = format!("run {}: {e}", row.id),
        }
    }

    /// The list of runs, rereading it from the folder every [`REFRESH`].
    fn list(&mut self, ui: &mut egui::Ui) {
        if self.last_refresh.elapsed() >= REFRESH {
            self.last_refresh = Instant::now();
            match rows(&self.dir) {
                Ok((_, rows)) => self.rows = rows,
                Err(e) => self.message = e,
            }
        }
        ui.heading(&self.title);
        let done = self
            .rows
            .iter()
            .filter(|r| r.status == PointStatus::Finished)
            .count();
        ui.label(format!(
            "{} of {} finished",
            done,
            icedem::output::counted(self.rows.len() as u64, "run", "runs")
        ));
        if !self.message.is_empty() {
            ui.colored_label(egui::Color32::DARK_RED, &self.message);
        }
        ui.separator();
        let mut picked = None;
        egui::ScrollArea::vertical().show(ui, |ui| {
            for (i, row) in self.rows.iter().enumerate() {
                let chosen = self.chosen == Some(i);
                let text = egui::RichText::new(row.label()).monospace();
                let r = ui.add_enabled(row.playable(), egui::Button::selectable(chosen, text));
                if r.clicked() && !chosen {
                    picked = Some(i);
                }
            }
        });
        if let Some(i) = picked {
            self.choose(i);
        }
    }
}

impl eframe::App for StudyPlayer {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::Panel::left("study_runs")
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| self.list(ui));
        egui::CentralPanel::default_margins().show(ui, |ui| match &mut self.player {
            Some(p) => p.show(ui),
            None => {
                ui.label("No run of this study has results yet.");
                ui.ctx().request_repaint_after(REFRESH);
            }
        });
    }
}

/// Opens the window on the study folder `dir` and returns when it is closed. The manifest is
/// read first, so a bad folder is an error before any window.
pub fn run(dir: &Path) -> Result<(), String> {
    rows(dir)?;
    let title = format!("IceDEM — study {}", dir.display());
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1700.0, 900.0])
            .with_title(title.clone()),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let dir = dir.to_path_buf();
    eframe::run_native(
        &title,
        options,
        Box::new(move |cc| Ok(Box::new(StudyPlayer::new(cc, dir)?))),
    )
    .map_err(|e| format!("the window could not be opened: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_from_a_study_folder_name_values_state_and_load() {
        let dir = tempfile::tempdir().unwrap();
        let point = |id: &str, v: &str| icedem::study::PointEntry {
            id: id.into(),
            values: vec![v.into()],
            particles: 10,
            steps: 100,
        };
        let manifest = Manifest {
            version: 1,
            study_file: "/x/study.toml".into(),
            title: "t".into(),
            design: "grid".into(),
            keys: vec!["ice.level.thickness".into()],
            exceedance_probability: 0.01,
            cr: 1.8e6,
            executor: "local".into(),
            slurm_job: None,
            points: vec![point("0000", "0.2"), point("0001", "0.3")],
        };
        manifest.write(dir.path()).unwrap();
        let run0 = run_dir(dir.path(), "0000");
        std::fs::create_dir_all(&run0).unwrap();
        std::fs::write(
            run0.join("summary.json"),
            r#"{"status": "finished", "peak_fx_N": -12345.0}"#,
        )
        .unwrap();
        assert!(is_study(dir.path()));
        assert!(!is_study(&run0));
        let (_, rows) = rows(dir.path()).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].status, PointStatus::Finished);
        assert_eq!(rows[0].peak_fx_n, Some(-12345.0));
        assert_eq!(
            rows[0].label(),
            "0000  finished  -12.35 kN  ice.level.thickness = 0.2"
        );
        assert!(rows[0].playable());
        assert_eq!(rows[1].status, PointStatus::Pending);
        assert!(!rows[1].playable());
        assert_eq!(
            rows[1].label(),
            "0001  pending  —  ice.level.thickness = 0.3"
        );
    }
}
