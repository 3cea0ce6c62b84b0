//! `summary.json`: what a run reports of itself (its force figures come from the statistics
//! sink, [`super::statistics`]).

use serde::Serialize;

/// How a run ended.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// Every step was run; all files have their final names.
    #[default]
    Finished,
    /// Stopped on request (a signal) after a checkpoint: `icedem run --resume DIR` continues.
    Stopped,
    /// Stopped by an error or an instability; `diagnosis` says which.
    Failed,
}

/// The summary of a run (`summary.json`): written when the run finishes, stops or fails; its
/// `status` says which.
// Field names are the JSON keys, with the unit suffix of the CSV headers (`_N`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Summary {
    /// `finished`, `stopped` (resumable) or `failed`.
    pub status: RunStatus,
    /// How to continue a stopped run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub resume: Option<String>,
    /// Why a failed run failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnosis: Option<String>,
    /// Scenario title.
    pub title: String,
    /// The run's id: 16 hex digits, the hash of `scenario.resolved.toml`
    /// ([`crate::output::frame_store::run_id`]); `frames.bin` carries the same id, so a
    /// reader can tell the folder's frame store from another run's (absent only from a
    /// summary made without a frame store).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub run_id: String,
    /// Particles [-].
    pub particles: usize,
    /// Bonds at the start [-].
    pub bonds: usize,
    /// Time step [s].
    pub dt_s: f64,
    /// Automatic time step Tbc/divisor [s].
    pub auto_dt_s: f64,
    /// Steps run [-] (all of them unless stopped or failed).
    pub steps: u64,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Wall time of the stepping, over every session of a resumed run [s].
    pub wall_time_s: f64,
    /// Particle-steps per second [1/s].
    pub particle_steps_per_s: f64,
    /// Worker threads [-].
    pub threads: usize,
    /// What the run stepped on: `CPU, 2 threads` or `GPU: <adapter> (<API>)`.
    pub device: String,
    /// State memory [bytes].
    pub memory_bytes: usize,
    /// State memory per particle, bonds included [bytes].
    pub bytes_per_particle: f64,
    /// Fx of the output row (interval mean) of largest |Fx|, with its sign [N].
    pub peak_fx_N: f64,
    /// The instantaneous Fx of largest magnitude over all steps, with its sign [N].
    pub peak_fx_instant_N: f64,
    /// Mean Fx over the run [N].
    pub mean_fx_N: f64,
    /// Standard deviation of Fx over the output rows [N].
    pub std_fx_N: f64,
    /// Fy of the output row of largest |Fy|, with its sign [N].
    pub peak_fy_N: f64,
    /// Fz of the output row of largest |Fz|, with its sign [N] (on a cone, the downward
    /// load of the ice riding up: negative).
    pub peak_fz_N: f64,
    /// Mean Fz over the run [N].
    pub mean_fz_N: f64,
    /// Bonds broken [-].
    pub broken_bonds: u64,
    /// Bonds broken in tension [-].
    pub broken_tension: u64,
    /// Bonds broken in shear [-].
    pub broken_shear: u64,
    /// Bonds broken in compression [-].
    pub broken_compression: u64,
    /// Bonds ended by crushing at the structure (a particle removed) [-].
    pub broken_crushing: u64,
    /// Sphere volume crushed away at the structure [m³] (absent without the crushing
    /// contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crushed_volume_m3: Option<f64>,
    /// Particles removed by crushing [-] (absent without the crushing contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub removed_particles: Option<u64>,
    /// Mean Fx carried by contacts held at the crushing limit [N] (absent without the
    /// crushing contact).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_crushing_fx_N: Option<f64>,
    /// Animation frames written [-].
    pub frames: usize,
    /// Modelled ice thickness (layers × layer spacing) [m].
    pub modelled_thickness_m: f64,
    /// The structure's displacement of largest magnitude per direction, with its sign [m]
    /// (0 when fixed).
    pub peak_displacement_m: [f64; 3],
    /// Its acceleration of largest magnitude per direction, with its sign [m/s²].
    pub peak_acceleration_m_s2: [f64; 3],
    /// Largest panel pressure over the output rows [Pa] (absent without panels).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_panel_pressure_Pa: Option<f64>,
    /// Pressure–area curve: (area [m²], peak pressure [Pa]) for 1, 2, 4 … merged panels.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pressure_area: Vec<(f64, f64)>,
}
