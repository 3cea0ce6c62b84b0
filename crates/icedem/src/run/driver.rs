//! The run driver (DESIGN.md "One run driver, many sinks"): one loop advances the simulation
//! to the next output row or frame, hands what the steps measured to every [`Sink`], checks
//! the state for a blow-up, writes checkpoints and stops when asked.
//!
//! `icedem run` and the DEM cases of `icedem validate` drive their simulations through it;
//! an output is a sink, and a new output is a new sink, not a change to the loop.

use super::guard::Guard;
use super::sink::{Row, Sink};
use super::summary::Summary;
use super::RunError;
use crate::model::backend::{Backend, RowSums, RunSums};
use crate::model::state::EngineState;
use crate::model::Model;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// When the driver writes rows and frames, in steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    /// Steps in the whole run [-].
    pub steps: u64,
    /// Steps per output row [-].
    pub steps_per_row: u64,
    /// Steps per animation frame [-].
    pub steps_per_frame: u64,
}

impl Schedule {
    /// The schedule of a model with rows every `output_interval` [s] and frames every
    /// `frame_interval` [s] (each at least one step).
    pub fn new(model: &Model, output_interval: f64, frame_interval: f64) -> Self {
        let per = |interval: f64| ((interval / model.dt).round() as u64).max(1);
        Schedule {
            steps: model.steps,
            steps_per_row: per(output_interval),
            steps_per_frame: per(frame_interval),
        }
    }
}

/// The driver's own state in a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriverState {
    /// Sums of the interval in progress.
    pub sums: RowSums,
    /// Sums over every step so far.
    pub run: RunSums,
    /// The blow-up guard's reference figures.
    pub guard: Guard,
    /// Wall time of the stepping over every session of the run [s].
    pub wall_s: f64,
}

/// What a checkpoint writes: the backend (which writes its own state), the driver's state
/// and each sink's; read back, the same bytes give a [`Snapshot`].
pub struct CheckpointParts<'a> {
    /// The backend.
    pub backend: &'a mut dyn Backend,
    /// The driver's state.
    pub driver: &'a DriverState,
    /// Each sink's state, by name, in sink order.
    pub sinks: Vec<(String, Vec<u8>)>,
}

/// Everything a checkpoint holds besides the scenario (as read back).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// The engine's state.
    pub engine: EngineState,
    /// The driver's state.
    pub driver: DriverState,
    /// Each sink's state, by name, in sink order.
    pub sinks: Vec<(String, Vec<u8>)>,
}

/// How a call of [`Driver::advance`] ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Ending {
    /// Every step of the schedule is done, or the rig ended the run.
    Finished,
    /// A stop was requested; the state after the last step taken is intact.
    Stopped,
    /// The state became unstable; the diagnosis says where and what to change.
    Failed(String),
}

/// Progress of a run, reported a few times a second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Steps done [-].
    pub step: u64,
    /// Steps in all [-].
    pub steps: u64,
    /// Simulated time [s].
    pub time: f64,
    /// Wall time of this session so far [s].
    pub elapsed_s: f64,
    /// Particle-steps per second in this session [1/s].
    pub particle_steps_per_s: f64,
}

/// A loading device acting on the simulation at every step: the platens of a virtual
/// compression test, the supports and indenter of a bending test. It loads the particles
/// before each step and ends the run when its test is over.
pub trait Rig: Send {
    /// Sets the loads of the coming step.
    fn load(&mut self, b: &mut dyn Backend);
    /// After every step; `false` ends the run.
    fn after_step(&mut self, b: &dyn Backend) -> bool;
}

/// Writes a checkpoint of the run's parts.
pub type CheckpointWriter<'a> = &'a mut dyn FnMut(&mut CheckpointParts) -> Result<(), RunError>;

/// What the driver does besides stepping: stop requests and periodic checkpoints.
pub struct Control<'a> {
    /// Set (by a signal handler) to stop after the current step.
    pub stop: Option<&'a AtomicBool>,
    /// Wall time between checkpoints (`None`: none periodically).
    pub checkpoint_every: Option<Duration>,
    /// Writes a checkpoint.
    pub checkpoint: Option<CheckpointWriter<'a>>,
    /// A loading device that acts before every step (virtual tests).
    pub rig: Option<&'a mut dyn Rig>,
}

impl<'a> Control<'a> {
    /// No stops, no checkpoints.
    pub fn none() -> Self {
        Control {
            stop: None,
            checkpoint_every: None,
            checkpoint: None,
            rig: None,
        }
    }

    /// Only a rig.
    pub fn rig(rig: &'a mut dyn Rig) -> Self {
        Control {
            rig: Some(rig),
            ..Control::none()
        }
    }
}

/// A backend with its outputs.
pub struct Driver {
    backend: Box<dyn Backend>,
    sinks: Vec<Box<dyn Sink>>,
    schedule: Schedule,
    state: DriverState,
}

impl Driver {
    /// A driver of a backend at step 0 (nothing written yet).
    pub fn new(backend: Box<dyn Backend>, schedule: Schedule, sinks: Vec<Box<dyn Sink>>) -> Self {
        let panels = backend.panels().map_or(0, |p| p.count());
        let parts = backend.part_names().len();
        let state = DriverState {
            sums: RowSums::new(panels, parts),
            run: RunSums::default(),
            guard: Guard::new(backend.as_ref()),
            wall_s: 0.0,
        };
        Driver {
            backend,
            sinks,
            schedule,
            state,
        }
    }

    /// A driver continuing from a checkpoint's driver state.
    pub fn resumed(
        backend: Box<dyn Backend>,
        schedule: Schedule,
        sinks: Vec<Box<dyn Sink>>,
        state: DriverState,
    ) -> Self {
        Driver {
            backend,
            sinks,
            schedule,
            state,
        }
    }

    /// The backend.
    pub fn backend(&self) -> &dyn Backend {
        self.backend.as_ref()
    }

    /// The driver's sums over every step so far.
    pub fn run_sums(&self) -> &RunSums {
        &self.state.run
    }

    /// The schedule.
    pub fn schedule(&self) -> Schedule {
        self.schedule
    }

    /// Wall time of the stepping over every session [s].
    pub fn wall_s(&self) -> f64 {
        self.state.wall_s
    }

    /// Writes the first frame of a fresh run.
    pub fn start(&mut self) -> Result<(), RunError> {
        for s in &mut self.sinks {
            s.frame(self.backend.as_ref())?;
        }
        Ok(())
    }

    /// Writes a checkpoint of the run now through `write` (syncs every sink's files first).
    fn checkpoint(&mut self, write: &mut CheckpointWriter) -> Result<(), RunError> {
        let mut sinks = Vec::with_capacity(self.sinks.len());
        for s in &mut self.sinks {
            sinks.push((s.name().to_string(), s.save()?));
        }
        write(&mut CheckpointParts {
            backend: self.backend.as_mut(),
            driver: &self.state,
            sinks,
        })
    }

    /// Every sink's figures in `summary`.
    pub fn report(&self, summary: &mut Summary) {
        for s in &self.sinks {
            s.report(self.backend.as_ref(), summary);
        }
    }

    /// Finishes every sink's files and gives the backend back.
    pub fn finish(self) -> Result<Box<dyn Backend>, RunError> {
        for s in self.sinks {
            s.finish(self.backend.as_ref())?;
        }
        Ok(self.backend)
    }

    /// Steps until the schedule is done, a stop is requested or the state blows up.
    pub fn advance(
        &mut self,
        control: &mut Control,
        mut progress: impl FnMut(&Progress),
    ) -> Result<Ending, RunError> {
        let Schedule {
            steps,
            steps_per_row,
            steps_per_frame,
        } = self.schedule;
        let started = Instant::now();
        let wall_before = self.state.wall_s;
        let first_step = self.backend.step();
        let n = self.backend.particle_count() as f64;
        let mut last_report = Instant::now();
        let mut last_checkpoint = Instant::now();
        let stop = control.stop;
        let stop_requested = move || stop.is_some_and(|s| s.load(Ordering::Relaxed));
        // Where this session starts (step 0, or the step of the checkpoint resumed from).
        progress(&Progress {
            step: first_step,
            steps,
            time: self.backend.time(),
            elapsed_s: 0.0,
            particle_steps_per_s: 0.0,
        });
        while self.backend.step() < steps {
            let step = self.backend.step();
            let block = (steps - step)
                .min(steps_per_row - step % steps_per_row)
                .min(steps_per_frame - step % steps_per_frame);
            let (row, run) = (&mut self.state.sums, &mut self.state.run);
            let mut rig_ended = false;
            match control.rig.as_deref_mut() {
                None => {
                    self.backend.advance(block, row, run, &stop_requested);
                }
                Some(rig) => {
                    // A rig changes the loads between steps, so the steps go one by one.
                    for _ in 0..block {
                        rig.load(self.backend.as_mut());
                        self.backend.advance(1, row, run, &|| false);
                        rig_ended = !rig.after_step(self.backend.as_ref());
                        if rig_ended || stop_requested() {
                            break;
                        }
                    }
                }
            }
            self.state.wall_s = wall_before + started.elapsed().as_secs_f64();
            if let Some(why) = self.backend.failure() {
                return Err(RunError::Backend(why));
            }
            let step = self.backend.step();
            if rig_ended {
                if self.state.sums.steps > 0 {
                    self.emit_row()?;
                }
                return Ok(Ending::Finished);
            }
            if step % steps_per_row == 0 || step == steps {
                self.emit_row()?;
                if let Some(diagnosis) = self.state.guard.check(self.backend.as_ref()) {
                    return Ok(Ending::Failed(diagnosis));
                }
            }
            if step % steps_per_frame == 0 {
                for s in &mut self.sinks {
                    s.frame(self.backend.as_ref())?;
                }
            }
            if last_report.elapsed().as_secs_f64() > 0.2 || step == steps {
                last_report = Instant::now();
                let elapsed = started.elapsed().as_secs_f64();
                progress(&Progress {
                    step,
                    steps,
                    time: self.backend.time(),
                    elapsed_s: elapsed,
                    particle_steps_per_s: (step - first_step) as f64 * n / elapsed.max(1e-9),
                });
            }
            if stop_requested() {
                if let Some(write) = control.checkpoint.as_mut() {
                    self.checkpoint(write)?;
                }
                return Ok(Ending::Stopped);
            }
            if let (Some(every), Some(write)) =
                (control.checkpoint_every, control.checkpoint.as_mut())
            {
                if step < steps && last_checkpoint.elapsed() >= every {
                    self.checkpoint(write)?;
                    last_checkpoint = Instant::now();
                }
            }
        }
        Ok(Ending::Finished)
    }

    /// Hands the row of the interval just ended to every sink and starts the next interval.
    fn emit_row(&mut self) -> Result<(), RunError> {
        let sums = &mut self.state.sums;
        let k = sums.steps.max(1) as f64;
        let panel_means: Vec<DVec3> = sums.panels.iter().map(|a| *a / k).collect();
        let part_means: Vec<DVec3> = sums.parts.iter().map(|a| *a / k).collect();
        let breaks = self.backend.take_breaks();
        let row = Row {
            time: self.backend.time(),
            force: sums.force / k,
            moment: sums.moment / k,
            panel_forces: &panel_means,
            part_forces: &part_means,
            breaks: &breaks,
            crushing_force: sums.crushing_force / k,
            crushing_contacts: sums.crushing_contacts as f64 / k,
        };
        for s in &mut self.sinks {
            s.row(self.backend.as_ref(), &row)?;
        }
        sums.force = DVec3::ZERO;
        sums.moment = DVec3::ZERO;
        sums.crushing_force = DVec3::ZERO;
        sums.crushing_contacts = 0;
        sums.steps = 0;
        sums.panels.iter_mut().for_each(|a| *a = DVec3::ZERO);
        sums.parts.iter_mut().for_each(|a| *a = DVec3::ZERO);
        Ok(())
    }
}
