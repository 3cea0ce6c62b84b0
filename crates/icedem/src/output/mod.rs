//! Result files and plots.
//!
//! Every file a run leaves under its final name is complete:
//!
//! - whole files (VTK frames, the `.pvd` collection, PNG plots) are written to `<name>.tmp`
//!   and renamed over the final name ([`write_atomic`]);
//! - streamed files (CSV time series, `ANIMATION_3D.DAT`, `frames.bin`) grow under `<name>.partial` and are
//!   renamed when the run finishes them ([`PartialFile`]), so an interrupted run visibly
//!   leaves a `.partial` file behind.
//!
//! Numbers in text files are written by [`format_f64`]: shortest round-trip digits, so a
//! reader gets back the same bits and identical bits always give identical text.
//!
//! - [`atomic`]: atomic whole-file writes and `.partial` streaming files.
//! - [`timeseries`]: CSV time histories and their reader.
//! - [`vtk`]: ParaView files (VTK XML PolyData with raw appended data, `.pvd` collections).
//! - [`animation`]: the seed program's `ANIMATION_3D.DAT` text format (SPEC §5.2).
//! - [`frame_store`]: `frames.bin` + `frames.idx`, compact binary frames a player streams.
//! - [`plots`]: PNG plots of the force and bond time histories.
//! - [`preview`]: a PNG picture of a model before it runs (top and side view).
//! - [`spectrum`]: amplitude spectra of time histories (a vibrating structure and its load).

pub mod animation;
pub mod atomic;
pub mod frame_store;
mod lines;
pub mod manifest;
pub mod names;
mod number;
pub mod panel_plots;
pub mod plots;
pub mod preview;
pub mod spectrum;
pub mod timeseries;
pub mod vtk;

use std::path::PathBuf;

pub use animation::{
    read_animation, read_animation_structure, Animation, AnimationFrame, AnimationWriter,
};
pub use atomic::{write_atomic, PartialFile, StreamMark};
pub use frame_store::{FrameStore, FrameStoreMark, FrameStoreWriter};
pub use number::{counted, format_f64, significant, tick_label};
pub use plots::{plot_results, plot_results_noting, Plotted};
pub use preview::{render_preview, render_preview_with, PreviewInput};

pub use timeseries::{read_csv, Table, TimeSeriesWriter};
pub use vtk::{write_mesh_vtp, write_particles_vtp, ParticleFrame, PvdCollection};

/// An error reading a result file or producing a plot; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file could not be opened, read or written.
    #[error("{}", named(path, source))]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },
    /// A line of a text file does not follow its format.
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        /// The file concerned.
        path: PathBuf,
        /// 1-based line number; one past the last line when the file ends too early.
        line: usize,
        /// What is wrong, in words.
        message: String,
    },
    /// The file parses but cannot be used (e.g. a needed column is missing, no data rows).
    #[error("{}: {message}", path.display())]
    Content {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong, in words.
        message: String,
    },
    /// Drawing or encoding a plot failed.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The plot file being written.
        path: PathBuf,
        /// What the plotting library said.
        message: String,
    },
}

/// `path: error`, or the error alone where it names the path already (those of
/// [`crate::files`] do: "`path` is a FIFO (named pipe), not a regular file").
fn named(path: &std::path::Path, e: &std::io::Error) -> String {
    let (p, text) = (path.display().to_string(), e.to_string());
    if text.starts_with(&p) {
        text
    } else {
        format!("{p}: {text}")
    }
}

impl OutputError {
    /// An [`OutputError::Io`] for `path`.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        OutputError::Io {
            path: path.into(),
            source,
        }
    }
}
